//! Tables as Python sees them: columns built from the very cells cosim
//! writes to its CSV files (`cosim::report` column tables), so that a value
//! in Python equals the value in the file (numbers are rounded to 1e-9 in
//! the column's unit, as `cosim::format::num` prints them).

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyList;

/// One column's values.
pub enum Values {
    /// float64; an empty cell is NaN.
    F64(Vec<f64>),
    /// int64 (every cell an integer).
    I64(Vec<i64>),
    /// bool (every cell `true` or `false`).
    Bool(Vec<bool>),
    /// Text, as written.
    Text(Vec<String>),
}

/// A column: its name (with its unit) and values.
pub struct Column {
    /// Name, as in the CSV header.
    pub name: String,
    /// Values, one per row.
    pub values: Values,
}

/// A number cell: NaN where empty (cosim writes no NaN or inf).
pub fn number(cell: &str) -> f64 {
    if cell.is_empty() {
        f64::NAN
    } else {
        cell.parse().unwrap_or(f64::NAN)
    }
}

/// Columns built row by row from cells under a header: a column whose
/// name `is_text` keeps its text, every other one is float64.
pub struct Builder {
    columns: Vec<Column>,
}

impl Builder {
    /// Empty columns named by `header`.
    pub fn new(header: &[String], is_text: impl Fn(&str) -> bool) -> Self {
        let columns = header
            .iter()
            .map(|name| Column {
                name: name.clone(),
                values: if is_text(name) {
                    Values::Text(Vec::new())
                } else {
                    Values::F64(Vec::new())
                },
            })
            .collect();
        Self { columns }
    }

    /// Appends one row of cells, in the header's order.
    pub fn push(&mut self, cells: Vec<String>) {
        for (c, cell) in self.columns.iter_mut().zip(cells) {
            match &mut c.values {
                Values::Text(v) => v.push(cell),
                Values::F64(v) => v.push(number(&cell)),
                Values::I64(_) | Values::Bool(_) => {
                    unreachable!("a builder makes float64 and text")
                }
            }
        }
    }

    /// The columns.
    pub fn finish(self) -> Vec<Column> {
        self.columns
    }
}

/// Columns of rows of cells, each typed as `pandas.read_csv` types it:
/// int64 if every cell is an integer, bool if every cell is `true`/`false`,
/// float64 if every cell is a number or empty, text otherwise; columns whose
/// name `is_text` stay text.
pub fn inferred(
    header: &[String],
    rows: &[Vec<String>],
    is_text: impl Fn(&str) -> bool,
) -> Vec<Column> {
    header
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let cells: Vec<&str> = rows.iter().map(|r| r[j].as_str()).collect();
            let all = |f: &dyn Fn(&str) -> bool| !cells.is_empty() && cells.iter().all(|c| f(c));
            let values = if is_text(name) {
                Values::Text(cells.iter().map(|c| c.to_string()).collect())
            } else if all(&|c| c.parse::<i64>().is_ok()) {
                Values::I64(cells.iter().map(|c| c.parse().expect("checked")).collect())
            } else if all(&|c| c == "true" || c == "false") {
                Values::Bool(cells.iter().map(|c| *c == "true").collect())
            } else if cells
                .iter()
                .all(|c| c.is_empty() || c.parse::<f64>().is_ok())
            {
                Values::F64(cells.iter().map(|c| number(c)).collect())
            } else {
                Values::Text(cells.iter().map(|c| c.to_string()).collect())
            };
            Column {
                name: name.clone(),
                values,
            }
        })
        .collect()
}

/// `[(name, values), ...]` for Python: numbers as numpy arrays, text as a
/// list of `str` (the Python layer makes it a numpy or pandas column).
pub fn to_python<'py>(py: Python<'py>, columns: Vec<Column>) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for c in columns {
        let values: Bound<'py, PyAny> = match c.values {
            Values::F64(v) => PyArray1::from_vec(py, v).into_any(),
            Values::I64(v) => PyArray1::from_vec(py, v).into_any(),
            Values::Bool(v) => PyArray1::from_vec(py, v).into_any(),
            Values::Text(v) => PyList::new(py, v)?.into_any(),
        };
        out.append((c.name, values))?;
    }
    Ok(out)
}

/// One row as a `dict`-ready list: text cells stay `str`, `true`/`false`
/// become `bool`, empty cells `None`, numbers `float`.
pub fn record<'py>(
    py: Python<'py>,
    header: &[&str],
    cells: &[String],
    is_text: impl Fn(&str) -> bool,
) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for (name, cell) in header.iter().zip(cells) {
        let value: Bound<'py, PyAny> = if is_text(name) {
            cell.into_pyobject(py)?.into_any()
        } else if cell.is_empty() {
            py.None().into_bound(py)
        } else if cell == "true" || cell == "false" {
            (cell == "true").into_pyobject(py)?.to_owned().into_any()
        } else {
            number(cell).into_pyobject(py)?.into_any()
        };
        out.append((*name, value))?;
    }
    Ok(out)
}
