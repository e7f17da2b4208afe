//! Outputs of a run: CSV tables, SVG plots and the markdown report, written
//! atomically (see [`output`]). Only formats what it is handed: nothing here
//! runs the physics or the analysis.

pub mod output;
pub mod plot;
pub mod run_folder;
pub mod summary;
pub mod trace_csv;
