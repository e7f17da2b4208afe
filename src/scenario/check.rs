//! The range checks of a scenario file: every physical parameter against
//! its valid range, in file order, each violation naming its field path.

use super::file::{
    AeroFile, EstimatorFile, ScenarioFile, SteeringFile, TyreFile, VehicleFile, WheelsFile,
};
use super::range::{readable, Range};
use super::Violation;
use crate::kinematics::{steering_for_radius, Geometry, KinematicsError};
use crate::physics::driver::{PathSpec, SpeedSpec};
use crate::physics::terrain::{is_convex, PatchShape};
use crate::physics::vehicle::BodySpec;

/// Simulated time: up to a day.
pub const DURATION_S: Range = Range::above(0.0, 86_400.0, " s");
/// Time step: below 10 µs rapier's sub-steps gain nothing and a minute costs
/// more than 6 M steps; above 50 ms no tyre of cosim's is resolved.
pub const DT_S: Range = Range::closed(1e-5, 0.05, " s");
/// Most steps of one run (duration_s / dt_s): a day at 1 ms is 8.64e7.
pub const MAX_STEPS: f64 = 1e8;
/// Most trace rows of one run (duration_s / output_interval_s): a day at
/// 50 ms is 1.7e6 rows, about 1 GB of trace.csv.
pub const MAX_ROWS: f64 = 2e6;
/// rapier sub-steps per step.
pub const SUBSTEPS: Range = Range::closed(1.0, 16.0, "");
/// Wheelbase of AS and ES.
pub const WHEELBASE_M: Range = Range::closed(0.1, 50.0, " m");
/// l₁ and l₂ of RS.
pub const FRAME_LENGTH_M: Range = Range::closed(0.05, 25.0, " m");
/// Track width.
pub const TRACK_M: Range = Range::closed(0.1, 10.0, " m");
/// Mass of a body.
pub const MASS_KG: Range = Range::above(0.0, 1.0e6, " kg");
/// Yaw inertia of a body about its CG.
pub const YAW_INERTIA_KGM2: Range = Range::above(0.0, 1.0e8, " kg·m²");
/// Articulation servo stiffness.
pub const SERVO_STIFFNESS: Range = Range::above(0.0, 1e10, " N·m/rad");
/// Articulation servo damping.
pub const SERVO_DAMPING: Range = Range::closed(0.0, 1e10, " N·m·s/rad");
/// Articulation torque limit.
pub const SERVO_TORQUE_NM: Range = Range::above(0.0, 1e9, " N·m");
/// CG height.
pub const CG_HEIGHT_M: Range = Range::closed(0.0, 5.0, " m");
/// Cornering stiffness per tyre.
pub const CORNERING_STIFFNESS: Range = Range::above(0.0, 1.0e7, " N/rad");
/// Magic Formula B, C, E.
pub const MF_B: Range = Range::above(0.0, 100.0, " 1/rad");
/// Magic Formula shape factor C.
pub const MF_C: Range = Range::above(0.0, 3.0, "");
/// Magic Formula curvature factor E.
pub const MF_E: Range = Range::closed(-10.0, 1.0, "");
/// Nominal load F_z0 of a load-dependent stiffness: above zero (C_α is
/// given per unit of it), at most a 1000 t wheel.
pub const NOMINAL_LOAD_N: Range = Range::above(0.0, 1.0e7, " N");
/// p_Ky2, the load of largest stiffness over the nominal load: a tyre whose
/// stiffness peaks below a tenth or beyond ten times its nominal load is
/// outside the law's fitted use.
pub const PEAK_LOAD_RATIO: Range = Range::closed(0.1, 10.0, "");
/// Relaxation length σ: 0 (none) up to 10 m (large earthmover tyres are
/// ~1–2 m; passenger tyres 0.3–0.7 m, Pacejka 2006, §7.2).
pub const RELAXATION_LENGTH_M: Range = Range::closed(0.0, 10.0, " m");
/// Drive-force limit of the vehicle.
pub const DRIVE_FORCE_N: Range = Range::above(0.0, 1.0e7, " N");
/// Steering lock.
pub const STEERING_LOCK_DEG: Range = Range::above(0.0, 60.0, " deg");
/// Steering rate limit.
pub const STEERING_RATE_DEGPS: Range = Range::above(0.0, 360.0, " deg/s");
/// Slip-angle floor v_min.
pub const MIN_SLIP_SPEED_MPS: Range = Range::closed(0.01, 5.0, " m/s");
/// Rolling-resistance coefficient.
pub const ROLLING_RESISTANCE: Range = Range::closed(0.0, 0.5, "");
/// Spin inertia of one wheel with its driveline share: above zero (a
/// massless wheel has no rotation to integrate), up to 1e5 kg·m² (a mining
/// truck's wheel is ~1e4).
pub const WHEEL_INERTIA_KGM2: Range = Range::above(0.0, 1.0e5, " kg·m²");
/// Rolling radius: above zero (κ and the torque need it), up to 2.5 m (the
/// largest earthmover tyres are ~2 m).
pub const ROLLING_RADIUS_M: Range = Range::above(0.0, 2.5, " m");
/// Longitudinal slip stiffness C_κ per tyre: above zero, at most 1e8 N
/// (~15–30 F_z for road tyres, Pacejka 2006, §1.3).
pub const LONGITUDINAL_STIFFNESS_N: Range = Range::above(0.0, 1.0e8, " N");
/// μ_x/μ_y: measured tyres lie within 0.8–1.3; beyond [0.5, 2] the ellipse
/// is not a tyre's.
pub const FRICTION_RATIO: Range = Range::closed(0.5, 2.0, "");
/// Viscous damping of a wheel's rotation (N·m·s/rad).
pub const WHEEL_DAMPING_NMS: Range = Range::closed(0.0, 1.0e6, " N·m·s/rad");
/// Slip of a friction curve's extremum (m/s, rad or slip ratio, as the curve reads).
pub const CURVE_SLIP: Range = Range::above(0.0, 100.0, "");
/// A friction curve's extremum value and stiffness factor (force per unit load).
pub const CURVE_VALUE: Range = Range::above(0.0, 100.0, "");
/// A friction curve's asymptote value (force per unit load).
pub const CURVE_ASYMPTOTE_VALUE: Range = Range::closed(0.0, 100.0, "");
/// Throttle: a fraction of the motor torque, negative reverses.
pub const THROTTLE: Range = Range::symmetric(1.0, "");
/// Drive torque at full throttle, the driven wheels' total.
pub const MOTOR_TORQUE_NM: Range = Range::above(0.0, 1.0e7, " N·m");
/// Brake torque per wheel: 0 (no brakes) up to 1e6 N·m.
pub const BRAKE_TORQUE_NM: Range = Range::closed(0.0, 1.0e6, " N·m");
/// Friction coefficient.
pub const MU: Range = Range::above(0.0, 2.0, "");
/// A patch's grade or cross-slope: steeper than 60° (tan 60° = 1.73) no
/// tyre's friction holds a vehicle, and 90° is a wall.
pub const SLOPE_DEG: Range = Range::symmetric(60.0, " deg");
/// The rough floor's correlation length: above zero (a field needs a
/// length), up to 10 km.
pub const CORRELATION_LENGTH_M: Range = Range::above(0.0, 1.0e4, " m");
/// The rough floor's relative standard deviations of μ and of the load:
/// beyond 0.5 the field would be clipped (μ ≥ 0.1 μ, F_z ≥ 0) for more than
/// 2 % of the floor and no longer have the stated spread.
pub const RELATIVE_STD: Range = Range::closed(0.0, 0.5, "");
/// Number of Fourier modes of the rough floor (each costs a sin_cos per wheel per step).
pub const MODES: Range = Range::closed(1.0, 1024.0, "");
/// A world coordinate.
pub const POSITION_M: Range = Range::symmetric(1e6, " m");
/// A heading or patch rotation.
pub const ANGLE_DEG: Range = Range::symmetric(360.0, " deg");
/// A patch size.
pub const SIZE_M: Range = Range::above(0.0, 1e6, " m");
/// Upper bound of the speed loop's natural frequency (rad/s).
pub const SPEED_BANDWIDTH_RADPS: f64 = 100.0;
/// A commanded or initial speed.
pub const SPEED_MPS: Range = Range::symmetric(100.0, " m/s");
/// Yaw rate of a start state.
pub const YAW_RATE_DEGPS: Range = Range::symmetric(3600.0, " deg/s");
/// Downforce or drag coefficient times area.
pub const AERO_AREA_M2: Range = Range::closed(0.0, 20.0, " m²");
/// Air density.
pub const AIR_DENSITY_KGPM3: Range = Range::closed(0.1, 2.0, " kg/m³");
/// A fraction.
pub const FRACTION: Range = Range::closed(0.0, 1.0, "");
/// Speed slope of a slip percentage.
pub const K_PER_MPS: Range = Range::symmetric(10.0, " 1/(m/s)");
/// Steering system delay or lag.
pub const STEERING_LAG_S: Range = Range::closed(0.0, 2.0, " s");
/// Pure-pursuit look-ahead distance.
pub const LOOKAHEAD_M: Range = Range::above(0.0, 1e3, " m");
/// A path circle's radius.
pub const PATH_RADIUS_M: Range = Range::above(0.0, 1e5, " m");
/// The rate of a manoeuvre's steering input (step steer, swing): ISO 7401's
/// steering-wheel rates of 200–500 deg/s over steering ratios of 12–20 are
/// 10–40 deg/s at the road wheel; below 0.01 deg/s a ramp of a degree takes
/// over a day.
pub const MANOEUVRE_RATE_DEGPS: Range = Range::closed(0.01, 1000.0, " deg/s");
/// A sine steer's frequency: ISO 7401's frequency response runs to 2–4 Hz;
/// below 0.01 Hz one period outlasts most runs.
pub const SINE_FREQUENCY_HZ: Range = Range::closed(0.01, 10.0, " Hz");
/// A sine steer's number of periods (a fraction ends mid-period).
pub const SINE_PERIODS: Range = Range::above(0.0, 100.0, "");
/// Sweeps of an articulation swing after its first ramp.
pub const SWINGS: Range = Range::closed(0.0, 1000.0, "");
/// The vehicle width that sizes an ISO 3888-1 track.
pub const VEHICLE_WIDTH_M: Range = Range::closed(0.1, 10.0, " m");
/// The divergence guard's speed bound.
pub const GUARD_SPEED_MPS: Range = Range::above(0.0, 1000.0, " m/s");
/// The divergence guard's yaw-rate bound.
pub const GUARD_YAW_RATE_RADPS: Range = Range::above(0.0, 1000.0, " rad/s");
/// A given slip percentage.
pub const K: Range = Range::symmetric(2.0, " (fraction of γ)");

/// A sensor's standard deviation: above zero (a noiseless sensor makes the
/// filter's covariance singular), at most 1e3 in its unit.
pub const SENSOR_SIGMA: Range = Range::above(0.0, 1e3, "");
/// A relative scale or gain error of a sensor.
pub const SENSOR_SCALE_ERROR: Range = Range::closed(-0.5, 0.5, "");
/// A sensor offset or bias, in degrees (or deg/s).
pub const SENSOR_OFFSET_DEG: Range = Range::symmetric(30.0, " deg");
/// A quantisation step (0: none).
pub const SENSOR_RESOLUTION: Range = Range::closed(0.0, 100.0, "");
/// Pose-fix latency.
pub const FIX_LATENCY_S: Range = Range::closed(0.0, 10.0, " s");
/// Offset of the fixed point from the rear-axle midpoint.
pub const FIX_OFFSET_M: Range = Range::symmetric(50.0, " m");
/// A random-walk intensity of the filter's tuning.
pub const WALK: Range = Range::closed(0.0, 1e3, "");

/// Collects range violations in file order.
pub(super) struct Checker {
    pub(super) out: Vec<Violation>,
}

impl Checker {
    pub(super) fn fail(&mut self, path: &str, message: String) {
        self.out.push(Violation {
            path: path.to_string(),
            message,
            valid_range: None,
        });
    }

    /// A violation whose message names the valid range `valid` as written.
    fn fail_range(&mut self, path: &str, message: String, valid: String) {
        debug_assert!(message.contains(&valid), "{message} names {valid}");
        self.out.push(Violation {
            path: path.to_string(),
            message,
            valid_range: Some(valid),
        });
    }

    /// `value` must lie in `range`.
    fn check(&mut self, path: &str, value: f64, range: Range) {
        self.out.extend(range.violation(path, value, None));
    }

    /// `value` must lie in `range`; `why` names where the range comes from.
    fn check_because(&mut self, path: &str, value: f64, range: Range, why: &str) {
        self.out.extend(range.violation(path, value, Some(why)));
    }
}

/// Every range violation of `f`, in file order of the fields.
pub(super) fn violations(f: &ScenarioFile) -> Vec<Violation> {
    let mut c = Checker { out: Vec::new() };
    let valid_name = !f.name.is_empty()
        && f.name.len() <= 100
        && f.name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || "_-.".contains(ch))
        && !f.name.starts_with('.');
    if !valid_name {
        c.fail(
            "name",
            format!(
                "name = {:?} is not a valid scenario name: 1-100 characters of letters, digits, '_', '-', '.', not starting with '.'",
                f.name
            ),
        );
    }
    c.check("duration_s", f.duration_s, DURATION_S);
    c.check("dt_s", f.dt_s, DT_S);
    if DURATION_S.contains(f.duration_s) && DT_S.contains(f.dt_s) {
        let steps = f.duration_s / f.dt_s;
        if !(1.0..=MAX_STEPS).contains(&steps) {
            let valid = format!("[1, {MAX_STEPS}] steps");
            c.fail_range(
                "duration_s",
                format!(
                    "duration_s / dt_s = {} / {} = {} steps is outside its valid range {valid} (raise dt_s or shorten duration_s)",
                    readable(f.duration_s),
                    readable(f.dt_s),
                    if steps >= 1.0 { format!("{steps:.0}") } else { readable(steps) }
                ),
                valid,
            );
        }
    }
    if DURATION_S.contains(f.duration_s) && f.output_interval_s > 0.0 {
        let rows = f.duration_s / f.output_interval_s;
        if rows.is_finite() && rows > MAX_ROWS {
            let valid = format!("[1, {MAX_ROWS}] rows");
            c.fail_range(
                "output_interval_s",
                format!(
                    "duration_s / output_interval_s = {} / {} = {rows:.0} rows is outside its valid range {valid} (raise output_interval_s or shorten duration_s)",
                    readable(f.duration_s),
                    readable(f.output_interval_s),
                ),
                valid,
            );
        }
    }
    c.check("substeps", f.substeps as f64, SUBSTEPS);
    c.check_because(
        "output_interval_s",
        f.output_interval_s,
        Range::closed(f.dt_s.max(0.0), f.duration_s.max(0.0), " s"),
        "dt_s to duration_s",
    );
    check_vehicle(&mut c, &f.vehicle);
    check_terrain(&mut c, f);
    check_rough_floor(&mut c, f);
    check_driver(&mut c, f);
    check_start(&mut c, f);
    if let Some(s) = f.analysis.steady_after_s {
        c.check_because(
            "analysis.steady_after_s",
            s,
            Range::closed(0.0, f.duration_s, " s"),
            "0 to duration_s",
        );
    }
    c.check(
        "guard.max_speed_mps",
        f.guard.max_speed_mps,
        GUARD_SPEED_MPS,
    );
    c.check(
        "guard.max_yaw_rate_radps",
        f.guard.max_yaw_rate_radps,
        GUARD_YAW_RATE_RADPS,
    );
    for (p, k) in [
        ("analysis.k_alpha", f.analysis.k_alpha),
        ("analysis.k_beta", f.analysis.k_beta),
        (
            "analysis.speed_linear_k.k_alpha",
            f.analysis.speed_linear_k.map(|k| k.k_alpha),
        ),
        (
            "analysis.speed_linear_k.k_beta",
            f.analysis.speed_linear_k.map(|k| k.k_beta),
        ),
    ] {
        if let Some(k) = k {
            c.check(p, k, K);
        }
    }
    if let Some(k) = &f.analysis.speed_linear_k {
        for (p, v) in [
            ("analysis.speed_linear_k.k_alpha_per_mps", k.k_alpha_per_mps),
            ("analysis.speed_linear_k.k_beta_per_mps", k.k_beta_per_mps),
        ] {
            c.check(p, v, K_PER_MPS);
        }
    }
    if let Some(e) = &f.estimator {
        check_estimator(&mut c, f, e);
    }
    c.out
}

fn check_estimator(c: &mut Checker, f: &ScenarioFile, e: &EstimatorFile) {
    let p = &e.pose_fix;
    let sample_rate = 1.0 / f.output_interval_s.max(f.dt_s);
    c.check_because(
        "estimator.pose_fix.rate_hz",
        p.rate_hz,
        Range::above(0.0, sample_rate, " Hz"),
        "above 0, at most the trace's sample rate 1/output_interval_s",
    );
    c.check("estimator.pose_fix.sigma_xy_m", p.sigma_xy_m, SENSOR_SIGMA);
    c.check(
        "estimator.pose_fix.sigma_theta_deg",
        p.sigma_theta_deg,
        SENSOR_SIGMA,
    );
    c.check("estimator.pose_fix.latency_s", p.latency_s, FIX_LATENCY_S);
    c.check("estimator.pose_fix.offset_m", p.offset_m, FIX_OFFSET_M);
    let o = &e.odometry;
    c.check("estimator.odometry.sigma_mps", o.sigma_mps, SENSOR_SIGMA);
    c.check(
        "estimator.odometry.scale_error",
        o.scale_error,
        SENSOR_SCALE_ERROR,
    );
    c.check(
        "estimator.odometry.resolution_mps",
        o.resolution_mps,
        SENSOR_RESOLUTION,
    );
    let s = &e.steering;
    c.check("estimator.steering.sigma_deg", s.sigma_deg, SENSOR_SIGMA);
    c.check(
        "estimator.steering.offset_deg",
        s.offset_deg,
        SENSOR_OFFSET_DEG,
    );
    c.check(
        "estimator.steering.gain_error",
        s.gain_error,
        SENSOR_SCALE_ERROR,
    );
    c.check(
        "estimator.steering.resolution_deg",
        s.resolution_deg,
        SENSOR_RESOLUTION,
    );
    if let Some(g) = &e.gyro {
        c.check("estimator.gyro.sigma_degps", g.sigma_degps, SENSOR_SIGMA);
        c.check("estimator.gyro.bias_degps", g.bias_degps, SENSOR_OFFSET_DEG);
    }
    let t = &e.tuning;
    c.check("estimator.tuning.slip_walk_degps", t.slip_walk_degps, WALK);
    c.check(
        "estimator.tuning.position_walk_mps",
        t.position_walk_mps,
        WALK,
    );
    c.check(
        "estimator.tuning.heading_walk_degps",
        t.heading_walk_degps,
        WALK,
    );
    if let Some(g) = &e.model_geometry {
        match *g {
            Geometry::Ackermann { wheelbase_m } | Geometry::Explicit { wheelbase_m } => {
                c.check(
                    "estimator.model_geometry.wheelbase_m",
                    wheelbase_m,
                    WHEELBASE_M,
                );
            }
            Geometry::Articulated { l1_m, l2_m } => {
                c.check("estimator.model_geometry.l1_m", l1_m, FRAME_LENGTH_M);
                c.check("estimator.model_geometry.l2_m", l2_m, FRAME_LENGTH_M);
            }
        }
        if std::mem::discriminant(g) != std::mem::discriminant(&f.vehicle.geometry) {
            c.fail(
                "estimator.model_geometry",
                format!(
                    "estimator.model_geometry is {} but the vehicle is {}: the model must have the vehicle's geometry kind",
                    g.name(),
                    f.vehicle.geometry.name()
                ),
            );
        }
    }
}

fn check_vehicle(c: &mut Checker, v: &VehicleFile) {
    match v.geometry {
        Geometry::Ackermann { wheelbase_m } | Geometry::Explicit { wheelbase_m } => {
            c.check("vehicle.geometry.wheelbase_m", wheelbase_m, WHEELBASE_M);
        }
        Geometry::Articulated { l1_m, l2_m } => {
            c.check("vehicle.geometry.l1_m", l1_m, FRAME_LENGTH_M);
            c.check("vehicle.geometry.l2_m", l2_m, FRAME_LENGTH_M);
        }
    }
    c.check("vehicle.track_m", v.track_m, TRACK_M);
    check_bodies(c, v);
    c.check("vehicle.cg_height_m", v.cg_height_m, CG_HEIGHT_M);
    for (path, t) in [
        ("vehicle.front_tyre", &v.front_tyre),
        ("vehicle.rear_tyre", &v.rear_tyre),
    ] {
        check_tyre(c, path, t);
    }
    c.check(
        "vehicle.max_drive_force_n",
        v.max_drive_force_n,
        DRIVE_FORCE_N,
    );
    c.check(
        "vehicle.max_steering_deg",
        v.max_steering_deg,
        STEERING_LOCK_DEG,
    );
    c.check(
        "vehicle.steering_rate_degps",
        v.steering_rate_degps,
        STEERING_RATE_DEGPS,
    );
    c.check(
        "vehicle.min_slip_speed_mps",
        v.min_slip_speed_mps,
        MIN_SLIP_SPEED_MPS,
    );
    if let Some(a) = &v.aero {
        check_aero(c, a);
    }
    c.check(
        "vehicle.steering_delay_s",
        v.steering_delay_s,
        STEERING_LAG_S,
    );
    c.check("vehicle.steering_lag_s", v.steering_lag_s, STEERING_LAG_S);
    c.check(
        "vehicle.rolling_resistance",
        v.rolling_resistance,
        ROLLING_RESISTANCE,
    );
    if let Some(w) = &v.wheels {
        check_wheels(c, v, w);
    }
}

/// The bodies the geometry needs (and none it does not use), and the
/// articulation of an articulated vehicle.
fn check_bodies(c: &mut Checker, v: &VehicleFile) {
    let name = v.geometry.name();
    let body = |c: &mut Checker, path: &str, b: &Option<BodySpec>, axle_to_far_end: f64| match b {
        None => c.fail(
            path,
            format!("{path} is missing: required for the {name} geometry"),
        ),
        Some(b) => {
            c.check(&format!("{path}.mass_kg"), b.mass_kg, MASS_KG);
            c.check(
                &format!("{path}.yaw_inertia_kgm2"),
                b.yaw_inertia_kgm2,
                YAW_INERTIA_KGM2,
            );
            c.check_because(
                &format!("{path}.cg_from_axle_m"),
                b.cg_from_axle_m,
                Range::closed(0.0, axle_to_far_end, " m"),
                "between the body's axle and its far end",
            );
        }
    };
    let extra = |c: &mut Checker, path: &str, b: &Option<BodySpec>| {
        if b.is_some() {
            c.fail(
                path,
                format!("{path} is not used by the {name} geometry: remove it"),
            );
        }
    };
    match v.geometry {
        Geometry::Articulated { l1_m, l2_m } => {
            extra(c, "vehicle.body", &v.body);
            body(c, "vehicle.front_frame", &v.front_frame, l1_m);
            body(c, "vehicle.rear_frame", &v.rear_frame, l2_m);
            let a = v.articulation;
            c.check(
                "vehicle.articulation.stiffness_nm_per_rad",
                a.stiffness_nm_per_rad,
                SERVO_STIFFNESS,
            );
            c.check(
                "vehicle.articulation.damping_nms_per_rad",
                a.damping_nms_per_rad,
                SERVO_DAMPING,
            );
            c.check(
                "vehicle.articulation.max_torque_nm",
                a.max_torque_nm,
                SERVO_TORQUE_NM,
            );
        }
        Geometry::Ackermann { .. } | Geometry::Explicit { .. } => {
            body(c, "vehicle.body", &v.body, v.geometry.length_m());
            extra(c, "vehicle.front_frame", &v.front_frame);
            extra(c, "vehicle.rear_frame", &v.rear_frame);
        }
    }
}

/// The aerodynamic coefficients.
fn check_aero(c: &mut Checker, a: &AeroFile) {
    c.check(
        "vehicle.aero.downforce_area_m2",
        a.downforce_area_m2,
        AERO_AREA_M2,
    );
    c.check("vehicle.aero.drag_area_m2", a.drag_area_m2, AERO_AREA_M2);
    c.check(
        "vehicle.aero.air_density_kgpm3",
        a.air_density_kgpm3,
        AIR_DENSITY_KGPM3,
    );
    c.check("vehicle.aero.front_share", a.front_share, FRACTION);
}

/// The wheel colliders: their parameters, and a longitudinal curve only
/// with friction-curve tyres.
fn check_wheels(c: &mut Checker, v: &VehicleFile, w: &WheelsFile) {
    c.check(
        "vehicle.wheels.inertia_kgm2",
        w.inertia_kgm2,
        WHEEL_INERTIA_KGM2,
    );
    c.check(
        "vehicle.wheels.rolling_radius_m",
        w.rolling_radius_m,
        ROLLING_RADIUS_M,
    );
    c.check(
        "vehicle.wheels.longitudinal_stiffness_n",
        w.longitudinal_stiffness_n,
        LONGITUDINAL_STIFFNESS_N,
    );
    c.check(
        "vehicle.wheels.longitudinal_friction_ratio",
        w.longitudinal_friction_ratio,
        FRICTION_RATIO,
    );
    c.check(
        "vehicle.wheels.max_brake_torque_nm",
        w.max_brake_torque_nm,
        BRAKE_TORQUE_NM,
    );
    c.check(
        "vehicle.wheels.damping_nms",
        w.damping_nms,
        WHEEL_DAMPING_NMS,
    );
    if let Some(l) = &w.longitudinal_curve {
        check_curve(
            c,
            "vehicle.wheels.longitudinal_curve",
            [
                l.extremum_slip,
                l.extremum_value,
                l.asymptote_slip,
                l.asymptote_value,
                l.stiffness,
                l.initial_tangent,
            ],
        );
        let curves = [&v.front_tyre, &v.rear_tyre]
            .iter()
            .all(|t| matches!(t, TyreFile::FrictionCurve { .. }));
        if !curves {
            c.fail(
                "vehicle.wheels.longitudinal_curve",
                "vehicle.wheels.longitudinal_curve needs FrictionCurve front and rear tyres (a wheel collider computes the two directions separately; a tyre combines them through its force law)".into(),
            );
        }
    }
}

/// The six numbers of a friction curve at `path`: extremum slip and
/// value > 0, asymptote slip above the extremum's, asymptote value ≥ 0,
/// stiffness > 0, initial tangent in (0, 3] (above 3 the first piece
/// overshoots the extremum).
fn check_curve(c: &mut Checker, path: &str, [xe, e, xa, a, k, m]: [f64; 6]) {
    let at = |field: &str| format!("{path}.{field}");
    c.check(&at("extremum_slip"), xe, CURVE_SLIP);
    c.check(&at("extremum_value"), e, CURVE_VALUE);
    if CURVE_SLIP.contains(xe) {
        c.check_because(
            &at("asymptote_slip"),
            xa,
            Range::above(xe, 1000.0, ""),
            "above the extremum slip",
        );
    }
    c.check(&at("asymptote_value"), a, CURVE_ASYMPTOTE_VALUE);
    c.check(&at("stiffness"), k, CURVE_VALUE);
    c.check_because(
        &at("initial_tangent"),
        m,
        Range::above(0.0, 3.0, ""),
        "at most 3, where the first piece stays monotone",
    );
}

fn check_tyre(c: &mut Checker, path: &str, t: &TyreFile) {
    let at = |field: &str| format!("{path}.{field}");
    let (stiffness, nominal, ratio, sigma) = match t {
        TyreFile::FrictionCurve {
            extremum_slip,
            extremum_value,
            asymptote_slip,
            asymptote_value,
            stiffness,
            initial_tangent,
            relaxation_length_m,
            ..
        } => {
            check_curve(
                c,
                path,
                [
                    *extremum_slip,
                    *extremum_value,
                    *asymptote_slip,
                    *asymptote_value,
                    *stiffness,
                    *initial_tangent,
                ],
            );
            (None, &None, &None, relaxation_length_m)
        }
        TyreFile::Linear {
            cornering_stiffness_n_per_rad: k,
            nominal_load_n,
            peak_load_ratio,
            relaxation_length_m,
        }
        | TyreFile::Fiala {
            cornering_stiffness_n_per_rad: k,
            nominal_load_n,
            peak_load_ratio,
            relaxation_length_m,
        } => (
            Some(*k),
            nominal_load_n,
            peak_load_ratio,
            relaxation_length_m,
        ),
        TyreFile::MagicFormula {
            cornering_stiffness_n_per_rad: k,
            b,
            c: shape,
            e,
            nominal_load_n,
            peak_load_ratio,
            relaxation_length_m,
        } => {
            match (k, b) {
                (Some(_), Some(_)) | (None, None) => c.fail(
                    path,
                    format!("{path} needs exactly one of cornering_stiffness_n_per_rad (a tyre property, μ sets the peak) and b (legacy: the stiffness follows μ)"),
                ),
                (None, Some(b)) => {
                    c.check(&at("b"), *b, MF_B);
                    if nominal_load_n.is_some() {
                        c.fail(
                            &at("nominal_load_n"),
                            format!("{} needs cornering_stiffness_n_per_rad instead of b", at("nominal_load_n")),
                        );
                    }
                }
                (Some(_), None) => {}
            }
            c.check(&at("c"), *shape, MF_C);
            c.check(&at("e"), *e, MF_E);
            (*k, nominal_load_n, peak_load_ratio, relaxation_length_m)
        }
    };
    if let Some(k) = stiffness {
        c.check(&at("cornering_stiffness_n_per_rad"), k, CORNERING_STIFFNESS);
    }
    if let Some(fz0) = nominal {
        c.check(&at("nominal_load_n"), *fz0, NOMINAL_LOAD_N);
    }
    if let Some(p) = ratio {
        if nominal.is_none() {
            c.fail(
                &at("peak_load_ratio"),
                format!(
                    "{} needs nominal_load_n (without it C_α is constant)",
                    at("peak_load_ratio")
                ),
            );
        }
        c.check(&at("peak_load_ratio"), *p, PEAK_LOAD_RATIO);
    }
    c.check(&at("relaxation_length_m"), *sigma, RELAXATION_LENGTH_M);
}

fn check_terrain(c: &mut Checker, f: &ScenarioFile) {
    c.check("terrain.default_mu", f.terrain.default_mu, MU);
    for (i, p) in f.terrain.patches.iter().enumerate() {
        let at = |field: &str| format!("terrain.patches[{i}].{field}");
        if p.name.trim().is_empty() {
            c.fail(
                &at("name"),
                format!("{} is empty: give the patch a name", at("name")),
            );
        }
        c.check(&at("mu"), p.mu, MU);
        c.check(&at("x_m"), p.x_m, POSITION_M);
        c.check(&at("y_m"), p.y_m, POSITION_M);
        c.check(&at("angle_deg"), p.angle_deg, ANGLE_DEG);
        c.check(&at("grade_deg"), p.grade_deg, SLOPE_DEG);
        c.check(&at("cross_slope_deg"), p.cross_slope_deg, SLOPE_DEG);
        if let Some(rr) = p.rolling_resistance {
            c.check(&at("rolling_resistance"), rr, ROLLING_RESISTANCE);
        }
        match &p.shape {
            PatchShape::Rectangle { width_m, height_m } => {
                c.check(&at("shape.width_m"), *width_m, SIZE_M);
                c.check(&at("shape.height_m"), *height_m, SIZE_M);
            }
            PatchShape::Circle { radius_m } => c.check(&at("shape.radius_m"), *radius_m, SIZE_M),
            PatchShape::Polygon { points } => {
                let finite = points
                    .iter()
                    .all(|&(x, y)| POSITION_M.contains(x) && POSITION_M.contains(y));
                if !finite || !is_convex(points) {
                    c.fail(
                        &at("shape.points"),
                        format!("{} must be a convex polygon of at least 3 non-collinear finite vertices within ±1e6 m", at("shape.points")),
                    );
                }
            }
        }
    }
}

fn check_rough_floor(c: &mut Checker, f: &ScenarioFile) {
    if let Some(r) = &f.terrain.rough_floor {
        c.check(
            "terrain.rough_floor.correlation_length_m",
            r.correlation_length_m,
            CORRELATION_LENGTH_M,
        );
        c.check(
            "terrain.rough_floor.mu_relative_std",
            r.mu_relative_std,
            RELATIVE_STD,
        );
        c.check(
            "terrain.rough_floor.load_relative_std",
            r.load_relative_std,
            RELATIVE_STD,
        );
        c.check("terrain.rough_floor.modes", r.modes as f64, MODES);
    }
}

fn check_driver(c: &mut Checker, f: &ScenarioFile) {
    let lock = f.vehicle.max_steering_deg;
    let within_lock = |c: &mut Checker, path: &str, g_deg: f64| {
        if !(g_deg.is_finite() && g_deg.abs() <= lock) {
            let valid = format!("[-{lock}, {lock}] deg");
            c.fail_range(path, format!("{path} = {} deg is beyond the steering lock: valid range {valid} (vehicle.max_steering_deg)", readable(g_deg)), valid);
        }
    };
    // A steering profile may start before 0 s: its history, which a
    // steering system with delay or lag has seen at the start.
    let times = |c: &mut Checker, path: &str, pts: &[(f64, f64)], history: bool| {
        if pts.is_empty()
            || pts
                .windows(2)
                .any(|w| w[1].0.partial_cmp(&w[0].0) != Some(std::cmp::Ordering::Greater))
            || pts
                .iter()
                .any(|p| !p.0.is_finite() || (p.0 < 0.0 && !history))
        {
            let least = if history { "" } else { " >= 0 s" };
            c.fail(path, format!("{path} must list at least one (t_s, value) point with finite times{least}, strictly increasing"));
        }
    };
    match &f.driver.steering {
        SteeringFile::Radius(r) => {
            if !(r.is_finite() && r.abs() >= 0.1 && r.abs() <= 1e5) {
                let valid = "0.1 m <= |R| <= 1e5 m".to_string();
                c.fail_range(
                    "driver.steering",
                    format!(
                        "driver.steering radius = {} m is outside its valid range {valid}",
                        readable(*r)
                    ),
                    valid,
                );
            } else {
                match steering_for_radius(&f.vehicle.geometry, *r) {
                    Ok(g) => within_lock(c, "driver.steering", g.to_degrees()),
                    Err(e) => {
                        let message = format!("driver.steering: {e}");
                        match e {
                            KinematicsError::RadiusUnreachable { valid, .. } => {
                                c.fail_range("driver.steering", message, valid)
                            }
                            _ => c.fail("driver.steering", message),
                        }
                    }
                }
            }
        }
        SteeringFile::AngleDeg(g) => within_lock(c, "driver.steering", *g),
        SteeringFile::ProfileDeg(p) => {
            times(c, "driver.steering", p, true);
            for (_, g) in p {
                within_lock(c, "driver.steering", *g);
            }
        }
        SteeringFile::PurePursuit { path, lookahead_m } => {
            c.check("driver.steering.lookahead_m", *lookahead_m, LOOKAHEAD_M);
            match path {
                PathSpec::Circle {
                    x_m, y_m, radius_m, ..
                } => {
                    c.check("driver.steering.path.x_m", *x_m, POSITION_M);
                    c.check("driver.steering.path.y_m", *y_m, POSITION_M);
                    c.check("driver.steering.path.radius_m", *radius_m, PATH_RADIUS_M);
                }
                PathSpec::Polyline(pts) => {
                    if pts.len() < 2
                        || pts
                            .iter()
                            .any(|&(x, y)| !POSITION_M.contains(x) || !POSITION_M.contains(y))
                    {
                        c.fail(
                            "driver.steering.path",
                            "driver.steering.path polyline needs at least 2 finite points within ±1e6 m"
                                .into(),
                        );
                    }
                }
            }
        }
        SteeringFile::StepSteer { .. }
        | SteeringFile::SineSteer { .. }
        | SteeringFile::Swing { .. }
        | SteeringFile::DoubleLaneChange { .. } => check_manoeuvre(c, f),
    }
    if let Some(w) = f.driver.speed_bandwidth_radps {
        // The explicit PI update is stable and smooth while k_p dt = 2 ω_n dt
        // stays small: at most 0.1.
        c.check_because(
            "driver.speed_bandwidth_radps",
            w,
            Range::above(
                0.0,
                SPEED_BANDWIDTH_RADPS.min(0.05 / f.dt_s.max(1e-9)),
                " rad/s",
            ),
            "above 0, at most 100 rad/s and 0.05 / dt_s",
        );
    }
    match &f.driver.speed {
        SpeedSpec::Constant(v) => c.check("driver.speed", *v, SPEED_MPS),
        SpeedSpec::Profile(p) => {
            times(c, "driver.speed", p, false);
            for (_, v) in p {
                c.check("driver.speed", *v, SPEED_MPS);
            }
        }
        SpeedSpec::Throttle(p) => {
            times(c, "driver.speed", p, false);
            for (_, v) in p {
                c.check("driver.speed", *v, THROTTLE);
            }
            if f.vehicle.motor_torque_nm.is_none() || f.vehicle.wheels.is_none() {
                c.fail(
                    "driver.speed",
                    "driver.speed Throttle needs vehicle.motor_torque_nm (the torque at full throttle) and vehicle.wheels (the rolling radius and the wheels it turns)".into(),
                );
            }
        }
    }
    if let Some(t) = f.vehicle.motor_torque_nm {
        c.check("vehicle.motor_torque_nm", t, MOTOR_TORQUE_NM);
    }
}

/// The manoeuvre inputs of `physics::manoeuvre` (step steer, sine steer,
/// swing, double lane change): each number against its range.
fn check_manoeuvre(c: &mut Checker, f: &ScenarioFile) {
    let lock = f.vehicle.max_steering_deg;
    let within_lock = |c: &mut Checker, path: &str, g_deg: f64| {
        if !(g_deg.is_finite() && g_deg.abs() <= lock) {
            let valid = format!("[-{lock}, {lock}] deg");
            c.fail_range(path, format!("{path} = {} deg is beyond the steering lock: valid range {valid} (vehicle.max_steering_deg)", readable(g_deg)), valid);
        }
    };
    let start = |c: &mut Checker, t: f64| {
        c.check_because(
            "driver.steering.start_s",
            t,
            Range::closed(0.0, f.duration_s.max(0.0), " s"),
            "0 to duration_s",
        )
    };
    match &f.driver.steering {
        SteeringFile::StepSteer {
            amplitude_deg,
            rate_degps,
            start_s,
        } => {
            within_lock(c, "driver.steering.amplitude_deg", *amplitude_deg);
            c.check(
                "driver.steering.rate_degps",
                *rate_degps,
                MANOEUVRE_RATE_DEGPS,
            );
            start(c, *start_s);
        }
        SteeringFile::SineSteer {
            amplitude_deg,
            frequency_hz,
            periods,
            start_s,
        } => {
            within_lock(c, "driver.steering.amplitude_deg", *amplitude_deg);
            c.check(
                "driver.steering.frequency_hz",
                *frequency_hz,
                SINE_FREQUENCY_HZ,
            );
            c.check("driver.steering.periods", *periods, SINE_PERIODS);
            start(c, *start_s);
        }
        SteeringFile::Swing {
            amplitude_deg,
            rate_degps,
            start_s,
            swings,
        } => {
            within_lock(c, "driver.steering.amplitude_deg", *amplitude_deg);
            c.check(
                "driver.steering.rate_degps",
                *rate_degps,
                MANOEUVRE_RATE_DEGPS,
            );
            start(c, *start_s);
            c.check("driver.steering.swings", f64::from(*swings), SWINGS);
        }
        SteeringFile::DoubleLaneChange {
            x_m,
            y_m,
            vehicle_width_m,
            lookahead_m,
        } => {
            c.check("driver.steering.x_m", *x_m, POSITION_M);
            c.check("driver.steering.y_m", *y_m, POSITION_M);
            c.check(
                "driver.steering.vehicle_width_m",
                *vehicle_width_m,
                VEHICLE_WIDTH_M,
            );
            c.check("driver.steering.lookahead_m", *lookahead_m, LOOKAHEAD_M);
        }
        _ => {}
    }
}

fn check_start(c: &mut Checker, f: &ScenarioFile) {
    let s = &f.start;
    c.check("start.x_m", s.x_m, POSITION_M);
    c.check("start.y_m", s.y_m, POSITION_M);
    c.check("start.heading_deg", s.heading_deg, ANGLE_DEG);
    if let Some(v) = s.speed_mps {
        c.check("start.speed_mps", v, SPEED_MPS);
    }
    if let Some(b) = &s.body_velocity {
        c.check("start.body_velocity.forward_mps", b.forward_mps, SPEED_MPS);
        c.check("start.body_velocity.left_mps", b.left_mps, SPEED_MPS);
        c.check(
            "start.body_velocity.yaw_rate_degps",
            b.yaw_rate_degps,
            YAW_RATE_DEGPS,
        );
    }
    if let Some(g) = s.gamma_deg {
        let lock = f.vehicle.max_steering_deg;
        c.check_because(
            "start.gamma_deg",
            g,
            Range::symmetric(lock, " deg"),
            "the steering lock",
        );
    }
}
