//! Statistics over the steady part of a run: means, the least-squares slip
//! percentages and the PERs.

use crate::kinematics::{ideal_radius, per_general, per_k, Geometry};
use crate::trace::Sample;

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

/// Running sums of the steady part's means.
#[derive(Debug, Clone, Copy, Default)]
struct MeanSums {
    gamma_rad: f64,
    alpha_rad: f64,
    beta_rad: f64,
    v_mps: f64,
    yaw_rate_radps: f64,
    lat_accel_mps2: f64,
}

/// Running sums of the least-squares fit through the origin, k = Σ slip·γ / Σ γ².
#[derive(Debug, Clone, Copy, Default)]
struct FitSums {
    alpha_gamma: f64,
    beta_gamma: f64,
    gamma_sq: f64,
}

/// Running sums over the steady part (t ≥ `steady_after_s`).
#[derive(Debug, Clone, Default)]
pub struct SteadyAccumulator {
    steady_after_s: f64,
    n: usize,
    sum: MeanSums,
    fit: FitSums,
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
        let m = &mut self.sum;
        m.gamma_rad += k.gamma_rad;
        m.alpha_rad += k.alpha_rad;
        m.beta_rad += k.beta_rad;
        m.v_mps += k.v_mps;
        m.yaw_rate_radps += k.yaw_rate_radps;
        m.lat_accel_mps2 += s.lat_accel_mps2;
        let g = k.gamma_rad;
        self.fit.alpha_gamma += k.alpha_rad * g;
        self.fit.beta_gamma += k.beta_rad * g;
        self.fit.gamma_sq += g * g;
    }

    /// The percentages: given ones where the scenario gives them, else the
    /// least-squares fit through the origin; `None` if Σ γ² vanishes (no steering).
    pub fn percentages(
        &self,
        given_k_alpha: Option<f64>,
        given_k_beta: Option<f64>,
    ) -> Option<Percentages> {
        let den = self.fit.gamma_sq;
        let fitted = |num: f64| (den > 1e-12 * self.n as f64).then(|| num / den);
        match (
            given_k_alpha.or_else(|| fitted(self.fit.alpha_gamma)),
            given_k_beta.or_else(|| fitted(self.fit.beta_gamma)),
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
        let n = self.n.max(1) as f64;
        let m = &self.sum;
        let (g, a, b) = (m.gamma_rad / n, m.alpha_rad / n, m.beta_rad / n);
        let (v, yaw) = (m.v_mps / n, m.yaw_rate_radps / n);
        let radius_ideal_m = ideal_radius(geometry, g).ok().filter(|r| r.is_finite());
        let radius_measured_m = (yaw.abs() > 1e-9).then(|| v / yaw);
        let per_measured = match (radius_ideal_m, radius_measured_m) {
            (Some(ri), Some(rm)) => Some(1.0 - rm / ri),
            _ => None,
        };
        SteadyState {
            samples: self.n,
            v_mean_mps: v,
            gamma_mean_rad: g,
            alpha_mean_rad: a,
            beta_mean_rad: b,
            lat_accel_mean_mps2: m.lat_accel_mps2 / n,
            radius_ideal_m,
            radius_measured_m,
            per_measured,
            per_predicted: per_general(geometry, g, a, b)
                .ok()
                .filter(|_| radius_ideal_m.is_some()),
            per_percentage: k.and_then(|k| {
                per_k(
                    geometry.kind(),
                    g,
                    k.k_alpha,
                    k.k_beta,
                    geometry.length_ratio(),
                )
                .ok()
            }),
        }
    }
}
