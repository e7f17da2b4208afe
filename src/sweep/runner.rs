//! Running a sweep: rayon over runs in fixed-size chunks, rows streamed to
//! runs.csv in index order, so memory stays flat and the bytes do not depend
//! on the number of threads.

use std::io::{BufRead, BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use rayon::prelude::*;

use super::plan::{Plan, RunSpec};
use crate::report::run_report::write_run;
use crate::report::summary::Summary;
use crate::scenario::parse;
use crate::simulate::{run_and_analyse, RunFailure};

/// One shard of a sweep: the runs whose index ≡ `index − 1` (mod `count`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based shard number.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("--shard {s:?}: expected I/N, e.g. 2/8"))?;
        let (index, count): (usize, usize) = (
            i.trim()
                .parse()
                .map_err(|_| format!("--shard {s:?}: I is not a number"))?,
            n.trim()
                .parse()
                .map_err(|_| format!("--shard {s:?}: N is not a number"))?,
        );
        if count == 0 || index == 0 || index > count {
            return Err(format!("--shard {s:?}: need 1 <= I <= N"));
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    fn contains(&self, run: usize) -> bool {
        run % self.count == self.index - 1
    }
}

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// Output folder; results go to `out/<sweep name>/`.
    pub out: PathBuf,
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Only this shard.
    pub shard: Option<Shard>,
    /// Also write each run's folder (trace, report) under `runs/`.
    pub traces: bool,
    /// Show a progress bar.
    pub progress: bool,
}

/// What a sweep did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepStats {
    /// Runs executed.
    pub runs: usize,
    /// Runs that failed (invalid combination, divergence).
    pub failed: usize,
    /// Vehicle steps simulated.
    pub vehicle_steps: u64,
    /// Wall-clock time (s).
    pub seconds: f64,
}

/// Header of runs.csv.
pub fn header(plan: &Plan) -> Vec<String> {
    let mut h = vec!["run".to_string()];
    h.extend(plan.axis_names.iter().cloned());
    h.push("status".into());
    h.extend(Summary::HEADER.iter().map(|s| s.to_string()));
    h
}

fn csv_line(cells: &[String]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(cells)?;
    Ok(String::from_utf8(
        w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?,
    )?)
}

/// Executes one run; returns its runs.csv line and its step count.
fn execute(
    plan: &Plan,
    run: &RunSpec,
    opts: &SweepOptions,
    runs_dir: &Path,
) -> Result<(String, u64, bool)> {
    let mut cells = vec![run.index.to_string()];
    cells.extend(run.labels.iter().cloned());
    let blank = |status: String, mut cells: Vec<String>| {
        cells.push(status.replace(['\n', '\r'], " "));
        cells.extend(std::iter::repeat_n(String::new(), Summary::HEADER.len()));
        cells
    };
    let text = match plan.scenario_text(run) {
        Ok(t) => t,
        Err(m) => return Ok((csv_line(&blank(format!("invalid: {m}"), cells))?, 0, false)),
    };
    let scenario = match parse(&text) {
        Ok(s) => s,
        Err((l, c, m)) => {
            return Ok((
                csv_line(&blank(format!("invalid: {l}:{c}: {m}"), cells))?,
                0,
                false,
            ))
        }
    };
    let steps = scenario.steps();
    match run_and_analyse(&scenario) {
        Ok(o) => {
            if opts.traces {
                write_run(runs_dir, &scenario, &o.trace, &o.analysis, &o.summary)?;
            }
            cells.push("ok".into());
            cells.extend(o.summary.row());
            Ok((csv_line(&cells)?, steps, true))
        }
        Err(e) => {
            let what = match e {
                RunFailure::Diverged(_) => "diverged",
                RunFailure::Analysis(_) => "analysis failed",
            };
            Ok((
                csv_line(&blank(format!("{what}: {e}"), cells))?,
                steps,
                false,
            ))
        }
    }
}

/// File a sweep (or one shard of it) writes its rows to.
pub fn rows_path(plan: &Plan, opts: &SweepOptions) -> PathBuf {
    let dir = opts.out.join(&plan.name);
    match opts.shard {
        None => dir.join("runs.csv"),
        Some(s) => dir.join(format!("runs.shard-{}-of-{}.csv", s.index, s.count)),
    }
}

/// Runs the sweep (or its shard) and writes its rows atomically.
pub fn run_sweep(plan: &Plan, opts: &SweepOptions) -> Result<(PathBuf, SweepStats)> {
    let t0 = std::time::Instant::now();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()?;
    let dir = opts.out.join(&plan.name);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let runs_dir = dir.join("runs");
    let target = rows_path(plan, opts);
    let tmp = target.with_extension(format!("csv.partial-{}", std::process::id()));
    let mut out = BufWriter::new(
        std::fs::File::create(&tmp).with_context(|| format!("writing {}", tmp.display()))?,
    );
    out.write_all(csv_line(&header(plan))?.as_bytes())?;

    let mine: Vec<&RunSpec> = plan
        .runs
        .iter()
        .filter(|r| opts.shard.is_none_or(|s| s.contains(r.index)))
        .collect();
    let bar = if opts.progress {
        let b = indicatif::ProgressBar::new(mine.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} runs  {per_sec}  ETA {eta}",
            )
            .expect("static template"),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let chunk = (pool.current_num_threads() * 4).max(1);
    let mut stats = SweepStats {
        runs: 0,
        failed: 0,
        vehicle_steps: 0,
        seconds: 0.0,
    };
    for part in mine.chunks(chunk) {
        let results: Vec<Result<(String, u64, bool)>> = pool.install(|| {
            part.par_iter()
                .map(|r| execute(plan, r, opts, &runs_dir))
                .collect()
        });
        for r in results {
            let (line, steps, ok) = r?;
            out.write_all(line.as_bytes())?;
            stats.runs += 1;
            stats.failed += usize::from(!ok);
            stats.vehicle_steps += steps;
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    out.flush()?;
    drop(out);
    std::fs::rename(&tmp, &target)
        .with_context(|| format!("renaming into {}", target.display()))?;
    stats.seconds = t0.elapsed().as_secs_f64();
    Ok((target, stats))
}

/// Joins shard files into one runs.csv, rows in run order, byte-identical to
/// the unsharded run. Errors if the headers differ or a run is missing or
/// repeated.
pub fn merge_shards(files: &[PathBuf], out: &Path) -> Result<usize> {
    let mut header: Option<String> = None;
    let mut rows: Vec<(usize, String)> = Vec::new();
    for f in files {
        let file = std::fs::File::open(f).with_context(|| format!("reading {}", f.display()))?;
        let mut r = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(std::io::BufReader::new(file));
        let mut records = r.records();
        let first = match records.next() {
            Some(h) => csv_line(&h?.iter().map(str::to_string).collect::<Vec<_>>())?,
            None => bail!("{}: empty file", f.display()),
        };
        match &header {
            None => header = Some(first),
            Some(h) if *h != first => {
                bail!("{}: header differs from the first shard's", f.display())
            }
            _ => {}
        }
        for rec in records {
            let rec = rec?;
            let idx: usize = rec
                .get(0)
                .unwrap_or("")
                .parse()
                .with_context(|| format!("{}: bad run index", f.display()))?;
            rows.push((
                idx,
                csv_line(&rec.iter().map(str::to_string).collect::<Vec<_>>())?,
            ));
        }
    }
    rows.sort_by_key(|r| r.0);
    for (i, (idx, _)) in rows.iter().enumerate() {
        if *idx != i {
            bail!(
                "run {i} is {} in the shard files",
                if *idx > i { "missing" } else { "repeated" }
            );
        }
    }
    let mut text = header.unwrap_or_default();
    for (_, line) in &rows {
        text.push_str(line);
    }
    crate::report::output::write_file_atomic(out, text.as_bytes())?;
    Ok(rows.len())
}

/// Reads the run indices of a runs.csv (for tests and checks).
pub fn run_indices(path: &Path) -> Result<Vec<usize>> {
    let f = std::io::BufReader::new(std::fs::File::open(path)?);
    f.lines()
        .skip(1)
        .map(|l| Ok(l?.split(',').next().unwrap_or("").parse()?))
        .collect()
}
