//! Validation and triangulation of scene polygons.
//!
//! Scene files describe surfaces as 3-D polygons: an outer ring of vertices and optional hole
//! rings. Measured or hand-written data is rarely exactly planar (the measured Cornell box walls
//! are twisted by a millimetre or so), so a polygon is accepted when it is *nearly* planar and
//! rejected, with a sentence that says what is wrong and how to fix it, when it is grossly
//! non-planar, self-intersecting, degenerate or has misplaced holes.
//!
//! The pipeline of [`build_polygon`]:
//!
//! 1. ring sizes and finite coordinates;
//! 2. diameter, centroid, and coordinates normalised to the diameter, so that every tolerance
//!    below is relative to the size of the polygon and independent of the scene's units;
//! 3. consecutive duplicate vertices;
//! 4. the best-fit plane: the normal from Newell's method on the outer ring, the plane through
//!    the centroid of all vertices;
//! 5. planarity against [`PlanarityTolerance`];
//! 6. projection onto the plane, then edge-crossing, edge-touching and fold-back tests within
//!    and between rings, and containment of the holes;
//! 7. ear-clipping triangulation with `earcutr`, triangles re-wound counter-clockwise about
//!    the normal, and a check that the triangles cover exactly the polygon's area.
//!
//! The original 3-D vertices are kept in the result; only the validation and the choice of
//! triangles happen in the projected plane. Two slightly twisted neighbouring quads that share
//! an edge therefore stay watertight.

use std::fmt;
use std::ops::Range;

use glam::{DVec2, DVec3};

mod contact;
mod problem;
mod triangulate;
mod validate;

use contact::*;
pub use problem::{PolygonProblem, RingName};
use triangulate::*;
use validate::*;

/// Largest coordinate magnitude accepted. Beyond it squared distances could overflow `f64`,
/// and no scene in metres comes anywhere near it.
pub(crate) const MAX_COORDINATE: f64 = 1e100;

/// Distance, relative to the diameter, below which two vertices coincide or an edge touches
/// another one.
const LINEAR_EPS: f64 = 1e-9;

/// Area, relative to the squared diameter, below which a polygon has zero area.
const AREA_EPS: f64 = 1e-12;

/// Twice the area, relative to the squared diameter, at or below which a triangle returned by
/// the ear clipper is degenerate (at the level of the rounding error of its coordinates) and
/// is dropped.
const DEGENERATE_TRIANGLE: f64 = 1e-14;

/// Relative agreement required between the triangles' area and the polygon's area.
const AREA_MATCH: f64 = 1e-9;

/// Up to this many points the diameter is the exact largest pairwise distance (O(n²));
/// beyond it the bounding-box diagonal is used, which is at most √3 times larger.
const EXACT_DIAMETER_MAX_POINTS: usize = 4096;

/// Up to this many edges every pair of edges is tested (O(n²)); beyond it a uniform grid
/// limits the tests to edges that share a cell.
const BRUTE_FORCE_MAX_EDGES: usize = 2000;

/// How far from planar a polygon may be before it is rejected as grossly non-planar.
///
/// Real scene data is measured or rounded, so a small twist must be tolerated: the
/// triangulation keeps the original vertices and is therefore exact wherever the polygon is.
/// Only polygons whose twist would make the "polygon" a poor description of the surface are
/// rejected.
#[derive(Clone, Copy, Debug)]
pub struct PlanarityTolerance {
    /// Largest allowed distance of a vertex from the best-fit plane, divided by the polygon's
    /// diameter. A NaN value acts as the default; a negative value acts as zero.
    pub relative: f64,
}

impl Default for PlanarityTolerance {
    /// 2 % of the diameter: accepts measured data such as the Cornell box walls (about 0.1 %)
    /// and rejects a quad with a corner lifted by a tenth of its diameter (about 2.5 %).
    fn default() -> Self {
        Self { relative: 0.02 }
    }
}

/// A validated polygon, triangulated.
#[derive(Clone, Debug)]
pub struct PlanarPolygon {
    /// Outer ring vertices, then each hole's vertices, as given (NOT projected: the original
    /// 3-D points are kept, so a slightly twisted quad stays watertight with its neighbours).
    pub points: Vec<DVec3>,
    /// Start index in `points` of each ring: `ring_starts[0] == 0` is the outer ring, then
    /// the holes in the order given.
    pub ring_starts: Vec<usize>,
    /// Unit normal of the best-fit plane, oriented by the right-hand rule of the OUTER ring
    /// (its vertices run counter-clockwise seen from the front).
    pub normal: DVec3,
    /// Area in square units: the sum of the triangle areas (outer minus holes).
    pub area: f64,
    /// Largest distance of any vertex from the best-fit plane.
    pub max_plane_deviation: f64,
    /// Triangles as indices into `points`, each wound counter-clockwise about `normal`
    /// (so `cross(b - a, c - a) · normal > 0`).
    pub triangles: Vec<[u32; 3]>,
}

impl PlanarPolygon {
    /// The same polygon with every length multiplied by `factor` (> 0), e.g. from the scene
    /// file's unit to metres.
    pub fn scaled(mut self, factor: f64) -> PlanarPolygon {
        for p in &mut self.points {
            *p *= factor;
        }
        self.area *= factor * factor;
        self.max_plane_deviation *= factor;
        self
    }

    /// The diagonal of the polygon's bounding box: its own length scale, which tolerances
    /// about it are relative to (not the scene's, which a far-away speck would change).
    pub fn extent(&self) -> f64 {
        let (lo, hi) = self.points.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        (hi - lo).length()
    }
}

/// Validates a polygon and triangulates it.
///
/// `outer` is the outer boundary, counter-clockwise seen from the front (the normal follows
/// it by the right-hand rule); `holes` may run in either direction. Rings are implicitly
/// closed: do not repeat the first vertex at the end.
///
/// Never panics: every problem with the input is reported as a [`PolygonProblem`].
pub fn build_polygon(
    outer: &[DVec3],
    holes: &[Vec<DVec3>],
    tolerance: PlanarityTolerance,
) -> Result<PlanarPolygon, PolygonProblem> {
    let rings: Vec<&[DVec3]> = std::iter::once(outer)
        .chain(holes.iter().map(Vec::as_slice))
        .collect();

    // 1. Sizes and finite coordinates.
    for (r, ring) in rings.iter().enumerate() {
        if ring.len() < 3 {
            return Err(PolygonProblem::TooFewVertices {
                ring: RingName::from_index(r),
                count: ring.len(),
            });
        }
    }
    for (r, ring) in rings.iter().enumerate() {
        let bad = |p: &DVec3| !(p.is_finite() && p.abs().max_element() <= MAX_COORDINATE);
        if let Some(vertex) = ring.iter().position(bad) {
            return Err(PolygonProblem::NonFinite {
                ring: RingName::from_index(r),
                vertex,
            });
        }
    }
    let mut points = Vec::with_capacity(rings.iter().map(|r| r.len()).sum());
    let mut ring_starts = Vec::with_capacity(rings.len());
    for ring in &rings {
        ring_starts.push(points.len());
        points.extend_from_slice(ring);
    }
    let ranges = ring_ranges(&ring_starts, points.len());

    // 2. Scale and position. Everything geometric below works on coordinates relative to the
    // centroid and divided by the diameter, so tolerances are relative to the polygon's size
    // and no intermediate result can overflow or underflow for sane inputs.
    let diameter = diameter(&points);
    // Coordinates are finite and bounded, so none of these quantities can be NaN.
    if diameter <= 0.0 {
        return Err(PolygonProblem::ZeroArea);
    }
    let centroid = points.iter().copied().sum::<DVec3>() / points.len() as f64;
    let local: Vec<DVec3> = points.iter().map(|p| (*p - centroid) / diameter).collect();

    // 3. Consecutive duplicates in 3-D.
    if let Some(problem) = find_duplicate(&ranges, |i, j| local[i].distance(local[j])) {
        return Err(problem);
    }

    // 4. Best-fit plane. Newell's method sums the projected areas of the outer ring on the
    // three coordinate planes; the result is the polygon's vector area, exact for any planar
    // polygon (convex or not) and, for a twisted one, the direction in which its projected area
    // is largest, so every vertex contributes and no single corner decides. It is zero for a
    // figure-eight whose lobes cancel, in which case the plane comes from the points
    // themselves so that the self-intersection can still be found and reported.
    let newell = newell_normal(&local[ranges[0].clone()]);
    let outer_area_tiny = 0.5 * newell.length() < AREA_EPS;
    let normal = if outer_area_tiny {
        spanning_normal(&local).ok_or(PolygonProblem::ZeroArea)?
    } else {
        newell.normalize()
    };

    // 5. Planarity, measured on the original points.
    let (vertex, max_plane_deviation) = points
        .iter()
        .map(|p| (*p - centroid).dot(normal).abs())
        .enumerate()
        .fold(
            (0, 0.0_f64),
            |best, (i, d)| if d > best.1 { (i, d) } else { best },
        );
    let relative = if tolerance.relative.is_nan() {
        PlanarityTolerance::default().relative
    } else {
        tolerance.relative.max(0.0)
    };
    if max_plane_deviation > relative * diameter {
        return Err(PolygonProblem::NonPlanar {
            max_deviation: max_plane_deviation,
            diameter,
            vertex,
        });
    }

    // 6. Projection onto the plane (u × v = normal, so counter-clockwise about the normal is
    // counter-clockwise in (u, v)) and the 2-D validity tests.
    let u = normal.any_orthonormal_vector();
    let v = normal.cross(u);
    let flat: Vec<DVec2> = local
        .iter()
        .map(|l| DVec2::new(l.dot(u), l.dot(v)))
        .collect();
    // Vertices distinct in 3-D may still coincide in the plane (an edge along the normal).
    if let Some(problem) = find_duplicate(&ranges, |i, j| flat[i].distance(flat[j])) {
        return Err(problem);
    }
    let edges = ring_edges(&ranges);
    if let Some(problem) = find_fold(&flat, &ranges) {
        return Err(problem);
    }
    if let Some((a, b)) = first_contact(&flat, &edges, LINEAR_EPS) {
        return Err(edges[a].problem_with(&edges[b]));
    }
    if outer_area_tiny {
        return Err(PolygonProblem::ZeroArea);
    }
    check_holes(&flat, &ranges)?;
    let outer_area = ring_area(&flat[ranges[0].clone()]).abs();
    let hole_area: f64 = ranges[1..]
        .iter()
        .map(|r| ring_area(&flat[r.clone()]).abs())
        .sum();
    let expected_area = outer_area - hole_area;
    if expected_area < AREA_EPS {
        return Err(PolygonProblem::ZeroArea);
    }

    // 7. Triangulation.
    let triangulated = triangulate(&points, &flat, &ring_starts, normal, diameter);
    let covers = triangulated.as_ref().is_some_and(|t| {
        (t.flat_area - expected_area).abs() <= AREA_MATCH * expected_area && t.area > 0.0
    });
    match triangulated {
        Some(t) if covers => Ok(PlanarPolygon {
            points,
            ring_starts,
            normal,
            area: t.area,
            max_plane_deviation,
            triangles: t.triangles,
        }),
        // The validated polygon is simple, so the ear clipper can only fail on a configuration
        // that is degenerate below the validation tolerances. Report the pair of edges that
        // comes closest: that is where the polygon needs attention.
        _ => Err(
            nearest_contact(&flat, &edges).map_or(PolygonProblem::ZeroArea, |(a, b)| {
                edges[a].problem_with(&edges[b])
            }),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::rng::Pcg32;

    fn v(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3::new(x, y, z)
    }

    fn xy(ring: &[[f64; 2]]) -> Vec<DVec3> {
        ring.iter().map(|p| v(p[0], p[1], 0.0)).collect()
    }

    fn build(outer: &[DVec3], holes: &[Vec<DVec3>]) -> Result<PlanarPolygon, PolygonProblem> {
        build_polygon(outer, holes, PlanarityTolerance::default())
    }

    fn accept(outer: &[DVec3], holes: &[Vec<DVec3>]) -> PlanarPolygon {
        match build(outer, holes) {
            Ok(p) => p,
            Err(problem) => panic!("rejected: {problem}"),
        }
    }

    fn reject(outer: &[DVec3], holes: &[Vec<DVec3>]) -> PolygonProblem {
        match build(outer, holes) {
            Ok(p) => panic!("accepted with {} triangles", p.triangles.len()),
            Err(problem) => problem,
        }
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * a.abs().max(b.abs())
    }

    /// Checks the documented invariants of a result: triangle winding, area as the sum of
    /// the triangles, ring bookkeeping and a unit normal.
    fn check_invariants(p: &PlanarPolygon) {
        assert!((p.normal.length() - 1.0).abs() < 1e-12);
        assert_eq!(p.ring_starts[0], 0);
        let mut sum = 0.0;
        for t in &p.triangles {
            let [a, b, c] = t.map(|i| p.points[i as usize]);
            let cross = (b - a).cross(c - a);
            assert!(cross.dot(p.normal) > 0.0, "triangle {t:?} is not CCW");
            sum += 0.5 * cross.length();
        }
        assert!(close(sum, p.area, 1e-12));
    }

    /// Uniform numbers and placements drawn from the crate's own generator.
    trait Draw {
        fn range(&mut self, lo: f64, hi: f64) -> f64;

        /// A random rotation (from a random unit quaternion) and offset.
        fn placement(&mut self) -> (glam::DQuat, DVec3);
    }

    impl Draw for Pcg32 {
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next_f64()
        }

        fn placement(&mut self) -> (glam::DQuat, DVec3) {
            let q = glam::DQuat::from_xyzw(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            )
            .normalize();
            let offset = v(
                self.range(-100.0, 100.0),
                self.range(-100.0, 100.0),
                self.range(-100.0, 100.0),
            );
            (q, offset)
        }
    }

    fn shoelace(ring: &[[f64; 2]]) -> f64 {
        let n = ring.len();
        0.5 * (0..n)
            .map(|i| {
                let (a, b) = (ring[i], ring[(i + 1) % n]);
                a[0] * b[1] - a[1] * b[0]
            })
            .sum::<f64>()
    }

    /// A convex polygon: points on a random ellipse at strictly increasing angles.
    fn random_convex(rng: &mut Pcg32, n: usize) -> Vec<[f64; 2]> {
        let steps: Vec<f64> = (0..n).map(|_| rng.range(0.2, 1.0)).collect();
        let total: f64 = steps.iter().sum();
        let (rx, ry) = (rng.range(0.5, 5.0), rng.range(0.5, 5.0));
        let phase = rng.range(0.0, std::f64::consts::TAU);
        let mut angle = phase;
        steps
            .iter()
            .map(|s| {
                angle += s / total * std::f64::consts::TAU;
                [rx * angle.cos(), ry * angle.sin()]
            })
            .collect()
    }

    #[test]
    fn unit_square_ccw_has_area_one_and_normal_plus_z() {
        let p = accept(&xy(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]), &[]);
        assert!(close(p.area, 1.0, 1e-12));
        assert!(p.normal.abs_diff_eq(DVec3::Z, 1e-15));
        assert_eq!(p.triangles.len(), 2);
        assert_eq!(p.ring_starts, vec![0]);
        assert_eq!(p.max_plane_deviation, 0.0);
        check_invariants(&p);
    }

    #[test]
    fn unit_square_cw_has_normal_minus_z() {
        let p = accept(&xy(&[[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]]), &[]);
        assert!(close(p.area, 1.0, 1e-12));
        assert!(p.normal.abs_diff_eq(DVec3::NEG_Z, 1e-15));
        check_invariants(&p);
    }

    #[test]
    fn l_shaped_hexagon() {
        // A 2 × 2 square minus its upper-right 1 × 1 quarter.
        let ring = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ];
        let p = accept(&xy(&ring), &[]);
        assert!(close(p.area, 3.0, 1e-12));
        assert_eq!(p.triangles.len(), 4);
        assert!(p.normal.abs_diff_eq(DVec3::Z, 1e-15));
        check_invariants(&p);
    }

    #[test]
    fn square_with_square_hole_in_either_orientation() {
        let outer = xy(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        let hole_ccw = [[0.25, 0.25], [0.75, 0.25], [0.75, 0.75], [0.25, 0.75]];
        let mut hole_cw = hole_ccw;
        hole_cw.reverse();
        for hole in [hole_ccw, hole_cw] {
            let p = accept(&outer, &[xy(&hole)]);
            assert!(close(p.area, 1.0 - 0.25, 1e-12), "area {}", p.area);
            assert_eq!(p.triangles.len(), 8);
            assert_eq!(p.ring_starts, vec![0, 4]);
            assert_eq!(p.points.len(), 8);
            check_invariants(&p);
            // The triangles cover exactly the ring between the squares: every triangle's
            // centroid is in the outer square and outside the hole.
            for t in &p.triangles {
                let c = t.map(|i| p.points[i as usize]).iter().sum::<DVec3>() / 3.0;
                assert!(c.x > 0.0 && c.x < 1.0 && c.y > 0.0 && c.y < 1.0);
                assert!(!(c.x > 0.25 && c.x < 0.75 && c.y > 0.25 && c.y < 0.75));
            }
        }
    }

    #[test]
    fn two_holes_and_non_convex_outer() {
        // A U shape with a hole in each arm.
        let outer = xy(&[
            [0.0, 0.0],
            [3.0, 0.0],
            [3.0, 3.0],
            [2.0, 3.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 3.0],
            [0.0, 3.0],
        ]);
        let hole = |x: f64| xy(&[[x, 1.5], [x + 0.5, 1.5], [x + 0.5, 2.5], [x, 2.5]]);
        let p = accept(&outer, &[hole(0.25), hole(2.25)]);
        assert!(close(p.area, 7.0 - 2.0 * 0.5, 1e-12));
        check_invariants(&p);
    }

    #[test]
    fn cornell_box_red_wall_is_accepted() {
        // Measured data, in mm; twisted by a few mm.
        let wall = [
            v(552.8, 0.0, 0.0),
            v(549.6, 0.0, 559.2),
            v(556.0, 548.8, 559.2),
            v(556.0, 548.8, 0.0),
        ];
        let p = accept(&wall, &[]);
        assert!(
            (0.5..20.0).contains(&p.max_plane_deviation),
            "deviation {}",
            p.max_plane_deviation
        );
        // The wall faces -x (into the box along +x is the other way round), by its winding.
        assert!(p.normal.x < -0.999);
        // The original points are kept, not projected.
        assert_eq!(p.points, wall.to_vec());
        assert_eq!(p.triangles.len(), 2);
        check_invariants(&p);
        // A twisted quad's area depends on the diagonal it is split along; compute both.
        let tri = |a: DVec3, b: DVec3, c: DVec3| 0.5 * (b - a).cross(c - a).length();
        let [a, b, c, d] = wall;
        let split_ac = tri(a, b, c) + tri(a, c, d);
        let split_bd = tri(a, b, d) + tri(b, c, d);
        assert!(
            close(p.area, split_ac, 1e-12) || close(p.area, split_bd, 1e-12),
            "area {} vs {split_ac} / {split_bd}",
            p.area
        );
        // Both are close to the nominal size: edges of about 559.2 and 548.8 mm.
        let nominal = 548.8 * 559.2;
        assert!(close(p.area, nominal, 0.005), "area {}", p.area);
    }

    #[test]
    fn slightly_twisted_quad_keeps_its_points() {
        let quad = [
            v(0.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(1.0, 1.0, 0.01),
            v(0.0, 1.0, 0.0),
        ];
        let p = accept(&quad, &[]);
        assert_eq!(p.points, quad.to_vec());
        assert!(close(p.max_plane_deviation, 0.0025, 1e-3));
        check_invariants(&p);
    }

    #[test]
    fn quad_with_a_lifted_corner_is_rejected() {
        // One corner lifted by 10 % of the quad's diameter (its diagonal): every corner is
        // then about 2.5 % of the diameter from the best-fit plane.
        let lift = 0.1 * 2f64.sqrt();
        let quad = [
            v(0.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(1.0, 1.0, lift),
            v(0.0, 1.0, 0.0),
        ];
        match build(&quad, &[]) {
            Err(PolygonProblem::NonPlanar {
                max_deviation,
                diameter,
                ..
            }) => {
                assert!(close(max_deviation / diameter, 0.0248, 0.01));
            }
            other => panic!("expected NonPlanar, got {other:?}"),
        }
        // Lifting by 10 % of the side gives 1.8 % of the diameter: within the default, out
        // of a 1 % tolerance.
        let quad = [quad[0], quad[1], v(1.0, 1.0, 0.1), quad[3]];
        assert!(build(&quad, &[]).is_ok());
        let strict = PlanarityTolerance { relative: 0.01 };
        assert!(matches!(
            build_polygon(&quad, &[], strict),
            Err(PolygonProblem::NonPlanar { .. })
        ));
    }

    #[test]
    fn nan_tolerance_acts_as_default() {
        let quad = [
            v(0.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(1.0, 1.0, 0.5),
            v(0.0, 1.0, 0.0),
        ];
        let nan = PlanarityTolerance { relative: f64::NAN };
        assert!(matches!(
            build_polygon(&quad, &[], nan),
            Err(PolygonProblem::NonPlanar { .. })
        ));
        assert_eq!(PlanarityTolerance::default().relative, 0.02);
    }

    #[test]
    fn too_few_vertices() {
        assert_eq!(
            reject(&[], &[]),
            PolygonProblem::TooFewVertices {
                ring: RingName::Outer,
                count: 0
            }
        );
        assert_eq!(
            reject(&xy(&[[0.0, 0.0], [1.0, 0.0]]), &[]),
            PolygonProblem::TooFewVertices {
                ring: RingName::Outer,
                count: 2
            }
        );
        let square = xy(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        let good_hole = xy(&[[0.2, 0.2], [0.4, 0.2], [0.3, 0.4]]);
        assert_eq!(
            reject(&square, &[good_hole, xy(&[[0.5, 0.5]])]),
            PolygonProblem::TooFewVertices {
                ring: RingName::Hole(1),
                count: 1
            }
        );
    }

    #[test]
    fn non_finite() {
        let square = xy(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        let mut bad = square.clone();
        bad[2].y = f64::NAN;
        assert_eq!(
            reject(&bad, &[]),
            PolygonProblem::NonFinite {
                ring: RingName::Outer,
                vertex: 2
            }
        );
        let hole = vec![
            v(0.2, 0.2, 0.0),
            v(0.4, 0.2, f64::INFINITY),
            v(0.3, 0.4, 0.0),
        ];
        assert_eq!(
            reject(&square, &[hole]),
            PolygonProblem::NonFinite {
                ring: RingName::Hole(0),
                vertex: 1
            }
        );
        let mut huge = square.clone();
        huge[0].x = -1e200;
        assert!(matches!(
            build(&huge, &[]),
            Err(PolygonProblem::NonFinite { vertex: 0, .. })
        ));
    }

    #[test]
    fn zero_area() {
        let same = vec![v(1.0, 2.0, 3.0); 4];
        assert_eq!(reject(&same, &[]), PolygonProblem::ZeroArea);
        let collinear = [v(0.0, 0.0, 0.0), v(1.0, 1.0, 1.0), v(2.0, 2.0, 2.0)];
        assert_eq!(reject(&collinear, &[]), PolygonProblem::ZeroArea);
        let sliver = [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(2.0, 1e-13, 0.0)];
        assert_eq!(reject(&sliver, &[]), PolygonProblem::ZeroArea);
    }

    #[test]
    fn non_planar() {
        let quad = [
            v(0.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(1.0, 1.0, 0.0),
            v(0.0, 1.0, 1.0),
        ];
        match reject(&quad, &[]) {
            PolygonProblem::NonPlanar {
                max_deviation,
                diameter,
                ..
            } => {
                assert!(max_deviation > 0.2 && max_deviation < 0.3);
                assert!(close(diameter, 3f64.sqrt(), 1e-12));
            }
            other => panic!("expected NonPlanar, got {other:?}"),
        }
        // A hole out of the outer ring's plane.
        let square = xy(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        let hole = vec![v(0.2, 0.2, 0.3), v(0.4, 0.2, 0.3), v(0.3, 0.4, 0.3)];
        assert!(matches!(
            build(&square, &[hole]),
            Err(PolygonProblem::NonPlanar { vertex: 4..=6, .. })
        ));
    }

    #[test]
    fn bow_tie_is_self_intersecting() {
        let bow_tie = xy(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]);
        assert_eq!(
            reject(&bow_tie, &[]),
            PolygonProblem::SelfIntersecting {
                ring_a: RingName::Outer,
                edge_a: 0,
                ring_b: RingName::Outer,
                edge_b: 2
            }
        );
        // An asymmetric one, whose Newell normal does not vanish, in a tilted plane.
        let (q, offset) = Pcg32::new(7, 0).placement();
        let tilted: Vec<DVec3> = xy(&[[0.0, 0.0], [2.0, 1.0], [2.0, 0.0], [0.0, 1.0]])
            .iter()
            .map(|p| q * *p + offset)
            .collect();
        assert!(matches!(
            build(&tilted, &[]),
            Err(PolygonProblem::SelfIntersecting { .. })
        ));
    }

    #[test]
    fn touching_and_folding_edges_are_self_intersecting() {
        // Vertex 4 touches edge 1 from inside.
        let touching = xy(&[
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 2.0],
            [1.0, 1.0],
            [2.0, 1.0],
            [0.0, 2.0],
        ]);
        assert!(matches!(
            build(&touching, &[]),
            Err(PolygonProblem::SelfIntersecting {
                ring_a: RingName::Outer,
                ring_b: RingName::Outer,
                ..
            })
        ));
        // Edge 2 folds back over edge 1: a zero-width spike.
        let fold = xy(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.0, 0.5]]);
        assert_eq!(
            reject(&fold, &[]),
            PolygonProblem::SelfIntersecting {
                ring_a: RingName::Outer,
                edge_a: 1,
                ring_b: RingName::Outer,
                edge_b: 2
            }
        );
        // Two non-consecutive vertices at the same place.
        let pinched = xy(&[
            [0.0, 0.0],
            [1.0, 0.0],
            [0.5, 0.5],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.5, 0.5],
        ]);
        assert!(matches!(
            build(&pinched, &[]),
            Err(PolygonProblem::SelfIntersecting { .. })
        ));
    }

    #[test]
    fn holes_crossing_rings_are_self_intersecting() {
        let square = xy(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        let crossing = xy(&[[0.5, 0.5], [1.5, 0.5], [1.5, 0.7], [0.5, 0.7]]);
        assert_eq!(
            reject(&square, &[crossing]),
            PolygonProblem::SelfIntersecting {
                ring_a: RingName::Outer,
                edge_a: 1,
                ring_b: RingName::Hole(0),
                edge_b: 0
            }
        );
        let a = xy(&[[0.1, 0.1], [0.6, 0.1], [0.6, 0.6], [0.1, 0.6]]);
        let b = xy(&[[0.4, 0.4], [0.9, 0.4], [0.9, 0.9], [0.4, 0.9]]);
        assert!(matches!(
            build(&square, &[a, b]),
            Err(PolygonProblem::SelfIntersecting {
                ring_a: RingName::Hole(0),
                ring_b: RingName::Hole(1),
                ..
            })
        ));
    }

    #[test]
    fn hole_outside() {
        let square = xy(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        let inside = xy(&[[0.1, 0.1], [0.2, 0.1], [0.2, 0.2]]);
        let outside = xy(&[[2.0, 2.0], [3.0, 2.0], [3.0, 3.0]]);
        assert_eq!(
            reject(&square, &[inside.clone(), outside]),
            PolygonProblem::HoleOutside { hole: 1 }
        );
        // A hole inside another hole.
        let big = xy(&[[0.3, 0.3], [0.9, 0.3], [0.9, 0.9], [0.3, 0.9]]);
        let small = xy(&[[0.5, 0.5], [0.6, 0.5], [0.6, 0.6]]);
        assert_eq!(
            reject(&square, &[inside, big, small]),
            PolygonProblem::HoleOutside { hole: 2 }
        );
        // A hole that contains the whole outer ring.
        let around = xy(&[[-1.0, -1.0], [2.0, -1.0], [2.0, 2.0], [-1.0, 2.0]]);
        assert_eq!(
            reject(&square, &[around]),
            PolygonProblem::HoleOutside { hole: 0 }
        );
    }

    #[test]
    fn duplicate_vertex() {
        let doubled = xy(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        assert_eq!(
            reject(&doubled, &[]),
            PolygonProblem::DuplicateVertex {
                ring: RingName::Outer,
                vertex: 1
            }
        );
        // A ring "closed" by repeating its first vertex.
        let closed = xy(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0]]);
        assert_eq!(
            reject(&closed, &[]),
            PolygonProblem::DuplicateVertex {
                ring: RingName::Outer,
                vertex: 4
            }
        );
        let square = xy(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        let hole = xy(&[[0.2, 0.2], [0.4, 0.2], [0.4, 0.4], [0.4, 0.4]]);
        assert_eq!(
            reject(&square, &[hole]),
            PolygonProblem::DuplicateVertex {
                ring: RingName::Hole(0),
                vertex: 2
            }
        );
    }

    #[test]
    fn messages_are_single_sentences() {
        let problems = [
            PolygonProblem::TooFewVertices {
                ring: RingName::Outer,
                count: 2,
            },
            PolygonProblem::TooFewVertices {
                ring: RingName::Hole(2),
                count: 1,
            },
            PolygonProblem::NonFinite {
                ring: RingName::Hole(0),
                vertex: 3,
            },
            PolygonProblem::ZeroArea,
            PolygonProblem::NonPlanar {
                max_deviation: 12.5,
                diameter: 500.0,
                vertex: 2,
            },
            PolygonProblem::SelfIntersecting {
                ring_a: RingName::Outer,
                edge_a: 0,
                ring_b: RingName::Outer,
                edge_b: 2,
            },
            PolygonProblem::SelfIntersecting {
                ring_a: RingName::Outer,
                edge_a: 0,
                ring_b: RingName::Hole(1),
                edge_b: 2,
            },
            PolygonProblem::SelfIntersecting {
                ring_a: RingName::Hole(0),
                edge_a: 0,
                ring_b: RingName::Hole(1),
                edge_b: 2,
            },
            PolygonProblem::HoleOutside { hole: 1 },
            PolygonProblem::DuplicateVertex {
                ring: RingName::Outer,
                vertex: 4,
            },
        ];
        for p in &problems {
            for text in [p.to_string(), p.fix()] {
                assert!(text.starts_with(char::is_uppercase), "{text}");
                assert!(text.ends_with('.'), "{text}");
                assert!(!text.contains(". "), "more than one sentence: {text}");
            }
        }
        assert_eq!(RingName::Outer.to_string(), "the outer ring");
        assert_eq!(RingName::Hole(2).to_string(), "hole 2");
        assert_eq!(
            problems[4].to_string(),
            "The polygon is not planar: vertex 2 lies 12.50 from the best-fit plane, 2.5 % of \
             the polygon's diameter of 500.0 (in the scene's length unit)."
        );
        assert!(problems[6].fix().contains("hole 1"));
    }

    #[test]
    fn random_convex_polygons_triangulate_to_n_minus_2() {
        let mut rng = Pcg32::new(12345, 0);
        for round in 0..300 {
            let n = 3 + round % 40;
            let ring = random_convex(&mut rng, n);
            let expected = shoelace(&ring);
            let (q, offset) = rng.placement();
            let outer: Vec<DVec3> = ring
                .iter()
                .map(|p| q * v(p[0], p[1], 0.0) + offset)
                .collect();
            let p = accept(&outer, &[]);
            assert_eq!(p.triangles.len(), n - 2);
            assert!(close(p.area, expected, 1e-9), "{} vs {expected}", p.area);
            assert!(p.normal.abs_diff_eq(q * DVec3::Z, 1e-9));
            check_invariants(&p);
        }
    }

    #[test]
    fn large_polygons_use_the_grid_and_bounding_box() {
        // 5000 vertices: more than both the exact-diameter and brute-force limits.
        let mut rng = Pcg32::new(99, 0);
        let ring = random_convex(&mut rng, 5000);
        let outer = xy(&ring);
        let hole = xy(&[[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]]);
        let p = accept(&outer, &[hole]);
        assert!(close(p.area, shoelace(&ring) - 0.04, 1e-9));
        check_invariants(&p);
        // A large figure-eight is still found.
        let mut crossed = outer.clone();
        crossed.swap(100, 2600);
        assert!(matches!(
            build(&crossed, &[]),
            Err(PolygonProblem::SelfIntersecting { .. })
        ));
    }

    /// Random star-shaped rings, with random edges swapped to make some of them
    /// self-intersecting.
    fn random_star(rng: &mut Pcg32, n: usize, scramble: bool) -> Vec<DVec2> {
        let mut ring: Vec<DVec2> = (0..n)
            .map(|i| {
                let angle = (i as f64 + rng.range(0.0, 0.8)) / n as f64 * std::f64::consts::TAU;
                DVec2::from_angle(angle) * rng.range(0.2, 1.0)
            })
            .collect();
        if scramble {
            for _ in 0..3 {
                let i = (rng.next_f64() * n as f64) as usize % n;
                let j = (rng.next_f64() * n as f64) as usize % n;
                ring.swap(i, j);
            }
        }
        ring
    }

    #[test]
    fn nearest_contact_points_at_the_narrowest_place() {
        // A 2 × 1 rectangle whose top edge dips down to 0.01 above the bottom edge.
        let ring: Vec<DVec2> = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 0.01], [0.0, 1.0]]
            .iter()
            .map(|p| DVec2::new(p[0], p[1]))
            .collect();
        let edges = ring_edges(std::slice::from_ref(&(0..5)));
        assert_eq!(first_contact(&ring, &edges, LINEAR_EPS), None);
        let (a, b) = nearest_contact(&ring, &edges).unwrap_or((9, 9));
        assert_eq!((edges[a].index, edges[b].index), (0, 2));
        // A lone triangle has no non-adjacent edges.
        let triangle = &ring[..3];
        assert_eq!(
            nearest_contact(triangle, &ring_edges(std::slice::from_ref(&(0..3)))),
            None
        );
    }

    #[test]
    fn grid_and_brute_force_find_the_same_first_contact() {
        let mut rng = Pcg32::new(2024, 0);
        for round in 0..40 {
            let n = 50 + round * 60;
            let ring = random_star(&mut rng, n, round % 4 != 0);
            let edges = ring_edges(std::slice::from_ref(&(0..n)));
            for eps in [LINEAR_EPS, 1e-3] {
                assert_eq!(
                    first_contact_brute(&ring, &edges, eps),
                    first_contact_grid(&ring, &edges, eps),
                    "round {round}, eps {eps}"
                );
            }
        }
    }

    #[test]
    fn random_polygons_with_holes_satisfy_the_invariants() {
        let mut rng = Pcg32::new(31337, 0);
        let mut accepted = 0;
        for round in 0..400 {
            let n = 3 + round % 30;
            let outer = random_star(&mut rng, n, round % 3 == 0);
            let holes: Vec<Vec<DVec2>> = (0..round % 4)
                .map(|_| {
                    let centre = DVec2::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
                    let size = rng.range(0.02, 0.3);
                    let mut hole: Vec<DVec2> = random_star(&mut rng, 3 + round % 7, false)
                        .iter()
                        .map(|p| centre + *p * size)
                        .collect();
                    if rng.next_f64() < 0.5 {
                        hole.reverse();
                    }
                    hole
                })
                .collect();
            let (q, offset) = rng.placement();
            let lift = |p: &DVec2| q * v(p.x, p.y, 0.0) + offset;
            let outer3: Vec<DVec3> = outer.iter().map(lift).collect();
            let holes3: Vec<Vec<DVec3>> =
                holes.iter().map(|h| h.iter().map(lift).collect()).collect();
            if let Ok(p) = build(&outer3, &holes3) {
                accepted += 1;
                let area = |r: &[DVec2]| {
                    let n = r.len();
                    0.5 * (0..n).map(|i| cross2(r[i], r[(i + 1) % n])).sum::<f64>()
                };
                let expected =
                    area(&outer).abs() - holes.iter().map(|h| area(h).abs()).sum::<f64>();
                assert!(close(p.area, expected, 1e-9), "round {round}");
                check_invariants(&p);
            }
        }
        assert!(accepted > 100, "only {accepted} accepted");
    }

    #[test]
    fn garbage_never_panics() {
        let mut rng = Pcg32::new(1, 0);
        let specials = [f64::NAN, f64::INFINITY, 0.0, 1.0, -1.0, 1e-300, 1e99, 1e300];
        for round in 0..2000 {
            let coordinate = |rng: &mut Pcg32| {
                if rng.next_f64() < 0.05 {
                    specials[(rng.next_f64() * specials.len() as f64) as usize % specials.len()]
                } else {
                    // Few distinct values, so duplicates and collinear points are common.
                    (rng.next_f64() * 4.0).floor()
                }
            };
            let ring = |rng: &mut Pcg32| -> Vec<DVec3> {
                let n = (rng.next_f64() * 7.0) as usize;
                (0..n)
                    .map(|_| {
                        let z = if round % 2 == 0 { 0.0 } else { coordinate(rng) };
                        v(coordinate(rng), coordinate(rng), z)
                    })
                    .collect()
            };
            let outer = ring(&mut rng);
            let holes: Vec<Vec<DVec3>> = (0..round % 3).map(|_| ring(&mut rng)).collect();
            if let Ok(p) = build(&outer, &holes) {
                check_invariants(&p);
            }
        }
    }
}
