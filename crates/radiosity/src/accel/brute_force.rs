//! The reference ray caster: every triangle, every ray, in f64. Slow and obviously right.

use super::{Hit, RayQuery, SEGMENT_EPSILON, Visibility};
use crate::mesh::Mesh;
use glam::DVec3;

/// The reference ray caster: tests every triangle for every ray, in f64.
pub struct BruteForce {
    triangles: Vec<[DVec3; 3]>,
    trim: Trim,
}

/// How much of each segment end is not tested.
enum Trim {
    /// A fixed length, metres.
    Fixed(f64),
    /// The lift at the end, as the BVH casters trim ([`crate::mesh::lift_at`]).
    Local { origin: DVec3, largest_surface: f64 },
}

impl Trim {
    fn at(&self, p: DVec3) -> f64 {
        match *self {
            Trim::Fixed(length) => length,
            Trim::Local {
                origin,
                largest_surface,
            } => crate::mesh::lift_at(origin, largest_surface, p),
        }
    }
}

impl BruteForce {
    /// A caster over the triangles of `mesh`.
    pub fn new(mesh: &Mesh) -> BruteForce {
        let triangles = mesh
            .triangles
            .iter()
            .map(|t| t.vertices.map(|v| mesh.vertices[v.0 as usize]))
            .collect();
        BruteForce {
            triangles,
            trim: Trim::Local {
                origin: mesh.origin,
                largest_surface: mesh.largest_surface,
            },
        }
    }

    /// A caster over given triangles in a scene of diagonal `scale` (metres): segment ends
    /// are trimmed by [`SEGMENT_EPSILON`] times `scale`.
    pub fn from_triangles(triangles: Vec<[DVec3; 3]>, scale: f64) -> BruteForce {
        BruteForce {
            triangles,
            trim: Trim::Fixed(SEGMENT_EPSILON * scale),
        }
    }
}

/// Möller–Trumbore, two-sided, in f64: distance along `d` or `None`.
pub fn intersect_triangle(o: DVec3, d: DVec3, [a, b, c]: &[DVec3; 3]) -> Option<f64> {
    let e1 = *b - *a;
    let e2 = *c - *a;
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-300 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - *a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(e2.dot(q) * inv)
}

impl Visibility for BruteForce {
    fn segment_clear(&self, from: DVec3, to: DVec3) -> bool {
        let d = to - from;
        let length = d.length();
        let (start, end) = (self.trim.at(from), self.trim.at(to));
        if length <= start + end {
            return true;
        }
        let dir = d / length;
        !self.triangles.iter().any(|tri| {
            intersect_triangle(from, dir, tri).is_some_and(|t| t >= start && t <= length - end)
        })
    }

    fn blockers(&self) -> Option<&[[DVec3; 3]]> {
        Some(&self.triangles)
    }
}

impl RayQuery for BruteForce {
    fn closest_hit(&self, origin: DVec3, direction: DVec3) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for (index, tri) in self.triangles.iter().enumerate() {
            if let Some(t) = intersect_triangle(origin, direction, tri)
                && t >= 0.0
                && best.is_none_or(|b| t < b.t)
            {
                best = Some(Hit {
                    triangle: index as u32,
                    t,
                });
            }
        }
        best
    }
}
