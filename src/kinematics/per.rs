//! Turning radii and the Positioning Error Ratio (§4, §5.1).
//!
//! PER = 1 − R_slip / R_ideal. The radii are those of the rear-axle midpoint
//! in a steady turn (γ̇ = 0), R = V / θ̇ from eq. (1)–(6).

use super::{geometry::GeometryKind, nonzero, Geometry, KinematicsError, Result, SINGULAR_EPS};

/// Ideal radius from eq. (2), (4), (6) (m; signed, positive for γ > 0):
/// AS L cos γ / sin γ; RS (l₁ + l₂ cos γ) / sin γ; ES L cos γ / sin 2γ.
pub fn ideal_radius(geometry: &Geometry, gamma_rad: f64) -> Result<f64> {
    let g = gamma_rad;
    match *geometry {
        Geometry::Ackermann { wheelbase_m: l } => Ok(l * g.cos() / nonzero(g.sin(), "sin(gamma)")?),
        Geometry::Articulated { l1_m, l2_m } => {
            Ok((l1_m + l2_m * g.cos()) / nonzero(g.sin(), "sin(gamma)")?)
        }
        Geometry::Explicit { wheelbase_m: l } => {
            Ok(l * g.cos() / nonzero((2.0 * g).sin(), "sin(2 gamma)")?)
        }
    }
}

/// Slip radius from eq. (1), (3), (5) (m; signed):
/// AS L cos(β − γ) / sin(γ + α − β); RS [l₁ cos β + l₂ cos(β − γ)] / sin(γ + α − β);
/// ES L cos(β − γ) / sin(2γ + α − β).
pub fn slip_radius(
    geometry: &Geometry,
    gamma_rad: f64,
    alpha_rad: f64,
    beta_rad: f64,
) -> Result<f64> {
    let (g, a, b) = (gamma_rad, alpha_rad, beta_rad);
    let (num, den) = slip_terms(geometry, g, a, b);
    Ok(num / den?)
}

/// Numerator and denominator of the slip radius; the denominator is an error
/// where the paper's PER is undefined.
fn slip_terms(geometry: &Geometry, g: f64, a: f64, b: f64) -> (f64, Result<f64>) {
    let straight = |value: f64, term: &'static str| {
        if value.abs() < SINGULAR_EPS {
            Err(KinematicsError::StraightSlipPath { term })
        } else {
            Ok(value)
        }
    };
    match *geometry {
        Geometry::Ackermann { wheelbase_m: l } => (
            l * (b - g).cos(),
            straight((g + a - b).sin(), "sin(gamma + alpha - beta)"),
        ),
        Geometry::Articulated { l1_m, l2_m } => (
            l1_m * b.cos() + l2_m * (b - g).cos(),
            straight((g + a - b).sin(), "sin(gamma + alpha - beta)"),
        ),
        Geometry::Explicit { wheelbase_m: l } => (
            l * (b - g).cos(),
            straight((2.0 * g + a - b).sin(), "sin(2 gamma + alpha - beta)"),
        ),
    }
}

/// PER in the general form of §4 with independent γ, α, β (rad):
/// PER_AS = 1 − cos(β − γ) sin γ / (cos γ sin(γ + α − β)), and likewise for RS and ES.
///
/// Written as the paper writes it — a product, not R_slip / R_ideal — so that it
/// stays defined at γ = 0 where both radii are infinite but their ratio is not.
pub fn per_general(
    geometry: &Geometry,
    gamma_rad: f64,
    alpha_rad: f64,
    beta_rad: f64,
) -> Result<f64> {
    let g = gamma_rad;
    let (slip_num, slip_den) = slip_terms(geometry, g, alpha_rad, beta_rad);
    let slip_den = slip_den?;
    // R_slip / R_ideal = (slip_num / slip_den) · (ideal_den / ideal_num).
    let (ideal_num, ideal_den) = match *geometry {
        Geometry::Ackermann { wheelbase_m: l } => (l * g.cos(), g.sin()),
        Geometry::Articulated { l1_m, l2_m } => (l1_m + l2_m * g.cos(), g.sin()),
        Geometry::Explicit { wheelbase_m: l } => (l * g.cos(), (2.0 * g).sin()),
    };
    let ideal_num = nonzero(ideal_num, "the ideal-radius numerator (cos(gamma))")?;
    Ok(1.0 - slip_num * ideal_den / (ideal_num * slip_den))
}

/// PER in the k-form, eq. (7) AS, (8) RS, (9) ES, with α = k_α γ and β = k_β γ.
///
/// `length_ratio` is r = l₁/l₂ and is used only for RS. The k-form is 0/0 at
/// γ = 0 and returns [`KinematicsError::ZeroSteering`] there; use
/// [`small_angle_limit`] for the limit.
pub fn per_k(
    kind: GeometryKind,
    gamma_rad: f64,
    k_alpha: f64,
    k_beta: f64,
    length_ratio: f64,
) -> Result<f64> {
    let g = gamma_rad;
    if g.abs() < SINGULAR_EPS {
        return Err(KinematicsError::ZeroSteering);
    }
    let cos_g = nonzero(g.cos(), "cos(gamma)")?;
    let straight = |value: f64, term: &'static str| {
        if value.abs() < SINGULAR_EPS {
            Err(KinematicsError::StraightSlipPath { term })
        } else {
            Ok(value)
        }
    };
    let value = match kind {
        GeometryKind::Ackermann => {
            let den = straight(
                (g * (1.0 + k_alpha - k_beta)).sin(),
                "sin(gamma + alpha - beta)",
            )?;
            (g * (k_beta - 1.0)).cos() * g.sin() / (cos_g * den)
        }
        GeometryKind::Articulated => {
            let r = length_ratio;
            if !(r.is_finite() && r > 0.0) {
                return Err(KinematicsError::OutOfRange {
                    name: "length_ratio",
                    value: r,
                    valid: "(0, inf)",
                });
            }
            let den = straight(
                (g * (1.0 + k_alpha - k_beta)).sin(),
                "sin(gamma + alpha - beta)",
            )?;
            let ideal = nonzero(r + g.cos(), "r + cos(gamma)")?;
            (r * (k_beta * g).cos() + (g * (k_beta - 1.0)).cos()) * g.sin() / (ideal * den)
        }
        GeometryKind::Explicit => {
            let den = straight(
                (g * (2.0 + k_alpha - k_beta)).sin(),
                "sin(2 gamma + alpha - beta)",
            )?;
            (g * (k_beta - 1.0)).cos() * (2.0 * g).sin() / (cos_g * den)
        }
    };
    Ok(1.0 - value)
}

/// Small-angle limits of §5.1 (γ → 0, R ≫ L):
/// PER_AS = PER_RS = 1 − 1/(1 + k_α − k_β), PER_ES = 1 − 2/(2 + k_α − k_β).
pub fn small_angle_limit(kind: GeometryKind, k_alpha: f64, k_beta: f64) -> Result<f64> {
    let n = match kind {
        GeometryKind::Ackermann | GeometryKind::Articulated => 1.0,
        GeometryKind::Explicit => 2.0,
    };
    let den = n + k_alpha - k_beta;
    if den.abs() < SINGULAR_EPS {
        return Err(KinematicsError::StraightSlipPath {
            term: "n + k_alpha - k_beta",
        });
    }
    Ok(1.0 - n / den)
}

/// The steering angle γ (rad) that gives the ideal radius `radius_m` (signed;
/// negative turns clockwise), in closed form:
///
/// * AS: γ = atan(L / R).
/// * ES: R = L cos γ / sin 2γ = L / (2 sin γ), so γ = asin(L / 2R); needs |R| ≥ L/2.
/// * RS: R sin γ − l₂ cos γ = l₁, so γ = φ + asin(l₁ / √(R² + l₂²)) with
///   φ = atan2(l₂, R); needs R² + l₂² ≥ l₁².
pub fn steering_for_radius(geometry: &Geometry, radius_m: f64) -> Result<f64> {
    let r = radius_m;
    if !r.is_finite() || r == 0.0 {
        return Err(KinematicsError::OutOfRange {
            name: "radius_m",
            value: r,
            valid: "finite and non-zero (m)",
        });
    }
    let (sign, r) = (r.signum(), r.abs());
    let gamma = match *geometry {
        Geometry::Ackermann { wheelbase_m: l } => (l / r).atan(),
        Geometry::Explicit { wheelbase_m: l } => {
            if r < l / 2.0 {
                return Err(KinematicsError::RadiusUnreachable {
                    radius_m,
                    geometry: "explicit",
                    valid: format!("|R| >= L/2 = {} m", l / 2.0),
                });
            }
            (l / (2.0 * r)).asin()
        }
        Geometry::Articulated { l1_m, l2_m } => {
            let hyp = r.hypot(l2_m);
            if hyp < l1_m {
                return Err(KinematicsError::RadiusUnreachable {
                    radius_m,
                    geometry: "articulated",
                    valid: format!(
                        "|R| >= sqrt(l1^2 - l2^2) = {} m",
                        (l1_m * l1_m - l2_m * l2_m).sqrt()
                    ),
                });
            }
            l2_m.atan2(r) + (l1_m / hyp).asin()
        }
    };
    Ok(sign * gamma)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    /// §5.2: R = 3 m, L = 2 m (RS l₁ = l₂ = 1 m) gives γ_AS = 33.69°,
    /// γ_RS = 36.87°, γ_ES = 19.47°. The paper prints two decimals, so the
    /// exact values must round to them: within 0.005° (measured 6.8e-5°,
    /// 1.0e-4° and 1.2e-3°).
    #[test]
    fn paper_section_5_2_steering_angles() {
        let cases = [
            (Geometry::ackermann(2.0).unwrap(), 33.69),
            (Geometry::articulated(1.0, 1.0).unwrap(), 36.87),
            (Geometry::explicit(2.0).unwrap(), 19.47),
        ];
        for (geom, printed_deg) in cases {
            let deg = steering_for_radius(&geom, 3.0).unwrap().to_degrees();
            assert!(
                (deg - printed_deg).abs() <= 0.005,
                "{}: {deg} vs {printed_deg}",
                geom.name()
            );
        }
    }

    proptest! {
        /// The closed-form steering angle inverts the ideal radius: only
        /// rounding separates them (measured at most 5.1e-16 relative over
        /// 300 000 random cases; bound 5e-15).
        #[test]
        fn steering_for_radius_inverts_ideal_radius(r in 1.5f64..200.0, l in 0.5f64..3.0, ratio in 0.3f64..3.0, sign in prop::bool::ANY) {
            let r = if sign { r } else { -r };
            for geom in [Geometry::ackermann(l).unwrap(), Geometry::articulated_with_ratio(l, ratio).unwrap(), Geometry::explicit(l).unwrap()] {
                // RS cannot reach R² + l₂² < l₁² (l₁ > l₂): the error must say so.
                let g = match steering_for_radius(&geom, r) {
                    Ok(g) => g,
                    Err(KinematicsError::RadiusUnreachable { .. }) => {
                        let reachable = match geom {
                            Geometry::Articulated { l1_m, l2_m } => r.hypot(l2_m) >= l1_m,
                            _ => true,
                        };
                        prop_assert!(!reachable, "{}: R = {r} is reachable", geom.name());
                        continue;
                    }
                    Err(e) => return Err(TestCaseError::fail(format!("{}: {e}", geom.name()))),
                };
                let back = ideal_radius(&geom, g).unwrap();
                prop_assert!((back - r).abs() <= 5e-15 * r.abs(), "{}: {back} vs {r}", geom.name());
            }
        }

        /// The k-form (7)–(9) equals the general form with α = k_α γ, β = k_β γ.
        /// Different algebra, same value: measured at most 1.9e-13 of 1 + |PER|
        /// over 300 000 random cases, the largest next to ES's singular
        /// point sin(2γ + α − β) = 0 where |PER| reaches hundreds; bound 2e-12.
        #[test]
        fn k_form_equals_general_form(g in 0.01f64..1.2, ka in 0.0f64..0.7, kb in 0.0f64..0.7, l in 0.5f64..4.0, ratio in 0.25f64..4.0) {
            for kind in GeometryKind::ALL {
                let geom = kind.with_length(l, ratio).unwrap();
                let general = per_general(&geom, g, ka * g, kb * g);
                let k = per_k(kind, g, ka, kb, ratio);
                match (general, k) {
                    (Ok(a), Ok(b)) => prop_assert!((a - b).abs() < 2e-12 * (1.0 + a.abs()), "{kind}: {a} vs {b}"),
                    (Err(_), Err(_)) => {}
                    (a, b) => prop_assert!(false, "{kind}: {a:?} vs {b:?}"),
                }
            }
        }

        /// PER = 1 − R_slip / R_ideal from the two radii: measured at most
        /// 4.4e-16 of 1 + |PER| over 300 000 random cases; bound 5e-15.
        #[test]
        fn per_is_one_minus_radius_ratio(g in 0.05f64..1.2, a in -0.3f64..0.3, b in -0.3f64..0.3) {
            for kind in GeometryKind::ALL {
                let geom = kind.with_length(2.0, 1.0).unwrap();
                if let (Ok(rs), Ok(ri), Ok(per)) = (slip_radius(&geom, g, a, b), ideal_radius(&geom, g), per_general(&geom, g, a, b)) {
                    prop_assert!((1.0 - rs / ri - per).abs() < 5e-15 * (1.0 + per.abs()));
                }
            }
        }
    }

    /// γ → 0 approaches the closed-form limits of §5.1. The k-form's leading
    /// correction is O(γ²), so at γ = 1e-4 rad the gap is ~1e-8 (measured
    /// 1.01e-8 at most); bound 3e-8. The printed closed forms agree to
    /// 6.7e-16 relative; bound 4e-15.
    #[test]
    fn small_angle_limits() {
        let r = 1.0;
        for (ka, kb) in [(0.6619, 0.1662), (0.1662, 0.6619), (0.3, 0.3), (0.0, 0.7)] {
            for kind in GeometryKind::ALL {
                let limit = small_angle_limit(kind, ka, kb).unwrap();
                let near = per_k(kind, 1e-4, ka, kb, r).unwrap();
                assert!(
                    (near - limit).abs() < 3e-8,
                    "{kind} {ka} {kb}: {near} vs {limit}"
                );
            }
        }
        // The printed closed forms themselves, for the LHD percentages.
        assert_relative_eq!(
            small_angle_limit(GeometryKind::Ackermann, 0.6619, 0.1662).unwrap(),
            1.0 - 1.0 / 1.4957,
            max_relative = 4e-15
        );
        assert_relative_eq!(
            small_angle_limit(GeometryKind::Explicit, 0.6619, 0.1662).unwrap(),
            1.0 - 2.0 / 2.4957,
            max_relative = 4e-15
        );
    }

    /// Where the paper's term vanishes the library says so instead of
    /// returning inf or NaN.
    #[test]
    fn undefined_points_are_errors() {
        let as_ = Geometry::ackermann(2.0).unwrap();
        let es = Geometry::explicit(2.0).unwrap();
        // γ + α − β = 0.
        assert!(matches!(
            per_general(&as_, 0.3, 0.0, 0.3),
            Err(KinematicsError::StraightSlipPath { .. })
        ));
        // 2γ + α − β = 0 for ES.
        assert!(matches!(
            per_general(&es, 0.2, 0.0, 0.4),
            Err(KinematicsError::StraightSlipPath { .. })
        ));
        // γ = 0 in the k-form.
        assert_eq!(
            per_k(GeometryKind::Ackermann, 0.0, 0.5, 0.1, 1.0),
            Err(KinematicsError::ZeroSteering)
        );
        // k_α − k_β = −1: the slip path is straight at any γ.
        assert!(per_k(GeometryKind::Articulated, 0.3, 0.0, 1.0, 1.0).is_err());
        assert!(steering_for_radius(&es, 0.5).is_err());
    }
}
