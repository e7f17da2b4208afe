//! geometry_ranking.md's decision map: the reference car's AS, RS and ES
//! over CG position × radius, matched by rear-axle radius or by CG
//! lateral acceleration, and what decides each cell.

use crate::analysis::Summary;
use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::{per_general, steering_for_radius, Geometry};
use crate::physics::vehicle::Drive;
use crate::scenario::file::TyreFile;
use crate::scenario::SteeringFile;
use crate::validate::run_all;
use crate::validate::vehicles::{
    load_sensitive, VehicleParams, CAR_CF, CAR_CR, CAR_FZ_FRONT_N, CAR_FZ_REAR_N,
};
use crate::Result;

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
pub(super) const WHEELBASE_M: f64 = 2.6;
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
pub fn balance_car(
    kind: GeometryKind,
    cg_m: f64,
    speed_mps: f64,
    steering: SteeringFile,
) -> VehicleParams {
    let mut p = VehicleParams::car(kind, speed_mps, steering);
    p.cg_ahead_of_rear_m = cg_m;
    let front = MASS_KG * G * cg_m / WHEELBASE_M / 2.0;
    let rear = MASS_KG * G * (WHEELBASE_M - cg_m) / WHEELBASE_M / 2.0;
    p.front_tyre = load_sensitive(TyreFile::linear, CAR_CF, front);
    p.rear_tyre = load_sensitive(TyreFile::linear, CAR_CR, rear);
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

pub(super) fn abs_per(s: &Summary) -> f64 {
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

/// PER to first order in the slip angles and exact in γ, from eq. (1),
/// (3), (5) against (2), (4), (6) (derivation in geometry_ranking.md):
/// with ε = α − β,
/// AS: ε cot γ − β tan γ; RS: ε cot γ − β l₂ sin γ/(l₁ + l₂ cos γ)
/// (−β tan(γ/2) at l₁ = l₂); ES: ε cot 2γ − β tan γ.
/// The form (α − β)/γ − β tan γ keeps only the first term of
/// cot γ = 1/γ − γ/3 − …, and drops (α − β)γ/3, of the order of β tan γ.
pub fn first_order_per(g: &Geometry, gamma_rad: f64, alpha_rad: f64, beta_rad: f64) -> f64 {
    let (gm, e, b) = (gamma_rad, alpha_rad - beta_rad, beta_rad);
    match *g {
        Geometry::Ackermann { .. } => e / gm.tan() - b * gm.tan(),
        Geometry::Articulated { l1_m, l2_m } => {
            e / gm.tan() - b * l2_m * gm.sin() / (l1_m + l2_m * gm.cos())
        }
        Geometry::Explicit { .. } => e / (2.0 * gm).tan() - b * gm.tan(),
    }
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

    /// AS's steady γ, α, β (rad).
    pub(super) fn as_slip(&self) -> (f64, f64, f64) {
        let a = &self.runs[0];
        (
            a.steering_deg.to_radians(),
            a.alpha_mean_deg.to_radians(),
            a.beta_mean_deg.to_radians(),
        )
    }

    /// The small-angle rule: ES beats AS by |PER| with AS's measured slip
    /// iff (α − β)/γ < c β tan γ (AS's γ, α, β; c = ¾ is the small-angle
    /// limit of [`first_order_per`], valid while 3(α − β) < 4β).
    pub fn small_angle_rule_says_es_beats_as(&self, c: f64) -> bool {
        let (g, al, be) = self.as_slip();
        (al - be) / g < c * be * g.tan()
    }

    /// (α − β)/(γ β tan γ) of AS's slip where it oversteers (α > β): the
    /// coefficient at which the small-angle rule changes its verdict on
    /// this cell. `None` under understeer, where every c ≥ 0 says ES.
    pub fn small_angle_threshold(&self) -> Option<f64> {
        let (g, al, be) = self.as_slip();
        (al > be && be > 0.0).then(|| (al - be) / g / (be * g.tan()))
    }

    /// The first-order rule: ES beats AS iff |PER_ES| < |PER_AS| by
    /// [`first_order_per`], each at its own steady γ with AS's measured α,
    /// β (the slip both would have if it followed a_y alone).
    pub fn first_order_rule_says_es_beats_as(&self) -> bool {
        let (ga, al, be) = self.as_slip();
        let ge = self.runs[2].steering_deg.to_radians();
        let geo = |k: GeometryKind| k.with_length(WHEELBASE_M, 1.0).expect("valid");
        first_order_per(&geo(GeometryKind::Explicit), ge, al, be).abs()
            < first_order_per(&geo(GeometryKind::Ackermann), ga, al, be).abs()
    }

    /// |PER_ES| − min(|PER_AS|, |PER_RS|), measured: negative where ES wins.
    pub fn es_gap_per(&self) -> f64 {
        abs_per(&self.runs[2]) - abs_per(&self.runs[0]).min(abs_per(&self.runs[1]))
    }

    /// ES's lap error less the better of AS's and RS's (m).
    pub fn es_gap_error(&self) -> f64 {
        let e: Vec<f64> = self.runs.iter().map(|s| s.ideal_final_error_m).collect();
        e[2] - e[0].min(e[1])
    }

    /// |PER_ES| − |PER_AS|, measured.
    pub fn es_gap_as_per(&self) -> f64 {
        abs_per(&self.runs[2]) - abs_per(&self.runs[0])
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
                    let probe = balance_car(kind, x, MAP_SPEED_MPS, SteeringFile::Radius(1.0));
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
                    let mut p = balance_car(kind, x, v, SteeringFile::Radius(rear));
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

/// Key of a map cell (no dots: a key is a path of keys.csv).
pub fn cell_key(c: &MapCell) -> String {
    format!("{}_cg{}_r{}", c.matching.name(), c.cg_m, c.radius_m).replace('.', "_")
}

/// The map's cells with AS on drive layout `drive` (all-wheel, rear): RS
/// and ES keep their runs where the layout is their usual all-wheel
/// drive, else all three are rerun.
pub fn same_drive(cells: &[MapCell], drive: Drive) -> Result<Vec<MapCell>> {
    let rerun: Vec<usize> = match drive {
        Drive::All => vec![0],
        _ => vec![0, 1, 2],
    };
    let mut scen = Vec::new();
    for c in cells {
        for &i in &rerun {
            let kind = GeometryKind::ALL[i];
            let (rear, v) = c.commands[i];
            let mut p = balance_car(kind, c.cg_m, v, SteeringFile::Radius(rear));
            p.duration_s = std::f64::consts::TAU * rear / v;
            p.steady_after_s = p.duration_s / 2.0;
            p.drive = Some(drive);
            scen.push(p.scenario(&format!(
                "map_same_{}_{}_{}_{}",
                c.matching.name(),
                kind.name(),
                c.cg_m,
                c.radius_m
            ))?);
        }
    }
    let res = run_all(&scen)?;
    Ok(cells
        .iter()
        .zip(res.chunks(rerun.len()))
        .map(|(c, new)| {
            let mut c = c.clone();
            for (&i, r) in rerun.iter().zip(new) {
                c.runs[i] = r.clone();
            }
            c
        })
        .collect())
}

/// Handling class by the sign of K (K within ±1e-5 rad/(m/s²) neutral).
pub(super) fn class(k: f64) -> &'static str {
    if k > 1e-5 {
        "understeer"
    } else if k < -1e-5 {
        "oversteer"
    } else {
        "neutral"
    }
}

/// K in deg/g.
pub(super) fn deg_per_g(k: f64) -> f64 {
    k * G * 180.0 / std::f64::consts::PI
}

/// A cell's winner by |PER| among AS, RS, ES, or "tie" where the best two
/// differ by less than `bound`.
pub(super) fn winner_per(c: &MapCell, bound: f64) -> &'static str {
    let mut v: Vec<(f64, usize)> = c.runs.iter().map(abs_per).zip(0..3).collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    if v[1].0 - v[0].0 < bound {
        "tie"
    } else {
        GeometryKind::ALL[v[0].1].abbreviation()
    }
}

/// A cell's winner by lap error, or "tie" within 2πR times `bound`: the lap
/// error a PER difference of `bound` makes on a lap of radius R.
pub(super) fn winner_error(c: &MapCell, bound: f64) -> &'static str {
    let mut v: Vec<(f64, usize)> = c
        .runs
        .iter()
        .map(|s| s.ideal_final_error_m)
        .zip(0..3)
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    if v[1].0 - v[0].0 < std::f64::consts::TAU * c.commands[0].0 * bound {
        "tie"
    } else {
        GeometryKind::ALL[v[0].1].abbreviation()
    }
}

pub(super) fn find(set: &[MapCell], m: Matching, x: f64, r: f64) -> Option<&MapCell> {
    set.iter()
        .find(|c| c.matching == m && c.cg_m == x && c.radius_m == r)
}

/// The CG positions and the radii of `cells`, each sorted, once each.
pub(super) fn axes(cells: &[MapCell]) -> (Vec<f64>, Vec<f64>) {
    let cgs: Vec<f64> = {
        let mut v: Vec<f64> = cells.iter().map(|c| c.cg_m).collect();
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
    (cgs, radii)
}

/// The report's agreement bound: the largest [`MapCell::closure`] of the
/// map, below which two PERs tie.
pub(super) fn agreement_bound(cells: &[MapCell]) -> f64 {
    cells.iter().map(MapCell::closure).fold(0.0, f64::max)
}
