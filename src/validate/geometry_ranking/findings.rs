//! geometry_ranking.md's findings: what the reference car's runs, the
//! §5.2 turns and the decision map say, in the numbers the report states.

use std::collections::BTreeMap;

use serde::Serialize;

use super::map::{
    abs_per, agreement_bound, axes, cell_key, deg_per_g, find, understeer_gradient, winner_error,
    winner_per, MapCell, Matching, QUICK_CG_M, QUICK_RADIUS_M,
};
use super::SAME_DRIVE;
use crate::analysis::Summary;
use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::paper::{K_LHD_ALPHA, K_LHD_BETA};
use crate::kinematics::per_k;
use crate::validate::vehicles::{CAR_CF, CAR_CR};
use crate::Result;

/// One run's PER and lap error, by geometry.
#[derive(Debug, Clone, Serialize)]
pub struct Trio {
    /// AS.
    pub r#as: f64,
    /// RS.
    pub rs: f64,
    /// ES.
    pub es: f64,
}

impl Trio {
    fn of(runs: &[Summary], f: impl Fn(&Summary) -> f64) -> Self {
        Self {
            r#as: f(&runs[0]),
            rs: f(&runs[1]),
            es: f(&runs[2]),
        }
    }
}

/// A map cell's figures that both report sizes compute: keys.csv's anchors.
#[derive(Debug, Clone, Serialize)]
pub struct CellAnchor {
    /// PER measured.
    pub per: Trio,
    /// Dead-reckoning error after the lap (m).
    pub final_error_m: Trio,
    /// ES's margin by |PER| over the better of AS, RS.
    pub es_margin_per: f64,
    /// ES's margin by lap error.
    pub es_margin_error: f64,
    /// ES's margin over AS by |PER|: total.
    pub split_total: f64,
    /// Its geometric part.
    pub split_geometric: f64,
    /// Its slip part.
    pub split_slip: f64,
}

impl CellAnchor {
    fn of(c: &MapCell) -> Self {
        let (t, g, s) = c.split();
        Self {
            per: Trio::of(&c.runs, |r| r.per_measured.unwrap_or(f64::NAN)),
            final_error_m: Trio::of(&c.runs, |r| r.ideal_final_error_m),
            es_margin_per: c.es_margin_per(),
            es_margin_error: c.es_margin_error(),
            split_total: t,
            split_geometric: g,
            split_slip: s,
        }
    }
}

/// The figures both report sizes compute from the same runs.
#[derive(Debug, Clone, Serialize)]
pub struct Anchors {
    /// The reduced map's cells, by [`cell_key`].
    pub cells: BTreeMap<String, CellAnchor>,
    /// The reference car at 4 m/s on R = 10 m: PER.
    pub reference_per: Trio,
    /// Its lap errors (m).
    pub reference_final_error_m: Trio,
    /// The §5.2 turn's lap errors (m).
    pub paper_turn_final_error_m: Trio,
}

/// One matching of the decision map.
#[derive(Debug, Clone, Serialize)]
pub struct MatchingFindings {
    /// Cells.
    pub cells: usize,
    /// Cells where ES has the smallest |PER| by more than the agreement bound.
    pub es_wins_per: usize,
    /// Cells where ES and the better of AS, RS differ by less than the bound.
    pub ties_per: usize,
    /// The same by lap error (bound 2πR times the PER bound).
    pub es_wins_error: usize,
    /// Ties by lap error.
    pub ties_error: usize,
    /// ES's |PER| margin over the better of AS and RS on the understeering cars: smallest.
    pub understeer_margin_lo: f64,
    /// See `understeer_margin_lo`: largest.
    pub understeer_margin_hi: f64,
    /// The same on the oversteering cars: smallest.
    pub oversteer_margin_lo: f64,
    /// See `oversteer_margin_lo`: largest.
    pub oversteer_margin_hi: f64,
}

/// The rules that name the AS-against-ES winner.
#[derive(Debug, Clone, Serialize)]
pub struct RuleFindings {
    /// Cells (both matchings).
    pub cells: usize,
    /// Cells where the first-order rule (cot γ, cot 2γ_E) names the winner.
    pub first_order_agrees: usize,
    /// Cells where the small-angle rule with c = ¾ names it.
    pub small_angle_agrees: usize,
    /// Cells where the balance alone (ES iff β > α) names it.
    pub balance_agrees: usize,
    /// Cells whose winner the balance alone gets wrong: where a rule can
    /// show it knows more than the sign of β − α.
    pub balance_fails: usize,
    /// Oversteering cells (α > β in AS's run).
    pub oversteer_cells: usize,
    /// The smallest coefficient c that scores every cell (the largest
    /// threshold of an oversteering cell ES wins).
    pub c_lo: f64,
    /// The largest (the smallest threshold of an oversteering cell AS wins).
    pub c_hi: f64,
    /// Cells whose threshold lies within a factor 2 of ¾ (3/8 to 3/2): a
    /// coefficient that far off would have got them wrong.
    pub within_factor_two: usize,
}

/// The oversteering example cell (CG 0.9 m, R = 5 m).
#[derive(Debug, Clone, Serialize)]
pub struct OversteerExample {
    /// K (deg/g).
    pub k_deg_per_g: f64,
    /// α − β of AS (deg).
    pub alpha_minus_beta_deg: f64,
}

/// The same map with every geometry on one drive layout.
#[derive(Debug, Clone, Serialize)]
pub struct DriveSame {
    /// The layout.
    pub layout: String,
    /// ES wins by |PER| (beyond the bound), same rear-axle radius.
    pub es_wins_per_radius: usize,
    /// Cells whose winner by |PER| differs from the usual layouts' (both matchings).
    pub winner_changes: usize,
    /// Largest change of ES's |PER| margin (points).
    pub margin_change_max: f64,
    /// Largest change of AS's |PER| (relative).
    pub as_per_change_max: f64,
    /// Largest change of AS's α − β (deg).
    pub as_balance_change_max_deg: f64,
    /// The cells whose winner changes: "matching, CG, R: before → after".
    pub changed: String,
    /// The first-order rule's agreement with the winners.
    pub first_order_agrees: usize,
    /// Cells (both matchings).
    pub cells: usize,
}

/// The reference car over speed and radius.
#[derive(Debug, Clone, Serialize)]
pub struct Reference {
    /// Speed–radius cases.
    pub cases: usize,
    /// Cases where ES has the smallest |PER|.
    pub es_wins_per: usize,
    /// Cases where ES has the smallest lap error.
    pub es_wins_error: usize,
    /// |PER_ES|/|PER_AS|: smallest.
    pub per_ratio_lo: f64,
    /// See `per_ratio_lo`: largest.
    pub per_ratio_hi: f64,
    /// Lap error ES/AS: smallest.
    pub error_ratio_lo: f64,
    /// See `error_ratio_lo`: largest.
    pub error_ratio_hi: f64,
    /// γ at 4 m/s, R = 10 m (deg).
    pub gamma_deg: Trio,
    /// α there (deg).
    pub alpha_deg: Trio,
    /// β there (deg).
    pub beta_deg: Trio,
    /// kα there.
    pub k_alpha: Trio,
    /// ES's margin over AS by |PER| at 4 m/s, R = 5, 10, 20, 40 m.
    pub margin_by_radius: Vec<f64>,
    /// The paper model's |PER| over the measured: smallest.
    pub paper_over_lo: f64,
    /// See `paper_over_lo`: largest.
    pub paper_over_hi: f64,
}

/// The §5.2 turn.
#[derive(Debug, Clone, Serialize)]
pub struct PaperTurn {
    /// PER.
    pub per: Trio,
    /// ES below AS in lap error.
    pub es_below_as: f64,
    /// ES relative to RS (ES/RS − 1).
    pub es_over_rs: f64,
}

/// The decision map's findings.
#[derive(Debug, Clone, Serialize)]
pub struct MapFindings {
    /// Largest |PER from the mean slip − PER measured| of the map: the
    /// report's agreement bound, below which two PERs tie.
    pub agreement: f64,
    /// Same rear-axle radius.
    pub radius: MatchingFindings,
    /// Same CG lateral acceleration.
    pub lat_accel: MatchingFindings,
    /// The AS-against-ES rules.
    pub rule: RuleFindings,
    /// CG 0.9 m, R = 5 m.
    pub oversteer_example: OversteerExample,
    /// The split at the same CG lateral acceleration, CG 1.43 m, R = 5 m.
    pub split_lat_accel: CellAnchor,
    /// Every geometry on one drive layout.
    pub drive_same: DriveSame,
    /// Understeering cells (same rear-axle radius).
    pub understeer_cells: usize,
    /// Of them, ES wins beyond the bound.
    pub understeer_es_wins: usize,
    /// ES's largest margin over AS there.
    pub understeer_as_margin_max: f64,
    /// ES's largest margin over the better of AS and RS there.
    pub understeer_best_margin_max: f64,
    /// ES's largest |margin| at the widest radius.
    pub widest_margin_max: f64,
    /// The widest radius (m).
    pub widest_radius_m: f64,
    /// Oversteering cells (same rear-axle radius).
    pub oversteer_cells: usize,
    /// Of them, AS beats ES beyond the bound.
    pub oversteer_as_wins: usize,
    /// Tables.
    #[serde(skip)]
    pub tables: Tables,
}

/// What the report finds.
#[derive(Debug, Clone, Serialize)]
pub struct Findings {
    /// keys.csv's anchors.
    pub anchors: Anchors,
    /// The decision map.
    pub map: MapFindings,
    /// The reference car over speed and radius.
    pub reference: Reference,
    /// The §5.2 turn.
    pub paper_turn: PaperTurn,
    /// The reference car's table.
    #[serde(skip)]
    pub reference_table: String,
}

/// The report's tables, as markdown.
#[derive(Debug, Clone, Default)]
pub struct Tables {
    /// The balance of each CG.
    pub balance: String,
    /// ES margin, same rear-axle radius.
    pub margin_radius: String,
    /// ES margin, same CG lateral acceleration.
    pub margin_lat_accel: String,
    /// ES margin with every geometry all-wheel driven, same rear-axle radius.
    pub margin_drive_same: String,
    /// The split.
    pub split: String,
    /// The rules per cell.
    pub rules: String,
}

/// The figures both report sizes compute: the anchor cells of the map, the
/// reference car at 4 m/s, R = 10 m (`anchor`, AS, RS, ES) and the §5.2
/// turns.
pub(super) fn anchors(cells: &[MapCell], anchor: &[Summary], turns: &[Summary]) -> Anchors {
    Anchors {
        cells: cells
            .iter()
            .filter(|c| QUICK_CG_M.contains(&c.cg_m) && c.radius_m == QUICK_RADIUS_M)
            .map(|c| (cell_key(c), CellAnchor::of(c)))
            .collect(),
        reference_per: Trio::of(anchor, |s| s.per_measured.unwrap_or(f64::NAN)),
        reference_final_error_m: Trio::of(anchor, |s| s.ideal_final_error_m),
        paper_turn_final_error_m: Trio::of(turns, |s| s.ideal_final_error_m),
    }
}

/// The reference car over speed and radius: `cases` are (V, R, geometry)
/// in threes, AS, RS, ES, as `res`; `anchor` the three at 4 m/s, R = 10 m.
pub(super) fn reference(
    cases: &[(f64, f64, GeometryKind)],
    res: &[Summary],
    anchor: &[Summary],
) -> Reference {
    let (mut es_wins_per, mut es_wins_err) = (0, 0);
    let mut ratios_per = Vec::new();
    let mut ratios_err = Vec::new();
    let mut margin_by_radius = Vec::new();
    for (cs, ss) in cases.chunks(3).zip(res.chunks(3)) {
        let v = cs[0].0;
        let per: Vec<f64> = ss
            .iter()
            .map(|s| s.per_measured.unwrap_or(f64::NAN))
            .collect();
        let err: Vec<f64> = ss.iter().map(|s| s.ideal_final_error_m).collect();
        es_wins_per += usize::from(per[2].abs() < per[0].abs().min(per[1].abs()));
        es_wins_err += usize::from(err[2] < err[0].min(err[1]));
        ratios_per.push(per[2].abs() / per[0].abs());
        ratios_err.push(err[2] / err[0]);
        if v == 4.0 {
            margin_by_radius.push(1.0 - per[2].abs() / per[0].abs());
        }
    }
    let over: Vec<f64> = cases
        .iter()
        .zip(res)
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
    let lo = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Reference {
        cases: ratios_per.len(),
        es_wins_per,
        es_wins_error: es_wins_err,
        per_ratio_lo: lo(&ratios_per),
        per_ratio_hi: hi(&ratios_per),
        error_ratio_lo: lo(&ratios_err),
        error_ratio_hi: hi(&ratios_err),
        gamma_deg: Trio::of(anchor, |s| s.steering_deg),
        alpha_deg: Trio::of(anchor, |s| s.alpha_mean_deg),
        beta_deg: Trio::of(anchor, |s| s.beta_mean_deg),
        k_alpha: Trio::of(anchor, |s| s.k_alpha.unwrap_or(f64::NAN)),
        margin_by_radius,
        paper_over_lo: lo(&over),
        paper_over_hi: hi(&over),
    }
}

/// The §5.2 turns, AS, RS, ES.
pub(super) fn paper_turn(turns: &[Summary]) -> PaperTurn {
    PaperTurn {
        per: Trio::of(turns, |s| s.per_measured.unwrap_or(f64::NAN)),
        es_below_as: 1.0 - turns[2].ideal_final_error_m / turns[0].ideal_final_error_m,
        es_over_rs: turns[2].ideal_final_error_m / turns[1].ideal_final_error_m - 1.0,
    }
}

/// The decision map's findings from its cells and the same cells on one
/// drive layout, with its tables already rendered.
pub(super) fn map(cells: &[MapCell], same: &[MapCell], tables: Tables) -> Result<MapFindings> {
    let (_, radii) = axes(cells);
    let bound = agreement_bound(cells);
    let of = |m: Matching| -> Vec<&MapCell> { cells.iter().filter(|c| c.matching == m).collect() };
    let radius = matching_findings(&of(Matching::Radius), bound);
    let lat_accel = matching_findings(&of(Matching::LateralAccel), bound);
    let rule = rule_findings(cells);
    let missing = |what: &str| crate::Error::BadInput(format!("geometry_ranking: no {what} cell"));
    let ex =
        find(cells, Matching::Radius, 0.9, QUICK_RADIUS_M).ok_or_else(|| missing("oversteer"))?;
    let oversteer_example = OversteerExample {
        k_deg_per_g: deg_per_g(understeer_gradient(0.9, 2.0 * CAR_CF, 2.0 * CAR_CR)),
        alpha_minus_beta_deg: -ex.beta_minus_alpha_deg(),
    };
    let split_lat_accel = CellAnchor::of(
        find(cells, Matching::LateralAccel, 1.43, QUICK_RADIUS_M)
            .ok_or_else(|| missing("lateral-acceleration"))?,
    );
    let drive_same = drive_same_findings(cells, same, bound);
    // The conclusion's figures, same rear-axle radius.
    let k_of = |c: &&MapCell| understeer_gradient(c.cg_m, 2.0 * CAR_CF, 2.0 * CAR_CR);
    let rad = of(Matching::Radius);
    let und: Vec<&&MapCell> = rad.iter().filter(|c| k_of(c) > 0.0).collect();
    let ovr: Vec<&&MapCell> = rad.iter().filter(|c| k_of(c) < 0.0).collect();
    let max_of = |v: &[&&MapCell], f: &dyn Fn(&MapCell) -> f64| {
        v.iter().map(|c| f(c)).fold(f64::NEG_INFINITY, f64::max)
    };
    let widest = radii[radii.len() - 1];
    Ok(MapFindings {
        agreement: bound,
        radius,
        lat_accel,
        rule,
        oversteer_example,
        split_lat_accel,
        drive_same,
        understeer_cells: und.len(),
        understeer_es_wins: und.iter().filter(|c| winner_per(c, bound) == "ES").count(),
        understeer_as_margin_max: max_of(&und, &|c| c.split().0),
        understeer_best_margin_max: max_of(&und, &MapCell::es_margin_per),
        widest_margin_max: und
            .iter()
            .filter(|c| c.radius_m == widest)
            .map(|c| c.es_margin_per().abs())
            .fold(0.0, f64::max),
        widest_radius_m: widest,
        oversteer_cells: ovr.len(),
        oversteer_as_wins: ovr
            .iter()
            .filter(|c| !c.es_beats_as() && c.es_gap_as_per().abs() >= bound)
            .count(),
        tables,
    })
}

/// The AS-against-ES rules against the measured winner, every cell.
fn rule_findings(cells: &[MapCell]) -> RuleFindings {
    let es_wins = |c: &MapCell| c.es_beats_as();
    let thresholds_es: Vec<f64> = cells
        .iter()
        .filter(|c| es_wins(c))
        .filter_map(MapCell::small_angle_threshold)
        .collect();
    let thresholds_as: Vec<f64> = cells
        .iter()
        .filter(|c| !es_wins(c))
        .filter_map(MapCell::small_angle_threshold)
        .collect();
    RuleFindings {
        cells: cells.len(),
        first_order_agrees: cells
            .iter()
            .filter(|c| c.first_order_rule_says_es_beats_as() == es_wins(c))
            .count(),
        small_angle_agrees: cells
            .iter()
            .filter(|c| c.small_angle_rule_says_es_beats_as(0.75) == es_wins(c))
            .count(),
        balance_agrees: cells
            .iter()
            .filter(|c| (c.beta_minus_alpha_deg() > 0.0) == es_wins(c))
            .count(),
        balance_fails: cells
            .iter()
            .filter(|c| (c.beta_minus_alpha_deg() > 0.0) != es_wins(c))
            .count(),
        oversteer_cells: cells
            .iter()
            .filter(|c| c.beta_minus_alpha_deg() < 0.0)
            .count(),
        c_lo: thresholds_es.iter().copied().fold(0.0, f64::max),
        c_hi: thresholds_as.iter().copied().fold(f64::INFINITY, f64::min),
        within_factor_two: cells
            .iter()
            .filter_map(MapCell::small_angle_threshold)
            .filter(|&x| (0.375..=1.5).contains(&x))
            .count(),
    }
}

/// What changes with every geometry all-wheel driven: `same` is `cells` on
/// that layout.
fn drive_same_findings(cells: &[MapCell], same: &[MapCell], bound: f64) -> DriveSame {
    let changes = cells
        .iter()
        .zip(same)
        .filter(|(a, b)| winner_per(a, bound) != winner_per(b, bound))
        .count();
    let margin_change = cells
        .iter()
        .zip(same)
        .map(|(a, b)| (a.es_margin_per() - b.es_margin_per()).abs())
        .fold(0.0, f64::max);
    let as_change = cells
        .iter()
        .zip(same)
        .map(|(a, b)| (abs_per(&b.runs[0]) / abs_per(&a.runs[0]) - 1.0).abs())
        .fold(0.0, f64::max);
    let balance_change = cells
        .iter()
        .zip(same)
        .map(|(a, b)| (a.beta_minus_alpha_deg() - b.beta_minus_alpha_deg()).abs())
        .fold(0.0, f64::max);
    let changed: Vec<String> = cells
        .iter()
        .zip(same)
        .filter(|(a, b)| winner_per(a, bound) != winner_per(b, bound))
        .map(|(a, b)| {
            format!(
                "{}, CG {} m, R = {} m: {} → {}",
                match a.matching {
                    Matching::Radius => "same rear-axle radius",
                    Matching::LateralAccel => "same CG a_y",
                },
                a.cg_m,
                a.radius_m,
                winner_per(a, bound),
                winner_per(b, bound)
            )
        })
        .collect();
    DriveSame {
        as_balance_change_max_deg: balance_change,
        changed: if changed.is_empty() {
            "none".into()
        } else {
            changed.join("; ")
        },
        layout: SAME_DRIVE.name().to_string(),
        es_wins_per_radius: same
            .iter()
            .filter(|c| c.matching == Matching::Radius && winner_per(c, bound) == "ES")
            .count(),
        winner_changes: changes,
        margin_change_max: margin_change,
        as_per_change_max: as_change,
        first_order_agrees: same
            .iter()
            .filter(|c| c.first_order_rule_says_es_beats_as() == c.es_beats_as())
            .count(),
        cells: same.len(),
    }
}

fn matching_findings(cells: &[&MapCell], bound: f64) -> MatchingFindings {
    let k = |c: &&&MapCell| understeer_gradient(c.cg_m, 2.0 * CAR_CF, 2.0 * CAR_CR);
    let margins = |under: bool| -> Vec<f64> {
        cells
            .iter()
            .filter(|c| (k(c) > 0.0) == under)
            .map(|c| c.es_margin_per())
            .collect()
    };
    let (und, ovr) = (margins(true), margins(false));
    let lo = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    MatchingFindings {
        cells: cells.len(),
        es_wins_per: cells
            .iter()
            .filter(|c| winner_per(c, bound) == "ES")
            .count(),
        ties_per: cells
            .iter()
            .filter(|c| winner_per(c, bound) == "tie")
            .count(),
        es_wins_error: cells
            .iter()
            .filter(|c| winner_error(c, bound) == "ES")
            .count(),
        ties_error: cells
            .iter()
            .filter(|c| winner_error(c, bound) == "tie")
            .count(),
        understeer_margin_lo: lo(&und),
        understeer_margin_hi: hi(&und),
        oversteer_margin_lo: lo(&ovr),
        oversteer_margin_hi: hi(&ovr),
    }
}
