//! Terrain: friction patches as parry2d shapes on a ground of default μ.
//!
//! **Overlap rule:** patches are layers painted in the order they are listed;
//! where several contain a point, the *last* listed wins. A point exactly on a
//! patch edge counts as inside (parry's `contains_point` is inclusive).

use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::{Ball, ConvexPolygon, Cuboid};
use serde::{Deserialize, Serialize};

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
    mu: f64,
}

/// The ground: a default μ and the patches over it.
pub struct Terrain {
    default_mu: f64,
    patches: Vec<Patch>,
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

/// Which surface a point lies on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Friction coefficient there.
    pub mu: f64,
    /// Index of the patch in the scenario's list, or `None` for the default ground.
    pub patch: Option<usize>,
}

impl Terrain {
    /// Builds the terrain; `specs` are assumed range-checked (μ > 0, sizes > 0).
    pub fn new(default_mu: f64, specs: &[PatchSpec]) -> Result<Self, PatchError> {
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
                mu: spec.mu,
            });
        }
        Ok(Self {
            default_mu,
            patches,
        })
    }

    /// The surface under world point (x, y) in m: the last listed patch that
    /// contains it, else the default ground.
    pub fn surface_at(&self, x_m: f64, y_m: f64) -> Surface {
        let p = Vector::new(x_m, y_m);
        for (i, patch) in self.patches.iter().enumerate().rev() {
            let inside = match &patch.shape {
                Shape::Cuboid(s) => s.contains_point(&patch.pose, p),
                Shape::Ball(s) => s.contains_point(&patch.pose, p),
                Shape::Polygon(s) => s.contains_point(&patch.pose, p),
            };
            if inside {
                return Surface {
                    mu: patch.mu,
                    patch: Some(i),
                };
            }
        }
        Surface {
            mu: self.default_mu,
            patch: None,
        }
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
        }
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
