//! Scenario files as written: the serde schema of the RON file, with its
//! defaults, in the file's units (angles in degrees, as their names say).
//! Nothing downstream sees these types: [`super::Scenario::from_file`]
//! checks them and converts them once into SI units and radians.

use serde::{Deserialize, Serialize};

use crate::kinematics::Geometry;
use crate::physics::driver::{PathSpec, SpeedSpec};
use crate::physics::terrain::PatchShape;
use crate::physics::tyre::{FrictionCurve, LateralSlip, LongitudinalSlip};
use crate::physics::vehicle::{ArticulationSpec, BodySpec, Drive};
use crate::physics::wheel_spin::Differential;
use crate::physics::Guard;

/// A scenario as written in its file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "Scenario")]
pub struct ScenarioFile {
    /// Name; also the output folder's name. Letters, digits, `_`, `-`, `.`.
    pub name: String,
    /// Simulated time (s), default 60.
    #[serde(default = "defaults::duration")]
    pub duration_s: f64,
    /// Time step (s), default 0.001.
    #[serde(default = "defaults::dt")]
    pub dt_s: f64,
    /// rapier sub-steps per step, default 4.
    #[serde(default = "defaults::substeps")]
    pub substeps: usize,
    /// Interval between trace rows (s), default 0.01; rounded to whole steps.
    #[serde(default = "defaults::output")]
    pub output_interval_s: f64,
    /// The vehicle.
    pub vehicle: VehicleFile,
    /// The ground.
    #[serde(default)]
    pub terrain: TerrainFile,
    /// Steering and speed.
    pub driver: DriverFile,
    /// Initial state.
    #[serde(default)]
    pub start: StartFile,
    /// Settings of the co-simulation analysis.
    #[serde(default)]
    pub analysis: AnalysisFile,
    /// When a run is declared diverged, default 100 m/s and 20 rad/s.
    #[serde(default)]
    pub guard: Guard,
    /// Sensors and a slip estimator (EKF) run over the trace; default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator: Option<EstimatorFile>,
}

mod defaults {
    pub fn duration() -> f64 {
        60.0
    }
    pub fn dt() -> f64 {
        0.001
    }
    pub fn substeps() -> usize {
        4
    }
    pub fn output() -> f64 {
        0.01
    }
    pub fn mu() -> f64 {
        0.8
    }
    pub fn drive() -> super::Drive {
        super::Drive::Rear
    }
    pub fn lock() -> f64 {
        40.0
    }
    pub fn rate() -> f64 {
        30.0
    }
    pub fn vmin() -> f64 {
        0.5
    }
    pub fn air_density() -> f64 {
        1.2
    }
    pub fn half() -> f64 {
        0.5
    }
    pub fn seed() -> u64 {
        1
    }
    pub fn modes() -> usize {
        32
    }
    pub fn one() -> f64 {
        1.0
    }
    pub fn swings() -> u32 {
        2
    }
    pub fn differential() -> crate::physics::wheel_spin::Differential {
        crate::physics::wheel_spin::Differential::Open
    }
}

impl ScenarioFile {
    /// A scenario named `name` of `vehicle` driven by `driver`, every other
    /// field at the value a file that leaves it out gets: a scenario built
    /// in code starts from the same defaults as one written by hand.
    pub fn new(name: &str, vehicle: VehicleFile, driver: DriverFile) -> Self {
        Self {
            name: name.to_string(),
            duration_s: defaults::duration(),
            dt_s: defaults::dt(),
            substeps: defaults::substeps(),
            output_interval_s: defaults::output(),
            vehicle,
            terrain: TerrainFile::default(),
            driver,
            start: StartFile::default(),
            analysis: AnalysisFile::default(),
            guard: Guard::default(),
            estimator: None,
        }
    }
}

/// The ground: default μ and patches (the last listed wins where they overlap).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainFile {
    /// μ outside every patch, default 0.8.
    #[serde(default = "defaults::mu")]
    pub default_mu: f64,
    /// Patches.
    #[serde(default)]
    pub patches: Vec<PatchFile>,
    /// A seeded rough floor over the whole ground; default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rough_floor: Option<RoughFloorFile>,
}

impl Default for TerrainFile {
    fn default() -> Self {
        Self {
            default_mu: defaults::mu(),
            patches: Vec::new(),
            rough_floor: None,
        }
    }
}

/// A rough floor as written: spatially correlated μ and load ripple
/// (`physics::rough_floor`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoughFloorFile {
    /// Seed of the random field, default 1.
    #[serde(default = "defaults::seed")]
    pub seed: u64,
    /// Correlation length ℓ (m): the correlation is e^{−1/2} at distance ℓ.
    pub correlation_length_m: f64,
    /// Standard deviation of μ relative to the surface's μ, default 0.
    #[serde(default)]
    pub mu_relative_std: f64,
    /// Standard deviation of the normal load relative to its quasi-static value, default 0.
    #[serde(default)]
    pub load_relative_std: f64,
    /// Number of random Fourier modes, default 32.
    #[serde(default = "defaults::modes")]
    pub modes: usize,
}

impl RoughFloorFile {
    /// A rough floor of correlation length `correlation_length_m` (m),
    /// every other field at its file default (no ripple until a relative
    /// standard deviation is set).
    pub fn new(correlation_length_m: f64) -> Self {
        Self {
            seed: defaults::seed(),
            correlation_length_m,
            mu_relative_std: 0.0,
            load_relative_std: 0.0,
            modes: defaults::modes(),
        }
    }
}

/// Steering and speed commands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriverFile {
    /// Steering command.
    pub steering: SteeringFile,
    /// Target speed of the rear-axle midpoint.
    pub speed: SpeedSpec,
    /// Natural frequency ω_n of the speed loop (rad/s), default 1: the PI
    /// gains are k_p = 2 ω_n, k_i = ω_n², critically damped on the mass.
    /// Runs driven by a log's speed raise it (`measured::drive`) so that the
    /// simulated speed follows the logged one instead of lagging it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_bandwidth_radps: Option<f64>,
}

/// Initial state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct StartFile {
    /// Rear-axle midpoint (m), default 0.
    #[serde(default)]
    pub x_m: f64,
    /// Rear-axle midpoint (m), default 0.
    #[serde(default)]
    pub y_m: f64,
    /// Heading of the rear body (deg), default 0.
    #[serde(default)]
    pub heading_deg: f64,
    /// Initial speed (m/s); default the target speed at t = 0.
    #[serde(default)]
    pub speed_mps: Option<f64>,
    /// Initial γ (deg); default the steering command at t = 0 (0 for pure pursuit).
    #[serde(default)]
    pub gamma_deg: Option<f64>,
    /// Initial velocity of the rear-axle midpoint in the rear body's frame
    /// and yaw rate, as a log gives them; default the ideal motion of the
    /// initial γ at `speed_mps`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body_velocity: Option<BodyVelocityFile>,
}

/// The speed-linear percentage model's coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedLinearK {
    /// k_α at V = 0 (fraction).
    pub k_alpha: f64,
    /// k_α,V (1/(m/s)).
    pub k_alpha_per_mps: f64,
    /// k_β at V = 0 (fraction).
    pub k_beta: f64,
    /// k_β,V (1/(m/s)).
    pub k_beta_per_mps: f64,
}

/// A rigid-body velocity at the rear-axle midpoint, body frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyVelocityFile {
    /// Forward (m/s).
    pub forward_mps: f64,
    /// Left (m/s).
    pub left_mps: f64,
    /// Yaw rate (deg/s, counter-clockwise).
    pub yaw_rate_degps: f64,
}

/// Settings of the co-simulation analysis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct AnalysisFile {
    /// Start of the steady part used for means and fits (s); default half the duration.
    #[serde(default)]
    pub steady_after_s: Option<f64>,
    /// k_α of the percentage model (fraction); default fitted from the run.
    #[serde(default)]
    pub k_alpha: Option<f64>,
    /// k_β of the percentage model (fraction); default fitted from the run.
    #[serde(default)]
    pub k_beta: Option<f64>,
    /// The speed-linear percentage model α = (k_α + k_α,V V) γ,
    /// β = (k_β + k_β,V V) γ of `cosim predict`, fitted on its own (its
    /// intercepts are not the fixed k above); default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_linear_k: Option<SpeedLinearK>,
}

/// The vehicle as written in the file (angles in degrees).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleFile {
    /// Steering geometry and lengths (m).
    pub geometry: Geometry,
    /// Track width, between left and right wheel centres (m).
    pub track_m: f64,
    /// The one body of AS and ES.
    #[serde(default)]
    pub body: Option<BodySpec>,
    /// RS front frame (carries the front axle).
    #[serde(default)]
    pub front_frame: Option<BodySpec>,
    /// RS rear frame (carries the rear axle).
    #[serde(default)]
    pub rear_frame: Option<BodySpec>,
    /// CG height for load transfer (m); 0, the default, gives static loads only.
    #[serde(default)]
    pub cg_height_m: f64,
    /// Tyre model of each front wheel.
    pub front_tyre: TyreFile,
    /// Tyre model of each rear wheel.
    pub rear_tyre: TyreFile,
    /// Driven axles, default rear.
    #[serde(default = "defaults::drive")]
    pub drive: Drive,
    /// Drive-force limit of the whole vehicle (N).
    pub max_drive_force_n: f64,
    /// Steering lock: the largest |γ| (deg), default 40.
    #[serde(default = "defaults::lock")]
    pub max_steering_deg: f64,
    /// Steering rate limit (deg/s), default 30.
    #[serde(default = "defaults::rate")]
    pub steering_rate_degps: f64,
    /// RS articulation actuator.
    #[serde(default)]
    pub articulation: ArticulationSpec,
    /// Speed below which the slip-angle denominator is held (m/s), default 0.5.
    #[serde(default = "defaults::vmin")]
    pub min_slip_speed_mps: f64,
    /// Rolling-resistance coefficient (F = c_rr·F_z against the rolling direction), default 0.
    #[serde(default)]
    pub rolling_resistance: f64,
    /// Wheel spin (rotating wheels, slip ratio, drive torque); default none:
    /// the controller's force acts at the contacts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheels: Option<WheelsFile>,
    /// Aerodynamic downforce and drag (`physics::aero`); default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aero: Option<AeroFile>,
    /// Transport delay of the steering system (s), default 0: the road
    /// wheels follow the command this much later (`driver::SteeringSystem`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub steering_delay_s: f64,
    /// First-order lag of the steering system (s), default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub steering_lag_s: f64,
    /// Drive torque at full throttle (N·m), the driven wheels' total, split
    /// by the differential: the motor map of a throttle-driven run
    /// (`driver.speed: Throttle([...])`, needs `wheels`); default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_torque_nm: Option<f64>,
}

impl VehicleFile {
    /// A vehicle of `geometry` with track `track_m` (m), tyres
    /// `front_tyre` and `rear_tyre` and drive-force limit
    /// `max_drive_force_n` (N), every other field at the value a file that
    /// leaves it out gets; set the bodies (`body`, or `front_frame` and
    /// `rear_frame`) that the geometry needs.
    pub fn new(
        geometry: Geometry,
        track_m: f64,
        front_tyre: TyreFile,
        rear_tyre: TyreFile,
        max_drive_force_n: f64,
    ) -> Self {
        Self {
            geometry,
            track_m,
            body: None,
            front_frame: None,
            rear_frame: None,
            cg_height_m: 0.0,
            front_tyre,
            rear_tyre,
            drive: defaults::drive(),
            max_drive_force_n,
            max_steering_deg: defaults::lock(),
            steering_rate_degps: defaults::rate(),
            articulation: ArticulationSpec::default(),
            min_slip_speed_mps: defaults::vmin(),
            rolling_resistance: 0.0,
            wheels: None,
            aero: None,
            steering_delay_s: 0.0,
            steering_lag_s: 0.0,
            motor_torque_nm: None,
        }
    }
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// Aerodynamics as written (`physics::aero`): forces ∝ V².
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroFile {
    /// Downforce coefficient times area C_L A (m²).
    pub downforce_area_m2: f64,
    /// Drag coefficient times area C_D A (m²), default 0.
    #[serde(default)]
    pub drag_area_m2: f64,
    /// Air density (kg/m³), default 1.2 (ISA sea level at 20 °C).
    #[serde(default = "defaults::air_density")]
    pub air_density_kgpm3: f64,
    /// Share of the downforce on the front axle (fraction), default 0.5.
    #[serde(default = "defaults::half")]
    pub front_share: f64,
}

/// The wheels' rotation as written (`physics::wheel_spin`), the same for
/// all four wheels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelsFile {
    /// Spin inertia of one wheel with its share of the driveline (kg·m²).
    pub inertia_kgm2: f64,
    /// Rolling radius (m).
    pub rolling_radius_m: f64,
    /// Longitudinal slip stiffness C_κ of each tyre (N per unit slip ratio).
    pub longitudinal_stiffness_n: f64,
    /// μ_x/μ_y, the longitudinal over the lateral friction, default 1.
    #[serde(default = "defaults::one")]
    pub longitudinal_friction_ratio: f64,
    /// Open or Locked, default Open.
    #[serde(default = "defaults::differential")]
    pub differential: Differential,
    /// Largest brake torque per wheel (N·m), default 0: the motor brakes.
    #[serde(default)]
    pub max_brake_torque_nm: f64,
    /// Viscous damping of each wheel's rotation (N·m·s/rad), default 0: a
    /// wheel collider's "wheel damping rate", a drag on every wheel.
    #[serde(default)]
    pub damping_nms: f64,
    /// A wheel collider's forward friction curve, default none (the tyre's
    /// C_κ and force law); with it `longitudinal_stiffness_n` is unused.
    /// Needs friction-curve tyres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub longitudinal_curve: Option<LongitudinalCurveFile>,
}

impl WheelsFile {
    /// Wheels of spin inertia `inertia_kgm2` (kg·m²), rolling radius
    /// `rolling_radius_m` (m) and slip stiffness `longitudinal_stiffness_n`
    /// (N per unit slip ratio), every other field at its file default
    /// (μ_x = μ_y, open differentials, no brake torque, no damping).
    pub fn new(inertia_kgm2: f64, rolling_radius_m: f64, longitudinal_stiffness_n: f64) -> Self {
        Self {
            inertia_kgm2,
            rolling_radius_m,
            longitudinal_stiffness_n,
            longitudinal_friction_ratio: defaults::one(),
            differential: defaults::differential(),
            max_brake_torque_nm: 0.0,
            damping_nms: 0.0,
            longitudinal_curve: None,
        }
    }
}

/// A forward friction curve as written (`physics::tyre::FrictionCurve`):
/// slip in the unit `slip` reads (m/s, or a slip ratio), values per unit load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LongitudinalCurveFile {
    /// Slip of the extremum, > 0.
    pub extremum_slip: f64,
    /// Force per unit load at the extremum, > 0.
    pub extremum_value: f64,
    /// Slip of the asymptote, above the extremum's.
    pub asymptote_slip: f64,
    /// Force per unit load from the asymptote on, ≥ 0.
    pub asymptote_value: f64,
    /// Multiplier of both values, default 1.
    #[serde(default = "defaults::one")]
    pub stiffness: f64,
    /// The first piece's tangent at zero over E/x_E, default 1, in (0, 3].
    #[serde(default = "defaults::one")]
    pub initial_tangent: f64,
    /// `Ratio` (the slip ratio κ) or `Velocity` (ωr − v, m/s).
    pub slip: LongitudinalSlip,
}

impl LongitudinalCurveFile {
    /// The curve.
    pub fn curve(&self) -> FrictionCurve {
        FrictionCurve {
            extremum_slip: self.extremum_slip,
            extremum_value: self.extremum_value,
            asymptote_slip: self.asymptote_slip,
            asymptote_value: self.asymptote_value,
            stiffness: self.stiffness,
            initial_tangent: self.initial_tangent,
        }
    }
}

/// A terrain patch as written in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PatchFile {
    /// Name, shown in traces and plots (for example "wet concrete").
    pub name: String,
    /// Friction coefficient μ (dimensionless), in (0, 2].
    pub mu: f64,
    /// Patch origin in the world (m), default 0.
    #[serde(default)]
    pub x_m: f64,
    /// Patch origin in the world (m), default 0.
    #[serde(default)]
    pub y_m: f64,
    /// Rotation of the patch about its origin (deg), default 0.
    #[serde(default)]
    pub angle_deg: f64,
    /// Outline.
    pub shape: PatchShape,
    /// Grade (deg): the ground rises along the patch x axis, default 0.
    #[serde(default)]
    pub grade_deg: f64,
    /// Cross-slope (deg): the ground rises to the patch's left (+y), default 0.
    #[serde(default)]
    pub cross_slope_deg: f64,
    /// Rolling-resistance coefficient on this patch; default the vehicle's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling_resistance: Option<f64>,
}

/// The steering command as written in the file (angles in degrees).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum SteeringFile {
    /// The ideal γ of the paper's models for this radius (m; positive turns left).
    Radius(f64),
    /// A fixed γ (deg; positive left).
    AngleDeg(f64),
    /// γ (deg) at times (s), linear in between, held after the last point.
    ProfileDeg(Vec<(f64, f64)>),
    /// Pure pursuit of a path with look-ahead distance `lookahead_m` (m).
    PurePursuit {
        /// The path to follow.
        path: PathSpec,
        /// Look-ahead distance L_d (m).
        lookahead_m: f64,
    },
    /// ISO 7401 step steer (`physics::manoeuvre::step_steer`): γ ramps from
    /// 0 at `start_s` at `rate_degps` to `amplitude_deg` and is held.
    StepSteer {
        /// Steady γ (deg; positive left), within the steering lock.
        amplitude_deg: f64,
        /// Ramp rate (deg/s); the vehicle's `steering_rate_degps` still limits it.
        rate_degps: f64,
        /// Start of the ramp (s), default 0.
        #[serde(default)]
        start_s: f64,
    },
    /// ISO 7401 sine steer (`physics::manoeuvre::sine_steer`):
    /// γ = A sin(2π f (t − t₀)) for `periods` periods, then 0.
    SineSteer {
        /// A (deg; positive turns left first), within the steering lock.
        amplitude_deg: f64,
        /// f (Hz).
        frequency_hz: f64,
        /// Number of periods, default 1 (the single sine); a fraction ends mid-period.
        #[serde(default = "defaults::one")]
        periods: f64,
        /// Start t₀ (s), default 0.
        #[serde(default)]
        start_s: f64,
    },
    /// Articulation swing (`physics::manoeuvre::swing`): γ from 0 to +A, then
    /// `swings` sweeps between ±A, all at `rate_degps`.
    Swing {
        /// A (deg), within the steering lock.
        amplitude_deg: f64,
        /// Articulation rate |γ̇| (deg/s).
        rate_degps: f64,
        /// Start (s), default 0.
        #[serde(default)]
        start_s: f64,
        /// Sweeps between ±A after the first ramp, default 2.
        #[serde(default = "defaults::swings")]
        swings: u32,
    },
    /// ISO 3888-1 double lane change (`physics::manoeuvre::DoubleLaneChange`)
    /// along +x from (x_m, y_m), followed by pure pursuit of its centre line.
    DoubleLaneChange {
        /// Start of section 1 on its centre line (m), default 0.
        #[serde(default)]
        x_m: f64,
        /// See `x_m`, default 0.
        #[serde(default)]
        y_m: f64,
        /// Vehicle width w (m): the lanes are 1.1 w + 0.25, 1.2 w + 0.25, 1.3 w + 0.25 m wide.
        vehicle_width_m: f64,
        /// Look-ahead distance L_d (m) of the follower.
        lookahead_m: f64,
    },
}

/// A tyre model as written in the file.
///
/// `cornering_stiffness_n_per_rad` alone is a constant C_α; with
/// `nominal_load_n` it is C_α at that load, and the stiffness follows
/// Pacejka's load law with its peak at `peak_load_ratio` (p_Ky2, default 2)
/// times the nominal load (`physics::tyre::StiffnessLaw::Pacejka`). The Magic
/// Formula takes either that stiffness (a tyre property, μ sets the peak) or,
/// as in old files, a stiffness factor `b` (then C_α = B·C·μ·F_z follows μ).
/// `relaxation_length_m` (default 0: none) lags the lateral force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum TyreFile {
    /// Linear with saturation at μF_z.
    Linear {
        /// C_α per tyre (N/rad), at `nominal_load_n` if given.
        cornering_stiffness_n_per_rad: f64,
        /// F_z0 (N): makes C_α load-dependent; default none (constant C_α).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        nominal_load_n: Option<f64>,
        /// p_Ky2: load of largest stiffness over F_z0, default 2.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        peak_load_ratio: Option<f64>,
        /// Relaxation length σ (m), default 0.
        #[serde(default)]
        relaxation_length_m: f64,
    },
    /// Fiala's brush model.
    Fiala {
        /// C_α per tyre (N/rad), at `nominal_load_n` if given.
        cornering_stiffness_n_per_rad: f64,
        /// F_z0 (N): makes C_α load-dependent; default none (constant C_α).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        nominal_load_n: Option<f64>,
        /// p_Ky2: load of largest stiffness over F_z0, default 2.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        peak_load_ratio: Option<f64>,
        /// Relaxation length σ (m), default 0.
        #[serde(default)]
        relaxation_length_m: f64,
    },
    /// Pacejka's Magic Formula.
    MagicFormula {
        /// C_α per tyre (N/rad), at `nominal_load_n` if given; or give `b`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        cornering_stiffness_n_per_rad: Option<f64>,
        /// Legacy stiffness factor B (1/rad), C_α = B·C·μ·F_z; or give the stiffness.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        b: Option<f64>,
        /// Shape factor C.
        c: f64,
        /// Curvature factor E (≤ 1).
        e: f64,
        /// F_z0 (N), with `cornering_stiffness_n_per_rad` only.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        nominal_load_n: Option<f64>,
        /// p_Ky2, default 2.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        peak_load_ratio: Option<f64>,
        /// Relaxation length σ (m), default 0.
        #[serde(default)]
        relaxation_length_m: f64,
    },
    /// A wheel collider's sideways friction curve (`physics::tyre::FrictionCurve`):
    /// F = μ F_z · curve(slip), the slip read as `slip` says. Slips in m/s
    /// (`Velocity`) or rad (`Angle`), values per unit load.
    FrictionCurve {
        /// Slip of the extremum, > 0.
        extremum_slip: f64,
        /// Force per unit load at the extremum, > 0.
        extremum_value: f64,
        /// Slip of the asymptote, above the extremum's.
        asymptote_slip: f64,
        /// Force per unit load from the asymptote on, ≥ 0.
        asymptote_value: f64,
        /// Multiplier of both values, default 1.
        #[serde(default = "defaults::one")]
        stiffness: f64,
        /// The first piece's tangent at zero over E/x_E, default 1 (assumed:
        /// not documented by the engine), in (0, 3].
        #[serde(default = "defaults::one")]
        initial_tangent: f64,
        /// `Velocity` (v_lat, m/s) or `Angle` (the slip angle, rad).
        slip: LateralSlip,
        /// Relaxation length σ (m), default 0.
        #[serde(default)]
        relaxation_length_m: f64,
    },
}

impl TyreFile {
    /// [`TyreFile::Linear`] of C_α `c` (N/rad), at nominal load `fz0` (N)
    /// if given (Pacejka's load law with the default p_Ky2), without
    /// relaxation.
    pub fn linear(c: f64, fz0: Option<f64>) -> Self {
        Self::Linear {
            cornering_stiffness_n_per_rad: c,
            nominal_load_n: fz0,
            peak_load_ratio: None,
            relaxation_length_m: 0.0,
        }
    }

    /// [`TyreFile::Fiala`], as [`TyreFile::linear`].
    pub fn fiala(c: f64, fz0: Option<f64>) -> Self {
        Self::Fiala {
            cornering_stiffness_n_per_rad: c,
            nominal_load_n: fz0,
            peak_load_ratio: None,
            relaxation_length_m: 0.0,
        }
    }

    /// The relaxation length σ (m), which every law has.
    pub fn relaxation_length_m_mut(&mut self) -> &mut f64 {
        match self {
            Self::Linear {
                relaxation_length_m,
                ..
            }
            | Self::Fiala {
                relaxation_length_m,
                ..
            }
            | Self::MagicFormula {
                relaxation_length_m,
                ..
            }
            | Self::FrictionCurve {
                relaxation_length_m,
                ..
            } => relaxation_length_m,
        }
    }
}

/// p_Ky2 when a file gives a nominal load without it: the stiffness peaks
/// at twice the nominal load.
pub const DEFAULT_PEAK_LOAD_RATIO: f64 = 2.0;

/// Sensors and the slip estimator as written (angles in degrees). Every
/// field has a default, so `estimator: ()` fits the default sensors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorFile {
    /// Seed of all sensor noise, default 1.
    pub seed: u64,
    /// The geometry of the filter's model (hinge or wheelbase error); default the vehicle's.
    pub model_geometry: Option<Geometry>,
    /// Pose fixes.
    pub pose_fix: PoseFixFile,
    /// Wheel odometry.
    pub odometry: OdometryFile,
    /// Steering or articulation sensor.
    pub steering: SteeringSensorFile,
    /// Yaw-rate gyro; default none.
    pub gyro: Option<GyroFile>,
    /// The filter's tuning.
    pub tuning: TuningFile,
}

impl Default for EstimatorFile {
    fn default() -> Self {
        Self {
            seed: 1,
            model_geometry: None,
            pose_fix: PoseFixFile::default(),
            odometry: OdometryFile::default(),
            steering: SteeringSensorFile::default(),
            gyro: None,
            tuning: TuningFile::default(),
        }
    }
}

/// Pose fixes as written.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PoseFixFile {
    /// Fix rate (Hz), default 10.
    pub rate_hz: f64,
    /// σ of x and y (m), default 0.05.
    pub sigma_xy_m: f64,
    /// σ of θ (deg), default 0.5.
    pub sigma_theta_deg: f64,
    /// Latency (s), default 0.
    pub latency_s: f64,
    /// The fixed point, m ahead of the rear-axle midpoint on the rear body, default 0.
    pub offset_m: f64,
}

impl Default for PoseFixFile {
    fn default() -> Self {
        Self {
            rate_hz: 10.0,
            sigma_xy_m: 0.05,
            sigma_theta_deg: 0.5,
            latency_s: 0.0,
            offset_m: 0.0,
        }
    }
}

/// Wheel odometry as written.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OdometryFile {
    /// σ of the speed (m/s), default 0.02.
    pub sigma_mps: f64,
    /// Relative scale error (wheel radius), default 0.
    pub scale_error: f64,
    /// Speed resolution (m/s), default 0.
    pub resolution_mps: f64,
}

impl Default for OdometryFile {
    fn default() -> Self {
        Self {
            sigma_mps: 0.02,
            scale_error: 0.0,
            resolution_mps: 0.0,
        }
    }
}

/// The steering or articulation sensor as written.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SteeringSensorFile {
    /// σ (deg), default 0.1.
    pub sigma_deg: f64,
    /// Offset (deg), default 0.
    pub offset_deg: f64,
    /// Relative gain error, default 0.
    pub gain_error: f64,
    /// Quantisation step (deg), default 0.
    pub resolution_deg: f64,
}

impl Default for SteeringSensorFile {
    fn default() -> Self {
        Self {
            sigma_deg: 0.1,
            offset_deg: 0.0,
            gain_error: 0.0,
            resolution_deg: 0.0,
        }
    }
}

/// The gyro as written.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GyroFile {
    /// σ (deg/s).
    pub sigma_degps: f64,
    /// Bias (deg/s), default 0.
    #[serde(default)]
    pub bias_degps: f64,
}

/// The filter's tuning as written.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TuningFile {
    /// Random walk of α and β (deg/√s), default 0.07 (the tuning rule of
    /// `estimate::ekf`: the loader's slip diffuses at 0.06 °/√s).
    pub slip_walk_degps: f64,
    /// Random walk of x and y (m/√s), default 0.001.
    pub position_walk_mps: f64,
    /// Random walk of θ (deg/√s), default 0.005.
    pub heading_walk_degps: f64,
}

impl TuningFile {
    /// The tuning in the filter's units (rad).
    pub fn spec(&self) -> crate::estimate::TuningSpec {
        crate::estimate::TuningSpec {
            slip_walk_radps: self.slip_walk_degps.to_radians(),
            position_walk_mps: self.position_walk_mps,
            heading_walk_radps: self.heading_walk_degps.to_radians(),
        }
    }
}

impl Default for TuningFile {
    fn default() -> Self {
        Self {
            slip_walk_degps: 0.07,
            position_walk_mps: 0.001,
            heading_walk_degps: 0.005,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `text` as a file reads it: the defaults the constructors must give.
    fn parsed<T: serde::de::DeserializeOwned>(text: &str) -> T {
        crate::scenario::from_ron(text, std::path::Path::new("test")).unwrap()
    }

    /// Each constructor fills the fields it is not given as serde does
    /// for a file that leaves them out.
    #[test]
    fn constructors_give_the_file_defaults() {
        let text = concat!(
            "Scenario(name: \"x\", vehicle: (geometry: Ackermann(wheelbase_m: 2.6), track_m: 1.5,",
            " front_tyre: Linear(cornering_stiffness_n_per_rad: 5.0),",
            " rear_tyre: Fiala(cornering_stiffness_n_per_rad: 6.0, nominal_load_n: 7.0),",
            " max_drive_force_n: 8.0), driver: (steering: Radius(9.0), speed: Constant(1.0)))",
        );
        let vehicle = VehicleFile::new(
            Geometry::Ackermann { wheelbase_m: 2.6 },
            1.5,
            TyreFile::linear(5.0, None),
            TyreFile::fiala(6.0, Some(7.0)),
            8.0,
        );
        let driver = DriverFile {
            steering: SteeringFile::Radius(9.0),
            speed: SpeedSpec::Constant(1.0),
            speed_bandwidth_radps: None,
        };
        assert_eq!(
            ScenarioFile::new("x", vehicle, driver),
            parsed::<ScenarioFile>(text)
        );
        let wheels = "(inertia_kgm2: 1.0, rolling_radius_m: 2.0, longitudinal_stiffness_n: 3.0)";
        assert_eq!(WheelsFile::new(1.0, 2.0, 3.0), parsed::<WheelsFile>(wheels));
        let floor = "(correlation_length_m: 2.0)";
        assert_eq!(RoughFloorFile::new(2.0), parsed::<RoughFloorFile>(floor));
    }
}
