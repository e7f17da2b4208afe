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
    dead_reckon, ideal_radius, per_general, per_k, Geometry, InputSample, KinematicsError, Pose,
    SlipInputs, SlipMode,
};
use crate::physics::sensors::wrap_angle;
use crate::physics::Sample;

/// One model's path and its distance from the physics path.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelPath {
    /// Poses, one per trace sample.
    pub poses: Vec<Pose>,
    /// Distance from the physics rear-axle midpoint at each sample (m).
    pub error_m: Vec<f64>,
}

impl ModelPath {
    /// Error at the last sample (m).
    pub fn final_error_m(&self) -> f64 {
        self.error_m.last().copied().unwrap_or(0.0)
    }

    /// Largest error (m).
    pub fn max_error_m(&self) -> f64 {
        self.error_m.iter().copied().fold(0.0, f64::max)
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

/// The measured inputs of the paper's models at each sample.
///
/// The sensors wrap α and β to (−π, π]; a vehicle that spins passes ±π, and
/// interpolating across that jump would turn the velocity the wrong way
/// round. The slip angles are therefore unwrapped along the trace (each step
/// taken as the shortest turn), which leaves the models' sines and cosines
/// unchanged at the samples.
pub fn measured_inputs(samples: &[Sample]) -> Vec<InputSample> {
    let mut prev: Option<(f64, f64)> = None;
    samples
        .iter()
        .map(|s| {
            let (a, b) = match prev {
                None => (s.kin.alpha_rad, s.kin.beta_rad),
                Some((pa, pb)) => (
                    pa + wrap_angle(s.kin.alpha_rad - pa),
                    pb + wrap_angle(s.kin.beta_rad - pb),
                ),
            };
            prev = Some((a, b));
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
        })
        .collect()
}

fn start_pose(samples: &[Sample]) -> Pose {
    samples
        .first()
        .map(|s| Pose::new(s.kin.x_m, s.kin.y_m, s.kin.theta_rad))
        .unwrap_or_default()
}

fn model_path(
    geometry: &Geometry,
    mode: SlipMode,
    samples: &[Sample],
    inputs: &[InputSample],
) -> Result<ModelPath, (usize, KinematicsError)> {
    let poses = dead_reckon(geometry, mode, start_pose(samples), inputs)?;
    let error_m = poses
        .iter()
        .zip(samples)
        .map(|(p, s)| (p.x_m - s.kin.x_m).hypot(p.y_m - s.kin.y_m))
        .collect();
    Ok(ModelPath { poses, error_m })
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

fn mean(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> f64 {
    if samples.is_empty() {
        0.0
    } else {
        samples.iter().map(f).sum::<f64>() / samples.len() as f64
    }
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
    let inputs = measured_inputs(samples);
    let replay = model_path(geometry, SlipMode::WithSlip, samples, &inputs)?;
    let ideal = model_path(geometry, SlipMode::Ideal, samples, &inputs)?;
    let steady = steady_part(samples, steady_after_s);

    let fitted_a = fit_percentage(steady, |s| s.kin.alpha_rad);
    let fitted_b = fit_percentage(steady, |s| s.kin.beta_rad);
    let k = match (given_k_alpha.or(fitted_a), given_k_beta.or(fitted_b)) {
        (Some(k_alpha), Some(k_beta)) => Some(Percentages {
            k_alpha,
            k_beta,
            fitted: given_k_alpha.is_none() || given_k_beta.is_none(),
        }),
        _ => None,
    };
    let percentage = match k {
        Some(k) => {
            let pct: Vec<InputSample> = inputs
                .iter()
                .map(|s| {
                    let mut u = s.inputs;
                    u.alpha_rad = k.k_alpha * u.gamma_rad;
                    u.beta_rad = k.k_beta * u.gamma_rad;
                    InputSample {
                        t_s: s.t_s,
                        inputs: u,
                    }
                })
                .collect();
            Some(model_path(geometry, SlipMode::WithSlip, samples, &pct)?)
        }
        None => None,
    };

    let distance_m = samples
        .windows(2)
        .map(|w| (w[1].kin.x_m - w[0].kin.x_m).hypot(w[1].kin.y_m - w[0].kin.y_m))
        .sum();

    let g = mean(steady, |s| s.kin.gamma_rad);
    let a = mean(steady, |s| s.kin.alpha_rad);
    let b = mean(steady, |s| s.kin.beta_rad);
    let v = mean(steady, |s| s.kin.v_mps);
    let yaw = mean(steady, |s| s.kin.yaw_rate_radps);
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
    let steady = SteadyState {
        samples: steady.len(),
        v_mean_mps: v,
        gamma_mean_rad: g,
        alpha_mean_rad: a,
        beta_mean_rad: b,
        lat_accel_mean_mps2: mean(steady, |s| s.lat_accel_mps2),
        radius_ideal_m,
        radius_measured_m,
        per_measured,
        per_predicted: per_general(geometry, g, a, b)
            .ok()
            .filter(|_| radius_ideal_m.is_some()),
        per_percentage: k.and_then(|k| per_k(geometry.kind(), g, k.k_alpha, k.k_beta, ratio).ok()),
    };
    Ok(Analysis {
        replay,
        ideal,
        percentage,
        k,
        steady,
        distance_m,
    })
}
