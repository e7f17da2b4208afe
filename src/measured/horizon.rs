//! Prediction over horizons. Open loop over a lap of kilometres, any yaw
//! error grows into hundreds of metres of path error, which then says
//! nothing about the model. So every model is restarted from the log's
//! state every H seconds and scored by its position error at the end of
//! each horizon — the error a predictive controller or a dead-reckoning
//! filter between fixes would see:
//!
//! * **physics** — the scenario's vehicle, started at the log's pose of
//!   the rear-axle midpoint, its body velocity there and its yaw rate
//!   ([`window_scenario`]), driven by the log's steering command and speed
//!   over the horizon; the horizons of a log run as batches in shared
//!   rapier worlds, so all of them cost about one open-loop pass;
//! * **kinematic** — the paper's ideal model, eq. (2)/(4)/(6), from the
//!   log's pose with the log's V and γ;
//! * **percentage** — eq. (1)/(3)/(5) with α = k_α γ, β = k_β γ, and the
//!   speed-linear variant α = (k_α + k_α,V V) γ ([`PercentageLaw`]).
//!
//! Horizons start at log samples, one after another without overlap; a
//! horizon whose start is slower than the spec's `min_speed_mps` (a
//! standstill, where every model is exact) is left out.

use crate::kinematics::{DeadReckoner, Geometry, InputSample, Pose, SlipInputs, SlipMode};
use crate::log::LogSpec;
use crate::physics::driver::SpeedSpec;
use crate::scenario::file::{BodyVelocityFile, SteeringFile};
use crate::scenario::Scenario;
use crate::trace::Trace;
use crate::Result;

use super::drive::DRIVEN_OUTPUT_S;
use super::MeasuredLog;

/// A slip law of the paper's kinematic models: (α, β) (rad) from the
/// rear-axle speed V (m/s) and the steering angle γ (rad).
pub trait SlipLaw: Sync {
    /// The slip angles (α, β) (rad).
    fn slip_rad(&self, v_mps: f64, gamma_rad: f64) -> (f64, f64);
}

impl SlipLaw for PercentageLaw {
    fn slip_rad(&self, v_mps: f64, gamma_rad: f64) -> (f64, f64) {
        PercentageLaw::slip_rad(self, v_mps, gamma_rad)
    }
}

/// The cornering compliance (Gillespie 1992, §6; Milliken & Milliken
/// 1995, §5.4): α = D_r a_y, β = D_f a_y, with the lateral acceleration
/// a_y = V θ̇ its own: in the small-angle single-track kinematics θ̇ =
/// V (γ − β + α)/L, so θ̇ = V γ / (L + (D_f − D_r) V²) — the understeer
/// gradient K = D_f − D_r.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Compliance {
    /// D_r (rad per m/s²).
    pub rear_rad_per_mps2: f64,
    /// D_f (rad per m/s²).
    pub front_rad_per_mps2: f64,
    /// Wheelbase L (m).
    pub wheelbase_m: f64,
}

impl SlipLaw for Compliance {
    fn slip_rad(&self, v_mps: f64, gamma_rad: f64) -> (f64, f64) {
        let v2 = v_mps * v_mps;
        let den = self.wheelbase_m + (self.front_rad_per_mps2 - self.rear_rad_per_mps2) * v2;
        if den.abs() < 1e-9 {
            return (0.0, 0.0);
        }
        let a_y = v2 * gamma_rad / den;
        (self.rear_rad_per_mps2 * a_y, self.front_rad_per_mps2 * a_y)
    }
}

impl Compliance {
    /// D_r and D_f fitted by least squares to `(a_y, α, β)` samples,
    /// through the origin; `None` without lateral acceleration.
    pub fn fit(samples: impl Iterator<Item = (f64, f64, f64)>, wheelbase_m: f64) -> Option<Self> {
        let (mut aa, mut ra, mut fa) = (0.0, 0.0, 0.0);
        for (a, r, f) in samples {
            aa += a * a;
            ra += r * a;
            fa += f * a;
        }
        (aa > 1e-12).then(|| Self {
            rear_rad_per_mps2: ra / aa,
            front_rad_per_mps2: fa / aa,
            wheelbase_m,
        })
    }
}

/// The percentage model of the paper, with an optional speed slope:
/// α = (k_α + k_α,V V) γ, β = (k_β + k_β,V V) γ.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PercentageLaw {
    /// k_α (fraction).
    pub k_alpha: f64,
    /// k_β (fraction).
    pub k_beta: f64,
    /// k_α,V (1/(m/s)).
    pub k_alpha_per_mps: f64,
    /// k_β,V (1/(m/s)).
    pub k_beta_per_mps: f64,
}

impl PercentageLaw {
    /// The slip angles (α, β) (rad) at speed `v_mps` and steering `gamma_rad`.
    pub fn slip_rad(&self, v_mps: f64, gamma_rad: f64) -> (f64, f64) {
        let v = v_mps.abs();
        (
            (self.k_alpha + self.k_alpha_per_mps * v) * gamma_rad,
            (self.k_beta + self.k_beta_per_mps * v) * gamma_rad,
        )
    }

    /// The law fitted by least squares to `(V, γ, α, β)` samples:
    /// α = (a₀ + a₁ V) γ over the regressors γ and V γ (and β likewise)
    /// with `speed_linear`, else α = a₀ γ. `None` without steering.
    pub fn fit(
        samples: impl Iterator<Item = (f64, f64, f64, f64)>,
        speed_linear: bool,
    ) -> Option<Self> {
        let mut sums = PercentageFit::default();
        for (v, g, a, b) in samples {
            sums.push(v, g, a, b);
        }
        sums.finish(speed_linear)
    }
}

/// The normal equations of [`PercentageLaw::fit`], summed one sample at
/// a time (so that logs can stream through the fit).
#[derive(Debug, Clone, Copy, Default)]
pub struct PercentageFit {
    gg: f64,
    gv: f64,
    vv: f64,
    ag: f64,
    av: f64,
    bg: f64,
    bv: f64,
}

impl PercentageFit {
    /// Adds a sample: speed V (m/s), γ, α, β (rad).
    pub fn push(&mut self, v: f64, g: f64, a: f64, b: f64) {
        // The regressors (γ, Vγ).
        let (x0, x1) = (g, v.abs() * g);
        self.gg += x0 * x0;
        self.gv += x0 * x1;
        self.vv += x1 * x1;
        self.ag += a * x0;
        self.av += a * x1;
        self.bg += b * x0;
        self.bv += b * x1;
    }

    /// The fitted law (speed-linear with `speed_linear`); `None` without
    /// steering.
    pub fn finish(&self, speed_linear: bool) -> Option<PercentageLaw> {
        let Self {
            gg,
            gv,
            vv,
            ag,
            av,
            bg,
            bv,
        } = *self;
        if gg <= 1e-12 {
            return None;
        }
        if !speed_linear {
            return Some(PercentageLaw {
                k_alpha: ag / gg,
                k_beta: bg / gg,
                ..PercentageLaw::default()
            });
        }
        let det = gg * vv - gv * gv;
        if det.abs() <= 1e-12 * gg * vv.max(1e-300) {
            return None;
        }
        let solve = |r0: f64, r1: f64| ((vv * r0 - gv * r1) / det, (gg * r1 - gv * r0) / det);
        let (a0, a1) = solve(ag, av);
        let (b0, b1) = solve(bg, bv);
        Some(PercentageLaw {
            k_alpha: a0,
            k_beta: b0,
            k_alpha_per_mps: a1,
            k_beta_per_mps: b1,
        })
    }
}

/// One horizon: the log samples `start..=end`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    /// Index of the first sample.
    pub start: usize,
    /// Index of the last sample, the first at least H after the start.
    pub end: usize,
}

/// The horizons of `log` of length `horizon_s` (s), consecutive, each
/// ending at the first sample at least H after its start (less 1 ns for
/// the times' rounding) and starting faster than `min_speed_mps`.
pub fn windows(log: &MeasuredLog, horizon_s: f64, min_speed_mps: f64) -> Vec<Window> {
    let mut finder = WindowFinder::new(horizon_s, min_speed_mps);
    log.samples
        .iter()
        .enumerate()
        .filter_map(|(i, e)| finder.push(i, e.sample.t_s, e.sample.kin.v_mps))
        .filter_map(|(w, kept)| kept.then_some(w))
        .collect()
}

/// Finds a log's horizons as its samples arrive, by the rule of
/// [`windows`]: consecutive, each ending at the first sample at least H
/// after its start, kept where its start is faster than the speed floor.
#[derive(Debug, Clone)]
pub struct WindowFinder {
    horizon_s: f64,
    min_speed_mps: f64,
    /// Index, time and speed of the current window's start.
    start: Option<(usize, f64, f64)>,
}

impl WindowFinder {
    /// Windows of `horizon_s` (s) starting faster than `min_speed_mps`.
    pub fn new(horizon_s: f64, min_speed_mps: f64) -> Self {
        Self {
            horizon_s,
            min_speed_mps,
            start: None,
        }
    }

    /// Sample `index` (the next in order) at `t_s` with speed `v_mps`:
    /// the window it closes, if any, and whether that window is kept.
    pub fn push(&mut self, index: usize, t_s: f64, v_mps: f64) -> Option<(Window, bool)> {
        let Some((start, t0, v0)) = self.start else {
            self.start = Some((index, t_s, v_mps));
            return None;
        };
        if t_s < t0 + self.horizon_s - 1e-9 {
            return None;
        }
        self.start = Some((index, t_s, v_mps));
        let w = Window { start, end: index };
        Some((w, v0.abs() > self.min_speed_mps))
    }

    /// Start (index, time) of the window being collected.
    pub fn current_start(&self) -> Option<(usize, f64)> {
        self.start.map(|(i, t, _)| (i, t))
    }
}

/// Seconds of log before a horizon's start that its steering profile
/// carries: the steering system's history (`SteeringSystem` is warmed over
/// τ_d + 5τ before t = 0), plus one sample.
pub(crate) fn history_s(base: &Scenario) -> f64 {
    let v = &base.file().vehicle;
    v.steering_delay_s + 5.0 * v.steering_lag_s + 0.1
}

/// `base` restarted at the start of window `w` of `log`: the log's pose of
/// the rear-axle midpoint, its body velocity and yaw rate (from the logged
/// velocities where the spec has them, else from the pose), then driven
/// by the log's steering command (through the spec's gain and offset) and
/// speed, for the window's length. Time runs from 0 at the window's start.
pub fn window_scenario(
    base: &Scenario,
    log: &MeasuredLog,
    spec: &LogSpec,
    w: Window,
) -> Result<Scenario> {
    let s = &log.samples;
    let first = &s[w.start];
    let t0 = first.sample.t_s;
    let command = super::drive::Commands::new(base, spec);
    let gamma_deg = |c: f64| command.gamma_deg(c);
    let from = t0 - history_s(base);
    let span = s
        .iter()
        .skip_while(|e| e.sample.t_s < from)
        .take_while(|e| e.sample.t_s <= s[w.end].sample.t_s + 1e-9);
    let (steering, speed): (Vec<_>, Vec<_>) = span
        .map(|e| {
            let t = e.sample.t_s - t0;
            (
                (t, gamma_deg(e.steering_command_rad)),
                (t, e.sample.kin.v_mps.clamp(-99.0, 99.0)),
            )
        })
        .unzip();
    // The speed loop starts at 0 s; only the steering has a history.
    let speed: Vec<(f64, f64)> = speed.into_iter().filter(|p| p.0 >= 0.0).collect();
    let duration = s[w.end].sample.t_s - t0;
    let k = first.sample.kin;
    let chosen = match spec.file.slip_from {
        crate::log::spec::SlipSource::Velocity => first.velocity.unwrap_or(first.pose),
        crate::log::spec::SlipSource::Pose => first.pose,
    };
    let (forward, left) = chosen.rear_body_velocity_mps;
    let s = base.edited(|f| {
        f.name = format!("{}_at_{:.2}", log.plan.name, t0);
        f.duration_s = duration.max(0.01);
        f.output_interval_s = DRIVEN_OUTPUT_S.max(f.dt_s);
        f.driver.steering = SteeringFile::ProfileDeg(steering);
        f.driver.speed = SpeedSpec::Profile(speed);
        if f.driver.speed_bandwidth_radps.is_none() {
            f.driver.speed_bandwidth_radps =
                Some(super::drive::DRIVEN_SPEED_BANDWIDTH_RADPS.min(0.05 / f.dt_s));
        }
        f.start.x_m = k.x_m;
        f.start.y_m = k.y_m;
        f.start.heading_deg = crate::kinematics::wrap_angle(k.theta_rad).to_degrees();
        f.start.speed_mps = None;
        f.start.gamma_deg = None;
        f.start.body_velocity = Some(BodyVelocityFile {
            forward_mps: forward.clamp(-99.0, 99.0),
            left_mps: left.clamp(-99.0, 99.0),
            yaw_rate_degps: chosen.yaw_rate_radps.to_degrees().clamp(-3000.0, 3000.0),
        });
        f.analysis.steady_after_s = Some(0.0);
    })?;
    Ok(s)
}

/// A physics horizon against the log: the position error at its end and
/// the sums of the squared yaw-rate and lateral-velocity errors at the
/// log's samples inside it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WindowScore {
    /// Distance of the rear-axle midpoints at the window's end (m).
    pub position_error_m: f64,
    /// Heading error at the end (rad).
    pub heading_error_rad: f64,
    /// Σ (Δω)² (rad²/s²).
    pub yaw_rate_sq: f64,
    /// Σ (Δv_lat)² at the velocity point (m²/s²).
    pub lateral_velocity_sq: f64,
    /// Σ (ΔV)² (m²/s²).
    pub speed_sq: f64,
    /// Samples in the sums.
    pub samples: usize,
}

/// The horizons' scores as one mismatch: RMS position and heading errors
/// at the ends, RMS yaw-rate, speed and lateral-velocity errors over all
/// the samples inside.
pub fn mismatch(scores: &[WindowScore]) -> super::drive::Mismatch {
    let n = scores.len().max(1) as f64;
    let samples = scores.iter().map(|s| s.samples).sum::<usize>().max(1) as f64;
    let sum = |f: fn(&WindowScore) -> f64| scores.iter().map(f).sum::<f64>();
    super::drive::Mismatch {
        rms_path_m: (sum(|s| s.position_error_m.powi(2)) / n).sqrt(),
        final_path_m: scores.last().map_or(0.0, |s| s.position_error_m),
        rms_yaw_rate_degps: (sum(|s| s.yaw_rate_sq) / samples).sqrt().to_degrees(),
        rms_speed_mps: (sum(|s| s.speed_sq) / samples).sqrt(),
        rms_heading_deg: (sum(|s| s.heading_error_rad.powi(2)) / n)
            .sqrt()
            .to_degrees(),
        rms_lateral_velocity_mps: (sum(|s| s.lateral_velocity_sq) / samples).sqrt(),
    }
}

/// The lateral velocity (m/s) of the point `point_x_m` ahead of the rear
/// axle on the centre line, in the rear body frame, of a motion with
/// rear-axle speed `v_mps`, rear slip `alpha_rad` (rear wheel at
/// `rear_wheel_rad` to the body) and yaw rate `omega_radps`: the rear
/// velocity's direction is the wheel's less α.
pub fn lateral_velocity_mps(
    v_mps: f64,
    alpha_rad: f64,
    rear_wheel_rad: f64,
    omega_radps: f64,
    point_x_m: f64,
) -> f64 {
    v_mps * (rear_wheel_rad - alpha_rad).sin() + omega_radps * point_x_m
}

/// The log's lateral velocity at its velocity point (the logged one where
/// the spec has velocities, else the pose's at the rear axle).
pub(crate) fn logged_lateral_mps(e: &crate::log::Estimated) -> f64 {
    if e.logged_left_velocity_mps.is_finite() {
        e.logged_left_velocity_mps
    } else {
        e.pose.rear_body_velocity_mps.1
    }
}

/// The x (m) of the point the lateral velocity is compared at.
pub fn velocity_point_x_m(spec: &LogSpec) -> f64 {
    spec.file.velocity.as_ref().map_or(0.0, |v| v.point.x_m)
}

/// Scores a physics horizon `trace` (time from 0 at the window's start)
/// against the log's samples of `w`.
pub fn score_physics(
    trace: &Trace,
    log: &MeasuredLog,
    spec: &LogSpec,
    geometry: &Geometry,
    w: Window,
) -> WindowScore {
    let s = &trace.samples;
    let t0 = log.samples[w.start].sample.t_s;
    let px = velocity_point_x_m(spec);
    let mut out = WindowScore::default();
    let mut j = 0;
    for (i, e) in log.samples[w.start..=w.end].iter().enumerate() {
        let t = e.sample.t_s - t0;
        while j + 2 < s.len() && s[j + 1].t_s < t {
            j += 1;
        }
        let (a, b) = (&s[j], &s[(j + 1).min(s.len() - 1)]);
        let f = if b.t_s > a.t_s {
            ((t - a.t_s) / (b.t_s - a.t_s)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let l = |x: f64, y: f64| x + (y - x) * f;
        let (ka, kb) = (&a.kin, &b.kin);
        let lat = |k: &crate::trace::Kinematics| {
            lateral_velocity_mps(
                k.v_mps,
                k.alpha_rad,
                geometry.rear_wheel_angle_rad(k.gamma_rad),
                k.yaw_rate_radps,
                px,
            )
        };
        let k = &e.sample.kin;
        if i > 0 {
            out.yaw_rate_sq += (l(ka.yaw_rate_radps, kb.yaw_rate_radps) - k.yaw_rate_radps).powi(2);
            out.lateral_velocity_sq += (l(lat(ka), lat(kb)) - logged_lateral_mps(e)).powi(2);
            out.speed_sq += (l(ka.v_mps, kb.v_mps) - k.v_mps).powi(2);
            out.samples += 1;
        }
        if i + w.start == w.end {
            out.position_error_m = (l(ka.x_m, kb.x_m) - k.x_m).hypot(l(ka.y_m, kb.y_m) - k.y_m);
            let theta =
                ka.theta_rad + crate::kinematics::wrap_angle(kb.theta_rad - ka.theta_rad) * f;
            out.heading_error_rad = crate::kinematics::wrap_angle(theta - k.theta_rad);
        }
    }
    out
}

/// The position error (m) at the end of window `w` of the paper's model
/// from the log's pose at its start, with the log's V, γ, γ̇ and the slip
/// of `law` (`None`: the ideal model, eq. (2)/(4)/(6)); `None` where the
/// model is singular.
pub fn model_position_error_m(
    geometry: &Geometry,
    log: &MeasuredLog,
    w: Window,
    law: Option<&dyn SlipLaw>,
) -> Option<f64> {
    let s = &log.samples[w.start..=w.end];
    let k0 = &s[0].sample.kin;
    let mode = if law.is_some() {
        SlipMode::WithSlip
    } else {
        SlipMode::Ideal
    };
    let mut dr = DeadReckoner::new(*geometry, mode, Pose::new(k0.x_m, k0.y_m, k0.theta_rad));
    let mut pose = Pose::new(k0.x_m, k0.y_m, k0.theta_rad);
    for e in s {
        let k = &e.sample.kin;
        let (alpha, beta) = law.map_or((0.0, 0.0), |l| l.slip_rad(k.v_mps, k.gamma_rad));
        pose = dr
            .push(InputSample {
                t_s: e.sample.t_s,
                inputs: SlipInputs {
                    v_mps: k.v_mps,
                    gamma_rad: k.gamma_rad,
                    gamma_rate_radps: k.gamma_rate_radps,
                    alpha_rad: alpha,
                    beta_rad: beta,
                },
            })
            .ok()?;
    }
    let last = &s[s.len() - 1].sample.kin;
    Some((pose.x_m - last.x_m).hypot(pose.y_m - last.y_m))
}

/// The median and the 95th percentile (nearest rank) of `errors` (m);
/// `None` if empty.
pub fn median_p95(errors: &mut [f64]) -> Option<(f64, f64)> {
    if errors.is_empty() {
        return None;
    }
    errors.sort_by(f64::total_cmp);
    let at =
        |p: f64| errors[((p * (errors.len() - 1) as f64).round() as usize).min(errors.len() - 1)];
    Some((at(0.5), at(0.95)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_linear_fit_recovers_a_known_law() {
        // α = (0.02 + 0.004 V) γ, β = (0.1 − 0.002 V) γ over V = 5–25 m/s.
        let truth = PercentageLaw {
            k_alpha: 0.02,
            k_beta: 0.1,
            k_alpha_per_mps: 0.004,
            k_beta_per_mps: -0.002,
        };
        let samples = (0..200).map(|i| {
            let v = 5.0 + 0.1 * i as f64;
            let g = 0.05 * ((i as f64) * 0.37).sin();
            let (a, b) = truth.slip_rad(v, g);
            (v, g, a, b)
        });
        let fit = PercentageLaw::fit(samples, true).unwrap();
        for (x, y) in [
            (fit.k_alpha, truth.k_alpha),
            (fit.k_beta, truth.k_beta),
            (fit.k_alpha_per_mps, truth.k_alpha_per_mps),
            (fit.k_beta_per_mps, truth.k_beta_per_mps),
        ] {
            // Exact data: the normal equations solve it to rounding.
            assert!((x - y).abs() < 1e-12, "{x} against {y}");
        }
    }

    #[test]
    fn percentiles_by_nearest_rank() {
        let mut e: Vec<f64> = (1..=21).map(f64::from).collect();
        assert_eq!(median_p95(&mut e), Some((11.0, 20.0)));
        assert_eq!(median_p95(&mut []), None);
    }
}
