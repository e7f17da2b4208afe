//! The key figures of one analysed run: the row of summary.csv and of a
//! sweep's runs.csv (their columns are in `report::summary`).

use super::Analysis;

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
    /// The slip estimator's summary, if the scenario has an estimator.
    pub estimate: Option<crate::estimate::EstimateSummary>,
}

impl Summary {
    /// Builds the summary of an analysed run of scenario `scenario` with
    /// `geometry` and rear `tyre` model names, `duration_s` (s) long.
    pub fn new(scenario: &str, geometry: &str, tyre: &str, a: &Analysis, duration_s: f64) -> Self {
        let st = &a.steady;
        let p = &a.paths;
        Self {
            scenario: scenario.into(),
            geometry: geometry.into(),
            tyre: tyre.into(),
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
            replay_final_error_m: p.replay.final_error_m(),
            replay_max_error_m: p.replay.max_error_m,
            ideal_final_error_m: p.ideal.final_error_m(),
            ideal_max_error_m: p.ideal.max_error_m,
            percentage_final_error_m: p.percentage.as_ref().map(|m| m.final_error_m()),
            percentage_max_error_m: p.percentage.as_ref().map(|m| m.max_error_m),
            estimate: None,
        }
    }
}
