//! `cosim run FILE [-o DIR]`: physics, analysis and the result folder.

use std::path::PathBuf;

use anyhow::Context;

use crate::analysis::analyse;
use crate::report::run_report::{key_figures, write_run};
use crate::report::summary::Summary;
use crate::scenario;
use crate::simulate::simulate;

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
    let trace = match simulate(&s) {
        Ok(t) => t,
        Err(partial) => {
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
    };
    let sim_s = t0.elapsed().as_secs_f64();
    let analysis = analyse(
        &s.vehicle.geometry,
        &trace.samples,
        s.steady_after_s(),
        s.analysis.k_alpha,
        s.analysis.k_beta,
    )
    .map_err(|(i, e)| anyhow::anyhow!("analysis failed at sample {i}: {e}"))?;
    let duration = trace.samples.last().map_or(0.0, |x| x.t_s);
    let summary = Summary::new(&s, &analysis, duration);
    let dir = write_run(&args.out, &s, &trace, &analysis, &summary)?;
    println!("{} → {}", s.name, dir.display());
    let figures = key_figures(&summary);
    let width = figures
        .iter()
        .map(|(k, _)| k.chars().count())
        .max()
        .unwrap_or(0);
    for (k, v) in figures {
        println!("  {k:<width$}  {v}");
    }
    println!(
        "  {:<width$}  {:.2} s ({:.0} steps/s of physics)",
        "wall clock",
        t0.elapsed().as_secs_f64(),
        s.steps() as f64 / sim_s
    );
    Ok(())
}
