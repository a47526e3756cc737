//! Directions and points drawn for Monte Carlo estimates, shared by the stages that draw
//! them (the final gather, the hierarchy's self-links, the path tracer of `check`), so that a
//! solver does not reach into rendering for them.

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
