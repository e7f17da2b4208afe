//! The three steering geometries of the paper (§3, Fig. 1–3).

use serde::{Deserialize, Serialize};

use super::{KinematicsError, Result};

/// A steering geometry with its lengths, as the paper's bicycle models see it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Geometry {
    /// Ackermann steering (AS, Fig. 1): fixed rear axle, steered front axle.
    Ackermann {
        /// Wheelbase L, front axle to rear axle (m).
        wheelbase_m: f64,
    },
    /// Articulated steering (RS, Fig. 2): two frames joined by a hinge.
    Articulated {
        /// l₁: front axle to hinge (m).
        l1_m: f64,
        /// l₂: hinge to rear axle (m).
        l2_m: f64,
    },
    /// Explicit steering (ES, Fig. 3) in the paper's steady turn: a double
    /// Ackermann, front axle at +γ and rear axle at −γ.
    Explicit {
        /// Wheelbase L, front axle to rear axle (m).
        wheelbase_m: f64,
    },
}

impl Geometry {
    /// Ackermann geometry with wheelbase `wheelbase_m` (m).
    pub fn ackermann(wheelbase_m: f64) -> Result<Self> {
        check_length("wheelbase_m", wheelbase_m)?;
        Ok(Self::Ackermann { wheelbase_m })
    }

    /// Articulated geometry with l₁ (front axle to hinge) and l₂ (hinge to rear axle), in m.
    pub fn articulated(l1_m: f64, l2_m: f64) -> Result<Self> {
        check_length("l1_m", l1_m)?;
        check_length("l2_m", l2_m)?;
        Ok(Self::Articulated { l1_m, l2_m })
    }

    /// Articulated geometry of total length L with length ratio r = l₁/l₂.
    pub fn articulated_with_ratio(length_m: f64, ratio: f64) -> Result<Self> {
        check_length("length_m", length_m)?;
        if !(ratio.is_finite() && ratio > 0.0) {
            return Err(KinematicsError::OutOfRange {
                name: "length_ratio",
                value: ratio,
                valid: "(0, inf)",
            });
        }
        let l2 = length_m / (1.0 + ratio);
        Self::articulated(length_m - l2, l2)
    }

    /// Explicit (double Ackermann) geometry with wheelbase `wheelbase_m` (m).
    pub fn explicit(wheelbase_m: f64) -> Result<Self> {
        check_length("wheelbase_m", wheelbase_m)?;
        Ok(Self::Explicit { wheelbase_m })
    }

    /// The length L between front and rear axle (m); L = l₁ + l₂ for RS.
    pub fn length_m(&self) -> f64 {
        match *self {
            Self::Ackermann { wheelbase_m } | Self::Explicit { wheelbase_m } => wheelbase_m,
            Self::Articulated { l1_m, l2_m } => l1_m + l2_m,
        }
    }

    /// Short name used in files: `ackermann`, `articulated`, `explicit`.
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// The kind of geometry without its lengths.
    pub fn kind(&self) -> GeometryKind {
        match self {
            Self::Ackermann { .. } => GeometryKind::Ackermann,
            Self::Articulated { .. } => GeometryKind::Articulated,
            Self::Explicit { .. } => GeometryKind::Explicit,
        }
    }

    /// Angle of the rear wheels relative to the rear body (rad) at steering
    /// angle γ: −γ for ES (the rear axle of the double Ackermann), 0 for AS
    /// and RS. The rear wheel direction of §3 is θ plus this angle; the front
    /// wheel direction is θ + γ for every geometry (RS: θ₁ = θ + γ).
    pub fn rear_wheel_angle_rad(&self, gamma_rad: f64) -> f64 {
        match self {
            Self::Explicit { .. } => -gamma_rad,
            Self::Ackermann { .. } | Self::Articulated { .. } => 0.0,
        }
    }

    /// The length ratio r = l₁/l₂ of eq. (8); 1 for AS and ES, where it is unused.
    pub fn length_ratio(&self) -> f64 {
        match *self {
            Self::Articulated { l1_m, l2_m } => l1_m / l2_m,
            Self::Ackermann { .. } | Self::Explicit { .. } => 1.0,
        }
    }

    /// True for RS, whose front axle is on a second body.
    pub fn is_articulated(&self) -> bool {
        matches!(self, Self::Articulated { .. })
    }

    /// The same kind of geometry with total length `length_m`, keeping the
    /// articulated length ratio.
    pub fn with_length(&self, length_m: f64) -> Result<Self> {
        match *self {
            Self::Ackermann { .. } => Self::ackermann(length_m),
            Self::Explicit { .. } => Self::explicit(length_m),
            Self::Articulated { l1_m, l2_m } => Self::articulated_with_ratio(length_m, l1_m / l2_m),
        }
    }
}

/// The kind of a steering geometry, as named on the command line and in files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(deny_unknown_fields)]
#[serde(rename_all = "lowercase")]
pub enum GeometryKind {
    /// Ackermann steering (AS).
    Ackermann,
    /// Articulated steering (RS).
    Articulated,
    /// Explicit steering (ES).
    Explicit,
}

impl GeometryKind {
    /// All three, in the paper's order.
    pub const ALL: [GeometryKind; 3] = [Self::Ackermann, Self::Articulated, Self::Explicit];

    /// Short name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ackermann => "ackermann",
            Self::Articulated => "articulated",
            Self::Explicit => "explicit",
        }
    }

    /// The paper's abbreviation: AS, RS, ES.
    pub fn abbreviation(self) -> &'static str {
        match self {
            Self::Ackermann => "AS",
            Self::Articulated => "RS",
            Self::Explicit => "ES",
        }
    }

    /// This kind with total length `length_m` and, for RS, ratio r = l₁/l₂.
    pub fn with_length(self, length_m: f64, ratio: f64) -> Result<Geometry> {
        match self {
            Self::Ackermann => Geometry::ackermann(length_m),
            Self::Articulated => Geometry::articulated_with_ratio(length_m, ratio),
            Self::Explicit => Geometry::explicit(length_m),
        }
    }
}

impl std::fmt::Display for GeometryKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for GeometryKind {
    type Err = KinematicsError;
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "ackermann" | "as" => Ok(Self::Ackermann),
            "articulated" | "rs" => Ok(Self::Articulated),
            "explicit" | "es" => Ok(Self::Explicit),
            other => Err(KinematicsError::UnknownGeometry(other.to_string())),
        }
    }
}

fn check_length(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(KinematicsError::OutOfRange {
            name,
            value,
            valid: "(0, inf) m",
        })
    }
}
