//! `cosim sweep FILE [-o DIR] [-j N] [--shard I/N] [--traces]` and `cosim merge`.

use std::path::PathBuf;

use crate::sweep::{merge_shards, run_sweep, Plan, Shard, SweepOptions};

/// Arguments of `cosim sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Sweep file (RON).
    pub file: PathBuf,
    /// Output folder; rows go to DIR/<sweep name>/runs.csv.
    #[arg(short, long, default_value = "out")]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(short = 'j', long, default_value_t = 0)]
    pub jobs: usize,
    /// Run only shard I of N (1-based): the runs whose index mod N is I − 1.
    #[arg(long)]
    pub shard: Option<Shard>,
    /// Also write every run's folder (trace.csv, report) under DIR/<sweep>/runs/.
    #[arg(long)]
    pub traces: bool,
    /// No progress bar (it is drawn only on a terminal anyway).
    #[arg(short, long)]
    pub quiet: bool,
}

/// Runs `cosim sweep`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let plan = Plan::load(&args.file)?;
    let opts = SweepOptions {
        out: args.out,
        threads: args.jobs,
        shard: args.shard,
        traces: args.traces,
        progress: super::progress::wanted(args.quiet),
    };
    let (path, stats) = run_sweep(&plan, &opts)?;
    println!(
        "{}: {} runs ({} failed) → {}; {} vehicle-steps in {:.2} s = {:.0} vehicle-steps/s",
        plan.name,
        stats.runs,
        stats.failed,
        path.display(),
        stats.vehicle_steps,
        stats.seconds,
        stats.vehicle_steps as f64 / stats.seconds.max(1e-9)
    );
    Ok(())
}

/// Arguments of `cosim merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Shard files (runs.shard-I-of-N.csv).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// The merged runs.csv.
    #[arg(short, long)]
    pub out: PathBuf,
}

/// Runs `cosim merge`.
pub fn merge(args: MergeArgs) -> anyhow::Result<()> {
    let n = merge_shards(&args.files, &args.out)?;
    println!("{n} runs → {}", args.out.display());
    Ok(())
}
