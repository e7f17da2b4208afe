//! The paper's numeric claims of §5–6, each with cosim's value and a verdict.

use super::figures::{fig10_cases, per_at_radius, radii};
use super::laps::{
    description_breaks, ensemble, fig8_walk, laps, quantiles, ENSEMBLE_SEED, OVERSTEER_UNTIL,
    UNDERSTEER_FROM,
};
use super::FIG_RADII;
use super::{FIG4_LENGTHS_M, WALK_SEED};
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

    // §5.2: ES accumulated error smaller by more than 50 % (Fig. 9) and Fig. 13,
    // with the one walk of Fig. 8 and with the ensemble that obeys the description.
    let ens = ensemble();
    let (early, late) = description_breaks(&fig8_walk());
    for (same, fig) in [(false, "Fig. 9"), (true, "Fig. 13")] {
        let laps = laps(same);
        let fin: Vec<f64> = laps.iter().map(|l| *l.error_m().last().unwrap()).collect();
        let mx: Vec<f64> = laps
            .iter()
            .map(|l| l.error_m().iter().copied().fold(0.0, f64::max))
            .collect();
        let g_final = 1.0 - fin[2] / fin[0].min(fin[1]);
        let g_max = 1.0 - mx[2] / mx[0].min(mx[1]);
        let runs = if same { &ens.same } else { &ens.own };
        let gains_f: Vec<f64> = runs
            .iter()
            .map(|(f, _)| 1.0 - f[2] / f[0].min(f[1]))
            .collect();
        let gains_m: Vec<f64> = runs
            .iter()
            .map(|(_, m)| 1.0 - m[2] / m[0].min(m[1]))
            .collect();
        let (f05, f50, f95) = quantiles(&gains_f);
        let (m05, m50, m95) = quantiles(&gains_m);
        let above = gains_f.iter().filter(|g| **g > 0.5).count();
        let verdict = if f05 > 0.5 && m05 > 0.5 {
            "reproduced: over the ensemble ES is smaller by more than 50 % from the 5 % quantile up"
                .to_string()
        } else if f95 < 0.5 && m95 < 0.5 {
            format!("differs, narrowly: ES smaller by {} (final, median; 5–95 %: {}–{}), more than 50 % in {above} of {} walks", pct(f50), pct(f05), pct(f95), runs.len())
        } else if f50 > 0.5 {
            format!("borderline: median {} (final) and {} (largest) above 50 %, but the 5–95 % range {}–{} straddles it", pct(f50), pct(m50), pct(f05), pct(f95))
        } else {
            format!("borderline to differs: median {} (final) and {} (largest) below the paper's 50 %; the 5–95 % range {}–{} reaches it", pct(f50), pct(m50), pct(f05), pct(f95))
        };
        out.push(Claim {
            source: format!("§5.2 / §6, {fig}"),
            paper: "the accumulated error of ES is smaller than that of AS and RS by more than 50 %".into(),
            cosim: format!(
                "one walk (seed {WALK_SEED}; it breaks the paper's description — α > β until step {OVERSTEER_UNTIL}, β > α from step {UNDERSTEER_FROM} — at {early} of the first {OVERSTEER_UNTIL} and {late} of the last {} steps): final error AS {:.3} m, RS {:.3} m, ES {:.3} m (ES smaller than the better of AS, RS by {}), largest AS {:.3} m, RS {:.3} m, ES {:.3} m (by {}). Ensemble of {} walks that obey the description (Doob-conditioned, seeds {ENSEMBLE_SEED}+; an unconditioned walk obeys it with probability {:.1e}): ES smaller by median {} (5–95 %: {}–{}) final, {} ({}–{}) largest; more than 50 % in {above} of {}",
                PAPER_STEPS - UNDERSTEER_FROM,
                fin[0], fin[1], fin[2], pct(g_final), mx[0], mx[1], mx[2], pct(g_max),
                runs.len(), ens.p_obeys, pct(f50), pct(f05), pct(f95), pct(m50), pct(m05), pct(m95), runs.len()
            ),
            verdict,
        });
    }

    // §5.2: "The AS error and RS error are similar."
    {
        let laps = laps(false);
        let fin: Vec<f64> = laps.iter().map(|l| *l.error_m().last().unwrap()).collect();
        let ratio: Vec<f64> = ens.own.iter().map(|(f, _)| f[1] / f[0]).collect();
        let ratio13: Vec<f64> = ens.same.iter().map(|(f, _)| f[1] / f[0]).collect();
        let (q05, q50, q95) = quantiles(&ratio);
        let (p05, p50, p95) = quantiles(&ratio13);
        let within = ratio.iter().filter(|r| (**r - 1.0).abs() <= 0.1).count();
        out.push(Claim {
            source: "§5.2, Fig. 9".into(),
            paper: "the AS error and RS error are similar".into(),
            cosim: format!(
                "one walk: final error AS {:.2} m, RS {:.2} m (RS/AS {:.2}); ensemble of {}: RS/AS median {:.2} (5–95 %: {:.2}–{:.2}), within ±10 % in {within} of {}; Fig. 13 reading (same angles) RS/AS median {:.2} ({:.2}–{:.2})",
                fin[0], fin[1], fin[1] / fin[0], ratio.len(), q50, q05, q95, ratio.len(), p50, p05, p95
            ),
            verdict: if (q05 - 1.0).abs() <= 0.1 && (q95 - 1.0).abs() <= 0.1 {
                "reproduced (taking \"similar\" as within ±10 %, which the paper does not state)".into()
            } else if (q50 - 1.0).abs() <= 0.1 {
                format!("reproduced in the median (RS/AS {q50:.2}, \"similar\" read as within ±10 %), not walk by walk: the 5–95 % range is {q05:.2}–{q95:.2}")
            } else {
                format!("differs: RS's error is {:.0} % {} AS's in the median (\"similar\" read as within ±10 %)", 100.0 * (q50 - 1.0).abs(), if q50 > 1.0 { "above" } else { "below" })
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
    out.extend(more_claims());
    out
}

/// PER of eq. (7)–(9) at the ideal γ of radius `radius_m`, RS with r = `ratio`.
fn per_r(
    kind: GeometryKind,
    length_m: f64,
    radius_m: f64,
    ka: f64,
    kb: f64,
    ratio: f64,
) -> Option<f64> {
    let g = kind.with_length(length_m, ratio).ok()?;
    let gamma = steering_for_radius(&g, radius_m).ok()?;
    per_k(kind, gamma, ka, kb, ratio).ok()
}

/// Claims of §5.1, §6 and Fig. 11 judged after the first set: the L/R
/// trends, the two readings of "60 % more accurate", Fig. 11's equal-γ
/// comparison and the sensitivity to r = l₁/l₂.
fn more_claims() -> Vec<Claim> {
    let mut out = Vec::new();
    let lengths = FIG4_LENGTHS_M;
    let cases = table1();
    // §5.1 third observation: the trend of |PER| with L/R, along R (each L) and along L (each R).
    let mut per_case = Vec::new();
    let mut along_l = Vec::new();
    for (case, sets) in &cases {
        let (mut agree, mut total, mut l_agree, mut l_total) = (0usize, 0usize, 0usize, 0usize);
        // Case III (α > β): |PER| falls as L/R grows; I and II: it grows.
        let falls = *case == "III";
        for kind in GeometryKind::ALL {
            for &(ka, kb) in sets.iter().skip(1) {
                for &l in &lengths {
                    let v: Vec<(f64, f64)> = radii()
                        .into_iter()
                        .filter_map(|r| {
                            per_at_radius(kind, l, r, ka, kb).map(|p| (l / r, p.1.abs()))
                        })
                        .collect();
                    for w in v.windows(2) {
                        total += 1;
                        // Radius grows along the list: L/R falls.
                        agree += usize::from((w[1].1 > w[0].1) == falls);
                    }
                }
                for r in radii() {
                    let v: Vec<f64> = lengths
                        .iter()
                        .filter_map(|&l| per_at_radius(kind, l, r, ka, kb).map(|p| p.1.abs()))
                        .collect();
                    if v.len() < lengths.len() {
                        continue;
                    }
                    for w in v.windows(2) {
                        total += 1;
                        l_total += 1;
                        // Length grows along the list: L/R grows.
                        let ok = (w[1] < w[0]) == falls;
                        agree += usize::from(ok);
                        l_agree += usize::from(w[1] < w[0]);
                    }
                }
            }
        }
        per_case.push((*case, agree, total));
        along_l.push((*case, l_agree, l_total));
    }
    let text: Vec<String> = per_case
        .iter()
        .map(|(c, a, t)| {
            format!(
                "case {c}: {a} of {t} ({:.0} %)",
                100.0 * *a as f64 / *t as f64
            )
        })
        .collect();
    let all = per_case.iter().all(|(_, a, t)| a == t);
    out.push(Claim {
        source: "§5.1, Fig. 4–6 (L/R)".into(),
        paper: "if α > β (case III) the ratio grows as R grows and L shrinks (inversely proportional to L/R); if α ≤ β (cases I, II) it grows with L/R".into(),
        cosim: format!(
            "|PER| between neighbouring points of Fig. 4–6 (L = {lengths:?} m, R = 2–20 m, sets (b)–(e), all three geometries), moving as stated: {}",
            text.join("; ")
        ),
        verdict: if all {
            "reproduced at every neighbouring pair".into()
        } else {
            let worst = per_case
                .iter()
                .min_by(|a, b| (a.1 as f64 / a.2 as f64).total_cmp(&(b.1 as f64 / b.2 as f64)))
                .map(|(c, a, t)| format!("case {c}, {:.0} %", 100.0 * *a as f64 / *t as f64))
                .unwrap_or_default();
            format!("reproduced as a tendency, not everywhere: lowest agreement {worst}")
        },
    });
    // §6 item 3: "the ratio is minimised as the wheelbase grows".
    let text: Vec<String> = along_l
        .iter()
        .map(|(c, a, t)| format!("case {c}: {a} of {t}"))
        .collect();
    let spread = |case: &str, r: f64| {
        let (_, sets) = cases.iter().find(|(c, _)| *c == case).expect("case");
        let (ka, kb) = sets[4];
        let v: Vec<f64> = lengths
            .iter()
            .filter_map(|&l| per_at_radius(GeometryKind::Ackermann, l, r, ka, kb).map(|p| p.1))
            .collect();
        format!(
            "{:.3}–{:.3}",
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        )
    };
    let iii_only = along_l
        .iter()
        .all(|(c, a, t)| if *c == "III" { a == t } else { *a == 0 });
    out.push(Claim {
        source: "§6 item 3".into(),
        paper: "all three geometries tend to minimise the ratio when the wheelbase is increased; negligible at large radius".into(),
        cosim: format!(
            "pairs L → next larger L (L = {lengths:?} m, R = 2–20 m, sets (b)–(e), all geometries) where |PER| falls: {}; AS set (e), PER over L = 1–4 m: case I {} at R = 2 m, {} at R = 20 m; case III {} at R = 2 m, {} at R = 20 m",
            text.join("; "),
            spread("I", 2.0), spread("I", 20.0), spread("III", 2.0), spread("III", 20.0)
        ),
        verdict: {
            let count = |case: &str| along_l.iter().find(|x| x.0 == case).map_or((0, 0), |x| (x.1, x.2));
            let (i, ii, iii) = (count("I"), count("II"), count("III"));
            format!(
                "{}: |PER| falls with the wheelbase at {} of {} pairs in case III (α > β), but at only {} of {} in case I and {} of {} in case II, where it grows; the effect of L fades with R as stated",
                if iii_only { "holds only in case III" } else { "holds in case III, not in I and II" },
                iii.0, iii.1, i.0, i.1, ii.0, ii.1
            )
        },
    });

    // §6 item 1: two readings of "60 % more accurate".
    let (mut n, mut a_ok, mut b_ok) = (0usize, 0usize, 0usize);
    let mut by_case = Vec::new();
    let mut case3 = (0usize, 0usize, 0usize);
    for (case, ka, kb) in fig10_cases() {
        let (mut cn, mut ca, mut cb) = (0usize, 0usize, 0usize);
        for r in radii() {
            let Some(es) = per_at_radius(GeometryKind::Explicit, PAPER_LENGTH_M, r, ka, kb) else {
                continue;
            };
            for kind in [GeometryKind::Ackermann, GeometryKind::Articulated] {
                let Some(o) = per_at_radius(kind, PAPER_LENGTH_M, r, ka, kb) else {
                    continue;
                };
                let q = es.1.abs() / o.1.abs();
                cn += 1;
                ca += usize::from(1.0 - q > 0.6);
                cb += usize::from(1.0 / q - 1.0 > 0.6);
            }
        }
        by_case.push(format!("case {case}: (a) {ca}, (b) {cb} of {cn}"));
        if case == "III" {
            case3 = (ca, cb, cn);
        }
        n += cn;
        a_ok += ca;
        b_ok += cb;
    }
    let lim = small_angle_limit(GeometryKind::Explicit, K_LHD_ALPHA, K_LHD_BETA).unwrap()
        / small_angle_limit(GeometryKind::Ackermann, K_LHD_ALPHA, K_LHD_BETA).unwrap();
    out.push(Claim {
        source: "§6 item 1, two readings".into(),
        paper: "ES more than 60 % more accurate than AS and RS: (a) 1 − |PER_ES|/|PER_X| > 0.6, or (b) |PER_X|/|PER_ES| − 1 > 0.6 (|PER_ES| < 0.625 |PER_X|)".into(),
        cosim: format!(
            "Fig. 10 grid (L = 2 m, R = 2–20 m, cases I–III, X = AS and RS): (a) holds at {a_ok} of {n} points, (b) at {b_ok} of {n} ({}); the R → ∞ limit of case III gives |PER_ES|/|PER_AS| = {lim:.3}: (a) {:.0} %, (b) {:.0} %",
            by_case.join("; "),
            100.0 * (1.0 - lim),
            100.0 * (1.0 / lim - 1.0)
        ),
        verdict: format!(
            "neither reading holds everywhere: (a) at {:.0} % of the points, (b) at {:.0} %; in case III, the LHD case, (a) at {} and (b) at {} of {} points — by (a) ES's advantage there tends to {:.0} % at large R, by (b) to {:.0} %",
            100.0 * a_ok as f64 / n as f64,
            100.0 * b_ok as f64 / n as f64,
            case3.0,
            case3.1,
            case3.2,
            100.0 * (1.0 - lim),
            100.0 * (1.0 / lim - 1.0)
        ),
    });

    // Fig. 11: ES better at equal γ?
    let at = |kind, d: f64| {
        per_k(kind, d.to_radians(), K_LHD_ALPHA, K_LHD_BETA, 1.0)
            .map(f64::abs)
            .unwrap_or(f64::NAN)
    };
    let es_better = |d: f64| {
        at(GeometryKind::Explicit, d)
            < at(GeometryKind::Ackermann, d).min(at(GeometryKind::Articulated, d))
    };
    let mut last_better = 0.0;
    let mut first_worse = None;
    for i in 1..=4500 {
        let d = i as f64 * 0.01;
        if es_better(d) {
            if first_worse.is_none() {
                last_better = d;
            }
        } else if first_worse.is_none() {
            first_worse = Some(d);
        }
    }
    let show = |d: f64| {
        format!(
            "γ = {d}°: |PER| AS {:.3}, RS {:.3}, ES {:.3}",
            at(GeometryKind::Ackermann, d),
            at(GeometryKind::Articulated, d),
            at(GeometryKind::Explicit, d)
        )
    };
    out.push(Claim {
        source: "§6, Fig. 11".into(),
        paper: "ES keeps the better position estimate when the three turn at the same steering angle γ (kα = 66.19 %, kβ = 16.62 %)".into(),
        cosim: format!(
            "γ = 0.01°–45° in steps of 0.01°: ES has the smallest |PER| up to {last_better:.2}°{}; {}; {}",
            first_worse.map_or(String::new(), |d| format!(", not from {d:.2}°")),
            show(43.0),
            show(45.0)
        ),
        verdict: match first_worse {
            None => "reproduced over the whole plotted range".into(),
            Some(d) => format!("reproduced up to {last_better:.2}°, reversed from {d:.2}° to the plot's end at 45° (sin(2γ + α − β) passes its maximum at 2γ + α − β = 90°)"),
        },
    });

    // Sensitivity to r = l₁/l₂ of the RS-dependent claims.
    let mut lines = Vec::new();
    let mut signs = Vec::new();
    for ratio in [0.25, 0.5, 1.0, 2.0, 4.0] {
        let (ka, kb) = (K_LHD_ALPHA, K_LHD_BETA);
        let small = FIG_RADII.0;
        let a = per_r(
            GeometryKind::Ackermann,
            PAPER_LENGTH_M,
            small,
            ka,
            kb,
            ratio,
        );
        let r = per_r(
            GeometryKind::Articulated,
            PAPER_LENGTH_M,
            small,
            ka,
            kb,
            ratio,
        );
        let as_better = match (a, r) {
            (Some(a), Some(r)) => 1.0 - a.abs() / r.abs(),
            _ => f64::NAN,
        };
        let gains: Vec<f64> = fig10_cases()
            .iter()
            .flat_map(|&(_, ka, kb)| {
                radii().into_iter().filter_map(move |rr| {
                    let es = per_r(GeometryKind::Explicit, PAPER_LENGTH_M, rr, ka, kb, ratio)?;
                    let rs = per_r(GeometryKind::Articulated, PAPER_LENGTH_M, rr, ka, kb, ratio)?;
                    Some(1.0 - es.abs() / rs.abs())
                })
            })
            .collect();
        let above = gains.iter().filter(|g| **g > 0.6).count();
        let gamma_rs = GeometryKind::Articulated
            .with_length(PAPER_LENGTH_M, ratio)
            .ok()
            .and_then(|g| steering_for_radius(&g, PAPER_RADIUS_M).ok())
            .map_or(f64::NAN, f64::to_degrees);
        signs.push(as_better);
        lines.push(format!(
            "r = {ratio}: γ_RS(R = 3 m) {gamma_rs:.2}°, AS better than RS at R = {small} m case III by {}, ES beats RS by > 60 % at {above} of {} Fig. 10 points",
            pct(as_better),
            gains.len()
        ));
    }
    out.push(Claim {
        source: "r = l₁/l₂ (§4, Fig. 5, 10)".into(),
        paper: "RS results are given for one length ratio, not stated (cosim uses r = 1)".into(),
        cosim: lines.join("; "),
        verdict: format!(
            "the RS comparisons depend on r: AS against RS at R = 2 m, case III, runs from {} to {} over r = 0.25–4, so §6 item 2's 10 % needs the paper's unstated r",
            pct(signs.iter().copied().fold(f64::INFINITY, f64::min)),
            pct(signs.iter().copied().fold(f64::NEG_INFINITY, f64::max))
        ),
    });
    out
}
