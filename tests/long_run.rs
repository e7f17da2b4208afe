//! A long run: one hour of simulated time through `cosim run`, with memory
//! that does not grow with the run's length and a replay that still
//! reproduces the physics path at its end.

use std::path::Path;
use std::process::Command;

/// Peak resident memory (kB) of `cosim run` on `file`
/// (`common::peak_rss_kb`), and the summary it wrote.
fn run_and_watch(file: &Path, out: &Path) -> (u64, String) {
    let mut run = Command::new(assert_cmd::cargo::cargo_bin("cosim"));
    run.arg("run").arg(file).arg("-o").arg(out);
    let peak = crate::common::peak_rss_kb(run, std::time::Duration::from_millis(20));
    let name = file.file_stem().unwrap().to_str().unwrap();
    (
        peak,
        std::fs::read_to_string(out.join(name).join("summary.csv")).unwrap(),
    )
}

fn column(summary: &str, name: &str) -> f64 {
    let mut lines = summary.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    row[header.iter().position(|h| *h == name).unwrap()]
        .parse()
        .unwrap()
}

/// The §5.2 Ackermann turn for 6 minutes and for 1 hour (191 laps), trace
/// every 50 ms. Held in memory, the hour's 72 000 samples would take about
/// 30 MB more than the 6 minutes' 7 200; streamed, the peak memory of the two
/// must differ by less than 8 MB (measured: 1.8 MB and 4.0 MB more for the
/// hour in two runs, allocator and page noise; the bound sits between that
/// and the 30 MB of an in-memory trace).
///
/// The distance is V·t = 3600 m less the start-up: measured 3599.858 m (the
/// slip builds up from the ideal initial state and the speed controller
/// catches up), bound ±0.3 m.
///
/// At the end of the hour the replay of the measured slip is still on the
/// physics path: an integration-consistency check (an identity: eq. (1)
/// holds by construction for cosim's slip angles, up to integration error),
/// that the error does not accumulate over 191 laps. Measured 2.62e-4 m
/// after 3600 m (7e-8); bound 1e-3 m.
#[test]
fn one_hour_run_has_flat_memory_and_a_consistent_replay() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_turn_ackermann.ron"),
    )
    .unwrap();
    let make = |name: &str, duration_s: f64| {
        let text = base
            .replace(
                "name: \"paper_turn_ackermann\"",
                &format!("name: \"{name}\""),
            )
            .replace("duration_s: 18.85", &format!("duration_s: {duration_s:?}"))
            .replace("dt_s: 0.001", "dt_s: 0.002")
            .replace("output_interval_s: 0.01", "output_interval_s: 0.05");
        let path = dir.path().join(format!("{name}.ron"));
        std::fs::write(&path, text).unwrap();
        path
    };
    let (short, long) = (make("six_minutes", 360.0), make("one_hour", 3600.0));
    let out = dir.path().join("out");
    let (peak_short, _) = run_and_watch(&short, &out);
    let (peak_long, summary) = run_and_watch(&long, &out);
    assert!(
        peak_long < peak_short + 8 * 1024,
        "memory grows with the run: {peak_short} kB for 6 min, {peak_long} kB for 1 h"
    );
    let distance = column(&summary, "distance_m");
    let replay = column(&summary, "replay_final_error_m");
    assert!((distance - 3600.0).abs() < 0.3, "distance {distance} m");
    assert!(replay < 1e-3, "replay error {replay} m after {distance} m");
    eprintln!("peak RSS: {peak_short} kB (6 min), {peak_long} kB (1 h); replay error {replay:.3e} m over {distance:.6} m");
}
