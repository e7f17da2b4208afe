//! The vehicles of the validation reports, as typed scenario files.
//!
//! One reference vehicle — Gillespie's mid-size car proportions — in the three
//! geometries with identical mass, wheelbase, CG position, tyres and track.
//! The RS version splits the body into two frames whose combined CG and yaw
//! inertia equal the rigid body's.

use std::path::Path;

use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::Geometry;
use crate::physics::driver::SpeedSpec;
use crate::physics::vehicle::{ArticulationSpec, BodySpec, Drive};
use crate::scenario::file::{DriverFile, TyreFile, VehicleFile};
use crate::scenario::{Scenario, ScenarioError, ScenarioFile, SteeringFile};

/// Track width of every validation vehicle (m).
const TRACK_M: f64 = 1.5;
/// Drive-force limit of the whole vehicle (N).
const MAX_DRIVE_FORCE_N: f64 = 8000.0;
/// Steering lock: the largest |γ| (deg).
const MAX_STEERING_DEG: f64 = 45.0;
/// Steering rate limit (deg/s).
const STEERING_RATE_DEGPS: f64 = 60.0;
/// Interval between trace rows (s).
const OUTPUT_INTERVAL_S: f64 = 0.01;
/// The RS articulation actuator (N·m/rad, N·m·s/rad, N·m).
const ARTICULATION: ArticulationSpec = ArticulationSpec {
    stiffness_nm_per_rad: 2.0e6,
    damping_nms_per_rad: 1.0e5,
    max_torque_nm: 1.0e5,
};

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
    /// Front tyre model.
    pub front_tyre: TyreFile,
    /// Rear tyre model.
    pub rear_tyre: TyreFile,
    /// Ground μ.
    pub mu: f64,
    /// Speed (m/s).
    pub speed_mps: f64,
    /// Steering command.
    pub steering: SteeringFile,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Time step (s).
    pub dt_s: f64,
    /// Start of the steady part (s).
    pub steady_after_s: f64,
    /// Drive layout; `None` the geometry's usual one (AS rear, RS and ES
    /// all-wheel).
    pub drive: Option<Drive>,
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

/// A tyre of law `law` ([`TyreFile::linear`], [`TyreFile::fiala`]) with
/// stiffness `c` (N/rad) at nominal load `fz0` (N), Pacejka's load law with
/// the default p_Ky2 = 2.
pub fn load_sensitive(law: fn(f64, Option<f64>) -> TyreFile, c: f64, fz0: f64) -> TyreFile {
    law(c, Some(fz0))
}

impl VehicleParams {
    /// The reference car: 1500 kg, 2500 kg·m², L = 2.6 m, CG 1.43 m ahead of
    /// the rear axle (55 % front), linear load-sensitive tyres of 50 and
    /// 60 kN/rad at its static wheel loads, μ = 1. At its own mass and CG
    /// and without load transfer (CG height 0) they are the constant-C_α
    /// tyres of the linear bicycle model; a heavier car or a moved CG loads
    /// them off their nominal load.
    pub fn car(kind: GeometryKind, speed_mps: f64, steering: SteeringFile) -> Self {
        Self {
            kind,
            mass_kg: 1500.0,
            yaw_inertia_kgm2: 2500.0,
            wheelbase_m: 2.6,
            cg_ahead_of_rear_m: 1.43,
            cg_height_m: 0.0,
            front_tyre: load_sensitive(TyreFile::linear, CAR_CF, CAR_FZ_FRONT_N),
            rear_tyre: load_sensitive(TyreFile::linear, CAR_CR, CAR_FZ_REAR_N),
            mu: 1.0,
            speed_mps,
            steering,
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
        self.frame_bodies()
            .map(|b| (b.mass_kg, b.yaw_inertia_kgm2, b.cg_from_axle_m))
    }

    /// The RS front and rear frames of [`VehicleParams::frames`].
    fn frame_bodies(&self) -> [BodySpec; 2] {
        let l = self.wheelbase_m;
        BodySpec::frames_for(
            self.mass_kg,
            self.yaw_inertia_kgm2,
            self.cg_ahead_of_rear_m,
            l / 2.0,
            l / 2.0,
        )
    }

    /// The vehicle: the geometry of `kind` with its bodies (one rigid body,
    /// or the two frames joined by [`ARTICULATION`]) and its drive layout.
    fn vehicle(&self) -> VehicleFile {
        let l = self.wheelbase_m;
        let geometry = match self.kind {
            GeometryKind::Ackermann => Geometry::Ackermann { wheelbase_m: l },
            GeometryKind::Explicit => Geometry::Explicit { wheelbase_m: l },
            GeometryKind::Articulated => Geometry::Articulated {
                l1_m: l / 2.0,
                l2_m: l / 2.0,
            },
        };
        let mut v = VehicleFile::new(
            geometry,
            TRACK_M,
            self.front_tyre.clone(),
            self.rear_tyre.clone(),
            MAX_DRIVE_FORCE_N,
        );
        if self.kind == GeometryKind::Articulated {
            let [front, rear] = self.frame_bodies();
            v.front_frame = Some(front);
            v.rear_frame = Some(rear);
            v.articulation = ARTICULATION;
        } else {
            v.body = Some(BodySpec {
                mass_kg: self.mass_kg,
                yaw_inertia_kgm2: self.yaw_inertia_kgm2,
                cg_from_axle_m: self.cg_ahead_of_rear_m,
            });
        }
        let usual = match self.kind {
            GeometryKind::Ackermann => Drive::Rear,
            GeometryKind::Explicit | GeometryKind::Articulated => Drive::All,
        };
        v.drive = self.drive.unwrap_or(usual);
        v.cg_height_m = self.cg_height_m;
        v.max_steering_deg = MAX_STEERING_DEG;
        v.steering_rate_degps = STEERING_RATE_DEGPS;
        v
    }

    /// The scenario file named `name`: the vehicle on uniform ground of μ,
    /// driven at constant speed, every field not set here at its default.
    pub fn file(&self, name: &str) -> ScenarioFile {
        let driver = DriverFile {
            steering: self.steering.clone(),
            speed: SpeedSpec::Constant(self.speed_mps),
            speed_bandwidth_radps: None,
        };
        let mut f = ScenarioFile::new(name, self.vehicle(), driver);
        f.duration_s = self.duration_s;
        f.dt_s = self.dt_s;
        f.output_interval_s = OUTPUT_INTERVAL_S;
        f.terrain.default_mu = self.mu;
        f.analysis.steady_after_s = Some(self.steady_after_s);
        f
    }

    /// The checked scenario; an error names the run and the field that
    /// cosim's own parameters put out of range (at line 1, column 1: the
    /// run has no text, the field path is where).
    pub fn scenario(&self, name: &str) -> crate::Result<Scenario> {
        Scenario::from_file(self.file(name)).map_err(|v| {
            let run = format!("validation run {name}");
            ScenarioError {
                field: Some(v.path),
                valid_range: v.valid_range,
                ..ScenarioError::at(Path::new(&run), 1, 1, v.message)
            }
            .into()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference car checks in all three geometries.
    #[test]
    fn the_reference_car_is_a_valid_scenario_in_every_geometry() {
        for kind in GeometryKind::ALL {
            let p = VehicleParams::car(kind, 8.0, SteeringFile::Radius(40.0));
            p.scenario("car").unwrap();
        }
    }

    /// A value out of range is a scenario error that names the run and the
    /// field, as a scenario file's would be.
    #[test]
    fn a_bad_parameter_names_the_run_and_the_field() {
        let mut p = VehicleParams::car(GeometryKind::Ackermann, 8.0, SteeringFile::Radius(40.0));
        p.mass_kg = -1.0;
        match p.scenario("bad") {
            Err(crate::Error::Scenario(e)) => {
                assert_eq!(e.file, Path::new("validation run bad"));
                assert_eq!(e.field.as_deref(), Some("vehicle.body.mass_kg"));
            }
            other => panic!("{other:?}"),
        }
    }
}
