//! Lights that are not surfaces (point, spot, sun, sky) against closed forms, conservation
//! and the independent path tracer. Each tolerance is argued where it is asserted.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

mod common;

use glam::DVec3;
use radiosity::check::{CheckOptions, check};
use radiosity::io::scene_file::load_scene;
use radiosity::pipeline::irradiance::{IrradianceOptions, Receiver};
use radiosity::prelude::*;
use serde_json::json;
use std::f64::consts::PI;

fn solve(scene_json: serde_json::Value, elements: usize) -> (Scene, Solved) {
    let scene = parse_scene(&scene_json.to_string(), "lights test", "lights test").unwrap();
    let options = PipelineOptions {
        mesh: MeshOptions {
            target_elements: elements,
            ..Default::default()
        },
        ..Default::default()
    };
    let solved = solve_scene(&scene, &options, Monitor::none()).unwrap();
    (scene, solved)
}

/// A square of side `2 * half` in the plane y = `y`, centred on the y axis, facing `up`
/// (+y if true), as a scene polygon.
fn square(half: f64, y: f64, up: bool) -> Vec<[f64; 3]> {
    let h = half;
    let ring = vec![[-h, y, -h], [-h, y, h], [h, y, h], [h, y, -h]];
    if up {
        ring
    } else {
        ring.into_iter().rev().collect()
    }
}

fn irradiance(scene: &Scene, solved: &Solved, points: &[[f64; 3]], rays: u32) -> Vec<[f64; 3]> {
    let receivers: Vec<Receiver> = points
        .iter()
        .map(|p| Receiver {
            position: DVec3::from_array(*p),
            normal: DVec3::Y,
        })
        .collect();
    let options = IrradianceOptions {
        shadow_rays: 16,
        hemisphere_rays: rays,
        seed: 7,
    };
    solved
        .irradiance_at(scene, &receivers, &options, Monitor::none())
        .unwrap()
}

/// Area-weighted mean radiosity of surface `name` (W/m², per channel).
fn surface_mean(scene: &Scene, solved: &Solved, name: &str) -> [f64; 3] {
    let s = scene.surfaces.iter().position(|s| s.name == name).unwrap();
    let mesh = solved.prepared().mesh();
    let b = &solved.solution().radiosity;
    let (mut sum, mut area) = ([0.0; 3], 0.0);
    for &id in &mesh.surface_elements[s] {
        let e = mesh.element(id);
        area += e.area;
        for c in 0..3 {
            sum[c] += e.area * b[id.0 as usize][c];
        }
    }
    sum.map(|v| v / area)
}

/// The solid angle of a rectangle of sides 2a × 2b seen from distance d on its axis:
/// 4 asin(ab / √((a² + d²)(b² + d²))).
fn rectangle_solid_angle(a: f64, b: f64, d: f64) -> f64 {
    4.0 * (a * b / ((a * a + d * d) * (b * b + d * d)).sqrt()).asin()
}

/// Form factor from a point to a parallel rectangle 2a × 2b centred above it at height h
/// (four corner rectangles; Howell's catalogue, configuration B-3):
/// F = (2/π) [A/√(1+A²) atan(B/√(1+A²)) + B/√(1+B²) atan(A/√(1+B²))], A = a/h, B = b/h.
fn point_to_centred_rectangle(a: f64, b: f64, h: f64) -> f64 {
    let (x, y) = (a / h, b / h);
    let p = (1.0 + x * x).sqrt();
    let q = (1.0 + y * y).sqrt();
    2.0 / PI * (x / p * (y / p).atan() + y / q * (x / q).atan())
}

/// A point source 2 m over a large floor: the irradiance at points along the floor is
/// I cos³θ / h² (E = I cos θ / d², d = h / cos θ), and the floor's mean over its area is I·Ω/A
/// with Ω the floor's solid angle from the light. The floor cannot see itself, so the solved
/// radiosity is ρ times the direct light alone.
#[test]
fn a_point_source_over_a_plane_follows_the_cosine_cubed_law() {
    let (intensity, h, half, rho) = (100.0, 2.0, 10.0, 0.5);
    let (scene, solved) = solve(
        json!({
            "materials": {"floor": {"reflectance": rho}},
            "surfaces": [{"name": "floor", "material": "floor", "polygon": square(half, 0.0, true)}],
            "lights": [{"type": "point", "position": [0.0, h, 0.0], "intensity": intensity}]
        }),
        400,
    );
    let xs: Vec<f64> = (0..8).map(|k| 0.75 * f64::from(k)).collect();
    let points: Vec<[f64; 3]> = xs.iter().map(|&x| [x, 0.0, 0.3 * x]).collect();
    let e = irradiance(&scene, &solved, &points, 0);
    for (p, e) in points.iter().zip(&e) {
        let d2 = p[0] * p[0] + p[2] * p[2] + h * h;
        let cos = h / d2.sqrt();
        let expected = intensity * cos * cos * cos / (h * h);
        // Exact: one unshadowed ray, nothing stochastic; 1e-9 is rounding.
        assert!(
            (e[0] / expected - 1.0).abs() < 1e-9,
            "at {p:?}: {} vs {expected}",
            e[0]
        );
    }
    let mean = surface_mean(&scene, &solved, "floor");
    let expected = rho * intensity * rectangle_solid_angle(half, half, h) / (4.0 * half * half);
    // The element average is the element's exact solid angle, so the floor's is exact too,
    // up to the mesh's f32 triangles (1e-6 of the 20 m floor).
    assert!(
        (mean[1] / expected - 1.0).abs() < 1e-4,
        "{} vs {expected}",
        mean[1]
    );
}

/// A spot light pointing down: full intensity inside the inner cone, glTF's squared ramp in
/// cos θ between the cones, nothing outside.
#[test]
fn a_spot_light_has_gltf_cone_edges() {
    let (h, inner, outer, cd) = (2.0f64, 20.0f64, 30.0f64, 683.0);
    let (scene, solved) = solve(
        json!({
            "materials": {"floor": {"reflectance": 0.5}},
            "surfaces": [{"name": "floor", "material": "floor", "polygon": square(10.0, 0.0, true)}],
            "lights": [{"type": "spot", "position": [0.0, h, 0.0], "direction": [0, -1, 0],
                        "inner_cone": inner, "outer_cone": outer, "candela": cd}]
        }),
        100,
    );
    let angles = [0.0f64, 10.0, 19.0, 22.0, 25.0, 28.0, 31.0, 40.0];
    let points: Vec<[f64; 3]> = angles
        .iter()
        .map(|a| [h * a.to_radians().tan(), 0.0, 0.0])
        .collect();
    let e = irradiance(&scene, &solved, &points, 0);
    let (ci, co) = (inner.to_radians().cos(), outer.to_radians().cos());
    for (a, e) in angles.iter().zip(&e) {
        let cos = a.to_radians().cos();
        let t = ((cos - co) / (ci - co)).clamp(0.0, 1.0);
        // 683 cd of white light is 1 W/sr in every channel.
        let expected = t * t * cos.powi(3) / (h * h);
        assert!(
            (e[0] - expected).abs() < 1e-9 * (1.0 + expected),
            "at {a}°: {} vs {expected}",
            e[0]
        );
    }
    assert!(
        e[7][0] == 0.0 && e[6][0] == 0.0,
        "no light outside the outer cone"
    );
}

/// The sun through a 1 m × 1 m hole in a black ceiling 3 m above a floor: the lit patch is the
/// hole's projection along the beam, lit at E·sin(elevation); the floor's power is E·sin(el)
/// times the hole's area (the ceiling is black, the floor cannot see itself: direct only).
/// The ceiling overhangs the floor by more than h / tan(el), so no sun gets past its edges.
#[test]
fn the_sun_through_a_square_opening_lights_its_projection() {
    let (elevation, e_sun, rho, h) = (60.0f64, 800.0, 0.5, 3.0);
    let el = elevation.to_radians();
    // Towards the sun: up and towards +x.
    let towards = [el.cos(), el.sin(), 0.0];
    let (scene, solved) = solve(
        json!({
            "materials": {"floor": {"reflectance": rho}, "black": {"reflectance": 0.0}},
            "surfaces": [
                {"name": "floor", "material": "floor", "polygon": square(6.0, 0.0, true)},
                {"name": "ceiling", "material": "black", "polygon": square(8.0, h, false),
                 "holes": [square(0.5, h, false)]}
            ],
            "lights": [{"type": "sun", "direction": towards, "irradiance": e_sun}]
        }),
        2000,
    );
    // The patch: the hole shifted by h / tan(el) towards −x.
    let shift = -h / el.tan();
    let inside: Vec<[f64; 3]> = [(-0.4, -0.4), (0.3, 0.1), (0.0, 0.45), (-0.45, 0.2)]
        .iter()
        .map(|&(x, z)| [shift + x, 0.0, z])
        .collect();
    let outside: Vec<[f64; 3]> = [(0.6, 0.0), (-0.6, 0.0), (0.0, 0.6), (1.5, 1.5)]
        .iter()
        .map(|&(x, z)| [shift + x, 0.0, z])
        .collect();
    for e in irradiance(&scene, &solved, &inside, 0) {
        assert!((e[0] / (e_sun * el.sin()) - 1.0).abs() < 1e-9, "{e:?}");
    }
    for e in irradiance(&scene, &solved, &outside, 0) {
        assert_eq!(e[0], 0.0, "in the ceiling's shadow");
    }
    let mean = surface_mean(&scene, &solved, "floor");
    let power = mean[0] / rho * 144.0;
    let expected = e_sun * el.sin() * 1.0;
    // The elements the patch's edges cross are sampled at their quadrature points (a few
    // dozen per element): their error is a fraction of the edge elements' share, which the
    // 2000-element mesh makes small; 1 % is the bar.
    assert!(
        (power / expected - 1.0).abs() < 0.01,
        "{power} W vs {expected} W"
    );
}

/// A uniform sky over an unobstructed floor gives E = π L at every point: every ray leaves the
/// scene, so the estimate has no variance.
#[test]
fn a_uniform_sky_over_an_open_plane_gives_pi_l() {
    let radiance = 3.0;
    let (scene, solved) = solve(
        json!({
            "materials": {"floor": {"reflectance": 0.4}},
            "surfaces": [{"name": "floor", "material": "floor", "polygon": square(5.0, 0.0, true)}],
            "lights": [{"type": "sky", "radiance": radiance}]
        }),
        100,
    );
    for e in irradiance(&scene, &solved, &[[0.0, 0.0, 0.0], [4.0, 0.0, -3.0]], 256) {
        assert!((e[2] / (PI * radiance) - 1.0).abs() < 1e-9, "{e:?}");
    }
    let mean = surface_mean(&scene, &solved, "floor");
    assert!(
        (mean[0] / (0.4 * PI * radiance) - 1.0).abs() < 1e-9,
        "{mean:?}"
    );
}

/// A uniform sky seen through a square opening in a black ceiling: at a point on the floor,
/// E = π L (1 − F_ceiling + F_hole), F the point-to-rectangle form factors (the sky is also
/// seen past the ceiling's edges, near the horizon). The estimate is a mean of cosine rays:
/// with 2¹⁶ rays per point its relative standard error is √((1 − p)/(p N)) ≈ 0.5 % for the
/// p ≈ 0.3 of rays that escape, and over five points about 0.25 %, so 1 % is four of them.
#[test]
fn a_uniform_sky_through_an_opening_gives_the_configuration_factor() {
    let (radiance, h, half, hole) = (2.0, 2.0, 20.0, 1.0);
    let (scene, solved) = solve(
        json!({
            "materials": {"floor": {"reflectance": 0.0}, "black": {"reflectance": 0.0}},
            "surfaces": [
                {"name": "floor", "material": "floor", "polygon": square(half, 0.0, true)},
                {"name": "ceiling", "material": "black", "polygon": square(half, h, false),
                 "holes": [square(hole, h, false)]}
            ],
            "lights": [{"type": "sky", "radiance": radiance}]
        }),
        200,
    );
    // Points under the hole's centre only: the closed forms are for centred rectangles.
    let points = vec![[0.0, 0.0, 0.0]; 5];
    let e = irradiance(&scene, &solved, &points, 1 << 16);
    let expected = PI
        * radiance
        * (1.0 - point_to_centred_rectangle(half, half, h)
            + point_to_centred_rectangle(hole, hole, h));
    // The five points draw different rays (each its own stream).
    assert!(e[0][0] != e[1][0]);
    let mean: f64 = e.iter().map(|v| v[0]).sum::<f64>() / e.len() as f64;
    assert!((mean / expected - 1.0).abs() < 0.01, "{mean} vs {expected}");
}

/// A UV sphere's polygons of radius `r` about the origin, facing inwards: planar trapezoids
/// between latitude rings and triangles at the poles.
fn inward_sphere(r: f64, rings: usize, segments: usize) -> Vec<serde_json::Value> {
    let point = |i: usize, j: usize| {
        let theta = PI * i as f64 / rings as f64;
        let phi = 2.0 * PI * j as f64 / segments as f64;
        [
            r * theta.sin() * phi.cos(),
            r * theta.cos(),
            r * theta.sin() * phi.sin(),
        ]
    };
    let mut polygons = Vec::new();
    for i in 0..rings {
        for j in 0..segments {
            let (a, b, c, d) = (
                point(i, j),
                point(i, j + 1),
                point(i + 1, j + 1),
                point(i + 1, j),
            );
            // Counter-clockwise seen from inside.
            let ring: Vec<[f64; 3]> = if i == 0 {
                vec![a, d, c]
            } else if i == rings - 1 {
                vec![a, d, b]
            } else {
                vec![a, d, c, b]
            };
            polygons
                .push(json!({"name": format!("p{i}-{j}"), "material": "wall", "polygon": ring}));
        }
    }
    polygons
}

/// A point source at the centre of a closed sphere-like room of uniform reflectance: the
/// integrating-sphere formula. Every wall point gets the direct E_d = I/r² (its own distance
/// here, the room being a polyhedron) plus an indirect part that is the same everywhere,
/// ρΦ / (A(1 − ρ)) with Φ = 4πI and A the walls' area; so E_total = E_d / (1 − ρ) on a true
/// sphere. Conservation closes it: the walls absorb all of Φ, Σ A (1 − ρ) H = Φ.
#[test]
fn a_point_source_in_an_integrating_sphere() {
    let (r, rho, intensity) = (2.0, 0.6, 10.0);
    let (_, solved) = solve(
        json!({
            "materials": {"wall": {"reflectance": rho}},
            "surfaces": inward_sphere(r, 12, 24),
            "lights": [{"type": "point", "position": [0.0, 0.0, 0.0], "intensity": intensity}]
        }),
        3000,
    );
    let mesh = solved.prepared().mesh();
    let b = &solved.solution().radiosity;
    let area: f64 = mesh.elements.iter().map(|e| e.area).sum();
    let absorbed: f64 = mesh
        .elements
        .iter()
        .zip(b)
        .map(|(e, b)| e.area * (1.0 - rho) * b[0] / rho)
        .sum();
    let flux = 4.0 * PI * intensity;
    // Conservation: the solver's residual and the power bound's scaling, well below 1 %.
    assert!(
        (absorbed / flux - 1.0).abs() < 0.01,
        "absorbed {absorbed} W of {flux} W"
    );
    // Against the sphere formula element by element: the polyhedron's elements are up to
    // (1 − cos(7.5°)) ≈ 1 % nearer than r at their centres, so the direct part is taken at
    // each element's own centroid distance, and the indirect part is uniform.
    let indirect = rho * flux / (area * (1.0 - rho));
    let mut worst = 0.0f64;
    for (e, b) in mesh.elements.iter().zip(b) {
        let d = e.centroid.length();
        let cos = e.normal.dot(-e.centroid / d);
        let expected = intensity * cos / (d * d) + indirect;
        worst = worst.max((b[0] / rho / expected - 1.0).abs());
    }
    assert!(worst < 0.01, "worst element {worst}");
}

/// The path tracer and the solve agree on a room lit by a point light, a spot, a sun through a
/// window and a sky: every light kind goes through both, which share nothing of the solve.
#[test]
fn the_path_tracer_agrees_with_the_solve_on_every_light_kind() {
    let (w, h, d) = (4.0, 2.5, 3.0);
    let (scene, solved) = solve(
        json!({
            "materials": {"white": {"reflectance": 0.7}, "grey": {"reflectance": [0.5, 0.4, 0.3]}},
            "surfaces": [
                {"name": "floor", "material": "grey", "polygon": [[0,0,0],[0,0,d],[w,0,d],[w,0,0]]},
                {"name": "ceiling", "material": "white", "polygon": [[0,h,0],[w,h,0],[w,h,d],[0,h,d]]},
                {"name": "back", "material": "white", "polygon": [[0,0,0],[w,0,0],[w,h,0],[0,h,0]]},
                {"name": "front", "material": "white", "polygon": [[0,0,d],[0,h,d],[w,h,d],[w,0,d]],
                 "holes": [[[1.0,0.8,d],[1.0,2.0,d],[3.0,2.0,d],[3.0,0.8,d]]]},
                {"name": "left", "material": "white", "polygon": [[0,0,0],[0,h,0],[0,h,d],[0,0,d]]},
                {"name": "right", "material": "white", "polygon": [[w,0,0],[w,0,d],[w,h,d],[w,h,0]]}
            ],
            "lights": [
                {"type": "point", "position": [1.0, 2.2, 1.0], "intensity": [3.0, 3.0, 2.0]},
                {"type": "spot", "position": [3.0, 2.3, 1.5], "target": [3.0, 0.0, 1.5],
                 "inner_cone": 15, "outer_cone": 35, "candela": 2000},
                {"type": "sun", "direction": [0.2, 0.6, 1.0], "irradiance": 300},
                {"type": "sky", "model": "cie-overcast", "radiance": 20}
            ]
        }),
        2500,
    );
    let options = CheckOptions {
        samples: None,
        target_relative_error: 0.004,
        seed: 3,
    };
    let report = check(&scene, &solved, &options, Monitor::none()).unwrap();
    for s in &report.surfaces {
        let rel = s.relative_difference.unwrap();
        // 3 % per surface: the bar for surfaces above 0.5 % of the area, all of
        // which these are; the estimate's own error is 0.4 %.
        assert!(rel.abs() < 0.03, "{}: {rel:+.4} (z {:?})", s.name, s.z);
    }
    // Area-weighted, the 1.5 %.
    let total: f64 = report.surfaces.iter().map(|s| s.area).sum();
    let weighted: f64 = report
        .surfaces
        .iter()
        .map(|s| s.area * s.relative_difference.unwrap().abs())
        .sum::<f64>()
        / total;
    assert!(weighted < 0.015, "area-weighted {weighted}");
}

/// Every light kind joins a light group, and the groups' solutions add up to the whole.
#[test]
fn lights_have_light_groups_that_add_up() {
    let (_, solved) = solve(
        json!({
            "materials": {"white": {"reflectance": 0.6}},
            "surfaces": [
                {"name": "floor", "material": "white", "polygon": square(3.0, 0.0, true)},
                {"name": "ceiling", "material": "white", "polygon": square(3.0, 2.0, false)}
            ],
            "lights": [
                {"type": "point", "position": [0.0, 1.0, 0.0], "intensity": 5},
                {"type": "point", "name": "desk", "group": "task", "position": [1.0, 0.5, 0.0], "intensity": 2},
                {"type": "sky", "radiance": 1}
            ]
        }),
        300,
    );
    let groups = solved.groups().expect("three groups");
    assert_eq!(groups.names, vec!["lights", "task", "sky"]);
    let all = groups.mix(&[[1.0; 3]; 3]).unwrap();
    for (a, b) in all.iter().zip(&solved.solution().radiosity) {
        // The solves' tolerance, relative to the largest radiosity.
        assert!((a[0] - b[0]).abs() < 1e-3 * (1.0 + b[0]), "{a:?} vs {b:?}");
    }
}

/// Photometric inputs: a white point light of 683 cd is 1 W/sr per channel; a coloured one
/// keeps its candela as luminance (683 · Y); lumens spread over 4π.
#[test]
fn photometric_units_convert_through_683_lumens_per_watt() {
    use radiosity::scene::lights::{LightKind, photometric};
    let scene = parse_scene(
        &json!({
            "materials": {"m": {"reflectance": 0.5}},
            "surfaces": [{"name": "floor", "material": "m", "polygon": square(1.0, 0.0, true)}],
            "lights": [
                {"type": "point", "position": [0, 1, 0], "candela": 683},
                {"type": "point", "position": [0, 1, 0], "candela": 1000, "colour": [1.0, 0.5, 0.2]},
                {"type": "point", "position": [0, 1, 0], "lumens": 4000},
                {"type": "sun", "direction": [0, 1, 0], "lux": 100000}
            ]
        })
        .to_string(),
        "t",
        "t",
    )
    .unwrap();
    let intensity = |k: usize| match &scene.lights[k].kind {
        LightKind::Point { intensity, .. } => *intensity,
        LightKind::Sun { irradiance, .. } => *irradiance,
        LightKind::Sky(_) => unreachable!(),
    };
    assert_eq!(intensity(0), [1.0; 3]);
    assert!((photometric(intensity(1)) - 1000.0).abs() < 1e-9);
    let c = intensity(1);
    assert!((c[1] / c[0] - 0.5).abs() < 1e-12 && (c[2] / c[0] - 0.2).abs() < 1e-12);
    assert!((photometric(intensity(2)) - 4000.0 / (4.0 * PI)).abs() < 1e-9);
    assert!((photometric(intensity(3)) - 100_000.0).abs() < 1e-6);
}

/// Bad lights are refused with the light, the field and the fix named.
#[test]
fn bad_lights_are_refused_with_what_to_fix() {
    let cases = [
        (
            json!({"type": "point", "position": [0, 1, 0]}),
            "exactly one of",
        ),
        (
            json!({"type": "point", "position": [0, 1, 0], "intensity": -1}),
            "negative",
        ),
        (
            json!({"type": "point", "position": [0, "x", 0], "intensity": 1}),
            "invalid type",
        ),
        (
            json!({"type": "spot", "position": [0, 1, 0], "intensity": 1}),
            "\"direction\" and \"target\"",
        ),
        (
            json!({"type": "spot", "position": [0, 1, 0], "direction": [0, -1, 0], "inner_cone": 40, "outer_cone": 30, "intensity": 1}),
            "cone angles",
        ),
        (
            json!({"type": "sun", "direction": [0, 0, 0], "irradiance": 1}),
            "no direction",
        ),
        (
            json!({"type": "sky", "model": "cloudy", "radiance": 1}),
            "unknown sky model",
        ),
        (
            json!({"type": "sky", "model": "cie-clear", "radiance": 1}),
            "sun's direction",
        ),
        (
            json!({"type": "lamp", "position": [0, 1, 0]}),
            "unknown variant",
        ),
        (
            json!({"type": "point", "position": [0, 1, 0], "candela": 10, "colour": [0, 0, 0]}),
            "black",
        ),
    ];
    for (light, says) in cases {
        let text = json!({
            "materials": {"m": {"reflectance": 0.5}},
            "surfaces": [{"name": "floor", "material": "m", "polygon": square(1.0, 0.0, true)}],
            "lights": [light]
        })
        .to_string();
        let error = parse_scene(&text, "bad.json", "bad.json")
            .unwrap_err()
            .to_string();
        assert!(error.contains(says), "{says}: {error}");
        assert!(error.starts_with("bad.json"), "{error}");
    }
}

/// A glTF file with its own `KHR_lights_punctual` lights (tests/data/gltf/lights.gltf, made by
/// make-lights.py and validated by the Khronos validator) renders lit with no JSON added: the
/// point, the spot and the directional light arrive with the extension's units (candela and
/// lux times the colour, over 683 lm/W) and its node transforms (lights shine along −z).
#[test]
fn a_gltf_file_with_punctual_lights_is_lit_by_them() {
    let path = common::repo("crates/radiosity/tests/data/gltf/lights.gltf");
    let scene = load_scene(&path).unwrap();
    assert_eq!(scene.lights.len(), 3);
    let names: Vec<&str> = scene.lights.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["bulb", "spot", "sun"]);
    let options = PipelineOptions {
        mesh: MeshOptions {
            target_elements: 200,
            ..Default::default()
        },
        ..Default::default()
    };
    let solved = solve_scene(&scene, &options, Monitor::none()).unwrap();
    // Under the bulb (2 m up, 200 cd), under the spot's axis (3, 0, 0), and a point outside
    // the spot's 20° cone, 3 m from the bulb's foot.
    let points = [[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [-3.0, 0.0, 1.0]];
    let e = irradiance(&scene, &solved, &points, 0);
    let sun = 1000.0 * 60f64.to_radians().sin() / 683.0;
    let colour = [1.0, 0.5, 0.25];
    let bulb_at = |p: [f64; 3]| {
        let d2 = p[0] * p[0] + p[2] * p[2] + 4.0;
        let cos = 2.0 / d2.sqrt();
        200.0 / 683.0 * cos / d2
    };
    // The spot lights its axis at 400 cd from 2 m; the bulb adds its cos³ share there.
    let expected = [
        [0, 1, 2].map(|c| bulb_at(points[0]) + sun * colour[c]),
        [0, 1, 2].map(|c| bulb_at(points[1]) + 400.0 / 683.0 / 4.0 + sun * colour[c]),
        [0, 1, 2].map(|c| bulb_at(points[2]) + sun * colour[c]),
    ];
    for ((p, e), x) in points.iter().zip(&e).zip(&expected) {
        for c in 0..3 {
            // Exact paths only (no hemisphere rays); glTF stores the intensities and the
            // rotations as f32, about 6e-8 relative each.
            assert!(
                (e[c] / x[c] - 1.0).abs() < 1e-6,
                "at {p:?} channel {c}: {} vs {}",
                e[c],
                x[c]
            );
        }
    }
}

/// The same luminaire as an IES and as a EULUMDAT file (tests/data/photometry/quadrant.*,
/// written by make.py from one formula) lights a room the same: its illuminance grid on a
/// work plane agrees within 0.5 %, and the flux each file states equals the flux integrated
/// from its candela table within 0.5 %.
#[test]
fn ies_and_eulumdat_files_of_one_luminaire_give_the_same_grid() {
    let dir = common::scratch_dir("ies-ldt");
    let data = common::repo("crates/radiosity/tests/data/photometry");
    let mut grids = Vec::new();
    for file in ["quadrant.ies", "quadrant.ldt"] {
        std::fs::copy(data.join(file), dir.join(file)).unwrap();
        let text = json!({
            "materials": {"white": {"reflectance": 0.7}},
            "surfaces": [
                {"name": "floor", "material": "white", "polygon": [[0,0,0],[0,0,4],[5,0,4],[5,0,0]]},
                {"name": "ceiling", "material": "white", "polygon": [[0,2.8,0],[5,2.8,0],[5,2.8,4],[0,2.8,4]]},
                {"name": "back", "material": "white", "polygon": [[0,0,0],[5,0,0],[5,2.8,0],[0,2.8,0]]},
                {"name": "front", "material": "white", "polygon": [[0,0,4],[0,2.8,4],[5,2.8,4],[5,0,4]]},
                {"name": "left", "material": "white", "polygon": [[0,0,0],[0,2.8,0],[0,2.8,4],[0,0,4]]},
                {"name": "right", "material": "white", "polygon": [[5,0,0],[5,0,4],[5,2.8,4],[5,2.8,0]]}
            ],
            "lights": [{"type": "luminaire", "file": file, "position": [2.0, 2.7, 2.0], "rotate": 30}]
        });
        let path = dir.join("room.json");
        std::fs::write(&path, text.to_string()).unwrap();
        let scene = load_scene(&path).unwrap();
        let light = &scene.lights[0];
        let (flux, stated) = (light.flux_lm.unwrap(), light.stated_flux_lm.unwrap());
        assert!(
            (flux / stated - 1.0).abs() < 0.005,
            "{file}: {flux} lm vs {stated} lm stated"
        );
        let options = PipelineOptions {
            mesh: MeshOptions {
                target_elements: 600,
                ..Default::default()
            },
            ..Default::default()
        };
        let solved = solve_scene(&scene, &options, Monitor::none()).unwrap();
        let points: Vec<[f64; 3]> = (0..5)
            .flat_map(|i| (0..4).map(move |k| [0.5 + f64::from(i), 0.8, 0.5 + f64::from(k)]))
            .collect();
        // The same seed: the two runs differ only by the files' candela.
        grids.push(irradiance(&scene, &solved, &points, 64));
    }
    for (a, b) in grids[0].iter().zip(&grids[1]) {
        assert!((a[1] / b[1] - 1.0).abs() < 0.005, "{a:?} vs {b:?}");
    }
}

/// An irradiance image (what `render --false-colour lux` shows) of a floor under a point
/// light, seen from straight above: the centre pixel holds E = I/h² (the floor cannot see
/// itself, so the direct light is all), a pixel off the floor is NaN.
#[test]
fn an_irradiance_image_shows_the_light_on_the_surfaces() {
    let (intensity, h) = (50.0, 2.0);
    let (scene, solved) = solve(
        json!({
            "materials": {"floor": {"reflectance": 0.5}},
            "surfaces": [{"name": "floor", "material": "floor", "polygon": square(1.0, 0.0, true)}],
            "lights": [{"type": "point", "position": [0.0, h, 0.0], "intensity": intensity}],
            "cameras": {"top": {"eye": [0.0, 5.0, 0.0], "target": [0.0, 0.0, 0.0], "up": [0, 0, -1], "fov_y": 40}}
        }),
        100,
    );
    let camera = scene.camera(Some("top")).unwrap();
    let options = RenderOptions {
        width: 33,
        height: 33,
        samples_per_pixel: 1,
        final_gather: Some(FinalGather::default()),
        ..Default::default()
    };
    let image = solved
        .render_irradiance(&scene, &camera, &options, Monitor::none())
        .unwrap();
    let centre = image.pixels[16 * 33 + 16];
    // One sample at the pixel's centre (a stratum of one, jittered): within the pixel's
    // footprint of 0.11 m at the floor, E = I cos³θ / h² changes by under 0.5 %.
    assert!(
        (f64::from(centre[0]) / (intensity / (h * h)) - 1.0).abs() < 0.005,
        "{centre:?}"
    );
    assert!(
        image.pixels[0][0].is_nan(),
        "the corner sees past the 2 m floor"
    );
}

/// A model with lights included twice: the second copy's lights are renamed as surfaces
/// are (`bulb~2`), rather than the scene failing on a repeated name; each copy's lights are
/// placed by its include's transform.
#[test]
fn a_model_included_twice_brings_its_lights_twice() {
    let dir = common::scratch_dir("lights-twice");
    std::fs::copy(
        common::repo("crates/radiosity/tests/data/gltf/lights.gltf"),
        dir.join("lights.gltf"),
    )
    .unwrap();
    let text = json!({
        "materials": {},
        "meshes": [
            {"mesh": "lights.gltf"},
            {"mesh": "lights.gltf", "transform": {"translate": [20, 0, 0]}}
        ]
    });
    let path = dir.join("twice.json");
    std::fs::write(&path, text.to_string()).unwrap();
    let scene = load_scene(&path).unwrap();
    let names: Vec<&str> = scene.lights.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["bulb", "spot", "sun", "bulb~2", "spot~2", "sun~2"]);
    let position = |k: usize| match &scene.lights[k].kind {
        radiosity::scene::lights::LightKind::Point { position, .. } => *position,
        _ => unreachable!("bulbs are point lights"),
    };
    assert_eq!(position(0), DVec3::new(0.0, 2.0, 0.0));
    assert_eq!(position(3), DVec3::new(20.0, 2.0, 0.0));
}

/// An area luminaire (`area_samples`): the file's 0.6 m × 0.6 m opening as N × N points.
/// Far away it is the point luminaire (within 0.1 % at 20 m, where the opening subtends
/// 1.7°); close to it the point and the area differ, and the area versions converge as N
/// grows (N = 4 nearer to N = 16 than the point is); the flux is the file's either way.
#[test]
fn an_area_luminaire_converges_to_its_point_far_away_and_spreads_near_it() {
    let dir = common::scratch_dir("area-luminaire");
    std::fs::copy(
        common::repo("crates/radiosity/tests/data/photometry/quadrant.ies"),
        dir.join("quadrant.ies"),
    )
    .unwrap();
    // Off the axis: the file's I₀ cos γ (1 + ½ cos 2C) jumps with C at the nadir itself.
    let lux_at = |samples: u32, height: f64| -> (f64, f64) {
        let at = [0.6 * height, 0.0, 0.35 * height];
        let text = json!({
            "materials": {"black": {"reflectance": 0.0}},
            "surfaces": [{"name": "floor", "material": "black", "polygon": square(30.0, 0.0, true)}],
            "lights": [{"type": "luminaire", "file": "quadrant.ies", "position": [0.0, height, 0.0],
                        "area_samples": samples}]
        });
        let path = dir.join("area.json");
        std::fs::write(&path, text.to_string()).unwrap();
        let scene = load_scene(&path).unwrap();
        let flux = scene.lights[0].flux_lm.unwrap();
        let options = PipelineOptions {
            mesh: MeshOptions {
                target_elements: 16,
                ..Default::default()
            },
            ..Default::default()
        };
        let solved = solve_scene(&scene, &options, Monitor::none()).unwrap();
        let e = irradiance(&scene, &solved, &[at], 0);
        (radiosity::scene::lights::photometric(e[0]), flux)
    };
    let (far_point, flux_point) = lux_at(1, 20.0);
    let (far_area, flux_area) = lux_at(4, 20.0);
    assert!(
        (far_area / far_point - 1.0).abs() < 1e-3,
        "{far_area} vs {far_point}"
    );
    assert!((flux_area / flux_point - 1.0).abs() < 1e-12);
    let near = |n| lux_at(n, 0.4).0;
    let (point, four, sixteen) = (near(1), near(4), near(16));
    assert!(
        (point / sixteen - 1.0).abs() > 0.02,
        "close by, the opening matters: {point} vs {sixteen}"
    );
    assert!(
        (four - sixteen).abs() < 0.25 * (point - sixteen).abs(),
        "N = 4 ({four}) is nearer N = 16 ({sixteen}) than the point ({point})"
    );
}

/// A spot given in lumens emits that flux: the intensity times the falloff integrated over
/// the sphere numerically here (10⁵ steps in θ) equals the lumens, for a wide spot and for
/// a narrow one whose cones are closer than the falloff's 1e-3 clamp in cos θ.
#[test]
fn a_spot_in_lumens_emits_its_lumens() {
    use radiosity::scene::lights::{LightKind, photometric};
    for (inner, outer) in [(15.0, 35.0), (2.0, 3.0)] {
        let scene = parse_scene(
            &json!({
                "materials": {"m": {"reflectance": 0.5}},
                "surfaces": [{"name": "floor", "material": "m", "polygon": square(1.0, 0.0, true)}],
                "lights": [{"type": "spot", "position": [0, 1, 0], "direction": [0, -1, 0],
                            "inner_cone": inner, "outer_cone": outer, "lumens": 1000}]
            })
            .to_string(),
            "t",
            "t",
        )
        .unwrap();
        let LightKind::Point {
            intensity,
            emission,
            ..
        } = &scene.lights[0].kind
        else {
            unreachable!("a spot is a point source")
        };
        let steps = 100_000;
        let dtheta = PI / f64::from(steps);
        let omega: f64 = (0..steps)
            .map(|k| {
                let theta = (f64::from(k) + 0.5) * dtheta;
                let d = DVec3::new(theta.sin(), -theta.cos(), 0.0);
                2.0 * PI * emission.factor(d) * theta.sin() * dtheta
            })
            .sum();
        let flux = photometric(*intensity) * omega;
        // The midpoint rule's error at 10⁵ steps is far below 1e-4 for this smooth falloff.
        assert!(
            (flux / 1000.0 - 1.0).abs() < 1e-4,
            "{inner}°/{outer}°: {flux} lm"
        );
        assert!((scene.lights[0].flux_lm.unwrap() / 1000.0 - 1.0).abs() < 1e-9);
    }
}
