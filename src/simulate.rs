//! Runs a checked scenario through the physics and keeps its trace.

use crate::physics::driver::interpolate;
use crate::physics::driver::{SpeedSpec, SteeringCommand};
use crate::physics::vehicle::InitialState;
use crate::physics::world::{Diverged, Sample, Simulation, StepSettings};
use crate::scenario::Scenario;

/// The samples of a run, one per output interval, the first at t = 0 and the
/// last at the end of the run.
#[derive(Debug, Clone)]
pub struct Trace {
    /// Samples in time order.
    pub samples: Vec<Sample>,
    /// Names of the terrain patches, for the `patch` index of a wheel sample.
    pub patch_names: Vec<String>,
}

/// A run that diverged, with what was computed before it did.
#[derive(Debug, Clone)]
pub struct PartialRun {
    /// Why it stopped.
    pub error: Diverged,
    /// Samples up to the fault.
    pub trace: Trace,
}

/// Builds the simulation of a scenario.
pub fn build(s: &Scenario) -> Simulation {
    let geometry = s.vehicle.geometry;
    let lock = s.vehicle.max_steering_deg.to_radians();
    let mut steering =
        SteeringCommand::new(&s.driver.steering, &geometry).expect("steering checked");
    let heading = s.start.heading_deg.to_radians();
    let gamma0 = match s.start.gamma_deg {
        Some(g) => g.to_radians(),
        None => match steering {
            SteeringCommand::Pursuit(_) => 0.0,
            _ => steering.gamma_rad(&geometry, 0.0, s.start.x_m, s.start.y_m, heading, lock),
        },
    };
    let target0 = match &s.driver.speed {
        SpeedSpec::Constant(v) => *v,
        SpeedSpec::Profile(p) => interpolate(p, 0.0),
    };
    let init = InitialState {
        x_m: s.start.x_m,
        y_m: s.start.y_m,
        theta_rad: heading,
        gamma_rad: gamma0,
        speed_mps: s.start.speed_mps.unwrap_or(target0),
    };
    Simulation::new(
        s.vehicle.clone(),
        s.build_terrain(),
        steering,
        s.driver.speed.clone(),
        init,
        StepSettings {
            dt_s: s.dt_s,
            substeps: s.substeps,
        },
    )
}

/// Runs `s` to its end. On divergence returns the samples so far.
pub fn simulate(s: &Scenario) -> Result<Trace, Box<PartialRun>> {
    let mut sim = build(s);
    let stride = s.output_stride() as u64;
    let steps = s.steps();
    let mut samples = Vec::with_capacity((steps / stride + 2) as usize);
    let patch_names = s
        .terrain
        .patches
        .iter()
        .map(|p| p.name.clone())
        .collect::<Vec<_>>();
    for i in 0..=steps {
        // The step at i = steps is taken only to read the final state.
        match sim.step() {
            Ok(sample) => {
                if i % stride == 0 || i == steps {
                    samples.push(sample);
                }
            }
            Err(error) => {
                return Err(Box::new(PartialRun {
                    error,
                    trace: Trace {
                        samples,
                        patch_names,
                    },
                }))
            }
        }
    }
    Ok(Trace {
        samples,
        patch_names,
    })
}

/// A run that could not be completed.
#[derive(Debug)]
pub enum RunFailure {
    /// The physics diverged; the samples before the fault are kept.
    Diverged(Box<PartialRun>),
    /// The analysis met a singular point of the paper's model.
    Analysis(String),
}

impl std::fmt::Display for RunFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Diverged(p) => write!(f, "{}", p.error),
            Self::Analysis(m) => write!(f, "{m}"),
        }
    }
}

/// A simulated and analysed run.
pub struct Outcome {
    /// The trace.
    pub trace: Trace,
    /// Its analysis.
    pub analysis: crate::analysis::Analysis,
    /// Its summary row.
    pub summary: crate::report::summary::Summary,
}

/// Simulates `s` and analyses the trace: the whole of a run but its files.
pub fn run_and_analyse(s: &Scenario) -> Result<Outcome, RunFailure> {
    let trace = simulate(s).map_err(RunFailure::Diverged)?;
    let analysis = crate::analysis::analyse(
        &s.vehicle.geometry,
        &trace.samples,
        s.steady_after_s(),
        s.analysis.k_alpha,
        s.analysis.k_beta,
    )
    .map_err(|(i, e)| RunFailure::Analysis(format!("analysis failed at sample {i}: {e}")))?;
    let duration = trace.samples.last().map_or(0.0, |x| x.t_s);
    let summary = crate::report::summary::Summary::new(s, &analysis, duration);
    Ok(Outcome {
        trace,
        analysis,
        summary,
    })
}
