//! The paper's numeric claims of §5–6, each with cosim's value and a verdict.

use super::figures::{fig10_cases, per_at_radius, radii};
use super::laps::laps;
use super::FIG_RADII;
use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::paper::*;
use crate::kinematics::{per_k, small_angle_limit, steering_for_radius};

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
