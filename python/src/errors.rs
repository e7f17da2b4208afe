//! cosim's errors as the Python package's exceptions (defined in
//! `cosim/_errors.py`): a scenario error keeps its file, line, column, field
//! and valid range as attributes.

use pyo3::exceptions::{PyOSError, PyRuntimeError};
use pyo3::prelude::*;

use cosim::scenario::{ScenarioError, Violation};

/// An instance of the exception class `name` of `cosim._errors`, called
/// with `args`.
fn raise<'py, A>(py: Python<'py>, name: &str, args: A) -> PyErr
where
    A: pyo3::call::PyCallArgs<'py>,
{
    let made = py
        .import("cosim._errors")
        .and_then(|m| m.getattr(name))
        .and_then(|class| class.call1(args));
    match made {
        Ok(e) => PyErr::from_value(e),
        Err(e) => e,
    }
}

/// `cosim.ScenarioError` of a located error in a file or text.
pub fn scenario_error(py: Python<'_>, e: &ScenarioError) -> PyErr {
    raise(
        py,
        "ScenarioError",
        (
            e.message.clone(),
            e.file.display().to_string(),
            Some(e.line),
            Some(e.col),
            e.field.clone(),
            e.valid_range.clone(),
        ),
    )
}

/// `cosim.ScenarioError` of a scenario given as a dict: no line or column.
pub fn violation(py: Python<'_>, origin: &str, v: &Violation) -> PyErr {
    raise(
        py,
        "ScenarioError",
        (
            v.message.clone(),
            origin.to_string(),
            None::<usize>,
            None::<usize>,
            Some(v.path.clone()),
            v.valid_range.clone(),
        ),
    )
}

/// `cosim.ScenarioError` of a dict whose shape is not a scenario's
/// (an unknown field, a wrong type): `message` is serde's.
pub fn malformed(py: Python<'_>, origin: &str, message: String) -> PyErr {
    raise(
        py,
        "ScenarioError",
        (
            message,
            origin.to_string(),
            None::<usize>,
            None::<usize>,
            None::<String>,
            None::<String>,
        ),
    )
}

/// `cosim.InputError` (a `ValueError`): other bad input, with the reason.
pub fn input_error(py: Python<'_>, message: String) -> PyErr {
    raise(py, "InputError", (message,))
}

/// The Python exception of a library error: `ScenarioError` for a bad
/// scenario or sweep file, `InputError` for other bad input, `RunError` for
/// a diverged run or a singular analysis, `OSError` for files.
pub fn to_py(py: Python<'_>, e: cosim::Error) -> PyErr {
    use cosim::Error as E;
    match e {
        E::Scenario(s) => scenario_error(py, &s),
        E::Violation(v) => violation(py, "<scenario>", &v),
        E::BadInput(m) => input_error(py, m),
        E::Diverged(_) | E::Analysis(_) | E::Kinematics(_) => {
            raise(py, "RunError", (e.to_string(),))
        }
        E::Io { .. } => PyOSError::new_err(e.to_string()),
        // A located scenario error says where it is by itself.
        E::Context { source, .. } if matches!(*source, E::Scenario(_)) => to_py(py, *source),
        E::Context { .. } if e.is_bad_input() => input_error(py, e.to_string()),
        E::Context { ref source, .. } if matches!(**source, E::Diverged(_) | E::Analysis(_)) => {
            raise(py, "RunError", (e.to_string(),))
        }
        other => PyRuntimeError::new_err(other.to_string()),
    }
}
