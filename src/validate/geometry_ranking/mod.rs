//! geometry_ranking.md: AS, RS and ES under emergent slip.
//!
//! The study runs in three parts: `map` the decision map (CG position ×
//! radius), `findings` what the runs say, `render` the tables, figures
//! and the filled template. This module runs the reference car and the
//! §5.2 turns and puts the parts together.

mod findings;
mod map;
mod render;

pub use findings::{
    Anchors, CellAnchor, DriveSame, Findings, MapFindings, MatchingFindings, OversteerExample,
    PaperTurn, Reference, RuleFindings, Tables, Trio,
};
pub use map::{
    balance_car, cell_key, cg_radius, decision_map, first_order_per, rear_radius_for_cg_radius,
    same_drive, understeer_gradient, understeer_gradient_reference_tyres, MapCell, Matching,
    MAP_CG_M, MAP_RADII_M, MAP_SPEED_MPS, QUICK_CG_M, QUICK_RADIUS_M,
};

use std::path::Path;

use super::vehicles::VehicleParams;
use super::{run_all, Report, Size};
use crate::analysis::Summary;
use crate::kinematics::geometry::GeometryKind;
use crate::physics::vehicle::Drive;
use crate::scenario::SteeringFile;
use crate::Result;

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

const TITLE: &str = "Does the paper's ranking survive physics?";

/// The drive layout of the same-drive map: the one RS and ES already have.
pub const SAME_DRIVE: Drive = Drive::All;

/// Builds the report; the §5.2 turns come from `scenarios_dir`.
pub fn report(scenarios_dir: &Path, size: Size) -> Result<Report> {
    let map_cgs = size.pick(MAP_CG_M.to_vec(), QUICK_CG_M.to_vec());
    let map_radii = size.pick(MAP_RADII_M.to_vec(), vec![QUICK_RADIUS_M]);
    let cells = decision_map(
        &map_cgs,
        &map_radii,
        &[Matching::Radius, Matching::LateralAccel],
    )?;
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
            let mut p = VehicleParams::car(kind, v, SteeringFile::Radius(r));
            // One full turn, as in the paper's Fig. 9 and 13.
            p.duration_s = std::f64::consts::TAU * r / v;
            p.steady_after_s = p.duration_s / 2.0;
            p.scenario(&format!("rank_{}_{v}_{r}", kind.name()))
        })
        .collect::<Result<Vec<_>>>()?;
    let res: Vec<Summary> = run_all(&scen)?;
    let turns = paper_turns(scenarios_dir)?;
    let anchor: Vec<Summary> = cases
        .iter()
        .zip(&res)
        .filter(|(c, _)| c.0 == 4.0 && c.1 == 10.0)
        .map(|(_, s)| s.clone())
        .collect();
    let anchors = findings::anchors(&cells, &anchor, &turns);
    if size == Size::Quick {
        return Ok(Report::quick("geometry_ranking", TITLE, &anchors));
    }
    let same = same_drive(&cells, SAME_DRIVE)?;
    let mut files = Vec::new();
    let reference_table = render::reference_table(&cases, &res, &mut files)?;
    let map_tables = render::map_tables(&cells, &same, &mut files)?;
    let reference = findings::reference(&cases, &res, &anchor);
    let paper_turn = findings::paper_turn(&turns);
    let findings = Findings {
        anchors,
        map: findings::map(&cells, &same, map_tables)?,
        reference,
        paper_turn,
        reference_table,
    };
    render::write(&findings, &radii, files)
}
