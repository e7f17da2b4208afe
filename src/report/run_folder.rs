//! The folder `cosim run` writes, beside its trace.csv: summary.csv,
//! report.md and its plots, from the values the pipeline hands over.

use std::fmt::Write as _;

use super::output::StagedDir;
use super::plot::{Area, Chart, Series};
use crate::analysis::{Analysis, Summary};
use crate::error::IoContext;
use crate::format::fixed_opt;
use crate::scenario::Scenario;
use crate::trace::{Sample, Trace};
use crate::Result;

/// The terrain patches as chart areas, darker for lower μ.
pub fn terrain_areas(s: &Scenario) -> Vec<Area> {
    s.terrain()
        .patches
        .iter()
        .map(|p| Area {
            name: format!("{} (μ = {})", p.name, p.mu),
            outline: p.outline(),
            shade: 0.35 + 0.6 * (p.mu / 1.0).min(1.0),
        })
        .collect()
}

fn deg(x: f64) -> f64 {
    x.to_degrees()
}

/// What a report says about where its trace came from.
#[derive(Debug, Clone)]
pub struct ReportHead {
    /// Title and the paths plot's name (the scenario or the log).
    pub name: String,
    /// The paragraph under the title.
    pub intro: String,
    /// Terrain areas drawn under the paths.
    pub areas: Vec<Area>,
    /// Legend of the trace's own path ("physics (rapier)", "measured (log)").
    pub truth_label: String,
    /// Whether the slip plot shows the μ under each axle.
    pub with_mu: bool,
    /// The closing line naming the data files.
    pub data_note: String,
}

/// summary.csv, the plots and report.md of a run into `stage`.
pub fn write_summary_and_report(
    stage: &StagedDir,
    s: &Scenario,
    trace: &Trace,
    a: &Analysis,
    summary: &Summary,
) -> Result<()> {
    let path = stage.path("summary.csv");
    let mut w = csv::Writer::from_path(&path)?;
    w.write_record(super::summary::header_of(summary))?;
    w.write_record(super::summary::row_of(summary))?;
    w.flush().at(&path)?;
    let head = ReportHead {
        name: s.name().to_string(),
        intro: [
            format!(
                "The measured slip angles α (rear) and β (front) of a rapier2d run of the {} vehicle, fed through the paper's kinematic model (eq. (1), (3), (5)), against the physics path.",
                s.vehicle().geometry.name()
            ),
            format!(
                "Steady part: t ≥ {} s ({} samples).",
                a.steady_after_s, a.steady.samples
            ),
        ]
        .join(" "),
        areas: terrain_areas(s),
        truth_label: "physics (rapier)".into(),
        with_mu: true,
        data_note: "Data: `trace.csv` (one row per sample), `summary.csv`.".into(),
    };
    write_plots_and_report(stage, &head, trace, a, summary)
}

/// The plots and report.md of an analysed trace into `stage`.
pub fn write_plots_and_report(
    stage: &StagedDir,
    head: &ReportHead,
    trace: &Trace,
    a: &Analysis,
    summary: &Summary,
) -> Result<()> {
    let samples = &trace.samples;
    let charts = [
        ("paths.svg", paths_chart(head, samples, a)),
        ("slip.svg", slip_chart(head, samples)),
        ("errors.svg", errors_chart(samples, a)),
        ("k.svg", k_chart(samples)),
    ];
    // The charts drawn in parallel, written in order.
    let svgs: Vec<String> = {
        use rayon::prelude::*;
        charts
            .par_iter()
            .map(|(_, chart)| chart.to_svg())
            .collect::<Result<_>>()?
    };
    for ((file, _), svg) in charts.iter().zip(svgs) {
        let path = stage.path(file);
        std::fs::write(&path, svg).at(&path)?;
    }
    let path = stage.path("report.md");
    std::fs::write(&path, markdown(head, summary)).at(&path)?;
    Ok(())
}

/// The rear-axle paths over the terrain: the trace's own, the replay, ideal
/// dead reckoning and (when fitted) the percentage model.
fn paths_chart(head: &ReportHead, samples: &[Sample], a: &Analysis) -> Chart {
    let xy = |poses: &[crate::kinematics::Pose]| {
        poses.iter().map(|p| (p.x_m, p.y_m)).collect::<Vec<_>>()
    };
    let mut paths = vec![
        Series::new(
            head.truth_label.as_str(),
            samples.iter().map(|x| (x.kin.x_m, x.kin.y_m)).collect(),
        ),
        Series::new(
            "replay, eq. (1)/(3)/(5) with measured slip",
            xy(&a.paths.replay.poses),
        )
        .dashed(),
        Series::new(
            "ideal dead reckoning, eq. (2)/(4)/(6)",
            xy(&a.paths.ideal.poses),
        ),
    ];
    if let Some(p) = &a.paths.percentage {
        paths.push(Series::new(
            "percentage model α = kα γ, β = kβ γ",
            xy(&p.poses),
        ));
    }
    Chart {
        title: format!("{}: rear-axle paths over the terrain", head.name),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        series: paths,
        areas: head.areas.clone(),
        equal_aspect: true,
        ..Default::default()
    }
}

/// α and β over time, and the μ under each axle when `head` asks for it.
fn slip_chart(head: &ReportHead, samples: &[Sample]) -> Chart {
    Chart {
        title: "slip angles and the μ under each axle".into(),
        x_label: "t (s)".into(),
        y_label: "angle (deg) / μ × 10".into(),
        series: [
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
        ]
        .into_iter()
        .enumerate()
        .filter(|(i, _)| *i < 2 || head.with_mu)
        .map(|(_, x)| x)
        .collect(),
        ..Default::default()
    }
}

/// Each model's position error against the trace's path over time.
fn errors_chart(samples: &[Sample], a: &Analysis) -> Chart {
    let t: Vec<f64> = samples.iter().map(|x| x.t_s).collect();
    Chart {
        title: "position error against the physics path (cf. paper Fig. 9, 13)".into(),
        x_label: "t (s)".into(),
        y_label: "error (m)".into(),
        series: [
            Some(("replay", &a.paths.replay)),
            Some(("ideal dead reckoning", &a.paths.ideal)),
            a.paths.percentage.as_ref().map(|p| ("percentage model", p)),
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
    }
}

/// The slip percentages α/γ and β/γ over time (where |γ| > 0.01°).
fn k_chart(samples: &[Sample]) -> Chart {
    let over_gamma = |slip_rad: fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        samples
            .iter()
            .filter(|x| x.kin.gamma_rad.abs() > 0.01f64.to_radians())
            .map(|x| (x.t_s, slip_rad(x) / x.kin.gamma_rad))
            .collect()
    };
    Chart {
        title: "slip percentages k = slip / γ over time".into(),
        x_label: "t (s)".into(),
        y_label: "k (fraction of γ)".into(),
        series: vec![
            Series::new("kα = α/γ", over_gamma(|x| x.kin.alpha_rad)),
            Series::new("kβ = β/γ", over_gamma(|x| x.kin.beta_rad)),
        ],
        ..Default::default()
    }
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
                fixed_opt(s.k_alpha, 4),
                fixed_opt(s.k_beta, 4),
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
                fixed_opt(s.radius_ideal_m, 4),
                fixed_opt(s.radius_measured_m, 4)
            ),
        ),
        (
            "PER measured / predicted / percentage".into(),
            format!(
                "{} / {} / {}",
                fixed_opt(s.per_measured, 5),
                fixed_opt(s.per_predicted, 5),
                fixed_opt(s.per_percentage, 5)
            ),
        ),
        (
            "final error: replay / ideal / percentage".into(),
            format!(
                "{:.4} m / {:.4} m / {} m",
                s.replay_final_error_m,
                s.ideal_final_error_m,
                fixed_opt(s.percentage_final_error_m, 4)
            ),
        ),
        (
            "replay error / distance".into(),
            format!("{:.2e}", s.replay_final_error_m / s.distance_m.max(1e-12)),
        ),
    ]
}

fn markdown(head: &ReportHead, summary: &Summary) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# {} — co-simulation report\n", head.name);
    let _ = writeln!(md, "{}\n", head.intro);
    let _ = writeln!(md, "| figure | value |\n|---|---|");
    for (k, v) in key_figures(summary) {
        let _ = writeln!(md, "| {k} | {v} |");
    }
    let _ = write!(
        md,
        "\n**Replay.** Eq. (1)/(3)/(5) with the measured α, β are exact rigid-body kinematics, "
    );
    let _ = writeln!(
        md,
        "so the replay must follow the physics path up to integration error: its final error is {:.2e} of the distance travelled (maximum {:.4} m).\n",
        summary.replay_final_error_m / summary.distance_m.max(1e-12),
        summary.replay_max_error_m
    );
    let _ = writeln!(md, "## Paths\n\n![paths](paths.svg)\n");
    let _ = writeln!(md, "## Slip angles and friction\n\n![slip](slip.svg)\n");
    let _ = writeln!(md, "## Position errors\n\n![errors](errors.svg)\n");
    let _ = writeln!(md, "## Slip percentages\n\n![k](k.svg)\n");
    let _ = writeln!(md, "{}", head.data_note);
    md
}
