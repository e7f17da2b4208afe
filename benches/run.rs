//! `cosim run scenarios/mine_turn.ron` against a bare rapier loop of the
//! same articulated vehicle, and what each stage of the run costs, timed
//! interleaved in one process (each round runs every variant once, in a
//! rotating order) so that the ratios hold on a busy machine.
//!
//! The bare loop is the yardstick of issue #24's third target: the same two
//! rapier bodies and revolute joint (spawned by cosim's own `spawn`, so the
//! bodies are the same), the same dt, sub-steps and number of steps, and
//! the same wheel forces written out by hand against the minimal rapier API
//! — the Fiala brush law with Pacejka's load-sensitive stiffness, the load
//! transfer of the previous step's forces, the μ of the patch under each
//! wheel, rolling resistance, the friction circle and the PI speed loop —
//! with no trace, no sensors, no guard and no analysis. It is checked to
//! end where cosim's run ends (to 1 µm) before anything is timed.
//!
//! The variants, each one `cosim run` of the scenario up to the stage it
//! names:
//!
//! * `bare`: the loop above;
//! * `physics`: cosim's step loop without samples (`step_recording(false)`);
//! * `samples`: the step loop making a sample every 20th step (the file's
//!   50 Hz trace), handed to a closure that drops it (`simulate_while`);
//! * `analysis`: the run in memory, both analysis passes (`run_and_analyse`);
//! * `files`: writing the result folder of that in-memory run (trace.csv,
//!   summary.csv, the plots, report.md: `write_outcome`), alone;
//! * `run`: what `cosim run` does, streamed to its folder in one physics
//!   pass (`run_to_folder`: samples, analysis, spill, trace.csv, plots).
//!
//! `cargo bench --profile release -p cosim-bench --bench run` (rounds:
//! `COSIM_BENCH_ROUNDS`, default 7): `--profile release` links the library
//! and rapier as `cosim run` has them; plain `cargo bench` builds them in
//! the bench profile, at -O1 with debug assertions (docs/performance.md). It prints each variant's median time and its median ratio
//! to `bare` over the rounds, with the smallest and largest.

use std::path::Path;
use std::time::Instant;

use rapier2d_f64::prelude::*;

/// The scenario of the comparison.
const SCENARIO: &str = "scenarios/mine_turn.ron";

/// mine_turn's wheel–ground constants as its file writes them: Fiala tyres
/// of C₀ at the nominal load F_z0 (Pacejka's load law, its peak at twice
/// F_z0), front and rear; the rolling-resistance coefficient; the wet
/// concrete's μ and the two patches (a gravel rectangle and a mud disc).
const FRONT_TYRE: (f64, f64) = (786_000.0, 130_500.0);
const REAR_TYRE: (f64, f64) = (570_000.0, 95_100.0);
const PEAK_LOAD_RATIO: f64 = 2.0;
const ROLLING_RESISTANCE: f64 = 0.02;

/// μ under a point: the mud disc over the gravel band over wet concrete.
#[inline]
fn mu_at(x: f64, y: f64) -> f64 {
    if x * x + (y - 15.0) * (y - 15.0) <= 36.0 {
        0.2
    } else if (x - 14.0).abs() <= 5.0 && y.abs() <= 12.0 {
        0.4
    } else {
        0.55
    }
}

/// The Fiala brush force (N, opposing the slip) at z = tan s, load `fz`,
/// friction `mu`, for a tyre of C₀ at F_z0.
#[inline]
fn fiala(tyre: (f64, f64), z: f64, fz: f64, mu: f64) -> f64 {
    let d = (mu * fz).max(0.0);
    if d == 0.0 {
        return 0.0;
    }
    let r = fz / tyre.1;
    let p2 = PEAK_LOAD_RATIO * PEAK_LOAD_RATIO;
    let k = tyre.0 * r * (p2 + 1.0) / (p2 + r * r);
    let u = k * z.abs() / (3.0 * d);
    let f = if u < 1.0 {
        d * u * (3.0 - u * (3.0 - u)) * z.signum()
    } else {
        d * z.signum()
    };
    -f
}

/// The bare loop's vehicle: a rapier world, the two frames and the hinge,
/// and what the forces remember between steps.
struct Bare {
    world: PhysicsWorld,
    rear: RigidBodyHandle,
    front: RigidBodyHandle,
    /// Per wheel fl, fr, rl, rr: on the front frame, position in its
    /// body, side (+1 left), static load (N).
    wheels: [(bool, Vector, f64, f64); 4],
    /// The previous step's lateral force of each axle (front, rear) and the
    /// longitudinal total, in each axle's body frame (N).
    transfer: (f64, f64, f64),
    integral_m: f64,
    mass_kg: f64,
    max_drive_n: f64,
    target_mps: f64,
    vmin: f64,
    h_over_t: f64,
    h_over_l: f64,
    dt: f64,
    steps: u64,
}

impl Bare {
    fn new(s: &cosim::scenario::Scenario) -> Self {
        let setup = cosim::pipeline::vehicle_setup(s);
        let spec = &setup.spec;
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = s.dt_s();
        world.integration_parameters.num_solver_iterations = s.substeps();
        let b = spec.spawn(&setup.init, &mut world.bodies, &mut world.impulse_joints);
        for h in [b.rear, b.front] {
            world.bodies[h].recompute_mass_properties_from_colliders(&world.colliders);
        }
        let wheels = spec
            .wheels()
            .map(|w| (w.name.starts_with('f'), w.local, w.side, w.fz_static_n));
        // The hand-written tyre is the scenario's.
        for (slip, fz, mu) in [(0.01, 120_000.0, 0.55), (-0.2, 80_000.0, 0.2)] {
            let z = f64::tan(slip);
            for (tyre, model) in [(FRONT_TYRE, spec.front_tyre), (REAR_TYRE, spec.rear_tyre)] {
                let want = model.lateral_force_n(slip, fz, mu);
                assert!((fiala(tyre, z, fz, mu) - want).abs() <= 1e-9 * want.abs());
            }
        }
        let target_mps = match s.driver().speed {
            cosim::physics::SpeedSpec::Constant(v) => v,
            _ => unreachable!("mine_turn drives at a constant speed"),
        };
        let l = spec.geometry.length_m();
        Self {
            world,
            rear: b.rear,
            front: b.front,
            wheels,
            transfer: (0.0, 0.0, 0.0),
            integral_m: 0.0,
            mass_kg: spec.mass_kg(),
            max_drive_n: spec.max_drive_force_n,
            target_mps,
            vmin: spec.min_slip_speed_mps,
            h_over_t: spec.cg_height_m / spec.track_m,
            h_over_l: spec.cg_height_m / l,
            dt: s.dt_s(),
            steps: s.steps(),
        }
    }

    /// One step: the speed loop, the four wheel forces, rapier's step.
    #[inline]
    fn step(&mut self) {
        let bodies = &mut self.world.bodies;
        let (speed, _) = {
            let rb = &bodies[self.rear];
            let p = rb.translation();
            let v = rb.velocity_at_point(p);
            let rot = rb.rotation();
            let along = v.dot(Vector::new(rot.re, rot.im));
            (if along < 0.0 { -v.length() } else { v.length() }, ())
        };
        // The PI speed loop of cosim's default bandwidth (k_p = 2, k_i = 1).
        let e = self.target_mps - speed;
        let trial = self.integral_m + e * self.dt;
        let f = self.mass_kg * (2.0 * e + trial);
        let drive = if f.abs() <= self.max_drive_n {
            self.integral_m = trial;
            f
        } else {
            f.clamp(-self.max_drive_n, self.max_drive_n)
        };
        for h in [self.rear, self.front] {
            bodies[h].reset_forces(false);
            bodies[h].reset_torques(false);
        }
        let (front_fy, rear_fy, fx_total) = self.transfer;
        let mut next = (0.0, 0.0, 0.0);
        for &(on_front, local, side, fz_static) in &self.wheels {
            let handle = if on_front { self.front } else { self.rear };
            let rb = &bodies[handle];
            let rot = *rb.rotation();
            let p = *rb.position() * local;
            let mu = mu_at(p.x, p.y);
            let axle_fy = if on_front { front_fy } else { rear_fy };
            let half = fx_total * self.h_over_l / 2.0;
            let fz = (fz_static - side * axle_fy * self.h_over_t
                + if on_front { -half } else { half })
            .max(0.0);
            let e = Vector::new(rot.re, rot.im);
            let n = Vector::new(-e.y, e.x);
            let v = rb.velocity_at_point(p);
            let (v_long, v_lat) = (v.dot(e), v.dot(n));
            let z = v_lat / v_long.abs().max(self.vmin);
            let fy = fiala(if on_front { FRONT_TYRE } else { REAR_TYRE }, z, fz, mu);
            let rolling = -ROLLING_RESISTANCE * fz * (v_long / self.vmin).clamp(-1.0, 1.0);
            let mut fx = drive / 4.0 + rolling;
            let mut fy = fy;
            let limit = mu * fz;
            let demand = fx.hypot(fy);
            if demand > limit && demand > 0.0 {
                fx *= limit / demand;
                fy *= limit / demand;
            }
            let force = e * fx + n * fy;
            let lateral = -rot.im * force.x + rot.re * force.y;
            if on_front {
                next.0 += lateral;
            } else {
                next.1 += lateral;
            }
            next.2 += rot.re * force.x + rot.im * force.y;
            bodies[handle].add_force_at_point(force, p, true);
        }
        self.transfer = next;
        self.world.step();
    }

    /// The run: steps 0 to `steps`, as cosim takes them (the last only to
    /// read the final state); returns the rear-axle midpoint at the start
    /// of that last step, where cosim's last sample is.
    fn run(mut self) -> (f64, f64) {
        for _ in 0..self.steps {
            self.step();
        }
        let p = self.world.bodies[self.rear].translation();
        self.step();
        (p.x, p.y)
    }
}

fn time(f: impl FnOnce()) -> f64 {
    let t0 = Instant::now();
    f();
    t0.elapsed().as_secs_f64()
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        (xs[n / 2 - 1] + xs[n / 2]) / 2.0
    }
}

fn main() {
    // `cargo bench` passes `--bench`; a filter or `--list` is not supported.
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let s = cosim::scenario::load(&root.join(SCENARIO)).expect("committed scenarios are valid");
    let rounds: usize = std::env::var("COSIM_BENCH_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(7);
    let out = tempfile::tempdir().expect("temp dir");

    // The bare loop ends where cosim's run ends: the same vehicle.
    let end = Bare::new(&s).run();
    let last = cosim::pipeline::simulate(&s).expect("no divergence");
    let last = last.samples.last().expect("samples").kin;
    let gap = (end.0 - last.x_m).hypot(end.1 - last.y_m);
    println!(
        "bare loop ends {gap:.2e} m from cosim's run after {} steps",
        s.steps()
    );
    assert!(gap < 1e-6, "the bare loop is not the same vehicle");

    let outcome = cosim::pipeline::run_and_analyse(&s).expect("mine_turn runs");
    type Variant<'a> = (&'a str, Box<dyn Fn() + 'a>);
    let variants: Vec<Variant> = vec![
        (
            "bare",
            Box::new(|| {
                std::hint::black_box(Bare::new(&s).run());
            }),
        ),
        (
            "physics",
            Box::new(|| {
                let mut sim = cosim::pipeline::build(&s);
                for _ in 0..=s.steps() {
                    std::hint::black_box(sim.step_recording(false).expect("no divergence"));
                }
            }),
        ),
        (
            "samples",
            Box::new(|| {
                cosim::pipeline::simulate_while(&s, |x| {
                    std::hint::black_box(x);
                    true
                })
                .expect("no divergence");
            }),
        ),
        (
            "analysis",
            Box::new(|| {
                std::hint::black_box(cosim::pipeline::run_and_analyse(&s).expect("runs"));
            }),
        ),
        (
            "files",
            Box::new(|| {
                cosim::pipeline::write_outcome(&out.path().join("files"), &s, &outcome)
                    .expect("writes");
            }),
        ),
        (
            "run",
            Box::new(|| {
                cosim::pipeline::run_to_folder(
                    &out.path().join("run"),
                    &s,
                    &cosim::observe::Unobserved,
                )
                .expect("runs");
            }),
        ),
    ];
    let n = variants.len();
    let mut times = vec![Vec::new(); n];
    for round in 0..rounds {
        for k in 0..n {
            let v = (round + k) % n;
            times[v].push(time(&variants[v].1));
        }
    }
    println!(
        "{} steps of {SCENARIO}, {rounds} interleaved rounds; ratio to `bare` per round: median [min, max]",
        s.steps()
    );
    for (v, (name, _)) in variants.iter().enumerate() {
        let ratios: Vec<f64> = (0..rounds).map(|r| times[v][r] / times[0][r]).collect();
        let lo = ratios.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = ratios.iter().copied().fold(0.0, f64::max);
        println!(
            "  {name:<9} {:>7.3} s   {:.3}× [{lo:.3}, {hi:.3}]",
            median(times[v].clone()),
            median(ratios)
        );
    }
}
