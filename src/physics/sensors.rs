//! What the vehicle's sensors read, with the paper's definitions (README, Conventions):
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

use crate::kinematics::{wrap_angle, Geometry};
use crate::trace::Kinematics;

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
    let articulated = geometry.is_articulated();
    let (p_f, theta1) = if articulated {
        (front.translation(), front.rotation().angle())
    } else {
        (
            *rear.position() * Vector::new(geometry.length_m(), 0.0),
            theta,
        )
    };
    let v_r = rear.velocity_at_point(p_r);
    let v_f = front.velocity_at_point(p_f);
    let (gamma, gamma_rate) = if articulated {
        (wrap_angle(theta1 - theta), front.angvel() - rear.angvel())
    } else {
        (gamma_rad, gamma_rate_radps)
    };
    let rear_dir = theta + geometry.rear_wheel_angle_rad(gamma);
    let front_dir = theta + gamma;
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
