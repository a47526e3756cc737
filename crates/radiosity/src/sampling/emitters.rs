//! The scene's emitters as the view-dependent estimators sample them: each emitting side of a
//! surface as triangles wound about that side's normal, and area-uniform points on them. The
//! final gather (`light/gather.rs`) and the check's path tracer (`check/light.rs`) both draw
//! their shadow-ray ends from here, and had each written the same code before.
//!
//! Sharing it does not weaken the check's independence from the solve: what the check must
//! not read is the *solution* (radiosities, form factors, links, the mesh's solved values),
//! and this module knows only the scene's polygons, given to it as points and triangles. A
//! mistake here would bias both estimators alike, so it is tested on its own against closed
//! forms (the mean of area-uniform points is the centroid, the share of points per triangle
//! its share of the area) rather than trusted to the check.

use super::triangle_point;
use glam::DVec3;

/// The emitting sides of a surface with `points` and counter-clockwise `triangles` (indices
/// into `points`): the front, and for a two-sided surface the back with every triangle's
/// winding reversed, so that each side's triangles wind counter-clockwise about the normal
/// it emits along.
pub fn emitting_sides(
    points: &[DVec3],
    triangles: &[[u32; 3]],
    two_sided: bool,
) -> Vec<Vec<[DVec3; 3]>> {
    let front: Vec<[DVec3; 3]> = triangles
        .iter()
        .map(|t| t.map(|k| points[k as usize]))
        .collect();
    let mut sides = vec![front.clone()];
    if two_sided {
        sides.push(front.iter().map(|&[a, b, c]| [a, c, b]).collect());
    }
    sides
}

/// The item that `target` ∈ [0, total] falls in along a running sum `cumulative` of the
/// items' areas (non-decreasing, not empty), and where within it, as a number in [0, 1]:
/// inverse-CDF sampling of a discrete distribution by area that keeps the rest of the number
/// for the item, so that stratified targets stay stratified within the items too. An item of
/// zero area is chosen only for a target of 0 at the start, and then at 0.
pub fn by_running_area(cumulative: &[f64], target: f64) -> (usize, f64) {
    let k = cumulative
        .partition_point(|&a| a < target)
        .min(cumulative.len() - 1);
    let start = if k == 0 { 0.0 } else { cumulative[k - 1] };
    let area = cumulative[k] - start;
    let u = if area > 0.0 {
        ((target - start) / area).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (k, u)
}

/// Triangles sampled uniformly by area, as one emitting side (or one triangle of it).
pub struct AreaTriangles {
    triangles: Vec<[DVec3; 3]>,
    /// Running sum of the triangles' areas, for picking one by area.
    cumulative_area: Vec<f64>,
}

impl AreaTriangles {
    /// The triangles with their running area (a triangle of zero area is kept, and never
    /// drawn but at the point discussed in [`by_running_area`]).
    pub fn new(triangles: Vec<[DVec3; 3]>) -> AreaTriangles {
        let mut sum = 0.0;
        let cumulative_area = triangles
            .iter()
            .map(|&[a, b, c]| {
                sum += 0.5 * (b - a).cross(c - a).length();
                sum
            })
            .collect();
        AreaTriangles {
            triangles,
            cumulative_area,
        }
    }

    /// The triangles, as given.
    pub fn triangles(&self) -> &[[DVec3; 3]] {
        &self.triangles
    }

    /// The total area (0 without triangles).
    pub fn area(&self) -> f64 {
        self.cumulative_area.last().copied().unwrap_or(0.0)
    }

    /// The area-uniform point for (u1, u2) ∈ [0, 1)², with the index of the triangle it lies
    /// on: u1 picks the triangle by area ([`by_running_area`]) and, rescaled, is reused within
    /// it with u2 ([`triangle_point`]). Needs at least one triangle.
    pub fn point(&self, u1: f64, u2: f64) -> (DVec3, usize) {
        let (k, u) = by_running_area(&self.cumulative_area, u1 * self.area());
        let [a, b, c] = self.triangles[k];
        (triangle_point(a, b, c, u, u2), k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::rng::{Pcg32, stratified_2d};

    /// An L of two triangles, of areas 2 and 1, in the plane z = 1.
    fn l_shape() -> AreaTriangles {
        AreaTriangles::new(vec![
            [
                DVec3::new(0.0, 0.0, 1.0),
                DVec3::new(2.0, 0.0, 1.0),
                DVec3::new(0.0, 2.0, 1.0),
            ],
            [
                DVec3::new(2.0, 0.0, 1.0),
                DVec3::new(3.0, 0.0, 1.0),
                DVec3::new(2.0, 2.0, 1.0),
            ],
        ])
    }

    #[test]
    fn area_uniform_points_have_the_centroid_as_mean_and_split_by_area() {
        let shape = l_shape();
        assert_eq!(shape.area(), 3.0);
        // The centroid of the union: area-weighted centroids (2/3, 2/3) · 2 and (7/3, 2/3) · 1.
        let centroid = DVec3::new((2.0 * 2.0 / 3.0 + 7.0 / 3.0) / 3.0, 2.0 / 3.0, 1.0);
        let mut rng = Pcg32::new(5, 1);
        let mut strata = Vec::new();
        let n = 40_000;
        stratified_2d(&mut rng, n, &mut strata);
        let mut sum = DVec3::ZERO;
        let mut on_first = 0;
        for &(u1, u2) in &strata {
            let (p, k) = shape.point(u1, u2);
            let [a, b, c] = shape.triangles()[k];
            // On the triangle it names: barycentric weights in [0, 1] that rebuild p.
            let n = (b - a).cross(c - a);
            let wa = (b - p).cross(c - p).dot(n) / n.length_squared();
            let wb = (c - p).cross(a - p).dot(n) / n.length_squared();
            assert!(wa >= -1e-12 && wb >= -1e-12 && wa + wb <= 1.0 + 1e-12);
            sum += p;
            on_first += usize::from(k == 0);
        }
        let mean = sum / n as f64;
        // Stratified: the error is far below the 1/√n ≈ 0.005 of independent points.
        assert!(
            (mean - centroid).length() < 2e-3,
            "mean {mean}, centroid {centroid}"
        );
        assert!((on_first as f64 / n as f64 - 2.0 / 3.0).abs() < 1e-3);
    }

    #[test]
    fn running_area_keeps_the_number_within_the_item() {
        let cumulative = [2.0, 2.0, 3.0];
        assert_eq!(by_running_area(&cumulative, 0.0), (0, 0.0));
        assert_eq!(by_running_area(&cumulative, 1.0), (0, 0.5));
        // The empty item between 2 and 2 is skipped.
        assert_eq!(by_running_area(&cumulative, 2.5), (2, 0.5));
        assert_eq!(by_running_area(&cumulative, 3.0), (2, 1.0));
        // A leading item of zero area is chosen only at 0, at 0.
        assert_eq!(by_running_area(&[0.0, 1.0], 0.0), (0, 0.0));
        assert_eq!(by_running_area(&[0.0, 1.0], 0.25), (1, 0.25));
    }

    #[test]
    fn a_two_sided_surface_has_a_reversed_back() {
        let points = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let normal = |t: [DVec3; 3]| (t[1] - t[0]).cross(t[2] - t[0]).normalize();
        let one = emitting_sides(&points, &[[0, 1, 2]], false);
        assert_eq!(one.len(), 1);
        assert_eq!(normal(one[0][0]), DVec3::Z);
        let two = emitting_sides(&points, &[[0, 1, 2]], true);
        assert_eq!(two.len(), 2);
        assert_eq!(two[0], one[0]);
        assert_eq!(normal(two[1][0]), -DVec3::Z);
    }
}
