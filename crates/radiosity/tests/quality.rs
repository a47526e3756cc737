//! Image quality against Mitsuba 3's path-traced reference of the Cornell box
//! (`tests/data/reference/`, copied from the project's shared reference data with its settings
//! file; see the README there), contact lines, and the solve against the library's
//! independent path tracer (`radiosity::check`: scene geometry, materials and ray casting
//! only, nothing of the solution).
//!
//! Timed targets are not asserted here (the machine is shared); BENCHMARKS.md has them.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

use glam::DVec3;
use radiosity::compare::compare;
use radiosity::prelude::*;
use radiosity::render::RayGenerator;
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

/// The relative standard error the library's path tracer (`radiosity::check`) sizes each
/// surface's sample for: the tests require at most 0.25 %, given the noise of the size itself.
const TARGET_ERROR: f64 = 0.0015;

/// One surface's area-averaged radiosity (sum of channels) by the path tracer and its
/// standard error.
struct Estimate {
    mean: f64,
    standard_error: f64,
}

/// Per surface, the solve's area-averaged radiosity against the path tracer's.
struct Comparison {
    name: String,
    solve: f64,
    estimate: Estimate,
}

/// Per surface (summed over channels), the solve's area-averaged radiosity against an
/// independent path-traced estimate (`radiosity::check::estimate`: scene geometry, materials
/// and ray casting only, nothing of the solution).
fn solve_against_path_tracer(solved: &Solved) -> Vec<Comparison> {
    use radiosity::check::{BATCHES, CheckOptions, HEMISPHERE_RAYS};
    let scene = cornell();
    let mesh = &solved.prepared.mesh;
    let started = std::time::Instant::now();
    let options = CheckOptions {
        samples: None,
        target_relative_error: TARGET_ERROR,
        seed: 0,
    };
    let estimates = radiosity::check::estimate(scene, solved, &options, Monitor::none()).unwrap();
    eprintln!(
        "path tracer: {:.2} s, {BATCHES} batches, {HEMISPHERE_RAYS} paths per point",
        started.elapsed().as_secs_f64(),
    );
    let mut out = Vec::new();
    for (s, (ids, e)) in mesh.surface_elements.iter().zip(estimates).enumerate() {
        let (estimate, points) = (
            Estimate {
                mean: e.sum,
                standard_error: e.sum_standard_error,
            },
            e.points_per_batch,
        );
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
