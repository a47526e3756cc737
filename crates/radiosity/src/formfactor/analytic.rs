//! Closed-form form factors.
//!
//! The point-to-polygon formula is Lambert's contour integral (see docs/method.md, and Baum,
//! Rushmeier & Winget, "Improving radiosity solutions through the use of analytically
//! determined form-factors", SIGGRAPH 1989): for a differential area at `x` with unit normal
//! `n` and a polygon with vertices p_k,
//!
//!   F = 1/(2π) Σ_k β_k · n · (v_{k+1} × v_k) / |v_{k+1} × v_k|,   v_k = p_k − x,
//!
//! β_k being the angle between v_k and v_{k+1}. The order v_{k+1} × v_k makes F ≥ 0 for a
//! polygon whose front (counter-clockwise side) faces `x`. The formula needs the polygon above
//! the tangent plane of `x`, so the polygon is clipped to it first.

use glam::DVec3;

/// Most vertices a clipped polygon can have: an n-gon clipped by one plane gains at most one.
const MAX_CLIPPED: usize = 8;

/// Unoccluded form factor from a differential area at `x` (unit normal `n`) to the polygon
/// `polygon` (at most 7 vertices, counter-clockwise about its front normal). Zero when the
/// polygon is behind `x`'s tangent plane or `x` sees the polygon's back.
pub fn point_to_polygon(x: DVec3, n: DVec3, polygon: &[DVec3]) -> f64 {
    debug_assert!(polygon.len() < MAX_CLIPPED);
    let mut clipped = [DVec3::ZERO; MAX_CLIPPED];
    let count = clip_above_plane(x, n, polygon, &mut clipped);
    if count < 3 {
        return 0.0;
    }
    let v = &clipped[..count];
    let mut sum = 0.0;
    for k in 0..count {
        let a = v[k];
        let b = v[(k + 1) % count];
        let cross = b.cross(a);
        let len = cross.length();
        if len <= 1e-300 {
            continue;
        }
        let angle = len.atan2(a.dot(b));
        sum += angle * n.dot(cross) / len;
    }
    (sum / (2.0 * std::f64::consts::PI)).max(0.0)
}

/// The form-factor kernel cos θ_p cos θ_q / r² between `p` (unit normal `n`) and a
/// point `q` (unit normal `nq`), 0 where either faces away or they coincide.
pub fn kernel(p: DVec3, n: DVec3, q: DVec3, nq: DVec3) -> f64 {
    let d = q - p;
    let r2 = d.length_squared();
    if r2 <= 0.0 {
        return 0.0;
    }
    // d is not normalised: (n · d)(−n_q · d) / r⁴.
    (n.dot(d).max(0.0) * (-nq.dot(d)).max(0.0)) / (r2 * r2)
}

/// Clips `polygon` to the half-space n · (p − x) ≥ 0 (Sutherland–Hodgman against one plane).
/// Writes the vertices relative to `x` into `out` and returns their count.
fn clip_above_plane(
    x: DVec3,
    n: DVec3,
    polygon: &[DVec3],
    out: &mut [DVec3; MAX_CLIPPED],
) -> usize {
    let mut count = 0;
    let len = polygon.len();
    for k in 0..len {
        let a = polygon[k] - x;
        let b = polygon[(k + 1) % len] - x;
        let da = n.dot(a);
        let db = n.dot(b);
        if da >= 0.0 {
            out[count] = a;
            count += 1;
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            out[count] = a + (b - a) * t;
            count += 1;
        }
        if count >= MAX_CLIPPED - 1 {
            break;
        }
    }
    count
}

/// Form factor from a differential area to a parallel, coaxial disk of radius `r` at distance
/// `h` facing it: R² / (h² + R²).
pub fn point_to_coaxial_disk(h: f64, r: f64) -> f64 {
    r * r / (h * h + r * r)
}

/// Form factor between two identical, parallel, directly opposed rectangles a × b at distance
/// c (Siegel & Howell, Thermal Radiation Heat Transfer, configuration C-11).
pub fn opposed_rectangles(a: f64, b: f64, c: f64) -> f64 {
    let x = a / c;
    let y = b / c;
    let x2 = 1.0 + x * x;
    let y2 = 1.0 + y * y;
    2.0 / (std::f64::consts::PI * x * y)
        * ((x2 * y2 / (1.0 + x * x + y * y)).sqrt().ln()
            + x * y2.sqrt() * (x / y2.sqrt()).atan()
            + y * x2.sqrt() * (y / x2.sqrt()).atan()
            - x * x.atan()
            - y * y.atan())
}

/// Form factor from rectangle 1 (width w along the common edge of length l, height h) to a
/// perpendicular rectangle 2 (depth w2 = d) sharing that edge (Howell's catalogue C-14):
/// with H = h/l and W = w/l, F_12 from the W side to the H side.
pub fn perpendicular_rectangles(l: f64, w: f64, h: f64) -> f64 {
    let hh = h / l;
    let ww = w / l;
    let h2 = hh * hh;
    let w2 = ww * ww;
    let pi = std::f64::consts::PI;
    let term_log = 0.25
        * (((1.0 + w2) * (1.0 + h2) / (1.0 + w2 + h2)).ln()
            + w2 * ((w2 * (1.0 + w2 + h2)) / ((1.0 + w2) * (w2 + h2))).ln()
            + h2 * ((h2 * (1.0 + h2 + w2)) / ((1.0 + h2) * (h2 + w2))).ln());
    (1.0 / (pi * ww))
        * (ww * (1.0 / ww).atan() + hh * (1.0 / hh).atan()
            - (h2 + w2).sqrt() * (1.0 / (h2 + w2).sqrt()).atan()
            + term_log)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_forms_match_the_reference_table() {
        // crates/radiosity/tests/data/reference/closed_forms.csv
        assert!((opposed_rectangles(1.0, 1.0, 1.0) - 0.199824895698387).abs() < 1e-12);
        assert!((perpendicular_rectangles(1.0, 1.0, 1.0) - 0.200043776075403).abs() < 1e-12);
        assert_eq!(point_to_coaxial_disk(1.0, 1.0), 0.5);
        assert!((point_to_coaxial_disk(2.0, 1.0) - 0.2).abs() < 1e-15);
    }

    /// A regular polygon approximating a disk, counter-clockwise seen from below (facing -z).
    fn disk_facing_down(r: f64, h: f64, sides: usize) -> Vec<DVec3> {
        (0..sides)
            .map(|k| {
                let a = -(k as f64) * std::f64::consts::TAU / sides as f64;
                DVec3::new(r * a.cos(), r * a.sin(), h)
            })
            .collect()
    }

    #[test]
    fn contour_formula_gives_the_polygon_inscribed_in_a_disk() {
        // The contour integral is exact for polygons: compare it with the area integral over a
        // regular heptagon, done independently in polar coordinates.
        let poly = disk_facing_down(1.0, 1.0, 7);
        let f = point_to_polygon(DVec3::ZERO, DVec3::Z, &poly);
        // F to a regular n-gon of circumradius R at height h above the centre:
        // F = (n/π) ∫_0^{π/n} ρ(φ)²/(h² + ρ(φ)²) dφ with ρ(φ) = R cos(π/n)/cos φ.
        let n = 7.0;
        let apothem = (std::f64::consts::PI / n).cos();
        let steps = 200_000;
        let dphi = std::f64::consts::PI / n / steps as f64;
        let mut integral = 0.0;
        for s in 0..steps {
            let phi = (s as f64 + 0.5) * dphi;
            let rho = apothem / phi.cos();
            integral += rho * rho / (1.0 + rho * rho) * dphi;
        }
        let expected = n / std::f64::consts::PI * integral;
        assert!((f - expected).abs() < 1e-9, "{f} vs {expected}");
        assert!(f < 0.5 && f > 0.4);
    }

    #[test]
    fn back_facing_and_below_horizon_give_zero() {
        let mut poly = disk_facing_down(1.0, 1.0, 6);
        poly.reverse();
        assert_eq!(point_to_polygon(DVec3::ZERO, DVec3::Z, &poly), 0.0);
        let below = disk_facing_down(1.0, -1.0, 6);
        assert_eq!(point_to_polygon(DVec3::ZERO, DVec3::Z, &below), 0.0);
    }

    #[test]
    fn clipping_a_polygon_straddling_the_horizon_halves_a_symmetric_wall() {
        // A wall in the plane x = 1 spanning z in [-1, 1], facing -x, seen from the origin with
        // normal +z: only its upper half is above the horizon, so clipping must give exactly
        // the value of the upper half alone.
        let wall = [
            DVec3::new(1.0, -1.0, -1.0),
            DVec3::new(1.0, -1.0, 1.0),
            DVec3::new(1.0, 1.0, 1.0),
            DVec3::new(1.0, 1.0, -1.0),
        ];
        let upper = [
            DVec3::new(1.0, -1.0, 0.0),
            DVec3::new(1.0, -1.0, 1.0),
            DVec3::new(1.0, 1.0, 1.0),
            DVec3::new(1.0, 1.0, 0.0),
        ];
        let a = point_to_polygon(DVec3::ZERO, DVec3::Z, &wall);
        let b = point_to_polygon(DVec3::ZERO, DVec3::Z, &upper);
        assert!(a > 0.0);
        assert!((a - b).abs() < 1e-14, "{a} vs {b}");
    }
}
