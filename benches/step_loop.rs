//! The physics step loop of each geometry as `cosim run` drives it: 1000
//! steps per iteration with a sample recorded every 10th step (the default
//! 10 ms output at dt = 1 ms), world construction excluded, as steps/s.

use std::path::Path;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};

const STEPS: u64 = 1000;

fn step_loop(c: &mut Criterion) {
    let mut group = c.benchmark_group("step_loop");
    group.throughput(Throughput::Elements(STEPS));
    for name in [
        "paper_turn_ackermann",
        "paper_turn_articulated",
        "paper_turn_explicit",
        "mine_turn",
    ] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(format!("{name}.ron"));
        let scenario = cosim::scenario::load(&path).expect("committed scenarios are valid");
        group.bench_function(name, |b| {
            b.iter_batched(
                || cosim::pipeline::build(&scenario),
                |mut sim| {
                    for i in 0..STEPS {
                        std::hint::black_box(
                            sim.step_recording(i % 10 == 0).expect("no divergence"),
                        );
                    }
                    sim
                },
                BatchSize::SmallInput,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, step_loop);
criterion_main!(benches);
