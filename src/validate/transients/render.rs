//! transients.md's rendering: the tables (markdown, and the CSV behind
//! each), the slip figure and the template filled from the findings.

use super::findings::{Findings, Tables};
use super::{
    car, pct, simulate_all, sine_steer, speed_cell, steering_for_accel_deg, step_steer,
    Explanation, Swing, TransientRun, LAT_ACCEL_MPS2, QUICK_SPEED_MPS, SINE_PERIODS, START_S,
    STEP_RATE_DEGPS,
};
use crate::format::{csv_text, fixed, md_table, num};
use crate::kinematics::geometry::GeometryKind;
use crate::report::plot::{panels_to_svg, Chart, Series};
use crate::trace::Sample;
use crate::validate::{placeholders, Report};
use crate::Result;

const TEMPLATE: &str = include_str!("transients.md");

/// Files written beside the report: (file name, contents).
type Files = Vec<(String, String)>;

/// The report's tables as markdown, and the files beside it: each table's
/// CSV and slip.svg.
pub(super) fn tables(
    runs: &[TransientRun],
    sw: &[Swing],
    ex: &Explanation,
    lag: &[TransientRun],
) -> Result<(Tables, Files)> {
    let mut files = Vec::new();
    let manoeuvres = manoeuvre_table(runs, &mut files);
    let (step, sine, lane) = figure_tables(runs, &mut files);
    let swing = swing_table(sw, &mut files);
    let relaxation = relaxation_table(lag, &mut files);
    let explain = explain_table(ex, &mut files);
    files.push(("slip.svg".into(), slip_chart(runs)?));
    let tables = Tables {
        manoeuvres,
        step,
        sine,
        relaxation,
        lane,
        swing,
        explain,
    };
    Ok((tables, files))
}

/// Every manoeuvre's errors; manoeuvres.csv has them unrounded.
fn manoeuvre_table(runs: &[TransientRun], files: &mut Files) -> String {
    let header = [
        "manoeuvre",
        "geometry",
        "V (m/s)",
        "γ amplitude (deg)",
        "distance (m)",
        "ideal: final / RMS (m)",
        "percentage, steady-turn k: final / RMS (m)",
        "percentage, own k: final / RMS (m)",
        "replay: final (m)",
        "steady k_α",
        "steady k_β",
        "own k_α",
        "own k_β",
    ];
    let pair = |a: f64, b: f64| format!("{} / {}", fixed(a, 3), fixed(b, 3));
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|r| {
            vec![
                r.manoeuvre.clone(),
                r.kind.abbreviation().into(),
                speed_cell(r.speed_mps),
                if r.amplitude_deg > 0.0 {
                    fixed(r.amplitude_deg, 2)
                } else {
                    "path".into()
                },
                fixed(r.in_sample.distance_m, 1),
                pair(r.in_sample.ideal_final_error_m, r.rms.ideal_m),
                pair(r.steady_k_final_error_m, r.rms.steady_k_m),
                pair(pct(&r.in_sample), r.rms.own_k_m),
                format!("{:.1e}", r.in_sample.replay_final_error_m),
                fixed(r.k_steady.0, 4),
                fixed(r.k_steady.1, 4),
                fixed(r.in_sample.k_alpha.unwrap_or(f64::NAN), 4),
                fixed(r.in_sample.k_beta.unwrap_or(f64::NAN), 4),
            ]
        })
        .collect();
    let csv_header = [
        "manoeuvre",
        "geometry",
        "speed_mps",
        "amplitude_deg",
        "distance_m",
        "ideal_final_error_m",
        "ideal_rms_error_m",
        "percentage_steady_k_final_error_m",
        "percentage_steady_k_rms_error_m",
        "percentage_own_k_final_error_m",
        "percentage_own_k_rms_error_m",
        "replay_final_error_m",
        "replay_rms_error_m",
        "steady_k_alpha",
        "steady_k_beta",
        "own_k_alpha",
        "own_k_beta",
    ];
    let csv_rows: Vec<Vec<String>> = runs
        .iter()
        .map(|r| {
            vec![
                r.manoeuvre.clone(),
                r.kind.abbreviation().into(),
                num(r.speed_mps),
                num(r.amplitude_deg),
                num(r.in_sample.distance_m),
                num(r.in_sample.ideal_final_error_m),
                num(r.rms.ideal_m),
                num(r.steady_k_final_error_m),
                num(r.rms.steady_k_m),
                num(pct(&r.in_sample)),
                num(r.rms.own_k_m),
                num(r.in_sample.replay_final_error_m),
                num(r.rms.replay_m),
                num(r.k_steady.0),
                num(r.k_steady.1),
                num(r.in_sample.k_alpha.unwrap_or(f64::NAN)),
                num(r.in_sample.k_beta.unwrap_or(f64::NAN)),
            ]
        })
        .collect();
    files.push((
        "manoeuvres.csv".to_string(),
        csv_text(&csv_header, &csv_rows),
    ));
    md_table(&header, &rows)
}

/// The step, sine and lane-change figures (markdown, in that order), each
/// also as a CSV.
fn figure_tables(runs: &[TransientRun], files: &mut Files) -> (String, String, String) {
    let fig_table = |which: &dyn Fn(&TransientRun) -> bool, names: &[(&str, &str, usize)]| {
        let mut h = vec!["manoeuvre".to_string(), "geometry".into(), "V (m/s)".into()];
        h.extend(names.iter().map(|n| n.1.to_string()));
        let rows: Vec<Vec<String>> = runs
            .iter()
            .filter(|r| which(r))
            .map(|r| {
                let mut row = vec![
                    r.manoeuvre.clone(),
                    r.kind.abbreviation().into(),
                    speed_cell(r.speed_mps),
                ];
                row.extend(names.iter().map(|n| fixed(r.figure(n.0), n.2)));
                row
            })
            .collect();
        (h, rows)
    };
    let (step_h, step_rows) = fig_table(
        &|r| r.manoeuvre == "step",
        &[
            ("yaw_rate_steady_degps", "steady yaw rate (deg/s)", 3),
            ("yaw_rate_bicycle_degps", "bicycle model (deg/s)", 3),
            ("response_time_s", "response time (s)", 3),
            ("overshoot", "yaw-rate overshoot", 3),
            ("k_alpha_max", "largest α/γ", 4),
            ("k_beta_max", "largest β/γ", 4),
        ],
    );
    files.push(("step.csv".into(), csv_text(&step_h, &step_rows)));
    let (sine_h, sine_rows) = fig_table(
        &|r| r.manoeuvre.starts_with("sine"),
        &[
            ("k_alpha_dynamic", "α/γ amplitude", 4),
            ("alpha_lag_deg", "α lag (deg)", 1),
            ("k_beta_dynamic", "β/γ amplitude", 4),
            ("beta_lag_deg", "β lag (deg)", 1),
        ],
    );
    files.push(("sine.csv".into(), csv_text(&sine_h, &sine_rows)));
    let (lane_h, lane_rows) = fig_table(
        &|r| r.manoeuvre == "lane change",
        &[
            ("gamma_max_deg", "largest γ (deg)", 2),
            ("lat_accel_max_mps2", "largest a_y (m/s²)", 2),
            ("deviation_max_m", "largest deviation (m)", 3),
            ("cone_clearance_min_m", "smallest cone clearance (m)", 3),
        ],
    );
    files.push(("lane_change.csv".into(), csv_text(&lane_h, &lane_rows)));
    (
        md_table(&step_h, &step_rows),
        md_table(&sine_h, &sine_rows),
        md_table(&lane_h, &lane_rows),
    )
}

/// The articulation swings.
fn swing_table(sw: &[Swing], files: &mut Files) -> String {
    let swing_h = [
        "vehicle",
        "l₁ (m)",
        "V (m/s)",
        "γ̇ commanded (deg/s)",
        "γ̇ measured (deg/s)",
        "α·sgn γ̇ (deg)",
        "β·sgn γ̇ (deg)",
        "atan(l₁ γ̇/V) (deg)",
        "γ̇ term of eq. (4) (deg/s)",
        "ideal (m)",
        "percentage, own k (m)",
    ];
    let swing_rows: Vec<Vec<String>> = sw
        .iter()
        .map(|s| {
            vec![
                s.vehicle.into(),
                fixed(s.l1_m, 2),
                fixed(s.speed_mps, 2),
                fixed(s.rate_degps, 0),
                fixed(s.rate_measured_degps, 2),
                fixed(s.alpha_deg, 4),
                fixed(s.beta_deg, 4),
                fixed(s.expected_deg, 2),
                fixed(s.gamma_rate_term_degps, 2),
                fixed(s.summary.ideal_final_error_m, 3),
                fixed(pct(&s.summary), 3),
            ]
        })
        .collect();
    files.push(("swing.csv".into(), csv_text(&swing_h, &swing_rows)));
    md_table(&swing_h, &swing_rows)
}

/// The relaxation-length runs.
fn relaxation_table(lag: &[TransientRun], files: &mut Files) -> String {
    let lag_h = [
        "σ (m)",
        "σ/V (s)",
        "α/γ amplitude",
        "α lag (deg)",
        "β/γ amplitude",
        "β lag (deg)",
        "ideal (m)",
        "percentage, steady-turn k (m)",
        "percentage, own k (m)",
    ];
    let lag_rows: Vec<Vec<String>> = lag
        .iter()
        .map(|r| {
            vec![
                fixed(r.relaxation_m, 1),
                fixed(r.relaxation_m / r.speed_mps, 3),
                fixed(r.figure("k_alpha_dynamic"), 4),
                fixed(r.figure("alpha_lag_deg"), 1),
                fixed(r.figure("k_beta_dynamic"), 4),
                fixed(r.figure("beta_lag_deg"), 1),
                fixed(r.in_sample.ideal_final_error_m, 3),
                fixed(r.steady_k_final_error_m, 3),
                fixed(pct(&r.in_sample), 3),
            ]
        })
        .collect();
    files.push(("relaxation.csv".into(), csv_text(&lag_h, &lag_rows)));
    md_table(&lag_h, &lag_rows)
}

/// transient_ackermann's k and errors, one row per way of fitting k.
fn explain_table(ex: &Explanation, files: &mut Files) -> String {
    let ex_h = ["k", "k_α", "k_β", "percentage final error (m)"];
    let ex_rows = vec![
        vec![
            "fitted over t ≥ 16 s (kinematic_replay.md)".into(),
            fixed(ex.committed.1 .0, 4),
            fixed(ex.committed.1 .1, 4),
            fixed(ex.committed.0, 3),
        ],
        vec![
            "fitted over the whole run".into(),
            fixed(ex.whole_run.1 .0, 4),
            fixed(ex.whole_run.1 .1, 4),
            fixed(ex.whole_run.0, 3),
        ],
        vec![
            "steady 8° turn at 5 m/s".into(),
            fixed(ex.steady_5.1 .0, 4),
            fixed(ex.steady_5.1 .1, 4),
            fixed(ex.steady_5.0, 3),
        ],
        vec![
            "steady 2° turn at 9 m/s".into(),
            fixed(ex.steady_9.0, 4),
            fixed(ex.steady_9.1, 4),
            "—".into(),
        ],
        vec![
            "none (ideal dead reckoning)".into(),
            "0".into(),
            "0".into(),
            fixed(ex.ideal_m, 3),
        ],
    ];
    files.push(("explanation.csv".into(), csv_text(&ex_h, &ex_rows)));
    md_table(&ex_h, &ex_rows)
}

/// The report: `findings` through the template, with `files` beside it.
pub(super) fn write(findings: Findings, files: Files) -> Result<Report> {
    let t = &findings.tables;
    let markdown = placeholders::render(
        "transients",
        TEMPLATE,
        &findings,
        &[
            ("table_manoeuvres", t.manoeuvres.clone()),
            ("table_step", t.step.clone()),
            ("table_sine", t.sine.clone()),
            ("table_relaxation", t.relaxation.clone()),
            ("table_lane", t.lane.clone()),
            ("table_swing", t.swing.clone()),
            ("table_explain", t.explain.clone()),
        ],
    )?;
    Ok(Report::from_findings(
        "transients",
        markdown,
        files,
        &findings,
    ))
}

/// Two panels for AS at the anchor speed: α/γ and β/γ after the step's
/// ramp against the steady k; α and k_α γ along the 1 Hz sine.
fn slip_chart(runs: &[TransientRun]) -> Result<String> {
    // The traces are not kept; rerun the two anchor manoeuvres (cheap).
    let kind = GeometryKind::Ackermann;
    let v = QUICK_SPEED_MPS;
    let amp = steering_for_accel_deg(kind, v, LAT_ACCEL_MPS2);
    let scen = vec![
        car(kind, v, step_steer(amp), START_S + 4.0, 0.0, "step_plot")?,
        car(
            kind,
            v,
            sine_steer(amp, 1.0),
            START_S + SINE_PERIODS + 1.0,
            0.0,
            "sine_plot",
        )?,
    ];
    let traces = simulate_all(&scen)?;
    let k = runs
        .iter()
        .find(|r| r.kind == kind && r.speed_mps == v)
        .map_or((f64::NAN, f64::NAN), |r| r.k_steady);
    let step = &traces[0].samples;
    let ramp_end = START_S + amp / STEP_RATE_DEGPS;
    let ratio = |f: fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        step.iter()
            .filter(|x| x.t_s >= ramp_end)
            .map(|x| (x.t_s, f(x) / x.kin.gamma_rad))
            .collect()
    };
    let t_end = step.last().map_or(0.0, |x| x.t_s);
    let mut a = Chart {
        title: format!("step steer, AS, {v} m/s: slip over γ after the ramp"),
        x_label: "t (s)".into(),
        y_label: "α/γ, β/γ".into(),
        ..Default::default()
    };
    a.series
        .push(Series::new("α/γ", ratio(|x| x.kin.alpha_rad)).color(1));
    a.series
        .push(Series::new("β/γ", ratio(|x| x.kin.beta_rad)).color(2));
    a.series.push(
        Series::new("steady k_α", vec![(ramp_end, k.0), (t_end, k.0)])
            .color(1)
            .dashed(),
    );
    a.series.push(
        Series::new("steady k_β", vec![(ramp_end, k.1), (t_end, k.1)])
            .color(2)
            .dashed(),
    );
    let sine = &traces[1].samples;
    let pts = |f: &dyn Fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        sine.iter().map(|x| (x.t_s, f(x).to_degrees())).collect()
    };
    let mut b = Chart {
        title: format!("sine steer 1 Hz, AS, {v} m/s: measured slip and k·γ"),
        x_label: "t (s)".into(),
        y_label: "angle (deg)".into(),
        ..Default::default()
    };
    b.series
        .push(Series::new("α", pts(&|x| x.kin.alpha_rad)).color(1));
    b.series.push(
        Series::new("k_α γ (steady k)", pts(&|x| k.0 * x.kin.gamma_rad))
            .color(1)
            .dashed(),
    );
    b.series
        .push(Series::new("β", pts(&|x| x.kin.beta_rad)).color(2));
    b.series.push(
        Series::new("k_β γ (steady k)", pts(&|x| k.1 * x.kin.gamma_rad))
            .color(2)
            .dashed(),
    );
    panels_to_svg(&[a, b])
}
