//! simulated_robot.md: the Hunter SE logs of `data/hunter_se/` —
//! third-party simulator logs (AutoDRIVE, Unity wheel colliders; Tinker
//! Twins, BSD-2) — through `cosim log`, `cosim calibrate` and
//! `cosim predict`. A study returning typed [`Findings`], rendered through
//! `template.md`; `keys.csv` is [`crate::validate::template::keys`] of them.
//!
//! Parts: the circles' slip percentages against γ and V and the
//! speed-independent part of their PER with intervals ([`steady`]); where
//! that part comes from ([`mechanism`]); PER predictors out of sample; the
//! tyre families calibrated on some circles and scored on the others and
//! the slaloms ([`families`], computed on request and read from the
//! committed `families.csv`, as is the calibration file's run on all 25
//! circles, `calibration.csv`); the slaloms predicted by that calibration
//! and its error by cause ([`slaloms`]).
//!
//! Both sizes read the logs, fit the predictors and read the committed
//! CSVs: those figures are the keys the drift test recomputes. The full
//! size adds the simulations (the damping runs, the slalom predictions and
//! their causes), a few seconds of CPU.

pub mod families;
pub mod mechanism;
pub mod slaloms;
pub mod steady;

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use super::template::{keys, Fill};
use super::{Report, Size};
use crate::analysis::Summary;
use crate::error::IoContext;
use crate::format::{csv_text, fixed, md_table};
use crate::measured::calibrate::load_calibration;
use crate::measured::drive::pooled_percentages;
use crate::measured::{load, prepare, ReferenceEstimate};
use crate::report::plot::{Chart, Series};
use crate::Result;

use steady::Circle;

/// The report's template.
const TEMPLATE: &str = include_str!("template.md");

/// The throttle of the slaloms: the percentage model they are compared
/// with is fitted on the circles at this throttle (the same speed).
pub const SLALOM_THROTTLE: f64 = 0.4;

/// The steering rate of the vehicle file before the simulator's settings
/// were known (deg/s): one of the causes compared.
pub const EARLIER_STEERING_RATE_DEGPS: f64 = 120.0;

/// The throttle a Hunter log name carries (`…_t_0_4_…` → 0.4).
pub(crate) fn throttle_of(name: &str) -> Option<f64> {
    let rest = name.split("_t_").nth(1)?;
    let mut parts = rest.split('_');
    let whole = parts.next()?;
    let frac = parts.next()?;
    format!("{whole}.{frac}").parse().ok()
}

/// The skidpad and slalom logs of the data folder, sorted.
pub(crate) fn logs(data: &Path, prefix: &str) -> Result<Vec<PathBuf>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(data)
        .at(data)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(prefix) && n.ends_with(".csv"))
        })
        .collect();
    paths.sort();
    Ok(paths)
}

/// The point the logs' pose refers to, estimated over the 25 circles.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Reference {
    /// Ahead of the rear-axle midpoint (m).
    pub x_m: f64,
    /// To its left (m).
    pub y_m: f64,
    /// Samples below the spec's lateral-acceleration bound it used.
    pub samples: u64,
}

/// A family of the ranking as committed in families.csv.
#[derive(Debug, Clone, Serialize)]
pub struct FamilyRow {
    /// Name (not a key).
    pub family: String,
    /// Calibration error J on the fit circles.
    pub fit_cost: f64,
    /// Front and rear stiffness (N/rad, or the curve's extremum slip) and the steering gain.
    pub values: [f64; 3],
    /// On the 10 circles at throttle 0.4 and 0.8: simulator path (m), yaw rate (deg/s).
    pub other_circles: [f64; 2],
    /// The percentage model there (path m, yaw rate deg/s).
    pub other_circles_percentage: [f64; 2],
    /// Circles where the simulator beats both models in path, in yaw rate.
    pub other_circles_wins: [f64; 2],
    /// On the 5 slaloms: simulator path (m), yaw rate (deg/s).
    pub slaloms: [f64; 2],
    /// The percentage model there.
    pub slaloms_percentage: [f64; 2],
    /// Held-out mean path error over the 15 held-out logs (m): the ranking.
    pub held_out_path_m: f64,
}

/// A fitted field of the calibration file's run on all 25 circles.
#[derive(Debug, Clone, Serialize)]
pub struct Fitted {
    /// Dotted path (not a key).
    pub field: String,
    /// Value.
    pub value: f64,
    /// Gauss–Newton standard error (a lower bound).
    pub std_error: Option<f64>,
    /// The simulator's own setting, where it has one.
    pub simulator: Option<f64>,
}

/// The calibration file on all 25 circles, whole (calibration.csv).
#[derive(Debug, Clone, Serialize)]
pub struct Winner {
    /// The calibration's family (the base scenario's front tyre; not a key).
    pub family: String,
    /// The fitted fields.
    pub fitted: Vec<Fitted>,
    /// J at the start and at the optimum.
    pub cost: [f64; 2],
    /// Evaluations, of which refused.
    pub evaluations: [f64; 2],
}

/// The slaloms, predicted.
#[derive(Debug, Clone, Serialize)]
pub struct Slaloms {
    /// k_α, k_β of the percentage model: the 5 circles at the slaloms'
    /// throttle, read with the calibrated steering gain.
    pub same_speed_k: [f64; 2],
    /// The calibrated steering gain g.
    pub gain: f64,
    /// g (1 + k_α − k_β): at one speed the percentage model is this gain.
    pub effective_gain: f64,
    /// Per slalom.
    pub rows: Vec<slaloms::SlalomRow>,
    /// Means (path m, yaw rate deg/s): simulator, kinematic, percentage.
    pub means: [[f64; 2]; 3],
    /// The ideal model with the effective gain (path m, yaw rate deg/s).
    pub ideal_with_effective_gain: [f64; 2],
    /// Slaloms where the simulator beats both models, in path and in yaw rate.
    pub wins: [f64; 2],
    /// The simulator's error by way of driving it.
    pub causes: Vec<slaloms::Cause>,
    /// How the log's yaw rate follows its steering (widest slalom).
    pub log_lag: mechanism::Lag,
    /// How the calibrated simulator's does.
    pub simulator_lag: mechanism::Lag,
}

/// Everything the report states in numbers.
#[derive(Debug, Clone, Serialize)]
pub struct Findings {
    /// The pose's reference point.
    pub reference: Reference,
    /// (b) k against γ and V.
    pub percentages: steady::Percentages,
    /// (d) the speed-independent part.
    pub kinematic: steady::Kinematic,
    /// (c) the PER predictors out of sample.
    pub predictors: Vec<steady::Split>,
    /// (e) the families, from families.csv; `None` before it is made.
    pub families: Option<Vec<FamilyRow>>,
    /// The calibration file on all circles, from calibration.csv.
    pub winner: Option<Winner>,
    /// cosim's wheel-collider vehicle with and without wheel damping (full size).
    pub damping: Option<Vec<mechanism::DampingRun>>,
    /// The slaloms (full size, with calibration.csv).
    pub slaloms: Option<Slaloms>,
}

/// A CSV file's header and rows, as text.
type CsvTable = (Vec<String>, Vec<Vec<String>>);

/// Reads a committed CSV into rows of cells, with its header; `None`
/// when the file is absent.
fn read_csv(path: &Path) -> Result<Option<CsvTable>> {
    if !path.is_file() {
        return Ok(None);
    }
    let mut r = csv::Reader::from_path(path)
        .map_err(|e| crate::Error::from(e).context(format!("reading {}", path.display())))?;
    let header = r
        .headers()
        .map_err(|e| crate::Error::from(e).context(path.display().to_string()))?
        .iter()
        .map(String::from)
        .collect();
    let rows = r
        .records()
        .map(|rec| Ok(rec?.iter().map(String::from).collect()))
        .collect::<Result<_>>()?;
    Ok(Some((header, rows)))
}

fn cell(header: &[String], row: &[String], name: &str) -> f64 {
    header
        .iter()
        .position(|h| h == name)
        .and_then(|i| row.get(i))
        .and_then(|c| c.split('/').next())
        .and_then(|c| c.parse().ok())
        .unwrap_or(f64::NAN)
}

fn family_rows(header: &[String], rows: &[Vec<String>]) -> Vec<FamilyRow> {
    rows.iter()
        .map(|r| {
            let c = |n: &str| cell(header, r, n);
            let other = [
                c("other_circles_sim_path_m"),
                c("other_circles_sim_yaw_rate_degps"),
            ];
            let slaloms = [c("slalom_sim_path_m"), c("slalom_sim_yaw_rate_degps")];
            FamilyRow {
                family: r[0].clone(),
                fit_cost: c("fit_cost"),
                values: [c("front"), c("rear"), c("steering_gain")],
                other_circles: other,
                other_circles_percentage: [
                    c("other_circles_percentage_path_m"),
                    c("other_circles_percentage_yaw_rate_degps"),
                ],
                other_circles_wins: [
                    c("other_circles_path_wins"),
                    c("other_circles_yaw_rate_wins"),
                ],
                slaloms,
                slaloms_percentage: [
                    c("slalom_percentage_path_m"),
                    c("slalom_percentage_yaw_rate_degps"),
                ],
                held_out_path_m: (10.0 * other[0] + 5.0 * slaloms[0]) / 15.0,
            }
        })
        .collect()
}

/// The simulator's own value of a calibrated field, where it publishes one.
fn simulator_value(field: &str) -> Option<f64> {
    match field {
        "vehicle.front_tyre.extremum_slip" | "vehicle.rear_tyre.extremum_slip" => Some(0.2),
        "vehicle.wheels.damping_nms" => Some(3.0),
        // The logged steering is the applied angle.
        "log.steering.gain" => Some(1.0),
        _ => None,
    }
}

fn winner(family: &str, header: &[String], rows: &[Vec<String>]) -> Winner {
    let get = |name: &str| {
        rows.iter()
            .find(|r| r[0] == name)
            .map_or(f64::NAN, |r| cell(header, r, "value"))
    };
    Winner {
        family: family.to_string(),
        fitted: rows
            .iter()
            .filter(|r| r[0].contains('.'))
            .map(|r| Fitted {
                field: r[0].clone(),
                value: cell(header, r, "value"),
                std_error: Some(cell(header, r, "std_error")).filter(|x| x.is_finite()),
                simulator: simulator_value(&r[0]),
            })
            .collect(),
        cost: [get("cost_start"), get("cost")],
        evaluations: [get("evaluations"), get("refused")],
    }
}

/// Builds the report from `scenarios_dir/logs/`, `scenarios_dir/../data/hunter_se/`
/// and the committed `scenarios_dir/../validation/simulated_robot/*.csv`.
pub fn report(scenarios_dir: &Path, size: Size) -> Result<Report> {
    let mut rep = Report {
        name: "simulated_robot".into(),
        ..Default::default()
    };
    let spec_path = scenarios_dir.join("logs/hunter_se.ron");
    let calib_path = scenarios_dir.join("logs/hunter_se_calibrate.ron");
    let data = scenarios_dir.join("../data/hunter_se");
    let committed = scenarios_dir.join("../validation/simulated_robot");
    if !spec_path.is_file() || !data.is_dir() {
        rep.markdown = "# Simulated robot\n\nThe Hunter SE logs (`data/hunter_se/`) are not beside this scenarios folder: nothing to report.\n".into();
        return Ok(rep);
    }
    let spec = crate::log::spec::load_spec(&spec_path)?;
    let geometry = spec.geometry();
    let (plans, reference) = prepare(&logs(&data, "skidpad")?, &spec)?;
    let circles = plans
        .par_iter()
        .map(|plan| -> Result<Circle> {
            let log = load(plan, &spec, reference)?;
            let trace = log.trace();
            let a = crate::analysis::analyse(
                &geometry,
                &trace.samples,
                plan.steady_after_s,
                None,
                None,
            )?;
            Ok(Circle {
                name: plan.name.clone(),
                throttle: throttle_of(&plan.name).unwrap_or(f64::NAN),
                summary: Summary::new(&plan.name, geometry.name(), "simulator log", &a, 0.0),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let c = load_calibration(&calib_path, &spec_path)?;
    let base = crate::scenario::load(&c.scenario_path)?;
    let simulator = crate::scenario::load(&scenarios_dir.join("logs/hunter_se_simulator.ron"))?;
    let family = base.vehicle().front_tyre.name().to_string();
    let families = read_csv(&committed.join("families.csv"))?;
    let calibration = read_csv(&committed.join("calibration.csv"))?;
    let winner = calibration.as_ref().map(|(h, r)| winner(&family, h, r));
    let (damping, slaloms) = if size == Size::Full {
        let damping = Some(mechanism::damping_runs(&simulator)?);
        let slaloms = match &winner {
            Some(w) => Some(slalom_findings(
                &c, w, &simulator, &data, &spec, &plans, reference,
            )?),
            None => None,
        };
        (damping, slaloms)
    } else {
        (None, None)
    };
    let findings = Findings {
        reference: Reference {
            x_m: reference.x_m,
            y_m: reference.y_m,
            samples: reference.samples,
        },
        percentages: steady::percentages(&circles),
        kinematic: steady::kinematic(&circles),
        predictors: steady::predictors(&circles, &geometry),
        families: families.as_ref().map(|(h, r)| family_rows(h, r)),
        winner,
        damping,
        slaloms,
    };
    rep.keys = keys(&findings);
    rep.files = files(&circles, &findings, &families, &calibration)?;
    rep.markdown = render(&findings)?;
    Ok(rep)
}

/// The slaloms predicted by the calibration file's fitted values (`w`).
fn slalom_findings(
    c: &crate::measured::calibrate::Calibration,
    w: &Winner,
    simulator: &crate::scenario::Scenario,
    data: &Path,
    spec: &crate::log::LogSpec,
    circle_plans: &[crate::measured::LogPlan],
    reference: ReferenceEstimate,
) -> Result<Slaloms> {
    let values: Vec<f64> = w.fitted.iter().map(|f| f.value).collect();
    let (scenario, fitted_spec) = c.apply(&values)?;
    let (slalom_plans, _) = prepare(&logs(data, "slalom")?, spec)?;
    // The percentage model of the slaloms' speed: k over the circles at
    // their throttle, read with the calibrated steering map.
    let same_speed: Vec<_> = circle_plans
        .iter()
        .filter(|p| throttle_of(&p.name).is_some_and(|t| (t - SLALOM_THROTTLE).abs() < 1e-6))
        .map(|p| load(p, &fitted_spec, reference))
        .collect::<Result<_>>()?;
    let k = pooled_percentages(&same_speed).unwrap_or((0.0, 0.0));
    let rows = slaloms::predict(&scenario, &fitted_spec, k, &slalom_plans, reference)?;
    let gain = fitted_spec.steering_gain;
    let effective_gain = gain * (1.0 + k.0 - k.1);
    // The same spec with the effective gain: ideal dead reckoning with it.
    let mut gain_spec = fitted_spec.clone();
    gain_spec.steering_gain = effective_gain;
    let ideal = slaloms::predict(&scenario, &gain_spec, (0.0, 0.0), &slalom_plans, reference)?;
    let wins = |i: usize| {
        rows.iter()
            .filter(|r| r.simulator[i] < r.kinematic[i] && r.simulator[i] < r.percentage[i])
            .count() as f64
    };
    let widest = slalom_plans
        .last()
        .ok_or_else(|| crate::Error::BadInput("no slalom logs".into()))?;
    let log = load(widest, &fitted_spec, reference)?;
    let run = crate::measured::drive::driven(&scenario, &log, &fitted_spec)?;
    let trace = crate::pipeline::simulate(&run).map_err(|p| crate::Error::Diverged(p.error))?;
    let from = log
        .samples
        .iter()
        .find(|e| e.throttle != 0.0)
        .map_or(0.0, |e| e.sample.t_s)
        + slaloms::AFTER_LAUNCH_S;
    Ok(Slaloms {
        same_speed_k: [k.0, k.1],
        gain,
        effective_gain,
        means: [
            slaloms::means(&rows, |r| r.simulator),
            slaloms::means(&rows, |r| r.kinematic),
            slaloms::means(&rows, |r| r.percentage),
        ],
        ideal_with_effective_gain: slaloms::means(&ideal, |r| r.kinematic),
        wins: [wins(0), wins(1)],
        causes: slaloms::causes(
            &scenario,
            &slaloms::with_wheels(&scenario, simulator)?,
            &fitted_spec,
            &slalom_plans,
            reference,
            EARLIER_STEERING_RATE_DEGPS,
        )?,
        log_lag: mechanism::lag(&mechanism::log_samples(&log), &fitted_spec.geometry(), from),
        simulator_lag: mechanism::lag(&trace.samples, &fitted_spec.geometry(), from),
        rows,
    })
}

/// The CSVs and the plot beside the report.
fn files(
    circles: &[Circle],
    f: &Findings,
    families: &Option<(Vec<String>, Vec<Vec<String>>)>,
    calibration: &Option<(Vec<String>, Vec<Vec<String>>)>,
) -> Result<Vec<(String, String)>> {
    let mut out = vec![
        (
            "circles.csv".to_string(),
            csv_text(&CIRCLE_HEADER, &circle_rows(&f.percentages.circles)),
        ),
        (
            "kinematic_part.csv".to_string(),
            csv_text(&KINEMATIC_HEADER, &kinematic_rows(&f.kinematic)),
        ),
        (
            "predictors.csv".to_string(),
            csv_text(&PREDICTOR_HEADER, &predictor_rows(&f.predictors)),
        ),
    ];
    // The committed results, written back unchanged.
    for (name, t) in [("families.csv", families), ("calibration.csv", calibration)] {
        if let Some((h, r)) = t {
            out.push((name.to_string(), csv_text(h, r)));
        }
    }
    if let Some(s) = &f.slaloms {
        out.push((
            "slaloms.csv".into(),
            csv_text(&SLALOM_HEADER, &slalom_rows(s)),
        ));
    }
    let mut chart = Chart {
        title: "Hunter SE skidpad circles: k_β against speed, one marked line per γ".into(),
        x_label: "V (m/s)".into(),
        y_label: "k_β = β / γ".into(),
        ..Default::default()
    };
    for (i, g) in steady::steering_angles(circles).iter().enumerate() {
        let pts: Vec<(f64, f64)> = circles
            .iter()
            .filter(|c| c.gamma_deg() == *g)
            .filter_map(|c| c.summary.k_beta.map(|k| (c.v(), k)))
            .collect();
        chart.series.push(
            Series::new(format!("γ = {g:.0}°"), pts)
                .color(i + 1)
                .markers(),
        );
    }
    if let Ok(svg) = chart.to_svg() {
        out.push(("k_beta.svg".into(), svg));
    }
    Ok(out)
}

const CIRCLE_HEADER: [&str; 10] = [
    "log",
    "throttle",
    "gamma_deg",
    "v_mean_mps",
    "lat_accel_g",
    "alpha_mean_deg",
    "beta_mean_deg",
    "k_alpha",
    "k_beta",
    "per_measured",
];

fn circle_rows(circles: &[steady::CircleRow]) -> Vec<Vec<String>> {
    circles
        .iter()
        .map(|c| {
            vec![
                c.log.clone(),
                fixed(c.throttle, 1),
                fixed(c.gamma_deg, 1),
                fixed(c.v_mps, 3),
                fixed(c.lat_accel_g, 4),
                fixed(c.slip_deg[0], 3),
                fixed(c.slip_deg[1], 3),
                fixed(c.k_alpha, 4),
                fixed(c.k_beta, 4),
                fixed(c.per, 4),
            ]
        })
        .collect()
}

const KINEMATIC_HEADER: [&str; 11] = [
    "gamma_deg",
    "per0",
    "per0_se",
    "per0_95_interval",
    "per_per_mps",
    "r2_k_beta_v_v2",
    "wheelbase_ratio_interval",
    "steering_gain_interval",
    "per0_v2_interval",
    "steering_gain_v2_interval",
    "r2_per_against_v",
];

fn interval(x: [f64; 3], d: usize) -> String {
    format!(
        "{} [{}, {}]",
        fixed(x[0], d),
        fixed(x[1], d),
        fixed(x[2], d)
    )
}

fn kinematic_rows(k: &steady::Kinematic) -> Vec<Vec<String>> {
    k.rows
        .iter()
        .map(|r| {
            vec![
                fixed(r.gamma_deg, 0),
                fixed(r.per0, 4),
                fixed(r.per0_se, 4),
                format!(
                    "[{}, {}]",
                    fixed(r.per0_interval[0], 3),
                    fixed(r.per0_interval[1], 3)
                ),
                fixed(r.per_per_mps, 4),
                format!(
                    "{} / {}",
                    fixed(r.r2_k_beta[0], 3),
                    fixed(r.r2_k_beta[1], 3)
                ),
                interval(r.wheelbase_ratio, 3),
                interval(r.steering_gain, 3),
                interval(r.per0_v2, 3),
                interval(r.steering_gain_v2, 3),
                fixed(r.r2_per_against_v, 3),
            ]
        })
        .collect()
}

const PREDICTOR_HEADER: [&str; 6] = [
    "split",
    "predictor",
    "parameters",
    "mean_abs_per_error",
    "max_abs_per_error",
    "scored_logs",
];

fn predictor_rows(splits: &[steady::Split]) -> Vec<Vec<String>> {
    splits
        .iter()
        .flat_map(|s| {
            s.scores.iter().map(move |p| {
                vec![
                    s.split.to_string(),
                    p.predictor.to_string(),
                    p.parameters.clone(),
                    fixed(p.mean_abs_per_error, 4),
                    fixed(p.max_abs_per_error, 4),
                    p.scored.to_string(),
                ]
            })
        })
        .collect()
}

const SLALOM_HEADER: [&str; 7] = [
    "log",
    "sim_rms_path_error_m",
    "sim_rms_yaw_rate_error_degps",
    "kinematic_rms_path_error_m",
    "kinematic_rms_yaw_rate_error_degps",
    "percentage_rms_path_error_m",
    "percentage_rms_yaw_rate_error_degps",
];

fn slalom_rows(s: &Slaloms) -> Vec<Vec<String>> {
    s.rows
        .iter()
        .map(|r| {
            vec![
                r.log.clone(),
                fixed(r.simulator[0], 3),
                fixed(r.simulator[1], 2),
                fixed(r.kinematic[0], 3),
                fixed(r.kinematic[1], 2),
                fixed(r.percentage[0], 3),
                fixed(r.percentage[1], 2),
            ]
        })
        .collect()
}

/// "a to b", the smallest and largest of `v`, to `d` decimals.
fn span(v: impl Iterator<Item = f64> + Clone, d: usize) -> String {
    let lo = v.clone().fold(f64::INFINITY, f64::min);
    let hi = v.fold(f64::NEG_INFINITY, f64::max);
    format!("{} to {}", fixed(lo, d), fixed(hi, d))
}

/// The report's markdown: `template.md` filled from `f`.
pub fn render(f: &Findings) -> Result<String> {
    let p = &f.percentages;
    let k = &f.kinematic;
    let rows = &k.rows;
    let mut fill = Fill::new()
        .set(
            "k_alpha_range",
            format!("{:.3} to {:.3}", p.k_alpha_range[0], p.k_alpha_range[1]),
        )
        .set(
            "k_beta_range",
            format!("{:.3} to {:.3}", p.k_beta_range[0], p.k_beta_range[1]),
        )
        .set(
            "k_beta_spread_pct",
            format!("{:.0}", 100.0 * p.k_beta_spread_over_gamma),
        )
        .set("k_beta_slowest", format!("{:.3}", p.k_beta_slowest[0]))
        .set("v_slowest_mps", format!("{:.2}", p.k_beta_slowest[1]))
        .set("k_beta_fastest", format!("{:.3}", p.k_beta_fastest[0]))
        .set("v_fastest_mps", format!("{:.2}", p.k_beta_fastest[1]))
        .set("per0_span", span(rows.iter().map(|r| r.per0), 3))
        .set("per0_se_span", span(rows.iter().map(|r| r.per0_se), 3))
        .set("slowest_g", format!("{:.4}", k.slowest_lat_accel_g))
        .set("gain_mean", format!("{:.3}", k.steering_gain_mean_cv[0]))
        .set(
            "gain_cv_pct",
            format!("{:.1}", 100.0 * k.steering_gain_mean_cv[1]),
        )
        .set(
            "wheelbase_mean",
            format!("{:.3}", k.wheelbase_ratio_mean_cv[0]),
        )
        .set(
            "wheelbase_cv_pct",
            format!("{:.1}", 100.0 * k.wheelbase_ratio_mean_cv[1]),
        )
        .set(
            "reference_m",
            format!("{:.3}", f.reference.x_m.hypot(f.reference.y_m)),
        )
        .set("reference_samples", f.reference.samples.to_string())
        .set(
            "kinematic_table",
            md_table(&KINEMATIC_HEADER, &kinematic_rows(k)),
        )
        .set(
            "predictor_table",
            md_table(&PREDICTOR_HEADER, &predictor_rows(&f.predictors)),
        );
    let first = rows.first();
    let last = rows.last();
    let gi = |r: Option<&steady::KinematicRow>, x: fn(&steady::KinematicRow) -> [f64; 3]| {
        r.map_or(String::new(), |r| interval(x(r), 3))
    };
    fill.insert("gain_first", gi(first, |r| r.steering_gain));
    fill.insert("gain_last", gi(last, |r| r.steering_gain));
    fill.insert("gain_v2_first", gi(first, |r| r.steering_gain_v2));
    fill.insert("gain_v2_last", gi(last, |r| r.steering_gain_v2));
    fill.insert(
        "widest_gain_interval",
        format!(
            "{:.2}",
            rows.iter()
                .map(|r| r.steering_gain[2] - r.steering_gain[1])
                .fold(0.0, f64::max)
        ),
    );
    fill.insert("r2_v_span", span(rows.iter().map(|r| r.r2_k_beta[0]), 3));
    fill.insert("r2_v2_span", span(rows.iter().map(|r| r.r2_k_beta[1]), 3));
    fill.insert(
        "per_slope_span",
        span(rows.iter().map(|r| r.per_per_mps), 3),
    );
    // The two splits' scores, in the order of `steady::predictors`; a
    // split or a predictor missing leaves its placeholders without a value
    // and the render fails.
    for (split, s) in ["speed", "angle"].into_iter().zip(&f.predictors) {
        fill.insert(&format!("{split}_split"), s.split);
        for (kind, p) in ["fixed", "compliance", "linear"].into_iter().zip(&s.scores) {
            let at = |x: &str| format!("{split}_{kind}{x}");
            fill.insert(&at(""), format!("{:.3}", p.mean_abs_per_error));
            fill.insert(&at("_max"), format!("{:.3}", p.max_abs_per_error));
        }
    }
    fill = render_families(fill, f);
    fill = render_damping(fill, f);
    fill = render_slaloms(fill, f);
    fill.insert(
        "circles_table",
        md_table(&CIRCLE_HEADER, &circle_rows(&p.circles)),
    );
    fill.render("simulated_robot.md", TEMPLATE)
        .map_err(|e| crate::Error::BadInput(e.to_string()))
}

const FULL_ONLY: &str = "(full size only)";

/// The winner's placeholders, which [`render_winner`] fills.
const WINNER_KEYS: [&str; 4] = [
    "winner_table",
    "winner_cost",
    "winner_summary",
    "calibrated_family",
];

/// What a placeholder of the families' study reads when it did not run.
const NOT_CALIBRATED: &str = "(not calibrated: run `cosim validate --calibrate-families`)";

fn render_families(mut fill: Fill, f: &Findings) -> Fill {
    let Some(rows) = &f.families else {
        let ranking = [
            "families_table",
            "winner_family",
            "winner_held_out",
            "runner_up",
        ];
        for k in ranking.into_iter().chain(WINNER_KEYS) {
            fill.insert(k, NOT_CALIBRATED);
        }
        return fill;
    };
    let mut ranked: Vec<&FamilyRow> = rows.iter().collect();
    ranked.sort_by(|a, b| a.held_out_path_m.total_cmp(&b.held_out_path_m));
    fill.insert("families_table", families_table(&ranked));
    let best = ranked[0];
    fill.insert("winner_family", format!("`{}`", best.family));
    fill.insert(
        "winner_held_out",
        format!(
            "{:.3} m mean RMS path error over the 15 held-out logs (other circles {:.3} m, {:.2} °/s; slaloms {:.3} m, {:.2} °/s)",
            best.held_out_path_m, best.other_circles[0], best.other_circles[1], best.slaloms[0], best.slaloms[1]
        ),
    );
    fill.insert(
        "runner_up",
        ranked.get(1).map_or(String::new(), |r| {
            format!("`{}` ({:.3} m)", r.family, r.held_out_path_m)
        }),
    );
    match &f.winner {
        Some(w) => render_winner(&mut fill, w),
        None => {
            for k in WINNER_KEYS {
                fill.insert(k, NOT_CALIBRATED);
            }
        }
    }
    fill
}

/// The tyre families ranked by held-out path error, markdown.
fn families_table(ranked: &[&FamilyRow]) -> String {
    let header = [
        "rank",
        "family",
        "front",
        "rear",
        "steering gain",
        "J (fit circles)",
        "other circles: path m / yaw °/s",
        "percentage there",
        "wins (path, yaw) of 10",
        "slaloms: path m / yaw °/s",
        "percentage there",
        "held-out path (m)",
    ];
    let table: Vec<Vec<String>> = ranked
        .iter()
        .enumerate()
        .map(|(i, r)| {
            vec![
                (i + 1).to_string(),
                r.family.clone(),
                format!("{:.4}", r.values[0]),
                format!("{:.4}", r.values[1]),
                format!("{:.3}", r.values[2]),
                format!("{:.2}", r.fit_cost),
                format!("{:.3} / {:.2}", r.other_circles[0], r.other_circles[1]),
                format!(
                    "{:.3} / {:.2}",
                    r.other_circles_percentage[0], r.other_circles_percentage[1]
                ),
                format!(
                    "{:.0}, {:.0}",
                    r.other_circles_wins[0], r.other_circles_wins[1]
                ),
                format!("{:.3} / {:.2}", r.slaloms[0], r.slaloms[1]),
                format!(
                    "{:.3} / {:.2}",
                    r.slaloms_percentage[0], r.slaloms_percentage[1]
                ),
                format!("{:.3}", r.held_out_path_m),
            ]
        })
        .collect();
    md_table(&header, &table)
}

/// The calibrated family's placeholders: its fitted fields, its cost and
/// their one-line summary.
fn render_winner(fill: &mut Fill, w: &Winner) {
    fill.insert("calibrated_family", format!("`{}`", w.family));
    let t: Vec<Vec<String>> = w
        .fitted
        .iter()
        .map(|x| {
            vec![
                format!("`{}`", x.field),
                format!("{:.4}", x.value),
                x.std_error.map_or("—".into(), |s| format!("{s:.2e}")),
                x.simulator.map_or("—".into(), |s| format!("{s}")),
            ]
        })
        .collect();
    fill.insert(
        "winner_table",
        md_table(
            &[
                "field",
                "calibrated",
                "σ (Gauss–Newton)",
                "simulator's setting",
            ],
            &t,
        ),
    );
    fill.insert(
        "winner_cost",
        format!(
            "J {:.2} → {:.2} after {:.0} evaluations ({:.0} refused)",
            w.cost[0], w.cost[1], w.evaluations[0], w.evaluations[1]
        ),
    );
    fill.insert(
        "winner_summary",
        w.fitted
            .iter()
            .map(|x| {
                // σ above half the value: the logs do not pin it down.
                let identified = x.std_error.map_or(String::new(), |s| {
                    let note = if s > 0.5 * x.value.abs() {
                        ", not identified"
                    } else {
                        ""
                    };
                    format!(" ± {s:.3}{note}")
                });
                format!(
                    "{} {:.3}{identified}{}",
                    x.field
                        .rsplit('.')
                        .take(2)
                        .collect::<Vec<_>>()
                        .into_iter()
                        .rev()
                        .collect::<Vec<_>>()
                        .join("."),
                    x.value,
                    x.simulator
                        .map_or(String::new(), |s| format!(" (simulator {s})"))
                )
            })
            .collect::<Vec<_>>()
            .join(", "),
    );
}

fn render_damping(mut fill: Fill, f: &Findings) -> Fill {
    let Some(runs) = &f.damping else {
        fill.insert("damping_table", FULL_ONLY);
        fill.insert("damping_summary", FULL_ONLY);
        return fill;
    };
    let t: Vec<Vec<String>> = runs
        .iter()
        .map(|r| {
            vec![
                format!("{}", r.damping_nms),
                format!("{:.0}", r.gamma_deg),
                format!("{}", r.speed_mps),
                format!("{:.4}", r.lat_accel_g),
                format!("{:.4}", r.k[0]),
                format!("{:.4}", r.k[1]),
                format!("{:.4}", r.per),
            ]
        })
        .collect();
    fill.insert(
        "damping_table",
        md_table(
            &[
                "wheel damping (N·m·s/rad)",
                "γ (deg)",
                "V (m/s)",
                "a_y (g)",
                "k_α",
                "k_β",
                "PER",
            ],
            &t,
        ),
    );
    let at = |d: f64, g: f64, v: f64| {
        runs.iter()
            .find(|r| r.damping_nms == d && r.gamma_deg == g && r.speed_mps == v)
    };
    fill.insert(
        "damping_summary",
        match (at(0.0, 6.0, 0.6), at(3.0, 6.0, 0.6), at(3.0, 30.0, 0.6), at(3.0, 6.0, 1.2)) {
            (Some(a), Some(b), Some(c), Some(d)) => format!(
                "without damping PER {:.4} at γ = 6°, 0.6 m/s; with the simulator's 3 N·m·s/rad PER {:.3} (k_β {:.3}) there, {:.3} (k_β {:.3}) at 30° and {:.3} (k_β {:.3}) at 1.2 m/s",
                a.per, b.per, b.k[1], c.per, c.k[1], d.per, d.k[1]
            ),
            _ => String::new(),
        },
    );
    fill
}

fn render_slaloms(mut fill: Fill, f: &Findings) -> Fill {
    let keys = [
        "slalom_table",
        "slalom_summary",
        "effective_gain",
        "causes_table",
        "lag_summary",
        "slalom_wins",
    ];
    let Some(s) = &f.slaloms else {
        for k in keys {
            fill.insert(k, FULL_ONLY);
        }
        return fill;
    };
    fill.insert("slalom_table", md_table(&SLALOM_HEADER, &slalom_rows(s)));
    let [sim, kin, pct] = s.means;
    fill.insert(
        "slalom_summary",
        [
            format!(
                "the calibrated simulator {:.3} m and {:.2} °/s (mean RMS path and yaw-rate error over the 5 slaloms)",
                sim[0], sim[1]
            ),
            format!(
                "the percentage model (k_α = {:.4}, k_β = {:.4}) {:.3} m and {:.2} °/s",
                s.same_speed_k[0], s.same_speed_k[1], pct[0], pct[1]
            ),
            format!(
                "ideal dead reckoning with the calibrated gain {:.3} m and {:.2} °/s",
                kin[0], kin[1]
            ),
        ]
        .join(", "),
    );
    fill.insert(
        "effective_gain",
        format!(
            "g (1 + k_α − k_β) = {:.4} × (1 + {:.4} − {:.4}) = {:.4}; ideal dead reckoning with that gain scores {:.3} m and {:.2} °/s",
            s.gain, s.same_speed_k[0], s.same_speed_k[1], s.effective_gain,
            s.ideal_with_effective_gain[0], s.ideal_with_effective_gain[1]
        ),
    );
    fill.insert(
        "slalom_wins",
        format!(
            "{:.0} of 5 in path and {:.0} of 5 in yaw rate",
            s.wins[0], s.wins[1]
        ),
    );
    let t: Vec<Vec<String>> = s
        .causes
        .iter()
        .map(|c| {
            vec![
                c.run.to_string(),
                format!("{:.3}", c.errors[0]),
                format!("{:.2}", c.errors[1]),
                format!("{:.3}", c.speed_mps),
            ]
        })
        .collect();
    fill.insert(
        "causes_table",
        md_table(
            &[
                "driven by",
                "rms path (m)",
                "rms yaw rate (°/s)",
                "rms speed (m/s)",
            ],
            &t,
        ),
    );
    fill.insert(
        "lag_summary",
        [
            format!(
                "the log's yaw rate follows g V tan γ(t − τ)/L best at τ = {:.0} ms (g = {:.3}, RMS residual {:.2} °/s; {:.2} °/s at τ = 0)",
                1000.0 * s.log_lag.delay_s, s.log_lag.gain, s.log_lag.rms_degps, s.log_lag.rms_no_delay_degps
            ),
            format!(
                "the calibrated simulator's at τ = {:.0} ms (g = {:.3}, {:.2} °/s; {:.2} °/s at τ = 0)",
                1000.0 * s.simulator_lag.delay_s, s.simulator_lag.gain, s.simulator_lag.rms_degps, s.simulator_lag.rms_no_delay_degps
            ),
        ]
        .join(", "),
    );
    fill
}
