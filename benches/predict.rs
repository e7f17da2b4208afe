//! `cosim predict` on the AV-21 log (266.6 s at 25 Hz) with the committed
//! vehicle: one open-loop pass, against the same with horizons of 1 s and
//! 3 s (the vehicle restarted from the log's state every H seconds). The
//! horizons should cost less than 2× the single pass (issue: a 3 km lap
//! scored over horizons); the ratio of the two medians is the figure.
//!
//! `predict_long_log`: a synthetic 10⁵-row circle log (4 000 s at 25 Hz)
//! streamed through `predict`, open loop; after it the bench prints its
//! process's peak resident memory (VmHWM), which with the streamed log
//! stays that of a short one (the ignored tests of `tests/streaming.rs`
//! measure it against 10⁶ rows).

use std::path::{Path, PathBuf};

use cosim::measured::predict::{predict, PredictOptions};
use criterion::{criterion_group, criterion_main, Criterion};

#[path = "../tests/common/circle_log.rs"]
mod circle_log;

fn root() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).to_path_buf()
}

fn horizons(c: &mut Criterion) {
    let vehicle = cosim::scenario::load(&root().join("scenarios/logs/av21_vehicle.ron"))
        .expect("committed vehicle is valid");
    let spec = cosim::log::load_spec(&root().join("scenarios/logs/av21.ron"))
        .expect("committed spec is valid");
    let log = vec![root().join("data/iac_av21/putnam_park_run4_2_part1.csv")];
    let mut group = c.benchmark_group("predict_av21");
    group.sample_size(10);
    for (name, horizons_s) in [("open_loop", vec![]), ("horizons_1_3", vec![1.0, 3.0])] {
        let options = PredictOptions {
            horizons_s,
            baseline: None,
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                std::hint::black_box(predict(&vehicle, &log, &spec, &options).expect("predicts"))
            })
        });
    }
    group.finish();
}

/// This process's peak resident memory (kB), from /proc.
fn peak_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn long_log(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let log = dir.path().join("circle.csv");
    circle_log::write_circle_log(&log, 100_000, 25.0);
    let spec_path = dir.path().join("spec.ron");
    std::fs::write(&spec_path, circle_log::SPEC).expect("a temporary file");
    let spec = cosim::log::load_spec(&spec_path).expect("the circle's spec is valid");
    let vehicle = cosim::scenario::load(&root().join("scenarios/logs/hunter_se_vehicle.ron"))
        .expect("committed vehicle is valid");
    let before = peak_kb();
    let mut group = c.benchmark_group("predict_long_log");
    group.sample_size(10);
    group.bench_function("circle_1e5_rows", |b| {
        b.iter(|| {
            let logs = std::slice::from_ref(&log);
            let options = PredictOptions::default();
            std::hint::black_box(predict(&vehicle, logs, &spec, &options).expect("predicts"))
        })
    });
    group.finish();
    if let (Some(a), Some(b)) = (before, peak_kb()) {
        println!("predict_long_log: peak RSS {a} kB before, {b} kB after 10⁵-row predictions");
    }
}

criterion_group!(benches, horizons, long_log);
criterion_main!(benches);
