//! Edges and where they touch: crossing, touching and fold-back tests within and between rings, by brute force for few edges and with a uniform grid for many.

use super::*;

/// One edge of a ring: from point `a` to point `b` (indices into the concatenated points).
#[derive(Clone, Copy, Debug)]
pub(super) struct Edge {
    pub(super) ring: usize,
    pub(super) index: usize,
    pub(super) a: usize,
    pub(super) b: usize,
}

impl Edge {
    /// Edges that share a vertex meet by construction and are not tested against each other.
    pub(super) fn adjacent(&self, other: &Edge) -> bool {
        self.a == other.a || self.a == other.b || self.b == other.a || self.b == other.b
    }

    pub(super) fn problem_with(&self, other: &Edge) -> PolygonProblem {
        PolygonProblem::SelfIntersecting {
            ring_a: RingName::from_index(self.ring),
            edge_a: self.index,
            ring_b: RingName::from_index(other.ring),
            edge_b: other.index,
        }
    }
}

pub(super) fn ring_edges(ranges: &[Range<usize>]) -> Vec<Edge> {
    ranges
        .iter()
        .enumerate()
        .flat_map(|(ring, range)| {
            let n = range.len();
            let s = range.start;
            (0..n).map(move |index| Edge {
                ring,
                index,
                a: s + index,
                b: s + (index + 1) % n,
            })
        })
        .collect()
}

/// Adjacent edges meet at their shared vertex, but they must not fold back over each other
/// (a zero-width spike), which the pairwise test of non-adjacent edges cannot see.
pub(super) fn find_fold(flat: &[DVec2], ranges: &[Range<usize>]) -> Option<PolygonProblem> {
    ranges.iter().enumerate().find_map(|(r, range)| {
        let n = range.len();
        (0..n).find_map(|i| {
            let prev = (i + n - 1) % n;
            let a = flat[range.start + prev];
            let b = flat[range.start + i];
            let c = flat[range.start + (i + 1) % n];
            let folded = point_segment_distance(c, a, b) <= LINEAR_EPS
                || point_segment_distance(a, b, c) <= LINEAR_EPS;
            folded.then(|| {
                let ring = RingName::from_index(r);
                PolygonProblem::SelfIntersecting {
                    ring_a: ring,
                    edge_a: prev.min(i),
                    ring_b: ring,
                    edge_b: prev.max(i),
                }
            })
        })
    })
}

pub(super) fn cross2(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

pub(super) fn point_segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + t * ab)
}

/// Whether segments `ab` and `cd` cross, or come within `eps` of each other.
pub(super) fn segments_touch(a: DVec2, b: DVec2, c: DVec2, d: DVec2, eps: f64) -> bool {
    let apart = a.x.min(b.x) > c.x.max(d.x) + eps
        || c.x.min(d.x) > a.x.max(b.x) + eps
        || a.y.min(b.y) > c.y.max(d.y) + eps
        || c.y.min(d.y) > a.y.max(b.y) + eps;
    !apart && segment_distance(a, b, c, d) <= eps
}

/// Distance between segments `ab` and `cd`: zero when they cross, otherwise attained at an
/// endpoint of one of them.
pub(super) fn segment_distance(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> f64 {
    let o1 = cross2(b - a, c - a);
    let o2 = cross2(b - a, d - a);
    let o3 = cross2(d - c, a - c);
    let o4 = cross2(d - c, b - c);
    let crossing = ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0))
        && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0));
    if crossing {
        0.0
    } else {
        point_segment_distance(c, a, b)
            .min(point_segment_distance(d, a, b))
            .min(point_segment_distance(a, c, d))
            .min(point_segment_distance(b, c, d))
    }
}

/// The lexicographically first pair `(i, j)`, `i < j`, of non-adjacent edges that cross or
/// come within `eps`.
pub(super) fn first_contact(flat: &[DVec2], edges: &[Edge], eps: f64) -> Option<(usize, usize)> {
    if edges.len() <= BRUTE_FORCE_MAX_EDGES {
        first_contact_brute(flat, edges, eps)
    } else {
        first_contact_grid(flat, edges, eps)
    }
}

pub(super) fn edges_touch(flat: &[DVec2], e: &Edge, f: &Edge, eps: f64) -> bool {
    !e.adjacent(f) && segments_touch(flat[e.a], flat[e.b], flat[f.a], flat[f.b], eps)
}

pub(super) fn first_contact_brute(
    flat: &[DVec2],
    edges: &[Edge],
    eps: f64,
) -> Option<(usize, usize)> {
    edges.iter().enumerate().find_map(|(i, e)| {
        edges[i + 1..]
            .iter()
            .position(|f| edges_touch(flat, e, f, eps))
            .map(|k| (i, i + 1 + k))
    })
}

/// Same answer as [`first_contact_brute`], but each edge is only tested against the edges
/// that share a cell of a uniform grid over the polygon's bounding box.
pub(super) fn first_contact_grid(
    flat: &[DVec2],
    edges: &[Edge],
    eps: f64,
) -> Option<(usize, usize)> {
    let lo = flat.iter().copied().fold(DVec2::INFINITY, DVec2::min) - DVec2::splat(eps);
    let hi = flat.iter().copied().fold(DVec2::NEG_INFINITY, DVec2::max) + DVec2::splat(eps);
    let k = ((edges.len() as f64).sqrt().ceil() as usize).clamp(1, 1024);
    let cell = ((hi - lo) / k as f64).max(DVec2::splat(f64::MIN_POSITIVE));
    let to_cell =
        |x: f64, lo: f64, size: f64| (((x - lo) / size).floor().max(0.0) as usize).min(k - 1);
    // Inclusive cell ranges [x0, x1] × [y0, y1] of each edge's bounding box grown by eps.
    let spans: Vec<[usize; 4]> = edges
        .iter()
        .map(|e| {
            let (p, q) = (flat[e.a], flat[e.b]);
            [
                to_cell(p.x.min(q.x) - eps, lo.x, cell.x),
                to_cell(p.x.max(q.x) + eps, lo.x, cell.x),
                to_cell(p.y.min(q.y) - eps, lo.y, cell.y),
                to_cell(p.y.max(q.y) + eps, lo.y, cell.y),
            ]
        })
        .collect();
    let mut cells: Vec<Vec<usize>> = vec![Vec::new(); k * k];
    for (i, s) in spans.iter().enumerate() {
        for cy in s[2]..=s[3] {
            for cx in s[0]..=s[1] {
                cells[cy * k + cx].push(i);
            }
        }
    }
    let mut best: Option<(usize, usize)> = None;
    for (c, members) in cells.iter().enumerate() {
        let (cx, cy) = (c % k, c / k);
        for (m, &i) in members.iter().enumerate() {
            for &j in &members[m + 1..] {
                // Members are in increasing order, so i < j. Test each pair only in the first
                // cell the two edges share.
                let (si, sj) = (spans[i], spans[j]);
                if (si[0].max(sj[0]), si[2].max(sj[2])) != (cx, cy)
                    || best.is_some_and(|b| b <= (i, j))
                {
                    continue;
                }
                if edges_touch(flat, &edges[i], &edges[j], eps) {
                    best = Some((i, j));
                }
            }
        }
    }
    best
}

/// The pair of non-adjacent edges that come closest: a diagnostic for the rare triangulation
/// failure, pointing at the narrowest place of the polygon. Exact for moderate edge counts;
/// beyond them, the first pair within a growing distance (up to 1 % of the diameter, so that
/// the grid stays sparse).
pub(super) fn nearest_contact(flat: &[DVec2], edges: &[Edge]) -> Option<(usize, usize)> {
    if edges.len() > BRUTE_FORCE_MAX_EDGES {
        return (1..=7).find_map(|k| first_contact_grid(flat, edges, LINEAR_EPS * 10f64.powi(k)));
    }
    let mut best: Option<(f64, usize, usize)> = None;
    for (i, e) in edges.iter().enumerate() {
        for (j, f) in edges.iter().enumerate().skip(i + 1) {
            if e.adjacent(f) {
                continue;
            }
            let d = segment_distance(flat[e.a], flat[e.b], flat[f.a], flat[f.b]);
            if best.is_none_or(|b| d < b.0) {
                best = Some((d, i, j));
            }
        }
    }
    best.map(|(_, i, j)| (i, j))
}
