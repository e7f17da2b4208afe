//! Shared helpers of the integration tests.
#![allow(dead_code)]

pub mod circle_log;
pub mod mutate;
pub mod steady_state;

use cosim::analysis::steady_part;
use cosim::scenario::{parse, Scenario};
use cosim::trace::Sample;

/// Parses scenario text, panicking with the located message on error.
pub fn scenario(text: &str) -> Scenario {
    parse(text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// Means over the steady part.
pub struct Steady {
    pub alpha_rad: f64,
    pub beta_rad: f64,
    pub gamma_rad: f64,
    pub v_mps: f64,
    pub yaw_rate_radps: f64,
    pub lat_accel_mps2: f64,
}

impl Steady {
    /// Radius of the rear-axle midpoint's path, V / θ̇ (m).
    pub fn radius_m(&self) -> f64 {
        self.v_mps / self.yaw_rate_radps
    }
}

pub fn steady(samples: &[Sample], after_s: f64) -> Steady {
    let s = steady_part(samples, after_s);
    let n = s.len() as f64;
    let m = |f: &dyn Fn(&Sample) -> f64| s.iter().map(f).sum::<f64>() / n;
    Steady {
        alpha_rad: m(&|x| x.kin.alpha_rad),
        beta_rad: m(&|x| x.kin.beta_rad),
        gamma_rad: m(&|x| x.kin.gamma_rad),
        v_mps: m(&|x| x.kin.v_mps),
        yaw_rate_radps: m(&|x| x.kin.yaw_rate_radps),
        lat_accel_mps2: m(&|x| x.lat_accel_mps2),
    }
}

/// A mid-size car (Gillespie's example proportions) with linear tyres and no
/// load transfer, steered at a fixed γ, for the steady-state tests.
/// `geometry` is a RON geometry; `bodies` the RON body fields;
/// `tyres_n_per_rad` the front and rear per-tyre cornering stiffness.
pub fn linear_vehicle(
    geometry: &str,
    bodies: &str,
    drive: &str,
    tyres_n_per_rad: (f64, f64),
    steering: &str,
    speed: f64,
    dt: f64,
) -> String {
    let (cf, cr) = tyres_n_per_rad;
    format!(
        r#"Scenario(
    name: "steady",
    duration_s: 30.0,
    dt_s: {dt},
    output_interval_s: 0.01,
    vehicle: (
        geometry: {geometry},
        track_m: 1.5,
        {bodies}
        front_tyre: Linear(cornering_stiffness_n_per_rad: {cf}),
        rear_tyre: Linear(cornering_stiffness_n_per_rad: {cr}),
        drive: {drive},
        max_drive_force_n: 8000.0,
        max_steering_deg: 40.0,
    ),
    terrain: (default_mu: 1.0),
    driver: (steering: {steering}, speed: Constant({speed})),
)"#
    )
}

/// The cosim binary.
pub fn cosim() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("cosim").unwrap()
}

/// Every scenario file of `scenarios/`, sorted.
pub fn scenario_files() -> Vec<std::path::PathBuf> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    v.sort();
    v
}

/// `cosim check FILE`, which must exit 2; its stderr.
pub fn check_fails(path: &std::path::Path) -> String {
    let out = cosim()
        .arg("check")
        .arg(path)
        .assert()
        .code(2)
        .get_output()
        .stderr
        .clone();
    String::from_utf8(out).unwrap()
}

/// Byte ranges of the numeric literals of a RON text, outside comments and strings.
pub fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    i += 1;
                }
                i += 1;
            }
            c if c.is_ascii_digit()
                || (c == b'-' && b.get(i + 1).is_some_and(|d| d.is_ascii_digit())) =>
            {
                let prev_ident = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
                let start = i;
                i += 1;
                while i < b.len() && (b[i].is_ascii_digit() || b"._eE+-".contains(&b[i])) {
                    i += 1;
                }
                if !prev_ident {
                    out.push((start, i));
                }
            }
            _ => i += 1,
        }
    }
    out
}

/// A refusal must be one line `FILE:LINE:COL: message`.
pub fn assert_located(msg: &str, file: &std::path::Path, what: &str) {
    assert!(!msg.contains('\n'), "{what}: more than one line: {msg}");
    let rest = msg
        .strip_prefix(&format!("{}:", file.display()))
        .unwrap_or_else(|| panic!("{what}: not FILE:LINE:COL: {msg}"));
    let parts: Vec<&str> = rest.splitn(3, ':').collect();
    assert!(
        parts.len() == 3
            && parts[0].parse::<usize>().is_ok()
            && parts[1].parse::<usize>().is_ok()
            && parts[2].starts_with(' '),
        "{what}: no LINE:COL: in {msg}"
    );
}

/// A trace.csv as a log (`t_s,x_m,y_m,yaw_deg,steer_deg`): the rear-axle
/// pose and γ sampled at `rate_hz`, with seeded white noise of `sigma_m`
/// on x and y and `sigma_deg` on the heading (Box–Muller; none where the
/// σ is 0, and the cell is then copied as the trace wrote it).
pub fn log_from_trace(trace_csv: &str, rate_hz: f64, sigma_m: f64, sigma_deg: f64) -> String {
    use rand::{Rng, SeedableRng};
    use std::fmt::Write as _;
    let mut rng = rand::rngs::StdRng::seed_from_u64(12);
    let mut gauss = move || {
        let (u, v): (f64, f64) = (rng.random::<f64>().max(1e-300), rng.random());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    };
    let mut noisy = |cell: &str, sigma: f64| {
        if sigma == 0.0 {
            cell.to_string()
        } else {
            (cell.parse::<f64>().unwrap_or(f64::NAN) + sigma * gauss()).to_string()
        }
    };
    let mut lines = trace_csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (it, ix, iy, ith, ig) = (
        at("t_s"),
        at("x_m"),
        at("y_m"),
        at("theta_deg"),
        at("gamma_deg"),
    );
    let mut out = String::from("t_s,x_m,y_m,yaw_deg,steer_deg\n");
    let mut next_t = 0.0;
    for l in lines {
        let c: Vec<&str> = l.split(',').collect();
        let t: f64 = c[it].parse().unwrap();
        if t + 1e-9 >= next_t {
            next_t += 1.0 / rate_hz;
            let (x, y, th) = (
                noisy(c[ix], sigma_m),
                noisy(c[iy], sigma_m),
                noisy(c[ith], sigma_deg),
            );
            let _ = writeln!(out, "{},{x},{y},{th},{}", c[it], c[ig]);
        }
    }
    out
}

/// Peak resident memory (kB) of the process `command` starts, sampled from
/// /proc every `every` until it exits (stdout discarded); panics if it fails.
pub fn peak_rss_kb(mut command: std::process::Command, every: std::time::Duration) -> u64 {
    let mut child = command.stdout(std::process::Stdio::null()).spawn().unwrap();
    let status_path = format!("/proc/{}/status", child.id());
    let mut peak = 0;
    loop {
        if let Ok(text) = std::fs::read_to_string(&status_path) {
            if let Some(kb) = text
                .lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|v| v.parse::<u64>().ok())
            {
                peak = peak.max(kb);
            }
        }
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success(), "{command:?} failed");
            return peak;
        }
        std::thread::sleep(every);
    }
}
