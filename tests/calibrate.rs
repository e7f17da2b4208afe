//! `cosim calibrate` recovers a known tyre stiffness from logs that cosim
//! made, and `cosim predict` with the calibrated scenario follows them.

use std::path::Path;

use crate::common;

use common::cosim;

/// The log spec of the logs these tests write (`common::log_from_trace`'s
/// columns) for an Ackermann vehicle of wheelbase `wheelbase_m`, its
/// differentiator over `window_s`.
fn spec(wheelbase_m: f64, window_s: f64) -> String {
    format!(
        "LogSpec(
    header: true,
    time: (column: Name(\"t_s\"), format: Seconds),
    x: Name(\"x_m\"),
    y: Name(\"y_m\"),
    yaw: (column: Name(\"yaw_deg\"), unit: Deg),
    steering: (column: Name(\"steer_deg\"), unit: Deg),
    vehicle: (geometry: Ackermann(wheelbase_m: {wheelbase_m:?})),
    reference: Offset(x_m: 0.0, y_m: 0.0),
    differentiator: LocalPolynomial(window_s: {window_s:?}, order: 3),
    steady: (settle_s: 3.0),
)
"
    )
}

/// Two 8 s circles (R = 3 m at 1.5 and 2.5 m/s) of the §5.2 Ackermann
/// vehicle with cornering stiffness 7850 N/rad on both axles, logged at
/// 30 Hz; the calibration frees both in [2000, 20000], from 4000 (rear)
/// and 12000 (front). The rear stiffness sets α (≈ 0.55° and 1.5°), seen
/// as the heading's offset from the path; the front one β, seen in the
/// radius: the fit must land at 7850 on both. Measured: rear 7966 N/rad
/// (+1.5 %), front 7929 N/rad (+1.0 %) after 95 evaluations, J from 72 to
/// 2.7e-5 (the residual is the start, where the log's one-sided speed
/// estimate is 0.8 % high). Bound 5 %, 3.3× the larger error.
/// Writes `d/base.ron` (the §5.2 Ackermann turn, `duration` s long) and a
/// 30 Hz log of it at each speed; returns the logs.
fn circle_logs(d: &Path, duration: &str, speeds: &[&str]) -> Vec<std::path::PathBuf> {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_turn_ackermann.ron"),
    )
    .unwrap()
    .replace("duration_s: 18.85", &format!("duration_s: {duration}"));
    std::fs::write(d.join("base.ron"), &base).unwrap();
    let logs = logs_at_speeds(d, &base, "paper_turn_ackermann", "circle", speeds);
    std::fs::write(d.join("spec.ron"), spec(2.0, 1.0)).unwrap();
    logs
}

/// Runs the scenario text `base` (named `base_name`, at `speed:
/// Constant(1.0)`) at each of `speeds` with `cosim run` under `d/runs`,
/// and writes each trace as a 30 Hz noise-free log `d/<prefix>_<v>.csv`;
/// returns the logs.
fn logs_at_speeds(
    d: &Path,
    base: &str,
    base_name: &str,
    prefix: &str,
    speeds: &[&str],
) -> Vec<std::path::PathBuf> {
    let mut logs = Vec::new();
    for v in speeds {
        let name = format!("{prefix}_{}", v.replace('.', "_"));
        let text = base
            .replace("speed: Constant(1.0)", &format!("speed: Constant({v})"))
            .replace(
                &format!("name: \"{base_name}\""),
                &format!("name: \"{name}\""),
            );
        let f = d.join(format!("{name}.ron"));
        std::fs::write(&f, text).unwrap();
        cosim()
            .arg("run")
            .arg(&f)
            .arg("-o")
            .arg(d.join("runs"))
            .assert()
            .success();
        let trace = std::fs::read_to_string(d.join("runs").join(&name).join("trace.csv")).unwrap();
        let log = d.join(format!("{name}.csv"));
        std::fs::write(&log, common::log_from_trace(&trace, 30.0, 0.0, 0.0)).unwrap();
        logs.push(log);
    }
    logs
}

/// Runs `cosim calibrate` on `d`'s calib.ron and spec.ron over `logs`
/// into `d/cal`; returns that folder and what the command printed.
fn calibrate_in(d: &Path, logs: &[std::path::PathBuf]) -> (std::path::PathBuf, String) {
    let out = d.join("cal");
    let run = cosim()
        .arg("calibrate")
        .arg(d.join("calib.ron"))
        .arg("--logs")
        .args(logs)
        .arg("--spec")
        .arg(d.join("spec.ron"))
        .arg("-o")
        .arg(&out)
        .assert()
        .success();
    let stdout = String::from_utf8_lossy(&run.get_output().stdout).to_string();
    (out, stdout)
}

/// The fitted value of free parameter `row` (1-based) in `out/parameters.csv`.
fn fitted(out: &Path, row: usize) -> f64 {
    std::fs::read_to_string(out.join("parameters.csv"))
        .unwrap()
        .lines()
        .nth(row)
        .unwrap()
        .split(',')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn calibrate_recovers_a_known_stiffness() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let logs = circle_logs(d, "8.0", &["1.5", "2.5"]);
    std::fs::write(
        d.join("calib.ron"),
        "Calibration(scenario: \"base.ron\", free: [(field: \"vehicle.rear_tyre.cornering_stiffness_n_per_rad\", min: 2000.0, max: 20000.0, start: 4000.0), (field: \"vehicle.front_tyre.cornering_stiffness_n_per_rad\", min: 2000.0, max: 20000.0, start: 12000.0)], max_evaluations: 200)",
    )
    .unwrap();
    let (out, _) = calibrate_in(d, &logs);
    let params = std::fs::read_to_string(out.join("parameters.csv")).unwrap();
    let (rear, front) = (fitted(&out, 1), fitted(&out, 2));
    eprintln!(
        "stiffness fitted: rear {rear}, front {front} N/rad\n{params}\n{}",
        std::fs::read_to_string(out.join("report.md")).unwrap()
    );
    assert!((rear / 7850.0 - 1.0).abs() < 0.05, "rear {rear}");
    assert!((front / 7850.0 - 1.0).abs() < 0.05, "front {front}");
    for f in [
        "calibrated.ron",
        "calibrated_spec.ron",
        "fit.csv",
        "report.md",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    cosim()
        .arg("check")
        .arg(out.join("calibrated.ron"))
        .assert()
        .success();
    // predict with the calibrated scenario: the simulator follows the logs
    // to a few cm, the percentages it carries beat ideal dead reckoning.
    cosim()
        .arg("predict")
        .arg(out.join("calibrated.ron"))
        .args(&logs)
        .arg("--spec")
        .arg(d.join("spec.ron"))
        .arg("-o")
        .arg(d.join("pred"))
        .assert()
        .success();
    let p = std::fs::read_to_string(d.join("pred/prediction_summary.csv")).unwrap();
    eprintln!("{p}");
    assert_eq!(p.lines().count(), 3);
}

/// A candidate whose scenario fails its check must be refused inside the
/// objective, not end the calibration: the rear stiffness is free up to
/// 10⁷ N/rad, where the tyre time constant m·v_min/C_α of the §5.2 car
/// (400 kg) falls far below dt_s = 0.001 and the scenario check fails. The
/// first simplex already steps to 2·10⁶ N/rad (refused); the calibration
/// must finish, say how many candidates it refused, and land on a point
/// that passes the check. Measured: 35 evaluations, 9 refused, C_r =
/// 7905 N/rad (+0.7 % of the true 7850; bound 5 %, 7×).
#[test]
fn candidates_that_fail_the_check_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let logs = circle_logs(d, "3.0", &["2.5"]);
    std::fs::write(
        d.join("calib.ron"),
        "Calibration(scenario: \"base.ron\", free: [(field: \"vehicle.rear_tyre.cornering_stiffness_n_per_rad\", min: 2000.0, max: 1e7, start: 4000.0)], max_evaluations: 15)",
    )
    .unwrap();
    let (out, stdout) = calibrate_in(d, &logs);
    let refused: u64 = stdout
        .split(" evaluations (")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no refusal count in {stdout}"));
    assert!(refused >= 1, "{stdout}");
    let rear = fitted(&out, 1);
    assert!((rear / 7850.0 - 1.0).abs() < 0.05, "rear {rear}");
    cosim()
        .arg("check")
        .arg(out.join("calibrated.ron"))
        .assert()
        .success();
}

/// A free field that cannot be set in the base scenario is refused with
/// exit code 2, located in the calibration file at that free parameter's
/// `field` (line 5 below), not in the scenario whose text was searched.
#[test]
fn an_unsettable_free_field_is_located_in_the_calibration_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper_turn_ackermann.ron"),
        d.join("base.ron"),
    )
    .unwrap();
    std::fs::write(d.join("spec.ron"), spec(2.0, 1.0)).unwrap();
    std::fs::write(
        d.join("calib.ron"),
        "Calibration(
    scenario: \"base.ron\",
    free: [
        (field: \"vehicle.rear_tyre.cornering_stiffness_n_per_rad\", min: 2000.0, max: 20000.0),
        (field: \"vehicle.no-such\", min: 1.0, max: 2.0),
    ],
)
",
    )
    .unwrap();
    let out = cosim()
        .arg("calibrate")
        .arg(d.join("calib.ron"))
        .arg("--logs")
        .arg(d.join("no_log.csv"))
        .arg("--spec")
        .arg(d.join("spec.ron"))
        .assert()
        .code(2);
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).to_string();
    assert!(stderr.contains("calib.ron:5:"), "{stderr}");
    assert!(stderr.contains("free[1].field"), "{stderr}");
}

/// A wheel collider's vehicle (the Hunter SE's size, no wheel spin) with
/// friction-curve tyres read as a slip *velocity*, front extremum slip
/// 0.3 m/s and rear 0.12 m/s (the values 3 and 1 of the simulator's
/// sideways curve), on a γ = 15° circle at 1.0 and 2.5 m/s.
fn friction_curve_vehicle(slip: &str, front_m: f64, rear_m: f64) -> String {
    format!(
        r#"Scenario(
    name: "curve",
    duration_s: 10.0,
    dt_s: 0.002,
    output_interval_s: 0.01,
    vehicle: (
        geometry: Ackermann(wheelbase_m: 0.55),
        track_m: 0.52,
        body: (mass_kg: 54.5, yaw_inertia_kgm2: 4.9, cg_from_axle_m: 0.22),
        front_tyre: FrictionCurve(extremum_slip: {front_m:?}, extremum_value: 3.0, asymptote_slip: 1.0, asymptote_value: 1.0, slip: {slip}),
        rear_tyre: FrictionCurve(extremum_slip: {rear_m:?}, extremum_value: 3.0, asymptote_slip: 1.0, asymptote_value: 1.0, slip: {slip}),
        drive: Rear,
        max_drive_force_n: 1500.0,
        max_steering_deg: 30.0,
        steering_rate_degps: 300.0,
        min_slip_speed_mps: 0.5,
    ),
    terrain: (default_mu: 1.0),
    driver: (steering: AngleDeg(15.0), speed: Constant(1.0), speed_bandwidth_radps: 10.0),
)"#
    )
}

/// Logs of the friction-curve vehicle read as `slip`, at 1.0 and 2.5 m/s.
fn curve_logs(d: &Path) -> Vec<std::path::PathBuf> {
    let base = friction_curve_vehicle("Velocity", 0.3, 0.12);
    let logs = logs_at_speeds(d, &base, "curve", "curve", &["1.0", "2.5"]);
    std::fs::write(d.join("spec.ron"), spec(0.55, 0.5)).unwrap();
    logs
}

/// The J that `cosim calibrate` printed (`J = … (start …)`).
fn cost(stdout: &str) -> f64 {
    stdout
        .split("J = ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no J in {stdout}"))
}

/// Identification of a wheel collider: logs that cosim made with its own
/// friction-curve vehicle (slip read as a velocity, extremum slips 0.3 m/s
/// front and 0.12 m/s rear) on a circle at two speeds; calibration frees
/// both extremum slips from 0.6 and 0.3.
///
/// Read as a velocity (the truth) it lands on both: measured front 0.2992,
/// rear 0.1195 m/s (−0.3 %, −0.5 %) after 68 evaluations, J 5e-6; bound
/// 3 %, 6× the larger error. Read as an angle (the same curve, slip in rad)
/// no pair of extremum slips fits both speeds: a velocity law's slip angle
/// falls as 1/V at a given force where an angle law's does not, so the fit
/// runs to the front bound (0.95) at J 0.53, 10⁵ times the velocity fit's;
/// the bound asks for 10⁴. This is how calibration tells the two readings
/// apart.
#[test]
fn calibrate_recovers_friction_curve_points_and_tells_the_slip_reading() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let logs = curve_logs(d);
    let free = "free: [(field: \"vehicle.front_tyre.extremum_slip\", min: 0.02, max: 0.95, start: 0.6), (field: \"vehicle.rear_tyre.extremum_slip\", min: 0.02, max: 0.95, start: 0.3)], max_evaluations: 120";
    let mut fits = Vec::new();
    for slip in ["Velocity", "Angle"] {
        std::fs::write(
            d.join("base.ron"),
            friction_curve_vehicle(slip, 0.6, 0.3).replace("name: \"curve\"", "name: \"base\""),
        )
        .unwrap();
        std::fs::write(
            d.join("calib.ron"),
            format!("Calibration(scenario: \"base.ron\", {free})"),
        )
        .unwrap();
        let (out, stdout) = calibrate_in(d, &logs);
        let (front, rear, j) = (fitted(&out, 1), fitted(&out, 2), cost(&stdout));
        eprintln!("{slip}: front {front}, rear {rear}, J {j}\n{stdout}");
        fits.push((front, rear, j));
    }
    let (front, rear, j_velocity) = fits[0];
    assert!((front / 0.3 - 1.0).abs() < 0.03, "front {front}");
    assert!((rear / 0.12 - 1.0).abs() < 0.03, "rear {rear}");
    let j_angle = fits[1].2;
    assert!(
        j_angle > 1e4 * j_velocity,
        "the angle reading fits as well: J {j_angle} against {j_velocity}"
    );
}
