//! The one-row summary of a run (summary.csv), shared by `cosim run` and sweeps.

use super::{num, opt};
use crate::analysis::Analysis;
use crate::scenario::Scenario;

/// The key figures of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Geometry name.
    pub geometry: String,
    /// Tyre model of the rear axle.
    pub tyre: String,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Distance travelled by the rear-axle midpoint (m).
    pub distance_m: f64,
    /// Mean γ over the steady part (deg).
    pub steering_deg: f64,
    /// Mean V over the steady part (m/s).
    pub v_mean_mps: f64,
    /// Mean lateral acceleration over the steady part (m/s²).
    pub lat_accel_mean_mps2: f64,
    /// Mean α (deg).
    pub alpha_mean_deg: f64,
    /// Mean β (deg).
    pub beta_mean_deg: f64,
    /// k_α used by the percentage model.
    pub k_alpha: Option<f64>,
    /// k_β used by the percentage model.
    pub k_beta: Option<f64>,
    /// Whether k was fitted (true) or given (false).
    pub k_fitted: Option<bool>,
    /// R_ideal(γ̄) (m).
    pub radius_ideal_m: Option<f64>,
    /// R_measured (m).
    pub radius_measured_m: Option<f64>,
    /// PER measured.
    pub per_measured: Option<f64>,
    /// PER predicted from the measured mean slip.
    pub per_predicted: Option<f64>,
    /// PER of the percentage model.
    pub per_percentage: Option<f64>,
    /// Final and maximum position errors (m): replay, ideal, percentage.
    pub replay_final_error_m: f64,
    /// Maximum replay error (m).
    pub replay_max_error_m: f64,
    /// Final ideal dead-reckoning error (m).
    pub ideal_final_error_m: f64,
    /// Maximum ideal dead-reckoning error (m).
    pub ideal_max_error_m: f64,
    /// Final percentage-model error (m).
    pub percentage_final_error_m: Option<f64>,
    /// Maximum percentage-model error (m).
    pub percentage_max_error_m: Option<f64>,
}

impl Summary {
    /// Builds the summary of an analysed run.
    pub fn new(s: &Scenario, a: &Analysis, duration_s: f64) -> Self {
        let st = &a.steady;
        Self {
            scenario: s.name.clone(),
            geometry: s.vehicle.geometry.name().into(),
            tyre: s.vehicle.rear_tyre.name().into(),
            duration_s,
            distance_m: a.distance_m,
            steering_deg: st.gamma_mean_rad.to_degrees(),
            v_mean_mps: st.v_mean_mps,
            lat_accel_mean_mps2: st.lat_accel_mean_mps2,
            alpha_mean_deg: st.alpha_mean_rad.to_degrees(),
            beta_mean_deg: st.beta_mean_rad.to_degrees(),
            k_alpha: a.k.map(|k| k.k_alpha),
            k_beta: a.k.map(|k| k.k_beta),
            k_fitted: a.k.map(|k| k.fitted),
            radius_ideal_m: st.radius_ideal_m,
            radius_measured_m: st.radius_measured_m,
            per_measured: st.per_measured,
            per_predicted: st.per_predicted,
            per_percentage: st.per_percentage,
            replay_final_error_m: a.replay.final_error_m(),
            replay_max_error_m: a.replay.max_error_m(),
            ideal_final_error_m: a.ideal.final_error_m(),
            ideal_max_error_m: a.ideal.max_error_m(),
            percentage_final_error_m: a.percentage.as_ref().map(|p| p.final_error_m()),
            percentage_max_error_m: a.percentage.as_ref().map(|p| p.max_error_m()),
        }
    }

    /// Column names of summary.csv, in order.
    pub const HEADER: [&'static str; 24] = [
        "scenario",
        "geometry",
        "tyre",
        "duration_s",
        "distance_m",
        "steering_deg",
        "v_mean_mps",
        "lat_accel_mean_mps2",
        "alpha_mean_deg",
        "beta_mean_deg",
        "k_alpha",
        "k_beta",
        "k_fitted",
        "radius_ideal_m",
        "radius_measured_m",
        "per_measured",
        "per_predicted",
        "per_percentage",
        "replay_final_error_m",
        "replay_max_error_m",
        "ideal_final_error_m",
        "ideal_max_error_m",
        "percentage_final_error_m",
        "percentage_max_error_m",
    ];

    /// The row, as text cells in the order of [`Self::HEADER`].
    pub fn row(&self) -> Vec<String> {
        vec![
            self.scenario.clone(),
            self.geometry.clone(),
            self.tyre.clone(),
            num(self.duration_s),
            num(self.distance_m),
            num(self.steering_deg),
            num(self.v_mean_mps),
            num(self.lat_accel_mean_mps2),
            num(self.alpha_mean_deg),
            num(self.beta_mean_deg),
            opt(self.k_alpha),
            opt(self.k_beta),
            self.k_fitted.map_or_else(String::new, |f| f.to_string()),
            opt(self.radius_ideal_m),
            opt(self.radius_measured_m),
            opt(self.per_measured),
            opt(self.per_predicted),
            opt(self.per_percentage),
            num(self.replay_final_error_m),
            num(self.replay_max_error_m),
            num(self.ideal_final_error_m),
            num(self.ideal_max_error_m),
            opt(self.percentage_final_error_m),
            opt(self.percentage_max_error_m),
        ]
    }
}
