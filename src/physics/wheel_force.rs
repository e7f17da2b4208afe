//! The force of one wheel on the ground over one step: its normal load with
//! load transfer, its tyre slip angle, the lateral force of its tyre model,
//! its share of the drive force and rolling resistance, combined through the
//! friction ellipse. The step loop ([`super::world`]) applies the result to
//! the rapier body that carries the wheel.

use rapier2d_f64::prelude::*;

use super::tyre::friction_ellipse;
use super::vehicle::{Axle, Wheel};
use crate::trace::WheelSample;

/// Forces of the previous step that move load between the wheels, in the
/// frame of the body that carries each axle (N).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LoadTransfer {
    /// Lateral force of the front axle (N, positive left).
    pub front_fy_n: f64,
    /// Lateral force of the rear axle (N, positive left).
    pub rear_fy_n: f64,
    /// Longitudinal force of the whole vehicle (N, positive forward).
    pub fx_n: f64,
}

/// What the load transfer needs of the vehicle (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadLevers {
    /// CG height (m); 0 turns load transfer off.
    pub cg_height_m: f64,
    /// Track (m).
    pub track_m: f64,
    /// Wheelbase L (m).
    pub length_m: f64,
}

impl LoadTransfer {
    /// Normal load of wheel `w` (N): the static load plus the transfer from
    /// the previous step's forces, lateral per axle with the roll centre at
    /// the ground (ΔF_z = ∓F_y h / t, the outer wheel gaining) and fore-aft
    /// between the axles (ΔF_z = ±F_x h / L, split over the axle's two
    /// wheels, the rear gaining under drive); never negative (a wheel that
    /// lifts carries nothing). Gillespie 1992, ch. 2 and 8.
    pub fn normal_load_n(&self, w: &Wheel, levers: &LoadLevers) -> f64 {
        let h = levers.cg_height_m;
        let axle_fy = match w.axle {
            Axle::Front => self.front_fy_n,
            Axle::Rear => self.rear_fy_n,
        };
        let lateral = -w.side * axle_fy * h / levers.track_m;
        let half_fore_aft = self.fx_n * h / levers.length_m / 2.0;
        let longitudinal = match w.axle {
            Axle::Front => -half_fore_aft,
            Axle::Rear => half_fore_aft,
        };
        (w.fz_static_n + lateral + longitudinal).max(0.0)
    }

    /// Adds one wheel's world force `f` (N) on a body of rotation `rot` to
    /// this step's totals, in that body's frame.
    pub fn add(&mut self, axle: Axle, rot: Rotation, f: Vector) {
        let (s, c) = (rot.im, rot.re);
        let lateral = -s * f.x + c * f.y;
        match axle {
            Axle::Front => self.front_fy_n += lateral,
            Axle::Rear => self.rear_fy_n += lateral,
        }
        self.fx_n += c * f.x + s * f.y;
    }
}

/// What acts on a wheel during a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelInputs {
    /// Unit vector of the wheel's heading in the world.
    pub heading: Vector,
    /// Velocity of the contact point (m/s).
    pub velocity_mps: Vector,
    /// Normal load (N).
    pub fz_n: f64,
    /// Friction coefficient under the wheel.
    pub mu: f64,
    /// This wheel's share of the commanded drive force (N).
    pub drive_n: f64,
    /// The slip-angle floor v_min (m/s).
    pub min_slip_speed_mps: f64,
    /// Rolling-resistance coefficient.
    pub rolling_resistance: f64,
}

/// A wheel's force in the world (N) and what it records of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelForce {
    /// The force on the body at the wheel (N).
    pub force_n: Vector,
    /// Tyre slip angle s = atan(v_lat / max(|v_long|, v_min)) (rad).
    pub tyre_slip_rad: f64,
    /// Longitudinal force in the wheel frame (N).
    pub fx_n: f64,
    /// Lateral force in the wheel frame, positive to the wheel's left (N).
    pub fy_n: f64,
}

/// The force of wheel `w` for `inputs`: the tyre model's lateral force at the
/// floored slip angle, the drive share and rolling resistance along the
/// wheel, both scaled onto the friction ellipse if they exceed μF_z.
pub fn wheel_force(w: &Wheel, inputs: &WheelInputs) -> WheelForce {
    let e = inputs.heading;
    let n = Vector::new(-e.y, e.x);
    let v = inputs.velocity_mps;
    let (v_long, v_lat) = (v.dot(e), v.dot(n));
    let vmin = inputs.min_slip_speed_mps;
    let slip = v_lat.atan2(v_long.abs().max(vmin));
    let fz = inputs.fz_n;
    let fy = w.tyre.lateral_force_n(slip, fz, inputs.mu);
    // Rolling resistance opposes the rolling direction, faded in below v_min
    // so that it does not chatter at standstill.
    let rolling = -inputs.rolling_resistance * fz * (v_long / vmin).clamp(-1.0, 1.0);
    let (fx, fy) = friction_ellipse(inputs.drive_n + rolling, fy, inputs.mu, fz);
    WheelForce {
        force_n: e * fx + n * fy,
        tyre_slip_rad: slip,
        fx_n: fx,
        fy_n: fy,
    }
}

impl WheelForce {
    /// The trace's record of this force on a wheel steered by `steer_rad`.
    pub fn sample(&self, fz_n: f64, mu: f64, patch: Option<usize>, steer_rad: f64) -> WheelSample {
        WheelSample {
            // The paper's convention: wheel direction minus velocity direction.
            slip_rad: -self.tyre_slip_rad,
            fz_n,
            mu,
            patch,
            fy_n: self.fy_n,
            fx_n: self.fx_n,
            steer_rad,
        }
    }
}
