//! Progress on the terminal for the commands that can run for more than a
//! couple of seconds: a bar with its ETA on stderr, drawn only when stderr
//! is a terminal and `--quiet` is not given, so that pipes, files and CI
//! logs see only the summary line each command prints at its end.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressStyle};

/// Whether to draw progress: stderr is a terminal and the user did not ask
/// for quiet.
pub fn wanted(quiet: bool) -> bool {
    !quiet && std::io::stderr().is_terminal()
}

/// A bar over `len` units of `unit` (e.g. "s simulated"), hidden unless [`wanted`].
pub fn bar(len: u64, unit: &str, quiet: bool) -> ProgressBar {
    if !wanted(quiet) {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(len);
    b.set_style(
        ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {unit}  {{msg}}  ETA {{eta}}"
        ))
        .expect("static template"),
    );
    b
}
