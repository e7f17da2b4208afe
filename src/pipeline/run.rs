//! One run of a scenario, from the physics to its analysis: in memory
//! ([`run_and_analyse`]), or streamed to its result folder in one physics
//! pass ([`run_to_folder`]).

use std::io::{BufRead, Read, Write};
use std::path::{Path, PathBuf};

use super::simulate::{patch_names, simulate, simulate_while, PartialRun};
use crate::analysis::{
    Analyser, Analysis, AnalysisError, MeasuredPoints, PercentageInput, PercentagePass, Summary,
};
use crate::error::IoContext;
use crate::estimate::{Estimate, EstimateSummary, Estimator};
use crate::format::csv_line;
use crate::observe::Observer;
use crate::report::output::StagedDir;
use crate::report::{run_folder, trace_csv};
use crate::scenario::Scenario;
use crate::trace::{Sample, Trace};
use crate::{Error, Result};

/// A run that could not be completed.
#[derive(Debug, thiserror::Error)]
pub enum RunFailure {
    /// The physics diverged; the samples before the fault are kept.
    #[error("{0}")]
    Diverged(Box<PartialRun>),
    /// The analysis met a singular point of the paper's model.
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
}

impl From<RunFailure> for Error {
    fn from(f: RunFailure) -> Self {
        match f {
            RunFailure::Diverged(p) => Error::Diverged(p.error),
            RunFailure::Analysis(a) => Error::Analysis(a),
        }
    }
}

/// A simulated and analysed run.
pub struct Outcome {
    /// The trace.
    pub trace: Trace,
    /// Its analysis.
    pub analysis: Analysis,
    /// Its summary row (with the estimator's summary when `s` has one).
    pub summary: Summary,
    /// The slip estimator's output at each sample of `trace`, when the
    /// scenario has an `estimator` section ([`run_estimator`]).
    pub estimates: Option<Vec<Option<Estimate>>>,
}

/// The sensors and filter of a run of `s`, if it has an `estimator`
/// section: the one constructor the streamed and the in-memory run share,
/// so both feed the same filter the same samples in the same order.
pub fn estimator(s: &Scenario) -> Option<Estimator> {
    s.estimator()
        .map(|e| Estimator::new(e, s.sample_interval_s()))
}

/// Runs the estimator of `s` (if any) over `samples`: its output at each
/// sample and its summary. The streamed run pushes the same samples one by
/// one into the same [`estimator`] as the physics makes them.
pub fn run_estimator(
    s: &Scenario,
    samples: &[Sample],
) -> Option<(Vec<Option<Estimate>>, EstimateSummary)> {
    let mut e = estimator(s)?;
    let out = samples.iter().map(|x| e.push(x)).collect();
    Some((out, e.summary()))
}

/// The analysis of a run of `s`, before its first pass.
pub fn analyser(s: &Scenario) -> Analyser {
    let a = s.analysis();
    Analyser::new(s.vehicle().geometry, a.steady_after_s, a.k_alpha, a.k_beta)
}

/// The summary row of an analysed run of `s` that lasted `duration_s` (s).
pub fn summarise(s: &Scenario, a: &Analysis, duration_s: f64) -> Summary {
    Summary::new(
        s.name(),
        s.vehicle().geometry.name(),
        s.vehicle().rear_tyre.name(),
        a,
        duration_s,
    )
}

/// Simulates `s` and analyses the trace: the whole of a run but its files.
pub fn run_and_analyse(s: &Scenario) -> std::result::Result<Outcome, RunFailure> {
    analyse_trace(s, simulate(s).map_err(RunFailure::Diverged)?)
}

/// Analyses the trace of a run of `s` (the same [`Analyser`] as a streamed
/// run, both passes over the samples in memory: [`crate::analysis::analyse`])
/// and, if `s` has an `estimator` section, runs the estimator over it.
pub fn analyse_trace(s: &Scenario, trace: Trace) -> std::result::Result<Outcome, RunFailure> {
    let a = s.analysis();
    let analysis = crate::analysis::analyse(
        &s.vehicle().geometry,
        &trace.samples,
        a.steady_after_s,
        a.k_alpha,
        a.k_beta,
    )?;
    let duration = trace.samples.last().map_or(0.0, |x| x.t_s);
    let mut summary = summarise(s, &analysis, duration);
    let estimates = run_estimator(s, &trace.samples).map(|(each, sum)| {
        summary.estimate = Some(sum);
        each
    });
    Ok(Outcome {
        trace,
        analysis,
        summary,
        estimates,
    })
}

/// Writes the whole result folder of an in-memory run, `out_dir/<name>/`,
/// atomically, and returns it.
pub fn write_outcome(out_dir: &Path, s: &Scenario, o: &Outcome) -> Result<PathBuf> {
    let stage = StagedDir::new(out_dir, s.name())?;
    let path = stage.path("trace.csv");
    trace_csv::write(
        std::io::BufWriter::new(std::fs::File::create(&path).at(&path)?),
        &o.trace,
        Some(&o.analysis),
        o.estimates.as_deref(),
    )?;
    run_folder::write_summary_and_report(&stage, s, &o.trace, &o.analysis, &o.summary)?;
    stage.commit()
}

/// Samples kept for the plots of a streamed run: at most this many.
pub const PLOT_SAMPLES: usize = 5000;

/// A streamed run hands its samples to its analysis thread in batches of
/// this many (one hand-over a sample cost more than the thread saved)…
const SAMPLE_BATCH: usize = 64;

/// …and the physics may be this many batches ahead of the analysis.
const SAMPLE_QUEUE: usize = 16;

/// A streamed run of `s` into `out_dir/<name>/`, one pass over the physics.
/// Each sample feeds the steady statistics and the replay and ideal models
/// at once; its trace.csv row up to the percentage-model columns and the
/// few floats that model needs ([`PercentageInput`]) are spilled to files in
/// the staging folder. Once k is fitted the percentage model runs over the
/// spilled inputs and each row is completed into trace.csv. Memory does not
/// grow with the run's length; the plots use at most [`PLOT_SAMPLES`]
/// samples. On divergence the samples up to the fault are written to
/// `out_dir/<name>.partial-trace.csv` and the error says so.
///
/// `observer` is told the simulated time (in whole seconds of the run's
/// duration) and asked after each output sample whether to go on; when it
/// says no, the run fails with [`Error::Cancelled`] and leaves no result
/// folder.
pub fn run_to_folder(
    out_dir: &Path,
    s: &Scenario,
    observer: &dyn Observer,
) -> Result<(PathBuf, Summary)> {
    observer.start(s.duration_s().ceil() as u64, "s simulated");
    let stage = StagedDir::new(out_dir, s.name())?;
    let spill = Spill::create(&stage, s.estimator().is_some())?;
    let names = patch_names(s);
    let total = (s.steps() / s.output_stride() + 2) as usize;
    let thin = total.div_ceil(PLOT_SAMPLES).max(1);
    // The physics on this thread, each sample's analysis, estimate and
    // spill on a second one (the spill's text is most of a sample's cost
    // beside the physics): the same work in the same order, overlapped.
    // The consumer stops at its first error and drops the channel, which
    // stops the physics at its next sample; its error then comes first, as
    // when the physics stopped at it.
    let (physics, (first, spill, estimator, failure)) = std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<Sample>>(SAMPLE_QUEUE);
        let names = &names;
        let consumer = scope.spawn(move || {
            let mut first = analyser(s);
            let mut spill = spill;
            let mut estimator = estimator(s);
            let mut failure: Option<Error> = None;
            let mut index = 0usize;
            'batches: for batch in rx {
                for x in batch {
                    let step = first
                        .push(&x, index.is_multiple_of(thin))
                        .map_err(Error::from)
                        .and_then(|points| {
                            let est = estimator.as_mut().map(|e| e.push(&x));
                            spill.push(&x, names, &points, est.as_ref())
                        });
                    if let Err(e) = step {
                        failure = Some(e);
                        break 'batches;
                    }
                    index += 1;
                }
            }
            (first, spill, estimator, failure)
        });
        let mut cancelled = false;
        let mut batch = Vec::with_capacity(SAMPLE_BATCH);
        let mut open = true;
        let physics = simulate_while(s, |x| {
            let t = x.t_s;
            batch.push(x);
            if batch.len() == SAMPLE_BATCH {
                let full = std::mem::replace(&mut batch, Vec::with_capacity(SAMPLE_BATCH));
                if tx.send(full).is_err() {
                    open = false;
                    return false;
                }
            }
            observer.progress(t as u64, "");
            if observer.keep_going() {
                true
            } else {
                cancelled = true;
                false
            }
        });
        if open && !batch.is_empty() {
            // A consumer that has stopped has its error: nothing to lose.
            let _ = tx.send(batch);
        }
        drop(tx);
        let (first, spill, estimator, failure) =
            consumer.join().expect("the analysis thread does not panic");
        let failure = failure.or(cancelled.then_some(Error::Cancelled));
        (physics, (first, spill, estimator, failure))
    });
    if let Some(e) = failure {
        return Err(e);
    }
    if let Err(diverged) = physics {
        drop(stage);
        let path = write_partial_trace(out_dir, s)?;
        return Err(Error::from(diverged)
            .context(format!("samples up to the fault are in {}", path.display())));
    }
    let spilled = spill.close()?;
    let second = first.percentages();
    // trace.csv and the rest of the folder at once: the report needs only
    // the percentage model's analysis, which a pass over the spilled inputs
    // alone (64 bytes a sample, no text) gives; the trace's pass repeats
    // that model beside the rows' text. The trace's error comes first, as
    // when the two were written one after the other.
    let with_estimates = estimator.is_some();
    let for_trace = second.clone();
    let (trace, report) = rayon::join(
        || write_trace(&stage, &spilled, for_trace, with_estimates),
        || {
            let mut pass = second;
            spilled.inputs(|input| pass.push(input).map(drop).map_err(Error::from))?;
            let (analysis, kept) = pass.finish();
            let duration = kept.last().map_or(0.0, |x| x.t_s);
            let mut summary = summarise(s, &analysis, duration);
            summary.estimate = estimator.as_ref().map(Estimator::summary);
            let trace = Trace {
                samples: kept,
                patch_names: names,
            };
            run_folder::write_summary_and_report(&stage, s, &trace, &analysis, &summary)?;
            Ok::<_, Error>(summary)
        },
    );
    trace?;
    let summary = report?;
    spilled.remove()?;
    Ok((stage.commit()?, summary))
}

/// trace.csv of a streamed run: each spilled row completed with the
/// percentage model's cells (`second`, run again over the same inputs) and
/// the estimator's.
fn write_trace(
    stage: &StagedDir,
    spilled: &Spilled,
    mut second: PercentagePass,
    with_estimates: bool,
) -> Result<()> {
    let path = stage.path("trace.csv");
    let mut out = std::io::BufWriter::new(std::fs::File::create(&path).at(&path)?);
    let header = trace_csv::header_with(true, with_estimates);
    out.write_all(csv_line(&header).as_bytes()).at(&path)?;
    spilled.replay(|row, input, est| {
        let cells = match second.push(input)? {
            Some(p) => crate::format::row(trace_csv::MODEL_COLUMNS, &p),
            None => vec![String::new(); trace_csv::MODEL_COLUMNS.len()],
        };
        out.write_all(row).at(&path)?;
        for c in cells {
            out.write_all(b",").at(&path)?;
            out.write_all(c.as_bytes()).at(&path)?;
        }
        if let Some(est) = est {
            out.write_all(b",").at(&path)?;
            out.write_all(est).at(&path)?;
        }
        out.write_all(b"\n").at(&path)
    })?;
    out.flush().at(&path)
}

/// Where a streamed run keeps each sample until k is known: the trace.csv
/// row without its percentage-model cells (text), and the row's length
/// with the sample's [`PercentageInput`] (binary, 64 bytes a sample).
struct Spill {
    rows_path: PathBuf,
    inputs_path: PathBuf,
    rows: std::io::BufWriter<std::fs::File>,
    inputs: std::io::BufWriter<std::fs::File>,
    /// The estimator's cells of each row, one line a sample (only with an estimator).
    estimates: Option<(PathBuf, std::io::BufWriter<std::fs::File>)>,
    /// The last estimate spilled and its line: the filter holds its
    /// estimate between epochs, so most rows repeat it.
    last_estimate: Option<(Option<Estimate>, String)>,
}

impl Spill {
    fn create(stage: &StagedDir, with_estimates: bool) -> Result<Self> {
        let rows_path = stage.path(".rows.spill");
        let inputs_path = stage.path(".inputs.spill");
        let estimates = if with_estimates {
            let p = stage.path(".estimates.spill");
            let w = std::io::BufWriter::new(std::fs::File::create(&p).at(&p)?);
            Some((p, w))
        } else {
            None
        };
        Ok(Self {
            estimates,
            last_estimate: None,
            rows: std::io::BufWriter::new(std::fs::File::create(&rows_path).at(&rows_path)?),
            inputs: std::io::BufWriter::new(std::fs::File::create(&inputs_path).at(&inputs_path)?),
            rows_path,
            inputs_path,
        })
    }

    /// Spills sample `x` with the replay and ideal points.
    fn push(
        &mut self,
        x: &Sample,
        names: &[String],
        points: &MeasuredPoints,
        estimate: Option<&Option<Estimate>>,
    ) -> Result<()> {
        if let (Some((p, w)), Some(e)) = (self.estimates.as_mut(), estimate) {
            let cached = self.last_estimate.as_ref().filter(|(c, _)| c == e);
            if cached.is_none() {
                // Numbers and empty cells only: no quoting needed.
                let mut line = trace_csv::estimate_cells(e.as_ref()).join(",");
                line.push('\n');
                self.last_estimate = Some((*e, line));
            }
            let (_, line) = self.last_estimate.as_ref().expect("just set");
            w.write_all(line.as_bytes()).at(p)?;
        }
        let mut cells = trace_csv::row(x, names, None);
        for p in [points.replay, points.ideal] {
            cells.extend(crate::format::row(trace_csv::MODEL_COLUMNS, &p));
        }
        let line = csv_line(&cells);
        let row = line.strip_suffix('\n').unwrap_or(&line);
        self.rows.write_all(row.as_bytes()).at(&self.rows_path)?;
        let p = PercentageInput::of(x);
        let mut rec = [0u8; 64];
        rec[..8].copy_from_slice(&(row.len() as u64).to_le_bytes());
        for (i, v) in [
            p.t_s,
            p.v_mps,
            p.gamma_rad,
            p.gamma_rate_radps,
            p.x_m,
            p.y_m,
            p.theta_rad,
        ]
        .iter()
        .enumerate()
        {
            rec[8 + 8 * i..16 + 8 * i].copy_from_slice(&v.to_le_bytes());
        }
        self.inputs.write_all(&rec).at(&self.inputs_path)
    }

    /// Flushes the spill files, for reading back.
    fn close(self) -> Result<Spilled> {
        let flush = |w: std::io::BufWriter<std::fs::File>, p: &Path| {
            w.into_inner()
                .map(drop)
                .map_err(|e| Error::io(p, e.into_error()))
        };
        flush(self.rows, &self.rows_path)?;
        flush(self.inputs, &self.inputs_path)?;
        let estimates_path = match self.estimates {
            Some((p, w)) => {
                flush(w, &p)?;
                Some(p)
            }
            None => None,
        };
        Ok(Spilled {
            rows_path: self.rows_path,
            inputs_path: self.inputs_path,
            estimates_path,
        })
    }
}

/// A streamed run's spill files, complete: read back as often as needed,
/// then removed.
struct Spilled {
    rows_path: PathBuf,
    inputs_path: PathBuf,
    estimates_path: Option<PathBuf>,
}

impl Spilled {
    /// Each sample's [`PercentageInput`] and its row's length, in order.
    fn records(&self, mut each: impl FnMut(usize, &PercentageInput) -> Result<()>) -> Result<()> {
        let path = &self.inputs_path;
        let mut inputs_in = std::io::BufReader::new(std::fs::File::open(path).at(path)?);
        let mut rec = [0u8; 64];
        loop {
            match inputs_in.read_exact(&mut rec) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(()),
                Err(e) => return Err(Error::io(path, e)),
            }
            let f = |i: usize| {
                f64::from_le_bytes(rec[8 + 8 * i..16 + 8 * i].try_into().expect("8 bytes"))
            };
            let len = u64::from_le_bytes(rec[..8].try_into().expect("8 bytes")) as usize;
            let input = PercentageInput {
                t_s: f(0),
                v_mps: f(1),
                gamma_rad: f(2),
                gamma_rate_radps: f(3),
                x_m: f(4),
                y_m: f(5),
                theta_rad: f(6),
            };
            each(len, &input)?;
        }
    }

    /// The spilled inputs alone, in order.
    fn inputs(&self, mut each: impl FnMut(&PercentageInput) -> Result<()>) -> Result<()> {
        self.records(|_, input| each(input))
    }

    /// The spilled samples in order: each row's text, input and, with an
    /// estimator, its cells.
    fn replay(
        &self,
        mut each: impl FnMut(&[u8], &PercentageInput, Option<&[u8]>) -> Result<()>,
    ) -> Result<()> {
        let mut estimates_in = match &self.estimates_path {
            Some(p) => Some((p, std::io::BufReader::new(std::fs::File::open(p).at(p)?))),
            None => None,
        };
        let mut est_line = Vec::new();
        let rows_path = &self.rows_path;
        let mut rows_in = std::io::BufReader::new(std::fs::File::open(rows_path).at(rows_path)?);
        let mut row = Vec::new();
        self.records(|len, input| {
            row.resize(len, 0);
            rows_in.read_exact(&mut row).at(rows_path)?;
            let est = match estimates_in.as_mut() {
                Some((p, r)) => {
                    est_line.clear();
                    r.read_until(b'\n', &mut est_line).at(p)?;
                    Some(est_line.strip_suffix(b"\n").unwrap_or(&est_line))
                }
                None => None,
            };
            each(&row, input, est)
        })
    }

    /// Removes the spill files.
    fn remove(self) -> Result<()> {
        for p in [
            Some(self.rows_path),
            Some(self.inputs_path),
            self.estimates_path,
        ]
        .into_iter()
        .flatten()
        {
            std::fs::remove_file(&p).at(&p)?;
        }
        Ok(())
    }
}

/// Reruns a diverging `s` (deterministically) and writes its samples up to
/// the fault to `out_dir/<name>.partial-trace.csv`; returns that path.
fn write_partial_trace(out_dir: &Path, s: &Scenario) -> Result<PathBuf> {
    std::fs::create_dir_all(out_dir).at(out_dir)?;
    let path = out_dir.join(format!("{}.partial-trace.csv", s.name()));
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(
        std::fs::File::create(&path).at(&path)?,
    ));
    w.write_record(trace_csv::header(false))?;
    let names = patch_names(s);
    let mut io = Ok(());
    // The rerun diverges at the same step: its error is the one reported.
    let _ = simulate_while(s, |x| {
        io = w.write_record(trace_csv::row(&x, &names, None));
        io.is_ok()
    });
    io?;
    w.flush().at(&path)?;
    Ok(path)
}
