//! View factors against closed forms (tests/data/reference/closed_forms.csv), through the same
//! path `radiosity viewfactors` takes: element factors aggregated to whole surfaces.
//!
//! The contour estimator's stated accuracy is 0.1 % for unoccluded pairs and 1 % where a third
//! surface partly blocks the view; those are the tolerances here.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

mod common;

use common::{relative_error, view_factors};
use glam::DVec3;
use radiosity::formfactor::analytic::{
    opposed_rectangles, perpendicular_rectangles, point_to_polygon,
};
use radiosity::formfactor::{Estimator, FormFactorOptions};
use radiosity::scene::shapes;

const OPPOSED: f64 = 0.199824895698387;
const PERPENDICULAR: f64 = 0.200043776075403;

#[test]
fn reference_values_are_the_catalogue_formulas() {
    assert!((opposed_rectangles(1.0, 1.0, 1.0) - OPPOSED).abs() < 1e-12);
    assert!((perpendicular_rectangles(1.0, 1.0, 1.0) - PERPENDICULAR).abs() < 1e-12);
}

#[test]
fn opposed_unit_squares_within_a_tenth_of_a_percent() {
    let vf = view_factors(
        &shapes::opposed_squares(1.0),
        200,
        &FormFactorOptions::default(),
    );
    for (i, j) in [(0, 1), (1, 0)] {
        let err = relative_error(vf.matrix[i][j], OPPOSED);
        assert!(
            err < 1e-3,
            "F[{i}][{j}] = {} vs {OPPOSED}: {err:.2e}",
            vf.matrix[i][j]
        );
    }
    assert!((vf.row_sums[0] - OPPOSED).abs() < 1e-3 * OPPOSED);
}

#[test]
fn perpendicular_unit_squares_sharing_an_edge_within_a_tenth_of_a_percent() {
    let vf = view_factors(
        &shapes::perpendicular_squares(),
        200,
        &FormFactorOptions::default(),
    );
    for (i, j) in [(0, 1), (1, 0)] {
        let err = relative_error(vf.matrix[i][j], PERPENDICULAR);
        assert!(
            err < 1e-3,
            "F[{i}][{j}] = {} vs {PERPENDICULAR}: {err:.2e}",
            vf.matrix[i][j]
        );
    }
}

#[test]
fn small_patch_facing_a_coaxial_disk() {
    // A 1 mm patch: its finite size changes F by O((patch/h)²) ≈ 1e-6, far inside 0.1 %.
    for (h, r) in [(1.0, 1.0), (2.0, 1.0), (0.5, 1.0)] {
        let exact = r * r / (h * h + r * r);
        let vf = view_factors(
            &shapes::patch_facing_disk(h, r, 1e-3, 720),
            50,
            &FormFactorOptions::default(),
        );
        let err = relative_error(vf.matrix[0][1], exact);
        assert!(
            err < 1e-3,
            "h={h} R={r}: F = {} vs {exact}: {err:.2e}",
            vf.matrix[0][1]
        );
    }
}

/// Exact F from a point on square a to the part of square b not hidden by the blocker of
/// [`shapes::blocked_squares`]: the blocker's shadow on b's plane seen from x is the rectangle
/// 2·blocker − x (central projection from z = 0 through z = 0.5 onto z = 1), so the visible
/// part of b is b minus that rectangle: up to four rectangles, each integrated by Lambert's
/// contour formula.
fn visible_part_factor(x: DVec3) -> f64 {
    let clamp = |v: f64| v.clamp(0.0, 1.0);
    let (sx0, sx1) = (clamp(2.0 * 0.3 - x.x), clamp(2.0 * 0.8 - x.x));
    let (sy0, sy1) = (clamp(2.0 * -0.2 - x.y), clamp(2.0 * 0.6 - x.y));
    let rect = |x0: f64, x1: f64, y0: f64, y1: f64| -> f64 {
        if x1 <= x0 || y1 <= y0 {
            return 0.0;
        }
        // Counter-clockwise about −z (b faces down, towards a).
        let poly = [
            DVec3::new(x0, y0, 1.0),
            DVec3::new(x0, y1, 1.0),
            DVec3::new(x1, y1, 1.0),
            DVec3::new(x1, y0, 1.0),
        ];
        point_to_polygon(x, DVec3::Z, &poly)
    };
    rect(0.0, sx0, 0.0, 1.0)
        + rect(sx1, 1.0, 0.0, 1.0)
        + rect(sx0, sx1, 0.0, sy0)
        + rect(sx0, sx1, sy1, 1.0)
}

/// Gauss–Legendre nodes and weights on [0, 1] (Golub–Welsch would be overkill: Newton on P_n).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut derivative = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                derivative = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let step = p1 / derivative;
                x -= step;
                if step.abs() < 1e-15 {
                    break;
                }
            }
            let w = 2.0 / ((1.0 - x * x) * derivative * derivative);
            (0.5 * (x + 1.0), 0.5 * w)
        })
        .collect()
}

#[test]
fn partly_blocked_squares_within_one_percent() {
    // Reference: the visible-part factor integrated over a, piecewise on a grid whose lines
    // include the kinks of the shadow boundary, 24-point Gauss–Legendre on each piece.
    let nodes = gauss_legendre(24);
    let cuts = [0.0, 0.6, 1.0];
    let mut exact = 0.0;
    for cx in cuts.windows(2) {
        for cy in [0.0, 0.2, 1.0].windows(2) {
            for &(u, wu) in &nodes {
                for &(v, wv) in &nodes {
                    let x = DVec3::new(
                        cx[0] + (cx[1] - cx[0]) * u,
                        cy[0] + (cy[1] - cy[0]) * v,
                        0.0,
                    );
                    exact += wu * wv * (cx[1] - cx[0]) * (cy[1] - cy[0]) * visible_part_factor(x);
                }
            }
        }
    }
    let unblocked = OPPOSED;
    assert!(
        exact < 0.9 * unblocked && exact > 0.3 * unblocked,
        "the blocker should hide part of b: {exact}"
    );

    let vf = view_factors(
        &shapes::blocked_squares(),
        1500,
        &FormFactorOptions::default(),
    );
    let err = relative_error(vf.matrix[0][1], exact);
    assert!(
        err < 1e-2,
        "F(a→b) = {} vs {exact}: {err:.2e}",
        vf.matrix[0][1]
    );
}

#[test]
fn monte_carlo_estimator_matches_the_closed_forms() {
    // Stratified area-to-area Monte Carlo with 16 sample pairs per element pair over 100
    // element pairs per... every pair: the surface value averages 10⁴ pairs of elements, so its
    // noise is far below the 1 % allowed; its bias near shared edges is what this bounds.
    let options = FormFactorOptions {
        estimator: Estimator::MonteCarlo,
        rays_per_pair: 16,
        emitter_rays_per_pair: 16,
        ..Default::default()
    };
    let vf = view_factors(&shapes::opposed_squares(1.0), 200, &options);
    let err = relative_error(vf.matrix[0][1], OPPOSED);
    assert!(err < 1e-2, "opposed: {} ({err:.2e})", vf.matrix[0][1]);
    let vf = view_factors(&shapes::perpendicular_squares(), 200, &options);
    let err = relative_error(vf.matrix[0][1], PERPENDICULAR);
    assert!(err < 2e-2, "perpendicular: {} ({err:.2e})", vf.matrix[0][1]);
}
