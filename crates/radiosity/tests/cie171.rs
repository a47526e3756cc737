//! The analytical test cases of CIE 171:2006, "Test cases to assess the accuracy of lighting
//! computer programs", that this engine can express, each named after its section.
//!
//! The report's printed tables are not copied: several are known to be wrong (Ashdown's
//! errata, "CIE 171:2006 – Errata", list Table 19 of case 5.7 among others; the public
//! validations of the report with NVIDIA Iray and Blender Cycles found transposed or mistaken
//! entries in the daylight tables of 5.9, 5.13 and 5.14), so every reference value here is
//! derived in this file from a closed form or from a quadrature written here, independently
//! of the engine:
//!
//! - point sources: E = I(γ) cos θ / d²;
//! - a Lambertian rectangle: E = M · F, with F the point-to-rectangle configuration factor
//!   for a parallel plane (Howell's catalogue, B-3, by superposition of corner rectangles) or
//!   a perpendicular plane (Lambert's contour integral, in which only the two edges parallel
//!   to the receiver's plane contribute; derived in [`ff_perpendicular`]);
//! - flux: the flux on a face is I·Ω, Ω by the rectangle's solid angle (corner form
//!   atan(ab / (d √(a² + b² + d²))), superposed);
//! - interreflections in a closed room: Σ A (1 − ρ) E = Φ, so E_mean = Φ / (A (1 − ρ));
//! - skies: E = ∫ L(ω) cos θ dω over the opening, by composite Gauss–Legendre quadrature
//!   over the opening's area, checked in [`the_quadrature_reproduces_the_closed_forms`]
//!   against the configuration factors above (a uniform sky's E is π L F).
//!
//! The geometry of each case (positions, sizes, measurement points) follows the report as
//! described in public re-implementations of it; where a detail could not be confirmed the
//! case's doc comment says what was assumed. The scene's y axis is up.
//!
//! Tolerances: the bar is 1 % per point. Exact paths (point sources, suns, fully
//! visible emitters) are held far tighter, to what rounding and the mesh's f32 vertices allow;
//! estimates from rays are held to the 1 % bar only where the estimator's standard error,
//! measured here from independent replicates, is below a third of it.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

mod common;

use glam::DVec3;
use radiosity::pipeline::irradiance::{IrradianceOptions, Receiver};
use radiosity::prelude::*;
use radiosity::scene::lights::photometric;
use serde_json::json;
use std::f64::consts::PI;

// ---------------------------------------------------------------------------------------
// Scenes and measurements
// ---------------------------------------------------------------------------------------

fn options(elements: usize) -> PipelineOptions {
    PipelineOptions {
        mesh: MeshOptions {
            target_elements: elements,
            ..Default::default()
        },
        ..Default::default()
    }
}

fn solve(scene_json: &serde_json::Value, elements: usize) -> (Scene, Solved) {
    let scene = parse_scene(&scene_json.to_string(), "cie171", "cie171").unwrap();
    let solved = solve_scene(&scene, &options(elements), Monitor::none()).unwrap();
    (scene, solved)
}

/// Irradiance (W/m² per channel) at each (point, normal).
fn irradiance(
    scene: &Scene,
    solved: &Solved,
    points: &[(DVec3, DVec3)],
    shadow_rays: u32,
    hemisphere_rays: u32,
) -> Vec<[f64; 3]> {
    let receivers: Vec<Receiver> = points
        .iter()
        .map(|&(position, normal)| Receiver { position, normal })
        .collect();
    let options = IrradianceOptions {
        shadow_rays,
        hemisphere_rays,
        seed: 171,
    };
    solved
        .irradiance_at(scene, &receivers, &options, Monitor::none())
        .unwrap()
}

/// Area-weighted mean radiosity of surface `name` (W/m² per channel) and its area.
fn surface_mean(scene: &Scene, solved: &Solved, name: &str) -> ([f64; 3], f64) {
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
    (sum.map(|v| v / area), area)
}

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

/// An axis-aligned rectangle as a scene polygon: `origin`, then `origin + u`, `origin + u +
/// w`, `origin + w`. Its front faces along u × w.
fn rect(origin: DVec3, u: DVec3, w: DVec3) -> Vec<[f64; 3]> {
    [origin, origin + u, origin + u + w, origin + w]
        .iter()
        .map(|p| p.to_array())
        .collect()
}

/// Holes by surface name, for [`room`].
type Holes<'a> = Vec<(&'a str, Vec<[f64; 3]>)>;

/// The inside of the box [0, w] × [0, h] × [0, d] (y up) as six inward-facing surfaces named
/// floor, ceiling, south (z = 0), north (z = d), west (x = 0), east (x = w), all of
/// `material`; `skip` leaves some out, `holes` gives holes by surface name.
fn room(
    (w, h, d): (f64, f64, f64),
    material: &str,
    skip: &[&str],
    holes: &[(&str, Vec<[f64; 3]>)],
) -> Vec<serde_json::Value> {
    let (x, y, z) = (v(w, 0.0, 0.0), v(0.0, h, 0.0), v(0.0, 0.0, d));
    let faces = [
        ("floor", rect(DVec3::ZERO, z, x)),
        ("ceiling", rect(y, x, z)),
        ("south", rect(DVec3::ZERO, x, y)),
        ("north", rect(z, y, x)),
        ("west", rect(DVec3::ZERO, y, z)),
        ("east", rect(x, z, y)),
    ];
    faces
        .into_iter()
        .filter(|(name, _)| !skip.contains(name))
        .map(|(name, polygon)| {
            let mut s = json!({"name": name, "material": material, "polygon": polygon});
            let hs: Vec<&Vec<[f64; 3]>> = holes
                .iter()
                .filter(|(n, _)| *n == name)
                .map(|(_, h)| h)
                .collect();
            if !hs.is_empty() {
                s["holes"] = json!(hs);
            }
            s
        })
        .collect()
}

fn relative_error(value: f64, expected: f64) -> f64 {
    (value / expected - 1.0).abs()
}

/// The CIE's measurement points of cases 5.3, 5.6, 5.7 and 5.9 in a 4 m × 4 m × 3 m room:
/// A–F up the middle of the south wall (z = 0) at heights 2.75 … 0.25 m, facing into the
/// room; G–N along the floor's centre line at 0.25 … 3.75 m from that wall, facing up.
fn wall_points() -> Vec<(DVec3, DVec3)> {
    (0..6)
        .map(|k| (v(2.0, 2.75 - 0.5 * k as f64, 0.0), DVec3::Z))
        .collect()
}

fn floor_points() -> Vec<(DVec3, DVec3)> {
    (0..8)
        .map(|k| (v(2.0, 0.0, 0.25 + 0.5 * k as f64), DVec3::Y))
        .collect()
}

const LABELS: [&str; 14] = [
    "A", "B", "C", "D", "E", "F", "G", "H", "I", "J", "K", "L", "M", "N",
];

// ---------------------------------------------------------------------------------------
// Closed forms
// ---------------------------------------------------------------------------------------

/// Configuration factor from a point to the corner rectangle [0, a] × [0, b] of a parallel
/// plane at distance h, the point facing the plane above the corner (Howell, B-3):
/// F = 1/(2π) [A/√(1+A²) atan(B/√(1+A²)) + B/√(1+B²) atan(A/√(1+B²))], A = a/h, B = b/h.
/// Odd in a and in b, so superposition works with signed corners.
fn ff_corner(a: f64, b: f64, h: f64) -> f64 {
    let (x, y) = (a / h, b / h);
    let p = (1.0 + x * x).sqrt();
    let q = (1.0 + y * y).sqrt();
    (x / p * (y / p).atan() + y / q * (x / q).atan()) / (2.0 * PI)
}

/// Configuration factor from a point to the rectangle [x0, x1] × [y0, y1] (coordinates in
/// the plane, relative to the point's foot) of a parallel plane at distance h it faces.
fn ff_parallel(h: f64, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> f64 {
    ff_corner(x1, y1, h) - ff_corner(x0, y1, h) - ff_corner(x1, y0, h) + ff_corner(x0, y0, h)
}

/// Configuration factor from a point (normal n) to a rectangle in a plane perpendicular to
/// the point's, at distance h from the point: x ∈ [x0, x1] along the two planes' common
/// direction, t ∈ [t0, t1] (t0 ≥ 0) the height above the point's plane along n.
///
/// Lambert's contour integral F = (1/2π) Σ γ_i n·(R_i × R_{i+1}) / |R_i × R_{i+1}|: an
/// edge along t spans, with the point, a plane containing n, so its cross product is normal
/// to n and it contributes nothing; only the two edges along x do; an edge at height t, at distance
/// d = √(h² + t²) from the point, contributes (h/d) · (atan(x1/d) − atan(x0/d)), the near
/// one positively. Check: x over ℝ, t over [0, ∞) gives 1/2, the half of the hemisphere.
fn ff_perpendicular(h: f64, (x0, x1): (f64, f64), (t0, t1): (f64, f64)) -> f64 {
    let edge = |t: f64| {
        let d = (h * h + t * t).sqrt();
        h / d * ((x1 / d).atan() - (x0 / d).atan())
    };
    (edge(t0) - edge(t1)) / (2.0 * PI)
}

/// Solid angle of the corner rectangle [0, a] × [0, b] at distance d, seen from above its
/// corner: atan(ab / (d √(a² + b² + d²))). Odd in a and in b.
fn omega_corner(a: f64, b: f64, d: f64) -> f64 {
    (a * b / (d * (a * a + b * b + d * d).sqrt())).atan()
}

fn omega_rect(d: f64, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> f64 {
    omega_corner(x1, y1, d) - omega_corner(x0, y1, d) - omega_corner(x1, y0, d)
        + omega_corner(x0, y0, d)
}

/// Moon and Spencer's overcast sky, the CIE's traditional standard overcast sky (the "type
/// 16" of CIE 171's daylight tables): L / L_z = (1 + 2 cos Z) / 3. Its horizontal
/// illuminance is 2π ∫ L cos Z sin Z dZ = 2π L_z (1/2 + 2/3) / 3 = 7π L_z / 9.
fn overcast(d: DVec3) -> f64 {
    (1.0 + 2.0 * d.y) / 3.0
}

const OVERCAST_HORIZONTAL: f64 = 7.0 * PI / 9.0;

/// The CIE standard clear sky (CIE S 011 / ISO 15469 type 12, Kittler's): with Z the zenith
/// angle of direction `d`, χ its angle from the sun `sun` (zenith angle Z_s),
/// L / L_z = f(χ) φ(Z) / (f(Z_s) φ(0)), φ(Z) = 1 − exp(−0.32 / cos Z),
/// f(χ) = 1 + 10 (exp(−3χ) − exp(−3π/2)) + 0.45 cos² χ.
fn clear(d: DVec3, sun: DVec3) -> f64 {
    let f =
        |chi: f64| 1.0 + 10.0 * ((-3.0 * chi).exp() - (-1.5 * PI).exp()) + 0.45 * chi.cos().powi(2);
    let phi = |cos_z: f64| 1.0 - (-0.32 / cos_z).exp();
    let chi = d.dot(sun).clamp(-1.0, 1.0).acos();
    let zs = sun.y.clamp(-1.0, 1.0).acos();
    f(chi) * phi(d.y) / (f(zs) * phi(1.0))
}

/// A sky's illuminance on an unobstructed horizontal plane, ∫ L cos Z dω over the upper
/// hemisphere, in (Z, azimuth) with composite Gauss–Legendre, broken at the sun's zenith
/// angle and azimuth (the clear sky's indicatrix has a cusp at the sun).
fn horizontal_illuminance(sky: &dyn Fn(DVec3) -> f64, sun: DVec3, panels: usize) -> f64 {
    let zs = sun.y.acos();
    let az = sun.z.atan2(sun.x);
    let mut sum = 0.0;
    for (z, wz) in nodes(&[0.0, zs, PI / 2.0], panels) {
        for (a, wa) in nodes(&[az, az + 2.0 * PI], 2 * panels) {
            let d = v(z.sin() * a.cos(), z.cos(), z.sin() * a.sin());
            sum += wz * wa * sky(d) * z.cos() * z.sin();
        }
    }
    sum
}

/// A relative sky luminance distribution, L / L_z by direction.
type Sky<'a> = dyn Fn(DVec3) -> f64 + 'a;

/// Breaks for [`through_opening`] where the line from `p` towards the sun crosses the
/// opening (the clear sky's cusp), besides 0 and 1.
fn sun_breaks(p: DVec3, (origin, u, w): (DVec3, DVec3, DVec3), sun: DVec3) -> (Vec<f64>, Vec<f64>) {
    let m = u.cross(w);
    let (mut s_breaks, mut t_breaks) = (vec![0.0, 1.0], vec![0.0, 1.0]);
    let lambda = m.dot(origin - p) / m.dot(sun);
    if lambda > 0.0 {
        let q = p + sun * lambda - origin;
        let (s, t) = (q.dot(u) / u.length_squared(), q.dot(w) / w.length_squared());
        if s > 1e-9 && s < 1.0 - 1e-9 {
            s_breaks.insert(1, s);
        }
        if t > 1e-9 && t < 1.0 - 1e-9 {
            t_breaks.insert(1, t);
        }
    }
    (s_breaks, t_breaks)
}

/// 8-point Gauss–Legendre nodes and weights on [−1, 1] (to the last digit f64 holds).
#[allow(clippy::excessive_precision)]
const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (-0.525_532_409_916_329_0, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362_0),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362_0),
    (0.525_532_409_916_329_0, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
];

/// Composite Gauss–Legendre nodes on the intervals between consecutive `breaks`, `panels`
/// panels per interval: (s, weight).
fn nodes(breaks: &[f64], panels: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for pair in breaks.windows(2) {
        let h = (pair[1] - pair[0]) / panels as f64;
        for k in 0..panels {
            let mid = pair[0] + (k as f64 + 0.5) * h;
            for (x, w) in GL8 {
                out.push((mid + 0.5 * h * x, 0.5 * h * w));
            }
        }
    }
    out
}

/// Irradiance at `p` (normal `n`) from a luminous opening: the rectangle `origin + s u + t w`,
/// s, t ∈ [0, 1], through which radiance `radiance(direction)` arrives:
/// E = ∫ L(ω) (n·ω) |m·ω| / r² dA, m the opening's normal. `s_breaks`/`t_breaks` (including
/// 0 and 1) are where the integrand has kinks or jumps (the horizon), so the quadrature is
/// over smooth pieces.
fn through_opening(
    p: DVec3,
    n: DVec3,
    (origin, u, w): (DVec3, DVec3, DVec3),
    (s_breaks, t_breaks): (&[f64], &[f64]),
    panels: usize,
    radiance: &dyn Fn(DVec3) -> f64,
) -> f64 {
    let m = u.cross(w);
    let area = m.length();
    let m = m / area;
    let (ss, ts) = (nodes(s_breaks, panels), nodes(t_breaks, panels));
    let mut sum = 0.0;
    for &(s, ws) in &ss {
        for &(t, wt) in &ts {
            let r = origin + u * s + w * t - p;
            let d2 = r.length_squared();
            let dir = r / d2.sqrt();
            let cos_r = n.dot(dir).max(0.0);
            sum += ws * wt * radiance(dir) * cos_r * m.dot(dir).abs() / d2;
        }
    }
    sum * area
}

/// Breaks at 0, 1 and, if inside, where the horizon through `p` crosses an opening edge `w`
/// starting at height `y0` (the ground below, the sky above: a jump).
fn horizon_breaks(p: DVec3, y0: f64, wy: f64) -> Vec<f64> {
    let t = (p.y - y0) / wy;
    if t > 1e-9 && t < 1.0 - 1e-9 {
        vec![0.0, t, 1.0]
    } else {
        vec![0.0, 1.0]
    }
}

/// Replicates the receivers `copies` times (each copy draws its own rays) and returns, per
/// receiver, the replicates' mean and its standard error.
fn replicated(
    scene: &Scene,
    solved: &Solved,
    points: &[(DVec3, DVec3)],
    copies: usize,
    rays: u32,
) -> Vec<(f64, f64)> {
    let all: Vec<(DVec3, DVec3)> = (0..copies).flat_map(|_| points.iter().copied()).collect();
    let e = irradiance(scene, solved, &all, 16, rays);
    (0..points.len())
        .map(|k| {
            let xs: Vec<f64> = (0..copies).map(|c| e[c * points.len() + k][0]).collect();
            let mean = xs.iter().sum::<f64>() / copies as f64;
            let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (copies - 1) as f64;
            (mean, (var / copies as f64).sqrt())
        })
        .collect()
}

// ---------------------------------------------------------------------------------------
// The closed forms and the quadrature checked against each other
// ---------------------------------------------------------------------------------------

/// The reference machinery itself: the quadrature of a uniform opening reproduces π F with
/// both closed-form configuration factors (parallel and perpendicular), and halving the panels
/// changes the overcast quadrature by less than 1e-9 relative; the solid angles of a room's
/// faces from any inside point add up to 4π.
#[test]
fn the_quadrature_reproduces_the_closed_forms() {
    let uniform = |_: DVec3| 1.0;
    // A 1 m × 1.5 m opening 2 m above, off-centre: parallel.
    let opening = (v(0.3, 2.0, -0.4), v(1.0, 0.0, 0.0), v(0.0, 0.0, 1.5));
    let p = DVec3::ZERO;
    let q = through_opening(
        p,
        DVec3::Y,
        opening,
        (&[0.0, 1.0], &[0.0, 1.0]),
        8,
        &uniform,
    );
    let f = ff_parallel(2.0, (0.3, 1.3), (-0.4, 1.1));
    assert!(relative_error(q, PI * f) < 1e-10, "{q} vs {}", PI * f);
    // The same opening seen from a point facing +x: perpendicular, x along z, t along x.
    let q = through_opening(
        p,
        DVec3::X,
        opening,
        (&[0.0, 1.0], &[0.0, 1.0]),
        8,
        &uniform,
    );
    let f = ff_perpendicular(2.0, (-0.4, 1.1), (0.3, 1.3));
    assert!(relative_error(q, PI * f) < 1e-10, "{q} vs {}", PI * f);
    // An edge in the receiver's plane (t0 = 0): the integrand vanishes there, still smooth.
    let opening = (v(0.0, 0.25, -2.0), v(4.0, 0.0, 0.0), v(0.0, 0.0, 4.0));
    let q = through_opening(
        p,
        DVec3::X,
        opening,
        (&[0.0, 1.0], &[0.0, 1.0]),
        32,
        &uniform,
    );
    let f = ff_perpendicular(0.25, (-2.0, 2.0), (0.0, 4.0));
    assert!(relative_error(q, PI * f) < 1e-9, "{q} vs {}", PI * f);
    let fine = through_opening(
        p,
        DVec3::X,
        opening,
        (&[0.0, 1.0], &[0.0, 1.0]),
        64,
        &overcast,
    );
    let coarse = through_opening(
        p,
        DVec3::X,
        opening,
        (&[0.0, 1.0], &[0.0, 1.0]),
        32,
        &overcast,
    );
    assert!(relative_error(coarse, fine) < 1e-9, "{coarse} vs {fine}");
    // Solid angles of the six faces of a 4 × 3 × 4 room from an off-centre point.
    let (x, y, z) = (1.1, 0.7, 2.9);
    let total = omega_rect(y, (-x, 4.0 - x), (-z, 4.0 - z))
        + omega_rect(3.0 - y, (-x, 4.0 - x), (-z, 4.0 - z))
        + omega_rect(z, (-x, 4.0 - x), (-y, 3.0 - y))
        + omega_rect(4.0 - z, (-x, 4.0 - x), (-y, 3.0 - y))
        + omega_rect(x, (-z, 4.0 - z), (-y, 3.0 - y))
        + omega_rect(4.0 - x, (-z, 4.0 - z), (-y, 3.0 - y));
    assert!(relative_error(total, 4.0 * PI) < 1e-12, "{total}");
}

// ---------------------------------------------------------------------------------------
// 5.2 Point light sources
// ---------------------------------------------------------------------------------------

/// The measurement points of case 5.2 on the 4 m × 4 m floor under the source, as offsets
/// (x, z) from the point below it: along an axis, a diagonal and between them.
const POINTS_5_2: [(f64, f64); 10] = [
    (0.0, 0.0),
    (0.5, 0.0),
    (1.0, 0.0),
    (1.5, 0.0),
    (0.5, 0.5),
    (1.0, 0.5),
    (1.5, 0.5),
    (1.0, 1.0),
    (1.5, 1.0),
    (1.5, 1.5),
];

/// The source height of case 5.2.
const H_5_2: f64 = 3.0;

fn floor_5_2() -> serde_json::Value {
    json!({"name": "floor", "material": "black",
           "polygon": rect(v(-2.0, 0.0, -2.0), v(0.0, 0.0, 4.0), v(4.0, 0.0, 0.0))})
}

fn points_5_2() -> Vec<(DVec3, DVec3)> {
    POINTS_5_2
        .iter()
        .map(|&(x, z)| (v(x, 0.0, z), DVec3::Y))
        .collect()
}

/// CIE 171 5.2, an isotropic point source of 1000 cd 3 m above a black 4 m × 4 m floor:
/// E = I cos θ / d² = I h / d³ at each of the ten points (not the cos³ law on one line of
/// lights.rs: the report's own grid, in lux through the 683 lm/W conversion).
#[test]
fn tc_5_2_point_source_isotropic_illuminance_on_the_floor() {
    let (scene, solved) = solve(
        &json!({
            "materials": {"black": {"reflectance": 0.0}},
            "surfaces": [floor_5_2()],
            "lights": [{"type": "point", "position": [0.0, H_5_2, 0.0], "candela": 1000.0}]
        }),
        64,
    );
    let points = points_5_2();
    let e = irradiance(&scene, &solved, &points, 1, 0);
    for ((p, _), e) in points.iter().zip(&e) {
        let d = (p.x * p.x + p.z * p.z + H_5_2 * H_5_2).sqrt();
        let expected = 1000.0 * H_5_2 / (d * d * d);
        // Exact: one unshadowed ray; 1e-9 is rounding (the 683 lm/W round trip included).
        assert!(
            relative_error(photometric(*e), expected) < 1e-9,
            "at {p}: {} lx vs {expected} lx",
            photometric(*e)
        );
    }
}

/// An IES LM-63-2002 file of a rotationally symmetric luminaire with I(γ) = `intensity(γ)`
/// (γ in degrees from the nadir) at 0.5° steps from 0° to 90°, absolute photometry.
fn write_ies(path: &std::path::Path, name: &str, intensity: impl Fn(f64) -> f64) {
    let angles: Vec<f64> = (0..=180).map(|k| 0.5 * f64::from(k)).collect();
    let line = |xs: &[f64]| {
        xs.iter()
            .map(|x| format!("{x:.9}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let candela: Vec<f64> = angles.iter().map(|&g| intensity(g).max(0.0)).collect();
    let text = [
        "IESNA:LM-63-2002".to_string(),
        format!("[TEST] {name}"),
        "TILT=NONE".into(),
        format!("1 -1 1 {} 1 1 2 0 0 0", angles.len()),
        "1 1 0".into(),
        line(&angles),
        "0".into(),
        line(&candela),
    ]
    .join("\n");
    std::fs::write(path, text + "\n").unwrap();
}

/// CIE 171 5.2 with an intensity distribution: the same floor and points, lit by a luminaire
/// from a photometric file, I(γ) = I₀ cosⁿ γ with I₀ = 1000 cd: the Lambertian (diffuse)
/// distribution of the report (n = 1) and a narrower one (n = 4), aimed down.
/// E = I₀ cosⁿ γ · cos γ / d², cos γ = h / d. The file is written here at 0.5° steps.
#[test]
fn tc_5_2_point_source_with_cos_n_intensity_distribution() {
    let dir = common::scratch_dir("cie171-5-2");
    for n in [1, 4] {
        let file = format!("cos{n}.ies");
        write_ies(&dir.join(&file), &format!("cos^{n}"), |g: f64| {
            1000.0 * g.to_radians().cos().powi(n)
        });
        let scene_path = dir.join(format!("cos{n}.json"));
        std::fs::write(
            &scene_path,
            json!({
                "materials": {"black": {"reflectance": 0.0}},
                "surfaces": [floor_5_2()],
                "lights": [{"type": "luminaire", "file": file, "position": [0.0, H_5_2, 0.0]}]
            })
            .to_string(),
        )
        .unwrap();
        let scene = load_scene(&scene_path).unwrap();
        let solved = solve_scene(&scene, &options(64), Monitor::none()).unwrap();
        let points = points_5_2();
        let e = irradiance(&scene, &solved, &points, 1, 0);
        for ((p, _), e) in points.iter().zip(&e) {
            let d = (p.x * p.x + p.z * p.z + H_5_2 * H_5_2).sqrt();
            let cos = H_5_2 / d;
            let expected = 1000.0 * cos.powi(n) * cos / (d * d);
            // The file's table is interpolated between its 0.5° steps: linear interpolation
            // errs by at most Δ²/8 · max|I''| = (0.0087)²/8 · n² I₀ ≈ 1e-5 n² I₀, relative to
            // I(γ) ≥ I₀ cos⁴(35.3°) ≈ 0.44 I₀ here: below 4e-4 for n = 4, 2e-5 for n = 1.
            let tolerance = if n == 1 { 1e-4 } else { 5e-4 };
            assert!(
                relative_error(photometric(*e), expected) < tolerance,
                "cos^{n} at {p}: {} lx vs {expected} lx",
                photometric(*e)
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// 5.3 Area light sources
// ---------------------------------------------------------------------------------------

/// CIE 171 5.3: a 1 m × 1 m Lambertian source of luminance 1000 cd/m² (I₀ = 1000 cd on its
/// axis) at the centre of the ceiling of a black 4 m × 4 m × 3 m room; illuminance at A–F up
/// the middle of a wall (perpendicular to the source) and G–N along the floor (parallel).
/// E = π L F, F by the closed forms [`ff_perpendicular`] and [`ff_parallel`]. The ceiling
/// around the source is left out: it is black and, with no other light, changes nothing (and
/// a coplanar ceiling with the source in its hole would only test grazing shadow rays).
#[test]
fn tc_5_3_area_source_on_a_parallel_and_a_perpendicular_plane() {
    let luminance = 1000.0; // cd/m²
    // Exitance M = π L lm/m²; white light of 683 lm/W is 1 W per channel.
    let emission = PI * luminance / 683.0;
    let mut surfaces = room((4.0, 3.0, 4.0), "black", &["ceiling"], &[]);
    surfaces.push(json!({"name": "source", "material": "source",
        "polygon": rect(v(1.5, 3.0, 1.5), v(1.0, 0.0, 0.0), v(0.0, 0.0, 1.0))}));
    let (scene, solved) = solve(
        &json!({
            "materials": {"black": {"reflectance": 0.0},
                          "source": {"reflectance": 0.0, "emission": emission}},
            "surfaces": surfaces
        }),
        300,
    );
    let points: Vec<(DVec3, DVec3)> = wall_points().into_iter().chain(floor_points()).collect();
    let e = irradiance(&scene, &solved, &points, 64, 0);
    let mut worst = 0.0f64;
    for (k, ((p, n), e)) in points.iter().zip(&e).enumerate() {
        let f = if *n == DVec3::Z {
            // The source's plane is 3 − y above the point; x across, z (along n) in [1.5, 2.5].
            ff_perpendicular(3.0 - p.y, (1.5 - p.x, 2.5 - p.x), (1.5, 2.5))
        } else {
            ff_parallel(3.0, (1.5 - p.x, 2.5 - p.x), (1.5 - p.z, 2.5 - p.z))
        };
        let expected = PI * luminance * f;
        let err = relative_error(photometric(*e), expected);
        worst = worst.max(err);
        // Exact: the engine's contour form factor of a source wholly in view (its visible
        // fraction is exactly 1); the mesh's f32 vertices (1e-7 of 4 m) bound the rest.
        assert!(
            err < 1e-5,
            "{}: {} lx vs {expected} lx",
            LABELS[k],
            photometric(*e)
        );
    }
    eprintln!("5.3 worst relative error {worst:.2e}");
}

// ---------------------------------------------------------------------------------------
// 5.4 Luminous flux conservation
// ---------------------------------------------------------------------------------------

/// CIE 171 5.4: an isotropic source of 10 000 lm in a closed 4 m × 4 m × 3 m room: all of its
/// flux reaches the surfaces, each face receiving I Ω_face (Ω by [`omega_rect`]), and the
/// faces' Ω add up to 4π. The source is placed off-centre (the report's position could not
/// be confirmed; any inside point checks the same thing, and off-centre no two faces agree
/// by symmetry). The faces reflect ρ = 1e-4 so the solved radiosity shows the irradiance
/// (H = B / ρ); the interreflected share is then below ρ / (1 − ρ) of the mean, 1e-4.
#[test]
fn tc_5_4_luminous_flux_conservation_in_a_closed_room() {
    let (rho, flux) = (1e-4, 10_000.0);
    let source = v(1.3, 1.8, 2.4);
    let (scene, solved) = solve(
        &json!({
            "materials": {"grey": {"reflectance": rho}},
            "surfaces": room((4.0, 3.0, 4.0), "grey", &[], &[]),
            "lights": [{"type": "point", "position": source.to_array(), "lumens": flux}]
        }),
        600,
    );
    let intensity = flux / (4.0 * PI);
    let (x, y, z) = (source.x, source.y, source.z);
    let faces = [
        ("floor", omega_rect(y, (-x, 4.0 - x), (-z, 4.0 - z))),
        ("ceiling", omega_rect(3.0 - y, (-x, 4.0 - x), (-z, 4.0 - z))),
        ("south", omega_rect(z, (-x, 4.0 - x), (-y, 3.0 - y))),
        ("north", omega_rect(4.0 - z, (-x, 4.0 - x), (-y, 3.0 - y))),
        ("west", omega_rect(x, (-z, 4.0 - z), (-y, 3.0 - y))),
        ("east", omega_rect(4.0 - x, (-z, 4.0 - z), (-y, 3.0 - y))),
    ];
    let mut total = 0.0;
    for (name, omega) in faces {
        let (b, area) = surface_mean(&scene, &solved, name);
        let received = photometric(b) / rho * area;
        total += received;
        let expected = intensity * omega;
        // Each element's direct term is its exact solid angle (lights.rs); the interreflected
        // share is ≤ 1e-4 and the solver's residual 1e-4 of that: 1e-3 leaves room for the
        // mesh's f32 vertices and the face areas' rounding.
        assert!(
            relative_error(received, expected) < 1e-3,
            "{name}: {received} lm vs {expected} lm"
        );
    }
    assert!(
        relative_error(total, flux) < 1e-3,
        "{total} lm of {flux} lm"
    );
}

// ---------------------------------------------------------------------------------------
// Directional source (the sun of 5.6, 5.7 and the sun patch of section 6)
// ---------------------------------------------------------------------------------------

/// The directional source the report's reflection cases light their surfaces with (a sun
/// at 60° elevation, "E_hz"): on a plane of unit normal n, E = E_n max(0, n·s), s towards the
/// sun, for horizontal, vertical (facing towards, across and away from the sun) and tilted
/// planes. Nothing in the scene is in the way (the floor is below every receiver).
#[test]
fn tc_directional_source_on_planes_of_every_orientation() {
    let (e_normal, elevation, azimuth) = (100_000.0, 60.0f64, 30.0f64);
    let (el, az) = (elevation.to_radians(), azimuth.to_radians());
    let towards = v(el.cos() * az.sin(), el.sin(), -el.cos() * az.cos());
    let (scene, solved) = solve(
        &json!({
            "materials": {"black": {"reflectance": 0.0}},
            "surfaces": [{"name": "floor", "material": "black",
                          "polygon": rect(v(-5.0, 0.0, -5.0), v(0.0, 0.0, 10.0), v(10.0, 0.0, 0.0))}],
            "lights": [{"type": "sun", "direction": towards.to_array(), "lux": e_normal}]
        }),
        16,
    );
    let tilted = |t: f64, a: f64| {
        let (t, a) = (t.to_radians(), a.to_radians());
        v(t.sin() * a.sin(), t.cos(), -t.sin() * a.cos())
    };
    let normals = [
        DVec3::Y,
        tilted(90.0, azimuth),
        tilted(90.0, azimuth + 90.0),
        tilted(90.0, azimuth + 180.0),
        tilted(90.0, 0.0),
        tilted(30.0, azimuth),
        tilted(45.0, 200.0),
        tilted(120.0, azimuth),
        -DVec3::Y,
    ];
    let points: Vec<(DVec3, DVec3)> = normals
        .iter()
        .enumerate()
        .map(|(k, n)| (v(k as f64 * 0.5 - 2.0, 1.0, 0.3), *n))
        .collect();
    let e = irradiance(&scene, &solved, &points, 1, 0);
    for ((_, n), e) in points.iter().zip(&e) {
        let expected = e_normal * n.dot(towards).max(0.0);
        // Exact: one shadow ray and a cosine; 1e-9 of the normal illuminance is rounding.
        assert!(
            (photometric(*e) - expected).abs() < 1e-9 * e_normal,
            "normal {n}: {} lx vs {expected} lx",
            photometric(*e)
        );
    }
}

// ---------------------------------------------------------------------------------------
// 5.6 Light reflection over diffuse surfaces
// ---------------------------------------------------------------------------------------

/// CIE 171 5.6 (the scenario with a 4 m × 4 m S2): a diffuse floor S2 of reflectance 30 % lit
/// by the sun at 60° elevation (E_hz on it); the light it reflects is measured at points of
/// a vertical plane S1-v standing on S2's edge (B–F at 0.75 … 2.75 m) and of a horizontal
/// plane S1-hz 3 m above S2 (G–N). S2 is then a uniform Lambertian surface of exitance
/// ρ E_hz, and the report's reference E / (ρ E_hz) is the configuration factor F from the point
/// to S2: perpendicular for S1-v, parallel for S1-hz. S1's planes are only receivers here (the
/// report's are black; as surfaces they would also shade S2 from the sun), and the sun is
/// behind S1-v and above S1-hz, so neither receives it directly.
///
/// The engine's part is the reflected light: the solve's radiosity of S2 and the cosine rays
/// that read it (each ray sees ρ E_hz or nothing, stratified: the spread is measured).
#[test]
fn tc_5_6_light_reflection_over_a_diffuse_surface() {
    let (rho, e_normal, elevation) = (0.3, 1000.0, 60.0f64);
    let el = elevation.to_radians();
    // Towards the sun: up, and towards −z (behind S1-v, which faces +z).
    let towards = v(0.0, el.sin(), -el.cos());
    let (scene, solved) = solve(
        &json!({
            "materials": {"S2": {"reflectance": rho}},
            "surfaces": [{"name": "S2", "material": "S2",
                          "polygon": rect(DVec3::ZERO, v(0.0, 0.0, 4.0), v(4.0, 0.0, 0.0))}],
            "lights": [{"type": "sun", "direction": towards.to_array(), "irradiance": e_normal}]
        }),
        100,
    );
    let e_hz = e_normal * el.sin();
    let (b, _) = surface_mean(&scene, &solved, "S2");
    // S2 sees nothing, so its radiosity is ρ E_hz exactly (the sun's direct term is exact).
    assert!(relative_error(b[0], rho * e_hz) < 1e-9, "{b:?}");
    let wall: Vec<(DVec3, DVec3)> = (1..6)
        .map(|k| (v(2.0, 0.25 + 0.5 * k as f64, 0.0), DVec3::Z))
        .collect();
    let ceiling: Vec<(DVec3, DVec3)> = (0..8)
        .map(|k| (v(2.0, 3.0, 0.25 + 0.5 * k as f64), -DVec3::Y))
        .collect();
    let points: Vec<(DVec3, DVec3)> = wall.into_iter().chain(ceiling).collect();
    let measured = replicated(&scene, &solved, &points, 8, 1 << 14);
    for (k, ((p, n), (mean, se))) in points.iter().zip(&measured).enumerate() {
        let f = if *n == DVec3::Z {
            ff_perpendicular(p.y, (-p.x, 4.0 - p.x), (0.0, 4.0))
        } else {
            ff_parallel(3.0, (-p.x, 4.0 - p.x), (-p.z, 4.0 - p.z))
        };
        let got = mean / (rho * e_hz);
        let label = LABELS[k + 1];
        eprintln!(
            "5.6 {label}: E/(ρ E_hz) {:.4} vs {f:.4} ({:+.3} %, se {:.3} %)",
            got,
            100.0 * (got / f - 1.0),
            100.0 * se / mean
        );
        // 8 replicates of 2¹⁴ stratified cosine rays, a third or more of which reach S2:
        // the measured spread must leave the 1 % bar three standard errors at least.
        assert!(se / mean < 0.01 / 3.0, "{label}: standard error {se}");
        assert!(relative_error(got, f) < 0.01, "{label}: {got} vs {f}");
    }
}

// ---------------------------------------------------------------------------------------
// 5.7 Diffuse reflections with internal obstructions
// ---------------------------------------------------------------------------------------

/// CIE 171 5.7: a 4 m × 3 m vertical surface S2 (here at z = 4, facing the measurement wall)
/// of uniform exitance, a black measurement wall S1-v (4 m × 3 m at z = 0) and floor S1-hz
/// (4 m × 2.5 m), and between them an opaque black obstruction 4 m wide, 1 m high and 0.2 m
/// thick (z from 2.5 to 2.7 m). In the report S2 is a diffuse reflector of ρ = 60 % lit by the
/// sun, i.e. a Lambertian surface of exitance M = ρ E_v, and its reference is E / (ρ E_v):
/// here S2 emits M directly and the reference is E / M = F_visible, the configuration factor
/// of the unobstructed part of S2 (Table 19 of the report is wrong: Ashdown's errata).
///
/// From a point P = (2, y, z) the obstruction hides the bottom of S2, full width (its
/// silhouette projected from P is wider than S2), up to the height where the ray from P over
/// the limiting top edge (z_e ∈ {2.5, 2.7}, height 1) reaches z = 4:
/// y_top = max_e [y + (1 − y)(4 − z)/(z_e − z)], clamped to [0, 3]. So
/// F_visible = F(S2) − F(hidden part) is the factor of the rectangle x ∈ [0, 4], height in
/// [y_top, 3]: parallel for the wall points, perpendicular for the floor points (J and K see
/// none of S2). These derived values agree, to its printed digits, with the corrected table
/// that the public Iray validation of the report gives in place of Table 19.
#[test]
fn tc_5_7_diffuse_source_behind_an_internal_obstruction() {
    let exitance = 1.0;
    let black = "black";
    let mut surfaces = vec![
        json!({"name": "S2", "material": "S2",
               "polygon": rect(v(0.0, 0.0, 4.0), v(0.0, 3.0, 0.0), v(4.0, 0.0, 0.0))}),
        json!({"name": "S1-v", "material": black,
               "polygon": rect(v(0.0, 0.0, 0.0), v(4.0, 0.0, 0.0), v(0.0, 3.0, 0.0))}),
        json!({"name": "S1-hz", "material": black,
               "polygon": rect(v(0.0, 0.0, 0.0), v(0.0, 0.0, 2.5), v(4.0, 0.0, 0.0))}),
    ];
    // The obstruction: a closed box, outward faces.
    let (o, x, y, z) = (
        v(0.0, 0.0, 2.5),
        v(4.0, 0.0, 0.0),
        v(0.0, 1.0, 0.0),
        v(0.0, 0.0, 0.2),
    );
    for (k, polygon) in [
        rect(o, y, x),
        rect(o + z, x, y),
        rect(o + y, z, x),
        rect(o, x, z),
        rect(o, z, y),
        rect(o + x, y, z),
    ]
    .into_iter()
    .enumerate()
    {
        surfaces.push(json!({"name": format!("box{k}"), "material": black, "polygon": polygon}));
    }
    let (scene, solved) = solve(
        &json!({
            "materials": {"black": {"reflectance": 0.0},
                          "S2": {"reflectance": 0.0, "emission": exitance}},
            "surfaces": surfaces
        }),
        400,
    );
    let points: Vec<(DVec3, DVec3)> = wall_points()
        .into_iter()
        .chain(floor_points().into_iter().take(5))
        .collect();
    let strata = 1u32 << 16;
    let e = irradiance(&scene, &solved, &points, strata, 0);
    for (k, ((p, n), e)) in points.iter().zip(&e).enumerate() {
        let y_top = [2.5, 2.7]
            .iter()
            .map(|ze| p.y + (1.0 - p.y) * (4.0 - p.z) / (ze - p.z))
            .fold(f64::MIN, f64::max)
            .clamp(0.0, 3.0);
        let f = if *n == DVec3::Z {
            ff_parallel(4.0 - p.z, (-p.x, 4.0 - p.x), (y_top - p.y, 3.0 - p.y))
        } else {
            ff_perpendicular(4.0 - p.z, (-p.x, 4.0 - p.x), (y_top, 3.0))
        };
        let got = e[0] / exitance;
        eprintln!(
            "5.7 {}: E/M {:.5} vs {:.5} (y_top {y_top:.3})",
            LABELS[k], got, f
        );
        // The engine estimates the visible fraction of S2 with one shadow ray per stratum
        // (N = 2¹⁶ strata). Only strata cut by the shadow's edge vary, about 2√N of them, so
        // the error falls as N^(−3/4) (plus the ratio estimate's O(1/N) bias). Measured at
        // point I, where a third of S2 is seen (the worst case): −0.6 %, −0.4 % and +0.07 % of
        // F_visible at 2¹², 2¹⁴ and 2¹⁶ strata; 1 % is then a wide margin. Where S2 is wholly
        // hidden (J, K) every ray is blocked and the value is 0, up to rays grazing the
        // obstruction's top edge, which J's view of S2's top edge does exactly.
        if f == 0.0 {
            assert!(got.abs() < 1e-4, "{}: {got} where S2 is hidden", LABELS[k]);
        } else {
            assert!(relative_error(got, f) < 0.01, "{}: {got} vs {f}", LABELS[k]);
        }
    }
}

// ---------------------------------------------------------------------------------------
// 5.8 Internal reflected component
// ---------------------------------------------------------------------------------------

/// CIE 171 5.8: an isotropic source of 10 000 lm at the centre of a closed 4 m cube of uniform
/// reflectance ρ. All flux is finally absorbed, Σ A (1 − ρ) E = Φ, and by the cube's symmetry
/// every face has the same mean, so each face's mean illuminance is Φ / (S_T (1 − ρ)) with
/// S_T = 96 m², of which Φ / S_T is direct and ρ Φ / (S_T (1 − ρ)) interreflected (the
/// report's E_indirect).
#[test]
fn tc_5_8_internal_reflected_component_in_a_cube() {
    let flux = 10_000.0;
    let area = 96.0;
    for rho in [0.2, 0.5, 0.8, 0.9, 0.95] {
        let (scene, solved) = solve(
            &json!({
                "materials": {"wall": {"reflectance": rho}},
                "surfaces": room((4.0, 4.0, 4.0), "wall", &[], &[]),
                "lights": [{"type": "point", "position": [2.0, 2.0, 2.0], "lumens": flux}]
            }),
            600,
        );
        let expected = flux / (area * (1.0 - rho));
        for face in ["floor", "ceiling", "south", "north", "west", "east"] {
            let (b, _) = surface_mean(&scene, &solved, face);
            let e = photometric(b) / rho;
            let indirect = e - flux / area;
            eprintln!(
                "5.8 ρ {rho} {face}: E {e:.3} lx (indirect {indirect:.3}) vs {expected:.3} lx"
            );
            // The direct part is exact per element; the interreflected part rests on the
            // form factors' row sums (closure) and the solver's 1e-4 residual, amplified by
            // 1/(1 − ρ) ≤ 20: 1 % is the bar (measured: 1.3e-4 at worst, ρ = 0.95).
            assert!(
                relative_error(e, expected) < 0.01,
                "ρ {rho}, {face}: {e} lx vs {expected} lx"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// 5.9 Sky component for a roof unglazed opening
// ---------------------------------------------------------------------------------------

/// CIE 171 5.9: a black 4 m × 4 m × 3 m room with an unglazed opening in the middle of its
/// roof, 1 m × 1 m or 4 m × 4 m (the whole roof), under two of the report's skies: the CIE
/// standard overcast sky (Moon–Spencer, [`overcast`], the report's "type 16") and the CIE
/// standard clear sky (ISO 15469 type 12, [`clear`]) with the sun at 60° elevation. The sky
/// component at A–F (wall) and G–N (floor) is SC = E / E_hz (the sun's own light excluded),
/// E = ∫ L cos θ dω over the opening by quadrature here, E_hz = 7π L_z / 9 for the overcast
/// sky and by quadrature over the hemisphere for the clear one. The sun's azimuth could not be
/// confirmed from the report's text: it is taken in the vertical plane of the measurement
/// line, facing the A–F wall (the side the floor values of the report's type-12 tables fall
/// away from, which this placement reproduces). The engine gathers the sky with stratified
/// cosine rays.
///
/// The derived overcast floor values agree with the report's type-16 tables to their printed
/// digits; the wall point A under the 4 m × 4 m opening comes out about 5 % below the printed
/// value, where the public Iray and Cycles validations of the report also fall short by
/// about as much (for other sky types).
#[test]
fn tc_5_9_sky_component_through_a_roof_opening() {
    let zenith = 1.0;
    let el = 60.0f64.to_radians();
    let sun = v(0.0, el.sin(), el.cos());
    let clear_horizontal = horizontal_illuminance(&|d| clear(d, sun), sun, 64);
    let coarse = horizontal_illuminance(&|d| clear(d, sun), sun, 32);
    assert!(
        relative_error(coarse, clear_horizontal) < 1e-6,
        "{coarse} vs {clear_horizontal}"
    );
    let overcast_sky = |d: DVec3| overcast(d);
    let clear_sky = |d: DVec3| clear(d, sun);
    let skies: [(&str, &Sky<'_>, f64); 2] = [
        ("cie-overcast", &overcast_sky, OVERCAST_HORIZONTAL),
        ("cie-clear", &clear_sky, clear_horizontal),
    ];
    let points: Vec<(DVec3, DVec3)> = wall_points().into_iter().chain(floor_points()).collect();
    let mut failures = Vec::new();
    for (model, sky, horizontal) in skies {
        for side in [1.0, 4.0] {
            let lo = 2.0 - side / 2.0;
            let opening = (v(lo, 3.0, lo), v(side, 0.0, 0.0), v(0.0, 0.0, side));
            let (skip, holes): (Vec<&str>, Holes<'_>) = if side == 4.0 {
                (vec!["ceiling"], vec![])
            } else {
                (
                    vec![],
                    vec![("ceiling", rect(opening.0, opening.1, opening.2))],
                )
            };
            let (scene, solved) = solve(
                &json!({
                    "materials": {"black": {"reflectance": 0.0}},
                    "surfaces": room((4.0, 3.0, 4.0), "black", &skip, &holes),
                    "lights": [{"type": "sky", "model": model, "radiance": zenith,
                                "sun_direction": sun.to_array()}]
                }),
                200,
            );
            // The whole roof open lets a third of the rays or more out: 4 replicates do.
            let copies = if side == 1.0 { 16 } else { 4 };
            let measured = replicated(&scene, &solved, &points, copies, 1 << 16);
            let mut worst = 0.0f64;
            for (k, ((p, n), (mean, se))) in points.iter().zip(&measured).enumerate() {
                let (s_breaks, t_breaks) = sun_breaks(*p, opening, sun);
                let e = through_opening(*p, *n, opening, (&s_breaks, &t_breaks), 32, &|d| {
                    zenith * sky(d)
                });
                let sc = e / (horizontal * zenith);
                let got = mean / (horizontal * zenith);
                let err = relative_error(got, sc);
                worst = worst.max(err);
                eprintln!(
                    "5.9 {model} {side}×{side} {}: SC {:.3} % vs {:.3} % ({:+.2} %, se {:.2} %)",
                    LABELS[k],
                    100.0 * got,
                    100.0 * sc,
                    100.0 * (got / sc - 1.0),
                    100.0 * se / mean
                );
                // 16 (or 4) replicates of 2¹⁶ stratified cosine rays: stratified sampling of a
                // compact bright region holding a share p of the cosine-weighted hemisphere
                // errs by about (pN)^(−3/4) per replicate (only the strata on its edge vary):
                // for the smallest, p ≈ 0.005 (A under the 1 m opening), 1.3 % per replicate
                // and 0.3 % for the mean of 16 (measured: 0.21 %). The replicates measure it:
                // the bar of 1 % must be at least three of their standard errors.
                if se / mean >= 0.01 / 3.0 || err >= 0.01 {
                    failures.push(format!(
                        "{model} {side}×{side} {}: SC {got} vs {sc}, standard error {se}",
                        LABELS[k]
                    ));
                }
            }
            eprintln!("5.9 {model} {side}×{side} worst {worst:.4}");
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

// ---------------------------------------------------------------------------------------
// 5.11 Sky component and external reflected component for a facade unglazed opening
// ---------------------------------------------------------------------------------------

/// CIE 171 5.11: the same black room with an unglazed opening in its south wall (z = 0):
/// 2 m × 1 m with a 1 m sill, or the whole 4 m × 3 m wall; outside, the overcast sky and a
/// ground of reflectance 30 %, an unobstructed plane of uniform luminance ρ E_hz / π (the
/// report's assumption, and the engine's "ground_reflectance"). Points G–N on the floor see
/// only sky (SC), G'–N' on the ceiling only ground (ERC), A–F up the opposite (north) wall
/// both. Reference: ∫ L cos θ dω over the opening, L the sky above the horizon and the
/// ground below, by quadrature split at the horizon. Daylight factor = E / E_hz.
#[test]
fn tc_5_11_sky_and_ground_through_a_facade_opening() {
    let zenith = 1.0;
    let ground = 0.3 * OVERCAST_HORIZONTAL * zenith / PI;
    let radiance = move |d: DVec3| {
        if d.y > 0.0 {
            zenith * overcast(d)
        } else {
            ground
        }
    };
    // Measured from the opening wall: the points' distances are 0.25 … 3.75 m from the
    // opposite wall in the report, the same set.
    let north: Vec<(DVec3, DVec3)> = (0..6)
        .map(|k| (v(2.0, 2.75 - 0.5 * k as f64, 4.0), -DVec3::Z))
        .collect();
    let ceiling: Vec<(DVec3, DVec3)> = (0..8)
        .map(|k| (v(2.0, 3.0, 0.25 + 0.5 * k as f64), -DVec3::Y))
        .collect();
    let points: Vec<(DVec3, DVec3)> = north
        .into_iter()
        .chain(floor_points())
        .chain(ceiling)
        .collect();
    let label = |k: usize| {
        if k < 14 {
            LABELS[k].to_string()
        } else {
            format!("{}'", LABELS[k - 8])
        }
    };
    let mut failures = Vec::new();
    for (w, h, sill) in [(2.0, 1.0, 1.0), (4.0, 3.0, 0.0)] {
        let x0 = 2.0 - w / 2.0;
        // Seen from inside, the opening: origin, u along x, w up (normal −z, outwards).
        let opening = (v(x0, sill, 0.0), v(w, 0.0, 0.0), v(0.0, h, 0.0));
        let (skip, holes): (Vec<&str>, Holes<'_>) = if w == 4.0 {
            (vec!["south"], vec![])
        } else {
            (
                vec![],
                vec![("south", rect(opening.0, opening.1, opening.2))],
            )
        };
        let (scene, solved) = solve(
            &json!({
                "materials": {"black": {"reflectance": 0.0}},
                "surfaces": room((4.0, 3.0, 4.0), "black", &skip, &holes),
                "lights": [{"type": "sky", "model": "cie-overcast", "radiance": zenith,
                            "ground_reflectance": 0.3}]
            }),
            200,
        );
        // The small window lets few rays out (p ≈ 0.01 at N'): 16 replicates; the open wall
        // lets many: 4.
        let copies = if w == 2.0 { 16 } else { 4 };
        let measured = replicated(&scene, &solved, &points, copies, 1 << 16);
        for (k, ((p, n), (mean, se))) in points.iter().zip(&measured).enumerate() {
            let t_breaks = horizon_breaks(*p, sill, h);
            let e = through_opening(*p, *n, opening, (&[0.0, 1.0], &t_breaks), 32, &radiance);
            let df = e / (OVERCAST_HORIZONTAL * zenith);
            let got = mean / (OVERCAST_HORIZONTAL * zenith);
            eprintln!(
                "5.11 {w}×{h} {}: DF {:.3} % vs {:.3} % ({:+.2} %, se {:.2} %)",
                label(k),
                100.0 * got,
                100.0 * df,
                100.0 * (got / df - 1.0),
                100.0 * se / mean
            );
            // As in 5.9 (the spread measured at 0.16 % at most): the bar of 1 % must be three
            // measured standard errors at least. (Point N reads −0.4 % here, 2.6 standard
            // errors of 16 replicates; with another seed and 32 replicates, −0.07 ± 0.10 %.)
            if se / mean >= 0.01 / 3.0 || relative_error(got, df) >= 0.01 {
                failures.push(format!(
                    "{w}×{h} {}: DF {got} vs {df}, standard error {se}",
                    label(k)
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
