//! `cosim predict` streams its logs: peak memory does not grow with a
//! log's length (`measured::stream`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common;

/// The columns of [`write_circle_log`], for the Hunter SE's wheelbase.
const SPEC: &str = r#"LogSpec(
    header: true,
    time: (column: Name("t_s"), format: Seconds),
    x: Name("x_m"),
    y: Name("y_m"),
    yaw: (column: Name("yaw_rad"), unit: Rad),
    steering: (column: Name("steer_rad"), unit: Rad),
    vehicle: (geometry: Ackermann(wheelbase_m: 0.55)),
    reference: Offset(x_m: 0.0, y_m: 0.0),
    differentiator: LocalPolynomial(window_s: 0.5, order: 3),
    steady: (whole_log: true),
)
"#;

/// A log of `rows` rows at 25 Hz of the rear-axle midpoint on a circle of
/// R = 3 m at 1 m/s (yaw wrapped to ±π, the steering command the ideal
/// Ackermann angle atan(L/R)), written row by row.
fn write_circle_log(path: &Path, rows: usize) {
    let (r, v, l) = (3.0_f64, 1.0_f64, 0.55_f64);
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    writeln!(out, "t_s,x_m,y_m,yaw_rad,steer_rad").unwrap();
    let steer = (l / r).atan();
    for i in 0..rows {
        let t = i as f64 / 25.0;
        let phi = v * t / r;
        let yaw = cosim::kinematics::wrap_angle(phi);
        writeln!(
            out,
            "{t:.2},{:.6},{:.6},{yaw:.6},{steer:.6}",
            r * phi.sin(),
            r * (1.0 - phi.cos())
        )
        .unwrap();
    }
}

/// `cosim predict` of the Hunter SE on a `rows`-row circle log with 3 s
/// horizons: its peak memory (kB).
fn predict_peak_kb(dir: &Path, rows: usize) -> u64 {
    let log: PathBuf = dir.join(format!("circle_{rows}.csv"));
    write_circle_log(&log, rows);
    let spec = dir.join("spec.ron");
    std::fs::write(&spec, SPEC).unwrap();
    let vehicle = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/logs/hunter_se_vehicle.ron");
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
    common::peak_rss_kb(predict)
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
    eprintln!("peak RSS of cosim predict: {short} kB (10⁴ rows), {long} kB (10⁶ rows)");
    assert!(long < 100 * 1024, "10⁶ rows took {long} kB");
    assert!(
        long < short + 8 * 1024,
        "memory grows with the log: {short} kB for 10⁴ rows, {long} kB for 10⁶"
    );
}
