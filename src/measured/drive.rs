//! The simulator driven by a log: the scenario's vehicle gets the log's
//! steering command (through the spec's gain and offset, as a γ profile)
//! and the log's estimated speed V (as a speed profile), starts at the
//! log's first pose, and its path, yaw rate and speed are compared with the
//! log's at the log's own times.

use crate::log::LogSpec;
use crate::physics::driver::SpeedSpec;
use crate::scenario::file::SteeringFile;
use crate::scenario::Scenario;
use crate::trace::{Sample, Trace};
use crate::Result;

use super::edges::InsideEdges;
use super::{LogPlan, MeasuredLog};
use crate::log::Estimated;

/// Trace rows of a driven run (s): 50 Hz, above the logs' 30 Hz.
pub const DRIVEN_OUTPUT_S: f64 = 0.02;

/// Natural frequency of the speed loop in a driven run (rad/s), unless the
/// base scenario sets one. The log's speed already carries the vehicle's
/// own response (its droop when slip drag sets in, its lag behind the
/// throttle), so the driven run must follow it closely, not add a second
/// lag: at the default 1 rad/s a cosim-made circle at 2.5 m/s is followed
/// 2.5 cm/s slow for seconds (4.8 cm RMS path error at the true stiffness,
/// which calibration then absorbed by an 8.6 % low stiffness); at 10 rad/s
/// the same run is 2 mm RMS off.
pub const DRIVEN_SPEED_BANDWIDTH_RADPS: f64 = 10.0;

/// `base` driven by `log`'s commands: named after the log, as long as the
/// log's analysed part, with the steady part of the log.
pub fn driven(base: &Scenario, log: &MeasuredLog, spec: &LogSpec) -> Result<Scenario> {
    let first = log
        .samples
        .first()
        .ok_or_else(|| crate::Error::BadInput(format!("{}: no samples", log.plan.name)))?;
    let end = log.samples.last().map_or(0.0, |e| e.sample.t_s);
    let command = Commands::new(base, spec);
    let steering = log.samples.iter().map(|e| command.steering_point_deg(e));
    let speed = log.samples.iter().map(|e| command.speed_point(e));
    driven_head(
        base,
        &log.plan,
        first,
        end,
        steering.collect(),
        speed.collect(),
    )
    .map_err(|v| out_of_range(&log.plan, first.line, log.samples.last().map(|e| e.line), v))
}

/// The log's commands as a driven run's profiles read them: the steering
/// command through the spec's gain and offset, clamped to the lock (deg),
/// and the log's speed, clamped to ±30 m/s.
#[derive(Debug, Clone, Copy)]
pub struct Commands {
    gain: f64,
    offset_rad: f64,
    lock_deg: f64,
}

impl Commands {
    /// The commands of logs read by `spec` for `base`'s vehicle.
    pub fn new(base: &Scenario, spec: &LogSpec) -> Self {
        Self {
            gain: spec.steering_gain,
            offset_rad: spec.steering_offset_rad,
            lock_deg: base.file().vehicle.max_steering_deg,
        }
    }

    /// γ (deg) of a steering command (rad, before gain and offset).
    pub fn gamma_deg(&self, command_rad: f64) -> f64 {
        (self.gain * command_rad + self.offset_rad)
            .to_degrees()
            .clamp(-self.lock_deg, self.lock_deg)
    }

    /// The steering profile's point of sample `e` (s, deg).
    pub fn steering_point_deg(&self, e: &Estimated) -> (f64, f64) {
        (e.sample.t_s, self.gamma_deg(e.steering_command_rad))
    }

    /// The speed profile's point of sample `e` (s, m/s).
    pub fn speed_point(&self, e: &Estimated) -> (f64, f64) {
        (e.sample.t_s, e.sample.kin.v_mps.clamp(-30.0, 30.0))
    }
}

/// `base` driven from the log's `first` sample to `end_s` by the
/// profiles `steering` (s, deg) and `speed` (s, m/s): the whole log's, or
/// its first point only for a run the rest is fed to as it streams
/// ([`super::stream`]).
pub fn driven_head(
    base: &Scenario,
    plan: &LogPlan,
    first: &Estimated,
    end_s: f64,
    steering: Vec<(f64, f64)>,
    speed: Vec<(f64, f64)>,
) -> std::result::Result<Scenario, crate::scenario::Violation> {
    let end = end_s.max(0.1);
    let k = first.sample.kin;
    let gamma0 = steering.first().map_or(0.0, |p| p.1);
    base.edited(|f| {
        f.name = plan.name.clone();
        f.duration_s = end;
        f.output_interval_s = DRIVEN_OUTPUT_S.max(f.dt_s);
        f.driver.steering = SteeringFile::ProfileDeg(steering);
        f.driver.speed = SpeedSpec::Profile(speed);
        if f.driver.speed_bandwidth_radps.is_none() {
            // Within the check's bound 0.05 / dt_s.
            f.driver.speed_bandwidth_radps = Some(DRIVEN_SPEED_BANDWIDTH_RADPS.min(0.05 / f.dt_s));
        }
        f.start.x_m = k.x_m;
        f.start.y_m = k.y_m;
        f.start.heading_deg = crate::kinematics::wrap_angle(k.theta_rad).to_degrees();
        f.start.speed_mps = Some(k.v_mps);
        f.start.gamma_deg = Some(gamma0);
        f.analysis.steady_after_s = Some(plan.steady_after_s.min(end));
    })
}

/// The log's first pose or speed, or its length, outside the scenario's
/// ranges: the log's fault, refused at its first row (`first_line`), or
/// its last (`last_line`) for its length.
pub fn out_of_range(
    plan: &LogPlan,
    first_line: u64,
    last_line: Option<u64>,
    v: crate::scenario::Violation,
) -> crate::Error {
    let line = if v.path.starts_with("start.") {
        first_line
    } else {
        last_line.unwrap_or(first_line)
    };
    let message = format!("the scenario driven by this log: {}", v.message);
    crate::log::LogError::new(&plan.path, line, message).into()
}

/// `base` driven by `log`'s throttle through the vehicle's motor map
/// (`vehicle.motor_torque_nm`, with wheel spin: `SpeedSpec::Throttle`)
/// instead of its speed, and its steering as in [`driven`]: the logs'
/// open-loop commands as the logging vehicle received them, so that the
/// run's speed is the model's own (its drive, drag and tyre slip), not the
/// log's. The throttle is the log's column, linear between its rows.
pub fn driven_by_throttle(base: &Scenario, log: &MeasuredLog, spec: &LogSpec) -> Result<Scenario> {
    let run = driven(base, log, spec)?;
    let throttle: Vec<(f64, f64)> = log
        .samples
        .iter()
        .map(|e| (e.sample.t_s, e.throttle.clamp(-1.0, 1.0)))
        .collect();
    Ok(run.edited(|f| f.driver.speed = SpeedSpec::Throttle(throttle))?)
}

/// How far a simulated run is from the log (at the log's samples).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Mismatch {
    /// RMS distance of the rear-axle midpoints (m).
    pub rms_path_m: f64,
    /// Distance at the last sample (m).
    pub final_path_m: f64,
    /// RMS yaw-rate difference (deg/s).
    pub rms_yaw_rate_degps: f64,
    /// RMS speed difference (m/s).
    pub rms_speed_mps: f64,
    /// RMS heading difference (deg): with the path, it tells the rear slip
    /// α (the angle between heading and path) from the front slip β, which
    /// the path and yaw rate alone see only as their difference.
    pub rms_heading_deg: f64,
    /// RMS lateral-velocity difference at the log's velocity point (m/s):
    /// scored over horizons only (`measured::horizon`), 0 open loop.
    pub rms_lateral_velocity_mps: f64,
}

/// Compares a driven run's trace with the log, the run interpolated
/// linearly to each log sample's time. The path and heading are the log's
/// pose and count everywhere; the yaw rate and speed are the
/// differentiator's, which is one-sided and biased within `edge_s` (half
/// its window) of either end of the log, so those samples are left out of
/// their RMS (on a cosim-made circle the edge rows were 0.05° off in α and
/// 0.4°/s in yaw rate, and calibration fitted the stiffness to them).
pub fn compare(sim: &Trace, log: &MeasuredLog, edge_s: f64) -> Mismatch {
    compare_with(sim, log, edge_s, None)
}

/// As [`compare`], with the open-loop lateral velocity at `lateral`'s
/// point where given.
pub fn compare_with(
    sim: &Trace,
    log: &MeasuredLog,
    edge_s: f64,
    lateral: Option<LateralPoint>,
) -> Mismatch {
    let s = &sim.samples;
    let (first, last) = match (log.samples.first(), log.samples.last()) {
        (Some(a), Some(b)) => (a.sample.t_s, b.sample.t_s),
        _ => (-edge_s, edge_s),
    };
    let mut sums = MismatchSums::new(first, edge_s, lateral);
    sums.end(last);
    let mut j = 0;
    for e in &log.samples {
        let t = e.sample.t_s;
        while j + 2 < s.len() && s[j + 1].t_s < t {
            j += 1;
        }
        sums.add(e, &s[j], &s[(j + 1).min(s.len() - 1)]);
    }
    sums.finish()
}

/// The open-loop lateral-velocity comparison [`MismatchSums`] can make
/// beside the path: the run's lateral velocity at the spec's velocity
/// point (`horizon::lateral_velocity_mps`) against the log's.
#[derive(Debug, Clone, Copy)]
pub struct LateralPoint {
    /// The vehicle's geometry (for the rear wheel angle).
    pub geometry: crate::kinematics::Geometry,
    /// x of the velocity point ahead of the rear axle (m).
    pub point_x_m: f64,
}

/// The sums of [`compare`], fed one log sample at a time with the two
/// trace samples around it (`a` the last before, `b` the first at or
/// after it), so that a run and its log can be compared as they stream.
///
/// The yaw rate, speed and lateral velocity are scored at the samples at
/// least `edge_s` inside both ends of the log. A streamed log's end is
/// known only when it comes, so a sample's rate terms wait in a queue until
/// a sample `edge_s` later has been seen ([`Self::seen`]) or the log's end
/// is set ([`Self::end`]); they are summed in log order either way.
#[derive(Debug, Clone)]
pub struct MismatchSums {
    /// (Δω², ΔV², Δv_lat²) of the samples not yet known to be inside.
    rates: InsideEdges<(f64, f64, f64)>,
    rate_sums: RateSums,
    lateral: Option<LateralPoint>,
    path_sq: f64,
    heading_sq: f64,
    samples: usize,
    last_m: f64,
}

/// The rate terms of [`MismatchSums`] at the samples inside the edges.
#[derive(Debug, Clone, Default)]
struct RateSums {
    yaw_rate_sq: f64,
    speed_sq: f64,
    lateral_sq: f64,
    samples: usize,
}

impl RateSums {
    fn add(&mut self, (dr2, dv2, lat2): (f64, f64, f64)) {
        self.yaw_rate_sq += dr2;
        self.speed_sq += dv2;
        self.lateral_sq += lat2;
        self.samples += 1;
    }
}

impl MismatchSums {
    /// Empty sums for a log whose first sample is at `first_s`; the rates
    /// are scored `edge_s` inside its ends.
    pub fn new(first_s: f64, edge_s: f64, lateral: Option<LateralPoint>) -> Self {
        Self {
            rates: InsideEdges::new(first_s, edge_s),
            rate_sums: RateSums::default(),
            lateral,
            path_sq: 0.0,
            heading_sq: 0.0,
            samples: 0,
            last_m: 0.0,
        }
    }

    /// The log has a sample at `t_s`: every sample `edge_s` before it is
    /// inside the log's end.
    pub fn seen(&mut self, t_s: f64) {
        let sums = &mut self.rate_sums;
        self.rates.seen(t_s, |x| sums.add(x));
    }

    /// The log's last sample is at `last_s`.
    pub fn end(&mut self, last_s: f64) {
        let sums = &mut self.rate_sums;
        self.rates.end(last_s, |x| sums.add(x));
    }

    /// Adds log sample `e` against the run between its samples `a` and `b`.
    pub fn add(&mut self, e: &Estimated, a: &Sample, b: &Sample) {
        let t = e.sample.t_s;
        let w = if b.t_s > a.t_s {
            ((t - a.t_s) / (b.t_s - a.t_s)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let l = |x: f64, y: f64| x + (y - x) * w;
        let k = &e.sample.kin;
        let d = (l(a.kin.x_m, b.kin.x_m) - k.x_m).hypot(l(a.kin.y_m, b.kin.y_m) - k.y_m);
        let dr = (l(a.kin.yaw_rate_radps, b.kin.yaw_rate_radps) - k.yaw_rate_radps).to_degrees();
        let dv = l(a.kin.v_mps, b.kin.v_mps) - k.v_mps;
        // Headings interpolated through their wrapped difference.
        let theta =
            a.kin.theta_rad + crate::kinematics::wrap_angle(b.kin.theta_rad - a.kin.theta_rad) * w;
        let dh = crate::kinematics::wrap_angle(theta - k.theta_rad).to_degrees();
        self.path_sq += d * d;
        self.heading_sq += dh * dh;
        if self.rates.may_keep(t) {
            // The run's state at its sample before (not interpolated).
            let lat2 = self.lateral.map_or(0.0, |p| {
                let ka = &a.kin;
                let lat = super::horizon::lateral_velocity_mps(
                    ka.v_mps,
                    ka.alpha_rad,
                    p.geometry.rear_wheel_angle_rad(ka.gamma_rad),
                    ka.yaw_rate_radps,
                    p.point_x_m,
                );
                (lat - super::horizon::logged_lateral_mps(e)).powi(2)
            });
            let sums = &mut self.rate_sums;
            self.rates
                .offer(t, (dr * dr, dv * dv, lat2), |x| sums.add(x));
        }
        self.samples += 1;
        self.last_m = d;
    }

    /// The mismatch (after [`Self::end`]); its lateral velocity is the
    /// open-loop one where the sums were made with a [`LateralPoint`],
    /// else 0.
    pub fn finish(&self) -> Mismatch {
        let n = self.samples.max(1) as f64;
        let rates = &self.rate_sums;
        let r = rates.samples.max(1) as f64;
        Mismatch {
            rms_path_m: (self.path_sq / n).sqrt(),
            final_path_m: self.last_m,
            rms_yaw_rate_degps: (rates.yaw_rate_sq / r).sqrt(),
            rms_speed_mps: (rates.speed_sq / r).sqrt(),
            rms_heading_deg: (self.heading_sq / n).sqrt(),
            rms_lateral_velocity_mps: if self.lateral.is_some() {
                (rates.lateral_sq / r).sqrt()
            } else {
                0.0
            },
        }
    }
}

/// The slip percentages fitted over the steady parts of several logs
/// together, k = Σ slip·γ / Σ γ²; `None` without steering.
pub fn pooled_percentages(logs: &[MeasuredLog]) -> Option<(f64, f64)> {
    let mut fit = super::horizon::PercentageFit::default();
    for l in logs {
        for e in &l.samples {
            push_steady(&mut fit, &l.plan, e);
        }
    }
    pooled(&fit)
}

/// Adds sample `e` of the log of `plan` to `fit` if it is in the log's
/// steady part.
pub fn push_steady(fit: &mut super::horizon::PercentageFit, plan: &LogPlan, e: &Estimated) {
    if e.sample.t_s >= plan.steady_after_s {
        let k = &e.sample.kin;
        fit.push(k.v_mps, k.gamma_rad, k.alpha_rad, k.beta_rad);
    }
}

/// The pooled percentages (k_α, k_β) of a fit's sums (the speed-independent
/// law).
pub fn pooled(fit: &super::horizon::PercentageFit) -> Option<(f64, f64)> {
    fit.finish(false).map(|l| (l.k_alpha, l.k_beta))
}
