//! A run's summary row from its samples as the physics makes them, for the
//! runs whose trace nobody keeps (a sweep without `--traces`): the same
//! [`Analyser`] and [`crate::analysis::PercentagePass`] as every other run,
//! fed one sample at a time, keeping only the few floats per sample that
//! the percentage model re-reads once k is fitted ([`PercentageInput`],
//! 56 bytes against a sample's ~550). A batch of 32 twenty-second runs then
//! holds ~4 MB instead of ~35 MB of samples, and the summary is the one
//! [`super::analyse_trace`] gives (runs.csv is byte-identical either way:
//! `tests/sweep.rs`).

use super::run::{analyser, estimator, summarise};
use crate::analysis::{Analyser, AnalysisError, PercentageInput, Summary};
use crate::estimate::Estimator;
use crate::scenario::Scenario;
use crate::trace::Sample;

/// The analysis of one run in progress.
pub struct SummaryStream {
    first: Analyser,
    /// The scenario's slip estimator, fed the same samples
    /// ([`super::estimator`], as in every other run).
    estimator: Option<Estimator>,
    inputs: Vec<PercentageInput>,
    error: Option<AnalysisError>,
    last_t_s: f64,
}

impl SummaryStream {
    /// The analysis of a run of `s`, before its first sample.
    pub fn new(s: &Scenario) -> Self {
        Self {
            first: analyser(s),
            estimator: estimator(s),
            inputs: Vec::new(),
            error: None,
            last_t_s: 0.0,
        }
    }

    /// One sample, in time order. After a singular point of the paper's
    /// model the samples are ignored and [`Self::finish`] reports it.
    pub fn push(&mut self, sample: &Sample) {
        if self.error.is_some() {
            return;
        }
        // No sample is kept for plots (the last one always is, for the
        // final errors).
        match self.first.push(sample, false) {
            Ok(_) => {
                if let Some(e) = &mut self.estimator {
                    e.push(sample);
                }
                self.inputs.push(PercentageInput::of(sample));
                self.last_t_s = sample.t_s;
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// The summary row of the run of `s` that was pushed.
    pub fn finish(self, s: &Scenario) -> Result<Summary, AnalysisError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        let mut second = self.first.percentages();
        for p in &self.inputs {
            second.push(p)?;
        }
        let (analysis, _) = second.finish();
        let mut summary = summarise(s, &analysis, self.last_t_s);
        summary.estimate = self.estimator.map(|e| e.summary());
        Ok(summary)
    }
}
