//! trace.csv: one row per output sample, every column with its unit.

use std::io::Write;

use anyhow::Result;

use super::num;
use crate::analysis::{Analysis, ModelPath, ModelPoints};
use crate::physics::Sample;
use crate::simulate::Trace;

const WHEELS: [&str; 4] = ["fl", "fr", "rl", "rr"];

/// The header of trace.csv. `with_models` adds the analysis columns.
pub fn trace_header(with_models: bool) -> Vec<String> {
    let mut h: Vec<String> = [
        "t_s",
        "x_m",
        "y_m",
        "theta_deg",
        "theta1_deg",
        "v_mps",
        "gamma_deg",
        "gamma_rate_degps",
        "alpha_deg",
        "beta_deg",
        "yaw_rate_degps",
        "radius_m",
        "curvature_1pm",
        "lat_accel_mps2",
        "drive_force_n",
        "mu_front",
        "mu_rear",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for w in WHEELS {
        for col in [
            "slip_deg",
            "steer_deg",
            "fz_n",
            "mu",
            "fy_n",
            "fx_n",
            "surface",
        ] {
            h.push(format!("{w}_{col}"));
        }
    }
    if with_models {
        for m in ["replay", "ideal", "percentage"] {
            for col in ["x_m", "y_m", "theta_deg", "error_m"] {
                h.push(format!("{m}_{col}"));
            }
        }
    }
    h
}

/// One row of trace.csv; `models` adds the analysis columns (empty cells
/// for a model that is absent).
pub fn trace_row(s: &Sample, patch_names: &[String], models: Option<&ModelPoints>) -> Vec<String> {
    let k = &s.kin;
    let curvature = if k.v_mps > 1e-9 {
        k.yaw_rate_radps / k.v_mps
    } else {
        0.0
    };
    let radius = if k.yaw_rate_radps.abs() > 1e-9 {
        num(k.v_mps / k.yaw_rate_radps)
    } else {
        String::new()
    };
    let mut row = vec![
        num(s.t_s),
        num(k.x_m),
        num(k.y_m),
        num(k.theta_rad.to_degrees()),
        num(k.theta1_rad.to_degrees()),
        num(k.v_mps),
        num(k.gamma_rad.to_degrees()),
        num(k.gamma_rate_radps.to_degrees()),
        num(k.alpha_rad.to_degrees()),
        num(k.beta_rad.to_degrees()),
        num(k.yaw_rate_radps.to_degrees()),
        radius,
        num(curvature),
        num(s.lat_accel_mps2),
        num(s.drive_force_n),
        num((s.wheels[0].mu + s.wheels[1].mu) / 2.0),
        num((s.wheels[2].mu + s.wheels[3].mu) / 2.0),
    ];
    for wh in &s.wheels {
        row.push(num(wh.slip_rad.to_degrees()));
        row.push(num(wh.steer_rad.to_degrees()));
        row.push(num(wh.fz_n));
        row.push(num(wh.mu));
        row.push(num(wh.fy_n));
        row.push(num(wh.fx_n));
        row.push(
            wh.patch
                .map_or("ground".to_string(), |p| patch_names[p].clone()),
        );
    }
    if let Some(models) = models {
        for m in models {
            match m {
                Some((p, e)) => row.extend([
                    num(p.x_m),
                    num(p.y_m),
                    num(p.theta_rad.to_degrees()),
                    num(*e),
                ]),
                None => row.extend(std::iter::repeat_n(String::new(), 4)),
            }
        }
    }
    row
}

/// The models' points at sample `i` of an in-memory analysis.
fn points_at(a: &Analysis, i: usize) -> ModelPoints {
    let at = |m: &ModelPath| Some((m.poses[i], m.error_m[i]));
    [
        at(&a.replay),
        at(&a.ideal),
        a.percentage.as_ref().and_then(at),
    ]
}

/// Writes trace.csv to `out`.
pub fn write_trace(out: impl Write, trace: &Trace, analysis: Option<&Analysis>) -> Result<()> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(trace_header(analysis.is_some()))?;
    for (i, s) in trace.samples.iter().enumerate() {
        let points = analysis.map(|a| points_at(a, i));
        w.write_record(trace_row(s, &trace.patch_names, points.as_ref()))?;
    }
    w.flush()?;
    Ok(())
}
