//! Scenarios: the RON file as written ([`file`]), its range checks
//! ([`check`], with [`Range`] values), and the one step that turns it into a
//! checked [`Scenario`] in SI units and radians that the physics may trust.
//!
//! A violation is reported as `FILE:LINE:COL: field = value is outside its
//! valid range …`; [`locate`] finds the line and column of a field.

pub(crate) mod check;
pub(crate) mod file;
pub(crate) mod locate;
pub(crate) mod range;

use std::path::{Path, PathBuf};

pub use file::{ScenarioFile, SteeringFile};
pub use locate::set_field;
pub use range::Range;

use crate::estimate::{EstimatorSpec, GyroSpec, OdometrySpec, PoseFixSpec, SteeringSensorSpec};
use crate::physics::driver::{PathSpec, SpeedSpec, SteeringSpec};
use crate::physics::manoeuvre;
use crate::physics::rough_floor::RoughFloorSpec;
use crate::physics::terrain::{PatchSpec, Terrain};
use crate::physics::tyre::{ForceLaw, FrictionCurve, LongitudinalTyre, StiffnessLaw, TyreModel};
use crate::physics::vehicle::{Bodies, BodySpec, VehicleSpec};
use crate::physics::wheel_spin::WheelSpinSpec;
use crate::physics::Guard;
use file::{TyreFile, VehicleFile, DEFAULT_PEAK_LOAD_RATIO};
use locate::FieldPositions;

/// Spacing of the double lane change's centre-line points (m): the
/// half-cosine's chord error over 0.25 m is below 2e-4 m.
pub(crate) const DLC_STEP_M: f64 = 0.25;
/// Straight path before the lane change's section 1 (m), for a vehicle
/// that starts behind it.
pub(crate) const DLC_RUN_IN_M: f64 = 100.0;
/// Straight path after section 5 (m): pure pursuit heads for a path's last
/// point, so a run must end before the vehicle reaches it.
pub(crate) const DLC_RUN_OUT_M: f64 = 1000.0;

/// Largest scenario file accepted (bytes): scenarios are hand-written text.
pub(crate) const MAX_FILE_BYTES: usize = 1 << 20;

/// A bad scenario: where, and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}:{line}:{col}: {message}", file.display())]
pub struct ScenarioError {
    /// The file.
    pub file: PathBuf,
    /// Line (1-based).
    pub line: usize,
    /// Column (1-based).
    pub col: usize,
    /// What is wrong, naming the field and its valid range.
    pub message: String,
    /// Path of the field at fault (`vehicle.body.mass_kg`), where the
    /// error is a range violation of one field; `None` for a syntax error.
    pub field: Option<String>,
    /// The field's valid range as the message writes it (`(0, 1000000] kg`),
    /// where it has one.
    pub valid_range: Option<String>,
}

/// One range violation before it is located in a file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct Violation {
    /// Path of the field (`vehicle.body.mass_kg`).
    pub path: String,
    /// Message naming the field and its valid range.
    pub message: String,
    /// The valid range as the message writes it, where it has one.
    pub valid_range: Option<String>,
}

/// The ground, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainSpec {
    /// μ outside every patch.
    pub default_mu: f64,
    /// Patches; the last listed wins where they overlap.
    pub patches: Vec<PatchSpec>,
    /// The rough floor over all of it.
    pub rough_floor: Option<RoughFloorSpec>,
}

/// Steering and speed commands, checked (angles in radians).
#[derive(Debug, Clone, PartialEq)]
pub struct DriverSpec {
    /// Steering command.
    pub steering: SteeringSpec,
    /// Target speed of the rear-axle midpoint.
    pub speed: SpeedSpec,
    /// Natural frequency of the speed loop (rad/s).
    pub speed_bandwidth_radps: f64,
}

/// Initial state, checked (angles in radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartSpec {
    /// Rear-axle midpoint (m).
    pub x_m: f64,
    /// Rear-axle midpoint (m).
    pub y_m: f64,
    /// Heading of the rear body (rad).
    pub heading_rad: f64,
    /// Initial speed (m/s); `None`: the target speed at t = 0.
    pub speed_mps: Option<f64>,
    /// Initial γ (rad); `None`: the steering command at t = 0 (0 for pure pursuit).
    pub gamma_rad: Option<f64>,
    /// Initial rear-axle velocity (forward, left; m/s) in the rear body
    /// frame and yaw rate (rad/s); `None`: the ideal motion.
    pub body_velocity: Option<(f64, f64, f64)>,
}

/// Settings of the co-simulation analysis, resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalysisSpec {
    /// Start of the steady part used for means and fits (s).
    pub steady_after_s: f64,
    /// Given k_α of the percentage model (fraction); `None`: fitted.
    pub k_alpha: Option<f64>,
    /// Given k_β of the percentage model (fraction); `None`: fitted.
    pub k_beta: Option<f64>,
    /// The speed-linear percentage model; `None`: not given.
    pub speed_linear_k: Option<crate::scenario::file::SpeedLinearK>,
}

/// A checked scenario, in SI units and radians. It can be made only by
/// [`Scenario::from_file`] (or [`load`]/[`parse`]), so every value in it has
/// passed its range check; to change one, edit [`Scenario::file`] and check
/// again.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    file: ScenarioFile,
    steps: u64,
    output_stride: u64,
    vehicle: VehicleSpec,
    terrain: TerrainSpec,
    driver: DriverSpec,
    start: StartSpec,
    analysis: AnalysisSpec,
    estimator: Option<EstimatorSpec>,
}

/// The terrain of a scenario file, angles in radians.
fn terrain(t: &file::TerrainFile) -> TerrainSpec {
    TerrainSpec {
        default_mu: t.default_mu,
        patches: t
            .patches
            .iter()
            .map(|p| PatchSpec {
                name: p.name.clone(),
                mu: p.mu,
                x_m: p.x_m,
                y_m: p.y_m,
                angle_rad: p.angle_deg.to_radians(),
                shape: p.shape.clone(),
                grade_rad: p.grade_deg.to_radians(),
                cross_slope_rad: p.cross_slope_deg.to_radians(),
                rolling_resistance: p.rolling_resistance,
            })
            .collect(),
        rough_floor: t.rough_floor.as_ref().map(|r| RoughFloorSpec {
            seed: r.seed,
            correlation_length_m: r.correlation_length_m,
            mu_relative_std: r.mu_relative_std,
            load_relative_std: r.load_relative_std,
            modes: r.modes,
        }),
    }
}

/// The steering of a scenario file: the manoeuvres as profiles or paths,
/// angles in radians.
fn steering(steering: &SteeringFile) -> SteeringSpec {
    match steering {
        SteeringFile::Radius(r) => SteeringSpec::Radius(*r),
        SteeringFile::AngleDeg(g) => SteeringSpec::Angle(g.to_radians()),
        SteeringFile::ProfileDeg(p) => {
            SteeringSpec::Profile(p.iter().map(|&(t, g)| (t, g.to_radians())).collect())
        }
        SteeringFile::PurePursuit { path, lookahead_m } => SteeringSpec::PurePursuit {
            path: path.clone(),
            lookahead_m: *lookahead_m,
        },
        SteeringFile::StepSteer {
            amplitude_deg,
            rate_degps,
            start_s,
        } => SteeringSpec::Profile(manoeuvre::step_steer(
            amplitude_deg.to_radians(),
            rate_degps.to_radians(),
            *start_s,
        )),
        SteeringFile::SineSteer {
            amplitude_deg,
            frequency_hz,
            periods,
            start_s,
        } => SteeringSpec::Profile(manoeuvre::sine_steer(
            amplitude_deg.to_radians(),
            *frequency_hz,
            *periods,
            *start_s,
        )),
        SteeringFile::Swing {
            amplitude_deg,
            rate_degps,
            start_s,
            swings,
        } => SteeringSpec::Profile(manoeuvre::swing(
            amplitude_deg.to_radians(),
            rate_degps.to_radians(),
            *start_s,
            *swings,
        )),
        SteeringFile::DoubleLaneChange {
            x_m,
            y_m,
            vehicle_width_m,
            lookahead_m,
        } => SteeringSpec::PurePursuit {
            path: PathSpec::Polyline(
                manoeuvre::DoubleLaneChange {
                    x0_m: *x_m,
                    y0_m: *y_m,
                    vehicle_width_m: *vehicle_width_m,
                }
                .centre_line(DLC_STEP_M, DLC_RUN_IN_M, DLC_RUN_OUT_M),
            ),
            lookahead_m: *lookahead_m,
        },
    }
}

/// The estimator of scenario file `f`, angles in radians.
fn estimator(f: &ScenarioFile, e: &file::EstimatorFile, steady_after_s: f64) -> EstimatorSpec {
    EstimatorSpec {
        seed: e.seed,
        model_geometry: e.model_geometry.unwrap_or(f.vehicle.geometry),
        pose_fix: PoseFixSpec {
            rate_hz: e.pose_fix.rate_hz,
            sigma_xy_m: e.pose_fix.sigma_xy_m,
            sigma_theta_rad: e.pose_fix.sigma_theta_deg.to_radians(),
            latency_s: e.pose_fix.latency_s,
            offset_m: e.pose_fix.offset_m,
        },
        odometry: OdometrySpec {
            sigma_mps: e.odometry.sigma_mps,
            scale_error: e.odometry.scale_error,
            resolution_mps: e.odometry.resolution_mps,
        },
        steering: SteeringSensorSpec {
            sigma_rad: e.steering.sigma_deg.to_radians(),
            offset_rad: e.steering.offset_deg.to_radians(),
            gain_error: e.steering.gain_error,
            resolution_rad: e.steering.resolution_deg.to_radians(),
        },
        gyro: e.gyro.map(|g| GyroSpec {
            sigma_radps: g.sigma_degps.to_radians(),
            bias_radps: g.bias_degps.to_radians(),
        }),
        tuning: e.tuning.spec(),
        steady_after_s,
    }
}

/// Steps of a run `duration_s` long at `dt_s` (at least 1).
pub(crate) fn steps_for(duration_s: f64, dt_s: f64) -> u64 {
    ((duration_s / dt_s).round() as u64).max(1)
}

impl Scenario {
    /// Checks a scenario file's values and converts them. The error is the
    /// first violation in file order, with its field path.
    pub fn from_file(file: ScenarioFile) -> Result<Self, Violation> {
        if let Some(v) = check::violations(&file).into_iter().next() {
            return Err(v);
        }
        let f = &file;
        let steady_after_s = f.analysis.steady_after_s.unwrap_or(f.duration_s / 2.0);
        let s = Self {
            steps: steps_for(f.duration_s, f.dt_s),
            output_stride: ((f.output_interval_s / f.dt_s).round() as u64).max(1),
            vehicle: vehicle(&f.vehicle),
            terrain: terrain(&f.terrain),
            driver: DriverSpec {
                steering: steering(&f.driver.steering),
                speed: f.driver.speed.clone(),
                speed_bandwidth_radps: f
                    .driver
                    .speed_bandwidth_radps
                    .unwrap_or(crate::physics::driver::DEFAULT_SPEED_BANDWIDTH_RADPS),
            },
            start: StartSpec {
                x_m: f.start.x_m,
                y_m: f.start.y_m,
                heading_rad: f.start.heading_deg.to_radians(),
                speed_mps: f.start.speed_mps,
                gamma_rad: f.start.gamma_deg.map(f64::to_radians),
                body_velocity: f
                    .start
                    .body_velocity
                    .map(|b| (b.forward_mps, b.left_mps, b.yaw_rate_degps.to_radians())),
            },
            analysis: AnalysisSpec {
                steady_after_s,
                k_alpha: f.analysis.k_alpha,
                k_beta: f.analysis.k_beta,
                speed_linear_k: f.analysis.speed_linear_k,
            },
            estimator: f
                .estimator
                .as_ref()
                .map(|e| estimator(f, e, steady_after_s)),
            file,
        };
        s.check_step()?;
        Ok(s)
    }

    /// Refuses a step too long for the explicit tyre forces or, with wheel
    /// spin, for the explicit body against the implicit wheel.
    fn check_step(&self) -> Result<(), Violation> {
        let s = self;
        // The explicit tyre forces are stable only if a step is shorter than
        // the fastest tyre time constant.
        let tau = s.tyre_time_constant_s();
        if s.file.dt_s > tau {
            let valid = Range::closed(check::DT_S.lo, (tau * 1e6).floor() / 1e6, " s");
            return Err(Violation {
                path: "dt_s".into(),
                message: format!(
                    "dt_s = {} is too large for stable tyre dynamics: valid range {valid}, the upper bound the fastest tyre time constant m·v_min/C_α at vehicle.min_slip_speed_mps (lower dt_s or raise min_slip_speed_mps)",
                    s.file.dt_s,
                ),
                valid_range: Some(valid.to_string()),
            });
        }
        // With wheel spin, the explicit body against the implicit wheel
        // (`physics::wheel_spin`): stable below 2/((C_κ/v_min)(1/m' − r²/I)).
        if let Some(w) = &s.vehicle.wheel_spin {
            let per_wheel = s.vehicle.mass_per_wheel_kg();
            let max_load = s
                .vehicle
                .wheels()
                .iter()
                .map(|w| w.fz_static_n)
                .fold(0.0, f64::max)
                * s.max_mu();
            let bound = w.max_stable_dt_s(per_wheel, s.vehicle.min_slip_speed_mps, max_load);
            if s.file.dt_s >= bound {
                let valid = Range::closed(check::DT_S.lo, (bound * 1e6).floor() / 1e6, " s");
                return Err(Violation {
                    path: "dt_s".into(),
                    message: format!(
                        "dt_s = {} is too large for stable wheel spin: valid range {valid}, ",
                        s.file.dt_s,
                    ) + "the upper bound 2/((C_κ/v_min)(1/m' − r²/I)) with m' the body mass per wheel; "
                        + "the wheel's equivalent mass I/r² is above m' "
                        + "(lower vehicle.wheels.inertia_kgm2 below m'·r² or lower dt_s)",
                    valid_range: Some(valid.to_string()),
                });
            }
        }
        Ok(())
    }

    /// This scenario with `edit` applied to its file, checked again.
    pub fn edited(&self, edit: impl FnOnce(&mut ScenarioFile)) -> Result<Self, Violation> {
        let mut file = self.file.clone();
        edit(&mut file);
        Self::from_file(file)
    }

    /// The file this scenario was checked from: clone and edit it, then
    /// [`Scenario::from_file`] again (or use [`Scenario::edited`]).
    pub fn file(&self) -> &ScenarioFile {
        &self.file
    }

    /// Name; also the output folder's name.
    pub fn name(&self) -> &str {
        &self.file.name
    }

    /// Simulated time (s).
    pub fn duration_s(&self) -> f64 {
        self.file.duration_s
    }

    /// Time step (s).
    pub fn dt_s(&self) -> f64 {
        self.file.dt_s
    }

    /// rapier sub-steps per step.
    pub fn substeps(&self) -> usize {
        self.file.substeps
    }

    /// Number of steps of the run, at least 1.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Steps between trace rows, at least 1.
    pub fn output_stride(&self) -> u64 {
        self.output_stride
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &VehicleSpec {
        &self.vehicle
    }

    /// The ground.
    pub fn terrain(&self) -> &TerrainSpec {
        &self.terrain
    }

    /// Steering and speed.
    pub fn driver(&self) -> &DriverSpec {
        &self.driver
    }

    /// Initial state.
    pub fn start(&self) -> &StartSpec {
        &self.start
    }

    /// Analysis settings.
    pub fn analysis(&self) -> &AnalysisSpec {
        &self.analysis
    }

    /// The sensors and slip estimator, if the scenario has one.
    pub fn estimator(&self) -> Option<&EstimatorSpec> {
        self.estimator.as_ref()
    }

    /// Interval between trace samples (s): whole steps.
    pub fn sample_interval_s(&self) -> f64 {
        self.output_stride as f64 * self.file.dt_s
    }

    /// When a run is declared diverged.
    pub fn guard(&self) -> Guard {
        self.file.guard
    }

    /// Start of the steady part (s).
    pub fn steady_after_s(&self) -> f64 {
        self.analysis.steady_after_s
    }

    /// Builds the terrain (patches already checked convex).
    pub(crate) fn build_terrain(&self) -> Terrain {
        Terrain::with_rough_floor(
            self.terrain.default_mu,
            &self.terrain.patches,
            self.terrain.rough_floor.as_ref(),
        )
        .expect("patches were checked convex")
    }

    /// The highest friction coefficient of the ground (its default and its patches).
    pub fn max_mu(&self) -> f64 {
        self.terrain
            .patches
            .iter()
            .map(|p| p.mu)
            .fold(self.terrain.default_mu, f64::max)
    }

    /// The fastest tyre time constant (s) at the slip-speed floor v_min: for
    /// each body, τ = min(m v_min / ΣC, I v_min / ΣC x²) with x the wheel's
    /// distance from the CG along the body and C at the static load and the
    /// terrain's highest μ. Semi-implicit Euler of ẋ = −x/τ is monotone for
    /// dt ≤ τ.
    pub(crate) fn tyre_time_constant_s(&self) -> f64 {
        let v = &self.vehicle;
        let vmin = v.min_slip_speed_mps;
        let mu = self.max_mu();
        let wheels = v.wheels();
        // A slip-velocity friction curve's stiffness per rad grows with the
        // rolling speed: at v_min it is the curve's slope times v_min, and
        // m v_min / (c v_min) = m / c holds at every speed.
        let stiff = |i: usize| {
            wheels[i]
                .tyre
                .stiffness_at_speed_n_per_rad(wheels[i].fz_static_n, mu, vmin)
        };
        let (cf, cr) = (2.0 * stiff(0), 2.0 * stiff(2));
        let l = v.geometry.length_m();
        let tau = |b: &BodySpec, c_near: f64, x_near: f64, c_far: f64, x_far: f64| {
            let lat = b.mass_kg * vmin / (c_near + c_far);
            let yaw =
                b.yaw_inertia_kgm2 * vmin / (c_near * x_near * x_near + c_far * x_far * x_far);
            lat.min(yaw)
        };
        match v.bodies {
            Bodies::Rigid(b) => tau(&b, cr, b.cg_from_axle_m, cf, l - b.cg_from_axle_m),
            Bodies::Articulated { front, rear, .. } => tau(
                &front,
                cf,
                front.cg_from_axle_m,
                0.0,
                0.0,
            )
            .min(tau(&rear, cr, rear.cg_from_axle_m, 0.0, 0.0)),
        }
        .max(0.0)
    }
}

/// The checked vehicle of a file whose values passed [`check::violations`].
fn vehicle(v: &VehicleFile) -> VehicleSpec {
    let frame = |b: Option<BodySpec>| b.expect("checked: the geometry's bodies are present");
    VehicleSpec {
        geometry: v.geometry,
        track_m: v.track_m,
        bodies: if v.geometry.is_articulated() {
            Bodies::Articulated {
                front: frame(v.front_frame),
                rear: frame(v.rear_frame),
                articulation: v.articulation,
            }
        } else {
            Bodies::Rigid(frame(v.body))
        },
        cg_height_m: v.cg_height_m,
        front_tyre: tyre(&v.front_tyre),
        rear_tyre: tyre(&v.rear_tyre),
        drive: v.drive,
        max_drive_force_n: v.max_drive_force_n,
        max_steering_rad: v.max_steering_deg.to_radians(),
        steering_rate_radps: v.steering_rate_degps.to_radians(),
        min_slip_speed_mps: v.min_slip_speed_mps,
        rolling_resistance: v.rolling_resistance,
        wheel_spin: v.wheels.as_ref().map(|w| WheelSpinSpec {
            inertia_kgm2: w.inertia_kgm2,
            rolling_radius_m: w.rolling_radius_m,
            tyre: LongitudinalTyre {
                slip_stiffness_n: w.longitudinal_stiffness_n,
                friction_ratio: w.longitudinal_friction_ratio,
                curve: w.longitudinal_curve.as_ref().map(|c| (c.curve(), c.slip)),
            },
            differential: w.differential,
            max_brake_torque_nm: w.max_brake_torque_nm,
            damping_nms: w.damping_nms,
        }),
        aero: v.aero.map(|a| crate::physics::aero::Aero {
            downforce_area_m2: a.downforce_area_m2,
            drag_area_m2: a.drag_area_m2,
            air_density_kgpm3: a.air_density_kgpm3,
            front_share: a.front_share,
        }),
        steering_delay_s: v.steering_delay_s,
        steering_lag_s: v.steering_lag_s,
        motor_torque_nm: v.motor_torque_nm,
    }
}

/// The checked tyre of a file whose values passed [`check::violations`].
fn tyre(t: &TyreFile) -> TyreModel {
    let law = |k: f64, nominal: Option<f64>, ratio: Option<f64>| match nominal {
        None => StiffnessLaw::Constant(k),
        Some(fz0) => StiffnessLaw::pacejka(k, fz0, ratio.unwrap_or(DEFAULT_PEAK_LOAD_RATIO)),
    };
    match *t {
        TyreFile::Linear {
            cornering_stiffness_n_per_rad: k,
            nominal_load_n,
            peak_load_ratio,
            relaxation_length_m,
        } => TyreModel {
            law: ForceLaw::Linear,
            stiffness: law(k, nominal_load_n, peak_load_ratio),
            relaxation_length_m,
        },
        TyreFile::Fiala {
            cornering_stiffness_n_per_rad: k,
            nominal_load_n,
            peak_load_ratio,
            relaxation_length_m,
        } => TyreModel {
            law: ForceLaw::Fiala,
            stiffness: law(k, nominal_load_n, peak_load_ratio),
            relaxation_length_m,
        },
        TyreFile::MagicFormula {
            cornering_stiffness_n_per_rad: k,
            b,
            c,
            e,
            nominal_load_n,
            peak_load_ratio,
            relaxation_length_m,
        } => TyreModel {
            law: ForceLaw::MagicFormula { c, e },
            stiffness: match (k, b) {
                (Some(k), _) => law(k, nominal_load_n, peak_load_ratio),
                (None, Some(b)) => StiffnessLaw::FollowsPeak { b },
                (None, None) => unreachable!("checked: one of stiffness and b"),
            },
            relaxation_length_m,
        },
        TyreFile::FrictionCurve {
            extremum_slip,
            extremum_value,
            asymptote_slip,
            asymptote_value,
            stiffness,
            initial_tangent,
            slip,
            relaxation_length_m,
        } => {
            let curve = FrictionCurve {
                extremum_slip,
                extremum_value,
                asymptote_slip,
                asymptote_value,
                stiffness,
                initial_tangent,
            };
            TyreModel {
                law: ForceLaw::FrictionCurve { curve, slip },
                // Not used by the law: the curve is its own stiffness.
                stiffness: StiffnessLaw::Constant(curve.initial_slope()),
                relaxation_length_m,
            }
        }
    }
}

impl ScenarioError {
    /// An error at `line`:`col` of `file`, without a field.
    pub fn at(file: &Path, line: usize, col: usize, message: String) -> Self {
        Self {
            file: file.to_path_buf(),
            line,
            col,
            message,
            field: None,
            valid_range: None,
        }
    }
}

/// Reads a hand-written RON file — a scenario, sweep, log spec or
/// calibration file, named by `kind` in the messages: at most
/// [`MAX_FILE_BYTES`], UTF-8 (an invalid byte is located at its line and
/// column).
pub(crate) fn read_text(path: &Path, kind: &str) -> Result<String, ScenarioError> {
    let err = |line, col, message: String| ScenarioError::at(path, line, col, message);
    let meta =
        std::fs::metadata(path).map_err(|e| err(1, 1, format!("cannot read the file: {e}")))?;
    if meta.len() > MAX_FILE_BYTES as u64 {
        return Err(err(
            1,
            1,
            format!(
                "file is {} bytes; a {kind} may be at most {MAX_FILE_BYTES} bytes",
                meta.len()
            ),
        ));
    }
    // Read at most one byte past the bound: a device or a pipe (whose
    // metadata says nothing of its length) is refused as too large rather
    // than read without end.
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| {
            use std::io::Read;
            f.take(MAX_FILE_BYTES as u64 + 1).read_to_end(&mut bytes)
        })
        .map_err(|e| err(1, 1, format!("cannot read the file: {e}")))?;
    if bytes.len() > MAX_FILE_BYTES {
        return Err(err(
            1,
            1,
            format!("file is longer than {MAX_FILE_BYTES} bytes; a {kind} may be at most {MAX_FILE_BYTES} bytes"),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        let bytes = e.as_bytes();
        let good = &bytes[..e.utf8_error().valid_up_to()];
        let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
        let col = good.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
        err(
            line,
            col,
            format!("invalid UTF-8: a {kind} must be UTF-8 text"),
        )
    })
}

/// Parses RON text (with implicit `Some`, as every cosim file) into `T`; a
/// syntax or type error is located in `file`.
pub(crate) fn from_ron<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &Path,
) -> Result<T, ScenarioError> {
    ron::Options::default()
        .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
        .from_str(text)
        .map_err(|e| {
            let (line, col) = (e.span.start.line, e.span.start.col);
            // A value of the wrong type or size: name its field (serde
            // knows only the position), and for integers (seeds) the range.
            let positions = FieldPositions::scan(text);
            let field = matches!(
                e.code,
                ron::Error::IntegerOutOfBounds | ron::Error::InvalidValueForType { .. }
            )
            .then(|| positions.field_at(text, line, col))
            .flatten();
            match field {
                Some(f) => {
                    let range = matches!(e.code, ron::Error::IntegerOutOfBounds)
                        .then(|| format!("an integer in [0, {}]", u64::MAX));
                    let message = match &range {
                        Some(r) => format!("{f}: {}: valid range {r}", e.code),
                        None => format!("{f}: {}", e.code),
                    };
                    ScenarioError {
                        field: Some(f.to_string()),
                        valid_range: range,
                        ..ScenarioError::at(file, line, col, message)
                    }
                }
                None => ScenarioError::at(file, line, col, e.code.to_string()),
            }
        })
}

/// Reads, parses and checks a scenario file.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let text = read_text(path, "scenario")?;
    parse(&text).map_err(|e| ScenarioError {
        file: path.to_path_buf(),
        ..e
    })
}

/// Stands for the file in errors of [`parse`], which has only the text.
pub(crate) const TEXT_ORIGIN: &str = "<scenario text>";

/// Parses and checks scenario text; the error's file is [`TEXT_ORIGIN`].
pub fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    let origin = Path::new(TEXT_ORIGIN);
    let file: ScenarioFile = from_ron(text, origin)?;
    Scenario::from_file(file).map_err(|v| {
        let pos = FieldPositions::scan(text).find(&v.path);
        ScenarioError {
            field: Some(v.path),
            valid_range: v.valid_range,
            ..ScenarioError::at(origin, pos.line, pos.col, v.message)
        }
    })
}
