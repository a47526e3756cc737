//! Real spherical harmonics up to order 2 (9 coefficients), for the directional behaviour of
//! clusters.
//!
//! A cluster holds surfaces facing every way. Two functions of direction describe it well
//! enough for links between distant clusters, and both are clamped cosines summed over its
//! elements:
//! - its projected front area towards a direction d, Σ_e A_e max(0, n_e·d), and
//! - the irradiance its elements receive, Σ_links w max(0, n·u_link), as a function of n.
//!
//! The clamped cosine's harmonic expansion falls off fast: Ramamoorthi & Hanrahan (2001, "An
//! efficient representation for irradiance environment maps") show that orders 0–2 hold all
//! but a few per cent of it, with the convolution weights Â₀ = π, Â₁ = 2π/3, Â₂ = π/4. So
//! max(0, a·d) ≈ Σ_lm Â_l Y_lm(a) Y_lm(d); the truncation overshoots by 6 % of the peak at
//! a = d, leaves up to 9 % at the horizon and 6.25 % at the antipode (behind a surface, where
//! the truth is 0). Clusters of few orientations therefore keep their projected area and
//! gathered light per normal instead (`tree::Facet`): the antipodal 6.25 % of a cluster of
//! down-facing lamps lit the ceiling 2 cm above them. For clusters of many orientations
//! the errors average out over the normals, and the refinement oracle bounds what is left
//! because only links that carry little power stay at cluster level.

use glam::DVec3;

/// Coefficients of a function on the sphere in the real harmonic basis, l ≤ 2.
pub type Sh9 = [f64; 9];

/// The constant basis function Y₀₀ = 1/√(4π): a constant function c has coefficient c/Y₀₀.
pub const Y00: f64 = 0.282_094_791_773_878_1;

/// The nine basis functions at unit vector `d`.
pub fn basis(d: DVec3) -> Sh9 {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        Y00,
        0.488_602_511_902_919_9 * y,
        0.488_602_511_902_919_9 * z,
        0.488_602_511_902_919_9 * x,
        1.092_548_430_592_079_2 * x * y,
        1.092_548_430_592_079_2 * y * z,
        0.315_391_565_252_52 * (3.0 * z * z - 1.0),
        1.092_548_430_592_079_2 * x * z,
        0.546_274_215_296_039_6 * (x * x - y * y),
    ]
}

/// Â_l of the clamped cosine, per coefficient.
const CLAMPED_COSINE: [f64; 9] = {
    const A0: f64 = std::f64::consts::PI;
    const A1: f64 = 2.0 * std::f64::consts::PI / 3.0;
    const A2: f64 = std::f64::consts::PI / 4.0;
    [A0, A1, A1, A1, A2, A2, A2, A2, A2]
};

/// Adds `weight · max(0, axis·d)` (as a function of d) to `sh`.
pub fn add_clamped_cosine(sh: &mut Sh9, axis: DVec3, weight: f64) {
    add_clamped_cosine_of(sh, &basis(axis), weight);
}

/// [`add_clamped_cosine`] with the basis at the axis already evaluated, for adding the same
/// direction to several functions.
pub fn add_clamped_cosine_of(sh: &mut Sh9, basis_at_axis: &Sh9, weight: f64) {
    for k in 0..9 {
        sh[k] += weight * CLAMPED_COSINE[k] * basis_at_axis[k];
    }
}

/// The function held by `sh` at unit vector `d`, clamped at 0 (the truncated expansion dips
/// slightly below 0 behind a single normal, where the true value is 0).
pub fn eval(sh: &Sh9, d: DVec3) -> f64 {
    let y = basis(d);
    let mut v = 0.0;
    for k in 0..9 {
        v += sh[k] * y[k];
    }
    v.max(0.0)
}

/// Σ a_k b_k: the function held by `a` at the direction whose basis values are `b`, not
/// clamped.
pub fn dot(a: &Sh9, b: &Sh9) -> f64 {
    let mut v = 0.0;
    for k in 0..9 {
        v += a[k] * b[k];
    }
    v
}

pub fn add(a: &mut Sh9, b: &Sh9) {
    for k in 0..9 {
        a[k] += b[k];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamped_cosine_is_close_to_the_exact_one() {
        let axis = DVec3::new(1.0, 2.0, -0.5).normalize();
        let mut sh = [0.0; 9];
        add_clamped_cosine(&mut sh, axis, 1.0);
        // The published truncation error of orders 0–2: +6.25 % of the peak at the axis, at
        // most about 9.4 % elsewhere.
        assert!((eval(&sh, axis) - 1.0625).abs() < 1e-9);
        for k in 0..200 {
            let t = k as f64 * 0.1;
            let d = DVec3::new(t.cos() * (0.3 * t).sin(), t.sin(), (0.7 * t).cos()).normalize();
            let exact = axis.dot(d).max(0.0);
            assert!((eval(&sh, d) - exact).abs() < 0.095, "{d}");
        }
    }

    #[test]
    fn the_truncation_leaks_behind_and_beside_a_single_normal() {
        // What `tree::Facet` avoids: ĉ(t) = 0.09375 + 0.5 t + 0.46875 t² for t = axis·d.
        let mut sh = [0.0; 9];
        add_clamped_cosine(&mut sh, DVec3::Y, 1.0);
        assert!((eval(&sh, -DVec3::Y) - 0.0625).abs() < 1e-9);
        assert!((eval(&sh, DVec3::X) - 0.09375).abs() < 1e-9);
        let t: f64 = -0.5 / (2.0 * 0.46875);
        let d = DVec3::new((1.0 - t * t).sqrt(), t, 0.0);
        let unclamped = dot(&sh, &basis(d));
        assert!(unclamped < 0.0 && unclamped > -0.04, "{unclamped}");
    }

    #[test]
    fn uniform_normals_give_a_quarter_of_the_area_everywhere() {
        // The six faces of a unit cube: projected area 1 … √3 (true), the harmonics give the
        // mean over directions, 6/4 = 1.5, plus the l = 2 part that is zero for a cube.
        let mut sh = [0.0; 9];
        for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
            add_clamped_cosine(&mut sh, axis, 1.0);
            add_clamped_cosine(&mut sh, -axis, 1.0);
        }
        for d in [DVec3::X, DVec3::new(1.0, 1.0, 1.0).normalize()] {
            let v = eval(&sh, d);
            assert!(v > 1.0 - 1e-9 && v < 3f64.sqrt() + 1e-9, "{v}");
        }
    }
}
