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
