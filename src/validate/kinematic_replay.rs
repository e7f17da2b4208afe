//! kinematic_replay.md: the replay error of every geometry and scenario.

use std::path::Path;

use serde::Serialize;

use crate::error::IoContext;
use crate::Result;

use super::placeholders;
use super::vehicles::VehicleParams;
use super::{run_all, Report, Size};
use crate::format::{csv_text, fixed, md_table};
use crate::kinematics::geometry::GeometryKind;
use crate::report::plot::{Chart, Series};
use crate::scenario::SteeringFile;

/// The transient run of the reference vehicle in geometry `kind`
/// (`transient_<geometry>`): straight at 5 m/s to 2 s, γ ramps to 8° by
/// 3 s, swings to −4° over 8–9 s and to 2° over 14–15 s, while the speed
/// rises from 5 m/s (to 10 s) to 9 m/s (from 14 s); 20 s, the percentage
/// model's k fitted over t ≥ 16 s. transients.md explains its percentage
/// model's error from this run.
pub fn transient_scenario(kind: GeometryKind) -> Result<crate::scenario::Scenario> {
    let steering = SteeringFile::ProfileDeg(vec![
        (0.0, 0.0),
        (2.0, 0.0),
        (3.0, 8.0),
        (8.0, 8.0),
        (9.0, -4.0),
        (14.0, -4.0),
        (15.0, 2.0),
    ]);
    let mut p = VehicleParams::car(kind, 5.0, steering);
    p.duration_s = 20.0;
    p.steady_after_s = 16.0;
    Ok(p.scenario(&format!("transient_{}", kind.name()))?
        .edited(|f| {
            f.driver.speed = crate::physics::driver::SpeedSpec::Profile(vec![
                (0.0, 5.0),
                (10.0, 5.0),
                (14.0, 9.0),
            ]);
        })?)
}

/// The prose of kinematic_replay.md, filled from [`Findings`].
const TEMPLATE: &str = include_str!("kinematic_replay.md");

/// One replayed run.
#[derive(Debug, Clone, Serialize)]
pub struct Replayed {
    /// Scenario name.
    pub scenario: String,
    /// Geometry name.
    pub geometry: String,
    /// Distance travelled (m).
    pub distance_m: f64,
    /// The replay's final position error (m).
    pub replay_final_error_m: f64,
    /// The replay's largest position error (m).
    pub replay_max_error_m: f64,
    /// Ideal dead reckoning's final error (m).
    pub ideal_final_error_m: f64,
    /// The percentage model's final error (m), where the run has a steady part.
    pub percentage_final_error_m: Option<f64>,
}

/// What the report finds.
#[derive(Debug, Clone, Serialize)]
pub struct Findings {
    /// The largest replay error, final or along the run, over the distance
    /// travelled, over every run.
    pub worst_over_distance: f64,
    /// Every run, scenarios in file order, then the transients.
    pub runs: Vec<Replayed>,
}

/// Builds the report from the scenarios in `scenarios_dir` plus transient
/// runs of the reference vehicle in each geometry.
pub fn report(scenarios_dir: &Path, _size: Size) -> Result<Report> {
    let mut files: Vec<_> = std::fs::read_dir(scenarios_dir)
        .at(scenarios_dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    files.sort();
    let mut scen = files
        .iter()
        .map(|p| crate::scenario::load(p))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    // Transients: a steering profile with steps and a speed-up, for each geometry.
    for kind in GeometryKind::ALL {
        scen.push(transient_scenario(kind)?);
    }
    let res = run_all(&scen)?;
    let mut rows = Vec::new();
    let mut runs = Vec::new();
    let mut worst: f64 = 0.0;
    // Final errors against distance: replay per geometry, then ideal dead reckoning.
    let mut replay_pts: Vec<Vec<(f64, f64)>> = vec![Vec::new(); GeometryKind::ALL.len()];
    let mut ideal_pts = Vec::new();
    for s in &res {
        if let Some(i) = GeometryKind::ALL
            .iter()
            .position(|k| k.name() == s.geometry)
        {
            replay_pts[i].push((s.distance_m, s.replay_final_error_m));
        }
        ideal_pts.push((s.distance_m, s.ideal_final_error_m));
        let ratio = s.replay_final_error_m / s.distance_m.max(1e-12);
        let ratio_max = s.replay_max_error_m / s.distance_m.max(1e-12);
        worst = worst.max(ratio).max(ratio_max);
        runs.push(Replayed {
            scenario: s.scenario.clone(),
            geometry: s.geometry.clone(),
            distance_m: s.distance_m,
            replay_final_error_m: s.replay_final_error_m,
            replay_max_error_m: s.replay_max_error_m,
            ideal_final_error_m: s.ideal_final_error_m,
            percentage_final_error_m: s.percentage_final_error_m,
        });
        rows.push(vec![
            s.scenario.clone(),
            s.geometry.clone(),
            fixed(s.distance_m, 2),
            format!("{:.3e}", s.replay_final_error_m),
            format!("{:.3e}", s.replay_max_error_m),
            format!("{:.2e}", ratio),
            fixed(s.ideal_final_error_m, 4),
            s.percentage_final_error_m
                .map_or("—".into(), |e| fixed(e, 4)),
        ]);
    }
    let header = [
        "scenario",
        "geometry",
        "distance (m)",
        "replay final error (m)",
        "replay max error (m)",
        "final / distance",
        "ideal dead reckoning final error (m)",
        "percentage model final error (m)",
    ];
    let mut files = vec![("replay.csv".to_string(), csv_text(&header, &rows))];
    let d_max = ideal_pts.iter().fold(0.0f64, |m, p| m.max(p.0));
    let d_min = ideal_pts.iter().fold(d_max, |m, p| m.min(p.0));
    let mut chart = Chart {
        title: "final position error against distance travelled, every run".into(),
        x_label: "distance travelled (m)".into(),
        y_label: "final position error (m)".into(),
        log_y: true,
        ..Default::default()
    };
    for (i, kind) in GeometryKind::ALL.into_iter().enumerate() {
        chart.series.push(
            Series::new(
                format!("replay, {}", kind.abbreviation()),
                replay_pts[i].clone(),
            )
            .color(i + 1)
            .markers(),
        );
    }
    chart.series.push(
        Series::new("ideal dead reckoning, eq. (2)/(4)/(6)", ideal_pts)
            .color(0)
            .markers(),
    );
    chart.series.push(
        Series::new(
            "replay acceptance bound, 1e-3 × distance",
            (0..=20)
                .map(|i| {
                    let d = d_min + (d_max - d_min) * i as f64 / 20.0;
                    (d, 1e-3 * d)
                })
                .collect(),
        )
        .color(0)
        .dashed(),
    );
    files.push(("replay.svg".into(), chart.to_svg()?));
    let findings = Findings {
        worst_over_distance: worst,
        runs,
    };
    let markdown = placeholders::render(
        "kinematic_replay",
        TEMPLATE,
        &findings,
        &[("table", md_table(&header, &rows))],
    )?;
    Ok(Report::from_findings(
        "kinematic_replay",
        markdown,
        files,
        &findings,
    ))
}
