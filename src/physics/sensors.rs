//! What the vehicle's sensors read, with the paper's definitions (DESIGN.md):
//!
//! * θ: heading of the body carrying the rear axle; (x, y): rear-axle midpoint.
//! * V: speed of the rear-axle midpoint.
//! * γ: AS and ES the actuator's bicycle-equivalent angle; RS the measured
//!   articulation θ₁ − θ. γ̇ likewise (RS: ω₁ − ω).
//! * α = rear wheel direction − direction of the rear-axle-midpoint velocity,
//!   with the rear wheel direction θ (AS, RS) or θ − γ (ES).
//! * β = front wheel direction − direction of the front-axle-midpoint velocity,
//!   with the front wheel direction θ + γ (AS, ES) or θ₁ (RS).
//!
//! Angles are geometric (atan2 of the velocity), so eq. (1), (3), (5) hold exactly.

use rapier2d_f64::prelude::*;

use crate::kinematics::Geometry;

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

/// Kinematic readings of one vehicle at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Kinematics {
    /// Rear-axle midpoint x (m).
    pub x_m: f64,
    /// Rear-axle midpoint y (m).
    pub y_m: f64,
    /// Rear-body heading θ (rad).
    pub theta_rad: f64,
    /// Front-body heading θ₁ (rad; = θ for AS and ES).
    pub theta1_rad: f64,
    /// Front-axle midpoint x (m).
    pub front_x_m: f64,
    /// Front-axle midpoint y (m).
    pub front_y_m: f64,
    /// V, speed of the rear-axle midpoint (m/s).
    pub v_mps: f64,
    /// Rear-axle-midpoint velocity along the rear wheel direction (m/s; negative reversing).
    pub v_along_mps: f64,
    /// γ (rad).
    pub gamma_rad: f64,
    /// γ̇ (rad/s).
    pub gamma_rate_radps: f64,
    /// α (rad).
    pub alpha_rad: f64,
    /// β (rad).
    pub beta_rad: f64,
    /// θ̇ (rad/s).
    pub yaw_rate_radps: f64,
}

/// Reads the kinematics from the bodies. `gamma_rad`/`gamma_rate_radps` are
/// the steering actuator's state, used for AS and ES.
pub fn read_kinematics(
    geometry: &Geometry,
    rear: &RigidBody,
    front: &RigidBody,
    gamma_rad: f64,
    gamma_rate_radps: f64,
) -> Kinematics {
    let p_r = rear.translation();
    let theta = rear.rotation().angle();
    let (p_f, theta1) = match geometry {
        Geometry::Articulated { .. } => (front.translation(), front.rotation().angle()),
        _ => (
            *rear.position() * Vector::new(geometry.length_m(), 0.0),
            theta,
        ),
    };
    let v_r = rear.velocity_at_point(p_r);
    let v_f = front.velocity_at_point(p_f);
    let (gamma, gamma_rate) = match geometry {
        Geometry::Articulated { .. } => {
            (wrap_angle(theta1 - theta), front.angvel() - rear.angvel())
        }
        _ => (gamma_rad, gamma_rate_radps),
    };
    let (rear_dir, front_dir) = match geometry {
        Geometry::Ackermann { .. } => (theta, theta + gamma),
        Geometry::Articulated { .. } => (theta, theta1),
        Geometry::Explicit { .. } => (theta - gamma, theta + gamma),
    };
    // A velocity below 1 nm/s has no direction: report zero slip there.
    let slip = |dir: f64, v: Vector| {
        if v.length() < 1e-9 {
            0.0
        } else {
            wrap_angle(dir - v.y.atan2(v.x))
        }
    };
    let v = v_r.length();
    Kinematics {
        x_m: p_r.x,
        y_m: p_r.y,
        theta_rad: theta,
        theta1_rad: theta1,
        front_x_m: p_f.x,
        front_y_m: p_f.y,
        v_mps: v,
        v_along_mps: v_r.dot(Vector::new(rear_dir.cos(), rear_dir.sin())),
        gamma_rad: gamma,
        gamma_rate_radps: gamma_rate,
        alpha_rad: slip(rear_dir, v_r),
        beta_rad: slip(front_dir, v_f),
        yaw_rate_radps: rear.angvel(),
    }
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
}
