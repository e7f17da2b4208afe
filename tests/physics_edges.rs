//! Edge physics: start from rest, stop to rest, path following.

mod common;

use common::scenario;
use cosim::simulate::simulate;

fn car(steering: &str, speed: &str, start: &str, duration_s: f64) -> String {
    format!(
        r#"Scenario(
    name: "edge",
    duration_s: {duration_s},
    dt_s: 0.001,
    vehicle: (
        geometry: Ackermann(wheelbase_m: 2.6),
        track_m: 1.5,
        body: (mass_kg: 1500.0, yaw_inertia_kgm2: 2500.0, cg_from_axle_m: 1.43),
        front_tyre: Fiala(cornering_stiffness_n_per_rad: 50000.0),
        rear_tyre: Fiala(cornering_stiffness_n_per_rad: 60000.0),
        drive: Rear,
        max_drive_force_n: 6000.0,
    ),
    terrain: (default_mu: 0.8),
    driver: (steering: {steering}, speed: {speed}),
    start: {start},
)"#
    )
}

/// From rest to 3 m/s and back to rest in a 10° turn: every sample finite,
/// the speed follows the profile, and the stop is a smooth decay, not a
/// chatter. At a standstill the slip-speed floor makes each tyre a lateral
/// damper of C_α / v_min (τ = m v_min / ΣC ≈ 3 ms), and the speed
/// controller (k_p = 2/s, k_i = 1/s², critically damped with τ = 1 s)
/// leaves a creep of a few mm/s — measured: 4 mm/s of reverse creep 1 s
/// after the stop, where α reads 180° — that decays monotonically. The test
/// asserts that decay (no sign change of dv/dt from 1.5 s after the stop,
/// sampled every 0.1 s) and a residual below 0.5 mm/s after 8 s.
#[test]
fn start_from_rest_and_stop_to_rest_without_chatter() {
    let text = car(
        "AngleDeg(10.0)",
        "Profile([(0.0, 0.0), (1.0, 0.0), (5.0, 3.0), (12.0, 3.0), (16.0, 0.0)])",
        "(x_m: 0.0, y_m: 0.0, heading_deg: 0.0, speed_mps: 0.0)",
        24.0,
    );
    let trace = simulate(&scenario(&text)).unwrap();
    for (i, s) in trace.samples.iter().enumerate() {
        let k = s.kin;
        for v in [
            k.x_m,
            k.y_m,
            k.theta_rad,
            k.v_mps,
            k.alpha_rad,
            k.beta_rad,
            k.yaw_rate_radps,
            s.lat_accel_mps2,
        ] {
            assert!(
                v.is_finite(),
                "sample {i} (t = {} s): non-finite value",
                s.t_s
            );
        }
    }
    let moving_max = trace
        .samples
        .iter()
        .map(|s| s.kin.v_mps)
        .fold(0.0, f64::max);
    assert!((moving_max - 3.0).abs() < 0.15, "reached {moving_max} m/s");
    let stopped: Vec<(f64, f64)> = trace
        .samples
        .iter()
        .filter(|s| s.t_s >= 17.5)
        .step_by(10)
        .map(|s| (s.t_s, s.kin.v_mps))
        .collect();
    for w in stopped.windows(2) {
        assert!(
            w[1].1 <= w[0].1 + 1e-9,
            "speed rises from {:?} to {:?} while stopped",
            w[0],
            w[1]
        );
    }
    let last = stopped.last().unwrap().1;
    assert!(last < 5e-4, "still moving at {last} m/s 8 s after the stop");
}

/// Pure pursuit keeps the rear axle on a 20 m circle at 5 m/s: after the
/// first half lap the distance from the circle stays below 0.15 m. (Pure
/// pursuit from the rear axle has a small steady offset, of order
/// L_d²/(8R) = 0.1 m at L_d = 4 m, plus the slip.)
#[test]
fn pure_pursuit_follows_a_circle() {
    let text = car(
        "PurePursuit(path: Circle(x_m: 0.0, y_m: 0.0, radius_m: 20.0, ccw: true), lookahead_m: 4.0)",
        "Constant(5.0)",
        "(x_m: 0.0, y_m: -21.0, heading_deg: 0.0)",
        40.0,
    );
    let trace = simulate(&scenario(&text)).unwrap();
    let worst = trace
        .samples
        .iter()
        .filter(|s| s.t_s > 12.0)
        .map(|s| (s.kin.x_m.hypot(s.kin.y_m) - 20.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.15, "off the circle by {worst} m");
}
