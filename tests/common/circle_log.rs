//! A long, synthetic log for the streaming tests and the predict bench
//! (included by path in `benches/predict.rs`): the rear-axle midpoint of
//! the Hunter SE on a circle, written row by row so that a log of any
//! length costs no memory to make.

use std::io::Write;
use std::path::Path;

/// The columns of [`write_circle_log`], for the Hunter SE's wheelbase.
pub const SPEC: &str = r#"LogSpec(
    header: true,
    time: (column: Name("t_s"), format: Seconds),
    x: Name("x_m"),
    y: Name("y_m"),
    yaw: (column: Name("yaw_rad"), unit: Rad),
    steering: (column: Name("steer_rad"), unit: Rad),
    vehicle: (geometry: Ackermann(wheelbase_m: 0.55)),
    reference: Offset(x_m: 0.0, y_m: 0.0),
    differentiator: LocalPolynomial(window_s: 0.5, order: 3),
    steady: (whole_log: true),
)
"#;

/// A log of `rows` rows at `rate_hz` of the rear-axle midpoint on a
/// circle of R = 3 m at 1 m/s (yaw wrapped to ±π, the steering command the
/// ideal Ackermann angle atan(L/R)), written row by row.
pub fn write_circle_log(path: &Path, rows: usize, rate_hz: f64) {
    let (r, v, l) = (3.0_f64, 1.0_f64, 0.55_f64);
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    writeln!(out, "t_s,x_m,y_m,yaw_rad,steer_rad").unwrap();
    let steer = (l / r).atan();
    for i in 0..rows {
        let t = i as f64 / rate_hz;
        let phi = v * t / r;
        let yaw = cosim::kinematics::wrap_angle(phi);
        writeln!(
            out,
            "{t:.3},{:.6},{:.6},{yaw:.6},{steer:.6}",
            r * phi.sin(),
            r * (1.0 - phi.cos())
        )
        .unwrap();
    }
}
