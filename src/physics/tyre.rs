//! Tyre lateral-force models and the friction ellipse.
//!
//! Sign convention (SAE-like, in the wheel frame): the tyre slip angle
//! `s = atan(v_lat / |v_long|)` is the direction of the contact-point velocity
//! relative to the wheel heading, and the lateral force opposes it,
//! `F_y = −f(s)`, with `f` odd and `f'(0) = C_α` (cornering stiffness). The
//! paper's α and β are wheel direction minus velocity direction, that is −s
//! at an axle, so a positive α or β goes with a force towards the turn centre.

use serde::{Deserialize, Serialize};

/// A lateral-force model. All saturate at D = μ·F_z.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum TyreModel {
    /// Linear with saturation: F = C_α·s clamped to ±μF_z (the linear bicycle
    /// model's tyre, Gillespie 1992, §6, with a Coulomb limit).
    Linear {
        /// Cornering stiffness C_α per tyre (N/rad).
        cornering_stiffness_n_per_rad: f64,
    },
    /// Fiala's brush model (Fiala 1954; Pacejka, *Tyre and Vehicle Dynamics*,
    /// 3rd ed., §3.2.3): with z = tan s,
    /// F = C z − C²|z|z/(3μF_z) + C³z³/(27μ²F_z²) for |z| < 3μF_z/C, else ±μF_z.
    Fiala {
        /// Cornering stiffness C_α per tyre (N/rad).
        cornering_stiffness_n_per_rad: f64,
    },
    /// Pacejka's Magic Formula (Pacejka & Bakker 1992):
    /// F = D sin(C atan(B s − E (B s − atan(B s)))) with D = μF_z; the
    /// cornering stiffness is B·C·D.
    MagicFormula {
        /// Stiffness factor B (1/rad).
        b: f64,
        /// Shape factor C (dimensionless).
        c: f64,
        /// Curvature factor E (dimensionless, ≤ 1).
        e: f64,
    },
}

impl TyreModel {
    /// Lateral force (N) for tyre slip angle `slip_rad` (velocity relative to
    /// wheel), normal load `fz_n` (N) and friction `mu`. Opposes the slip.
    pub fn lateral_force_n(&self, slip_rad: f64, fz_n: f64, mu: f64) -> f64 {
        let d = (mu * fz_n).max(0.0);
        if d == 0.0 {
            return 0.0;
        }
        let s = slip_rad;
        let f = match *self {
            Self::Linear {
                cornering_stiffness_n_per_rad: c,
            } => (c * s).clamp(-d, d),
            Self::Fiala {
                cornering_stiffness_n_per_rad: c,
            } => {
                let z = s.tan();
                if z.abs() < 3.0 * d / c {
                    c * z - c * c * z.abs() * z / (3.0 * d) + c.powi(3) * z.powi(3) / (27.0 * d * d)
                } else {
                    d * z.signum()
                }
            }
            Self::MagicFormula { b, c, e } => {
                let bs = b * s;
                d * (c * (bs - e * (bs - bs.atan())).atan()).sin()
            }
        };
        -f
    }

    /// Cornering stiffness ∂|F|/∂s at s = 0 (N/rad) at load `fz_n` and friction `mu`.
    pub fn cornering_stiffness_n_per_rad(&self, fz_n: f64, mu: f64) -> f64 {
        match *self {
            Self::Linear {
                cornering_stiffness_n_per_rad: c,
            }
            | Self::Fiala {
                cornering_stiffness_n_per_rad: c,
            } => c,
            Self::MagicFormula { b, c, .. } => b * c * mu * fz_n,
        }
    }

    /// Short name used in files.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Linear { .. } => "linear",
            Self::Fiala { .. } => "fiala",
            Self::MagicFormula { .. } => "magic_formula",
        }
    }
}

/// Combined slip through the friction ellipse (here a circle of radius μF_z):
/// if the demanded (F_x, F_y) lies outside it, both are scaled down by the
/// same factor onto its edge, keeping the force direction.
pub fn friction_ellipse(fx_n: f64, fy_n: f64, mu: f64, fz_n: f64) -> (f64, f64) {
    let limit = (mu * fz_n).max(0.0);
    let demand = fx_n.hypot(fy_n);
    if demand <= limit || demand == 0.0 {
        (fx_n, fy_n)
    } else {
        let scale = limit / demand;
        (fx_n * scale, fy_n * scale)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const FZ: f64 = 4000.0;

    fn models() -> [TyreModel; 3] {
        [
            TyreModel::Linear {
                cornering_stiffness_n_per_rad: 60_000.0,
            },
            TyreModel::Fiala {
                cornering_stiffness_n_per_rad: 60_000.0,
            },
            // B·C·D = 60 000 N/rad at μ = 1, F_z = 4000 N with C = 1.3.
            TyreModel::MagicFormula {
                b: 60_000.0 / (1.3 * FZ),
                c: 1.3,
                e: -1.0,
            },
        ]
    }

    /// Every model's slope at zero slip is its cornering stiffness. Fiala's
    /// |z|z term makes the central difference's error O(h): C h / (3μF_z)
    /// relative, 5e-9 at h = 1e-9 rad (measured 5.0e-9; Linear exact, Magic
    /// Formula 2e-16); bound 1e-8.
    #[test]
    fn slope_at_zero_is_cornering_stiffness() {
        for m in models() {
            let h = 1e-9;
            let slope =
                -(m.lateral_force_n(h, FZ, 1.0) - m.lateral_force_n(-h, FZ, 1.0)) / (2.0 * h);
            assert_relative_eq!(
                slope,
                m.cornering_stiffness_n_per_rad(FZ, 1.0),
                max_relative = 1e-8
            );
        }
    }

    /// Odd in the slip angle, never beyond μF_z, and saturated at large slip.
    /// All three hold exactly in IEEE arithmetic (tan, atan and sin are odd,
    /// sin ≤ 1, the clamps symmetric), and are measured exact.
    #[test]
    fn odd_bounded_and_saturating() {
        for m in models() {
            for i in -100..=100 {
                let s = i as f64 * 0.01;
                let f = m.lateral_force_n(s, FZ, 0.8);
                assert!(f.abs() <= 0.8 * FZ, "{} at {s}: {f}", m.name());
                assert_eq!(f, -m.lateral_force_n(-s, FZ, 0.8), "{} at {s}", m.name());
            }
        }
        // Linear and Fiala reach μF_z exactly; the Magic Formula peaks at D.
        for m in &models()[..2] {
            assert_eq!(m.lateral_force_n(0.5, FZ, 0.8), -0.8 * FZ);
        }
    }

    /// Fiala saturates exactly at tan s = 3μF_z/C and is continuous there
    /// (the cubic equals μF_z at that point: 3d − 3d + d). 1e-9 rad before
    /// it the cubic is μF_z (1 − ε³), ε ~ 1e-9: equal up to rounding
    /// (measured 2.2e-16, one ulp); bound 2e-15.
    #[test]
    fn fiala_is_continuous_at_full_sliding() {
        let c = 60_000.0;
        let m = TyreModel::Fiala {
            cornering_stiffness_n_per_rad: c,
        };
        let s_sl = (3.0 * 0.5 * FZ / c).atan();
        let below = m.lateral_force_n(s_sl - 1e-9, FZ, 0.5);
        assert_relative_eq!(below, -0.5 * FZ, max_relative = 2e-15);
    }

    /// Scaling onto the circle keeps the direction; measured exact here,
    /// bound 1e-15 (a few ulps of the scale and the hypot).
    #[test]
    fn friction_ellipse_scales_onto_the_limit() {
        let (fx, fy) = friction_ellipse(3000.0, 4000.0, 1.0, 2500.0);
        assert_relative_eq!(fx.hypot(fy), 2500.0, max_relative = 1e-15);
        assert_relative_eq!(fx / fy, 0.75, max_relative = 1e-15);
        assert_eq!(friction_ellipse(100.0, 200.0, 1.0, 2500.0), (100.0, 200.0));
    }
}
