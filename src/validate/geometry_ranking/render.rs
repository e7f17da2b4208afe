//! geometry_ranking.md's rendering: the reference car's table and lap-error
//! figure, the decision map's CSV, figure and tables, and the template
//! filled from the findings.

use super::findings::{Findings, Tables};
use super::map::{
    agreement_bound, axes, class, deg_per_g, find, first_order_per, understeer_gradient,
    understeer_gradient_reference_tyres, winner_error, winner_per, MapCell, Matching, WHEELBASE_M,
};
use crate::analysis::Summary;
use crate::format::{csv_text, fixed, md_table};
use crate::kinematics::geometry::GeometryKind;
use crate::kinematics::paper::{K_LHD_ALPHA, K_LHD_BETA};
use crate::kinematics::per_k;
use crate::report::plot::{panels_to_svg, Chart, Series};
use crate::validate::vehicles::{CAR_CF, CAR_CR};
use crate::validate::{placeholders, Report};
use crate::Result;

const TEMPLATE: &str = include_str!("geometry_ranking.md");

/// Files written beside the report: (file name, contents).
pub(super) type Files = Vec<(String, String)>;

/// The reference car's table over speed and radius (markdown; ranking.csv
/// the same) and errors.svg, its lap error per 100 m at 4 m/s. `cases` are
/// (V, R, geometry) in threes, AS, RS, ES, as `res`.
pub(super) fn reference_table(
    cases: &[(f64, f64, GeometryKind)],
    res: &[Summary],
    files: &mut Files,
) -> Result<String> {
    let mut rows = Vec::new();
    let mut chart = Chart {
        title: "dead-reckoning error after one turn per 100 m driven, V = 4 m/s".into(),
        x_label: "R (m)".into(),
        y_label: "error per 100 m (m)".into(),
        ..Default::default()
    };
    let mut per_chart: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 3];
    for (cs, ss) in cases.chunks(3).zip(res.chunks(3)) {
        let (v, r, _) = cs[0];
        let per: Vec<f64> = ss
            .iter()
            .map(|s| s.per_measured.unwrap_or(f64::NAN))
            .collect();
        for (i, s) in ss.iter().enumerate() {
            let kind = cs[i].2;
            let g = s.steering_deg.to_radians();
            let paper = per_k(kind, g, K_LHD_ALPHA, K_LHD_BETA, 1.0).unwrap_or(f64::NAN);
            let per_100m = 100.0 * s.ideal_final_error_m / s.distance_m;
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
                fixed(per_100m, 4),
                fixed(s.ideal_max_error_m, 4),
            ]);
            if v == 4.0 {
                per_chart[i].push((r, per_100m));
            }
        }
    }
    for (i, kind) in GeometryKind::ALL.into_iter().enumerate() {
        chart
            .series
            .push(Series::new(kind.abbreviation(), per_chart[i].clone()).color(i + 1));
    }
    files.push(("errors.svg".into(), chart.to_svg()?));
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
        "final error per 100 m (m)",
        "max error (m)",
    ];
    files.push(("ranking.csv".into(), csv_text(&header, &rows)));
    Ok(md_table(&header, &rows))
}

/// The decision map's tables, and beside the report map.csv (every run of
/// both drive layouts) and decision_map.svg.
pub(super) fn map_tables(cells: &[MapCell], same: &[MapCell], files: &mut Files) -> Result<Tables> {
    let (cgs, radii) = axes(cells);
    let bound = agreement_bound(cells);
    files.push(("map.csv".into(), map_csv(cells, same, bound)));
    files.push(("decision_map.svg".into(), map_chart(cells, &cgs, &radii)?));
    Ok(Tables {
        balance: balance_table(cells, &cgs, &radii),
        margin_radius: margin_table(cells, Matching::Radius, &cgs, &radii, bound),
        margin_lat_accel: margin_table(cells, Matching::LateralAccel, &cgs, &radii, bound),
        margin_drive_same: margin_table(same, Matching::Radius, &cgs, &radii, bound),
        split: split_table(cells, &cgs, &radii),
        rules: rules_table(cells, bound),
    })
}

/// map.csv: every run of both drive layouts.
fn map_csv(cells: &[MapCell], same: &[MapCell], bound: f64) -> String {
    let mut rows = Vec::new();
    for (layout, set) in [("usual", cells), ("all-wheel", same)] {
        for c in set {
            let (t, g, s) = c.split();
            for (i, (run, kind)) in c.runs.iter().zip(GeometryKind::ALL).enumerate() {
                rows.push(vec![
                    layout.to_string(),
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
                    fixed(run.per_measured.unwrap_or(f64::NAN), 6),
                    fixed(run.ideal_final_error_m, 4),
                    fixed(100.0 * run.ideal_final_error_m / run.distance_m, 4),
                    fixed(c.es_margin_per(), 4),
                    fixed(c.es_margin_error(), 4),
                    fixed(t, 4),
                    fixed(g, 4),
                    fixed(s, 4),
                    winner_per(c, bound).to_string(),
                ]);
            }
        }
    }
    let header = [
        "drive",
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
        "final_error_per_100m_m",
        "es_margin_per",
        "es_margin_error",
        "split_total",
        "split_geometric",
        "split_slip",
        "winner_per",
    ];
    csv_text(&header, &rows)
}

/// ES's margin against CG position, one line per radius: by |PER| and by
/// lap error, for each matching.
fn map_chart(cells: &[MapCell], cgs: &[f64], radii: &[f64]) -> Result<String> {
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
                    .filter_map(|&x| find(cells, m, x, r).map(|c| (x / WHEELBASE_M, 100.0 * f(c))))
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
    panels_to_svg(&charts)
}

/// The balance of each CG: K with the map's tyres and with the reference
/// car's own, and β − α measured.
fn balance_table(cells: &[MapCell], cgs: &[f64], radii: &[f64]) -> String {
    let mut bt = Vec::new();
    let r_ba = radii[radii.len() / 2];
    for &x in cgs {
        let k = understeer_gradient(x, 2.0 * CAR_CF, 2.0 * CAR_CR);
        let kref = understeer_gradient_reference_tyres(x);
        let ba =
            find(cells, Matching::Radius, x, r_ba).map_or(f64::NAN, MapCell::beta_minus_alpha_deg);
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
    md_table(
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
    )
}

/// ES's lead over AS split into its geometric part and its slip part, per
/// CG × radius (same rear-axle radius).
fn split_table(cells: &[MapCell], cgs: &[f64], radii: &[f64]) -> String {
    let mut t = Vec::new();
    for &x in cgs {
        let mut row = vec![fixed(x, 2)];
        for &r in radii {
            row.push(find(cells, Matching::Radius, x, r).map_or("—".into(), |c| {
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
    md_table(&h, &t)
}

/// The AS-against-ES rules, cell by cell (both matchings).
fn rules_table(cells: &[MapCell], bound: f64) -> String {
    let rule_rows: Vec<Vec<String>> = cells
        .iter()
        .map(|c| {
            let (ga, al, be) = c.as_slip();
            let ge = c.runs[2].steering_deg.to_radians();
            let geo = |k: GeometryKind| k.with_length(WHEELBASE_M, 1.0).expect("valid");
            let yes = |b: bool| if b { "ES" } else { "AS" }.to_string();
            vec![
                c.matching.name().replace('_', " "),
                fixed(c.cg_m, 2),
                fixed(c.radius_m, 0),
                fixed((al - be).to_degrees(), 4),
                format!(
                    "{:.4}",
                    first_order_per(&geo(GeometryKind::Ackermann), ga, al, be)
                ),
                format!(
                    "{:.4}",
                    first_order_per(&geo(GeometryKind::Explicit), ge, al, be)
                ),
                c.small_angle_threshold()
                    .map_or("—".into(), |x| fixed(x, 2)),
                yes(c.first_order_rule_says_es_beats_as()),
                yes(c.small_angle_rule_says_es_beats_as(0.75)),
                if c.es_gap_as_per().abs() < bound {
                    "tie".into()
                } else {
                    yes(c.es_beats_as())
                },
            ]
        })
        .collect();
    md_table(
        &[
            "matching",
            "CG (m)",
            "R (m)",
            "α − β, AS (deg)",
            "PER_AS, first order",
            "PER_ES, first order (AS's slip)",
            "threshold c",
            "first-order rule",
            "¾ rule",
            "measured, ES against AS",
        ],
        &rule_rows,
    )
}

fn pct0(x: f64) -> String {
    format!("{:+.0} %", 100.0 * x)
}

/// The markdown table of ES's margin per CG × radius of one matching.
fn margin_table(set: &[MapCell], m: Matching, cgs: &[f64], radii: &[f64], bound: f64) -> String {
    let mut t = Vec::new();
    for &x in cgs {
        let mut row = vec![
            fixed(x, 2),
            class(understeer_gradient(x, 2.0 * CAR_CF, 2.0 * CAR_CR)).into(),
        ];
        for &r in radii {
            row.push(find(set, m, x, r).map_or("—".into(), |c| {
                format!(
                    "{} / {} ({}, {})",
                    pct0(c.es_margin_per()),
                    pct0(c.es_margin_error()),
                    winner_per(c, bound),
                    winner_error(c, bound)
                )
            }));
        }
        t.push(row);
    }
    let mut h = vec!["CG (m)".to_string(), "balance".into()];
    h.extend(radii.iter().map(|r| format!("R = {r} m")));
    md_table(&h, &t)
}

/// The report: `findings` through the template, with `files` beside it;
/// `radii` are the reference car's, in the order of its margins.
pub(super) fn write(findings: &Findings, radii: &[f64], files: Files) -> Result<Report> {
    let margins: Vec<String> = findings
        .reference
        .margin_by_radius
        .iter()
        .zip(radii)
        .map(|(m, r)| format!("R = {r} m: {:.0} %", 100.0 * m))
        .collect();
    let t = &findings.map.tables;
    let markdown = placeholders::render(
        "geometry_ranking",
        TEMPLATE,
        findings,
        &[
            ("margin_by_radius", margins.join(", ")),
            ("table_balance", t.balance.clone()),
            ("table_margin_radius", t.margin_radius.clone()),
            ("table_margin_lat_accel", t.margin_lat_accel.clone()),
            ("table_margin_drive_same", t.margin_drive_same.clone()),
            ("table_split", t.split.clone()),
            ("table_rules", t.rules.clone()),
            ("table_reference", findings.reference_table.clone()),
        ],
    )?;
    Ok(Report::from_findings(
        "geometry_ranking",
        markdown,
        files,
        findings,
    ))
}
