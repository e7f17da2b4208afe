//! `cosim predict`: the scenario's vehicle driven by each log's commands,
//! against the log, beside the paper's two models driven by the log's V
//! and γ — ideal dead reckoning, eq. (2)/(4)/(6), and the percentage
//! model, eq. (1)/(3)/(5) with α = k_α γ, β = k_β γ and the scenario's
//! given percentages (those `cosim calibrate` fitted on its logs) — and,
//! where the scenario gives their speed slopes, the speed-linear
//! percentage model α = (k_α + k_α,V V) γ. With horizons (`--horizon
//! 1,3`) every model is also restarted from the log's state every H
//! seconds and scored by its position error at each horizon's end
//! ([`super::horizon`]); a second, baseline scenario (a calibrated linear
//! single-track model, say) is scored the same way.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::drive::{compare_with, LateralPoint};
use super::edges::{each_inside, EachInside};
use super::horizon::{
    history_s, lateral_velocity_mps, logged_lateral_mps, median_p95, model_position_error_m,
    score_physics, velocity_point_x_m, window_scenario, windows, PercentageLaw, SlipLaw, Window,
};
use super::stream::{self, open_loop};
use super::{prepare, LogPlan, MeasuredLog, ReferenceEstimate};
use crate::format::{csv_text, num, opt};
use crate::kinematics::Geometry;
use crate::log::LogSpec;
use crate::pipeline::simulate_batch;
use crate::report::output::write_file_atomic;
use crate::scenario::Scenario;
use crate::trace::Trace;
use crate::Result;

/// What `cosim predict` scores beyond the open-loop runs.
#[derive(Debug, Clone, Default)]
pub struct PredictOptions {
    /// Horizons H (s), each scored by restarts every H seconds.
    pub horizons_s: Vec<f64>,
    /// A baseline vehicle scored like the scenario's (columns `single_track_…`).
    pub baseline: Option<Scenario>,
}

/// The median and 95th percentile of the position errors at the end of
/// the horizons of one length (m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HorizonErrors {
    /// Median (m).
    pub median_m: f64,
    /// 95th percentile (m).
    pub p95_m: f64,
}

/// One model's scores along a log.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelScore {
    /// RMS yaw-rate error (deg/s).
    pub rms_yaw_rate_error_degps: f64,
    /// RMS lateral-velocity error at the log's velocity point (m/s).
    pub rms_lateral_velocity_error_mps: f64,
    /// Per horizon of [`PredictOptions::horizons_s`], in order; `None`
    /// where the log has no horizon of that length.
    pub horizons: Vec<Option<HorizonErrors>>,
}

/// One row of prediction_summary.csv.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Log name.
    pub log: String,
    /// RMS distance of the simulated path from the log's (m).
    pub rms_path_error_m: f64,
    /// Distance at the end (m).
    pub final_path_error_m: f64,
    /// RMS yaw-rate difference (deg/s).
    pub rms_yaw_rate_error_degps: f64,
    /// RMS error of ideal dead reckoning, eq. (2)/(4)/(6) (m).
    pub kinematic_rms_path_error_m: f64,
    /// RMS error of the percentage model (m); `None` if the scenario gives no k.
    pub percentage_rms_path_error_m: Option<f64>,
    /// RMS yaw-rate error of ideal dead reckoning (deg/s).
    pub kinematic_rms_yaw_rate_error_degps: f64,
    /// RMS yaw-rate error of the percentage model (deg/s).
    pub percentage_rms_yaw_rate_error_degps: Option<f64>,
    /// The physics: lateral velocity, and horizons.
    pub physics: ModelScore,
    /// The ideal model, eq. (2)/(4)/(6).
    pub kinematic: ModelScore,
    /// The percentage model with the scenario's k.
    pub percentage: Option<ModelScore>,
    /// The speed-linear percentage model, where the scenario gives slopes.
    pub percentage_speed: Option<ModelScore>,
    /// The baseline scenario, where given.
    pub single_track: Option<ModelScore>,
}

/// The models of the columns, by prefix.
const PREFIXES: [&str; 5] = [
    "",
    "kinematic_",
    "percentage_",
    "percentage_speed_",
    "single_track_",
];

/// A horizon's name in a column: `h1`, `h0.5`.
fn horizon_name(h: f64) -> String {
    format!("h{}", num(h))
}

/// The columns of prediction_summary.csv for `horizons_s`.
pub fn columns(horizons_s: &[f64]) -> Vec<String> {
    let mut c: Vec<String> = [
        "log",
        "rms_path_error_m",
        "final_path_error_m",
        "rms_yaw_rate_error_degps",
        "kinematic_rms_path_error_m",
        "percentage_rms_path_error_m",
        "kinematic_rms_yaw_rate_error_degps",
        "percentage_rms_yaw_rate_error_degps",
        "percentage_speed_rms_yaw_rate_error_degps",
        "single_track_rms_yaw_rate_error_degps",
    ]
    .map(String::from)
    .to_vec();
    for p in PREFIXES {
        c.push(format!("{p}rms_lateral_velocity_error_mps"));
    }
    for &h in horizons_s {
        let n = horizon_name(h);
        for p in PREFIXES {
            c.push(format!("{p}{n}_median_position_error_m"));
            c.push(format!("{p}{n}_p95_position_error_m"));
        }
    }
    c
}

impl Prediction {
    /// The models in the order of [`PREFIXES`].
    fn models(&self) -> [Option<&ModelScore>; 5] {
        [
            Some(&self.physics),
            Some(&self.kinematic),
            self.percentage.as_ref(),
            self.percentage_speed.as_ref(),
            self.single_track.as_ref(),
        ]
    }

    /// The CSV row, for [`columns`] of `horizons` horizons.
    pub fn row(&self, horizons: usize) -> Vec<String> {
        let m = self.models();
        let mut r = vec![
            self.log.clone(),
            num(self.rms_path_error_m),
            num(self.final_path_error_m),
            num(self.rms_yaw_rate_error_degps),
            num(self.kinematic_rms_path_error_m),
            opt(self.percentage_rms_path_error_m),
            num(self.kinematic_rms_yaw_rate_error_degps),
            opt(self.percentage_rms_yaw_rate_error_degps),
            opt(m[3].map(|s| s.rms_yaw_rate_error_degps)),
            opt(m[4].map(|s| s.rms_yaw_rate_error_degps)),
        ];
        r.extend(
            m.iter()
                .map(|s| opt(s.map(|s| s.rms_lateral_velocity_error_mps))),
        );
        for i in 0..horizons {
            for s in m {
                let e = s.and_then(|s| s.horizons.get(i).copied().flatten());
                r.push(opt(e.map(|e| e.median_m)));
                r.push(opt(e.map(|e| e.p95_m)));
            }
        }
        r
    }
}

/// Predicts every log (in parallel) with `scenario` read by `spec`.
pub fn predict(
    scenario: &Scenario,
    paths: &[PathBuf],
    spec: &LogSpec,
    options: &PredictOptions,
) -> Result<Vec<Prediction>> {
    let (plans, reference) = prepare(paths, spec)?;
    predict_plans_with(scenario, &plans, spec, reference, options)
}

/// Predicts planned logs, their pose at `reference` (one estimated over
/// other logs, such as the calibration's), without horizons.
pub fn predict_plans(
    scenario: &Scenario,
    plans: &[LogPlan],
    spec: &LogSpec,
    reference: ReferenceEstimate,
) -> Result<Vec<Prediction>> {
    predict_plans_with(scenario, plans, spec, reference, &PredictOptions::default())
}

/// The percentage laws of `scenario`: fixed k, and the speed-linear one
/// where it gives the slopes.
fn laws(scenario: &Scenario) -> (Option<PercentageLaw>, Option<PercentageLaw>) {
    let a = scenario.analysis();
    let fixed = (a.k_alpha.is_some() || a.k_beta.is_some()).then(|| PercentageLaw {
        k_alpha: a.k_alpha.unwrap_or(0.0),
        k_beta: a.k_beta.unwrap_or(0.0),
        ..PercentageLaw::default()
    });
    let speed = a.speed_linear_k.map(|k| PercentageLaw {
        k_alpha: k.k_alpha,
        k_beta: k.k_beta,
        k_alpha_per_mps: k.k_alpha_per_mps,
        k_beta_per_mps: k.k_beta_per_mps,
    });
    (fixed, speed)
}

/// As [`predict_plans`], with `options`. Each log is streamed
/// ([`super::stream`]): memory does not grow with its length.
pub fn predict_plans_with(
    scenario: &Scenario,
    plans: &[LogPlan],
    spec: &LogSpec,
    reference: ReferenceEstimate,
    options: &PredictOptions,
) -> Result<Vec<Prediction>> {
    let (fixed, speed) = laws(scenario);
    plans
        .par_iter()
        .map(|plan| {
            let laws = Laws {
                percentage: fixed,
                speed,
            };
            predict_streamed(scenario, plan, spec, reference, options, &laws)
        })
        .collect()
}

/// The scenario's percentage laws: fixed k, and the speed-linear one.
#[derive(Debug, Clone, Copy)]
struct Laws {
    percentage: Option<PercentageLaw>,
    speed: Option<PercentageLaw>,
}

/// The paper's models scored over a log, in order: ideal (no slip law),
/// percentage, speed-linear; `None` where the scenario has no such law,
/// so that no model is scored that the prediction does not report.
fn law_list(laws: &Laws) -> [Option<Option<&dyn SlipLaw>>; 3] {
    [
        Some(None),
        laws.percentage.as_ref().map(|l| Some(l as &dyn SlipLaw)),
        laws.speed.as_ref().map(|l| Some(l as &dyn SlipLaw)),
    ]
}

/// One log's prediction, streamed: the open-loop runs, one pass of the
/// paper's models, one pass per horizon.
fn predict_streamed(
    scenario: &Scenario,
    plan: &LogPlan,
    spec: &LogSpec,
    reference: ReferenceEstimate,
    options: &PredictOptions,
    laws: &Laws,
) -> Result<Prediction> {
    let geometry = spec.geometry();
    let lateral = |s: &Scenario| LateralPoint {
        geometry: s.vehicle().geometry,
        point_x_m: velocity_point_x_m(spec),
    };
    let open = open_loop(scenario, plan, spec, reference, Some(lateral(scenario)))?;
    let baseline = options
        .baseline
        .as_ref()
        .map(|b| open_loop(b, plan, spec, reference, Some(lateral(b))))
        .transpose()?;
    let k = laws.percentage.unwrap_or_default();
    let mut paths = PathSums::new(geometry, k.k_alpha, k.k_beta);
    let list = law_list(laws);
    let edge = spec.edge_s();
    let mut sums: Vec<Option<LawSums>> = list
        .iter()
        .map(|model| model.map(|law| LawSums::new(&geometry, spec, law)))
        .collect();
    // The models' rates are scored `edge` inside both ends of the log.
    let mut inside = EachInside::new(edge);
    let mut add = |e: crate::log::Estimated| {
        for s in sums.iter_mut().flatten() {
            s.add(&e);
        }
    };
    stream::for_each_planned(plan, spec, reference, |e| {
        paths.push(&e.sample)?;
        inside.push(e.sample.t_s, *e, &mut add);
        Ok(())
    })?;
    inside.finish(add);
    let (kinematic_path, percentage_path) = paths.finish()?;
    let horizons = options
        .horizons_s
        .iter()
        .map(|&h| {
            horizon_errors_streamed(
                scenario,
                options.baseline.as_ref(),
                plan,
                spec,
                reference,
                h,
                &list,
            )
        })
        .collect::<Result<Vec<_>>>()?;
    let at = |i: usize| horizons.iter().map(|h| h[i]).collect::<Vec<_>>();
    let physics = ModelScore {
        rms_yaw_rate_error_degps: open.rms_yaw_rate_degps,
        rms_lateral_velocity_error_mps: open.rms_lateral_velocity_mps,
        horizons: at(0),
    };
    let single_track = baseline.map(|b| ModelScore {
        rms_yaw_rate_error_degps: b.rms_yaw_rate_degps,
        rms_lateral_velocity_error_mps: b.rms_lateral_velocity_mps,
        horizons: at(1),
    });
    let score = |i: usize| sums[i].as_ref().map(|s| s.finish(at(2 + i)));
    let kinematic = score(0).expect("the ideal model is always scored");
    let percentage = score(1);
    Ok(Prediction {
        log: plan.name.clone(),
        rms_path_error_m: open.rms_path_m,
        final_path_error_m: open.final_path_m,
        rms_yaw_rate_error_degps: open.rms_yaw_rate_degps,
        kinematic_rms_path_error_m: kinematic_path,
        percentage_rms_path_error_m: laws.percentage.map(|_| percentage_path),
        kinematic_rms_yaw_rate_error_degps: kinematic.rms_yaw_rate_error_degps,
        percentage_rms_yaw_rate_error_degps: percentage
            .as_ref()
            .map(|p| p.rms_yaw_rate_error_degps),
        physics,
        kinematic,
        percentage,
        percentage_speed: score(2),
        single_track,
    })
}

/// The median and 95th percentile of each model's position errors at the
/// ends of the horizons of `horizon_s`, streamed: [physics, baseline,
/// then the models of `laws` in order] (none for a model `laws` lacks).
fn horizon_errors_streamed(
    scenario: &Scenario,
    baseline: Option<&Scenario>,
    plan: &LogPlan,
    spec: &LogSpec,
    reference: ReferenceEstimate,
    horizon_s: f64,
    laws: &[Option<Option<&dyn SlipLaw>>; 3],
) -> Result<Vec<Option<HorizonErrors>>> {
    let geometry = spec.geometry();
    let mut errors: Vec<Vec<f64>> = vec![Vec::new(); 2 + laws.len()];
    let history = history_s(scenario).max(baseline.map_or(0.0, history_s));
    let batch = crate::pipeline::MAX_BATCH * rayon::current_num_threads().max(1);
    stream::for_each_window_batch(
        plan,
        spec,
        reference,
        super::horizon::WindowFinder::new(horizon_s, spec.file.min_speed_mps),
        history,
        batch,
        |log, ws| {
            errors[0].extend(horizon_errors(scenario, log, spec, ws)?);
            if let Some(b) = baseline {
                errors[1].extend(horizon_errors(b, log, spec, ws)?);
            }
            for (i, law) in laws.iter().enumerate() {
                let Some(law) = *law else { continue };
                let e = ws
                    .iter()
                    .filter_map(|&w| model_position_error_m(&geometry, log, w, law));
                errors[2 + i].extend(e);
            }
            Ok(())
        },
    )?;
    Ok(errors
        .iter_mut()
        .map(|e| median_p95(e).map(|(median_m, p95_m)| HorizonErrors { median_m, p95_m }))
        .collect())
}

/// The RMS path errors of ideal dead reckoning and of the percentage model
/// with k along a log, sample by sample: `analysis::analyse`'s models
/// with given k, without keeping their paths.
struct PathSums {
    geometry: Geometry,
    tracker: Option<crate::analysis::ModelTracker>,
    percentage: crate::analysis::PercentageModel,
    ideal_sq: f64,
    percentage_sq: f64,
    samples: usize,
    /// The first failure of the percentage model: `analyse` reports it
    /// only if the ideal and replay models run through.
    percentage_failed: Option<crate::analysis::AnalysisError>,
}

impl PathSums {
    fn new(geometry: Geometry, k_alpha: f64, k_beta: f64) -> Self {
        let k = crate::analysis::Percentages {
            k_alpha,
            k_beta,
            fitted: false,
        };
        Self {
            geometry,
            tracker: None,
            percentage: crate::analysis::PercentageModel::new(geometry, k),
            ideal_sq: 0.0,
            percentage_sq: 0.0,
            samples: 0,
            percentage_failed: None,
        }
    }

    fn push(&mut self, s: &crate::trace::Sample) -> Result<()> {
        let geometry = self.geometry;
        let tracker = self
            .tracker
            .get_or_insert_with(|| crate::analysis::ModelTracker::new(geometry, s));
        let points = tracker.push(s)?;
        self.ideal_sq += points.ideal.error_m * points.ideal.error_m;
        if self.percentage_failed.is_none() {
            match self
                .percentage
                .push(&crate::analysis::PercentageInput::of(s))
            {
                Ok(p) => self.percentage_sq += p.error_m * p.error_m,
                Err(e) => self.percentage_failed = Some(e),
            }
        }
        self.samples += 1;
        Ok(())
    }

    /// (ideal, percentage) RMS path errors (m).
    fn finish(self) -> Result<(f64, f64)> {
        if let Some(e) = self.percentage_failed {
            return Err(e.into());
        }
        let n = self.samples.max(1) as f64;
        Ok(((self.ideal_sq / n).sqrt(), (self.percentage_sq / n).sqrt()))
    }
}

/// The physics' scores: the open-loop run `trace`'s lateral velocity, and
/// each horizon's restarts of `scenario` (in rapier batches).
pub fn physics_score(
    scenario: &Scenario,
    trace: &Trace,
    log: &MeasuredLog,
    spec: &LogSpec,
    horizons_s: &[f64],
) -> Result<ModelScore> {
    let lateral = LateralPoint {
        geometry: scenario.vehicle().geometry,
        point_x_m: velocity_point_x_m(spec),
    };
    let m = compare_with(trace, log, spec.edge_s(), Some(lateral));
    let horizons = horizons_s
        .iter()
        .map(|&h| {
            let ws = windows(log, h, spec.file.min_speed_mps);
            let mut errors = horizon_errors(scenario, log, spec, &ws)?;
            Ok(median_p95(&mut errors).map(|(median_m, p95_m)| HorizonErrors { median_m, p95_m }))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(ModelScore {
        rms_yaw_rate_error_degps: m.rms_yaw_rate_degps,
        rms_lateral_velocity_error_mps: m.rms_lateral_velocity_mps,
        horizons,
    })
}

/// The physics' position errors at the ends of windows `ws` (m): one
/// restarted run per window, in rapier batches of up to
/// `pipeline::MAX_BATCH` vehicles.
pub fn horizon_errors(
    scenario: &Scenario,
    log: &MeasuredLog,
    spec: &LogSpec,
    ws: &[Window],
) -> Result<Vec<f64>> {
    Ok(horizon_scores(scenario, log, spec, ws)?
        .iter()
        .map(|s| s.position_error_m)
        .collect())
}

/// Each window's physics score (`horizon::score_physics`), the windows
/// run in rapier batches of up to `pipeline::MAX_BATCH` vehicles.
pub fn horizon_scores(
    scenario: &Scenario,
    log: &MeasuredLog,
    spec: &LogSpec,
    ws: &[Window],
) -> Result<Vec<super::horizon::WindowScore>> {
    let geometry = scenario.vehicle().geometry;
    let runs = ws
        .iter()
        .map(|&w| window_scenario(scenario, log, spec, w))
        .collect::<Result<Vec<_>>>()?;
    let batches: Vec<Vec<Result<super::horizon::WindowScore>>> = runs
        .par_chunks(crate::pipeline::MAX_BATCH)
        .zip(ws.par_chunks(crate::pipeline::MAX_BATCH))
        .map(|(chunk, wins)| {
            let refs: Vec<&Scenario> = chunk.iter().collect();
            simulate_batch(&refs)
                .into_iter()
                .zip(wins)
                .map(|(trace, &w)| {
                    let trace = trace.map_err(|p| crate::Error::Diverged(p.error))?;
                    Ok(score_physics(&trace, log, spec, &geometry, w))
                })
                .collect()
        })
        .collect();
    batches.into_iter().flatten().collect()
}

/// A kinematic model's scores along `log`: its yaw rate and lateral
/// velocity from the log's V and γ (the ideal model with `law` = `None`),
/// and its horizons.
pub fn model_score(
    geometry: &Geometry,
    log: &MeasuredLog,
    spec: &LogSpec,
    law: Option<&dyn SlipLaw>,
    horizons_s: &[f64],
) -> ModelScore {
    let mut sums = LawSums::new(geometry, spec, law);
    let samples = log.samples.iter().map(|e| (e.sample.t_s, e));
    each_inside(samples, spec.edge_s(), |e| sums.add(e));
    let horizons = horizons_s
        .iter()
        .map(|&h| {
            let mut errors: Vec<f64> = windows(log, h, spec.file.min_speed_mps)
                .into_iter()
                .filter_map(|w| model_position_error_m(geometry, log, w, law))
                .collect();
            median_p95(&mut errors).map(|(median_m, p95_m)| HorizonErrors { median_m, p95_m })
        })
        .collect();
    sums.finish(horizons)
}

/// A kinematic model's yaw-rate and lateral-velocity errors, summed one
/// log sample at a time ([`model_score`], and the streamed prediction).
struct LawSums<'a> {
    geometry: &'a Geometry,
    law: Option<&'a dyn SlipLaw>,
    point_x_m: f64,
    yaw_sq: f64,
    lateral_sq: f64,
    samples: usize,
}

impl<'a> LawSums<'a> {
    fn new(geometry: &'a Geometry, spec: &LogSpec, law: Option<&'a dyn SlipLaw>) -> Self {
        Self {
            geometry,
            law,
            point_x_m: velocity_point_x_m(spec),
            yaw_sq: 0.0,
            lateral_sq: 0.0,
            samples: 0,
        }
    }

    fn add(&mut self, e: &crate::log::Estimated) {
        let k = &e.sample.kin;
        let (alpha, beta) = self
            .law
            .map_or((0.0, 0.0), |l| l.slip_rad(k.v_mps, k.gamma_rad));
        let u = crate::kinematics::SlipInputs {
            v_mps: k.v_mps,
            gamma_rad: k.gamma_rad,
            gamma_rate_radps: k.gamma_rate_radps,
            alpha_rad: alpha,
            beta_rad: beta,
        };
        if let Ok(r) = crate::kinematics::slip_rates(self.geometry, &Default::default(), &u) {
            self.yaw_sq += (r.theta_radps - k.yaw_rate_radps).powi(2);
            let v_lat = lateral_velocity_mps(
                k.v_mps,
                alpha,
                self.geometry.rear_wheel_angle_rad(k.gamma_rad),
                r.theta_radps,
                self.point_x_m,
            );
            self.lateral_sq += (v_lat - logged_lateral_mps(e)).powi(2);
            self.samples += 1;
        }
    }

    fn finish(&self, horizons: Vec<Option<HorizonErrors>>) -> ModelScore {
        let n = self.samples.max(1) as f64;
        ModelScore {
            rms_yaw_rate_error_degps: (self.yaw_sq / n).sqrt().to_degrees(),
            rms_lateral_velocity_error_mps: (self.lateral_sq / n).sqrt(),
            horizons,
        }
    }
}

/// Writes `out_dir/prediction_summary.csv` for `horizons_s`; returns its path.
pub fn write(out_dir: &Path, rows: &[Prediction], horizons_s: &[f64]) -> Result<PathBuf> {
    let path = out_dir.join("prediction_summary.csv");
    let header = columns(horizons_s);
    let names: Vec<&str> = header.iter().map(String::as_str).collect();
    let body: Vec<Vec<String>> = rows.iter().map(|r| r.row(horizons_s.len())).collect();
    write_file_atomic(&path, csv_text(&names, &body).as_bytes())?;
    Ok(path)
}
