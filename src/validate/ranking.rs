//! geometry_ranking.md: AS, RS and ES under emergent slip.

use std::fmt::Write as _;
use std::path::Path;

use crate::Result;

use super::vehicles::VehicleParams;
use super::{run_all, Report, Size};
use crate::analysis::Summary;
use crate::format::{csv_text, fixed, md_table};
use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::paper::{K_LHD_ALPHA, K_LHD_BETA};
use crate::kinematics::per_k;
use crate::report::plot::{Chart, Series};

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
    let _ = writeln!(md, "**Which geometry?** ES still ranks first, but under emergent slip its lead is a tight-turn effect: large where L/R is large, about 1 % at R ≥ 15 L. Otherwise the positioning error is set by the lateral acceleration, the load distribution and the tyres (the understeer gradient), and the three geometries with matched mass, CG and tyres differ little. Choose ES where tight turns dominate the duty; otherwise choose for manoeuvrability and packaging, reduce positioning error through tyres, load distribution and speed, and model slip through lateral acceleration.\n");
    md.push_str(&md_table(&header, &rows));
    let _ = writeln!(
        md,
        "\n![errors](geometry_ranking/errors.svg)\n\nData: `geometry_ranking/ranking.csv`."
    );
    rep.markdown = md;
    Ok(rep)
}
