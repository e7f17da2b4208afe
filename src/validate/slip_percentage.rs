//! slip_percentage.md: is slip a fixed percentage of the steering angle?

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use crate::Result;

use super::placeholders;
use super::predictors::{AnchorTurn, OosFindings};
use super::vehicles::{
    load_sensitive, VehicleParams, CAR_CF, CAR_CR, CAR_FZ_FRONT_N, CAR_FZ_REAR_N,
};
use super::{mean_cv, run_all, Report, Size};
use crate::analysis::Summary;
use crate::format::{csv_text, fixed, md_table};
use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::{per_general, per_k};
use crate::report::plot::{panels_to_svg, Chart, Series};
use crate::scenario::file::TyreFile;
use crate::scenario::SteeringFile;

struct Case {
    group: &'static str,
    label: String,
    x: f64,
    params: VehicleParams,
}

/// Load-sensitive Fiala tyres of the reference car, front and rear.
fn fiala() -> (TyreFile, TyreFile) {
    (
        load_sensitive(TyreFile::fiala, CAR_CF, CAR_FZ_FRONT_N),
        load_sensitive(TyreFile::fiala, CAR_CR, CAR_FZ_REAR_N),
    )
}

/// Magic Formula with slope `c` at zero slip at nominal load `fz` (C = 1.3,
/// E = −0.5): the same B·C·D as the legacy B = c/(1.3 fz) at μ = 1.
pub(super) fn magic(c: f64, fz: f64) -> TyreFile {
    TyreFile::MagicFormula {
        cornering_stiffness_n_per_rad: Some(c),
        b: None,
        c: 1.3,
        e: -0.5,
        nominal_load_n: Some(fz),
        peak_load_ratio: None,
        relaxation_length_m: 0.0,
    }
}

/// The constant-C_α linear tyres the reports used before load-sensitive
/// tyres, front and rear: the comparison for what changed.
fn constant_linear() -> (TyreFile, TyreFile) {
    (
        TyreFile::linear(CAR_CF, None),
        TyreFile::linear(CAR_CR, None),
    )
}

fn cases(size: Size) -> Vec<Case> {
    let base = |v: f64, steering| VehicleParams::car(GeometryKind::Ackermann, v, steering);
    let mut c = Vec::new();
    // The anchor: V = 8 m/s on R = 40 m, linear tyres, μ = 1.
    for r in size.pick(
        vec![10.0, 15.0, 20.0, 30.0, 40.0, 60.0, 80.0, 120.0],
        vec![40.0],
    ) {
        c.push(Case {
            group: "A: steering angle at V = 8 m/s",
            label: format!("R = {r} m"),
            x: r,
            params: base(8.0, SteeringFile::Radius(r)),
        });
    }
    let gamma_fixed = (2.6f64 / 40.0).atan().to_degrees();
    for v in size.pick(vec![1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0], vec![4.0, 8.0]) {
        c.push(Case {
            group: "B: speed at γ = 3.72°",
            label: format!("V = {v} m/s"),
            x: v,
            params: base(v, SteeringFile::AngleDeg(gamma_fixed)),
        });
    }
    for mu in size.pick(vec![0.2, 0.3, 0.5, 0.8, 1.0], vec![]) {
        let mut p = base(8.0, SteeringFile::Radius(40.0));
        (p.front_tyre, p.rear_tyre) = fiala();
        p.mu = mu;
        c.push(Case {
            group: "C: friction (Fiala tyres)",
            label: format!("μ = {mu}"),
            x: mu,
            params: p,
        });
    }
    for scale in size.pick(vec![0.7, 1.0, 1.3, 1.6], vec![1.6]) {
        let mut p = base(8.0, SteeringFile::Radius(40.0));
        p.mass_kg *= scale;
        p.yaw_inertia_kgm2 *= scale;
        c.push(Case {
            group: "D: load",
            label: format!("m = {} kg", p.mass_kg),
            x: p.mass_kg,
            params: p,
        });
    }
    for x in size.pick(vec![0.9, 1.17, 1.43, 1.7], vec![]) {
        let mut p = base(8.0, SteeringFile::Radius(40.0));
        p.cg_ahead_of_rear_m = x;
        c.push(Case {
            group: "E: CG position",
            label: format!("x_cg = {x} m"),
            x,
            params: p,
        });
    }
    for h in size.pick(vec![0.0, 0.3, 0.55, 0.8], vec![0.8]) {
        let mut p = base(8.0, SteeringFile::Radius(40.0));
        p.cg_height_m = h;
        c.push(Case {
            group: "G: CG height (load transfer)",
            label: format!("h = {h} m"),
            x: h,
            params: p,
        });
    }
    let (fzf, fzr) = (CAR_FZ_FRONT_N, CAR_FZ_REAR_N);
    for (v, r) in size.pick(vec![(8.0, 40.0), (12.0, 25.0)], vec![]) {
        for (name, ft, rt) in [
            (
                "linear",
                load_sensitive(TyreFile::linear, CAR_CF, fzf),
                load_sensitive(TyreFile::linear, CAR_CR, fzr),
            ),
            ("fiala", fiala().0, fiala().1),
            ("magic formula", magic(CAR_CF, fzf), magic(CAR_CR, fzr)),
        ] {
            let mut p = base(v, SteeringFile::Radius(r));
            p.front_tyre = ft;
            p.rear_tyre = rt;
            c.push(Case {
                group: "F: tyre model",
                label: format!("{name}, V = {v} m/s, R = {r} m"),
                x: v,
                params: p,
            });
        }
    }
    c
}

/// Sweeps D (load), E (CG) and G (CG height) again with the constant-C_α
/// linear tyres the reports used before: not part of the fits, only the
/// comparison of what load-sensitive tyres changed.
fn constant_c_cases(size: Size) -> Vec<Case> {
    cases(size)
        .into_iter()
        .filter(|c| ['D', 'E', 'G'].iter().any(|g| c.group.starts_with(*g)))
        .map(|mut c| {
            (c.params.front_tyre, c.params.rear_tyre) = constant_linear();
            c
        })
        .collect()
}

/// The LHD of `mine_turn.ron` on uniform ground of its default μ (wet
/// concrete), at several speeds on its R = 15 m turn: the physically
/// consistent percentages of the vehicle class the paper's kα = 66.19 %,
/// kβ = 16.62 % come from. Rows: speed (m/s) and its summary.
/// With `constant_c` the tyres lose their load law (C_α fixed at its
/// nominal value), as the LHD ran before load-sensitive tyres.
fn lhd(scenarios_dir: &Path, size: Size, constant_c: bool) -> Result<Vec<(f64, Summary)>> {
    let base = crate::scenario::load(&scenarios_dir.join("mine_turn.ron"))?;
    let strip = |t: &mut TyreFile| match t {
        TyreFile::Linear {
            nominal_load_n,
            peak_load_ratio,
            ..
        }
        | TyreFile::Fiala {
            nominal_load_n,
            peak_load_ratio,
            ..
        }
        | TyreFile::MagicFormula {
            nominal_load_n,
            peak_load_ratio,
            ..
        } => {
            *nominal_load_n = None;
            *peak_load_ratio = None;
        }
        TyreFile::FrictionCurve { .. } => {}
    };
    let speeds = size.pick(vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0], vec![4.0]);
    let scen = speeds
        .iter()
        .map(|&v| {
            base.edited(|f| {
                f.name = format!("lhd_{v}");
                if constant_c {
                    strip(&mut f.vehicle.front_tyre);
                    strip(&mut f.vehicle.rear_tyre);
                }
                f.terrain.patches.clear();
                f.driver.speed = crate::physics::driver::SpeedSpec::Constant(v);
                f.start.speed_mps = None;
                f.duration_s = 40.0;
                f.analysis.steady_after_s = Some(20.0);
            })
        })
        .collect::<std::result::Result<Vec<_>, _>>()?;
    let res = run_all(&scen)?;
    Ok(speeds.iter().copied().zip(res).collect())
}

/// The spread of k over one sweep.
#[derive(Debug, Clone, Serialize)]
pub struct Spread {
    /// Runs in the sweep.
    pub runs: usize,
    /// Smallest kα.
    pub ka_lo: f64,
    /// Largest kα.
    pub ka_hi: f64,
    /// Mean kα.
    pub ka_mean: f64,
    /// Coefficient of variation of kα.
    pub ka_cv: f64,
    /// Smallest kβ.
    pub kb_lo: f64,
    /// Largest kβ.
    pub kb_hi: f64,
    /// Mean kβ.
    pub kb_mean: f64,
    /// Coefficient of variation of kβ.
    pub kb_cv: f64,
}

impl Spread {
    fn of(ks: &[(f64, f64)]) -> Self {
        let ka: Vec<f64> = ks.iter().map(|x| x.0).collect();
        let kb: Vec<f64> = ks.iter().map(|x| x.1).collect();
        let (ka_mean, ka_cv) = mean_cv(&ka);
        let (kb_mean, kb_cv) = mean_cv(&kb);
        let lo = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Self {
            runs: ks.len(),
            ka_lo: lo(&ka),
            ka_hi: hi(&ka),
            ka_mean,
            ka_cv,
            kb_lo: lo(&kb),
            kb_hi: hi(&kb),
            kb_mean,
            kb_cv,
        }
    }
}

/// A sweep with load-sensitive tyres beside the same runs with constant C_α.
#[derive(Debug, Clone, Serialize)]
pub struct AgainstConstant {
    /// Load-sensitive tyres (the default).
    pub load_sensitive: Spread,
    /// Constant C_α.
    pub constant_c: Spread,
}

/// One friction level of sweep C.
#[derive(Debug, Clone, Serialize)]
pub struct FrictionPoint {
    /// Ground μ.
    pub mu: f64,
    /// kα relative to μ = 1, minus 1.
    pub k_alpha_change: f64,
    /// a_y / μg.
    pub grip_use: f64,
}

/// One of the anchor runs: k with load-sensitive tyres and kα with constant C_α.
#[derive(Debug, Clone, Serialize)]
pub struct AnchorPair {
    /// kα, load-sensitive tyres.
    pub k_alpha: f64,
    /// kβ, load-sensitive tyres.
    pub k_beta: f64,
    /// kα with constant C_α.
    pub constant_c_k_alpha: f64,
}

/// The figures both report sizes compute from the same runs (keys.csv).
#[derive(Debug, Clone, Serialize)]
pub struct Anchors {
    /// kα at V = 8 m/s, R = 40 m, linear tyres.
    pub k_alpha: f64,
    /// kβ there.
    pub k_beta: f64,
    /// kα at 8 m/s over kα at 4 m/s, γ = 3.72°.
    pub k_alpha_ratio_v8_over_v4: f64,
    /// The 2400 kg car.
    pub load_m2400: AnchorPair,
    /// The CG 0.8 m high.
    pub cg_height_0_8: AnchorPair,
    /// The loader at 4 m/s.
    pub lhd_v4: AnchorPair,
    /// Each predictor car's turn at 6 m/s on R = 40 m.
    pub oos_v6_r40: BTreeMap<String, AnchorTurn>,
}

/// Both predictors fitted and scored on the same sweep runs.
#[derive(Debug, Clone, Serialize)]
pub struct InSample {
    /// Runs.
    pub runs: usize,
    /// The fixed pair: kα.
    pub k_alpha: f64,
    /// The fixed pair: kβ.
    pub k_beta: f64,
    /// Its mean |PER error|.
    pub fixed_mean: f64,
    /// Its largest.
    pub fixed_max: f64,
    /// The compliance: D_r (rad per m/s²).
    pub d_r: f64,
    /// The compliance: D_f (rad per m/s²).
    pub d_f: f64,
    /// Its mean |PER error| at the measured a_y.
    pub compliance_mean: f64,
    /// Its largest.
    pub compliance_max: f64,
}

/// The loader of mine_turn.ron over speed.
#[derive(Debug, Clone, Serialize)]
pub struct Loader {
    /// Smallest and largest kα, load-sensitive tyres.
    pub ka_lo: f64,
    /// See `ka_lo`.
    pub ka_hi: f64,
    /// Smallest and largest kβ.
    pub kb_lo: f64,
    /// See `kb_lo`.
    pub kb_hi: f64,
    /// Smallest and largest kβ/kα.
    pub ratio_lo: f64,
    /// See `ratio_lo`.
    pub ratio_hi: f64,
    /// The same with constant C_α: kα.
    pub constant_c_ka_lo: f64,
    /// See `constant_c_ka_lo`.
    pub constant_c_ka_hi: f64,
    /// The same with constant C_α: kβ.
    pub constant_c_kb_lo: f64,
    /// See `constant_c_kb_lo`.
    pub constant_c_kb_hi: f64,
}

/// What the report finds.
#[derive(Debug, Clone, Serialize)]
pub struct Findings {
    /// The figures keys.csv checks.
    pub anchors: Anchors,
    /// Sweep A (radius at 8 m/s) and its γ range (deg).
    pub sweep_a: Spread,
    /// Smallest γ of sweep A (deg).
    pub sweep_a_gamma_lo_deg: f64,
    /// Largest γ of sweep A (deg).
    pub sweep_a_gamma_hi_deg: f64,
    /// Sweep B (speed at γ = 3.72°).
    pub sweep_b: Spread,
    /// Sweep C (μ, Fiala tyres).
    pub friction: Vec<FrictionPoint>,
    /// Sweep D (mass).
    pub load: AgainstConstant,
    /// Sweep E (CG position).
    pub cg: AgainstConstant,
    /// Sweep G (CG height).
    pub cg_height: AgainstConstant,
    /// Sweep F (tyre model).
    pub tyres: Spread,
    /// Smallest kα over the sweeps.
    pub ka_lo: f64,
    /// Largest kα over the sweeps.
    pub ka_hi: f64,
    /// Mean |PER error| of the LHD pair on the sweeps.
    pub lhd_pair_error: f64,
    /// Largest measured |PER| of the sweeps.
    pub per_max: f64,
    /// In sample over the sweeps.
    pub in_sample: InSample,
    /// Out of sample over the grid.
    pub oos: OosFindings,
    /// The loader.
    pub lhd: Loader,
    /// Pre-rendered tables (not figures: keys.csv leaves them out).
    #[serde(skip)]
    pub tables: Tables,
}

/// The report's tables, as markdown.
#[derive(Debug, Clone, Default)]
pub struct Tables {
    /// Spread of k by sweep.
    pub groups: String,
    /// Every sweep run.
    pub runs: String,
    /// The loader.
    pub lhd: String,
}

fn k_of(s: &Summary) -> (f64, f64) {
    (s.k_alpha.unwrap_or(f64::NAN), s.k_beta.unwrap_or(f64::NAN))
}

/// The runs of one sweep, by group letter.
fn group<'a>(cases: &'a [Case], res: &'a [Summary], g: char) -> Vec<(&'a Case, &'a Summary)> {
    cases
        .iter()
        .zip(res)
        .filter(|(c, _)| c.group.starts_with(g))
        .collect()
}

fn spread_of(cases: &[Case], res: &[Summary], g: char) -> Spread {
    Spread::of(
        &group(cases, res, g)
            .iter()
            .map(|(_, s)| k_of(s))
            .collect::<Vec<_>>(),
    )
}

/// The run of sweep `g` at `x`.
fn at<'a>(cases: &'a [Case], res: &'a [Summary], g: char, x: f64) -> Option<&'a Summary> {
    group(cases, res, g)
        .into_iter()
        .find(|(c, _)| c.x == x)
        .map(|(_, s)| s)
}

const TITLE: &str = "Is slip a fixed percentage of the steering angle?";
const TEMPLATE: &str = include_str!("slip_percentage.md");

/// The anchors from the sweep runs (`cases`/`res`, and the same D, E, G
/// runs with constant C_α), the loader at 4 m/s and the predictor cars'
/// anchor turns.
fn anchors(
    cases: &[Case],
    res: &[Summary],
    before_cases: &[Case],
    before: &[Summary],
    lhd: &[(f64, Summary)],
    lhd_before: &[(f64, Summary)],
) -> Result<Anchors> {
    let missing = |what: &str| crate::Error::BadInput(format!("slip_percentage: no {what} run"));
    let pair = |g: char, x: f64| -> Result<AnchorPair> {
        let now = at(cases, res, g, x).ok_or_else(|| missing("anchor"))?;
        let then = at(before_cases, before, g, x).ok_or_else(|| missing("constant-C anchor"))?;
        Ok(AnchorPair {
            k_alpha: k_of(now).0,
            k_beta: k_of(now).1,
            constant_c_k_alpha: k_of(then).0,
        })
    };
    let lhd_at = |rows: &[(f64, Summary)]| {
        rows.iter()
            .find(|(v, _)| *v == 4.0)
            .map(|(_, s)| k_of(s))
            .ok_or_else(|| missing("loader"))
    };
    let (anchor, v4, v8) = (
        at(cases, res, 'A', 40.0).ok_or_else(|| missing("anchor"))?,
        at(cases, res, 'B', 4.0).ok_or_else(|| missing("4 m/s"))?,
        at(cases, res, 'B', 8.0).ok_or_else(|| missing("8 m/s"))?,
    );
    let (l_now, l_then) = (lhd_at(lhd)?, lhd_at(lhd_before)?);
    Ok(Anchors {
        k_alpha: k_of(anchor).0,
        k_beta: k_of(anchor).1,
        k_alpha_ratio_v8_over_v4: k_of(v8).0 / k_of(v4).0,
        load_m2400: pair('D', 2400.0)?,
        cg_height_0_8: pair('G', 0.8)?,
        lhd_v4: AnchorPair {
            k_alpha: l_now.0,
            k_beta: l_now.1,
            constant_c_k_alpha: l_then.0,
        },
        oos_v6_r40: super::predictors::anchor_turns()?,
    })
}

/// Builds the report; the LHD comes from `scenarios_dir/mine_turn.ron`.
pub fn report(scenarios_dir: &Path, size: Size) -> Result<Report> {
    let cases = cases(size);
    let run = |cs: &[Case], tag: &str| -> Result<Vec<Summary>> {
        let scen: Vec<_> = cs
            .iter()
            .enumerate()
            .map(|(i, c)| c.params.scenario(&format!("slip_{tag}{i}")))
            .collect::<Result<Vec<_>>>()?;
        run_all(&scen)
    };
    let res = run(&cases, "")?;
    let before_cases = constant_c_cases(size);
    let before = run(&before_cases, "constant_c_")?;
    let lhd_rows = lhd(scenarios_dir, size, false)?;
    let lhd_before = lhd(scenarios_dir, size, true)?;
    let anchors = anchors(&cases, &res, &before_cases, &before, &lhd_rows, &lhd_before)?;
    if size == Size::Quick {
        return Ok(Report::quick("slip_percentage", TITLE, &anchors));
    }
    let fit = Fit::of(&res);
    let (runs_csv, runs_md, err) = runs_table(&cases, &res, fit);
    let mut files = vec![("runs.csv".to_string(), runs_csv)];
    let group_table = group_table(&cases, &res);
    files.push(("k.svg".into(), k_figure(&cases, &res)?));

    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let per_max = res
        .iter()
        .filter_map(|s| s.per_measured)
        .map(f64::abs)
        .fold(0.0, f64::max);
    let friction_runs = group(&cases, &res, 'C');
    let k_ref = friction_runs
        .iter()
        .find(|(c, _)| c.x == 1.0)
        .map_or(f64::NAN, |(_, s)| k_of(s).0);
    let friction = friction_runs
        .iter()
        .map(|(c, s)| FrictionPoint {
            mu: c.x,
            k_alpha_change: k_of(s).0 / k_ref - 1.0,
            grip_use: s.lat_accel_mean_mps2 / (c.x * 9.81),
        })
        .collect();
    let against = |g: char| AgainstConstant {
        load_sensitive: spread_of(&cases, &res, g),
        constant_c: spread_of(&before_cases, &before, g),
    };
    let all_k: Vec<(f64, f64)> = res.iter().map(k_of).collect();
    let all = Spread::of(&all_k);
    let gammas: Vec<f64> = group(&cases, &res, 'A')
        .iter()
        .map(|(_, s)| s.steering_deg)
        .collect();

    let (oos, oos_files) = super::predictors::out_of_sample()?;
    files.extend(oos_files);

    let (lhd_csv, lhd_md) = loader_table(&lhd_rows);
    files.push(("lhd.csv".into(), lhd_csv));

    let findings = Findings {
        anchors,
        sweep_a: spread_of(&cases, &res, 'A'),
        sweep_a_gamma_lo_deg: gammas.iter().copied().fold(f64::INFINITY, f64::min),
        sweep_a_gamma_hi_deg: gammas.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        sweep_b: spread_of(&cases, &res, 'B'),
        friction,
        load: against('D'),
        cg: against('E'),
        cg_height: against('G'),
        tyres: spread_of(&cases, &res, 'F'),
        ka_lo: all.ka_lo,
        ka_hi: all.ka_hi,
        lhd_pair_error: mean_cv(&err.lhd).0,
        per_max,
        in_sample: InSample {
            runs: res.len(),
            k_alpha: fit.ka,
            k_beta: fit.kb,
            fixed_mean: mean_cv(&err.pct).0,
            fixed_max: max(&err.pct),
            d_r: fit.d_r,
            d_f: fit.d_f,
            compliance_mean: mean_cv(&err.comp).0,
            compliance_max: max(&err.comp),
        },
        oos,
        lhd: loader_findings(&lhd_rows, &lhd_before),
        tables: Tables {
            groups: group_table,
            runs: runs_md,
            lhd: lhd_md,
        },
    };
    let markdown = render(&findings)?;
    Ok(Report::from_findings(
        "slip_percentage",
        markdown,
        files,
        &findings,
    ))
}

/// One fixed pair of percentages for the whole sweep (least squares over
/// every run's mean slip), and a cornering compliance fitted the same way.
#[derive(Debug, Clone, Copy)]
struct Fit {
    /// kα.
    ka: f64,
    /// kβ.
    kb: f64,
    /// Rear compliance α/a_y (rad per m/s²).
    d_r: f64,
    /// Front compliance β/a_y (rad per m/s²).
    d_f: f64,
}

impl Fit {
    fn of(res: &[Summary]) -> Self {
        let (mut na, mut nb, mut dg) = (0.0, 0.0, 0.0);
        let (mut ca, mut cb, mut day) = (0.0, 0.0, 0.0);
        for s in res {
            let g = s.steering_deg.to_radians();
            let (a, b, ay) = (
                s.alpha_mean_deg.to_radians(),
                s.beta_mean_deg.to_radians(),
                s.lat_accel_mean_mps2,
            );
            na += a * g;
            nb += b * g;
            dg += g * g;
            ca += a * ay;
            cb += b * ay;
            day += ay * ay;
        }
        let (ka_fix, kb_fix) = (na / dg, nb / dg);
        let (d_r, d_f) = (ca / day, cb / day);
        Self {
            ka: ka_fix,
            kb: kb_fix,
            d_r,
            d_f,
        }
    }
}

/// Each run's |PER error| (the PER predicted less the measured) of one predictor.
struct RunErrors {
    /// The fixed percentages.
    pct: Vec<f64>,
    /// The cornering compliance.
    comp: Vec<f64>,
    /// The paper's LHD percentages.
    lhd: Vec<f64>,
}

/// Every run against the fixed k and the compliance of `fit`: runs.csv,
/// the same table in markdown, and the errors.
fn runs_table(cases: &[Case], res: &[Summary], fit: Fit) -> (String, String, RunErrors) {
    let (ka_fix, kb_fix, d_r, d_f) = (fit.ka, fit.kb, fit.d_r, fit.d_f);
    let mut rows = Vec::new();
    let mut err_pct = Vec::new();
    let mut err_comp = Vec::new();
    let mut err_lhd = Vec::new();
    let geom = GeometryKind::Ackermann
        .with_length(2.6, 1.0)
        .expect("valid");
    for (c, s) in cases.iter().zip(res) {
        let g = s.steering_deg.to_radians();
        let (ka, kb) = k_of(s);
        let measured = s.per_measured.unwrap_or(f64::NAN);
        let pct = per_k(GeometryKind::Ackermann, g, ka_fix, kb_fix, 1.0).unwrap_or(f64::NAN);
        let lhd = per_k(
            GeometryKind::Ackermann,
            g,
            crate::kinematics::paper::K_LHD_ALPHA,
            crate::kinematics::paper::K_LHD_BETA,
            1.0,
        )
        .unwrap_or(f64::NAN);
        let ay = s.lat_accel_mean_mps2;
        let comp = per_general(&geom, g, d_r * ay, d_f * ay).unwrap_or(f64::NAN);
        err_pct.push((pct - measured).abs());
        err_comp.push((comp - measured).abs());
        err_lhd.push((lhd - measured).abs());
        rows.push(vec![
            c.group.to_string(),
            c.label.clone(),
            fixed(s.steering_deg, 3),
            fixed(s.v_mean_mps, 2),
            fixed(ay, 3),
            fixed(s.alpha_mean_deg, 4),
            fixed(s.beta_mean_deg, 4),
            fixed(ka, 5),
            fixed(kb, 5),
            fixed(measured, 5),
            fixed(pct, 5),
            fixed(comp, 5),
        ]);
    }
    let header = [
        "group",
        "run",
        "γ (deg)",
        "V (m/s)",
        "a_y (m/s²)",
        "α (deg)",
        "β (deg)",
        "kα",
        "kβ",
        "PER measured",
        "PER fixed k",
        "PER compliance",
    ];
    let err = RunErrors {
        pct: err_pct,
        comp: err_comp,
        lhd: err_lhd,
    };
    (csv_text(&header, &rows), md_table(&header, &rows), err)
}

/// The spread of k per sweep, markdown.
fn group_table(cases: &[Case], res: &[Summary]) -> String {
    let mut groups: Vec<&str> = cases.iter().map(|c| c.group).collect();
    groups.dedup();
    let group_rows: Vec<Vec<String>> = groups
        .iter()
        .map(|g| {
            let sp = spread_of(cases, res, g.chars().next().unwrap_or('A'));
            let cv = |x: f64| {
                if sp.runs > 1 {
                    fixed(100.0 * x, 1)
                } else {
                    "—".into()
                }
            };
            vec![
                g.to_string(),
                sp.runs.to_string(),
                format!("{} – {}", fixed(sp.ka_lo, 5), fixed(sp.ka_hi, 5)),
                fixed(sp.ka_mean, 5),
                cv(sp.ka_cv),
                format!("{} – {}", fixed(sp.kb_lo, 5), fixed(sp.kb_hi, 5)),
                fixed(sp.kb_mean, 5),
                cv(sp.kb_cv),
            ]
        })
        .collect();
    let group_header = [
        "sweep",
        "runs",
        "kα range",
        "kα mean",
        "kα CV (%)",
        "kβ range",
        "kβ mean",
        "kβ CV (%)",
    ];

    md_table(&group_header, &group_rows)
}

/// k against R, against V (with the linear-theory curve), against μ: k.svg.
fn k_figure(cases: &[Case], res: &[Summary]) -> Result<String> {
    let series = |grp: char, which: usize| -> Vec<(f64, f64)> {
        group(cases, res, grp)
            .iter()
            .map(|(c, s)| (c.x, if which == 0 { k_of(s).0 } else { k_of(s).1 }))
            .collect()
    };
    // Linear theory of k_α against V at fixed γ: α = m a a_y /(L C_r), a_y = V²/R,
    // γ = (L + K V²)/R, so k_α = m a V² / (L C_r (L + K V²)).
    let (m, l, x) = (1500.0, 2.6, 1.43);
    let kk = (m / l) * (x / (2.0 * CAR_CF) - (l - x) / (2.0 * CAR_CR));
    let theory: Vec<(f64, f64)> = (1..=48)
        .map(|i| {
            let v = i as f64 * 0.25;
            (
                v,
                m * (l - x) * v * v / (l * 2.0 * CAR_CR * (l + kk * v * v)),
            )
        })
        .collect();
    let k_chart = |title: &str, x_label: &str, grp: char, extra: Vec<Series>| {
        let mut series = vec![
            Series::new("kα", series(grp, 0)).color(1),
            Series::new("kβ", series(grp, 1)).color(2),
        ];
        series.extend(extra);
        Chart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: "k".into(),
            series,
            ..Default::default()
        }
    };
    let panels = vec![
        k_chart("A: k against R at V = 8 m/s", "R (m)", 'A', vec![]),
        k_chart(
            "B: k against V at γ = 3.72°",
            "V (m/s)",
            'B',
            vec![Series::new("kα linear theory", theory).color(1).dashed()],
        ),
        k_chart(
            "C: k against μ (Fiala), V = 8 m/s, R = 40 m",
            "μ",
            'C',
            vec![],
        ),
    ];
    panels_to_svg(&panels)
}

/// The loader's runs: lhd.csv and the same table in markdown.
fn loader_table(lhd_rows: &[(f64, Summary)]) -> (String, String) {
    let lhd_header = [
        "V (m/s)",
        "γ (deg)",
        "a_y (m/s²)",
        "α (deg)",
        "β (deg)",
        "kα",
        "kβ",
        "PER measured",
    ];
    let lhd_table: Vec<Vec<String>> = lhd_rows
        .iter()
        .map(|(v, s)| {
            vec![
                fixed(*v, 1),
                fixed(s.steering_deg, 3),
                fixed(s.lat_accel_mean_mps2, 3),
                fixed(s.alpha_mean_deg, 4),
                fixed(s.beta_mean_deg, 4),
                fixed(k_of(s).0, 5),
                fixed(k_of(s).1, 5),
                fixed(s.per_measured.unwrap_or(f64::NAN), 5),
            ]
        })
        .collect();
    (
        csv_text(&lhd_header, &lhd_table),
        md_table(&lhd_header, &lhd_table),
    )
}

/// The loader's k with load-sensitive tyres (`lhd_rows`) and with constant
/// C_α (`lhd_before`).
fn loader_findings(lhd_rows: &[(f64, Summary)], lhd_before: &[(f64, Summary)]) -> Loader {
    let loader = |rows: &[(f64, Summary)]| -> Vec<(f64, f64)> {
        rows.iter().map(|(_, s)| k_of(s)).collect()
    };
    let (now, then) = (
        Spread::of(&loader(lhd_rows)),
        Spread::of(&loader(lhd_before)),
    );
    let ratios: Vec<f64> = loader(lhd_rows).iter().map(|(a, b)| b / a).collect();
    Loader {
        ka_lo: now.ka_lo,
        ka_hi: now.ka_hi,
        kb_lo: now.kb_lo,
        kb_hi: now.kb_hi,
        ratio_lo: ratios.iter().copied().fold(f64::INFINITY, f64::min),
        ratio_hi: ratios.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        constant_c_ka_lo: then.ka_lo,
        constant_c_ka_hi: then.ka_hi,
        constant_c_kb_lo: then.kb_lo,
        constant_c_kb_hi: then.kb_hi,
    }
}

/// The report's markdown: [`TEMPLATE`] filled from `f`.
pub fn render(f: &Findings) -> Result<String> {
    let friction: Vec<String> = f
        .friction
        .iter()
        .map(|p| {
            format!(
                "μ = {}: {:+.1} % (a_y/μg = {:.2})",
                p.mu,
                100.0 * p.k_alpha_change,
                p.grip_use
            )
        })
        .collect();
    let g = &f.oos.grid;
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    placeholders::render(
        "slip_percentage",
        TEMPLATE,
        f,
        &[
            ("friction_list", friction.join(", ")),
            ("grid_speeds", format!("{{{}}}", list(&g.speeds_mps))),
            ("grid_radii", format!("{{{}}}", list(&g.radii_m))),
            ("grid_fit_radii", list(&g.fit_radii_m)),
            ("table_groups", f.tables.groups.clone()),
            ("table_oos", super::predictors::table(&f.oos)),
            ("table_runs", f.tables.runs.clone()),
            ("table_lhd", f.tables.lhd.clone()),
        ],
    )
}
