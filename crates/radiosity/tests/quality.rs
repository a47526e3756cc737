//! Image quality against Mitsuba 3's path-traced reference of the Cornell box
//! (`tests/data/reference/`, copied from the project's shared reference data with its settings
//! file; see the README there), contact lines, and the solve against the library's
//! independent path tracer (`radiosity::check`: scene geometry, materials and ray casting
//! only, nothing of the solution).
//!
//! Timed targets are not asserted here (the machine is shared); BENCHMARKS.md has them.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

use glam::DVec3;
use radiosity::prelude::*;
use radiosity::render::RayGenerator;
use radiosity::tools::compare::compare;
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
fn default_preset_is_within_the_issues_bound_of_the_path_traced_reference() {
    let (_, image) = default_render();
    let c = compare(image, reference(), 4, 5).unwrap();
    report("default camera (Mitsuba)", &c);
    // The issue's 0.8 % (issue 12; 1 % before). Measured 0.726 % (render seed 1: 0.745 %, the
    // two renders 0.36 % apart); the reference's own noise is about 1 % per pixel but
    // averages out in the mean (it adds in quadrature to an error it does not share).
    assert!(
        c.relative_mae_overall <= 0.008,
        "relative MAE {:.3} %",
        100.0 * c.relative_mae_overall
    );
}

/// Two views of the Cornell box different in kind from the default one, for the references
/// made with the library's own path tracer (`examples/reference_view.rs`; commands, samples
/// and noise in `tests/data/reference/README.md`). Metres, as the engine's cameras are.
///
/// Low and oblique from the front corner by the red wall, 5 cm above the floor: the blocks'
/// sides facing the red wall and the front, their contact lines with the floor, grazing walls.
const LOW_CORNER: Camera = Camera {
    eye: DVec3::new(0.53, 0.05, 0.02),
    target: DVec3::new(0.19, 0.07, 0.30),
    up: DVec3::Y,
    fov_y_degrees: 60.0,
};
const LOW_CORNER_REFERENCE: &str = "tests/data/reference/cornell_low_256.exr";

/// High up near the green wall at the front, looking down across the box: the floor, both
/// blocks' tops and the shadows they cast, the green wall close by and at a grazing angle.
const HIGH_SIDE: Camera = Camera {
    eye: DVec3::new(0.05, 0.50, 0.06),
    target: DVec3::new(0.33, 0.0, 0.34),
    up: DVec3::Y,
    fov_y_degrees: 60.0,
};
const HIGH_SIDE_REFERENCE: &str = "tests/data/reference/cornell_high_256.exr";
/// The references' own noise: the relative MAE between the two independent halves each is
/// the average of, over 2 (README).
const LOW_NOISE: f64 = 0.0070;
const HIGH_NOISE: f64 = 0.0046;

fn read_reference(relative: &str) -> Image {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
    read_image(&path).unwrap()
}

/// The default preset's solve (the one the default camera's tests use) rendered from `camera`.
fn default_render_from(camera: &Camera) -> Image {
    let (solved, _) = default_render();
    solved
        .render_scene(
            cornell(),
            camera,
            &Quality::Default.render_options(SIZE, SIZE),
            Monitor::none(),
        )
        .unwrap()
}

fn report(view: &str, c: &radiosity::tools::compare::Comparison) {
    eprintln!(
        "{view}: relative MAE {:.3} % (r {:.3} g {:.3} b {:.3}), means A {:?} B {:?}",
        100.0 * c.relative_mae_overall,
        100.0 * c.relative_mae[0].unwrap_or(0.0),
        100.0 * c.relative_mae[1].unwrap_or(0.0),
        100.0 * c.relative_mae[2].unwrap_or(0.0),
        c.mean_a,
        c.mean_b
    );
    for t in &c.worst_tiles {
        eprintln!(
            "  tile ({}, {}): A {:.5} B {:.5} {:+.1} %",
            t.x,
            t.y,
            t.mean_a_luminance,
            t.mean_b_luminance,
            100.0 * t.relative_error.unwrap_or(0.0)
        );
    }
}

/// The default preset's render from `camera` against the path-traced reference `file`, whose
/// own noise (README: the relative MAE between its two independent halves over 2) is
/// `reference_noise`. Prints the figures, the worst tiles, and an estimate of the render's
/// error net of the reference's noise (independent errors add in quadrature); returns the
/// relative MAE against the reference as it is.
fn default_render_against(view: &str, camera: &Camera, file: &str, reference_noise: f64) -> f64 {
    let image = default_render_from(camera);
    let c = compare(&image, &read_reference(file), 4, 5).unwrap();
    report(view, &c);
    let mae = c.relative_mae_overall;
    eprintln!(
        "{view}: net of the reference's noise ({:.2} %), about {:.2} %",
        100.0 * reference_noise,
        100.0
            * (mae * mae - reference_noise * reference_noise)
                .max(0.0)
                .sqrt()
    );
    mae
}

#[test]
fn default_preset_from_the_low_front_corner_is_within_its_measured_bound() {
    let mae = default_render_against("low corner", &LOW_CORNER, LOW_CORNER_REFERENCE, LOW_NOISE);
    // NOT the issue's 0.8 %: measured 1.36 % (render seed 1: 1.34 %). Of it, about 0.70 % is
    // the reference's own noise (README; net of it, about 1.17 %, and 1.14 % from the MAE
    // against its halves, 1.55 % against each, whose noise is 0.99 %), and the render's own noise from
    // seed to seed, about 0.75 % per pixel (the solve's form factors and the final gather),
    // makes most of the rest: the speckle on the floor and in the contact shadows. What stays
    // is structured: over 32 × 32-pixel tiles, where both noises average out, the render is
    // 2.7-3.4 % too bright on the short block's shadowed face by the camera and ±1-2 % off
    // over the tall block and the red wall. The bound is the measured figure with 10 % of it
    // as room for rounding changes, so that a worse render fails.
    assert!(mae <= 0.015, "relative MAE {:.3} %", 100.0 * mae);
}

#[test]
fn default_preset_from_high_above_the_side_is_within_its_measured_bound() {
    let mae = default_render_against("high side", &HIGH_SIDE, HIGH_SIDE_REFERENCE, HIGH_NOISE);
    // NOT the issue's 0.8 %: measured 1.07 % (render seed 1: 1.05 %). Of it, about 0.46 % is
    // the reference's own noise (README; net of it, about 0.97 %, and 0.94 % from the MAE
    // against its halves, 1.19 % against each, whose noise is 0.65 %), and the render's own noise from
    // seed to seed is about 0.47 % per pixel (the speckle in the blocks' shadows and on the
    // near green wall). What stays is structured: over 32 × 32-pixel tiles the render is
    // 2-3.5 % too dark on the green wall by the camera, and single-pixel lines along the
    // edges of the blocks' tops differ by 20-50 %. The bound is the measured figure with
    // about 10 % of it as room for rounding changes, so that a worse render fails.
    assert!(mae <= 0.012, "relative MAE {:.3} %", 100.0 * mae);
}

/// `image` averaged over `factor` × `factor` blocks: for box-filtered pixels, exactly the
/// box-filtered image at the smaller size.
fn downsample(image: &Image, factor: usize) -> Image {
    let mut out = Image::new(image.width / factor, image.height / factor);
    let scale = 1.0 / (factor * factor) as f64;
    for y in 0..out.height {
        for x in 0..out.width {
            let mut sum = [0.0_f64; 3];
            for v in 0..factor {
                for u in 0..factor {
                    let p = image.get(factor * x + u, factor * y + v);
                    for c in 0..3 {
                        sum[c] += f64::from(p[c]);
                    }
                }
            }
            out.set(x, y, sum.map(|s| (s * scale) as f32));
        }
    }
    out
}

/// Camera rays per pixel of each half of the generator's check from the default camera.
const SAMPLES_VALIDATION: usize = 16;
/// What of the difference between the generator's image and Mitsuba's the generator's noise
/// may leave unexplained: Mitsuba's own noise (about 1 % per pixel at 256², README), i.e.
/// about 0.5 % at 128² and 0.13 % over 4 × 4 of those pixels, with room for the estimate's
/// own uncertainty (the noise it subtracts is measured to about 2 %, which moves the
/// remainder by about 0.1 % at 32²). Measured 0.39 % at 128² and 0.13 % at 32².
const UNEXPLAINED_FINE: f64 = 0.006;
const UNEXPLAINED_COARSE: f64 = 0.003;
/// The images' means, per channel: measured +0.009 %, +0.015 % and +0.022 % (r, g, b), with
/// the two halves' means 0.004 % apart; a wrong π, pixel filter or camera would move them
/// by far more than this bound, five times the largest measured.
const MEAN_BOUND: f64 = 0.001;

#[test]
fn the_reference_generator_agrees_with_mitsuba_from_the_default_camera() {
    // The generator of the new views' references (the check tracer's `render_view`) from the
    // camera Mitsuba was run for, at 128 × 128 against Mitsuba's image averaged over 2 × 2
    // pixels (exactly its box-filtered image at 128², with half its noise), as two independent
    // halves A and B: their difference is noise only, so MAE(A, B)/2 is the noise of their
    // average V (E|X − Y| = √2 E|X − μ| for independent, roughly normal noise), and what
    // of MAE(V, Mitsuba) that noise does not explain (in quadrature, as independent normal
    // errors add) is Mitsuba's own noise plus any disagreement of the two tracers.
    use radiosity::check::{ViewOptions, render_view};
    let scene = cornell();
    // Any mesh serves the tracer (it reads the triangles and the materials); a hierarchical
    // solver's preparation computes no form factors.
    let options = PipelineOptions {
        mesh: MeshOptions {
            target_elements: 500,
            ..Default::default()
        },
        solve: SolveOptions {
            solver: SolverKind::Hierarchical,
            ..Default::default()
        },
        ..Default::default()
    };
    let prepared = prepare(scene, &options, Monitor::none()).unwrap();
    let camera = scene.camera(Some("default")).unwrap();
    let half = |seed: u64| {
        let options = ViewOptions {
            width: SIZE / 2,
            height: SIZE / 2,
            samples_per_pixel: SAMPLES_VALIDATION,
            seed,
        };
        render_view(scene, &prepared, &camera, &options, Monitor::none()).unwrap()
    };
    let (a, b) = (half(1), half(2));
    let mut v = Image::new(a.width, a.height);
    for ((p, x), y) in v.pixels.iter_mut().zip(&a.pixels).zip(&b.pixels) {
        *p = [0, 1, 2].map(|c| 0.5 * (x[c] + y[c]));
    }
    let mitsuba = downsample(reference(), 2);
    // At 128² and, where both images' noise averages out over 4 × 4 pixels, at 32².
    let measure = |factor: usize| {
        let [a, b, v, m] = [&a, &b, &v, &mitsuba].map(|i| downsample(i, factor));
        let halves = compare(&a, &b, 4, 0).unwrap();
        let noise = halves.relative_mae_overall / 2.0;
        let sum = |m: [f64; 3]| m.iter().sum::<f64>();
        let spread = sum(halves.mean_a) / sum(halves.mean_b) - 1.0;
        let c = compare(&v, &m, 4, 5).unwrap();
        let total = c.relative_mae_overall;
        let unexplained = (total * total - noise * noise).max(0.0).sqrt();
        eprintln!(
            "generator vs Mitsuba at {}²: relative MAE {:.3} %, the generator's noise {:.3} %, \
             unexplained {:.3} %; the halves' means {:+.3} % apart; means {:?} against {:?}",
            v.width,
            100.0 * total,
            100.0 * noise,
            100.0 * unexplained,
            100.0 * spread,
            c.mean_a,
            c.mean_b
        );
        (c, unexplained)
    };
    let (_, unexplained_fine) = measure(1);
    let (c, unexplained) = measure(4);
    for (unexplained, bound, size) in [
        (unexplained_fine, UNEXPLAINED_FINE, "128²"),
        (unexplained, UNEXPLAINED_COARSE, "32²"),
    ] {
        assert!(
            unexplained <= bound,
            "at {size}, {:.3} % of the difference is not the generator's noise",
            100.0 * unexplained
        );
    }
    // The means agree: the pixels' noise averages out in them.
    for ch in 0..3 {
        let ratio = c.mean_a[ch] / c.mean_b[ch];
        assert!(
            (ratio - 1.0).abs() <= MEAN_BOUND,
            "channel {ch}: mean {:+.3} % off Mitsuba's",
            100.0 * (ratio - 1.0)
        );
    }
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
    // tile within the issue's 10 % (measured: none above it; uniform elements, 29 %).
    no_leaks(high_render());
}

fn no_leaks((solved, image): &(Solved, Image)) {
    let scene = cornell();
    let camera = scene.camera(Some("default")).unwrap();
    let generator = RayGenerator::new(&camera, SIZE, SIZE);
    // The 4×4 tiles that the bottom edges of the blocks' faces cross, where those edges are
    // in view: the issue's "every 4×4-pixel area along the bottom edges of both blocks".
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
                    .prepared()
                    .rays()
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
    // The issue's bound: within 10 % of the reference's luminance in every such tile.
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
    let mesh = solved.prepared().mesh();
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
        let b = solved.solution().radiosity[id.0 as usize];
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
    let mesh = solved.prepared().mesh();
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
            solve_sum += e.area
                * solved.solution().radiosity[id.0 as usize]
                    .iter()
                    .sum::<f64>();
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
    // Walls, floor, ceiling and the block tops against the path tracer: within the issue's 1 %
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
    // Every surface, block sides included, at the high preset: within the issue's 1 %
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
