//! Image quality against Mitsuba 3's path-traced reference of the Cornell box
//! (`tests/data/reference/`, copied from the project's shared reference data with its settings
//! file; see the README there), contact lines, and the solve against an independent path
//! tracer (`PathTracer`: scene geometry, materials and ray casting only, nothing of the
//! solution).
//!
//! Timed targets are not asserted here (the machine is shared); BENCHMARKS.md has them.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

use glam::DVec3;
use radiosity::compare::compare;
use radiosity::prelude::*;
use radiosity::render::RayGenerator;
use radiosity::rng::{Pcg32, stratified_2d};
use std::sync::OnceLock;

const REFERENCE: &str = "tests/data/reference/cornell_mitsuba_256.exr";
const SIZE: usize = 256;

fn reference() -> &'static Image {
    static IMAGE: OnceLock<Image> = OnceLock::new();
    IMAGE.get_or_init(|| {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(REFERENCE);
        read_image(&path).unwrap()
    })
}

fn cornell() -> &'static Scene {
    static SCENE: OnceLock<Scene> = OnceLock::new();
    SCENE.get_or_init(radiosity::scene::builtin::cornell_box)
}

/// The Cornell box solved and rendered with a preset at the reference's size and camera.
fn render(quality: Quality) -> (Solved, Image) {
    let scene = cornell();
    let solved = solve_scene(scene, &quality.pipeline_options(), Monitor::none()).unwrap();
    let camera = scene.camera(Some("default")).unwrap();
    let image = solved
        .render_scene(
            scene,
            &camera,
            &quality.render_options(SIZE, SIZE),
            Monitor::none(),
        )
        .unwrap();
    (solved, image)
}

fn default_render() -> &'static (Solved, Image) {
    static RENDER: OnceLock<(Solved, Image)> = OnceLock::new();
    RENDER.get_or_init(|| render(Quality::Default))
}

fn high_render() -> &'static (Solved, Image) {
    static RENDER: OnceLock<(Solved, Image)> = OnceLock::new();
    RENDER.get_or_init(|| render(Quality::High))
}

#[test]
fn default_preset_is_within_one_percent_of_the_path_traced_reference() {
    let (_, image) = default_render();
    let c = compare(image, reference(), 4, 5).unwrap();
    // The bound. Measured 0.80 % (BENCHMARKS.md); the reference's own noise is about
    // 1 % per pixel but averages out in the mean.
    assert!(
        c.relative_mae_overall <= 0.010,
        "relative MAE {:.3} %",
        100.0 * c.relative_mae_overall
    );
}

#[test]
fn draft_preset_is_within_its_stated_bound() {
    let (_, image) = render(Quality::Draft);
    let c = compare(&image, reference(), 4, 5).unwrap();
    // Quality::Draft documents 5 %: no gather, so the light leaks and blotches of the coarse
    // mesh and the coverage noise at the light's edge all show. Measured 4.2 %.
    assert!(
        c.relative_mae_overall <= 0.05,
        "relative MAE {:.3} %",
        100.0 * c.relative_mae_overall
    );
}

#[test]
fn the_render_does_not_depend_on_the_thread_count() {
    let scene = cornell();
    let mut options = Quality::Default.pipeline_options();
    options.mesh.target_elements = 200;
    let solved = solve_scene(scene, &options, Monitor::none()).unwrap();
    let camera = scene.camera(None).unwrap();
    let mut render_options = Quality::Default.render_options(32, 32);
    render_options.final_gather = Some(FinalGather {
        shadow_rays: 2,
        indirect_rays: 0,
        contact_rays: 2,
    });
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                solved
                    .render_scene(scene, &camera, &render_options, Monitor::none())
                    .unwrap()
            })
    };
    assert_eq!(on(1).pixels, on(3).pixels);
}

/// Mean luminance of the 4×4 tile at (tx, ty).
fn tile_luminance(image: &Image, tx: usize, ty: usize) -> f64 {
    let mut sum = 0.0;
    for y in 4 * ty..4 * ty + 4 {
        for x in 4 * tx..4 * tx + 4 {
            let p = image.pixels[y * image.width + x];
            sum += 0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2]);
        }
    }
    sum / 16.0
}

/// Pixel position of a point seen by `camera` (the inverse of `RayGenerator::direction`).
fn project(camera: &Camera, p: DVec3) -> Option<(f64, f64)> {
    let forward = (camera.target - camera.eye).normalize();
    let right = forward.cross(camera.up).normalize();
    let up = right.cross(forward);
    let half_height = (camera.fov_y_degrees.to_radians() * 0.5).tan();
    let d = p - camera.eye;
    let z = d.dot(forward);
    if z <= 0.0 {
        return None;
    }
    let sx = d.dot(right) / z / half_height;
    let sy = d.dot(up) / z / half_height;
    let x = (sx + 1.0) * 0.5 * SIZE as f64;
    let y = (1.0 - sy) * 0.5 * SIZE as f64;
    ((0.0..SIZE as f64).contains(&x) && (0.0..SIZE as f64).contains(&y)).then_some((x, y))
}

#[test]
fn no_light_leaks_along_the_block_bases() {
    // Uniform elements, with the contact field carrying the light that bounces across the
    // contacts: measured worst tile 6.8 % (one bounce gathered, without the field: 28.8 %).
    // The darkest tiles here are lit only indirectly and the gather's noise there is about
    // 4 % per tile: other render seeds give 5.3-10.0 % (BENCHMARKS.md).
    no_leaks(default_render());
}

#[test]
fn no_light_leaks_along_the_block_bases_at_the_high_preset() {
    // Adaptive subdivision at the contact lines and where the solution changes fast: every
    // tile within the 10 % (measured: none above it; uniform elements, 29 %).
    no_leaks(high_render());
}

fn no_leaks((solved, image): &(Solved, Image)) {
    let scene = cornell();
    let camera = scene.camera(Some("default")).unwrap();
    let generator = RayGenerator::new(&camera, SIZE, SIZE);
    // The 4×4 tiles that the bottom edges of the blocks' faces cross, where those edges are
    // in view: the "every 4×4-pixel area along the bottom edges of both blocks".
    let mut tiles = std::collections::BTreeSet::new();
    for surface in &scene.surfaces {
        if !(surface.name.starts_with("short_side") || surface.name.starts_with("tall_side")) {
            continue;
        }
        let points = &surface.polygon.points;
        let normal = surface.polygon.normal;
        for k in 0..points.len() {
            let (a, b) = (points[k], points[(k + 1) % points.len()]);
            if a.y.abs() > 1e-9 || b.y.abs() > 1e-9 {
                continue; // not a bottom edge
            }
            for step in 0..=200 {
                let p = a + (b - a) * (step as f64 / 200.0);
                // In view if the eye sees the floor just in front of the face there.
                let probe = p + normal * 1e-3;
                let Some((x, y)) = project(&camera, probe) else {
                    continue;
                };
                let d = generator.direction(x, y);
                let seen = solved
                    .prepared
                    .rays
                    .closest_hit(camera.eye, d)
                    .is_some_and(|hit| hit.t >= (probe - camera.eye).length() - 2e-3);
                if seen {
                    tiles.insert((x as usize / 4, y as usize / 4));
                }
            }
        }
    }
    assert!(
        tiles.len() > 40,
        "only {} tiles along the bases",
        tiles.len()
    );
    let mut worst = (0.0, (0, 0));
    for &(tx, ty) in &tiles {
        let a = tile_luminance(image, tx, ty);
        let b = tile_luminance(reference(), tx, ty);
        let error = (a - b).abs() / b;
        if error > 0.10 {
            eprintln!(
                "tile ({}, {}): A {a:.5} B {b:.5} {:+.1} %",
                tx * 4,
                ty * 4,
                100.0 * (a / b - 1.0)
            );
        }
        if error > worst.0 {
            worst = (error, (tx * 4, ty * 4));
        }
    }
    // The bound: within 10 % of the reference's luminance in every such tile.
    assert!(
        worst.0 <= 0.10,
        "tile at pixel {:?} is {:.1} % off the reference",
        worst.1,
        100.0 * worst.0
    );
}

/// A 1 m cube without a bottom face standing on a 4 m floor, lit by a panel above it.
const BOX_ON_FLOOR: &str = include_str!("data/box_on_floor.json");

#[test]
fn no_light_reaches_the_floor_beneath_a_box() {
    let scene = radiosity::io::scene_file::parse_scene(BOX_ON_FLOOR, "box", "box.json").unwrap();
    // Coarse on purpose: 0.3 m elements would straddle the box's edges without contact lines.
    let options = PipelineOptions {
        mesh: MeshOptions {
            target_elements: 150,
            ..Default::default()
        },
        ..Default::default()
    };
    let solved = solve_scene(&scene, &options, Monitor::none()).unwrap();
    let mesh = &solved.prepared.mesh;
    let inside = |p: DVec3| (-0.3..=0.7).contains(&p.x) && (-0.4..=0.6).contains(&p.z);
    let strictly_inside =
        |p: DVec3| p.x > -0.3 + 1e-9 && p.x < 0.7 - 1e-9 && p.z > -0.4 + 1e-9 && p.z < 0.6 - 1e-9;
    let mut beneath = 0;
    let mut lit = 0.0_f64;
    for &id in &mesh.surface_elements[0] {
        let corners: Vec<DVec3> = mesh
            .element(id)
            .corners()
            .iter()
            .map(|v| mesh.vertices[v.0 as usize])
            .collect();
        // No element straddles the footprint: all corners inside it, or none strictly inside.
        let all_in = corners.iter().all(|&p| inside(p));
        let any_strictly_in = corners.iter().any(|&p| strictly_inside(p));
        assert!(
            all_in || !any_strictly_in,
            "element {id:?} straddles the contact"
        );
        let b = solved.solution.radiosity[id.0 as usize];
        if all_in {
            beneath += 1;
            assert_eq!(b, [0.0; 3], "light reached element {id:?} beneath the box");
        } else {
            lit = lit.max(b[0]);
        }
    }
    assert!(beneath > 0, "the footprint has no elements");
    // The floor around the box is lit (the check above is not vacuous).
    assert!(lit > 0.3, "floor around the box at most {lit} W/m²");
}

/// An emitting side of a surface as the path tracer samples it: the scene polygon's triangles,
/// counter-clockwise about the emitting side's normal.
struct Light {
    surface: usize,
    triangles: Vec<[DVec3; 3]>,
    /// Running sum of the triangles' areas, for picking one by area.
    cumulative_area: Vec<f64>,
    /// The emitting side's unit normal (lights are planar), a bounding sphere of the polygon.
    normal: DVec3,
    centre: DVec3,
    radius: f64,
    emission: [f64; 3],
}

impl Light {
    fn area(&self) -> f64 {
        self.cumulative_area.last().copied().unwrap_or(0.0)
    }

    /// An area-uniform point of the light.
    fn point(&self, u1: f64, u2: f64) -> DVec3 {
        let target = u1 * self.area();
        let k = self
            .cumulative_area
            .partition_point(|&a| a < target)
            .min(self.triangles.len() - 1);
        let start = if k == 0 {
            0.0
        } else {
            self.cumulative_area[k - 1]
        };
        let area = self.cumulative_area[k] - start;
        let u = ((target - start) / area).clamp(0.0, 1.0);
        let [a, b, c] = self.triangles[k];
        radiosity::mesh::sample::triangle_point(a, b, c, u, u2)
    }

    /// A point of the light drawn with density proportional to the form-factor kernel
    /// k(q) = cos θ cos θ′/(π r²) seen from `p` (unit normal `n`), by rejection from
    /// area-uniform points under a bound of k; `None` when k is zero over the whole light.
    fn point_by_kernel(&self, rng: &mut Pcg32, p: DVec3, n: DVec3) -> Option<DVec3> {
        // Height above the light's plane (cos θ′ = h/r), a lower bound of r, and the largest
        // n·(q − p) over the light (linear in q, so at a vertex).
        let h = self.normal.dot(p - self.centre);
        let r_min = h.max(p.distance(self.centre) - self.radius);
        let reach = self
            .triangles
            .iter()
            .flatten()
            .map(|&v| n.dot(v - p))
            .fold(0.0, f64::max);
        // (A point in the light's plane, up to rounding, is not lit by it.)
        if h <= 1e-9 * self.radius || reach <= 0.0 {
            return None;
        }
        let bound = (h / r_min.powi(3)).min(reach * h / r_min.powi(4));
        for _ in 0..10_000_000 {
            let q = self.point(rng.next_f64(), rng.next_f64());
            let d = q - p;
            let r2 = d.length_squared();
            let k = n.dot(d).max(0.0) * (-self.normal.dot(d)).max(0.0) / (r2 * r2);
            debug_assert!(k <= bound * (1.0 + 1e-9));
            if rng.next_f64() * bound < k {
                return Some(q);
            }
        }
        panic!("no point of the light accepted from {p}");
    }
}

/// A path tracer of the solved scene's geometry that uses nothing of the solution (no element
/// radiosity, no form factors): only the scene's polygons and materials, the mesh's triangles
/// as the surfaces rays hit (the geometry the solve meshed), and ray casting.
///
/// Radiosity at a point is B = E + ρ·H with H = direct + indirect irradiance:
/// - direct: per light (not the point's own surface: a planar surface cannot light itself),
///   E times the unoccluded analytic point-to-polygon form factor F times the fraction of
///   shadow rays that reach points q of the light drawn with density k(q)/F, k the form-factor
///   kernel cos θ cos θ′/(π r²). The visible form factor is ∫ k·V dA = F·E[V], so this is
///   unbiased, and exact wherever the light is wholly visible or wholly hidden;
/// - indirect: cosine-weighted rays, whose estimate of H is the reflected radiosity
///   ρ(q)·(direct(q) + indirect(q)) of the point hit, recursively along a path with Russian
///   roulette after `ROULETTE_AFTER` bounces (unbiased). Emission at the hits is not counted
///   (the direct term has it), hits on the ray's own surface are passed through, and the
///   back of a one-sided surface is black, as in the solve.
struct PathTracer<'a> {
    mesh: &'a Mesh,
    rays: &'a radiosity::accel::RayCaster,
    occluders: &'a radiosity::accel::Occluders,
    lights: Vec<Light>,
    /// ρ and E per surface (the material's; the Cornell box has no textures).
    reflectance: Vec<[f64; 3]>,
    emission: Vec<[f64; 3]>,
    /// Offset of ray origins from the surface (m), as the renderer's gather uses.
    epsilon: f64,
}

/// Bounces after which a path may end by Russian roulette.
const ROULETTE_AFTER: usize = 3;

/// Independent batches per surface (for the standard error), stratified cosine-weighted rays
/// and shadow rays per light at each point.
const BATCHES: usize = 32;
const HEMISPHERE_RAYS: usize = 4;
const LIGHT_SAMPLES: usize = 4;

/// Points per batch of the pilot run that sizes each surface's sample, and the relative
/// standard error that the sample is sized for (the tests require at most 0.25 %, given the
/// noise of the size itself).
const PILOT_POINTS: usize = 128;
const TARGET_ERROR: f64 = 0.0015;
/// Bounds of the points per batch, for surfaces so smooth or so noisy that the pilot asks for
/// less or more.
const MIN_POINTS: usize = 128;
const MAX_POINTS: usize = 262_144;

/// One surface's area-averaged radiosity (sum of channels) by the path tracer and its
/// standard error.
struct Estimate {
    mean: f64,
    standard_error: f64,
}

impl<'a> PathTracer<'a> {
    fn new(scene: &Scene, solved: &'a Solved) -> PathTracer<'a> {
        let mut lights = Vec::new();
        for (s, surface) in scene.surfaces.iter().enumerate() {
            let material = scene.material_of(radiosity::scene::SurfaceId(s as u32));
            if !material.is_emitter() {
                continue;
            }
            let poly = &surface.polygon;
            let front: Vec<[DVec3; 3]> = poly
                .triangles
                .iter()
                .map(|t| t.map(|k| poly.points[k as usize]))
                .collect();
            let mut sides = vec![front.clone()];
            if surface.two_sided {
                sides.push(front.iter().map(|&[a, b, c]| [a, c, b]).collect());
            }
            assert!(poly.max_plane_deviation <= 1e-9 * solved.prepared.mesh.scale);
            for triangles in sides {
                let mut sum = 0.0;
                let mut cumulative_area = Vec::new();
                for &[a, b, c] in &triangles {
                    sum += 0.5 * (b - a).cross(c - a).length();
                    cumulative_area.push(sum);
                }
                let [a, b, c] = triangles[0];
                let normal = (b - a).cross(c - a).normalize();
                let centre = poly.points.iter().sum::<DVec3>() / poly.points.len() as f64;
                let radius = poly
                    .points
                    .iter()
                    .map(|q| q.distance(centre))
                    .fold(0.0, f64::max);
                lights.push(Light {
                    surface: s,
                    triangles,
                    cumulative_area,
                    normal,
                    centre,
                    radius,
                    emission: material.emission,
                });
            }
        }
        let materials = (0..scene.surfaces.len())
            .map(|s| scene.material_of(radiosity::scene::SurfaceId(s as u32)))
            .collect::<Vec<_>>();
        assert!(scene.surfaces.iter().all(|s| s.texture.is_none()));
        let mesh = &solved.prepared.mesh;
        PathTracer {
            mesh,
            rays: &solved.prepared.rays,
            occluders: &solved.prepared.occluders,
            lights,
            reflectance: materials.iter().map(|m| m.reflectance).collect(),
            emission: materials.iter().map(|m| m.emission).collect(),
            epsilon: radiosity::accel::SEGMENT_EPSILON * mesh.scale,
        }
    }

    /// Direct irradiance (W/m²) at `p`, unit normal `n`, on surface `own`, from every other
    /// light: its unoccluded form factor times the visibility of `samples` points of it drawn
    /// in proportion to the form-factor kernel (one shadow ray each).
    fn direct(&self, rng: &mut Pcg32, p: DVec3, n: DVec3, own: usize, samples: usize) -> [f64; 3] {
        let mut h = [0.0; 3];
        for light in &self.lights {
            if light.surface == own {
                continue;
            }
            let form_factor: f64 = light
                .triangles
                .iter()
                .map(|t| radiosity::formfactor::analytic::point_to_polygon(p, n, t))
                .sum();
            if form_factor <= 0.0 {
                continue;
            }
            let mut seen = 0;
            for _ in 0..samples {
                let Some(q) = light.point_by_kernel(rng, p, n) else {
                    // p in the light's plane (a ceiling point, rounded to f32 in the mesh):
                    // the form factor is rounding noise.
                    assert!(
                        form_factor < 1e-6,
                        "no kernel at {p} {n}: F = {form_factor}"
                    );
                    break;
                };
                if self.occluders.segment_clear(p, q) {
                    seen += 1;
                }
            }
            let visible = form_factor * seen as f64 / samples as f64;
            for c in 0..3 {
                h[c] += light.emission[c] * visible;
            }
        }
        h
    }

    /// The surface point seen from `p` (normal `n`, surface `own`) along unit `d`: position,
    /// normal of the side seen, surface. `None` when the ray leaves the scene or meets the
    /// back of a one-sided surface (black).
    fn trace(&self, p: DVec3, n: DVec3, own: usize, d: DVec3) -> Option<(DVec3, DVec3, usize)> {
        let mut start = p + n * self.epsilon;
        for _ in 0..8 {
            let hit = self.rays.closest_hit(start, d)?;
            let tri = &self.mesh.triangles[hit.triangle as usize];
            let position = start + d * hit.t;
            let surface = self.mesh.element(tri.front).surface.0 as usize;
            if surface == own {
                // The ray's own surface, hit only through the f32 geometry: pass through.
                start = position + d * self.epsilon;
                continue;
            }
            let [a, b, c] = tri.vertices.map(|v| self.mesh.vertices[v.0 as usize]);
            let geometric = (b - a).cross(c - a);
            let front = geometric.dot(d) < 0.0;
            if !front && tri.back.is_none() {
                return None;
            }
            let normal = geometric.normalize() * if front { 1.0 } else { -1.0 };
            return Some((position, normal, surface));
        }
        None
    }

    /// Reflected radiosity ρ·H (W/m²) of the point seen from `p` along `d`, by one path.
    fn reflected_along(
        &self,
        rng: &mut Pcg32,
        p: DVec3,
        n: DVec3,
        own: usize,
        d: DVec3,
    ) -> [f64; 3] {
        let mut out = [0.0; 3];
        let mut weight = [1.0; 3];
        let Some((mut q, mut nq, mut s)) = self.trace(p, n, own, d) else {
            return out;
        };
        let mut bounce = 1;
        loop {
            let rho = self.reflectance[s];
            for c in 0..3 {
                weight[c] *= rho[c];
            }
            if weight.iter().all(|&w| w <= 0.0) {
                break;
            }
            let h = self.direct(rng, q, nq, s, 1);
            for c in 0..3 {
                out[c] += weight[c] * h[c];
            }
            if bounce >= ROULETTE_AFTER {
                let survive = rho.iter().copied().fold(0.0, f64::max).clamp(0.05, 0.95);
                if rng.next_f64() >= survive {
                    break;
                }
                for w in &mut weight {
                    *w /= survive;
                }
            }
            let d = cosine_direction(nq, rng.next_f64(), rng.next_f64());
            let Some(next) = self.trace(q, nq, s, d) else {
                break;
            };
            (q, nq, s) = next;
            bounce += 1;
        }
        out
    }

    /// Radiosity (sum of channels, W/m²) at `p` on surface `s`: E + ρ·(direct + indirect).
    fn radiosity_at(
        &self,
        rng: &mut Pcg32,
        p: DVec3,
        n: DVec3,
        s: usize,
        strata: &mut Vec<(f64, f64)>,
    ) -> f64 {
        let rho = self.reflectance[s];
        let mut b = self.emission[s].iter().sum::<f64>();
        if rho.iter().all(|&r| r <= 0.0) {
            return b;
        }
        let mut h = self.direct(rng, p, n, s, LIGHT_SAMPLES);
        stratified_2d(rng, HEMISPHERE_RAYS, strata);
        let hemisphere = std::mem::take(strata);
        for &(u1, u2) in &hemisphere {
            let d = cosine_direction(n, u1, u2);
            let r = self.reflected_along(rng, p, n, s, d);
            for c in 0..3 {
                h[c] += r[c] / HEMISPHERE_RAYS as f64;
            }
        }
        *strata = hemisphere;
        for c in 0..3 {
            b += rho[c] * h[c];
        }
        b
    }

    /// One batch's estimate of surface `s`'s area-averaged radiosity from `points` points:
    /// area-uniform over its elements (every side the solve has for the surface), stratified
    /// along their running area in mesh order (neighbours in space, mostly) so that each point
    /// has a slice of 1/`points` of the surface.
    fn batch(&self, s: usize, batch: usize, points: usize) -> f64 {
        let mut rng = Pcg32::new(0x7061_7468, (s * 2 * BATCHES + batch) as u64);
        let ids = &self.mesh.surface_elements[s];
        let mut cumulative = Vec::with_capacity(ids.len());
        let mut total = 0.0;
        for &id in ids {
            total += self.mesh.element(id).area;
            cumulative.push(total);
        }
        let mut strata = Vec::new();
        let mut sum = 0.0;
        for k in 0..points {
            let target = (k as f64 + rng.next_f64()) / points as f64 * total;
            let e = cumulative
                .partition_point(|&a| a < target)
                .min(ids.len() - 1);
            let start = if e == 0 { 0.0 } else { cumulative[e - 1] };
            let u = ((target - start) / (cumulative[e] - start)).clamp(0.0, 1.0);
            let id = ids[e];
            let (p, mut n) =
                radiosity::mesh::sample::uniform_point(self.mesh, id, u, rng.next_f64());
            if n.dot(self.mesh.element(id).normal) < 0.0 {
                n = -n;
            }
            sum += self.radiosity_at(&mut rng, p, n, s, &mut strata);
        }
        sum / points as f64
    }

    /// `BATCHES` batch means of each surface from `points[s]` points per batch, in parallel
    /// over (surface, batch) with a stream each, so the result does not depend on the thread
    /// count.
    fn run(&self, points: &[usize], stream: usize) -> Vec<Estimate> {
        use rayon::prelude::*;
        let batches: Vec<f64> = (0..points.len() * BATCHES)
            .into_par_iter()
            .map(|k| {
                let (s, b) = (k / BATCHES, k % BATCHES);
                self.batch(s, stream * BATCHES + b, points[s])
            })
            .collect();
        batches
            .chunks(BATCHES)
            .map(|b| {
                let k = b.len() as f64;
                let mean = b.iter().sum::<f64>() / k;
                let variance = b.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k - 1.0);
                Estimate {
                    mean,
                    standard_error: (variance / k).sqrt(),
                }
            })
            .collect()
    }

    /// Every surface's estimate, with its points per batch: a pilot run measures each
    /// surface's variance, which sizes an independent final run for `TARGET_ERROR` (the
    /// pilot's samples are not reused, so the final means stay unbiased).
    fn estimates(&self) -> Vec<(Estimate, usize)> {
        let surfaces = self.mesh.surface_elements.len();
        let pilot = self.run(&vec![PILOT_POINTS; surfaces], 0);
        let points: Vec<usize> = pilot
            .iter()
            .map(|e| {
                let relative = e.standard_error / e.mean.max(1e-300);
                let wanted = PILOT_POINTS as f64 * (relative / TARGET_ERROR).powi(2);
                (wanted.ceil() as usize).clamp(MIN_POINTS, MAX_POINTS)
            })
            .collect();
        self.run(&points, 1).into_iter().zip(points).collect()
    }
}

/// A cosine-weighted direction about unit `n` from (u1, u2) ∈ [0, 1)² (Malley's method).
fn cosine_direction(n: DVec3, u1: f64, u2: f64) -> DVec3 {
    let r = u1.sqrt();
    let phi = 2.0 * std::f64::consts::PI * u2;
    let z = (1.0 - u1).max(0.0).sqrt();
    // An orthonormal basis about n (Duff et al. 2017).
    let sign = 1.0_f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let t = DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let bt = DVec3::new(b, sign + n.y * n.y * a, -n.y);
    (t * (r * phi.cos()) + bt * (r * phi.sin()) + n * z).normalize()
}

/// Per surface, the solve's area-averaged radiosity against the path tracer's.
struct Comparison {
    name: String,
    solve: f64,
    estimate: Estimate,
}

/// Per surface (summed over channels), the solve's area-averaged radiosity against an
/// independent path-traced estimate (see [`PathTracer`]).
fn solve_against_path_tracer(solved: &Solved) -> Vec<Comparison> {
    let scene = cornell();
    let mesh = &solved.prepared.mesh;
    let started = std::time::Instant::now();
    let estimates = PathTracer::new(scene, solved).estimates();
    eprintln!(
        "path tracer: {:.2} s, {BATCHES} batches, {HEMISPHERE_RAYS} paths per point",
        started.elapsed().as_secs_f64(),
    );
    let mut out = Vec::new();
    for (s, (ids, (estimate, points))) in mesh.surface_elements.iter().zip(estimates).enumerate() {
        let (mut solve_sum, mut area) = (0.0, 0.0);
        for &id in ids {
            let e = mesh.element(id);
            // Luminance-like sum of channels: one number per surface.
            solve_sum += e.area * solved.solution.radiosity[id.0 as usize].iter().sum::<f64>();
            area += e.area;
        }
        let solve = solve_sum / area;
        eprintln!(
            "{:18} solve {solve:9.4}  path traced {:9.4} ± {:.2} % ({:6} points)  {:+.2} %",
            scene.surfaces[s].name,
            estimate.mean,
            100.0 * estimate.standard_error / estimate.mean,
            BATCHES * points,
            100.0 * (solve / estimate.mean - 1.0)
        );
        out.push(Comparison {
            name: scene.surfaces[s].name.clone(),
            solve,
            estimate,
        });
    }
    out
}

/// The worst relative difference among `surfaces`, with its name, after checking that every
/// estimate's own standard error is small enough for a 1 % bound to mean something.
fn worst<'a>(surfaces: impl Iterator<Item = &'a Comparison>) -> (f64, String) {
    let mut worst = (0.0, String::new());
    for c in surfaces {
        let relative = c.estimate.standard_error / c.estimate.mean;
        assert!(
            relative <= 0.0025,
            "{}: the estimate's standard error is {:.2} %",
            c.name,
            100.0 * relative
        );
        let error = (c.solve - c.estimate.mean).abs() / c.estimate.mean.max(1e-12);
        if error > worst.0 {
            worst = (error, c.name.clone());
        }
    }
    worst
}

#[test]
fn solved_radiosity_of_the_large_surfaces_agrees_with_a_monte_carlo_gather() {
    // Walls, floor, ceiling and the block tops against the path tracer: within the 1 %
    // (measured with the tracer's standard error at 0.07 %: at most 0.65 %, the solve below
    // the estimate on most surfaces).
    let comparisons = solve_against_path_tracer(&default_render().0);
    let (error, name) = worst(comparisons.iter().filter(|c| !c.name.contains("_side_")));
    assert!(
        error <= 0.01,
        "{name} is {:.2} % off its path-traced radiosity",
        100.0 * error
    );
}

#[test]
fn solved_radiosity_of_every_surface_agrees_with_a_monte_carlo_gather() {
    // Every surface, block sides included, at the high preset: within the 1 %
    // (measured at most 0.62 %, the short block's dark front face; before visibility rays
    // were kept to the part of the light in front of the receiver, the faces whose planes
    // cut the light were 1.0-1.5 % too dark).
    let comparisons = solve_against_path_tracer(&high_render().0);
    let (error, name) = worst(comparisons.iter());
    assert!(
        error <= 0.01,
        "{name} is {:.2} % off its path-traced radiosity",
        100.0 * error
    );
}
