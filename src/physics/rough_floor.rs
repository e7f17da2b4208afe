//! A seeded random rough floor: spatially correlated fields of friction and
//! normal-load ripple over the whole ground, as on a worn mine floor rather
//! than a few painted rectangles.
//!
//! **The field.** Each field is a sum of N random Fourier modes (the
//! randomisation method of Kraichnan 1970; Shinozuka & Deodatis, *Appl.
//! Mech. Rev.* 44, 1991):
//!
//! f(x) = √(2/N) Σₙ cos(kₙ·x + φₙ),  kₙ ~ N(0, I/ℓ²),  φₙ ~ U(0, 2π),
//!
//! with wave vectors drawn from the normalised spectrum
//! S(k) = (ℓ²/2π) exp(−ℓ²|k|²/2). Over the ensemble of seeds f has zero
//! mean, unit variance and the Gaussian covariance
//! E[f(x) f(x + r)] = E[cos(k·r)] = exp(−|r|²/(2ℓ²)), so ℓ, the
//! **correlation length**, is the distance at which the correlation has
//! fallen to e^{−1/2} = 0.61; for large N the values are Gaussian (central
//! limit). One realisation is smooth on scales below ℓ and decorrelates
//! over a few ℓ. The friction and load fields share the wave vectors but
//! have independent phases, so they are uncorrelated (E[cos(a+φ)cos(a+ψ)] = 0
//! for independent φ, ψ), and each costs one `sin_cos` per mode per wheel.
//!
//! **Use.** μ = μ_surface·(1 + s_μ f_μ(x)), held above 0.1 μ_surface;
//! F_z = F_z,quasi-static·(1 + s_z f_z(x)), never negative. The same seed
//! gives the same floor bit for bit.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// The rough floor, checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoughFloorSpec {
    /// Seed of the random modes.
    pub seed: u64,
    /// Correlation length ℓ (m), > 0.
    pub correlation_length_m: f64,
    /// Relative standard deviation s_μ of μ (0: none).
    pub mu_relative_std: f64,
    /// Relative standard deviation s_z of the normal load (0: none).
    pub load_relative_std: f64,
    /// Number of Fourier modes N.
    pub modes: usize,
}

#[derive(Debug, Clone, Copy)]
struct Mode {
    kx: f64,
    ky: f64,
    /// cos and sin of the friction field's phase, premultiplied by √(2/N)·s_μ.
    mu_c: f64,
    mu_s: f64,
    /// The same for the load field, by √(2/N)·s_z.
    z_c: f64,
    z_s: f64,
}

/// The rough floor's two fields, ready to evaluate.
#[derive(Debug, Clone)]
pub struct RoughFloor {
    modes: Vec<Mode>,
}

/// Standard normal deviate by Box–Muller.
fn normal(rng: &mut StdRng) -> f64 {
    let u: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let v: f64 = rng.random::<f64>();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

impl RoughFloor {
    /// Draws the modes from `spec.seed`.
    pub fn new(spec: &RoughFloorSpec) -> Self {
        let mut rng = StdRng::seed_from_u64(spec.seed);
        let n = spec.modes.max(1);
        let amp = (2.0 / n as f64).sqrt();
        let modes = (0..n)
            .map(|_| {
                let kx = normal(&mut rng) / spec.correlation_length_m;
                let ky = normal(&mut rng) / spec.correlation_length_m;
                let (ps, pc) = (std::f64::consts::TAU * rng.random::<f64>()).sin_cos();
                let (qs, qc) = (std::f64::consts::TAU * rng.random::<f64>()).sin_cos();
                Mode {
                    kx,
                    ky,
                    mu_c: amp * spec.mu_relative_std * pc,
                    mu_s: amp * spec.mu_relative_std * ps,
                    z_c: amp * spec.load_relative_std * qc,
                    z_s: amp * spec.load_relative_std * qs,
                }
            })
            .collect();
        Self { modes }
    }

    /// (s_μ f_μ, s_z f_z) at world point (x, y) in m: the relative
    /// deviations of μ and of the normal load there.
    #[inline]
    pub fn deviations(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let (mut dmu, mut dz) = (0.0, 0.0);
        for m in &self.modes {
            // cos(k·x + φ) = cos(k·x) cos φ − sin(k·x) sin φ
            let (s, c) = (m.kx * x_m + m.ky * y_m).sin_cos();
            dmu += c * m.mu_c - s * m.mu_s;
            dz += c * m.z_c - s * m.z_s;
        }
        (dmu, dz)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(seed: u64) -> RoughFloorSpec {
        RoughFloorSpec {
            seed,
            correlation_length_m: 2.0,
            mu_relative_std: 1.0,
            load_relative_std: 1.0,
            modes: 32,
        }
    }

    /// Over 4000 seeds at fixed points, the field has the spectrum's
    /// statistics: variance 1, correlation exp(−r²/2ℓ²) at r = 0.5ℓ, ℓ, 2ℓ
    /// (0.882, 0.607, 0.135), and none between the two fields. For jointly
    /// (near-)Gaussian unit fields of correlation ρ, the product of two values
    /// has variance 1 + ρ² ≤ 2, so each mean over 4000 seeds has a standard
    /// error ≤ √(2/4000) = 0.022; the bound is 4 standard errors, 0.09.
    #[test]
    fn ensemble_has_the_gaussian_covariance() {
        let l = 2.0;
        let seeds = 4000;
        let floors: Vec<RoughFloor> = (0..seeds).map(|s| RoughFloor::new(&spec(s))).collect();
        let mean =
            |f: &dyn Fn(&RoughFloor) -> f64| floors.iter().map(f).sum::<f64>() / seeds as f64;
        let var = mean(&|fl| fl.deviations(3.0, -1.0).0.powi(2));
        assert!((var - 1.0).abs() < 0.09, "variance {var}");
        for r in [0.5 * l, l, 2.0 * l] {
            let c = mean(&|fl| {
                let (a, _) = fl.deviations(0.0, 0.0);
                let (b, _) = fl.deviations(r, 0.0);
                a * b
            });
            let theory = (-r * r / (2.0 * l * l)).exp();
            assert!((c - theory).abs() < 0.09, "r = {r}: {c} vs {theory}");
        }
        let cross = mean(&|fl| {
            let (a, b) = fl.deviations(1.0, 2.0);
            a * b
        });
        assert!(cross.abs() < 0.09, "cross-correlation {cross}");
    }

    /// Same seed, same floor bit for bit; another seed, another floor.
    #[test]
    fn seeded() {
        let (a, b, c) = (
            RoughFloor::new(&spec(7)),
            RoughFloor::new(&spec(7)),
            RoughFloor::new(&spec(8)),
        );
        for i in 0..50 {
            let (x, y) = (i as f64 * 0.37, -(i as f64) * 0.11);
            assert_eq!(a.deviations(x, y), b.deviations(x, y));
            assert_ne!(a.deviations(x, y), c.deviations(x, y));
        }
    }
}
