//! The smoothing differentiator: local polynomial regression, the
//! Savitzky–Golay filter generalised to uneven sampling (Savitzky & Golay,
//! Anal. Chem. 36, 1964; Fan & Gijbels, *Local Polynomial Modelling*, 1996).
//!
//! At each sample time t_c a polynomial p(u) = Σ c_j u^j in u = (t − t_c)/h
//! of degree q is fitted by least squares to the samples with |t − t_c| ≤ h
//! (h half the window); c₀ is the smoothed value and c₁/h the derivative.
//! For evenly spaced samples this is exactly the Savitzky–Golay filter. It
//! is exact for polynomials of degree ≤ q. With q = 1 or 2 (the same slope
//! on a symmetric window) the slope is biased by x‴ h²/10: on a circle at
//! yaw rate ω the speed reads low by (ω h)²/10, which turns the front-axle
//! velocity ω L ⊥ + v_r and so biases β (0.07° in the §5.2 turn with
//! h = 0.5 s); q = 3 or 4 removes that term. White position noise σ at rate
//! f_s leaves a slope noise of about σ √(3 / (f_s h³)) for q ≤ 2 and about
//! 2.5 times that for q = 3 — a wider window trades noise for bias. Near the
//! ends of a log the window is one-sided, with the same degree.
//!
//! Why this and not a smoothing spline: the window is a time in seconds
//! that the user can reason about, it streams (a sample needs only the rows
//! within h of it), and uneven timestamps — which the logs have — need no
//! resampling.

use std::collections::VecDeque;

/// One channel's value and slope at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Fit {
    /// Smoothed value.
    pub value: f64,
    /// Derivative (per second).
    pub slope: f64,
}

/// Fits `channels` values of the points `(t, values)` around `t_c` with a
/// polynomial of degree `order` in (t − t_c)/`half_s`. Fewer points than
/// order + 1 lower the degree.
pub fn local_fit<const N: usize>(
    points: impl Iterator<Item = (f64, [f64; N])> + Clone,
    t_c: f64,
    half_s: f64,
    order: usize,
) -> [Fit; N] {
    let n_pts = points.clone().count();
    let q = order.min(n_pts.saturating_sub(1));
    let m = q + 1;
    let mut a = [[0.0f64; 5]; 5];
    let mut b = [[0.0f64; N]; 5];
    for (t, v) in points {
        let u = (t - t_c) / half_s;
        let mut pw = [1.0f64; 9];
        for k in 1..9 {
            pw[k] = pw[k - 1] * u;
        }
        for j in 0..m {
            for k in 0..m {
                a[j][k] += pw[j + k];
            }
            for (c, x) in v.iter().enumerate() {
                b[j][c] += x * pw[j];
            }
        }
    }
    // Gaussian elimination with partial pivoting on the (q+1)² normal equations.
    for col in 0..m {
        let piv = (col..m)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap_or(col);
        a.swap(col, piv);
        b.swap(col, piv);
        let d = a[col][col];
        if d.abs() < 1e-300 {
            continue;
        }
        for r in 0..m {
            if r != col {
                let f = a[r][col] / d;
                if f != 0.0 {
                    let (pa, pb) = (a[col], b[col]);
                    for (x, p) in a[r][col..m].iter_mut().zip(&pa[col..m]) {
                        *x -= f * p;
                    }
                    for (x, p) in b[r].iter_mut().zip(&pb) {
                        *x -= f * p;
                    }
                }
            }
        }
    }
    let mut out = [Fit::default(); N];
    for (c, o) in out.iter_mut().enumerate() {
        let coef = |j: usize| {
            if j < m && a[j][j].abs() > 1e-300 {
                b[j][c] / a[j][j]
            } else {
                0.0
            }
        };
        o.value = coef(0);
        o.slope = coef(1) / half_s;
    }
    out
}

/// A streaming local-polynomial smoother of `N` channels: push rows in time
/// order, and each row comes out with its fits once the window ahead of it
/// is full (or at [`Smoother::finish`]). It holds only the rows within one
/// window.
#[derive(Debug, Clone)]
pub struct Smoother<T: Copy, const N: usize> {
    half_s: f64,
    order: usize,
    rows: VecDeque<(f64, [f64; N], T)>,
    next: usize,
}

impl<T: Copy, const N: usize> Smoother<T, N> {
    /// A smoother with window `window_s` (s) and polynomial degree `order`.
    pub fn new(window_s: f64, order: usize) -> Self {
        Self {
            half_s: window_s / 2.0,
            order,
            rows: VecDeque::new(),
            next: 0,
        }
    }

    fn emit(&self, i: usize) -> (f64, [Fit; N], T) {
        let (t_c, _, tag) = self.rows[i];
        let h = self.half_s;
        let pts = self
            .rows
            .iter()
            .filter(move |r| (r.0 - t_c).abs() <= h)
            .map(|r| (r.0, r.1));
        (t_c, local_fit(pts, t_c, h, self.order), tag)
    }

    /// Adds a row; calls `out` with every row whose window is now complete.
    pub fn push(
        &mut self,
        t: f64,
        values: [f64; N],
        tag: T,
        mut out: impl FnMut(f64, [Fit; N], T),
    ) {
        self.rows.push_back((t, values, tag));
        while self.next < self.rows.len() && t - self.rows[self.next].0 >= self.half_s {
            let (tc, f, g) = self.emit(self.next);
            out(tc, f, g);
            self.next += 1;
            if let Some(&(tn, _, _)) = self.rows.get(self.next) {
                while self.rows.front().is_some_and(|r| r.0 < tn - self.half_s) {
                    self.rows.pop_front();
                    self.next -= 1;
                }
            }
        }
    }

    /// Emits the rows left at the end of the log (one-sided windows).
    pub fn finish(mut self, mut out: impl FnMut(f64, [Fit; N], T)) {
        while self.next < self.rows.len() {
            let (tc, f, g) = self.emit(self.next);
            out(tc, f, g);
            self.next += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_on_a_quadratic_with_uneven_times() {
        let f = |t: f64| 3.0 - 2.0 * t + 0.5 * t * t;
        let mut s = Smoother::<usize, 1>::new(0.6, 2);
        let mut got = Vec::new();
        let mut t = 0.0;
        for i in 0..200 {
            s.push(t, [f(t)], i, |tc, fit, _| got.push((tc, fit[0])));
            t += 0.03 + 0.01 * ((i * 7) % 3) as f64;
        }
        s.finish(|tc, fit, _| got.push((tc, fit[0])));
        assert_eq!(got.len(), 200);
        for (tc, fit) in got {
            // Exact up to rounding: a degree-2 fit of a quadratic.
            assert!((fit.value - f(tc)).abs() < 1e-9, "{tc}");
            assert!((fit.slope - (-2.0 + tc)).abs() < 1e-8, "{tc}");
        }
    }
}
