//! Radiosity at a point of an element, from its corner values.

use glam::{DVec2, DVec3};

// Barycentric weights are the mesh's geometry (its reflectance averaging uses them too);
// they stay reachable here, where interpolation has always found them.
pub use crate::mesh::sample::barycentric;

/// Bilinear parameters (s, t) ∈ [0, 1]² of `p` in the quad p0 p1 p2 p3 (counter-clockwise
/// about `normal`), so that p = (1−s)(1−t)p0 + s(1−t)p1 + st·p2 + (1−s)t·p3.
/// The inverse of the bilinear map, solved as a quadratic in 2-D (after Quílez).
pub fn inverse_bilinear(p: DVec3, q: &[DVec3; 4], normal: DVec3) -> (f64, f64) {
    // An orthonormal basis of the quad's plane.
    let u_axis = (q[1] - q[0]).normalize_or_zero();
    let v_axis = normal.cross(u_axis);
    let flat = |x: DVec3| DVec2::new((x - q[0]).dot(u_axis), (x - q[0]).dot(v_axis));
    let cross = |a: DVec2, b: DVec2| a.x * b.y - a.y * b.x;
    let e = flat(q[1]);
    let f = flat(q[3]);
    let g = flat(q[0]) - flat(q[1]) + flat(q[2]) - flat(q[3]);
    let h = flat(p);
    let k2 = cross(g, f);
    let k1 = cross(e, f) + cross(h, g);
    let k0 = cross(h, e);
    let scale = cross(e, f).abs().max(1e-300);
    let t = if k2.abs() < 1e-9 * scale {
        if k1.abs() > 0.0 { -k0 / k1 } else { 0.0 }
    } else {
        let w = (k1 * k1 - 4.0 * k0 * k2).max(0.0).sqrt();
        let t1 = (-k1 - w) / (2.0 * k2);
        let t2 = (-k1 + w) / (2.0 * k2);
        if (-1e-6..=1.0 + 1e-6).contains(&t1) {
            t1
        } else {
            t2
        }
    };
    let t = t.clamp(0.0, 1.0);
    // h = s·(e + g·t) + f·t: solve for s on the better-conditioned axis.
    let denom = e + g * t;
    let rhs = h - f * t;
    let s = if denom.x.abs() >= denom.y.abs() {
        if denom.x != 0.0 { rhs.x / denom.x } else { 0.0 }
    } else {
        rhs.y / denom.y
    };
    (s.clamp(0.0, 1.0), t)
}

/// The bilinear weights of the four corners at (s, t).
pub fn bilinear_weights(s: f64, t: f64) -> [f64; 4] {
    [(1.0 - s) * (1.0 - t), s * (1.0 - t), s * t, (1.0 - s) * t]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_bilinear_inverts_the_forward_map() {
        let q = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(2.0, 0.1, 0.0),
            DVec3::new(2.5, 1.7, 0.0),
            DVec3::new(-0.3, 1.2, 0.0),
        ];
        for &(s, t) in &[(0.0, 0.0), (0.3, 0.7), (1.0, 1.0), (0.9, 0.05), (0.5, 0.5)] {
            let w = bilinear_weights(s, t);
            let p = q[0] * w[0] + q[1] * w[1] + q[2] * w[2] + q[3] * w[3];
            let (s2, t2) = inverse_bilinear(p, &q, DVec3::Z);
            assert!(
                (s - s2).abs() < 1e-9 && (t - t2).abs() < 1e-9,
                "{s},{t} -> {s2},{t2}"
            );
        }
    }

    #[test]
    fn barycentric_reproduces_the_point() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        let p = DVec3::new(0.2, 0.3, 0.0);
        let w = barycentric(p, a, b, c);
        let q = a * w[0] + b * w[1] + c * w[2];
        assert!(q.distance(p) < 1e-12);
    }
}
