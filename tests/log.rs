//! `cosim log`: log specs are checked like scenarios, bad logs are refused
//! with their file and row, a cosim-made log gives back the slip angles
//! that the physics produced, and the committed Hunter SE logs all read.

use crate::common;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use assert_cmd::Command;

fn cosim() -> Command {
    Command::cargo_bin("cosim").unwrap()
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A spec for logs with a header `t_s,x_m,y_m,yaw_deg,steer_deg`.
fn spec(window_s: f64, settle_s: f64) -> String {
    format!(
        "LogSpec(
    header: true,
    time: (column: Name(\"t_s\"), format: Seconds),
    x: Name(\"x_m\"),
    y: Name(\"y_m\"),
    yaw: (column: Name(\"yaw_deg\"), unit: Deg),
    steering: (column: Name(\"steer_deg\"), unit: Deg),
    vehicle: (geometry: Ackermann(wheelbase_m: 2.0)),
    reference: Offset(x_m: 0.0, y_m: 0.0),
    differentiator: LocalPolynomial(window_s: {window_s}, order: 3),
    steady: (settle_s: {settle_s}),
)
"
    )
}

fn column(csv: &str, row: usize, name: &str) -> f64 {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == name).unwrap();
    lines
        .nth(row)
        .unwrap()
        .split(',')
        .nth(i)
        .unwrap()
        .parse()
        .unwrap()
}

fn log_fails(dir: &Path, log_text: &str) -> String {
    let spec_path = dir.join("spec.ron");
    std::fs::write(&spec_path, spec(0.5, 0.0)).unwrap();
    let log = dir.join("bad.csv");
    std::fs::write(&log, log_text).unwrap();
    let out = cosim()
        .arg("log")
        .arg(&log)
        .arg("--spec")
        .arg(&spec_path)
        .arg("-o")
        .arg(dir.join("out"))
        .assert()
        .code(2)
        .get_output()
        .clone();
    String::from_utf8(out.stderr).unwrap()
}

/// A good small log: a straight line at 1 m/s sampled at 10 Hz.
fn good_rows(n: usize) -> Vec<String> {
    (0..n)
        .map(|i| {
            let t = i as f64 * 0.1;
            format!("{t},{t},0,0,0")
        })
        .collect()
}

fn with_header(rows: &[String]) -> String {
    format!("t_s,x_m,y_m,yaw_deg,steer_deg\n{}\n", rows.join("\n"))
}

/// Each kind of bad log exits 2 with `FILE:LINE: message`; the line is that
/// of the offending row (line 1 is the header, so row i of `good_rows` is
/// line i + 2).
#[test]
fn bad_logs_name_their_file_and_row() {
    let dir = tempfile::tempdir().unwrap();
    let name = dir.path().join("bad.csv").display().to_string();
    let mut rows = good_rows(40);
    rows[20] = rows[19].clone();
    let e = log_fails(dir.path(), &with_header(&rows));
    assert!(
        e.contains(&format!("{name}:22: time 1.900000 s repeats")),
        "{e}"
    );

    let mut rows = good_rows(40);
    rows[20] = "1.5,2.0,0,0,0".into();
    let e = log_fails(dir.path(), &with_header(&rows));
    assert!(e.contains(&format!("{name}:22: time goes back")), "{e}");

    let mut rows = good_rows(40);
    rows.iter_mut().skip(30).enumerate().for_each(|(i, r)| {
        let t = 5.0 + i as f64 * 0.1;
        *r = format!("{t},{t},0,0,0");
    });
    let e = log_fails(dir.path(), &with_header(&rows));
    assert!(e.contains(&format!("{name}:32: a gap of 2.100 s")), "{e}");

    let mut rows = good_rows(40);
    rows[7] = "0.7,NaN,0,0,0".into();
    let e = log_fails(dir.path(), &with_header(&rows));
    assert!(
        e.contains(&format!("{name}:9: column 2 (x) is \"NaN\"")),
        "{e}"
    );

    let mut rows = good_rows(40);
    rows[8] = "0.8,0.8,0".into();
    let e = log_fails(dir.path(), &with_header(&rows));
    assert!(
        e.contains(&format!("{name}:10: the row has 3 columns")),
        "{e}"
    );

    let e = log_fails(dir.path(), &with_header(&good_rows(5)));
    assert!(
        e.contains(&format!("{name}:6: the log has 5 data rows: at least 10")),
        "{e}"
    );

    let e = log_fails(
        dir.path(),
        &format!(
            "t_s,x_m,y_m,heading_deg,steer_deg\n{}\n",
            good_rows(40).join("\n")
        ),
    );
    assert!(
        e.contains(&format!(
            "{name}:1: no column named \"yaw_deg\" (spec field yaw.column)"
        )),
        "{e}"
    );
}

/// A bad spec exits 2 with `FILE:LINE:COL:` at the field and its range.
#[test]
fn bad_specs_are_located() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("good.csv");
    std::fs::write(&log, with_header(&good_rows(40))).unwrap();
    for (from, to, expect) in [
        (
            "window_s: 0.5",
            "window_s: -1.0",
            ":10:37: differentiator.window_s = -1 is outside its valid range (0, 60] s",
        ),
        (
            "unit: Deg),\n    steering",
            "unit: Grad),\n    steering",
            ":6:",
        ),
        (
            "Name(\"x_m\")",
            "Index(0)",
            ":4:5: x = 0 is outside its valid range [1, 10000]",
        ),
    ] {
        let text = spec(0.5, 0.0).replace(from, to);
        assert_ne!(text, spec(0.5, 0.0), "{from}");
        let path = dir.path().join("spec.ron");
        std::fs::write(&path, &text).unwrap();
        let out = cosim()
            .arg("log")
            .arg(&log)
            .arg("--spec")
            .arg(&path)
            .arg("-o")
            .arg(dir.path().join("out"))
            .assert()
            .code(2)
            .get_output()
            .clone();
        let e = String::from_utf8(out.stderr).unwrap();
        assert!(e.contains(&format!("{}{expect}", path.display())), "{e}");
    }
}

fn write_cosim_log(trace_csv: &str, path: &Path, rate_hz: f64, sigma_m: f64, sigma_deg: f64) {
    std::fs::write(
        path,
        common::log_from_trace(trace_csv, rate_hz, sigma_m, sigma_deg),
    )
    .unwrap();
}

/// `cosim log` on a log that cosim wrote — the rear-axle pose of a
/// `cosim run` trace at 30 Hz with seeded white noise (σ = 2 mm, 0.05°) —
/// recovers the steady α and β that the physics measured.
///
/// The run is the paper's §5.2 turn (R = 3 m, V = 1 m/s): α ≈ 0.25°,
/// β ≈ 0.28°. The differentiator (1 s window, degree 3) is unbiased on the
/// circle (degree 2 reads the speed 0.27 % low, which tilts β by 0.07°:
/// measured on the noise-free log), and the noise averages over the ~9
/// independent windows of the 9.4 s steady part. Measured: |Δα| = 0.007°,
/// |Δβ| = 0.011°, |ΔPER| = 2.4e-4. Bounds: 0.05° and 2e-3, within 10× of those.
#[test]
fn a_cosim_made_log_gives_back_the_true_slip() {
    let dir = tempfile::tempdir().unwrap();
    let scen = root().join("scenarios/paper_turn_ackermann.ron");
    cosim()
        .arg("run")
        .arg(&scen)
        .arg("-o")
        .arg(dir.path())
        .assert()
        .success();
    let run = dir.path().join("paper_turn_ackermann");
    let truth = std::fs::read_to_string(run.join("summary.csv")).unwrap();
    let log = dir.path().join("made.csv");
    write_cosim_log(
        &std::fs::read_to_string(run.join("trace.csv")).unwrap(),
        &log,
        30.0,
        0.002,
        0.05,
    );
    // The run's steady part starts at half its 18.85 s.
    let spec_path = dir.path().join("spec.ron");
    std::fs::write(&spec_path, spec(1.0, 18.85 / 2.0)).unwrap();
    let out = dir.path().join("logs");
    cosim()
        .arg("log")
        .arg(&log)
        .arg("--spec")
        .arg(&spec_path)
        .arg("-o")
        .arg(&out)
        .assert()
        .success();
    let got = std::fs::read_to_string(out.join("log_summary.csv")).unwrap();
    let d = |n: &str| (column(&got, 0, n) - column(&truth, 0, n)).abs();
    eprintln!(
        "Δα = {:.4}°, Δβ = {:.4}°, ΔPER = {:.2e}",
        d("alpha_mean_deg"),
        d("beta_mean_deg"),
        d("per_measured")
    );
    assert!(
        column(&truth, 0, "alpha_mean_deg") > 0.1,
        "the run has slip to recover"
    );
    assert!(d("alpha_mean_deg") < 0.05, "α");
    assert!(d("beta_mean_deg") < 0.05, "β");
    assert!(d("per_measured") < 2e-3, "PER");
    for f in [
        "log_trace.csv",
        "report.md",
        "paths.svg",
        "slip.svg",
        "errors.svg",
        "k.svg",
    ] {
        assert!(out.join("made").join(f).exists(), "{f}");
    }
}

/// The committed spec reads all 35 Hunter SE logs, and the first look of
/// data/hunter_se/README.md holds: at throttle 0.2 (0.006 g at γ = 6°) the
/// PER is between −0.21 and −0.18 for every steering angle.
#[test]
fn the_hunter_se_spec_reads_every_log() {
    let dir = tempfile::tempdir().unwrap();
    let mut logs: Vec<PathBuf> = std::fs::read_dir(root().join("data/hunter_se"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    logs.sort();
    assert_eq!(logs.len(), 35);
    cosim()
        .arg("log")
        .args(&logs)
        .arg("--spec")
        .arg(root().join("scenarios/logs/hunter_se.ron"))
        .arg("-o")
        .arg(dir.path())
        .assert()
        .success();
    let s = std::fs::read_to_string(dir.path().join("log_summary.csv")).unwrap();
    assert_eq!(s.lines().count(), 36, "a row per log");
    for (i, line) in s.lines().skip(1).enumerate() {
        if line.starts_with("skidpad_ccw_t_0_2") {
            let per = column(&s, i, "per_measured");
            assert!((-0.21..=-0.18).contains(&per), "{line}");
        }
    }
}

/// A long log streams: the peak memory of `cosim log` on 200 000 rows is
/// within 15 MB of that on 20 000 (held in memory the 180 000 more samples
/// with their models would take > 50 MB). The brief's 10⁶ rows:
/// `cargo test --release --test integration log:: -- --ignored`.
#[test]
fn a_long_log_streams() {
    long_log(20_000, 200_000, 15_000);
}

/// The 10⁶-row version of [`a_long_log_streams`].
#[test]
#[ignore]
fn a_million_row_log_streams() {
    long_log(20_000, 1_000_000, 15_000);
}

fn long_log(small: usize, large: usize, slack_kb: u64) {
    let dir = tempfile::tempdir().unwrap();
    let spec_path = dir.path().join("spec.ron");
    std::fs::write(&spec_path, spec(0.5, 10.0)).unwrap();
    let mut peaks = Vec::new();
    for n in [small, large] {
        let log = dir.path().join(format!("long_{n}.csv"));
        let mut text = String::with_capacity(n * 40);
        text.push_str("t_s,x_m,y_m,yaw_deg,steer_deg\n");
        let (r, v, rate) = (10.0, 2.0, 30.0);
        for i in 0..n {
            let t = i as f64 / rate;
            let a = v * t / r;
            let _ = writeln!(
                text,
                "{t:.4},{:.5},{:.5},{:.4},11.31",
                r * a.sin(),
                r - r * a.cos(),
                a.to_degrees()
            );
        }
        std::fs::write(&log, text).unwrap();
        let mut log_cmd = std::process::Command::new(assert_cmd::cargo::cargo_bin("cosim"));
        log_cmd
            .arg("log")
            .arg(&log)
            .arg("--spec")
            .arg(&spec_path)
            .arg("-o")
            .arg(dir.path().join("out"));
        peaks.push(common::peak_rss_kb(
            log_cmd,
            std::time::Duration::from_millis(10),
        ));
    }
    eprintln!(
        "peak RSS: {} kB at {small} rows, {} kB at {large} rows",
        peaks[0], peaks[1]
    );
    assert!(peaks[1] < peaks[0] + slack_kb, "{peaks:?}");
}
