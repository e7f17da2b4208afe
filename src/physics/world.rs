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

/// The state of one vehicle in a rapier world: its bodies, driver, actuator
/// and the memory of the load transfer. The world itself is held by
/// [`Simulation`] (one vehicle) or [`Batch`] (many vehicles that never touch).
pub struct Vehicle {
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
    /// Wheel steer angles (rad) for `steer_gamma_rad`, with their cos and sin.
    steer_gamma_rad: f64,
    steer_rad: [f64; 4],
    steer_cs: [(f64, f64); 4],
    t_s: f64,
    step: u64,
    dt_s: f64,
}

/// Everything needed to put a vehicle into a world.
pub struct VehicleSetup {
    /// The vehicle (validated).
    pub spec: VehicleSpec,
    /// Its terrain.
    pub terrain: Terrain,
    /// Its steering command.
    pub steering: SteeringCommand,
    /// Its target speed.
    pub speed: SpeedSpec,
    /// Its initial state.
    pub init: InitialState,
}

/// A rapier world for a top-down plane.
fn new_world(settings: StepSettings) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::ZERO; // a top-down plane: weight enters only as F_z
    world.integration_parameters.dt = settings.dt_s;
    world.integration_parameters.num_solver_iterations = settings.substeps;
    world
}

impl Vehicle {
    /// Spawns the vehicle's bodies into `world`.
    fn spawn(setup: VehicleSetup, world: &mut PhysicsWorld, dt_s: f64) -> Self {
        let VehicleSetup {
            spec,
            terrain,
            steering,
            speed,
            init,
        } = setup;
        let bodies = spec.spawn(&init, &mut world.bodies, &mut world.impulse_joints);
        // rapier merges the additional mass properties only at the first step;
        // do it now so that the readings at t = 0 use the true centre of mass.
        for h in [bodies.rear, bodies.front] {
            world.bodies[h].recompute_mass_properties_from_colliders(&world.colliders);
        }
        let wheels = spec.wheels();
        Self {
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
            steer_gamma_rad: f64::NAN,
            steer_rad: [0.0; 4],
            steer_cs: [(1.0, 0.0); 4],
            t_s: 0.0,
            step: 0,
            dt_s,
            spec,
        }
    }

    /// Current sensor readings.
    fn kinematics(&self, bodies: &RigidBodySet) -> Kinematics {
        read_kinematics(
            &self.spec.geometry,
            &bodies[self.bodies.rear],
            &bodies[self.bodies.front],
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

    /// Reads the sensors, runs the driver and applies this step's wheel
    /// forces; returns the state at the start of the step with the forces
    /// applied over it. The world is stepped after this, then [`Self::advance`].
    fn apply(
        &mut self,
        bodies: &mut RigidBodySet,
        joints: &mut ImpulseJointSet,
        record: bool,
    ) -> Result<Option<Sample>, Diverged> {
        let geometry = self.spec.geometry;
        // What the driver and the guard need, without trigonometry: the full
        // sensor reading (α, β, θ by atan2) is made only for recorded samples.
        let (p_r, rot_r, v_r, yaw) = {
            let rb = &bodies[self.bodies.rear];
            let p = rb.translation();
            (p, *rb.rotation(), rb.velocity_at_point(p), rb.angvel())
        };
        self.check(p_r, rot_r, v_r, yaw)?;
        let kin = record.then(|| self.kinematics(bodies));
        // Rear wheel direction: θ, or θ − γ for ES.
        let rear_dir = match geometry {
            Geometry::Explicit { .. } => {
                let (s, c) = self.gamma_rad.sin_cos();
                Vector::new(rot_r.re * c + rot_r.im * s, rot_r.im * c - rot_r.re * s)
            }
            _ => Vector::new(rot_r.re, rot_r.im),
        };
        // The controlled speed: V = |v_r|, the speed of the rear-axle
        // midpoint, signed by its component along the rear wheel direction
        // (negative reversing). v_along alone would be V cos α, so holding it
        // would drive a turn at V = V_target / cos α.
        let v_along = v_r.dot(rear_dir);
        let v_signed = v_r.length().copysign(v_along);

        // Driver: steering command through the actuator's rate limit and lock.
        let lock = self.spec.max_steering_deg.to_radians();
        let path_heading = if matches!(self.steering, SteeringCommand::Pursuit(_)) {
            rear_dir.y.atan2(rear_dir.x)
        } else {
            0.0 // unused by fixed and profiled steering
        };
        let command =
            self.steering
                .gamma_rad(&geometry, self.t_s, p_r.x, p_r.y, path_heading, lock);
        let max_delta = self.spec.steering_rate_degps.to_radians() * self.dt_s;
        let delta = (command - self.gamma_rad).clamp(-max_delta, max_delta);
        self.gamma_rate_radps = delta / self.dt_s;
        // The actuator reaches the new angle over this step; the step sees its mean.
        let gamma_step = self.gamma_rad + delta / 2.0;
        self.gamma_rad += delta;
        if let Some(j) = self.bodies.joint {
            let a = self.spec.articulation;
            if let Some(joint) = joints.get_mut(j, true) {
                joint.data.set_motor_position(
                    JointAxis::AngX,
                    self.gamma_rad,
                    a.stiffness_nm_per_rad,
                    a.damping_nms_per_rad,
                );
            }
        }

        // Speed control of the rear-axle midpoint: V (signed) to the target.
        let target = self.target_speed();
        let drive = self.controller.force_n(
            target,
            v_signed,
            self.mass_kg,
            self.spec.max_drive_force_n,
            self.dt_s,
        );
        let n_driven = self.wheels.iter().filter(|w| w.driven).count().max(1) as f64;

        // Wheel forces. The wheel angles change only with γ: keep their
        // cosines and sines between steps.
        if gamma_step != self.steer_gamma_rad {
            self.steer_gamma_rad = gamma_step;
            self.steer_rad = self.spec.steer_angles_rad(gamma_step);
            self.steer_cs = self.steer_rad.map(|d| (d.cos(), d.sin()));
        }
        let h = self.spec.cg_height_m;
        let (track, length) = (self.spec.track_m, geometry.length_m());
        let vmin = self.spec.min_slip_speed_mps;
        let mut wheels = [WheelSample::default(); 4];
        let mut axle_fy = [0.0; 2];
        let mut axle_fx = [0.0; 2];
        let mut total_force = Vector::ZERO;
        for handle in [self.bodies.rear, self.bodies.front] {
            let rb = &mut bodies[handle];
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
            let rb = &bodies[handle];
            let rot = *rb.rotation();
            let p = *rb.position() * w.local;
            let v = rb.velocity_at_point(p);
            // Wheel heading = body rotation ∘ steer angle.
            let (cd, sd) = self.steer_cs[i];
            let e = Vector::new(rot.re * cd - rot.im * sd, rot.im * cd + rot.re * sd);
            let n = Vector::new(-e.y, e.x);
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
            let (bs, bc) = (rot.im, rot.re);
            axle_fy[ai] += -bs * f.x + bc * f.y;
            axle_fx[ai] += bc * f.x + bs * f.y;
            wheels[i] = WheelSample {
                slip_rad: -slip,
                fz_n: fz,
                mu: surface.mu,
                patch: surface.patch,
                fy_n: fy,
                fx_n: fx,
                steer_rad: self.steer_rad[i],
            };
            bodies[handle].add_force_at_point(f, p, true);
        }
        self.prev_axle_fy_n = axle_fy;
        self.prev_fx_n = axle_fx;

        Ok(kin.map(|kin| Sample {
            t_s: self.t_s,
            kin,
            lat_accel_mps2: self.lateral_acceleration(bodies, total_force),
            drive_force_n: drive,
            target_speed_mps: target.0,
            wheels,
        }))
    }

    /// Moves the vehicle's clock on after the world has stepped.
    fn advance(&mut self) {
        self.step += 1;
        self.t_s = self.step as f64 * self.dt_s;
    }

    /// CG acceleration normal to the CG velocity (m/s², positive left): the
    /// sum of the tyre forces over the mass (the hinge forces of RS cancel).
    fn lateral_acceleration(&self, bodies: &RigidBodySet, total_force: Vector) -> f64 {
        let mut momentum = Vector::ZERO;
        for handle in self.body_handles() {
            let rb = &bodies[handle];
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

    fn body_handles(&self) -> impl Iterator<Item = RigidBodyHandle> {
        let front = (self.bodies.front != self.bodies.rear).then_some(self.bodies.front);
        std::iter::once(self.bodies.rear).chain(front)
    }

    fn check(&self, p: Vector, rot: Rotation, v: Vector, yaw_radps: f64) -> Result<(), Diverged> {
        let fail = |cause: String| Diverged {
            step: self.step,
            t_s: self.t_s,
            cause,
        };
        let values = [
            p.x,
            p.y,
            rot.re,
            rot.im,
            v.x,
            v.y,
            yaw_radps,
            self.gamma_rad,
        ];
        if values.iter().any(|v| !v.is_finite()) {
            return Err(fail("non-finite state".into()));
        }
        let speed = v.length();
        if speed > MAX_SPEED_MPS {
            return Err(fail(format!(
                "speed {speed:.1} m/s above the bound of {MAX_SPEED_MPS} m/s"
            )));
        }
        if yaw_radps.abs() > MAX_YAW_RATE_RADPS {
            return Err(fail(format!(
                "yaw rate {yaw_radps:.1} rad/s above the bound of {MAX_YAW_RATE_RADPS} rad/s"
            )));
        }
        Ok(())
    }
}

/// One vehicle in its own rapier world.
pub struct Simulation {
    world: PhysicsWorld,
    vehicle: Vehicle,
}

impl Simulation {
    /// Builds the world and spawns the vehicle. Inputs are assumed validated.
    pub fn new(setup: VehicleSetup, settings: StepSettings) -> Self {
        let mut world = new_world(settings);
        let vehicle = Vehicle::spawn(setup, &mut world, settings.dt_s);
        Self { world, vehicle }
    }

    /// Current sensor readings.
    pub fn kinematics(&self) -> Kinematics {
        self.vehicle.kinematics(&self.world.bodies)
    }

    /// Advances one step; returns the state at the start of the step with the
    /// forces applied over it.
    pub fn step(&mut self) -> Result<Sample, Diverged> {
        self.step_recording(true).map(|s| s.expect("recorded"))
    }

    /// Advances one step; the sample only if `record` (a reading costs
    /// more than the step's forces, so traces are sampled).
    pub fn step_recording(&mut self, record: bool) -> Result<Option<Sample>, Diverged> {
        let sample = self.vehicle.apply(
            &mut self.world.bodies,
            &mut self.world.impulse_joints,
            record,
        )?;
        self.world.step();
        self.vehicle.advance();
        Ok(sample)
    }
}

/// Many vehicles in one rapier world. They have no colliders, so they never
/// interact; sharing the world shares rapier's fixed per-step cost (island
/// and solver set-up), which dominates a one-vehicle step. Each vehicle's
/// motion is the same as in its own world: rapier solves independent bodies
/// and joints independently (the batching test checks byte-identical traces).
pub struct Batch {
    world: PhysicsWorld,
    vehicles: Vec<Option<Vehicle>>,
}

impl Batch {
    /// An empty world with these step settings.
    pub fn new(settings: StepSettings) -> Self {
        Self {
            world: new_world(settings),
            vehicles: Vec::new(),
        }
    }

    /// Adds a vehicle; returns its slot.
    pub fn add(&mut self, setup: VehicleSetup) -> usize {
        let dt = self.world.integration_parameters.dt;
        self.vehicles
            .push(Some(Vehicle::spawn(setup, &mut self.world, dt)));
        self.vehicles.len() - 1
    }

    /// Removes a vehicle (finished or diverged) and its bodies and joint.
    pub fn remove(&mut self, slot: usize) {
        if let Some(v) = self.vehicles.get_mut(slot).and_then(Option::take) {
            for h in v.body_handles() {
                self.world.remove_body(h);
            }
        }
    }

    /// Vehicles still in the world.
    pub fn active(&self) -> usize {
        self.vehicles.iter().filter(|v| v.is_some()).count()
    }

    /// Steps every vehicle still in the world once; `None` for removed slots,
    /// `Some(Ok(None))` for a step that `record(slot)` does not record.
    /// A vehicle whose guard trips is removed and reports its [`Diverged`].
    pub fn step(
        &mut self,
        record: impl Fn(usize) -> bool,
    ) -> Vec<Option<Result<Option<Sample>, Diverged>>> {
        let mut out = Vec::with_capacity(self.vehicles.len());
        for slot in 0..self.vehicles.len() {
            let r = self.vehicles[slot].as_mut().map(|v| {
                v.apply(
                    &mut self.world.bodies,
                    &mut self.world.impulse_joints,
                    record(slot),
                )
            });
            if matches!(r, Some(Err(_))) {
                self.remove(slot);
            }
            out.push(r);
        }
        self.world.step();
        for v in self.vehicles.iter_mut().flatten() {
            v.advance();
        }
        out
    }
}
