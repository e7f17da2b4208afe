//! `cosim predict` and `cosim calibrate` stream their logs: peak memory
//! does not grow with a log's length (`measured::stream`).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common;
use common::circle_log::{write_circle_log, SPEC};

/// The Hunter SE's committed vehicle.
fn vehicle() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/logs/hunter_se_vehicle.ron")
}

/// Writes a `rows`-row circle log at `rate_hz` and the spec into `dir`;
/// returns both.
fn circle(dir: &Path, rows: usize, rate_hz: f64) -> (PathBuf, PathBuf) {
    let log: PathBuf = dir.join(format!("circle_{rows}.csv"));
    write_circle_log(&log, rows, rate_hz);
    let spec = dir.join("spec.ron");
    std::fs::write(&spec, SPEC).unwrap();
    (log, spec)
}

/// `cosim predict` of the Hunter SE on a `rows`-row circle log at 25 Hz
/// with 3 s horizons: its peak memory (kB).
fn predict_peak_kb(dir: &Path, rows: usize) -> u64 {
    let (log, spec) = circle(dir, rows, 25.0);
    let vehicle = vehicle();
    let mut predict = Command::new(assert_cmd::cargo::cargo_bin("cosim"));
    predict
        .arg("predict")
        .arg(&vehicle)
        .arg(&log)
        .arg("--spec")
        .arg(&spec)
        .arg("--horizon")
        .arg("3")
        .arg("-o")
        .arg(dir.join(format!("out_{rows}")));
    common::peak_rss_kb(predict, std::time::Duration::from_millis(20))
}

/// A 10⁶-row log (11.1 h at 25 Hz) through `cosim predict` with horizons
/// in under 100 MB, and within 8 MB of a 10⁴-row log's peak. Held in
/// memory, the 10⁶ rows took 600 B a row for the log and 1.1 kB a row for
/// the 50 Hz simulated trace: 1.7 GB. Streamed, what grows is one f64 per
/// 3 s horizon per model (13 333 windows, 0.1 MB each), and the allocator's
/// noise.
#[test]
#[ignore = "a 10⁶-row log: about two minutes in release on 2 cores"]
fn predict_memory_is_flat_in_the_log_length() {
    let dir = tempfile::tempdir().unwrap();
    let short = predict_peak_kb(dir.path(), 10_000);
    let long = predict_peak_kb(dir.path(), 1_000_000);
    assert_flat("predict", short, long);
}

/// `cosim calibrate` of the Hunter SE's steering gain on a `rows`-row
/// circle log at 100 Hz (a quarter of the simulated time of 25 Hz: each of
/// the calibration's evaluations is a whole open-loop run), one Nelder–Mead
/// iteration: its peak memory (kB).
fn calibrate_peak_kb(dir: &Path, rows: usize) -> u64 {
    let (log, spec) = circle(dir, rows, 100.0);
    let file = dir.join("calibrate.ron");
    let text = format!(
        "Calibration(scenario: {:?}, free: [(field: \"log.steering.gain\", min: 0.8, max: 1.2, start: 1.0)], max_evaluations: 1)",
        vehicle().display().to_string()
    );
    std::fs::write(&file, text).unwrap();
    let mut calibrate = Command::new(assert_cmd::cargo::cargo_bin("cosim"));
    calibrate
        .arg("calibrate")
        .arg(&file)
        .arg("--logs")
        .arg(&log)
        .arg("--spec")
        .arg(&spec)
        .arg("-q")
        .arg("-o")
        .arg(dir.join(format!("calibrated_{rows}")));
    common::peak_rss_kb(calibrate, std::time::Duration::from_millis(20))
}

/// As [`predict_memory_is_flat_in_the_log_length`] for `cosim calibrate`:
/// a 10⁶-row log in under 100 MB, within 8 MB of a 10⁴-row log's peak.
/// In memory the calibration held the log (600 B a row) and each
/// evaluation's trace (0.28 kB a row at 100 Hz): 0.9 GB.
#[test]
#[ignore = "a 10⁶-row log calibrated: minutes in release on 2 cores"]
fn calibrate_memory_is_flat_in_the_log_length() {
    let dir = tempfile::tempdir().unwrap();
    let short = calibrate_peak_kb(dir.path(), 10_000);
    let long = calibrate_peak_kb(dir.path(), 1_000_000);
    assert_flat("calibrate", short, long);
}

/// The memory tests' bound: a 10⁶-row log's peak (`long_kb`) under 100 MB
/// and within 8 MB of a 10⁴-row log's (`short_kb`), printed first.
fn assert_flat(command: &str, short_kb: u64, long_kb: u64) {
    eprintln!("peak RSS of cosim {command}: {short_kb} kB (10⁴ rows), {long_kb} kB (10⁶ rows)");
    assert!(long_kb < 100 * 1024, "10⁶ rows took {long_kb} kB");
    assert!(
        long_kb < short_kb + 8 * 1024,
        "memory grows with the log: {short_kb} kB for 10⁴ rows, {long_kb} kB for 10⁶"
    );
}
