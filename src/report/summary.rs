//! summary.csv: the columns of a run's [`Summary`], shared by `cosim run`
//! and the rows of a sweep's runs.csv. Header and row come from one table.

use crate::analysis::Summary;
use crate::format::{num, opt, Column};

/// The columns of summary.csv, in order.
pub const COLUMNS: &[Column<Summary>] = &[
    Column {
        name: "scenario",
        cell: |s| s.scenario.clone(),
    },
    Column {
        name: "geometry",
        cell: |s| s.geometry.clone(),
    },
    Column {
        name: "tyre",
        cell: |s| s.tyre.clone(),
    },
    Column {
        name: "duration_s",
        cell: |s| num(s.duration_s),
    },
    Column {
        name: "distance_m",
        cell: |s| num(s.distance_m),
    },
    Column {
        name: "steering_deg",
        cell: |s| num(s.steering_deg),
    },
    Column {
        name: "v_mean_mps",
        cell: |s| num(s.v_mean_mps),
    },
    Column {
        name: "lat_accel_mean_mps2",
        cell: |s| num(s.lat_accel_mean_mps2),
    },
    Column {
        name: "alpha_mean_deg",
        cell: |s| num(s.alpha_mean_deg),
    },
    Column {
        name: "beta_mean_deg",
        cell: |s| num(s.beta_mean_deg),
    },
    Column {
        name: "k_alpha",
        cell: |s| opt(s.k_alpha),
    },
    Column {
        name: "k_beta",
        cell: |s| opt(s.k_beta),
    },
    Column {
        name: "k_fitted",
        cell: |s| s.k_fitted.map_or_else(String::new, |f| f.to_string()),
    },
    Column {
        name: "radius_ideal_m",
        cell: |s| opt(s.radius_ideal_m),
    },
    Column {
        name: "radius_measured_m",
        cell: |s| opt(s.radius_measured_m),
    },
    Column {
        name: "per_measured",
        cell: |s| opt(s.per_measured),
    },
    Column {
        name: "per_predicted",
        cell: |s| opt(s.per_predicted),
    },
    Column {
        name: "per_percentage",
        cell: |s| opt(s.per_percentage),
    },
    Column {
        name: "replay_final_error_m",
        cell: |s| num(s.replay_final_error_m),
    },
    Column {
        name: "replay_max_error_m",
        cell: |s| num(s.replay_max_error_m),
    },
    Column {
        name: "ideal_final_error_m",
        cell: |s| num(s.ideal_final_error_m),
    },
    Column {
        name: "ideal_max_error_m",
        cell: |s| num(s.ideal_max_error_m),
    },
    Column {
        name: "percentage_final_error_m",
        cell: |s| opt(s.percentage_final_error_m),
    },
    Column {
        name: "percentage_max_error_m",
        cell: |s| opt(s.percentage_max_error_m),
    },
];

/// Column names of summary.csv.
pub fn header() -> Vec<&'static str> {
    crate::format::header(COLUMNS)
}

/// The row of `s`, in the order of [`header`].
pub fn row(s: &Summary) -> Vec<String> {
    crate::format::row(COLUMNS, s)
}

/// The columns of log_summary.csv: those of summary.csv that apply to a
/// measured log, `scenario` renamed `log`.
pub const LOG_COLUMNS: [&str; 17] = [
    "log",
    "geometry",
    "duration_s",
    "distance_m",
    "steering_deg",
    "v_mean_mps",
    "lat_accel_mean_mps2",
    "alpha_mean_deg",
    "beta_mean_deg",
    "k_alpha",
    "k_beta",
    "radius_ideal_m",
    "radius_measured_m",
    "per_measured",
    "per_predicted",
    "ideal_final_error_m",
    "percentage_final_error_m",
];

/// The header of log_summary.csv.
pub fn log_header() -> Vec<&'static str> {
    LOG_COLUMNS.to_vec()
}

/// One row of log_summary.csv.
pub fn log_row(s: &Summary) -> Vec<String> {
    LOG_COLUMNS
        .iter()
        .map(|&name| {
            let name = if name == "log" { "scenario" } else { name };
            let c = COLUMNS
                .iter()
                .find(|c| c.name == name)
                .expect("every log column is a summary column");
            (c.cell)(s)
        })
        .collect()
}
