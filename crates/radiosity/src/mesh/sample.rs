//! Points on elements: quadrature rules for integrals over an element's area, and
//! area-uniform random points.
//!
//! All points lie exactly on the element's own ray-traced triangles, so rays started from them
//! cannot begin behind their own surface (which matters for slightly twisted quads).

use super::{ElementId, Mesh};
use crate::sampling::triangle_point;
use glam::DVec3;

/// A weighted point on an element: `weight` is the fraction of the element's area it stands for.
#[derive(Clone, Copy, Debug)]
pub struct QuadraturePoint {
    /// Position in metres, on one of the element's ray-traced triangles.
    pub position: DVec3,
    /// Unit normal of the triangle the point lies on (the element's side).
    pub normal: DVec3,
    /// Fraction of the element's area the point stands for.
    pub weight: f64,
}

/// How many points a quadrature rule uses, from coarse to fine.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum QuadratureLevel {
    /// One point at the centroid: exact for linear integrands.
    Centroid,
    /// Three points per triangle (Strang–Fix degree-2 rule).
    Degree2,
    /// Each triangle split into four, three points each: for near and touching pairs.
    Fine,
}

/// Barycentric nodes of the degree-2 rule with interior points (weights 1/3 each).
const DEGREE2: [[f64; 3]; 3] = [
    [2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0],
    [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
    [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0],
];

/// Appends the quadrature points of element `id` at `level` to `out` (cleared first).
pub fn quadrature(
    mesh: &Mesh,
    id: ElementId,
    level: QuadratureLevel,
    out: &mut Vec<QuadraturePoint>,
) {
    out.clear();
    let element = mesh.element(id);
    let inv_area = 1.0 / element.area;
    if level == QuadratureLevel::Centroid {
        out.push(centroid_point(mesh, id));
        return;
    }
    for [a, b, c] in mesh.element_triangle_points(id) {
        let cross = (b - a).cross(c - a);
        let area = 0.5 * cross.length();
        if area <= 0.0 {
            continue;
        }
        let normal = cross / (2.0 * area);
        let mut push_rule = |a: DVec3, b: DVec3, c: DVec3, weight: f64| {
            for w in DEGREE2 {
                out.push(QuadraturePoint {
                    position: a * w[0] + b * w[1] + c * w[2],
                    normal,
                    weight: weight / 3.0,
                });
            }
        };
        let weight = area * inv_area;
        if level == QuadratureLevel::Degree2 {
            push_rule(a, b, c, weight);
        } else {
            let (ab, bc, ca) = ((a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5);
            push_rule(a, ab, ca, weight / 4.0);
            push_rule(ab, b, bc, weight / 4.0);
            push_rule(ca, bc, c, weight / 4.0);
            push_rule(ab, bc, ca, weight / 4.0);
        }
    }
}

/// The element's centroid, moved onto the plane of the triangle nearest to it.
pub fn centroid_point(mesh: &Mesh, id: ElementId) -> QuadraturePoint {
    let element = mesh.element(id);
    let c = element.centroid;
    let mut best = QuadraturePoint {
        position: c,
        normal: element.normal,
        weight: 1.0,
    };
    let mut best_distance = f64::INFINITY;
    for [a, b, t] in mesh.element_triangle_points(id) {
        let n = (b - a).cross(t - a);
        let len = n.length();
        if len <= 0.0 {
            continue;
        }
        let n = n / len;
        let d = (c - a).dot(n);
        if d.abs() < best_distance {
            best_distance = d.abs();
            best.position = c - n * d;
            best.normal = n;
        }
    }
    best
}

/// An area-uniform point on element `id` from two numbers in [0, 1), with the normal of the
/// triangle it lies on. `u1` picks the triangle by area and is then reused within it, so that
/// stratified inputs stay stratified.
pub fn uniform_point(mesh: &Mesh, id: ElementId, u1: f64, u2: f64) -> (DVec3, DVec3) {
    let element = mesh.element(id);
    let mut target = u1 * element.area;
    let mut last = (element.centroid, element.normal);
    for [a, b, c] in mesh.element_triangle_points(id) {
        let cross = (b - a).cross(c - a);
        let area = 0.5 * cross.length();
        if area <= 0.0 {
            continue;
        }
        let normal = cross / (2.0 * area);
        last = (
            triangle_point(a, b, c, (target / area).clamp(0.0, 1.0), u2),
            normal,
        );
        if target <= area {
            break;
        }
        target -= area;
    }
    last
}

/// Barycentric weights of `p` in triangle (a, b, c), computed in the triangle's plane.
pub fn barycentric(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> [f64; 3] {
    let n = (b - a).cross(c - a);
    let area2 = n.length_squared();
    if area2 <= 0.0 {
        return [1.0 / 3.0; 3];
    }
    let wa = (b - p).cross(c - p).dot(n) / area2;
    let wb = (c - p).cross(a - p).dot(n) / area2;
    let wa = wa.clamp(0.0, 1.0);
    let wb = wb.clamp(0.0, 1.0 - wa);
    [wa, wb, 1.0 - wa - wb]
}
