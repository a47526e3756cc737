//! Directions and points drawn for Monte Carlo estimates, shared by the stages that draw
//! them (the final gather, the hierarchy's self-links, the path tracer of `check`), so that a
//! solver does not reach into rendering for them.

pub mod emitters;
pub mod rng;

use glam::DVec3;
use std::f64::consts::PI;

/// A cosine-weighted direction about unit `n` from (u1, u2) ∈ [0, 1)² (Malley's method).
pub fn cosine_direction(n: DVec3, u1: f64, u2: f64) -> DVec3 {
    let r = u1.sqrt();
    let phi = 2.0 * PI * u2;
    let z = (1.0 - u1).max(0.0).sqrt();
    let (t, b) = orthonormal_basis(n);
    (t * (r * phi.cos()) + b * (r * phi.sin()) + n * z).normalize()
}

/// An area-uniform point of triangle (a, b, c) from (u1, u2) ∈ [0, 1)² (the square-root warp
/// of Shirley & Chiu 1997): √u1 is the distance from `a` towards the opposite edge, u2 the
/// place along it.
pub fn triangle_point(a: DVec3, b: DVec3, c: DVec3, u1: f64, u2: f64) -> DVec3 {
    let r = u1.sqrt();
    a * (1.0 - r) + b * (r * (1.0 - u2)) + c * (r * u2)
}

/// Two unit vectors completing `n` to an orthonormal basis (Duff et al. 2017).
pub fn orthonormal_basis(n: DVec3) -> (DVec3, DVec3) {
    let sign = 1.0_f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        DVec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use rng::{Pcg32, stratified_2d};

    #[test]
    fn cosine_directions_have_mean_cosine_two_thirds() {
        // With density cos θ / π, E[cos θ] = ∫ cos² θ / π dω = 2/3 (and E[cos² θ] = 1/2).
        let n = DVec3::new(-0.2, 0.9, 0.1).normalize();
        let mut rng = Pcg32::new(11, 2);
        let mut strata = Vec::new();
        stratified_2d(&mut rng, 40_000, &mut strata);
        let (mut cos, mut cos2) = (0.0, 0.0);
        for &(u1, u2) in &strata {
            let c = cosine_direction(n, u1, u2).dot(n);
            cos += c;
            cos2 += c * c;
        }
        let count = strata.len() as f64;
        assert!(
            (cos / count - 2.0 / 3.0).abs() < 1e-3,
            "mean cos {}",
            cos / count
        );
        assert!(
            (cos2 / count - 0.5).abs() < 1e-3,
            "mean cos² {}",
            cos2 / count
        );
    }

    #[test]
    fn triangle_points_are_uniform_over_the_triangle() {
        // Mean at the centroid, and the share of points in the half nearer `a` (cut by the
        // mid-line parallel to bc) a quarter, as its area is.
        let (a, b, c) = (
            DVec3::ZERO,
            DVec3::new(4.0, 0.0, 0.0),
            DVec3::new(1.0, 3.0, 2.0),
        );
        let mut rng = Pcg32::new(13, 0);
        let mut strata = Vec::new();
        stratified_2d(&mut rng, 40_000, &mut strata);
        let mut sum = DVec3::ZERO;
        let mut near_a = 0;
        for &(u1, u2) in &strata {
            let p = triangle_point(a, b, c, u1, u2);
            sum += p;
            // The barycentric weight of `a`, from the area of the triangle p b c.
            let weight_a = (b - p).cross(c - p).length() / (b - a).cross(c - a).length();
            near_a += usize::from(weight_a > 0.5);
        }
        let mean = sum / strata.len() as f64;
        assert!((mean - (a + b + c) / 3.0).length() < 2e-3, "mean {mean}");
        assert!((near_a as f64 / strata.len() as f64 - 0.25).abs() < 1e-3);
    }

    #[test]
    fn cosine_directions_are_unit_and_above_the_surface() {
        for n in [
            DVec3::Y,
            -DVec3::Z,
            DVec3::new(0.3, -0.4, 0.866).normalize(),
        ] {
            let (t, b) = orthonormal_basis(n);
            assert!(t.dot(n).abs() < 1e-12 && b.dot(n).abs() < 1e-12 && t.dot(b).abs() < 1e-12);
            for k in 0..16 {
                let d = cosine_direction(n, (k as f64 + 0.5) / 16.0, (k as f64 * 0.37) % 1.0);
                assert!((d.length() - 1.0).abs() < 1e-12);
                assert!(d.dot(n) > 0.0);
            }
        }
    }
}
