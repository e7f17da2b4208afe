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

use std::fmt::Write as _;

use crate::analysis::sensitivity::{quantile, Design, Indices};
use crate::analysis::Summary;
use crate::format::{csv_text, fixed, md_table, num};
use crate::kinematics::geometry::GeometryKind;
use crate::Result;

use super::vehicles::{
    load_sensitive, VehicleParams, CAR_CF, CAR_CR, CAR_FZ_FRONT_N, CAR_FZ_REAR_N,
};
use super::{run_batched, Report, Size};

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

/// The inputs, independent and uniform, centred on the reference car.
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

/// The car at unit point `u` (one value per [`INPUTS`] entry) in geometry
/// `kind` at operating point `op`; `None` for the nominal car (each input
/// at the centre of its range, the reference car at μ = 0.8).
pub fn car(u: Option<&[f64]>, kind: GeometryKind, op: OperatingPoint) -> VehicleParams {
    let x: Vec<f64> = INPUTS
        .iter()
        .enumerate()
        .map(|(i, inp)| inp.at(u.map_or(0.5, |u| u[i])))
        .collect();
    let mut p = VehicleParams::car(kind, op.speed_mps, &format!("Radius({:?})", op.radius_m));
    p.mass_kg = x[0];
    p.yaw_inertia_kgm2 *= x[0] / 1500.0;
    p.cg_ahead_of_rear_m = x[1];
    p.front_tyre = load_sensitive("Fiala", x[2], CAR_FZ_FRONT_N);
    p.rear_tyre = load_sensitive("Fiala", x[3], CAR_FZ_REAR_N);
    p.mu = x[4];
    p.cg_height_m = CG_HEIGHT_M;
    p.duration_s = DURATION_S;
    p.steady_after_s = STEADY_AFTER_S;
    p.dt_s = DT_S;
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
}

/// The outputs at every unit point (`None` the nominal car), at every
/// operating point: `result[point][op]`.
pub fn evaluate(points: &[Option<Vec<f64>>]) -> Result<Vec<Vec<Outputs>>> {
    evaluate_with(points, |_| {})
}

/// As [`evaluate`], with each run's parameters edited by `edit`.
fn evaluate_with(
    points: &[Option<Vec<f64>>],
    edit: impl Fn(&mut VehicleParams),
) -> Result<Vec<Vec<Outputs>>> {
    let mut scen = Vec::with_capacity(points.len() * POINTS.len() * 2);
    for (j, u) in points.iter().enumerate() {
        for (o, &op) in POINTS.iter().enumerate() {
            for kind in [GeometryKind::Ackermann, GeometryKind::Explicit] {
                let mut p = car(u.as_deref(), kind, op);
                edit(&mut p);
                scen.push(p.scenario(&format!("mc_{j}_{o}_{}", kind.name()))?);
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
        "ES margin over AS, 1 − |PER_ES|/|PER_AS|",
        "es_margin",
        Outputs::margin,
    ),
    (
        "ES lead over AS, |PER_AS| − |PER_ES|",
        "es_lead",
        Outputs::lead,
    ),
];

fn op_label(op: OperatingPoint) -> String {
    format!("V = {} m/s, R = {} m", op.speed_mps, op.radius_m)
}

/// Builds the report.
pub fn report(size: Size) -> Result<Report> {
    let mut rep = Report {
        name: "uncertainty".into(),
        ..Default::default()
    };
    let (n_mc, n) = (mc_rows(size), sobol_rows(size));
    let k = INPUTS.len();
    let sample = Design::new(n_mc, k, SEED);
    let design = Design::new(n, k, SEED);
    debug_assert_eq!(design.a[..], sample.a[..n]);
    // The nominal car, the Monte Carlo sample (A of N_mc rows), then the
    // design's points after its A (a prefix of the sample).
    let mut points: Vec<Option<Vec<f64>>> = vec![None];
    points.extend(sample.a.iter().cloned().map(Some));
    points.extend(design.points().into_iter().skip(n).map(Some));
    let out = evaluate(&points)?;
    let nominal = &out[0];
    let mc = &out[1..=n_mc];
    let design_out: Vec<Vec<Outputs>> = mc[..n].iter().chain(&out[1 + n_mc..]).cloned().collect();
    // Settling: the nominal car at 30 s and 1 ms against the runs' setting.
    let long = evaluate_with(&[None], |p| {
        p.duration_s = 30.0;
        p.steady_after_s = 15.0;
        p.dt_s = 0.001;
    })?;
    let settle_k = (0..POINTS.len())
        .map(|o| (nominal[o].k_alpha / long[0][o].k_alpha - 1.0).abs())
        .fold(0.0, f64::max);
    let settle_margin = (0..POINTS.len())
        .map(|o| (nominal[o].margin() - long[0][o].margin()).abs())
        .fold(0.0, f64::max);

    // Keys: the nominal car, and the first design row (a prefix at every size).
    for (o, op) in POINTS.iter().enumerate() {
        let tag = format!("v{}_r{}", op.speed_mps, op.radius_m);
        for (_, key, f) in OUTPUTS {
            rep.keys
                .push((format!("nominal_{tag}_{key}"), f(&nominal[o])));
        }
        rep.keys
            .push((format!("sample0_{tag}_k_alpha"), design_out[0][o].k_alpha));
        rep.keys.push((
            format!("sample0_{tag}_es_margin"),
            design_out[0][o].margin(),
        ));
    }

    // Monte Carlo: the rows of A.
    let mut interval_rows = Vec::new();
    let mut intervals = Vec::new();
    for (o, &op) in POINTS.iter().enumerate() {
        for (name, key, f) in OUTPUTS {
            let mut v: Vec<f64> = mc.iter().map(|x| f(&x[o])).collect();
            let (lo, med, hi) = (
                quantile(&mut v, 0.05),
                quantile(&mut v, 0.5),
                quantile(&mut v, 0.95),
            );
            intervals.push((o, key, lo, med, hi, f(&nominal[o])));
            interval_rows.push(vec![
                op_label(op),
                name.to_string(),
                fixed(f(&nominal[o]), 5),
                fixed(med, 5),
                fixed(lo, 5),
                fixed(hi, 5),
            ]);
        }
    }
    let interval_header = [
        "operating point",
        "output",
        "nominal car",
        "median",
        "5 %",
        "95 %",
    ];
    rep.files.push((
        "intervals.csv".into(),
        csv_text(
            &[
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
    let es_ahead: Vec<usize> = (0..POINTS.len())
        .map(|o| mc.iter().filter(|x| x[o].margin() > 0.0).count())
        .collect();

    // Sobol' indices over the whole design.
    let mut indices: Vec<(usize, &str, &str, Indices)> = Vec::new();
    for (o, _) in POINTS.iter().enumerate() {
        for (name, key, f) in OUTPUTS {
            let y: Vec<f64> = design_out.iter().map(|x| f(&x[o])).collect();
            indices.push((o, name, key, design.indices(&y, 500, 0.9, SEED + 1)));
        }
    }
    let mut index_rows = Vec::new();
    let mut index_md = Vec::new();
    for (o, name, _, s) in &indices {
        let mut md_row = vec![op_label(POINTS[*o]), name.to_string()];
        for (i, inp) in INPUTS.iter().enumerate() {
            index_rows.push(vec![
                op_label(POINTS[*o]),
                name.to_string(),
                inp.key.to_string(),
                num(s.first[i]),
                num(s.first_interval[i].0),
                num(s.first_interval[i].1),
                num(s.total[i]),
                num(s.total_interval[i].0),
                num(s.total_interval[i].1),
            ]);
            md_row.push(format!(
                "{} ({})",
                fixed(s.first[i], 2),
                fixed(s.total[i], 2)
            ));
        }
        md_row.push(fixed(s.first.iter().sum::<f64>(), 2));
        index_md.push(md_row);
    }
    rep.files.push((
        "indices.csv".into(),
        csv_text(
            &[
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
    // Every design point with its outputs.
    let mut sample_header: Vec<String> = vec!["matrix".into(), "row".into()];
    sample_header.extend(INPUTS.iter().map(|i| i.key.to_string()));
    for op in POINTS {
        for (_, key, _) in OUTPUTS {
            sample_header.push(format!("{key}_v{}_r{}", op.speed_mps, op.radius_m));
        }
    }
    let matrices: Vec<String> = ["A".to_string(), "B".to_string()]
        .into_iter()
        .chain(INPUTS.iter().map(|i| format!("AB_{}", i.key)))
        .collect();
    let sample_rows: Vec<Vec<String>> = points[1..]
        .iter()
        .zip(&out[1..])
        .enumerate()
        .map(|(j, (u, y))| {
            let u = u.as_ref().expect("design point");
            let (matrix, row) = if j < n_mc {
                (0, j)
            } else {
                (1 + (j - n_mc) / n, (j - n_mc) % n)
            };
            let mut row = vec![matrices[matrix].clone(), row.to_string()];
            row.extend(INPUTS.iter().zip(u).map(|(i, &u)| num(i.at(u))));
            for yo in y {
                row.extend(OUTPUTS.iter().map(|(_, _, f)| num(f(yo))));
            }
            row
        })
        .collect();
    rep.files
        .push(("samples.csv".into(), csv_text(&sample_header, &sample_rows)));

    // The report.
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# How sure are k and ES's lead? Monte Carlo and Sobol' indices\n"
    );
    let _ = writeln!(md, "The reference car of `slip_percentage.md` (L = 2.6 m, track 1.5 m) with load-sensitive Fiala tyres (C_α at the reference car's static wheel loads, Pacejka's load law, so mass and CG move the stiffness) and a CG {CG_HEIGHT_M} m high (lateral load transfer), built as AS (rear drive) and ES (all-wheel drive) by the rule of `validate::vehicles`, on steady turns at two operating points: {} (ES's largest lead in `geometry_ranking.md`) and {}, both at a nominal 3.2 m/s² (0.33 g). Five inputs are uncertain, independent and uniform:\n", op_label(POINTS[0]), op_label(POINTS[1]));
    let inp_rows: Vec<Vec<String>> = INPUTS
        .iter()
        .map(|i| {
            let scale = if i.key.ends_with("per_rad") {
                1e-3
            } else {
                1.0
            };
            vec![
                i.name.to_string(),
                format!(
                    "U({}, {})",
                    fixed(i.low * scale, 2),
                    fixed(i.high * scale, 2)
                ),
                i.why.to_string(),
            ]
        })
        .collect();
    md.push_str(&md_table(&["input", "distribution", "why"], &inp_rows));
    let _ = writeln!(md, "\nSeeded pseudo-random samples (seed {SEED}, `analysis::sensitivity`): the Monte Carlo sample is N = {n_mc} cars (the A matrix of a Saltelli design); the Sobol' indices come from the design of its first N = {n} rows, with B and the {k} matrices A_B⁽ⁱ⁾, {} points. Each car runs as AS and ES at both points: {} rapier runs of {DURATION_S} s at dt = {DT_S} s, means over the last {} s, up to {} vehicles to a rapier world. Settling: against 30 s at 1 ms, the nominal car's kα moves by {:.2} % and its margin by {:.1e}. Regenerated by `cosim validate`.\n", n * (k + 2), (n_mc + n * (k + 1) + 1) * 2 * POINTS.len(), DURATION_S - STEADY_AFTER_S, crate::pipeline::MAX_BATCH, 100.0 * settle_k, settle_margin);
    let _ = writeln!(md, "## Findings\n");
    let iv = |o: usize, key: &str| {
        intervals
            .iter()
            .find(|x| x.0 == o && x.1 == key)
            .map(|x| (x.2, x.3, x.4, x.5))
            .expect("every output has an interval")
    };
    for (o, &op) in POINTS.iter().enumerate() {
        let (ka, kb, m) = (iv(o, "k_alpha"), iv(o, "k_beta"), iv(o, "es_margin"));
        let _ = writeln!(md, "- **{}**: kα 90 % interval {}–{} (nominal {}, {:+.0} %/{:+.0} %), kβ {}–{} (nominal {}, {:+.0} %/{:+.0} %). ES's margin over AS by |PER| {}–{} % (median {} %, nominal {} %); ES is ahead in {} of {n_mc} cars.",
            op_label(op),
            fixed(ka.0, 4), fixed(ka.2, 4), fixed(ka.3, 4), 100.0 * (ka.0 / ka.3 - 1.0), 100.0 * (ka.2 / ka.3 - 1.0),
            fixed(kb.0, 4), fixed(kb.2, 4), fixed(kb.3, 4), 100.0 * (kb.0 / kb.3 - 1.0), 100.0 * (kb.2 / kb.3 - 1.0),
            fixed(100.0 * m.0, 1), fixed(100.0 * m.2, 1), fixed(100.0 * m.1, 1), fixed(100.0 * m.3, 1),
            es_ahead[o]);
    }
    for (o, &op) in POINTS.iter().enumerate() {
        let parts: Vec<String> = indices
            .iter()
            .filter(|x| x.0 == o)
            .map(|(_, name, _, s)| {
                let mut order: Vec<usize> = (0..k).collect();
                order.sort_by(|&a, &b| s.total[b].total_cmp(&s.total[a]));
                format!(
                    "{name}: {} (S_T {}), then {} ({})",
                    short(INPUTS[order[0]].key),
                    fixed(s.total[order[0]], 2),
                    short(INPUTS[order[1]].key),
                    fixed(s.total[order[1]], 2)
                )
            })
            .collect();
        let _ = writeln!(
            md,
            "- **What drives them, {}** (largest total Sobol' index first): {}.",
            op_label(op),
            parts.join("; ")
        );
    }
    // Additivity: Σ S_i and the largest S_Ti − S_i, for every output but
    // the relative margin, and for the margin on its own.
    let additivity = |margin: bool| {
        let sel: Vec<&Indices> = indices
            .iter()
            .filter(|x| (x.2 == "es_margin") == margin)
            .map(|x| &x.3)
            .collect();
        let sums: Vec<f64> = sel.iter().map(|s| s.first.iter().sum()).collect();
        let inter = sel
            .iter()
            .flat_map(|s| (0..k).map(move |i| s.total[i] - s.first[i]))
            .fold(f64::NEG_INFINITY, f64::max);
        (
            sums.iter().copied().fold(f64::INFINITY, f64::min),
            sums.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            inter,
        )
    };
    let (lo, hi, inter) = additivity(false);
    let half_width = indices
        .iter()
        .filter(|x| x.2 != "es_margin")
        .flat_map(|x| {
            let s = &x.3;
            s.first_interval
                .iter()
                .chain(&s.total_interval)
                .map(|(a, b)| (b - a) / 2.0)
        })
        .fold(0.0, f64::max);
    let (mlo, mhi, minter) = additivity(true);
    let extreme = mc
        .iter()
        .max_by(|a, b| a[1].margin().total_cmp(&b[1].margin()))
        .map(|x| x[1]);
    let _ = writeln!(md, "- **k and PER are nearly additive in the inputs:** Σ S_i = {}–{} (1 for an additive model; the 90 % bootstrap intervals of these indices are at most ± {} at N = {n}, `uncertainty/indices.csv`) and S_Ti − S_i ≤ {}. **The relative margin is not:** Σ S_i = {}–{}, S_Ti − S_i up to {}. Its spread comes from near-neutral cars (CG toward the rear axle, stiff front and soft rear tyres), where both PERs pass near zero and 1 − |PER_ES|/|PER_AS| is ill-conditioned{}. The absolute lead |PER_AS| − |PER_ES| is well conditioned and additive; judge ES's advantage by it, or by the error per 100 m, near neutral.", fixed(lo, 2), fixed(hi, 2), fixed(half_width, 2), fixed(inter, 2), fixed(mlo, 2), fixed(mhi, 2), fixed(minter, 2), extreme.map_or(String::new(), |e| format!(" (the largest margin of the sample at {}, {} %, has PER AS {} against ES {})", op_label(POINTS[1]), fixed(100.0 * e.margin(), 1), fixed(e.per_as, 4), fixed(e.per_es, 4))));
    let _ = writeln!(md, "\n**What a reviewer would ask next.** (1) Correlated inputs: payload moves mass and CG together and tyre stiffness follows pressure on both axles; Sobol' indices assume independence, and a correlated design (Kucherenko et al. 2012) would change the shares. (2) Distributions from data: measured spreads of C_α for one tyre line, of payload for one fleet. (3) Convergence: indices from a quasi-random (Sobol' sequence) design at 2–4× N, to show their bootstrap intervals shrink as 1/√N. (4) The loader: the same analysis for the articulated LHD with bucket load, where the balance itself (and with it the sign of ES's margin, `geometry_ranking.md`) is uncertain. (5) Transient manoeuvres and closed-loop path following, where k is not one number.\n");
    let _ = writeln!(md, "## 90 % intervals (Monte Carlo, N = {n_mc})\n");
    md.push_str(&md_table(&interval_header, &interval_rows));
    let _ = writeln!(md, "\n## Sobol' indices: first order (total)\n");
    let mut h = vec!["operating point".to_string(), "output".into()];
    h.extend(INPUTS.iter().map(|i| short(i.key).to_string()));
    h.push("Σ S_i".into());
    md.push_str(&md_table(&h, &index_md));
    let _ = writeln!(md, "\nEstimators: S_i by Saltelli et al. (2010), S_Ti by Jansen (1999), on outputs centred by their mean; 90 % intervals by a bootstrap of the {n} rows (500 draws) in `uncertainty/indices.csv`. The estimator is checked against the Ishigami function's closed-form indices (`analysis::sensitivity` tests).\n\nData: `uncertainty/samples.csv` (every design point, inputs and outputs), `uncertainty/intervals.csv`, `uncertainty/indices.csv`.");
    rep.markdown = md;
    Ok(rep)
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
