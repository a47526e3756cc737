//! Contact lines: where another surface stands on a surface (a block on the floor), the
//! surface is split along the footprint, so that no element straddles the contact.
//!
//! An element straddling a contact is half lit and half hidden, but it has one radiosity: the
//! hidden half drags the value down where it is seen (a dark band along the base), and since
//! the hidden half's own rays are blocked, the element sends out only part of the power it
//! absorbed — on the Cornell box at 1 000 elements this lost power darkens the whole image
//! by about 1 %. Splitting the surface at the footprint (the floor becomes a polygon with a
//! hole per block, plus the footprints themselves) removes both: elements outside are fully
//! visible, elements inside fully hidden, and the two never share a vertex, so interpolation
//! does not smear one into the other either.
//!
//! A footprint is a closed loop of edges of other, non-coplanar surfaces lying in the
//! surface's plane, strictly inside its outer boundary. Anything else (loops touching the
//! boundary, open chains such as the walls' bottom edges, surfaces with holes) is left as it
//! was: the surface is then meshed whole.

use crate::scene::Scene;
use crate::scene::polygon::{PlanarPolygon, PlanarityTolerance, build_polygon};
use glam::{DVec2, DVec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::builder::build_bvh2;

/// Relative distance (times the surface's own extent) within which points count as on its
/// plane or as the same point: far above f64 rounding of measured scenes, far below any
/// feature. Relative to the surface, not the scene, so that a far-away speck, which grows the
/// scene, does not make a lamp 1 cm below a ceiling count as touching it.
const CONTACT_EPSILON: f64 = 1e-6;

/// A surface split at its contact lines.
pub(super) struct ContactPieces {
    /// The surface less its footprints (one hole per footprint).
    pub outside: PlanarPolygon,
    /// The footprints, counter-clockwise about the surface's normal.
    pub footprints: Vec<PlanarPolygon>,
}

/// Which surfaces can touch which: a BVH over the surfaces' bounding boxes (obvhs's
/// binary BVH), so that a surface looks only at surfaces whose boxes overlap its own. Every
/// surface against every other took hours for the 331 k polygons of the conference room; a
/// uniform grid of 64 cells along the diagonal still took 40 s there, because 206 k of its
/// triangles lie in one 8 cm speck, a single cell.
pub(super) struct ContactIndex {
    /// The exact boxes (padded by the contact epsilon), which decide.
    boxes: Vec<(DVec3, DVec3)>,
    /// The same boxes in f32 relative to `origin`, padded past their rounding, which find
    /// the candidates.
    bvh: Bvh2,
    origin: DVec3,
    /// Index units per metre: 1 / the scene's diagonal, so that f32 holds every scene whose
    /// coordinates f64 holds (in metres, a polygon spanning ±1e50 m overflowed f32 to
    /// infinities, on which the BVH builder panicked).
    units_per_metre: f64,
    /// Per box, in index units: its f32 rounding, padded past.
    pads: Vec<f32>,
}

impl ContactIndex {
    pub(super) fn new(scene: &Scene) -> ContactIndex {
        let boxes: Vec<(DVec3, DVec3)> = scene
            .surfaces
            .iter()
            .map(|s| {
                let (lo, hi) = s.polygon.points.iter().fold(
                    (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
                    |(lo, hi), p| (lo.min(*p), hi.max(*p)),
                );
                let eps = CONTACT_EPSILON * s.polygon.extent();
                (lo - DVec3::splat(eps), hi + DVec3::splat(eps))
            })
            .collect();
        let origin = scene.bounds().0;
        let (lo, hi) = scene.bounds();
        let units_per_metre = 1.0 / (hi - lo).length().max(f64::MIN_POSITIVE);
        // f32 rounds a coordinate relative to the scene's corner by at most f32::EPSILON of
        // its magnitude: each box is padded by four times that, so no overlap is lost.
        let pads = boxes
            .iter()
            .map(|&(lo, hi)| {
                let reach = (lo - origin).abs().max(hi - origin).max_element();
                (4.0 * f64::from(f32::EPSILON) * reach * units_per_metre) as f32 + f32::MIN_POSITIVE
            })
            .collect();
        let mut index = ContactIndex {
            boxes,
            bvh: Bvh2::default(),
            origin,
            units_per_metre,
            pads,
        };
        let aabbs: Vec<Aabb> = (0..index.boxes.len()).map(|t| index.aabb(t)).collect();
        if !aabbs.is_empty() {
            let mut build_time = std::time::Duration::ZERO;
            index.bvh = build_bvh2(&aabbs, BvhBuildParams::fast_build(), &mut build_time);
        }
        index
    }

    fn aabb(&self, t: usize) -> Aabb {
        let (lo, hi) = self.boxes[t];
        let f = |p: DVec3| ((p - self.origin) * self.units_per_metre).as_vec3();
        Aabb::new(
            Vec3A::from(f(lo)) - Vec3A::splat(self.pads[t]),
            Vec3A::from(f(hi)) + Vec3A::splat(self.pads[t]),
        )
    }

    /// Surfaces whose boxes overlap surface `index`'s, in increasing index order.
    fn overlapping(&self, index: usize) -> Vec<usize> {
        let (lo, hi) = self.boxes[index];
        let mut out = Vec::new();
        self.bvh.aabb_traverse(self.aabb(index), |bvh, node| {
            let node = &bvh.nodes[node as usize];
            let first = node.first_index as usize;
            for &t in &bvh.primitive_indices[first..first + node.prim_count as usize] {
                let t = t as usize;
                let (a, b) = self.boxes[t];
                if t != index && a.cmple(hi).all() && b.cmpge(lo).all() {
                    out.push(t);
                }
            }
            true
        });
        out.sort_unstable();
        out.dedup();
        out
    }
}

/// The surface `index` split at the footprints of other surfaces, or `None` when nothing
/// stands strictly inside it (or the split cannot be built, in which case meshing it whole is
/// the safe fallback).
pub(super) fn split_at_contacts(
    scene: &Scene,
    index: usize,
    candidates: &ContactIndex,
) -> Option<ContactPieces> {
    let surface = &scene.surfaces[index];
    let poly = &surface.polygon;
    if poly.ring_starts.len() != 1 {
        return None;
    }
    let eps = CONTACT_EPSILON * poly.extent();
    let n = poly.normal;
    let origin = poly.points[0];
    let u_axis = (poly.points[1] - origin).normalize_or_zero();
    let v_axis = n.cross(u_axis);
    let flat = |p: DVec3| DVec2::new((p - origin).dot(u_axis), (p - origin).dot(v_axis));
    let outline: Vec<DVec2> = poly.points.iter().map(|&p| flat(p)).collect();
    let on_plane = |p: DVec3| n.dot(p - origin).abs() <= eps;
    let strictly_inside =
        |p: DVec3| inside(&outline, flat(p)) && distance_to_outline(&outline, flat(p)) > eps;

    let mut segments: Vec<(DVec3, DVec3)> = Vec::new();
    for t in candidates.overlapping(index) {
        let other = &scene.surfaces[t];
        if t == index || other.polygon.normal.dot(n).abs() > 1.0 - 1e-9 {
            continue;
        }
        let points = &other.polygon.points;
        let starts = &other.polygon.ring_starts;
        for (r, &start) in starts.iter().enumerate() {
            let end = starts.get(r + 1).copied().unwrap_or(points.len());
            for k in start..end {
                let a = points[k];
                let b = points[if k + 1 == end { start } else { k + 1 }];
                if on_plane(a) && on_plane(b) && strictly_inside(a) && strictly_inside(b) {
                    segments.push((a, b));
                }
            }
        }
    }
    if segments.len() < 3 {
        return None;
    }
    let loops = chain_loops(segments, eps);
    if loops.is_empty() {
        return None;
    }
    let tolerance = PlanarityTolerance::default();
    let mut holes = Vec::with_capacity(loops.len());
    let mut footprints = Vec::with_capacity(loops.len());
    for mut ring in loops {
        // Counter-clockwise about the surface's normal (Newell's normal of the loop).
        let mut newell = DVec3::ZERO;
        for k in 0..ring.len() {
            newell += ring[k].cross(ring[(k + 1) % ring.len()]);
        }
        if newell.dot(n) < 0.0 {
            ring.reverse();
        }
        footprints.push(build_polygon(&ring, &[], tolerance).ok()?);
        holes.push(ring);
    }
    let outside = build_polygon(&poly.points, &holes, tolerance).ok()?;
    Some(ContactPieces {
        outside,
        footprints,
    })
}

/// Joins segments end to end into closed loops (points within `eps` are the same); segments
/// that do not close a loop are dropped.
fn chain_loops(mut segments: Vec<(DVec3, DVec3)>, eps: f64) -> Vec<Vec<DVec3>> {
    let mut loops = Vec::new();
    while let Some((first, mut end)) = segments.pop() {
        let mut ring = vec![first];
        let closed = loop {
            if end.distance(first) <= eps {
                break true;
            }
            let Some(k) = segments
                .iter()
                .position(|(a, b)| a.distance(end) <= eps || b.distance(end) <= eps)
            else {
                break false;
            };
            let (a, b) = segments.swap_remove(k);
            ring.push(end);
            end = if a.distance(end) <= eps { b } else { a };
        };
        if closed && ring.len() >= 3 {
            loops.push(ring);
        }
    }
    loops
}

/// Crossing-number point-in-polygon test in the plane.
fn inside(outline: &[DVec2], p: DVec2) -> bool {
    let mut crossings = false;
    for k in 0..outline.len() {
        let a = outline[k];
        let b = outline[(k + 1) % outline.len()];
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x {
                crossings = !crossings;
            }
        }
    }
    crossings
}

/// Distance from `p` to the nearest edge of the outline.
fn distance_to_outline(outline: &[DVec2], p: DVec2) -> f64 {
    (0..outline.len())
        .map(|k| {
            let a = outline[k];
            let b = outline[(k + 1) % outline.len()];
            let ab = b - a;
            let t = if ab.length_squared() > 0.0 {
                ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            p.distance(a + ab * t)
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cornell_floor_splits_at_both_blocks_and_nothing_else_does() {
        let scene = crate::scene::builtin::cornell_box();
        for (index, surface) in scene.surfaces.iter().enumerate() {
            let pieces = split_at_contacts(&scene, index, &ContactIndex::new(&scene));
            if surface.name == "floor" {
                let pieces = pieces.expect("the blocks stand on the floor");
                assert_eq!(pieces.footprints.len(), 2);
                // The pieces tile the floor exactly.
                let sum: f64 =
                    pieces.outside.area + pieces.footprints.iter().map(|f| f.area).sum::<f64>();
                assert!((sum - surface.polygon.area).abs() < 1e-9 * surface.polygon.area);
            } else {
                assert!(pieces.is_none(), "{} was split", surface.name);
            }
        }
    }
}
