//! The force of one wheel on the ground over one step: its normal load with
//! load transfer, its tyre slip angle, the lateral force of its tyre model
//! (lagged by the relaxation length), its share of the drive force and
//! rolling resistance, combined through the friction ellipse. The step loop
//! ([`super::world`]) applies the result to the rapier body that carries the
//! wheel.
//!
//! # Load transfer
//!
//! The plane model has no roll or pitch degree of freedom, so the normal
//! loads follow the quasi-static roll and pitch balance of a rigid vehicle
//! (Gillespie 1992, ch. 2 and 8; Milliken & Milliken 1995, ch. 18) with the
//! roll centres at the ground. What moves load is the ground's force on the
//! vehicle at the CG height h: ΣF = m·a − m·g_plane, the body acceleration
//! plus the in-plane part of gravity on a slope (on the flat it is m·a
//! exactly). cosim takes these forces from the previous step (one step of
//! delay, 1 ms by default, far below any roll or pitch period):
//!
//! * **lateral**, per axle: ΔF_z = ∓F_y,axle·h/t, the outer (for a slope,
//!   downhill) wheel gaining. Each axle carries the transfer of its own
//!   lateral force, which is a roll-stiffness distribution in proportion to
//!   the axle forces; with ΣF_y,axle = m a_y the total transfer is m a_y h/t;
//! * **fore-aft**, between the axles: ΔF_z = ±ΣF_x·h/L with ΣF_x = m a_x on
//!   the flat, split over each axle's two wheels, the rear gaining under
//!   drive and the front under braking.
//!
//! A wheel's load is then cos θ cos φ of its flat static load on a slope
//! (the patch's load factor), plus these transfers, times the rough floor's
//! load ripple; never negative (a wheel that lifts carries nothing).

use rapier2d_f64::prelude::*;

use super::terrain::Surface;
use super::tyre::{friction_ellipse, relax, Slip};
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
    /// Aerodynamic downforce on each front and each rear wheel this step
    /// (N, `physics::aero`).
    pub downforce_n: [f64; 2],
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
    /// Normal load of wheel `w` (N) on `surface`: the static load times the
    /// slope's cos θ cos φ plus the transfers of the module doc, times the
    /// rough floor's ripple, never negative.
    pub fn normal_load_n(&self, w: &Wheel, levers: &LoadLevers, surface: &Surface) -> f64 {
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
        let static_n = w.fz_static_n * surface.slope_load_factor;
        let aero = self.downforce_n[usize::from(w.axle == Axle::Rear)];
        ((static_n + aero + lateral + longitudinal) * surface.load_ripple).max(0.0)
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

    /// Adds a force `f` (N) acting at the CG height, such as drag, to the
    /// longitudinal total: with the tyres' forces it makes ΣF_x = m a_x,
    /// whose moment about the contact plane is the fore-aft transfer.
    pub fn add_body_force(&mut self, rot: Rotation, f: Vector) {
        self.fx_n += rot.re * f.x + rot.im * f.y;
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
    /// Time step (s), for the relaxation lag.
    pub dt_s: f64,
    /// Whether the step is recorded: its slip angle is then computed even
    /// where the tyre law reads only tan s (the trace needs the angle).
    pub record: bool,
}

/// What a wheel remembers from one step to the next.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WheelState {
    /// The lagged lateral force before the friction ellipse (N); used only
    /// by a tyre with a relaxation length.
    pub fy_lagged_n: f64,
}

/// A wheel's force in the world (N) and what it records of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelForce {
    /// The force on the body at the wheel (N).
    pub force_n: Vector,
    /// Tyre slip angle s = atan(v_lat / max(|v_long|, v_min)) (rad); NaN
    /// on a step not recorded whose tyre law reads only tan s
    /// ([`super::tyre::TyreModel::reads_slip_angle`]).
    pub tyre_slip_rad: f64,
    /// Longitudinal force in the wheel frame (N).
    pub fx_n: f64,
    /// Lateral force in the wheel frame, positive to the wheel's left (N).
    pub fy_n: f64,
}

/// The force of wheel `w` for `inputs`: the tyre model's lateral force at the
/// floored slip angle, the drive share and rolling resistance along the
/// wheel, both scaled onto the friction ellipse if they exceed μF_z.
///
/// With a relaxation length σ > 0 the lateral force is the previous step's
/// `state` lagged towards the tyre model's value ([`relax`], τ = σ/max(|v_long|, v_min)).
pub fn wheel_force(w: &Wheel, inputs: &WheelInputs, state: &mut WheelState) -> WheelForce {
    let e = inputs.heading;
    let n = Vector::new(-e.y, e.x);
    let v = inputs.velocity_mps;
    let (v_long, v_lat) = (v.dot(e), v.dot(n));
    let vmin = inputs.min_slip_speed_mps;
    // The angle is an atan2, a fifth of a wheel's force: made only where
    // the law or the trace reads it (Fiala reads tan s alone).
    let v_ref = v_long.abs().max(vmin);
    let slip = if inputs.record || w.tyre.reads_slip_angle() {
        Slip::of_velocity(v_lat, v_ref)
    } else {
        Slip::of_tangent(v_lat, v_ref)
    };
    let fz = inputs.fz_n;
    let mut fy = w.tyre.lateral_force_at(slip, fz, inputs.mu);
    let sigma = w.tyre.relaxation_length_m;
    if sigma > 0.0 {
        fy = relax(
            state.fy_lagged_n,
            fy,
            sigma,
            v_long.abs().max(vmin),
            inputs.dt_s,
        );
        state.fy_lagged_n = fy;
    }
    // Rolling resistance opposes the rolling direction, faded in below v_min
    // so that it does not chatter at standstill.
    let rolling = -inputs.rolling_resistance * fz * (v_long / vmin).clamp(-1.0, 1.0);
    // A friction curve's force may exceed μ F_z (its values are forces per
    // unit load): its ellipse is μ F_z times the curve's peak.
    let (fx, fy) = friction_ellipse(
        inputs.drive_n + rolling,
        fy,
        inputs.mu * w.tyre.peak_ratio(),
        fz,
    );
    WheelForce {
        force_n: e * fx + n * fy,
        tyre_slip_rad: slip.angle_rad,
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
            kappa: 0.0,
            omega_radps: None,
            torque_nm: None,
        }
    }
}
