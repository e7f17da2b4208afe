//! Scenario files: the RON schema (raw input) and the one step that turns it
//! into a checked [`Scenario`] that the physics may trust.
//!
//! SI units throughout; angles are in degrees in the file and say so in
//! their names. Every physical parameter is range-checked; a violation is
//! reported as `FILE:LINE:COL: field = value is outside its valid range …`.

pub mod locate;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::kinematics::{steering_for_radius, Geometry};
use crate::physics::driver::{PathSpec, SpeedSpec, SteeringSpec};
use crate::physics::terrain::{is_convex, PatchShape, PatchSpec, Terrain};
use crate::physics::tyre::TyreModel;
use crate::physics::vehicle::{BodySpec, VehicleSpec};
use locate::FieldPositions;

/// Largest scenario file accepted (bytes): scenarios are hand-written text.
pub const MAX_FILE_BYTES: usize = 1 << 20;

/// Smallest time step accepted (s).
pub const MIN_DT_S: f64 = 1e-5;

/// Largest number of steps of a run, `duration_s / dt_s`: a `cosim run` of
/// 1e8 steps takes about 10 minutes (two passes at ~0.3 M steps/s, release
/// build), and a day at the default dt_s = 1 ms is 8.64e7 steps.
pub const MAX_STEPS: f64 = 1e8;

/// A scenario as written in its file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name; also the output folder's name. Letters, digits, `_`, `-`, `.`.
    pub name: String,
    /// Simulated time (s), default 60.
    #[serde(default = "defaults::duration")]
    pub duration_s: f64,
    /// Time step (s), default 0.001; in [`MIN_DT_S`, 0.05], with
    /// duration_s / dt_s at most [`MAX_STEPS`].
    #[serde(default = "defaults::dt")]
    pub dt_s: f64,
    /// rapier sub-steps per step, default 4.
    #[serde(default = "defaults::substeps")]
    pub substeps: usize,
    /// Interval between trace rows (s), default 0.01; rounded to whole steps.
    #[serde(default = "defaults::output")]
    pub output_interval_s: f64,
    /// The vehicle.
    pub vehicle: VehicleSpec,
    /// The ground.
    #[serde(default)]
    pub terrain: TerrainSpec,
    /// Steering and speed.
    pub driver: DriverSpec,
    /// Initial state.
    #[serde(default)]
    pub start: StartSpec,
    /// Settings of the co-simulation analysis.
    #[serde(default)]
    pub analysis: AnalysisSpec,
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
}

/// The ground: default μ and patches (the last listed wins where they overlap).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainSpec {
    /// μ outside every patch, default 0.8.
    #[serde(default = "defaults::mu")]
    pub default_mu: f64,
    /// Patches.
    #[serde(default)]
    pub patches: Vec<PatchSpec>,
}

impl Default for TerrainSpec {
    fn default() -> Self {
        Self {
            default_mu: defaults::mu(),
            patches: Vec::new(),
        }
    }
}

/// Steering and speed commands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriverSpec {
    /// Steering command.
    pub steering: SteeringSpec,
    /// Target speed of the rear-axle midpoint.
    pub speed: SpeedSpec,
}

/// Initial state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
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
}

/// Settings of the co-simulation analysis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSpec {
    /// Start of the steady part used for means and fits (s); default half the duration.
    #[serde(default)]
    pub steady_after_s: Option<f64>,
    /// k_α of the percentage model (fraction); default fitted from the run.
    #[serde(default)]
    pub k_alpha: Option<f64>,
    /// k_β of the percentage model (fraction); default fitted from the run.
    #[serde(default)]
    pub k_beta: Option<f64>,
}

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
}

/// One range violation before it is located in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// Path of the field (`vehicle.body.mass_kg`).
    pub path: String,
    /// Message naming the field and its valid range.
    pub message: String,
}

/// Reads, parses and checks a scenario file.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let err = |line, col, message: String| ScenarioError {
        file: path.to_path_buf(),
        line,
        col,
        message,
    };
    let meta =
        std::fs::metadata(path).map_err(|e| err(1, 1, format!("cannot read the file: {e}")))?;
    if meta.len() > MAX_FILE_BYTES as u64 {
        return Err(err(
            1,
            1,
            format!(
                "file is {} bytes; a scenario may be at most {MAX_FILE_BYTES} bytes",
                meta.len()
            ),
        ));
    }
    let bytes = std::fs::read(path).map_err(|e| err(1, 1, format!("cannot read the file: {e}")))?;
    let text = match std::str::from_utf8(&bytes) {
        Ok(t) => t,
        Err(e) => {
            let good = &bytes[..e.valid_up_to()];
            let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
            let col = good.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
            return Err(err(
                line,
                col,
                "invalid UTF-8: a scenario must be UTF-8 text".into(),
            ));
        }
    };
    parse(text).map_err(|(line, col, message)| err(line, col, message))
}

/// Parses and checks scenario text; errors as (line, col, message).
pub fn parse(text: &str) -> Result<Scenario, (usize, usize, String)> {
    let options =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let scenario: Scenario = options
        .from_str(text)
        .map_err(|e| (e.span.start.line, e.span.start.col, e.code.to_string()))?;
    if let Some(v) = scenario.violations().into_iter().next() {
        let pos = FieldPositions::scan(text).find(&v.path);
        return Err((pos.line, pos.col, v.message));
    }
    Ok(scenario)
}

/// Collects range violations in file order.
struct Checker {
    out: Vec<Violation>,
}

impl Checker {
    fn fail(&mut self, path: &str, message: String) {
        self.out.push(Violation {
            path: path.to_string(),
            message,
        });
    }

    /// `value` must be finite and within (lo, hi] or [lo, hi] per `lo_open`.
    fn range(&mut self, path: &str, value: f64, lo: f64, lo_open: bool, hi: f64, unit: &str) {
        let ok = value.is_finite() && if lo_open { value > lo } else { value >= lo } && value <= hi;
        if !ok {
            let open = if lo_open { "(" } else { "[" };
            let value = number(value);
            self.fail(
                path,
                format!("{path} = {value} is outside its valid range {open}{lo}, {hi}]{unit}"),
            );
        }
    }
}

/// A value for a message: as written for ordinary magnitudes, in exponent
/// form for tiny and huge ones (`1e-300`, not 300 zeros).
fn number(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-5..1e15).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

impl Scenario {
    /// Every range violation of the scenario, in file order of the fields.
    pub fn violations(&self) -> Vec<Violation> {
        let mut c = Checker { out: Vec::new() };
        let valid_name = !self.name.is_empty()
            && self.name.len() <= 100
            && self
                .name
                .chars()
                .all(|ch| ch.is_ascii_alphanumeric() || "_-.".contains(ch))
            && !self.name.starts_with('.');
        if !valid_name {
            c.fail(
                "name",
                format!(
                    "name = {:?} is not a valid scenario name: 1-100 characters of letters, digits, '_', '-', '.', not starting with '.'",
                    self.name
                ),
            );
        }
        c.range("duration_s", self.duration_s, 0.0, true, 86_400.0, " s");
        // Below 10 µs rapier's f64 sub-steps gain nothing (the tyre time
        // constants are ≥ 0.1 ms) and a simulated minute costs > 6 M steps.
        c.range("dt_s", self.dt_s, MIN_DT_S, false, 0.05, " s");
        let steps = self.duration_s / self.dt_s;
        if c.out.is_empty() && !(1.0..=MAX_STEPS).contains(&steps) {
            c.fail(
                "duration_s",
                format!(
                    "duration_s / dt_s = {} / {} = {} steps is outside its valid range [1, {MAX_STEPS}] steps (raise dt_s or shorten duration_s)",
                    number(self.duration_s),
                    number(self.dt_s),
                    if steps >= 1.0 { format!("{steps:.0}") } else { number(steps) }
                ),
            );
        }
        if !(1..=16).contains(&self.substeps) {
            c.fail(
                "substeps",
                format!(
                    "substeps = {} is outside its valid range [1, 16]",
                    self.substeps
                ),
            );
        }
        c.range(
            "output_interval_s",
            self.output_interval_s,
            self.dt_s.max(0.0),
            false,
            self.duration_s.max(0.0),
            " s (dt_s to duration_s)",
        );
        self.check_vehicle(&mut c);
        self.check_terrain(&mut c);
        self.check_driver(&mut c);
        self.check_start(&mut c);
        if let Some(s) = self.analysis.steady_after_s {
            c.range(
                "analysis.steady_after_s",
                s,
                0.0,
                false,
                self.duration_s,
                " s (0 to duration_s)",
            );
        }
        for (p, k) in [
            ("analysis.k_alpha", self.analysis.k_alpha),
            ("analysis.k_beta", self.analysis.k_beta),
        ] {
            if let Some(k) = k {
                c.range(p, k, -2.0, false, 2.0, " (fraction of γ)");
            }
        }
        // The explicit tyre forces are stable only if a step is shorter than
        // the fastest tyre time constant.
        if c.out.is_empty() {
            let tau = self.tyre_time_constant_s();
            if self.dt_s > tau {
                c.fail(
                    "dt_s",
                    format!(
                        "dt_s = {} is too large for stable tyre dynamics: valid range [{MIN_DT_S}, {tau:.6}] s, the fastest tyre time constant m·v_min/C_α at vehicle.min_slip_speed_mps (lower dt_s or raise min_slip_speed_mps)",
                        self.dt_s
                    ),
                );
            }
        }
        c.out
    }

    fn check_vehicle(&self, c: &mut Checker) {
        let v = &self.vehicle;
        let l = v.geometry.length_m();
        match v.geometry {
            Geometry::Ackermann { wheelbase_m } | Geometry::Explicit { wheelbase_m } => {
                c.range(
                    "vehicle.geometry.wheelbase_m",
                    wheelbase_m,
                    0.1,
                    false,
                    50.0,
                    " m",
                );
            }
            Geometry::Articulated { l1_m, l2_m } => {
                c.range("vehicle.geometry.l1_m", l1_m, 0.05, false, 25.0, " m");
                c.range("vehicle.geometry.l2_m", l2_m, 0.05, false, 25.0, " m");
            }
        }
        c.range("vehicle.track_m", v.track_m, 0.1, false, 10.0, " m");
        let body = |c: &mut Checker, path: &str, b: &Option<BodySpec>, axle_to_far_end: f64| match b
        {
            None => c.fail(
                path,
                format!(
                    "{path} is missing: required for the {} geometry",
                    v.geometry.name()
                ),
            ),
            Some(b) => {
                c.range(
                    &format!("{path}.mass_kg"),
                    b.mass_kg,
                    0.0,
                    true,
                    1.0e6,
                    " kg",
                );
                c.range(
                    &format!("{path}.yaw_inertia_kgm2"),
                    b.yaw_inertia_kgm2,
                    0.0,
                    true,
                    1.0e8,
                    " kg·m²",
                );
                c.range(
                    &format!("{path}.cg_from_axle_m"),
                    b.cg_from_axle_m,
                    0.0,
                    false,
                    axle_to_far_end,
                    " m",
                );
            }
        };
        let extra = |c: &mut Checker, path: &str, b: &Option<BodySpec>| {
            if b.is_some() {
                c.fail(
                    path,
                    format!(
                        "{path} is not used by the {} geometry: remove it",
                        v.geometry.name()
                    ),
                );
            }
        };
        match v.geometry {
            Geometry::Articulated { l1_m, l2_m } => {
                extra(c, "vehicle.body", &v.body);
                body(c, "vehicle.front_frame", &v.front_frame, l1_m);
                body(c, "vehicle.rear_frame", &v.rear_frame, l2_m);
                let a = v.articulation;
                c.range(
                    "vehicle.articulation.stiffness_nm_per_rad",
                    a.stiffness_nm_per_rad,
                    0.0,
                    true,
                    1e10,
                    " N·m/rad",
                );
                c.range(
                    "vehicle.articulation.damping_nms_per_rad",
                    a.damping_nms_per_rad,
                    0.0,
                    false,
                    1e10,
                    " N·m·s/rad",
                );
                c.range(
                    "vehicle.articulation.max_torque_nm",
                    a.max_torque_nm,
                    0.0,
                    true,
                    1e9,
                    " N·m",
                );
            }
            _ => {
                body(c, "vehicle.body", &v.body, l);
                extra(c, "vehicle.front_frame", &v.front_frame);
                extra(c, "vehicle.rear_frame", &v.rear_frame);
            }
        }
        c.range("vehicle.cg_height_m", v.cg_height_m, 0.0, false, 5.0, " m");
        for (path, t) in [
            ("vehicle.front_tyre", &v.front_tyre),
            ("vehicle.rear_tyre", &v.rear_tyre),
        ] {
            match *t {
                TyreModel::Linear {
                    cornering_stiffness_n_per_rad: k,
                }
                | TyreModel::Fiala {
                    cornering_stiffness_n_per_rad: k,
                } => {
                    c.range(
                        &format!("{path}.cornering_stiffness_n_per_rad"),
                        k,
                        0.0,
                        true,
                        1.0e7,
                        " N/rad",
                    );
                }
                TyreModel::MagicFormula { b, c: shape, e } => {
                    c.range(&format!("{path}.b"), b, 0.0, true, 100.0, " 1/rad");
                    c.range(&format!("{path}.c"), shape, 0.0, true, 3.0, "");
                    c.range(&format!("{path}.e"), e, -10.0, false, 1.0, "");
                }
            }
        }
        c.range(
            "vehicle.max_drive_force_n",
            v.max_drive_force_n,
            0.0,
            true,
            1.0e7,
            " N",
        );
        c.range(
            "vehicle.max_steering_deg",
            v.max_steering_deg,
            0.0,
            true,
            60.0,
            " deg",
        );
        c.range(
            "vehicle.steering_rate_degps",
            v.steering_rate_degps,
            0.0,
            true,
            360.0,
            " deg/s",
        );
        c.range(
            "vehicle.min_slip_speed_mps",
            v.min_slip_speed_mps,
            0.01,
            false,
            5.0,
            " m/s",
        );
        c.range(
            "vehicle.rolling_resistance",
            v.rolling_resistance,
            0.0,
            false,
            0.5,
            "",
        );
    }

    fn check_terrain(&self, c: &mut Checker) {
        c.range(
            "terrain.default_mu",
            self.terrain.default_mu,
            0.0,
            true,
            2.0,
            "",
        );
        for (i, p) in self.terrain.patches.iter().enumerate() {
            let at = |f: &str| format!("terrain.patches[{i}].{f}");
            if p.name.trim().is_empty() {
                c.fail(
                    &at("name"),
                    format!("{} is empty: give the patch a name", at("name")),
                );
            }
            c.range(&at("mu"), p.mu, 0.0, true, 2.0, "");
            c.range(&at("x_m"), p.x_m, -1e6, false, 1e6, " m");
            c.range(&at("y_m"), p.y_m, -1e6, false, 1e6, " m");
            c.range(&at("angle_deg"), p.angle_deg, -360.0, false, 360.0, " deg");
            match &p.shape {
                PatchShape::Rectangle { width_m, height_m } => {
                    c.range(&at("shape.width_m"), *width_m, 0.0, true, 1e6, " m");
                    c.range(&at("shape.height_m"), *height_m, 0.0, true, 1e6, " m");
                }
                PatchShape::Circle { radius_m } => {
                    c.range(&at("shape.radius_m"), *radius_m, 0.0, true, 1e6, " m")
                }
                PatchShape::Polygon { points } => {
                    let finite = points.iter().all(|(x, y)| {
                        x.is_finite() && y.is_finite() && x.abs() <= 1e6 && y.abs() <= 1e6
                    });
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

    fn check_driver(&self, c: &mut Checker) {
        let lock = self.vehicle.max_steering_deg;
        let within_lock = |c: &mut Checker, path: &str, g_deg: f64| {
            if !(g_deg.is_finite() && g_deg.abs() <= lock) {
                c.fail(path, format!("{path} = {g_deg} deg is beyond the steering lock: valid range [-{lock}, {lock}] deg (vehicle.max_steering_deg)"));
            }
        };
        let times = |c: &mut Checker, path: &str, pts: &[(f64, f64)]| {
            if pts.is_empty()
                || pts
                    .windows(2)
                    .any(|w| w[1].0.partial_cmp(&w[0].0) != Some(std::cmp::Ordering::Greater))
                || pts.iter().any(|p| !p.0.is_finite() || p.0 < 0.0)
            {
                c.fail(path, format!("{path} must list at least one (t_s, value) point with finite times >= 0 s, strictly increasing"));
            }
        };
        match &self.driver.steering {
            SteeringSpec::Radius(r) => {
                if !(r.is_finite() && r.abs() >= 0.1 && r.abs() <= 1e5) {
                    c.fail("driver.steering", format!("driver.steering radius = {r} m is outside its valid range 0.1 m <= |R| <= 1e5 m"));
                } else {
                    match steering_for_radius(&self.vehicle.geometry, *r) {
                        Ok(g) => within_lock(c, "driver.steering", g.to_degrees()),
                        Err(e) => c.fail("driver.steering", format!("driver.steering: {e}")),
                    }
                }
            }
            SteeringSpec::AngleDeg(g) => within_lock(c, "driver.steering", *g),
            SteeringSpec::ProfileDeg(p) => {
                times(c, "driver.steering", p);
                for (_, g) in p {
                    within_lock(c, "driver.steering", *g);
                }
            }
            SteeringSpec::PurePursuit { path, lookahead_m } => {
                c.range(
                    "driver.steering.lookahead_m",
                    *lookahead_m,
                    0.0,
                    true,
                    1e3,
                    " m",
                );
                match path {
                    PathSpec::Circle {
                        x_m, y_m, radius_m, ..
                    } => {
                        c.range("driver.steering.path.x_m", *x_m, -1e6, false, 1e6, " m");
                        c.range("driver.steering.path.y_m", *y_m, -1e6, false, 1e6, " m");
                        c.range(
                            "driver.steering.path.radius_m",
                            *radius_m,
                            0.0,
                            true,
                            1e5,
                            " m",
                        );
                    }
                    PathSpec::Polyline(pts) => {
                        if pts.len() < 2
                            || pts.iter().any(|(x, y)| !x.is_finite() || !y.is_finite())
                        {
                            c.fail(
                                "driver.steering.path",
                                "driver.steering.path polyline needs at least 2 finite points (m)"
                                    .into(),
                            );
                        }
                    }
                }
            }
        }
        match &self.driver.speed {
            SpeedSpec::Constant(v) => c.range("driver.speed", *v, -30.0, false, 30.0, " m/s"),
            SpeedSpec::Profile(p) => {
                times(c, "driver.speed", p);
                for (_, v) in p {
                    c.range("driver.speed", *v, -30.0, false, 30.0, " m/s");
                }
            }
        }
    }

    fn check_start(&self, c: &mut Checker) {
        let s = &self.start;
        c.range("start.x_m", s.x_m, -1e6, false, 1e6, " m");
        c.range("start.y_m", s.y_m, -1e6, false, 1e6, " m");
        c.range(
            "start.heading_deg",
            s.heading_deg,
            -360.0,
            false,
            360.0,
            " deg",
        );
        if let Some(v) = s.speed_mps {
            c.range("start.speed_mps", v, -30.0, false, 30.0, " m/s");
        }
        if let Some(g) = s.gamma_deg {
            let lock = self.vehicle.max_steering_deg;
            c.range(
                "start.gamma_deg",
                g,
                -lock,
                false,
                lock,
                " deg (the steering lock)",
            );
        }
    }

    /// The fastest tyre time constant (s) at the slip-speed floor v_min: for
    /// each body, τ = min(m v_min / ΣC, I v_min / ΣC x²) with x the wheel's
    /// distance from the CG along the body and C at the static load and the
    /// terrain's highest μ. Semi-implicit Euler of ẋ = −x/τ is monotone for
    /// dt ≤ τ.
    pub fn tyre_time_constant_s(&self) -> f64 {
        let v = &self.vehicle;
        let vmin = v.min_slip_speed_mps;
        let mu = self
            .terrain
            .patches
            .iter()
            .map(|p| p.mu)
            .fold(self.terrain.default_mu, f64::max);
        let wheels = v.wheels();
        let stiff = |i: usize| {
            wheels[i]
                .tyre
                .cornering_stiffness_n_per_rad(wheels[i].fz_static_n, mu)
        };
        let (cf, cr) = (2.0 * stiff(0), 2.0 * stiff(2));
        let l = v.geometry.length_m();
        let tau = |b: &BodySpec, c_near: f64, x_near: f64, c_far: f64, x_far: f64| {
            let lat = b.mass_kg * vmin / (c_near + c_far);
            let yaw =
                b.yaw_inertia_kgm2 * vmin / (c_near * x_near * x_near + c_far * x_far * x_far);
            lat.min(yaw)
        };
        match (v.body, v.front_frame, v.rear_frame) {
            (Some(b), _, _) => tau(&b, cr, b.cg_from_axle_m, cf, l - b.cg_from_axle_m),
            (None, Some(f), Some(r)) => {
                tau(&f, cf, f.cg_from_axle_m, 0.0, 0.0).min(tau(&r, cr, r.cg_from_axle_m, 0.0, 0.0))
            }
            _ => f64::INFINITY,
        }
        .max(0.0)
    }

    /// Steps between trace rows: in [1, steps] for a checked scenario
    /// (dt_s ≤ output_interval_s ≤ duration_s).
    pub fn output_stride(&self) -> usize {
        ((self.output_interval_s / self.dt_s).round() as usize).clamp(1, self.steps() as usize)
    }

    /// Number of steps of the run: in [1, `MAX_STEPS`] for a checked scenario.
    pub fn steps(&self) -> u64 {
        ((self.duration_s / self.dt_s).round() as u64).clamp(1, MAX_STEPS as u64)
    }

    /// Builds the terrain (patches already checked).
    pub fn build_terrain(&self) -> Terrain {
        Terrain::new(self.terrain.default_mu, &self.terrain.patches)
            .expect("patches were checked convex")
    }

    /// Steady-part start (s).
    pub fn steady_after_s(&self) -> f64 {
        self.analysis
            .steady_after_s
            .unwrap_or(self.duration_s / 2.0)
    }
}
