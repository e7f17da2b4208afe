//! The step loop: one rapier world, one vehicle, tyre forces from the terrain.
//!
//! Each step: read the sensors, let the driver command γ and a drive force
//! (a drive torque with wheel spin, advancing each wheel's ω implicitly:
//! `super::wheel_spin`), compute every wheel's force from its own
//! contact-point velocity and the μ under it, apply the forces to the rapier
//! bodies, and let rapier integrate.
//! The forces are held over the step (rapier's sub-steps included).

use rapier2d_f64::prelude::*;

use super::driver::{interpolate, SpeedController, SpeedSpec, SteeringCommand, SteeringSystem};
use super::sensors::read_kinematics;
use super::terrain::Terrain;
use super::tyre::{relax, Slip};
use super::vehicle::{Axle, Bodies, Drive, InitialState, VehicleBodies, VehicleSpec, Wheel};
use super::wheel_force::{wheel_force, LoadLevers, LoadTransfer, WheelInputs, WheelState};
use super::wheel_spin::{advance_omega, Differential, SpinContact, WheelSpinSpec};
use crate::trace::{Kinematics, Sample, WheelSample};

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

/// Bounds past which a run is declared diverged and stopped.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Guard {
    /// Largest speed of the rear-axle midpoint (m/s), default 100: no
    /// vehicle cosim models drives that fast.
    pub max_speed_mps: f64,
    /// Largest yaw rate (rad/s), default 20: no vehicle cosim models yaws
    /// that fast without having spun out.
    pub max_yaw_rate_radps: f64,
}

impl Default for Guard {
    fn default() -> Self {
        Self {
            max_speed_mps: 100.0,
            max_yaw_rate_radps: 20.0,
        }
    }
}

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
    /// Delay and lag between the command and the road wheels.
    steering_system: SteeringSystem,
    speed: SpeedSpec,
    controller: SpeedController,
    mass_kg: f64,
    /// The mass the speed controller accelerates (kg): the vehicle's, plus
    /// the wheels' rotation 4 I/r² with wheel spin.
    controlled_mass_kg: f64,
    /// Steering actuator angle (rad) and rate (rad/s).
    gamma_rad: f64,
    gamma_rate_radps: f64,
    /// The previous step's forces, for the load transfer.
    transfer: LoadTransfer,
    /// Each wheel's memory (relaxation), fl, fr, rl, rr.
    states: [WheelState; 4],
    /// Wheel speeds ω (rad/s) with wheel spin, fl, fr, rl, rr; set to
    /// rolling without slip at the first step.
    omega_radps: [f64; 4],
    omega_ready: bool,
    /// Masses (kg) of the bodies carrying the front and the rear axle (both
    /// the whole mass for AS and ES), for gravity on a slope.
    front_mass_kg: f64,
    rear_mass_kg: f64,
    /// Wheel steer angles (rad) for `steer_gamma_rad`, with their cos and sin.
    steer_gamma_rad: f64,
    steer_rad: [f64; 4],
    steer_cs: [(f64, f64); 4],
    /// The wheels' part of the sample being made.
    wheel_samples: [WheelSample; 4],
    /// γ for which `rear_cs` holds the cos and sin of the rear wheel angle.
    rear_gamma_rad: f64,
    rear_cs: (f64, f64),
    guard: Guard,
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
    /// Its steering system, with its history.
    pub steering_system: SteeringSystem,
    /// Its target speed.
    pub speed: SpeedSpec,
    /// Its speed loop.
    pub controller: SpeedController,
    /// Its initial state.
    pub init: InitialState,
    /// When to declare the run diverged.
    pub guard: Guard,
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
            steering_system,
            speed,
            controller,
            init,
            guard,
        } = setup;
        let bodies = spec.spawn(&init, &mut world.bodies, &mut world.impulse_joints);
        // rapier merges the additional mass properties only at the first step;
        // do it now so that the readings at t = 0 use the true centre of mass.
        for h in [bodies.rear, bodies.front] {
            world.bodies[h].recompute_mass_properties_from_colliders(&world.colliders);
        }
        let wheels = spec.wheels();
        let (front_mass_kg, rear_mass_kg) = match spec.bodies {
            Bodies::Rigid(b) => (b.mass_kg, b.mass_kg),
            Bodies::Articulated { front, rear, .. } => (front.mass_kg, rear.mass_kg),
        };
        // With wheel spin the drive also accelerates the wheels' rotation:
        // the controller's mass is the translational equivalent m + 4 I/r².
        let spin_mass_kg = spec.wheel_spin.map_or(0.0, |w| {
            4.0 * w.inertia_kgm2 / (w.rolling_radius_m * w.rolling_radius_m)
        });
        Self {
            mass_kg: spec.mass_kg(),
            controlled_mass_kg: spec.mass_kg() + spin_mass_kg,
            states: [WheelState::default(); 4],
            omega_radps: [0.0; 4],
            omega_ready: false,
            front_mass_kg,
            rear_mass_kg,
            wheels,
            bodies,
            terrain,
            steering,
            steering_system,
            speed,
            controller,
            gamma_rad: init.gamma_rad,
            gamma_rate_radps: 0.0,
            transfer: LoadTransfer::default(),
            steer_gamma_rad: f64::NAN,
            steer_rad: [0.0; 4],
            steer_cs: [(1.0, 0.0); 4],
            wheel_samples: [WheelSample::default(); 4],
            rear_gamma_rad: f64::NAN,
            rear_cs: (1.0, 0.0),
            guard,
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
            // No target: the throttle drives (the trace's target column is NaN).
            SpeedSpec::Throttle(_) => (f64::NAN, 0.0),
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
        let rear_dir = self.rear_direction(rot_r);
        // The controlled speed: V = |v_r|, the speed of the rear-axle
        // midpoint, signed by its component along the rear wheel direction
        // (negative reversing). That component alone would be V cos α, so
        // holding it would drive a turn at V = V_target / cos α.
        let speed = if v_r.dot(rear_dir) < 0.0 {
            -v_r.length()
        } else {
            v_r.length()
        };

        let gamma_step = self.steer(joints, p_r, rear_dir);

        let target = self.target_speed();
        let (drive, hold_brakes) = self.drive_demand(target, speed);
        let n_driven = self.wheels.iter().filter(|w| w.driven).count().max(1) as f64;

        // Wheel forces. The wheel angles change only with γ: keep their
        // cosines and sines between steps.
        if gamma_step != self.steer_gamma_rad {
            self.steer_gamma_rad = gamma_step;
            self.steer_rad = self.spec.steer_angles_rad(gamma_step);
            self.steer_cs = self.steer_rad.map(|d| (d.cos(), d.sin()));
        }
        let levers = LoadLevers {
            cg_height_m: self.spec.cg_height_m,
            track_m: self.spec.track_m,
            length_m: geometry.length_m(),
        };
        let mut transfer = LoadTransfer::default();
        let mut total_force = Vector::ZERO;
        // Aerodynamics at the forward speed of the rear body: downforce on
        // this step's normal loads, drag at the CG.
        let forward = v_r.dot(Vector::new(rot_r.re, rot_r.im));
        let drag = self.spec.aero.map(|a| {
            self.transfer.downforce_n = a.wheel_downforce_n(forward);
            a.drag_n(forward)
        });
        // In-plane gravity under the front and the rear wheels (m/s², summed).
        let mut gravity = [Vector::ZERO; 2];
        for handle in [self.bodies.rear, self.bodies.front] {
            let rb = &mut bodies[handle];
            rb.reset_forces(false);
            rb.reset_torques(false);
        }
        if let Some(spin) = self.spec.wheel_spin {
            self.spinning_wheel_forces(
                bodies,
                &spin,
                drive,
                hold_brakes,
                speed,
                &levers,
                &mut transfer,
                &mut total_force,
                &mut gravity,
            );
        } else {
            self.tyre_forces(
                bodies,
                drive / n_driven,
                &levers,
                &mut transfer,
                &mut total_force,
                &mut gravity,
                record,
            );
        }
        if let Some(d) = drag.filter(|d| *d > 0.0) {
            let rb = &mut bodies[self.bodies.rear];
            let v_cg = rb.velocity_at_point(rb.center_of_mass());
            let f = -v_cg.normalize_or_zero() * d;
            rb.add_force(f, true);
            total_force += f;
            transfer.add_body_force(rot_r, f);
        }
        self.transfer = transfer;
        if self.terrain.is_sloped() {
            self.weight_on_slopes(bodies, gravity, &mut total_force);
        }

        Ok(kin.map(|kin| Sample {
            t_s: self.t_s,
            kin,
            lat_accel_mps2: self.lateral_acceleration(bodies, total_force),
            drive_force_n: drive,
            target_speed_mps: target.0,
            wheels: self.wheel_samples,
        }))
    }

    /// The rear wheel direction: θ plus the rear wheel angle (−γ for ES),
    /// whose sine and cosine change only with γ.
    #[inline]
    fn rear_direction(&mut self, rot_r: Rotation) -> Vector {
        if self.rear_gamma_rad != self.gamma_rad {
            self.rear_gamma_rad = self.gamma_rad;
            let (s, c) = self
                .spec
                .geometry
                .rear_wheel_angle_rad(self.gamma_rad)
                .sin_cos();
            self.rear_cs = (c, s);
        }
        let (c, s) = self.rear_cs;
        Vector::new(rot_r.re * c - rot_r.im * s, rot_r.im * c + rot_r.re * s)
    }

    /// Driver: the steering command through the actuator's rate limit and
    /// lock, the articulation's motor set to it; returns the mean steering
    /// angle over the step. `p_r` and `rear_dir` are the rear axle's
    /// position and wheel direction.
    #[inline]
    fn steer(&mut self, joints: &mut ImpulseJointSet, p_r: Vector, rear_dir: Vector) -> f64 {
        let geometry = self.spec.geometry;
        let lock = self.spec.max_steering_rad;
        let path_heading = if matches!(self.steering, SteeringCommand::Pursuit(_)) {
            rear_dir.y.atan2(rear_dir.x)
        } else {
            0.0 // unused by fixed and profiled steering
        };
        let command = self.steering_system.output(
            self.t_s,
            self.steering
                .gamma_rad(&geometry, self.t_s, p_r.x, p_r.y, path_heading, lock),
            self.dt_s,
        );
        let max_delta = self.spec.steering_rate_radps * self.dt_s;
        let delta = (command - self.gamma_rad).clamp(-max_delta, max_delta);
        self.gamma_rate_radps = delta / self.dt_s;
        // The actuator reaches the new angle over this step; the step sees its mean.
        let gamma_step = self.gamma_rad + delta / 2.0;
        // The articulation motor's target, as last set (`spawn` built the
        // joint with the initial γ).
        let motor_gamma_rad = self.gamma_rad;
        self.gamma_rad += delta;
        if let (
            Some(j),
            Bodies::Articulated {
                articulation: a, ..
            },
        ) = (self.bodies.joint, self.spec.bodies)
        {
            // Only when the target moved: rapier takes a joint borrowed
            // mutably as changed, and relinks it in its islands and wakes
            // its bodies at the next step (setting the same target again
            // changes nothing else).
            if motor_gamma_rad != self.gamma_rad {
                if let Some(joint) = joints.get_mut(j, true) {
                    joint.data.set_motor_position(
                        JointAxis::AngX,
                        self.gamma_rad,
                        a.stiffness_nm_per_rad,
                        a.damping_nms_per_rad,
                    );
                }
            }
        }
        gamma_step
    }

    /// Speed control of the rear-axle midpoint, V (signed `speed`) to
    /// `target`: the drive force, and with the throttle's motor map whether
    /// the brakes hold (see [`Self::spinning_wheel_forces`]).
    #[inline]
    fn drive_demand(&mut self, target: (f64, f64), speed: f64) -> (f64, Option<bool>) {
        match (&self.speed, self.spec.wheel_spin) {
            // The motor map: throttle × full torque, as a force at the
            // rolling radius (the spin path applies it as F·r); 0 brakes.
            (SpeedSpec::Throttle(p), Some(spin)) => {
                let throttle = interpolate(p, self.t_s);
                let torque = throttle * self.spec.motor_torque_nm.unwrap_or(0.0);
                (torque / spin.rolling_radius_m, Some(throttle == 0.0))
            }
            _ => (
                self.controller.force_n(
                    target,
                    speed,
                    self.controlled_mass_kg,
                    self.spec.max_drive_force_n,
                    self.dt_s,
                ),
                None,
            ),
        }
    }

    /// The wheel forces without wheel spin: each wheel's tyre force at its
    /// contact, `drive_n` on each driven wheel, applied to its body and
    /// recorded in `wheel_samples` when `record`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn tyre_forces(
        &mut self,
        bodies: &mut RigidBodySet,
        drive_n: f64,
        levers: &LoadLevers,
        transfer: &mut LoadTransfer,
        total_force: &mut Vector,
        gravity: &mut [Vector; 2],
        record: bool,
    ) {
        for (i, w) in self.wheels.iter().enumerate() {
            let handle = match w.axle {
                Axle::Front => self.bodies.front,
                Axle::Rear => self.bodies.rear,
            };
            let rb = &bodies[handle];
            let rot = *rb.rotation();
            let p = *rb.position() * w.local;
            // Wheel heading = body rotation ∘ steer angle.
            let (cd, sd) = self.steer_cs[i];
            let surface = self.terrain.surface_at(p.x, p.y);
            gravity[usize::from(w.axle == Axle::Rear)] += surface.gravity_mps2;
            let fz = self.transfer.normal_load_n(w, levers, &surface);
            let f = wheel_force(
                w,
                &WheelInputs {
                    heading: Vector::new(rot.re * cd - rot.im * sd, rot.im * cd + rot.re * sd),
                    velocity_mps: rb.velocity_at_point(p),
                    fz_n: fz,
                    mu: surface.mu,
                    drive_n: if w.driven { drive_n } else { 0.0 },
                    min_slip_speed_mps: self.spec.min_slip_speed_mps,
                    rolling_resistance: surface
                        .rolling_resistance
                        .unwrap_or(self.spec.rolling_resistance),
                    dt_s: self.dt_s,
                    record,
                },
                &mut self.states[i],
            );
            *total_force += f.force_n;
            transfer.add(w.axle, rot, f.force_n);
            if record {
                self.wheel_samples[i] = f.sample(fz, surface.mu, surface.patch, self.steer_rad[i]);
            }
            bodies[handle].add_force_at_point(f.force_n, p, true);
        }
    }

    /// Weight on sloped terrain: it acts at each body's CG, its mass times
    /// the mean in-plane gravity under its wheels (exact on a uniform
    /// slope, a blend while a body straddles a patch edge).
    #[inline]
    fn weight_on_slopes(
        &self,
        bodies: &mut RigidBodySet,
        gravity: [Vector; 2],
        total_force: &mut Vector,
    ) {
        let [front, rear] = gravity;
        let pulls = if self.bodies.front == self.bodies.rear {
            [(self.bodies.rear, (front + rear) * (self.rear_mass_kg / 4.0))]
                .into_iter()
                .chain(None)
        } else {
            [(self.bodies.front, front * (self.front_mass_kg / 2.0))]
                .into_iter()
                .chain(Some((self.bodies.rear, rear * (self.rear_mass_kg / 2.0))))
        };
        for (handle, f) in pulls {
            bodies[handle].add_force(f, true);
            *total_force += f;
        }
    }

    /// The wheel forces with wheel spin (`physics::wheel_spin`): each
    /// wheel's contact, the drive torque `drive_n`·r through the
    /// differential (or, with brakes and a demand against the motion of
    /// speed `speed_mps`, the brakes), the implicit ω update, then each
    /// wheel's combined-slip force at its new ω, applied to its body and
    /// recorded in `wheel_samples`. `hold_brakes` is `None` under the speed
    /// loop (a demand against the motion brakes), `Some` when the throttle
    /// drives: `Some(true)` at zero throttle applies every wheel's full
    /// brake torque, a negative throttle is a reverse torque.
    #[allow(clippy::too_many_arguments)]
    fn spinning_wheel_forces(
        &mut self,
        bodies: &mut RigidBodySet,
        spin: &WheelSpinSpec,
        drive_n: f64,
        hold_brakes: Option<bool>,
        speed_mps: f64,
        levers: &LoadLevers,
        transfer: &mut LoadTransfer,
        total_force: &mut Vector,
        gravity: &mut [Vector; 2],
    ) {
        let r = spin.rolling_radius_m;
        let (contacts, frames, patches) = self.spin_contacts(bodies, r, levers, gravity);
        let driven = match self.spec.drive {
            Drive::Front => 0..2,
            Drive::Rear => 2..4,
            Drive::All => 0..4,
        };
        let locked = spin.differential == Differential::Locked;
        let (previous, drives, braking) = self.advance_wheels(
            spin,
            &contacts,
            driven.clone(),
            drive_n,
            hold_brakes,
            speed_mps,
        );
        let dt = self.dt_s;
        for (i, w) in self.wheels.iter().enumerate() {
            let c = &contacts[i];
            let omega = self.omega_radps[i];
            let (fx, mut fy) = c.force_n(omega, spin);
            let sigma = w.tyre.relaxation_length_m;
            if sigma > 0.0 {
                fy = relax(self.states[i].fy_lagged_n, fy, sigma, c.v_ref_mps, dt);
                self.states[i].fy_lagged_n = fy;
                // The lagged force back inside the ellipse, F_x kept (it
                // balances the wheel's torque); a friction curve's two
                // directions are separate, its lateral limit the curve's peak.
                let (dx, dy) = (c.mu * spin.tyre.friction_ratio * c.fz_n, c.mu * c.fz_n);
                let room = if w.tyre.is_friction_curve() {
                    dy * w.tyre.peak_ratio()
                } else {
                    (1.0 - (fx / dx).powi(2)).max(0.0).sqrt() * dy
                };
                fy = fy.clamp(-room, room);
            }
            let (p, e, n) = frames[i];
            let force = e * fx + n * fy;
            let handle = self.body_of(w);
            let rot = *bodies[handle].rotation();
            *total_force += force;
            transfer.add(w.axle, rot, force);
            // The torque the driveline gave this wheel: its own balance
            // I Δω/dt = T − τ_rr − r F_x on a locked shaft (no brakes while
            // it drives), the split share otherwise.
            let shaft = spin.inertia_kgm2 * (omega - previous[i]) / dt
                + c.rolling_torque_nm
                + r * fx
                + spin.damping_nms * omega;
            self.wheel_samples[i] = WheelSample {
                slip_rad: -c.slip.angle_rad,
                fz_n: c.fz_n,
                mu: c.mu,
                patch: patches[i],
                fy_n: fy,
                fx_n: fx,
                steer_rad: self.steer_rad[i],
                kappa: c.kappa(omega, r),
                omega_radps: Some(omega),
                torque_nm: Some(if locked && driven.contains(&i) && !braking {
                    shaft
                } else {
                    drives[i]
                }),
            };
            bodies[handle].add_force_at_point(force, p, true);
        }
    }

    /// Each wheel's contact for the spin path: the contact state the ω
    /// update needs, the contact point with the wheel's heading e and its
    /// normal n, and the terrain patch; the in-plane gravity is added to
    /// `gravity`.
    #[allow(clippy::type_complexity)]
    #[inline]
    fn spin_contacts(
        &self,
        bodies: &RigidBodySet,
        r: f64,
        levers: &LoadLevers,
        gravity: &mut [Vector; 2],
    ) -> (
        [SpinContact; 4],
        [(Vector, Vector, Vector); 4],
        [Option<usize>; 4],
    ) {
        let vmin = self.spec.min_slip_speed_mps;
        let mut contacts = [SpinContact {
            tyre: self.wheels[0].tyre,
            v_long_mps: 0.0,
            v_ref_mps: vmin,
            slip: Slip::of_angle(0.0),
            fz_n: 0.0,
            mu: 0.0,
            rolling_torque_nm: 0.0,
        }; 4];
        let mut frames = [(Vector::ZERO, Vector::ZERO, Vector::ZERO); 4];
        let mut patches = [None; 4];
        for (i, w) in self.wheels.iter().enumerate() {
            let rb = &bodies[self.body_of(w)];
            let rot = *rb.rotation();
            let p = *rb.position() * w.local;
            let (cd, sd) = self.steer_cs[i];
            let e = Vector::new(rot.re * cd - rot.im * sd, rot.im * cd + rot.re * sd);
            let n = Vector::new(-e.y, e.x);
            let v = rb.velocity_at_point(p);
            let (v_long, v_lat) = (v.dot(e), v.dot(n));
            let surface = self.terrain.surface_at(p.x, p.y);
            gravity[usize::from(w.axle == Axle::Rear)] += surface.gravity_mps2;
            let fz = self.transfer.normal_load_n(w, levers, &surface);
            let v_ref = v_long.abs().max(vmin);
            let c_rr = surface
                .rolling_resistance
                .unwrap_or(self.spec.rolling_resistance);
            contacts[i] = SpinContact {
                tyre: w.tyre,
                v_long_mps: v_long,
                v_ref_mps: v_ref,
                slip: Slip::of_velocity(v_lat, v_ref),
                fz_n: fz,
                mu: surface.mu,
                rolling_torque_nm: r * c_rr * fz * (v_long / vmin).clamp(-1.0, 1.0),
            };
            frames[i] = (p, e, n);
            patches[i] = surface.patch;
        }
        (contacts, frames, patches)
    }

    /// The implicit ω update of every wheel over the step: the drive torque
    /// `drive_n`·r split over the `driven` wheels (one shaft when locked),
    /// or the brakes (see [`Self::spinning_wheel_forces`]). Returns ω at the
    /// start of the step, each wheel's drive torque and whether it braked.
    #[inline]
    fn advance_wheels(
        &mut self,
        spin: &WheelSpinSpec,
        contacts: &[SpinContact; 4],
        driven: std::ops::Range<usize>,
        drive_n: f64,
        hold_brakes: Option<bool>,
        speed_mps: f64,
    ) -> ([f64; 4], [f64; 4], bool) {
        let r = spin.rolling_radius_m;
        let locked = spin.differential == Differential::Locked;
        if !self.omega_ready {
            // Rolling without slip; a locked shaft at its wheels' mean.
            self.omega_radps = contacts.map(|c| c.v_long_mps / r);
            if locked {
                let n = driven.len() as f64;
                let mean = driven.clone().map(|i| self.omega_radps[i]).sum::<f64>() / n;
                for i in driven.clone() {
                    self.omega_radps[i] = mean;
                }
            }
            self.omega_ready = true;
        }
        // Drive torque, or the brakes for a demand against the motion.
        let braking =
            hold_brakes.is_none() && spin.max_brake_torque_nm > 0.0 && drive_n * speed_mps < 0.0;
        let torque_nm = if braking { 0.0 } else { drive_n * r };
        let total_static: f64 = self.wheels.iter().map(|w| w.fz_static_n).sum();
        let brakes = self.wheels.map(|w| {
            if hold_brakes == Some(true) {
                spin.max_brake_torque_nm
            } else if braking {
                (drive_n.abs() * r * w.fz_static_n / total_static).min(spin.max_brake_torque_nm)
            } else {
                0.0
            }
        });
        let previous = self.omega_radps;
        let dt = self.dt_s;
        let per_driven = torque_nm / driven.len() as f64;
        let mut drives = [0.0; 4];
        for i in driven.clone() {
            drives[i] = per_driven;
        }
        if locked {
            let group = &contacts[driven.clone()];
            let brake: f64 = brakes[driven.clone()].iter().sum();
            let w = advance_omega(group, spin, previous[driven.start], torque_nm, brake, dt);
            for i in driven.clone() {
                self.omega_radps[i] = w;
            }
        }
        for i in 0..4 {
            if !(locked && driven.contains(&i)) {
                self.omega_radps[i] = advance_omega(
                    &contacts[i..=i],
                    spin,
                    previous[i],
                    drives[i],
                    brakes[i],
                    dt,
                );
            }
        }
        (previous, drives, braking)
    }

    /// The body that carries wheel `w`.
    fn body_of(&self, w: &Wheel) -> RigidBodyHandle {
        match w.axle {
            Axle::Front => self.bodies.front,
            Axle::Rear => self.bodies.rear,
        }
    }

    /// Appends a point to a profiled steering command (γ, rad) and speed
    /// target (m/s): a log streamed into a run. The points before the one
    /// that brackets the vehicle's clock are dropped, so the profiles hold
    /// only what the coming steps read; a run fed a point before it steps
    /// past it reads what it would read from the whole profile. A command
    /// that is not a profile is left as it is.
    fn feed(&mut self, t_s: f64, gamma_rad: f64, speed_mps: f64) {
        /// Profiles are trimmed when they reach this length (points), so
        /// that the drain is rare and the profile stays short.
        const TRIM_AT: usize = 64;
        let now = self.t_s;
        let extend = |p: &mut Vec<(f64, f64)>, value: f64| {
            if p.len() >= TRIM_AT {
                // Keep the last point at or before `now`: it brackets the
                // current step (`interpolate`'s `a`).
                let k = p.partition_point(|q| q.0 <= now).saturating_sub(1);
                p.drain(..k);
            }
            p.push((t_s, value));
        };
        if let SteeringCommand::Profile(p) = &mut self.steering {
            extend(p, gamma_rad);
        }
        if let SpeedSpec::Profile(p) = &mut self.speed {
            extend(p, speed_mps);
        }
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
        let g = self.guard;
        if speed > g.max_speed_mps {
            return Err(fail(format!(
                "speed {speed:.1} m/s above the bound of {} m/s (guard.max_speed_mps)",
                g.max_speed_mps
            )));
        }
        if yaw_radps.abs() > g.max_yaw_rate_radps {
            return Err(fail(format!(
                "yaw rate {yaw_radps:.1} rad/s above the bound of {} rad/s (guard.max_yaw_rate_radps)",
                g.max_yaw_rate_radps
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

    /// Time (s) of the next step.
    pub fn t_s(&self) -> f64 {
        self.vehicle.t_s
    }

    /// Appends a point (t s, γ rad, target speed m/s) to the profiled
    /// steering command and speed target, dropping the points the steps
    /// have passed: a log streamed into a run in constant memory. A step
    /// at t reads the profiles at t and t + dt, so the caller feeds every
    /// point up to one after t + dt before stepping; then the run is
    /// bit-identical to one given the whole profile at the start.
    pub fn feed(&mut self, t_s: f64, gamma_rad: f64, speed_mps: f64) {
        self.vehicle.feed(t_s, gamma_rad, speed_mps);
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

    /// Time (s) of vehicle `slot`'s next step; `None` once it is removed.
    pub fn t_s(&self, slot: usize) -> Option<f64> {
        self.vehicles.get(slot)?.as_ref().map(|v| v.t_s)
    }

    /// [`Simulation::feed`] for vehicle `slot` (nothing once it is removed).
    pub fn feed(&mut self, slot: usize, t_s: f64, gamma_rad: f64, speed_mps: f64) {
        if let Some(v) = self.vehicles.get_mut(slot).and_then(Option::as_mut) {
            v.feed(t_s, gamma_rad, speed_mps);
        }
    }

    /// Vehicles still in the world.
    pub fn active(&self) -> usize {
        self.vehicles.iter().filter(|v| v.is_some()).count()
    }

    /// Steps every vehicle still in the world once, handing `each` the
    /// slot and the result of every vehicle still in it: `Ok(None)` for a
    /// step that `record(slot)` does not record, `Err` for a vehicle that
    /// diverged (and is then removed). A callback rather than a vector of
    /// results: a sample is ~0.5 kB, and a batch steps tens of thousands of
    /// times a second.
    pub fn step(
        &mut self,
        record: impl Fn(usize) -> bool,
        mut each: impl FnMut(usize, Result<Option<Sample>, Diverged>),
    ) {
        for slot in 0..self.vehicles.len() {
            let Some(v) = self.vehicles[slot].as_mut() else {
                continue;
            };
            let r = v.apply(
                &mut self.world.bodies,
                &mut self.world.impulse_joints,
                record(slot),
            );
            if r.is_err() {
                self.remove(slot);
            }
            each(slot, r);
        }
        self.world.step();
        for v in self.vehicles.iter_mut().flatten() {
            v.advance();
        }
    }
}
