//! The co-simulation analysis: pure functions of a trace and its geometry.
//!
//! * kinematic replay — the measured V, γ, γ̇, α(t), β(t) through eq. (1)/(3)/(5);
//! * ideal dead reckoning — the measured V, γ, γ̇ through eq. (2)/(4)/(6);
//! * percentage model — α = k_α γ, β = k_β γ through eq. (1)/(3)/(5), k fitted
//!   over the steady part (least squares through the origin) or given;
//! * position-error curves of each against the physics path (Fig. 9, 13);
//! * PER measured, 1 − R_measured / R_ideal(γ), against PER predicted from the
//!   measured mean slip (general form) and from the percentages (eq. 7–9).

use crate::kinematics::{
    ideal_radius, per_general, per_k, DeadReckoner, Geometry, InputSample, KinematicsError, Pose,
    SlipInputs, SlipMode,
};
use crate::physics::sensors::wrap_angle;
use crate::physics::Sample;

/// One model's path and its distance from the physics path.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelPath {
    /// Poses, one per kept sample (every sample, or a thinned set for plots).
    pub poses: Vec<Pose>,
    /// Distance from the physics rear-axle midpoint at each kept sample (m).
    pub error_m: Vec<f64>,
    /// Largest error over every sample (m).
    pub max_m: f64,
}

impl ModelPath {
    /// Error at the last sample (m).
    pub fn final_error_m(&self) -> f64 {
        self.error_m.last().copied().unwrap_or(0.0)
    }

    /// Largest error (m).
    pub fn max_error_m(&self) -> f64 {
        self.max_m
    }
}

/// Fitted or given slip percentages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Percentages {
    /// k_α = α/γ (fraction).
    pub k_alpha: f64,
    /// k_β = β/γ (fraction).
    pub k_beta: f64,
    /// True if fitted from the run, false if given in the scenario.
    pub fitted: bool,
}

/// Everything the analysis says about one run.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// Replay of the measured slip through eq. (1)/(3)/(5).
    pub replay: ModelPath,
    /// Ideal dead reckoning through eq. (2)/(4)/(6).
    pub ideal: ModelPath,
    /// The percentage model (absent if k cannot be fitted: no steering in the steady part).
    pub percentage: Option<ModelPath>,
    /// The percentages used.
    pub k: Option<Percentages>,
    /// Steady-part statistics.
    pub steady: SteadyState,
    /// Distance travelled by the rear-axle midpoint (m).
    pub distance_m: f64,
}

/// Means over the steady part and the PERs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SteadyState {
    /// Number of samples in the steady part.
    pub samples: usize,
    /// Mean V (m/s).
    pub v_mean_mps: f64,
    /// Mean γ (rad).
    pub gamma_mean_rad: f64,
    /// Mean α (rad).
    pub alpha_mean_rad: f64,
    /// Mean β (rad).
    pub beta_mean_rad: f64,
    /// Mean lateral acceleration (m/s²).
    pub lat_accel_mean_mps2: f64,
    /// R_ideal(γ̄) from eq. (2)/(4)/(6) (m); `None` when γ̄ = 0.
    pub radius_ideal_m: Option<f64>,
    /// R_measured = mean V / mean θ̇ (m); `None` when θ̇ = 0.
    pub radius_measured_m: Option<f64>,
    /// 1 − R_measured / R_ideal.
    pub per_measured: Option<f64>,
    /// PER from γ̄, ᾱ, β̄ (general form).
    pub per_predicted: Option<f64>,
    /// PER of the percentage model, eq. (7)–(9).
    pub per_percentage: Option<f64>,
}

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

/// The measured inputs of the paper's models at each sample.
pub fn measured_inputs(samples: &[Sample]) -> Vec<InputSample> {
    let mut reader = InputReader::default();
    samples.iter().map(|s| reader.read(s)).collect()
}

/// Running sums over the steady part (t ≥ `steady_after_s`): the means, the
/// least-squares percentages k = Σ slip·γ / Σ γ², and the PERs.
#[derive(Debug, Clone, Default)]
pub struct SteadyAccumulator {
    steady_after_s: f64,
    n: usize,
    sum: [f64; 6],
    fit: [f64; 3],
}

impl SteadyAccumulator {
    /// Sums over samples from `steady_after_s` (s) on.
    pub fn new(steady_after_s: f64) -> Self {
        Self {
            steady_after_s,
            ..Default::default()
        }
    }

    /// Adds a sample (ignored before the steady part).
    pub fn push(&mut self, s: &Sample) {
        if s.t_s < self.steady_after_s {
            return;
        }
        let k = &s.kin;
        self.n += 1;
        for (acc, x) in self.sum.iter_mut().zip([
            k.gamma_rad,
            k.alpha_rad,
            k.beta_rad,
            k.v_mps,
            k.yaw_rate_radps,
            s.lat_accel_mps2,
        ]) {
            *acc += x;
        }
        let g = k.gamma_rad;
        self.fit[0] += k.alpha_rad * g;
        self.fit[1] += k.beta_rad * g;
        self.fit[2] += g * g;
    }

    /// The percentages: given ones where the scenario gives them, else the
    /// least-squares fit through the origin; `None` if Σ γ² vanishes (no steering).
    pub fn percentages(
        &self,
        given_k_alpha: Option<f64>,
        given_k_beta: Option<f64>,
    ) -> Option<Percentages> {
        let den = self.fit[2];
        let fitted = |num: f64| (den > 1e-12 * self.n as f64).then(|| num / den);
        match (
            given_k_alpha.or(fitted(self.fit[0])),
            given_k_beta.or(fitted(self.fit[1])),
        ) {
            (Some(k_alpha), Some(k_beta)) => Some(Percentages {
                k_alpha,
                k_beta,
                fitted: given_k_alpha.is_none() || given_k_beta.is_none(),
            }),
            _ => None,
        }
    }

    /// Means and PERs.
    pub fn finish(&self, geometry: &Geometry, k: Option<Percentages>) -> SteadyState {
        let mean = |i: usize| {
            if self.n == 0 {
                0.0
            } else {
                self.sum[i] / self.n as f64
            }
        };
        let (g, a, b, v, yaw) = (mean(0), mean(1), mean(2), mean(3), mean(4));
        let radius_ideal_m = ideal_radius(geometry, g).ok().filter(|r| r.is_finite());
        let radius_measured_m = (yaw.abs() > 1e-9).then(|| v / yaw);
        let per_measured = match (radius_ideal_m, radius_measured_m) {
            (Some(ri), Some(rm)) => Some(1.0 - rm / ri),
            _ => None,
        };
        let ratio = match *geometry {
            Geometry::Articulated { l1_m, l2_m } => l1_m / l2_m,
            _ => 1.0,
        };
        SteadyState {
            samples: self.n,
            v_mean_mps: v,
            gamma_mean_rad: g,
            alpha_mean_rad: a,
            beta_mean_rad: b,
            lat_accel_mean_mps2: mean(5),
            radius_ideal_m,
            radius_measured_m,
            per_measured,
            per_predicted: per_general(geometry, g, a, b)
                .ok()
                .filter(|_| radius_ideal_m.is_some()),
            per_percentage: k
                .and_then(|k| per_k(geometry.kind(), g, k.k_alpha, k.k_beta, ratio).ok()),
        }
    }
}

/// The three models followed along a trace one sample at a time, with their
/// errors against the physics path and the distance travelled.
#[derive(Debug, Clone)]
pub struct ModelTracker {
    reader: InputReader,
    replay: DeadReckoner,
    ideal: DeadReckoner,
    percentage: Option<(DeadReckoner, Percentages)>,
    max_m: [f64; 3],
    last_xy: Option<(f64, f64)>,
    /// Distance travelled so far (m).
    pub distance_m: f64,
    index: usize,
}

/// The models' poses and errors at one sample: replay, ideal, percentage.
pub type ModelPoints = [Option<(Pose, f64)>; 3];

impl ModelTracker {
    /// Starts all three models at the pose of `first` (the trace's first sample).
    pub fn new(geometry: Geometry, first: &Sample, k: Option<Percentages>) -> Self {
        let start = Pose::new(first.kin.x_m, first.kin.y_m, first.kin.theta_rad);
        Self {
            reader: InputReader::default(),
            replay: DeadReckoner::new(geometry, SlipMode::WithSlip, start),
            ideal: DeadReckoner::new(geometry, SlipMode::Ideal, start),
            percentage: k.map(|k| (DeadReckoner::new(geometry, SlipMode::WithSlip, start), k)),
            max_m: [0.0; 3],
            last_xy: None,
            distance_m: 0.0,
            index: 0,
        }
    }

    /// Advances the models to sample `s`; returns their poses and errors.
    /// Errors with the sample index where a model is singular.
    pub fn push(&mut self, s: &Sample) -> Result<ModelPoints, (usize, KinematicsError)> {
        let at = self.index.saturating_sub(1);
        self.index += 1;
        let u = self.reader.read(s);
        let err = |p: &Pose| (p.x_m - s.kin.x_m).hypot(p.y_m - s.kin.y_m);
        let replay = self.replay.push(u).map_err(|e| (at, e))?;
        let ideal = self.ideal.push(u).map_err(|e| (at, e))?;
        let pct = match &mut self.percentage {
            Some((r, k)) => {
                let mut v = u;
                v.inputs.alpha_rad = k.k_alpha * v.inputs.gamma_rad;
                v.inputs.beta_rad = k.k_beta * v.inputs.gamma_rad;
                Some(r.push(v).map_err(|e| (at, e))?)
            }
            None => None,
        };
        if let Some((x, y)) = self.last_xy {
            self.distance_m += (s.kin.x_m - x).hypot(s.kin.y_m - y);
        }
        self.last_xy = Some((s.kin.x_m, s.kin.y_m));
        let out = [
            Some((replay, err(&replay))),
            Some((ideal, err(&ideal))),
            pct.map(|p| (p, err(&p))),
        ];
        for (m, o) in self.max_m.iter_mut().zip(&out) {
            if let Some((_, e)) = o {
                *m = m.max(*e);
            }
        }
        Ok(out)
    }

    /// Largest error so far of each model (m).
    pub fn max_m(&self) -> [f64; 3] {
        self.max_m
    }
}

/// Collects the models' paths at kept samples into [`ModelPath`]s.
#[derive(Debug, Clone, Default)]
pub struct PathCollector {
    paths: [(Vec<Pose>, Vec<f64>); 3],
}

impl PathCollector {
    /// Keeps the models' points of one sample.
    pub fn keep(&mut self, points: &ModelPoints) {
        for (path, p) in self.paths.iter_mut().zip(points) {
            if let Some((pose, e)) = p {
                path.0.push(*pose);
                path.1.push(*e);
            }
        }
    }

    /// The analysis, from the kept points and the tracker's totals.
    pub fn finish(
        self,
        tracker: &ModelTracker,
        k: Option<Percentages>,
        steady: SteadyState,
    ) -> Analysis {
        let max = tracker.max_m();
        let [(rp, re), (ip, ie), (pp, pe)] = self.paths;
        Analysis {
            replay: ModelPath {
                poses: rp,
                error_m: re,
                max_m: max[0],
            },
            ideal: ModelPath {
                poses: ip,
                error_m: ie,
                max_m: max[1],
            },
            percentage: k.map(|_| ModelPath {
                poses: pp,
                error_m: pe,
                max_m: max[2],
            }),
            k,
            steady,
            distance_m: tracker.distance_m,
        }
    }
}

/// Least-squares k through the origin, k = Σ x γ / Σ γ², over `samples`;
/// `None` if Σ γ² vanishes (no steering).
pub fn fit_percentage(samples: &[Sample], slip: impl Fn(&Sample) -> f64) -> Option<f64> {
    let (num, den) = samples.iter().fold((0.0, 0.0), |(n, d), s| {
        let g = s.kin.gamma_rad;
        (n + slip(s) * g, d + g * g)
    });
    (den > 1e-12 * samples.len() as f64).then(|| num / den)
}

/// The part of the trace from `steady_after_s` on.
pub fn steady_part(samples: &[Sample], steady_after_s: f64) -> &[Sample] {
    let i = samples.partition_point(|s| s.t_s < steady_after_s);
    &samples[i.min(samples.len())..]
}

/// Analyses a trace. `given` are the scenario's percentages (either may be
/// absent and is then fitted).
pub fn analyse(
    geometry: &Geometry,
    samples: &[Sample],
    steady_after_s: f64,
    given_k_alpha: Option<f64>,
    given_k_beta: Option<f64>,
) -> Result<Analysis, (usize, KinematicsError)> {
    let mut acc = SteadyAccumulator::new(steady_after_s);
    for s in samples {
        acc.push(s);
    }
    let k = acc.percentages(given_k_alpha, given_k_beta);
    let steady = acc.finish(geometry, k);
    let Some(first) = samples.first() else {
        return Ok(PathCollector::default().finish(
            &ModelTracker::new(*geometry, &Sample::default(), k),
            k,
            steady,
        ));
    };
    let mut tracker = ModelTracker::new(*geometry, first, k);
    let mut paths = PathCollector::default();
    for s in samples {
        paths.keep(&tracker.push(s)?);
    }
    Ok(paths.finish(&tracker, k, steady))
}
