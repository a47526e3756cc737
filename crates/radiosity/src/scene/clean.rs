//! Clean-up of imported polygons, the same for every file format: real files carry zero-area
//! slivers (the living-room glTF: 3 537 of its 5 088 triangles) and faces stored twice.
//!
//! Dropped: polygons whose area is (numerically) zero, and polygons whose vertex cycle, after
//! welding positions to a grid of 1e-6 of the polygon's own extent, repeats an earlier polygon's
//! with the same winding. A face repeated back to back (opposite winding) is a surface seen
//! from both sides: the first copy becomes two-sided and the second is dropped, since two
//! coincident one-sided faces would make rays pick either at random (black speckle where the
//! back is picked).
//!
//! Both tolerances are relative to the polygon itself, not to the scene: a far-away speck (or
//! a lamp node translated by 1e38) grows the scene, and with it a scene-relative tolerance
//! would drop the whole room as degenerate.

use super::imported::ImportedPolygon;
use glam::DVec3;
use std::collections::HashMap;

/// What [`clean_polygons`] removed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CleanReport {
    /// Polygons dropped as degenerate: not finite, or of area at most (1e-6 of the diagonal of
    /// the polygon's own bounds)²: slivers and points, whatever their size.
    pub degenerate: usize,
    /// Polygons dropped as repeats of an earlier one: the same vertices (to 1e-6 of the
    /// polygon's extent) in the same cyclic order.
    pub duplicate: usize,
    /// Back-to-back pairs merged into one two-sided face.
    pub back_to_back: usize,
}

/// Relative area below which a polygon counts as degenerate: (1e-6 of its own diagonal)².
const DEGENERATE_AREA: f64 = 1e-12;

/// Removes degenerate and duplicate polygons in place.
pub fn clean_polygons(polygons: &mut Vec<ImportedPolygon>) -> CleanReport {
    // Welded coordinates as the bits of the rounded quotient: distinct far beyond i64's range.
    let key =
        |p: &[f64; 3], weld: f64| -> [u64; 3] { p.map(|c| ((c / weld).round() + 0.0).to_bits()) };
    // Canonical cycle: rotated to start at its smallest vertex.
    let canonical = |mut cycle: Vec<[u64; 3]>| -> Vec<[u64; 3]> {
        let start = (0..cycle.len()).min_by_key(|&k| cycle[k]).unwrap_or(0);
        cycle.rotate_left(start);
        cycle
    };
    let mut seen: HashMap<(u64, Vec<[u64; 3]>), usize> = HashMap::new();
    let mut keep = vec![true; polygons.len()];
    let mut make_two_sided = Vec::new();
    let mut report = CleanReport::default();
    for (index, poly) in polygons.iter().enumerate() {
        let diagonal = extent(&poly.vertices);
        if !(diagonal.is_finite() && diagonal > 0.0)
            || newell_area(&poly.vertices) <= DEGENERATE_AREA * diagonal * diagonal
        {
            report.degenerate += 1;
            keep[index] = false;
            continue;
        }
        // Copies have the same extent, so the same weld: it is part of the key.
        let weld = 1e-6 * diagonal;
        let cycle: Vec<[u64; 3]> = poly.vertices.iter().map(|p| key(p, weld)).collect();
        let forward = (weld.to_bits(), canonical(cycle.clone()));
        if seen.contains_key(&forward) {
            report.duplicate += 1;
            keep[index] = false;
            continue;
        }
        let backward = (weld.to_bits(), canonical(cycle.into_iter().rev().collect()));
        if let Some(&first) = seen.get(&backward) {
            report.back_to_back += 1;
            keep[index] = false;
            make_two_sided.push(first);
            continue;
        }
        seen.insert(forward, index);
    }
    for first in make_two_sided {
        polygons[first].two_sided = true;
    }
    let mut index = 0;
    polygons.retain(|_| {
        index += 1;
        keep[index - 1]
    });
    report
}

/// The diagonal of the vertices' bounding box; NaN or infinite where a coordinate is.
fn extent(vertices: &[[f64; 3]]) -> f64 {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for v in vertices {
        let v = DVec3::from_array(*v);
        if !v.is_finite() {
            return f64::NAN;
        }
        lo = lo.min(v);
        hi = hi.max(v);
    }
    (hi - lo).length()
}

/// Area of a (near-)planar polygon by Newell's method; NaN coordinates give NaN (not kept).
fn newell_area(vertices: &[[f64; 3]]) -> f64 {
    let mut n = DVec3::ZERO;
    for k in 0..vertices.len() {
        let a = DVec3::from_array(vertices[k]);
        let b = DVec3::from_array(vertices[(k + 1) % vertices.len()]);
        n += a.cross(b);
    }
    let area = 0.5 * n.length();
    if area.is_finite() { area } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(vertices: [[f64; 3]; 3]) -> ImportedPolygon {
        ImportedPolygon {
            vertices: vertices.to_vec(),
            uvs: None,
            material: 0,
            group: "g".into(),
            two_sided: false,
        }
    }

    #[test]
    fn drops_slivers_and_duplicates_and_merges_back_to_back_faces() {
        let a = [[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]];
        let rotated = [[1., 0., 0.], [0., 1., 0.], [0., 0., 0.]];
        let flipped = [[0., 0., 0.], [0., 1., 0.], [1., 0., 0.]];
        let sliver = [[0., 0., 0.], [1., 0., 0.], [2., 0., 0.]];
        let point = [[0.5, 0.5, 0.], [0.5, 0.5, 0.], [0.5, 0.5, 0.]];
        let mut polys = vec![
            tri(a),
            tri(rotated),
            tri(flipped),
            tri(sliver),
            tri(point),
            tri(a),
        ];
        let report = clean_polygons(&mut polys);
        assert_eq!(
            report,
            CleanReport {
                degenerate: 2,
                duplicate: 2,
                back_to_back: 1,
            }
        );
        // One face is left, made two-sided by its back-to-back twin.
        assert_eq!(polys.len(), 1);
        assert_eq!(polys[0].vertices, a.to_vec());
        assert!(polys[0].two_sided);
    }

    #[test]
    fn non_finite_polygons_are_degenerate() {
        let mut polys = vec![
            tri([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]),
            tri([[f64::NAN, 0., 0.], [1., 0., 0.], [0., 1., 0.]]),
        ];
        let report = clean_polygons(&mut polys);
        assert_eq!(report.degenerate, 1);
        assert_eq!(polys.len(), 1);
    }
}
