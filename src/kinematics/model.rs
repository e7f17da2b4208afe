//! State rates of the paper's kinematic models, eq. (1)–(6).
//!
//! The state is the pose of the rear-axle midpoint (x_r, y_r) and the heading
//! θ of the body that carries the rear axle. With the slip angles measured as
//! in README, Conventions (α = rear wheel direction − direction of the rear-axle-midpoint
//! velocity, β likewise at the front axle), eq. (1), (3) and (5) are exact
//! rigid-body kinematics, not approximations:
//!
//! * AS, eq. (1): the velocity components along the body axis are equal at
//!   both axles, V cos α = V_f cos(γ − β); the transverse components differ by
//!   θ̇·L, V_f sin(γ − β) + V sin α = θ̇ L. Eliminating V_f gives
//!   θ̇ = V sin(γ + α − β) / (L cos(β − γ)).
//! * RS, eq. (3): the hinge velocity is shared by both frames; projecting the
//!   front-axle velocity normal to its direction θ₁ − β gives
//!   V sin(γ + α − β) = (θ̇ + γ̇) l₁ cos β + θ̇ l₂ cos(γ − β), which is eq. (3)
//!   with l₁ front axle to hinge and l₂ hinge to rear axle.
//! * ES, eq. (5): as AS with the rear wheels at θ − γ, so the rear velocity
//!   points along θ − γ − α.

use super::{nonzero, Geometry, Result};

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

/// Planar pose of the rear-axle midpoint and heading of the rear body.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// x_r, world frame (m).
    pub x_m: f64,
    /// y_r, world frame (m).
    pub y_m: f64,
    /// θ, heading of the body carrying the rear axle (rad).
    pub theta_rad: f64,
}

impl Pose {
    /// A pose from its parts (m, m, rad).
    pub fn new(x_m: f64, y_m: f64, theta_rad: f64) -> Self {
        Self {
            x_m,
            y_m,
            theta_rad,
        }
    }

    /// Distance between the positions of two poses (m).
    pub fn distance_m(&self, other: &Pose) -> f64 {
        (self.x_m - other.x_m).hypot(self.y_m - other.y_m)
    }
}

/// The inputs of the models at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SlipInputs {
    /// V, speed of the rear-axle midpoint (m/s).
    pub v_mps: f64,
    /// γ, bicycle-equivalent steering angle (rad).
    pub gamma_rad: f64,
    /// γ̇, steering rate (rad/s); enters only eq. (3) and (4).
    pub gamma_rate_radps: f64,
    /// α, rear slip angle (rad).
    pub alpha_rad: f64,
    /// β, front slip angle (rad).
    pub beta_rad: f64,
}

/// Time derivative of a [`Pose`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rates {
    /// ẋ_r (m/s).
    pub x_mps: f64,
    /// ẏ_r (m/s).
    pub y_mps: f64,
    /// θ̇ (rad/s).
    pub theta_radps: f64,
}

/// The slip models, eq. (1) AS, (3) RS, (5) ES.
///
/// Errors where the yaw-rate denominator vanishes (cos(β − γ) = 0, or
/// l₁ cos β + l₂ cos(β − γ) = 0).
pub fn slip_rates(geometry: &Geometry, pose: &Pose, u: &SlipInputs) -> Result<Rates> {
    let (v, g, a, b) = (u.v_mps, u.gamma_rad, u.alpha_rad, u.beta_rad);
    let (heading, theta_dot) = match *geometry {
        Geometry::Ackermann { wheelbase_m: l } => {
            let den = nonzero(l * (b - g).cos(), "L cos(beta - gamma)")?;
            (pose.theta_rad - a, v * (g + a - b).sin() / den)
        }
        Geometry::Articulated { l1_m, l2_m } => {
            let den = nonzero(
                l1_m * b.cos() + l2_m * (b - g).cos(),
                "l1 cos(beta) + l2 cos(beta - gamma)",
            )?;
            let num = v * (g + a - b).sin() - l1_m * u.gamma_rate_radps * b.cos();
            (pose.theta_rad - a, num / den)
        }
        Geometry::Explicit { wheelbase_m: l } => {
            let den = nonzero(l * (b - g).cos(), "L cos(beta - gamma)")?;
            (pose.theta_rad - g - a, v * (2.0 * g + a - b).sin() / den)
        }
    };
    Ok(Rates {
        x_mps: v * heading.cos(),
        y_mps: v * heading.sin(),
        theta_radps: theta_dot,
    })
}

/// The ideal models without slip, eq. (2) AS, (4) RS, (6) ES, written out as
/// printed (α and β of `u` are ignored).
pub fn ideal_rates(geometry: &Geometry, pose: &Pose, u: &SlipInputs) -> Result<Rates> {
    let (v, g) = (u.v_mps, u.gamma_rad);
    let (heading, theta_dot) = match *geometry {
        Geometry::Ackermann { wheelbase_m: l } => {
            let den = nonzero(l * g.cos(), "L cos(gamma)")?;
            (pose.theta_rad, v * g.sin() / den)
        }
        Geometry::Articulated { l1_m, l2_m } => {
            let den = nonzero(l1_m + l2_m * g.cos(), "l1 + l2 cos(gamma)")?;
            (
                pose.theta_rad,
                (v * g.sin() - l1_m * u.gamma_rate_radps) / den,
            )
        }
        Geometry::Explicit { wheelbase_m: l } => {
            let den = nonzero(l * g.cos(), "L cos(gamma)")?;
            (pose.theta_rad - g, v * (2.0 * g).sin() / den)
        }
    };
    Ok(Rates {
        x_mps: v * heading.cos(),
        y_mps: v * heading.sin(),
        theta_radps: theta_dot,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rounding only: measured 0, 3.6e-16 and 1.7e-16 (a few ulps of the
    /// remainder by 2π); bound 1e-15.
    #[test]
    fn wrap_angle_range() {
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-15);
        assert!((wrap_angle(-0.1) + 0.1).abs() < 1e-15);
        assert!((wrap_angle(std::f64::consts::TAU + 0.2) - 0.2).abs() < 1e-15);
    }
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn geometries() -> [Geometry; 3] {
        [
            Geometry::ackermann(2.0).unwrap(),
            Geometry::articulated(1.2, 0.8).unwrap(),
            Geometry::explicit(2.0).unwrap(),
        ]
    }

    proptest! {
        /// Eq. (1) reduces to (2), (3) to (4) and (5) to (6) at α = β = 0.
        /// Both sides are evaluated from different formulas, so only
        /// rounding could separate them; measured identical in 60 000 cases
        /// (the slip terms vanish exactly at α = β = 0). Bound 1e-15 relative.
        #[test]
        fn slip_model_reduces_to_ideal_without_slip(
            v in 0.1f64..20.0, g in -1.2f64..1.2, gd in -1.0f64..1.0, th in -3.0f64..3.0,
        ) {
            for geom in geometries() {
                let pose = Pose::new(1.0, -2.0, th);
                let u = SlipInputs { v_mps: v, gamma_rad: g, gamma_rate_radps: gd, alpha_rad: 0.0, beta_rad: 0.0 };
                let s = slip_rates(&geom, &pose, &u).unwrap();
                let i = ideal_rates(&geom, &pose, &u).unwrap();
                prop_assert!((s.x_mps - i.x_mps).abs() < 1e-15 * v);
                prop_assert!((s.y_mps - i.y_mps).abs() < 1e-15 * v);
                prop_assert!((s.theta_radps - i.theta_radps).abs() < 1e-15 * (1.0 + i.theta_radps.abs()));
            }
        }
    }

    /// Eq. (3) at l₁ = 0 is eq. (1) for a vehicle of wheelbase l₂: the front
    /// frame shrinks to the front axle on the hinge and γ becomes the wheel
    /// angle. Measured identical; bound 1e-15 relative.
    #[test]
    fn articulated_with_zero_front_frame_is_ackermann() {
        let rs = Geometry::Articulated {
            l1_m: 0.0,
            l2_m: 2.5,
        };
        let as_ = Geometry::ackermann(2.5).unwrap();
        let u = SlipInputs {
            v_mps: 3.0,
            gamma_rad: 0.4,
            gamma_rate_radps: 0.2,
            alpha_rad: 0.05,
            beta_rad: 0.02,
        };
        let p = Pose::default();
        let a = slip_rates(&rs, &p, &u).unwrap();
        let b = slip_rates(&as_, &p, &u).unwrap();
        assert_relative_eq!(a.theta_radps, b.theta_radps, max_relative = 1e-15);
    }

    #[test]
    fn singular_denominator_is_an_error() {
        let geom = Geometry::ackermann(2.0).unwrap();
        let u = SlipInputs {
            v_mps: 1.0,
            gamma_rad: std::f64::consts::FRAC_PI_2,
            ..Default::default()
        };
        assert!(ideal_rates(&geom, &Pose::default(), &u).is_err());
    }
}
