//! Occluded view factors against closed forms: a source below a large receiver with a
//! blocker between them, placed so that every ray the blocker stops would have reached the
//! receiver. Then F(source → receiver, occluded) = F(source → receiver) − F(source → blocker),
//! both unoccluded, whatever the blocker's facing.
//!
//! The unoccluded factors are integrals of Lambert's contour formula over the source,
//! computed here by a fine quadrature independent of the engine's meshing and sampling, and
//! checked against the coaxial-disk closed form (Howell's catalogue, C-41). The blockers sit
//! near the source, halfway and near the receiver; they are squares, 16-gons and 512-gons,
//! small and larger than the source, facing the source, facing away, and two-sided.
//!
//! Tolerances: each case within 1 % at the defaults, for both estimators, as the issue asks;
//! their mean signed error within 0.3 % (no bias: before the kernel-weighted visibility it
//! was +2 % to +5 % on the larger blockers); at 16 rays per pair every case within 1 %.
//! The defaults' noise was up to about 0.7 % (one standard deviation) in the most occluded
//! cases (a blocker larger than the source, or one close above it), where single runs
//! reached 2.0 %: the second pass for partly hidden pairs (formfactor/dense.rs,
//! `RowContext::second_pass`), unbiased, gives them four times the rays, and the worst of
//! the 30 cases is now 0.56 % (contour mean +0.04 %, Monte Carlo mean −0.00 %).

#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

use glam::DVec3;
use radiosity::accel::Occluders;
use radiosity::formfactor::analytic::point_to_polygon;
use radiosity::formfactor::surfaces::surface_view_factors;
use radiosity::formfactor::{Estimator, FormFactorOptions, compute_form_factors};
use radiosity::mesh::{Mesh, MeshOptions};
use radiosity::progress::Monitor;
use radiosity::scene::Scene;
use radiosity::scene::desc::SceneDesc;
use std::f64::consts::PI;

/// Coaxial parallel disks of radii r1 and r2 at distance h: F from disk 1 to disk 2.
fn coaxial_disks(r1: f64, r2: f64, h: f64) -> f64 {
    let (a, b) = (r1 / h, r2 / h);
    let x = 1.0 + (1.0 + b * b) / (a * a);
    0.5 * (x - (x * x - 4.0 * (b / a).powi(2)).sqrt())
}

/// A regular n-gon of radius r in the plane z, rotated by `turn` radians, counter-clockwise
/// seen from above when `up`.
fn ngon(r: f64, z: f64, n: usize, up: bool, turn: f64) -> Vec<[f64; 3]> {
    let mut points: Vec<[f64; 3]> = (0..n)
        .map(|k| {
            let a = 2.0 * PI * k as f64 / n as f64 + turn;
            [r * a.cos(), r * a.sin(), z]
        })
        .collect();
    if !up {
        points.reverse();
    }
    points
}

/// F from a source polygon in the plane z = 0 facing +z to `target`, unoccluded: the contour
/// formula at the points of a degree-1 rule on each of s² similar sub-triangles of a fan of
/// the (convex) source. Its error falls as 1/s²: below 3e-4 at the sizes used here
/// (checked against the closed form).
fn source_to(source: &[[f64; 3]], target: &[[f64; 3]], s: usize) -> f64 {
    // The contour formula takes small convex polygons seen from their front: the target's
    // fan of triangles, each facing the source whichever way the target's file faces.
    let target: Vec<DVec3> = target.iter().map(|p| DVec3::from_array(*p)).collect();
    // Targets are horizontal and above the source: each triangle must face down.
    let fan: Vec<[DVec3; 3]> = (1..target.len() - 1)
        .map(|k| {
            let t = [target[0], target[k], target[k + 1]];
            let up = (t[1] - t[0]).cross(t[2] - t[0]).z > 0.0;
            if up { [t[0], t[2], t[1]] } else { t }
        })
        .collect();
    let contour = |c: DVec3| -> f64 { fan.iter().map(|t| point_to_polygon(c, DVec3::Z, t)).sum() };
    let centre = source.iter().map(|p| DVec3::from_array(*p)).sum::<DVec3>() / source.len() as f64;
    let (mut sum, mut area) = (0.0, 0.0);
    for k in 0..source.len() {
        let a = DVec3::from_array(source[k]);
        let b = DVec3::from_array(source[(k + 1) % source.len()]);
        let (u, v) = ((a - centre) / s as f64, (b - centre) / s as f64);
        let small = 0.5 * u.cross(v).length();
        for i in 0..s {
            for j in 0..(s - i) {
                // The upward sub-triangle (i, j) and, inside the fan triangle, the downward one.
                let corner = centre + u * i as f64 + v * j as f64;
                let mut centroids = vec![corner + (u + v) / 3.0];
                if i + j + 1 < s {
                    centroids.push(corner + (u + v) * 2.0 / 3.0);
                }
                for c in centroids {
                    sum += small * contour(c);
                    area += small;
                }
            }
        }
    }
    sum / area
}

struct Case {
    source: Vec<[f64; 3]>,
    receiver: Vec<[f64; 3]>,
    blocker: Vec<[f64; 3]>,
    two_sided: bool,
}

impl Case {
    /// A blocker of radius `rb` (`sides` corners) at height `zb` over a source in z = 0 of
    /// circumradius `rs`, under a receiver at z = 1.5 large enough to catch every ray the
    /// blocker stops.
    fn new(source: Vec<[f64; 3]>, rs: f64, zb: f64, rb: f64, sides: usize, facing: &str) -> Case {
        let receiver_radius = 1.0 + (rb + rs) * 1.5 / zb + 0.5;
        let turn = if sides == 4 { PI / 4.0 } else { 0.0 };
        Case {
            source,
            receiver: ngon(receiver_radius, 1.5, 128, false, 0.0),
            blocker: ngon(rb, zb, sides, facing == "up", turn),
            two_sided: facing == "two-sided",
        }
    }

    fn exact(&self) -> f64 {
        let s = 64 / self.source.len().min(64);
        source_to(&self.source, &self.receiver, s.max(2))
            - source_to(&self.source, &self.blocker, s.max(2))
    }

    fn scene(&self) -> Scene {
        let desc: SceneDesc = serde_json::from_value(serde_json::json!({
            "materials": { "grey": { "reflectance": 0.5 } },
            "surfaces": [
                { "name": "source", "material": "grey", "polygon": self.source },
                { "name": "receiver", "material": "grey", "polygon": self.receiver },
                { "name": "blocker", "material": "grey", "polygon": self.blocker,
                  "two_sided": self.two_sided }
            ]
        }))
        .unwrap();
        Scene::from_desc(&desc, "blockers", "blockers test scene").unwrap()
    }

    /// The occluded F(source → receiver) as `radiosity viewfactors` computes it: the default
    /// mesh, the pipeline's occluders, element factors summed to surfaces.
    fn estimate(&self, options: &FormFactorOptions) -> f64 {
        let scene = self.scene();
        let mesh = Mesh::build(&scene, &MeshOptions::default()).unwrap();
        let occluders = Occluders::new(&scene, &mesh);
        let ff = compute_form_factors(&scene, &mesh, &occluders, options, Monitor::none()).unwrap();
        surface_view_factors(&scene, &mesh, &ff).matrix[0][1]
    }
}

fn square_source() -> Vec<[f64; 3]> {
    ngon(2f64.sqrt(), 0.0, 4, true, PI / 4.0)
}

/// Blockers near the source, halfway and near the receiver, small and larger than the
/// source, each shape with another facing.
fn cases() -> Vec<(String, Case)> {
    let mut out = Vec::new();
    for (zb, rb) in [(0.3, 0.3), (0.75, 0.5), (1.3, 0.5), (0.75, 0.1), (1.0, 1.2)] {
        for (sides, facing) in [(4, "up"), (16, "down"), (512, "two-sided")] {
            let name = format!("{sides}-gon r {rb} at z {zb}, {facing}");
            out.push((
                name,
                Case::new(square_source(), 2f64.sqrt(), zb, rb, sides, facing),
            ));
        }
    }
    out
}

#[test]
fn the_reference_integral_is_the_coaxial_disk_formula() {
    let source = ngon(1.0, 0.0, 128, true, 0.0);
    for (r, h) in [(0.5, 0.75), (4.0, 1.5), (0.3, 0.3)] {
        let numeric = source_to(&source, &ngon(r, h, 512, false, 0.0), 16);
        let exact = coaxial_disks(1.0, r, h);
        // A 128-gon source holds 0.04 % less area than its disk, and the rule's own error at
        // s = 16 is about 1e-3 for the closest pair (4.5e-3 at s = 8, 2e-4 at s = 32).
        assert!(
            (numeric - exact).abs() < 2e-3 * exact,
            "r {r} h {h}: {numeric} vs {exact}"
        );
    }
}

#[test]
fn a_disk_blocker_between_coaxial_disks_within_one_percent_for_both_estimators() {
    // The user's case: source r = 1 at z = 0, receiver r = 4 at 1.5, blocker r = 0.5 at 1.2.
    let case = Case {
        source: ngon(1.0, 0.0, 128, true, 0.0),
        receiver: ngon(4.0, 1.5, 128, false, 0.0),
        blocker: ngon(0.5, 1.2, 512, false, 0.0),
        two_sided: false,
    };
    let exact = case.exact();
    let closed_form = coaxial_disks(1.0, 4.0, 1.5) - coaxial_disks(1.0, 0.5, 1.2);
    assert!(
        (exact - closed_form).abs() < 5e-4 * closed_form,
        "{exact} vs {closed_form}"
    );
    for estimator in [Estimator::Contour, Estimator::MonteCarlo] {
        let options = FormFactorOptions {
            estimator,
            ..Default::default()
        };
        let f = case.estimate(&options);
        let error = f / exact - 1.0;
        eprintln!(
            "{estimator:?}: {f:.5} vs {exact:.5} ({:+.2} %)",
            100.0 * error
        );
        assert!(error.abs() < 0.01, "{estimator:?}: {f} vs {exact}");
    }
}

fn errors(options: &FormFactorOptions, which: impl Fn(&str) -> bool) -> Vec<(String, f64)> {
    cases()
        .into_iter()
        .filter(|(name, _)| which(name))
        .map(|(name, case)| {
            let error = case.estimate(options) / case.exact() - 1.0;
            eprintln!("{name}: {:+.2} %", 100.0 * error);
            (name, error)
        })
        .collect()
}

#[test]
fn blockers_anywhere_any_shape_and_facing_at_the_defaults() {
    for estimator in [Estimator::Contour, Estimator::MonteCarlo] {
        let options = FormFactorOptions {
            estimator,
            ..Default::default()
        };
        let errors = errors(&options, |_| true);
        for (name, error) in &errors {
            assert!(
                error.abs() < 0.01,
                "{estimator:?}, {name}: {:+.2} %",
                100.0 * error
            );
        }
        let mean = errors.iter().map(|(_, e)| e).sum::<f64>() / errors.len() as f64;
        assert!(
            mean.abs() < 0.003,
            "{estimator:?}: mean {:+.2} %",
            100.0 * mean
        );
    }
}

#[test]
fn occluded_factors_converge_as_the_rays_grow() {
    let options = FormFactorOptions {
        rays_per_pair: 16,
        ..Default::default()
    };
    // The two-sided 512-gons, one at each place: they include the noisiest cases.
    for (name, error) in errors(&options, |name| name.contains("two-sided")) {
        assert!(error.abs() < 0.01, "{name}: {:+.2} %", 100.0 * error);
    }
}
