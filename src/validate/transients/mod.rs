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

mod findings;
mod render;

pub use findings::{
    Anchors, ExplainFindings, Findings, LagAnchor, LaneFindings, RunAnchor, Scores, SineFindings,
    Span, StandardSpeed, StepFindings, SwingAnchor, SwingFindings, Tables,
};

use std::path::Path;

use rayon::prelude::*;
use serde::Serialize;

use super::kinematic_replay::transient_scenario;
use super::theory::understeer_gradient;
use super::vehicles::{VehicleParams, CAR_CF, CAR_CR};
use super::{Report, Size};
use crate::analysis::Summary;
use crate::format::fixed;
use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::Geometry;
use crate::physics::driver::SpeedSpec;
use crate::physics::manoeuvre::DoubleLaneChange;
use crate::pipeline::{analyse_trace, settings, simulate_batch, RunFailure};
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
    /// Final error of the percentage model with the steady turn's k (m).
    pub steady_k_final_error_m: f64,
    /// The run with k fitted over the whole transient.
    pub in_sample: Summary,
    /// Manoeuvre-specific figures, by name.
    pub figures: Vec<(&'static str, f64)>,
    /// RMS of each model's position error along the run (m).
    pub rms: Rms,
}

/// RMS of the position error along a run (m): unlike the final error, it
/// does not depend on where in a sine's phase the run happens to end.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rms {
    /// Ideal dead reckoning.
    pub ideal_m: f64,
    /// The percentage model with the steady-turn k.
    pub steady_k_m: f64,
    /// The percentage model with k fitted on the run.
    pub own_k_m: f64,
    /// The replay of the measured slip.
    pub replay_m: f64,
}

/// RMS of the percentage model's error of an analysis (m); NaN without one.
fn pct_rms(a: &crate::analysis::Analysis) -> f64 {
    a.paths
        .percentage
        .as_ref()
        .map_or(f64::NAN, |m| rms(&m.error_m))
}

/// RMS of `e` (m); NaN for no samples.
fn rms(e: &[f64]) -> f64 {
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

impl TransientRun {
    /// A figure by name (NaN if absent, which the tables show as "—").
    pub fn figure(&self, name: &str) -> f64 {
        self.figures
            .iter()
            .find(|f| f.0 == name)
            .map_or(f64::NAN, |f| f.1)
    }

    /// Key of the run at the anchor speed: "sine_1_hz_as".
    fn key(&self) -> String {
        format!(
            "{}_{}",
            self.manoeuvre.replace([' ', '.'], "_"),
            self.kind.abbreviation().to_lowercase(),
        )
        .to_lowercase()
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
    let car = VehicleParams::car(kind, v, SteeringFile::AngleDeg(0.0));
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

/// ISO 7401 step steer to `amp` (deg) at [`STEP_RATE_DEGPS`] from [`START_S`].
fn step_steer(amp: f64) -> SteeringFile {
    SteeringFile::StepSteer {
        amplitude_deg: amp,
        rate_degps: STEP_RATE_DEGPS,
        start_s: START_S,
    }
}

/// ISO 7401 sine steer of amplitude `amp` (deg) at `f` (Hz), for
/// [`SINE_PERIODS`] periods from [`START_S`].
fn sine_steer(amp: f64, f: f64) -> SteeringFile {
    SteeringFile::SineSteer {
        amplitude_deg: amp,
        frequency_hz: f,
        periods: SINE_PERIODS,
        start_s: START_S,
    }
}

/// The reference car's scenario for `kind` at `v` with `steering` for
/// `duration_s`, the steady part from `steady_after_s`.
fn car(
    kind: GeometryKind,
    v: f64,
    steering: SteeringFile,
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
    steering: SteeringFile,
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
            *t.relaxation_length_m_mut() = sigma_m;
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
                SteeringFile::AngleDeg(amp),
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
                step_steer(amp),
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
                    sine_steer(amp, f),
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
                    SteeringFile::DoubleLaneChange {
                        x_m: 0.0,
                        y_m: 0.0,
                        vehicle_width_m: CAR_WIDTH_M,
                        lookahead_m: lookahead,
                    },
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
        // The percentage model with the steady turn's k, through the
        // analysis itself: a scenario's `analysis.k_*` is range-checked for
        // user input (|k| ≤ 2), and ES's steady k_β at 80 km/h exceeds it.
        let oos = crate::analysis::analyse(
            &s.vehicle().geometry,
            &trace.samples,
            s.analysis().steady_after_s,
            Some(k.0),
            Some(k.1),
        )
        .map_err(crate::Error::from)?;
        let oos_rms = pct_rms(&oos);
        let ins = analyse_trace(&s.edited(|f| f.analysis.steady_after_s = Some(0.0))?, trace)
            .map_err(crate::Error::from)?;
        let rms = Rms {
            ideal_m: rms(&ins.analysis.paths.ideal.error_m),
            steady_k_m: oos_rms,
            own_k_m: pct_rms(&ins.analysis),
            replay_m: rms(&ins.analysis.paths.replay.error_m),
        };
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
            steady_k_final_error_m: oos
                .paths
                .percentage
                .as_ref()
                .map_or(f64::NAN, |m| m.final_error_m()),
            in_sample: ins.summary,
            figures,
            rms,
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
            SteeringFile::AngleDeg(amp),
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
            sine_steer(amp, f),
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
                steering(rate),
                duration,
                duration / 2.0,
                &format!("swing_car_{v}_{rate}"),
            )?;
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
        car(
            kind,
            5.0,
            SteeringFile::AngleDeg(8.0),
            12.0,
            6.0,
            "steady_as_5_8deg",
        )?,
        car(
            kind,
            9.0,
            SteeringFile::AngleDeg(2.0),
            12.0,
            6.0,
            "steady_as_9_2deg",
        )?,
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
    let car = VehicleParams::car(kind, 5.0, SteeringFile::AngleDeg(0.0));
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

/// The speed ISO 7401 and ISO 3888-1 specify for passenger cars (m/s):
/// 80 km/h.
pub const STANDARD_SPEED_MPS: f64 = 80.0 / 3.6;

const TITLE: &str = "Transient manoeuvres";

/// Builds the report.
pub fn report(scenarios_dir: &Path, size: Size) -> Result<Report> {
    let mut speeds = size.pick(SPEEDS_MPS.to_vec(), vec![QUICK_SPEED_MPS]);
    if size == Size::Full {
        speeds.push(STANDARD_SPEED_MPS);
    }
    let runs = manoeuvres(&speeds)?;
    let sw = swings(
        scenarios_dir,
        &size.pick(SWING_SPEEDS_MPS.to_vec(), vec![QUICK_SWING.0]),
        &size.pick(SWING_RATES_DEGPS.to_vec(), vec![QUICK_SWING.1]),
        &size.pick(LHD_SWING_RATES_DEGPS.to_vec(), vec![]),
    )?;
    let ex = explain()?;
    let lag = relaxation()?;
    let anchors = findings::anchors(&runs, &sw, &ex, &lag)?;
    if size == Size::Quick {
        return Ok(Report::quick("transients", TITLE, &anchors));
    }
    // The tables first: slip.svg reruns two manoeuvres, and a failure
    // there is reported before the findings' own.
    let (tables, files) = render::tables(&runs, &sw, &ex, &lag)?;
    let findings = findings::findings(anchors, &runs, &sw, &lag, tables)?;
    render::write(findings, files)
}

fn pct(s: &Summary) -> f64 {
    s.percentage_final_error_m.unwrap_or(f64::NAN)
}

/// Steady yaw rate over the bicycle model's, minus 1, of a step run.
fn yaw_rate_error(r: &TransientRun) -> f64 {
    r.figure("yaw_rate_steady_degps") / r.figure("yaw_rate_bicycle_degps") - 1.0
}

fn speed_cell(v: f64) -> String {
    if v.fract() == 0.0 {
        fixed(v, 0)
    } else {
        fixed(v, 1)
    }
}
