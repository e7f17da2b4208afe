//! transients.md's findings: the figures of its runs, reduced to what the
//! report states (spans, counts, the anchor runs keys.csv checks).

use std::collections::BTreeMap;

use serde::Serialize;

use super::{
    pct, speed_cell, yaw_rate_error, Explanation, Rms, Swing, TransientRun, QUICK_SPEED_MPS,
    QUICK_SWING, STANDARD_SPEED_MPS,
};
use crate::format::fixed;
use crate::kinematics::geometry::GeometryKind;
use crate::validate::theory::understeer_gradient;
use crate::validate::vehicles::{CAR_CF, CAR_CR};
use crate::Result;

/// One anchor-speed run's figures (keys.csv).
#[derive(Debug, Clone, Serialize)]
pub struct RunAnchor {
    /// Ideal dead reckoning's final error (m).
    pub ideal_final_error_m: f64,
    /// The percentage model's with the steady-turn k (m).
    pub percentage_steady_k_final_error_m: f64,
    /// The percentage model's with its own k (m).
    pub percentage_own_k_final_error_m: f64,
    /// The RMS errors.
    pub rms: Rms,
    /// Manoeuvre-specific figures.
    pub figures: BTreeMap<String, f64>,
}

/// The reference car's swing at the anchor speed and rate.
#[derive(Debug, Clone, Serialize)]
pub struct SwingAnchor {
    /// α·sgn γ̇ (deg).
    pub alpha_deg: f64,
    /// β·sgn γ̇ (deg).
    pub beta_deg: f64,
    /// atan(l₁ γ̇/V) (deg).
    pub expected_deg: f64,
}

/// A relaxation-length run.
#[derive(Debug, Clone, Serialize)]
pub struct LagAnchor {
    /// σ (m).
    pub sigma_m: f64,
    /// α's lag (deg).
    pub alpha_lag_deg: f64,
    /// β's lag (deg).
    pub beta_lag_deg: f64,
    /// |α|/|γ| of the first harmonic.
    pub k_alpha_dynamic: f64,
    /// Final error of the percentage model with the steady-turn k (m).
    pub percentage_steady_k_final_error_m: f64,
    /// Its ratio to ideal's.
    pub steady_k_over_ideal: f64,
}

/// kinematic_replay.md's transient_ackermann explained.
#[derive(Debug, Clone, Serialize)]
pub struct ExplainFindings {
    /// Ideal's final error (m).
    pub ideal_final_error_m: f64,
    /// With k fitted on t ≥ 16 s (m).
    pub committed_final_error_m: f64,
    /// That kα.
    pub committed_k_alpha: f64,
    /// That kβ.
    pub committed_k_beta: f64,
    /// With the 5 m/s steady-turn k (m).
    pub steady5_final_error_m: f64,
    /// That kα.
    pub steady5_k_alpha: f64,
    /// That kβ.
    pub steady5_k_beta: f64,
    /// With k fitted over the whole run (m).
    pub whole_run_final_error_m: f64,
    /// That kα.
    pub whole_run_k_alpha: f64,
    /// That kβ.
    pub whole_run_k_beta: f64,
    /// kα of a steady 2° turn at 9 m/s.
    pub steady9_k_alpha: f64,
    /// kβ of it.
    pub steady9_k_beta: f64,
    /// Committed kα over the 5 m/s kα.
    pub k_ratio: f64,
    /// The bicycle model's ratio.
    pub bicycle_ratio: f64,
    /// Share of the distance at 5 m/s.
    pub share_at_5: f64,
    /// Share of Σγ² at V ≥ 8 m/s.
    pub fit_weight_fast: f64,
    /// Ideal over the 5 m/s-k error.
    pub ideal_over_steady5: f64,
}

impl ExplainFindings {
    fn of(ex: &Explanation) -> Self {
        Self {
            ideal_final_error_m: ex.ideal_m,
            committed_final_error_m: ex.committed.0,
            committed_k_alpha: ex.committed.1 .0,
            committed_k_beta: ex.committed.1 .1,
            steady5_final_error_m: ex.steady_5.0,
            steady5_k_alpha: ex.steady_5.1 .0,
            steady5_k_beta: ex.steady_5.1 .1,
            whole_run_final_error_m: ex.whole_run.0,
            whole_run_k_alpha: ex.whole_run.1 .0,
            whole_run_k_beta: ex.whole_run.1 .1,
            steady9_k_alpha: ex.steady_9.0,
            steady9_k_beta: ex.steady_9.1,
            k_ratio: ex.committed.1 .0 / ex.steady_5.1 .0,
            bicycle_ratio: ex.bicycle_ratio,
            share_at_5: ex.share_at_5,
            fit_weight_fast: ex.fit_weight_fast,
            ideal_over_steady5: ex.ideal_m / ex.steady_5.0,
        }
    }
}

/// The figures both report sizes compute from the same runs.
#[derive(Debug, Clone, Serialize)]
pub struct Anchors {
    /// The manoeuvres at the anchor speed, by [`TransientRun::key`].
    pub runs: BTreeMap<String, RunAnchor>,
    /// The reference car's swing at the anchor speed and rate.
    pub swing_car: SwingAnchor,
    /// The relaxation-length runs, by σ ("sigma_0_3").
    pub relaxation: BTreeMap<String, LagAnchor>,
    /// The transient_ackermann explanation.
    pub explain: ExplainFindings,
}

/// A smallest–largest pair.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Span {
    /// Smallest.
    pub lo: f64,
    /// Largest.
    pub hi: f64,
}

impl Span {
    fn of(xs: impl IntoIterator<Item = f64>) -> Self {
        let (lo, hi) = xs
            .into_iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        Self { lo, hi }
    }
}

/// How the percentage model does against ideal over a set of runs.
#[derive(Debug, Clone, Serialize)]
pub struct Scores {
    /// Runs.
    pub runs: usize,
    /// Final error with the steady-turn k over ideal's.
    pub steady_final: Span,
    /// Runs where that is above 1.
    pub steady_final_worse: usize,
    /// RMS error with the steady-turn k over ideal's.
    pub steady_rms: Span,
    /// Runs where that is above 1.
    pub steady_rms_worse: usize,
    /// Final error with the run's own k over ideal's.
    pub own_final: Span,
    /// Runs where that is above 1.
    pub own_final_worse: usize,
    /// RMS error with the run's own k over ideal's.
    pub own_rms: Span,
    /// Runs where that is above 1.
    pub own_rms_worse: usize,
    /// Largest replay final error (m).
    pub replay_max_m: f64,
}

impl Scores {
    fn of(rs: &[&TransientRun]) -> Self {
        let ratio =
            |f: &dyn Fn(&TransientRun) -> f64| -> Vec<f64> { rs.iter().map(|r| f(r)).collect() };
        let steady_final = ratio(&|r| r.steady_k_final_error_m / r.in_sample.ideal_final_error_m);
        let steady_rms = ratio(&|r| r.rms.steady_k_m / r.rms.ideal_m);
        let own_final = ratio(&|r| pct(&r.in_sample) / r.in_sample.ideal_final_error_m);
        let own_rms = ratio(&|r| r.rms.own_k_m / r.rms.ideal_m);
        let worse = |v: &[f64]| v.iter().filter(|&&x| x > 1.0).count();
        Self {
            runs: rs.len(),
            steady_final: Span::of(steady_final.iter().copied()),
            steady_final_worse: worse(&steady_final),
            steady_rms: Span::of(steady_rms.iter().copied()),
            steady_rms_worse: worse(&steady_rms),
            own_final: Span::of(own_final.iter().copied()),
            own_final_worse: worse(&own_final),
            own_rms: Span::of(own_rms.iter().copied()),
            own_rms_worse: worse(&own_rms),
            replay_max_m: rs
                .iter()
                .map(|r| r.in_sample.replay_final_error_m)
                .fold(0.0, f64::max),
        }
    }
}

/// The step steers.
#[derive(Debug, Clone, Serialize)]
pub struct StepFindings {
    /// Steady yaw rate over the bicycle model's, minus 1.
    pub yaw_rate_error: Span,
    /// The understeer gradient K (rad/(m/s²)).
    pub understeer_gradient: f64,
    /// The run of the largest departure: "AS at 5 m/s, γ = 24.4°".
    pub worst: String,
    /// Largest β/γ after the ramp over the steady kβ.
    pub k_beta_peak: Span,
    /// Largest α/γ after the ramp over the steady kα.
    pub k_alpha_peak: Span,
}

/// The sine steers.
#[derive(Debug, Clone, Serialize)]
pub struct SineFindings {
    /// α's lag behind γ (deg).
    pub alpha_lag_deg: Span,
    /// β's lag (deg).
    pub beta_lag_deg: Span,
    /// Vehicle–speed pairs whose α lags more at 1 Hz than at 0.5 Hz.
    pub lag_grows: usize,
    /// Pairs.
    pub pairs: usize,
    /// |α|/|γ| over the steady kα.
    pub k_alpha_dynamic: Span,
    /// |β|/|γ| over the steady kβ.
    pub k_beta_dynamic: Span,
    /// AS at the anchor speed, 1 Hz: |α|/|γ|.
    pub example_gain: f64,
    /// Its α lag (deg).
    pub example_lag_deg: f64,
    /// gain · cos(lag).
    pub example_in_phase: f64,
    /// The kα fitted on that run.
    pub example_fitted: f64,
    /// Sine runs where the own-k final error exceeds the steady-turn k's.
    pub own_worse_than_steady: usize,
    /// Sine runs.
    pub runs: usize,
    /// Sine runs where the own-k final error exceeds ideal's.
    pub own_worse_than_ideal: usize,
}

/// The lane changes.
#[derive(Debug, Clone, Serialize)]
pub struct LaneFindings {
    /// Steady-turn k final error over ideal's.
    pub steady_final: Span,
    /// Steady-turn k RMS error over ideal's.
    pub steady_rms: Span,
    /// Largest |a_y| (m/s²).
    pub lat_accel_max_mps2: f64,
    /// Runs that hit a cone line: "AS at 15 m/s by 0.062 m, …", or "none".
    pub cone_hits: String,
    /// Runs that hit one.
    pub cone_hit_count: usize,
    /// Runs.
    pub runs: usize,
}

/// The swings.
#[derive(Debug, Clone, Serialize)]
pub struct SwingFindings {
    /// Swing rates of the reference car (deg/s).
    pub rates_degps: Span,
    /// Speeds (m/s).
    pub speeds_mps: Span,
    /// The reference car's largest |α|, |β| (deg).
    pub slip_deg: Span,
    /// The loader's largest |α|, |β| (deg).
    pub loader_slip_max_deg: f64,
    /// atan(l₁|γ̇|/V) (deg).
    pub expected_deg: Span,
}

/// The runs at the standards' 80 km/h.
#[derive(Debug, Clone, Serialize)]
pub struct StandardSpeed {
    /// The speed (m/s).
    pub speed_mps: f64,
    /// The percentage model against ideal there.
    pub scores: Scores,
    /// Steady yaw rate over the bicycle model's, minus 1.
    pub yaw_rate_error: Span,
    /// Steering amplitude of AS's step (deg).
    pub as_amplitude_deg: f64,
    /// Largest |a_y| of the lane changes (m/s²).
    pub lane_lat_accel_max_mps2: f64,
    /// Lane changes that hit a cone line, of 3.
    pub cone_hit_count: usize,
    /// α's lag at 1 Hz (deg).
    pub alpha_lag_1hz_deg: Span,
}

/// What the report finds.
#[derive(Debug, Clone, Serialize)]
pub struct Findings {
    /// keys.csv's anchors.
    pub anchors: Anchors,
    /// The reduced speeds (m/s).
    pub speeds: Span,
    /// Every manoeuvre run.
    pub all: Scores,
    /// The runs at reduced speed.
    pub reduced: Scores,
    /// The step steers at reduced speed.
    pub step: StepFindings,
    /// The sine steers (all speeds).
    pub sine: SineFindings,
    /// The relaxation study's extremes.
    pub relaxation_lo_m: f64,
    /// See `relaxation_lo_m`.
    pub relaxation_hi_m: f64,
    /// The lane changes at reduced speed.
    pub lane: LaneFindings,
    /// The swings.
    pub swing: SwingFindings,
    /// At 80 km/h.
    pub standard: StandardSpeed,
    /// Tables.
    #[serde(skip)]
    pub tables: Tables,
}

/// The report's tables, as markdown.
#[derive(Debug, Clone, Default)]
pub struct Tables {
    /// Every manoeuvre's errors.
    pub manoeuvres: String,
    /// Step figures.
    pub step: String,
    /// Sine figures.
    pub sine: String,
    /// Relaxation study.
    pub relaxation: String,
    /// Lane change figures.
    pub lane: String,
    /// Swings.
    pub swing: String,
    /// transient_ackermann.
    pub explain: String,
}

pub(super) fn anchors(
    runs: &[TransientRun],
    sw: &[Swing],
    ex: &Explanation,
    lag: &[TransientRun],
) -> Result<Anchors> {
    let swing = sw
        .iter()
        .find(|s| {
            s.vehicle == "reference car"
                && (s.speed_mps - QUICK_SWING.0).abs() < 0.05
                && s.rate_degps == QUICK_SWING.1
        })
        .ok_or_else(|| crate::Error::BadInput("transients: no anchor swing".into()))?;
    Ok(Anchors {
        runs: runs
            .iter()
            .filter(|r| r.speed_mps == QUICK_SPEED_MPS)
            .map(|r| {
                (
                    r.key(),
                    RunAnchor {
                        ideal_final_error_m: r.in_sample.ideal_final_error_m,
                        percentage_steady_k_final_error_m: r.steady_k_final_error_m,
                        percentage_own_k_final_error_m: pct(&r.in_sample),
                        rms: r.rms,
                        figures: r.figures.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
                    },
                )
            })
            .collect(),
        swing_car: SwingAnchor {
            alpha_deg: swing.alpha_deg,
            beta_deg: swing.beta_deg,
            expected_deg: swing.expected_deg,
        },
        relaxation: lag
            .iter()
            .map(|r| {
                (
                    format!("sigma_{}", r.relaxation_m).replace('.', "_"),
                    LagAnchor {
                        sigma_m: r.relaxation_m,
                        alpha_lag_deg: r.figure("alpha_lag_deg"),
                        beta_lag_deg: r.figure("beta_lag_deg"),
                        k_alpha_dynamic: r.figure("k_alpha_dynamic"),
                        percentage_steady_k_final_error_m: r.steady_k_final_error_m,
                        steady_k_over_ideal: r.steady_k_final_error_m
                            / r.in_sample.ideal_final_error_m,
                    },
                )
            })
            .collect(),
        explain: ExplainFindings::of(ex),
    })
}

/// The report's findings from its runs, with the tables already rendered.
pub(super) fn findings(
    anchors: Anchors,
    runs: &[TransientRun],
    sw: &[Swing],
    lag: &[TransientRun],
    tables: Tables,
) -> Result<Findings> {
    let reduced: Vec<&TransientRun> = runs
        .iter()
        .filter(|r| r.speed_mps < STANDARD_SPEED_MPS)
        .collect();
    let standard: Vec<&TransientRun> = runs
        .iter()
        .filter(|r| r.speed_mps == STANDARD_SPEED_MPS)
        .collect();
    let all: Vec<&TransientRun> = runs.iter().collect();
    let step = step_findings(&reduced);
    let sine = sine_findings(&all)?;
    let lane = lane_findings(&reduced);
    let swing = swing_findings(sw);
    let standard_f = standard_findings(&standard);
    let speeds = Span::of(reduced.iter().map(|r| r.speed_mps));
    Ok(Findings {
        anchors,
        speeds,
        all: Scores::of(&all),
        reduced: Scores::of(&reduced),
        step,
        sine,
        relaxation_lo_m: lag.get(1).map_or(f64::NAN, |r| r.relaxation_m),
        relaxation_hi_m: lag.last().map_or(f64::NAN, |r| r.relaxation_m),
        lane,
        swing,
        standard: standard_f,
        tables,
    })
}

/// The step steers among `reduced` (the runs below the standards' speed).
fn step_findings(reduced: &[&TransientRun]) -> StepFindings {
    let steps: Vec<&TransientRun> = reduced
        .iter()
        .copied()
        .filter(|r| r.manoeuvre == "step")
        .collect();
    let worst = steps
        .iter()
        .max_by(|a, b| yaw_rate_error(a).abs().total_cmp(&yaw_rate_error(b).abs()))
        .map_or(String::new(), |r| {
            format!(
                "{} at {} m/s, γ = {}°",
                r.kind.abbreviation(),
                fixed(r.speed_mps, 0),
                fixed(r.amplitude_deg, 1)
            )
        });
    StepFindings {
        yaw_rate_error: Span::of(steps.iter().map(|r| yaw_rate_error(r))),
        understeer_gradient: understeer_gradient(1500.0, 2.6, 1.43, 2.0 * CAR_CF, 2.0 * CAR_CR),
        worst,
        k_beta_peak: Span::of(steps.iter().map(|r| r.figure("k_beta_max") / r.k_steady.1)),
        k_alpha_peak: Span::of(steps.iter().map(|r| r.figure("k_alpha_max") / r.k_steady.0)),
    }
}

/// The sine steers among `all` runs; fails without the anchor sine.
fn sine_findings(all: &[&TransientRun]) -> Result<SineFindings> {
    let sines: Vec<&TransientRun> = all
        .iter()
        .copied()
        .filter(|r| r.manoeuvre.starts_with("sine"))
        .collect();
    let pairs: Vec<(&TransientRun, &TransientRun)> = sines
        .iter()
        .filter(|r| r.manoeuvre == "sine 0.5 Hz")
        .filter_map(|r| {
            sines
                .iter()
                .find(|q| {
                    q.kind == r.kind && q.speed_mps == r.speed_mps && q.manoeuvre == "sine 1 Hz"
                })
                .map(|q| (*r, *q))
        })
        .collect();
    let example = sines
        .iter()
        .find(|r| {
            r.kind == GeometryKind::Ackermann
                && r.speed_mps == QUICK_SPEED_MPS
                && r.manoeuvre == "sine 1 Hz"
        })
        .ok_or_else(|| crate::Error::BadInput("transients: no anchor sine".into()))?;
    let (g, lag_deg) = (
        example.figure("k_alpha_dynamic"),
        example.figure("alpha_lag_deg"),
    );
    Ok(SineFindings {
        alpha_lag_deg: Span::of(sines.iter().map(|r| r.figure("alpha_lag_deg"))),
        beta_lag_deg: Span::of(sines.iter().map(|r| r.figure("beta_lag_deg"))),
        lag_grows: pairs
            .iter()
            .filter(|(slow, fast)| fast.figure("alpha_lag_deg") > slow.figure("alpha_lag_deg"))
            .count(),
        pairs: pairs.len(),
        k_alpha_dynamic: Span::of(
            sines
                .iter()
                .map(|r| r.figure("k_alpha_dynamic") / r.k_steady.0),
        ),
        k_beta_dynamic: Span::of(
            sines
                .iter()
                .map(|r| r.figure("k_beta_dynamic") / r.k_steady.1),
        ),
        example_gain: g,
        example_lag_deg: lag_deg,
        example_in_phase: g * lag_deg.to_radians().cos(),
        example_fitted: example.in_sample.k_alpha.unwrap_or(f64::NAN),
        own_worse_than_steady: sines
            .iter()
            .filter(|r| pct(&r.in_sample) > r.steady_k_final_error_m)
            .count(),
        runs: sines.len(),
        own_worse_than_ideal: sines
            .iter()
            .filter(|r| pct(&r.in_sample) > r.in_sample.ideal_final_error_m)
            .count(),
    })
}

/// The lane changes of `rs` that hit a cone line: "AS at 15 m/s by 0.062 m".
fn cone_hits(rs: &[&TransientRun]) -> Vec<String> {
    rs.iter()
        .filter(|r| r.figure("cone_clearance_min_m") < 0.0)
        .map(|r| {
            format!(
                "{} at {} m/s by {} m",
                r.kind.abbreviation(),
                speed_cell(r.speed_mps),
                fixed(-r.figure("cone_clearance_min_m"), 3)
            )
        })
        .collect()
}

/// The lane changes among `reduced`.
fn lane_findings(reduced: &[&TransientRun]) -> LaneFindings {
    let lanes: Vec<&TransientRun> = reduced
        .iter()
        .copied()
        .filter(|r| r.manoeuvre == "lane change")
        .collect();
    let lane_hits = cone_hits(&lanes);
    LaneFindings {
        steady_final: Span::of(
            lanes
                .iter()
                .map(|r| r.steady_k_final_error_m / r.in_sample.ideal_final_error_m),
        ),
        steady_rms: Span::of(lanes.iter().map(|r| r.rms.steady_k_m / r.rms.ideal_m)),
        lat_accel_max_mps2: lanes
            .iter()
            .map(|r| r.figure("lat_accel_max_mps2"))
            .fold(0.0, f64::max),
        cone_hit_count: lane_hits.len(),
        cone_hits: if lane_hits.is_empty() {
            "none".into()
        } else {
            lane_hits.join(", ")
        },
        runs: lanes.len(),
    }
}

/// The swings, the reference car's apart from the loader's.
fn swing_findings(sw: &[Swing]) -> SwingFindings {
    let car_sw: Vec<&Swing> = sw.iter().filter(|s| s.vehicle == "reference car").collect();
    let slip = |s: &&Swing| s.alpha_deg.abs().max(s.beta_deg.abs());
    SwingFindings {
        rates_degps: Span::of(car_sw.iter().map(|s| s.rate_degps)),
        speeds_mps: Span::of(car_sw.iter().map(|s| s.speed_mps)),
        slip_deg: Span::of(car_sw.iter().map(slip)),
        loader_slip_max_deg: sw
            .iter()
            .filter(|s| s.vehicle != "reference car")
            .map(|s| slip(&s))
            .fold(0.0, f64::max),
        expected_deg: Span::of(car_sw.iter().map(|s| s.expected_deg)),
    }
}

/// The runs at the standards' 80 km/h.
fn standard_findings(standard: &[&TransientRun]) -> StandardSpeed {
    let std_steps: Vec<&&TransientRun> =
        standard.iter().filter(|r| r.manoeuvre == "step").collect();
    let std_lanes: Vec<&TransientRun> = standard
        .iter()
        .copied()
        .filter(|r| r.manoeuvre == "lane change")
        .collect();
    StandardSpeed {
        speed_mps: STANDARD_SPEED_MPS,
        scores: Scores::of(standard),
        yaw_rate_error: Span::of(std_steps.iter().map(|r| yaw_rate_error(r))),
        as_amplitude_deg: std_steps
            .iter()
            .find(|r| r.kind == GeometryKind::Ackermann)
            .map_or(f64::NAN, |r| r.amplitude_deg),
        lane_lat_accel_max_mps2: std_lanes
            .iter()
            .map(|r| r.figure("lat_accel_max_mps2"))
            .fold(0.0, f64::max),
        cone_hit_count: cone_hits(&std_lanes).len(),
        alpha_lag_1hz_deg: Span::of(
            standard
                .iter()
                .filter(|r| r.manoeuvre == "sine 1 Hz")
                .map(|r| r.figure("alpha_lag_deg")),
        ),
    }
}
