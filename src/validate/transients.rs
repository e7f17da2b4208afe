//! transients.md: the paper's slip-as-percentage model along transient
//! manoeuvres — ISO 7401 step and sine steer, the ISO 3888-1 double lane
//! change (`physics::manoeuvre`) — for the reference car as AS, RS and ES,
//! an articulation swing at walking pace for RS (the reference car's RS
//! and the loader of `scenarios/mine_turn.ron`), and why the percentage
//! model of kinematic_replay.md's `transient_ackermann` run has twice the
//! dead-reckoning error of ignoring slip.
//!
//! Along each manoeuvre the percentage model runs twice on one physics
//! trace: with k fitted on a steady turn of the same vehicle at the same
//! speed (out of sample: what a user who calibrated k on a circle gets) and
//! with k fitted on the transient itself (least squares over the whole run:
//! the best any fixed k can do there).

use std::fmt::Write as _;
use std::path::Path;

use rayon::prelude::*;

use super::replay::transient_scenario;
use super::theory::understeer_gradient;
use super::vehicles::{VehicleParams, CAR_CF, CAR_CR};
use super::{Report, Size};
use crate::analysis::Summary;
use crate::format::{csv_text, fixed, md_table};
use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::Geometry;
use crate::physics::driver::SpeedSpec;
use crate::physics::manoeuvre::DoubleLaneChange;
use crate::pipeline::{analyse_trace, settings, simulate_batch, RunFailure};
use crate::report::plot::{panels_to_svg, Chart, Series};
use crate::scenario::file::SteeringFile;
use crate::scenario::Scenario;
use crate::trace::{Sample, Trace};
use crate::Result;

/// Steady lateral acceleration the step and sine steers are sized for
/// (m/s²): ISO 7401's 4 m/s², in the reference car's linear tyre range.
pub const LAT_ACCEL_MPS2: f64 = 4.0;
/// Step-steer ramp rate (deg/s): ISO 7401 asks for a ramp of at most
/// 0.15 s; 40 deg/s reaches the 2.6–7° amplitudes in 0.07–0.18 s.
pub const STEP_RATE_DEGPS: f64 = 40.0;
/// Start of every steering input (s): one second of straight running.
pub const START_S: f64 = 1.0;
/// Sine-steer frequencies (Hz): ISO 7401's range for cars reaches 2 Hz;
/// 0.5 Hz is a lane-change rhythm, 1 Hz near the yaw mode.
pub const SINE_HZ: [f64; 2] = [0.5, 1.0];
/// Sine periods; gains and phases come from the last two.
pub const SINE_PERIODS: f64 = 3.0;
/// Speeds of the full report (m/s).
pub const SPEEDS_MPS: [f64; 3] = [5.0, 10.0, 15.0];
/// The speed both sizes run (m/s): the anchor of keys.csv.
pub const QUICK_SPEED_MPS: f64 = 10.0;
/// Vehicle width for the ISO 3888-1 lanes (m): the reference car's 1.5 m
/// track plus a tyre width.
pub const CAR_WIDTH_M: f64 = 1.7;
/// Articulation swing amplitude (deg).
pub const SWING_DEG: f64 = 15.0;
/// Swing speeds, walking pace (m/s).
pub const SWING_SPEEDS_MPS: [f64; 3] = [0.5, 1.0, 2.0];
/// Swing rates of the reference car's RS (deg/s).
pub const SWING_RATES_DEGPS: [f64; 3] = [5.0, 10.0, 20.0];
/// Swing rates of the loader (deg/s): its actuator's limit is 12 deg/s.
pub const LHD_SWING_RATES_DEGPS: [f64; 2] = [6.0, 12.0];
/// The swing both sizes run: the reference car's RS at 1 m/s and 10 deg/s.
pub const QUICK_SWING: (f64, f64) = (1.0, 10.0);

/// One manoeuvre run and what it says.
#[derive(Debug, Clone)]
pub struct TransientRun {
    /// "step", "sine 0.5 Hz", "sine 1 Hz", "lane change".
    pub manoeuvre: String,
    /// Geometry.
    pub kind: GeometryKind,
    /// Speed (m/s).
    pub speed_mps: f64,
    /// Steering amplitude (deg); 0 for the path follower.
    pub amplitude_deg: f64,
    /// Tyre relaxation length σ (m); 0 for the reference car.
    pub relaxation_m: f64,
    /// k (α, β) of the steady turn at the same speed.
    pub k_steady: (f64, f64),
    /// The run with k from the steady turn.
    pub out_of_sample: Summary,
    /// The run with k fitted over the whole transient.
    pub in_sample: Summary,
    /// Manoeuvre-specific figures, by name.
    pub figures: Vec<(&'static str, f64)>,
}

impl TransientRun {
    /// A figure by name (NaN if absent, which the tables show as "—").
    pub fn figure(&self, name: &str) -> f64 {
        self.figures
            .iter()
            .find(|f| f.0 == name)
            .map_or(f64::NAN, |f| f.1)
    }

    fn key(&self) -> String {
        format!(
            "{}_{}_{}",
            self.manoeuvre.replace([' ', '.'], "_"),
            self.kind.abbreviation().to_lowercase(),
            self.speed_mps
        )
    }
}

/// Simulates scenarios in batches of up to 8 that share their step
/// settings (one rapier world each, `pipeline::simulate_batch`), batches in
/// parallel; traces in input order.
fn simulate_all(scenarios: &[Scenario]) -> Result<Vec<Trace>> {
    let mut chunks: Vec<Vec<&Scenario>> = Vec::new();
    for s in scenarios {
        match chunks.last_mut() {
            Some(c) if c.len() < 8 && settings(c[0]) == settings(s) => c.push(s),
            _ => chunks.push(vec![s]),
        }
    }
    let traces: Vec<Vec<Result<Trace>>> = chunks
        .par_iter()
        .map(|c| {
            simulate_batch(c)
                .into_iter()
                .zip(c)
                .map(|(r, s)| {
                    r.map_err(|p| crate::Error::from(RunFailure::Diverged(p)).context(s.name()))
                })
                .collect()
        })
        .collect();
    traces.into_iter().flatten().collect()
}

/// The linear bicycle model of the reference car as `kind` at `v` (m/s):
/// its wheelbase L (m), understeer gradient K (rad/(m/s²)) and the number
/// n of axles the steering angle turns (2 for ES, whose rear axle steers
/// −γ: its yaw-rate gain is n V/(L + K V²)).
fn bicycle(kind: GeometryKind, v: f64) -> (f64, f64, f64) {
    let car = VehicleParams::car(kind, v, "");
    let l = car.wheelbase_m;
    let k = understeer_gradient(
        car.mass_kg,
        l,
        car.cg_ahead_of_rear_m,
        2.0 * CAR_CF,
        2.0 * CAR_CR,
    );
    let n = if kind == GeometryKind::Explicit {
        2.0
    } else {
        1.0
    };
    (l, k, n)
}

/// Bicycle-model steering for a steady lateral acceleration `ay` (m/s²) at
/// `v` (m/s): γ = a_y (L + K V²)/(n V²) (R = V²/a_y; n = 2 for ES, whose
/// two steered axles halve the angle), the reference car's K.
fn steering_for_accel_deg(kind: GeometryKind, v: f64, ay: f64) -> f64 {
    let (l, k, n) = bicycle(kind, v);
    (ay * (l + k * v * v) / (n * v * v)).to_degrees()
}

/// The reference car's scenario for `kind` at `v` with `steering` for
/// `duration_s`, the steady part from `steady_after_s`.
fn car(
    kind: GeometryKind,
    v: f64,
    steering: &str,
    duration_s: f64,
    steady_after_s: f64,
    name: &str,
) -> Result<Scenario> {
    car_lagged(kind, v, steering, duration_s, steady_after_s, name, 0.0)
}

/// [`car`] with tyres of relaxation length `sigma_m` (m).
fn car_lagged(
    kind: GeometryKind,
    v: f64,
    steering: &str,
    duration_s: f64,
    steady_after_s: f64,
    name: &str,
    sigma_m: f64,
) -> Result<Scenario> {
    let mut p = VehicleParams::car(kind, v, steering);
    p.duration_s = duration_s;
    p.steady_after_s = steady_after_s;
    if sigma_m > 0.0 {
        for t in [&mut p.front_tyre, &mut p.rear_tyre] {
            *t = format!(
                "{}, relaxation_length_m: {sigma_m:?})",
                t.trim_end_matches(')')
            );
        }
    }
    p.scenario(name)
}

/// γ's, α's and β's first-harmonic amplitude and phase at `f` (Hz) over
/// the whole periods in [t0, t1]: x ≈ a sin ωτ + b cos ωτ with
/// a = (2/T) ∫ x sin ωτ, b = (2/T) ∫ x cos ωτ (rectangle rule at the trace
/// interval), returned as (amplitude, phase rad) of each.
fn harmonic(samples: &[Sample], f: f64, t0: f64, t1: f64) -> [(f64, f64); 3] {
    let w = std::f64::consts::TAU * f;
    let mut acc = [(0.0, 0.0); 3];
    let mut n = 0usize;
    for s in samples.iter().filter(|s| s.t_s >= t0 && s.t_s < t1) {
        let (sn, cs) = (w * (s.t_s - START_S)).sin_cos();
        for (a, x) in acc
            .iter_mut()
            .zip([s.kin.gamma_rad, s.kin.alpha_rad, s.kin.beta_rad])
        {
            a.0 += x * sn;
            a.1 += x * cs;
        }
        n += 1;
    }
    acc.map(|(a, b)| {
        let (a, b) = (2.0 * a / n.max(1) as f64, 2.0 * b / n.max(1) as f64);
        (a.hypot(b), b.atan2(a))
    })
}

/// Phase of `x` after `reference` (deg, positive: x lags), in (−180, 180].
fn lag_deg(reference: f64, x: f64) -> f64 {
    crate::kinematics::model::wrap_angle(reference - x).to_degrees()
}

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = xs.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// Step-steer figures: the steady yaw rate (mean over the last 2 s) against
/// the linear bicycle model's r = n V γ/(L + K V²) at the measured mean V
/// and γ; the response time from 50 % steering to 90 % of the steady yaw
/// rate (ISO 7401 §9.2.2) and the yaw-rate overshoot; the largest α/γ and
/// β/γ after the ramp against the steady turn's k.
fn step_figures(kind: GeometryKind, amp_deg: f64, trace: &Trace) -> Vec<(&'static str, f64)> {
    let s = &trace.samples;
    let t_end = s.last().map_or(0.0, |x| x.t_s);
    let tail: Vec<&Sample> = s.iter().filter(|x| x.t_s >= t_end - 2.0).collect();
    let r_ss = mean(tail.iter().map(|x| x.kin.yaw_rate_radps));
    let v = mean(tail.iter().map(|x| x.kin.v_mps));
    let g = mean(tail.iter().map(|x| x.kin.gamma_rad));
    let (l, k, n) = bicycle(kind, v);
    let r_theory = n * v * g / (l + k * v * v);
    let t50 = START_S + 0.5 * amp_deg / STEP_RATE_DEGPS;
    let t90 = s
        .iter()
        .find(|x| x.t_s >= START_S && x.kin.yaw_rate_radps >= 0.9 * r_ss)
        .map_or(f64::NAN, |x| x.t_s);
    let r_max = s
        .iter()
        .map(|x| x.kin.yaw_rate_radps)
        .fold(f64::MIN, f64::max);
    let ramp_end = START_S + amp_deg / STEP_RATE_DEGPS;
    let after = || {
        s.iter()
            .filter(move |x| x.t_s >= ramp_end && x.kin.gamma_rad > 0.5 * amp_deg.to_radians())
    };
    vec![
        ("yaw_rate_steady_degps", r_ss.to_degrees()),
        ("yaw_rate_bicycle_degps", r_theory.to_degrees()),
        ("response_time_s", t90 - t50),
        ("overshoot", r_max / r_ss - 1.0),
        (
            "k_alpha_max",
            after()
                .map(|x| x.kin.alpha_rad / x.kin.gamma_rad)
                .fold(f64::MIN, f64::max),
        ),
        (
            "k_beta_max",
            after()
                .map(|x| x.kin.beta_rad / x.kin.gamma_rad)
                .fold(f64::MIN, f64::max),
        ),
    ]
}

/// Sine-steer figures over the last two of the periods: |α|/|γ| and
/// |β|/|γ| of the first harmonic (the dynamic k) and their lags behind γ.
fn sine_figures(f: f64, trace: &Trace) -> Vec<(&'static str, f64)> {
    let t1 = START_S + SINE_PERIODS / f;
    let [g, a, b] = harmonic(&trace.samples, f, t1 - 2.0 / f, t1);
    vec![
        ("k_alpha_dynamic", a.0 / g.0),
        ("k_beta_dynamic", b.0 / g.0),
        ("alpha_lag_deg", lag_deg(g.1, a.1)),
        ("beta_lag_deg", lag_deg(g.1, b.1)),
    ]
}

/// Lane-change figures: the largest |γ|, |a_y| and distance of the
/// rear-axle midpoint from the centre line over sections 1–5, and the
/// smallest cone clearance of lanes 1, 3, 5 (lane half-width less w/2 less
/// the deviation there).
fn lane_figures(d: &DoubleLaneChange, trace: &Trace) -> Vec<(&'static str, f64)> {
    let x = d.section_starts_m();
    let on = || {
        trace
            .samples
            .iter()
            .filter(move |s| s.kin.x_m >= x[0] && s.kin.x_m <= x[5])
    };
    let dev = |s: &Sample| (s.kin.y_m - d.centre_y_m(s.kin.x_m)).abs();
    let clearance = d
        .lanes()
        .iter()
        .flat_map(|&(x0, x1, _, w)| {
            on().filter(move |s| s.kin.x_m >= x0 && s.kin.x_m <= x1)
                .map(move |s| (w - d.vehicle_width_m) / 2.0 - dev(s))
        })
        .fold(f64::MAX, f64::min);
    vec![
        (
            "gamma_max_deg",
            on().map(|s| s.kin.gamma_rad.abs().to_degrees())
                .fold(0.0, f64::max),
        ),
        (
            "lat_accel_max_mps2",
            on().map(|s| s.lat_accel_mps2.abs()).fold(0.0, f64::max),
        ),
        ("deviation_max_m", on().map(dev).fold(0.0, f64::max)),
        ("cone_clearance_min_m", clearance),
    ]
}

/// A planned manoeuvre run: its scenario and how to read its trace.
struct Planned {
    manoeuvre: String,
    relaxation_m: f64,
    kind: GeometryKind,
    speed_mps: f64,
    amplitude_deg: f64,
    steady: usize,
    index: usize,
    lane: Option<DoubleLaneChange>,
    frequency_hz: Option<f64>,
}

/// The manoeuvre runs of the reference car at `speeds` (m/s), each with
/// its steady turn (the step's amplitude held from t = 0).
pub fn manoeuvres(speeds: &[f64]) -> Result<Vec<TransientRun>> {
    let mut scen = Vec::new();
    let mut plan = Vec::new();
    for kind in GeometryKind::ALL {
        for &v in speeds {
            let amp = steering_for_accel_deg(kind, v, LAT_ACCEL_MPS2);
            let tag = format!("{}_{v}", kind.abbreviation().to_lowercase());
            let steady = scen.len();
            scen.push(car(
                kind,
                v,
                &format!("AngleDeg({amp:?})"),
                12.0,
                6.0,
                &format!("steady_{tag}"),
            )?);
            plan.push(Planned {
                manoeuvre: "step".into(),
                relaxation_m: 0.0,
                kind,
                speed_mps: v,
                amplitude_deg: amp,
                steady,
                index: scen.len(),
                lane: None,
                frequency_hz: None,
            });
            scen.push(car(
                kind,
                v,
                &format!("StepSteer(amplitude_deg: {amp:?}, rate_degps: {STEP_RATE_DEGPS:?}, start_s: {START_S:?})"),
                START_S + 7.0,
                0.0,
                &format!("step_{tag}"),
            )?);
            for f in SINE_HZ {
                plan.push(Planned {
                    manoeuvre: format!("sine {f} Hz"),
                    relaxation_m: 0.0,
                    kind,
                    speed_mps: v,
                    amplitude_deg: amp,
                    steady,
                    index: scen.len(),
                    lane: None,
                    frequency_hz: Some(f),
                });
                scen.push(car(
                    kind,
                    v,
                    &format!("SineSteer(amplitude_deg: {amp:?}, frequency_hz: {f:?}, periods: {SINE_PERIODS:?}, start_s: {START_S:?})"),
                    START_S + SINE_PERIODS / f + 2.0,
                    0.0,
                    &format!("sine_{tag}_{}", (f * 10.0).round()),
                )?);
            }
            // The lane change from 20 m behind section 1 to 10 m past section 5.
            let d = DoubleLaneChange {
                x0_m: 0.0,
                y0_m: 0.0,
                vehicle_width_m: CAR_WIDTH_M,
            };
            let lookahead = (0.6 * v).max(4.0);
            plan.push(Planned {
                manoeuvre: "lane change".into(),
                relaxation_m: 0.0,
                kind,
                speed_mps: v,
                amplitude_deg: 0.0,
                steady,
                index: scen.len(),
                lane: Some(d),
                frequency_hz: None,
            });
            scen.push(
                car(
                    kind,
                    v,
                    &format!("DoubleLaneChange(x_m: 0.0, y_m: 0.0, vehicle_width_m: {CAR_WIDTH_M:?}, lookahead_m: {lookahead:?})"),
                    (20.0 + d.section_starts_m()[5] + 10.0) / v,
                    0.0,
                    &format!("lane_change_{tag}"),
                )?
                .edited(|f| {
                    f.start.x_m = -20.0;
                    f.start.gamma_deg = Some(0.0);
                })?,
            );
        }
    }
    analyse_plan(&scen, plan)
}

/// Simulates `scen` and reads each planned manoeuvre: k of its steady
/// turn, then the manoeuvre analysed with that k and with its own.
fn analyse_plan(scen: &[Scenario], plan: Vec<Planned>) -> Result<Vec<TransientRun>> {
    let traces = simulate_all(scen)?;
    // k of each steady turn, then each manoeuvre analysed twice.
    let mut traces: Vec<Option<Trace>> = traces.into_iter().map(Some).collect();
    let steady_k = |i: usize, traces: &mut Vec<Option<Trace>>| -> Result<(f64, f64)> {
        let o = analyse_trace(&scen[i], traces[i].take().unwrap_or_default())
            .map_err(crate::Error::from)?;
        Ok((
            o.summary.k_alpha.unwrap_or(0.0),
            o.summary.k_beta.unwrap_or(0.0),
        ))
    };
    let mut ks = vec![None; scen.len()];
    let mut runs = Vec::new();
    for p in plan {
        if ks[p.steady].is_none() {
            ks[p.steady] = Some(steady_k(p.steady, &mut traces)?);
        }
        let k = ks[p.steady].unwrap_or((0.0, 0.0));
        let s = &scen[p.index];
        let trace = traces[p.index].take().unwrap_or_default();
        let oos = analyse_trace(
            &s.edited(|f| {
                f.analysis.k_alpha = Some(k.0);
                f.analysis.k_beta = Some(k.1);
            })?,
            trace,
        )
        .map_err(crate::Error::from)?;
        let ins = analyse_trace(
            &s.edited(|f| f.analysis.steady_after_s = Some(0.0))?,
            oos.trace,
        )
        .map_err(crate::Error::from)?;
        let figures = match (&p.lane, p.frequency_hz) {
            (Some(d), _) => lane_figures(d, &ins.trace),
            (None, Some(f)) => sine_figures(f, &ins.trace),
            (None, None) => step_figures(p.kind, p.amplitude_deg, &ins.trace),
        };
        runs.push(TransientRun {
            manoeuvre: p.manoeuvre,
            kind: p.kind,
            speed_mps: p.speed_mps,
            amplitude_deg: p.amplitude_deg,
            relaxation_m: p.relaxation_m,
            k_steady: k,
            out_of_sample: oos.summary,
            in_sample: ins.summary,
            figures,
        });
    }
    Ok(runs)
}

/// Relaxation lengths σ of the tyre-lag study (m): 0 (the reference car)
/// and passenger-car values (0.3–0.7 m, Pacejka 2006, §7.2).
pub const RELAXATION_M: [f64; 3] = [0.0, 0.3, 0.6];

/// The 1 Hz sine steer of AS at the anchor speed with tyres of each
/// relaxation length in [`RELAXATION_M`], each with its own steady turn.
pub fn relaxation() -> Result<Vec<TransientRun>> {
    let (kind, v, f) = (GeometryKind::Ackermann, QUICK_SPEED_MPS, 1.0);
    let amp = steering_for_accel_deg(kind, v, LAT_ACCEL_MPS2);
    let mut scen = Vec::new();
    let mut plan = Vec::new();
    for sigma in RELAXATION_M {
        let steady = scen.len();
        scen.push(car_lagged(
            kind,
            v,
            &format!("AngleDeg({amp:?})"),
            12.0,
            6.0,
            &format!("steady_sigma_{sigma}"),
            sigma,
        )?);
        plan.push(Planned {
            manoeuvre: format!("sine {f} Hz"),
            relaxation_m: sigma,
            kind,
            speed_mps: v,
            amplitude_deg: amp,
            steady,
            index: scen.len(),
            lane: None,
            frequency_hz: Some(f),
        });
        scen.push(car_lagged(
            kind,
            v,
            &format!("SineSteer(amplitude_deg: {amp:?}, frequency_hz: {f:?}, periods: {SINE_PERIODS:?}, start_s: {START_S:?})"),
            START_S + SINE_PERIODS / f + 2.0,
            0.0,
            &format!("sine_sigma_{sigma}"),
            sigma,
        )?);
    }
    analyse_plan(&scen, plan)
}

/// One articulation swing and its slip against atan(l₁ γ̇ / V).
#[derive(Debug, Clone)]
pub struct Swing {
    /// "reference car" or "loader".
    pub vehicle: &'static str,
    /// l₁ (m).
    pub l1_m: f64,
    /// Speed (m/s).
    pub speed_mps: f64,
    /// Commanded |γ̇| (deg/s).
    pub rate_degps: f64,
    /// Mean measured |γ̇| over the constant-rate parts (deg/s).
    pub rate_measured_degps: f64,
    /// Mean α·sgn γ̇ there (deg).
    pub alpha_deg: f64,
    /// Mean β·sgn γ̇ there (deg).
    pub beta_deg: f64,
    /// Mean atan(l₁ |γ̇| / V) there (deg), measured γ̇ and V.
    pub expected_deg: f64,
    /// Mean |l₁ γ̇ / (l₁ cos γ + l₂)| there (deg/s): the yaw rate that eq.
    /// (4)'s γ̇ term carries, which a model without it would owe to slip.
    pub gamma_rate_term_degps: f64,
    /// The run's summary (k fitted over its second half).
    pub summary: Summary,
}

/// Constant-rate samples of a swing: |γ̇| above 80 % of the command and
/// |γ| inside 80 % of the amplitude.
fn constant_rate(s: &Sample, rate_radps: f64, amp_rad: f64) -> bool {
    s.kin.gamma_rate_radps.abs() > 0.8 * rate_radps && s.kin.gamma_rad.abs() < 0.8 * amp_rad
}

/// The swings: the reference car's RS at `speeds` × `rates`, and the loader
/// of `mine_turn.ron` (its patches removed: wet concrete, μ 0.55,
/// everywhere) at `speeds` × `lhd_rates`.
pub fn swings(
    scenarios_dir: &Path,
    speeds: &[f64],
    rates: &[f64],
    lhd_rates: &[f64],
) -> Result<Vec<Swing>> {
    let lhd = crate::scenario::load(&scenarios_dir.join("mine_turn.ron"))?;
    let mut scen = Vec::new();
    let mut meta = Vec::new();
    let steering = |rate: f64| SteeringFile::Swing {
        amplitude_deg: SWING_DEG,
        rate_degps: rate,
        start_s: START_S,
        swings: 2,
    };
    for &v in speeds {
        for &rate in rates {
            let duration = START_S + 5.0 * SWING_DEG / rate + 1.0;
            let s = car(
                GeometryKind::Articulated,
                v,
                "AngleDeg(0.0)",
                duration,
                duration / 2.0,
                &format!("swing_car_{v}_{rate}"),
            )?
            .edited(|f| f.driver.steering = steering(rate))?;
            scen.push(s);
            meta.push(("reference car", rate));
        }
        for &rate in lhd_rates {
            let duration = START_S + 5.0 * SWING_DEG / rate + 1.0;
            scen.push(lhd.edited(|f| {
                f.name = format!("swing_loader_{v}_{rate}");
                f.duration_s = duration;
                f.driver.steering = steering(rate);
                f.driver.speed = SpeedSpec::Constant(v);
                f.start = Default::default();
                f.start.gamma_deg = Some(0.0);
                f.terrain.patches.clear();
                f.terrain.rough_floor = None;
                f.analysis.steady_after_s = Some(duration / 2.0);
            })?);
            meta.push(("loader", rate));
        }
    }
    let traces = simulate_all(&scen)?;
    scen.iter()
        .zip(traces)
        .zip(meta)
        .map(|((s, trace), (vehicle, rate))| {
            let Geometry::Articulated { l1_m, l2_m } = s.vehicle().geometry else {
                unreachable!("swings are articulated")
            };
            let (rate_rad, amp_rad) = (rate.to_radians(), SWING_DEG.to_radians());
            let part: Vec<&Sample> = trace
                .samples
                .iter()
                .filter(|x| x.t_s > START_S && constant_rate(x, rate_rad, amp_rad))
                .collect();
            let sign = |x: &Sample| x.kin.gamma_rate_radps.signum();
            let out = Swing {
                vehicle,
                l1_m,
                speed_mps: mean(part.iter().map(|x| x.kin.v_mps)),
                rate_degps: rate,
                rate_measured_degps: mean(part.iter().map(|x| x.kin.gamma_rate_radps.abs()))
                    .to_degrees(),
                alpha_deg: mean(part.iter().map(|x| sign(x) * x.kin.alpha_rad)).to_degrees(),
                beta_deg: mean(part.iter().map(|x| sign(x) * x.kin.beta_rad)).to_degrees(),
                expected_deg: mean(
                    part.iter()
                        .map(|x| (l1_m * x.kin.gamma_rate_radps.abs() / x.kin.v_mps).atan()),
                )
                .to_degrees(),
                gamma_rate_term_degps: mean(part.iter().map(|x| {
                    (l1_m * x.kin.gamma_rate_radps / (l1_m * x.kin.gamma_rad.cos() + l2_m)).abs()
                }))
                .to_degrees(),
                summary: analyse_trace(s, trace).map_err(crate::Error::from)?.summary,
            };
            Ok(out)
        })
        .collect()
}

/// kinematic_replay.md's `transient_ackermann` percentage model, taken
/// apart: k as that report fits it (t ≥ 16 s: γ = 2° at 9 m/s), k of
/// steady turns at 5 and 9 m/s, the bicycle model's k ratio, and the
/// percentage model's final error with each k.
#[derive(Debug, Clone)]
pub struct Explanation {
    /// Final error of the ideal model (m).
    pub ideal_m: f64,
    /// Final error with k fitted on t ≥ 16 s (m), and that k.
    pub committed: (f64, (f64, f64)),
    /// Final error with k fitted over the whole run (m), and that k.
    pub whole_run: (f64, (f64, f64)),
    /// Final error with k of a steady 8° turn at 5 m/s (m), and that k.
    pub steady_5: (f64, (f64, f64)),
    /// k of a steady 2° turn at 9 m/s.
    pub steady_9: (f64, f64),
    /// k_α(9 m/s)/k_α(5 m/s) of the linear bicycle model,
    /// (81/25)(L + 25 K)/(L + 81 K).
    pub bicycle_ratio: f64,
    /// Share of the distance driven at 5 m/s (t < 10 s).
    pub share_at_5: f64,
    /// Share of Σ γ² (the fit's weight) in t ≥ 16 s and over the run with V ≥ 8.
    pub fit_weight_fast: f64,
}

/// Builds the [`Explanation`].
pub fn explain() -> Result<Explanation> {
    let kind = GeometryKind::Ackermann;
    let s = transient_scenario(kind)?;
    let scen = vec![
        s.clone(),
        car(kind, 5.0, "AngleDeg(8.0)", 12.0, 6.0, "steady_as_5_8deg")?,
        car(kind, 9.0, "AngleDeg(2.0)", 12.0, 6.0, "steady_as_9_2deg")?,
    ];
    let mut traces = simulate_all(&scen)?.into_iter();
    let mut next = || traces.next().unwrap_or_default();
    let t = next();
    let k_of = |sum: &Summary| (sum.k_alpha.unwrap_or(0.0), sum.k_beta.unwrap_or(0.0));
    let k5 = k_of(
        &analyse_trace(&scen[1], next())
            .map_err(crate::Error::from)?
            .summary,
    );
    let k9 = k_of(
        &analyse_trace(&scen[2], next())
            .map_err(crate::Error::from)?
            .summary,
    );
    let committed = analyse_trace(&s, t).map_err(crate::Error::from)?;
    let whole = analyse_trace(
        &s.edited(|f| f.analysis.steady_after_s = Some(0.0))?,
        committed.trace.clone(),
    )
    .map_err(crate::Error::from)?;
    let given = analyse_trace(
        &s.edited(|f| {
            f.analysis.k_alpha = Some(k5.0);
            f.analysis.k_beta = Some(k5.1);
        })?,
        committed.trace.clone(),
    )
    .map_err(crate::Error::from)?;
    let car = VehicleParams::car(kind, 5.0, "");
    let l = car.wheelbase_m;
    let k = understeer_gradient(
        car.mass_kg,
        l,
        car.cg_ahead_of_rear_m,
        2.0 * CAR_CF,
        2.0 * CAR_CR,
    );
    let samples = &committed.trace.samples;
    let dist = |pred: &dyn Fn(&Sample) -> bool| {
        samples
            .windows(2)
            .filter(|w| pred(&w[0]))
            .map(|w| (w[1].kin.x_m - w[0].kin.x_m).hypot(w[1].kin.y_m - w[0].kin.y_m))
            .sum::<f64>()
    };
    let g2 = |pred: &dyn Fn(&Sample) -> bool| {
        samples
            .iter()
            .filter(|x| pred(x))
            .map(|x| x.kin.gamma_rad.powi(2))
            .sum::<f64>()
    };
    let sum = |o: &crate::pipeline::Outcome| o.summary.percentage_final_error_m.unwrap_or(f64::NAN);
    Ok(Explanation {
        ideal_m: committed.summary.ideal_final_error_m,
        committed: (sum(&committed), k_of(&committed.summary)),
        whole_run: (sum(&whole), k_of(&whole.summary)),
        steady_5: (sum(&given), k5),
        steady_9: k9,
        bicycle_ratio: (81.0 / 25.0) * (l + 25.0 * k) / (l + 81.0 * k),
        share_at_5: dist(&|x| x.t_s < 10.0) / dist(&|_| true),
        fit_weight_fast: g2(&|x| x.kin.v_mps >= 8.0) / g2(&|_| true),
    })
}

/// Builds the report.
pub fn report(scenarios_dir: &Path, size: Size) -> Result<Report> {
    let mut rep = Report {
        name: "transients".into(),
        ..Default::default()
    };
    let speeds = size.pick(SPEEDS_MPS.to_vec(), vec![QUICK_SPEED_MPS]);
    let runs = manoeuvres(&speeds)?;
    let sw = swings(
        scenarios_dir,
        &size.pick(SWING_SPEEDS_MPS.to_vec(), vec![QUICK_SWING.0]),
        &size.pick(SWING_RATES_DEGPS.to_vec(), vec![QUICK_SWING.1]),
        &size.pick(LHD_SWING_RATES_DEGPS.to_vec(), vec![]),
    )?;
    let ex = explain()?;
    let lag = relaxation()?;
    write_report(&mut rep, &runs, &sw, &ex, &lag)?;
    Ok(rep)
}

/// "a–b unit", or "a unit" where the range is one value.
fn span(lo: f64, hi: f64, digits: usize, unit: &str) -> String {
    if fixed(lo, digits) == fixed(hi, digits) {
        format!("{}{unit}", fixed(lo, digits))
    } else {
        format!("{}–{}{unit}", fixed(lo, digits), fixed(hi, digits))
    }
}

fn pct(s: &Summary) -> f64 {
    s.percentage_final_error_m.unwrap_or(f64::NAN)
}

fn write_report(
    rep: &mut Report,
    runs: &[TransientRun],
    sw: &[Swing],
    ex: &Explanation,
    lag: &[TransientRun],
) -> Result<()> {
    // Keys: the anchor speed's runs and the anchor swing, which both sizes make.
    for r in runs.iter().filter(|r| r.speed_mps == QUICK_SPEED_MPS) {
        let k = r.key();
        rep.keys.push((
            format!("{k}_ideal_final_error_m"),
            r.in_sample.ideal_final_error_m,
        ));
        rep.keys.push((
            format!("{k}_percentage_steady_k_final_error_m"),
            pct(&r.out_of_sample),
        ));
        rep.keys.push((
            format!("{k}_percentage_own_k_final_error_m"),
            pct(&r.in_sample),
        ));
        for (name, v) in &r.figures {
            rep.keys.push((format!("{k}_{name}"), *v));
        }
    }
    for s in sw.iter().filter(|s| {
        s.vehicle == "reference car"
            && (s.speed_mps - QUICK_SWING.0).abs() < 0.05
            && s.rate_degps == QUICK_SWING.1
    }) {
        rep.keys.push(("swing_car_alpha_deg".into(), s.alpha_deg));
        rep.keys.push(("swing_car_beta_deg".into(), s.beta_deg));
        rep.keys
            .push(("swing_car_expected_deg".into(), s.expected_deg));
    }
    for r in lag {
        let k = format!("relaxation_{}", r.relaxation_m);
        for name in ["alpha_lag_deg", "beta_lag_deg", "k_alpha_dynamic"] {
            rep.keys.push((format!("{k}_{name}"), r.figure(name)));
        }
        rep.keys.push((
            format!("{k}_percentage_steady_k_final_error_m"),
            pct(&r.out_of_sample),
        ));
    }
    rep.keys
        .push(("explain_ideal_final_error_m".into(), ex.ideal_m));
    rep.keys
        .push(("explain_committed_final_error_m".into(), ex.committed.0));
    rep.keys
        .push(("explain_committed_k_alpha".into(), ex.committed.1 .0));
    rep.keys
        .push(("explain_steady5_final_error_m".into(), ex.steady_5.0));
    rep.keys
        .push(("explain_whole_run_final_error_m".into(), ex.whole_run.0));

    // The manoeuvre table.
    let header = [
        "manoeuvre",
        "geometry",
        "V (m/s)",
        "γ amplitude (deg)",
        "distance (m)",
        "ideal (m)",
        "percentage, steady-turn k (m)",
        "percentage, own k (m)",
        "replay (m)",
        "steady k_α",
        "steady k_β",
        "own k_α",
        "own k_β",
    ];
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|r| {
            let (ka, kb) = (
                r.in_sample.k_alpha.unwrap_or(f64::NAN),
                r.in_sample.k_beta.unwrap_or(f64::NAN),
            );
            vec![
                r.manoeuvre.clone(),
                r.kind.abbreviation().into(),
                fixed(r.speed_mps, 0),
                if r.amplitude_deg > 0.0 {
                    fixed(r.amplitude_deg, 2)
                } else {
                    "path".into()
                },
                fixed(r.in_sample.distance_m, 1),
                fixed(r.in_sample.ideal_final_error_m, 3),
                fixed(pct(&r.out_of_sample), 3),
                fixed(pct(&r.in_sample), 3),
                format!("{:.1e}", r.in_sample.replay_final_error_m),
                fixed(r.k_steady.0, 4),
                fixed(r.k_steady.1, 4),
                fixed(ka, 4),
                fixed(kb, 4),
            ]
        })
        .collect();
    rep.files
        .push(("manoeuvres.csv".into(), csv_text(&header, &rows)));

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
                    fixed(r.speed_mps, 0),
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
    rep.files
        .push(("step.csv".into(), csv_text(&step_h, &step_rows)));
    let (sine_h, sine_rows) = fig_table(
        &|r| r.manoeuvre.starts_with("sine"),
        &[
            ("k_alpha_dynamic", "α/γ amplitude", 4),
            ("alpha_lag_deg", "α lag (deg)", 1),
            ("k_beta_dynamic", "β/γ amplitude", 4),
            ("beta_lag_deg", "β lag (deg)", 1),
        ],
    );
    rep.files
        .push(("sine.csv".into(), csv_text(&sine_h, &sine_rows)));
    let (lane_h, lane_rows) = fig_table(
        &|r| r.manoeuvre == "lane change",
        &[
            ("gamma_max_deg", "largest γ (deg)", 2),
            ("lat_accel_max_mps2", "largest a_y (m/s²)", 2),
            ("deviation_max_m", "largest deviation (m)", 3),
            ("cone_clearance_min_m", "smallest cone clearance (m)", 3),
        ],
    );
    rep.files
        .push(("lane_change.csv".into(), csv_text(&lane_h, &lane_rows)));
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
    rep.files
        .push(("swing.csv".into(), csv_text(&swing_h, &swing_rows)));

    // Figures from the runs.
    let ratio = |a: f64, b: f64| a / b;
    let out_ratios: Vec<f64> = runs
        .iter()
        .map(|r| ratio(pct(&r.out_of_sample), r.in_sample.ideal_final_error_m))
        .collect();
    let in_ratios: Vec<f64> = runs
        .iter()
        .map(|r| ratio(pct(&r.in_sample), r.in_sample.ideal_final_error_m))
        .collect();
    let range = |xs: &[f64]| {
        let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    // The smallest and largest of `f` over some runs.
    let range_of = |rs: &[&TransientRun], f: &dyn Fn(&TransientRun) -> f64| {
        range(&rs.iter().map(|r| f(r)).collect::<Vec<_>>())
    };
    let worse = |xs: &[f64]| xs.iter().filter(|&&x| x > 1.0).count();
    let step_err: Vec<f64> = runs
        .iter()
        .filter(|r| r.manoeuvre == "step")
        .map(|r| r.figure("yaw_rate_steady_degps") / r.figure("yaw_rate_bicycle_degps") - 1.0)
        .collect();
    let sines: Vec<&TransientRun> = runs
        .iter()
        .filter(|r| r.manoeuvre.starts_with("sine"))
        .collect();
    let (alag_lo, alag_hi) = range_of(&sines, &|r| r.figure("alpha_lag_deg"));
    let (blag_lo, blag_hi) = range_of(&sines, &|r| r.figure("beta_lag_deg"));
    let dyn_ratio: Vec<f64> = sines
        .iter()
        .map(|r| r.figure("k_alpha_dynamic") / r.k_steady.0)
        .collect();
    let dyn_ratio_b: Vec<f64> = sines
        .iter()
        .map(|r| r.figure("k_beta_dynamic") / r.k_steady.1)
        .collect();
    let speeds: Vec<f64> = {
        let mut v: Vec<f64> = runs.iter().map(|r| r.speed_mps).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let speed_text = span(
        speeds.first().copied().unwrap_or(0.0),
        speeds.last().copied().unwrap_or(0.0),
        0,
        " m/s",
    );

    let mut md = String::new();
    let _ = writeln!(md, "# Transient manoeuvres\n");
    let _ = writeln!(md, "Does the paper's slip-as-percentage model (α = k_α γ, β = k_β γ) hold along transients? The reference car of the other reports (1500 kg, L = 2.6 m, CG 1.43 m ahead of the rear axle, linear load-sensitive tyres of 100/120 kN/rad per axle, μ = 1; RS with l₁ = l₂ = 1.3 m) as AS, RS and ES runs an ISO 7401 step steer and sine steer (sized for a steady 4 m/s²; step at {STEP_RATE_DEGPS} deg/s from t = {START_S} s; {SINE_PERIODS} periods at 0.5 and 1 Hz) and the ISO 3888-1 double lane change (sections 15/30/25/25/15 m, lanes 1.1 w + 0.25, 1.2 w + 0.25, 1.3 w + 0.25 m for w = {CAR_WIDTH_M} m, lane 3 offset 3.5 m; a half-cosine centre line followed by pure pursuit with look-ahead max(0.6 V, 4 m)) at {speed_text}; RS also swings its frames ±{SWING_DEG}° at walking pace, as does the 46 t loader of `scenarios/mine_turn.ron`. Each manoeuvre is one physics trace scored three ways: ideal dead reckoning (eq. (2)/(4)/(6)), the percentage model with k fitted on a steady turn of the same vehicle at the same speed (out of sample) and with k fitted on the manoeuvre itself (least squares over the whole run, in sample), and the replay of the measured slip. Errors are final position errors of the rear-axle midpoint. Regenerated by `cosim validate`; the building blocks are `StepSteer`, `SineSteer`, `Swing` and `DoubleLaneChange` in a scenario's `driver.steering` (`src/physics/manoeuvre.rs`, examples in `scenarios/`).\n");
    let _ = writeln!(md, "## Findings\n");
    let (olo, ohi) = range(&out_ratios);
    let (ilo, ihi) = range(&in_ratios);
    let _ = writeln!(md, "- **Out of sample the percentage model helps on every manoeuvre here: its final error is {}–{} of ignoring slip** (steady-turn k, {} runs over AS, RS, ES, {speed_text}; worse than ideal in {} of them). With k fitted on the manoeuvre itself it is {}–{} of ideal (worse in {}). Replay stays below {:.1e} m.", fixed(olo, 3), fixed(ohi, 3), runs.len(), worse(&out_ratios), fixed(ilo, 3), fixed(ihi, 3), worse(&in_ratios), runs.iter().map(|r| r.in_sample.replay_final_error_m).fold(0.0, f64::max));
    let (slo, shi) = range(&step_err);
    let worst_step = runs
        .iter()
        .filter(|r| r.manoeuvre == "step")
        .max_by(|a, b| {
            let dep = |r: &TransientRun| {
                (r.figure("yaw_rate_steady_degps") / r.figure("yaw_rate_bicycle_degps") - 1.0).abs()
            };
            dep(a).total_cmp(&dep(b))
        })
        .map_or(String::new(), |r| {
            format!(
                "{} at {} m/s, γ = {}°",
                r.kind.abbreviation(),
                fixed(r.speed_mps, 0),
                fixed(r.amplitude_deg, 1)
            )
        });
    let steps: Vec<&TransientRun> = runs.iter().filter(|r| r.manoeuvre == "step").collect();
    let (bplo, bphi) = range_of(&steps, &|r| r.figure("k_beta_max") / r.k_steady.1);
    let (aplo, aphi) = range_of(&steps, &|r| r.figure("k_alpha_max") / r.k_steady.0);
    let _ = writeln!(md, "- **Step steer settles on the linear bicycle model**: steady yaw rate within {:+.2} % to {:+.2} % of r = n V γ/(L + K V²) (K = {:.3e} rad/(m/s²), n = 2 for ES) over the 3 geometries at {speed_text} (the largest departure, {}, where the small-angle model's own error is of order γ²). On the way there the slip is no fixed share of γ: β/γ peaks at {}–{} × the steady k_β just after the ramp (the front tyres alone start the yaw), while α/γ rises without overshoot to {}–{} × k_α.", 100.0 * slo, 100.0 * shi, understeer_gradient(1500.0, 2.6, 1.43, 2.0 * CAR_CF, 2.0 * CAR_CR), worst_step, fixed(bplo, 2), fixed(bphi, 2), fixed(aplo, 3), fixed(aphi, 3));
    let (dlo, dhi) = range(&dyn_ratio);
    let (dblo, dbhi) = range(&dyn_ratio_b);
    // Pairs (vehicle, speed) whose α lags more at 1 Hz than at 0.5 Hz.
    let pairs: Vec<(&TransientRun, &TransientRun)> = sines
        .iter()
        .filter(|r| r.manoeuvre == "sine 0.5 Hz")
        .filter_map(|r| {
            sines
                .iter()
                .find(|q| {
                    q.kind == r.kind && q.speed_mps == r.speed_mps && q.manoeuvre == "sine 1 Hz"
                })
                .map(|q| (*r, *q))
        })
        .collect();
    let faster = (
        pairs
            .iter()
            .filter(|(slow, fast)| fast.figure("alpha_lag_deg") > slow.figure("alpha_lag_deg"))
            .count(),
        pairs.len(),
    );
    // The anchor run, which both sizes make, as the worked example.
    let example = sines
        .iter()
        .find(|r| {
            r.kind == GeometryKind::Ackermann
                && r.speed_mps == QUICK_SPEED_MPS
                && r.manoeuvre == "sine 1 Hz"
        })
        .map_or(String::new(), |r| {
            let (g, lag) = (r.figure("k_alpha_dynamic"), r.figure("alpha_lag_deg"));
            format!(
                "(AS, {} m/s, 1 Hz: {} × cos {}° = {} against the fitted {})",
                fixed(r.speed_mps, 0),
                fixed(g, 3),
                fixed(lag, 1),
                fixed(g * lag.to_radians().cos(), 3),
                fixed(r.in_sample.k_alpha.unwrap_or(f64::NAN), 3)
            )
        });
    let _ = writeln!(md, "- **Sine steer: α lags γ, β does not follow it either.** α lags the steering by {}° to {}° and β is shifted by {}° to {}° (negative: β leads; first harmonic over the last two periods at 0.5 and 1 Hz; α's lag is larger at 1 Hz than at 0.5 Hz for {} of {} vehicle–speed pairs); the dynamic |α|/|γ| is {}–{} × the steady k_α, |β|/|γ| {}–{} × k_β. A least-squares k over the manoeuvre is the in-phase part |α| cos φ/|γ| {example}, which is why k fitted on the sine itself does worse than the steady-turn k in {} of {} sine runs, and worse than ignoring slip in {} of them.", fixed(alag_lo, 1), fixed(alag_hi, 1), fixed(blag_lo, 1), fixed(blag_hi, 1), faster.0, faster.1, fixed(dlo, 2), fixed(dhi, 2), fixed(dblo, 2), fixed(dbhi, 2), sines.iter().filter(|r| pct(&r.in_sample) > pct(&r.out_of_sample)).count(), sines.len(), worse(&sines.iter().map(|r| pct(&r.in_sample) / r.in_sample.ideal_final_error_m).collect::<Vec<_>>()));
    if let (Some(first), Some(last)) = (lag.first(), lag.last()) {
        let _ = writeln!(md, "- **The lag is the vehicle's, not the tyres'.** The reference car's tyres have no relaxation length; giving them σ = {}–{} m (passenger-car values) moves α's lag at 1 Hz, AS, {} m/s from {}° to {}° and β's from {}° to {}°: the tyre lags its force behind the slip, while the slip's lag behind γ comes from yaw and lateral inertia. The steady-turn k still cuts the ideal error to {} of it (table under Tyre lag).", fixed(lag[1.min(lag.len() - 1)].relaxation_m, 1), fixed(last.relaxation_m, 1), fixed(first.speed_mps, 0), fixed(first.figure("alpha_lag_deg"), 1), fixed(last.figure("alpha_lag_deg"), 1), fixed(first.figure("beta_lag_deg"), 1), fixed(last.figure("beta_lag_deg"), 1), fixed(pct(&last.out_of_sample) / last.in_sample.ideal_final_error_m, 3));
    }
    let lanes: Vec<&TransientRun> = runs
        .iter()
        .filter(|r| r.manoeuvre == "lane change")
        .collect();
    let (clo, _) = range_of(&lanes, &|r| r.figure("cone_clearance_min_m"));
    let (_, ahi) = range_of(&lanes, &|r| r.figure("lat_accel_max_mps2"));
    let (lane_lo, lane_hi) = range_of(&lanes, &|r| {
        pct(&r.out_of_sample) / r.in_sample.ideal_final_error_m
    });
    let hits: Vec<String> = lanes
        .iter()
        .filter(|r| r.figure("cone_clearance_min_m") < 0.0)
        .map(|r| {
            format!(
                "{} at {} m/s by {} m",
                r.kind.abbreviation(),
                fixed(r.speed_mps, 0),
                fixed(-r.figure("cone_clearance_min_m"), 3)
            )
        })
        .collect();
    let _ = writeln!(md, "- **Double lane change**: the percentage model with the steady-turn k cuts the ideal error to {}–{} of it (largest |a_y| {} m/s²). {}", fixed(lane_lo, 3), fixed(lane_hi, 3), fixed(ahi, 2), if hits.is_empty() { format!("The pure-pursuit follower stays inside the cones (smallest clearance {} m).", fixed(clo, 3)) } else { format!("The pure-pursuit follower stays inside the cones except {} (it cuts the offset lane's corners: a cone hit, an invalid run in ISO 3888-1 terms).", hits.join(", ")) });
    let car_sw: Vec<&Swing> = sw.iter().filter(|s| s.vehicle == "reference car").collect();
    if let (Some(lo), Some(hi)) = (
        car_sw
            .iter()
            .map(|s| s.alpha_deg.abs().max(s.beta_deg.abs()))
            .reduce(f64::min),
        car_sw
            .iter()
            .map(|s| s.alpha_deg.abs().max(s.beta_deg.abs()))
            .reduce(f64::max),
    ) {
        // The other vehicles of the table (the loader), for the largest slip.
        let others_hi = sw
            .iter()
            .filter(|s| s.vehicle != "reference car")
            .map(|s| s.alpha_deg.abs().max(s.beta_deg.abs()))
            .reduce(f64::max);
        let others = others_hi.map_or(String::new(), |h| {
            format!(" (the reference car; the loader of the table below reaches {h:.4}°)")
        });
        let rates: Vec<f64> = car_sw.iter().map(|s| s.rate_degps).collect();
        let vs: Vec<f64> = car_sw.iter().map(|s| s.speed_mps).collect();
        let (elo, ehi) = range(&car_sw.iter().map(|s| s.expected_deg).collect::<Vec<_>>());
        let _ = writeln!(md, "- **RS articulation at walking pace: the slip is not atan(l₁ γ̇ / V).** Swinging at {} at {}, the measured |α|, |β| stay within {}{others} while atan(l₁|γ̇|/V) is {}: the frames follow eq. (4)'s γ̇ term (the rear frame yaws by −l₁γ̇/(l₁ cos γ + l₂)), which needs no lateral sliding of either axle; what slip there is grows with V γ̇ (the lateral acceleration of the swing), not with γ̇/V. atan(l₁ γ̇/V) is the slip of a front axle that slides sideways at l₁ γ̇ while the rear frame holds its heading — the *apparent* slip α − β that a model without the γ̇ term would need to close the path, not a tyre slip angle (table below).", span(range(&rates).0, range(&rates).1, 0, " deg/s"), span(range(&vs).0, range(&vs).1, 1, " m/s"), span(lo, hi, 4, "°"), span(elo, ehi, 1, "°"));
    }
    let _ = writeln!(md, "- **Why kinematic_replay.md's percentage model has {} m against ideal's {} m on `transient_ackermann`: k is fitted where the run is fastest.** That report fits k over t ≥ 16 s, where the car holds γ = 2° at 9 m/s; k grows as V²/(L + K V²), so that k (k_α = {}, a steady 2° turn at 9 m/s gives {}) is {} × the k of the 8° turn at 5 m/s ({}; bicycle model: {} ×) that covers {} % of the distance. Over-predicting the slip by a factor {} there, the model's error is about ({} − 1) × the slip effect, roughly twice what ignoring slip costs. With the 5 m/s steady-turn k the same trace gives {} m, and k fitted over the whole run {} m (k_α = {}). Not phase lag: with the k of a steady state at its own speed a fixed k cuts the ideal error {}-fold on this run.",
        fixed(ex.committed.0, 2), fixed(ex.ideal_m, 2), fixed(ex.committed.1 .0, 4), fixed(ex.steady_9.0, 4), fixed(ex.committed.1 .0 / ex.steady_5.1 .0, 2), fixed(ex.steady_5.1 .0, 4), fixed(ex.bicycle_ratio, 2), fixed(100.0 * ex.share_at_5, 0), fixed(ex.committed.1 .0 / ex.steady_5.1 .0, 1), fixed(ex.committed.1 .0 / ex.steady_5.1 .0, 1), fixed(ex.steady_5.0, 3), fixed(ex.whole_run.0, 3), fixed(ex.whole_run.1 .0, 4), fixed(ex.ideal_m / ex.steady_5.0, 0));
    let _ = writeln!(md, "\n**What a reviewer would ask next.** Do the lags and the steady-turn k's out-of-sample gain survive a non-linear tyre near the limit (this car stays in its linear range; the lane change at the standard's 80 km/h, where it saturates, is not run) and a loader's 1–2 m relaxation length? Does a k scheduled on speed, or a cornering compliance driven by measured yaw rate, keep its out-of-sample gain through a transient (the steady-turn k here is already per speed)? How does an estimator with a slip random walk (`src/estimate/`) track slip that lags γ by tens of degrees? Does a steady-turn k calibrated at one speed survive a speed profile, which is what broke `transient_ackermann`?\n");

    let _ = writeln!(md, "## Dead-reckoning error along each manoeuvre\n");
    md.push_str(&md_table(&header, &rows));
    let _ = writeln!(md, "\nData: `transients/manoeuvres.csv`. “Own k” is fitted over the whole manoeuvre, straight running included.\n");
    let _ = writeln!(md, "## Step steer (ISO 7401)\n");
    let _ = writeln!(md, "Steady yaw rate: mean over the last 2 s; bicycle model at the measured mean V and γ; response time from 50 % steering to 90 % of the steady yaw rate.\n");
    md.push_str(&md_table(&step_h, &step_rows));
    let _ = writeln!(md, "\n![step and sine](transients/slip.svg)\n");
    let _ = writeln!(md, "## Sine steer (ISO 7401)\n");
    let _ = writeln!(md, "First harmonic of γ, α, β over the last two periods; lag positive when the slip follows γ.\n");
    md.push_str(&md_table(&sine_h, &sine_rows));
    let _ = writeln!(md, "\n### Tyre lag\n");
    let _ = writeln!(md, "The reference car's tyres have no relaxation length, so the lags above come from the vehicle's yaw and lateral inertia alone. The same 1 Hz sine for AS at {QUICK_SPEED_MPS} m/s with a relaxation length σ (the lateral force lags the slip by σ/V):\n");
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
                fixed(pct(&r.out_of_sample), 3),
                fixed(pct(&r.in_sample), 3),
            ]
        })
        .collect();
    md.push_str(&md_table(&lag_h, &lag_rows));
    rep.files
        .push(("relaxation.csv".into(), csv_text(&lag_h, &lag_rows)));
    let _ = writeln!(md, "\n## Double lane change (ISO 3888-1)\n");
    let _ = writeln!(md, "Over sections 1–5; deviation of the rear-axle midpoint from the centre line, clearance to the cone lines of lanes 1, 3, 5.\n");
    md.push_str(&md_table(&lane_h, &lane_rows));
    let _ = writeln!(md, "\n## RS articulation swing\n");
    let _ = writeln!(md, "γ from 0 to +{SWING_DEG}°, then two sweeps between ±{SWING_DEG}° at constant rate; means over the constant-rate parts (|γ̇| > 80 % of the command, |γ| < 80 % of the amplitude), slip signed by γ̇. The loader's actuator is limited to 12 deg/s.\n");
    md.push_str(&md_table(&swing_h, &swing_rows));
    let _ = writeln!(md, "\n## The transient_ackermann percentage model\n");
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
    md.push_str(&md_table(&ex_h, &ex_rows));
    let _ = writeln!(md, "\nSpeed 5 m/s to 10 s, 9 m/s from 14 s; {} % of Σγ² (the fit's weight over the whole run) lies at V ≥ 8 m/s.", fixed(100.0 * ex.fit_weight_fast, 0));
    rep.files
        .push(("explanation.csv".into(), csv_text(&ex_h, &ex_rows)));
    rep.files.push(("slip.svg".into(), slip_chart(runs)?));
    rep.markdown = md;
    Ok(())
}

/// Two panels for AS at the anchor speed: α/γ and β/γ after the step's
/// ramp against the steady k; α and k_α γ along the 1 Hz sine.
fn slip_chart(runs: &[TransientRun]) -> Result<String> {
    // The traces are not kept; rerun the two anchor manoeuvres (cheap).
    let kind = GeometryKind::Ackermann;
    let v = QUICK_SPEED_MPS;
    let amp = steering_for_accel_deg(kind, v, LAT_ACCEL_MPS2);
    let scen = vec![
        car(kind, v, &format!("StepSteer(amplitude_deg: {amp:?}, rate_degps: {STEP_RATE_DEGPS:?}, start_s: {START_S:?})"), START_S + 4.0, 0.0, "step_plot")?,
        car(kind, v, &format!("SineSteer(amplitude_deg: {amp:?}, frequency_hz: 1.0, periods: {SINE_PERIODS:?}, start_s: {START_S:?})"), START_S + SINE_PERIODS + 1.0, 0.0, "sine_plot")?,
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
