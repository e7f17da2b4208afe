//! Fig. 7, 9, 12, 13: one lap of the §5.2 turn with random-walk slip.

use super::{Figure, WALK_SEED};
use crate::format::{csv_text, num};
use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::paper::*;
use crate::kinematics::slip_process::RandomWalk;
use crate::kinematics::{
    dead_reckon, steering_for_radius, InputSample, Pose, SlipInputs, SlipMode,
};
use crate::report::plot::{Chart, Series};
use crate::Result;

/// One vehicle's lap in Fig. 7–9 or 12–13.
pub struct Lap {
    /// Geometry.
    pub kind: GeometryKind,
    /// γ of the §5.2 turn (rad).
    pub gamma_rad: f64,
    /// α, β at each step (rad).
    pub slip_rad: Vec<(f64, f64)>,
    /// Slip path.
    pub slip_path: Vec<Pose>,
    /// Ideal path.
    pub ideal_path: Vec<Pose>,
}

impl Lap {
    /// Distance between ideal and slip positions at each step (m), Fig. 9/13.
    pub fn error_m(&self) -> Vec<f64> {
        self.slip_path
            .iter()
            .zip(&self.ideal_path)
            .map(|(a, b)| a.distance_m(b))
            .collect()
    }
}

/// The random walks of Fig. 8: (k_α, k_β) for each of the 360 steps.
pub fn fig8_walk() -> Vec<(f64, f64)> {
    let (wa, wb) = RandomWalk::paper_fig8();
    wa.sample(PAPER_STEPS, WALK_SEED)
        .into_iter()
        .zip(wb.sample(PAPER_STEPS, WALK_SEED + 1))
        .collect()
}

/// One lap of the §5.2 turn for each geometry with the random-walk slip.
/// `same_angles`: apply the RS slip *angles* to all three (Fig. 12–13)
/// instead of each vehicle's own k·γ (Fig. 7–9).
pub fn laps(same_angles: bool) -> Vec<Lap> {
    laps_for(&fig8_walk(), same_angles)
}

/// As [`laps`] with the slip percentages `walk` (k_α, k_β per step).
pub fn laps_for(walk: &[(f64, f64)], same_angles: bool) -> Vec<Lap> {
    let lap_s = std::f64::consts::TAU * PAPER_RADIUS_M; // V = 1 m/s
    let dt = lap_s / walk.len() as f64;
    let rs = GeometryKind::Articulated
        .with_length(PAPER_LENGTH_M, 1.0)
        .expect("valid");
    let gamma_rs = steering_for_radius(&rs, PAPER_RADIUS_M).expect("reachable");
    GeometryKind::ALL
        .into_iter()
        .map(|kind| {
            let geom = kind.with_length(PAPER_LENGTH_M, 1.0).expect("valid");
            let gamma = steering_for_radius(&geom, PAPER_RADIUS_M).expect("reachable");
            let slip_gamma = if same_angles { gamma_rs } else { gamma };
            let slip_rad: Vec<(f64, f64)> = walk
                .iter()
                .map(|&(ka, kb)| (ka * slip_gamma, kb * slip_gamma))
                .collect();
            let samples: Vec<InputSample> = slip_rad
                .iter()
                .enumerate()
                .map(|(i, &(a, b))| InputSample {
                    t_s: i as f64 * dt,
                    inputs: SlipInputs {
                        v_mps: 1.0,
                        gamma_rad: gamma,
                        gamma_rate_radps: 0.0,
                        alpha_rad: a,
                        beta_rad: b,
                    },
                })
                .collect();
            // Rear-axle midpoint at (0, −3) moving along +x (ES: θ − γ = 0).
            let theta0 = if kind == GeometryKind::Explicit {
                gamma
            } else {
                0.0
            };
            let start = Pose::new(0.0, -PAPER_RADIUS_M, theta0);
            let slip_path =
                dead_reckon(&geom, SlipMode::WithSlip, start, &samples).expect("regular");
            let ideal_path = dead_reckon(&geom, SlipMode::Ideal, start, &samples).expect("regular");
            Lap {
                kind,
                gamma_rad: gamma,
                slip_rad,
                slip_path,
                ideal_path,
            }
        })
        .collect()
}

pub(super) fn lap_figures(same_angles: bool) -> Result<(Figure, Figure)> {
    let laps = laps(same_angles);
    let (path_n, err_n) = if same_angles { (12, 13) } else { (7, 9) };
    let mut rows = Vec::new();
    let mut paths = Chart {
        title: format!("Fig. {path_n}: estimated position over one lap, R = 3 m"),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        equal_aspect: true,
        ..Default::default()
    };
    let mut errors = Chart {
        title: format!("Fig. {err_n}: accumulated error, ideal against slip position"),
        x_label: "step".into(),
        y_label: "error (m)".into(),
        ..Default::default()
    };
    paths.series.push(
        Series::new(
            "ideal R = 3 m",
            laps[0].ideal_path.iter().map(|p| (p.x_m, p.y_m)).collect(),
        )
        .color(0),
    );
    for (i, lap) in laps.iter().enumerate() {
        let err = lap.error_m();
        for (n, ((p, q), (a, b))) in lap
            .slip_path
            .iter()
            .zip(&lap.ideal_path)
            .zip(&lap.slip_rad)
            .enumerate()
        {
            rows.push(vec![
                lap.kind.name().into(),
                n.to_string(),
                num(lap.gamma_rad.to_degrees()),
                num(a.to_degrees()),
                num(b.to_degrees()),
                num(p.x_m),
                num(p.y_m),
                num(q.x_m),
                num(q.y_m),
                num(err[n]),
            ]);
        }
        paths.series.push(
            Series::new(
                lap.kind.abbreviation(),
                lap.slip_path.iter().map(|p| (p.x_m, p.y_m)).collect(),
            )
            .color(i + 1),
        );
        errors.series.push(
            Series::new(
                lap.kind.abbreviation(),
                err.iter()
                    .enumerate()
                    .map(|(n, e)| (n as f64, *e))
                    .collect(),
            )
            .color(i + 1),
        );
    }
    let header = [
        "geometry",
        "step",
        "steering_deg",
        "alpha_deg",
        "beta_deg",
        "x_m",
        "y_m",
        "ideal_x_m",
        "ideal_y_m",
        "error_m",
    ];
    let csv = csv_text(&header, &rows);
    let what = if same_angles {
        "the RS slip angles applied to all three"
    } else {
        "each vehicle's own k·γ"
    };
    Ok((
        Figure {
            stem: format!("fig{path_n:02}"),
            caption: format!("Fig. {path_n}: paths over one lap with random-walk slip ({what})"),
            csv: csv.clone(),
            svg: paths.to_svg()?,
        },
        Figure {
            stem: format!("fig{err_n:02}"),
            caption: format!("Fig. {err_n}: distance between ideal and slip position ({what})"),
            csv,
            svg: errors.to_svg()?,
        },
    ))
}

// ------------------------------------------------------------ ensemble ----

/// §5.2: "oversteering … related to a bigger rear slip angle α than front
/// slip angle β until step 150": α > β at steps 0–149.
pub const OVERSTEER_UNTIL: usize = 150;
/// §5.2: "an understeering occurred due to a bigger front slip angle β
/// from step 200": β > α at steps 200–359.
pub const UNDERSTEER_FROM: usize = 200;
/// Walks in the ensemble of Fig. 9 and 13.
pub const ENSEMBLE_SIZE: usize = 200;
/// Seed of the ensemble's first walk (walk i has seed + i).
pub const ENSEMBLE_SEED: u64 = 20_070_000;

/// Steps at which a walk (k_α, k_β) breaks the paper's description:
/// (k_α ≤ k_β at steps below [`OVERSTEER_UNTIL`], k_β ≤ k_α at steps from
/// [`UNDERSTEER_FROM`]).
pub fn description_breaks(walk: &[(f64, f64)]) -> (usize, usize) {
    let early = walk
        .iter()
        .take(OVERSTEER_UNTIL)
        .filter(|(a, b)| a <= b)
        .count();
    let late = walk
        .iter()
        .skip(UNDERSTEER_FROM)
        .filter(|(a, b)| b <= a)
        .count();
    (early, late)
}

/// The values one bounded walk can take, each with the index of its value
/// after a step up and a step down (clamped as [`RandomWalk::sample`] does).
struct Lattice {
    values: Vec<f64>,
    up: Vec<usize>,
    down: Vec<usize>,
}

fn lattice(w: &RandomWalk) -> Lattice {
    // Values are identified to 1e-9: a sum of steps differs from the
    // same value reached another way by a few ulps.
    let key = |x: f64| (x * 1e9).round() as i64;
    let mut index = std::collections::HashMap::new();
    let mut l = Lattice {
        values: vec![w.start],
        up: Vec::new(),
        down: Vec::new(),
    };
    index.insert(key(w.start), 0usize);
    let mut i = 0;
    while i < l.values.len() {
        let x = l.values[i];
        let mut next = |y: f64| {
            let y = y.clamp(w.min, w.max);
            *index.entry(key(y)).or_insert_with(|| {
                l.values.push(y);
                l.values.len() - 1
            })
        };
        let (u, d) = (next(x + w.step), next(x - w.step));
        l.up.push(u);
        l.down.push(d);
        i += 1;
    }
    l
}

/// The random walks of Fig. 8 ([`RandomWalk::paper_fig8`]) conditioned on
/// the paper's own description of them (α > β at steps 0–149, β > α at
/// steps 200–359), sampled exactly: a backward pass computes, for each
/// step and pair of values, the probability h that the unconditioned walk
/// from there obeys the description to the end; each walk is then drawn
/// forward with every one of the four (±, ±) moves weighted by h of where
/// it leads (Doob's h-transform), so each obeying path has its
/// unconditioned probability divided by h₀. Returns the walks (seeds
/// `seed`, `seed + 1`, …) and h₀, the probability that an unconditioned
/// walk obeys the description.
pub fn conditioned_walks(n: usize, seed: u64) -> (Vec<Vec<(f64, f64)>>, f64) {
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};
    let (wa, wb) = RandomWalk::paper_fig8();
    let (la, lb) = (lattice(&wa), lattice(&wb));
    let (na, nb) = (la.values.len(), lb.values.len());
    let steps = PAPER_STEPS;
    let ok = |t: usize, i: usize, j: usize| {
        let (a, b) = (la.values[i], lb.values[j]);
        if t < OVERSTEER_UNTIL {
            a > b
        } else if t >= UNDERSTEER_FROM {
            b > a
        } else {
            true
        }
    };
    let moves = |i: usize, j: usize| {
        [
            (la.up[i], lb.up[j]),
            (la.up[i], lb.down[j]),
            (la.down[i], lb.up[j]),
            (la.down[i], lb.down[j]),
        ]
    };
    let mut h = vec![vec![0.0; na * nb]; steps];
    for i in 0..na {
        for j in 0..nb {
            h[steps - 1][i * nb + j] = f64::from(u8::from(ok(steps - 1, i, j)));
        }
    }
    for t in (0..steps - 1).rev() {
        for i in 0..na {
            for j in 0..nb {
                if ok(t, i, j) {
                    let next = &h[t + 1];
                    h[t][i * nb + j] = 0.25
                        * moves(i, j)
                            .iter()
                            .map(|&(a, b)| next[a * nb + b])
                            .sum::<f64>();
                }
            }
        }
    }
    let h0 = h[0][0];
    let walks = (0..n as u64)
        .map(|s| {
            let mut rng = StdRng::seed_from_u64(seed + s);
            let (mut i, mut j) = (0usize, 0usize);
            let mut walk = Vec::with_capacity(steps);
            for t in 0..steps {
                walk.push((la.values[i], lb.values[j]));
                if t + 1 == steps {
                    break;
                }
                let next = &h[t + 1];
                let m = moves(i, j);
                let w: Vec<f64> = m.iter().map(|&(a, b)| next[a * nb + b]).collect();
                let mut u = rng.random::<f64>() * w.iter().sum::<f64>();
                let mut pick = 3;
                for (k, wk) in w.iter().enumerate() {
                    if u < *wk {
                        pick = k;
                        break;
                    }
                    u -= wk;
                }
                // A zero-weight move is never picked, even at u's rounding edge.
                while w[pick] == 0.0 {
                    pick -= 1;
                }
                (i, j) = m[pick];
            }
            walk
        })
        .collect();
    (walks, h0)
}

/// Final and largest distance between ideal and slip position (m), AS, RS,
/// ES, of one lap with the slip percentages `walk`.
pub fn lap_errors(walk: &[(f64, f64)], same_angles: bool) -> ([f64; 3], [f64; 3]) {
    let laps = laps_for(walk, same_angles);
    let mut fin = [0.0; 3];
    let mut mx = [0.0; 3];
    for (i, l) in laps.iter().enumerate() {
        let e = l.error_m();
        fin[i] = *e.last().unwrap_or(&f64::NAN);
        mx[i] = e.iter().copied().fold(0.0, f64::max);
    }
    (fin, mx)
}

/// The Fig. 9 / 13 ensemble: [`ENSEMBLE_SIZE`] conditioned walks, each
/// vehicle's final and largest error for each.
pub struct Ensemble {
    /// The probability that an unconditioned walk obeys the description.
    pub p_obeys: f64,
    /// (final, largest) errors AS, RS, ES (m), per walk, Fig. 9 reading.
    pub own: Vec<([f64; 3], [f64; 3])>,
    /// The same, Fig. 13 reading (the RS slip angles applied to all three).
    pub same: Vec<([f64; 3], [f64; 3])>,
}

/// Runs the ensemble.
pub fn ensemble() -> Ensemble {
    let (walks, p_obeys) = conditioned_walks(ENSEMBLE_SIZE, ENSEMBLE_SEED);
    Ensemble {
        p_obeys,
        own: walks.iter().map(|w| lap_errors(w, false)).collect(),
        same: walks.iter().map(|w| lap_errors(w, true)).collect(),
    }
}

/// (5 %, median, 95 %) of `v`, linear between order statistics.
pub fn quantiles(v: &[f64]) -> (f64, f64, f64) {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    s.sort_by(f64::total_cmp);
    let q = |p: f64| {
        if s.is_empty() {
            return f64::NAN;
        }
        let x = p * (s.len() - 1) as f64;
        let (i, f) = (x.floor() as usize, x.fract());
        s[i] + f * (s.get(i + 1).copied().unwrap_or(s[i]) - s[i])
    };
    (q(0.05), q(0.5), q(0.95))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every conditioned walk obeys the description, moves by the walk's
    /// fixed step (or to a bound) and is reproducible from its seed.
    #[test]
    fn conditioned_walks_obey_the_description() {
        let (walks, p) = conditioned_walks(20, 5);
        assert!(p > 0.0 && p < 1.0, "{p}");
        assert_eq!(walks, conditioned_walks(20, 5).0);
        let (wa, _) = RandomWalk::paper_fig8();
        for w in &walks {
            assert_eq!(w.len(), PAPER_STEPS);
            assert_eq!(description_breaks(w), (0, 0));
            for s in w.windows(2) {
                for (x, y) in [(s[0].0, s[1].0), (s[0].1, s[1].1)] {
                    // A step of 0.02 up to the 1e-9 lattice identification, or a clamp.
                    let d = (y - x).abs();
                    assert!(
                        (d - wa.step).abs() < 1e-8 || y == wa.min || y == wa.max,
                        "{d}"
                    );
                }
            }
        }
        // The one walk of Fig. 8 does not obey it.
        assert_ne!(description_breaks(&fig8_walk()), (0, 0));
    }
}
