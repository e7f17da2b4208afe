//! Steady-state theory for the three geometries with linear tyres: the
//! linear bicycle model (Gillespie 1992, ch. 6) and its two-frame and
//! double-Ackermann counterparts, derived in tests/physics_steady_state.rs.
//! For all three the axle forces split m·a_y by the CG position,
//! F_f = m a_y x / L and F_r = m a_y (L − x)/L (x: CG ahead of the rear axle),
//! each slip angle is F / C_axle, and the radius is R = (L + K V²)/(nγ) with
//! K = (m/L)(x/C_f − (L − x)/C_r), n = 2 for ES and 1 otherwise.

use crate::kinematics::geometry::GeometryKind;

/// Predicted steady state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// Rear slip α (rad).
    pub alpha_rad: f64,
    /// Front slip β (rad).
    pub beta_rad: f64,
    /// Radius of the rear-axle midpoint (m).
    pub radius_m: f64,
}

/// The prediction for a vehicle of mass `m` (kg), wheelbase `l` (m), CG `x`
/// ahead of the rear axle (m), axle cornering stiffnesses `cf`, `cr` (N/rad),
/// at measured lateral acceleration `ay` (m/s²), speed `v` (m/s) and steering `gamma` (rad).
#[allow(clippy::too_many_arguments)]
pub fn linear_steady_state(
    kind: GeometryKind,
    m: f64,
    l: f64,
    x: f64,
    cf: f64,
    cr: f64,
    ay: f64,
    v: f64,
    gamma: f64,
) -> Prediction {
    // ES: the wheel forces are normal to wheels at ±γ, so their body-lateral
    // parts carry a cos γ.
    let tilt = if kind == GeometryKind::Explicit {
        gamma.cos()
    } else {
        1.0
    };
    let f_front = m * ay * x / l / tilt;
    let f_rear = m * ay * (l - x) / l / tilt;
    let k = understeer_gradient(m, l, x, cf, cr);
    let n = if kind == GeometryKind::Explicit {
        2.0
    } else {
        1.0
    };
    Prediction {
        alpha_rad: f_rear / cr,
        beta_rad: f_front / cf,
        radius_m: (l + k * v * v) / (n * gamma),
    }
}

/// The understeer gradient K = (m/L)(x/C_f − (L − x)/C_r) (rad per m/s²;
/// Gillespie 1992, eq. 6-15) of a vehicle of mass `m` (kg), wheelbase `l`
/// (m), CG `x` ahead of the rear axle (m), axle stiffnesses `cf`, `cr` (N/rad).
pub fn understeer_gradient(m: f64, l: f64, x: f64, cf: f64, cr: f64) -> f64 {
    (m / l) * (x / cf - (l - x) / cr)
}
