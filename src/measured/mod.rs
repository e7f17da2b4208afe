//! Measured vehicles: logs analysed like simulated runs ([`logs`]), the
//! simulator driven by a log's commands and compared with it ([`drive`],
//! [`predict`]), and the scenario's free parameters fitted to logs
//! ([`calibrate`]); the last two stream their logs row by row ([`stream`]).

pub mod calibrate;
pub(crate) mod drive;
pub(crate) mod edges;
pub(crate) mod horizon;
pub(crate) mod logs;
pub mod predict;
pub(crate) mod stream;

pub use logs::{
    analyse_logs, load, prepare, Agreement, LogAnalysis, LogPlan, MeasuredLog, ReferenceEstimate,
};
