//! physics_vs_theory.md: steady states against linear theory, time-step
//! convergence, and the saturation curve.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

use crate::Result;

use super::placeholders;
use super::theory::linear_steady_state;
use super::vehicles::{
    load_sensitive, VehicleParams, CAR_CF, CAR_CR, CAR_FZ_FRONT_N, CAR_FZ_REAR_N,
};
use super::{run_all, Report, Size};
use crate::analysis::Summary;
use crate::format::num;
use crate::format::{csv_text, fixed, md_table};
use crate::kinematics::geometry::GeometryKind;
use crate::report::plot::{panels_to_svg, Chart, Series};
use crate::scenario::file::TyreFile;
use crate::scenario::SteeringFile;

fn pct_err(sim: f64, theory: f64) -> f64 {
    100.0 * (sim - theory) / theory.abs()
}

/// The prose of physics_vs_theory.md, filled from [`Findings`].
const TEMPLATE: &str = include_str!("physics_vs_theory.md");

/// The steady turn at V = 8 m/s, R = 40 m against the linear theory (%).
#[derive(Debug, Clone, Serialize)]
pub struct SteadyAnchor {
    /// α error.
    pub alpha_err_pct: f64,
    /// β error.
    pub beta_err_pct: f64,
    /// R error against the small-angle radius.
    pub radius_err_pct: f64,
}

/// The change on halving dt from 2 ms to 1 ms at V = 8 m/s, R = 40 m (%).
#[derive(Debug, Clone, Serialize)]
pub struct StepAnchor {
    /// Change of α.
    pub alpha_change_pct: f64,
    /// Change of R.
    pub radius_change_pct: f64,
}

/// The figures both sizes compute from the same runs (the drift test's).
#[derive(Debug, Clone, Serialize)]
pub struct Anchors {
    /// Per geometry.
    pub steady: BTreeMap<String, SteadyAnchor>,
    /// Per geometry.
    pub time_step: BTreeMap<String, StepAnchor>,
    /// a_y / (μ g) at μ = 0.5, γ = 12°.
    pub saturation_mu_0_5_gamma_12_ay_over_mu_g: f64,
}

/// What the report finds.
#[derive(Debug, Clone, Serialize)]
pub struct Findings {
    /// Largest |error| of α, β or R against the small-angle theory over the
    /// runs at a_y ≤ 0.1 g (%).
    pub worst_small_angle_pct: f64,
    /// The same for R from eq. (1)/(3)/(5) at the theory's slip (%).
    pub worst_exact_radius_pct: f64,
    /// Largest |error| of α or β alone (%).
    pub worst_slip_pct: f64,
    /// Largest change of α, β or R on halving dt (%).
    pub worst_halving_pct: f64,
    /// Largest excess of the steady a_y over μ g (%, 0 when none).
    pub saturation_excess_pct: f64,
    /// The drift test's figures.
    pub anchors: Anchors,
}

/// Builds the report.
/// Per geometry and target radius: (V, [α, β, R] simulated, [α, β, R] theory).
type Curve = Vec<(f64, [f64; 3], [f64; 3])>;

/// Files written beside the report: (file name, contents).
type Files = Vec<(String, String)>;

/// Section 1, the steady state against the linear theory.
struct Steady {
    /// The drift test's figures, by geometry.
    anchor: BTreeMap<String, SteadyAnchor>,
    /// Largest |error| of α, β or R at a_y ≤ 0.1 g (%).
    worst_linear: f64,
    /// The same for R from eq. (1)/(3)/(5) at the theory's slip (%).
    worst_exact: f64,
    /// Largest |error| of α or β alone (%).
    worst_slip: f64,
    /// The table, markdown.
    table: String,
    /// Each geometry's figure file.
    svgs: Vec<(GeometryKind, String)>,
}

/// Builds the report.
pub fn report(size: Size) -> Result<Report> {
    let mut files: Files = Vec::new();
    let steady = steady_state(size, &mut files)?;
    let (step_anchor, worst_halving, convergence_table) = convergence(size, &mut files)?;
    let (saturation_anchor, worst_excess) = saturation(size, &mut files)?;
    let anchors = Anchors {
        steady: steady.anchor,
        time_step: step_anchor,
        saturation_mu_0_5_gamma_12_ay_over_mu_g: saturation_anchor,
    };
    if size == Size::Quick {
        return Ok(Report::quick(
            "physics_vs_theory",
            "Physics against theory",
            &anchors,
        ));
    }
    let findings = Findings {
        worst_small_angle_pct: steady.worst_linear,
        worst_exact_radius_pct: steady.worst_exact,
        worst_slip_pct: steady.worst_slip,
        worst_halving_pct: worst_halving,
        saturation_excess_pct: 100.0 * worst_excess.max(0.0),
        anchors,
    };
    let mut figures = String::new();
    for (kind, file) in &steady.svgs {
        let _ = writeln!(
            figures,
            "![steady state, {}](physics_vs_theory/{file})\n",
            kind.name()
        );
    }
    let markdown = placeholders::render(
        "physics_vs_theory",
        TEMPLATE,
        &findings,
        &[
            ("car_cf_kn", format!("{}", CAR_CF / 1000.0)),
            ("car_cr_kn", format!("{}", CAR_CR / 1000.0)),
            ("steady_figures", figures),
            ("steady_table", steady.table),
            ("convergence_table", convergence_table),
        ],
    )?;
    Ok(Report::from_findings(
        "physics_vs_theory",
        markdown,
        files,
        &findings,
    ))
}

/// Section 1, steady state against theory: every geometry over speed ×
/// radius, steady_state.csv and a figure per geometry.
fn steady_state(size: Size, files: &mut Files) -> Result<Steady> {
    let mut steady_anchor = BTreeMap::new();
    let speeds = size.pick(vec![2.0, 4.0, 6.0, 8.0, 10.0], vec![8.0]);
    let radii = size.pick(vec![20.0, 40.0, 80.0], vec![40.0]);
    let mut cases = Vec::new();
    for kind in GeometryKind::ALL {
        for &v in &speeds {
            for &r in &radii {
                cases.push((kind, v, r));
            }
        }
    }
    let scen = cases
        .iter()
        .map(|&(kind, v, r)| {
            VehicleParams::car(kind, v, SteeringFile::Radius(r))
                .scenario(&format!("steady_{}_{v}_{r}", kind.name()))
        })
        .collect::<Result<Vec<_>>>()?;
    let results = run_all(&scen)?;
    let mut rows = Vec::new();
    let mut worst_linear: f64 = 0.0;
    // The same against the finite-angle radius: eq. (1)/(3)/(5) at the
    // theory's α, β (exact rigid-body kinematics) in place of the
    // small-angle R = (L + K V²)/(nγ), whose own error is of order γ².
    let mut worst_exact: f64 = 0.0;
    let mut worst_slip: f64 = 0.0;
    // Per geometry and target radius: (V, [α, β, R] simulated, [α, β, R] theory).
    let mut curves: Vec<Vec<Curve>> = vec![vec![Vec::new(); radii.len()]; GeometryKind::ALL.len()];
    for (&(kind, v, r), s) in cases.iter().zip(&results) {
        let (m, l, x) = (1500.0, 2.6, 1.43);
        let p = linear_steady_state(
            kind,
            m,
            l,
            x,
            2.0 * CAR_CF,
            2.0 * CAR_CR,
            s.lat_accel_mean_mps2,
            s.v_mean_mps,
            s.steering_deg.to_radians(),
        );
        let rm = s.radius_measured_m.unwrap_or(f64::NAN);
        let r_exact = kind
            .with_length(l, 1.0)
            .ok()
            .and_then(|g| {
                crate::kinematics::slip_radius(
                    &g,
                    s.steering_deg.to_radians(),
                    p.alpha_rad,
                    p.beta_rad,
                )
                .ok()
            })
            .unwrap_or(f64::NAN);
        let err_exact = pct_err(rm, r_exact);
        let errs = [
            pct_err(s.alpha_mean_deg.to_radians(), p.alpha_rad),
            pct_err(s.beta_mean_deg.to_radians(), p.beta_rad),
            pct_err(rm, p.radius_m),
        ];
        if let (Some(ki), Some(ri)) = (
            GeometryKind::ALL.iter().position(|&k| k == kind),
            radii.iter().position(|&x| x == r),
        ) {
            curves[ki][ri].push((
                s.v_mean_mps,
                [s.alpha_mean_deg, s.beta_mean_deg, rm],
                [
                    p.alpha_rad.to_degrees(),
                    p.beta_rad.to_degrees(),
                    p.radius_m,
                ],
            ));
        }
        let linear = s.lat_accel_mean_mps2 <= 0.1 * 9.81;
        if linear {
            worst_linear = errs.iter().fold(worst_linear, |w, e| w.max(e.abs()));
            worst_exact = worst_exact.max(err_exact.abs());
            worst_slip = worst_slip.max(errs[0].abs()).max(errs[1].abs());
        }
        if v == 8.0 && r == 40.0 {
            steady_anchor.insert(
                kind.name().to_string(),
                SteadyAnchor {
                    alpha_err_pct: errs[0],
                    beta_err_pct: errs[1],
                    radius_err_pct: errs[2],
                },
            );
        }
        rows.push(vec![
            kind.abbreviation().to_string(),
            fixed(v, 1),
            fixed(r, 0),
            fixed(s.steering_deg, 3),
            fixed(s.lat_accel_mean_mps2 / 9.81, 3),
            fixed(s.alpha_mean_deg, 4),
            fixed(p.alpha_rad.to_degrees(), 4),
            fixed(errs[0], 2),
            fixed(s.beta_mean_deg, 4),
            fixed(p.beta_rad.to_degrees(), 4),
            fixed(errs[1], 2),
            fixed(rm, 3),
            fixed(p.radius_m, 3),
            fixed(errs[2], 2),
            fixed(r_exact, 3),
            fixed(err_exact, 2),
        ]);
    }
    let header = [
        "geometry",
        "V (m/s)",
        "R target (m)",
        "γ (deg)",
        "a_y (g)",
        "α sim (deg)",
        "α theory (deg)",
        "α err (%)",
        "β sim (deg)",
        "β theory (deg)",
        "β err (%)",
        "R sim (m)",
        "R theory (m)",
        "R err (%)",
        "R eq. (1)/(3)/(5) (m)",
        "R eq. err (%)",
    ];
    files.push(("steady_state.csv".into(), csv_text(&header, &rows)));
    Ok(Steady {
        anchor: steady_anchor,
        worst_linear,
        worst_exact,
        worst_slip,
        table: md_table(&header, &rows),
        svgs: steady_charts(&radii, &curves, files)?,
    })
}

/// Each geometry's α, β and R against V, simulated and theory, one line
/// per radius; the figure files by geometry.
fn steady_charts(
    radii: &[f64],
    curves: &[Vec<Curve>],
    files: &mut Files,
) -> Result<Vec<(GeometryKind, String)>> {
    let mut steady_svgs = Vec::new();
    for (ki, kind) in GeometryKind::ALL.into_iter().enumerate() {
        let panels: Vec<Chart> = [
            ("rear slip angle α", "α (deg)"),
            ("front slip angle β", "β (deg)"),
            ("turn radius R", "R (m)"),
        ]
        .iter()
        .enumerate()
        .map(|(q, (title, label))| {
            let mut chart = Chart {
                title: format!("{}: {title}", kind.abbreviation()),
                x_label: "V (m/s)".into(),
                y_label: (*label).into(),
                ..Default::default()
            };
            for (ri, &r) in radii.iter().enumerate() {
                let c = &curves[ki][ri];
                chart.series.push(
                    Series::new(
                        format!("sim, R = {r} m"),
                        c.iter().map(|p| (p.0, p.1[q])).collect(),
                    )
                    .color(ri + 1)
                    .markers(),
                );
                chart
                    .series
                    .push(Series::new("", c.iter().map(|p| (p.0, p.2[q])).collect()).color(ri + 1));
            }
            // A legend entry for the theory lines.
            chart
                .series
                .push(Series::new("linear theory", Vec::new()).color(0));
            chart
        })
        .collect();
        let file = format!("steady_state_{}.svg", kind.name());
        files.push((file.clone(), panels_to_svg(&panels)?));
        steady_svgs.push((kind, file));
    }
    Ok(steady_svgs)
}

/// Section 2, time-step convergence at V = 8 m/s, R = 40 m: the drift test's
/// figures by geometry, the largest change on halving dt (%) and the
/// table (markdown; convergence.csv the same).
fn convergence(
    size: Size,
    files: &mut Files,
) -> Result<(BTreeMap<String, StepAnchor>, f64, String)> {
    let mut step_anchor = BTreeMap::new();
    let dts = size.pick(vec![0.002, 0.001, 0.0005, 0.00025], vec![0.002, 0.001]);
    let mut conv_rows = Vec::new();
    let mut worst_halving: f64 = 0.0;
    for kind in GeometryKind::ALL {
        let scen: Vec<_> = dts
            .iter()
            .map(|&dt| {
                let mut p = VehicleParams::car(kind, 8.0, SteeringFile::Radius(40.0));
                p.dt_s = dt;
                p.scenario(&format!("dt_{}_{dt}", kind.name()))
            })
            .collect::<Result<Vec<_>>>()?;
        let res: Vec<Summary> = run_all(&scen)?;
        for (i, (dt, s)) in dts.iter().zip(&res).enumerate() {
            let change = |get: &dyn Fn(&Summary) -> f64| {
                res.get(i + 1).map_or(f64::NAN, |next| {
                    100.0 * (get(s) - get(next)) / get(next).abs()
                })
            };
            let ca = change(&|x| x.alpha_mean_deg);
            let cb = change(&|x| x.beta_mean_deg);
            let cr = change(&|x| x.radius_measured_m.unwrap_or(f64::NAN));
            if i + 1 < res.len() {
                worst_halving = [ca, cb, cr]
                    .iter()
                    .fold(worst_halving, |w, e| w.max(e.abs()));
            }
            if *dt == 0.002 {
                step_anchor.insert(
                    kind.name().to_string(),
                    StepAnchor {
                        alpha_change_pct: ca,
                        radius_change_pct: cr,
                    },
                );
            }
            conv_rows.push(vec![
                kind.abbreviation().to_string(),
                fixed(dt * 1000.0, 2),
                fixed(s.alpha_mean_deg, 6),
                fixed(s.beta_mean_deg, 6),
                fixed(s.radius_measured_m.unwrap_or(f64::NAN), 5),
                fixed(ca, 4),
                fixed(cb, 4),
                fixed(cr, 4),
            ]);
        }
    }
    let conv_header = [
        "geometry",
        "dt (ms)",
        "α (deg)",
        "β (deg)",
        "R (m)",
        "Δα to dt/2 (%)",
        "Δβ to dt/2 (%)",
        "ΔR to dt/2 (%)",
    ];
    files.push(("convergence.csv".into(), csv_text(&conv_header, &conv_rows)));
    Ok((
        step_anchor,
        worst_halving,
        md_table(&conv_header, &conv_rows),
    ))
}

/// Section 3, saturation: a_y against γ at several μ (Fiala tyres, front
/// drive so that the limit is understeer rather than a spin). The drift
/// test's a_y/(μ g) at μ = 0.5, γ = 12°, and the largest a_y/(μ g) − 1.
fn saturation(size: Size, files: &mut Files) -> Result<(f64, f64)> {
    let mut saturation_anchor = f64::NAN;
    let gammas = size.pick((1..=16).map(|g| g as f64).collect::<Vec<_>>(), vec![12.0]);
    let mus = size.pick(vec![0.2, 0.5, 0.8], vec![0.5]);
    let mut sat_cases = Vec::new();
    for &mu in &mus {
        for &g in &gammas {
            sat_cases.push((mu, g));
        }
    }
    let scen: Vec<_> = sat_cases
        .iter()
        .map(|&(mu, g)| {
            let mut p =
                VehicleParams::car(GeometryKind::Ackermann, 10.0, SteeringFile::AngleDeg(g));
            p.front_tyre = load_sensitive(TyreFile::fiala, CAR_CF, CAR_FZ_FRONT_N);
            p.rear_tyre = load_sensitive(TyreFile::fiala, CAR_CR, CAR_FZ_REAR_N);
            p.mu = mu;
            Ok(p.scenario(&format!("sat_{mu}_{g}"))?
                .edited(|f| f.vehicle.drive = crate::physics::vehicle::Drive::Front)?)
        })
        .collect::<Result<Vec<_>>>()?;
    let res = run_all(&scen)?;
    let mut sat_rows = Vec::new();
    let mut charts = Chart {
        title: "steady lateral acceleration against steering angle, V = 10 m/s".into(),
        x_label: "γ (deg)".into(),
        y_label: "a_y / g".into(),
        ..Default::default()
    };
    let mut worst_excess: f64 = f64::NEG_INFINITY;
    for (mi, &mu) in mus.iter().enumerate() {
        let mut pts = Vec::new();
        for (&(m2, g), s) in sat_cases.iter().zip(&res) {
            if m2 != mu {
                continue;
            }
            let ay_g = s.lat_accel_mean_mps2 / 9.81;
            worst_excess = worst_excess.max(ay_g / mu - 1.0);
            pts.push((g, ay_g));
            sat_rows.push(vec![
                num(mu),
                num(g),
                num(ay_g),
                num(ay_g / mu),
                num(s.radius_measured_m.unwrap_or(f64::NAN)),
            ]);
            if mu == 0.5 && g == 12.0 {
                saturation_anchor = ay_g / mu;
            }
        }
        charts
            .series
            .push(Series::new(format!("μ = {mu}"), pts).color(mi + 1));
        charts.series.push(
            Series::new(
                format!("μ g, μ = {mu}"),
                gammas.iter().map(|&g| (g, mu)).collect(),
            )
            .color(mi + 1)
            .dashed(),
        );
    }
    files.push((
        "saturation.csv".into(),
        csv_text(
            &["mu", "gamma_deg", "ay_g", "ay_over_mu_g", "radius_m"],
            &sat_rows,
        ),
    ));
    files.push(("saturation.svg".into(), charts.to_svg()?));
    Ok((saturation_anchor, worst_excess))
}
