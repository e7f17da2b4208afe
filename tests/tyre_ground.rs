//! Wheel–ground physics against theory: the relaxation length's lag in a
//! step steer, the σ → 0 limit, a cross-slope held at constant heading, the
//! rough floor's seed, and bad tyre and ground parameters.
//!
//! The vehicle is the reference car of `tests/exact_steady_state.rs`
//! (1500 kg, 2500 kg·m², L = 2.6 m, CG 1.43 m ahead of the rear axle, track
//! 1.5 m) with linear tyres of 50 and 60 kN/rad per tyre, driven through the
//! library (`cosim::pipeline::build`), each step sampled.

use cosim::scenario::parse;
use cosim::trace::Sample;

const G: f64 = 9.81;
const M: f64 = 1500.0;
const IZ: f64 = 2500.0;
const L: f64 = 2.6;
const X_CG: f64 = 1.43;
const CF: f64 = 50_000.0;
const CR: f64 = 60_000.0;

/// The reference car's scenario with `tyres` (front, rear), `terrain`,
/// `driver` and `extra` vehicle fields.
fn car(
    name: &str,
    tyres: (&str, &str),
    extra: &str,
    terrain: &str,
    driver: &str,
    duration: f64,
) -> String {
    format!(
        r#"Scenario(
    name: "{name}",
    duration_s: {duration:?},
    dt_s: 0.001,
    vehicle: (
        geometry: Ackermann(wheelbase_m: {L:?}),
        track_m: 1.5,
        body: (mass_kg: {M:?}, yaw_inertia_kgm2: {IZ:?}, cg_from_axle_m: {X_CG:?}),
        front_tyre: {ft},
        rear_tyre: {rt},
        drive: Rear,
        max_drive_force_n: 8000.0,
        steering_rate_degps: 360.0,
        {extra}
    ),
    terrain: {terrain},
    driver: {driver},
)"#,
        ft = tyres.0,
        rt = tyres.1,
    )
}

fn linear(c: f64, sigma: f64) -> String {
    format!("Linear(cornering_stiffness_n_per_rad: {c:?}, relaxation_length_m: {sigma:?})")
}

/// Every step's sample of a scenario.
fn simulate(text: &str) -> Vec<Sample> {
    let s = parse(text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    let mut sim = cosim::pipeline::build(&s);
    (0..s.steps())
        .map(|i| {
            sim.step()
                .unwrap_or_else(|e| panic!("{}: step {i}: {e}", s.name()))
        })
        .collect()
}

// ---------------------------------------------------------------------------
// Relaxation length
// ---------------------------------------------------------------------------

const V: f64 = 10.0;
const STEER_DEG: f64 = 1.0;
const STEER_AT_S: f64 = 0.5;
const RAMP_S: f64 = 0.01;

/// A 1° step steer (a 10 ms ramp at 0.5 s) at 10 m/s with relaxation
/// length σ on every tyre.
fn step_steer(sigma: f64) -> Vec<Sample> {
    let driver = format!(
        "(steering: ProfileDeg([(0.0, 0.0), ({STEER_AT_S:?}, 0.0), ({:?}, {STEER_DEG:?})]), speed: Constant({V:?}))",
        STEER_AT_S + RAMP_S
    );
    simulate(&car(
        "step_steer",
        (&linear(CF, sigma), &linear(CR, sigma)),
        "",
        "(default_mu: 1.0)",
        &driver,
        4.0,
    ))
}

/// The linear single-track model with first-order tyre lag (Pacejka 2006,
/// §7.2; Schramm, Hiller & Bardini, *Vehicle Dynamics*, 2014, §10): lateral
/// velocity v and yaw rate r of the CG at constant speed u, axle forces
/// lagging C·slip by τ = σ/u,
///   m (v̇ + u r) = F_f + F_r,  I ṙ = a F_f − b F_r,
///   τ Ḟ_f = C_f (δ − (v + a r)/u) − F_f,  τ Ḟ_r = C_r (−(v − b r)/u) − F_r,
/// with a = L − x (CG to front axle), b = x, δ the step steer's ramp; RK4 at
/// 0.1 ms. σ = 0 takes the forces at once. The yaw rate at each ms.
fn single_track(sigma: f64) -> Vec<f64> {
    let (a, b) = (L - X_CG, X_CG);
    let (cf, cr) = (2.0 * CF, 2.0 * CR);
    let u = V;
    let tau = sigma / u;
    let delta = |t: f64| (((t - STEER_AT_S) / RAMP_S).clamp(0.0, 1.0)) * STEER_DEG.to_radians();
    let forces = |t: f64, s: [f64; 4]| {
        let (v, r) = (s[0], s[1]);
        [cf * (delta(t) - (v + a * r) / u), cr * (-(v - b * r) / u)]
    };
    let rate = |t: f64, s: [f64; 4]| -> [f64; 4] {
        let target = forces(t, s);
        let (ff, fr) = if tau > 0.0 {
            (s[2], s[3])
        } else {
            (target[0], target[1])
        };
        let lag = |f: f64, target: f64| if tau > 0.0 { (target - f) / tau } else { 0.0 };
        [
            (ff + fr) / M - u * s[1],
            (a * ff - b * fr) / IZ,
            lag(s[2], target[0]),
            lag(s[3], target[1]),
        ]
    };
    let h = 1e-4;
    let mut s = [0.0; 4];
    let mut out = Vec::new();
    for i in 0..40_000 {
        let t = i as f64 * h;
        if i % 10 == 0 {
            out.push(s[1]);
        }
        let add = |s: [f64; 4], k: [f64; 4], f: f64| [0, 1, 2, 3].map(|j| s[j] + f * k[j]);
        let k1 = rate(t, s);
        let k2 = rate(t + h / 2.0, add(s, k1, h / 2.0));
        let k3 = rate(t + h / 2.0, add(s, k2, h / 2.0));
        let k4 = rate(t + h, add(s, k3, h));
        s = [0, 1, 2, 3].map(|j| s[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
    }
    out
}

/// Time (s) after the steer starts at which a yaw-rate series (one value
/// per ms) first reaches `fraction` of its final value.
fn rise(yaw: &[f64], fraction: f64) -> f64 {
    let last = *yaw.last().unwrap();
    let i = yaw.iter().position(|&r| r >= fraction * last).unwrap();
    // Linear interpolation between the samples around the crossing.
    let (r0, r1) = (yaw[i - 1], yaw[i]);
    (i - 1) as f64 * 1e-3 + 1e-3 * (fraction * last - r0) / (r1 - r0) - STEER_AT_S
}

/// With σ = 0.5 m at 10 m/s (σ/V = 50 ms) the simulated yaw rate follows
/// the linear single-track model with tyre lag: its 10 %, 50 % and 90 %
/// rise times agree with the model's to 3 ms, with and without relaxation
/// (measured ≤ 1 ms; the simulation differs from the model by the
/// Ackermann wheels, the atan slip and the speed loop). The lag delays the
/// early rise by a fraction of σ/V (it sits inside the yaw loop, so the
/// delay is not σ/V itself: 33 ms at 50 %), and it lowers the yaw damping,
/// so the response overshoots and reaches 90 % sooner than without it.
#[test]
fn step_steer_rise_time_follows_the_relaxation_length() {
    let sigma = 0.5;
    let yaw = |s: &[Sample]| s.iter().map(|x| x.kin.yaw_rate_radps).collect::<Vec<f64>>();
    let (sim0, sim1) = (yaw(&step_steer(0.0)), yaw(&step_steer(sigma)));
    let (mod0, mod1) = (single_track(0.0), single_track(sigma));
    for fraction in [0.1, 0.5, 0.9] {
        let (s0, s1, m0, m1) = (
            rise(&sim0, fraction),
            rise(&sim1, fraction),
            rise(&mod0, fraction),
            rise(&mod1, fraction),
        );
        eprintln!(
            "{:.0} % rise: simulated {:.2} ms (σ = 0) → {:.2} ms (σ = {sigma} m), model {:.2} → {:.2} ms; σ/V = {:.1} ms",
            100.0 * fraction,
            1e3 * s0,
            1e3 * s1,
            1e3 * m0,
            1e3 * m1,
            1e3 * sigma / V
        );
        assert!((s0 - m0).abs() < 3e-3, "σ = 0: {s0} vs {m0}");
        assert!((s1 - m1).abs() < 3e-3, "σ = {sigma}: {s1} vs {m1}");
        let delay = s1 - s0;
        assert!(
            fraction > 0.5 || (delay > 0.3 * sigma / V && delay < sigma / V),
            "delay {delay} s against σ/V = {} s",
            sigma / V
        );
    }
    // The steady yaw rate does not depend on σ (the lag has unit gain): 1e-6.
    let (end0, end1) = (sim0.last().unwrap(), sim1.last().unwrap());
    assert!((end1 / end0 - 1.0).abs() < 1e-6, "{end1} vs {end0}");
}

/// σ → 0 reproduces the instantaneous tyre: the largest yaw-rate
/// difference over the step steer, relative to the steady yaw rate, falls
/// in proportion to σ (first order: implicit Euler of a lag whose τ = σ/V
/// is below the step), and σ = 0 in the file is bit for bit the file
/// without the field.
#[test]
fn vanishing_relaxation_length_reproduces_the_instant_tyre() {
    let base = step_steer(0.0);
    let r_ss = base.last().unwrap().kin.yaw_rate_radps;
    let diff = |sigma: f64| {
        step_steer(sigma)
            .iter()
            .zip(&base)
            .map(|(a, b)| (a.kin.yaw_rate_radps - b.kin.yaw_rate_radps).abs())
            .fold(0.0, f64::max)
            / r_ss
    };
    let (d1, d2) = (diff(1e-2), diff(1e-3));
    eprintln!("largest yaw-rate difference / r_ss: σ = 10 mm {d1:.2e}, σ = 1 mm {d2:.2e}");
    assert!(d1 < 2e-2 && d2 < d1 / 5.0, "{d1:e}, {d2:e}");
    let without = simulate(&car(
        "step_steer",
        (
            &format!("Linear(cornering_stiffness_n_per_rad: {CF:?})"),
            &format!("Linear(cornering_stiffness_n_per_rad: {CR:?})"),
        ),
        "",
        "(default_mu: 1.0)",
        &format!(
            "(steering: ProfileDeg([(0.0, 0.0), ({STEER_AT_S:?}, 0.0), ({:?}, {STEER_DEG:?})]), speed: Constant({V:?}))",
            STEER_AT_S + RAMP_S
        ),
        4.0,
    ));
    assert_eq!(without, base);
}

// ---------------------------------------------------------------------------
// Cross-slope
// ---------------------------------------------------------------------------

/// The car driven along a straight line (pure pursuit, 8 m/s) across a
/// 5° cross-slope that rises to its left, CG height `h`. A 200 m × 2 km
/// patch carries the slope.
fn cross_slope(h: f64) -> Vec<Sample> {
    simulate(&car(
        "cross_slope",
        (&linear(CF, 0.0), &linear(CR, 0.0)),
        &format!("cg_height_m: {h:?},"),
        "(default_mu: 1.0, patches: [(name: \"bank\", mu: 1.0, x_m: 500.0, shape: Rectangle(width_m: 2000.0, height_m: 200.0), cross_slope_deg: 5.0)])",
        "(steering: PurePursuit(path: Polyline([(0.0, 0.0), (1500.0, 0.0)]), lookahead_m: 8.0), speed: Constant(8.0))",
        30.0,
    ))
}

/// At constant heading on a cross-slope φ the tyres hold the downhill pull
/// W sin φ as they would a lateral acceleration g sin φ: with zero yaw rate
/// the moment balance about the CG splits it F_f = W sin φ x/L,
/// F_r = W sin φ (L − x)/L, so the steady slips are α = F_r/(2C_r) (rear)
/// and β = F_f/(2C_f) (front), both pointing uphill; the normal loads sum to
/// W cos φ, and the CG height h moves 2 W sin φ h/t from the uphill to the
/// downhill wheels. The neglected terms are second order in the body's
/// crab angle (ε ≈ α = 0.28°: ε² = 2.3e-5), hence 2e-4 on the slips
/// (measured 4e-5); the load sums are exact up to that crab angle's
/// cosine, 1e-4 (measured < 1e-5).
#[test]
fn cross_slope_is_held_by_the_steady_slip_of_both_axles() {
    let phi = 5f64.to_radians();
    let w = M * G;
    let pull = w * phi.sin();
    let alpha = pull * (L - X_CG) / L / (2.0 * CR);
    let beta = pull * X_CG / L / (2.0 * CF);
    for h in [0.0, 0.55] {
        let samples = cross_slope(h);
        let steady = &samples[20_000..];
        let n = steady.len() as f64;
        let mean = |f: &dyn Fn(&Sample) -> f64| steady.iter().map(f).sum::<f64>() / n;
        let (a, b) = (mean(&|s| s.kin.alpha_rad), mean(&|s| s.kin.beta_rad));
        let yaw = steady
            .iter()
            .map(|s| s.kin.yaw_rate_radps.abs())
            .fold(0.0, f64::max);
        let fz: f64 = mean(&|s| s.wheels.iter().map(|w| w.fz_n).sum());
        // Left wheels (fl, rl) are uphill.
        let shift =
            mean(&|s| s.wheels[1].fz_n + s.wheels[3].fz_n - s.wheels[0].fz_n - s.wheels[2].fz_n);
        eprintln!(
            "h = {h} m: α {:.5}° (theory {:.5}°), β {:.5}° (theory {:.5}°), |yaw rate| ≤ {yaw:.1e} rad/s, ΣF_z {fz:.1} N (W cos φ {:.1}), downhill − uphill {shift:.1} N (theory {:.1})",
            a.to_degrees(),
            alpha.to_degrees(),
            b.to_degrees(),
            beta.to_degrees(),
            w * phi.cos(),
            2.0 * pull * h / 1.5
        );
        // α, β are wheel minus velocity direction: a force towards +y
        // (uphill, the vehicle's left) goes with negative tyre slip, so
        // positive α, β as in a left turn.
        assert!((a / alpha - 1.0).abs() < 2e-4, "α {a} vs {alpha}");
        assert!((b / beta - 1.0).abs() < 2e-4, "β {b} vs {beta}");
        assert!(yaw < 1e-4, "heading not constant: {yaw}");
        assert!((fz / (w * phi.cos()) - 1.0).abs() < 1e-4, "ΣF_z {fz}");
        let theory = 2.0 * pull * h / 1.5;
        assert!(
            (shift - theory).abs() < 1e-4 * w,
            "shift {shift} vs {theory}"
        );
    }
}

// ---------------------------------------------------------------------------
// Rough floor
// ---------------------------------------------------------------------------

fn rough(seed: u64) -> Vec<Sample> {
    simulate(&car(
        "rough",
        (&linear(CF, 0.0), &linear(CR, 0.0)),
        "cg_height_m: 0.55,",
        &format!("(default_mu: 0.8, rough_floor: (seed: {seed}, correlation_length_m: 3.0, mu_relative_std: 0.15, load_relative_std: 0.05))"),
        "(steering: Radius(20.0), speed: Constant(8.0))",
        15.0,
    ))
}

/// The same seed gives the same run bit for bit; another seed another run;
/// and the floor is rough: μ under a wheel varies by about its stated 15 %
/// (a standard deviation along 120 m of one circle, some 40 correlation
/// lengths of a single realisation, so the estimate is within a factor of
/// 2 of it).
#[test]
fn rough_floor_is_seeded() {
    let (a, b, c) = (rough(3), rough(3), rough(4));
    assert_eq!(a, b);
    assert_ne!(a, c);
    let mu: Vec<f64> = a.iter().map(|s| s.wheels[2].mu).collect();
    let mean = mu.iter().sum::<f64>() / mu.len() as f64;
    let std = (mu.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / mu.len() as f64).sqrt();
    eprintln!("μ under rl: mean {mean:.3}, std {std:.3} (stated 0.8 × 0.15 = 0.12)");
    assert!(std > 0.06 && std < 0.24, "{std}");
    assert!(a
        .iter()
        .all(|s| s.wheels.iter().all(|w| w.fz_n.is_finite() && w.mu > 0.0)));
}

// ---------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------

/// Physically impossible tyre and ground parameters exit 2 with
/// FILE:LINE:COL, the field and its valid range.
#[test]
fn impossible_tyre_and_ground_parameters_exit_2() {
    let cases = [
        (
            "front_tyre: Linear(cornering_stiffness_n_per_rad: 50000.0, nominal_load_n: 0.0)",
            "vehicle.front_tyre.nominal_load_n = 0 is outside its valid range (0, 10000000] N",
        ),
        (
            "front_tyre: Fiala(cornering_stiffness_n_per_rad: 50000.0, relaxation_length_m: -0.1)",
            "vehicle.front_tyre.relaxation_length_m = -0.1 is outside its valid range [0, 10] m",
        ),
        (
            "front_tyre: MagicFormula(cornering_stiffness_n_per_rad: 50000.0, b: 10.0, c: 1.3, e: -0.5)",
            "vehicle.front_tyre needs exactly one of cornering_stiffness_n_per_rad",
        ),
        (
            "front_tyre: Linear(cornering_stiffness_n_per_rad: 50000.0, peak_load_ratio: 2.0)",
            "vehicle.front_tyre.peak_load_ratio needs nominal_load_n",
        ),
    ];
    let ground = [
        (
            "(name: \"wall\", mu: 0.5, shape: Circle(radius_m: 5.0), grade_deg: 90.0)",
            "terrain.patches[0].grade_deg = 90 is outside its valid range [-60, 60] deg",
        ),
        (
            "(name: \"bank\", mu: 0.5, shape: Circle(radius_m: 5.0), cross_slope_deg: -75.0)",
            "terrain.patches[0].cross_slope_deg = -75 is outside its valid range [-60, 60] deg",
        ),
        (
            "(name: \"mud\", mu: 0.5, shape: Circle(radius_m: 5.0), rolling_resistance: 0.9)",
            "terrain.patches[0].rolling_resistance = 0.9 is outside its valid range [0, 0.5]",
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    let run = |text: String, expected: &str, line: usize| {
        let file = dir.path().join("bad.ron");
        std::fs::write(&file, &text).unwrap();
        let out = assert_cmd::Command::cargo_bin("cosim")
            .unwrap()
            .arg("check")
            .arg(&file)
            .assert()
            .code(2);
        let err = String::from_utf8_lossy(&out.get_output().stderr).to_string();
        let at = format!("{}:{line}:", file.display());
        assert!(
            err.contains(&at) && err.contains(expected),
            "expected {at}… {expected}, got {err}"
        );
    };
    let rear = format!("rear_tyre: {},", linear(CR, 0.0));
    for (tyre, expected) in cases {
        let text = format!(
            "Scenario(name: \"bad\", vehicle: (geometry: Ackermann(wheelbase_m: 2.6), track_m: 1.5,\n body: (mass_kg: 1500.0, yaw_inertia_kgm2: 2500.0, cg_from_axle_m: 1.43),\n {tyre},\n {rear} max_drive_force_n: 8000.0), driver: (steering: Radius(20.0), speed: Constant(5.0)))"
        );
        run(text, expected, 3);
    }
    for (patch, expected) in ground {
        let text = format!(
            "Scenario(name: \"bad\", vehicle: (geometry: Ackermann(wheelbase_m: 2.6), track_m: 1.5,\n body: (mass_kg: 1500.0, yaw_inertia_kgm2: 2500.0, cg_from_axle_m: 1.43),\n front_tyre: {}, {rear} max_drive_force_n: 8000.0),\n terrain: (patches: [{patch}]),\n driver: (steering: Radius(20.0), speed: Constant(5.0)))",
            linear(CF, 0.0)
        );
        run(text, expected, 4);
    }
    let text = format!(
        "Scenario(name: \"bad\", vehicle: (geometry: Ackermann(wheelbase_m: 2.6), track_m: 1.5,\n body: (mass_kg: 1500.0, yaw_inertia_kgm2: 2500.0, cg_from_axle_m: 1.43),\n front_tyre: {}, {rear} max_drive_force_n: 8000.0),\n terrain: (rough_floor: (correlation_length_m: 0.0)),\n driver: (steering: Radius(20.0), speed: Constant(5.0)))",
        linear(CF, 0.0)
    );
    run(
        text,
        "terrain.rough_floor.correlation_length_m = 0 is outside its valid range (0, 10000] m",
        4,
    );
}
