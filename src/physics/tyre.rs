//! Tyre lateral-force models, their load-dependent cornering stiffness, and
//! the friction ellipse.
//!
//! Sign convention (SAE-like, in the wheel frame): the tyre slip angle
//! `s = atan(v_lat / |v_long|)` is the direction of the contact-point velocity
//! relative to the wheel heading, and the lateral force opposes it,
//! `F_y = −f(s)`, with `f` odd and `f'(0) = C_α(F_z)` (cornering stiffness). The
//! paper's α and β are wheel direction minus velocity direction, that is −s
//! at an axle, so a positive α or β goes with a force towards the turn centre.
//!
//! A model is a force law ([`ForceLaw`]: linear-saturating, Fiala brush,
//! Magic Formula) times a stiffness law ([`StiffnessLaw`]: constant, or
//! Pacejka's load-dependent K_y(F_z)). Every law saturates at D = μ·F_z, and
//! except for the legacy Magic Formula with a fixed B the slope at zero slip
//! does not depend on μ: friction sets the peak, the tyre the stiffness
//! (Pacejka's similarity method, *Tyre and Vehicle Dynamics*, 2nd ed. 2006,
//! §4.2.2: F_y(α; μ) = (μ/μ₀) F_y₀(α_eq) with α_eq = (μ₀/μ)(C_α/C_α₀) α, so
//! the peak scales with μ and the slope is C_α).
//!
//! A game engine's wheel collider is a different kind of law, kept here
//! beside the tyre laws so that a vehicle simulated by one can be
//! identified: [`ForceLaw::FrictionCurve`], force = load × curve(slip) ×
//! stiffness factor, the curve a [`FrictionCurve`] through (0, 0), an
//! extremum and an asymptote, and the slip read either as a slip velocity
//! (m/s) or as a slip angle ([`LateralSlip`]). Its stiffness is not a
//! cornering stiffness and does not follow the load law.

/// Cornering stiffness C_α as a function of normal load (and, for the legacy
/// Magic Formula, friction).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StiffnessLaw {
    /// C_α (N/rad) whatever the load: the linear bicycle model's tyre
    /// (Gillespie 1992, §6).
    Constant(f64),
    /// Pacejka's load law (MF 5.2; Pacejka 2006, eq. 4.E25 without camber):
    /// K_y = p_Ky1·F_z0·sin(2·atan(F_z / (p_Ky2·F_z0))). With
    /// sin(2 atan x) = 2x/(1 + x²) and p_Ky1 chosen so that K_y(F_z0) = C₀:
    /// C_α(F_z) = C₀ · r (p² + 1) / (p² + r²), r = F_z/F_z0, p = p_Ky2.
    /// Proportional to load for r ≪ p, largest (C₀ (p² + 1)/(2p)) at F_z = p F_z0,
    /// falling beyond: a tyre's stiffness grows less than its load, which is
    /// why load transfer reduces an axle's cornering stiffness.
    Pacejka {
        /// C₀, the cornering stiffness at the nominal load (N/rad).
        nominal_n_per_rad: f64,
        /// F_z0, the nominal load (N), > 0.
        nominal_load_n: f64,
        /// p_Ky2: the load of largest stiffness over the nominal load, > 0.
        peak_load_ratio: f64,
    },
    /// The Magic Formula with a fixed stiffness factor B (Pacejka & Bakker
    /// 1992): C_α = B·C·D with D = μF_z, so the stiffness follows μ as well as
    /// the load. Kept for old scenario files; it makes slip depend on μ far
    /// from the limit, which real tyres do not.
    FollowsPeak {
        /// Stiffness factor B (1/rad).
        b: f64,
    },
}

impl StiffnessLaw {
    /// The load law of Pacejka with C₀ at F_z0 and p_Ky2 = `peak_load_ratio`.
    pub fn pacejka(nominal_n_per_rad: f64, nominal_load_n: f64, peak_load_ratio: f64) -> Self {
        Self::Pacejka {
            nominal_n_per_rad,
            nominal_load_n,
            peak_load_ratio,
        }
    }

    /// C_α (N/rad) at normal load `fz_n` (N) and peak force `d_n` = μF_z (N),
    /// with shape factor `c` for the legacy Magic Formula.
    #[inline]
    fn at(&self, fz_n: f64, d_n: f64, c: f64) -> f64 {
        match *self {
            Self::Constant(k) => k,
            Self::Pacejka {
                nominal_n_per_rad: k0,
                nominal_load_n: fz0,
                peak_load_ratio: p,
            } => {
                let r = fz_n / fz0;
                let p2 = p * p;
                k0 * r * (p2 + 1.0) / (p2 + r * r)
            }
            Self::FollowsPeak { b } => b * c * d_n,
        }
    }
}

/// The shape of F_y(s) for a given stiffness C_α and peak D = μF_z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ForceLaw {
    /// Linear with saturation: F = C_α·s clamped to ±μF_z (the linear bicycle
    /// model's tyre, Gillespie 1992, §6, with a Coulomb limit).
    Linear,
    /// Fiala's brush model (Fiala 1954; Pacejka 2006, §3.2.3): with z = tan s,
    /// F = C z − C²|z|z/(3μF_z) + C³z³/(27μ²F_z²) for |z| < 3μF_z/C, else ±μF_z.
    Fiala,
    /// Pacejka's Magic Formula (Pacejka & Bakker 1992; Pacejka 2006, §4.3.2):
    /// F = D sin(C atan(B s − E (B s − atan(B s)))) with D = μF_z and
    /// B = C_α/(C D), so that the slope at zero slip is C_α.
    MagicFormula {
        /// Shape factor C (dimensionless).
        c: f64,
        /// Curvature factor E (dimensionless, ≤ 1).
        e: f64,
    },
    /// A wheel collider's friction curve (Unity's `WheelFrictionCurve`,
    /// [`FrictionCurve`]): F = μ F_z · curve(x), with x the slip velocity
    /// v_lat (m/s) or the slip angle s (rad) as `slip` says. It has no
    /// cornering stiffness of its own: the curve's slope at zero,
    /// μ F_z · extremum value · stiffness / extremum slip, is per m/s or per
    /// rad, and the tyre's [`StiffnessLaw`] is not used.
    FrictionCurve {
        /// The curve (slip in the unit of `slip`, value a force per unit load).
        curve: FrictionCurve,
        /// Which slip the curve reads.
        slip: LateralSlip,
    },
}

/// The slip a lateral [`FrictionCurve`] reads. Unity documents the curve
/// as a function of "how much the tire is slipping (the speed difference
/// between the rubber and the road)" without saying whether that is a
/// velocity or an angle (the PhysX 2.8 wheel shape it descends from read
/// the slip angle unless a flag asked for the slip velocity), so it is a
/// field of the law and calibration tells which one a vehicle has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum LateralSlip {
    /// The contact point's velocity across the wheel, v_lat (m/s): the
    /// force of a given slip does not depend on the rolling speed, so the
    /// slip angle of a given force falls as 1/V.
    Velocity,
    /// The slip angle s = atan(v_lat / max(|v_long|, v_min)) (rad), as for
    /// the tyre laws.
    Angle,
}

/// The slip a longitudinal [`FrictionCurve`] reads (with wheel spin).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum LongitudinalSlip {
    /// The slip velocity ωr − v_long (m/s).
    Velocity,
    /// The slip ratio κ = (ωr − v_long)/max(|v_long|, v_min).
    Ratio,
}

/// A wheel collider's friction curve, as Unity documents its
/// `WheelFrictionCurve` (Unity Scripting Reference, *WheelFrictionCurve*;
/// Unity Manual, *Wheel collider friction*): "a two-piece spline. The first
/// section goes from (0,0) to (extremumSlip, extremumValue), at which point
/// the curve's tangent is zero. The second section goes from
/// (extremumSlip, extremumValue) to (asymptoteSlip, asymptoteValue), where
/// curve's tangent is again zero"; beyond the asymptote the curve is flat,
/// and `stiffness` multiplies the extremum and asymptote values. The value
/// is a force per unit load (the wheel collider multiplies it by the
/// wheel's load).
///
/// Documented: the three points, the zero tangents at the extremum and the
/// asymptote, the flat tail, the stiffness multiplier. **Assumed**: that
/// both pieces are cubic Hermite segments. The tangent with which the first
/// leaves (0, 0) is not documented: it is m·E/x_E with m =
/// `initial_tangent`, default 1 (the Hermite basis H₁ + H₂, v = E (a + a² −
/// a³) with a = x/x_E, as in the PhysX 2.8 wheel shape's tyre function from
/// which the wheel collider descends); in general
/// v = E [m (a − 2a² + a³) + 3a² − 2a³], monotone for 0 < m ≤ 3, convex at
/// the origin for m < 1.5 and concave above (m = 3 is 1 − (1 − a)³, the
/// shape of Fiala's brush). The second piece is E + (A − E)(3a² − 2a³),
/// a = (x − x_E)/(x_A − x_E). The curve is odd in the slip.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionCurve {
    /// x_E, the slip of the extremum (m/s or rad, as the law reads), > 0.
    pub extremum_slip: f64,
    /// E, the force per unit load at the extremum, > 0.
    pub extremum_value: f64,
    /// x_A, the slip of the asymptote, > x_E.
    pub asymptote_slip: f64,
    /// A, the force per unit load from the asymptote on, ≥ 0.
    pub asymptote_value: f64,
    /// The multiplier of both values, default 1, > 0.
    #[serde(default = "unit")]
    pub stiffness: f64,
    /// m: the first piece's tangent at zero over E/x_E, default 1, in (0, 3].
    #[serde(default = "unit")]
    pub initial_tangent: f64,
}

fn unit() -> f64 {
    1.0
}

impl FrictionCurve {
    /// The curve's value (force per unit load) at slip `x`: odd in `x`.
    #[inline]
    pub fn value(&self, x: f64) -> f64 {
        let v = x.abs();
        let (xe, e, xa, a) = (
            self.extremum_slip,
            self.extremum_value,
            self.asymptote_slip,
            self.asymptote_value,
        );
        let m = self.initial_tangent;
        let f = if v < xe {
            let u = v / xe;
            // m (u − 2u² + u³) + 3u² − 2u³ = u (m + u (3 − 2m + u (m − 2))).
            e * u * (m + u * (3.0 - 2.0 * m + u * (m - 2.0)))
        } else if v < xa {
            let u = (v - xe) / (xa - xe);
            e + (a - e) * u * u * (3.0 - 2.0 * u)
        } else {
            a
        };
        self.stiffness * f * x.signum()
    }

    /// The slope at zero slip, stiffness · m · E / x_E (per unit slip).
    pub fn initial_slope(&self) -> f64 {
        self.stiffness * self.initial_tangent * self.extremum_value / self.extremum_slip
    }

    /// The largest value, stiffness · max(E, A): the second piece runs
    /// monotonically between its zero tangents.
    pub fn peak(&self) -> f64 {
        self.stiffness * self.extremum_value.max(self.asymptote_value)
    }
}

impl ForceLaw {
    /// The law in normalised form, F/D = φ(x) for x = C·(slip)/D ≥ 0, the
    /// slip in units of the slip at which the linear part alone would reach
    /// the peak D (x = 1): Linear φ = min(x, 1); Fiala φ = x − x²/3 + x³/27
    /// for x < 3, else 1; Magic Formula φ = sin(C atan(x/C − E (x/C − atan(x/C)))),
    /// since B·s = C_α s/(C D) = x/C. Every φ has φ(0) = 0, φ'(0) = 1, φ ≤ 1.
    #[inline]
    pub fn shape(&self, x: f64) -> f64 {
        match *self {
            Self::Linear => x.min(1.0),
            Self::Fiala => {
                if x < 3.0 {
                    x - x * x / 3.0 + x * x * x / 27.0
                } else {
                    1.0
                }
            }
            Self::MagicFormula { c, e } => {
                let bs = x / c;
                (c * (bs - e * (bs - bs.atan())).atan()).sin()
            }
            // The curve in units of its own initial slope and peak: x is
            // the slip times slope / peak, φ = curve / peak.
            Self::FrictionCurve { curve, .. } => {
                let p = curve.peak();
                curve.value(x * p / curve.initial_slope()) / p
            }
        }
    }
}

/// A tyre's longitudinal properties when its wheel spins: the slip
/// stiffness and the friction of the longitudinal direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LongitudinalTyre {
    /// Longitudinal slip stiffness C_κ = ∂F_x/∂κ at κ = 0 (N per unit slip
    /// ratio), constant with load.
    pub slip_stiffness_n: f64,
    /// μ_x / μ_y: the longitudinal friction over the lateral one (the
    /// ground's μ), so the friction ellipse has semi-axes μ_x F_z and μ_y F_z.
    pub friction_ratio: f64,
    /// A wheel collider's forward friction curve and the slip it reads;
    /// `None` for a tyre (C_κ and the lateral force law). With a curve,
    /// F_x = μ_x F_z · curve(slip) and `slip_stiffness_n` is not used.
    pub curve: Option<(FrictionCurve, LongitudinalSlip)>,
}

impl LongitudinalTyre {
    /// The wheel collider's F_x (N) at slip ratio `kappa` with slip
    /// denominator `v_ref_mps`, load `fz_n`, ground friction `mu`; `None`
    /// without a curve.
    #[inline]
    pub fn curve_force_n(&self, kappa: f64, v_ref_mps: f64, fz_n: f64, mu: f64) -> Option<f64> {
        self.curve.map(|(c, slip)| {
            let x = match slip {
                LongitudinalSlip::Ratio => kappa,
                LongitudinalSlip::Velocity => kappa * v_ref_mps,
            };
            (mu * self.friction_ratio * fz_n).max(0.0) * c.value(x)
        })
    }

    /// ∂F_x/∂(ωr) at zero slip (N·s/m) for load `fz_n`, friction `mu` and
    /// slip denominator `v_ref_mps`: C_κ/v_ref for a tyre.
    #[inline]
    pub fn slope_n_per_mps(&self, fz_n: f64, mu: f64, v_ref_mps: f64) -> f64 {
        match self.curve {
            None => self.slip_stiffness_n / v_ref_mps,
            Some((c, slip)) => {
                let k = (mu * self.friction_ratio * fz_n).max(0.0) * c.initial_slope();
                match slip {
                    LongitudinalSlip::Ratio => k / v_ref_mps,
                    LongitudinalSlip::Velocity => k,
                }
            }
        }
    }

    /// The largest |F_x| (N) at load `fz_n` and friction `mu`: μ_x F_z for a
    /// tyre, μ_x F_z times the curve's peak for a wheel collider.
    #[inline]
    pub fn peak_n(&self, fz_n: f64, mu: f64) -> f64 {
        let d = (mu * self.friction_ratio * fz_n).max(0.0);
        match self.curve {
            None => d,
            Some((c, _)) => d * c.peak(),
        }
    }
}

/// A tyre slip angle s and its tangent. The brush model (Fiala) works in
/// tan s, the others in s; a wheel knows both exactly from its contact-point
/// velocity, tan s = v_lat / v_ref, so neither is recovered from the other
/// by a trigonometric round trip (tan(atan(x)) costs a `tan` and returns x
/// only to within an ulp).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slip {
    /// s (rad).
    pub angle_rad: f64,
    /// tan s.
    pub tan: f64,
    /// The slip denominator v_ref = max(|v_long|, v_min) (m/s): the slip
    /// velocity across the wheel is tan s · v_ref.
    pub ref_speed_mps: f64,
}

impl Slip {
    /// The slip of a contact point moving at `v_lat_mps` across the wheel
    /// with slip denominator `v_ref_mps` = max(|v_long|, v_min) > 0:
    /// s = atan(v_lat / v_ref).
    #[inline]
    pub fn of_velocity(v_lat_mps: f64, v_ref_mps: f64) -> Self {
        Self {
            angle_rad: v_lat_mps.atan2(v_ref_mps),
            tan: v_lat_mps / v_ref_mps,
            ref_speed_mps: v_ref_mps,
        }
    }

    /// [`Self::of_velocity`] without its angle (NaN), for a law that reads
    /// only tan s and a step that records no slip angle: the same `tan`
    /// and `ref_speed_mps`, bit for bit, without the `atan2`.
    #[inline]
    pub fn of_tangent(v_lat_mps: f64, v_ref_mps: f64) -> Self {
        Self {
            angle_rad: f64::NAN,
            tan: v_lat_mps / v_ref_mps,
            ref_speed_mps: v_ref_mps,
        }
    }

    /// The slip of angle `s` (rad), at a slip denominator of 1 m/s (so
    /// that a slip-velocity law reads tan s m/s).
    #[inline]
    pub fn of_angle(s: f64) -> Self {
        Self {
            angle_rad: s,
            tan: s.tan(),
            ref_speed_mps: 1.0,
        }
    }

    /// The slip velocity across the wheel, v_lat = tan s · v_ref (m/s).
    #[inline]
    pub fn lateral_mps(&self) -> f64 {
        self.tan * self.ref_speed_mps
    }
}

/// A tyre: its force law, its stiffness law and its relaxation length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TyreModel {
    /// Shape of the lateral force against slip.
    pub law: ForceLaw,
    /// Cornering stiffness against load.
    pub stiffness: StiffnessLaw,
    /// Relaxation length σ (m), 0 for a force that follows the slip at once:
    /// see [`relax`].
    pub relaxation_length_m: f64,
}

impl TyreModel {
    /// A linear tyre of constant stiffness `c` (N/rad), no relaxation.
    pub fn linear(c: f64) -> Self {
        Self {
            law: ForceLaw::Linear,
            stiffness: StiffnessLaw::Constant(c),
            relaxation_length_m: 0.0,
        }
    }

    /// A Fiala tyre of constant stiffness `c` (N/rad), no relaxation.
    pub fn fiala(c: f64) -> Self {
        Self {
            law: ForceLaw::Fiala,
            ..Self::linear(c)
        }
    }

    /// Lateral force (N) for tyre slip angle `slip_rad` (velocity relative to
    /// wheel), normal load `fz_n` (N) and friction `mu`. Opposes the slip.
    #[inline]
    pub fn lateral_force_n(&self, slip_rad: f64, fz_n: f64, mu: f64) -> f64 {
        self.lateral_force_at(Slip::of_angle(slip_rad), fz_n, mu)
    }

    /// Whether [`Self::lateral_force_at`] reads the slip angle itself, not
    /// only its tangent and the slip velocity: false for Fiala (tan s) and
    /// a friction curve of the slip velocity.
    #[inline]
    pub fn reads_slip_angle(&self) -> bool {
        !matches!(
            self.law,
            ForceLaw::Fiala
                | ForceLaw::FrictionCurve {
                    slip: LateralSlip::Velocity,
                    ..
                }
        )
    }

    /// [`Self::lateral_force_n`] at a [`Slip`] whose tangent is known.
    #[inline]
    pub fn lateral_force_at(&self, slip: Slip, fz_n: f64, mu: f64) -> f64 {
        let d = (mu * fz_n).max(0.0);
        if d == 0.0 {
            return 0.0;
        }
        let s = slip.angle_rad;
        let shape = match self.law {
            ForceLaw::MagicFormula { c, .. } => c,
            _ => 0.0,
        };
        if let ForceLaw::FrictionCurve { curve, slip: reads } = self.law {
            return -d * curve.value(friction_curve_slip(reads, slip));
        }
        let k = self.stiffness.at(fz_n, d, shape);
        let f = match self.law {
            ForceLaw::Linear => (k * s).clamp(-d, d),
            ForceLaw::Fiala => {
                // With u = C|z|/(3D), the slip as a fraction of the sliding
                // slip: C z − C²|z|z/(3D) + C³z³/(27D²) = D u (3 − 3u + u²) sgn z.
                // This form never divides by D² (which underflows to 0 as
                // μ → 0 and made the cubic term 0/0) and has no
                // cancellation at small u.
                let z = slip.tan;
                let u = k * z.abs() / (3.0 * d);
                if u < 1.0 {
                    d * u * (3.0 - u * (3.0 - u)) * z.signum()
                } else {
                    d * z.signum()
                }
            }
            ForceLaw::MagicFormula { c, e } => {
                let bs = k / (c * d) * s;
                d * (c * (bs - e * (bs - bs.atan())).atan()).sin()
            }
            ForceLaw::FrictionCurve { .. } => unreachable!("returned above"),
        };
        -f
    }

    /// Combined-slip force (F_x, F_y) in the wheel frame (N) at slip ratio
    /// `kappa` κ = (ωr − v_long)/max(|v_long|, v_min) and tyre slip angle
    /// `slip_rad` s, on a surface of friction `mu` (= μ_y), with the
    /// longitudinal properties `long`.
    ///
    /// Each direction is the same force law ([`ForceLaw::shape`]) with its
    /// own stiffness and peak: x_x = C_κ κ / (μ_x F_z) and x_y = C_α z / (μ_y F_z)
    /// with z = tan s for Fiala (brush), s otherwise, as in
    /// [`Self::lateral_force_n`]. Combined by the normalised-slip form of the
    /// brush model (Pacejka 2006, §3.2.3: in the brush model with isotropic
    /// stiffness and friction the force is F(σ)·σ/|σ|, opposite the slip
    /// velocity, its magnitude the pure-slip curve at the combined slip |σ|),
    /// generalised to C_κ ≠ C_α and μ_x ≠ μ_y by normalising each slip by its
    /// own sliding slip: with x = |(x_x, x_y)|,
    ///
    /// F_x = μ_x F_z φ(x) x_x/x,  F_y = −μ_y F_z φ(x) x_y/x,
    ///
    /// so (F_x/μ_xF_z)² + (F_y/μ_yF_z)² = φ(x)² ≤ 1: a friction ellipse with
    /// semi-axes μ_x F_z and μ_y F_z, reached when the combined slip saturates.
    /// With κ = 0 it is [`Self::lateral_force_n`] (μ_y = μ), with s = 0 the
    /// pure longitudinal law D_x φ(C_κ κ/D_x). A spinning or locked wheel
    /// (|κ| large) thus loses its lateral force, as a real one does.
    #[inline]
    pub fn combined_force_n(
        &self,
        kappa: f64,
        slip_rad: f64,
        fz_n: f64,
        mu: f64,
        long: &LongitudinalTyre,
    ) -> (f64, f64) {
        self.combined_force_at(kappa, Slip::of_angle(slip_rad), fz_n, mu, long)
    }

    /// [`Self::combined_force_n`] at a [`Slip`] whose tangent is known.
    #[inline]
    pub fn combined_force_at(
        &self,
        kappa: f64,
        slip: Slip,
        fz_n: f64,
        mu: f64,
        long: &LongitudinalTyre,
    ) -> (f64, f64) {
        let dy = (mu * fz_n).max(0.0);
        let dx = dy * long.friction_ratio;
        if dy == 0.0 {
            return (0.0, 0.0);
        }
        if let ForceLaw::FrictionCurve { curve, slip: reads } = self.law {
            // The wheel collider computes the two directions separately
            // (Unity Manual, *Wheel collider friction*); whether it then
            // limits their combination is not documented: assumed not.
            let fx = long
                .curve_force_n(kappa, slip.ref_speed_mps, fz_n, mu)
                .unwrap_or_else(|| (long.slip_stiffness_n * kappa).clamp(-dx, dx));
            return (fx, -dy * curve.value(friction_curve_slip(reads, slip)));
        }
        let shape = match self.law {
            ForceLaw::MagicFormula { c, .. } => c,
            _ => 0.0,
        };
        let c_alpha = self.stiffness.at(fz_n, dy, shape);
        let z = match self.law {
            ForceLaw::Fiala => slip.tan,
            _ => slip.angle_rad,
        };
        let xx = long.slip_stiffness_n * kappa / dx;
        let xy = c_alpha * z / dy;
        let x = xx.hypot(xy);
        if x == 0.0 || !x.is_finite() {
            return (0.0, 0.0);
        }
        let per = self.law.shape(x) / x;
        (dx * per * xx, -dy * per * xy)
    }

    /// Cornering stiffness ∂|F|/∂s at s = 0 (N/rad) at load `fz_n` and
    /// friction `mu`; for a friction curve its slope at zero slip,
    /// μ F_z · E · stiffness / x_E, per unit of the slip it reads (N/rad, or
    /// N·s/m for a slip velocity).
    pub fn cornering_stiffness_n_per_rad(&self, fz_n: f64, mu: f64) -> f64 {
        let shape = match self.law {
            ForceLaw::MagicFormula { c, .. } => c,
            ForceLaw::FrictionCurve { curve, .. } => {
                return (mu * fz_n).max(0.0) * curve.initial_slope();
            }
            _ => 0.0,
        };
        self.stiffness.at(fz_n, (mu * fz_n).max(0.0), shape)
    }

    /// ∂|F|/∂s at s = 0 (N/rad) at load `fz_n`, friction `mu` and slip
    /// denominator `v_ref_mps`: the cornering stiffness, or for a friction
    /// curve read as a slip velocity its slope times v_ref (v_lat = v_ref tan s).
    pub fn stiffness_at_speed_n_per_rad(&self, fz_n: f64, mu: f64, v_ref_mps: f64) -> f64 {
        let k = self.cornering_stiffness_n_per_rad(fz_n, mu);
        match self.law {
            ForceLaw::FrictionCurve {
                slip: LateralSlip::Velocity,
                ..
            } => k * v_ref_mps,
            _ => k,
        }
    }

    /// Whether the law is a wheel collider's friction curve.
    #[inline]
    pub fn is_friction_curve(&self) -> bool {
        matches!(self.law, ForceLaw::FrictionCurve { .. })
    }

    /// The largest lateral force over μ F_z: 1 for a tyre (it saturates at
    /// μ F_z), the curve's peak for a friction curve.
    #[inline]
    pub fn peak_ratio(&self) -> f64 {
        match self.law {
            ForceLaw::FrictionCurve { curve, .. } => curve.peak(),
            _ => 1.0,
        }
    }

    /// The largest cornering stiffness (N/rad) at any load up to `fz_max_n`
    /// and friction up to `mu`: the stiffest the tyre can be in a run.
    pub fn max_cornering_stiffness_n_per_rad(&self, fz_max_n: f64, mu: f64) -> f64 {
        match self.stiffness {
            StiffnessLaw::Pacejka {
                nominal_load_n,
                peak_load_ratio,
                ..
            } => {
                let peak_load = (peak_load_ratio * nominal_load_n).min(fz_max_n);
                self.cornering_stiffness_n_per_rad(peak_load, mu)
            }
            _ => self.cornering_stiffness_n_per_rad(fz_max_n, mu),
        }
    }

    /// Short name used in files.
    pub fn name(&self) -> &'static str {
        match self.law {
            ForceLaw::Linear => "linear",
            ForceLaw::Fiala => "fiala",
            ForceLaw::MagicFormula { .. } => "magic_formula",
            ForceLaw::FrictionCurve {
                slip: LateralSlip::Velocity,
                ..
            } => "friction_curve_velocity",
            ForceLaw::FrictionCurve {
                slip: LateralSlip::Angle,
                ..
            } => "friction_curve_angle",
        }
    }
}

/// The slip a lateral friction curve reads from `slip`.
#[inline]
fn friction_curve_slip(reads: LateralSlip, slip: Slip) -> f64 {
    match reads {
        LateralSlip::Velocity => slip.lateral_mps(),
        LateralSlip::Angle => slip.angle_rad,
    }
}

/// One step of the tyre's lateral relaxation: the force F lags its
/// steady-state value F_ss by a first-order lag of time constant
/// τ = σ / max(|v_long|, v_min) — the relaxation-length (stretched-string)
/// model of Pacejka 2006, §7.2.1 (σ dF/ds + F = F_ss along the distance
/// rolled s) with the slip-angle floor v_min standing in for |v_long| at low
/// speed, so that τ stays finite at standstill. Integrated with implicit
/// Euler, F ← (F + (dt/τ) F_ss)/(1 + dt/τ): unconditionally stable and
/// monotone, with a time-constant error of (dt/τ)/2 relative.
#[inline]
pub fn relax(
    previous_n: f64,
    steady_n: f64,
    relaxation_length_m: f64,
    speed_mps: f64,
    dt_s: f64,
) -> f64 {
    let rate = dt_s * speed_mps / relaxation_length_m;
    (previous_n + rate * steady_n) / (1.0 + rate)
}

/// Combined slip through the friction ellipse (here a circle of radius μF_z):
/// if the demanded (F_x, F_y) lies outside it, both are scaled down by the
/// same factor onto its edge, keeping the force direction.
///
/// Most steps demand well inside the circle; that is decided on the squared
/// magnitudes, without the `hypot` (a fifth of a wheel's force before). The
/// margin, 1e-12 relative, is far above the few ulps by which the squares
/// and `hypot` can disagree, so the result is bit for bit what the `hypot`
/// comparison gives.
#[inline]
pub fn friction_ellipse(fx_n: f64, fy_n: f64, mu: f64, fz_n: f64) -> (f64, f64) {
    let limit = (mu * fz_n).max(0.0);
    // Clearly inside (and no squares near underflow): nothing to scale.
    if limit > 1e-100 && fx_n * fx_n + fy_n * fy_n <= limit * limit * (1.0 - 1e-12) {
        return (fx_n, fy_n);
    }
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

    fn models() -> [TyreModel; 6] {
        let mf = |stiffness| TyreModel {
            law: ForceLaw::MagicFormula { c: 1.3, e: -1.0 },
            stiffness,
            relaxation_length_m: 0.0,
        };
        let loaded = StiffnessLaw::pacejka(60_000.0, 0.7 * FZ, 2.0);
        [
            TyreModel::linear(60_000.0),
            TyreModel::fiala(60_000.0),
            mf(StiffnessLaw::Constant(60_000.0)),
            // B·C·D = 60 000 N/rad at μ = 1, F_z = 4000 N with C = 1.3.
            mf(StiffnessLaw::FollowsPeak {
                b: 60_000.0 / (1.3 * FZ),
            }),
            TyreModel {
                stiffness: loaded,
                ..TyreModel::fiala(0.0)
            },
            mf(loaded),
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
        let m = TyreModel::fiala(c);
        let s_sl = (3.0 * 0.5 * FZ / c).atan();
        let below = m.lateral_force_n(s_sl - 1e-9, FZ, 0.5);
        assert_relative_eq!(below, -0.5 * FZ, max_relative = 2e-15);
    }

    /// Fiala's force in its factored form D u (3 − 3u + u²) equals the
    /// textbook cubic C z − C²|z|z/(3D) + C³z³/(27D²) (Pacejka 2006,
    /// §3.2.3) over the unsaturated range (measured 4.6e-16 relative at
    /// most; bound 1e-14), and stays finite as μ → 0, where D² underflows
    /// and the cubic's last term would be 0/0: the force is then within the
    /// (tiny) friction limit, never NaN.
    #[test]
    fn fiala_factored_form_is_the_cubic_and_finite_at_vanishing_friction() {
        let c = 60_000.0;
        let m = TyreModel::fiala(c);
        let d = 0.5 * FZ;
        for i in 1..200 {
            let s = (3.0 * d / c).atan() * i as f64 / 200.0;
            let z = s.tan();
            let cubic =
                c * z - c * c * z.abs() * z / (3.0 * d) + c.powi(3) * z.powi(3) / (27.0 * d * d);
            assert_relative_eq!(-m.lateral_force_n(s, FZ, 0.5), cubic, max_relative = 1e-14);
        }
        for mu in [1e-150, 1e-160, 1e-300, 5e-324] {
            for s in [-0.3, -1e-200, 1e-300, 1e-9, 0.2] {
                let f = m.lateral_force_n(s, FZ, mu);
                assert!(
                    f.is_finite() && f.abs() <= mu * FZ,
                    "μ = {mu}, s = {s}: {f}"
                );
            }
        }
    }

    /// Pacejka's law in its own trigonometric form, p_Ky1 F_z0 sin(2 atan(F_z/(p_Ky2 F_z0)))
    /// with p_Ky1 from C(F_z0) = C₀, equals the rational form used in the
    /// step to rounding; it is C₀ at F_z0, peaks at p_Ky2·F_z0, and grows less
    /// than the load (C/F_z falls), so a load shift from one wheel to the
    /// other of an axle loses axle stiffness.
    #[test]
    fn pacejka_load_law() {
        let (c0, fz0, p) = (60_000.0, 3000.0, 1.8);
        let law = StiffnessLaw::pacejka(c0, fz0, p);
        let trig = |fz: f64| {
            let p_ky1 = c0 / (fz0 * (2.0 * (1.0 / p).atan()).sin());
            p_ky1 * fz0 * (2.0 * (fz / (p * fz0)).atan()).sin()
        };
        for fz in [100.0, 1500.0, 3000.0, 5400.0, 9000.0] {
            assert_relative_eq!(law.at(fz, 0.0, 0.0), trig(fz), max_relative = 1e-12);
        }
        assert_relative_eq!(law.at(fz0, 0.0, 0.0), c0, max_relative = 1e-12);
        let peak = c0 * (p * p + 1.0) / (2.0 * p);
        assert_relative_eq!(law.at(p * fz0, 0.0, 0.0), peak, max_relative = 1e-12);
        assert!(law.at(p * fz0 * 1.01, 0.0, 0.0) < peak && law.at(p * fz0 * 0.99, 0.0, 0.0) < peak);
        let (dz, axle) = (1000.0, 2.0 * c0);
        assert!(law.at(fz0 + dz, 0.0, 0.0) + law.at(fz0 - dz, 0.0, 0.0) < axle);
    }

    /// The Magic Formula with its stiffness a tyre property: the slope at
    /// zero slip is the same on μ = 0.2 and μ = 0.9, the peak is μF_z. The
    /// legacy fixed-B form's slope scales with μ (4.5× here).
    #[test]
    fn magic_formula_stiffness_does_not_follow_friction() {
        let m = models()[2];
        let slope = |m: TyreModel, mu: f64| -m.lateral_force_n(1e-7, FZ, mu) / 1e-7;
        assert_relative_eq!(slope(m, 0.2), slope(m, 0.9), max_relative = 1e-6);
        let peak = (0..2000)
            .map(|i| -m.lateral_force_n(i as f64 * 1e-3, FZ, 0.2))
            .fold(0.0, f64::max);
        assert_relative_eq!(peak, 0.2 * FZ, max_relative = 1e-5);
        let legacy = models()[3];
        assert_relative_eq!(
            slope(legacy, 0.9) / slope(legacy, 0.2),
            4.5,
            max_relative = 1e-6
        );
    }

    /// Implicit Euler of the first-order lag: after n steps of a unit step
    /// the force is 1 − (1 + dt/τ)^−n, within (dt/τ)/2 of 1 − e^{−t/τ} in
    /// time; 63 % is reached at τ to within that.
    #[test]
    fn relaxation_is_a_first_order_lag_of_sigma_over_v() {
        let (sigma, v, dt) = (0.5, 10.0, 1e-3);
        let tau = sigma / v;
        let mut f = 0.0;
        let mut t = 0.0;
        while f < 1.0 - (-1.0f64).exp() {
            f = relax(f, 1.0, sigma, v, dt);
            t += dt;
        }
        assert!(
            (t - tau).abs() <= tau * dt / tau + dt,
            "63 % at {t} s, τ = {tau} s"
        );
    }

    /// The combined law is each pure-slip law where the other slip is zero
    /// (the same arithmetic up to the normalisation: measured ≤ 2 ulps,
    /// bound 1e-14 relative), and never outside the friction ellipse
    /// (φ ≤ 1; bound 1 + 1e-12 for rounding).
    #[test]
    fn combined_slip_reduces_to_pure_slip_and_stays_in_the_ellipse() {
        let long = LongitudinalTyre {
            slip_stiffness_n: 80_000.0,
            friction_ratio: 1.2,
            curve: None,
        };
        for m in models() {
            for i in -40..=40 {
                let s = i as f64 * 0.01;
                let (fx, fy) = m.combined_force_n(0.0, s, FZ, 0.8, &long);
                assert_eq!(fx, 0.0);
                let pure = m.lateral_force_n(s, FZ, 0.8);
                assert!(
                    (fy - pure).abs() <= 1e-14 * pure.abs(),
                    "{} {s}: {fy} {pure}",
                    m.name()
                );
                let k = i as f64 * 0.005;
                let (fx, fy) = m.combined_force_n(k, 0.0, FZ, 0.8, &long);
                let dx = 0.8 * 1.2 * FZ;
                let pure = dx * m.law.shape((80_000.0 * k / dx).abs()) * k.signum();
                assert_eq!(fy, 0.0);
                assert!(
                    (fx - pure).abs() <= 1e-14 * pure.abs(),
                    "{} {k}: {fx} {pure}",
                    m.name()
                );
                for j in -10..=10 {
                    let (fx, fy) = m.combined_force_n(k, j as f64 * 0.03, FZ, 0.8, &long);
                    let e = (fx / dx).powi(2) + (fy / (0.8 * FZ)).powi(2);
                    assert!(e <= 1.0 + 1e-12, "{} κ {k} j {j}: {e}", m.name());
                }
            }
        }
    }

    /// The Hunter SE's sideways curve in its simulator settings (extremum
    /// (0.2, 3), asymptote (1, 1)).
    fn sideways(m: f64) -> FrictionCurve {
        FrictionCurve {
            extremum_slip: 0.2,
            extremum_value: 3.0,
            asymptote_slip: 1.0,
            asymptote_value: 1.0,
            stiffness: 1.0,
            initial_tangent: m,
        }
    }

    /// The documented shape: through (0, 0), the extremum and the
    /// asymptote, tangent zero at both (central differences at h = 1e-6:
    /// the cubic's slope there is O(h), measured ≤ 2e-5; bound 1e-4), flat
    /// beyond, odd; the first piece leaves 0 with m·E/x_E (its central
    /// difference's first-order error as derived below) and is monotone up
    /// to m = 3;
    /// `stiffness` scales the values. Exact identities at the points:
    /// 0 at 0, E at x_E, A from x_A on.
    #[test]
    fn friction_curve_passes_its_points_with_zero_tangents() {
        for m in [0.5, 1.0, 2.0, 3.0] {
            let c = sideways(m);
            assert_eq!(c.value(0.0), 0.0);
            assert_relative_eq!(c.value(0.2), 3.0, max_relative = 1e-15);
            assert_eq!(c.value(1.0), 1.0);
            assert_eq!(c.value(7.0), 1.0);
            assert_eq!(c.value(-0.13), -c.value(0.13));
            let h = 1e-6;
            let slope = |x: f64| (c.value(x + h) - c.value(x - h)) / (2.0 * h);
            assert!(slope(0.2).abs() < 1e-4, "m {m}: {}", slope(0.2));
            assert!(slope(1.0 - 2.0 * h).abs() < 1e-4, "m {m}");
            // The odd extension's central difference is v(h)/h, and with
            // v = E [m (a − 2a² + a³) + 3a² − 2a³], a = h/x_E, that is the
            // initial slope times 1 + (3 − 2m)/m · a + (m − 2)/m · a²: a
            // first-order error, 2e-5 at m = 0.5, whose a² remainder
            // (≤ 8e-11) and rounding (~1e-15) the bound 1e-9 leaves.
            let a = h / 0.2;
            let ratio = (c.value(h) - c.value(-h)) / (2.0 * h) / c.initial_slope();
            assert!(
                (ratio - 1.0 - (3.0 - 2.0 * m) / m * a).abs() < 1e-9,
                "m {m}: ratio {ratio}"
            );
            assert_relative_eq!(c.initial_slope(), m * 15.0, max_relative = 1e-15);
            let mut last = 0.0;
            for i in 1..=200 {
                let v = c.value(i as f64 * 0.001);
                assert!(v >= last, "m {m}: not monotone at {}", i as f64 * 0.001);
                last = v;
            }
        }
        let soft = FrictionCurve {
            stiffness: 0.5,
            ..sideways(1.0)
        };
        assert_relative_eq!(soft.value(0.1), 0.5 * sideways(1.0).value(0.1));
        assert_eq!(soft.peak(), 1.5);
    }

    /// A friction-curve tyre is load × curve(slip) (× μ), opposing the slip;
    /// read as a slip velocity it gives the same force at any rolling speed
    /// for the same v_lat, read as an angle the same force for the same s
    /// (both exact: the same arithmetic). With wheel spin its two directions
    /// are separate (the lateral force does not fall with the slip ratio).
    #[test]
    fn friction_curve_tyre_reads_velocity_or_angle() {
        let law = |slip| TyreModel {
            law: ForceLaw::FrictionCurve {
                curve: sideways(1.0),
                slip,
            },
            stiffness: StiffnessLaw::Constant(15.0),
            relaxation_length_m: 0.0,
        };
        let by_velocity = law(LateralSlip::Velocity);
        let by_angle = law(LateralSlip::Angle);
        let fz = 100.0;
        let slow = by_velocity.lateral_force_at(Slip::of_velocity(0.05, 0.5), fz, 1.0);
        let fast = by_velocity.lateral_force_at(Slip::of_velocity(0.05, 3.0), fz, 1.0);
        assert_relative_eq!(slow, -fz * sideways(1.0).value(0.05), max_relative = 1e-15);
        assert_relative_eq!(fast, slow, max_relative = 1e-15);
        let s = Slip::of_velocity(0.05, 0.5);
        assert_eq!(
            by_angle.lateral_force_at(s, fz, 1.0),
            -fz * sideways(1.0).value(s.angle_rad)
        );
        assert_eq!(
            by_angle.lateral_force_at(s, fz, 0.5),
            0.5 * by_angle.lateral_force_at(s, fz, 1.0)
        );
        let long = LongitudinalTyre {
            slip_stiffness_n: 1000.0,
            friction_ratio: 1.0,
            curve: Some((
                FrictionCurve {
                    extremum_slip: 0.2,
                    extremum_value: 2.0,
                    asymptote_slip: 1.0,
                    asymptote_value: 1.75,
                    stiffness: 1.0,
                    initial_tangent: 1.0,
                },
                LongitudinalSlip::Ratio,
            )),
        };
        let (fx, fy) = by_velocity.combined_force_at(0.5, s, fz, 1.0, &long);
        assert_eq!(fy, slow);
        assert_eq!(fx, long.curve_force_n(0.5, 0.5, fz, 1.0).unwrap());
        assert!(fx > 1.75 * fz && fx < 2.0 * fz, "{fx}");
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
