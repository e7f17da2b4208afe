//! The folder `cosim run` writes: trace.csv, summary.csv, report.md and its plots.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use super::csvout::{trace_header, trace_row, write_trace};
use super::output::StagedDir;
use super::plot::{Area, Chart, Series};
use super::summary::Summary;
use crate::analysis::{Analysis, ModelPoints, ModelTracker, PathCollector, SteadyAccumulator};
use crate::physics::terrain::{PatchShape, PatchSpec};
use crate::physics::Sample;
use crate::scenario::Scenario;
use crate::simulate::{patch_names, simulate_each, Trace};

/// World outline of a patch (m), circles as 72-gons.
pub fn patch_outline(p: &PatchSpec) -> Vec<(f64, f64)> {
    let local: Vec<(f64, f64)> = match &p.shape {
        PatchShape::Rectangle { width_m, height_m } => {
            let (w, h) = (width_m / 2.0, height_m / 2.0);
            vec![(-w, -h), (w, -h), (w, h), (-w, h)]
        }
        PatchShape::Circle { radius_m } => (0..72)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 72.0;
                (radius_m * a.cos(), radius_m * a.sin())
            })
            .collect(),
        PatchShape::Polygon { points } => points.clone(),
    };
    let (s, c) = p.angle_deg.to_radians().sin_cos();
    local
        .into_iter()
        .map(|(x, y)| (p.x_m + c * x - s * y, p.y_m + s * x + c * y))
        .collect()
}

/// The terrain patches as chart areas, darker for lower μ.
pub fn terrain_areas(s: &Scenario) -> Vec<Area> {
    s.terrain
        .patches
        .iter()
        .map(|p| Area {
            name: format!("{} (μ = {})", p.name, p.mu),
            outline: patch_outline(p),
            shade: 0.35 + 0.6 * (p.mu / 1.0).min(1.0),
        })
        .collect()
}

fn deg(x: f64) -> f64 {
    x.to_degrees()
}

/// Writes the whole result folder `out_dir/<name>/` atomically and returns it.
pub fn write_run(
    out_dir: &Path,
    s: &Scenario,
    trace: &Trace,
    a: &Analysis,
    summary: &Summary,
) -> Result<PathBuf> {
    let stage = StagedDir::new(out_dir, &s.name)?;
    write_trace(
        std::io::BufWriter::new(std::fs::File::create(stage.path("trace.csv"))?),
        trace,
        Some(a),
    )?;
    write_summary_and_report(&stage, s, trace, a, summary)?;
    stage.commit()
}

/// Samples kept for the plots of a streamed run: at most this many.
pub const PLOT_SAMPLES: usize = 5000;

/// A streamed run of `s`: two deterministic passes over the physics, the
/// first for the steady-part statistics and the fitted percentages, the
/// second writing trace.csv row by row with all three models, so that the
/// memory does not grow with the run's length. The plots use at most
/// [`PLOT_SAMPLES`] samples. On divergence the samples up to the fault are
/// written to `out_dir/<name>.partial-trace.csv`.
pub fn run_streamed(out_dir: &Path, s: &Scenario) -> Result<(PathBuf, Summary)> {
    let geometry = s.vehicle.geometry;
    let mut acc = SteadyAccumulator::new(s.steady_after_s());
    if let Err(diverged) = simulate_each(s, |x| acc.push(&x)) {
        std::fs::create_dir_all(out_dir)
            .with_context(|| format!("creating {}", out_dir.display()))?;
        let path = out_dir.join(format!("{}.partial-trace.csv", s.name));
        let mut w = csv::Writer::from_writer(std::io::BufWriter::new(
            std::fs::File::create(&path).with_context(|| format!("writing {}", path.display()))?,
        ));
        w.write_record(trace_header(false))?;
        let names = patch_names(s);
        let mut io = Ok(());
        let _ = simulate_each(s, |x| {
            if io.is_ok() {
                io = w.write_record(trace_row(&x, &names, None));
            }
        });
        io?;
        w.flush()?;
        return Err(anyhow::Error::new(diverged)
            .context(format!("samples up to the fault are in {}", path.display())));
    }
    let k = acc.percentages(s.analysis.k_alpha, s.analysis.k_beta);
    let steady = acc.finish(&geometry, k);

    let stage = StagedDir::new(out_dir, &s.name)?;
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(std::fs::File::create(
        stage.path("trace.csv"),
    )?));
    w.write_record(trace_header(true))?;
    let names = patch_names(s);
    let total = (s.steps() / s.output_stride() as u64 + 2) as usize;
    let thin = total.div_ceil(PLOT_SAMPLES).max(1);
    let mut tracker: Option<ModelTracker> = None;
    let mut kept = Vec::new();
    let mut paths = PathCollector::default();
    let mut last: Option<(Sample, ModelPoints)> = None;
    let mut failure: Option<anyhow::Error> = None;
    let mut index = 0usize;
    simulate_each(s, |x| {
        if failure.is_some() {
            return;
        }
        let t = tracker.get_or_insert_with(|| ModelTracker::new(geometry, &x, k));
        match t.push(&x) {
            Ok(points) => {
                if let Err(e) = w.write_record(trace_row(&x, &names, Some(&points))) {
                    failure = Some(e.into());
                }
                if index.is_multiple_of(thin) {
                    kept.push(x);
                    paths.keep(&points);
                    last = None;
                } else {
                    last = Some((x, points));
                }
            }
            Err((i, e)) => failure = Some(anyhow::anyhow!("analysis failed at sample {i}: {e}")),
        }
        index += 1;
    })
    .map_err(|e| anyhow::anyhow!("the second pass diverged where the first did not: {e}"))?;
    if let Some(e) = failure {
        return Err(e);
    }
    // The last sample is always kept: the final errors are read from it.
    if let Some((x, points)) = last {
        kept.push(x);
        paths.keep(&points);
    }
    w.flush()?;
    drop(w);
    let tracker = tracker.ok_or_else(|| anyhow::anyhow!("the run produced no samples"))?;
    let analysis = paths.finish(&tracker, k, steady);
    let duration = kept.last().map_or(0.0, |x| x.t_s);
    let summary = Summary::new(s, &analysis, duration);
    let trace = Trace {
        samples: kept,
        patch_names: names,
    };
    write_summary_and_report(&stage, s, &trace, &analysis, &summary)?;
    Ok((stage.commit()?, summary))
}

/// summary.csv, the plots and report.md of a run into `stage`.
fn write_summary_and_report(
    stage: &StagedDir,
    s: &Scenario,
    trace: &Trace,
    a: &Analysis,
    summary: &Summary,
) -> Result<()> {
    let mut w = csv::Writer::from_path(stage.path("summary.csv"))?;
    w.write_record(Summary::HEADER)?;
    w.write_record(summary.row())?;
    w.flush()?;

    let samples = &trace.samples;
    let t: Vec<f64> = samples.iter().map(|x| x.t_s).collect();
    let xy = |poses: &[crate::kinematics::Pose]| {
        poses.iter().map(|p| (p.x_m, p.y_m)).collect::<Vec<_>>()
    };
    let mut paths = vec![
        Series::new(
            "physics (rapier)",
            samples.iter().map(|x| (x.kin.x_m, x.kin.y_m)).collect(),
        ),
        Series::new(
            "replay, eq. (1)/(3)/(5) with measured slip",
            xy(&a.replay.poses),
        )
        .dashed(),
        Series::new("ideal dead reckoning, eq. (2)/(4)/(6)", xy(&a.ideal.poses)),
    ];
    if let Some(p) = &a.percentage {
        paths.push(Series::new(
            "percentage model α = kα γ, β = kβ γ",
            xy(&p.poses),
        ));
    }
    let charts = [
        (
            "paths.svg",
            Chart {
                title: format!("{}: rear-axle paths over the terrain", s.name),
                x_label: "x (m)".into(),
                y_label: "y (m)".into(),
                series: paths,
                areas: terrain_areas(s),
                equal_aspect: true,
                ..Default::default()
            },
        ),
        (
            "slip.svg",
            Chart {
                title: "slip angles and the μ under each axle".into(),
                x_label: "t (s)".into(),
                y_label: "angle (deg) / μ × 10".into(),
                series: vec![
                    Series::new(
                        "α (deg)",
                        samples
                            .iter()
                            .map(|x| (x.t_s, deg(x.kin.alpha_rad)))
                            .collect(),
                    ),
                    Series::new(
                        "β (deg)",
                        samples
                            .iter()
                            .map(|x| (x.t_s, deg(x.kin.beta_rad)))
                            .collect(),
                    ),
                    Series::new(
                        "μ rear × 10",
                        samples
                            .iter()
                            .map(|x| (x.t_s, 5.0 * (x.wheels[2].mu + x.wheels[3].mu)))
                            .collect(),
                    )
                    .dashed(),
                    Series::new(
                        "μ front × 10",
                        samples
                            .iter()
                            .map(|x| (x.t_s, 5.0 * (x.wheels[0].mu + x.wheels[1].mu)))
                            .collect(),
                    )
                    .dashed(),
                ],
                ..Default::default()
            },
        ),
        (
            "errors.svg",
            Chart {
                title: "position error against the physics path (cf. paper Fig. 9, 13)".into(),
                x_label: "t (s)".into(),
                y_label: "error (m)".into(),
                series: [
                    Some(("replay", &a.replay)),
                    Some(("ideal dead reckoning", &a.ideal)),
                    a.percentage.as_ref().map(|p| ("percentage model", p)),
                ]
                .into_iter()
                .flatten()
                .map(|(n, m)| {
                    Series::new(
                        n,
                        t.iter().copied().zip(m.error_m.iter().copied()).collect(),
                    )
                })
                .collect(),
                ..Default::default()
            },
        ),
        (
            "k.svg",
            Chart {
                title: "slip percentages k = slip / γ over time".into(),
                x_label: "t (s)".into(),
                y_label: "k (fraction of γ)".into(),
                series: vec![
                    Series::new(
                        "kα = α/γ",
                        samples
                            .iter()
                            .filter(|x| x.kin.gamma_rad.abs() > 0.01f64.to_radians())
                            .map(|x| (x.t_s, x.kin.alpha_rad / x.kin.gamma_rad))
                            .collect(),
                    ),
                    Series::new(
                        "kβ = β/γ",
                        samples
                            .iter()
                            .filter(|x| x.kin.gamma_rad.abs() > 0.01f64.to_radians())
                            .map(|x| (x.t_s, x.kin.beta_rad / x.kin.gamma_rad))
                            .collect(),
                    ),
                ],
                ..Default::default()
            },
        ),
    ];
    for (file, chart) in &charts {
        std::fs::write(stage.path(file), chart.to_svg()?)?;
    }
    std::fs::write(stage.path("report.md"), markdown(s, a, summary))?;
    Ok(())
}

fn cell(x: Option<f64>, digits: usize) -> String {
    x.filter(|v| v.is_finite())
        .map_or("—".into(), |v| format!("{v:.digits$}"))
}

/// The key figures as a plain-text table (for the terminal and report.md).
pub fn key_figures(s: &Summary) -> Vec<(String, String)> {
    vec![
        (
            "geometry / tyre".into(),
            format!("{} / {}", s.geometry, s.tyre),
        ),
        (
            "distance travelled".into(),
            format!("{:.2} m in {:.2} s", s.distance_m, s.duration_s),
        ),
        (
            "steady γ, V, a_y".into(),
            format!(
                "{:.3}°, {:.3} m/s, {:.3} m/s²",
                s.steering_deg, s.v_mean_mps, s.lat_accel_mean_mps2
            ),
        ),
        (
            "steady α, β".into(),
            format!("{:.4}°, {:.4}°", s.alpha_mean_deg, s.beta_mean_deg),
        ),
        (
            "kα, kβ".into(),
            format!(
                "{}, {} ({})",
                cell(s.k_alpha, 4),
                cell(s.k_beta, 4),
                match s.k_fitted {
                    Some(true) => "fitted",
                    Some(false) => "given",
                    None => "n/a",
                }
            ),
        ),
        (
            "R ideal, R measured".into(),
            format!(
                "{} m, {} m",
                cell(s.radius_ideal_m, 4),
                cell(s.radius_measured_m, 4)
            ),
        ),
        (
            "PER measured / predicted / percentage".into(),
            format!(
                "{} / {} / {}",
                cell(s.per_measured, 5),
                cell(s.per_predicted, 5),
                cell(s.per_percentage, 5)
            ),
        ),
        (
            "final error: replay / ideal / percentage".into(),
            format!(
                "{:.4} m / {:.4} m / {} m",
                s.replay_final_error_m,
                s.ideal_final_error_m,
                cell(s.percentage_final_error_m, 4)
            ),
        ),
        (
            "replay error / distance".into(),
            format!("{:.2e}", s.replay_final_error_m / s.distance_m.max(1e-12)),
        ),
    ]
}

fn markdown(s: &Scenario, a: &Analysis, summary: &Summary) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# {} — co-simulation report\n", s.name);
    let _ = writeln!(
        md,
        "The measured slip angles α (rear) and β (front) of a rapier2d run of the {} vehicle, fed through the paper's kinematic model (eq. (1), (3), (5)), against the physics path. Steady part: t ≥ {} s ({} samples).\n",
        s.vehicle.geometry.name(),
        s.steady_after_s(),
        a.steady.samples
    );
    let _ = writeln!(md, "| figure | value |\n|---|---|");
    for (k, v) in key_figures(summary) {
        let _ = writeln!(md, "| {k} | {v} |");
    }
    let _ = writeln!(
        md,
        "\n**Replay.** Eq. (1)/(3)/(5) with the measured α, β are exact rigid-body kinematics, so the replay must follow the physics path up to integration error: its final error is {:.2e} of the distance travelled (maximum {:.4} m).\n",
        summary.replay_final_error_m / summary.distance_m.max(1e-12),
        summary.replay_max_error_m
    );
    let _ = writeln!(md, "## Paths\n\n![paths](paths.svg)\n");
    let _ = writeln!(md, "## Slip angles and friction\n\n![slip](slip.svg)\n");
    let _ = writeln!(md, "## Position errors\n\n![errors](errors.svg)\n");
    let _ = writeln!(md, "## Slip percentages\n\n![k](k.svg)\n");
    let _ = writeln!(md, "Data: `trace.csv` (one row per sample), `summary.csv`.");
    md
}
