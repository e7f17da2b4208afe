//! The vehicles of the validation reports, as scenario text.
//!
//! One reference vehicle — Gillespie's mid-size car proportions — in the three
//! geometries with identical mass, wheelbase, CG position, tyres and track.
//! The RS version splits the body into two frames whose combined CG and yaw
//! inertia equal the rigid body's.

use crate::kinematics::geometry::GeometryKind;
use crate::physics::vehicle::BodySpec;
use crate::scenario::{parse, Scenario, ScenarioError};

use super::template::Fill;

/// A validation run's scenario, its values at `{{name}}` placeholders.
const SCENARIO: &str = include_str!("vehicle_scenario.ron");

/// Parameters of a validation run.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleParams {
    /// Geometry.
    pub kind: GeometryKind,
    /// Total mass (kg).
    pub mass_kg: f64,
    /// Yaw inertia about the CG (kg·m²).
    pub yaw_inertia_kgm2: f64,
    /// Wheelbase L (m).
    pub wheelbase_m: f64,
    /// CG ahead of the rear axle (m).
    pub cg_ahead_of_rear_m: f64,
    /// CG height (m); 0 (the reference car) gives static loads only.
    pub cg_height_m: f64,
    /// RON of the front tyre model.
    pub front_tyre: String,
    /// RON of the rear tyre model.
    pub rear_tyre: String,
    /// Ground μ.
    pub mu: f64,
    /// Speed (m/s).
    pub speed_mps: f64,
    /// RON of the steering command.
    pub steering: String,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Time step (s).
    pub dt_s: f64,
    /// Start of the steady part (s).
    pub steady_after_s: f64,
    /// Drive layout ("Rear", "Front", "All"); `None` the geometry's usual
    /// one (AS rear, RS and ES all-wheel).
    pub drive: Option<&'static str>,
}

/// Per-tyre cornering stiffness of the reference car, front and rear (N/rad).
pub const CAR_CF: f64 = 50_000.0;
/// See [`CAR_CF`].
pub const CAR_CR: f64 = 60_000.0;
/// Static load of one front wheel of the reference car (N): the nominal
/// load at which its tyres have [`CAR_CF`].
pub const CAR_FZ_FRONT_N: f64 = 1500.0 * 9.81 * 1.43 / 2.6 / 2.0;
/// Static load of one rear wheel of the reference car (N), for [`CAR_CR`].
pub const CAR_FZ_REAR_N: f64 = 1500.0 * 9.81 * (2.6 - 1.43) / 2.6 / 2.0;

/// A tyre of law `law` ("Linear", "Fiala") with stiffness `c` (N/rad) at
/// nominal load `fz0` (N), Pacejka's load law with the default p_Ky2 = 2.
pub fn load_sensitive(law: &str, c: f64, fz0: f64) -> String {
    format!("{law}(cornering_stiffness_n_per_rad: {c:?}, nominal_load_n: {fz0:?})")
}

impl VehicleParams {
    /// The reference car: 1500 kg, 2500 kg·m², L = 2.6 m, CG 1.43 m ahead of
    /// the rear axle (55 % front), linear load-sensitive tyres of 50 and
    /// 60 kN/rad at its static wheel loads, μ = 1. At its own mass and CG
    /// and without load transfer (CG height 0) they are the constant-C_α
    /// tyres of the linear bicycle model; a heavier car or a moved CG loads
    /// them off their nominal load.
    pub fn car(kind: GeometryKind, speed_mps: f64, steering: &str) -> Self {
        Self {
            kind,
            mass_kg: 1500.0,
            yaw_inertia_kgm2: 2500.0,
            wheelbase_m: 2.6,
            cg_ahead_of_rear_m: 1.43,
            cg_height_m: 0.0,
            front_tyre: load_sensitive("Linear", CAR_CF, CAR_FZ_FRONT_N),
            rear_tyre: load_sensitive("Linear", CAR_CR, CAR_FZ_REAR_N),
            mu: 1.0,
            speed_mps,
            steering: steering.to_string(),
            duration_s: 30.0,
            dt_s: 0.001,
            steady_after_s: 15.0,
            drive: None,
        }
    }

    /// RS frames (mass kg, yaw inertia kg·m², CG from own axle m) that
    /// reproduce the rigid body's mass, CG and yaw inertia with
    /// l₁ = l₂ = L/2: [`BodySpec::frames_for`], the rule `cosim rank` uses.
    pub fn frames(&self) -> [(f64, f64, f64); 2] {
        let l = self.wheelbase_m;
        BodySpec::frames_for(
            self.mass_kg,
            self.yaw_inertia_kgm2,
            self.cg_ahead_of_rear_m,
            l / 2.0,
            l / 2.0,
        )
        .map(|b| (b.mass_kg, b.yaw_inertia_kgm2, b.cg_from_axle_m))
    }

    /// The scenario text.
    pub fn to_ron(&self, name: &str) -> String {
        let l = self.wheelbase_m;
        let (geometry, bodies, drive) = match self.kind {
            GeometryKind::Ackermann => (
                format!("Ackermann(wheelbase_m: {l:?})"),
                format!(
                    "body: (mass_kg: {:?}, yaw_inertia_kgm2: {:?}, cg_from_axle_m: {:?}),",
                    self.mass_kg, self.yaw_inertia_kgm2, self.cg_ahead_of_rear_m
                ),
                "Rear",
            ),
            GeometryKind::Explicit => (
                format!("Explicit(wheelbase_m: {l:?})"),
                format!(
                    "body: (mass_kg: {:?}, yaw_inertia_kgm2: {:?}, cg_from_axle_m: {:?}),",
                    self.mass_kg, self.yaw_inertia_kgm2, self.cg_ahead_of_rear_m
                ),
                "All",
            ),
            GeometryKind::Articulated => {
                let [(m1, i1, c1), (m2, i2, c2)] = self.frames();
                (
                    format!("Articulated(l1_m: {:?}, l2_m: {:?})", l / 2.0, l / 2.0),
                    format!(
                        "front_frame: (mass_kg: {m1:?}, yaw_inertia_kgm2: {i1:?}, cg_from_axle_m: {c1:?}), "
                    ) + &format!(
                        "rear_frame: (mass_kg: {m2:?}, yaw_inertia_kgm2: {i2:?}, cg_from_axle_m: {c2:?}), "
                    ) + "articulation: (stiffness_nm_per_rad: 2.0e6, damping_nms_per_rad: 1.0e5, max_torque_nm: 1.0e5),",
                    "All",
                )
            }
        };
        // The template's placeholders take the values as RON writes them
        // (`{:?}` of an f64 is a float literal); its last newline is the
        // file's, not the scenario's.
        let d = |x: f64| format!("{x:?}");
        Fill::new()
            .set("name", name)
            .set("duration", d(self.duration_s))
            .set("dt", d(self.dt_s))
            .set("geometry", geometry)
            .set("bodies", bodies)
            .set("h", d(self.cg_height_m))
            .set("ft", self.front_tyre.as_str())
            .set("rt", self.rear_tyre.as_str())
            .set("drive", self.drive.unwrap_or(drive))
            .set("mu", d(self.mu))
            .set("steering", self.steering.as_str())
            .set("v", d(self.speed_mps))
            .set("steady", d(self.steady_after_s))
            .render("vehicle_scenario.ron", SCENARIO)
            .expect("every placeholder of vehicle_scenario.ron has its value")
            .trim_end_matches('\n')
            .to_string()
    }

    /// The checked scenario; an error names the run and the field that
    /// cosim's own parameters put out of range.
    pub fn scenario(&self, name: &str) -> crate::Result<Scenario> {
        parse(&self.to_ron(name)).map_err(|e| {
            ScenarioError {
                file: format!("validation run {name}").into(),
                ..e
            }
            .into()
        })
    }
}
