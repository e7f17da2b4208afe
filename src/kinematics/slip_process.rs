//! The paper's random-walk slip percentages (§5.2, Fig. 8).
//!
//! The paper parameterises α and β "by a random process consisting of a
//! sequence of discrete values of fixed length (random walk or Brownian
//! motion)" and shows 360 values. It does not give the step, the start or the
//! bounds; cosim's choices are in [`RandomWalk::paper_fig8`] and are reported
//! in validation/paper.md.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// A bounded random walk with a fixed step: k_{n+1} = clamp(k_n ± step, min, max),
/// each sign with probability ½.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomWalk {
    /// k₀, the first value (fraction of γ).
    pub start: f64,
    /// Fixed step length (fraction of γ).
    pub step: f64,
    /// Lower bound (fraction of γ).
    pub min: f64,
    /// Upper bound (fraction of γ).
    pub max: f64,
}

impl RandomWalk {
    /// The walks cosim uses for Fig. 7–9 and 12–13: k_α from 0.6619 and k_β
    /// from 0.1662 (the LHD values of Scheding et al. 1999), steps of 0.02,
    /// kept within the paper's studied range [0, 0.7].
    pub fn paper_fig8() -> (Self, Self) {
        let walk = |start| Self {
            start,
            step: 0.02,
            min: 0.0,
            max: 0.7,
        };
        (walk(0.6619), walk(0.1662))
    }

    /// `n` values of the walk, reproducible from `seed`.
    pub fn sample(&self, n: usize, seed: u64) -> Vec<f64> {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut k = self.start;
        (0..n)
            .map(|_| {
                let here = k;
                let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
                k = (k + sign * self.step).clamp(self.min, self.max);
                here
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walk_is_reproducible_bounded_and_has_fixed_steps() {
        let (a, _) = RandomWalk::paper_fig8();
        let s1 = a.sample(360, 7);
        assert_eq!(s1, a.sample(360, 7));
        assert_ne!(s1, a.sample(360, 8));
        for w in s1.windows(2) {
            let d = (w[1] - w[0]).abs();
            // Either a full step (up to the rounding of w[1] = w[0] ± step,
            // measured 1.7e-17; bound 2e-16) or a step cut short by a bound.
            assert!(
                (d - a.step).abs() < 2e-16 || w[1] == a.min || w[1] == a.max,
                "{d}"
            );
        }
        assert!(s1.iter().all(|k| (a.min..=a.max).contains(k)));
    }

    /// An unbounded symmetric walk of n fixed steps has variance n·step²; over
    /// 4000 walks of 100 steps the sample variance of the end point lies
    /// within ±10 % of that (the standard error of a variance estimate from
    /// 4000 samples is √(2/4000) ≈ 2.2 %). A statistical bound, 4.5 standard
    /// errors, not a measured one: these seeds give 0.085 %, but another
    /// random-number stream may fairly give several percent.
    #[test]
    fn unbounded_walk_has_diffusive_variance() {
        let w = RandomWalk {
            start: 0.0,
            step: 0.1,
            min: -1e9,
            max: 1e9,
        };
        let ends: Vec<f64> = (0..4000)
            .map(|s| *w.sample(101, s).last().unwrap())
            .collect();
        let mean = ends.iter().sum::<f64>() / ends.len() as f64;
        let var = ends.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (ends.len() - 1) as f64;
        let expected = 100.0 * 0.01;
        assert!((var - expected).abs() < 0.1 * expected, "{var}");
    }
}
