//! One run of a scenario, from the physics to its analysis: in memory
//! ([`run_and_analyse`]), or streamed to its result folder ([`run_to_folder`]).

use std::path::{Path, PathBuf};

use super::simulate::{patch_names, simulate, simulate_each, PartialRun};
use crate::analysis::{Analyser, Analysis, AnalysisError, ModelPass, Summary};
use crate::error::IoContext;
use crate::report::output::StagedDir;
use crate::report::{run_folder, trace_csv};
use crate::scenario::Scenario;
use crate::trace::Trace;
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
    /// Its summary row.
    pub summary: Summary,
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
/// run, both passes over the samples in memory: [`crate::analysis::analyse`]).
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
    let summary = summarise(s, &analysis, duration);
    Ok(Outcome {
        trace,
        analysis,
        summary,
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
    )?;
    run_folder::write_summary_and_report(&stage, s, &o.trace, &o.analysis, &o.summary)?;
    stage.commit()
}

/// Samples kept for the plots of a streamed run: at most this many.
pub const PLOT_SAMPLES: usize = 5000;

/// A streamed run of `s` into `out_dir/<name>/`: two deterministic passes
/// over the physics, the first for the steady-part statistics and the fitted
/// percentages, the second writing trace.csv row by row with all three
/// models, so that the memory does not grow with the run's length. The plots
/// use at most [`PLOT_SAMPLES`] samples. On divergence the samples up to the
/// fault are written to `out_dir/<name>.partial-trace.csv` and the error says so.
pub fn run_to_folder(out_dir: &Path, s: &Scenario) -> Result<(PathBuf, Summary)> {
    let mut first = analyser(s);
    if let Err(diverged) = simulate_each(s, |x| first.observe(&x)) {
        let path = write_partial_trace(out_dir, s)?;
        return Err(Error::from(diverged)
            .context(format!("samples up to the fault are in {}", path.display())));
    }
    let stage = StagedDir::new(out_dir, s.name())?;
    let path = stage.path("trace.csv");
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(
        std::fs::File::create(&path).at(&path)?,
    ));
    w.write_record(trace_csv::header(true))?;
    let names = patch_names(s);
    let total = (s.steps() / s.output_stride() + 2) as usize;
    let thin = total.div_ceil(PLOT_SAMPLES).max(1);
    let mut second: ModelPass = first.models();
    let mut failure: Option<Error> = None;
    let mut index = 0usize;
    simulate_each(s, |x| {
        if failure.is_some() {
            return;
        }
        match second.push(&x, index.is_multiple_of(thin)) {
            Ok(points) => {
                if let Err(e) = w.write_record(trace_csv::row(&x, &names, Some(&points))) {
                    failure = Some(e.into());
                }
            }
            Err(e) => failure = Some(e.into()),
        }
        index += 1;
    })
    .map_err(|e| Error::from(e).context("the second pass diverged where the first did not"))?;
    if let Some(e) = failure {
        return Err(e);
    }
    w.flush().at(&path)?;
    drop(w);
    let (analysis, kept) = second.finish();
    let duration = kept.last().map_or(0.0, |x| x.t_s);
    let summary = summarise(s, &analysis, duration);
    let trace = Trace {
        samples: kept,
        patch_names: names,
    };
    run_folder::write_summary_and_report(&stage, s, &trace, &analysis, &summary)?;
    Ok((stage.commit()?, summary))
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
    let _ = simulate_each(s, |x| {
        if io.is_ok() {
            io = w.write_record(trace_csv::row(&x, &names, None));
        }
    });
    io?;
    w.flush().at(&path)?;
    Ok(path)
}
