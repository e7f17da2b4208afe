//! The extended Kalman filter: state x = (x_r, y_r, θ, α, β), the paper's
//! kinematic model as its process model, pose fixes (and a gyro) as its
//! measurements.
//!
//! **Epochs.** The sensors read every trace sample; the filter works at
//! epochs: every pose fix, and otherwise at most [`PREDICT_INTERVAL_S`]
//! (20 ms) after the last epoch (every sample if the trace is sparser).
//! Its cost and its estimate therefore do not follow the trace rate: with
//! a 50 Hz trace every sample is an epoch, with a 1 ms trace every 20th.
//! Between epochs it reports the last epoch's estimate, and NEES and the
//! summary are taken at epochs only.
//!
//! **Process model.** Between epochs e−1 and e (h = t_e − t_{e−1}, N
//! readings r₁ … r_N after r₀ = the reading of epoch e−1) the pose follows
//! eq. (1)/(3)/(5) ([`slip_rates`]) of the filter's model geometry, driven
//! by the *measured* inputs u = (V, γ, γ̇): V and γ the trapezoid mean of
//! r₀ … r_N (weights ½, 1, …, 1, ½ over N; for N = 1 the two-reading mean,
//! a first-order hold), γ̇ = (γ_N − γ₀)/h. α and β are random walks,
//! α̇ = w_α, β̇ = w_β. One classical Runge–Kutta step of length h gives
//! x_e = Φ(x_{e−1}, u); its Jacobians are taken to first order,
//! F = I + h ∂f/∂x and G = h ∂f/∂u, with ∂f by central finite differences
//! (steps 1e-7 in each state and input, well inside the model's smooth
//! range; the model is three-geometry generic so analytic forms would be
//! written three times).
//!
//! P⁻ = F P Fᵀ + G Σ_u Gᵀ + diag(q_p², q_p², q_θ², q_s², q_s²)·h, with
//! Σ_u = diag(σ_V²/N, σ_γ²/N, 0): the sensors' white noise (quantisation
//! adds step²/12). σ²/N, not the σ²(N − ½)/N² of one epoch's mean, because
//! neighbouring epochs share their end reading and summed over epochs each
//! reading weighs 1/N. The γ̇ noise (n_N − n₀)/h telescopes over epochs —
//! it moves θ by a bounded ∂θ/∂γ·n, it does not walk — so it is left out;
//! taken as white it added a heading walk of 0.5°/√s on the loader, ten
//! times what the fixes remove, and made the filter conservative (NEES 2).
//!
//! **Tuning rule.** q_s, the only real tuning, is the diffusion rate of the
//! true slip: q_s² = E[(α(t + τ) − α(t))²]/τ at τ ≈ 0.5–1 s, the time the
//! fixes need to resolve a slip change. On the loader of `mine_turn.ron`
//! that is 0.06 °/√s for α and 0.045 for β (patch edges step the slip by
//! 0.2°, it is constant in between), so the default is 0.07 °/√s. q_p =
//! 0.001 m/√s and q_θ = 0.005 °/√s only cover the integration error (the
//! model is exact rigid-body kinematics for the slip it is given). With
//! that tuning the 16-seed ensemble of `tests/estimator.rs` has mean NEES
//! 4.7 and NIS 3.0, inside their 95 % χ² bands ([`super::consistency`]);
//! at single epochs the ensemble mean NEES is above its band at the slip
//! steps and below it on the constant stretches (the truth is not a random
//! walk), inside it 53 % of the time. A 0.5 °/√s walk gives NEES 3.2
//! (with the former q_p = 0.01 m/√s, q_θ = 0.05 °/√s 2.6), 0.03 °/√s 8.3,
//! 0.01 °/√s 22; k̂ moves by ≤ 0.001 over 0.01–5 °/√s.
//!
//! **Measurements.** A pose fix z = (x, y, θ) + v, R = diag(σ_xy², σ_xy²,
//! σ_θ²), H = [I₃ 0]; the heading innovation is wrapped to (−π, π]. A gyro
//! z = the mean of its N readings, h(x) = the θ̇ of the process model at
//! the plain means of r₁ … r_N, R = σ_ω²/N plus the input noise through
//! ∂h/∂u. Updates in Joseph form.
//!
//! **Consistency.** NEES = eᵀ P⁻¹ e with e = x̂ − x_true after each epoch
//! (χ²₅: mean 5 for a consistent filter), NIS = νᵀ S⁻¹ ν at each fix (χ²₃:
//! mean 3). The filter is declared diverged — it stops and says when —
//! when its state or P is not finite, the model is singular, or a NEES
//! exceeds [`NEES_DIVERGED`].
//!
//! **Reported percentages.** k̂_α = Σ α̂ γ_read / Σ γ_read² over the epochs
//! of the steady part, likewise k̂_β: the least-squares fit through the
//! origin of the emergent k (`analysis`), but of the estimated slip
//! against the *read* steering angle — what an experimenter with these
//! sensors would report.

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

/// The readings since the last epoch (r₁ … r_N; r₀ is the epoch's own).
#[derive(Debug, Clone, Copy, Default)]
struct Pending {
    n: u64,
    v: f64,
    gamma: f64,
    yaw_rate: f64,
}

/// The filter's inputs over one epoch and their noise.
#[derive(Debug, Clone, Copy)]
struct EpochInputs {
    /// (V, γ, γ̇) for the prediction: trapezoid means, end-point difference.
    u: [f64; 3],
    /// Their variances.
    var_u: [f64; 3],
    /// (V, γ, γ̇) for the gyro: plain means of r₁ … r_N.
    u_gyro: [f64; 3],
    /// Their variances.
    var_u_gyro: [f64; 3],
    /// Mean gyro reading over r₁ … r_N (rad/s) and its variance.
    gyro: Option<(f64, f64)>,
}

/// The filter predicts at most this far (s) between epochs: its prediction
/// rate does not follow the trace's (see the module doc, "Epochs").
pub const PREDICT_INTERVAL_S: f64 = 0.02;

/// The sensors and the filter of one run, fed sample by sample.
#[derive(Debug, Clone)]
pub struct Estimator {
    spec: EstimatorSpec,
    sensors: Sensors,
    x: V5,
    p: M5,
    /// Readings at the last epoch.
    last: Option<Readings>,
    /// Samples per epoch at most.
    epoch_stride: u64,
    pending: Pending,
    /// The estimate of the last epoch, reported until the next.
    held: Option<Estimate>,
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
            epoch_stride: (PREDICT_INTERVAL_S / sample_interval_s).round().max(1.0) as u64,
            pending: Pending::default(),
            held: None,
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

    /// The inputs of the epoch from `prev` to `r`, with the readings in
    /// between ([`Pending`]).
    fn epoch_inputs(&self, prev: &Readings, r: &Readings, h: f64) -> EpochInputs {
        let q = &self.pending;
        let n = q.n as f64;
        let o = &self.spec.odometry;
        let st = &self.spec.steering;
        let var_v = var(o.sigma_mps, o.resolution_mps);
        let var_g = var(st.sigma_rad, st.resolution_rad);
        // Trapezoid weights ½, 1, …, 1, ½ over r₀ … r_N, divided by N. An
        // epoch's mean alone has variance σ²(N − ½)/N², but neighbouring
        // epochs share their end reading: summed over epochs every reading
        // weighs 1/N, so the white noise that integrates to the same
        // position error has variance σ²/N per epoch.
        let white = 1.0 / n;
        let gamma_rate = (r.gamma_rad - prev.gamma_rad) / h;
        EpochInputs {
            u: [
                (0.5 * prev.v_mps + (q.v - r.v_mps) + 0.5 * r.v_mps) / n,
                (0.5 * prev.gamma_rad + (q.gamma - r.gamma_rad) + 0.5 * r.gamma_rad) / n,
                gamma_rate,
            ],
            // The γ̇ read as a difference of two γ readings carries their
            // noise as n_N − n₀: summed over epochs it telescopes, so it
            // moves θ by at most ∂θ/∂γ·(n_end − n_start), it does not walk.
            // Taken as white it would add a heading walk of
            // (∂θ̇/∂γ̇)·√2·σ_γ/√h (0.5°/√s on the loader), ten times the
            // fixes' information: it is left out of Q.
            var_u: [var_v * white, var_g * white, 0.0],
            u_gyro: [q.v / n, q.gamma / n, gamma_rate],
            var_u_gyro: [var_v / n, var_g / n, 2.0 * var_g / (h * h)],
            gyro: self
                .spec
                .gyro
                .map(|g| (q.yaw_rate / n, g.sigma_radps.powi(2) / n)),
        }
    }

    fn predict(&mut self, h: f64, inputs: &EpochInputs) -> Option<()> {
        let u = inputs.u;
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
        let mut q = M5::zeros();
        for (i, s2) in inputs.var_u.iter().enumerate() {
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

    fn measure(&mut self, r: &Readings, inputs: &EpochInputs) -> Option<Option<f64>> {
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
        if let Some((w, var_w)) = inputs.gyro {
            let u = inputs.u_gyro;
            let pred = self.rates(&self.x, u)?[2];
            let mut hm = SMatrix::<f64, 1, 5>::zeros();
            for j in 0..5 {
                let mut a = self.x;
                let mut b = self.x;
                a[j] += FD_STEP;
                b[j] -= FD_STEP;
                hm[(0, j)] = (self.rates(&a, u)?[2] - self.rates(&b, u)?[2]) / (2.0 * FD_STEP);
            }
            let mut rv = var_w;
            for (i, s2) in inputs.var_u_gyro.iter().enumerate() {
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

    /// Feeds sample `s`: reads the sensors and, at an epoch (a pose fix,
    /// or [`PREDICT_INTERVAL_S`] since the last), predicts and updates.
    /// Returns the estimate of the latest epoch; `None` before the first
    /// pose fix and after divergence.
    pub fn push(&mut self, s: &Sample) -> Option<Estimate> {
        let r = self.sensors.read(s);
        if self.diverged_at_s.is_some() {
            return None;
        }
        let Some(prev) = self.last else {
            if let Some(fix) = r.fix {
                self.init(&r, fix);
                self.held = self.score(s, &r, None);
            }
            return self.held;
        };
        let q = &mut self.pending;
        q.n += 1;
        q.v += r.v_mps;
        q.gamma += r.gamma_rad;
        q.yaw_rate += r.yaw_rate_radps.unwrap_or(0.0);
        if r.fix.is_none() && q.n < self.epoch_stride {
            return self.held;
        }
        let h = r.t_s - prev.t_s;
        let step = if h > 0.0 {
            let inputs = self.epoch_inputs(&prev, &r, h);
            self.predict(h, &inputs)
                .and_then(|()| self.measure(&r, &inputs))
        } else {
            Some(None)
        };
        self.last = Some(r);
        self.pending = Pending::default();
        self.held = match step {
            Some(nis) => self.score(s, &r, nis),
            None => {
                self.diverged_at_s = Some(s.t_s);
                None
            }
        };
        self.held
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
