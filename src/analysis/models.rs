//! The three models of the paper followed along a trace one sample at a
//! time — the replay of the measured slip, ideal dead reckoning, and the
//! percentage model — with their distances from the physics path.

use super::steady::Percentages;
use super::AnalysisError;
use crate::kinematics::{
    wrap_angle, DeadReckoner, Geometry, InputSample, Pose, SlipInputs, SlipMode,
};
use crate::trace::Sample;

/// Reads the paper's model inputs from samples one at a time.
///
/// The sensors wrap α and β to (−π, π]; a vehicle that spins passes ±π, and
/// interpolating across that jump would turn the velocity the wrong way
/// round. The slip angles are therefore unwrapped along the trace (each step
/// taken as the shortest turn), which leaves the models' sines and cosines
/// unchanged at the samples.
#[derive(Debug, Clone, Default)]
pub struct InputReader {
    prev: Option<(f64, f64)>,
}

impl InputReader {
    /// The measured V, γ, γ̇, α, β of `s`.
    pub fn read(&mut self, s: &Sample) -> InputSample {
        let (a, b) = match self.prev {
            None => (s.kin.alpha_rad, s.kin.beta_rad),
            Some((pa, pb)) => (
                pa + wrap_angle(s.kin.alpha_rad - pa),
                pb + wrap_angle(s.kin.beta_rad - pb),
            ),
        };
        self.prev = Some((a, b));
        InputSample {
            t_s: s.t_s,
            inputs: SlipInputs {
                v_mps: s.kin.v_mps,
                gamma_rad: s.kin.gamma_rad,
                gamma_rate_radps: s.kin.gamma_rate_radps,
                alpha_rad: a,
                beta_rad: b,
            },
        }
    }
}

/// One model's pose at a sample and its distance from the physics path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelPoint {
    /// The model's pose.
    pub pose: Pose,
    /// Distance of the model's rear-axle midpoint from the physics one (m).
    pub error_m: f64,
}

/// The models' points at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelPoints {
    /// Replay of the measured slip, eq. (1)/(3)/(5).
    pub replay: ModelPoint,
    /// Ideal dead reckoning, eq. (2)/(4)/(6).
    pub ideal: ModelPoint,
    /// Percentage model; absent when k could not be fitted.
    pub percentage: Option<ModelPoint>,
}

/// One model followed along the trace, with its largest error so far.
#[derive(Debug, Clone)]
struct Followed {
    reckoner: DeadReckoner,
    max_error_m: f64,
}

impl Followed {
    fn new(geometry: Geometry, mode: SlipMode, start: Pose) -> Self {
        Self {
            reckoner: DeadReckoner::new(geometry, mode, start),
            max_error_m: 0.0,
        }
    }

    /// Advances to input `u` (sample index `at` for errors); the error is
    /// against the physics rear-axle midpoint (`x_m`, `y_m`).
    fn push(
        &mut self,
        u: InputSample,
        at: usize,
        x_m: f64,
        y_m: f64,
    ) -> Result<ModelPoint, AnalysisError> {
        let pose = self
            .reckoner
            .push(u)
            .map_err(|source| AnalysisError { sample: at, source })?;
        let error_m = (pose.x_m - x_m).hypot(pose.y_m - y_m);
        self.max_error_m = self.max_error_m.max(error_m);
        Ok(ModelPoint { pose, error_m })
    }
}

/// The two models driven by the measured slip and steering — the replay
/// and ideal dead reckoning — followed along a trace one sample at a time,
/// with their errors against the physics path and the distance travelled.
/// The percentage model needs the fitted k first: [`PercentageModel`].
#[derive(Debug, Clone)]
pub struct ModelTracker {
    reader: InputReader,
    replay: Followed,
    ideal: Followed,
    last_xy: Option<(f64, f64)>,
    distance_m: f64,
    index: usize,
}

/// Largest error over every sample of each model (m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MaxErrors {
    /// Replay (m).
    pub replay_m: f64,
    /// Ideal dead reckoning (m).
    pub ideal_m: f64,
    /// Percentage model (m), if present.
    pub percentage_m: Option<f64>,
}

/// The measured-input models' points at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredPoints {
    /// Replay of the measured slip, eq. (1)/(3)/(5).
    pub replay: ModelPoint,
    /// Ideal dead reckoning, eq. (2)/(4)/(6).
    pub ideal: ModelPoint,
}

impl ModelTracker {
    /// Starts both models at the pose of `first` (the trace's first sample).
    pub fn new(geometry: Geometry, first: &Sample) -> Self {
        let start = Pose::new(first.kin.x_m, first.kin.y_m, first.kin.theta_rad);
        Self {
            reader: InputReader::default(),
            replay: Followed::new(geometry, SlipMode::WithSlip, start),
            ideal: Followed::new(geometry, SlipMode::Ideal, start),
            last_xy: None,
            distance_m: 0.0,
            index: 0,
        }
    }

    /// Advances the models to sample `s`; returns their poses and errors.
    /// Errors with the sample index where a model is singular.
    pub fn push(&mut self, s: &Sample) -> Result<MeasuredPoints, AnalysisError> {
        let at = self.index.saturating_sub(1);
        self.index += 1;
        let u = self.reader.read(s);
        let replay = self.replay.push(u, at, s.kin.x_m, s.kin.y_m)?;
        let ideal = self.ideal.push(u, at, s.kin.x_m, s.kin.y_m)?;
        if let Some((x, y)) = self.last_xy {
            self.distance_m += (s.kin.x_m - x).hypot(s.kin.y_m - y);
        }
        self.last_xy = Some((s.kin.x_m, s.kin.y_m));
        Ok(MeasuredPoints { replay, ideal })
    }

    /// Largest error so far of the replay and the ideal model (m).
    pub fn max_errors(&self) -> (f64, f64) {
        (self.replay.max_error_m, self.ideal.max_error_m)
    }

    /// Distance travelled by the physics rear-axle midpoint so far (m).
    pub fn distance_m(&self) -> f64 {
        self.distance_m
    }
}

/// What the percentage model reads of a sample: the measured V, γ, γ̇ (its
/// slip is k·γ) and the physics position its error is measured against.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PercentageInput {
    /// Time (s).
    pub t_s: f64,
    /// V (m/s).
    pub v_mps: f64,
    /// γ (rad).
    pub gamma_rad: f64,
    /// γ̇ (rad/s).
    pub gamma_rate_radps: f64,
    /// Physics rear-axle midpoint (m).
    pub x_m: f64,
    /// Physics rear-axle midpoint (m).
    pub y_m: f64,
    /// Physics heading θ (rad), the model's start at the first sample.
    pub theta_rad: f64,
}

impl PercentageInput {
    /// The input of sample `s`.
    pub fn of(s: &Sample) -> Self {
        Self {
            t_s: s.t_s,
            v_mps: s.kin.v_mps,
            gamma_rad: s.kin.gamma_rad,
            gamma_rate_radps: s.kin.gamma_rate_radps,
            x_m: s.kin.x_m,
            y_m: s.kin.y_m,
            theta_rad: s.kin.theta_rad,
        }
    }
}

/// The percentage model α = k_α γ, β = k_β γ through eq. (1)/(3)/(5),
/// followed along a trace once k is known.
#[derive(Debug, Clone)]
pub struct PercentageModel {
    geometry: Geometry,
    k: Percentages,
    model: Option<Followed>,
    index: usize,
}

impl PercentageModel {
    /// The model with percentages `k`; it starts at the first input's pose.
    pub fn new(geometry: Geometry, k: Percentages) -> Self {
        Self {
            geometry,
            k,
            model: None,
            index: 0,
        }
    }

    /// Advances the model to input `p`; returns its pose and error.
    pub fn push(&mut self, p: &PercentageInput) -> Result<ModelPoint, AnalysisError> {
        let at = self.index.saturating_sub(1);
        self.index += 1;
        let geometry = self.geometry;
        let model = self.model.get_or_insert_with(|| {
            Followed::new(
                geometry,
                SlipMode::WithSlip,
                Pose::new(p.x_m, p.y_m, p.theta_rad),
            )
        });
        let u = InputSample {
            t_s: p.t_s,
            inputs: SlipInputs {
                v_mps: p.v_mps,
                gamma_rad: p.gamma_rad,
                gamma_rate_radps: p.gamma_rate_radps,
                alpha_rad: self.k.k_alpha * p.gamma_rad,
                beta_rad: self.k.k_beta * p.gamma_rad,
            },
        };
        model.push(u, at, p.x_m, p.y_m)
    }

    /// Largest error so far (m).
    pub fn max_error_m(&self) -> f64 {
        self.model.as_ref().map_or(0.0, |m| m.max_error_m)
    }
}

/// One model's path at the kept samples and its distance from the physics path.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelPath {
    /// Poses, one per kept sample (every sample, or a thinned set for plots).
    pub poses: Vec<Pose>,
    /// Distance from the physics rear-axle midpoint at each kept sample (m).
    pub error_m: Vec<f64>,
    /// Largest error over every sample, kept or not (m).
    pub max_error_m: f64,
}

impl ModelPath {
    /// Error at the last sample (m).
    pub fn final_error_m(&self) -> f64 {
        self.error_m.last().copied().unwrap_or(0.0)
    }

    fn keep(&mut self, p: &ModelPoint) {
        self.poses.push(p.pose);
        self.error_m.push(p.error_m);
    }

    /// The model's point at kept sample `i`.
    pub fn point(&self, i: usize) -> Option<ModelPoint> {
        Some(ModelPoint {
            pose: *self.poses.get(i)?,
            error_m: *self.error_m.get(i)?,
        })
    }
}

/// The models' paths at the kept samples.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelPaths {
    /// Replay of the measured slip through eq. (1)/(3)/(5).
    pub replay: ModelPath,
    /// Ideal dead reckoning through eq. (2)/(4)/(6).
    pub ideal: ModelPath,
    /// The percentage model (absent if k cannot be fitted: no steering in the steady part).
    pub percentage: Option<ModelPath>,
}

impl ModelPaths {
    /// Keeps the measured-input models' points of one sample.
    pub fn keep(&mut self, points: &MeasuredPoints) {
        self.replay.keep(&points.replay);
        self.ideal.keep(&points.ideal);
    }

    /// Keeps the percentage model's point of one kept sample.
    pub fn keep_percentage(&mut self, point: &ModelPoint) {
        self.percentage
            .get_or_insert_with(ModelPath::default)
            .keep(point);
    }

    /// The models' points at kept sample `i`.
    pub fn points(&self, i: usize) -> Option<ModelPoints> {
        Some(ModelPoints {
            replay: self.replay.point(i)?,
            ideal: self.ideal.point(i)?,
            percentage: self.percentage.as_ref().and_then(|p| p.point(i)),
        })
    }

    /// Sets the largest errors over every sample.
    pub(super) fn with_max(mut self, max: MaxErrors, with_percentage: bool) -> Self {
        self.replay.max_error_m = max.replay_m;
        self.ideal.max_error_m = max.ideal_m;
        if with_percentage {
            let p = self.percentage.get_or_insert_with(ModelPath::default);
            p.max_error_m = max.percentage_m.unwrap_or(0.0);
        }
        self
    }
}
