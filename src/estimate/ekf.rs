//! The extended Kalman filter: state x = (x_r, y_r, θ, α, β), the paper's
//! kinematic model as its process model, pose fixes (and a gyro) as its
//! measurements.
//!
//! **Process model.** Between samples k−1 and k (h = t_k − t_{k−1}) the pose
//! follows eq. (1)/(3)/(5) ([`slip_rates`]) of the filter's model geometry,
//! driven by the *measured* inputs u = (V, γ, γ̇): V and γ the mean of the
//! two readings (a first-order hold), γ̇ = (γ_k − γ_{k−1})/h. α and β are
//! random walks, α̇ = w_α, β̇ = w_β. One classical Runge–Kutta step of
//! length h gives x_k = Φ(x_{k−1}, u); its Jacobians are taken to first
//! order, F = I + h ∂f/∂x and G = h ∂f/∂u, with ∂f by central finite
//! differences (steps 1e-7 in each state and input, well inside the
//! model's smooth range; the model is three-geometry generic so analytic
//! forms would be written three times).
//!
//! P⁻ = F P Fᵀ + G Σ_u Gᵀ + diag(q_p², q_p², q_θ², q_s², q_s²)·h, with
//! Σ_u = diag(σ_V²/2, σ_γ²/2, 2σ_γ²/h²): the sensors' white noise
//! (quantisation adds step²/12), halved for the two-reading mean; q_s
//! (`slip_walk`) is the tuning: how fast the filter lets slip move.
//!
//! **Measurements.** A pose fix z = (x, y, θ) + v, R = diag(σ_xy², σ_xy²,
//! σ_θ²), H = [I₃ 0]; the heading innovation is wrapped to (−π, π]. A gyro
//! z = θ̇ + v with h(x) = the θ̇ of the process model at u_k, R = σ_ω² plus
//! the input noise through ∂h/∂u. Updates in Joseph form.
//!
//! **Consistency.** NEES = eᵀ P⁻¹ e with e = x̂ − x_true after each sample
//! (χ²₅: mean 5 for a consistent filter), NIS = νᵀ S⁻¹ ν at each fix (χ²₃:
//! mean 3). The filter is declared diverged — it stops and says when —
//! when its state or P is not finite, the model is singular, or a NEES
//! exceeds [`NEES_DIVERGED`].
//!
//! **Reported percentages.** k̂_α = Σ α̂ γ_read / Σ γ_read² over the steady
//! part, likewise k̂_β: the least-squares fit through the origin of the
//! emergent k (`analysis`), but of the estimated slip against the *read*
//! steering angle — what an experimenter with these sensors would report.

use nalgebra::{SMatrix, SVector};

use super::sensors::{Readings, Sensors};
use super::EstimatorSpec;
use crate::kinematics::{slip_rates, wrap_angle, Pose, SlipInputs};
use crate::trace::Sample;

type V5 = SVector<f64, 5>;
type M5 = SMatrix<f64, 5, 5>;

/// A NEES above this (an error of 1000 of the filter's own σ) means the
/// filter has lost track: it stops and the summary says when. A merely
/// inconsistent filter (a biased sensor) stays far below it.
pub const NEES_DIVERGED: f64 = 1.0e6;

/// Finite-difference step of the Jacobians (state and input units).
const FD_STEP: f64 = 1e-7;

/// The filter's estimate after one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Time (s).
    pub t_s: f64,
    /// (x m, y m, θ rad, α rad, β rad).
    pub state: [f64; 5],
    /// 1σ of each state (same units).
    pub sigma: [f64; 5],
    /// NEES against the trace's truth.
    pub nees: f64,
}

/// The estimator's summary over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EstimateSummary {
    /// k̂_α (fraction of the read γ), over the steady part.
    pub k_alpha: Option<f64>,
    /// k̂_β.
    pub k_beta: Option<f64>,
    /// Mean filter 1σ of α̂ over |mean γ_read|: the filter's own σ of k̂_α.
    pub k_alpha_sigma: Option<f64>,
    /// Likewise for k̂_β.
    pub k_beta_sigma: Option<f64>,
    /// Mean α̂ over the steady part (deg).
    pub alpha_mean_deg: Option<f64>,
    /// Mean β̂ (deg).
    pub beta_mean_deg: Option<f64>,
    /// Mean NEES over the steady part (5 if consistent).
    pub nees_mean: Option<f64>,
    /// Mean NIS over the fixes of the steady part (3 if consistent).
    pub nis_mean: Option<f64>,
    /// Time of divergence (s), if the filter diverged.
    pub diverged_at_s: Option<f64>,
}

#[derive(Debug, Clone, Copy, Default)]
struct Sums {
    n: f64,
    alpha: f64,
    beta: f64,
    alpha_gamma: f64,
    beta_gamma: f64,
    gamma: f64,
    gamma_sq: f64,
    sigma_alpha: f64,
    sigma_beta: f64,
    nees: f64,
    nis: f64,
    fixes: f64,
}

/// The sensors and the filter of one run, fed sample by sample.
#[derive(Debug, Clone)]
pub struct Estimator {
    spec: EstimatorSpec,
    sensors: Sensors,
    x: V5,
    p: M5,
    last: Option<Readings>,
    diverged_at_s: Option<f64>,
    sums: Sums,
}

fn var(sigma: f64, step: f64) -> f64 {
    sigma * sigma + step * step / 12.0
}

impl Estimator {
    /// An estimator for a trace sampled every `sample_interval_s` (s).
    pub fn new(spec: &EstimatorSpec, sample_interval_s: f64) -> Self {
        Self {
            spec: *spec,
            sensors: Sensors::new(spec, sample_interval_s),
            x: V5::zeros(),
            p: M5::zeros(),
            last: None,
            diverged_at_s: None,
            sums: Sums::default(),
        }
    }

    /// The time derivative of the state at `x` with inputs (V, γ, γ̇).
    fn rates(&self, x: &V5, u: [f64; 3]) -> Option<V5> {
        let pose = Pose::new(x[0], x[1], x[2]);
        let inputs = SlipInputs {
            v_mps: u[0],
            gamma_rad: u[1],
            gamma_rate_radps: u[2],
            alpha_rad: x[3],
            beta_rad: x[4],
        };
        let r = slip_rates(&self.spec.model_geometry, &pose, &inputs).ok()?;
        Some(V5::new(r.x_mps, r.y_mps, r.theta_radps, 0.0, 0.0))
    }

    /// One Runge–Kutta step of length `h` (s).
    fn phi(&self, x: &V5, u: [f64; 3], h: f64) -> Option<V5> {
        let k1 = self.rates(x, u)?;
        let k2 = self.rates(&(x + k1 * (h / 2.0)), u)?;
        let k3 = self.rates(&(x + k2 * (h / 2.0)), u)?;
        let k4 = self.rates(&(x + k3 * h), u)?;
        Some(x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0))
    }

    fn init(&mut self, r: &Readings, fix: [f64; 3]) {
        let f = &self.spec.pose_fix;
        self.x = V5::new(fix[0], fix[1], fix[2], 0.0, 0.0);
        let slip0 = 5f64.to_radians().powi(2);
        self.p = M5::from_diagonal(&V5::new(
            f.sigma_xy_m.powi(2),
            f.sigma_xy_m.powi(2),
            f.sigma_theta_rad.powi(2),
            slip0,
            slip0,
        ));
        self.last = Some(*r);
    }

    fn predict(&mut self, prev: &Readings, r: &Readings) -> Option<()> {
        let h = r.t_s - prev.t_s;
        if h <= 0.0 {
            return Some(());
        }
        let u = [
            0.5 * (prev.v_mps + r.v_mps),
            0.5 * (prev.gamma_rad + r.gamma_rad),
            (r.gamma_rad - prev.gamma_rad) / h,
        ];
        let x1 = self.phi(&self.x, u, h)?;
        // F = I + h ∂f/∂x and G = h ∂f/∂u at the start of the step: the
        // RK4 step's own Jacobians differ by O(h²), far below the noise the
        // covariance carries, at a quarter of the model evaluations.
        let mut f = M5::identity();
        for j in 0..5 {
            let mut a = self.x;
            let mut b = self.x;
            a[j] += FD_STEP;
            b[j] -= FD_STEP;
            let col = (self.rates(&a, u)? - self.rates(&b, u)?) * (h / (2.0 * FD_STEP));
            f += col * V5::ith(j, 1.0).transpose();
        }
        let o = &self.spec.odometry;
        let st = &self.spec.steering;
        let sig_u = [
            var(o.sigma_mps, o.resolution_mps) / 2.0,
            var(st.sigma_rad, st.resolution_rad) / 2.0,
            2.0 * var(st.sigma_rad, st.resolution_rad) / (h * h),
        ];
        let mut q = M5::zeros();
        for (i, s2) in sig_u.iter().enumerate() {
            let mut a = u;
            let mut b = u;
            a[i] += FD_STEP;
            b[i] -= FD_STEP;
            let g = (self.rates(&self.x, a)? - self.rates(&self.x, b)?) * (h / (2.0 * FD_STEP));
            q += g * g.transpose() * *s2;
        }
        let t = &self.spec.tuning;
        q += M5::from_diagonal(&V5::new(
            t.position_walk_mps.powi(2),
            t.position_walk_mps.powi(2),
            t.heading_walk_radps.powi(2),
            t.slip_walk_radps.powi(2),
            t.slip_walk_radps.powi(2),
        )) * h;
        self.x = x1;
        self.p = f * self.p * f.transpose() + q;
        Some(())
    }

    /// A linear or linearised update with innovation `nu`, Jacobian `hm`
    /// and noise `rm`; returns the NIS.
    fn update<const M: usize>(
        &mut self,
        nu: SVector<f64, M>,
        hm: SMatrix<f64, M, 5>,
        rm: SMatrix<f64, M, M>,
    ) -> Option<f64> {
        let s = hm * self.p * hm.transpose() + rm;
        let s_inv = s.try_inverse()?;
        let k = self.p * hm.transpose() * s_inv;
        self.x += k * nu;
        let ikh = M5::identity() - k * hm;
        self.p = ikh * self.p * ikh.transpose() + k * rm * k.transpose();
        self.p = (self.p + self.p.transpose()) * 0.5;
        Some((nu.transpose() * s_inv * nu)[0])
    }

    fn measure(&mut self, r: &Readings, prev: &Readings) -> Option<Option<f64>> {
        let mut nis = None;
        if let Some(z) = r.fix {
            let f = &self.spec.pose_fix;
            let nu = SVector::<f64, 3>::new(
                z[0] - self.x[0],
                z[1] - self.x[1],
                wrap_angle(z[2] - self.x[2]),
            );
            let mut hm = SMatrix::<f64, 3, 5>::zeros();
            hm[(0, 0)] = 1.0;
            hm[(1, 1)] = 1.0;
            hm[(2, 2)] = 1.0;
            let rm = SMatrix::<f64, 3, 3>::from_diagonal(&SVector::<f64, 3>::new(
                f.sigma_xy_m.powi(2),
                f.sigma_xy_m.powi(2),
                f.sigma_theta_rad.powi(2),
            ));
            nis = Some(self.update(nu, hm, rm)?);
        }
        if let (Some(w), Some(g)) = (r.yaw_rate_radps, self.spec.gyro) {
            let h = (r.t_s - prev.t_s).max(1e-9);
            let u = [r.v_mps, r.gamma_rad, (r.gamma_rad - prev.gamma_rad) / h];
            let pred = self.rates(&self.x, u)?[2];
            let mut hm = SMatrix::<f64, 1, 5>::zeros();
            for j in 0..5 {
                let mut a = self.x;
                let mut b = self.x;
                a[j] += FD_STEP;
                b[j] -= FD_STEP;
                hm[(0, j)] = (self.rates(&a, u)?[2] - self.rates(&b, u)?[2]) / (2.0 * FD_STEP);
            }
            let o = &self.spec.odometry;
            let st = &self.spec.steering;
            let sig_u = [
                var(o.sigma_mps, o.resolution_mps),
                var(st.sigma_rad, st.resolution_rad),
                2.0 * var(st.sigma_rad, st.resolution_rad) / (h * h),
            ];
            let mut rv = g.sigma_radps.powi(2);
            for (i, s2) in sig_u.iter().enumerate() {
                let mut a = u;
                let mut b = u;
                a[i] += FD_STEP;
                b[i] -= FD_STEP;
                let d = (self.rates(&self.x, a)?[2] - self.rates(&self.x, b)?[2]) / (2.0 * FD_STEP);
                rv += d * d * s2;
            }
            let nu = SVector::<f64, 1>::new(w - pred);
            self.update(nu, hm, SMatrix::<f64, 1, 1>::new(rv))?;
        }
        Some(nis)
    }

    /// Feeds sample `s`: reads the sensors, predicts and updates. `None`
    /// before the first pose fix and after divergence.
    pub fn push(&mut self, s: &Sample) -> Option<Estimate> {
        let r = self.sensors.read(s);
        if self.diverged_at_s.is_some() {
            return None;
        }
        let Some(prev) = self.last else {
            if let Some(fix) = r.fix {
                self.init(&r, fix);
                return self.score(s, &r, None);
            }
            return None;
        };
        let step = self
            .predict(&prev, &r)
            .and_then(|()| self.measure(&r, &prev));
        self.last = Some(r);
        match step {
            Some(nis) => self.score(s, &r, nis),
            None => {
                self.diverged_at_s = Some(s.t_s);
                None
            }
        }
    }

    fn score(&mut self, s: &Sample, r: &Readings, nis: Option<f64>) -> Option<Estimate> {
        let k = &s.kin;
        let e = V5::new(
            self.x[0] - k.x_m,
            self.x[1] - k.y_m,
            wrap_angle(self.x[2] - k.theta_rad),
            wrap_angle(self.x[3] - k.alpha_rad),
            wrap_angle(self.x[4] - k.beta_rad),
        );
        let nees = self
            .p
            .try_inverse()
            .map(|pi| (e.transpose() * pi * e)[0])
            .unwrap_or(f64::INFINITY);
        let finite = self.x.iter().chain(self.p.iter()).all(|v| v.is_finite());
        if !finite || !nees.is_finite() || nees > NEES_DIVERGED {
            self.diverged_at_s = Some(s.t_s);
            return None;
        }
        self.x[2] = wrap_angle(self.x[2]);
        let sigma: [f64; 5] = std::array::from_fn(|i| self.p[(i, i)].max(0.0).sqrt());
        if s.t_s >= self.spec.steady_after_s {
            let m = &mut self.sums;
            let g = r.gamma_rad;
            m.n += 1.0;
            m.alpha += self.x[3];
            m.beta += self.x[4];
            m.alpha_gamma += self.x[3] * g;
            m.beta_gamma += self.x[4] * g;
            m.gamma += g;
            m.gamma_sq += g * g;
            m.sigma_alpha += sigma[3];
            m.sigma_beta += sigma[4];
            m.nees += nees;
            if let Some(v) = nis {
                m.nis += v;
                m.fixes += 1.0;
            }
        }
        Some(Estimate {
            t_s: s.t_s,
            state: [self.x[0], self.x[1], self.x[2], self.x[3], self.x[4]],
            sigma,
            nees,
        })
    }

    /// The summary over the run so far.
    pub fn summary(&self) -> EstimateSummary {
        if let Some(t) = self.diverged_at_s {
            return EstimateSummary {
                diverged_at_s: Some(t),
                ..Default::default()
            };
        }
        let m = &self.sums;
        let mean = |x: f64| (m.n > 0.0).then(|| x / m.n);
        let k = |x: f64| (m.gamma_sq > 0.0).then(|| x / m.gamma_sq);
        let gamma_mean = mean(m.gamma).filter(|g| g.abs() > 0.0);
        EstimateSummary {
            k_alpha: k(m.alpha_gamma),
            k_beta: k(m.beta_gamma),
            k_alpha_sigma: gamma_mean.and_then(|g| mean(m.sigma_alpha).map(|s| s / g.abs())),
            k_beta_sigma: gamma_mean.and_then(|g| mean(m.sigma_beta).map(|s| s / g.abs())),
            alpha_mean_deg: mean(m.alpha).map(f64::to_degrees),
            beta_mean_deg: mean(m.beta).map(f64::to_degrees),
            nees_mean: mean(m.nees),
            nis_mean: (m.fixes > 0.0).then(|| m.nis / m.fixes),
            diverged_at_s: None,
        }
    }
}
