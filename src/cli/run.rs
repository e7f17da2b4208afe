//! `cosim run FILE [-o DIR]`: physics, analysis and the result folder.

use std::path::PathBuf;

use anyhow::Context;

use crate::report::run_report::{key_figures, write_run};
use crate::scenario;
use crate::simulate::{run_and_analyse, RunFailure};

/// Arguments of `cosim run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (RON).
    pub file: PathBuf,
    /// Output folder; the result goes to DIR/<scenario name>/.
    #[arg(short, long, default_value = "out")]
    pub out: PathBuf,
}

/// Runs one scenario and writes its folder.
pub fn run(args: Args) -> anyhow::Result<()> {
    let t0 = std::time::Instant::now();
    let s = scenario::load(&args.file)?;
    let outcome = match run_and_analyse(&s) {
        Ok(o) => o,
        Err(RunFailure::Diverged(partial)) => {
            std::fs::create_dir_all(&args.out)
                .with_context(|| format!("creating {}", args.out.display()))?;
            let path = args.out.join(format!("{}.partial-trace.csv", s.name));
            let file = std::fs::File::create(&path)
                .with_context(|| format!("writing {}", path.display()))?;
            crate::report::csvout::write_trace(
                std::io::BufWriter::new(file),
                &partial.trace,
                None,
            )?;
            return Err(anyhow::Error::new(partial.error)).with_context(|| {
                format!(
                    "{}: samples up to the fault are in {}",
                    args.file.display(),
                    path.display()
                )
            });
        }
        Err(e) => anyhow::bail!("{}: {e}", args.file.display()),
    };
    let sim_s = t0.elapsed().as_secs_f64();
    let dir = write_run(
        &args.out,
        &s,
        &outcome.trace,
        &outcome.analysis,
        &outcome.summary,
    )?;
    println!("{} → {}", s.name, dir.display());
    let figures = key_figures(&outcome.summary);
    let width = figures
        .iter()
        .map(|(k, _)| k.chars().count())
        .max()
        .unwrap_or(0);
    for (k, v) in figures {
        println!("  {k:<width$}  {v}");
    }
    println!(
        "  {:<width$}  {:.2} s (simulation and analysis {:.2} s, {:.0} steps/s)",
        "wall clock",
        t0.elapsed().as_secs_f64(),
        sim_s,
        s.steps() as f64 / sim_s
    );
    Ok(())
}
