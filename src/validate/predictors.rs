//! Predicting the PER out of sample: the paper's slip percentages against
//! a cornering compliance, fitted on some steady turns and scored on others.
//!
//! Three predictors of the steady slip of an Ackermann car, each fed only
//! what a planner knows before the turn — the speed V and the steering
//! angle γ — and turned into a PER by eq. (1)/(7):
//!
//! * **fixed k**: α = kα γ, β = kβ γ with one pair fitted by least squares
//!   through the origin over every fit run (the paper's model);
//! * **k per speed band**: the same fit within each speed of the fit set,
//!   k(V) linear between bands and extrapolated linearly beyond the end
//!   two (the paper's model at its best across speed);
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

use std::fmt::Write as _;

use crate::analysis::Summary;
use crate::format::{csv_text, fixed, md_table};
use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::{per_general, per_k, slip_radius, Geometry};
use crate::Result;

use super::ranking::balance_car;
use super::vehicles::{
    load_sensitive, VehicleParams, CAR_CF, CAR_CR, CAR_FZ_FRONT_N, CAR_FZ_REAR_N,
};
use super::{run_batched, Report, Size};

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
pub const NAMES: [&str; 4] = [
    "fixed k",
    "k per speed band",
    "compliance, self-consistent a_y",
    "compliance, measured a_y (reference)",
];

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

    /// k(V) of the speed bands: the band's own at its speed, linear between
    /// the two bands around V, and linear from the end two beyond them.
    pub fn band_k(&self, speed_mps: f64) -> (f64, f64) {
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
        let w = (speed_mps - lo.0) / (hi.0 - lo.0);
        (lo.1 + w * (hi.1 - lo.1), lo.2 + w * (hi.2 - lo.2))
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

    /// PER of predictor `which` (an index into [`NAMES`]) for turn `t`;
    /// NaN where it cannot be computed (a singular point of eq. (1)).
    pub fn per(&self, which: usize, t: &Turn) -> f64 {
        let g = self.geometry();
        let (dr, df) = self.compliance;
        let by_k =
            |(ka, kb): (f64, f64)| per_k(GeometryKind::Ackermann, t.gamma_rad, ka, kb, 1.0).ok();
        let by_ay = |a: f64| per_general(&g, t.gamma_rad, dr * a, df * a).ok();
        match which {
            0 => by_k(self.fixed),
            1 => by_k(self.band_k(t.speed_mps)),
            2 => self
                .self_consistent_lat_accel(t.v_mps, t.gamma_rad)
                .and_then(by_ay),
            _ => by_ay(t.lat_accel_mps2),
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
    /// |PER predicted − PER measured| per predictor ([`NAMES`] order), per
    /// test turn; a predictor that could not be computed is left out.
    pub errors: [Vec<f64>; 4],
    /// The test turn of each predictor's largest error.
    pub worst: [Option<Turn>; 4],
}

impl Score {
    /// Mean |error| of predictor `which`.
    pub fn mean(&self, which: usize) -> f64 {
        let e = &self.errors[which];
        e.iter().sum::<f64>() / e.len() as f64
    }

    /// Largest |error| of predictor `which`.
    pub fn max(&self, which: usize) -> f64 {
        self.errors[which].iter().copied().fold(0.0, f64::max)
    }

    /// Turns that predictor `which` could not predict.
    pub fn missing(&self, which: usize) -> usize {
        self.tested - self.errors[which].len()
    }
}

/// Scores every predictor on the turns of one car (wheelbase, CG) under
/// `split`; `radii` are the grid's radii, sorted.
pub fn score(turns: &[Turn], radii: &[f64], split: Split, wheelbase_m: f64, cg_m: f64) -> Score {
    let mut errors: [Vec<f64>; 4] = Default::default();
    let mut worst: [Option<Turn>; 4] = [None; 4];
    let mut tested = 0;
    for (fit, test) in split.folds(turns, radii) {
        let fit: Vec<&Turn> = fit.iter().map(|&i| &turns[i]).collect();
        let model = Fitted::fit(&fit, wheelbase_m, cg_m);
        for &i in &test {
            tested += 1;
            for (w, e) in errors.iter_mut().enumerate() {
                let p = model.per(w, &turns[i]);
                if p.is_finite() {
                    let err = (p - turns[i].per).abs();
                    if e.iter().all(|&x| x < err) {
                        worst[w] = Some(turns[i]);
                    }
                    e.push(err);
                }
            }
        }
    }
    Score {
        split,
        tested,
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
        let steering = format!("Radius({r:?})");
        let mut p = if self.cg_m == 1.43 {
            VehicleParams::car(GeometryKind::Ackermann, v, &steering)
        } else {
            balance_car(GeometryKind::Ackermann, self.cg_m, v, &steering)
        };
        match self.tyre {
            "fiala" => {
                p.front_tyre = load_sensitive("Fiala", CAR_CF, CAR_FZ_FRONT_N);
                p.rear_tyre = load_sensitive("Fiala", CAR_CR, CAR_FZ_REAR_N);
            }
            "magic" => {
                p.front_tyre = super::slip::magic(CAR_CF, CAR_FZ_FRONT_N);
                p.rear_tyre = super::slip::magic(CAR_CR, CAR_FZ_REAR_N);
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

/// The headline ratio: mean |PER error| of the fixed percentages over that
/// of the self-consistent compliance, leave one speed out, on the linear
/// car, over the grid `speeds` × `radii`.
pub fn headline_ratio(speeds: &[f64], radii: &[f64]) -> Result<f64> {
    let set = SETS[0];
    let turns = grid_turns(&[set], speeds, radii)?.remove(0);
    let s = score(&turns, radii, Split::LeaveOneSpeedOut, 2.6, set.cg_m);
    Ok(s.mean(0) / s.mean(2))
}

/// The report's part on out-of-sample prediction.
pub struct Section {
    /// Finding bullets.
    pub findings: Vec<String>,
    /// Markdown body.
    pub body: String,
    /// One clause on the compliance's out-of-sample lead, for the report's conclusion.
    pub summary: String,
}

fn range(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    (
        v.clone().fold(f64::INFINITY, f64::min),
        v.fold(f64::NEG_INFINITY, f64::max),
    )
}

/// Runs the grid and writes the section, its CSV and its keys into `rep`.
pub fn section(size: Size, rep: &mut Report) -> Result<Section> {
    let speeds = size.pick(GRID_SPEEDS_MPS.to_vec(), QUICK_SPEEDS_MPS.to_vec());
    let radii = size.pick(GRID_RADII_M.to_vec(), QUICK_RADII_M.to_vec());
    let all = grid_turns(&SETS, &speeds, &radii)?;
    let mut rows = Vec::new();
    let mut csv_rows = Vec::new();
    let mut scores = Vec::new();
    for (set, turns) in SETS.iter().zip(&all) {
        // Keys: one turn the reduced grid contains, per car.
        if let Some(t) = turns
            .iter()
            .find(|t| t.speed_mps == 6.0 && t.radius_m == 40.0)
        {
            rep.keys
                .push((format!("oos_{}_v6_r40_per", set.key), t.per));
            rep.keys.push((
                format!("oos_{}_v6_r40_k_alpha", set.key),
                t.alpha_rad / t.gamma_rad,
            ));
        }
        let (vlo, vhi) = range(turns.iter().map(|t| t.speed_mps));
        let (rlo, rhi) = range(turns.iter().map(|t| t.radius_m));
        let (alo, ahi) = range(turns.iter().map(|t| t.lat_accel_mps2 / 9.81));
        let (plo, phi) = range(turns.iter().map(|t| t.per.abs()));
        for split in Split::ALL {
            let s = score(turns, &radii, split, 2.6, set.cg_m);
            let mut row = vec![
                set.label.to_string(),
                format!(
                    "{} turns, V {vlo}–{vhi} m/s, R {rlo}–{rhi} m, a_y {}–{} g, |PER| {}–{}",
                    turns.len(),
                    fixed(alo, 2),
                    fixed(ahi, 2),
                    fixed(plo, 3),
                    fixed(phi, 3)
                ),
                split.label().to_string(),
                s.tested.to_string(),
            ];
            let mut csv_row = vec![
                set.key.to_string(),
                split.label().to_string(),
                s.tested.to_string(),
            ];
            for w in 0..NAMES.len() {
                row.push(format!(
                    "{} / {}{}",
                    sci(s.mean(w)),
                    sci(s.max(w)),
                    if s.missing(w) > 0 {
                        format!(" ({} missing)", s.missing(w))
                    } else {
                        String::new()
                    }
                ));
                csv_row.push(crate::format::num(s.mean(w)));
                csv_row.push(crate::format::num(s.max(w)));
            }
            if size == Size::Full {
                rep.keys.push((
                    format!("oos_{}_{}_fixed_over_compliance", set.key, split_key(split)),
                    s.mean(0) / s.mean(2),
                ));
                rep.keys.push((
                    format!("oos_{}_{}_bands_over_compliance", set.key, split_key(split)),
                    s.mean(1) / s.mean(2),
                ));
            }
            rows.push(row);
            csv_rows.push(csv_row);
            scores.push((set, split, s));
        }
    }
    let mut header = vec![
        "car".to_string(),
        "grid".into(),
        "split".into(),
        "test turns".into(),
    ];
    header.extend(NAMES.iter().map(|n| format!("{n}: mean / max")));
    let mut csv_header = vec!["car".to_string(), "split".into(), "test_turns".into()];
    for key in [
        "fixed_k",
        "k_per_band",
        "compliance_self_consistent",
        "compliance_measured_ay",
    ] {
        csv_header.push(format!("{key}_mean_abs_error"));
        csv_header.push(format!("{key}_max_abs_error"));
    }
    rep.files
        .push(("predictors.csv".into(), csv_text(&csv_header, &csv_rows)));
    let mut turn_rows = Vec::new();
    for (set, turns) in SETS.iter().zip(&all) {
        for t in turns {
            turn_rows.push(vec![
                set.key.to_string(),
                crate::format::num(t.speed_mps),
                crate::format::num(t.radius_m),
                crate::format::num(t.gamma_rad.to_degrees()),
                crate::format::num(t.lat_accel_mps2),
                crate::format::num(t.alpha_rad.to_degrees()),
                crate::format::num(t.beta_rad.to_degrees()),
                crate::format::num(t.per),
            ]);
        }
    }
    rep.files.push((
        "grid.csv".into(),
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
        ),
    ));

    let get = |key: &str, split: Split| {
        scores
            .iter()
            .find(|x| x.0.key == key && x.1 == split)
            .map(|x| &x.2)
            .expect("every car and split is scored")
    };
    let mut findings = Vec::new();
    let lin_in = get("linear", Split::InSample);
    let lin_lo = get("linear", Split::LeaveOneSpeedOut);
    let lin_ar = get("linear", Split::AlternateRadii);
    let n_lin = all[0].len();
    let (ar_lo, ar_hi) = range(
        SETS.iter()
            .map(|c| get(c.key, Split::AlternateRadii))
            .map(|s| s.mean(1) / s.mean(2)),
    );
    findings.push(format!(
        "**Out of sample, on the linear car** ({n_lin} turns, V = {}–{} m/s, R = {}–{} m; fitted on the other speeds, scored on the one left out, pooled): fixed k mean |PER error| {} (max {}), k per speed band {} ({}), cornering compliance with its own self-consistent a_y {} ({}): compliance **{:.0}× better than fixed k** and {:.0}× better than the banded k on mean error. In sample the same fixed k scores {} and the compliance {} ({:.0}×). On alternate radii (every speed in the fit set) the banded k, fitted at the test speed itself, comes to {} against the compliance's {} (banded / compliance {ar_lo:.2}–{ar_hi:.2} over the five cars): at a speed it was fitted at, slip is nearly a fixed percentage; carried to another speed it is not.",
        speeds[0], speeds[speeds.len() - 1], radii[0], radii[radii.len() - 1],
        sci(lin_lo.mean(0)), sci(lin_lo.max(0)), sci(lin_lo.mean(1)), sci(lin_lo.max(1)), sci(lin_lo.mean(2)), sci(lin_lo.max(2)),
        lin_lo.mean(0) / lin_lo.mean(2), lin_lo.mean(1) / lin_lo.mean(2),
        sci(lin_in.mean(0)), sci(lin_in.mean(2)), lin_in.mean(0) / lin_in.mean(2),
        sci(lin_ar.mean(1)), sci(lin_ar.mean(2)),
    ));
    let others: Vec<String> = SETS[1..]
        .iter()
        .map(|set| {
            let s = get(set.key, Split::LeaveOneSpeedOut);
            format!(
                "{}: fixed k {} / {}, bands {} / {}, compliance {} / {} ({:.1}× and {:.1}× on mean)",
                set.label, sci(s.mean(0)), sci(s.max(0)), sci(s.mean(1)), sci(s.max(1)), sci(s.mean(2)), sci(s.max(2)),
                s.mean(0) / s.mean(2), s.mean(1) / s.mean(2)
            )
        })
        .collect();
    // Why the compliance trails on saturating tyres: slip per unit a_y
    // grows toward the limit, so one D is too large at low a_y.
    let fiala = &all[1];
    let lo = fiala
        .iter()
        .min_by(|a, b| a.lat_accel_mps2.total_cmp(&b.lat_accel_mps2));
    let hi = fiala
        .iter()
        .max_by(|a, b| a.lat_accel_mps2.total_cmp(&b.lat_accel_mps2));
    let fs = get("fiala", Split::LeaveOneSpeedOut);
    let growth = match (lo, hi, fs.worst[2]) {
        (Some(lo), Some(hi), Some(w)) => format!(
            "its largest error on the Fiala car is at V = {} m/s, R = {} m (a_y = {} g, |PER| = {}): α/a_y grows by {:.0} % from a_y = {} g to {} g as the stiffness falls with slip and load transfer, so one D fitted across that range is too large at small a_y, where a small γ makes the PER most sensitive to slip",
            w.speed_mps,
            w.radius_m,
            fixed(w.lat_accel_mps2 / 9.81, 2),
            fixed(w.per.abs(), 3),
            100.0 * ((hi.alpha_rad / hi.lat_accel_mps2) / (lo.alpha_rad / lo.lat_accel_mps2) - 1.0),
            fixed(lo.lat_accel_mps2 / 9.81, 3),
            fixed(hi.lat_accel_mps2 / 9.81, 2),
        ),
        _ => String::new(),
    };
    let (blo, bhi) = range(
        SETS.iter()
            .filter(|c| c.tyre != "linear")
            .map(|c| get(c.key, Split::LeaveOneSpeedOut))
            .map(|s| s.mean(1) / s.mean(2)),
    );
    findings.push(format!(
        "**Across tyres, load transfer, μ and balance** (leave one speed out, mean / max |PER error|): {}. On saturating tyres the compliance's lead over the banded k shrinks to {blo:.1}–{bhi:.1}× on mean error; {growth}. Its self-consistent a_y does not cost accuracy: on the Fiala car it scores {} against {} fed the measured a_y.",
        others.join("; "),
        sci(fs.mean(2)),
        sci(fs.mean(3)),
    ));
    let loso = |w: usize| {
        range(
            SETS.iter()
                .map(|c| get(c.key, Split::LeaveOneSpeedOut))
                .map(move |s| s.mean(w) / s.mean(2)),
        )
    };
    let (flo, fhi) = loso(0);
    let (bl, bh) = loso(1);
    let mut body = String::new();
    let _ = writeln!(body, "## Out-of-sample prediction of the PER\n");
    let _ = writeln!(body, "Each car drives a grid of steady turns: rear-axle speed V ∈ {{{}}} m/s × rear-axle radius R ∈ {{{}}} m at the ideal γ, those with V²/R ≤ {MAX_GRIP_SHARE} μg ({GRID_DURATION_S} s each at dt = {GRID_DT_S} s, means over the second half). Three predictors are given only V and γ (`validate::predictors`): **fixed k** (one least-squares pair, the paper's model), **k per speed band** (least squares within each speed of the fit set, linear in V between bands and beyond them — the paper's model at its best across speed), and the **cornering compliance** α = D_r a_y, β = D_f a_y (Gillespie's linear axle slip) driven by the a_y it predicts itself: the fixed point a_y = V² R_cg/R², with R from eq. (1) at α(a_y), β(a_y) and R_cg = √(R² − 2bR sin α + b²) the CG's radius. The compliance fed the test turn's *measured* a_y is a reference, not a predictor. Splits: **in sample** (fit and score on every turn, as before), **alternate radii** (fit on R = {}, score the others: interpolation in radius), **leave one speed out** (fit on the other speeds, score the one left out, pooled over the speeds; the end speeds are extrapolations). Cells: mean / max |PER predicted − PER measured| over the test turns.\n",
        speeds.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(", "),
        radii.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(", "),
        radii.iter().step_by(2).map(|v| format!("{v}")).collect::<Vec<_>>().join(", "),
    );
    body.push_str(&md_table(&header, &rows));
    let _ = writeln!(
        body,
        "\nData: `slip_percentage/predictors.csv`, every turn in `slip_percentage/grid.csv`.\n"
    );
    let summary = format!("out of sample (leave one speed out) it beats one fixed pair of percentages by {flo:.1}–{fhi:.0}× on mean error over the five cars here, and percentages fitted per speed band by {bl:.1}–{bh:.0}× (the scores are below)");
    Ok(Section {
        findings,
        body,
        summary,
    })
}

fn split_key(s: Split) -> &'static str {
    match s {
        Split::InSample => "in_sample",
        Split::AlternateRadii => "alternate_radii",
        Split::LeaveOneSpeedOut => "loso",
    }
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
        // Round-off: D is recovered to ~1e-16 relative, PER to ~1e-15.
        assert!(s.max(2) < 1e-12, "{}", s.max(2));
        assert!(s.max(3) < 1e-12, "{}", s.max(3));
        // The percentages cannot follow V²: their error is of the order of
        // the PER itself (|PER| up to 0.1 at 10 m/s).
        assert!(s.mean(0) > 100.0 * s.max(2));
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
