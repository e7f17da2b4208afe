//! Dead reckoning: integrate the kinematic models over a time series of inputs.
//!
//! Classical fourth-order Runge–Kutta on each interval between two samples,
//! with the inputs interpolated linearly inside the interval (the stage at the
//! midpoint sees the mean of the two samples). For inputs that are constant
//! over the interval the global error is O(Δt⁴); for sampled inputs it is
//! bounded by the O(Δt²) of the linear interpolation.

use super::{ideal_rates, slip_rates, Geometry, Pose, Rates, Result, SlipInputs};

/// One sample of the inputs at time `t_s` (s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InputSample {
    /// Time (s).
    pub t_s: f64,
    /// V, γ, γ̇, α, β at that time.
    pub inputs: SlipInputs,
}

/// Which of the paper's models to integrate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlipMode {
    /// Eq. (1), (3), (5): the inputs' α and β are used.
    WithSlip,
    /// Eq. (2), (4), (6): α and β ignored — what odometry believes.
    Ideal,
}

fn rates(geometry: &Geometry, mode: SlipMode, pose: &Pose, u: &SlipInputs) -> Result<Rates> {
    match mode {
        SlipMode::WithSlip => slip_rates(geometry, pose, u),
        SlipMode::Ideal => ideal_rates(geometry, pose, u),
    }
}

fn lerp(a: &SlipInputs, b: &SlipInputs, s: f64) -> SlipInputs {
    let l = |x: f64, y: f64| x + (y - x) * s;
    SlipInputs {
        v_mps: l(a.v_mps, b.v_mps),
        gamma_rad: l(a.gamma_rad, b.gamma_rad),
        gamma_rate_radps: l(a.gamma_rate_radps, b.gamma_rate_radps),
        alpha_rad: l(a.alpha_rad, b.alpha_rad),
        beta_rad: l(a.beta_rad, b.beta_rad),
    }
}

fn advance(p: &Pose, k: &Rates, h: f64) -> Pose {
    Pose::new(
        p.x_m + h * k.x_mps,
        p.y_m + h * k.y_mps,
        p.theta_rad + h * k.theta_radps,
    )
}

/// One RK4 step of length `h` (s) from `pose`, inputs `u0` at its start and `u1` at its end.
pub fn rk4_step(
    geometry: &Geometry,
    mode: SlipMode,
    pose: &Pose,
    u0: &SlipInputs,
    u1: &SlipInputs,
    h: f64,
) -> Result<Pose> {
    let um = lerp(u0, u1, 0.5);
    let k1 = rates(geometry, mode, pose, u0)?;
    let k2 = rates(geometry, mode, &advance(pose, &k1, h / 2.0), &um)?;
    let k3 = rates(geometry, mode, &advance(pose, &k2, h / 2.0), &um)?;
    let k4 = rates(geometry, mode, &advance(pose, &k3, h), u1)?;
    Ok(Pose::new(
        pose.x_m + h / 6.0 * (k1.x_mps + 2.0 * k2.x_mps + 2.0 * k3.x_mps + k4.x_mps),
        pose.y_m + h / 6.0 * (k1.y_mps + 2.0 * k2.y_mps + 2.0 * k3.y_mps + k4.y_mps),
        pose.theta_rad
            + h / 6.0
                * (k1.theta_radps + 2.0 * k2.theta_radps + 2.0 * k3.theta_radps + k4.theta_radps),
    ))
}

/// Dead reckoning one sample at a time: the state is the pose and the last
/// input sample, so a run of any length integrates in constant memory.
#[derive(Debug, Clone)]
pub struct DeadReckoner {
    geometry: Geometry,
    mode: SlipMode,
    pose: Pose,
    last: Option<InputSample>,
}

impl DeadReckoner {
    /// Starts at `start`; the first sample pushed is taken at that pose.
    pub fn new(geometry: Geometry, mode: SlipMode, start: Pose) -> Self {
        Self {
            geometry,
            mode,
            pose: start,
            last: None,
        }
    }

    /// The pose at `sample`'s time, integrated from the previous sample.
    pub fn push(&mut self, sample: InputSample) -> Result<Pose> {
        if let Some(prev) = self.last {
            let h = sample.t_s - prev.t_s;
            self.pose = rk4_step(
                &self.geometry,
                self.mode,
                &self.pose,
                &prev.inputs,
                &sample.inputs,
                h,
            )?;
        }
        self.last = Some(sample);
        Ok(self.pose)
    }
}

/// The model is singular on the interval that starts at sample `sample`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("at sample {sample}: {source}")]
pub struct AtSample {
    /// Index of the interval's first sample.
    pub sample: usize,
    /// Why.
    pub source: super::KinematicsError,
}

/// Integrates `samples` from `start`; returns one pose per sample, the first
/// being `start`. Errors with the failing sample's index where the model is
/// singular.
pub fn dead_reckon(
    geometry: &Geometry,
    mode: SlipMode,
    start: Pose,
    samples: &[InputSample],
) -> std::result::Result<Vec<Pose>, AtSample> {
    let mut reckoner = DeadReckoner::new(*geometry, mode, start);
    samples
        .iter()
        .enumerate()
        .map(|(i, s)| {
            reckoner.push(*s).map_err(|source| AtSample {
                sample: i.saturating_sub(1),
                source,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{ideal_radius, steering_for_radius};
    use proptest::prelude::*;

    fn constant_series(u: SlipInputs, duration_s: f64, dt_s: f64) -> Vec<InputSample> {
        let n = (duration_s / dt_s).round() as usize;
        (0..=n)
            .map(|i| InputSample {
                t_s: i as f64 * dt_s,
                inputs: u,
            })
            .collect()
    }

    /// Eq. (2), (4), (6) at constant γ trace a circle of the ideal radius
    /// around the ICC. Over one lap at 200 steps per lap RK4's radial error
    /// is measured at 6.8e-10 of R (the issue asked for 1e-6); bound 5e-9.
    /// The lap closes to 7.5e-15 R (the radial errors of the steps cancel
    /// round the lap; bound 5e-14), and the closed-form radius inverts the
    /// steering angle to 4.4e-16 m (bound 5e-15 m).
    #[test]
    fn ideal_models_close_a_circle_of_the_ideal_radius() {
        for geom in [
            Geometry::ackermann(2.0).unwrap(),
            Geometry::articulated(1.0, 1.0).unwrap(),
            Geometry::articulated(1.5, 0.7).unwrap(),
            Geometry::explicit(2.0).unwrap(),
        ] {
            let radius = 3.0;
            let gamma = steering_for_radius(&geom, radius).unwrap();
            let v = 1.0;
            let lap_s = 2.0 * std::f64::consts::PI * radius / v;
            let n = 200;
            let u = SlipInputs {
                v_mps: v,
                gamma_rad: gamma,
                ..Default::default()
            };
            let samples = constant_series(u, lap_s, lap_s / n as f64);
            // Start at (0, −R) heading so that the rear point's velocity is +x.
            let heading0 = if matches!(geom, Geometry::Explicit { .. }) {
                gamma
            } else {
                0.0
            };
            let path = dead_reckon(
                &geom,
                SlipMode::Ideal,
                Pose::new(0.0, -radius, heading0),
                &samples,
            )
            .unwrap();
            let end = path.last().unwrap();
            for p in &path {
                let r = p.x_m.hypot(p.y_m);
                assert!(
                    (r - radius).abs() <= 5e-9 * radius,
                    "{}: radius {r}",
                    geom.name()
                );
            }
            assert!(
                end.distance_m(&path[0]) <= 5e-14 * radius,
                "{}: lap does not close",
                geom.name()
            );
            assert!((ideal_radius(&geom, gamma).unwrap() - radius).abs() < 5e-15);
        }
    }

    proptest! {
        /// The rates are the derivatives of the integrated path: a central
        /// difference of the RK4 path at h = 1e-3 s matches the rates to O(h²)
        /// ≈ 1e-6 relative to the speed: measured at most 1.34e-6 (1 + V) over
        /// 120 000 random cases; bound 1e-5 (1 + V).
        #[test]
        fn rates_agree_with_finite_differences(
            v in 0.5f64..5.0, g in -0.6f64..0.6, gd in -0.3f64..0.3,
            a in -0.1f64..0.1, b in -0.1f64..0.1, th in -3.0f64..3.0,
        ) {
            let h = 1e-3;
            for geom in [Geometry::ackermann(2.0).unwrap(), Geometry::articulated(1.1, 0.9).unwrap(), Geometry::explicit(2.0).unwrap()] {
                for mode in [SlipMode::WithSlip, SlipMode::Ideal] {
                    let at = |t: f64| SlipInputs { v_mps: v, gamma_rad: g + gd * t, gamma_rate_radps: gd, alpha_rad: a, beta_rad: b };
                    let p0 = Pose::new(0.3, 0.1, th);
                    let fwd = rk4_step(&geom, mode, &p0, &at(0.0), &at(h), h).unwrap();
                    let back = rk4_step(&geom, mode, &p0, &at(0.0), &at(-h), -h).unwrap();
                    let r = rates(&geom, mode, &p0, &at(0.0)).unwrap();
                    let tol = 1e-5 * (1.0 + v);
                    prop_assert!(((fwd.x_m - back.x_m) / (2.0 * h) - r.x_mps).abs() < tol);
                    prop_assert!(((fwd.y_m - back.y_m) / (2.0 * h) - r.y_mps).abs() < tol);
                    prop_assert!(((fwd.theta_rad - back.theta_rad) / (2.0 * h) - r.theta_radps).abs() < tol);
                }
            }
        }
    }
}
