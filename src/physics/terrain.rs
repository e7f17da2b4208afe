//! Terrain: patches as parry2d shapes on a ground of default μ, each with
//! its friction, slope and rolling resistance, and an optional seeded rough
//! floor ([`super::rough_floor`]) over all of it.
//!
//! **Slopes.** The world is the ground plane seen from above (developed: a
//! metre on the slope is a metre in the plane). A patch's ground is tilted
//! like a vehicle frame aligned with the patch x axis at pitch θ (the
//! *grade*, rising along +x) and then roll φ (the *cross-slope*, rising to
//! the left, +y), ISO 8855 Euler angles. Gravity per unit mass then has the
//! in-plane components (−g sin θ, −g cos θ sin φ) in the patch frame and
//! g cos θ cos φ on the normal: a wheel on the patch carries
//! cos θ cos φ of its flat static load, and the body is pulled downhill by
//! its mass times the in-plane part ([`Surface::gravity_mps2`]).
//!
//! **Overlap rule:** patches are layers painted in the order they are listed;
//! where several contain a point, the *last* listed wins. A point exactly on a
//! patch edge counts as inside (parry's `contains_point` is inclusive).

use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::{Ball, ConvexPolygon, Cuboid};
use serde::{Deserialize, Serialize};

use super::rough_floor::{RoughFloor, RoughFloorSpec};
use super::vehicle::GRAVITY_MPS2;

/// The outline of a patch in its own frame (m).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum PatchShape {
    /// A rectangle centred on the patch origin.
    Rectangle {
        /// Extent along the patch x axis (m).
        width_m: f64,
        /// Extent along the patch y axis (m).
        height_m: f64,
    },
    /// A disc centred on the patch origin.
    Circle {
        /// Radius (m).
        radius_m: f64,
    },
    /// A convex polygon, vertices counter-clockwise or clockwise, in the patch frame (m).
    Polygon {
        /// Vertices (x, y) in m.
        points: Vec<(f64, f64)>,
    },
}

/// A named patch of ground with its own friction coefficient (checked).
#[derive(Debug, Clone, PartialEq)]
pub struct PatchSpec {
    /// Name, shown in traces and plots (for example "wet concrete").
    pub name: String,
    /// Friction coefficient μ (dimensionless), in (0, 2].
    pub mu: f64,
    /// Patch origin in the world (m).
    pub x_m: f64,
    /// Patch origin in the world (m).
    pub y_m: f64,
    /// Rotation of the patch about its origin (rad).
    pub angle_rad: f64,
    /// Outline.
    pub shape: PatchShape,
    /// Grade θ (rad): the ground rises by tan θ along the patch x axis; |θ| < π/2.
    pub grade_rad: f64,
    /// Cross-slope φ (rad): the ground rises to the patch's left (+y); |φ| < π/2.
    pub cross_slope_rad: f64,
    /// Rolling-resistance coefficient on this patch; `None`: the vehicle's.
    pub rolling_resistance: Option<f64>,
}

impl PatchSpec {
    /// World outline of the patch (m), circles as 72-gons.
    pub fn outline(&self) -> Vec<(f64, f64)> {
        let local: Vec<(f64, f64)> = match &self.shape {
            PatchShape::Rectangle { width_m, height_m } => {
                let (w, h) = (width_m / 2.0, height_m / 2.0);
                vec![(-w, -h), (w, -h), (w, h), (-w, h)]
            }
            PatchShape::Circle { radius_m } => (0..72)
                .map(|i| {
                    let a = i as f64 * std::f64::consts::TAU / 72.0;
                    (radius_m * a.cos(), radius_m * a.sin())
                })
                .collect(),
            PatchShape::Polygon { points } => points.clone(),
        };
        let (s, c) = self.angle_rad.sin_cos();
        local
            .into_iter()
            .map(|(x, y)| (self.x_m + c * x - s * y, self.y_m + s * x + c * y))
            .collect()
    }
}

enum Shape {
    Cuboid(Cuboid),
    Ball(Ball),
    Polygon(ConvexPolygon),
}

struct Patch {
    pose: Pose,
    shape: Shape,
    surface: Surface,
}

/// The ground: a default μ, the patches over it and the rough floor.
pub struct Terrain {
    ground: Surface,
    patches: Vec<Patch>,
    rough: Option<RoughFloor>,
    sloped: bool,
}

/// Why a patch cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PatchError {
    /// Fewer than three distinct vertices, or a polygon that is not convex.
    #[error("patch {patch}: polygon must be convex with at least 3 non-collinear vertices")]
    NotConvex {
        /// Index of the patch in the list.
        patch: usize,
    },
}

/// Which surface a point lies on, and what it does to a wheel there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Friction coefficient there (with the rough floor's deviation).
    pub mu: f64,
    /// Index of the patch in the scenario's list, or `None` for the default ground.
    pub patch: Option<usize>,
    /// The slope's share of the flat static load, cos θ cos φ.
    pub slope_load_factor: f64,
    /// The rough floor's factor on the quasi-static normal load, 1 + s_z f_z.
    pub load_ripple: f64,
    /// In-plane gravity per unit mass, world frame (m/s²): zero on the flat.
    pub gravity_mps2: Vector,
    /// Rolling-resistance coefficient of the patch; `None`: the vehicle's.
    pub rolling_resistance: Option<f64>,
}

impl Surface {
    /// A flat surface of friction `mu`.
    pub fn flat(mu: f64, patch: Option<usize>) -> Self {
        Self {
            mu,
            patch,
            slope_load_factor: 1.0,
            load_ripple: 1.0,
            gravity_mps2: Vector::ZERO,
            rolling_resistance: None,
        }
    }

    /// The surface of `spec` (index `i`): gravity in the world frame from
    /// the slope in the patch frame, rotated by the patch angle.
    fn of_patch(spec: &PatchSpec, i: usize) -> Self {
        let (st, ct) = spec.grade_rad.sin_cos();
        let (sp, cp) = spec.cross_slope_rad.sin_cos();
        let local = Vector::new(-GRAVITY_MPS2 * st, -GRAVITY_MPS2 * ct * sp);
        let (sa, ca) = spec.angle_rad.sin_cos();
        Self {
            mu: spec.mu,
            patch: Some(i),
            slope_load_factor: ct * cp,
            load_ripple: 1.0,
            gravity_mps2: Vector::new(ca * local.x - sa * local.y, sa * local.x + ca * local.y),
            rolling_resistance: spec.rolling_resistance,
        }
    }
}

impl Terrain {
    /// Builds the terrain; `specs` are assumed range-checked (μ > 0, sizes > 0).
    pub fn new(default_mu: f64, specs: &[PatchSpec]) -> Result<Self, PatchError> {
        Self::with_rough_floor(default_mu, specs, None)
    }

    /// Builds the terrain with a rough floor over it.
    pub fn with_rough_floor(
        default_mu: f64,
        specs: &[PatchSpec],
        rough: Option<&RoughFloorSpec>,
    ) -> Result<Self, PatchError> {
        let mut patches = Vec::with_capacity(specs.len());
        for (i, spec) in specs.iter().enumerate() {
            let shape = match &spec.shape {
                PatchShape::Rectangle { width_m, height_m } => {
                    Shape::Cuboid(Cuboid::new(Vector::new(width_m / 2.0, height_m / 2.0)))
                }
                PatchShape::Circle { radius_m } => Shape::Ball(Ball::new(*radius_m)),
                PatchShape::Polygon { points } => {
                    if !is_convex(points) {
                        return Err(PatchError::NotConvex { patch: i });
                    }
                    let pts: Vec<Vector> = points.iter().map(|&(x, y)| Vector::new(x, y)).collect();
                    Shape::Polygon(
                        ConvexPolygon::from_convex_hull(&pts)
                            .ok_or(PatchError::NotConvex { patch: i })?,
                    )
                }
            };
            patches.push(Patch {
                pose: Pose::new(Vector::new(spec.x_m, spec.y_m), spec.angle_rad),
                shape,
                surface: Surface::of_patch(spec, i),
            });
        }
        let sloped = patches
            .iter()
            .any(|p| p.surface.gravity_mps2 != Vector::ZERO);
        Ok(Self {
            ground: Surface::flat(default_mu, None),
            patches,
            rough: rough.map(RoughFloor::new),
            sloped,
        })
    }

    /// True if some patch is sloped: only then does the step apply gravity.
    pub fn is_sloped(&self) -> bool {
        self.sloped
    }

    /// The surface under world point (x, y) in m: the last listed patch that
    /// contains it, else the default ground; with the rough floor's μ and
    /// load deviations there.
    pub fn surface_at(&self, x_m: f64, y_m: f64) -> Surface {
        let mut surface = self.patch_surface_at(x_m, y_m);
        if let Some(rough) = &self.rough {
            let (dmu, dz) = rough.deviations(x_m, y_m);
            surface.mu *= (1.0 + dmu).max(0.1);
            surface.load_ripple = (1.0 + dz).max(0.0);
        }
        surface
    }

    fn patch_surface_at(&self, x_m: f64, y_m: f64) -> Surface {
        let p = Vector::new(x_m, y_m);
        for patch in self.patches.iter().rev() {
            let inside = match &patch.shape {
                Shape::Cuboid(s) => s.contains_point(&patch.pose, p),
                Shape::Ball(s) => s.contains_point(&patch.pose, p),
                Shape::Polygon(s) => s.contains_point(&patch.pose, p),
            };
            if inside {
                return patch.surface;
            }
        }
        self.ground
    }
}

/// True if the polygon has ≥ 3 vertices, non-zero area and turns one way only.
pub fn is_convex(points: &[(f64, f64)]) -> bool {
    let n = points.len();
    if n < 3 {
        return false;
    }
    let mut sign = 0.0;
    for i in 0..n {
        let (a, b, c) = (points[i], points[(i + 1) % n], points[(i + 2) % n]);
        let cross = (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0);
        if !cross.is_finite() {
            return false;
        }
        if cross.abs() > 1e-12 {
            if sign != 0.0 && cross.signum() != sign {
                return false;
            }
            sign = cross.signum();
        }
    }
    sign != 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn patch(name: &str, mu: f64, x: f64, shape: PatchShape) -> PatchSpec {
        PatchSpec {
            name: name.into(),
            mu,
            x_m: x,
            y_m: 0.0,
            angle_rad: 0.0,
            shape,
            grade_rad: 0.0,
            cross_slope_rad: 0.0,
            rolling_resistance: None,
        }
    }

    /// A 10° grade on a patch turned by 90°: rising along world +y, so
    /// gravity pulls along −y with g sin 10° and the load is cos 10°; a
    /// cross-slope of 5° on the unturned patch pulls along −y with
    /// g sin 5°.
    #[test]
    fn slope_gravity_and_load() {
        let square = PatchShape::Rectangle {
            width_m: 4.0,
            height_m: 4.0,
        };
        let mut p = patch("ramp", 0.6, 0.0, square.clone());
        p.angle_rad = 90f64.to_radians();
        p.grade_rad = 10f64.to_radians();
        let mut q = patch("bank", 0.6, 10.0, square);
        q.cross_slope_rad = 5f64.to_radians();
        let t = Terrain::new(0.8, &[p, q]).unwrap();
        assert!(t.is_sloped());
        let s = t.surface_at(0.0, 0.0);
        let g = GRAVITY_MPS2;
        assert!(s.gravity_mps2.x.abs() < 1e-12);
        assert!((s.gravity_mps2.y + g * 10f64.to_radians().sin()).abs() < 1e-12);
        assert!((s.slope_load_factor - 10f64.to_radians().cos()).abs() < 1e-15);
        let b = t.surface_at(10.0, 0.0);
        assert!((b.gravity_mps2.y + g * 5f64.to_radians().sin()).abs() < 1e-12);
        assert_eq!(t.surface_at(30.0, 0.0), Surface::flat(0.8, None));
    }

    #[test]
    fn last_listed_patch_wins_and_edges_count_as_inside() {
        let t = Terrain::new(
            0.8,
            &[
                patch(
                    "gravel",
                    0.4,
                    0.0,
                    PatchShape::Rectangle {
                        width_m: 10.0,
                        height_m: 10.0,
                    },
                ),
                patch("mud", 0.2, 5.0, PatchShape::Circle { radius_m: 2.0 }),
            ],
        )
        .unwrap();
        assert_eq!(t.surface_at(-4.0, 0.0).mu, 0.4);
        assert_eq!(t.surface_at(4.5, 0.0).mu, 0.2); // in both: mud is listed last
        assert_eq!(t.surface_at(6.5, 0.0).mu, 0.2); // mud outside the gravel
        assert_eq!(t.surface_at(20.0, 0.0).mu, 0.8);
        assert_eq!(t.surface_at(-5.0, 0.0).mu, 0.4); // exactly on the gravel edge
        assert_eq!(t.surface_at(20.0, 0.0).patch, None);
    }

    #[test]
    fn rotated_polygon() {
        let tri = PatchShape::Polygon {
            points: vec![(0.0, 0.0), (2.0, 0.0), (0.0, 2.0)],
        };
        let mut p = patch("wet", 0.5, 0.0, tri);
        p.angle_rad = 90f64.to_radians(); // the triangle now spans x ∈ [−2, 0], y ∈ [0, 2]
        let t = Terrain::new(0.9, &[p]).unwrap();
        assert_eq!(t.surface_at(-0.5, 0.5).mu, 0.5);
        assert_eq!(t.surface_at(0.5, 0.5).mu, 0.9);
    }

    #[test]
    fn non_convex_polygon_is_rejected() {
        let dart = PatchShape::Polygon {
            points: vec![(0.0, 0.0), (2.0, 1.0), (0.0, 2.0), (1.0, 1.0)],
        };
        assert!(Terrain::new(0.9, &[patch("dart", 0.5, 0.0, dart)]).is_err());
        assert!(!is_convex(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)]));
    }
}
