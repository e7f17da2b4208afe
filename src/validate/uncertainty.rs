//! uncertainty.md: how sure are k and ES's lead, given an uncertain car?
//!
//! A seeded Monte Carlo over the reference car's mass, CG position, front
//! and rear tyre stiffness and ground μ ([`INPUTS`]), driven through the
//! physics at two operating points as AS and as ES, gives 90 % intervals
//! on kα, kβ and on ES's margin over AS; the same runs, laid out as a
//! Saltelli design ([`crate::analysis::sensitivity`]), give each input's
//! first-order and total Sobol' index for k and PER.
//!
//! Its own report, not a section of geometry_ranking.md: that report moves
//! the handling balance by design on linear tyres whose stiffness follows
//! the CG, while this one asks what a *given* car's unknown parameters do
//! to its k and ranking — with saturating, load-sensitive Fiala tyres and
//! load transfer, where μ and the loads matter — and its keys and run
//! time stay separate.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::analysis::sensitivity::{quantile, Design};
use crate::analysis::Summary;
use crate::format::{csv_text, fixed, md_table, num};
use crate::kinematics::geometry::GeometryKind;
use crate::scenario::file::TyreFile;
use crate::scenario::SteeringFile;
use crate::Result;

use super::vehicles::{
    load_sensitive, VehicleParams, CAR_CF, CAR_CR, CAR_FZ_FRONT_N, CAR_FZ_REAR_N,
};
use super::{placeholders, run_batched, Report, Size};

/// One uncertain input: uniform on [low, high].
#[derive(Debug, Clone, Copy)]
pub struct Input {
    /// Name with its unit, for tables.
    pub name: &'static str,
    /// Key and column name.
    pub key: &'static str,
    /// Lower bound.
    pub low: f64,
    /// Upper bound.
    pub high: f64,
    /// Why this range.
    pub why: &'static str,
}

impl Input {
    /// The value at `u` ∈ [0, 1).
    pub fn at(&self, u: f64) -> f64 {
        self.low + (self.high - self.low) * u
    }
}

/// The inputs of a given car, independent and uniform, centred on the
/// reference car: a car whose build is known to within its tolerances.
/// Every car it holds understeers (kβ > kα at both operating points).
pub const INPUTS: [Input; 5] = [
    Input {
        name: "mass m (kg)",
        key: "mass_kg",
        low: 1300.0,
        high: 1700.0,
        why: "1500 kg ± 200 kg: driver alone to four occupants and luggage; yaw inertia scales with m",
    },
    Input {
        name: "CG ahead of rear axle b (m)",
        key: "cg_ahead_of_rear_m",
        low: 1.30,
        high: 1.56,
        why: "50–60 % of the weight on the front axle (reference 55 %)",
    },
    Input {
        name: "front C_α (kN/rad per tyre)",
        key: "front_stiffness_n_per_rad",
        low: 0.85 * CAR_CF,
        high: 1.15 * CAR_CF,
        why: "± 15 %: inflation pressure, wear, temperature, make",
    },
    Input {
        name: "rear C_α (kN/rad per tyre)",
        key: "rear_stiffness_n_per_rad",
        low: 0.85 * CAR_CR,
        high: 1.15 * CAR_CR,
        why: "± 15 %, independent of the front",
    },
    Input {
        name: "ground μ",
        key: "mu",
        low: 0.6,
        high: 1.0,
        why: "wet to dry asphalt",
    },
];

/// The inputs of a population of builds wide enough to cross neutral
/// steer: the CG from a rear-engined to a front-heavy car and tyre
/// stiffness from a soft, under-inflated or worn tyre to a stiff one on
/// either axle. The tyres keep their nominal load at the reference car's
/// static loads, so Pacejka's load law takes back much of what a CG shift
/// would do to the balance; oversteer needs a front axle stiffer than the
/// rear by about the ratio of the axle loads.
pub const WIDE_INPUTS: [Input; 5] = [
    INPUTS[0],
    Input {
        name: "CG ahead of rear axle b (m)",
        key: "cg_ahead_of_rear_m",
        low: 1.04,
        high: 1.56,
        why: "40–60 % of the weight on the front axle: rear- to front-engined",
    },
    Input {
        name: "front C_α (kN/rad per tyre)",
        key: "front_stiffness_n_per_rad",
        low: 0.7 * CAR_CF,
        high: 1.3 * CAR_CF,
        why: "± 30 %: a soft or under-inflated tyre to a stiff one",
    },
    Input {
        name: "rear C_α (kN/rad per tyre)",
        key: "rear_stiffness_n_per_rad",
        low: 0.7 * CAR_CR,
        high: 1.3 * CAR_CR,
        why: "± 30 %, independent of the front",
    },
    INPUTS[4],
];

/// A prior over the uncertain inputs.
#[derive(Debug, Clone, Copy)]
pub struct Prior {
    /// Name in the report.
    pub name: &'static str,
    /// Key part.
    pub key: &'static str,
    /// The inputs.
    pub inputs: &'static [Input; 5],
    /// Time step (s): below the stability bound m v_min / C_α of the
    /// prior's stiffest tyre on its lightest wheel load.
    pub dt_s: f64,
}

/// The priors: a given car ([`INPUTS`]) and a population across neutral
/// steer ([`WIDE_INPUTS`]).
pub const PRIORS: [Prior; 2] = [
    Prior {
        name: "a given car",
        key: "car",
        inputs: &INPUTS,
        dt_s: DT_S,
    },
    Prior {
        name: "a population across neutral steer",
        key: "population",
        inputs: &WIDE_INPUTS,
        dt_s: 0.002,
    },
];

/// CG height of the Monte Carlo car (m): a saloon's, so that lateral load
/// transfer lowers each axle's stiffness (load-sensitive tyres).
pub const CG_HEIGHT_M: f64 = 0.55;

/// An operating point: a steady turn at rear-axle speed and radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// Rear-axle speed (m/s).
    pub speed_mps: f64,
    /// Rear-axle radius (m).
    pub radius_m: f64,
}

/// The operating points: the tight turn where ES's lead is largest in
/// geometry_ranking.md, and a wider, faster one at the same nominal
/// lateral acceleration (3.2 m/s², 0.33 g; 0.54 of the grip at μ = 0.6).
pub const POINTS: [OperatingPoint; 2] = [
    OperatingPoint {
        speed_mps: 4.0,
        radius_m: 5.0,
    },
    OperatingPoint {
        speed_mps: 8.0,
        radius_m: 20.0,
    },
];

/// Simulated time of a run (s), start of its steady part (s) and time step
/// (s). The car starts in the ideal motion of its turn; the speed
/// controller takes longest to settle (V 0.4 % low at 5 s, 0.03 % at
/// 10 s). Measured on the nominal car and two corners of the input box,
/// against 30 s at 1 ms: kα within 0.3 %, the margin within 5e-4, 70× and
/// 100× below the Monte Carlo spread (the report's settling line repeats
/// it on the nominal car). dt is near the tyres' stability bound
/// (3.3 ms).
pub const DURATION_S: f64 = 8.0;
/// See [`DURATION_S`].
pub const STEADY_AFTER_S: f64 = 4.0;
/// See [`DURATION_S`].
pub const DT_S: f64 = 0.0025;

/// Monte Carlo sample size: the rows of the design's A matrix.
pub fn mc_rows(size: Size) -> usize {
    size.pick(256, 4)
}

/// Rows N of the Saltelli design for the Sobol' indices: N (k + 2)
/// points, the first N rows of the Monte Carlo sample among them (a design
/// of fewer rows is a prefix), each run as AS and ES at both operating
/// points.
pub fn sobol_rows(size: Size) -> usize {
    size.pick(256, 4)
}

const SEED: u64 = 2007;

/// Bootstrap draws of the Sobol' indices' intervals.
pub const BOOTSTRAP_DRAWS: usize = 500;

/// The car at unit point `u` (one value per input of `prior`) in geometry
/// `kind` at operating point `op`; `None` for the prior's nominal car
/// (each input at the centre of its range; μ = 0.8).
pub fn car(
    prior: &Prior,
    u: Option<&[f64]>,
    kind: GeometryKind,
    op: OperatingPoint,
) -> VehicleParams {
    let x: Vec<f64> = prior
        .inputs
        .iter()
        .enumerate()
        .map(|(i, inp)| inp.at(u.map_or(0.5, |u| u[i])))
        .collect();
    let mut p = VehicleParams::car(kind, op.speed_mps, SteeringFile::Radius(op.radius_m));
    p.mass_kg = x[0];
    p.yaw_inertia_kgm2 *= x[0] / 1500.0;
    p.cg_ahead_of_rear_m = x[1];
    p.front_tyre = load_sensitive(TyreFile::fiala, x[2], CAR_FZ_FRONT_N);
    p.rear_tyre = load_sensitive(TyreFile::fiala, x[3], CAR_FZ_REAR_N);
    p.mu = x[4];
    p.cg_height_m = CG_HEIGHT_M;
    p.duration_s = DURATION_S;
    p.steady_after_s = STEADY_AFTER_S;
    p.dt_s = prior.dt_s;
    p
}

/// What one design point gives at one operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs {
    /// kα of AS.
    pub k_alpha: f64,
    /// kβ of AS.
    pub k_beta: f64,
    /// PER of AS (measured).
    pub per_as: f64,
    /// PER of ES (measured).
    pub per_es: f64,
}

impl Outputs {
    fn of(as_run: &Summary, es_run: &Summary) -> Self {
        Self {
            k_alpha: as_run.k_alpha.unwrap_or(f64::NAN),
            k_beta: as_run.k_beta.unwrap_or(f64::NAN),
            per_as: as_run.per_measured.unwrap_or(f64::NAN),
            per_es: es_run.per_measured.unwrap_or(f64::NAN),
        }
    }

    /// ES's margin over AS by |PER|, 1 − |PER_ES| / |PER_AS| (the relative
    /// lead of geometry_ranking.md): positive where ES is more accurate.
    pub fn margin(&self) -> f64 {
        1.0 - self.per_es.abs() / self.per_as.abs()
    }

    /// ES's lead over AS in |PER|, |PER_AS| − |PER_ES|: the margin's
    /// numerator, well conditioned where both PERs pass near zero (a
    /// near-neutral car), where the relative margin is not.
    pub fn lead(&self) -> f64 {
        self.per_as.abs() - self.per_es.abs()
    }

    /// The AS car oversteers at this point: α > β (kα > kβ).
    pub fn oversteers(&self) -> bool {
        self.k_alpha > self.k_beta
    }
}

/// The outputs of `prior` at every unit point (`None` the nominal car), at
/// every operating point: `result[point][op]`.
pub fn evaluate(prior: &Prior, points: &[Option<Vec<f64>>]) -> Result<Vec<Vec<Outputs>>> {
    evaluate_with(prior, points, |_| {})
}

/// As [`evaluate`], with each run's parameters edited by `edit`.
fn evaluate_with(
    prior: &Prior,
    points: &[Option<Vec<f64>>],
    edit: impl Fn(&mut VehicleParams),
) -> Result<Vec<Vec<Outputs>>> {
    let mut scen = Vec::with_capacity(points.len() * POINTS.len() * 2);
    for (j, u) in points.iter().enumerate() {
        for (o, &op) in POINTS.iter().enumerate() {
            for kind in [GeometryKind::Ackermann, GeometryKind::Explicit] {
                let mut p = car(prior, u.as_deref(), kind, op);
                edit(&mut p);
                scen.push(p.scenario(&format!("mc_{}_{j}_{o}_{}", prior.key, kind.name()))?);
            }
        }
    }
    let res = run_batched(&scen)?;
    Ok(res
        .chunks(2 * POINTS.len())
        .map(|c| c.chunks(2).map(|r| Outputs::of(&r[0], &r[1])).collect())
        .collect())
}

/// An output: table name, key, and how to read it.
type Output = (&'static str, &'static str, fn(&Outputs) -> f64);

/// The outputs whose distribution and indices the report gives: name, key,
/// and how to read it from [`Outputs`].
const OUTPUTS: [Output; 6] = [
    ("kα (AS)", "k_alpha", |o| o.k_alpha),
    ("kβ (AS)", "k_beta", |o| o.k_beta),
    ("PER AS", "per_as", |o| o.per_as),
    ("PER ES", "per_es", |o| o.per_es),
    (
        "ES lead over AS, |PER_AS| − |PER_ES|",
        "es_lead",
        Outputs::lead,
    ),
    (
        "ES margin over AS, 1 − |PER_ES|/|PER_AS|",
        "es_margin",
        Outputs::margin,
    ),
];

fn op_label(op: OperatingPoint) -> String {
    format!("V = {} m/s, R = {} m", op.speed_mps, op.radius_m)
}

fn op_key(op: OperatingPoint) -> String {
    format!("v{}_r{}", op.speed_mps, op.radius_m)
}

/// An output's Monte Carlo distribution.
#[derive(Debug, Clone, Serialize)]
pub struct Interval {
    /// The prior's nominal car.
    pub nominal: f64,
    /// Median over the sample.
    pub median: f64,
    /// 5 % quantile.
    pub p05: f64,
    /// 95 % quantile.
    pub p95: f64,
}

/// One input's Sobol' indices of one output, with their bootstrap intervals.
#[derive(Debug, Clone, Serialize)]
pub struct Index {
    /// First-order S_i.
    pub first: f64,
    /// 5 % bootstrap quantile of S_i.
    pub first_p05: f64,
    /// 95 % bootstrap quantile of S_i.
    pub first_p95: f64,
    /// Total S_Ti.
    pub total: f64,
    /// 5 % bootstrap quantile of S_Ti.
    pub total_p05: f64,
    /// 95 % bootstrap quantile of S_Ti.
    pub total_p95: f64,
}

/// One output at one operating point.
#[derive(Debug, Clone, Serialize)]
pub struct OutputFindings {
    /// Table name.
    pub name: String,
    /// Its distribution.
    pub interval: Interval,
    /// Sobol' indices by input key.
    pub indices: BTreeMap<String, Index>,
    /// Σ S_i (1 for an additive model).
    pub sum_first: f64,
    /// Largest S_Ti − S_i.
    pub interaction_max: f64,
    /// The input of the largest S_Ti (short name).
    pub top: String,
    /// Its S_Ti.
    pub top_total: f64,
    /// The input of the second largest S_Ti.
    pub second: String,
    /// Its S_Ti.
    pub second_total: f64,
    /// Share of the output's sample variance (over the design's A and B
    /// rows) that its single most distant point carries.
    pub top_point_variance_share: f64,
}

/// A prior at one operating point.
#[derive(Debug, Clone, Serialize)]
pub struct PointFindings {
    /// "V = 4 m/s, R = 5 m".
    pub label: String,
    /// Cars of the Monte Carlo sample.
    pub cars: usize,
    /// Cars whose AS oversteers there (kα > kβ).
    pub oversteer: usize,
    /// Cars where ES has the smaller |PER| (lead > 0).
    pub es_ahead: usize,
    /// Of the oversteering cars, those where ES is ahead.
    pub es_ahead_oversteer: usize,
    /// Of the understeering cars, those where ES is ahead.
    pub es_ahead_understeer: usize,
    /// kα relative spread: 5 % quantile over nominal, minus 1.
    pub k_alpha_low: f64,
    /// kα relative spread: 95 % quantile over nominal, minus 1.
    pub k_alpha_high: f64,
    /// kβ: 5 % quantile over nominal, minus 1.
    pub k_beta_low: f64,
    /// kβ: 95 % quantile over nominal, minus 1.
    pub k_beta_high: f64,
    /// The largest relative margin of the sample and its two PERs.
    pub margin_max: f64,
    /// PER AS of that car.
    pub margin_max_per_as: f64,
    /// PER ES of that car.
    pub margin_max_per_es: f64,
    /// Every output by key.
    pub outputs: BTreeMap<String, OutputFindings>,
}

/// One prior's results.
#[derive(Debug, Clone, Serialize)]
pub struct PriorFindings {
    /// Name in the report.
    pub name: String,
    /// Monte Carlo sample size.
    pub n_mc: usize,
    /// Rows of the Saltelli design.
    pub n_sobol: usize,
    /// Design points (N (k + 2)).
    pub design_points: usize,
    /// By operating point key.
    pub points: BTreeMap<String, PointFindings>,
    /// Σ S_i over the outputs other than the relative margin: smallest.
    pub additive_sum_lo: f64,
    /// See `additive_sum_lo`: largest.
    pub additive_sum_hi: f64,
    /// Largest S_Ti − S_i over those outputs.
    pub additive_interaction_max: f64,
    /// Largest bootstrap half-width (90 %) of their indices.
    pub additive_half_width_max: f64,
    /// Σ S_i of the relative margin: smallest.
    pub margin_sum_lo: f64,
    /// See `margin_sum_lo`: largest.
    pub margin_sum_hi: f64,
    /// Its largest S_Ti − S_i.
    pub margin_interaction_max: f64,
}

/// The nominal car's outputs at one operating point, and the first design
/// row's kα and margin: the anchors of keys.csv.
#[derive(Debug, Clone, Serialize)]
pub struct AnchorPoint {
    /// kα, nominal.
    pub k_alpha: f64,
    /// kβ, nominal.
    pub k_beta: f64,
    /// PER AS, nominal.
    pub per_as: f64,
    /// PER ES, nominal.
    pub per_es: f64,
    /// ES lead, nominal.
    pub es_lead: f64,
    /// ES margin, nominal.
    pub es_margin: f64,
    /// kα of the first design row.
    pub sample0_k_alpha: f64,
    /// ES margin of the first design row.
    pub sample0_es_margin: f64,
}

/// What the report finds.
#[derive(Debug, Clone, Serialize)]
pub struct Findings {
    /// The given car's nominal and first design row (keys.csv's anchors).
    pub anchors: BTreeMap<String, AnchorPoint>,
    /// Seed of the design.
    pub seed: u64,
    /// rapier runs over both priors.
    pub runs: usize,
    /// Simulated time per run (s).
    pub duration_s: f64,
    /// Time step (s).
    pub dt_s: f64,
    /// Time step of the population prior (s).
    pub population_dt_s: f64,
    /// Averaging window (s).
    pub window_s: f64,
    /// Vehicles per rapier world, at most.
    pub batch: usize,
    /// Bootstrap draws.
    pub bootstrap_draws: usize,
    /// Settling check, the given car's nominal: |Δ kα| relative, 30 s at 1 ms against the runs.
    pub settle_k_alpha: f64,
    /// The same for the ES lead (absolute).
    pub settle_lead: f64,
    /// The given car.
    pub car: PriorFindings,
    /// The population across neutral steer.
    pub population: PriorFindings,
    /// Pre-rendered tables.
    #[serde(skip)]
    pub tables: Tables,
}

/// The report's tables, as markdown.
#[derive(Debug, Clone, Default)]
pub struct Tables {
    /// Inputs of both priors.
    pub inputs: String,
    /// Monte Carlo intervals.
    pub intervals: String,
    /// First-order indices with intervals.
    pub first: String,
    /// Total indices with intervals.
    pub total: String,
}

/// The anchors: the given car's nominal runs and its first design row.
fn anchors(nominal: &[Outputs], row0: &[Outputs]) -> BTreeMap<String, AnchorPoint> {
    POINTS
        .iter()
        .enumerate()
        .map(|(o, &op)| {
            let n = nominal[o];
            (
                op_key(op),
                AnchorPoint {
                    k_alpha: n.k_alpha,
                    k_beta: n.k_beta,
                    per_as: n.per_as,
                    per_es: n.per_es,
                    es_lead: n.lead(),
                    es_margin: n.margin(),
                    sample0_k_alpha: row0[o].k_alpha,
                    sample0_es_margin: row0[o].margin(),
                },
            )
        })
        .collect()
}

/// One prior's runs: nominal, Monte Carlo sample (A), the design's other
/// points. Returns (nominal, sample, design outputs).
type PriorRuns = (Vec<Outputs>, Vec<Vec<Outputs>>, Vec<Vec<Outputs>>);

fn run_prior(prior: &Prior, n_mc: usize, n: usize) -> Result<(PriorRuns, Design)> {
    let k = prior.inputs.len();
    let sample = Design::new(n_mc, k, SEED);
    let design = Design::new(n, k, SEED);
    debug_assert_eq!(design.a[..], sample.a[..n]);
    // The nominal car, the Monte Carlo sample (A of N_mc rows), then the
    // design's points after its A (a prefix of the sample).
    let mut points: Vec<Option<Vec<f64>>> = vec![None];
    points.extend(sample.a.iter().cloned().map(Some));
    points.extend(design.points().into_iter().skip(n).map(Some));
    let out = evaluate(prior, &points)?;
    let nominal = out[0].clone();
    let mc = out[1..=n_mc].to_vec();
    let design_out: Vec<Vec<Outputs>> = mc[..n].iter().chain(&out[1 + n_mc..]).cloned().collect();
    Ok(((nominal, mc, design_out), design))
}

/// The findings of one prior from its runs.
fn prior_findings(prior: &Prior, runs: &PriorRuns, design: &Design) -> PriorFindings {
    let (nominal, mc, design_out) = runs;
    let k = prior.inputs.len();
    let mut points = BTreeMap::new();
    for (o, &op) in POINTS.iter().enumerate() {
        let mut outputs = BTreeMap::new();
        for (name, key, f) in OUTPUTS {
            let mut v: Vec<f64> = mc.iter().map(|x| f(&x[o])).collect();
            let interval = Interval {
                nominal: f(&nominal[o]),
                p05: quantile(&mut v, 0.05),
                median: quantile(&mut v, 0.5),
                p95: quantile(&mut v, 0.95),
            };
            let y: Vec<f64> = design_out.iter().map(|x| f(&x[o])).collect();
            let s = design.indices(&y, BOOTSTRAP_DRAWS, 0.9, SEED + 1);
            let mut order: Vec<usize> = (0..k).collect();
            order.sort_by(|&a, &b| s.total[b].total_cmp(&s.total[a]));
            // The variance share of the single most distant A/B point.
            let ab = &y[..2 * design.n];
            let mean = ab.iter().sum::<f64>() / ab.len() as f64;
            let sq: Vec<f64> = ab.iter().map(|x| (x - mean).powi(2)).collect();
            let total_sq: f64 = sq.iter().sum();
            let top_share = sq.iter().copied().fold(0.0, f64::max) / total_sq;
            outputs.insert(
                key.to_string(),
                OutputFindings {
                    name: name.to_string(),
                    interval,
                    indices: prior
                        .inputs
                        .iter()
                        .enumerate()
                        .map(|(i, inp)| {
                            (
                                inp.key.to_string(),
                                Index {
                                    first: s.first[i],
                                    first_p05: s.first_interval[i].0,
                                    first_p95: s.first_interval[i].1,
                                    total: s.total[i],
                                    total_p05: s.total_interval[i].0,
                                    total_p95: s.total_interval[i].1,
                                },
                            )
                        })
                        .collect(),
                    sum_first: s.first.iter().sum(),
                    interaction_max: (0..k)
                        .map(|i| s.total[i] - s.first[i])
                        .fold(f64::NEG_INFINITY, f64::max),
                    top: short(prior.inputs[order[0]].key).into(),
                    top_total: s.total[order[0]],
                    second: short(prior.inputs[order[1]].key).into(),
                    second_total: s.total[order[1]],
                    top_point_variance_share: top_share,
                },
            );
        }
        let over: Vec<&Vec<Outputs>> = mc.iter().filter(|x| x[o].oversteers()).collect();
        let ahead = |x: &&Vec<Outputs>| x[o].lead() > 0.0;
        let extreme = mc
            .iter()
            .max_by(|a, b| a[o].margin().total_cmp(&b[o].margin()))
            .map(|x| x[o])
            .expect("a sample");
        let ka = &outputs["k_alpha"].interval;
        let kb = &outputs["k_beta"].interval;
        points.insert(
            op_key(op),
            PointFindings {
                label: op_label(op),
                cars: mc.len(),
                oversteer: over.len(),
                es_ahead: mc.iter().filter(ahead).count(),
                es_ahead_oversteer: over.iter().filter(|x| x[o].lead() > 0.0).count(),
                es_ahead_understeer: mc
                    .iter()
                    .filter(|x| !x[o].oversteers() && x[o].lead() > 0.0)
                    .count(),
                k_alpha_low: ka.p05 / ka.nominal - 1.0,
                k_alpha_high: ka.p95 / ka.nominal - 1.0,
                k_beta_low: kb.p05 / kb.nominal - 1.0,
                k_beta_high: kb.p95 / kb.nominal - 1.0,
                margin_max: extreme.margin(),
                margin_max_per_as: extreme.per_as,
                margin_max_per_es: extreme.per_es,
                outputs,
            },
        );
    }
    let (
        additive_sum_lo,
        additive_sum_hi,
        additive_interaction_max,
        additive_half_width_max,
        margin_sum_lo,
        margin_sum_hi,
        margin_interaction_max,
    ) = {
        let all: Vec<&OutputFindings> = points.values().flat_map(|p| p.outputs.values()).collect();
        let additive: Vec<&&OutputFindings> = all
            .iter()
            .filter(|x| !x.name.starts_with("ES margin"))
            .collect();
        let margin: Vec<&&OutputFindings> = all
            .iter()
            .filter(|x| x.name.starts_with("ES margin"))
            .collect();
        let lo = |v: &[&&OutputFindings], f: &dyn Fn(&OutputFindings) -> f64| {
            v.iter().map(|x| f(x)).fold(f64::INFINITY, f64::min)
        };
        let hi = |v: &[&&OutputFindings], f: &dyn Fn(&OutputFindings) -> f64| {
            v.iter().map(|x| f(x)).fold(f64::NEG_INFINITY, f64::max)
        };
        let half_width = additive
            .iter()
            .flat_map(|x| x.indices.values())
            .flat_map(|i| {
                [
                    (i.first_p95 - i.first_p05) / 2.0,
                    (i.total_p95 - i.total_p05) / 2.0,
                ]
            })
            .fold(0.0, f64::max);
        (
            lo(&additive, &|x| x.sum_first),
            hi(&additive, &|x| x.sum_first),
            hi(&additive, &|x| x.interaction_max),
            half_width,
            lo(&margin, &|x| x.sum_first),
            hi(&margin, &|x| x.sum_first),
            hi(&margin, &|x| x.interaction_max),
        )
    };
    PriorFindings {
        name: prior.name.to_string(),
        n_mc: mc.len(),
        n_sobol: design.n,
        design_points: design.n * (k + 2),
        points,
        additive_sum_lo,
        additive_sum_hi,
        additive_interaction_max,
        additive_half_width_max,
        margin_sum_lo,
        margin_sum_hi,
        margin_interaction_max,
    }
}

/// The sample file of one prior: every design point with its outputs.
fn samples_csv(prior: &Prior, n_mc: usize, n: usize, runs: &PriorRuns) -> String {
    let (_, mc, design_out) = runs;
    let k = prior.inputs.len();
    let sample = Design::new(n_mc, k, SEED);
    let design = Design::new(n, k, SEED);
    let mut header: Vec<String> = vec!["matrix".into(), "row".into()];
    header.extend(prior.inputs.iter().map(|i| i.key.to_string()));
    for op in POINTS {
        for (_, key, _) in OUTPUTS {
            header.push(format!("{key}_v{}_r{}", op.speed_mps, op.radius_m));
        }
    }
    let matrices: Vec<String> = ["A".to_string(), "B".to_string()]
        .into_iter()
        .chain(prior.inputs.iter().map(|i| format!("AB_{}", i.key)))
        .collect();
    let pts = design.points();
    let mut rows = Vec::new();
    let mut push = |matrix: usize, row: usize, u: &[f64], y: &[Outputs]| {
        let mut r = vec![matrices[matrix].clone(), row.to_string()];
        r.extend(prior.inputs.iter().zip(u).map(|(i, &u)| num(i.at(u))));
        for yo in y {
            r.extend(OUTPUTS.iter().map(|(_, _, f)| num(f(yo))));
        }
        rows.push(r);
    };
    for (j, (u, y)) in sample.a.iter().zip(mc).enumerate() {
        push(0, j, u, y);
    }
    for (j, (u, y)) in pts.iter().zip(design_out).enumerate().skip(n) {
        push(j / n, j % n, u, y);
    }
    csv_text(&header, &rows)
}

const TITLE: &str = "How sure are k and ES's lead? Monte Carlo and Sobol' indices";
const TEMPLATE: &str = include_str!("uncertainty.md");

/// Builds the report.
pub fn report(size: Size) -> Result<Report> {
    let (n_mc, n) = (mc_rows(size), sobol_rows(size));
    let k = INPUTS.len();
    if size == Size::Quick {
        // The nominal car and the design's first row: what keys.csv checks.
        let design = Design::new(1, k, SEED);
        let out = evaluate(&PRIORS[0], &[None, Some(design.a[0].clone())])?;
        return Ok(Report::quick(
            "uncertainty",
            TITLE,
            &anchors(&out[0], &out[1]),
        ));
    }
    let (car_runs, car_design) = run_prior(&PRIORS[0], n_mc, n)?;
    let (pop_runs, pop_design) = run_prior(&PRIORS[1], n_mc, n)?;
    let (settle_k, settle_lead) = settling(&car_runs)?;
    let car_f = prior_findings(&PRIORS[0], &car_runs, &car_design);
    let pop_f = prior_findings(&PRIORS[1], &pop_runs, &pop_design);

    let mut files = Vec::new();
    let tables = result_tables(&car_f, &pop_f, inputs_table(), &mut files);
    files.push((
        "samples.csv".into(),
        samples_csv(&PRIORS[0], n_mc, n, &car_runs),
    ));
    files.push((
        "samples_population.csv".into(),
        samples_csv(&PRIORS[1], n_mc, n, &pop_runs),
    ));
    let runs = (1 + n_mc + n * (k + 1) + 1) * 2 * POINTS.len() * PRIORS.len() - 2 * POINTS.len();
    let findings = Findings {
        anchors: anchors(&car_runs.0, &car_runs.2[0]),
        seed: SEED,
        runs,
        duration_s: DURATION_S,
        dt_s: DT_S,
        population_dt_s: PRIORS[1].dt_s,
        window_s: DURATION_S - STEADY_AFTER_S,
        batch: crate::pipeline::MAX_BATCH,
        bootstrap_draws: BOOTSTRAP_DRAWS,
        settle_k_alpha: settle_k,
        settle_lead,
        car: car_f,
        population: pop_f,
        tables,
    };
    let markdown = placeholders::render(
        "uncertainty",
        TEMPLATE,
        &findings,
        &[
            ("table_inputs", findings.tables.inputs.clone()),
            ("table_intervals", findings.tables.intervals.clone()),
            ("table_first", findings.tables.first.clone()),
            ("table_total", findings.tables.total.clone()),
        ],
    )?;
    Ok(Report::from_findings(
        "uncertainty",
        markdown,
        files,
        &findings,
    ))
}

/// The nominal car's largest change of kα (relative) and of ES's lead on
/// running 30 s at 1 ms instead of the runs' setting.
fn settling(car_runs: &PriorRuns) -> Result<(f64, f64)> {
    let long = evaluate_with(&PRIORS[0], &[None], |p| {
        p.duration_s = 30.0;
        p.steady_after_s = 15.0;
        p.dt_s = 0.001;
    })?;
    let nominal = &car_runs.0;
    let settle_k = (0..POINTS.len())
        .map(|o| (nominal[o].k_alpha / long[0][o].k_alpha - 1.0).abs())
        .fold(0.0, f64::max);
    let settle_lead = (0..POINTS.len())
        .map(|o| (nominal[o].lead() - long[0][o].lead()).abs())
        .fold(0.0, f64::max);
    Ok((settle_k, settle_lead))
}

/// The inputs of both priors, markdown.
fn inputs_table() -> String {
    let inputs_md: Vec<Vec<String>> = INPUTS
        .iter()
        .zip(&WIDE_INPUTS)
        .map(|(a, b)| {
            let u = |i: &Input| {
                let scale = if i.key.ends_with("per_rad") {
                    1e-3
                } else {
                    1.0
                };
                format!(
                    "U({}, {})",
                    fixed(i.low * scale, 2),
                    fixed(i.high * scale, 2)
                )
            };
            vec![
                a.name.to_string(),
                u(a),
                a.why.to_string(),
                u(b),
                b.why.to_string(),
            ]
        })
        .collect();
    md_table(
        &[
            "input",
            "a given car",
            "why",
            "a population across neutral steer",
            "why",
        ],
        &inputs_md,
    )
}

/// The intervals and the Sobol' indices of both priors as tables (with
/// `inputs`, the inputs table), and intervals.csv and indices.csv.
fn result_tables(
    car_f: &PriorFindings,
    pop_f: &PriorFindings,
    inputs: String,
    files: &mut Vec<(String, String)>,
) -> Tables {
    let mut interval_rows = Vec::new();
    let mut index_rows = Vec::new();
    let mut first_md = Vec::new();
    let mut total_md = Vec::new();
    for (prior, f) in PRIORS.iter().zip([car_f, pop_f]) {
        for op in POINTS {
            let p = &f.points[&op_key(op)];
            for (_, key, _) in OUTPUTS {
                let o = &p.outputs[key];
                let i = &o.interval;
                interval_rows.push(vec![
                    prior.name.to_string(),
                    p.label.clone(),
                    o.name.clone(),
                    fixed(i.nominal, 5),
                    fixed(i.median, 5),
                    fixed(i.p05, 5),
                    fixed(i.p95, 5),
                ]);
                let mut first = vec![prior.name.to_string(), p.label.clone(), o.name.clone()];
                let mut total = first.clone();
                for inp in prior.inputs {
                    let x = &o.indices[inp.key];
                    index_rows.push(vec![
                        prior.key.to_string(),
                        p.label.clone(),
                        o.name.clone(),
                        inp.key.to_string(),
                        num(x.first),
                        num(x.first_p05),
                        num(x.first_p95),
                        num(x.total),
                        num(x.total_p05),
                        num(x.total_p95),
                    ]);
                    let cell = |v: f64, lo: f64, hi: f64| {
                        format!("{} [{}, {}]", fixed(v, 2), fixed(lo, 2), fixed(hi, 2))
                    };
                    first.push(cell(x.first, x.first_p05, x.first_p95));
                    total.push(cell(x.total, x.total_p05, x.total_p95));
                }
                first.push(fixed(o.sum_first, 2));
                first_md.push(first);
                total_md.push(total);
            }
        }
    }
    files.push((
        "intervals.csv".into(),
        csv_text(
            &[
                "prior",
                "operating_point",
                "output",
                "nominal",
                "median",
                "p05",
                "p95",
            ],
            &interval_rows,
        ),
    ));
    files.push((
        "indices.csv".into(),
        csv_text(
            &[
                "prior",
                "operating_point",
                "output",
                "input",
                "first_order",
                "first_order_p05",
                "first_order_p95",
                "total",
                "total_p05",
                "total_p95",
            ],
            &index_rows,
        ),
    ));
    let mut h = vec![
        "prior".to_string(),
        "operating point".into(),
        "output".into(),
    ];
    h.extend(INPUTS.iter().map(|i| short(i.key).to_string()));
    let mut h_first = h.clone();
    h_first.push("Σ S_i".into());
    Tables {
        inputs,
        intervals: md_table(
            &[
                "prior",
                "operating point",
                "output",
                "nominal car",
                "median",
                "5 %",
                "95 %",
            ],
            &interval_rows,
        ),
        first: md_table(&h_first, &first_md),
        total: md_table(&h, &total_md),
    }
}

/// Short input name for table columns.
fn short(key: &str) -> &'static str {
    match key {
        "mass_kg" => "mass",
        "cg_ahead_of_rear_m" => "CG position",
        "front_stiffness_n_per_rad" => "front C_α",
        "rear_stiffness_n_per_rad" => "rear C_α",
        _ => "μ",
    }
}
