//! Validation steps of [`build_polygon`](super::build_polygon): ring sizes, diameter, duplicates, the plane's normal, and the holes' containment.

use super::*;

/// The index range of each ring in the concatenated point list.
pub(super) fn ring_ranges(starts: &[usize], total: usize) -> Vec<Range<usize>> {
    starts
        .iter()
        .enumerate()
        .map(|(r, &s)| s..starts.get(r + 1).copied().unwrap_or(total))
        .collect()
}

/// Largest distance between two points: exact for moderate counts, else the bounding-box
/// diagonal (an over-estimate by at most √3, harmless for relative tolerances).
pub(super) fn diameter(points: &[DVec3]) -> f64 {
    if points.len() <= EXACT_DIAMETER_MAX_POINTS {
        let mut max2 = 0.0_f64;
        for (i, p) in points.iter().enumerate() {
            for q in &points[i + 1..] {
                max2 = max2.max(p.distance_squared(*q));
            }
        }
        max2.sqrt()
    } else {
        let lo = points.iter().copied().fold(DVec3::INFINITY, DVec3::min);
        let hi = points.iter().copied().fold(DVec3::NEG_INFINITY, DVec3::max);
        lo.distance(hi)
    }
}

/// The first pair of consecutive vertices (in ring order, wrapping around) closer than
/// [`LINEAR_EPS`] by the given distance.
pub(super) fn find_duplicate(
    ranges: &[Range<usize>],
    distance: impl Fn(usize, usize) -> f64,
) -> Option<PolygonProblem> {
    ranges.iter().enumerate().find_map(|(r, range)| {
        let n = range.len();
        (0..n)
            .find(|&i| distance(range.start + i, range.start + (i + 1) % n) <= LINEAR_EPS)
            .map(|vertex| PolygonProblem::DuplicateVertex {
                ring: RingName::from_index(r),
                vertex,
            })
    })
}

/// Newell's method: the components of the normal are twice the signed areas of the ring's
/// projections on the yz, zx and xy planes. Unlike the cross product of two edges it uses
/// every vertex, so it is correct for non-convex rings and averages out a small twist.
pub(super) fn newell_normal(ring: &[DVec3]) -> DVec3 {
    let mut n = DVec3::ZERO;
    for (i, a) in ring.iter().enumerate() {
        let b = ring[(i + 1) % ring.len()];
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    n
}

/// A unit normal of the plane spanned by the points, for rings whose Newell vector vanishes.
/// `None` when the points are (nearly) collinear. Works on normalised coordinates.
pub(super) fn spanning_normal(local: &[DVec3]) -> Option<DVec3> {
    let a = *local.first()?;
    let far = |best: DVec3, p: &DVec3| {
        if a.distance_squared(*p) > a.distance_squared(best) {
            *p
        } else {
            best
        }
    };
    let b = local.iter().fold(a, far);
    let n = local
        .iter()
        .map(|p| (b - a).cross(*p - a))
        .fold(DVec3::ZERO, |best, c| {
            if c.length_squared() > best.length_squared() {
                c
            } else {
                best
            }
        });
    (0.5 * n.length() >= AREA_EPS).then(|| n.normalize())
}

/// The signed area of a 2-D ring (shoelace formula), positive when counter-clockwise.
pub(super) fn ring_area(ring: &[DVec2]) -> f64 {
    let n = ring.len();
    0.5 * (0..n)
        .map(|i| cross2(ring[i], ring[(i + 1) % n]))
        .sum::<f64>()
}

/// Even-odd point-in-ring test. Only used for points well away from the ring's edges (the
/// contact test has already run), where it is unambiguous.
pub(super) fn point_in_ring(p: DVec2, ring: &[DVec2]) -> bool {
    let n = ring.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// With no edges touching, every ring lies entirely inside or entirely outside each other
/// ring, so one vertex decides: each hole must be inside the outer ring and outside the
/// other holes.
pub(super) fn check_holes(flat: &[DVec2], ranges: &[Range<usize>]) -> Result<(), PolygonProblem> {
    let outer = &flat[ranges[0].clone()];
    for (h, hole) in ranges[1..].iter().enumerate() {
        let probe = flat[hole.start];
        let nested = ranges[1..]
            .iter()
            .enumerate()
            .any(|(g, other)| g != h && point_in_ring(probe, &flat[other.clone()]));
        if !point_in_ring(probe, outer) || nested {
            return Err(PolygonProblem::HoleOutside { hole: h });
        }
    }
    Ok(())
}
