//! The co-simulation analysis: pure functions of a trace and its geometry.
//!
//! * kinematic replay — the measured V, γ, γ̇, α(t), β(t) through eq. (1)/(3)/(5);
//! * ideal dead reckoning — the measured V, γ, γ̇ through eq. (2)/(4)/(6);
//! * percentage model — α = k_α γ, β = k_β γ through eq. (1)/(3)/(5), k fitted
//!   over the steady part (least squares through the origin) or given;
//! * position-error curves of each against the physics path (Fig. 9, 13);
//! * PER measured, 1 − R_measured / R_ideal(γ), against PER predicted from the
//!   measured mean slip (general form) and from the percentages (eq. 7–9).
//!
//! [`Analyser`] does all of it from a stream of samples in two passes (the
//! percentage model needs the fitted k before it can start), so that a run of
//! any length needs constant memory; [`analyse`] is the same for a trace in
//! memory.

pub mod models;
pub mod steady;
pub mod summary;

pub use models::{MaxErrors, ModelPath, ModelPaths, ModelPoint, ModelPoints, ModelTracker};
pub use steady::{Percentages, SteadyAccumulator, SteadyState};
pub use summary::Summary;

use crate::kinematics::{Geometry, KinematicsError};
use crate::trace::Sample;

/// The paper's model is singular at a sample of the trace.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("analysis failed at sample {sample}: {source}")]
pub struct AnalysisError {
    /// Index of the sample where the model failed.
    pub sample: usize,
    /// Why.
    pub source: KinematicsError,
}

/// Everything the analysis says about one run.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The models' paths and errors at the kept samples.
    pub paths: ModelPaths,
    /// The percentages used.
    pub k: Option<Percentages>,
    /// Steady-part statistics.
    pub steady: SteadyState,
    /// Distance travelled by the rear-axle midpoint (m).
    pub distance_m: f64,
    /// Start of the steady part (s).
    pub steady_after_s: f64,
}

/// The first pass of the analysis: statistics over the steady part.
#[derive(Debug, Clone)]
pub struct Analyser {
    geometry: Geometry,
    steady_after_s: f64,
    given: (Option<f64>, Option<f64>),
    steady: SteadyAccumulator,
}

impl Analyser {
    /// An analysis of a run of `geometry` whose steady part starts at
    /// `steady_after_s` (s); `given_k_*` are the scenario's percentages
    /// (either may be absent and is then fitted).
    pub fn new(
        geometry: Geometry,
        steady_after_s: f64,
        given_k_alpha: Option<f64>,
        given_k_beta: Option<f64>,
    ) -> Self {
        Self {
            geometry,
            steady_after_s,
            given: (given_k_alpha, given_k_beta),
            steady: SteadyAccumulator::new(steady_after_s),
        }
    }

    /// First pass: one sample, in time order.
    pub fn observe(&mut self, s: &Sample) {
        self.steady.push(s);
    }

    /// Ends the first pass: fits the percentages and starts the models.
    pub fn models(self) -> ModelPass {
        let k = self.steady.percentages(self.given.0, self.given.1);
        ModelPass {
            geometry: self.geometry,
            k,
            steady: self.steady.finish(&self.geometry, k),
            steady_after_s: self.steady_after_s,
            tracker: None,
            paths: ModelPaths::default(),
            kept: Vec::new(),
            last: None,
        }
    }
}

/// The second pass of the analysis: the three models along the same samples.
#[derive(Debug, Clone)]
pub struct ModelPass {
    geometry: Geometry,
    k: Option<Percentages>,
    steady: SteadyState,
    steady_after_s: f64,
    tracker: Option<ModelTracker>,
    paths: ModelPaths,
    kept: Vec<Sample>,
    last: Option<(Sample, ModelPoints)>,
}

impl ModelPass {
    /// The percentages the model uses.
    pub fn k(&self) -> Option<Percentages> {
        self.k
    }

    /// Second pass: advances the models to sample `s` (the same samples as
    /// the first pass, in order) and returns their points. `keep` keeps the
    /// sample and its points for the plots; the last sample is always kept.
    pub fn push(&mut self, s: &Sample, keep: bool) -> Result<ModelPoints, AnalysisError> {
        let tracker = self
            .tracker
            .get_or_insert_with(|| ModelTracker::new(self.geometry, s, self.k));
        let points = tracker.push(s)?;
        if keep {
            self.kept.push(*s);
            self.paths.keep(&points);
            self.last = None;
        } else {
            self.last = Some((*s, points));
        }
        Ok(points)
    }

    /// The analysis, and the kept samples.
    pub fn finish(mut self) -> (Analysis, Vec<Sample>) {
        // The last sample is always kept: the final errors are read from it.
        if let Some((s, points)) = self.last.take() {
            self.kept.push(s);
            self.paths.keep(&points);
        }
        let (max, distance_m) = self
            .tracker
            .as_ref()
            .map_or((MaxErrors::default(), 0.0), |t| {
                (t.max_errors(), t.distance_m())
            });
        let analysis = Analysis {
            paths: self.paths.with_max(max, self.k.is_some()),
            k: self.k,
            steady: self.steady,
            distance_m,
            steady_after_s: self.steady_after_s,
        };
        (analysis, self.kept)
    }
}

/// The part of the trace from `steady_after_s` on.
pub fn steady_part(samples: &[Sample], steady_after_s: f64) -> &[Sample] {
    let i = samples.partition_point(|s| s.t_s < steady_after_s);
    &samples[i.min(samples.len())..]
}

/// Analyses a trace in memory, keeping every sample: [`Analyser`]'s two
/// passes over the same slice.
pub fn analyse(
    geometry: &Geometry,
    samples: &[Sample],
    steady_after_s: f64,
    given_k_alpha: Option<f64>,
    given_k_beta: Option<f64>,
) -> Result<Analysis, AnalysisError> {
    let mut first = Analyser::new(*geometry, steady_after_s, given_k_alpha, given_k_beta);
    for s in samples {
        first.observe(s);
    }
    let mut second = first.models();
    for s in samples {
        second.push(s, true)?;
    }
    Ok(second.finish().0)
}
