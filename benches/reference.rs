//! The yardstick of the step loop's speed: a hand-written semi-implicit
//! Euler integration of the same four-wheel car as
//! `scenarios/paper_turn_ackermann.ron` (400 kg, 160 kg·m², L = 2 m, track
//! 1.2 m, linear tyres of 7850 N/rad clamped at μF_z, μ = 0.8, rear drive,
//! the slip floor v_min = 0.5 m/s, the friction circle, a P speed control),
//! measured in the same process as cosim's batched rapier step
//! (`batch/ackermann_x32`) so that the two can be compared as a ratio on a
//! busy machine. It is a benchmark only, never the simulator: rapier
//! integrates every vehicle cosim simulates.
//!
//! After criterion's figures it prints the ratios of issue #24, timed
//! interleaved in this process ([`ratios`]): the 128-run sweep per core
//! against this Euler, the sweep's two-thread scaling, and the two-thread
//! scaling of the Euler itself (the host's ceiling). Run it as
//! `cargo bench --profile release -p cosim-bench --bench reference`, so that
//! the library and rapier are the release build `cosim sweep` runs (plain
//! `cargo bench` builds them in the bench profile: -O1, debug assertions).

use std::path::Path;
use std::time::Instant;

use criterion::{criterion_group, Criterion, Throughput};

/// Steps per iteration. `cosim sweep` reads this bench's criterion record
/// to state its speed against it and takes an iteration to be 1000 steps.
const STEPS: u64 = 1000;

/// State of the reference car: rear-axle-midpoint frame, CG velocity (m/s),
/// yaw θ (rad) and yaw rate ω (rad/s).
#[derive(Clone, Copy)]
struct Car {
    x: f64,
    y: f64,
    theta: f64,
    vx: f64,
    vy: f64,
    omega: f64,
}

const M: f64 = 400.0;
const IZ: f64 = 160.0;
const L: f64 = 2.0;
const HALF_TRACK: f64 = 0.6;
const CG: f64 = 1.0;
const C: f64 = 7850.0;
const MU: f64 = 0.8;
const VMIN: f64 = 0.5;
const G: f64 = 9.81;

fn step(car: &mut Car, gamma: f64, target_v: f64, dt: f64) {
    let (s, c) = car.theta.sin_cos();
    let fz = M * G / 4.0;
    // Ackermann wheel angles (fl, fr), rear wheels straight.
    let tg = gamma.tan();
    let ack = |side: f64| (L * tg).atan2(L - side * HALF_TRACK * tg);
    let wheels = [
        (L, HALF_TRACK, ack(1.0), false),
        (L, -HALF_TRACK, ack(-1.0), false),
        (0.0, HALF_TRACK, 0.0, true),
        (0.0, -HALF_TRACK, 0.0, true),
    ];
    // Speed of the rear-axle midpoint along the body.
    let vr = (car.vx + car.omega * CG * s, car.vy - car.omega * CG * c);
    let speed = (vr.0 * c + vr.1 * s).signum() * vr.0.hypot(vr.1);
    let drive = (M * 2.0 * (target_v - speed)).clamp(-2000.0, 2000.0) / 2.0;
    let (mut fx, mut fy, mut mz) = (0.0, 0.0, 0.0);
    for (wx, wy, delta, driven) in wheels {
        // Wheel position relative to the CG, in the world.
        let (rx, ry) = ((wx - CG) * c - wy * s, (wx - CG) * s + wy * c);
        let (vx, vy) = (car.vx - car.omega * ry, car.vy + car.omega * rx);
        let (sd, cd) = (car.theta + delta).sin_cos();
        let (v_long, v_lat) = (vx * cd + vy * sd, -vx * sd + vy * cd);
        let slip = v_lat.atan2(v_long.abs().max(VMIN));
        let lat = -(C * slip).clamp(-MU * fz, MU * fz);
        let long = if driven { drive } else { 0.0 };
        let scale = (MU * fz / long.hypot(lat)).min(1.0);
        let (fl, ft) = (long * scale, lat * scale);
        let (wfx, wfy) = (fl * cd - ft * sd, fl * sd + ft * cd);
        fx += wfx;
        fy += wfy;
        mz += rx * wfy - ry * wfx;
    }
    car.vx += fx / M * dt;
    car.vy += fy / M * dt;
    car.omega += mz / IZ * dt;
    car.theta += car.omega * dt;
    car.x += car.vx * dt;
    car.y += car.vy * dt;
}

fn reference(c: &mut Criterion) {
    let mut group = c.benchmark_group("reference");
    group.throughput(Throughput::Elements(STEPS));
    let gamma = (L / 3.0f64).atan();
    group.bench_function("euler_ackermann", |b| {
        b.iter(|| std::hint::black_box(euler_turn(gamma, STEPS)))
    });
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .join("scenarios/paper_turn_ackermann.ron");
    let base = cosim::scenario::load(&path)
        .expect("committed scenarios are valid")
        .edited(|f| f.duration_s = STEPS as f64 * f.dt_s)
        .expect("valid duration");
    let runs: Vec<cosim::scenario::Scenario> = (0..32)
        .map(|i| {
            base.edited(|f| {
                f.driver.speed = cosim::physics::SpeedSpec::Constant(1.0 + 0.01 * i as f64)
            })
            .expect("valid speeds")
        })
        .collect();
    let refs: Vec<&cosim::scenario::Scenario> = runs.iter().collect();
    group.throughput(Throughput::Elements(32 * STEPS));
    group.bench_function("rapier_ackermann_x32", |b| {
        b.iter(|| std::hint::black_box(cosim::pipeline::simulate_batch(&refs)))
    });
    group.finish();
}

/// The hand-written Euler car on its R = 3 m turn at 1 m/s (steering
/// `gamma_rad`, dt 1 ms) for `steps` steps from the turn's steady state:
/// its final position (m).
fn euler_turn(gamma_rad: f64, steps: u64) -> (f64, f64) {
    let mut car = Car {
        x: 0.0,
        y: -3.0,
        theta: 0.0,
        vx: 1.0,
        vy: 0.0,
        omega: 1.0 / 3.0,
    };
    for _ in 0..steps {
        step(&mut car, gamma_rad, 1.0, 1e-3);
    }
    (car.x, car.y)
}

/// Steps/s of the hand-written Euler over `steps` steps on this thread.
fn euler_rate(steps: u64) -> f64 {
    let gamma = (L / 3.0f64).atan();
    let t0 = Instant::now();
    std::hint::black_box(euler_turn(gamma, steps));
    steps as f64 / t0.elapsed().as_secs_f64()
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    (xs[(n - 1) / 2] + xs[n / 2]) / 2.0
}

/// The ratios of issue #24, timed interleaved in this process (each round
/// runs each measurement once, back to back): the whole 128-run sweep of
/// `scenarios/sweeps/ackermann_128.ron` (what `cosim sweep` runs: parsing,
/// batched physics, the streamed analysis, runs.csv) on one thread against
/// the Euler of the same car on one thread, as vehicle-steps/s; the sweep on
/// two threads against one; and the Euler run on two threads at once
/// against one, the ceiling the host's two cores give any two-thread run.
/// Rounds: `COSIM_BENCH_ROUNDS` (default 5); `COSIM_BENCH_ROUNDS=0` skips it.
fn ratios() {
    let rounds: usize = std::env::var("COSIM_BENCH_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(5);
    if rounds == 0 {
        return;
    }
    let file = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .join("scenarios/sweeps/ackermann_128.ron");
    let plan = cosim::sweep::Plan::load(&file).expect("committed sweep is valid");
    let out = tempfile::tempdir().expect("temp dir");
    let sweep = |threads: usize, round: usize| {
        let opts = cosim::sweep::SweepOptions {
            out: out.path().join(format!("j{threads}_{round}")),
            threads,
            shard: None,
            traces: false,
            resume: false,
        };
        let (_, stats) = cosim::sweep::run_sweep(&plan, &opts, &cosim::observe::Unobserved)
            .expect("the sweep runs");
        stats
    };
    let steps = sweep(1, usize::MAX).vehicle_steps;
    let (mut per_core, mut scaling, mut ceiling) = (Vec::new(), Vec::new(), Vec::new());
    let (mut euler, mut j1) = (Vec::new(), Vec::new());
    for round in 0..rounds {
        let e1 = euler_rate(steps);
        let s1 = sweep(1, round);
        let s2 = sweep(2, round);
        let t0 = Instant::now();
        std::thread::scope(|scope| {
            let a = scope.spawn(|| euler_rate(steps));
            let b = scope.spawn(|| euler_rate(steps));
            (a.join().expect("runs"), b.join().expect("runs"))
        });
        let e2 = 2.0 * steps as f64 / t0.elapsed().as_secs_f64();
        let r1 = s1.vehicle_steps as f64 / s1.seconds;
        let r2 = s2.vehicle_steps as f64 / s2.seconds;
        per_core.push(r1 / e1);
        scaling.push(r2 / r1);
        ceiling.push(e2 / e1);
        euler.push(e1);
        j1.push(r1);
    }
    let show = |name: &str, xs: &[f64]| {
        let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().copied().fold(0.0, f64::max);
        println!(
            "  {name:<58} {:.3}× [{lo:.3}, {hi:.3}]",
            median(xs.to_vec())
        );
    };
    println!(
        "ackermann_128 ({steps} vehicle-steps), {rounds} interleaved rounds: median [min, max]"
    );
    println!(
        "  (Euler {:.0} steps/s, sweep -j 1 {:.0} vehicle-steps/s: medians)",
        median(euler),
        median(j1)
    );
    show(
        "sweep per core / Euler (-j 1 over the Euler, one thread)",
        &per_core,
    );
    show("sweep, two threads / one (-j 2 over -j 1)", &scaling);
    show(
        "ceiling: the Euler on two threads at once / on one",
        &ceiling,
    );
}

criterion_group!(benches, reference);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    ratios();
}
