//! geometry_ranking.md: AS, RS and ES under emergent slip.

use std::fmt::Write as _;
use std::path::Path;

use crate::Result;

use super::vehicles::{
    load_sensitive, VehicleParams, CAR_CF, CAR_CR, CAR_FZ_FRONT_N, CAR_FZ_REAR_N,
};
use super::{run_all, Report, Size};
use crate::analysis::Summary;
use crate::format::{csv_text, fixed, md_table};
use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::paper::{K_LHD_ALPHA, K_LHD_BETA};
use crate::kinematics::{per_general, per_k, steering_for_radius};
use crate::report::plot::{panels_to_svg, Chart, Series};

/// Builds the report.
/// The paper's own §5.2 turn (R = 3 m, V = 1 m/s, L = 2 m, one lap) with
/// emergent slip: the committed `paper_turn_*.ron` scenarios.
fn paper_turns(scenarios_dir: &Path) -> Result<Vec<Summary>> {
    let scen = [
        "paper_turn_ackermann",
        "paper_turn_articulated",
        "paper_turn_explicit",
    ]
    .iter()
    .map(|n| crate::scenario::load(&scenarios_dir.join(format!("{n}.ron"))))
    .collect::<std::result::Result<Vec<_>, _>>()?;
    run_all(&scen)
}

/// Builds the report; the §5.2 turns come from `scenarios_dir`.
pub fn report(scenarios_dir: &Path, size: Size) -> Result<Report> {
    let mut rep = Report {
        name: "geometry_ranking".into(),
        ..Default::default()
    };
    let map_cgs = size.pick(MAP_CG_M.to_vec(), QUICK_CG_M.to_vec());
    let map_radii = size.pick(MAP_RADII_M.to_vec(), vec![QUICK_RADIUS_M]);
    let cells = decision_map(
        &map_cgs,
        &map_radii,
        &[Matching::Radius, Matching::LateralAccel],
    )?;
    let section = map_section(&cells, &mut rep)?;
    let speeds = size.pick(vec![2.0, 4.0, 6.0], vec![4.0]);
    let radii = size.pick(vec![5.0, 10.0, 20.0, 40.0], vec![10.0]);
    let mut cases = Vec::new();
    for &v in &speeds {
        for &r in &radii {
            for kind in GeometryKind::ALL {
                cases.push((v, r, kind));
            }
        }
    }
    let scen: Vec<_> = cases
        .iter()
        .map(|&(v, r, kind)| {
            let mut p = VehicleParams::car(kind, v, &format!("Radius({r:?})"));
            // One full turn, as in the paper's Fig. 9 and 13.
            p.duration_s = std::f64::consts::TAU * r / v;
            p.steady_after_s = p.duration_s / 2.0;
            p.scenario(&format!("rank_{}_{v}_{r}", kind.name()))
        })
        .collect::<Result<Vec<_>>>()?;
    let res: Vec<Summary> = run_all(&scen)?;
    let mut rows = Vec::new();
    let mut es_wins_per = 0;
    let mut es_wins_err = 0;
    let mut comparisons = 0;
    let mut ratios_per = Vec::new();
    let mut ratios_err = Vec::new();
    let mut chart = Chart {
        title: "final dead-reckoning error after one turn, V = 4 m/s".into(),
        x_label: "R (m)".into(),
        y_label: "error (m)".into(),
        ..Default::default()
    };
    let mut per_chart: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 3];
    for chunk in cases.chunks(3).zip(res.chunks(3)) {
        let (cs, ss) = chunk;
        let (v, r, _) = cs[0];
        let per: Vec<f64> = ss
            .iter()
            .map(|s| s.per_measured.unwrap_or(f64::NAN))
            .collect();
        let err: Vec<f64> = ss.iter().map(|s| s.ideal_final_error_m).collect();
        for (i, s) in ss.iter().enumerate() {
            let kind = cs[i].2;
            let g = s.steering_deg.to_radians();
            let paper = per_k(kind, g, K_LHD_ALPHA, K_LHD_BETA, 1.0).unwrap_or(f64::NAN);
            rows.push(vec![
                kind.abbreviation().to_string(),
                fixed(v, 1),
                fixed(r, 0),
                fixed(s.steering_deg, 3),
                fixed(s.lat_accel_mean_mps2 / 9.81, 3),
                fixed(s.alpha_mean_deg, 4),
                fixed(s.beta_mean_deg, 4),
                fixed(s.k_alpha.unwrap_or(f64::NAN), 5),
                fixed(s.k_beta.unwrap_or(f64::NAN), 5),
                fixed(per[i], 5),
                fixed(paper, 4),
                fixed(s.ideal_final_error_m, 4),
                fixed(s.ideal_max_error_m, 4),
            ]);
            if v == 4.0 {
                per_chart[i].push((r, s.ideal_final_error_m));
            }
            if v == 4.0 && r == 10.0 {
                rep.keys
                    .push((format!("anchor_{}_per", kind.name()), per[i]));
                rep.keys.push((
                    format!("anchor_{}_final_error_m", kind.name()),
                    s.ideal_final_error_m,
                ));
            }
        }
        let best_other_per = per[0].abs().min(per[1].abs());
        let best_other_err = err[0].min(err[1]);
        comparisons += 1;
        es_wins_per += usize::from(per[2].abs() < best_other_per);
        es_wins_err += usize::from(err[2] < best_other_err);
        ratios_per.push(per[2].abs() / per[0].abs());
        ratios_err.push(err[2] / err[0]);
    }
    for (i, kind) in GeometryKind::ALL.into_iter().enumerate() {
        chart
            .series
            .push(Series::new(kind.abbreviation(), per_chart[i].clone()).color(i + 1));
    }
    rep.files.push(("errors.svg".into(), chart.to_svg()?));
    let header = [
        "geometry",
        "V (m/s)",
        "R (m)",
        "γ (deg)",
        "a_y (g)",
        "α (deg)",
        "β (deg)",
        "kα",
        "kβ",
        "PER measured",
        "PER paper model (kα 66.19 %, kβ 16.62 %)",
        "final error (m)",
        "max error (m)",
    ];
    rep.files
        .push(("ranking.csv".into(), csv_text(&header, &rows)));

    let range = |v: &[f64]| {
        (
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let (rp, re) = (range(&ratios_per), range(&ratios_err));
    // The anchor's slip, to explain the role of the steering angle.
    let anchor: Vec<&Summary> = cases
        .iter()
        .zip(&res)
        .filter(|(c, _)| c.0 == 4.0 && c.1 == 10.0)
        .map(|(_, s)| s)
        .collect();
    let mut md = String::new();
    let _ = writeln!(md, "# Does the paper's ranking survive physics?\n");
    let _ = writeln!(md, "Ackermann (AS), articulated (RS) and explicit (ES) versions of the same vehicle — 1500 kg, L = 2.6 m, CG 1.43 m ahead of the rear axle, the same linear tyres (50/60 kN/rad), μ = 1 — each drive one full open-loop turn at the ideal γ of its own geometry, starting in the ideal motion. The accumulated error is the distance between the ideal dead reckoning (eq. (2)/(4)/(6) from the measured V, γ, γ̇: what odometry believes) and the physics path, the counterpart of the paper's Fig. 9 and 13. Regenerated by `cosim validate`.\n");
    let _ = writeln!(md, "## Findings\n");
    for f in &section.findings {
        let _ = writeln!(md, "- {f}");
    }
    let _ = writeln!(md, "\n**The reference car** (CG 1.43 m, understeer) over speed and radius, matched at the rear-axle radius:\n");
    let _ = writeln!(md, "- ES has the smallest |PER| in **{es_wins_per} of {comparisons}** speed–radius cases and the smallest accumulated error in **{es_wins_err} of {comparisons}**. |PER_ES| / |PER_AS| ranges over {}–{}, final error ES / AS over {}–{}.", fixed(rp.0, 3), fixed(rp.1, 3), fixed(re.0, 3), fixed(re.1, 3));
    if let [a, r, e] = anchor[..] {
        let _ = writeln!(md, "- **Why: the steering angle.** At V = 4 m/s, R = 10 m the three need γ = {}° (AS), {}° (RS), {}° (ES). The tyre forces, set by m·a_y and the CG, give nearly the same slip angles to all three (α = {}°, {}°, {}°; β = {}°, {}°, {}°), so the *percentages* differ: kα = {}, {}, {} — ES's is about twice AS's because its γ is about half. The paper imposes one k on all three, which hands ES half the slip angle; with physically consistent slip the PERs are {}, {}, {}.",
            fixed(a.steering_deg, 2), fixed(r.steering_deg, 2), fixed(e.steering_deg, 2),
            fixed(a.alpha_mean_deg, 3), fixed(r.alpha_mean_deg, 3), fixed(e.alpha_mean_deg, 3),
            fixed(a.beta_mean_deg, 3), fixed(r.beta_mean_deg, 3), fixed(e.beta_mean_deg, 3),
            fixed(a.k_alpha.unwrap_or(f64::NAN), 4), fixed(r.k_alpha.unwrap_or(f64::NAN), 4), fixed(e.k_alpha.unwrap_or(f64::NAN), 4),
            fixed(a.per_measured.unwrap_or(f64::NAN), 5), fixed(r.per_measured.unwrap_or(f64::NAN), 5), fixed(e.per_measured.unwrap_or(f64::NAN), 5));
    }
    let _ = writeln!(md, "- In the small-angle limit this is exact: PER_AS ≈ (α − β)/γ_AS and PER_ES ≈ (α − β)/(2γ_ES), with γ_AS ≈ 2γ_ES ≈ L/R, so for the same slip angles the two PERs coincide; the paper's 40–60 % ES advantage is a consequence of its slip law, not of the geometry.");
    // ES's margin against R at V = 4 m/s, and the paper model's overestimate.
    let margin: Vec<String> = cases
        .chunks(3)
        .zip(res.chunks(3))
        .filter(|(c, _)| c[0].0 == 4.0)
        .map(|(c, s)| {
            let ratio = s[2].per_measured.unwrap_or(f64::NAN).abs()
                / s[0].per_measured.unwrap_or(f64::NAN).abs();
            format!("R = {} m: {:.0} %", c[0].1, 100.0 * (1.0 - ratio))
        })
        .collect();
    let over: Vec<f64> = cases
        .iter()
        .zip(&res)
        .filter_map(|(c, s)| {
            let paper = per_k(
                c.2,
                s.steering_deg.to_radians(),
                K_LHD_ALPHA,
                K_LHD_BETA,
                1.0,
            )
            .ok()?;
            Some((paper / s.per_measured?).abs())
        })
        .collect();
    let (olo, ohi) = range(&over);
    let _ = writeln!(md, "- ES's margin over AS in |PER| at V = 4 m/s: {}. It comes from the finite-angle terms of eq. (1) and (5) and fades as L/R shrinks, instead of tending to the paper's constant 40 % (eq. (7) against (9) at the LHD percentages).", margin.join(", "));
    let _ = writeln!(md, "- The paper's model with the LHD percentages (column \"PER paper model\") gives PERs {:.0}–{:.0} times the measured ones in magnitude, and of the opposite sign (it assumes kα > kβ, oversteer; this car understeers): the percentages belong to a loader on a mine floor, not to a geometry.\n", olo, ohi);
    let turns = paper_turns(scenarios_dir)?;
    for t in &turns {
        rep.keys.push((
            format!("paper_turn_{}_final_error_m", t.geometry),
            t.ideal_final_error_m,
        ));
    }
    if let [a, r, e] = &turns[..] {
        let _ = writeln!(
            md,
            "- **The paper's own turn** (§5.2: R = 3 m, V = 1 m/s, L = 2 m, one lap; the 400 kg robots of `scenarios/paper_turn_*.ron`, whose drive and mass split differ by geometry as a real build would): accumulated dead-reckoning error after the lap AS {:.4} m, RS {:.4} m, ES {:.4} m; PER {:.5}, {:.5}, {:.5}. The paper predicts ES smaller than AS and RS by more than 50 %; here ES is {:.0} % below AS — the tight-turn effect above, at L/R = 0.67 — but {:.0} % {} RS. These robots also differ in drive (AS rear, RS and ES all-wheel) and RS in its mass split, so this compares builds, not geometries alone; at 0.03 g their slip is tiny (k ≈ 1 %).\n",
            a.ideal_final_error_m, r.ideal_final_error_m, e.ideal_final_error_m,
            a.per_measured.unwrap_or(f64::NAN), r.per_measured.unwrap_or(f64::NAN), e.per_measured.unwrap_or(f64::NAN),
            100.0 * (1.0 - e.ideal_final_error_m / a.ideal_final_error_m),
            100.0 * (e.ideal_final_error_m / r.ideal_final_error_m - 1.0).abs(),
            if e.ideal_final_error_m > r.ideal_final_error_m { "above" } else { "below" },
        );
    }
    md.push_str(&section.conclusion);
    let _ = writeln!(md, "\n**What a reviewer would ask next.** (1) Does the map survive load-sensitive and saturating tyres (Fiala, Magic Formula) and load transfer (CG height > 0)? Here each axle keeps one cornering stiffness so that the CG moves the balance alone. (2) Closed-loop path following and transient manoeuvres (S-bends, lane changes) instead of open-loop steady laps: a navigation filter sees heading drift, not one lap's end point. (3) Which balance do the paper's robots and loaders have? An articulated LHD's balance moves with the bucket load, so one machine may sit on both sides of the map. (4) Near neutral all three PERs pass through zero and relative margins are ill-conditioned; errors per 100 m in metres are the safer score there (both are in `map.csv`). (5) A physical experiment: the map is a simulation of one reference car.\n");
    md.push_str(&section.body);
    let _ = writeln!(md, "## The reference car over speed and radius\n");
    md.push_str(&md_table(&header, &rows));
    let _ = writeln!(
        md,
        "\n![errors](geometry_ranking/errors.svg)\n\nData: `geometry_ranking/ranking.csv`."
    );
    rep.markdown = md;
    Ok(rep)
}

// ------------------------------------------------------- decision map ----

/// CG positions of the decision map (m ahead of the rear axle of the
/// 2.6 m wheelbase): 0.3 L to 0.7 L, with the oversteering 0.9 m
/// and the reference car's 1.43 m.
pub const MAP_CG_M: [f64; 7] = [0.78, 0.9, 1.04, 1.3, 1.43, 1.56, 1.82];
/// Radii of the decision map (m): rear-axle radius, or the CG's path
/// radius under [`Matching::LateralAccel`].
pub const MAP_RADII_M: [f64; 4] = [5.0, 10.0, 20.0, 40.0];
/// Speed of the decision map (m/s): rear axle, or CG under [`Matching::LateralAccel`].
pub const MAP_SPEED_MPS: f64 = 4.0;
/// The CG positions and radius of the reduced map (`--quick` and the test):
/// the oversteering 0.9 m and the reference car at R = 5 m, where ES's
/// lead is largest.
pub const QUICK_CG_M: [f64; 2] = [0.9, 1.43];
/// See [`QUICK_CG_M`].
pub const QUICK_RADIUS_M: f64 = 5.0;

const MASS_KG: f64 = 1500.0;
const WHEELBASE_M: f64 = 2.6;
const G: f64 = 9.81;

/// How the three geometries of one map cell are matched.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Matching {
    /// The same rear-axle path radius R and rear-axle speed V.
    Radius,
    /// The same CG path radius and CG speed in the ideal (no-slip) motion,
    /// hence the same CG lateral acceleration V²/R: each geometry's
    /// rear-axle radius is solved from its ideal kinematics
    /// ([`rear_radius_for_cg_radius`]) and its rear-axle speed is
    /// V·R_rear/R_cg.
    LateralAccel,
}

impl Matching {
    /// Key and file name part.
    pub fn name(self) -> &'static str {
        match self {
            Matching::Radius => "radius",
            Matching::LateralAccel => "lat_accel",
        }
    }
}

/// The reference car (1500 kg, 2500 kg·m², L = 2.6 m, linear tyres, μ = 1)
/// in geometry `kind` with its CG `cg_m` ahead of the rear axle. The tyres'
/// nominal load is the new static wheel load, so every CG position keeps
/// C_f = 100 kN/rad and C_r = 120 kN/rad per axle (no load transfer: CG
/// height 0) and the CG moves the handling balance alone:
/// K = (m/L)(b/C_f − a/C_r), neutral at b = L·C_f/(C_f + C_r) = 1.18 m.
pub fn balance_car(kind: GeometryKind, cg_m: f64, speed_mps: f64, steering: &str) -> VehicleParams {
    let mut p = VehicleParams::car(kind, speed_mps, steering);
    p.cg_ahead_of_rear_m = cg_m;
    let front = MASS_KG * G * cg_m / WHEELBASE_M / 2.0;
    let rear = MASS_KG * G * (WHEELBASE_M - cg_m) / WHEELBASE_M / 2.0;
    p.front_tyre = load_sensitive("Linear", CAR_CF, front);
    p.rear_tyre = load_sensitive("Linear", CAR_CR, rear);
    p
}

/// Understeer gradient K = (m/L)(b/C_f − a/C_r) (rad per m/s²) of the
/// 1500 kg, 2.6 m car with its CG `cg_m` (= b) ahead of the rear axle
/// (a = L − b) and axle cornering stiffnesses `cf`, `cr` (N/rad).
pub fn understeer_gradient(cg_m: f64, cf: f64, cr: f64) -> f64 {
    (MASS_KG / WHEELBASE_M) * (cg_m / cf - (WHEELBASE_M - cg_m) / cr)
}

/// Axle cornering stiffness (N/rad) of two tyres of stiffness `c0` at
/// nominal load `fz0` under Pacejka's load law (p_Ky2 = 2) at the static
/// wheel load `fz`: what the reference car's own tyres give when the CG
/// moves and their nominal load stays.
fn pacejka_axle(c0: f64, fz0: f64, fz: f64) -> f64 {
    let r = fz / fz0;
    2.0 * c0 * r * 5.0 / (4.0 + r * r)
}

/// K (rad per m/s²) with the reference car's tyres at their own nominal
/// loads (C follows the static load by Pacejka's law).
pub fn understeer_gradient_reference_tyres(cg_m: f64) -> f64 {
    let front = MASS_KG * G * cg_m / WHEELBASE_M / 2.0;
    let rear = MASS_KG * G * (WHEELBASE_M - cg_m) / WHEELBASE_M / 2.0;
    understeer_gradient(
        cg_m,
        pacejka_axle(CAR_CF, CAR_FZ_FRONT_N, front),
        pacejka_axle(CAR_CR, CAR_FZ_REAR_N, rear),
    )
}

/// Distance (m) of the combined CG from the instantaneous centre in the
/// ideal (no-slip) steady turn of rear-axle radius `rear_radius_m`.
/// Body frame: rear-axle midpoint at the origin, rear body along +x.
/// AS: centre (0, R), CG (b, 0). ES: centre (L/2, √(R² − L²/4)) by the
/// symmetry of ±γ, CG (b, 0). RS: centre (0, R), the rear frame's CG at
/// (c₂, 0), the front frame's at the hinge (l₂, 0) plus (l₁ − c₁) along
/// the front frame's heading γ.
pub fn cg_radius(p: &VehicleParams, rear_radius_m: f64) -> Option<f64> {
    let (l, b, r) = (p.wheelbase_m, p.cg_ahead_of_rear_m, rear_radius_m);
    match p.kind {
        GeometryKind::Ackermann => Some(r.hypot(b)),
        GeometryKind::Explicit => {
            let mid = (r * r - l * l / 4.0).sqrt();
            mid.is_finite().then(|| mid.hypot(b - l / 2.0))
        }
        GeometryKind::Articulated => {
            let g = GeometryKind::Articulated.with_length(l, 1.0).ok()?;
            let gamma = steering_for_radius(&g, r).ok()?;
            let [(m1, _, c1), (m2, _, c2)] = p.frames();
            let (l1, l2) = (l / 2.0, l / 2.0);
            let front = (l2 + (l1 - c1) * gamma.cos(), (l1 - c1) * gamma.sin());
            let cg = (
                (m1 * front.0 + m2 * c2) / (m1 + m2),
                (m1 * front.1) / (m1 + m2),
            );
            Some(cg.0.hypot(cg.1 - r))
        }
    }
}

/// The rear-axle radius (m) whose ideal turn puts the CG on a path of
/// radius `cg_radius_m` (bisection to 1e-12 relative; the CG radius grows
/// with the rear-axle radius in all three geometries).
pub fn rear_radius_for_cg_radius(p: &VehicleParams, cg_radius_m: f64) -> Option<f64> {
    let (mut lo, mut hi) = (0.5 * cg_radius_m, 1.5 * cg_radius_m);
    lo = lo.max(p.wheelbase_m / 2.0 + 1e-9);
    let f = |r: f64| cg_radius(p, r).map(|c| c - cg_radius_m);
    if f(lo)? > 0.0 || f(hi)? < 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid)? > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo < 1e-12 * cg_radius_m {
            break;
        }
    }
    Some(0.5 * (lo + hi))
}

/// One cell of the decision map: AS, RS, ES at one CG position and radius.
#[derive(Debug, Clone)]
pub struct MapCell {
    /// CG ahead of the rear axle (m).
    pub cg_m: f64,
    /// Nominal radius (m): rear axle ([`Matching::Radius`]) or CG path.
    pub radius_m: f64,
    /// How the geometries were matched.
    pub matching: Matching,
    /// Rear-axle radius (m) and speed (m/s) each geometry drove, AS, RS, ES.
    pub commands: [(f64, f64); 3],
    /// The runs, AS, RS, ES.
    pub runs: Vec<Summary>,
}

fn abs_per(s: &Summary) -> f64 {
    s.per_measured.unwrap_or(f64::NAN).abs()
}

/// PER of eq. (1)/(3)/(5) against (2)/(4)/(6) at γ (deg) with slip α, β (deg).
fn per_of(kind: GeometryKind, gamma_deg: f64, alpha_deg: f64, beta_deg: f64) -> f64 {
    kind.with_length(WHEELBASE_M, 1.0)
        .ok()
        .and_then(|g| {
            per_general(
                &g,
                gamma_deg.to_radians(),
                alpha_deg.to_radians(),
                beta_deg.to_radians(),
            )
            .ok()
        })
        .unwrap_or(f64::NAN)
}

impl MapCell {
    /// ES's margin by |PER| over the better of AS and RS,
    /// 1 − |PER_ES| / min(|PER_AS|, |PER_RS|); negative where ES loses.
    pub fn es_margin_per(&self) -> f64 {
        1.0 - abs_per(&self.runs[2]) / abs_per(&self.runs[0]).min(abs_per(&self.runs[1]))
    }

    /// ES's margin by the dead-reckoning error after one lap over the better of AS and RS.
    pub fn es_margin_error(&self) -> f64 {
        let e: Vec<f64> = self.runs.iter().map(|s| s.ideal_final_error_m).collect();
        1.0 - e[2] / e[0].min(e[1])
    }

    /// ES's margin over AS by |PER|, 1 − |PER_ES|/|PER_AS|, split into
    /// (total, geometric, slip): the geometric part is
    /// 1 − |PER_ES(AS's α, β)|/|PER_AS| — eq. (5) at ES's γ with the slip
    /// AS measured — and the slip part the rest, what ES's own emergent
    /// slip adds. All three PERs from eq. (1)/(5) with the steady means
    /// (the closure with the measured PER is [`Self::closure`]).
    pub fn split(&self) -> (f64, f64, f64) {
        let (a, e) = (&self.runs[0], &self.runs[2]);
        let per_as = per_of(
            GeometryKind::Ackermann,
            a.steering_deg,
            a.alpha_mean_deg,
            a.beta_mean_deg,
        );
        let per_es = per_of(
            GeometryKind::Explicit,
            e.steering_deg,
            e.alpha_mean_deg,
            e.beta_mean_deg,
        );
        let per_geo = per_of(
            GeometryKind::Explicit,
            e.steering_deg,
            a.alpha_mean_deg,
            a.beta_mean_deg,
        );
        let total = 1.0 - per_es.abs() / per_as.abs();
        let geo = 1.0 - per_geo.abs() / per_as.abs();
        (total, geo, total - geo)
    }

    /// Largest |PER from the mean slip − PER measured| of the three runs.
    pub fn closure(&self) -> f64 {
        self.runs
            .iter()
            .zip(GeometryKind::ALL)
            .map(|(s, k)| {
                (per_of(k, s.steering_deg, s.alpha_mean_deg, s.beta_mean_deg)
                    - s.per_measured.unwrap_or(f64::NAN))
                .abs()
            })
            .fold(0.0, f64::max)
    }

    /// The winner by |PER| and by lap error (abbreviations).
    pub fn winners(&self) -> (&'static str, &'static str) {
        let best = |f: &dyn Fn(&Summary) -> f64| {
            let i = (0..3)
                .min_by(|&i, &j| f(&self.runs[i]).total_cmp(&f(&self.runs[j])))
                .unwrap_or(0);
            GeometryKind::ALL[i].abbreviation()
        };
        (best(&abs_per), best(&|s: &Summary| s.ideal_final_error_m))
    }

    /// The small-angle rule's prediction that ES beats AS by |PER| with AS's
    /// measured slip: (α − β)/γ < ¾ β tan γ (AS's γ, α, β), from
    /// PER_AS ≈ (α − β)/γ − β tan γ and PER_ES ≈ (α − β)/γ − β tan(γ/2).
    pub fn rule_says_es_beats_as(&self) -> bool {
        let a = &self.runs[0];
        let (g, al, be) = (
            a.steering_deg.to_radians(),
            a.alpha_mean_deg.to_radians(),
            a.beta_mean_deg.to_radians(),
        );
        (al - be) / g < 0.75 * be * g.tan()
    }

    /// Whether ES beats AS by |PER| in the runs.
    pub fn es_beats_as(&self) -> bool {
        abs_per(&self.runs[2]) < abs_per(&self.runs[0])
    }

    /// Measured β − α of the AS run (deg): positive understeer.
    pub fn beta_minus_alpha_deg(&self) -> f64 {
        self.runs[0].beta_mean_deg - self.runs[0].alpha_mean_deg
    }
}

/// Runs the decision map: every CG position × radius × matching, AS, RS
/// and ES each, one lap at [`MAP_SPEED_MPS`], means over the second half.
pub fn decision_map(cgs: &[f64], radii: &[f64], matchings: &[Matching]) -> Result<Vec<MapCell>> {
    let mut cells = Vec::new();
    let mut scen = Vec::new();
    for &matching in matchings {
        for &x in cgs {
            for &r in radii {
                let mut commands = [(0.0, 0.0); 3];
                for (i, kind) in GeometryKind::ALL.into_iter().enumerate() {
                    let probe = balance_car(kind, x, MAP_SPEED_MPS, "Radius(1.0)");
                    let (rear, v) = match matching {
                        Matching::Radius => (r, MAP_SPEED_MPS),
                        Matching::LateralAccel => {
                            let rear = rear_radius_for_cg_radius(&probe, r).ok_or_else(|| {
                                crate::Error::BadInput(format!(
                                    "no rear-axle radius puts the CG of {} on R = {r} m",
                                    kind.name()
                                ))
                            })?;
                            (rear, MAP_SPEED_MPS * rear / r)
                        }
                    };
                    commands[i] = (rear, v);
                    let mut p = balance_car(kind, x, v, &format!("Radius({rear:?})"));
                    p.duration_s = std::f64::consts::TAU * rear / v;
                    p.steady_after_s = p.duration_s / 2.0;
                    scen.push(p.scenario(&format!(
                        "map_{}_{}_{x}_{r}",
                        matching.name(),
                        kind.name()
                    ))?);
                }
                cells.push(MapCell {
                    cg_m: x,
                    radius_m: r,
                    matching,
                    commands,
                    runs: Vec::new(),
                });
            }
        }
    }
    let res = run_all(&scen)?;
    for (cell, runs) in cells.iter_mut().zip(res.chunks(3)) {
        cell.runs = runs.to_vec();
    }
    Ok(cells)
}

/// Key prefix of a map cell.
pub fn cell_key(c: &MapCell) -> String {
    format!("map_{}_cg{}_r{}", c.matching.name(), c.cg_m, c.radius_m)
}

fn pct0(x: f64) -> String {
    format!("{:+.0} %", 100.0 * x)
}

/// Handling class by the sign of K (K within ±1e-5 rad/(m/s²) neutral).
fn class(k: f64) -> &'static str {
    if k > 1e-5 {
        "understeer"
    } else if k < -1e-5 {
        "oversteer"
    } else {
        "neutral"
    }
}

/// K in deg/g.
fn deg_per_g(k: f64) -> f64 {
    k * G * 180.0 / std::f64::consts::PI
}

/// The map's part of the report: findings, markdown body, files and keys.
struct MapSection {
    findings: Vec<String>,
    body: String,
    conclusion: String,
}

fn map_section(cells: &[MapCell], rep: &mut Report) -> Result<MapSection> {
    let cgs: Vec<f64> = {
        let mut v: Vec<f64> = cells.iter().map(|c| c.cg_m).collect();
        v.dedup();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let radii: Vec<f64> = {
        let mut v: Vec<f64> = cells.iter().map(|c| c.radius_m).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let find = |m: Matching, x: f64, r: f64| {
        cells
            .iter()
            .find(|c| c.matching == m && c.cg_m == x && c.radius_m == r)
    };
    // Keys: every cell of the reduced map.
    for c in cells {
        if QUICK_CG_M.contains(&c.cg_m) && c.radius_m == QUICK_RADIUS_M {
            let k = cell_key(c);
            for (s, kind) in c.runs.iter().zip(GeometryKind::ALL) {
                rep.keys.push((
                    format!("{k}_{}_per", kind.name()),
                    s.per_measured.unwrap_or(f64::NAN),
                ));
                rep.keys.push((
                    format!("{k}_{}_final_error_m", kind.name()),
                    s.ideal_final_error_m,
                ));
            }
            rep.keys
                .push((format!("{k}_es_margin_per"), c.es_margin_per()));
            rep.keys
                .push((format!("{k}_es_margin_error"), c.es_margin_error()));
            let (t, g, s) = c.split();
            rep.keys.push((format!("{k}_split_total"), t));
            rep.keys.push((format!("{k}_split_geometric"), g));
            rep.keys.push((format!("{k}_split_slip"), s));
        }
    }
    // CSV of every run.
    let mut rows = Vec::new();
    for c in cells {
        let (t, g, s) = c.split();
        for (i, (run, kind)) in c.runs.iter().zip(GeometryKind::ALL).enumerate() {
            rows.push(vec![
                c.matching.name().to_string(),
                fixed(c.cg_m, 2),
                fixed(c.radius_m, 0),
                kind.abbreviation().to_string(),
                fixed(c.commands[i].0, 4),
                fixed(c.commands[i].1, 4),
                fixed(run.steering_deg, 3),
                fixed(run.lat_accel_mean_mps2, 4),
                fixed(run.alpha_mean_deg, 4),
                fixed(run.beta_mean_deg, 4),
                fixed(run.per_measured.unwrap_or(f64::NAN), 5),
                fixed(run.ideal_final_error_m, 4),
                fixed(c.es_margin_per(), 4),
                fixed(c.es_margin_error(), 4),
                fixed(t, 4),
                fixed(g, 4),
                fixed(s, 4),
            ]);
        }
    }
    let header = [
        "matching",
        "cg_ahead_of_rear_m",
        "radius_m",
        "geometry",
        "rear_radius_m",
        "rear_speed_mps",
        "steering_deg",
        "lat_accel_mps2",
        "alpha_deg",
        "beta_deg",
        "per",
        "final_error_m",
        "es_margin_per",
        "es_margin_error",
        "split_total",
        "split_geometric",
        "split_slip",
    ];
    rep.files.push(("map.csv".into(), csv_text(&header, &rows)));

    // Plot: ES margin against CG position, one line per radius.
    let mut charts = Vec::new();
    for (m, what) in [
        (Matching::Radius, "same rear-axle R"),
        (Matching::LateralAccel, "same CG a_y"),
    ] {
        for (by, f) in [
            ("|PER|", MapCell::es_margin_per as fn(&MapCell) -> f64),
            ("lap error", MapCell::es_margin_error),
        ] {
            let mut ch = Chart {
                title: format!("ES margin by {by}, {what}"),
                x_label: "CG ahead of rear axle / L".into(),
                y_label: "1 − ES / best of AS, RS (%)".into(),
                ..Default::default()
            };
            for (i, &r) in radii.iter().enumerate() {
                let pts: Vec<(f64, f64)> = cgs
                    .iter()
                    .filter_map(|&x| find(m, x, r).map(|c| (x / WHEELBASE_M, 100.0 * f(c))))
                    .collect();
                ch.series
                    .push(Series::new(format!("R = {r} m"), pts).color(i + 1));
            }
            let (x0, x1) = (cgs[0] / WHEELBASE_M, cgs[cgs.len() - 1] / WHEELBASE_M);
            ch.series.push(
                Series::new("", vec![(x0, 0.0), (x1, 0.0)])
                    .color(0)
                    .dashed(),
            );
            charts.push(ch);
        }
    }
    rep.files
        .push(("decision_map.svg".into(), panels_to_svg(&charts)?));

    let mut body = String::new();
    let _ = writeln!(body, "## Decision map: handling balance × radius\n");
    let _ = writeln!(body, "The reference car (1500 kg, 2500 kg·m², L = 2.6 m, track 1.5 m, linear tyres, μ = 1, CG height 0) with its CG moved from 0.3 L to 0.7 L ahead of the rear axle; each CG position keeps C_f = 100 kN/rad and C_r = 120 kN/rad per axle at its static loads (the tyres' nominal load follows the static load), so the CG changes the handling balance alone. AS, RS (l₁ = l₂, two frames with the same combined mass, CG and yaw inertia) and ES are built from it by the matching rule of `validate::vehicles` (the rule of `cosim rank`) and each drives one open-loop lap at V = {MAP_SPEED_MPS} m/s, AS rear-driven, RS and ES all-wheel. Two matchings:\n");
    let _ = writeln!(body, "- **same rear-axle radius R** and rear-axle speed V (the paper's comparison, and `cosim rank`'s);");
    let _ = writeln!(body, "- **same CG lateral acceleration**: each geometry's rear-axle radius is solved (bisection) from its ideal no-slip kinematics so that its combined CG runs on the path radius R — AS: R_cg = √(R_rear² + b²); ES (centre on the perpendicular through mid-wheelbase): R_cg = √(R_rear² − L²/4 + (b − L/2)²); RS: the two frames' combined CG at articulation γ(R_rear) — and its rear-axle speed is V·R_rear/R_cg, so all three have CG speed V and a_y = V²/R at the CG, and the same lap time. The measured a_y (column `lat_accel_mps2` of `map.csv`, the combined CG's) agrees across the three.\n");
    let _ = writeln!(body, "The margin is 1 − ES/best of AS and RS: positive where ES wins, negative where it loses. K = (m/L)(b/C_f − a/C_r) with b the CG's distance ahead of the rear axle and a = L − b; \"K, reference tyres\" is the gradient the reference car's own tyres would give if their nominal load stayed at the reference car's (C follows the load by Pacejka's law, p_Ky2 = 2): with them the neutral point moves to b ≈ 0.3 L, which is why the map uses load-following nominal loads.\n");
    // Balance table.
    let mut bt = Vec::new();
    for &x in &cgs {
        let k = understeer_gradient(x, 2.0 * CAR_CF, 2.0 * CAR_CR);
        let kref = understeer_gradient_reference_tyres(x);
        let ba = find(Matching::Radius, x, radii[radii.len() / 2])
            .or_else(|| find(Matching::Radius, x, radii[0]))
            .map_or(f64::NAN, MapCell::beta_minus_alpha_deg);
        bt.push(vec![
            fixed(x, 2),
            fixed(x / WHEELBASE_M, 3),
            fixed(deg_per_g(k), 3),
            class(k).to_string(),
            fixed(deg_per_g(kref), 3),
            fixed(ba, 4),
            if ba > 0.0 { "understeer" } else { "oversteer" }.to_string(),
        ]);
    }
    let r_ba = radii[radii.len() / 2];
    body.push_str(&md_table(
        &[
            "CG ahead of rear (m)".to_string(),
            "/ L".into(),
            "K (deg/g)".into(),
            "by K".into(),
            "K, reference tyres (deg/g)".into(),
            format!("β − α measured, AS, R = {r_ba} m (deg)"),
            "by β − α".into(),
        ],
        &bt,
    ));
    for m in [Matching::Radius, Matching::LateralAccel] {
        let _ = writeln!(
            body,
            "\n**ES margin, {}** — by |PER| / by lap error (winner by |PER|, by lap error):\n",
            match m {
                Matching::Radius => "same rear-axle radius",
                Matching::LateralAccel => "same CG lateral acceleration (R = CG path radius)",
            }
        );
        let mut t = Vec::new();
        for &x in &cgs {
            let mut row = vec![
                fixed(x, 2),
                class(understeer_gradient(x, 2.0 * CAR_CF, 2.0 * CAR_CR)).into(),
            ];
            for &r in &radii {
                row.push(find(m, x, r).map_or("—".into(), |c| {
                    let (wp, we) = c.winners();
                    format!(
                        "{} / {} ({wp}, {we})",
                        pct0(c.es_margin_per()),
                        pct0(c.es_margin_error())
                    )
                }));
            }
            t.push(row);
        }
        let mut h = vec!["CG (m)".to_string(), "balance".into()];
        h.extend(radii.iter().map(|r| format!("R = {r} m")));
        body.push_str(&md_table(&h, &t));
    }
    let _ = writeln!(body, "\n**Where ES's lead comes from** (same rear-axle radius): ES's margin over AS by |PER|, 1 − |PER_ES|/|PER_AS|, split into its geometric part — eq. (5) at ES's γ with the α, β that AS measured — and its slip part, what ES's own emergent slip adds (total − geometric). PERs from eq. (1)/(5) with the steady mean slip (they match the measured PER to {:.1e}):\n", cells.iter().map(MapCell::closure).fold(0.0, f64::max));
    let mut t = Vec::new();
    for &x in &cgs {
        let mut row = vec![fixed(x, 2)];
        for &r in &radii {
            row.push(find(Matching::Radius, x, r).map_or("—".into(), |c| {
                let (tot, g, s) = c.split();
                format!("{} = {} + {}", pct0(tot), pct0(g), pct0(s))
            }));
        }
        t.push(row);
    }
    let mut h = vec!["CG (m)".to_string()];
    h.extend(
        radii
            .iter()
            .map(|r| format!("R = {r} m: total = geometric + slip")),
    );
    body.push_str(&md_table(&h, &t));
    let _ = writeln!(body, "\n![decision map](geometry_ranking/decision_map.svg)\n\nData: `geometry_ranking/map.csv` (every run; `rear_radius_m`, `rear_speed_mps` are the commands).\n");

    // Findings.
    let mut findings = Vec::new();
    for m in [Matching::Radius, Matching::LateralAccel] {
        let here: Vec<&MapCell> = cells.iter().filter(|c| c.matching == m).collect();
        let wins_per = here.iter().filter(|c| c.es_margin_per() > 0.0).count();
        let wins_err = here.iter().filter(|c| c.es_margin_error() > 0.0).count();
        let und: Vec<f64> = here
            .iter()
            .filter(|c| understeer_gradient(c.cg_m, 2.0 * CAR_CF, 2.0 * CAR_CR) > 0.0)
            .map(|c| c.es_margin_per())
            .collect();
        let ovr: Vec<f64> = here
            .iter()
            .filter(|c| understeer_gradient(c.cg_m, 2.0 * CAR_CF, 2.0 * CAR_CR) < 0.0)
            .map(|c| c.es_margin_per())
            .collect();
        let rng = |v: &[f64]| {
            if v.is_empty() {
                "—".to_string()
            } else {
                format!(
                    "{} to {}",
                    pct0(v.iter().copied().fold(f64::INFINITY, f64::min)),
                    pct0(v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
                )
            }
        };
        findings.push(format!(
            "**{}** (V = {MAP_SPEED_MPS} m/s, CG {}–{} m = {:.2}–{:.2} L, R = {}–{} m, {} cells): ES has the smallest |PER| in **{wins_per} of {}** and the smallest lap error in **{wins_err} of {}**; its |PER| margin over the better of AS and RS is {} on the understeering cars and {} on the oversteering ones.",
            match m {
                Matching::Radius => "Same rear-axle radius",
                Matching::LateralAccel => "Same CG lateral acceleration",
            },
            cgs[0], cgs[cgs.len() - 1], cgs[0] / WHEELBASE_M, cgs[cgs.len() - 1] / WHEELBASE_M,
            radii[0], radii[radii.len() - 1], here.len(), here.len(), here.len(),
            rng(&und), rng(&ovr)
        ));
    }
    let agree = cells
        .iter()
        .filter(|c| c.rule_says_es_beats_as() == c.es_beats_as())
        .count();
    findings.push(format!(
        "**Why the balance decides: the finite-angle term.** To first order in the angles eq. (1) gives PER_AS ≈ (α − β)/γ − β tan γ and eq. (5), with γ_ES ≈ γ/2, PER_ES ≈ (α − β)/γ − β tan(γ/2) (RS with l₁ = l₂: −β tan(γ/2) too, which is why RS runs close to ES): the same slip term, but ES halves the finite-angle term. When β > α (understeer) the two terms add and ES's smaller one wins; when α > β (oversteer) they cancel and AS's larger term cancels more, so for equal slip ES beats AS only if (α − β)/γ < ¾ β tan γ — near neutral, or at large L/R. This rule, fed AS's measured slip, names the AS-versus-ES winner in **{agree} of {}** cells (both matchings).",
        cells.len()
    ));
    if let Some(c) = find(Matching::Radius, 0.9, QUICK_RADIUS_M) {
        let (a, r, e) = (&c.runs[0], &c.runs[1], &c.runs[2]);
        findings.push(format!(
            "**Oversteer reverses the ranking.** CG 0.9 m ahead of the rear axle (K = {:.2} deg/g, measured α − β = {:.3}°, α > β as in the paper's LHD pair), V = 4 m/s, R = {QUICK_RADIUS_M} m: PER AS {:.4}, RS {:.4}, ES {:.4}; lap error AS {:.3} m, RS {:.3} m, ES {:.3} m — ES's margin {} by |PER| and {} by lap error.",
            deg_per_g(understeer_gradient(0.9, 2.0 * CAR_CF, 2.0 * CAR_CR)),
            -c.beta_minus_alpha_deg(),
            a.per_measured.unwrap_or(f64::NAN), r.per_measured.unwrap_or(f64::NAN), e.per_measured.unwrap_or(f64::NAN),
            a.ideal_final_error_m, r.ideal_final_error_m, e.ideal_final_error_m,
            pct0(c.es_margin_per()), pct0(c.es_margin_error())
        ));
    }
    if let Some(c) = find(Matching::Radius, 1.43, QUICK_RADIUS_M) {
        let (t, g, s) = c.split();
        let ay = find(Matching::LateralAccel, 1.43, QUICK_RADIUS_M);
        findings.push(format!(
            "**ES's lead splits into geometry and slip.** Reference car (CG 1.43 m, understeer), R = {QUICK_RADIUS_M} m: ES's |PER| margin over AS is {} = {} geometric (ES's eq. (5) fed AS's measured α, β) + {} from ES's own, different emergent slip ({:.0} % of the lead){}.",
            pct0(t), pct0(g), pct0(s), 100.0 * s / t,
            ay.map_or(String::new(), |c| {
                let (t2, g2, s2) = c.split();
                format!("; at the same CG lateral acceleration (CG path R = {QUICK_RADIUS_M} m) it is {} = {} + {}, ES's margin over the better of AS and RS {} by |PER| and {} by lap error", pct0(t2), pct0(g2), pct0(s2), pct0(c.es_margin_per()), pct0(c.es_margin_error()))
            })
        ));
    }
    let k_of = |c: &&MapCell| understeer_gradient(c.cg_m, 2.0 * CAR_CF, 2.0 * CAR_CR);
    let rad: Vec<&MapCell> = cells
        .iter()
        .filter(|c| c.matching == Matching::Radius)
        .collect();
    let und: Vec<&&MapCell> = rad.iter().filter(|c| k_of(c) > 0.0).collect();
    let ovr: Vec<&&MapCell> = rad.iter().filter(|c| k_of(c) < 0.0).collect();
    let max_of = |v: &[&&MapCell], f: &dyn Fn(&MapCell) -> f64| {
        v.iter().map(|c| f(c)).fold(f64::NEG_INFINITY, f64::max)
    };
    let far = |v: &[&&MapCell]| {
        let r = radii[radii.len() - 1];
        v.iter()
            .filter(|c| c.radius_m == r)
            .map(|c| c.es_margin_per().abs())
            .fold(0.0, f64::max)
    };
    let as_wins_ovr = ovr.iter().filter(|c| !c.es_beats_as()).count();
    let es_wins_und = und.iter().filter(|c| c.es_margin_per() > 0.0).count();
    let conclusion = format!(
        "**Which geometry?** It depends on the handling balance. On the understeering cars (K > 0, β > α) ES ranks first in {es_wins_und} of {} cells, ahead of AS by up to {} by |PER| but ahead of the better of AS and RS (RS) by at most {}, and by at most {:.1} % at R = {} m. On the oversteering cars (α > β, the sign of the paper's LHD percentages) AS beats ES in {as_wins_ovr} of {} cells: the paper's ranking reverses; ES wins there only very near neutral on the tightest turn, where every PER passes close to zero. Choose ES, or RS, which comes within a few per cent of it, for an understeering vehicle whose duty is tight turns; AS for an oversteering one; on wide turns (R ≥ 15 L) the geometries differ by about 1 %, so choose for manoeuvrability and packaging and reduce positioning error through tyres, load distribution and speed.\n",
        und.len(),
        pct0(max_of(&und, &|c| c.split().0)),
        pct0(max_of(&und, &MapCell::es_margin_per)),
        100.0 * far(&und),
        radii[radii.len() - 1],
        ovr.len()
    );
    Ok(MapSection {
        findings,
        body,
        conclusion,
    })
}
