//! The paper's figures and numeric claims, recomputed (`cosim paper`).
//!
//! Fig. 4–6 and 10–11 are the k-form PER, eq. (7)–(9); Fig. 7–9 and 12–13
//! integrate eq. (1)/(3)/(5) over one lap of the §5.2 turn with random-walk
//! slip percentages. Parameters the paper leaves unstated are fixed here and
//! reported in paper.md: [`FIG4_LENGTHS_M`], [`FIG_RADII`], the random walk of
//! [`RandomWalk::paper_fig8`] and [`WALK_SEED`].

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Result;

use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::slip_process::RandomWalk;
use crate::kinematics::{
    dead_reckon, per_k, small_angle_limit, steering_for_radius, InputSample, Pose, SlipInputs,
    SlipMode,
};
use crate::report::num;
use crate::report::output::write_file_atomic;
use crate::report::plot::{panels_to_svg, Chart, Series};

/// Vehicle lengths of Fig. 4–6 (m): the paper does not print them.
pub const FIG4_LENGTHS_M: [f64; 3] = [1.0, 2.0, 4.0];
/// Radii of Fig. 4–6 and 10 (m): from 2 m to 20 m in steps of 0.25 m.
pub const FIG_RADII: (f64, f64, f64) = (2.0, 20.0, 0.25);
/// Seed of the random walk of Fig. 8.
pub const WALK_SEED: u64 = 2007;
/// The LHD percentages of Scheding et al. (1999) quoted in §4.
pub const K_LHD_ALPHA: f64 = 0.6619;
/// The LHD percentages of Scheding et al. (1999) quoted in §4.
pub const K_LHD_BETA: f64 = 0.1662;
/// Length of the §5.2 vehicles (m), l₁ = l₂ = 1 m for RS.
pub const PAPER_LENGTH_M: f64 = 2.0;
/// Radius of the §5.2 turn (m).
pub const PAPER_RADIUS_M: f64 = 3.0;
/// Steps of the §5.2 turn (Fig. 8 shows 360 values).
pub const PAPER_STEPS: usize = 360;

/// Table 1: the three cases, each with rows (a)–(e) of (k_α, k_β).
pub fn table1() -> [(&'static str, [(f64, f64); 5]); 3] {
    let k = [0.0, 0.1, 0.3, 0.5, 0.7];
    [
        ("I", k.map(|b| (0.0, b))),
        ("II", k.map(|x| (x, x))),
        ("III", k.map(|a| (a, 0.0))),
    ]
}

fn radii() -> Vec<f64> {
    let (a, b, h) = FIG_RADII;
    let n = ((b - a) / h).round() as usize;
    (0..=n).map(|i| a + i as f64 * h).collect()
}

fn per_at_radius(
    kind: GeometryKind,
    length_m: f64,
    radius_m: f64,
    ka: f64,
    kb: f64,
) -> Option<(f64, f64)> {
    let g = kind.with_length(length_m, 1.0).ok()?;
    let gamma = steering_for_radius(&g, radius_m).ok()?;
    Some((gamma, per_k(kind, gamma, ka, kb, 1.0).ok()?))
}

/// One figure: its CSV text and its SVG.
pub struct Figure {
    /// File stem (`fig04`).
    pub stem: String,
    /// Caption.
    pub caption: String,
    /// CSV text.
    pub csv: String,
    /// SVG text.
    pub svg: String,
}

fn csv_text(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = header.join(",");
    s.push('\n');
    for r in rows {
        s.push_str(&r.join(","));
        s.push('\n');
    }
    s
}

/// Fig. 4 (AS), 5 (RS), 6 (ES): PER against radius for Table 1 at several lengths.
pub fn fig_per_vs_radius(kind: GeometryKind) -> Result<Figure> {
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    for (case, sets) in table1() {
        let mut chart = Chart {
            title: format!("{} case {case}", kind.abbreviation()),
            x_label: "R (m)".into(),
            y_label: "PER".into(),
            ..Default::default()
        };
        for (si, &(ka, kb)) in sets.iter().enumerate().skip(1) {
            for (li, &l) in FIG4_LENGTHS_M.iter().enumerate() {
                let mut pts = Vec::new();
                for r in radii() {
                    if let Some((g, per)) = per_at_radius(kind, l, r, ka, kb) {
                        rows.push(vec![
                            case.into(),
                            ["a", "b", "c", "d", "e"][si].into(),
                            num(ka),
                            num(kb),
                            num(l),
                            num(r),
                            num(g.to_degrees()),
                            num(per),
                        ]);
                        pts.push((r, per));
                    }
                }
                let mut s = Series::new(
                    format!(
                        "({}) kα={ka} kβ={kb} L={l} m",
                        ["a", "b", "c", "d", "e"][si]
                    ),
                    pts,
                )
                .color(si);
                if li != 1 {
                    s = s.dashed();
                }
                if li == 1 || si == 4 {
                    chart.series.push(s);
                }
            }
        }
        panels.push(chart);
    }
    let n = match kind {
        GeometryKind::Ackermann => 4,
        GeometryKind::Articulated => 5,
        GeometryKind::Explicit => 6,
    };
    Ok(Figure {
        stem: format!("fig{n:02}"),
        caption: format!(
            "Fig. {n}: PER of {} steering against radius, Table 1 cases I–III; solid L = 2 m, dashed L = 1 and 4 m for set (e)",
            kind.name()
        ),
        csv: csv_text(&["case", "set", "k_alpha", "k_beta", "length_m", "radius_m", "steering_deg", "per"], &rows),
        svg: panels_to_svg(&panels)?,
    })
}

/// The three LHD cases of Fig. 10.
pub fn fig10_cases() -> [(&'static str, f64, f64); 3] {
    [
        ("I", 0.1662, 0.6619),
        ("II", 0.6619, 0.6619),
        ("III", 0.6619, 0.1662),
    ]
}

/// Fig. 10: PER of AS, RS and ES against radius at L = 2 m for the LHD percentages.
pub fn fig10() -> Result<Figure> {
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    for (case, ka, kb) in fig10_cases() {
        let mut chart = Chart {
            title: format!("case {case}: kα = {ka}, kβ = {kb}"),
            x_label: "R (m)".into(),
            y_label: "PER".into(),
            ..Default::default()
        };
        for (i, kind) in GeometryKind::ALL.into_iter().enumerate() {
            let mut pts = Vec::new();
            for r in radii() {
                if let Some((g, per)) = per_at_radius(kind, PAPER_LENGTH_M, r, ka, kb) {
                    rows.push(vec![
                        case.into(),
                        kind.name().into(),
                        num(ka),
                        num(kb),
                        num(r),
                        num(g.to_degrees()),
                        num(per),
                    ]);
                    pts.push((r, per));
                }
            }
            chart
                .series
                .push(Series::new(kind.abbreviation(), pts).color(i + 1));
        }
        panels.push(chart);
    }
    Ok(Figure {
        stem: "fig10".into(),
        caption: "Fig. 10: PER of AS, RS, ES against radius, L = 2 m, LHD percentages (Scheding et al. 1999)".into(),
        csv: csv_text(&["case", "geometry", "k_alpha", "k_beta", "radius_m", "steering_deg", "per"], &rows),
        svg: panels_to_svg(&panels)?,
    })
}

/// Fig. 11: PER against steering angle at k_α = 66.19 %, k_β = 16.62 %.
pub fn fig11() -> Result<Figure> {
    let mut rows = Vec::new();
    let mut chart = Chart {
        title: "PER at a given steering angle, kα = 0.6619, kβ = 0.1662".into(),
        x_label: "γ (deg)".into(),
        y_label: "PER".into(),
        ..Default::default()
    };
    for (i, kind) in GeometryKind::ALL.into_iter().enumerate() {
        let mut pts = Vec::new();
        for d in 1..=45 {
            let g = (d as f64).to_radians();
            if let Ok(per) = per_k(kind, g, K_LHD_ALPHA, K_LHD_BETA, 1.0) {
                rows.push(vec![kind.name().into(), num(d as f64), num(per)]);
                pts.push((d as f64, per));
            }
        }
        chart
            .series
            .push(Series::new(kind.abbreviation(), pts).color(i + 1));
    }
    Ok(Figure {
        stem: "fig11".into(),
        caption: "Fig. 11: PER against steering angle for the three geometries (r = 1 for RS)"
            .into(),
        csv: csv_text(&["geometry", "steering_deg", "per"], &rows),
        svg: chart.to_svg()?,
    })
}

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
    let walk = fig8_walk();
    let lap_s = std::f64::consts::TAU * PAPER_RADIUS_M; // V = 1 m/s
    let dt = lap_s / PAPER_STEPS as f64;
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

fn lap_figures(same_angles: bool) -> Result<(Figure, Figure)> {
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

/// Fig. 8: the random slip percentages.
pub fn fig8() -> Result<Figure> {
    let walk = fig8_walk();
    let rows: Vec<Vec<String>> = walk
        .iter()
        .enumerate()
        .map(|(n, (a, b))| vec![n.to_string(), num(*a), num(*b)])
        .collect();
    let chart = Chart {
        title: "Fig. 8: random-walk slip percentages".into(),
        x_label: "step".into(),
        y_label: "k (fraction of γ)".into(),
        series: vec![
            Series::new(
                "kα",
                walk.iter()
                    .enumerate()
                    .map(|(n, k)| (n as f64, k.0))
                    .collect(),
            )
            .color(1),
            Series::new(
                "kβ",
                walk.iter()
                    .enumerate()
                    .map(|(n, k)| (n as f64, k.1))
                    .collect(),
            )
            .color(2),
        ],
        ..Default::default()
    };
    Ok(Figure {
        stem: "fig08".into(),
        caption: format!("Fig. 8: 360 random-walk values of kα and kβ (step 0.02, bounds [0, 0.7], seed {WALK_SEED})"),
        csv: csv_text(&["step", "k_alpha", "k_beta"], &rows),
        svg: chart.to_svg()?,
    })
}

/// All figures, in the paper's order.
pub fn figures() -> Result<Vec<Figure>> {
    let (f7, f9) = lap_figures(false)?;
    let (f12, f13) = lap_figures(true)?;
    Ok(vec![
        fig_per_vs_radius(GeometryKind::Ackermann)?,
        fig_per_vs_radius(GeometryKind::Articulated)?,
        fig_per_vs_radius(GeometryKind::Explicit)?,
        f7,
        fig8()?,
        f9,
        fig10()?,
        fig11()?,
        f12,
        f13,
    ])
}

/// A numeric claim of the paper with cosim's value and verdict.
pub struct Claim {
    /// Where in the paper.
    pub source: String,
    /// What the paper says.
    pub paper: String,
    /// What cosim computes.
    pub cosim: String,
    /// Reproduced, or how it differs and why.
    pub verdict: String,
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

/// The numeric claims of §5–6, recomputed.
pub fn claims() -> Vec<Claim> {
    let mut out = Vec::new();
    // §5.2 steering angles.
    let printed = [
        (GeometryKind::Ackermann, 33.69),
        (GeometryKind::Articulated, 36.87),
        (GeometryKind::Explicit, 19.47),
    ];
    let mut worst: f64 = 0.0;
    let mut vals = Vec::new();
    for (kind, p) in printed {
        let g = steering_for_radius(
            &kind.with_length(PAPER_LENGTH_M, 1.0).expect("valid"),
            PAPER_RADIUS_M,
        )
        .expect("reachable")
        .to_degrees();
        worst = worst.max((g - p).abs());
        vals.push(format!("{} {:.4}°", kind.abbreviation(), g));
    }
    out.push(Claim {
        source: "§5.2".into(),
        paper: "R = 3 m, L = 2 m: γ_AS = 33.69°, γ_RS = 36.87°, γ_ES = 19.47°".into(),
        cosim: vals.join(", "),
        verdict: if worst <= 0.005 {
            format!("reproduced (largest difference {worst:.4}°, within the printed rounding)")
        } else {
            format!("differs by up to {worst:.3}°")
        },
    });

    // §6.1: ES more than 60 % more accurate than AS and RS (Fig. 10).
    let mut gains = Vec::new();
    for (case, ka, kb) in fig10_cases() {
        for r in radii() {
            let es = per_at_radius(GeometryKind::Explicit, PAPER_LENGTH_M, r, ka, kb).map(|x| x.1);
            for kind in [GeometryKind::Ackermann, GeometryKind::Articulated] {
                let other = per_at_radius(kind, PAPER_LENGTH_M, r, ka, kb).map(|x| x.1);
                if let (Some(es), Some(o)) = (es, other) {
                    if o.abs() > 1e-12 {
                        gains.push((case, kind, r, 1.0 - es.abs() / o.abs()));
                    }
                }
            }
        }
    }
    let min = gains.iter().map(|g| g.3).fold(f64::INFINITY, f64::min);
    let max = gains.iter().map(|g| g.3).fold(f64::NEG_INFINITY, f64::max);
    let per_case: Vec<String> = fig10_cases()
        .iter()
        .map(|(case, _, _)| {
            let g: Vec<f64> = gains.iter().filter(|x| x.0 == *case).map(|x| x.3).collect();
            format!(
                "case {case}: {}–{}",
                pct(g.iter().copied().fold(f64::INFINITY, f64::min)),
                pct(g.iter().copied().fold(f64::NEG_INFINITY, f64::max))
            )
        })
        .collect();
    let limit_gain = 1.0
        - small_angle_limit(GeometryKind::Explicit, K_LHD_ALPHA, K_LHD_BETA).unwrap()
            / small_angle_limit(GeometryKind::Ackermann, K_LHD_ALPHA, K_LHD_BETA).unwrap();
    out.push(Claim {
        source: "§6 item 1, Fig. 10".into(),
        paper: "the ES ratio is more than 60 % more accurate than the AS and RS ratios".into(),
        cosim: format!(
            "1 − |PER_ES|/|PER_AS or RS| over R = 2–20 m: {} to {} ({}); as R → ∞ it tends to 1 − [1 − 2/(2+kα−kβ)]/[1 − 1/(1+kα−kβ)] = {} for case III",
            pct(min),
            pct(max),
            per_case.join("; "),
            pct(limit_gain)
        ),
        verdict: if min > 0.6 {
            "reproduced at every radius and case".into()
        } else {
            let above = gains.iter().filter(|g| g.3 > 0.6).count();
            let worse: Vec<String> = gains
                .iter()
                .filter(|g| g.3 < 0.0)
                .map(|g| format!("{} {} R = {} m", g.0, g.1.abbreviation(), g.2))
                .collect();
            let worse_text = match (worse.first(), worse.last()) {
                (Some(a), Some(b)) => format!("; ES is worse at {} points (from {a} to {b})", worse.len()),
                _ => "; ES is better at every point".into(),
            };
            format!(
                "reproduced only in part: the gain exceeds 60 % at {above} of {} points{worse_text}; at large radius the gain tends to the small-angle value, {} for case III",
                gains.len(),
                pct(limit_gain)
            )
        },
    });

    // §6.2: AS 10 % better than RS at small radius in case III; opposite in I and II.
    let small_r = FIG_RADII.0;
    let mut lines = Vec::new();
    let mut case3 = 0.0;
    let mut opposite = true;
    for (case, ka, kb) in fig10_cases() {
        let a = per_at_radius(GeometryKind::Ackermann, PAPER_LENGTH_M, small_r, ka, kb)
            .unwrap()
            .1;
        let r = per_at_radius(GeometryKind::Articulated, PAPER_LENGTH_M, small_r, ka, kb)
            .unwrap()
            .1;
        let better = 1.0 - a.abs() / r.abs();
        lines.push(format!(
            "case {case}: PER_AS {a:.4}, PER_RS {r:.4}, AS better by {}",
            pct(better)
        ));
        if case == "III" {
            case3 = better;
        } else if better > 0.0 {
            opposite = false;
        }
    }
    let far = |ka, kb| {
        let a = per_at_radius(GeometryKind::Ackermann, PAPER_LENGTH_M, 20.0, ka, kb)
            .unwrap()
            .1;
        let r = per_at_radius(GeometryKind::Articulated, PAPER_LENGTH_M, 20.0, ka, kb)
            .unwrap()
            .1;
        1.0 - a.abs() / r.abs()
    };
    out.push(Claim {
        source: "§6 item 2, Fig. 10".into(),
        paper: "AS is 10 % better than RS at a small radius in case III, the opposite in cases I and II; negligible at large radius".into(),
        cosim: format!("at R = {small_r} m, L = 2 m: {}; at R = 20 m case III: {}", lines.join("; "), pct(far(K_LHD_ALPHA, K_LHD_BETA))),
        verdict: if (case3 - 0.10).abs() < 0.03 && opposite {
            "reproduced (the paper's 10 % is read from a plot; ±3 points accepted)".into()
        } else {
            format!("differs: cosim finds {} in case III{}", pct(case3), if opposite { ", and the opposite sign in I and II as stated" } else { "" })
        },
    });

    // §5.2: ES accumulated error smaller by more than 50 % (Fig. 9) and Fig. 13.
    for (same, fig) in [(false, "Fig. 9"), (true, "Fig. 13")] {
        let laps = laps(same);
        let fin: Vec<f64> = laps.iter().map(|l| *l.error_m().last().unwrap()).collect();
        let mx: Vec<f64> = laps
            .iter()
            .map(|l| l.error_m().iter().copied().fold(0.0, f64::max))
            .collect();
        let gain = |v: &[f64]| 1.0 - v[2] / v[0].max(v[1]).min(v[0]);
        let g_final = 1.0 - fin[2] / fin[0].min(fin[1]);
        let g_max = 1.0 - mx[2] / mx[0].min(mx[1]);
        let _ = gain;
        out.push(Claim {
            source: format!("§5.2 / §6, {fig}"),
            paper: "the accumulated error of ES is smaller than that of AS and RS by more than 50 %; AS and RS are similar".into(),
            cosim: format!(
                "final error AS {:.3} m, RS {:.3} m, ES {:.3} m (ES smaller by {}); largest error AS {:.3} m, RS {:.3} m, ES {:.3} m (by {})",
                fin[0], fin[1], fin[2], pct(g_final), mx[0], mx[1], mx[2], pct(g_max)
            ),
            verdict: if g_final > 0.5 && g_max > 0.5 {
                "reproduced (with cosim's random walk; the paper's own walk is not published)".into()
            } else {
                format!("differs: ES smaller by {} (final) and {} (largest); depends on the unpublished random walk", pct(g_final), pct(g_max))
            },
        });
    }

    // §5.1 small-angle limits.
    let mut lines = Vec::new();
    let mut worst: f64 = 0.0;
    for kind in GeometryKind::ALL {
        let lim = small_angle_limit(kind, K_LHD_ALPHA, K_LHD_BETA).unwrap();
        let g = kind.with_length(PAPER_LENGTH_M, 1.0).unwrap();
        let gamma = steering_for_radius(&g, 2000.0).unwrap();
        let at = per_k(kind, gamma, K_LHD_ALPHA, K_LHD_BETA, 1.0).unwrap();
        worst = worst.max((at - lim).abs());
        lines.push(format!(
            "{} limit {lim:.5}, PER at R = 2000 m {at:.5}",
            kind.abbreviation()
        ));
    }
    out.push(Claim {
        source: "§5.1".into(),
        paper: "for R ≫ L: PER_AS = PER_RS = 1 − 1/(1 + kα − kβ), PER_ES = 1 − 2/(2 + kα − kβ)"
            .into(),
        cosim: format!("kα = 0.6619, kβ = 0.1662: {}", lines.join("; ")),
        verdict: if worst < 1e-5 {
            format!("reproduced (largest gap {worst:.1e} at L/R = 1e-3)")
        } else {
            format!("differs by {worst:.2e}")
        },
    });

    // §5.1 observations on Fig. 4–6: β hurts more than α; II smaller than I and III.
    let (mut points, mut beta_worse, mut mixed_smaller) = (0usize, 0usize, 0usize);
    let mut worst_mixed: Option<(GeometryKind, f64, f64, f64, f64)> = None;
    for kind in GeometryKind::ALL {
        for &k in &[0.1, 0.3, 0.5, 0.7] {
            for r in radii() {
                let (Some(i), Some(ii), Some(iii)) = (
                    per_at_radius(kind, PAPER_LENGTH_M, r, 0.0, k),
                    per_at_radius(kind, PAPER_LENGTH_M, r, k, k),
                    per_at_radius(kind, PAPER_LENGTH_M, r, k, 0.0),
                ) else {
                    continue;
                };
                points += 1;
                beta_worse += usize::from(i.1.abs() > iii.1.abs());
                let smaller = ii.1.abs() < i.1.abs().min(iii.1.abs());
                mixed_smaller += usize::from(smaller);
                let excess = ii.1.abs() - i.1.abs().min(iii.1.abs());
                if !smaller && worst_mixed.is_none_or(|w| excess > w.4) {
                    worst_mixed = Some((kind, k, r, ii.1, excess));
                }
            }
        }
    }
    let where_not = worst_mixed.map_or(String::new(), |(kind, k, r, per, _)| {
        format!(
            "; it fails most for {} at k = {k}, R = {r} m, where case II gives PER {per:.4} (with α = β the sines cancel, but cos(β − γ)/cos γ grows with γ)",
            kind.abbreviation()
        )
    });
    out.push(Claim {
        source: "§5.1, Fig. 4–6".into(),
        paper: "β produces a bigger error than α (case I against III); α = β (case II) gives a smaller ratio than I and III".into(),
        cosim: format!(
            "L = 2 m, k = 0.1–0.7, R = 2–20 m, all three geometries ({points} points): |PER| case I > case III at {beta_worse}; |PER| case II below both I and III at {mixed_smaller}{where_not}"
        ),
        verdict: if beta_worse == points && mixed_smaller == points {
            "reproduced".into()
        } else if beta_worse == points {
            format!(
                "reproduced for β against α; the case II claim holds at {mixed_smaller} of {points} points ({:.0} %), so \"smaller\" is the rule, not universal",
                100.0 * mixed_smaller as f64 / points as f64
            )
        } else {
            format!("differs: case I above case III at {beta_worse} of {points} points")
        },
    });
    out
}

/// Writes every figure to `dir` and paper.md to `dir`'s parent; returns paper.md's path.
pub fn write_all(dir: &Path) -> Result<PathBuf> {
    let figs = figures()?;
    std::fs::create_dir_all(dir)?;
    for f in &figs {
        write_file_atomic(&dir.join(format!("{}.csv", f.stem)), f.csv.as_bytes())?;
        write_file_atomic(&dir.join(format!("{}.svg", f.stem)), f.svg.as_bytes())?;
    }
    let md_path = dir.parent().unwrap_or(Path::new(".")).join("paper.md");
    let rel = dir.file_name().and_then(|n| n.to_str()).unwrap_or("paper");
    write_file_atomic(&md_path, markdown(&figs, &claims(), rel).as_bytes())?;
    Ok(md_path)
}

fn markdown(figs: &[Figure], claims: &[Claim], rel: &str) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# The paper's analytic results, recomputed\n");
    let _ = writeln!(
        md,
        "Gutiérrez, Apostolopoulos & Gordillo, *Numerical comparison of steering geometries for robotic vehicles by modeling positioning error*, Autonomous Robots 23 (2007). Regenerated by `cosim paper`; every number below is computed by `src/kinematics` from eq. (1)–(9).\n"
    );
    let reproduced = claims
        .iter()
        .filter(|c| c.verdict == "reproduced" || c.verdict.starts_with("reproduced ("))
        .count();
    let _ = writeln!(
        md,
        "**Findings:** {reproduced} of {} numeric claims reproduced in full.\n",
        claims.len()
    );
    for c in claims {
        let _ = writeln!(
            md,
            "- **{}** — {}",
            c.source,
            c.verdict.split(':').next().unwrap_or("")
        );
    }
    let _ = writeln!(
        md,
        "\n## Claims\n\n| where | the paper | cosim | verdict |\n|---|---|---|---|"
    );
    for c in claims {
        let cell = |t: &str| t.replace('|', "\\|");
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} |",
            cell(&c.source),
            cell(&c.paper),
            cell(&c.cosim),
            cell(&c.verdict)
        );
    }
    let _ = writeln!(md, "\n## Parameters the paper does not state\n");
    let _ = writeln!(md, "- Fig. 4–6: vehicle lengths L = {:?} m; radii {}–{} m in steps of {} m; RS with l₁ = l₂ (r = 1).", FIG4_LENGTHS_M, FIG_RADII.0, FIG_RADII.1, FIG_RADII.2);
    let _ = writeln!(
        md,
        "- Fig. 10: L = {PAPER_LENGTH_M} m, r = 1. Fig. 11: γ = 1°–45°."
    );
    let (wa, wb) = RandomWalk::paper_fig8();
    let _ = writeln!(
        md,
        "- Fig. 7–9, 12–13: V = 1 m/s, R = 3 m, L = 2 m, {PAPER_STEPS} steps over one lap (Δt = 2π·3/360 s), RK4. Random walk of the percentages: kα from {}, kβ from {}, fixed step {}, bounds [{}, {}], seed {WALK_SEED}. The paper's walk is not published, so Fig. 7–9 and 12–13 match it in kind, not point by point.",
        wa.start, wb.start, wa.step, wa.min, wa.max
    );
    let _ = writeln!(md, "- Fig. 12–13: \"the RS slip angles from Fig. 8 applied to the three vehicles\" is read as the same α(t), β(t) in radians (kα·γ_RS, kβ·γ_RS) for all three.\n");
    let _ = writeln!(md, "## Figures\n");
    for f in figs {
        let _ = writeln!(
            md,
            "### {}\n\n![{}]({rel}/{}.svg)\n\nData: [`{rel}/{}.csv`]({rel}/{}.csv)\n",
            f.caption, f.stem, f.stem, f.stem, f.stem
        );
    }
    md
}
