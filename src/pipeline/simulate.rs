//! Runs a checked scenario through the physics and keeps its trace: alone
//! in its own rapier world, streamed sample by sample, or in a batch of
//! vehicles that share one world.

use crate::physics::driver::interpolate;
use crate::physics::driver::{SpeedController, SpeedSpec, SteeringCommand, SteeringSystem};
use crate::physics::vehicle::InitialState;
use crate::physics::world::{Batch, Diverged, Simulation, StepSettings, VehicleSetup};
use crate::scenario::Scenario;
use crate::trace::{Sample, Trace};

/// A run that diverged, with what was computed before it did.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{error}")]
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
    let vehicle = s.vehicle();
    let geometry = vehicle.geometry;
    let lock = vehicle.max_steering_rad;
    let start = s.start();
    let mut steering = SteeringCommand::new(&s.driver().steering, &geometry)
        .expect("checked: the radius is reachable");
    let heading = start.heading_rad;
    // A profiled command through a steering system with delay or lag has
    // a history before t = 0: the system is run over it (from t = −(τ_d +
    // 5τ), where the lag has forgotten its start), so that a run restarted
    // mid-log starts with the road wheels where the command put them.
    let mut steering_system =
        SteeringSystem::new(vehicle.steering_delay_s, vehicle.steering_lag_s, 0.0);
    let warmed = match &steering {
        SteeringCommand::Profile(p)
            if vehicle.steering_delay_s > 0.0 || vehicle.steering_lag_s > 0.0 =>
        {
            let dt = s.dt_s();
            let span = vehicle.steering_delay_s + 5.0 * vehicle.steering_lag_s;
            let steps = (span / dt).ceil() as i64;
            let at = |t: f64| interpolate(p, t).clamp(-lock, lock);
            steering_system = SteeringSystem::new(
                vehicle.steering_delay_s,
                vehicle.steering_lag_s,
                at(-(steps as f64) * dt),
            );
            let mut g = 0.0;
            for i in (1..=steps).rev() {
                let t = -(i as f64) * dt;
                g = steering_system.output(t, at(t), dt);
            }
            Some(g)
        }
        _ => None,
    };
    let gamma0 = match (start.gamma_rad, warmed) {
        (Some(g), _) | (None, Some(g)) => g,
        (None, None) => match steering {
            SteeringCommand::Pursuit(_) => 0.0,
            _ => steering.gamma_rad(&geometry, 0.0, start.x_m, start.y_m, heading, lock),
        },
    };
    if warmed.is_none() {
        steering_system =
            SteeringSystem::new(vehicle.steering_delay_s, vehicle.steering_lag_s, gamma0);
    }
    let target0 = match &s.driver().speed {
        SpeedSpec::Constant(v) => *v,
        SpeedSpec::Profile(p) => interpolate(p, 0.0),
        SpeedSpec::Throttle(_) => 0.0,
    };
    let init = InitialState {
        x_m: start.x_m,
        y_m: start.y_m,
        theta_rad: heading,
        gamma_rad: gamma0,
        speed_mps: start
            .body_velocity
            .map(|(u, v, _)| u.hypot(v).copysign(u))
            .or(start.speed_mps)
            .unwrap_or(target0),
        body_velocity: start.body_velocity,
    };
    VehicleSetup {
        spec: vehicle.clone(),
        terrain: s.build_terrain(),
        steering,
        steering_system,
        speed: s.driver().speed.clone(),
        controller: SpeedController::with_bandwidth(s.driver().speed_bandwidth_radps),
        init,
        guard: s.guard(),
    }
}

/// The step settings of a scenario: runs that share them can share a world.
pub fn settings(s: &Scenario) -> StepSettings {
    StepSettings {
        dt_s: s.dt_s(),
        substeps: s.substeps(),
    }
}

/// Most vehicles in one rapier world: past ~32 the per-vehicle cost no
/// longer falls (measured with rapier 0.36: 0.97 µs per car and step at
/// 8 cars, 0.67 µs at 32).
pub const MAX_BATCH: usize = 32;

/// Groups runs into batches for [`simulate_batch`]: runs of equal step
/// settings (`None`: a run not to simulate, left out), in order of first
/// appearance, at most [`MAX_BATCH`] to a batch and small enough that each
/// of `threads` threads gets one. Indices into `settings`.
pub fn plan_batches(settings: &[Option<StepSettings>], threads: usize) -> Vec<Vec<usize>> {
    let mut groups: Vec<(StepSettings, Vec<usize>)> = Vec::new();
    for (i, s) in settings.iter().enumerate() {
        let Some(s) = s else { continue };
        match groups.iter_mut().find(|g| g.0 == *s) {
            Some(g) => g.1.push(i),
            None => groups.push((*s, vec![i])),
        }
    }
    let valid: usize = groups.iter().map(|g| g.1.len()).sum();
    let size = valid.div_ceil(threads.max(1)).clamp(1, MAX_BATCH);
    groups
        .iter()
        .flat_map(|g| g.1.chunks(size).map(<[usize]>::to_vec))
        .collect()
}

/// Runs scenarios that share their step settings in one rapier world
/// ([`Batch`]); each result equals what [`simulate`] gives for it alone.
///
/// # Panics
///
/// If the scenarios' step settings differ (group them with [`settings`]
/// or [`plan_batches`]).
pub fn simulate_batch(scenarios: &[&Scenario]) -> Vec<Result<Trace, Box<PartialRun>>> {
    let mut samples: Vec<Vec<Sample>> = scenarios
        .iter()
        .map(|s| Vec::with_capacity(reserve(s)))
        .collect();
    let ends = simulate_batch_each(scenarios, |slot, sample| samples[slot].push(sample));
    ends.into_iter()
        .zip(samples)
        .zip(scenarios)
        .map(|((end, samples), s)| {
            let trace = Trace {
                samples,
                patch_names: patch_names(s),
            };
            match end {
                Ok(()) => Ok(trace),
                Err(error) => Err(Box::new(PartialRun { error, trace })),
            }
        })
        .collect()
}

/// As [`simulate_batch`], handing each output sample to `each` with the
/// index of its scenario as it is made (in time order for each scenario),
/// so that a batch needs no memory for its traces; returns how each run
/// ended.
///
/// # Panics
///
/// If the scenarios' step settings differ, as [`simulate_batch`].
pub fn simulate_batch_each(
    scenarios: &[&Scenario],
    each: impl FnMut(usize, Sample),
) -> Vec<Result<(), Diverged>> {
    let Some(first) = scenarios.first() else {
        return Vec::new();
    };
    let common = settings(first);
    assert!(
        scenarios.iter().all(|s| settings(s) == common),
        "a batch shares one step setting"
    );
    let mut batch = Batch::new(common);
    for s in scenarios {
        batch.add(vehicle_setup(s));
    }
    let mut last_step: Vec<u64> = scenarios.iter().map(|s| s.steps()).collect();
    let strides: Vec<u64> = scenarios.iter().map(|s| s.output_stride()).collect();
    let mut driver = EachSample {
        each,
        ends: vec![Ok(()); scenarios.len()],
    };
    drive_batch(&mut batch, &mut last_step, &strides, &mut driver);
    driver.ends
}

/// [`simulate_batch_each`]'s side of [`drive_batch`]: the samples to
/// `each`, and how each run ended.
struct EachSample<F> {
    each: F,
    ends: Vec<Result<(), Diverged>>,
}

impl<F: FnMut(usize, Sample)> BatchDriver for EachSample<F> {
    fn sample(&mut self, slot: usize, sample: Sample) {
        (self.each)(slot, sample);
    }

    fn diverged(&mut self, slot: usize, error: Diverged) {
        self.ends[slot] = Err(error);
    }

    fn ended(&mut self, _slot: usize) {}
}

/// The caller's side of a batch run ([`drive_batch`]).
pub(crate) trait BatchDriver {
    /// Before each step: a driver whose inputs stream in feeds the slots
    /// here, and may move a slot's last step (`last_step[slot]`) once it
    /// knows where its input ends.
    fn before_step(&mut self, _batch: &mut Batch, _last_step: &mut [u64]) {}
    /// A recorded sample of `slot`.
    fn sample(&mut self, slot: usize, sample: Sample);
    /// `slot` diverged; the batch has removed it.
    fn diverged(&mut self, slot: usize, error: Diverged);
    /// `slot` took its last step; it is removed after this.
    fn ended(&mut self, slot: usize);
}

/// Steps `batch` until no vehicle is left in it. Slot k records every
/// `strides[k]`-th step and its last, `last_step[k]`; that step is taken
/// only to read the final state.
pub(crate) fn drive_batch(
    batch: &mut Batch,
    last_step: &mut [u64],
    strides: &[u64],
    driver: &mut impl BatchDriver,
) {
    let mut finished = Vec::new();
    let mut i = 0u64;
    while batch.active() > 0 {
        driver.before_step(batch, last_step);
        let last: &[u64] = last_step;
        let record = |slot: usize| i.is_multiple_of(strides[slot]) || i == last[slot];
        batch.step(record, |slot, r| match r {
            Ok(sample) => {
                if let Some(sample) = sample {
                    driver.sample(slot, sample);
                }
                if i == last[slot] {
                    finished.push(slot);
                }
            }
            Err(e) => driver.diverged(slot, e),
        });
        for slot in finished.drain(..) {
            driver.ended(slot);
            batch.remove(slot);
        }
        i += 1;
    }
}

/// Runs `s`, handing each output sample to `each` as it is made, so that a
/// run of any length needs constant memory; stops after the sample for
/// which `each` returns false. Returns whether the run reached its end.
pub fn simulate_while(
    s: &Scenario,
    mut each: impl FnMut(Sample) -> bool,
) -> Result<bool, Diverged> {
    let mut sim = build(s);
    let stride = s.output_stride();
    let steps = s.steps();
    for i in 0..=steps {
        // The step at i = steps is taken only to read the final state.
        if let Some(sample) = sim.step_recording(i.is_multiple_of(stride) || i == steps)? {
            if !each(sample) {
                return Ok(false);
            }
        }
    }
    Ok(true)
}

/// Samples to reserve for an in-memory trace of `s`: all of them up to a
/// million (≈ 0.4 GB), beyond that the vector grows as it must, so that a
/// long run cannot fail on one huge allocation before it starts.
fn reserve(s: &Scenario) -> usize {
    ((s.steps() / s.output_stride() + 2) as usize).min(1 << 20)
}

/// Names of a scenario's patches, for the `patch` index of a wheel sample.
pub fn patch_names(s: &Scenario) -> Vec<String> {
    s.terrain().patches.iter().map(|p| p.name.clone()).collect()
}

/// Runs `s` to its end and keeps its trace. On divergence returns the
/// samples so far.
pub fn simulate(s: &Scenario) -> Result<Trace, Box<PartialRun>> {
    let mut samples = Vec::with_capacity(reserve(s));
    let result = simulate_while(s, |x| {
        samples.push(x);
        true
    });
    let trace = Trace {
        samples,
        patch_names: patch_names(s),
    };
    match result {
        Ok(_) => Ok(trace),
        Err(error) => Err(Box::new(PartialRun { error, trace })),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stopping early keeps exactly the samples made so far, and a run not
    /// stopped equals [`simulate`] (the Python package relies on both).
    #[test]
    fn a_stopped_run_is_a_prefix_of_the_full_run() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/paper_turn_ackermann.ron"
        );
        let s = crate::scenario::load(std::path::Path::new(path))
            .unwrap()
            .edited(|f| f.duration_s = 2.0)
            .unwrap();
        let full = simulate(&s).unwrap().samples;
        let mut all = Vec::new();
        assert!(simulate_while(&s, |x| {
            all.push(x);
            true
        })
        .unwrap());
        assert_eq!(all, full);
        let mut some = Vec::new();
        assert!(!simulate_while(&s, |x| {
            some.push(x);
            some.len() < 7
        })
        .unwrap());
        assert_eq!(some[..], full[..7]);
    }
}
