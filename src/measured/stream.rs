//! Logs streamed through the simulator and the models, so that `predict`
//! and `calibrate` need memory flat in a log's length: the log is read row
//! by row (`log::for_each_sample`) — once for the open-loop run, once for
//! the kinematic models, once per horizon — and nothing of it is kept but
//! a window of rows.
//!
//! * **Open loop** ([`open_loop_batch`]): each log's driven run is built
//!   from the log's first sample, and every later sample is fed to its
//!   profiles (`Batch::feed`) before the run steps past it; the run's
//!   output samples meet the log's in [`MismatchSums`], which needs only
//!   the two run samples around each log sample. The run reads exactly
//!   what it would read from the whole profile, so its numbers are those of
//!   `drive::driven` + `drive::compare` in memory, bit for bit. Several
//!   logs share a rapier batch, each read on a thread of its own and
//!   handed over in chunks of [`CHUNK`] rows through a channel of two.
//! * **Horizons** ([`for_each_window_batch`]): the windows are found as
//!   the rows arrive (`horizon::WindowFinder`, the rule of `horizon::windows`),
//!   and each batch of them is handed on with the rows it needs (its span
//!   and the steering history before it) as a small log of its own; the
//!   rows before the next window's history are dropped.
//! * **Models** (`predict`'s `PathSums` and `LawSums`): the paper's models
//!   along the log, sample by sample.
//!
//! A prediction reads each log once for the open-loop run (twice with a
//! baseline), once for the models and once per horizon; a calibration
//! reads every log again at each evaluation.
//!
//! What is kept per log grows only with the number of horizons (one
//! position error, 8 bytes, per window for the median and 95th
//! percentile).

use std::collections::VecDeque;

use super::drive::{driven_head, out_of_range, Commands, LateralPoint, Mismatch, MismatchSums};
use super::horizon::{Window, WindowFinder};
use super::{LogPlan, MeasuredLog, ReferenceEstimate};
use crate::log::{for_each_sample, Estimated, LogSpec};
use crate::physics::world::{Batch, Diverged};
use crate::pipeline::simulate::{drive_batch, BatchDriver};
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
    Ok(last_t)
}

/// Samples handed from a log's reader thread at a time: few enough to
/// keep a log's chunks small (at most four in flight: the reader's, two
/// in the channel, the run's; 4 × 256 × 0.6 kB), enough to make the
/// channel's cost negligible.
const CHUNK: usize = 256;

/// A log's samples pulled in order, read by [`for_each_planned`] on a
/// thread of its own (so that many logs can feed one rapier batch).
struct Pull {
    rx: std::sync::mpsc::Receiver<Vec<Estimated>>,
    buffer: std::vec::IntoIter<Estimated>,
}

impl Pull {
    /// Starts reading `plan`'s log on a thread of `scope`; the thread's
    /// result is its read's.
    fn spawn<'scope, 'env>(
        scope: &'scope std::thread::Scope<'scope, 'env>,
        plan: &'env LogPlan,
        read: &'env LogSpec,
        reference: ReferenceEstimate,
    ) -> (Self, std::thread::ScopedJoinHandle<'scope, Result<f64>>) {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<Estimated>>(2);
        let reader = scope.spawn(move || {
            let mut chunk = Vec::with_capacity(CHUNK);
            let last = for_each_planned(plan, read, reference, |e| {
                chunk.push(*e);
                if chunk.len() == CHUNK {
                    // A closed channel: the run has stopped, so stop too.
                    tx.send(std::mem::replace(&mut chunk, Vec::with_capacity(CHUNK)))
                        .map_err(|_| Error::Cancelled)?;
                }
                Ok(())
            })?;
            if !chunk.is_empty() {
                tx.send(chunk).map_err(|_| Error::Cancelled)?;
            }
            Ok(last)
        });
        let pull = Self {
            rx,
            buffer: Vec::new().into_iter(),
        };
        (pull, reader)
    }

    fn next(&mut self) -> Option<Estimated> {
        loop {
            if let Some(e) = self.buffer.next() {
                return Some(e);
            }
            self.buffer = self.rx.recv().ok()?.into_iter();
        }
    }
}

/// One log's driven run in a batch, stepping behind its log: every log
/// sample is fed to the run before the run steps past it.
struct Slot {
    pull: Pull,
    command: Commands,
    /// The run's steps: known once the log has ended (the run's duration
    /// is its last sample's time), `u64::MAX` until then.
    steps: u64,
    stride: u64,
    dt_s: f64,
    /// Time of the last sample fed (s); +∞ once the log has ended.
    fed_s: f64,
    /// Log samples waiting for the run sample at or after them.
    pending: VecDeque<Estimated>,
    /// The run's last two samples (`before`, `last`).
    before: Option<Sample>,
    last: Option<Sample>,
    sums: MismatchSums,
    per: Option<SteadyPer>,
    outcome: Option<Result<Run>>,
}

/// What an open-loop run of a log gives: its mismatch with the log, and
/// the PER of the simulated run's steady part where it was asked for.
pub type Run = (Mismatch, Option<f64>);

impl Slot {
    /// Pulls log samples into the run's profiles until the one after
    /// `until_s` (the step's look-ahead) is in, or the log ends.
    fn feed(&mut self, batch: &mut Batch, slot: usize, until_s: f64) {
        while self.fed_s <= until_s {
            match self.pull.next() {
                Some(e) => {
                    let (t, gamma_deg) = self.command.steering_point_deg(&e);
                    batch.feed(
                        slot,
                        t,
                        gamma_deg.to_radians(),
                        self.command.speed_point(&e).1,
                    );
                    self.fed_s = t;
                    self.sums.seen(t);
                    self.pending.push_back(e);
                }
                None => self.ended(),
            }
        }
    }

    /// The log has ended at its latest sample: the run's length and steady
    /// part follow (as `drive::driven` sets them from the log's last sample).
    fn ended(&mut self) {
        let latest_s = self.fed_s;
        self.fed_s = f64::INFINITY;
        let end = latest_s.max(0.1);
        self.steps = crate::scenario::steps_for(end, self.dt_s);
        self.sums.end(latest_s);
        if let Some(p) = &mut self.per {
            p.steady_after_s = p.steady_after_s.min(end);
        }
    }

    /// A run sample: scores the log samples up to it (`compare`'s bracket:
    /// the first run sample at or after the log sample, and the one before).
    fn take(&mut self, b: Sample) {
        if let Some(p) = &mut self.per {
            p.push(&b);
        }
        if let Some(a) = self.last {
            while let Some(e) = self.pending.front().filter(|e| e.sample.t_s <= b.t_s) {
                self.sums.add(e, &a, &b);
                self.pending.pop_front();
            }
        }
        self.before = self.last;
        self.last = Some(b);
    }

    /// The run has ended: scores the log samples after its last sample.
    fn finish(&mut self) -> Result<Run> {
        let Some(b) = self.last else {
            return Err(Error::BadInput("a driven run with no sample".into()));
        };
        let a = self.before.unwrap_or(b);
        // The run ends with its log, whose samples are all fed by then.
        debug_assert!(self.fed_s.is_infinite());
        while let Some(e) = self.pending.pop_front() {
            self.sums.add(&e, &a, &b);
        }
        Ok((
            self.sums.finish(),
            self.per
                .take()
                .and_then(|p| p.finish([self.before, self.last])),
        ))
    }
}

/// The PER of a simulated run over its steady part, from its samples as
/// they are made: `analysis::analyse`'s steady statistics, which need only
/// its first pass; `None` where the replay or ideal model is singular on
/// it. (The percentage model of `analyse`'s second pass plays no part in
/// the PER, so a run where only it is singular has a PER.)
pub struct SteadyPer {
    geometry: crate::kinematics::Geometry,
    analyser: Option<crate::analysis::Analyser>,
    /// Where the analyser's steady part starts (s).
    from_s: f64,
    /// Where the run's steady part starts (s): `from_s`, or earlier where
    /// the log ended before it (then only the run's last samples count).
    steady_after_s: f64,
}

impl SteadyPer {
    /// The PER of a run of `geometry` from `steady_after_s` (s) on.
    pub fn new(geometry: crate::kinematics::Geometry, steady_after_s: f64) -> Self {
        Self {
            geometry,
            analyser: Some(crate::analysis::Analyser::new(
                geometry,
                steady_after_s,
                None,
                None,
            )),
            from_s: steady_after_s,
            steady_after_s,
        }
    }

    /// Sample `s` of the run (those before the steady part are skipped).
    pub fn push(&mut self, s: &Sample) {
        if s.t_s < self.from_s {
            return;
        }
        if let Some(a) = &mut self.analyser {
            if a.push(s, false).is_err() {
                self.analyser = None;
            }
        }
    }

    /// The PER, 1 − R_measured / R_ideal; `last_two` are the run's last
    /// two samples pushed (the one before the last, the last).
    pub fn finish(self, last_two: [Option<Sample>; 2]) -> Option<f64> {
        let analyser = if self.steady_after_s < self.from_s {
            // The steady part moved to the log's end, after the run's
            // samples that the analyser skipped: its last samples only.
            let mut a =
                crate::analysis::Analyser::new(self.geometry, self.steady_after_s, None, None);
            for s in last_two
                .iter()
                .flatten()
                .filter(|s| s.t_s >= self.steady_after_s)
            {
                a.push(s, false).ok()?;
            }
            a
        } else {
            self.analyser?
        };
        let (analysis, _) = analyser.percentages().finish();
        analysis.steady.per_measured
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
    let runs = open_loop_batch(
        base,
        std::slice::from_ref(plan),
        spec,
        spec,
        reference,
        lateral,
        false,
    );
    let (m, _) = runs.into_iter().next().expect("one run per plan")?;
    Ok(m)
}

/// As [`open_loop`] for several logs in one rapier batch (their runs share
/// the base scenario's step settings), each log read by `read` on a thread
/// of its own and its run driven through `drive`'s steering map (the two
/// differ in a calibration that frees the map but reads its logs once);
/// with `with_per` also each simulated run's PER over its steady part.
/// One result per plan, in order.
#[allow(clippy::too_many_arguments)]
pub fn open_loop_batch(
    base: &Scenario,
    plans: &[LogPlan],
    read: &LogSpec,
    drive: &LogSpec,
    reference: ReferenceEstimate,
    lateral: Option<LateralPoint>,
    with_per: bool,
) -> Vec<Result<Run>> {
    let command = Commands::new(base, drive);
    let edge = drive.edge_s();
    let settings = crate::pipeline::settings(base);
    let geometry = base.vehicle().geometry;
    std::thread::scope(|scope| {
        let mut batch = Batch::new(settings);
        let mut slots: Vec<Slot> = Vec::with_capacity(plans.len());
        let mut readers = Vec::with_capacity(plans.len());
        for plan in plans {
            let (mut pull, reader) = Pull::spawn(scope, plan, read, reference);
            readers.push(reader);
            let started = start(base, plan, &mut pull, command);
            // A refused log keeps its slot with the base's vehicle, removed
            // at once, so that slots and plans stay aligned.
            let setup = match &started {
                Ok(st) => crate::pipeline::vehicle_setup(&st.scenario),
                Err(_) => crate::pipeline::vehicle_setup(base),
            };
            let index = batch.add(setup);
            let mut slot = Slot {
                pull,
                command,
                steps: 0,
                stride: 1,
                dt_s: settings.dt_s,
                fed_s: f64::INFINITY,
                pending: VecDeque::new(),
                before: None,
                last: None,
                sums: MismatchSums::new(0.0, edge, lateral),
                per: None,
                outcome: None,
            };
            match started {
                Ok(st) => {
                    let t0 = st.first.sample.t_s;
                    slot.steps = u64::MAX;
                    slot.stride = st.scenario.output_stride();
                    slot.fed_s = t0;
                    slot.pending.push_back(st.first);
                    slot.sums = MismatchSums::new(t0, edge, lateral);
                    slot.per = with_per.then(|| SteadyPer::new(geometry, plan.steady_after_s));
                }
                Err(e) => {
                    batch.remove(index);
                    slot.outcome = Some(Err(e));
                }
            }
            slots.push(slot);
        }
        let mut last_step: Vec<u64> = slots.iter().map(|s| s.steps).collect();
        let strides: Vec<u64> = slots.iter().map(|s| s.stride).collect();
        let mut driver = Fed {
            slots: &mut slots,
            dt_s: settings.dt_s,
        };
        drive_batch(&mut batch, &mut last_step, &strides, &mut driver);
        // Dropping the slots closes their channels, so that a reader still
        // sending (its run diverged) stops; a reader's own failure is the
        // log's fault and comes first.
        let outcomes: Vec<Option<Result<Run>>> = slots.into_iter().map(|s| s.outcome).collect();
        outcomes
            .into_iter()
            .zip(readers)
            .map(|(outcome, reader)| {
                let read = reader
                    .join()
                    .unwrap_or_else(|p| std::panic::resume_unwind(p));
                match (read, outcome) {
                    (Err(e), _) if !matches!(e, Error::Cancelled) => Err(e),
                    (_, Some(o)) => o,
                    (_, None) => Err(Error::BadInput("a driven run that never ended".into())),
                }
            })
            .collect()
    })
}

/// [`open_loop_batch`]'s side of the batch run: each log fed before the
/// step that reads it, its samples compared as they come.
struct Fed<'a> {
    slots: &'a mut [Slot],
    dt_s: f64,
}

impl BatchDriver for Fed<'_> {
    fn before_step(&mut self, batch: &mut Batch, last_step: &mut [u64]) {
        for (k, s) in self.slots.iter_mut().enumerate() {
            if let Some(t) = batch.t_s(k) {
                s.feed(batch, k, t + self.dt_s);
                last_step[k] = s.steps;
            }
        }
    }

    fn sample(&mut self, slot: usize, sample: Sample) {
        self.slots[slot].take(sample);
    }

    fn diverged(&mut self, slot: usize, error: Diverged) {
        self.slots[slot].outcome = Some(Err(Error::Diverged(error)));
    }

    fn ended(&mut self, slot: usize) {
        self.slots[slot].outcome = Some(self.slots[slot].finish());
    }
}

/// A log's driven run, ready to step: its scenario and its first sample.
struct Started {
    scenario: Scenario,
    first: Estimated,
}

/// The driven run of `plan`'s log from its first sample (pulled from
/// `pull`), the rest of the log to be fed as it streams. A run refused for
/// the log's first pose is refused at its first row, one refused for its
/// length at its last.
fn start(base: &Scenario, plan: &LogPlan, pull: &mut Pull, command: Commands) -> Result<Started> {
    let first = pull
        .next()
        .ok_or_else(|| Error::BadInput(format!("{}: no samples", plan.name)))?;
    let head = driven_head(
        base,
        plan,
        &first,
        plan.end_s,
        vec![command.steering_point_deg(&first)],
        vec![command.speed_point(&first)],
    );
    match head {
        Ok(scenario) => Ok(Started { scenario, first }),
        Err(v) => {
            let mut last = first.line;
            if !v.path.starts_with("start.") {
                while let Some(e) = pull.next() {
                    last = e.line;
                }
            }
            Err(out_of_range(plan, first.line, Some(last), v))
        }
    }
}

/// Rows kept beyond a batch's before it is handed on early: a long
/// standstill (whose windows are not kept) cannot grow the buffer.
const MAX_BUFFERED_ROWS: usize = 1 << 16;

/// Streams `plan`'s log, read by `read`, and hands on the horizons
/// `finder` finds in batches: `each` gets a log holding the rows of the
/// batch's windows and the `history_s` before the first (the steering
/// history a restarted run carries), and the windows as indices into it.
/// Each batch is at most `batch` windows; the batches are handed on in
/// order. The rows held are those of one batch: memory grows with the
/// horizon's length times the log's row rate, not with the log's length.
pub fn for_each_window_batch(
    plan: &LogPlan,
    read: &LogSpec,
    reference: ReferenceEstimate,
    mut finder: WindowFinder,
    history_s: f64,
    batch: usize,
    mut each: impl FnMut(&MeasuredLog, &[Window]) -> Result<()>,
) -> Result<()> {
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
    for_each_planned(plan, read, reference, |e| {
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
                while rows
                    .front()
                    .is_some_and(|r| r.sample.t_s < t_next - history_s)
                {
                    rows.pop_front();
                    offset += 1;
                }
            }
        }
        Ok(())
    })?;
    flush(&mut rows, offset, &mut ready)
}

#[cfg(test)]
mod tests {
    //! The streamed routes against the same computations in memory, on a
    //! committed log: an identity (the two routes must agree bit for bit),
    //! which holds only if the stream feeds, brackets and cuts exactly as
    //! the whole-log code does — including a plan cut between two rows.
    use std::path::{Path, PathBuf};

    use super::*;
    use crate::measured::drive::{compare_with, driven};
    use crate::measured::horizon::{history_s, velocity_point_x_m, windows};
    use crate::measured::{load, prepare};

    fn root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    /// The Hunter SE vehicle, its spec, and the plans of two slaloms: the
    /// first whole, the second cut at 20.013 s, between two rows.
    fn setup() -> (Scenario, LogSpec, Vec<LogPlan>, ReferenceEstimate) {
        let logs = root().join("scenarios/logs");
        let base = crate::scenario::load(&logs.join("hunter_se_vehicle.ron")).unwrap();
        let spec = crate::log::load_spec(&logs.join("hunter_se.ron")).unwrap();
        let data = root().join("data/hunter_se");
        let paths = [
            data.join("slalom_ccw_t_0_4_s_0_1047.csv"),
            data.join("slalom_ccw_t_0_4_s_0_2094.csv"),
        ];
        let (mut plans, reference) = prepare(&paths, &spec).unwrap();
        plans[1].end_s = 20.013;
        (base, spec, plans, reference)
    }

    #[test]
    fn streamed_open_loop_equals_the_run_in_memory() {
        let (base, spec, plans, reference) = setup();
        let lateral = LateralPoint {
            geometry: base.vehicle().geometry,
            point_x_m: velocity_point_x_m(&spec),
        };
        let streamed = open_loop_batch(&base, &plans, &spec, &spec, reference, Some(lateral), true);
        for (plan, got) in plans.iter().zip(streamed) {
            let log = load(plan, &spec, reference).unwrap();
            let run = driven(&base, &log, &spec).unwrap();
            let trace = crate::pipeline::simulate(&run).unwrap();
            let expected = compare_with(&trace, &log, spec.edge_s(), Some(lateral));
            let after = run.analysis().steady_after_s;
            let steady: Vec<_> = trace
                .samples
                .iter()
                .filter(|x| x.t_s >= after)
                .copied()
                .collect();
            let per =
                crate::analysis::analyse(&base.vehicle().geometry, &steady, after, None, None)
                    .ok()
                    .and_then(|a| a.steady.per_measured);
            let (m, p) = got.unwrap();
            assert_eq!(m, expected, "{}", plan.name);
            assert_eq!(p, per, "{}", plan.name);
        }
    }

    #[test]
    fn streamed_horizon_batches_equal_the_windows_in_memory() {
        let (base, spec, plans, reference) = setup();
        for plan in &plans {
            let log = load(plan, &spec, reference).unwrap();
            let expected = windows(&log, 1.0, spec.file.min_speed_mps);
            let expected_scores =
                crate::measured::predict::horizon_scores(&base, &log, &spec, &expected).unwrap();
            // Batches of 3 windows: many batch edges, each with its history.
            let mut scores = Vec::new();
            let mut count = 0;
            let history = history_s(&base);
            let finder = WindowFinder::new(1.0, spec.file.min_speed_mps);
            for_each_window_batch(plan, &spec, reference, finder, history, 3, |chunk, ws| {
                count += ws.len();
                scores.extend(crate::measured::predict::horizon_scores(
                    &base, chunk, &spec, ws,
                )?);
                Ok(())
            })
            .unwrap();
            assert_eq!(count, expected.len(), "{}", plan.name);
            assert_eq!(scores, expected_scores, "{}", plan.name);
        }
    }

    /// The AV-21: a 50 ms steering delay (the steering history before
    /// t = 0 and before each horizon), its run driven through a steering
    /// gain 2 % off the spec the log is read by, as a calibration that
    /// frees the gain reads its logs once.
    #[test]
    fn streamed_av21_with_a_steering_delay_and_another_drive_map_equals_memory() {
        let logs = root().join("scenarios/logs");
        let base = crate::scenario::load(&logs.join("av21_vehicle.ron")).unwrap();
        assert!(base.file().vehicle.steering_delay_s > 0.0);
        let read = crate::log::load_spec(&logs.join("av21.ron")).unwrap();
        let drive = read.edited(|f| f.steering.gain *= 1.02).unwrap();
        let path = root().join("data/iac_av21/putnam_park_run4_2_part1.csv");
        let (plans, reference) = prepare(&[path], &read).unwrap();
        let got = open_loop_batch(&base, &plans, &read, &drive, reference, None, false);
        let log = load(&plans[0], &read, reference).unwrap();
        let trace = crate::pipeline::simulate(&driven(&base, &log, &drive).unwrap()).unwrap();
        let expected = compare_with(&trace, &log, drive.edge_s(), None);
        let (m, _) = got.into_iter().next().unwrap().unwrap();
        assert_eq!(m, expected);
        let ws = windows(&log, 2.0, drive.file.min_speed_mps);
        let expected = crate::measured::predict::horizon_scores(&base, &log, &drive, &ws).unwrap();
        let mut scores = Vec::new();
        let finder = WindowFinder::new(2.0, drive.file.min_speed_mps);
        let history = history_s(&base);
        for_each_window_batch(
            &plans[0],
            &read,
            reference,
            finder,
            history,
            7,
            |chunk, w| {
                scores.extend(crate::measured::predict::horizon_scores(
                    &base, chunk, &drive, w,
                )?);
                Ok(())
            },
        )
        .unwrap();
        assert_eq!(scores, expected);
    }
}
