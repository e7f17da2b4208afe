//! Vehicle specifications and their rapier bodies: AS and ES as one body,
//! RS as two frames joined by a revolute joint at the hinge.
//!
//! Body frames: x forward, y to the left. The rear body's origin is the
//! rear-axle midpoint; the RS front frame's origin is the front-axle midpoint.
//! Rapier integrates the bodies; cosim only computes the wheel forces.

use rapier2d_f64::prelude::*;
use serde::{Deserialize, Serialize};

use super::tyre::TyreModel;
use super::wheel_spin::WheelSpinSpec;
use crate::kinematics::Geometry;

/// Standard gravity (m/s²), for the static normal loads.
pub const GRAVITY_MPS2: f64 = 9.81;

/// Mass properties of one rigid body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Mass (kg), > 0.
    pub mass_kg: f64,
    /// Yaw moment of inertia about the CG (kg·m²), > 0.
    pub yaw_inertia_kgm2: f64,
    /// CG position along the body from its axle towards the other axle (m):
    /// for AS and ES from the rear axle forward; for the RS front frame from
    /// the front axle back towards the hinge; for the RS rear frame from the
    /// rear axle forward towards the hinge.
    pub cg_from_axle_m: f64,
}

impl BodySpec {
    /// The two RS frames (front, rear) that reproduce a rigid body of mass
    /// `m` (kg), yaw inertia `i` about its CG (kg·m²) and CG `x` (m) ahead of
    /// the rear axle, with l₁ = `l1`, l₂ = `l2` (m), L = l₁ + l₂: each
    /// frame's CG at c = min(L/8, l₁, l₂) from its own axle, m₁ from
    /// m₁(L − c) + m₂c = m x (kept within 5–95 % of m: a CG outside the
    /// frames' reach becomes the nearest reachable one), and the frames' own
    /// inertias sharing, by mass, what the parallel-axis terms leave of I
    /// (at least 5 % of it). Used by `cosim rank` and the validation reports.
    pub fn frames_for(m: f64, i: f64, x: f64, l1: f64, l2: f64) -> [BodySpec; 2] {
        let l = l1 + l2;
        let c = (l / 8.0).min(l1).min(l2);
        // Front frame CG at L − c from the rear axle, rear frame CG at c.
        let m1 = (m * (x - c) / (l - 2.0 * c)).clamp(0.05 * m, 0.95 * m);
        let m2 = m - m1;
        let combined = (m1 * (l - c) + m2 * c) / m;
        let (d1, d2) = ((l - c) - combined, combined - c);
        let own = (i - m1 * d1 * d1 - m2 * d2 * d2).max(0.05 * i);
        [
            BodySpec {
                mass_kg: m1,
                yaw_inertia_kgm2: own * m1 / m,
                cg_from_axle_m: c,
            },
            BodySpec {
                mass_kg: m2,
                yaw_inertia_kgm2: own * m2 / m,
                cg_from_axle_m: c,
            },
        ]
    }
}

/// Which axles the speed controller drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Drive {
    /// Rear axle only (the paper's AS).
    Rear,
    /// Front axle only.
    Front,
    /// All four wheels (LHDs, the paper's ES).
    All,
}

impl Drive {
    /// The layout as a scenario file writes it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rear => "Rear",
            Self::Front => "Front",
            Self::All => "All",
        }
    }
}

/// The articulation actuator of an RS vehicle: rapier's force-based joint
/// motor, a position servo with a torque limit like a steering cylinder.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(default)]
pub struct ArticulationSpec {
    /// Servo stiffness (N·m/rad), default 2e6.
    pub stiffness_nm_per_rad: f64,
    /// Servo damping (N·m·s/rad), default 2e5.
    pub damping_nms_per_rad: f64,
    /// Torque limit of the cylinders (N·m), default 3e5.
    pub max_torque_nm: f64,
}

impl Default for ArticulationSpec {
    fn default() -> Self {
        Self {
            stiffness_nm_per_rad: 2.0e6,
            damping_nms_per_rad: 2.0e5,
            max_torque_nm: 3.0e5,
        }
    }
}

/// The rigid bodies of a vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bodies {
    /// AS and ES: one body carrying both axles.
    Rigid(BodySpec),
    /// RS: the front frame (front axle) and the rear frame (rear axle),
    /// joined at the hinge by the articulation actuator.
    Articulated {
        /// Front frame.
        front: BodySpec,
        /// Rear frame.
        rear: BodySpec,
        /// The hinge's actuator.
        articulation: ArticulationSpec,
    },
}

/// Everything physical about a vehicle, checked, in SI units and radians.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleSpec {
    /// Steering geometry and lengths (m).
    pub geometry: Geometry,
    /// Track width, between left and right wheel centres (m).
    pub track_m: f64,
    /// The bodies: one for AS and ES, two frames for RS.
    pub bodies: Bodies,
    /// CG height for load transfer (m); 0 gives static loads only.
    pub cg_height_m: f64,
    /// Tyre model of each front wheel.
    pub front_tyre: TyreModel,
    /// Tyre model of each rear wheel.
    pub rear_tyre: TyreModel,
    /// Driven axles.
    pub drive: Drive,
    /// Drive-force limit of the whole vehicle (N).
    pub max_drive_force_n: f64,
    /// Steering lock: the largest |γ| (rad).
    pub max_steering_rad: f64,
    /// Steering rate limit (rad/s).
    pub steering_rate_radps: f64,
    /// Speed below which the slip-angle denominator is held (m/s):
    /// s = atan(v_lat / max(|v_long|, v_min)). At standstill the tyre acts as a
    /// lateral damper of C_α / v_min instead of dividing by zero.
    pub min_slip_speed_mps: f64,
    /// Rolling-resistance coefficient (F = c_rr·F_z against the rolling direction).
    pub rolling_resistance: f64,
    /// Wheel spin: rotating wheels with slip ratio and drive torque; `None`
    /// (the default) applies the controller's force at the contacts.
    pub wheel_spin: Option<WheelSpinSpec>,
    /// Aerodynamic downforce and drag; `None`: none.
    pub aero: Option<super::aero::Aero>,
    /// Steering system delay (s), `driver::SteeringSystem`.
    pub steering_delay_s: f64,
    /// Steering system first-order lag (s).
    pub steering_lag_s: f64,
    /// Drive torque at full throttle (N·m), the driven wheels' total, for a
    /// throttle-driven run (`SpeedSpec::Throttle`); `None` without a motor map.
    pub motor_torque_nm: Option<f64>,
}

/// Front or rear axle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axle {
    /// Front axle.
    Front,
    /// Rear axle.
    Rear,
}

/// One wheel as the force computation sees it.
#[derive(Debug, Clone, Copy)]
pub struct Wheel {
    /// Short name: fl, fr, rl, rr.
    pub name: &'static str,
    /// Which axle.
    pub axle: Axle,
    /// +1 left, −1 right.
    pub side: f64,
    /// Position in its body's frame (m).
    pub local: Vector,
    /// Static normal load (N).
    pub fz_static_n: f64,
    /// Tyre model.
    pub tyre: TyreModel,
    /// Whether the speed controller drives it.
    pub driven: bool,
}

impl VehicleSpec {
    /// Total mass (kg).
    pub fn mass_kg(&self) -> f64 {
        match &self.bodies {
            Bodies::Rigid(b) => b.mass_kg,
            Bodies::Articulated { front, rear, .. } => front.mass_kg + rear.mass_kg,
        }
    }

    /// The smallest body mass per wheel it carries (kg): a quarter of the
    /// rigid body, half of the lighter RS frame.
    pub fn mass_per_wheel_kg(&self) -> f64 {
        match &self.bodies {
            Bodies::Rigid(b) => b.mass_kg / 4.0,
            Bodies::Articulated { front, rear, .. } => front.mass_kg.min(rear.mass_kg) / 2.0,
        }
    }

    /// Distance of the vehicle's CG ahead of the rear axle in the straight
    /// configuration (m). For RS the hinge is a vertical pin, which locks pitch
    /// between the frames, so the axle loads follow from the combined CG.
    pub fn cg_ahead_of_rear_axle_m(&self) -> f64 {
        let l = self.geometry.length_m();
        match &self.bodies {
            Bodies::Rigid(b) => b.cg_from_axle_m,
            Bodies::Articulated {
                front: f, rear: r, ..
            } => {
                (r.mass_kg * r.cg_from_axle_m + f.mass_kg * (l - f.cg_from_axle_m))
                    / (f.mass_kg + r.mass_kg)
            }
        }
    }

    /// Static axle loads (front, rear) in N.
    pub fn static_axle_loads_n(&self) -> (f64, f64) {
        let w = self.mass_kg() * GRAVITY_MPS2;
        let x = self.cg_ahead_of_rear_axle_m();
        let l = self.geometry.length_m();
        (w * x / l, w * (l - x) / l)
    }

    /// The four wheels: fl, fr, rl, rr. Positions are in the frame of the body
    /// that carries them (rear-axle origin for AS/ES and the RS rear frame,
    /// front-axle origin for the RS front frame).
    pub fn wheels(&self) -> [Wheel; 4] {
        let (front_n, rear_n) = self.static_axle_loads_n();
        let half = self.track_m / 2.0;
        // RS: the front wheels sit on the front frame, whose origin is the front axle.
        let front_x = if self.geometry.is_articulated() {
            0.0
        } else {
            self.geometry.length_m()
        };
        let driven = |axle| {
            matches!(
                (self.drive, axle),
                (Drive::All, _) | (Drive::Front, Axle::Front) | (Drive::Rear, Axle::Rear)
            )
        };
        let wheel = |name, axle, side: f64| {
            let (x, fz, tyre) = match axle {
                Axle::Front => (front_x, front_n / 2.0, self.front_tyre),
                Axle::Rear => (0.0, rear_n / 2.0, self.rear_tyre),
            };
            Wheel {
                name,
                axle,
                side,
                local: Vector::new(x, side * half),
                fz_static_n: fz,
                tyre,
                driven: driven(axle),
            }
        };
        [
            wheel("fl", Axle::Front, 1.0),
            wheel("fr", Axle::Front, -1.0),
            wheel("rl", Axle::Rear, 1.0),
            wheel("rr", Axle::Rear, -1.0),
        ]
    }

    /// Wheel steer angles (rad) for bicycle-equivalent γ, in the order of
    /// [`Self::wheels`].
    ///
    /// AS: Ackermann, the ICC on the rear-axle line: tan δ = L tan γ / (L ∓ (t/2) tan γ).
    /// ES: double Ackermann about the mid-wheelbase line with h = L/2:
    /// tan δ = h tan γ / (h ∓ (t/2) tan γ), front +δ, rear −δ.
    /// RS: no steered wheels (the frames turn).
    pub fn steer_angles_rad(&self, gamma_rad: f64) -> [f64; 4] {
        let half = self.track_m / 2.0;
        let ack = |base: f64, side: f64| {
            let tg = gamma_rad.tan();
            (base * tg).atan2(base - side * half * tg)
        };
        match self.geometry {
            Geometry::Ackermann { wheelbase_m: l } => [ack(l, 1.0), ack(l, -1.0), 0.0, 0.0],
            Geometry::Explicit { wheelbase_m: l } => {
                let h = l / 2.0;
                let (fl, fr) = (ack(h, 1.0), ack(h, -1.0));
                [fl, fr, -fl, -fr]
            }
            Geometry::Articulated { .. } => [0.0; 4],
        }
    }
}

/// Handles of a vehicle's bodies in a rapier world.
#[derive(Debug, Clone, Copy)]
pub struct VehicleBodies {
    /// The body carrying the rear axle (the only body of AS and ES).
    pub rear: RigidBodyHandle,
    /// The body carrying the front axle (= `rear` for AS and ES).
    pub front: RigidBodyHandle,
    /// The hinge of RS.
    pub joint: Option<ImpulseJointHandle>,
}

/// Initial state: pose of the rear-axle midpoint, heading of the rear body,
/// steering angle and the rigid-body velocities to start with.
#[derive(Debug, Clone, Copy)]
pub struct InitialState {
    /// Rear-axle midpoint (m).
    pub x_m: f64,
    /// Rear-axle midpoint (m).
    pub y_m: f64,
    /// Rear-body heading θ (rad).
    pub theta_rad: f64,
    /// Initial γ (rad).
    pub gamma_rad: f64,
    /// Initial speed of the rear-axle midpoint (m/s).
    pub speed_mps: f64,
    /// Initial velocity of the rear-axle midpoint in the rear body frame
    /// (forward, left; m/s) and yaw rate (rad/s); `None`: the ideal motion
    /// of `gamma_rad` at `speed_mps`.
    pub body_velocity: Option<(f64, f64, f64)>,
}

fn rotate(angle: f64, v: Vector) -> Vector {
    let (s, c) = angle.sin_cos();
    Vector::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

impl VehicleSpec {
    /// Inserts the vehicle into `bodies`/`joints`, moving with the ideal
    /// rigid-body motion of its initial γ (rotation about the ideal ICC), so a
    /// steady turn starts in its ideal state and slip then builds up.
    ///
    /// # Panics
    ///
    /// If the bodies do not match the geometry (two frames with an
    /// articulated geometry, one body otherwise): the scenario check pairs
    /// them, so only a spec built by hand can.
    pub fn spawn(
        &self,
        init: &InitialState,
        bodies: &mut RigidBodySet,
        joints: &mut ImpulseJointSet,
    ) -> VehicleBodies {
        let g = init.gamma_rad;
        let p_r = Vector::new(init.x_m, init.y_m);
        // Direction of the rear-axle-midpoint velocity in the ideal motion.
        let rear_vel_dir = init.theta_rad + self.geometry.rear_wheel_angle_rad(g);
        // Ideal yaw rate ω = V / R_ideal (0 when straight), or as given.
        let (v_r, omega) = match init.body_velocity {
            Some((forward, left, omega)) => {
                (rotate(init.theta_rad, Vector::new(forward, left)), omega)
            }
            None => (
                Vector::new(rear_vel_dir.cos(), rear_vel_dir.sin()) * init.speed_mps,
                crate::kinematics::ideal_radius(&self.geometry, g)
                    .map(|r| init.speed_mps / r)
                    .unwrap_or(0.0),
            ),
        };
        // v(p) = v_r + ω × (p − p_r).
        let vel_at = |p: Vector| {
            let d = p - p_r;
            v_r + Vector::new(-omega * d.y, omega * d.x)
        };
        let make = |spec: &BodySpec, origin: Vector, heading: f64, com_local: Vector| {
            let com_world = origin + rotate(heading, com_local);
            RigidBodyBuilder::dynamic()
                .pose(Pose::new(origin, heading))
                .additional_mass_properties(MassProperties::new(
                    com_local,
                    spec.mass_kg,
                    spec.yaw_inertia_kgm2,
                ))
                .linvel(vel_at(com_world)) // rapier's linvel is the CG velocity
                .angvel(omega)
                .can_sleep(false)
                .build()
        };
        match (self.geometry, self.bodies) {
            (_, Bodies::Rigid(b)) => {
                let h = bodies.insert(make(
                    &b,
                    p_r,
                    init.theta_rad,
                    Vector::new(b.cg_from_axle_m, 0.0),
                ));
                VehicleBodies {
                    rear: h,
                    front: h,
                    joint: None,
                }
            }
            (
                Geometry::Articulated { l1_m, l2_m },
                Bodies::Articulated {
                    front: f,
                    rear: r,
                    articulation: a,
                },
            ) => {
                let theta1 = init.theta_rad + g;
                let hinge = p_r + rotate(init.theta_rad, Vector::new(l2_m, 0.0));
                let p_f = hinge + rotate(theta1, Vector::new(l1_m, 0.0));
                let rear = bodies.insert(make(
                    &r,
                    p_r,
                    init.theta_rad,
                    Vector::new(r.cg_from_axle_m, 0.0),
                ));
                let front =
                    bodies.insert(make(&f, p_f, theta1, Vector::new(-f.cg_from_axle_m, 0.0)));
                let lock = self.max_steering_rad;
                let joint = RevoluteJointBuilder::new()
                    .local_anchor1(Vector::new(l2_m, 0.0))
                    .local_anchor2(Vector::new(-l1_m, 0.0))
                    .motor_model(MotorModel::ForceBased)
                    .motor_position(g, a.stiffness_nm_per_rad, a.damping_nms_per_rad)
                    .motor_max_force(a.max_torque_nm)
                    .limits([-lock, lock])
                    .build();
                let j = joints.insert(rear, front, joint, true);
                VehicleBodies {
                    rear,
                    front,
                    joint: Some(j),
                }
            }
            (_, Bodies::Articulated { .. }) => {
                unreachable!(
                    "the scenario check pairs two frames with the articulated geometry only"
                )
            }
        }
    }
}
