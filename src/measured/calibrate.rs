//! `cosim calibrate`: the free parameters of a calibration file fitted to
//! logs by running the scenario's vehicle driven by each log's commands.
//!
//! A calibration file names its base scenario and the free fields by dotted
//! path, with bounds — `vehicle.…` and any other scenario field, or
//! `log.…` for a field of the log spec (the steering gain and offset, a
//! given reference point):
//!
//! ```ron
//! Calibration(
//!     scenario: "hunter_se_vehicle.ron",   // relative to this file
//!     free: [
//!         (field: "vehicle.front_tyre.cornering_stiffness_n_per_rad", min: 50.0, max: 20000.0),
//!         (field: "log.steering.gain", min: 0.5, max: 1.2, start: 1.0),
//!     ],
//!     weights: (path_m: 1.0, yaw_rate_degps: 1.0, speed_mps: 1.0, heading_deg: 1.0),   // the defaults
//!     max_evaluations: 150,                                            // default 150
//! )
//! ```
//!
//! **The error minimised** is
//! J = (1/N) Σ_logs [w_p e_p² + w_r e_r² + w_v e_v² + w_h e_h²]
//! with e_p the RMS distance between the simulated and logged rear-axle
//! paths (m), e_r the RMS yaw-rate difference (deg/s), e_v the RMS speed
//! difference (m/s) and e_h the RMS heading difference (deg), each at the
//! log's samples; the weights carry the units (1/m², s²/deg², s²/m²,
//! 1/deg²). The heading term is what separates the axles: in a steady turn
//! the path and the yaw rate depend on the slip angles only through
//! γ − β + α (the radius), while the heading sits α off the rear-axle path.
//!
//! **The optimiser** is argmin's Nelder–Mead on the parameters scaled to
//! [0, 1] by their bounds (clamped there): J is a simulation, with no
//! derivative, and a few free parameters; Nelder–Mead needs neither
//! gradients nor smoothness, and argmin is maintained and checked. The logs
//! of each evaluation run in parallel (rayon).
//!
//! **Uncertainties** come from the Jacobian of the residual vector
//! r = (√(w/N) e) of all logs at the optimum, by forward differences:
//! cov = s² (JᵀJ)⁻¹ with s² = |r|² / (m − n) — the Gauss–Newton estimate,
//! which assumes independent residuals of equal variance, so it is a lower
//! bound where the model cannot follow the logs.

use std::path::{Path, PathBuf};

use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{CostFunction, Executor, State, KV};
use argmin::solver::neldermead::NelderMead;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::drive::{pooled, push_steady, Mismatch};
use super::stream::Run;
use super::{prepare, LogPlan, ReferenceEstimate};
use crate::format::{csv_text, num, opt};
use crate::log::spec::parse_spec;
use crate::log::LogSpec;
use crate::observe::Observer;
use crate::report::output::StagedFiles;
use crate::scenario::locate::set_field;
use crate::scenario::{Scenario, ScenarioError};
use crate::{Error, Result};

/// A free parameter: a dotted field path and its bounds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeParam {
    /// `vehicle.front_tyre.cornering_stiffness_n_per_rad`, or `log.steering.gain`.
    pub field: String,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// Starting value, default the middle of the bounds.
    #[serde(default)]
    pub start: Option<f64>,
}

/// Weights of the error terms.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Weights {
    /// Of the squared RMS path error (1/m²), default 1.
    #[serde(default = "one")]
    pub path_m: f64,
    /// Of the squared RMS yaw-rate error (s²/deg²), default 1.
    #[serde(default = "one")]
    pub yaw_rate_degps: f64,
    /// Of the squared RMS speed error (s²/m²), default 1.
    #[serde(default = "one")]
    pub speed_mps: f64,
    /// Of the squared RMS heading error (1/deg²), default 1.
    #[serde(default = "one")]
    pub heading_deg: f64,
    /// Of the squared RMS lateral-velocity error at the log's velocity
    /// point (s²/m²), default 0.
    #[serde(default)]
    pub lateral_velocity_mps: f64,
}

fn one() -> f64 {
    1.0
}

impl Default for Weights {
    fn default() -> Self {
        Self {
            path_m: 1.0,
            yaw_rate_degps: 1.0,
            speed_mps: 1.0,
            heading_deg: 1.0,
            lateral_velocity_mps: 0.0,
        }
    }
}

fn evaluations() -> u64 {
    150
}

/// A calibration file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "Calibration")]
pub struct CalibrationFile {
    /// The base scenario, relative to the calibration file.
    pub scenario: String,
    /// The free parameters.
    pub free: Vec<FreeParam>,
    /// Weights of the error.
    #[serde(default)]
    pub weights: Weights,
    /// Most Nelder–Mead iterations, default 150. Each iteration evaluates
    /// the error (every log) once to n + 2 times; the count of evaluations
    /// is reported (on the §5.2 circles 95 for 2 parameters, on the Hunter
    /// circles 115 for 3 parameters in 60 iterations).
    #[serde(default = "evaluations")]
    pub max_evaluations: u64,
    /// Fit over horizons (s): each log cut into consecutive horizons of this
    /// length, each a run restarted from the log's state
    /// (`measured::horizon`), instead of one open-loop run per log — for a
    /// lap, where open loop any yaw error grows into hundreds of metres.
    /// Then e_p and e_h are the RMS position and heading errors at the
    /// horizons' ends, e_r, e_v and the lateral velocity the RMS over every
    /// sample inside them. Default none.
    #[serde(default)]
    pub horizon_s: Option<f64>,
}

/// A checked calibration: the base texts and the free parameters.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The file.
    pub file: CalibrationFile,
    /// The base scenario's path and text.
    pub scenario_path: PathBuf,
    scenario_text: String,
    spec_text: String,
    spec_path: PathBuf,
}

/// Reads and checks a calibration file and the spec it applies to.
pub fn load_calibration(path: &Path, spec_path: &Path) -> Result<Calibration> {
    let text = crate::scenario::read_text(path, "calibration file")?;
    let file: CalibrationFile = crate::scenario::from_ron(&text, path)?;
    check_file(path, &text, &file)?;
    let scenario_path = path.parent().unwrap_or(Path::new(".")).join(&file.scenario);
    let scenario_text = crate::scenario::read_text(&scenario_path, "scenario").map_err(|e| {
        refusal_at(
            path,
            &text,
            "scenario",
            format!("scenario {}: {}", scenario_path.display(), e.message),
        )
    })?;
    let spec_text = crate::scenario::read_text(spec_path, "log spec")?;
    let c = Calibration {
        file,
        scenario_path,
        scenario_text,
        spec_text,
        spec_path: spec_path.to_path_buf(),
    };
    // Every field must be settable and every starting value valid: a
    // refusal names the free parameter, in the calibration file.
    let start = c.start();
    for (i, f) in c.file.free.iter().enumerate() {
        let (edited, field) = match f.field.strip_prefix("log.") {
            Some(p) => (&c.spec_text, p),
            None => (&c.scenario_text, f.field.as_str()),
        };
        if let Err(e) = set_field(edited, field, &format!("{:?}", start[i])) {
            return Err(refusal_at(
                path,
                &text,
                &format!("free[{i}].field"),
                format!("free[{i}].field: {}", e.0),
            ));
        }
    }
    if let Err(e) = c.apply_checked(&start) {
        return Err(start_refusal(path, &text, &c, &start, e));
    }
    Ok(c)
}

/// An error in the calibration file `path` (text `text`) at `field`.
fn refusal_at(path: &Path, text: &str, field: &str, message: String) -> Error {
    let p = crate::scenario::locate::FieldPositions::scan(text).find(field);
    Error::Scenario(ScenarioError::at(path, p.line, p.col, message))
}

/// The calibration file's own values: the free parameters and their
/// bounds, the weights, the horizon and the evaluation budget.
fn check_file(path: &Path, text: &str, file: &CalibrationFile) -> Result<()> {
    if file.free.is_empty() {
        return Err(refusal_at(
            path,
            text,
            "free",
            "free lists no parameter".into(),
        ));
    }
    for (i, f) in file.free.iter().enumerate() {
        // The optimiser moves each value scaled to [0, 1] by its bounds:
        // bounds so far apart that the start does not survive the scaling
        // (min = −1e300, start 990: 990 comes back as 0) are refused.
        let start = f.start.unwrap_or((f.min + f.max) / 2.0);
        let span = f.max - f.min;
        let back = f.min + (start - f.min) / span * span;
        if span.is_finite() && (back - start).abs() > 1e-6 * start.abs() {
            return Err(refusal_at(path, text, &format!("free[{i}]"),                 format!(
                    "free[{i}] ({}): the bounds [{}, {}] are too far apart for the start {start} (the optimiser scales the value to [0, 1] by its bounds)",
                    f.field, f.min, f.max
                ),
            ));
        }
        if !(f.min.is_finite() && f.max.is_finite() && span.is_finite() && f.min < f.max)
            || f.start.is_some_and(|s| !(f.min..=f.max).contains(&s))
        {
            return Err(refusal_at(
                path,
                text,
                &format!("free[{i}]"),
                format!(
                    "free[{i}] ({}): need finite min < max and start within them",
                    f.field
                ),
            ));
        }
    }
    for (name, v) in [
        ("weights.path_m", file.weights.path_m),
        ("weights.yaw_rate_degps", file.weights.yaw_rate_degps),
        ("weights.speed_mps", file.weights.speed_mps),
        ("weights.heading_deg", file.weights.heading_deg),
        (
            "weights.lateral_velocity_mps",
            file.weights.lateral_velocity_mps,
        ),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(refusal_at(
                path,
                text,
                name,
                format!("{name} = {v} is outside its valid range [0, inf)"),
            ));
        }
    }
    if file.weights.lateral_velocity_mps > 0.0 && file.horizon_s.is_none() {
        return Err(refusal_at(
            path,
            text,
            "weights.lateral_velocity_mps",
            "weights.lateral_velocity_mps is scored over horizons only: give horizon_s too".into(),
        ));
    }
    if let Some(h) = file.horizon_s {
        if !(h.is_finite() && h > 0.0 && h <= 3600.0) {
            return Err(refusal_at(
                path,
                text,
                "horizon_s",
                format!("horizon_s = {h} is outside its valid range (0, 3600] s"),
            ));
        }
    }
    if !(1..=MAX_EVALUATIONS).contains(&file.max_evaluations) {
        return Err(refusal_at(
            path,
            text,
            "max_evaluations",
            format!(
                "max_evaluations = {} is outside its valid range [1, {MAX_EVALUATIONS}]",
                file.max_evaluations
            ),
        ));
    }
    Ok(())
}

/// The refusal `e` of the starting values `start` of calibration `c` (read
/// from `path`, text `text`), located where the fault is.
fn start_refusal(path: &Path, text: &str, c: &Calibration, start: &[f64], e: Refusal) -> Error {
    let free_at = |field: Option<&str>| {
        c.file
            .free
            .iter()
            .position(|f| Some(f.field.as_str()) == field)
    };
    match e {
        // The starting value of a free field is out of its range.
        Refusal::Scenario(e) | Refusal::Spec(e) if free_at(e.field.as_deref()).is_some() => {
            let i = free_at(e.field.as_deref()).expect("found");
            refusal_at(
                path,
                text,
                &format!("free[{i}]"),
                format!(
                    "free[{i}] ({}) starting at {}: {}",
                    c.file.free[i].field, start[i], e.message
                ),
            )
        }
        // The spec is at fault by itself: its own location and field.
        Refusal::Spec(e) => Error::Scenario(ScenarioError {
            field: e.field.map(|f| f.trim_start_matches("log.").to_string()),
            ..e
        }),
        Refusal::Scenario(e) => {
            match crate::scenario::parse(&c.scenario_text) {
                // The base scenario is at fault by itself: its own location.
                Err(own) => Error::Scenario(ScenarioError {
                    file: c.scenario_path.clone(),
                    ..own
                }),
                // The starting values together break another field.
                Ok(_) => refusal_at(
                    path,
                    text,
                    "free",
                    format!(
                        "the starting values {start:?} make {} invalid: {}:{}: {}",
                        c.scenario_path.display(),
                        e.line,
                        e.col,
                        e.message
                    ),
                ),
            }
        }
        Refusal::Other(e) => e.context(path.display().to_string()),
    }
}

/// Most Nelder–Mead iterations a calibration file may ask for.
pub const MAX_EVALUATIONS: u64 = 100_000;

/// Why a set of free values cannot be applied, by the file at fault.
enum Refusal {
    /// The scenario's check (the field paths are the scenario's).
    Scenario(ScenarioError),
    /// The spec's check, with the field path as the calibration names it
    /// (`log.…`).
    Spec(ScenarioError),
    /// Anything else.
    Other(Error),
}

impl Calibration {
    /// This calibration with fields of its base scenario replaced
    /// (`(dotted path, RON value)`, as a sweep sets them) and the free
    /// parameters `free`: a variant of one base, such as another tyre
    /// family. Checked again at its starting point.
    pub fn variant(&self, edits: &[(&str, String)], free: Vec<FreeParam>) -> Result<Self> {
        let mut c = self.clone();
        for (path, value) in edits {
            c.scenario_text =
                set_field(&c.scenario_text, path, value).map_err(|e| Error::BadInput(e.0))?;
        }
        c.file.free = free;
        c.apply(&c.start())?;
        Ok(c)
    }

    /// The starting point.
    pub fn start(&self) -> Vec<f64> {
        self.file
            .free
            .iter()
            .map(|f| f.start.unwrap_or((f.min + f.max) / 2.0))
            .collect()
    }

    /// The scenario and spec texts with `values` set.
    pub fn texts(&self, values: &[f64]) -> Result<(String, String)> {
        let (mut s, mut l) = (self.scenario_text.clone(), self.spec_text.clone());
        for (f, v) in self.file.free.iter().zip(values) {
            let value = format!("{v:?}");
            match f.field.strip_prefix("log.") {
                Some(p) => l = set_field(&l, p, &value).map_err(|e| Error::BadInput(e.0))?,
                None => s = set_field(&s, &f.field, &value).map_err(|e| Error::BadInput(e.0))?,
            }
        }
        Ok((s, l))
    }

    /// The checked scenario and spec with `values` set.
    pub fn apply(&self, values: &[f64]) -> Result<(Scenario, LogSpec)> {
        self.apply_checked(values).map_err(|e| match e {
            Refusal::Scenario(e) => Error::BadInput(format!(
                "{} with the free values {values:?}: {e}",
                self.scenario_path.display()
            )),
            Refusal::Spec(e) => Error::Scenario(ScenarioError {
                field: e.field.map(|f| f.trim_start_matches("log.").to_string()),
                ..e
            }),
            Refusal::Other(e) => e,
        })
    }

    /// [`Calibration::apply`] with the refusal kept apart by file.
    fn apply_checked(&self, values: &[f64]) -> std::result::Result<(Scenario, LogSpec), Refusal> {
        let (s, l) = self.texts(values).map_err(Refusal::Other)?;
        let scenario = crate::scenario::parse(&s).map_err(Refusal::Scenario)?;
        let spec = parse_spec(&l, &self.spec_path).map_err(|e| {
            Refusal::Spec(ScenarioError {
                field: e.field.map(|f| format!("log.{f}")),
                ..e
            })
        })?;
        Ok((scenario, spec))
    }

    /// Whether a free field changes how the logs are read (the samples'
    /// γ follows the steering gain and offset): the logs are read again
    /// with the fitted spec for the percentages and PERs reported. The
    /// driven runs need not: they map the raw command through the spec.
    fn reads_logs(&self) -> bool {
        self.file.free.iter().any(|f| f.field.starts_with("log."))
    }

    fn moves_reference(&self) -> bool {
        self.file
            .free
            .iter()
            .any(|f| f.field.starts_with("log.reference"))
    }
}

/// The result of a calibration.
#[derive(Debug, Clone)]
pub struct Calibrated {
    /// Fitted values, in the order of the free list.
    pub values: Vec<f64>,
    /// Their standard errors (Jacobian estimate); `None` where the
    /// Jacobian is singular or could not be formed.
    pub std_errors: Vec<Option<f64>>,
    /// The estimates' correlation matrix (row-major, n × n) from the same
    /// covariance; `None` with the standard errors. An entry near ±1 says
    /// the logs cannot tell the two parameters apart.
    pub correlation: Option<Vec<Vec<f64>>>,
    /// The speed-linear percentages α = (k_α + k_α,V V) γ over the same
    /// samples as `k`.
    pub speed_linear_k: Option<super::horizon::PercentageLaw>,
    /// Error J at the start and at the optimum.
    pub cost_start: f64,
    /// Error J at the optimum.
    pub cost: f64,
    /// Evaluations of J.
    pub evaluations: u64,
    /// Of those, candidates refused (failed check or diverged run).
    pub refused: u64,
    /// Per log: name, mismatch, PER measured, PER simulated.
    pub fits: Vec<(String, Mismatch, Option<f64>, Option<f64>)>,
    /// Percentages fitted over the logs' steady parts together.
    pub k: Option<(f64, f64)>,
    /// The scenario text with the fitted values and k.
    pub scenario_text: String,
    /// The log-spec text with the fitted values.
    pub spec_text: String,
    /// The reference point used.
    pub reference: ReferenceEstimate,
}

/// The cost of a refused candidate: far above any J of a run that follows
/// a log at all (J is a sum of squared RMS errors in m, deg/s, m/s, deg).
pub(crate) const REFUSED_COST: f64 = 1e12;

struct Problem<'a> {
    calibration: &'a Calibration,
    /// The spec the logs are read by: the starting one, unless the
    /// reference point is free (then each candidate's).
    spec0: LogSpec,
    plans: Vec<LogPlan>,
    reference: ReferenceEstimate,
    evaluations: std::sync::atomic::AtomicU64,
    refused: std::sync::atomic::AtomicU64,
}

/// Per log, its [`Run`].
type Runs = Vec<Run>;

impl Problem<'_> {
    fn values(&self, u: &[f64]) -> Vec<f64> {
        self.calibration
            .file
            .free
            .iter()
            .zip(u)
            .map(|(f, u)| f.min + u.clamp(0.0, 1.0) * (f.max - f.min))
            .collect()
    }

    /// The driven runs of every log at `values`: their mismatch, and with
    /// `with_per` the PER of each simulated run. Each log streams through
    /// its run ([`super::stream`]), the logs in parallel.
    fn runs(&self, values: &[f64], with_per: bool) -> Result<Runs> {
        self.evaluations
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let (scenario, spec) = self.calibration.apply(values)?;
        let (plans, read, reference) = if self.calibration.moves_reference() {
            let (plans, reference) = replan(&self.plans, &spec, self.reference, true)?;
            (std::borrow::Cow::Owned(plans), &spec, reference)
        } else {
            (
                std::borrow::Cow::Borrowed(&self.plans[..]),
                &self.spec0,
                self.reference,
            )
        };
        if let Some(h) = self.calibration.file.horizon_s {
            // One residual set per horizon, so that the Jacobian has a row
            // per horizon and the covariance is determined by one long log.
            let per_log = horizon_scores_of(&scenario, &spec, read, &plans, reference, h)?;
            return Ok(per_log
                .into_iter()
                .flatten()
                .map(|s| (super::horizon::mismatch(&[s]), None))
                .collect());
        }
        // The runs share one step setting, so they go in rapier batches,
        // one batch per worker thread. The PER is over the steady part
        // only: a log that starts from standstill has slip angles of ±90°
        // at V ≈ 0, where the replay's eq. (1) is singular.
        let chunk = plans
            .len()
            .div_ceil(rayon::current_num_threads().max(1))
            .max(1);
        let out: Vec<Vec<Result<Run>>> = plans
            .par_chunks(chunk)
            .map(|plans| {
                super::stream::open_loop_batch(
                    &scenario, plans, read, &spec, reference, None, with_per,
                )
            })
            .collect();
        out.into_iter().flatten().collect()
    }

    fn residuals(&self, runs: &Runs) -> Vec<f64> {
        let w = self.calibration.file.weights;
        let n = runs.len().max(1) as f64;
        runs.iter()
            .flat_map(|(m, _)| {
                // The lateral-velocity term only where it is weighted: a
                // residual that is always 0 would count in m − n and
                // shrink the standard errors.
                let lateral = (w.lateral_velocity_mps > 0.0)
                    .then(|| (w.lateral_velocity_mps / n).sqrt() * m.rms_lateral_velocity_mps);
                [
                    (w.path_m / n).sqrt() * m.rms_path_m,
                    (w.yaw_rate_degps / n).sqrt() * m.rms_yaw_rate_degps,
                    (w.speed_mps / n).sqrt() * m.rms_speed_mps,
                    (w.heading_deg / n).sqrt() * m.rms_heading_deg,
                ]
                .into_iter()
                .chain(lateral)
            })
            .collect()
    }

    /// J at the scaled point `u`. A point outside the bounds costs J at
    /// the nearest bound plus 10³ × its squared distance; a point whose
    /// scenario or spec fails its check (for example a stiffness whose tyre
    /// time constant m·v_min/C_α falls below dt_s), or whose run diverges,
    /// is refused with [`REFUSED_COST`] and counted — Nelder–Mead then
    /// shrinks away from it, and the calibration goes on.
    fn cost_of(&self, u: &[f64]) -> f64 {
        let out: f64 = u.iter().map(|x| (x - x.clamp(0.0, 1.0)).powi(2)).sum();
        match self.runs(&self.values(u), false) {
            Ok(r) => self.residuals(&r).iter().map(|x| x * x).sum::<f64>() + 1e3 * out,
            Err(_) => {
                self.refused
                    .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                REFUSED_COST
            }
        }
    }
}

/// Every log's horizons of length `h` (s) scored with `scenario` driven
/// through `spec`, the logs read by `read` and streamed
/// ([`super::stream::for_each_window_batch`]).
fn horizon_scores_of(
    scenario: &Scenario,
    spec: &LogSpec,
    read: &LogSpec,
    plans: &[LogPlan],
    reference: ReferenceEstimate,
    h: f64,
) -> Result<Vec<Vec<super::horizon::WindowScore>>> {
    let history = super::horizon::history_s(scenario);
    let batch = crate::pipeline::MAX_BATCH * rayon::current_num_threads().max(1);
    plans
        .par_iter()
        .map(|plan| {
            let mut scores = Vec::new();
            // The candidate's speed floor, the log read as it was read.
            let finder = super::horizon::WindowFinder::new(h, spec.file.min_speed_mps);
            super::stream::for_each_window_batch(
                plan,
                read,
                reference,
                finder,
                history,
                batch,
                |log, ws| {
                    scores.extend(super::predict::horizon_scores(scenario, log, spec, ws)?);
                    Ok(())
                },
            )?;
            Ok(scores)
        })
        .collect()
}

/// The problem as argmin's executor holds it (it takes its problem by
/// value), with the caller's observer. argmin keeps its own observers for
/// `'static`, which a borrowed [`Observer`] is not, so [`Watch`] only
/// records each iteration and the cost function passes it on: it is called
/// at least once per iteration, and it is where the caller can stop.
struct ByRef<'a, 'b> {
    problem: &'a Problem<'b>,
    observer: &'a dyn Observer,
    latest: Latest,
    cancelled: &'a std::sync::atomic::AtomicBool,
}

/// Hands the latest iteration, if it is new, to `observer`.
fn report(latest: &Latest, observer: &dyn Observer) {
    if let Ok(Some((iteration, best))) = latest.lock().map(|mut l| l.take()) {
        observer.progress(iteration, &format!("J = {best:.6}"));
    }
}

impl CostFunction for ByRef<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Self::Param) -> std::result::Result<f64, argmin::core::Error> {
        report(&self.latest, self.observer);
        if !self.observer.keep_going() {
            self.cancelled
                .store(true, std::sync::atomic::Ordering::Relaxed);
            return Err(argmin::core::Error::msg("cancelled"));
        }
        Ok(self.problem.cost_of(u))
    }
}

/// The logs planned again with `spec`, each cut where its old plan ends:
/// with the reference point estimated again if it is free (`moved`), else
/// at `reference` (an `Unknown` point is estimated once, over the logs the
/// caller chose; a new steering map does not move it).
fn replan(
    plans: &[LogPlan],
    spec: &LogSpec,
    reference: ReferenceEstimate,
    moved: bool,
) -> Result<(Vec<LogPlan>, ReferenceEstimate)> {
    let paths: Vec<PathBuf> = plans.iter().map(|p| p.path.clone()).collect();
    let (fresh, estimated) = prepare(&paths, spec)?;
    let reference = if moved { estimated } else { reference };
    let plans = fresh
        .into_iter()
        .zip(plans)
        .map(|(mut p, old)| {
            p.end_s = p.end_s.min(old.end_s);
            p.steady_after_s = p.steady_after_s.min(old.steady_after_s);
            p
        })
        .collect();
    Ok((plans, reference))
}

/// Calibrates on the logs at `paths`, telling `observer` each Nelder–Mead
/// iteration (1-based, at most the file's `max_evaluations`) with the best
/// J so far, and asking it before each evaluation whether to go on (when it
/// says no, the calibration fails with [`Error::Cancelled`]).
pub fn calibrate(
    c: &Calibration,
    paths: &[PathBuf],
    observer: &dyn Observer,
) -> Result<Calibrated> {
    let (_, spec0) = c.apply(&c.start())?;
    let (plans, reference) = prepare(paths, &spec0)?;
    calibrate_plans(c, &plans, reference, observer)
}

/// The latest Nelder–Mead iteration (1-based) and its best J, not yet
/// passed on to the caller's observer.
type Latest = std::sync::Arc<std::sync::Mutex<Option<(u64, f64)>>>;

/// The argmin observer that records each iteration for [`ByRef`].
struct Watch(Latest);

impl<I: State<Float = f64>> Observe<I> for Watch {
    fn observe_iter(
        &mut self,
        state: &I,
        _kv: &KV,
    ) -> std::result::Result<(), argmin::core::Error> {
        if let Ok(mut l) = self.0.lock() {
            *l = Some((state.get_iter() + 1, state.get_best_cost()));
        }
        Ok(())
    }
}

/// Calibrates on planned logs (`prepare`d with the starting spec, the
/// reference point `reference`); a plan whose `end_s` was lowered fits
/// only the log's first part (the validation report cuts long steady
/// circles that way). `observer` as for [`calibrate`].
pub fn calibrate_plans(
    c: &Calibration,
    plans: &[LogPlan],
    reference: ReferenceEstimate,
    observer: &dyn Observer,
) -> Result<Calibrated> {
    let start = c.start();
    let (_, spec0) = c.apply(&start)?;
    let problem = Problem {
        calibration: c,
        spec0: spec0.clone(),
        plans: plans.to_vec(),
        reference,
        evaluations: 0.into(),
        refused: 0.into(),
    };
    let u0: Vec<f64> = c
        .file
        .free
        .iter()
        .zip(&start)
        .map(|(f, v)| (v - f.min) / (f.max - f.min))
        .collect();
    let cost_start = problem.cost_of(&u0);
    let mut simplex = vec![u0.clone()];
    for i in 0..u0.len() {
        let mut v = u0.clone();
        v[i] = if v[i] + 0.2 <= 1.0 {
            v[i] + 0.2
        } else {
            v[i] - 0.2
        };
        simplex.push(v);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-6)
        .map_err(|e| Error::BadInput(format!("Nelder-Mead: {e}")))?;
    let max_iters = c.file.max_evaluations;
    observer.start(max_iters, "iterations");
    let latest = Latest::default();
    let cancelled = std::sync::atomic::AtomicBool::new(false);
    let watched = ByRef {
        problem: &problem,
        observer,
        latest: latest.clone(),
        cancelled: &cancelled,
    };
    let result = Executor::new(watched, solver)
        .configure(|s| s.max_iters(max_iters))
        .add_observer(Watch(latest.clone()), ObserverMode::Always)
        .run();
    report(&latest, observer);
    if cancelled.load(std::sync::atomic::Ordering::Relaxed) {
        return Err(Error::Cancelled);
    }
    let result = result.map_err(|e| Error::BadInput(format!("Nelder-Mead: {e}")))?;
    let u_best = result.state().get_best_param().cloned().unwrap_or(u0);
    let values = problem.values(&u_best);
    let runs = problem.runs(&values, true)?;
    let r0 = problem.residuals(&runs);
    let cost: f64 = r0.iter().map(|x| x * x).sum();
    let (std_errors, correlation) = covariance(&problem, &u_best, &r0, cost);
    let (scenario, spec) = c.apply(&values)?;
    let (plans, read, reference_now) = if c.reads_logs() {
        let (p, r) = replan(plans, &spec, reference, c.moves_reference())?;
        (p, &spec, r)
    } else {
        (plans.to_vec(), &spec0, reference)
    };
    // Per log, its mismatch: over horizons, all of its horizons together.
    let runs = match c.file.horizon_s {
        Some(h) => horizon_scores_of(&scenario, &spec, read, &plans, reference_now, h)?
            .iter()
            .map(|s| (super::horizon::mismatch(s), None))
            .collect(),
        None => runs,
    };
    let (fits, k, speed_linear_k) = log_statistics(&plans, &runs, &spec, read, reference_now)?;
    let (scenario_text, spec_text) = calibrated_texts(c, &values, k, speed_linear_k)?;
    Ok(Calibrated {
        values,
        std_errors,
        correlation,
        speed_linear_k,
        cost_start,
        cost,
        evaluations: problem
            .evaluations
            .load(std::sync::atomic::Ordering::Relaxed),
        refused: problem.refused.load(std::sync::atomic::Ordering::Relaxed),
        fits,
        k,
        scenario_text,
        spec_text,
        reference,
    })
}

/// Per log, its fit row (name, the run's mismatch `runs`, the log's
/// measured PER, the run's simulated PER), and the logs' pooled
/// percentages and speed-linear law: one streamed pass over each log read
/// by `read`, in order (the pooled sums add up log after log). The PER
/// needs only the steady statistics of `analysis::analyse`'s first pass
/// (`None` where its replay or ideal model is singular on the log).
#[allow(clippy::type_complexity)]
fn log_statistics(
    plans: &[LogPlan],
    runs: &[Run],
    spec: &LogSpec,
    read: &LogSpec,
    reference: ReferenceEstimate,
) -> Result<(
    Vec<(String, Mismatch, Option<f64>, Option<f64>)>,
    Option<(f64, f64)>,
    Option<super::horizon::PercentageLaw>,
)> {
    let mut fit = super::horizon::PercentageFit::default();
    let mut fits = Vec::with_capacity(plans.len());
    for (plan, (mm, per_sim)) in plans.iter().zip(runs) {
        let mut analyser = Some(crate::analysis::Analyser::new(
            spec.geometry(),
            plan.steady_after_s,
            None,
            None,
        ));
        super::stream::for_each_planned(plan, read, reference, |e| {
            push_steady(&mut fit, plan, e);
            if let Some(a) = &mut analyser {
                if a.push(&e.sample, false).is_err() {
                    analyser = None;
                }
            }
            Ok(())
        })?;
        let per = analyser.and_then(|a| a.percentages().finish().0.steady.per_measured);
        fits.push((plan.name.clone(), *mm, per, *per_sim));
    }
    Ok((fits, pooled(&fit), fit.finish(true)))
}

/// Standard errors and correlations of the calibrated values from the
/// Jacobian of the residuals `r0` at the scaled best point `u_best` of cost
/// `cost` (Gauss–Newton).
#[allow(clippy::type_complexity)]
fn covariance(
    problem: &Problem,
    u_best: &[f64],
    r0: &[f64],
    cost: f64,
) -> (Vec<Option<f64>>, Option<Vec<Vec<f64>>>) {
    let c = problem.calibration;
    let n = u_best.len();
    // Jacobian of the residuals in the scaled parameters, one-sided
    // differences: forward, or backward where the forward point is beyond
    // a bound or refused by the checks. A parameter with neither side
    // available gets no standard error (and neither do the others: the
    // covariance needs the whole Jacobian).
    let m = r0.len();
    let h = 1e-3;
    let mut jac = nalgebra::DMatrix::<f64>::zeros(m, n);
    let mut complete = true;
    for j in 0..n {
        let column = [h, -h].into_iter().find_map(|step| {
            let mut u = u_best.to_vec();
            u[j] += step;
            if !(0.0..=1.0).contains(&u[j]) {
                return None;
            }
            let r = problem.residuals(&problem.runs(&problem.values(&u), false).ok()?);
            Some(
                r.iter()
                    .zip(r0)
                    .map(|(a, b)| (a - b) / step)
                    .collect::<Vec<_>>(),
            )
        });
        match column {
            Some(col) => {
                for (i, d) in col.into_iter().enumerate() {
                    jac[(i, j)] = d;
                }
            }
            None => complete = false,
        }
    }
    let s2 = cost / (m.saturating_sub(n).max(1)) as f64;
    // A covariance with a non-positive variance is numerical residue of a
    // singular JᵀJ, not an estimate: then neither σ nor correlations.
    let inverse = complete
        .then(|| (jac.transpose() * &jac).try_inverse())
        .flatten()
        .filter(|inv| (0..n).all(|j| inv[(j, j)] > 0.0));
    let std_errors = (0..n)
        .map(|j| {
            inverse.as_ref().map(|inv| {
                (s2 * inv[(j, j)]).max(0.0).sqrt() * (c.file.free[j].max - c.file.free[j].min)
            })
        })
        .collect();
    let correlation = inverse.as_ref().map(|inv| {
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| inv[(i, j)] / (inv[(i, i)] * inv[(j, j)]).max(1e-300).sqrt())
                    .collect()
            })
            .collect()
    });
    (std_errors, correlation)
}

/// The calibrated scenario and spec texts at `values`, the scenario with
/// the logs' percentages `k` and `speed_linear_k` in its analysis, checked.
fn calibrated_texts(
    c: &Calibration,
    values: &[f64],
    k: Option<(f64, f64)>,
    speed_linear_k: Option<super::horizon::PercentageLaw>,
) -> Result<(String, String)> {
    let (mut scenario_text, spec_text) = c.texts(values)?;
    if let Some((ka, kb)) = k {
        scenario_text = set_field(&scenario_text, "analysis.k_alpha", &format!("{ka:?}"))
            .map_err(|e| Error::BadInput(e.0))?;
        scenario_text = set_field(&scenario_text, "analysis.k_beta", &format!("{kb:?}"))
            .map_err(|e| Error::BadInput(e.0))?;
    }
    if let Some(l) = speed_linear_k {
        let value = format!(
            "(k_alpha: {:?}, k_alpha_per_mps: {:?}, k_beta: {:?}, k_beta_per_mps: {:?})",
            l.k_alpha, l.k_alpha_per_mps, l.k_beta, l.k_beta_per_mps
        );
        scenario_text = set_field(&scenario_text, "analysis.speed_linear_k", &value)
            .map_err(|e| Error::BadInput(e.0))?;
    }
    crate::scenario::parse(&scenario_text)
        .map_err(|e| Error::BadInput(format!("the calibrated scenario: {e}")))?;
    Ok((scenario_text, spec_text))
}

/// The columns of fit.csv.
pub(crate) const FIT_COLUMNS: [&str; 5] = [
    "log",
    "rms_path_error_m",
    "rms_yaw_rate_error_degps",
    "per_measured",
    "per_simulated",
];

/// Writes calibrated.ron, calibrated_spec.ron, fit.csv, parameters.csv and
/// report.md into `out_dir`, as one result ([`StagedFiles`]: two
/// calibrations into one folder leave the five files of one of them).
pub fn write(out_dir: &Path, c: &Calibration, r: &Calibrated) -> Result<()> {
    let mut files = StagedFiles::new(out_dir, "calibration")?;
    let header = format!(
        "// Calibrated by `cosim calibrate` from {} on {} logs: J = {:.6} (start {:.6}) after {} evaluations.\n",
        c.scenario_path.display(),
        r.fits.len(),
        r.cost,
        r.cost_start,
        r.evaluations
    );
    files.write(
        "calibrated.ron",
        (header.clone() + &r.scenario_text).as_bytes(),
    )?;
    files.write("calibrated_spec.ron", (header + &r.spec_text).as_bytes())?;
    let rows: Vec<Vec<String>> = r
        .fits
        .iter()
        .map(|(n, m, pm, ps)| {
            vec![
                n.clone(),
                num(m.rms_path_m),
                num(m.rms_yaw_rate_degps),
                opt(*pm),
                opt(*ps),
            ]
        })
        .collect();
    files.write("fit.csv", csv_text(&FIT_COLUMNS, &rows).as_bytes())?;
    // Column corr_j: the correlation with the j-th parameter (1-based).
    let n = c.file.free.len();
    let mut pheader: Vec<String> = ["field", "value", "std_error", "min", "max"]
        .map(String::from)
        .to_vec();
    pheader.extend((1..=n).map(|j| format!("corr_{j}")));
    let prow: Vec<Vec<String>> = c
        .file
        .free
        .iter()
        .zip(r.values.iter().zip(&r.std_errors))
        .enumerate()
        .map(|(i, (f, (v, s)))| {
            let mut row = vec![f.field.clone(), num(*v), opt(*s), num(f.min), num(f.max)];
            row.extend((0..n).map(|j| opt(r.correlation.as_ref().map(|m| m[i][j]))));
            row
        })
        .collect();
    files.write("parameters.csv", csv_text(&pheader, &prow).as_bytes())?;
    let mut md = format!(
        "# Calibration of {}\n\nNelder–Mead (argmin) on {} logs, {} evaluations ({} candidates refused: their scenario failed its check or their run diverged); ",
        c.scenario_path.display(),
        r.fits.len(),
        r.evaluations,
        r.refused,
    );
    md += &format!(
        "error J = (1/N) Σ [w_p e_p² + w_r e_r² + w_v e_v² + w_h e_h²] from {:.6} to {:.6} (weights {:?}). ",
        r.cost_start,
        r.cost,
        c.file.weights
    );
    md += "Standard errors from the Jacobian of the residuals (Gauss–Newton; a lower bound where the model cannot follow the logs).\n\n";
    md += &crate::format::md_table(&pheader, &prow);
    md += "\nColumn corr_j is the estimate's correlation with the j-th parameter of this table (from the same covariance as the standard errors): near ±1, the logs cannot tell the two apart.\n";
    md += &format!(
        "\nPercentages over the logs' steady parts: k_α = {}, k_β = {} (written to calibrated.ron's analysis).\n\n",
        r.k.map_or("—".into(), |k| format!("{:.4}", k.0)),
        r.k.map_or("—".into(), |k| format!("{:.4}", k.1))
    );
    if let Some(l) = r.speed_linear_k {
        md += &format!(
            "Speed-linear percentages over the same samples: k_α = {:.4} + {:.5} V, k_β = {:.4} + {:.5} V (V in m/s; analysis.speed_linear_k).\n\n",
            l.k_alpha, l.k_alpha_per_mps, l.k_beta, l.k_beta_per_mps
        );
    }
    md += &crate::format::md_table(&FIT_COLUMNS, &rows);
    files.write("report.md", md.as_bytes())?;
    files.commit()
}
