//! Headline figures of validation/transients.md recomputed at reduced size
//! against values derived independently of the simulation.

use std::path::Path;

use cosim::kinematics::GeometryKind;
use cosim::pipeline::simulate;
use cosim::scenario::SteeringFile;
use cosim::validate::transients::{explain, START_S, STEP_RATE_DEGPS};
use cosim::validate::vehicles::VehicleParams;

/// The reference car: m = 1500 kg, L = 2.6 m, CG x = 1.43 m ahead of the
/// rear axle, 100 and 120 kN/rad per axle: K = (m/L)(x/C_f − (L − x)/C_r)
/// (Gillespie 1992, eq. 6-15), written out here rather than taken from the
/// library.
const K: f64 = (1500.0 / 2.6) * (1.43 / 100_000.0 - 1.17 / 120_000.0);
const L: f64 = 2.6;

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = xs.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    s / n as f64
}

/// ISO 7401 step steer at 10 m/s for AS, RS and ES: the yaw rate held at
/// the end equals the linear bicycle model's gain r/γ = n V/(L + K V²)
/// (n = 2 for ES's two steered axles) at the run's mean V and γ over its
/// last 2 s. Measured departures +0.10 % (AS), +0.09 % (RS), 0.00 % (ES):
/// the small-angle model's own O(γ²) error at γ = 6.6° is ~0.4 %; bound 1 %.
/// The AS run is the committed `scenarios/step_steer_ackermann.ron`.
#[test]
fn step_steer_yaw_rate_settles_on_the_bicycle_gain() {
    let v = 10.0;
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/step_steer_ackermann.ron");
    let mut runs = vec![(
        GeometryKind::Ackermann,
        cosim::scenario::load(&file).unwrap(),
    )];
    for (kind, amp) in [
        (GeometryKind::Articulated, 6.56),
        (GeometryKind::Explicit, 3.28),
    ] {
        let steering = SteeringFile::StepSteer {
            amplitude_deg: amp,
            rate_degps: STEP_RATE_DEGPS,
            start_s: START_S,
        };
        let mut p = VehicleParams::car(kind, v, steering);
        p.duration_s = 8.0;
        p.steady_after_s = 0.0;
        runs.push((kind, p.scenario("step").unwrap()));
    }
    for (kind, s) in runs {
        let t = simulate(&s).unwrap();
        let tail: Vec<_> = t.samples.iter().filter(|x| x.t_s >= 6.0).collect();
        let r = mean(tail.iter().map(|x| x.kin.yaw_rate_radps));
        let vm = mean(tail.iter().map(|x| x.kin.v_mps));
        let g = mean(tail.iter().map(|x| x.kin.gamma_rad));
        let n = if kind == GeometryKind::Explicit {
            2.0
        } else {
            1.0
        };
        let bicycle = n * vm * g / (L + K * vm * vm);
        let rel = r / bicycle - 1.0;
        eprintln!("{kind:?}: steady yaw rate {r} rad/s, bicycle {bicycle}, {rel:+.3e}");
        assert!(
            rel.abs() < 0.01,
            "{kind:?}: r = {r}, bicycle {bicycle}, {rel:+e}"
        );
    }
}

/// The explanation of kinematic_replay.md's transient_ackermann figure:
/// the k it fits (t ≥ 16 s, 9 m/s) over the k of the 8° turn at 5 m/s is
/// the bicycle model's k ratio (V₂²/V₁²)(L + K V₁²)/(L + K V₂²) = 3.07
/// (measured 3.05, −0.7 %; bound 5 %), and that 5 m/s k closes the
/// transient to a fraction of ignoring slip (measured 0.124 against
/// 2.860 m; bound: below a fifth) while the committed k doubles it
/// (6.08 m, ratio 2.13; bound 1.5–3).
#[test]
fn fitted_k_of_the_transient_is_the_fast_end_k() {
    let ex = explain().unwrap();
    let bicycle = (81.0 / 25.0) * (L + 25.0 * K) / (L + 81.0 * K);
    let measured = ex.committed.1 .0 / ex.steady_5.1 .0;
    eprintln!(
        "k ratio {measured} vs bicycle {bicycle}; errors {} / {} / {}",
        ex.committed.0, ex.steady_5.0, ex.ideal_m
    );
    assert!(
        (measured / bicycle - 1.0).abs() < 0.05,
        "{measured} vs {bicycle}"
    );
    assert!(
        ex.steady_5.0 < 0.2 * ex.ideal_m,
        "{} vs {}",
        ex.steady_5.0,
        ex.ideal_m
    );
    let doubled = ex.committed.0 / ex.ideal_m;
    assert!((1.5..3.0).contains(&doubled), "{doubled}");
}

/// The committed loader swing (`scenarios/articulation_swing_loader.ron`,
/// 1 m/s, 12 deg/s): over the constant-rate parts the rear frame yaws as
/// eq. (4)'s no-slip kinematics say, θ̇ = (V sin γ − l₁ γ̇)/(l₁ cos γ + l₂)
/// (measured RMS difference 1.3 % of the RMS yaw rate; bound 10 %), and
/// the slip is far below atan(l₁ γ̇ / V) = 21°: mean max(|α|, |β|) 0.17°
/// (ratio 0.008; bound 0.05).
#[test]
fn loader_swing_follows_the_no_slip_kinematics() {
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/articulation_swing_loader.ron");
    let s = cosim::scenario::load(&file).unwrap();
    let (l1, l2) = (1.8, 1.8);
    let (rate, amp) = (12f64.to_radians(), 15f64.to_radians());
    let t = simulate(&s).unwrap();
    let part: Vec<_> = t
        .samples
        .iter()
        .filter(|x| {
            x.t_s > START_S
                && x.kin.gamma_rate_radps.abs() > 0.8 * rate
                && x.kin.gamma_rad.abs() < 0.8 * amp
        })
        .collect();
    assert!(part.len() > 100, "{} constant-rate samples", part.len());
    let ideal = |x: &cosim::trace::Sample| {
        let k = &x.kin;
        (k.v_mps * k.gamma_rad.sin() - l1 * k.gamma_rate_radps) / (l1 * k.gamma_rad.cos() + l2)
    };
    let rms_diff = mean(
        part.iter()
            .map(|x| (x.kin.yaw_rate_radps - ideal(x)).powi(2)),
    )
    .sqrt();
    let rms = mean(part.iter().map(|x| x.kin.yaw_rate_radps.powi(2))).sqrt();
    eprintln!("yaw-rate rms difference {rms_diff} of {rms}");
    assert!(rms_diff < 0.1 * rms, "{rms_diff} of {rms}");
    let expected = mean(
        part.iter()
            .map(|x| (l1 * x.kin.gamma_rate_radps.abs() / x.kin.v_mps).atan()),
    );
    let slip = mean(
        part.iter()
            .map(|x| x.kin.alpha_rad.abs().max(x.kin.beta_rad.abs())),
    );
    eprintln!("slip {slip} rad vs atan(l1 rate / V) {expected} rad");
    assert!(slip < 0.05 * expected, "{slip} vs {expected}");
}

/// A manoeuvre's bad number exits 2 with one `FILE:LINE:COL: message`
/// naming the field and its valid range, as every scenario field does.
#[test]
fn bad_manoeuvre_fields_name_the_field_and_its_range() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let dir = tempfile::tempdir().unwrap();
    for (file, from, to, message) in [
        (
            "sine_steer_explicit.ron",
            "frequency_hz: 1.0",
            "frequency_hz: 50.0",
            "driver.steering.frequency_hz = 50 is outside its valid range [0.01, 10] Hz",
        ),
        (
            "step_steer_ackermann.ron",
            "amplitude_deg: 6.56",
            "amplitude_deg: 60.0",
            "driver.steering.amplitude_deg = 60 deg is beyond the steering lock: valid range [-45, 45] deg",
        ),
        (
            "lane_change_ackermann.ron",
            "vehicle_width_m: 1.7",
            "vehicle_width_m: 0.0",
            "driver.steering.vehicle_width_m = 0 is outside its valid range [0.1, 10] m",
        ),
        (
            "articulation_swing_loader.ron",
            "rate_degps: 12.0, start_s: 1.0",
            "rate_degps: 12.0, start_s: 99.0",
            "driver.steering.start_s = 99 is outside its valid range [0, 9.5] s (0 to duration_s)",
        ),
    ] {
        let text = std::fs::read_to_string(root.join(file)).unwrap();
        assert!(text.contains(from), "{file}: {from}");
        let path = dir.path().join(file);
        std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
        let out = assert_cmd::Command::cargo_bin("cosim")
            .unwrap()
            .arg("check")
            .arg(&path)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{file}");
        let err = String::from_utf8_lossy(&out.stderr);
        let line = text.lines().position(|l| l.contains(from)).unwrap() + 1;
        assert!(
            err.contains(&format!("{}:{line}:", path.display())) && err.contains(message),
            "{file}: {err}"
        );
    }
}
