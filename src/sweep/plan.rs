//! The sweep file and the list of runs it stands for.

use std::path::{Path, PathBuf};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::format::num;
use crate::scenario::locate::{set_field, FieldError};
use crate::scenario::ScenarioError;

/// A sweep as written in its file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "Sweep")]
pub struct SweepFile {
    /// Name; also the output folder's name.
    pub name: String,
    /// Base scenario file, relative to the sweep file.
    pub base: PathBuf,
    /// Grid (default) or random samples.
    #[serde(default)]
    pub sampling: Sampling,
    /// The axes; a grid takes every combination, the first axis slowest.
    pub axes: Vec<Axis>,
}

/// How the axes are combined.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Sampling {
    /// Every combination of the axes' values.
    #[default]
    Grid,
    /// `samples` runs, each axis drawn independently, reproducible from `seed`.
    Random {
        /// Number of runs.
        samples: usize,
        /// Seed of the draws.
        seed: u64,
    },
}

/// One axis: a name (the runs.csv column) and the field(s) it sets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Column name in runs.csv (say the unit: `speed_mps`).
    pub name: String,
    /// Field path in the scenario (`vehicle.body.mass_kg`,
    /// `terrain.patches[1].mu`); not used by `Variants`.
    #[serde(default)]
    pub field: Option<String>,
    /// RON text of the field's value with `{}` for the axis value, default
    /// `{}` (for example `Constant({})` for `driver.speed`).
    #[serde(default = "brace")]
    pub template: String,
    /// The values.
    pub values: AxisValues,
}

fn brace() -> String {
    "{}".into()
}

/// The values of an axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum AxisValues {
    /// Numbers.
    List(Vec<f64>),
    /// start, stop, step (stop included).
    Range(f64, f64, f64),
    /// Uniform in [low, high) — random sampling only.
    Uniform(f64, f64),
    /// RON text values (for example tyre models).
    Text(Vec<String>),
    /// Named sets of (field, RON value) edits, for changes that touch several
    /// fields at once (a geometry with its bodies).
    Variants(Vec<(String, Vec<(String, String)>)>),
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Index in the full sweep (0-based).
    pub index: usize,
    /// The axis values as written in runs.csv.
    pub labels: Vec<String>,
    /// (field path, RON value) edits to the base scenario.
    pub edits: Vec<(String, String)>,
}

/// A sweep resolved into its runs.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Sweep name.
    pub name: String,
    /// The sweep file's path (for messages).
    pub sweep_path: PathBuf,
    /// The sweep file's text (its content hash stamps a sweep's journal).
    pub sweep_text: String,
    /// The base scenario's text.
    pub base_text: String,
    /// Path of the base scenario (for messages).
    pub base_path: PathBuf,
    /// Axis names.
    pub axis_names: Vec<String>,
    /// Every run, in index order.
    pub runs: Vec<RunSpec>,
    /// Whether the base scenario has an `estimator` section: then runs.csv
    /// carries the estimator's summary columns after the summary's.
    pub with_estimator: bool,
}

/// Most runs a sweep may have.
pub const MAX_RUNS: usize = 10_000_000;

enum Choice {
    Number(f64),
    Text(String),
    Variant(String, Vec<(String, String)>),
}

impl Choice {
    fn label(&self) -> String {
        match self {
            Choice::Number(x) => num(*x),
            Choice::Text(t) | Choice::Variant(t, _) => t.clone(),
        }
    }
}

fn discrete(values: &AxisValues) -> Option<Vec<Choice>> {
    Some(match values {
        AxisValues::List(v) => v.iter().map(|&x| Choice::Number(x)).collect(),
        AxisValues::Range(a, b, h) => {
            let n = ((b - a) / h + 1e-9).floor() as usize + 1;
            (0..n).map(|i| Choice::Number(a + i as f64 * h)).collect()
        }
        AxisValues::Uniform(..) => return None,
        AxisValues::Text(v) => v.iter().map(|t| Choice::Text(t.clone())).collect(),
        AxisValues::Variants(v) => v
            .iter()
            .map(|(n, e)| Choice::Variant(n.clone(), e.clone()))
            .collect(),
    })
}

/// The refusal of a sweep file: the field it names and the message.
type Refusal = (String, String);

fn refusal(field: &str, message: String) -> Refusal {
    (field.to_string(), message)
}

/// Checks axis `i` of a sweep file sampled by `sampling`.
fn check_axis(i: usize, a: &Axis, sampling: Sampling) -> Result<(), Refusal> {
    let here = format!("axes[{i}]");
    let needs_field = !matches!(a.values, AxisValues::Variants(_));
    if needs_field && a.field.is_none() {
        return Err(refusal(
            &here,
            format!(
                "{here} ({}) has no field: name the scenario field it sets",
                a.name
            ),
        ));
    }
    if !a.template.contains("{}") {
        return Err(refusal(
            &format!("{here}.template"),
            format!("{here}.template must contain {{}} for the value"),
        ));
    }
    let finite = |x: &f64| x.is_finite();
    let ok = match &a.values {
        AxisValues::List(v) => !v.is_empty() && v.iter().all(finite),
        AxisValues::Range(lo, hi, h) => [lo, hi, h].into_iter().all(finite) && *h > 0.0 && hi >= lo,
        AxisValues::Uniform(lo, hi) => lo.is_finite() && hi.is_finite() && hi > lo,
        AxisValues::Text(v) => !v.is_empty(),
        AxisValues::Variants(v) => !v.is_empty(),
    };
    if !ok {
        return Err(refusal(&format!("{here}.values"), format!("{here}.values: a non-empty list of finite values, Range(start, stop, step) with step > 0 and stop >= start, or Uniform(low, high) with high > low")));
    }
    if let AxisValues::Range(lo, hi, h) = a.values {
        // Counted in floating point first: (stop − start) / step can
        // exceed any integer (Range(0, 1e300, 1)).
        let count = ((hi - lo) / h + 1e-9).floor() + 1.0;
        if count > MAX_RUNS as f64 {
            return Err(refusal(
                &format!("{here}.values"),
                format!("{here}.values: Range({lo}, {hi}, {h}) has {count:e} values; at most {MAX_RUNS}"),
            ));
        }
    }
    if matches!(a.values, AxisValues::Uniform(..)) && sampling == Sampling::Grid {
        return Err(refusal(
            &format!("{here}.values"),
            format!("{here}: Uniform values need sampling: Random(samples, seed)"),
        ));
    }
    Ok(())
}

/// The edits of one choice of `axis`: a variant's own, else the axis
/// template filled with the value at its field.
fn edits_of(axis: &Axis, c: &Choice) -> Vec<(String, String)> {
    match c {
        Choice::Variant(_, e) => e.clone(),
        other => {
            let value = match other {
                // The label's text, so that runs.csv and the run agree
                // to the digit (a float literal for RON).
                Choice::Number(_) => {
                    let l = other.label();
                    if l.contains(['.', 'e', 'E']) {
                        l
                    } else {
                        format!("{l}.0")
                    }
                }
                Choice::Text(t) => t.clone(),
                Choice::Variant(..) => unreachable!(),
            };
            vec![(
                axis.field.clone().unwrap_or_default(),
                axis.template.replace("{}", &value),
            )]
        }
    }
}

/// Every combination of the axes' choices, the last axis fastest.
fn grid_runs(axes: &[Axis], axes_choices: &[Vec<Choice>]) -> Result<Vec<RunSpec>, Refusal> {
    let mut runs = Vec::new();
    let total = axes_choices
        .iter()
        .try_fold(1usize, |acc, c| acc.checked_mul(c.len()))
        .unwrap_or(usize::MAX);
    if total > MAX_RUNS {
        return Err(refusal(
            "axes",
            format!("the grid has {total} runs; at most {MAX_RUNS}"),
        ));
    }
    for index in 0..total {
        let mut rest = index;
        let mut picks = vec![0; axes_choices.len()];
        for (k, c) in axes_choices.iter().enumerate().rev() {
            picks[k] = rest % c.len();
            rest /= c.len();
        }
        let mut labels = Vec::new();
        let mut edits = Vec::new();
        for (k, axis) in axes.iter().enumerate() {
            let c = &axes_choices[k][picks[k]];
            labels.push(c.label());
            edits.extend(edits_of(axis, c));
        }
        runs.push(RunSpec {
            index,
            labels,
            edits,
        });
    }
    Ok(runs)
}

/// `samples` runs drawn with `seed`: a Uniform axis uniformly, the others
/// one of their choices.
fn random_runs(
    axes: &[Axis],
    axes_choices: &[Vec<Choice>],
    samples: usize,
    seed: u64,
) -> Result<Vec<RunSpec>, Refusal> {
    let mut runs = Vec::new();
    if samples == 0 || samples > MAX_RUNS {
        return Err(refusal(
            "sampling",
            format!("sampling samples = {samples} is outside its valid range [1, {MAX_RUNS}]"),
        ));
    }
    let mut rng = StdRng::seed_from_u64(seed);
    for index in 0..samples {
        let mut labels = Vec::new();
        let mut edits = Vec::new();
        for (k, axis) in axes.iter().enumerate() {
            let drawn;
            let c = match axis.values {
                AxisValues::Uniform(lo, hi) => {
                    drawn = Choice::Number(lo + (hi - lo) * rng.random::<f64>());
                    &drawn
                }
                _ => &axes_choices[k][rng.random_range(0..axes_choices[k].len())],
            };
            labels.push(c.label());
            edits.extend(edits_of(axis, c));
        }
        runs.push(RunSpec {
            index,
            labels,
            edits,
        });
    }
    Ok(runs)
}

impl Plan {
    /// Reads a sweep file and its base scenario and lists the runs. Errors
    /// are located in the sweep file like scenario errors.
    pub fn load(path: &Path) -> Result<Plan, ScenarioError> {
        let err = |line, col, message: String| ScenarioError::at(path, line, col, message);
        let text = crate::scenario::read_text(path, "sweep file")?;
        let sweep: SweepFile = crate::scenario::from_ron(&text, path)?;
        let at = |field: &str| crate::scenario::locate::FieldPositions::scan(&text).find(field);
        let fail = |field: &str, message: String| {
            let p = at(field);
            ScenarioError {
                field: Some(field.to_string()),
                ..err(p.line, p.col, message)
            }
        };
        let base_path = path.parent().unwrap_or(Path::new(".")).join(&sweep.base);
        let base_text = crate::scenario::read_text(&base_path, "base scenario").map_err(|e| {
            fail(
                "base",
                format!(
                    "base = {:?} ({}): {}",
                    sweep.base,
                    base_path.display(),
                    e.message
                ),
            )
        })?;
        if sweep.name.is_empty()
            || !sweep
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
            || sweep.name.starts_with('.')
        {
            return Err(fail("name", format!("name = {:?} is not a valid sweep name: letters, digits, '_', '-', '.', not starting with '.'", sweep.name)));
        }
        if sweep.axes.is_empty() {
            return Err(fail("axes", "axes is empty: give at least one axis".into()));
        }
        for (i, a) in sweep.axes.iter().enumerate() {
            check_axis(i, a, sweep.sampling).map_err(|(f, m)| fail(&f, m))?;
        }
        let axes_choices: Vec<Vec<Choice>> = sweep
            .axes
            .iter()
            .map(|a| discrete(&a.values).unwrap_or_default())
            .collect();
        let runs = match sweep.sampling {
            Sampling::Grid => grid_runs(&sweep.axes, &axes_choices),
            Sampling::Random { samples, seed } => {
                random_runs(&sweep.axes, &axes_choices, samples, seed)
            }
        }
        .map_err(|(f, m)| fail(&f, m))?;
        // Every edit must apply to the base text: a wrong field path is an
        // error of the sweep file, found before anything runs.
        if let Some(first) = runs.first() {
            let mut t = base_text.clone();
            for (field, value) in &first.edits {
                t = set_field(&t, field, value).map_err(|m| fail("axes", format!("axes: {m}")))?;
            }
        }
        let with_estimator =
            crate::scenario::from_ron::<crate::scenario::ScenarioFile>(&base_text, &base_path)
                .is_ok_and(|f| f.estimator.is_some());
        Ok(Plan {
            with_estimator,
            name: sweep.name,
            sweep_path: path.to_path_buf(),
            sweep_text: text,
            base_text,
            base_path,
            axis_names: sweep.axes.iter().map(|a| a.name.clone()).collect(),
            runs,
        })
    }

    /// The scenario text of one run: the base with the run's edits and the
    /// run's own name.
    pub fn scenario_text(&self, run: &RunSpec) -> Result<String, FieldError> {
        let mut t = set_field(
            &self.base_text,
            "name",
            &format!("\"{}\"", self.run_name(run)),
        )?;
        for (field, value) in &run.edits {
            t = set_field(&t, field, value)?;
        }
        Ok(t)
    }

    /// Name of a run: `<sweep>-<index>`.
    pub fn run_name(&self, run: &RunSpec) -> String {
        format!("{}-{:06}", self.name, run.index)
    }
}
