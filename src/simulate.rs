//! Runs a checked scenario through the physics and keeps its trace.

use crate::physics::driver::interpolate;
use crate::physics::driver::{SpeedSpec, SteeringCommand};
use crate::physics::vehicle::InitialState;
use crate::physics::world::{Batch, Diverged, Sample, Simulation, StepSettings, VehicleSetup};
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
    Simulation::new(vehicle_setup(s), settings(s))
}

/// The vehicle of a scenario, ready to be put into a world.
pub fn vehicle_setup(s: &Scenario) -> VehicleSetup {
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
    VehicleSetup {
        spec: s.vehicle.clone(),
        terrain: s.build_terrain(),
        steering,
        speed: s.driver.speed.clone(),
        init,
    }
}

/// The step settings of a scenario: runs that share them can share a world.
pub fn settings(s: &Scenario) -> StepSettings {
    StepSettings {
        dt_s: s.dt_s,
        substeps: s.substeps,
    }
}

/// Runs scenarios that share their step settings in one rapier world
/// ([`Batch`]); each result equals what [`simulate`] gives for it alone.
///
/// Panics if the scenarios' step settings differ (group them with [`settings`]).
pub fn simulate_batch(scenarios: &[&Scenario]) -> Vec<Result<Trace, Box<PartialRun>>> {
    let Some(first) = scenarios.first() else {
        return Vec::new();
    };
    let common = settings(first);
    assert!(
        scenarios.iter().all(|s| settings(s) == common),
        "a batch shares one step setting"
    );
    let mut batch = Batch::new(common);
    let mut runs: Vec<(u64, u64, Vec<Sample>, Option<Diverged>)> =
        Vec::with_capacity(scenarios.len());
    for s in scenarios {
        batch.add(vehicle_setup(s));
        runs.push((
            s.steps(),
            s.output_stride() as u64,
            Vec::with_capacity((s.steps() / s.output_stride() as u64 + 2) as usize),
            None,
        ));
    }
    let plan: Vec<(u64, u64)> = runs.iter().map(|r| (r.0, r.1)).collect();
    let mut i = 0u64;
    while batch.active() > 0 {
        let record = |slot: usize| i.is_multiple_of(plan[slot].1) || i == plan[slot].0;
        for (slot, r) in batch.step(record).into_iter().enumerate() {
            let (steps, _, samples, error) = &mut runs[slot];
            match r {
                Some(Ok(sample)) => {
                    samples.extend(sample);
                    if i == *steps {
                        batch.remove(slot);
                    }
                }
                Some(Err(e)) => *error = Some(e),
                None => {}
            }
        }
        i += 1;
    }
    runs.into_iter()
        .zip(scenarios)
        .map(|((_, _, samples, error), s)| {
            let trace = Trace {
                samples,
                patch_names: s.terrain.patches.iter().map(|p| p.name.clone()).collect(),
            };
            match error {
                None => Ok(trace),
                Some(error) => Err(Box::new(PartialRun { error, trace })),
            }
        })
        .collect()
}

/// Runs `s` to its end, handing each output sample to `each` as it is
/// made, so that a run of any length needs constant memory.
pub fn simulate_each(s: &Scenario, mut each: impl FnMut(Sample)) -> Result<(), Diverged> {
    let mut sim = build(s);
    let stride = s.output_stride() as u64;
    let steps = s.steps();
    for i in 0..=steps {
        // The step at i = steps is taken only to read the final state.
        if let Some(sample) = sim.step_recording(i.is_multiple_of(stride) || i == steps)? {
            each(sample);
        }
    }
    Ok(())
}

/// Names of a scenario's patches, for the `patch` index of a wheel sample.
pub fn patch_names(s: &Scenario) -> Vec<String> {
    s.terrain.patches.iter().map(|p| p.name.clone()).collect()
}

/// Runs `s` to its end and keeps its trace. On divergence returns the
/// samples so far.
pub fn simulate(s: &Scenario) -> Result<Trace, Box<PartialRun>> {
    let mut samples = Vec::with_capacity((s.steps() / s.output_stride() as u64 + 2) as usize);
    let result = simulate_each(s, |x| samples.push(x));
    let trace = Trace {
        samples,
        patch_names: patch_names(s),
    };
    match result {
        Ok(()) => Ok(trace),
        Err(error) => Err(Box::new(PartialRun { error, trace })),
    }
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
    analyse_trace(s, simulate(s).map_err(RunFailure::Diverged)?)
}

/// Analyses the trace of a run of `s`.
pub fn analyse_trace(s: &Scenario, trace: Trace) -> Result<Outcome, RunFailure> {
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
