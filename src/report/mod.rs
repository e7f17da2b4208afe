//! Outputs of a run: CSV tables, SVG plots and the markdown report, written
//! atomically (see [`output`]).

pub mod csvout;
pub mod output;
pub mod plot;
pub mod run_report;
pub mod summary;

/// Formats a number for a CSV cell: shortest round-trip text for finite
/// values, an empty cell otherwise, so that no NaN or inf reaches a file.
pub fn num(x: f64) -> String {
    if x.is_finite() {
        // Round to 1e-9 relative first so that sums of many f64 terms print
        // the same on every run and the files stay readable.
        format!("{}", (x * 1e9).round() / 1e9)
    } else {
        String::new()
    }
}

/// [`num`] of an optional value.
pub fn opt(x: Option<f64>) -> String {
    x.map_or_else(String::new, num)
}
