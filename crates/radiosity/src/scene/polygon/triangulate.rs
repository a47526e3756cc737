//! Ear-clipping triangulation with `earcutr`, re-wound about the normal and checked against the polygon's area.

use super::*;

pub(super) struct Triangulation {
    pub(super) triangles: Vec<[u32; 3]>,
    /// Sum of the 3-D triangle areas.
    pub(super) area: f64,
    /// Sum of the projected triangle areas, in normalised units (comparable to `ring_area`).
    pub(super) flat_area: f64,
}

/// Ear-clips the projected polygon and winds every triangle counter-clockwise about `normal`
/// on the original 3-D points. `None` if the ear clipper reports an error.
pub(super) fn triangulate(
    points: &[DVec3],
    flat: &[DVec2],
    ring_starts: &[usize],
    normal: DVec3,
    diameter: f64,
) -> Option<Triangulation> {
    let coords: Vec<f64> = flat.iter().flat_map(|q| [q.x, q.y]).collect();
    let indices = earcutr::earcut(&coords, &ring_starts[1..], 2).ok()?;
    let degenerate = DEGENERATE_TRIANGLE * diameter * diameter;
    let mut out = Triangulation {
        triangles: Vec::with_capacity(indices.len() / 3),
        area: 0.0,
        flat_area: 0.0,
    };
    for t in indices.chunks_exact(3) {
        let (i, mut j, mut k) = (t[0], t[1], t[2]);
        let (Some(a), Some(b), Some(c)) = (points.get(i), points.get(j), points.get(k)) else {
            continue;
        };
        let cross = (*b - *a).cross(*c - *a);
        let along = cross.dot(normal);
        if along.abs() <= degenerate {
            continue;
        }
        if along < 0.0 {
            std::mem::swap(&mut j, &mut k);
        }
        let (Ok(ti), Ok(tj), Ok(tk)) = (u32::try_from(i), u32::try_from(j), u32::try_from(k))
        else {
            continue;
        };
        out.triangles.push([ti, tj, tk]);
        out.area += 0.5 * cross.length();
        out.flat_area += 0.5 * cross2(flat[j] - flat[i], flat[k] - flat[i]).abs();
    }
    Some(out)
}
