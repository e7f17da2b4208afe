//! `cosim log`: a measured log through the same analysis and report as a
//! simulated run — the reference point found (or given), the steady part
//! detected, two streamed passes over the file (the steady statistics and
//! fitted percentages, then the models and log_trace.csv row by row), and
//! the run's report folder.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::analysis::{Analyser, ModelPoints, ModelTracker, PercentageInput, Summary};
use crate::error::IoContext;
use crate::format::csv_text;
use crate::log::{for_each_sample, log_name, scan, Estimated, LogSpec, Reference, Scan};
use crate::pipeline::PLOT_SAMPLES;
use crate::report::output::{FolderLock, StagedDir};
use crate::report::run_folder::{write_plots_and_report, ReportHead};
use crate::report::{summary as summary_csv, trace_csv};
use crate::trace::Trace;
use crate::{Error, Result};

/// A log ready to be analysed: its path, name and first-pass scan.
#[derive(Debug, Clone)]
pub struct LogPlan {
    /// The log file.
    pub path: PathBuf,
    /// Its name (file stem), the folder name of its results.
    pub name: String,
    /// The first pass: rows, the command stretch, reference-estimate sums.
    pub scan: Scan,
    /// Start of the steady part (s).
    pub steady_after_s: f64,
    /// End of the analysed part (s): the end of the command stretch.
    pub end_s: f64,
}

/// The reference point's offset from the rear-axle midpoint (forward, left; m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceEstimate {
    /// Forward (m).
    pub x_m: f64,
    /// Left (m).
    pub y_m: f64,
    /// Samples the estimate used (0 where it was given).
    pub samples: u64,
}

/// Scans every log (in parallel) and resolves the reference point: given,
/// or estimated over all the logs together.
pub fn prepare(paths: &[PathBuf], spec: &LogSpec) -> Result<(Vec<LogPlan>, ReferenceEstimate)> {
    let bound = match spec.file.reference {
        Reference::Unknown { max_lat_accel_mps2 } => max_lat_accel_mps2,
        Reference::Offset { .. } => 0.0,
    };
    let settle = spec.file.steady.settle_s;
    let plans = paths
        .par_iter()
        .map(|p| {
            let scan = scan(p, spec, bound)?;
            let (steady_after_s, end_s) = if spec.file.steady.whole_log {
                (settle.min(scan.duration_s / 2.0), scan.duration_s)
            } else {
                (scan.steady_after_s(settle), scan.segment_end_s)
            };
            Ok(LogPlan {
                path: p.clone(),
                name: log_name(p),
                steady_after_s,
                end_s,
                scan,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let reference = match spec.file.reference {
        Reference::Offset { x_m, y_m } => ReferenceEstimate {
            x_m,
            y_m,
            samples: 0,
        },
        Reference::Unknown { max_lat_accel_mps2 } => {
            let (num, den, n) = plans.iter().fold((0.0, 0.0, 0), |a, p| {
                (
                    a.0 + p.scan.lat_omega,
                    a.1 + p.scan.omega_sq,
                    a.2 + p.scan.reference_samples,
                )
            });
            if n < 10 || den <= 0.0 {
                return Err(at_spec_field(
                    spec,
                    "reference",
                    format!(
                        "reference: Unknown needs turning samples with a lateral acceleration below {max_lat_accel_mps2} m/s²: the logs have {n}; raise max_lat_accel_mps2 or give reference: Offset(x_m, y_m)"
                    ),
                ));
            }
            ReferenceEstimate {
                x_m: num / den,
                y_m: 0.0,
                samples: n,
            }
        }
    };
    Ok((plans, reference))
}

/// An error that the logs reveal about a field of their spec, located at
/// that field in the spec file (`SPEC:LINE:COL: message`; at 1:1 where the
/// file cannot be read again).
fn at_spec_field(spec: &LogSpec, field: &str, message: String) -> Error {
    let pos = crate::scenario::read_text(&spec.origin, "log spec")
        .map(|t| crate::scenario::locate::FieldPositions::scan(&t).find(field))
        .unwrap_or(crate::scenario::locate::Position { line: 1, col: 1 });
    Error::Scenario(crate::scenario::ScenarioError {
        field: Some(field.to_string()),
        ..crate::scenario::ScenarioError::at(&spec.origin, pos.line, pos.col, message)
    })
}

/// A log's samples in memory, up to the end of its command stretch: for
/// the validation studies that cut and resample their logs. 600 bytes per
/// row (`size_of::<Estimated>()`); `cosim log`, `predict` and `calibrate`
/// stream instead (`super::stream`).
#[derive(Debug, Clone)]
pub struct MeasuredLog {
    /// The plan it was read by.
    pub plan: LogPlan,
    /// The estimated samples, t ≤ `plan.end_s`.
    pub samples: Vec<Estimated>,
}

impl MeasuredLog {
    /// The samples as a trace.
    pub fn trace(&self) -> Trace {
        Trace {
            samples: self.samples.iter().map(|e| e.sample).collect(),
            patch_names: Vec::new(),
        }
    }
}

/// Reads a planned log into memory with the pose at `reference`.
pub fn load(plan: &LogPlan, spec: &LogSpec, reference: ReferenceEstimate) -> Result<MeasuredLog> {
    let mut samples = Vec::with_capacity(plan.scan.rows as usize);
    for_each_sample(&plan.path, spec, (reference.x_m, reference.y_m), |e| {
        if e.sample.t_s <= plan.end_s {
            samples.push(*e);
        }
    })?;
    Ok(MeasuredLog {
        plan: plan.clone(),
        samples,
    })
}

/// How far the two estimates of a log — from the differentiated pose and
/// from the logged body velocities — agree, over the samples of the
/// analysed part faster than the spec's `min_speed_mps` (both estimates
/// are 0 below it): median and 95th percentile of |Δα|, |Δβ| (deg) and
/// |Δω| (deg/s).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Agreement {
    /// Samples compared.
    pub samples: usize,
    /// Median |α_pose − α_velocity| (deg).
    pub median_alpha_deg: f64,
    /// 95th percentile of |Δα| (deg).
    pub p95_alpha_deg: f64,
    /// Median |β_pose − β_velocity| (deg).
    pub median_beta_deg: f64,
    /// 95th percentile of |Δβ| (deg).
    pub p95_beta_deg: f64,
    /// Median |ω_pose − ω_logged| (deg/s).
    pub median_yaw_rate_degps: f64,
    /// 95th percentile of |Δω| (deg/s).
    pub p95_yaw_rate_degps: f64,
}

/// Collects the differences of [`Agreement`] (12 bytes per sample).
#[derive(Debug, Default)]
struct AgreementSums {
    diffs: [Vec<f32>; 3],
}

impl AgreementSums {
    fn push(&mut self, e: &Estimated, min_speed_mps: f64) {
        if let Some(v) = e.velocity {
            if e.pose.v_mps.abs() > min_speed_mps && v.v_mps.abs() > min_speed_mps {
                let d = [
                    (e.pose.alpha_rad - v.alpha_rad).to_degrees(),
                    (e.pose.beta_rad - v.beta_rad).to_degrees(),
                    (e.pose.yaw_rate_radps - v.yaw_rate_radps).to_degrees(),
                ];
                for (list, x) in self.diffs.iter_mut().zip(d) {
                    list.push(x.abs() as f32);
                }
            }
        }
    }

    fn finish(mut self) -> Option<Agreement> {
        let n = self.diffs[0].len();
        if n == 0 {
            return None;
        }
        let mut q = |i: usize| {
            let v = &mut self.diffs[i];
            v.sort_by(f32::total_cmp);
            let at = |p: f64| f64::from(v[((p * (n - 1) as f64).round() as usize).min(n - 1)]);
            (at(0.5), at(0.95))
        };
        let (a, b, w) = (q(0), q(1), q(2));
        Some(Agreement {
            samples: n,
            median_alpha_deg: a.0,
            p95_alpha_deg: a.1,
            median_beta_deg: b.0,
            p95_beta_deg: b.1,
            median_yaw_rate_degps: w.0,
            p95_yaw_rate_degps: w.1,
        })
    }
}

/// The agreement of the pose and velocity estimates over `samples`;
/// `None` without velocity estimates.
pub fn agreement(samples: &[Estimated], min_speed_mps: f64) -> Option<Agreement> {
    let mut sums = AgreementSums::default();
    for e in samples {
        sums.push(e, min_speed_mps);
    }
    sums.finish()
}

impl Agreement {
    /// The agreement in one sentence of the report.
    pub fn sentence(&self) -> String {
        format!(
            "α, β and ω from the logged body velocities against the same from the differentiated pose, over {} samples: ",
            self.samples
        ) + &format!(
            "|Δα| median {:.3}° (95 % below {:.3}°), |Δβ| median {:.3}° (95 % below {:.3}°), |Δω| median {:.3}°/s (95 % below {:.3}°/s).",
            self.median_alpha_deg,
            self.p95_alpha_deg,
            self.median_beta_deg,
            self.p95_beta_deg,
            self.median_yaw_rate_degps,
            self.p95_yaw_rate_degps
        )
    }
}

/// One analysed log: its summary row and, where the log gives body
/// velocities, how the two slip estimates agree.
#[derive(Debug, Clone)]
pub struct LogAnalysis {
    /// The summary row.
    pub summary: Summary,
    /// The agreement of the pose and velocity estimates.
    pub agreement: Option<Agreement>,
}

/// Analyses one log in two streamed passes and stages its folder
/// `out_dir/<log>/`: log_trace.csv, report.md and the plots. Returns its
/// analysis and the staged folder, to be committed.
pub fn analyse_to_stage(
    out_dir: &Path,
    plan: &LogPlan,
    spec: &LogSpec,
    reference: ReferenceEstimate,
) -> Result<(LogAnalysis, StagedDir)> {
    let geometry = spec.geometry();
    let offset = (reference.x_m, reference.y_m);
    let kept_rows = plan.scan.rows as usize;
    let thin = kept_rows.div_ceil(PLOT_SAMPLES).max(1);
    // First pass: steady statistics, the replay and ideal models, the kept
    // samples; the second recomputes the replay and ideal points for each
    // row (deterministic, identical) beside the percentage model.
    let mut first = Analyser::new(geometry, plan.steady_after_s, None, None);
    let mut failure: Option<Error> = None;
    let mut index = 0usize;
    let mut agreement = AgreementSums::default();
    for_each_sample(&plan.path, spec, offset, |e| {
        if failure.is_some() || e.sample.t_s > plan.end_s {
            return;
        }
        agreement.push(e, spec.file.min_speed_mps);
        if let Err(x) = first.push(&e.sample, index.is_multiple_of(thin)) {
            failure = Some(x.into());
        }
        index += 1;
    })?;
    if let Some(e) = failure {
        return Err(e.context(plan.path.display().to_string()));
    }
    let stage = StagedDir::new(out_dir, &plan.name)?;
    let path = stage.path("log_trace.csv");
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(
        std::fs::File::create(&path).at(&path)?,
    ));
    let with_velocity = spec.file.velocity.is_some();
    w.write_record(trace_csv::log_header(with_velocity))?;
    let mut second = first.percentages();
    let mut tracker: Option<ModelTracker> = None;
    for_each_sample(&plan.path, spec, offset, |e| {
        if failure.is_some() || e.sample.t_s > plan.end_s {
            return;
        }
        let measured = tracker
            .get_or_insert_with(|| ModelTracker::new(geometry, &e.sample))
            .push(&e.sample);
        let points = measured.and_then(|m| {
            Ok(ModelPoints {
                replay: m.replay,
                ideal: m.ideal,
                percentage: second.push(&PercentageInput::of(&e.sample))?,
            })
        });
        match points {
            Ok(points) => {
                let both = e.velocity.map(|v| trace_csv::BothEstimates {
                    pose_alpha_rad: e.pose.alpha_rad,
                    pose_beta_rad: e.pose.beta_rad,
                    pose_yaw_rate_radps: e.pose.yaw_rate_radps,
                    velocity_alpha_rad: v.alpha_rad,
                    velocity_beta_rad: v.beta_rad,
                    velocity_yaw_rate_radps: v.yaw_rate_radps,
                });
                if let Err(x) = w.write_record(trace_csv::log_row(
                    &e.sample,
                    e.speed_reported_mps,
                    &points,
                    both.as_ref(),
                )) {
                    failure = Some(x.into());
                }
            }
            Err(x) => failure = Some(x.into()),
        }
    })?;
    if let Some(e) = failure {
        return Err(e.context(plan.path.display().to_string()));
    }
    w.flush().at(&path)?;
    drop(w);
    let (analysis, kept) = second.finish();
    let duration = kept.last().map_or(0.0, |x| x.t_s);
    let summary = Summary::new(&plan.name, geometry.name(), "measured", &analysis, duration);
    let agreement = agreement.finish();
    let head = ReportHead {
        name: plan.name.clone(),
        intro: format!(
            "The slip angles α (rear) and β (front) estimated from the log `{}` ({} rows; pose at {:.4} m forward, {:.4} m left of the rear-axle midpoint{}; {}), ",
            plan.path.display(),
            plan.scan.rows,
            reference.x_m,
            reference.y_m,
            if reference.samples > 0 {
                format!(", estimated from {} low-acceleration samples", reference.samples)
            } else {
                String::new()
            },
            describe_differentiator(spec),
        ) + "fed through the paper's kinematic model (eq. (1), (3), (5)), against the measured path. "
            + &format!(
                "Steady part: {:.2} s ≤ t ≤ {:.2} s ({} samples), the longest stretch of constant commands less its settling time; the rows after it are left out. ",
                plan.steady_after_s,
                plan.end_s,
                analysis.steady.samples
            )
            + "The replay follows the measured path because the slip angles were read from it: its error measures the smoothing, not the model."
            + &agreement.map(|a| format!(" {} The analysis reads them from the {}.", a.sentence(), match spec.file.slip_from {
            crate::log::spec::SlipSource::Pose => "pose",
            crate::log::spec::SlipSource::Velocity => "velocities",
        })).unwrap_or_default(),
        areas: Vec::new(),
        truth_label: "measured (log)".into(),
        with_mu: false,
        data_note: "Data: `log_trace.csv` (one row per log row), `../log_summary.csv`.".into(),
    };
    let trace = Trace {
        samples: kept,
        patch_names: Vec::new(),
    };
    write_plots_and_report(&stage, &head, &trace, &analysis, &summary)?;
    Ok((LogAnalysis { summary, agreement }, stage))
}

/// The differentiator in words.
pub fn describe_differentiator(spec: &LogSpec) -> String {
    let crate::log::spec::Differentiator::LocalPolynomial { window_s, order } =
        spec.file.differentiator;
    format!("local polynomial of degree {order} over {window_s} s")
}

/// `cosim log`: every log analysed (in parallel) into `out_dir/<log>/`, and
/// `out_dir/log_summary.csv` with a row per log. Returns the summaries and
/// the reference point used.
///
/// The folders are staged until every log has been analysed, then moved in
/// with log_summary.csv under the folder's [`FolderLock`]: a log refused
/// half-way leaves `out_dir` as it was, and two runs into one folder leave
/// the whole result of one of them.
pub fn analyse_logs(
    out_dir: &Path,
    paths: &[PathBuf],
    spec: &LogSpec,
) -> Result<(Vec<LogAnalysis>, ReferenceEstimate)> {
    let (plans, reference) = prepare(paths, spec)?;
    let mut names: Vec<&str> = plans.iter().map(|p| p.name.as_str()).collect();
    names.sort_unstable();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        return Err(Error::BadInput(format!(
            "two logs are named {}: their result folders would clash",
            w[0]
        )));
    }
    let (summaries, stages): (Vec<LogAnalysis>, Vec<StagedDir>) = plans
        .par_iter()
        .map(|p| analyse_to_stage(out_dir, p, spec, reference))
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .unzip();
    let rows: Vec<Vec<String>> = summaries
        .iter()
        .map(|a| summary_csv::log_row(&a.summary))
        .collect();
    let mut table = crate::report::output::StagedFiles::new(out_dir, "log_summary")?;
    table.write(
        "log_summary.csv",
        csv_text(&summary_csv::log_header(), &rows).as_bytes(),
    )?;
    let lock = FolderLock::take(out_dir);
    for stage in stages {
        stage.commit()?;
    }
    table.commit_under(&lock)?;
    Ok((summaries, reference))
}
