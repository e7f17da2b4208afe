//! `cosim rank`: which steering geometry for *this* vehicle? The user's
//! vehicle is rebuilt in the three geometries by one matching rule, each is
//! driven through the user's duty cycle of steady turns (radii × speeds),
//! and the geometries are ranked per operating point by the PER and by the
//! dead-reckoning error per 100 m under their own emergent slip.
//!
//! **The matching rule.** Kept from the user's vehicle: total mass, yaw
//! inertia about the combined CG, CG position ahead of the rear axle as a
//! fraction of the wheelbase L, CG height, track, front and rear tyres,
//! steering lock and rate, drive-force limit, rolling resistance, v_min and
//! the ground's default μ. AS and ES have wheelbase L (RS: L = l₁ + l₂); RS
//! keeps the user's l₁/l₂ if the user's vehicle is articulated, else
//! l₁ = l₂ = L/2, with two frames whose combined mass, CG and yaw inertia
//! equal the rigid body's (each frame's CG at L/8 from its axle, the frames'
//! own inertias sharing by mass what the parallel-axis terms leave). The
//! articulation actuator is the user's, or a servo stiff enough for the
//! vehicle's mass (see [`servo_for`]). Terrain patches are dropped: a steady
//! turn over patches would rank the terrain, not the geometry. Drive layout:
//! the user's for all three ([`DriveRule::Same`]) or each geometry's usual
//! one ([`DriveRule::Usual`]: AS rear, RS and ES all-wheel).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::analysis::Summary;
use crate::format::{csv_text, fixed, md_table, num, opt};
use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::Geometry;
use crate::observe::{Observer, Tally};
use crate::physics::driver::SpeedSpec;
use crate::physics::vehicle::{ArticulationSpec, BodySpec, Drive};
use crate::pipeline::run_and_analyse;
use crate::report::output::StagedDir;
use crate::scenario::file::{StartFile, SteeringFile};
use crate::scenario::{Scenario, ScenarioFile};
use crate::{Error, Result};

/// Which drive layout each geometry gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveRule {
    /// The user's drive layout for all three.
    Same,
    /// Each geometry's usual layout: AS rear, RS and ES all-wheel.
    Usual,
}

/// The user's question: a vehicle and its duty cycle.
#[derive(Debug, Clone)]
pub struct RankPlan {
    /// The user's checked scenario (its vehicle and ground).
    pub base: Scenario,
    /// Path radii of the rear-axle midpoint (m), positive.
    pub radii_m: Vec<f64>,
    /// Speeds (m/s), positive.
    pub speeds_mps: Vec<f64>,
    /// Drive layouts.
    pub drive: DriveRule,
    /// The command line that reproduces the ranking, for the report.
    pub command: String,
}

/// Why a geometry has no result at an operating point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Skipped {
    /// The rebuilt scenario fails its check (a radius beyond the steering lock).
    #[error("not run: {0}")]
    NotRun(#[from] crate::scenario::Violation),
    /// The run diverged or its analysis met a singular point.
    #[error("failed: {0}")]
    Failed(String),
}

/// One geometry at one operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct RankRow {
    /// Geometry.
    pub geometry: GeometryKind,
    /// Commanded path radius (m).
    pub radius_m: f64,
    /// Commanded speed (m/s).
    pub speed_mps: f64,
    /// The run's summary, or why it could not run.
    pub outcome: std::result::Result<Summary, Skipped>,
}

impl RankRow {
    fn summary(&self) -> Option<&Summary> {
        self.outcome.as_ref().ok()
    }

    /// Ideal dead-reckoning error at the end of the run per 100 m travelled (m).
    pub fn dead_reckoning_error_per_100m_m(&self) -> Option<f64> {
        self.summary()
            .map(|s| 100.0 * s.ideal_final_error_m / s.distance_m.max(1e-12))
    }
}

/// An articulation servo for a vehicle of mass `m` (kg): the stiffness and
/// torque of `scenarios/mine_turn.ron`'s 46 t loader (5e6 N·m/rad,
/// 3.5e5 N·m, damping 0.1 s of stiffness), scaled with the mass.
pub(crate) fn servo_for(m: f64) -> ArticulationSpec {
    let scale = m / 46_000.0;
    ArticulationSpec {
        stiffness_nm_per_rad: 5.0e6 * scale,
        damping_nms_per_rad: 5.0e5 * scale,
        max_torque_nm: 3.5e5 * scale,
    }
}

/// The user's vehicle rebuilt as `kind` by the matching rule, driven on a
/// steady turn of `radius_m` at `speed_mps` for one lap (at least 20 s),
/// its steady part the second half.
pub fn matched_scenario(
    plan: &RankPlan,
    kind: GeometryKind,
    radius_m: f64,
    speed_mps: f64,
) -> std::result::Result<Scenario, crate::scenario::Violation> {
    let user = plan.base.file();
    let v = plan.base.vehicle();
    let l = v.geometry.length_m();
    let m = v.mass_kg();
    let x = v.cg_ahead_of_rear_axle_m();
    let i = combined_yaw_inertia(user, x);
    let geometry = match kind {
        GeometryKind::Ackermann => Geometry::Ackermann { wheelbase_m: l },
        GeometryKind::Explicit => Geometry::Explicit { wheelbase_m: l },
        GeometryKind::Articulated => match v.geometry {
            g @ Geometry::Articulated { .. } => g,
            _ => Geometry::Articulated {
                l1_m: l / 2.0,
                l2_m: l / 2.0,
            },
        },
    };
    let duration_s = (std::f64::consts::TAU * radius_m / speed_mps).max(20.0);
    plan.base.edited(|f: &mut ScenarioFile| {
        f.name = format!("rank_{}_{radius_m}_{speed_mps}", kind.name());
        f.duration_s = duration_s;
        f.analysis.steady_after_s = Some(duration_s / 2.0);
        f.analysis.k_alpha = None;
        f.analysis.k_beta = None;
        f.terrain.patches.clear();
        f.driver.steering = SteeringFile::Radius(radius_m);
        f.driver.speed = SpeedSpec::Constant(speed_mps);
        f.start = StartFile {
            x_m: 0.0,
            y_m: -radius_m,
            heading_deg: 0.0,
            speed_mps: None,
            gamma_deg: None,
            body_velocity: None,
        };
        let veh = &mut f.vehicle;
        veh.geometry = geometry;
        match geometry {
            Geometry::Articulated { l1_m, l2_m } => {
                if !v.geometry.is_articulated() {
                    let [front, rear] = BodySpec::frames_for(m, i, x, l1_m, l2_m);
                    veh.front_frame = Some(front);
                    veh.rear_frame = Some(rear);
                    veh.articulation = servo_for(m);
                }
                veh.body = None;
            }
            _ => {
                veh.body = Some(BodySpec {
                    mass_kg: m,
                    yaw_inertia_kgm2: i,
                    cg_from_axle_m: x,
                });
                veh.front_frame = None;
                veh.rear_frame = None;
            }
        }
        if plan.drive == DriveRule::Usual {
            veh.drive = match kind {
                GeometryKind::Ackermann => Drive::Rear,
                GeometryKind::Articulated | GeometryKind::Explicit => Drive::All,
            };
        }
    })
}

/// Yaw inertia (kg·m²) of the user's vehicle about its combined CG, `x`
/// ahead of the rear axle: the body's own, or the two frames' with their
/// parallel-axis terms (straight configuration).
fn combined_yaw_inertia(f: &ScenarioFile, x: f64) -> f64 {
    let v = &f.vehicle;
    match (v.body, v.front_frame, v.rear_frame, v.geometry) {
        (Some(b), _, _, _) => b.yaw_inertia_kgm2,
        (None, Some(fr), Some(rr), Geometry::Articulated { l1_m, l2_m }) => {
            let l = l1_m + l2_m;
            let d1 = (l - fr.cg_from_axle_m) - x;
            let d2 = x - rr.cg_from_axle_m;
            fr.yaw_inertia_kgm2 + rr.yaw_inertia_kgm2 + fr.mass_kg * d1 * d1 + rr.mass_kg * d2 * d2
        }
        _ => f64::NAN,
    }
}

/// Runs every geometry at every operating point in parallel; rows in the
/// order geometry-major within each (radius, speed). `observer` is told the
/// runs finished and asked before each run whether to go on; when it says
/// no, the ranking fails with [`Error::Cancelled`].
pub fn rank(plan: &RankPlan, observer: &dyn Observer) -> Result<Vec<RankRow>> {
    let mut points = Vec::new();
    for &r in &plan.radii_m {
        for &v in &plan.speeds_mps {
            for kind in GeometryKind::ALL {
                points.push((kind, r, v));
            }
        }
    }
    let tally = Tally::start(observer, points.len() as u64, "runs");
    points
        .par_iter()
        .map(|&(kind, radius_m, speed_mps)| {
            if !tally.keep_going() {
                return Err(Error::Cancelled);
            }
            let row = RankRow {
                geometry: kind,
                radius_m,
                speed_mps,
                outcome: matched_scenario(plan, kind, radius_m, speed_mps)
                    .map_err(Skipped::from)
                    .and_then(|s| {
                        run_and_analyse(&s)
                            .map(|o| o.summary)
                            .map_err(|e| Skipped::Failed(e.to_string()))
                    }),
            };
            tally.add(1);
            Ok(row)
        })
        .collect()
}

/// Columns of ranking.csv.
pub const HEADER: [&str; 10] = [
    "geometry",
    "radius_m",
    "speed_mps",
    "lat_accel_mps2",
    "alpha_deg",
    "beta_deg",
    "per",
    "dead_reckoning_error_per_100m_m",
    "steering_deg",
    "note",
];

fn csv_row(r: &RankRow) -> Vec<String> {
    let s = r.summary();
    vec![
        r.geometry.name().into(),
        num(r.radius_m),
        num(r.speed_mps),
        opt(s.map(|s| s.lat_accel_mean_mps2)),
        opt(s.map(|s| s.alpha_mean_deg)),
        opt(s.map(|s| s.beta_mean_deg)),
        opt(s.and_then(|s| s.per_measured)),
        opt(r.dead_reckoning_error_per_100m_m()),
        opt(s.map(|s| s.steering_deg)),
        r.outcome
            .as_ref()
            .err()
            .map(ToString::to_string)
            .unwrap_or_default(),
    ]
}

/// The winner at one operating point by one measure, with its margin.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// Radius (m).
    pub radius_m: f64,
    /// Speed (m/s).
    pub speed_mps: f64,
    /// Best geometry by |PER| and its margin over the runner-up,
    /// 1 − |PER_best| / |PER_second|.
    pub by_per: Option<(GeometryKind, f64)>,
    /// Best geometry by dead-reckoning error per 100 m and its margin.
    pub by_dead_reckoning: Option<(GeometryKind, f64)>,
}

fn winner(
    rows: &[&RankRow],
    measure: impl Fn(&RankRow) -> Option<f64>,
) -> Option<(GeometryKind, f64)> {
    let mut scored: Vec<(GeometryKind, f64)> = rows
        .iter()
        .filter_map(|r| measure(r).map(|m| (r.geometry, m.abs())))
        .filter(|(_, m)| m.is_finite())
        .collect();
    scored.sort_by(|a, b| a.1.total_cmp(&b.1));
    match scored.as_slice() {
        [best, second, ..] if second.1 > 0.0 => Some((best.0, 1.0 - best.1 / second.1)),
        [best, ..] => Some((best.0, 0.0)),
        [] => None,
    }
}

/// The winners at every operating point.
pub fn verdicts(rows: &[RankRow]) -> Vec<Verdict> {
    let mut out: Vec<Verdict> = Vec::new();
    for r in rows {
        if out
            .iter()
            .any(|v| v.radius_m == r.radius_m && v.speed_mps == r.speed_mps)
        {
            continue;
        }
        let here: Vec<&RankRow> = rows
            .iter()
            .filter(|x| x.radius_m == r.radius_m && x.speed_mps == r.speed_mps)
            .collect();
        out.push(Verdict {
            radius_m: r.radius_m,
            speed_mps: r.speed_mps,
            by_per: winner(&here, |x| x.summary().and_then(|s| s.per_measured)),
            by_dead_reckoning: winner(&here, RankRow::dead_reckoning_error_per_100m_m),
        });
    }
    out
}

/// Writes `out_dir/rank_<name>/` with ranking.csv and report.md; returns it.
pub fn write(out_dir: &Path, plan: &RankPlan, rows: &[RankRow]) -> Result<PathBuf> {
    let name = format!("rank_{}", plan.base.name());
    let stage = StagedDir::new(out_dir, &name)?;
    let table: Vec<Vec<String>> = rows.iter().map(csv_row).collect();
    let path = stage.path("ranking.csv");
    std::fs::write(&path, csv_text(&HEADER, &table)).map_err(|e| Error::io(&path, e))?;
    let path = stage.path("report.md");
    std::fs::write(&path, markdown(plan, rows)).map_err(|e| Error::io(&path, e))?;
    stage.commit()
}

fn markdown(plan: &RankPlan, rows: &[RankRow]) -> String {
    let v = plan.base.vehicle();
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Which steering geometry for `{}`?\n",
        plan.base.name()
    );
    let _ = write!(
        md,
        "The vehicle of `{}` ({}, {:.0} kg, L = {} m, CG {:.3} m ahead of the rear axle, tyres {} / {}, μ = {}) ",
        plan.base.name(),
        v.geometry.name(),
        v.mass_kg(),
        v.geometry.length_m(),
        v.cg_ahead_of_rear_axle_m(),
        v.front_tyre.name(),
        v.rear_tyre.name(),
        plan.base.terrain().default_mu,
    );
    let _ = write!(
        md,
        "rebuilt as AS, RS and ES by the matching rule below and driven on steady turns: radii {:?} m × speeds {:?} m/s, ",
        plan.radii_m,
        plan.speeds_mps,
    );
    let _ = writeln!(
        md,
        "one lap each (at least 20 s), means over the second half. Drive: {}.\n",
        match plan.drive {
            DriveRule::Same => "the user's layout for all three",
            DriveRule::Usual => "AS rear, RS and ES all-wheel",
        }
    );
    let verdicts = verdicts(rows);
    let mut wins = [0usize; 3];
    for vd in &verdicts {
        if let Some((g, _)) = vd.by_dead_reckoning {
            wins[GeometryKind::ALL.iter().position(|k| *k == g).unwrap_or(0)] += 1;
        }
    }
    let _ = writeln!(
        md,
        "**Findings.** Smallest dead-reckoning error per 100 m: AS at {}, RS at {}, ES at {} of {} operating points (where the runs were possible; the margin is 1 − best/second of the three).\n",
        wins[0],
        wins[1],
        wins[2],
        verdicts.len()
    );
    let cell = |w: Option<(GeometryKind, f64)>| {
        w.map_or("—".into(), |(g, m)| {
            format!("{} by {} %", g.abbreviation(), fixed(100.0 * m, 1))
        })
    };
    let vt: Vec<Vec<String>> = verdicts
        .iter()
        .map(|vd| {
            vec![
                num(vd.radius_m),
                num(vd.speed_mps),
                cell(vd.by_per),
                cell(vd.by_dead_reckoning),
            ]
        })
        .collect();
    md.push_str(&md_table(
        &[
            "R (m)",
            "V (m/s)",
            "best by |PER|",
            "best by dead reckoning / 100 m",
        ],
        &vt,
    ));
    let _ = writeln!(md, "\n## Every run\n");
    let rt: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let s = r.summary();
            let f = |x: Option<f64>, d| x.map_or("—".into(), |x| fixed(x, d));
            vec![
                r.geometry.abbreviation().into(),
                num(r.radius_m),
                num(r.speed_mps),
                f(s.map(|s| s.steering_deg), 3),
                f(s.map(|s| s.lat_accel_mean_mps2), 3),
                f(s.map(|s| s.alpha_mean_deg), 4),
                f(s.map(|s| s.beta_mean_deg), 4),
                f(s.and_then(|s| s.per_measured), 5),
                f(r.dead_reckoning_error_per_100m_m(), 3),
                r.outcome
                    .as_ref()
                    .err()
                    .map(ToString::to_string)
                    .unwrap_or_default(),
            ]
        })
        .collect();
    md.push_str(&md_table(
        &[
            "geometry",
            "R (m)",
            "V (m/s)",
            "γ (deg)",
            "a_y (m/s²)",
            "α (deg)",
            "β (deg)",
            "PER",
            "DR error / 100 m (m)",
            "note",
        ],
        &rt,
    ));
    let _ = write!(
        md,
        "\n## The matching rule\n\nSame total mass, yaw inertia about the combined CG, CG position ahead of the rear axle, CG height, track, tyres, "
    );
    let _ = write!(
        md,
        "steering lock and rate, drive-force limit, rolling resistance and ground μ. "
    );
    let _ = write!(
        md,
        "AS and ES get wheelbase L, RS l₁ + l₂ = L (the user's l₁/l₂ if articulated, else l₁ = l₂) with two frames of the same combined mass, CG and inertia. "
    );
    let _ = writeln!(
        md,
        "Terrain patches are dropped. Data: `ranking.csv`. Regenerate: `{}`.",
        plan.command
    );
    md
}
