//! Predicting the PER out of sample: the paper's slip percentages against
//! a cornering compliance, fitted on some steady turns and scored on others.
//!
//! Predictors of the steady slip of an Ackermann car, each fed only what a
//! planner knows before the turn — the speed V and the steering angle γ —
//! and turned into a PER by eq. (1)/(7):
//!
//! * **fixed k**: α = kα γ, β = kβ γ with one pair fitted by least squares
//!   through the origin over every fit run (the paper's model, blind to
//!   speed);
//! * **k per speed band, in V**: the same fit within each speed of the fit
//!   set, k(V) linear in V between bands and extrapolated linearly beyond
//!   the end two;
//! * **k per speed band, in V²**: the same bands, k linear in V² between
//!   and beyond them — no more parameters than the V form, but the shape
//!   the paper's own remark (§4: slip depends on speed) and the linear
//!   bicycle model (k ∝ V²/(L + K V²)) give: the paper's model at its best;
//! * **cornering compliance**: α = D_r a_y, β = D_f a_y (Gillespie 1992,
//!   §6: the linear bicycle model's axle slip, α_axle = F_axle / C_axle
//!   with F ∝ m a_y), D fitted through the origin on the fit runs'
//!   measured slip and CG lateral acceleration, and driven by the a_y the
//!   model itself predicts: the fixed point a_y = V² R_cg / R², with R the
//!   rear-axle radius of eq. (1) at slip α(a_y), β(a_y) and R_cg the CG's
//!   distance from the turn centre ([`cg_radius_m`]) — no measured a_y.
//!
//! The same compliance driven by each test run's *measured* a_y is kept
//! as a reference: it is what an in-sample comparison scores, and it needs
//! the answer's own lateral acceleration.

use serde::Serialize;

use crate::analysis::Summary;
use crate::format::{csv_text, fixed, md_table, num};
use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::{per_general, per_k, slip_radius, Geometry};
use crate::scenario::file::TyreFile;
use crate::scenario::SteeringFile;
use crate::Result;

use super::geometry_ranking::balance_car;
use super::run_batched;
use super::vehicles::{
    load_sensitive, VehicleParams, CAR_CF, CAR_CR, CAR_FZ_FRONT_N, CAR_FZ_REAR_N,
};

/// One steady turn: what the predictors are given and what they predict.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turn {
    /// Commanded rear-axle speed (m/s): the speed band.
    pub speed_mps: f64,
    /// Commanded rear-axle radius (m).
    pub radius_m: f64,
    /// Mean V (m/s).
    pub v_mps: f64,
    /// Mean γ (rad).
    pub gamma_rad: f64,
    /// Mean α (rad).
    pub alpha_rad: f64,
    /// Mean β (rad).
    pub beta_rad: f64,
    /// Mean CG lateral acceleration (m/s²).
    pub lat_accel_mps2: f64,
    /// PER measured.
    pub per: f64,
}

impl Turn {
    /// The turn of a run commanded at `speed_mps` on `radius_m`.
    pub fn of(s: &Summary, speed_mps: f64, radius_m: f64) -> Self {
        Self {
            speed_mps,
            radius_m,
            v_mps: s.v_mean_mps,
            gamma_rad: s.steering_deg.to_radians(),
            alpha_rad: s.alpha_mean_deg.to_radians(),
            beta_rad: s.beta_mean_deg.to_radians(),
            lat_accel_mps2: s.lat_accel_mean_mps2,
            per: s.per_measured.unwrap_or(f64::NAN),
        }
    }
}

/// The predictors, in table order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Predictor {
    /// One (kα, kβ) over every fit turn.
    Fixed,
    /// k per speed band, linear in V between and beyond the bands.
    BandsV,
    /// k per speed band, linear in V² between and beyond the bands.
    BandsV2,
    /// The cornering compliance driven by its own a_y.
    Compliance,
    /// The cornering compliance fed the test turn's measured a_y (a reference).
    ComplianceMeasured,
}

impl Predictor {
    /// Every predictor, in table order.
    pub const ALL: [Predictor; 5] = [
        Predictor::Fixed,
        Predictor::BandsV,
        Predictor::BandsV2,
        Predictor::Compliance,
        Predictor::ComplianceMeasured,
    ];

    /// Position in [`Self::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Label for tables.
    pub fn label(self) -> &'static str {
        match self {
            Predictor::Fixed => "fixed k",
            Predictor::BandsV => "k per speed band, in V",
            Predictor::BandsV2 => "k per speed band, in V²",
            Predictor::Compliance => "compliance, self-consistent a_y",
            Predictor::ComplianceMeasured => "compliance, measured a_y (reference)",
        }
    }

    /// Column-name part.
    pub fn key(self) -> &'static str {
        match self {
            Predictor::Fixed => "fixed_k",
            Predictor::BandsV => "k_per_band_v",
            Predictor::BandsV2 => "k_per_band_v2",
            Predictor::Compliance => "compliance_self_consistent",
            Predictor::ComplianceMeasured => "compliance_measured_ay",
        }
    }
}

/// Predictors fitted on a set of turns of one car.
#[derive(Debug, Clone, PartialEq)]
pub struct Fitted {
    /// (kα, kβ) over all fit turns.
    pub fixed: (f64, f64),
    /// (speed m/s, kα, kβ) per speed band, by speed.
    pub bands: Vec<(f64, f64, f64)>,
    /// (D_r, D_f) (rad per m/s²).
    pub compliance: (f64, f64),
    /// The car: wheelbase L (m).
    pub wheelbase_m: f64,
    /// The car: CG ahead of the rear axle b (m).
    pub cg_m: f64,
}

/// Least squares through the origin of (y₁, y₂) on x: (Σ y₁x/Σx², Σ y₂x/Σx²).
fn through_origin(points: impl Iterator<Item = (f64, f64, f64)>) -> (f64, f64) {
    let (mut a, mut b, mut d) = (0.0, 0.0, 0.0);
    for (x, y1, y2) in points {
        a += y1 * x;
        b += y2 * x;
        d += x * x;
    }
    (a / d, b / d)
}

impl Fitted {
    /// Fits every predictor on `turns` of the Ackermann car of wheelbase
    /// `wheelbase_m` with its CG `cg_m` ahead of the rear axle.
    pub fn fit(turns: &[&Turn], wheelbase_m: f64, cg_m: f64) -> Self {
        let k = |ts: &mut dyn Iterator<Item = &&Turn>| {
            through_origin(ts.map(|t| (t.gamma_rad, t.alpha_rad, t.beta_rad)))
        };
        let mut speeds: Vec<f64> = turns.iter().map(|t| t.speed_mps).collect();
        speeds.sort_by(f64::total_cmp);
        speeds.dedup();
        let bands = speeds
            .iter()
            .map(|&v| {
                let (a, b) = k(&mut turns.iter().filter(|t| t.speed_mps == v));
                (v, a, b)
            })
            .collect();
        Self {
            fixed: k(&mut turns.iter()),
            bands,
            compliance: through_origin(
                turns
                    .iter()
                    .map(|t| (t.lat_accel_mps2, t.alpha_rad, t.beta_rad)),
            ),
            wheelbase_m,
            cg_m,
        }
    }

    fn geometry(&self) -> Geometry {
        GeometryKind::Ackermann
            .with_length(self.wheelbase_m, 1.0)
            .expect("a positive wheelbase")
    }

    /// k(V) of the speed bands, piecewise linear in `scale(V)`: the band's
    /// own at its speed, linear between the two bands around V, and linear
    /// from the end two beyond them.
    fn band_k_in(&self, speed_mps: f64, scale: fn(f64) -> f64) -> (f64, f64) {
        let b = &self.bands;
        if b.len() == 1 {
            return (b[0].1, b[0].2);
        }
        let i = b
            .iter()
            .position(|x| x.0 >= speed_mps)
            .unwrap_or(b.len() - 1)
            .clamp(1, b.len() - 1);
        let (lo, hi) = (b[i - 1], b[i]);
        let w = (scale(speed_mps) - scale(lo.0)) / (scale(hi.0) - scale(lo.0));
        (lo.1 + w * (hi.1 - lo.1), lo.2 + w * (hi.2 - lo.2))
    }

    /// k(V) of the speed bands, piecewise linear in V.
    pub fn band_k(&self, speed_mps: f64) -> (f64, f64) {
        self.band_k_in(speed_mps, |v| v)
    }

    /// k(V) of the speed bands, piecewise linear in V²: exact for k = c V²
    /// and, between bands, close to the linear bicycle model's
    /// V²/(L + K V²).
    pub fn band_k_v2(&self, speed_mps: f64) -> (f64, f64) {
        self.band_k_in(speed_mps, |v| v * v)
    }

    /// The CG lateral acceleration (m/s²) that the compliance model
    /// predicts for speed `v_mps` at steering `gamma_rad`: the fixed point
    /// of a ↦ V² R_cg(R(a), α(a)) / R(a)² by iteration from the ideal
    /// turn's V²/R_ideal (a contraction below the critical speed: its slope
    /// is about K V²/L, 0.15 for the reference car at 12 m/s). `None` where
    /// it does not converge in 200 steps or the slip path is straight.
    pub fn self_consistent_lat_accel(&self, v_mps: f64, gamma_rad: f64) -> Option<f64> {
        let g = self.geometry();
        let (dr, df) = self.compliance;
        let next = |a: f64| {
            let r = slip_radius(&g, gamma_rad, dr * a, df * a).ok()?;
            let rc = cg_radius_m(r, dr * a, self.cg_m);
            let out = v_mps * v_mps * rc / (r * r);
            out.is_finite().then_some(out)
        };
        let mut a = next(0.0)?;
        for _ in 0..200 {
            let n = next(a)?;
            if (n - a).abs() <= 1e-13 * n.abs().max(1e-12) {
                return Some(n);
            }
            a = n;
        }
        None
    }

    /// PER of predictor `p` for turn `t`; NaN where it cannot be computed
    /// (a singular point of eq. (1)).
    pub fn per(&self, p: Predictor, t: &Turn) -> f64 {
        let g = self.geometry();
        let (dr, df) = self.compliance;
        let by_k =
            |(ka, kb): (f64, f64)| per_k(GeometryKind::Ackermann, t.gamma_rad, ka, kb, 1.0).ok();
        let by_ay = |a: f64| per_general(&g, t.gamma_rad, dr * a, df * a).ok();
        match p {
            Predictor::Fixed => by_k(self.fixed),
            Predictor::BandsV => by_k(self.band_k(t.speed_mps)),
            Predictor::BandsV2 => by_k(self.band_k_v2(t.speed_mps)),
            Predictor::Compliance => self
                .self_consistent_lat_accel(t.v_mps, t.gamma_rad)
                .and_then(by_ay),
            Predictor::ComplianceMeasured => by_ay(t.lat_accel_mps2),
        }
        .unwrap_or(f64::NAN)
    }
}

/// Distance (m) of the CG from the centre of a steady turn whose rear-axle
/// midpoint runs on radius `rear_radius_m` with rear slip `alpha_rad`, the
/// CG `cg_m` ahead of the rear axle on the body's axis (AS): the rear
/// axle's velocity points α outward of the body axis, the centre lies
/// perpendicular to it, so R_cg² = R² − 2 b R sin α + b².
pub fn cg_radius_m(rear_radius_m: f64, alpha_rad: f64, cg_m: f64) -> f64 {
    let (r, b) = (rear_radius_m, cg_m);
    (r * r - 2.0 * b * r * alpha_rad.sin() + b * b).sqrt()
}

/// How the turns are split into fit and test sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Split {
    /// Fit and score on every turn (what the report did before).
    InSample,
    /// Fit on the radii at even positions of the grid, score on the others.
    AlternateRadii,
    /// For each speed, fit on the other speeds and score that one; pooled.
    LeaveOneSpeedOut,
}

impl Split {
    /// Every split, in table order.
    pub const ALL: [Split; 3] = [
        Split::InSample,
        Split::AlternateRadii,
        Split::LeaveOneSpeedOut,
    ];

    /// Label for tables.
    pub fn label(self) -> &'static str {
        match self {
            Split::InSample => "in sample",
            Split::AlternateRadii => "alternate radii",
            Split::LeaveOneSpeedOut => "leave one speed out",
        }
    }

    /// (fit, test) index sets over `turns`; radii and speeds are those of
    /// the grid the turns came from (sorted).
    pub fn folds(self, turns: &[Turn], radii: &[f64]) -> Vec<(Vec<usize>, Vec<usize>)> {
        let all: Vec<usize> = (0..turns.len()).collect();
        match self {
            Split::InSample => vec![(all.clone(), all)],
            Split::AlternateRadii => {
                let fit_r: Vec<f64> = radii.iter().step_by(2).copied().collect();
                let (fit, test) = all
                    .iter()
                    .partition(|&&i| fit_r.contains(&turns[i].radius_m));
                vec![(fit, test)]
            }
            Split::LeaveOneSpeedOut => {
                let mut speeds: Vec<f64> = turns.iter().map(|t| t.speed_mps).collect();
                speeds.sort_by(f64::total_cmp);
                speeds.dedup();
                speeds
                    .iter()
                    .map(|&v| all.iter().partition(|&&i| turns[i].speed_mps != v))
                    .collect()
            }
        }
    }
}

/// Errors of each predictor on the test turns of a split.
#[derive(Debug, Clone, PartialEq)]
pub struct Score {
    /// The split.
    pub split: Split,
    /// Test turns scored (pooled over folds).
    pub tested: usize,
    /// |PER measured| of each test turn: the scale of the errors.
    pub per_abs: Vec<f64>,
    /// |PER predicted − PER measured| per predictor ([`Predictor::ALL`]
    /// order), per test turn; a predictor that could not be computed is
    /// left out.
    pub errors: [Vec<f64>; 5],
    /// The test turn of each predictor's largest error.
    pub worst: [Option<Turn>; 5],
}

impl Score {
    /// Mean |error| of predictor `p`.
    pub fn mean(&self, p: Predictor) -> f64 {
        let e = &self.errors[p.index()];
        e.iter().sum::<f64>() / e.len() as f64
    }

    /// Largest |error| of predictor `p`.
    pub fn max(&self, p: Predictor) -> f64 {
        self.errors[p.index()].iter().copied().fold(0.0, f64::max)
    }

    /// Turns that predictor `p` could not predict.
    pub fn missing(&self, p: Predictor) -> usize {
        self.tested - self.errors[p.index()].len()
    }

    /// Mean |PER measured| of the test turns.
    pub fn per_mean(&self) -> f64 {
        self.per_abs.iter().sum::<f64>() / self.per_abs.len() as f64
    }
}

/// Scores every predictor on the turns of one car (wheelbase, CG) under
/// `split`; `radii` are the grid's radii, sorted.
pub fn score(turns: &[Turn], radii: &[f64], split: Split, wheelbase_m: f64, cg_m: f64) -> Score {
    let mut errors: [Vec<f64>; 5] = Default::default();
    let mut worst: [Option<Turn>; 5] = [None; 5];
    let mut per_abs = Vec::new();
    let mut tested = 0;
    for (fit, test) in split.folds(turns, radii) {
        let fit: Vec<&Turn> = fit.iter().map(|&i| &turns[i]).collect();
        let model = Fitted::fit(&fit, wheelbase_m, cg_m);
        for &i in &test {
            tested += 1;
            per_abs.push(turns[i].per.abs());
            for p in Predictor::ALL {
                let e = &mut errors[p.index()];
                let predicted = model.per(p, &turns[i]);
                if predicted.is_finite() {
                    let err = (predicted - turns[i].per).abs();
                    if e.iter().all(|&x| x < err) {
                        worst[p.index()] = Some(turns[i]);
                    }
                    e.push(err);
                }
            }
        }
    }
    Score {
        split,
        tested,
        per_abs,
        errors,
        worst,
    }
}

// --------------------------------------------------------------- grid ----

/// Speeds of the predictor grid (m/s): rear-axle speed, commanded.
pub const GRID_SPEEDS_MPS: [f64; 6] = [2.0, 4.0, 6.0, 8.0, 10.0, 12.0];
/// Radii of the predictor grid (m): rear-axle radius at the ideal γ.
pub const GRID_RADII_M: [f64; 8] = [10.0, 15.0, 20.0, 30.0, 40.0, 60.0, 80.0, 120.0];
/// The reduced grid (`--quick` and the headline test).
pub const QUICK_SPEEDS_MPS: [f64; 3] = [2.0, 6.0, 10.0];
/// See [`QUICK_SPEEDS_MPS`].
pub const QUICK_RADII_M: [f64; 3] = [15.0, 40.0, 120.0];
/// Largest nominal V²/R of a grid turn, as a share of μg: the turns stay
/// below the limit, where a steady state exists for every predictor.
pub const MAX_GRIP_SHARE: f64 = 0.6;

/// A car whose turns the predictors are fitted and scored on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarSet {
    /// Label for tables.
    pub label: &'static str,
    /// Key part.
    pub key: &'static str,
    /// Tyres: "linear", "fiala", "magic".
    pub tyre: &'static str,
    /// Ground μ.
    pub mu: f64,
    /// CG height (m).
    pub cg_height_m: f64,
    /// CG ahead of the rear axle (m).
    pub cg_m: f64,
}

/// The cars: the reference car on linear tyres (the linear bicycle model),
/// on saturating tyres with load transfer, on a wet road, and an
/// oversteering version (CG 0.9 m ahead of the rear axle, the tyres'
/// nominal load at its static loads, as in geometry_ranking.md's map).
pub const SETS: [CarSet; 5] = [
    CarSet {
        label: "linear tyres, μ = 1",
        key: "linear",
        tyre: "linear",
        mu: 1.0,
        cg_height_m: 0.0,
        cg_m: 1.43,
    },
    CarSet {
        label: "Fiala, h = 0.55 m, μ = 1",
        key: "fiala",
        tyre: "fiala",
        mu: 1.0,
        cg_height_m: 0.55,
        cg_m: 1.43,
    },
    CarSet {
        label: "Magic Formula, h = 0.55 m, μ = 1",
        key: "magic",
        tyre: "magic",
        mu: 1.0,
        cg_height_m: 0.55,
        cg_m: 1.43,
    },
    CarSet {
        label: "Fiala, h = 0.55 m, μ = 0.5 (wet)",
        key: "fiala_wet",
        tyre: "fiala",
        mu: 0.5,
        cg_height_m: 0.55,
        cg_m: 1.43,
    },
    CarSet {
        label: "oversteer: CG 0.9 m, linear, μ = 1",
        key: "oversteer",
        tyre: "linear",
        mu: 1.0,
        cg_height_m: 0.0,
        cg_m: 0.9,
    },
];

/// Simulated time (s), steady part (s) and step (s) of a grid turn: the
/// car starts in its ideal motion and settles well within 5 s; every
/// predictor is scored against the same runs, so a residual settling bias
/// (k about 0.1 % low, uncertainty.rs) cancels.
const GRID_DURATION_S: f64 = 10.0;
const GRID_STEADY_AFTER_S: f64 = 5.0;
const GRID_DT_S: f64 = 0.0025;

impl CarSet {
    /// The car at speed `v` on radius `r`.
    pub fn params(&self, v: f64, r: f64) -> VehicleParams {
        let steering = SteeringFile::Radius(r);
        let mut p = if self.cg_m == 1.43 {
            VehicleParams::car(GeometryKind::Ackermann, v, steering)
        } else {
            balance_car(GeometryKind::Ackermann, self.cg_m, v, steering)
        };
        match self.tyre {
            "fiala" => {
                p.front_tyre = load_sensitive(TyreFile::fiala, CAR_CF, CAR_FZ_FRONT_N);
                p.rear_tyre = load_sensitive(TyreFile::fiala, CAR_CR, CAR_FZ_REAR_N);
            }
            "magic" => {
                p.front_tyre = super::slip_percentage::magic(CAR_CF, CAR_FZ_FRONT_N);
                p.rear_tyre = super::slip_percentage::magic(CAR_CR, CAR_FZ_REAR_N);
            }
            _ => {}
        }
        p.mu = self.mu;
        p.cg_height_m = self.cg_height_m;
        p.duration_s = GRID_DURATION_S;
        p.steady_after_s = GRID_STEADY_AFTER_S;
        p.dt_s = GRID_DT_S;
        p
    }

    /// The grid's (speed, radius) pairs this car drives: V²/R at most
    /// [`MAX_GRIP_SHARE`] μg.
    pub fn grid(&self, speeds: &[f64], radii: &[f64]) -> Vec<(f64, f64)> {
        let cap = MAX_GRIP_SHARE * self.mu * 9.81;
        speeds
            .iter()
            .flat_map(|&v| radii.iter().map(move |&r| (v, r)))
            .filter(|&(v, r)| v * v / r <= cap)
            .collect()
    }
}

/// Runs every car's grid turns (all cars in one batched pass): the turns
/// per car, in [`SETS`] order.
pub fn grid_turns(sets: &[CarSet], speeds: &[f64], radii: &[f64]) -> Result<Vec<Vec<Turn>>> {
    let mut scen = Vec::new();
    let mut plan = Vec::new();
    for set in sets {
        let g = set.grid(speeds, radii);
        for &(v, r) in &g {
            scen.push(
                set.params(v, r)
                    .scenario(&format!("oos_{}_{v}_{r}", set.key))?,
            );
        }
        plan.push(g);
    }
    let res = run_batched(&scen)?;
    let mut it = res.iter();
    Ok(plan
        .iter()
        .map(|g| {
            g.iter()
                .map(|&(v, r)| Turn::of(it.next().expect("one run per turn"), v, r))
                .collect()
        })
        .collect())
}

/// Mean |PER error| of each predictor on the linear car, leave one speed
/// out, over the grid `speeds` × `radii` ([`Predictor::ALL`] order), and
/// the mean |PER| of its turns.
pub fn linear_car_errors(speeds: &[f64], radii: &[f64]) -> Result<([f64; 5], f64)> {
    let set = SETS[0];
    let turns = grid_turns(&[set], speeds, radii)?.remove(0);
    let s = score(&turns, radii, Split::LeaveOneSpeedOut, 2.6, set.cg_m);
    Ok((Predictor::ALL.map(|p| s.mean(p)), s.per_mean()))
}

fn range(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    (
        v.clone().fold(f64::INFINITY, f64::min),
        v.fold(f64::NEG_INFINITY, f64::max),
    )
}

/// A predictor's |PER error| over the test turns of a split.
#[derive(Debug, Clone, Serialize)]
pub struct ErrorStats {
    /// Mean |PER predicted − PER measured|.
    pub mean: f64,
    /// Largest.
    pub max: f64,
    /// Test turns it could not predict.
    pub missing: usize,
}

/// Every predictor on one split of one car.
#[derive(Debug, Clone, Serialize)]
pub struct SplitFindings {
    /// Test turns (pooled over folds).
    pub tested: usize,
    /// Mean |PER measured| of the test turns: the scale the errors are read against.
    pub per_mean: f64,
    /// Fixed k.
    pub fixed: ErrorStats,
    /// k per speed band, linear in V.
    pub bands_v: ErrorStats,
    /// k per speed band, linear in V².
    pub bands_v2: ErrorStats,
    /// Compliance with its self-consistent a_y.
    pub compliance: ErrorStats,
    /// Compliance at the measured a_y (reference).
    pub compliance_measured: ErrorStats,
    /// Mean error of the V² bands over the compliance's.
    pub bands_v2_over_compliance: f64,
    /// Mean error of the V bands over the compliance's.
    pub bands_v_over_compliance: f64,
    /// Mean error of the fixed k over the V² bands'.
    pub fixed_over_bands_v2: f64,
}

impl SplitFindings {
    fn of(s: &Score) -> Self {
        let e = |p: Predictor| ErrorStats {
            mean: s.mean(p),
            max: s.max(p),
            missing: s.missing(p),
        };
        Self {
            tested: s.tested,
            per_mean: s.per_mean(),
            fixed: e(Predictor::Fixed),
            bands_v: e(Predictor::BandsV),
            bands_v2: e(Predictor::BandsV2),
            compliance: e(Predictor::Compliance),
            compliance_measured: e(Predictor::ComplianceMeasured),
            bands_v2_over_compliance: s.mean(Predictor::BandsV2) / s.mean(Predictor::Compliance),
            bands_v_over_compliance: s.mean(Predictor::BandsV) / s.mean(Predictor::Compliance),
            fixed_over_bands_v2: s.mean(Predictor::Fixed) / s.mean(Predictor::BandsV2),
        }
    }

    fn stats(&self, p: Predictor) -> &ErrorStats {
        match p {
            Predictor::Fixed => &self.fixed,
            Predictor::BandsV => &self.bands_v,
            Predictor::BandsV2 => &self.bands_v2,
            Predictor::Compliance => &self.compliance,
            Predictor::ComplianceMeasured => &self.compliance_measured,
        }
    }
}

/// The turn at 6 m/s on R = 40 m, which both report sizes run: the anchor
/// of keys.csv.
#[derive(Debug, Clone, Serialize)]
pub struct AnchorTurn {
    /// PER measured.
    pub per: f64,
    /// kα = α/γ.
    pub k_alpha: f64,
}

/// Speed and radius of the anchor turn (m/s, m).
pub const ANCHOR_TURN: (f64, f64) = (6.0, 40.0);

/// One car's grid and its scores.
#[derive(Debug, Clone, Serialize)]
pub struct CarFindings {
    /// Label for tables.
    pub label: String,
    /// Turns driven.
    pub turns: usize,
    /// Speed range (m/s).
    pub v_lo: f64,
    /// See `v_lo`.
    pub v_hi: f64,
    /// Radius range (m).
    pub r_lo: f64,
    /// See `r_lo`.
    pub r_hi: f64,
    /// CG lateral acceleration range (g).
    pub ay_lo_g: f64,
    /// See `ay_lo_g`.
    pub ay_hi_g: f64,
    /// |PER| range.
    pub per_lo: f64,
    /// See `per_lo`.
    pub per_hi: f64,
    /// Fit and score on every turn.
    pub in_sample: SplitFindings,
    /// Fit on alternate radii, score the others.
    pub alternate_radii: SplitFindings,
    /// Leave one speed out.
    pub loso: SplitFindings,
}

impl CarFindings {
    fn split(&self, s: Split) -> &SplitFindings {
        match s {
            Split::InSample => &self.in_sample,
            Split::AlternateRadii => &self.alternate_radii,
            Split::LeaveOneSpeedOut => &self.loso,
        }
    }
}

/// The grid the cars drive.
#[derive(Debug, Clone, Serialize)]
pub struct Grid {
    /// Commanded speeds (m/s).
    pub speeds_mps: Vec<f64>,
    /// Commanded radii (m).
    pub radii_m: Vec<f64>,
    /// The radii the alternate-radii split fits on (m).
    pub fit_radii_m: Vec<f64>,
    /// Largest V²/R as a share of μg.
    pub max_grip_share: f64,
    /// Simulated time of a turn (s).
    pub duration_s: f64,
    /// Time step (s).
    pub dt_s: f64,
    /// Turns over all cars.
    pub turns: usize,
}

/// Where the compliance errs most on the Fiala car, and why.
#[derive(Debug, Clone, Serialize)]
pub struct FialaWorst {
    /// Speed of its largest leave-one-speed-out error (m/s).
    pub speed_mps: f64,
    /// Radius (m).
    pub radius_m: f64,
    /// a_y there (g).
    pub ay_g: f64,
    /// |PER| there.
    pub per_abs: f64,
    /// Growth of α/a_y from the smallest to the largest a_y of the grid.
    pub alpha_per_ay_growth: f64,
    /// Smallest a_y of the grid (g).
    pub ay_min_g: f64,
    /// Largest a_y of the grid (g).
    pub ay_max_g: f64,
}

/// The out-of-sample comparison of the predictors.
#[derive(Debug, Clone, Serialize)]
pub struct OosFindings {
    /// The grid.
    pub grid: Grid,
    /// Every car, by key.
    pub cars: std::collections::BTreeMap<String, CarFindings>,
    /// Leave one speed out, the four cars other than the linear one (whose
    /// own law the compliance is): V² bands over compliance, smallest.
    pub loso_v2_lead_lo: f64,
    /// See `loso_v2_lead_lo`: largest.
    pub loso_v2_lead_hi: f64,
    /// The same with the V bands: smallest.
    pub loso_v_lead_lo: f64,
    /// See `loso_v_lead_lo`: largest.
    pub loso_v_lead_hi: f64,
    /// Fixed k over V² bands, leave one speed out, over all five cars: smallest.
    pub loso_fixed_over_v2_lo: f64,
    /// See `loso_fixed_over_v2_lo`: largest.
    pub loso_fixed_over_v2_hi: f64,
    /// Alternate radii, V bands over compliance over all five cars: smallest.
    pub alternate_v_lead_lo: f64,
    /// See `alternate_v_lead_lo`: largest.
    pub alternate_v_lead_hi: f64,
    /// The Fiala car's largest compliance error.
    pub fiala_worst: FialaWorst,
}

/// Runs every car's grid and scores the predictors: the findings and the
/// data files (`predictors.csv`, `grid.csv`).
pub fn out_of_sample() -> Result<(OosFindings, Vec<(String, String)>)> {
    let (speeds, radii) = (GRID_SPEEDS_MPS.to_vec(), GRID_RADII_M.to_vec());
    let all = grid_turns(&SETS, &speeds, &radii)?;
    let mut cars = std::collections::BTreeMap::new();
    let mut csv_rows = Vec::new();
    let mut worst_fiala = None;
    for (set, turns) in SETS.iter().zip(&all) {
        let (vlo, vhi) = range(turns.iter().map(|t| t.speed_mps));
        let (rlo, rhi) = range(turns.iter().map(|t| t.radius_m));
        let (alo, ahi) = range(turns.iter().map(|t| t.lat_accel_mps2 / 9.81));
        let (plo, phi) = range(turns.iter().map(|t| t.per.abs()));
        let scores = Split::ALL.map(|split| score(turns, &radii, split, 2.6, set.cg_m));
        for s in &scores {
            let mut row = vec![
                set.key.to_string(),
                s.split.label().to_string(),
                s.tested.to_string(),
                num(s.per_mean()),
            ];
            for p in Predictor::ALL {
                row.push(num(s.mean(p)));
                row.push(num(s.max(p)));
            }
            csv_rows.push(row);
        }
        if set.key == "fiala" {
            worst_fiala = scores[2].worst[Predictor::Compliance.index()];
        }
        cars.insert(
            set.key.to_string(),
            CarFindings {
                label: set.label.to_string(),
                turns: turns.len(),
                v_lo: vlo,
                v_hi: vhi,
                r_lo: rlo,
                r_hi: rhi,
                ay_lo_g: alo,
                ay_hi_g: ahi,
                per_lo: plo,
                per_hi: phi,
                in_sample: SplitFindings::of(&scores[0]),
                alternate_radii: SplitFindings::of(&scores[1]),
                loso: SplitFindings::of(&scores[2]),
            },
        );
    }
    let mut csv_header = vec![
        "car".to_string(),
        "split".into(),
        "test_turns".into(),
        "per_mean_abs".into(),
    ];
    for p in Predictor::ALL {
        csv_header.push(format!("{}_mean_abs_error", p.key()));
        csv_header.push(format!("{}_max_abs_error", p.key()));
    }
    let files = vec![
        (
            "predictors.csv".to_string(),
            csv_text(&csv_header, &csv_rows),
        ),
        ("grid.csv".to_string(), grid_csv(&all)),
    ];
    // Why the compliance trails on saturating tyres: slip per unit a_y
    // grows toward the limit, so one D is too large at low a_y.
    let fiala = &all[1];
    let by_ay = |a: &&Turn, b: &&Turn| a.lat_accel_mps2.total_cmp(&b.lat_accel_mps2);
    let lo = fiala.iter().min_by(by_ay).expect("turns");
    let hi = fiala.iter().max_by(by_ay).expect("turns");
    let w = worst_fiala.expect("the compliance predicts the Fiala car");
    let fiala_worst = FialaWorst {
        speed_mps: w.speed_mps,
        radius_m: w.radius_m,
        ay_g: w.lat_accel_mps2 / 9.81,
        per_abs: w.per.abs(),
        alpha_per_ay_growth: (hi.alpha_rad / hi.lat_accel_mps2)
            / (lo.alpha_rad / lo.lat_accel_mps2)
            - 1.0,
        ay_min_g: lo.lat_accel_mps2 / 9.81,
        ay_max_g: hi.lat_accel_mps2 / 9.81,
    };
    let over = |cs: &[&CarFindings], f: &dyn Fn(&CarFindings) -> f64| {
        range(cs.iter().map(|c| f(c)).collect::<Vec<_>>().into_iter())
    };
    let every: Vec<&CarFindings> = cars.values().collect();
    let others: Vec<&CarFindings> = cars
        .iter()
        .filter(|(k, _)| k.as_str() != "linear")
        .map(|(_, c)| c)
        .collect();
    let (v2lo, v2hi) = over(&others, &|c| c.loso.bands_v2_over_compliance);
    let (vlo, vhi) = over(&others, &|c| c.loso.bands_v_over_compliance);
    let (flo, fhi) = over(&every, &|c| c.loso.fixed_over_bands_v2);
    let (alo, ahi) = over(&every, &|c| c.alternate_radii.bands_v_over_compliance);
    let grid = Grid {
        speeds_mps: speeds,
        radii_m: radii.clone(),
        fit_radii_m: radii.iter().step_by(2).copied().collect(),
        max_grip_share: MAX_GRIP_SHARE,
        duration_s: GRID_DURATION_S,
        dt_s: GRID_DT_S,
        turns: all.iter().map(Vec::len).sum(),
    };
    Ok((
        OosFindings {
            grid,
            cars,
            loso_v2_lead_lo: v2lo,
            loso_v2_lead_hi: v2hi,
            loso_v_lead_lo: vlo,
            loso_v_lead_hi: vhi,
            loso_fixed_over_v2_lo: flo,
            loso_fixed_over_v2_hi: fhi,
            alternate_v_lead_lo: alo,
            alternate_v_lead_hi: ahi,
            fiala_worst,
        },
        files,
    ))
}

/// grid.csv: every turn of every car.
fn grid_csv(all: &[Vec<Turn>]) -> String {
    let mut turn_rows = Vec::new();
    for (set, turns) in SETS.iter().zip(all) {
        for t in turns {
            turn_rows.push(vec![
                set.key.to_string(),
                num(t.speed_mps),
                num(t.radius_m),
                num(t.gamma_rad.to_degrees()),
                num(t.lat_accel_mps2),
                num(t.alpha_rad.to_degrees()),
                num(t.beta_rad.to_degrees()),
                num(t.per),
            ]);
        }
    }
    csv_text(
        &[
            "car",
            "speed_mps",
            "radius_m",
            "steering_deg",
            "lat_accel_mps2",
            "alpha_deg",
            "beta_deg",
            "per",
        ],
        &turn_rows,
    )
}

/// The anchor turn of every car, by key (both report sizes run it).
pub fn anchor_turns() -> Result<std::collections::BTreeMap<String, AnchorTurn>> {
    let (v, r) = ANCHOR_TURN;
    let all = grid_turns(&SETS, &[v], &[r])?;
    Ok(SETS
        .iter()
        .zip(all)
        .map(|(set, turns)| {
            let t = turns[0];
            (
                set.key.to_string(),
                AnchorTurn {
                    per: t.per,
                    k_alpha: t.alpha_rad / t.gamma_rad,
                },
            )
        })
        .collect())
}

/// The markdown table of every car, split and predictor: mean / max
/// |PER error|, beside the test turns' mean |PER|.
pub fn table(f: &OosFindings) -> String {
    let mut header = vec![
        "car".to_string(),
        "grid".into(),
        "split".into(),
        "test turns".into(),
        "mean \\|PER\\|".into(),
    ];
    header.extend(
        Predictor::ALL
            .iter()
            .map(|p| format!("{}: mean / max", p.label())),
    );
    let mut rows = Vec::new();
    for set in SETS {
        let c = &f.cars[set.key];
        for split in Split::ALL {
            let s = c.split(split);
            let mut row = vec![
                c.label.clone(),
                format!(
                    "{} turns, V {}–{} m/s, R {}–{} m, a_y {}–{} g, |PER| {}–{}",
                    c.turns,
                    c.v_lo,
                    c.v_hi,
                    c.r_lo,
                    c.r_hi,
                    fixed(c.ay_lo_g, 2),
                    fixed(c.ay_hi_g, 2),
                    fixed(c.per_lo, 3),
                    fixed(c.per_hi, 3)
                ),
                split.label().to_string(),
                s.tested.to_string(),
                sci(s.per_mean),
            ];
            for p in Predictor::ALL {
                let e = s.stats(p);
                row.push(format!(
                    "{} / {}{}",
                    sci(e.mean),
                    sci(e.max),
                    if e.missing > 0 {
                        format!(" ({} missing)", e.missing)
                    } else {
                        String::new()
                    }
                ));
            }
            rows.push(row);
        }
    }
    md_table(&header, &rows)
}

/// A small error in exponent form, "—" where not finite.
fn sci(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2e}")
    } else {
        "—".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic car that *is* a cornering compliance: each turn's slip
    /// is D·a_y at the a_y of its own eq. (1) path, solved here by the
    /// model itself. Fitted on some of its turns, the compliance predicts
    /// the others to round-off, and the fixed point reproduces the a_y the
    /// turn was built with (an identity of the model, not physics).
    #[test]
    fn a_compliance_car_is_predicted_exactly_by_the_compliance() {
        let (l, b) = (2.6, 1.43);
        let truth = Fitted {
            fixed: (0.0, 0.0),
            bands: vec![(1.0, 0.0, 0.0)],
            compliance: (6e-3, 9e-3),
            wheelbase_m: l,
            cg_m: b,
        };
        let g = GeometryKind::Ackermann.with_length(l, 1.0).unwrap();
        let mut turns = Vec::new();
        for v in [2.0, 6.0, 10.0] {
            for r in [10.0, 20.0, 40.0, 80.0] {
                let gamma = crate::kinematics::steering_for_radius(&g, r).unwrap();
                let a = truth.self_consistent_lat_accel(v, gamma).unwrap();
                let (al, be) = (6e-3 * a, 9e-3 * a);
                let per = per_general(&g, gamma, al, be).unwrap();
                turns.push(Turn {
                    speed_mps: v,
                    radius_m: r,
                    v_mps: v,
                    gamma_rad: gamma,
                    alpha_rad: al,
                    beta_rad: be,
                    lat_accel_mps2: a,
                    per,
                });
            }
        }
        let s = score(
            &turns,
            &[10.0, 20.0, 40.0, 80.0],
            Split::LeaveOneSpeedOut,
            l,
            b,
        );
        assert_eq!(s.tested, 12);
        let (c, m) = (Predictor::Compliance, Predictor::ComplianceMeasured);
        // Round-off: D is recovered to ~1e-16 relative, PER to ~1e-15.
        assert!(s.max(c) < 1e-12, "{}", s.max(c));
        assert!(s.max(m) < 1e-12, "{}", s.max(m));
        // The percentages cannot follow V²: their error is of the order of
        // the PER itself (|PER| up to 0.1 at 10 m/s).
        assert!(s.mean(Predictor::Fixed) > 100.0 * s.max(c));
    }

    /// R_cg² = R² − 2bR sin α + b²: with α = 0 the CG of an AS car sits at
    /// √(R² + b²) (the rear axle's radius is perpendicular to the body),
    /// and with the CG on the rear axle (b = 0) at R.
    #[test]
    fn cg_radius_reduces_to_pythagoras_without_slip() {
        assert!((cg_radius_m(10.0, 0.0, 1.43) - 10.0f64.hypot(1.43)).abs() < 1e-12);
        assert!((cg_radius_m(10.0, 0.05, 0.0) - 10.0).abs() < 1e-12);
        // A centrifugal rear slip turns the velocity outward: the centre
        // moves forward, toward the CG, so R_cg shrinks.
        assert!(cg_radius_m(10.0, 0.05, 1.43) < 10.0f64.hypot(1.43));
    }

    /// Band interpolation is linear in V between bands and beyond them.
    #[test]
    fn band_k_is_piecewise_linear() {
        let f = Fitted {
            fixed: (0.0, 0.0),
            bands: vec![(2.0, 0.1, 0.2), (4.0, 0.3, 0.6), (8.0, 0.5, 1.0)],
            compliance: (0.0, 0.0),
            wheelbase_m: 2.6,
            cg_m: 1.43,
        };
        let close =
            |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12;
        assert!(close(f.band_k(4.0), (0.3, 0.6)));
        assert!(close(f.band_k(3.0), (0.2, 0.4)));
        assert!(close(f.band_k(6.0), (0.4, 0.8)));
        assert!(close(f.band_k(1.0), (0.0, 0.0)));
        assert!(close(f.band_k(10.0), (0.6, 1.2)));
    }

    /// The V² interpolation is exact for k = c V² (the linear bicycle
    /// model's k at speeds well below √(L/K)): between the bands, beyond
    /// them, and at a band.
    #[test]
    fn band_k_v2_is_exact_for_k_proportional_to_v_squared() {
        let c = 0.002;
        let f = Fitted {
            fixed: (0.0, 0.0),
            bands: [2.0, 4.0, 8.0]
                .iter()
                .map(|&v| (v, c * v * v, 1.5 * c * v * v))
                .collect(),
            compliance: (0.0, 0.0),
            wheelbase_m: 2.6,
            cg_m: 1.43,
        };
        for v in [1.0, 3.0, 4.0, 6.0, 12.0] {
            let (a, b) = f.band_k_v2(v);
            assert!((a - c * v * v).abs() < 1e-15, "{v}: {a}");
            assert!((b - 1.5 * c * v * v).abs() < 1e-15, "{v}: {b}");
        }
        // Linear in V it misses between the bands: at 3 m/s it gives the
        // mean of 4c and 16c, 10c, against 9c.
        assert!((f.band_k(3.0).0 - 10.0 * c).abs() < 1e-15);
    }

    /// The splits are partitions: leave one speed out tests every turn once,
    /// one fold per speed, never fitting on the speed it tests; alternate
    /// radii fits on the grid's 1st, 3rd, … radii and tests the others.
    #[test]
    fn splits_partition_the_turns() {
        let radii = [10.0, 20.0, 40.0, 80.0];
        let turns: Vec<Turn> = [2.0, 6.0, 10.0]
            .iter()
            .flat_map(|&v| {
                radii.iter().map(move |&r| Turn {
                    speed_mps: v,
                    radius_m: r,
                    v_mps: v,
                    gamma_rad: 2.6 / r,
                    alpha_rad: 0.0,
                    beta_rad: 0.0,
                    lat_accel_mps2: v * v / r,
                    per: 0.0,
                })
            })
            .collect();
        let loso = Split::LeaveOneSpeedOut.folds(&turns, &radii);
        assert_eq!(loso.len(), 3);
        let mut tested: Vec<usize> = loso.iter().flat_map(|f| f.1.clone()).collect();
        tested.sort();
        assert_eq!(tested, (0..12).collect::<Vec<_>>());
        for (fit, test) in &loso {
            assert_eq!((fit.len(), test.len()), (8, 4));
            let v = turns[test[0]].speed_mps;
            assert!(fit.iter().all(|&i| turns[i].speed_mps != v));
        }
        let alt = Split::AlternateRadii.folds(&turns, &radii);
        assert_eq!(alt.len(), 1);
        assert!(alt[0]
            .0
            .iter()
            .all(|&i| [10.0, 40.0].contains(&turns[i].radius_m)));
        assert!(alt[0]
            .1
            .iter()
            .all(|&i| [20.0, 80.0].contains(&turns[i].radius_m)));
        assert_eq!(alt[0].0.len() + alt[0].1.len(), 12);
    }
}
