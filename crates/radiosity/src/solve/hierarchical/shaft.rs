//! Shaft culling (Haines & Wallace 1994): a conservative test that nothing can block any
//! segment between two pieces of the scene, so that their link needs no visibility rays.
//!
//! The shaft of two boxes is the intersection of their union box with, for each of the three
//! coordinate planes, the prism over the 2-D convex hull of the two boxes' projections. Each
//! of those contains the convex hull of the two boxes, so every segment between a point of one
//! box and a point of the other lies in the shaft; a blocker triangle outside the shaft (all
//! its corners on the outer side of one of its planes) cannot cross such a segment. When every
//! blocker is outside, the pair is certainly fully visible: the rays it would cast would all
//! arrive, so skipping them changes no result (tests/hierarchical.rs checks the results are
//! identical). Blockers lying on the shaft's boundary (a wall through the edge of a floor
//! piece, the pieces' own surfaces) count as outside: a segment between interior points of
//! the pieces touches that boundary only at its ends.
//!
//! The boxes are the nodes' element boxes grown along each element's normal by the lift that
//! visibility rays start and end at (`formfactor::clear_between`), so the lifted end points
//! lie in them too. The test is conservative, not exact: a blocker near a corner of the shaft
//! may be kept although it misses the convex hull, which only costs the rays it saves.

use super::tree::Tree;
use crate::mesh::Mesh;
use glam::DVec3;

/// Blocker triangles per leaf of the blockers' tree.
const LEAF_TRIANGLES: usize = 4;

/// The most blockers (after the walls are left out) for which shafts are tested. Measured on
/// the built-in Cornell box, whose red wall is twisted, so that its mesh triangles stay
/// blockers (5 118 at 16 000 elements, 31 000 at 100 000): the test proved 20–30 % of the
/// pairs clear and saved 9–23 % of the rays, but took as much CPU time as they did (the
/// twisted triangles lie along the boundary of every shaft beside the wall, and each test
/// then visits its budget of nodes before giving up).
const MAX_BLOCKERS: usize = 256;

/// Nodes of the blockers' tree one shaft test may visit before it gives up (conservatively,
/// as "may be blocked").
const MAX_VISITS: usize = 32;

/// The inside of a plane: n · x ≤ d.
#[derive(Clone, Copy, Debug)]
struct Plane {
    n: DVec3,
    d: f64,
}

/// Bounding planes of a shaft: six of the union box, up to four bridges per coordinate
/// plane.
pub struct Shaft {
    planes: [Plane; 18],
    count: usize,
}

impl Shaft {
    /// The shaft between boxes `a` and `b`, each (lo, hi).
    pub fn new(a: (DVec3, DVec3), b: (DVec3, DVec3)) -> Shaft {
        let mut shaft = Shaft {
            planes: [Plane {
                n: DVec3::ZERO,
                d: 0.0,
            }; 18],
            count: 0,
        };
        let (lo, hi) = (a.0.min(b.0), a.1.max(b.1));
        for k in 0..3 {
            let mut e = DVec3::ZERO;
            e[k] = 1.0;
            shaft.push(-e, -lo[k]);
            shaft.push(e, hi[k]);
        }
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            // A corner of the projections where one box reaches past the other along i and
            // the other past the first along j needs a bridge: the plane through the two
            // boxes' corners there, parallel to the third axis (Haines & Wallace's rule).
            for corner in 0..4 {
                let (hi_i, hi_j) = (corner & 1 == 1, corner & 2 == 2);
                let pick = |(lo, hi): (DVec3, DVec3), k: usize, high: bool| {
                    if high { hi[k] } else { lo[k] }
                };
                let past = |x: f64, y: f64, high: bool| if high { x > y } else { x < y };
                let (ai, aj) = (pick(a, i, hi_i), pick(a, j, hi_j));
                let (bi, bj) = (pick(b, i, hi_i), pick(b, j, hi_j));
                let bridge = (past(ai, bi, hi_i) && past(bj, aj, hi_j))
                    || (past(bi, ai, hi_i) && past(aj, bj, hi_j));
                if !bridge {
                    continue;
                }
                // Normal across the edge from a's corner to b's, pointing away from the boxes
                // (towards the corner's side).
                let (ex, ey) = (bi - ai, bj - aj);
                let (mut nx, mut ny) = (-ey, ex);
                let (si, sj) = (if hi_i { 1.0 } else { -1.0 }, if hi_j { 1.0 } else { -1.0 });
                if nx * si + ny * sj < 0.0 {
                    (nx, ny) = (-nx, -ny);
                }
                let len = (nx * nx + ny * ny).sqrt();
                if len <= 0.0 {
                    continue;
                }
                let (nx, ny) = (nx / len, ny / len);
                let mut n = DVec3::ZERO;
                n[i] = nx;
                n[j] = ny;
                // Through the farthest corner of either projection, so that rounding never
                // leaves a corner outside.
                let mut d = f64::NEG_INFINITY;
                for (lo, hi) in [a, b] {
                    for k in 0..4 {
                        let x = if k & 1 == 1 { hi[i] } else { lo[i] };
                        let y = if k & 2 == 2 { hi[j] } else { lo[j] };
                        d = d.max(nx * x + ny * y);
                    }
                }
                shaft.push(n, d);
            }
        }
        shaft
    }

    fn push(&mut self, n: DVec3, d: f64) {
        if self.count < self.planes.len() {
            self.planes[self.count] = Plane { n, d };
            self.count += 1;
        }
    }

    /// True when the box lies wholly on or beyond the outer side of one plane (to within
    /// `tolerance`).
    fn excludes_box(&self, lo: DVec3, hi: DVec3, tolerance: f64) -> bool {
        self.planes[..self.count].iter().any(|p| {
            let nearest = DVec3::new(
                if p.n.x >= 0.0 { lo.x } else { hi.x },
                if p.n.y >= 0.0 { lo.y } else { hi.y },
                if p.n.z >= 0.0 { lo.z } else { hi.z },
            );
            p.n.dot(nearest) - p.d >= -tolerance
        })
    }

    /// True when the triangle's corners all lie on or beyond the outer side of one plane.
    fn excludes_triangle(&self, t: &[DVec3; 3], tolerance: f64) -> bool {
        self.planes[..self.count]
            .iter()
            .any(|p| t.iter().all(|v| p.n.dot(*v) - p.d >= -tolerance))
    }
}

/// A node of the blockers' tree: a box, and either two children or a run of triangles.
struct BlockerNode {
    lo: DVec3,
    hi: DVec3,
    /// Children (`leaf` false) or the triangle range (`leaf` true).
    a: u32,
    b: u32,
    leaf: bool,
}

/// The scene's blocker triangles in a binary box tree, and each hierarchy node's box grown
/// by the rays' lift.
pub struct Shafts {
    nodes: Vec<BlockerNode>,
    triangles: Vec<[DVec3; 3]>,
    /// Each triangle's plane (unit normal, offset); a zero normal for a triangle without area.
    planes: Vec<(DVec3, f64)>,
    /// Per hierarchy node: the box of its elements, each grown along its normal by the lift.
    lo: Vec<DVec3>,
    hi: Vec<DVec3>,
    tolerance: f64,
}

impl Shafts {
    /// `points` are the corners of the scene's polygons, whose convex hulls hold every
    /// element: a blocker with all of them on one side of its plane (a wall of a room) cannot
    /// separate two points of the scene, and is left out.
    ///
    /// `None` when more than [`MAX_BLOCKERS`] blockers are left: then a test would cost more
    /// than the rays it saves.
    pub fn new(
        tree: &Tree,
        mesh: &Mesh,
        blockers: &[[DVec3; 3]],
        points: &[DVec3],
    ) -> Option<Shafts> {
        // Relative to each blocker's own size, not the scene's: a far-away speck would make
        // the scene's tolerance larger than a room.
        let side_tolerance = |t: &[DVec3; 3]| {
            1e-9 * t[0]
                .distance(t[1])
                .max(t[1].distance(t[2]))
                .max(t[2].distance(t[0]))
        };
        let mut triangles: Vec<[DVec3; 3]> = blockers
            .iter()
            .filter(|t| splits_the_scene(t, points, side_tolerance(t)))
            .copied()
            .collect();
        if triangles.len() > MAX_BLOCKERS {
            return None;
        }
        let mut nodes = Vec::with_capacity(2 * triangles.len() / LEAF_TRIANGLES + 1);
        if !triangles.is_empty() {
            build(&mut nodes, &mut triangles, 0);
        }
        let mut lo = vec![DVec3::ZERO; tree.nodes.len()];
        let mut hi = vec![DVec3::ZERO; tree.nodes.len()];
        // Children have higher ids than their parents.
        for id in (0..tree.nodes.len()).rev() {
            let node = &tree.nodes[id];
            if node.is_leaf() {
                let lift = mesh.lift_at(node.lo).max(mesh.lift_at(node.hi));
                let out = node.normal * lift;
                lo[id] = node.lo.min(node.lo + out);
                hi[id] = node.hi.max(node.hi + out);
            } else {
                let [a, b] = node.children.map(|c| c as usize);
                lo[id] = lo[a].min(lo[b]);
                hi[id] = hi[a].max(hi[b]);
            }
        }
        Some(Shafts {
            nodes,
            planes: triangles.iter().map(plane_of).collect(),
            triangles,
            lo,
            hi,
            // Far below any feature of a scene, far above the rounding of the planes.
            // (the planes are in world coordinates, rounded relative to their magnitude).
            tolerance: 1e-12 * (mesh.largest_surface + mesh.origin.abs().max_element()),
        })
    }

    /// True when no blocker can cross a segment between hierarchy nodes p and q.
    pub fn clear(&self, p: u32, q: u32) -> bool {
        let (p, q) = (p as usize, q as usize);
        let (a, b) = ((self.lo[p], self.hi[p]), (self.lo[q], self.hi[q]));
        self.clear_in(&Shaft::new(a, b), &corners(a, b))
    }

    /// True when every blocker lies outside the shaft or on one side of a plane that has
    /// every corner of the two boxes on its other side.
    fn clear_in(&self, shaft: &Shaft, corners: &[DVec3]) -> bool {
        if self.nodes.is_empty() {
            return true;
        }
        let mut stack = [0u32; 64];
        let mut top = 1;
        let mut visits = 0;
        while top > 0 {
            visits += 1;
            if visits > MAX_VISITS {
                // Blockers along the shaft's boundary (the mesh triangles of a surface that
                // is not quite flat) would take longer to rule out than the rays take.
                return false;
            }
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if shaft.excludes_box(node.lo, node.hi, self.tolerance) {
                continue;
            }
            if node.leaf {
                let range = node.a as usize..node.b as usize;
                if !self.triangles[range.clone()]
                    .iter()
                    .zip(&self.planes[range])
                    .all(|(t, plane)| {
                        shaft.excludes_triangle(t, self.tolerance)
                            || plane_separates(*plane, corners, self.tolerance)
                    })
                {
                    return false;
                }
            } else if top + 2 <= stack.len() {
                stack[top] = node.a;
                stack[top + 1] = node.b;
                top += 2;
            } else {
                // Deeper than the stack: give up, which is conservative.
                return false;
            }
        }
        true
    }
}

/// True unless every point lies on one side of the triangle's plane (to within `tolerance`),
/// or the triangle has no area.
fn splits_the_scene(t: &[DVec3; 3], points: &[DVec3], tolerance: f64) -> bool {
    let n = (t[1] - t[0]).cross(t[2] - t[0]);
    let len = n.length();
    if len <= 0.0 {
        return false;
    }
    let n = n / len;
    let d = n.dot(t[0]);
    let (mut below, mut above) = (false, false);
    for p in points {
        let s = n.dot(*p) - d;
        below |= s < -tolerance;
        above |= s > tolerance;
        if below && above {
            return true;
        }
    }
    false
}

/// The corners of two boxes.
fn corners(a: (DVec3, DVec3), b: (DVec3, DVec3)) -> [DVec3; 16] {
    let mut out = [DVec3::ZERO; 16];
    for (k, c) in out.iter_mut().enumerate() {
        let (lo, hi) = if k < 8 { a } else { b };
        *c = DVec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        );
    }
    out
}

/// The plane of a triangle: unit normal and offset (a zero normal when it has no area).
fn plane_of(t: &[DVec3; 3]) -> (DVec3, f64) {
    let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero();
    (n, n.dot(t[0]))
}

/// True when `corners` (of the two boxes; their convex hull holds every segment between the
/// boxes) all lie on one side of the plane, to within `tolerance`; always for a triangle
/// without area, which blocks nothing.
fn plane_separates((n, d): (DVec3, f64), corners: &[DVec3], tolerance: f64) -> bool {
    if corners.is_empty() {
        return false;
    }
    if n == DVec3::ZERO {
        return true;
    }
    let (mut below, mut above) = (false, false);
    for c in corners {
        let s = n.dot(*c) - d;
        below |= s < -tolerance;
        above |= s > tolerance;
    }
    !(below && above)
}

fn bounds(triangles: &[[DVec3; 3]]) -> (DVec3, DVec3) {
    triangles.iter().flatten().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    )
}

/// Builds the subtree over `triangles` (which start at index `first` of the whole list) by
/// median splits of the centroids along the longest axis; returns its node id.
fn build(nodes: &mut Vec<BlockerNode>, triangles: &mut [[DVec3; 3]], first: usize) -> u32 {
    let (lo, hi) = bounds(triangles);
    let id = nodes.len();
    nodes.push(BlockerNode {
        lo,
        hi,
        a: first as u32,
        b: (first + triangles.len()) as u32,
        leaf: true,
    });
    if triangles.len() <= LEAF_TRIANGLES {
        return id as u32;
    }
    let centroid = |t: &[DVec3; 3]| (t[0] + t[1] + t[2]) / 3.0;
    let (clo, chi) = triangles.iter().map(centroid).fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    );
    let extent = chi - clo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = triangles.len() / 2;
    triangles.select_nth_unstable_by(mid, |a, b| centroid(a)[axis].total_cmp(&centroid(b)[axis]));
    let (left, right) = triangles.split_at_mut(mid);
    let a = build(nodes, left, first);
    let b = build(nodes, right, first + mid);
    nodes[id].a = a;
    nodes[id].b = b;
    nodes[id].leaf = false;
    id as u32
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::accel::{BruteForce, Visibility};
    use crate::sampling::rng::Pcg32;

    /// A random box in the unit cube, flat along one axis half of the time.
    fn random_box(rng: &mut Pcg32) -> (DVec3, DVec3) {
        let a = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64());
        let mut size = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 0.3;
        if rng.next_f64() < 0.5 {
            size[rng.below(3) as usize] = 0.0;
        }
        (a, a + size)
    }

    fn point_in(rng: &mut Pcg32, (lo, hi): (DVec3, DVec3)) -> DVec3 {
        lo + (hi - lo) * DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64())
    }

    #[test]
    fn the_shaft_holds_every_segment_between_its_boxes() {
        let mut rng = Pcg32::new(3, 0);
        for _ in 0..2000 {
            let (a, b) = (random_box(&mut rng), random_box(&mut rng));
            let shaft = Shaft::new(a, b);
            for _ in 0..20 {
                let (x, y) = (point_in(&mut rng, a), point_in(&mut rng, b));
                let p = x + (y - x) * rng.next_f64();
                for plane in &shaft.planes[..shaft.count] {
                    assert!(plane.n.dot(p) - plane.d <= 1e-12, "{a:?} {b:?} {p:?}");
                }
            }
        }
    }

    #[test]
    fn boxes_on_a_diagonal_get_two_bridges() {
        // Two unit squares on a diagonal: their hull is a hexagon with two bridge edges.
        let shaft = Shaft::new(
            (DVec3::ZERO, DVec3::new(1.0, 1.0, 1.0)),
            (DVec3::new(2.0, 2.0, 0.0), DVec3::new(3.0, 3.0, 1.0)),
        );
        // Box faces 6, bridges: 2 in (x, y); none in (x, z) or (y, z), where the
        // projections are rectangles side by side.
        assert_eq!(shaft.count, 8);
        // The point (0.2, 2.8) lies in the union box but outside the hull.
        let outside = [
            DVec3::new(0.1, 2.9, 0.0),
            DVec3::new(0.3, 2.7, 0.5),
            DVec3::new(0.2, 2.8, 1.0),
        ];
        assert!(shaft.excludes_triangle(&outside, 0.0));
    }

    #[test]
    fn a_clear_shaft_lets_every_segment_through() {
        // Random blockers; whenever the shaft of two random boxes is called clear, no random
        // segment between the boxes may be blocked (brute-force rays); and the test must call
        // a good share of pairs clear, or it saves nothing.
        let mut rng = Pcg32::new(5, 0);
        let mut triangles = Vec::new();
        for _ in 0..12 {
            let c = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64());
            let p = |rng: &mut Pcg32| {
                c + DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 0.15
            };
            triangles.push([p(&mut rng), p(&mut rng), p(&mut rng)]);
        }
        let brute = BruteForce::from_triangles(triangles.clone(), 1.0);
        let mut nodes = Vec::new();
        let mut sorted = triangles.clone();
        build(&mut nodes, &mut sorted, 0);
        let shafts = Shafts {
            planes: sorted.iter().map(plane_of).collect(),
            nodes,
            triangles: sorted,
            lo: Vec::new(),
            hi: Vec::new(),
            tolerance: 0.0,
        };
        let (mut clear, mut blocked_somewhere) = (0, 0);
        for _ in 0..3000 {
            let (a, b) = (random_box(&mut rng), random_box(&mut rng));
            let said_clear = shafts.clear_in(&Shaft::new(a, b), &corners(a, b));
            let mut any_blocked = false;
            for _ in 0..30 {
                let (x, y) = (point_in(&mut rng, a), point_in(&mut rng, b));
                if !brute.segment_clear(x, y) {
                    any_blocked = true;
                    assert!(!said_clear, "a clear shaft blocked {x:?} → {y:?}");
                }
            }
            clear += usize::from(said_clear);
            blocked_somewhere += usize::from(any_blocked);
        }
        assert!(
            clear > 300,
            "{clear} clear of 3000 ({blocked_somewhere} blocked)"
        );
    }
}
