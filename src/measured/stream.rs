//! Logs streamed through the simulator and the models, so that `predict`
//! and `calibrate` need memory flat in a log's length: the log is read row
//! by row (`log::for_each_sample`) — once for the open-loop run, once for
//! the kinematic models, once per horizon — and nothing of it is kept but
//! a window of rows.
//!
//! * **Open loop** ([`open_loop`]): the driven run is built from the log's
//!   first sample, and every later sample is fed to its profiles
//!   (`Simulation::feed`) before the run steps past it; the run's output
//!   samples meet the log's in [`MismatchSums`], which needs only the two
//!   run samples around each log sample. The run reads exactly what it
//!   would read from the whole profile, so its numbers are those of
//!   `drive::driven` + `drive::compare` in memory, bit for bit.
//! * **Horizons** ([`for_each_window_batch`]): the windows are found as
//!   the rows arrive ([`WindowFinder`], the rule of `horizon::windows`),
//!   and each batch of them is handed on with the rows it needs (its span
//!   and the steering history before it) as a small log of its own; the
//!   rows before the next window's history are dropped.
//! * **Models** ([`ModelSums`]): the paper's models along the log, sample
//!   by sample.
//!
//! What is kept per log grows only with the number of horizons (one
//! position error, 8 bytes, per window for the median and 95th
//! percentile).

use std::collections::VecDeque;

use super::drive::{driven_head, out_of_range, Commands, LateralPoint, Mismatch, MismatchSums};
use super::horizon::Window;
use super::{LogPlan, MeasuredLog, ReferenceEstimate};
use crate::log::{for_each_sample, Estimated, LogSpec};
use crate::physics::world::Simulation;
use crate::scenario::Scenario;
use crate::trace::Sample;
use crate::{Error, Result};

/// Reads `plan`'s log with the pose at `reference`, handing on each
/// sample of the analysed part (t ≤ `plan.end_s`) until `each` fails;
/// returns the time of the last sample handed on.
pub(crate) fn for_each_planned(
    plan: &LogPlan,
    spec: &LogSpec,
    reference: ReferenceEstimate,
    mut each: impl FnMut(&Estimated) -> Result<()>,
) -> Result<f64> {
    let mut failed: Option<Error> = None;
    let mut last_t = f64::NAN;
    for_each_sample(&plan.path, spec, (reference.x_m, reference.y_m), |e| {
        if failed.is_some() || e.sample.t_s > plan.end_s {
            return;
        }
        last_t = e.sample.t_s;
        if let Err(err) = each(e) {
            failed = Some(err);
        }
    })?;
    if let Some(err) = failed {
        return Err(err);
    }
    // The plan's end is the time of its last row (its first pass read it):
    // anything else means the file changed between the passes.
    if last_t != plan.end_s {
        return Err(crate::log::LogError::new(
            &plan.path,
            0,
            "the log changed while it was read: its rows differ from its first pass".into(),
        )
        .into());
    }
    Ok(last_t)
}

/// A driven run stepping behind its log: every log sample is fed to the
/// run before the run steps past it.
struct Driving {
    sim: Simulation,
    steps: u64,
    stride: u64,
    dt_s: f64,
    i: u64,
    /// Log samples waiting for the run sample at or after them.
    pending: VecDeque<Estimated>,
    /// The run's last two samples (`before`, `last`).
    before: Option<Sample>,
    last: Option<Sample>,
    sums: MismatchSums,
}

impl Driving {
    /// Steps the run while its next step (and the speed target's look-ahead
    /// of one step) stays before `until_s`, or to its end.
    fn step_until(&mut self, until_s: f64) -> Result<()> {
        while self.i <= self.steps && self.sim.t_s() + self.dt_s < until_s {
            self.step()?;
        }
        Ok(())
    }

    fn step(&mut self) -> Result<()> {
        let record = self.i.is_multiple_of(self.stride) || self.i == self.steps;
        let sample = self.sim.step_recording(record).map_err(Error::Diverged)?;
        self.i += 1;
        if let Some(b) = sample {
            if let Some(a) = self.last {
                // `compare`'s bracket: the first run sample at or after
                // the log sample, and the one before it.
                while let Some(e) = self.pending.front().filter(|e| e.sample.t_s <= b.t_s) {
                    self.sums.add(e, &a, &b);
                    self.pending.pop_front();
                }
            }
            self.before = self.last;
            self.last = Some(b);
        }
        Ok(())
    }

    /// Runs to the end and scores the samples after the run's last.
    fn finish(mut self) -> Result<Mismatch> {
        self.step_until(f64::INFINITY)?;
        let Some(b) = self.last else {
            return Err(Error::BadInput("a driven run with no sample".into()));
        };
        let a = self.before.unwrap_or(b);
        for e in &self.pending {
            self.sums.add(e, &a, &b);
        }
        Ok(self.sums.finish())
    }
}

/// `base` driven by `plan`'s log as it streams, and compared with it
/// (`drive::compare`, and the open-loop lateral velocity at `lateral`'s
/// point where given): the numbers of `compare(simulate(driven(..)))`,
/// in memory flat in the log's length.
pub fn open_loop(
    base: &Scenario,
    plan: &LogPlan,
    spec: &LogSpec,
    reference: ReferenceEstimate,
    lateral: Option<LateralPoint>,
) -> Result<Mismatch> {
    let command = Commands::new(base, spec);
    let edge = spec.edge_s();
    let mut driving: Option<Driving> = None;
    // A driven scenario refused for its length is the log's last row's fault.
    let mut refused: Option<crate::scenario::Violation> = None;
    let mut first_line = 1;
    let mut last_line = 1;
    for_each_planned(plan, spec, reference, |e| {
        last_line = e.line;
        if refused.is_some() {
            return Ok(());
        }
        let t = e.sample.t_s;
        let d = match &mut driving {
            Some(d) => {
                let (_, gamma_deg) = command.steering_point_deg(e);
                d.sim.feed(t, gamma_deg.to_radians(), command.speed_point(e).1);
                d
            }
            None => {
                first_line = e.line;
                let head = driven_head(
                    base,
                    plan,
                    e,
                    plan.end_s,
                    vec![command.steering_point_deg(e)],
                    vec![command.speed_point(e)],
                );
                let s = match head {
                    Ok(s) => s,
                    Err(v) if v.path.starts_with("start.") => {
                        return Err(out_of_range(plan, e.line, None, v))
                    }
                    Err(v) => {
                        refused = Some(v);
                        return Ok(());
                    }
                };
                let rates = (t + edge)..=(plan.end_s - edge);
                driving.insert(Driving {
                    sim: crate::pipeline::build(&s),
                    steps: s.steps(),
                    stride: s.output_stride(),
                    dt_s: s.dt_s(),
                    i: 0,
                    pending: VecDeque::new(),
                    before: None,
                    last: None,
                    sums: MismatchSums::new(rates, lateral),
                })
            }
        };
        d.pending.push_back(*e);
        d.step_until(t)
    })?;
    if let Some(v) = refused {
        return Err(out_of_range(plan, first_line, Some(last_line), v));
    }
    let d = driving.ok_or_else(|| Error::BadInput(format!("{}: no samples", plan.name)))?;
    d.finish()
}

/// Finds a log's horizons as its samples arrive, by the rule of
/// `horizon::windows`: consecutive, each ending at the first sample at
/// least H after its start, kept where its start is faster than the speed
/// floor.
#[derive(Debug, Clone)]
pub struct WindowFinder {
    horizon_s: f64,
    min_speed_mps: f64,
    /// Index, time and speed of the current window's start.
    start: Option<(usize, f64, f64)>,
}

impl WindowFinder {
    /// Windows of `horizon_s` (s) starting faster than `min_speed_mps`.
    pub fn new(horizon_s: f64, min_speed_mps: f64) -> Self {
        Self {
            horizon_s,
            min_speed_mps,
            start: None,
        }
    }

    /// Sample `index` (the next in order) at `t_s` with speed `v_mps`:
    /// the window it closes, if any, and whether that window is kept.
    pub fn push(&mut self, index: usize, t_s: f64, v_mps: f64) -> Option<(Window, bool)> {
        let Some((start, t0, v0)) = self.start else {
            self.start = Some((index, t_s, v_mps));
            return None;
        };
        if t_s < t0 + self.horizon_s - 1e-9 {
            return None;
        }
        self.start = Some((index, t_s, v_mps));
        let w = Window { start, end: index };
        Some((w, v0.abs() > self.min_speed_mps))
    }

    /// Start (index, time) of the window being collected.
    pub fn current_start(&self) -> Option<(usize, f64)> {
        self.start.map(|(i, t, _)| (i, t))
    }
}

/// Rows kept beyond a batch's before it is handed on early: a long
/// standstill (whose windows are not kept) cannot grow the buffer.
const MAX_BUFFERED_ROWS: usize = 1 << 16;

/// Streams `plan`'s log and hands on its horizons of `horizon_s` in
/// batches: `each` gets a log holding the rows of the batch's windows and
/// the `history_s` before the first (the steering history a restarted run
/// carries), and the windows as indices into it. Each batch is at most
/// `batch` windows; the batches are handed on in order.
#[allow(clippy::too_many_arguments)]
pub fn for_each_window_batch(
    plan: &LogPlan,
    spec: &LogSpec,
    reference: ReferenceEstimate,
    horizon_s: f64,
    history_s: f64,
    batch: usize,
    mut each: impl FnMut(&MeasuredLog, &[Window]) -> Result<()>,
) -> Result<()> {
    let mut finder = WindowFinder::new(horizon_s, spec.file.min_speed_mps);
    let mut rows: VecDeque<Estimated> = VecDeque::new();
    // Index of rows[0] in the log.
    let mut offset = 0usize;
    let mut index = 0usize;
    let mut ready: Vec<Window> = Vec::new();
    let mut flush = |rows: &mut VecDeque<Estimated>, offset: usize, ready: &mut Vec<Window>| {
        if ready.is_empty() {
            return Ok(());
        }
        let first = ready[0].start;
        let last = ready[ready.len() - 1].end;
        // From the first row the first window's history needs (the rows
        // before it are dropped as they fall out of every history).
        let samples: Vec<Estimated> = rows.range(..=last - offset).copied().collect();
        debug_assert!(first >= offset);
        let chunk = MeasuredLog {
            plan: plan.clone(),
            samples,
        };
        let ws: Vec<Window> = ready
            .iter()
            .map(|w| Window {
                start: w.start - offset,
                end: w.end - offset,
            })
            .collect();
        ready.clear();
        each(&chunk, &ws)
    };
    for_each_planned(plan, spec, reference, |e| {
        rows.push_back(*e);
        let closed = finder.push(index, e.sample.t_s, e.sample.kin.v_mps);
        index += 1;
        if let Some((w, kept)) = closed {
            if kept {
                ready.push(w);
            }
            if ready.len() >= batch || rows.len() > MAX_BUFFERED_ROWS {
                flush(&mut rows, offset, &mut ready)?;
            }
            if ready.is_empty() {
                // Drop the rows before the next window's history.
                let (_, t_next) = finder.current_start().expect("a window just closed");
                while rows.front().is_some_and(|r| r.sample.t_s < t_next - history_s) {
                    rows.pop_front();
                    offset += 1;
                }
            }
        }
        Ok(())
    })?;
    flush(&mut rows, offset, &mut ready)
}
