//! The step loop: one rapier world, one vehicle, tyre forces from the terrain.
//!
//! Each step: read the sensors, let the driver command γ and a drive force,
//! compute every wheel's force from its own contact-point velocity and the μ
//! under it, apply the forces to the rapier bodies, and let rapier integrate.
//! The forces are held over the step (rapier's sub-steps included).

use rapier2d_f64::prelude::*;

use super::driver::{interpolate, SpeedController, SpeedSpec, SteeringCommand};
use super::sensors::{read_kinematics, Kinematics};
use super::terrain::Terrain;
use super::tyre::friction_ellipse;
use super::vehicle::{Axle, InitialState, VehicleBodies, VehicleSpec, Wheel};
use crate::kinematics::Geometry;

/// What one wheel did over one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WheelSample {
    /// Wheel slip angle, paper convention: wheel direction − contact-point velocity direction (rad).
    pub slip_rad: f64,
    /// Normal load (N).
    pub fz_n: f64,
    /// μ under the contact point.
    pub mu: f64,
    /// Index of the patch under the wheel (`None`: default ground).
    pub patch: Option<usize>,
    /// Lateral force in the wheel frame, positive to the wheel's left (N).
    pub fy_n: f64,
    /// Longitudinal force in the wheel frame (N).
    pub fx_n: f64,
    /// Steer angle of the wheel relative to its body (rad).
    pub steer_rad: f64,
}

/// The state at time `t_s` and the forces applied over the step that follows.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t_s: f64,
    /// The paper's kinematic quantities.
    pub kin: Kinematics,
    /// Lateral acceleration of the vehicle's CG, normal to its velocity, positive left (m/s²).
    pub lat_accel_mps2: f64,
    /// Commanded drive force of the whole vehicle (N).
    pub drive_force_n: f64,
    /// Target speed (m/s).
    pub target_speed_mps: f64,
    /// fl, fr, rl, rr.
    pub wheels: [WheelSample; 4],
}

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("simulation diverged at step {step} (t = {t_s:.4} s): {cause}")]
pub struct Diverged {
    /// Step index.
    pub step: u64,
    /// Time (s).
    pub t_s: f64,
    /// What went wrong.
    pub cause: String,
}

/// Bounds past which a run is declared diverged: no vehicle cosim models
/// drives at 100 m/s or yaws at 20 rad/s.
const MAX_SPEED_MPS: f64 = 100.0;
const MAX_YAW_RATE_RADPS: f64 = 20.0;

/// Integration settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSettings {
    /// Time step (s).
    pub dt_s: f64,
    /// rapier sub-steps per step (its `num_solver_iterations`).
    pub substeps: usize,
}

/// One vehicle in its own rapier world.
pub struct Simulation {
    world: PhysicsWorld,
    spec: VehicleSpec,
    bodies: VehicleBodies,
    wheels: [Wheel; 4],
    terrain: Terrain,
    steering: SteeringCommand,
    speed: SpeedSpec,
    controller: SpeedController,
    mass_kg: f64,
    /// Steering actuator angle (rad) and rate (rad/s).
    gamma_rad: f64,
    gamma_rate_radps: f64,
    /// Lateral force per axle (front, rear) and total longitudinal force of
    /// the previous step, in the carrying body's frame, for the load transfer.
    prev_axle_fy_n: [f64; 2],
    prev_fx_n: [f64; 2],
    t_s: f64,
    step: u64,
    dt_s: f64,
}

impl Simulation {
    /// Builds the world and spawns the vehicle. Inputs are assumed validated.
    pub fn new(
        spec: VehicleSpec,
        terrain: Terrain,
        steering: SteeringCommand,
        speed: SpeedSpec,
        init: InitialState,
        settings: StepSettings,
    ) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO; // a top-down plane: weight enters only as F_z
        world.integration_parameters.dt = settings.dt_s;
        world.integration_parameters.num_solver_iterations = settings.substeps;
        let bodies = spec.spawn(&init, &mut world.bodies, &mut world.impulse_joints);
        // rapier merges the additional mass properties only at the first step;
        // do it now so that the readings at t = 0 use the true centre of mass.
        for h in [bodies.rear, bodies.front] {
            world.bodies[h].recompute_mass_properties_from_colliders(&world.colliders);
        }
        let wheels = spec.wheels();
        Self {
            world,
            mass_kg: spec.mass_kg(),
            wheels,
            bodies,
            terrain,
            steering,
            speed,
            controller: SpeedController::default(),
            gamma_rad: init.gamma_rad,
            gamma_rate_radps: 0.0,
            prev_axle_fy_n: [0.0; 2],
            prev_fx_n: [0.0; 2],
            t_s: 0.0,
            step: 0,
            dt_s: settings.dt_s,
            spec,
        }
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.t_s
    }

    /// The terrain.
    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }

    /// Current sensor readings.
    pub fn kinematics(&self) -> Kinematics {
        read_kinematics(
            &self.spec.geometry,
            &self.world.bodies[self.bodies.rear],
            &self.world.bodies[self.bodies.front],
            self.gamma_rad,
            self.gamma_rate_radps,
        )
    }

    /// Target speed (m/s) and its rate over the coming step (m/s²).
    fn target_speed(&self) -> (f64, f64) {
        match &self.speed {
            SpeedSpec::Constant(v) => (*v, 0.0),
            SpeedSpec::Profile(p) => {
                let now = interpolate(p, self.t_s);
                (
                    now,
                    (interpolate(p, self.t_s + self.dt_s) - now) / self.dt_s,
                )
            }
        }
    }

    /// Advances one step; returns the state at the start of the step with the
    /// forces applied over it.
    pub fn step(&mut self) -> Result<Sample, Diverged> {
        let geometry = self.spec.geometry;
        let kin = self.kinematics();
        self.check(&kin)?;

        // Driver: steering command through the actuator's rate limit and lock.
        let lock = self.spec.max_steering_deg.to_radians();
        let path_heading = match geometry {
            Geometry::Explicit { .. } => kin.theta_rad - self.gamma_rad,
            _ => kin.theta_rad,
        };
        let command =
            self.steering
                .gamma_rad(&geometry, self.t_s, kin.x_m, kin.y_m, path_heading, lock);
        let max_delta = self.spec.steering_rate_degps.to_radians() * self.dt_s;
        let delta = (command - self.gamma_rad).clamp(-max_delta, max_delta);
        self.gamma_rate_radps = delta / self.dt_s;
        // The actuator reaches the new angle over this step; the step sees its mean.
        let gamma_step = self.gamma_rad + delta / 2.0;
        self.gamma_rad += delta;
        if let Some(j) = self.bodies.joint {
            let a = self.spec.articulation;
            if let Some(joint) = self.world.impulse_joints.get_mut(j, true) {
                joint.data.set_motor_position(
                    JointAxis::AngX,
                    self.gamma_rad,
                    a.stiffness_nm_per_rad,
                    a.damping_nms_per_rad,
                );
            }
        }

        // Speed control of the rear-axle midpoint.
        let target = self.target_speed();
        let drive = self.controller.force_n(
            target,
            kin.v_along_mps,
            self.mass_kg,
            self.spec.max_drive_force_n,
            self.dt_s,
        );
        let n_driven = self.wheels.iter().filter(|w| w.driven).count().max(1) as f64;

        // Wheel forces.
        let steer = self.spec.steer_angles_rad(gamma_step);
        let h = self.spec.cg_height_m;
        let (track, length) = (self.spec.track_m, geometry.length_m());
        let vmin = self.spec.min_slip_speed_mps;
        let mut wheels = [WheelSample::default(); 4];
        let mut axle_fy = [0.0; 2];
        let mut axle_fx = [0.0; 2];
        let mut total_force = Vector::ZERO;
        for handle in [self.bodies.rear, self.bodies.front] {
            let rb = &mut self.world.bodies[handle];
            rb.reset_forces(false);
            rb.reset_torques(false);
        }
        for (i, w) in self.wheels.iter().enumerate() {
            let handle = match w.axle {
                Axle::Front => self.bodies.front,
                Axle::Rear => self.bodies.rear,
            };
            let ai = match w.axle {
                Axle::Front => 0,
                Axle::Rear => 1,
            };
            let rb = &self.world.bodies[handle];
            let body_angle = rb.rotation().angle();
            let p = *rb.position() * w.local;
            let v = rb.velocity_at_point(p);
            let psi = body_angle + steer[i];
            let e = Vector::new(psi.cos(), psi.sin());
            let n = Vector::new(-psi.sin(), psi.cos());
            let (v_long, v_lat) = (v.dot(e), v.dot(n));
            let slip = v_lat.atan2(v_long.abs().max(vmin));
            let surface = self.terrain.surface_at(p.x, p.y);
            // Load transfer from the previous step's forces: lateral per axle
            // (roll centre at the ground, ΔF_z = F_y h / t), longitudinal
            // between the axles (ΔF_z = F_x h / L).
            let lateral = -w.side * self.prev_axle_fy_n[ai] * h / track;
            let fx_total = self.prev_fx_n[0] + self.prev_fx_n[1];
            let longitudinal = match w.axle {
                Axle::Front => -fx_total * h / length / 2.0,
                Axle::Rear => fx_total * h / length / 2.0,
            };
            let fz = (w.fz_static_n + lateral + longitudinal).max(0.0);
            let fy = w.tyre.lateral_force_n(slip, fz, surface.mu);
            let rolling = -self.spec.rolling_resistance * fz * (v_long / vmin).clamp(-1.0, 1.0);
            let fx = if w.driven { drive / n_driven } else { 0.0 } + rolling;
            let (fx, fy) = friction_ellipse(fx, fy, surface.mu, fz);
            let f = e * fx + n * fy;
            total_force += f;
            // In the carrying body's frame, for next step's load transfer.
            let (bs, bc) = body_angle.sin_cos();
            axle_fy[ai] += -bs * f.x + bc * f.y;
            axle_fx[ai] += bc * f.x + bs * f.y;
            wheels[i] = WheelSample {
                slip_rad: -slip,
                fz_n: fz,
                mu: surface.mu,
                patch: surface.patch,
                fy_n: fy,
                fx_n: fx,
                steer_rad: steer[i],
            };
            self.world.bodies[handle].add_force_at_point(f, p, true);
        }
        self.prev_axle_fy_n = axle_fy;
        self.prev_fx_n = axle_fx;

        let lat_accel = self.lateral_acceleration(total_force);
        let sample = Sample {
            t_s: self.t_s,
            kin,
            lat_accel_mps2: lat_accel,
            drive_force_n: drive,
            target_speed_mps: target.0,
            wheels,
        };
        self.world.step();
        self.step += 1;
        self.t_s = self.step as f64 * self.dt_s;
        Ok(sample)
    }

    /// CG acceleration normal to the CG velocity (m/s², positive left): the
    /// sum of the tyre forces over the mass (the hinge forces of RS cancel).
    fn lateral_acceleration(&self, total_force: Vector) -> f64 {
        let mut momentum = Vector::ZERO;
        for handle in self.body_handles() {
            let rb = &self.world.bodies[handle];
            momentum += rb.linvel() * rb.mass_properties().local_mprops.mass();
        }
        let v = momentum / self.mass_kg;
        if v.length() < 1e-9 {
            return 0.0;
        }
        let a = total_force / self.mass_kg;
        let u = v / v.length();
        u.x * a.y - u.y * a.x
    }

    fn body_handles(&self) -> Vec<RigidBodyHandle> {
        if self.bodies.rear == self.bodies.front {
            vec![self.bodies.rear]
        } else {
            vec![self.bodies.rear, self.bodies.front]
        }
    }

    fn check(&self, kin: &Kinematics) -> Result<(), Diverged> {
        let fail = |cause: String| Diverged {
            step: self.step,
            t_s: self.t_s,
            cause,
        };
        let values = [
            kin.x_m,
            kin.y_m,
            kin.theta_rad,
            kin.v_mps,
            kin.yaw_rate_radps,
            kin.gamma_rad,
        ];
        if values.iter().any(|v| !v.is_finite()) {
            return Err(fail("non-finite state".into()));
        }
        if kin.v_mps > MAX_SPEED_MPS {
            return Err(fail(format!(
                "speed {:.1} m/s above the bound of {MAX_SPEED_MPS} m/s",
                kin.v_mps
            )));
        }
        if kin.yaw_rate_radps.abs() > MAX_YAW_RATE_RADPS {
            return Err(fail(format!(
                "yaw rate {:.1} rad/s above the bound of {MAX_YAW_RATE_RADPS} rad/s",
                kin.yaw_rate_radps
            )));
        }
        Ok(())
    }
}
