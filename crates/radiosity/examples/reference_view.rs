//! Reference images of any view, path traced by the library's independent check tracer
//! (`radiosity::check::render_view`: scene geometry, materials and ray casting, nothing of a
//! solution), for testing the renderer from cameras no other renderer was run for.
//!
//! ```text
//! cargo run --release --example reference_view -- --out FILE.exr
//!     [--scene FILE] [--camera NAME | --eye X,Y,Z --target X,Y,Z [--up X,Y,Z] --fov DEG]
//!     [--size N] [--spp N] [--seed S] [--halves]
//! ```
//!
//! Without `--scene`, the built-in Cornell box. The camera is the scene's `--camera` (default
//! its first), or one given by `--eye`, `--target`, `--up` (default 0,1,0) and the vertical
//! field of view `--fov` in degrees; positions are in **metres** (the engine's unit: the
//! Cornell box spans 0-0.556 × 0-0.549 × 0-0.559 m). `--size` pixels square (default 256),
//! `--spp` stratified camera rays per pixel (default 64), each with one path-traced estimate
//! of B at the point it meets (4 shadow rays per light, 4 cosine-weighted paths); pixels on
//! the edge of a light get 16 times as many (`radiosity::check::EDGE_PILOT`).
//!
//! With `--halves`, two independent images are rendered with `--spp` each, from seeds S and
//! S + 1, written as `FILE.a.exr` and `FILE.b.exr`, and their average as `FILE`; the relative
//! MAE between the halves (the compare tool's `relative_mae_overall`) is printed, with the
//! noise it implies: / √2 for one half, / 2 for the average (for independent, roughly normal
//! pixel noise, E|X − Y| = √2 E|X − μ|). One JSON object goes to stdout; progress to stderr.

use radiosity::check::{ViewOptions, render_view};
use radiosity::prelude::*;
use radiosity::tools::compare::compare;
use std::path::{Path, PathBuf};
use std::time::Instant;

struct Args {
    out: PathBuf,
    scene: Option<PathBuf>,
    camera: Option<String>,
    eye: Option<[f64; 3]>,
    target: Option<[f64; 3]>,
    up: [f64; 3],
    fov: Option<f64>,
    size: usize,
    spp: usize,
    seed: u64,
    halves: bool,
}

fn vector(text: &str) -> std::result::Result<[f64; 3], String> {
    let parts: Vec<f64> = text
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| format!("{text:?} is not X,Y,Z: {e}"))?;
    match parts[..] {
        [x, y, z] if parts.iter().all(|v| v.is_finite()) => Ok([x, y, z]),
        _ => Err(format!("{text:?} is not three finite numbers X,Y,Z")),
    }
}

fn parse() -> std::result::Result<Args, String> {
    let mut args = Args {
        out: PathBuf::new(),
        scene: None,
        camera: None,
        eye: None,
        target: None,
        up: [0.0, 1.0, 0.0],
        fov: None,
        size: 256,
        spp: 64,
        seed: 0,
        halves: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        if flag == "--halves" {
            args.halves = true;
            continue;
        }
        let value = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        let number = |v: &str| v.parse::<usize>().map_err(|e| format!("{flag} {v}: {e}"));
        match flag.as_str() {
            "--out" => args.out = PathBuf::from(value),
            "--scene" => args.scene = Some(PathBuf::from(value)),
            "--camera" => args.camera = Some(value),
            "--eye" => args.eye = Some(vector(&value)?),
            "--target" => args.target = Some(vector(&value)?),
            "--up" => args.up = vector(&value)?,
            "--fov" => args.fov = Some(value.parse().map_err(|e| format!("--fov {value}: {e}"))?),
            "--size" => args.size = number(&value)?,
            "--spp" => args.spp = number(&value)?,
            "--seed" => args.seed = value.parse().map_err(|e| format!("--seed {value}: {e}"))?,
            _ => return Err(format!("unknown option {flag}")),
        }
    }
    if args.out.as_os_str().is_empty() {
        return Err("--out FILE.exr is required".into());
    }
    Ok(args)
}

fn camera(args: &Args, scene: &Scene) -> std::result::Result<Camera, String> {
    match (args.eye, args.target, args.fov) {
        (None, None, None) => scene
            .camera(args.camera.as_deref())
            .map_err(|e| e.to_string()),
        (Some(eye), Some(target), Some(fov)) if args.camera.is_none() => {
            if !(fov > 0.0 && fov < 180.0) {
                return Err(format!("--fov {fov} is not in (0, 180)"));
            }
            let camera = Camera {
                eye: eye.into(),
                target: target.into(),
                up: args.up.into(),
                fov_y_degrees: fov,
            };
            let forward = camera.target - camera.eye;
            if forward.length() <= 0.0 || forward.cross(camera.up).length() <= 1e-9 {
                return Err("the camera's eye, target and up give no view direction".into());
            }
            Ok(camera)
        }
        _ => Err("give --camera NAME, or all of --eye, --target and --fov".into()),
    }
}

fn sibling(out: &Path, half: &str) -> PathBuf {
    let stem = out.file_stem().unwrap_or_default().to_string_lossy();
    out.with_file_name(format!("{stem}.{half}.exr"))
}

fn main() -> std::result::Result<(), String> {
    let args = parse()?;
    let scene = match &args.scene {
        Some(path) => load_scene(path).map_err(|e| e.to_string())?,
        None => radiosity::scene::builtin::cornell_box(),
    };
    let camera = camera(&args, &scene)?;
    // Any mesh of the scene serves the tracer (it reads triangles and materials): a coarse
    // one is quicker to build. A hierarchical solver's preparation computes no form factors.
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
    let prepared = prepare(&scene, &options, Monitor::none()).map_err(|e| e.to_string())?;
    let view = |seed: u64| -> std::result::Result<(Image, f64), String> {
        let started = Instant::now();
        let options = ViewOptions {
            width: args.size,
            height: args.size,
            samples_per_pixel: args.spp,
            seed,
        };
        let image = render_view(&scene, &prepared, &camera, &options, Monitor::none())
            .map_err(|e| e.to_string())?;
        let seconds = started.elapsed().as_secs_f64();
        eprintln!("seed {seed}: {} spp in {seconds:.1} s", args.spp);
        Ok((image, seconds))
    };
    let write =
        |path: &Path, image: &Image| write_image(path, image, 1.0).map_err(|e| e.to_string());
    let camera_json = serde_json::json!({
        "eye": camera.eye.to_array(),
        "target": camera.target.to_array(),
        "up": camera.up.to_array(),
        "fov_y_degrees": camera.fov_y_degrees,
    });
    let threads = rayon::current_num_threads();
    let report = if args.halves {
        let (a, seconds_a) = view(args.seed)?;
        let (b, seconds_b) = view(args.seed.wrapping_add(1))?;
        let mut average = Image::new(a.width, a.height);
        for ((p, x), y) in average.pixels.iter_mut().zip(&a.pixels).zip(&b.pixels) {
            *p = [0, 1, 2].map(|c| 0.5 * (x[c] + y[c]));
        }
        let halves = compare(&a, &b, 4, 5).map_err(|e| e.to_string())?;
        let (path_a, path_b) = (sibling(&args.out, "a"), sibling(&args.out, "b"));
        write(&path_a, &a)?;
        write(&path_b, &b)?;
        write(&args.out, &average)?;
        let mae = halves.relative_mae_overall;
        serde_json::json!({
            "scene": scene.name, "camera": camera_json, "size": args.size,
            "spp_per_half": args.spp, "spp_total": 2 * args.spp,
            "seeds": [args.seed, args.seed.wrapping_add(1)], "threads": threads,
            "seconds": [seconds_a, seconds_b],
            "relative_mae_between_halves": mae,
            "noise_of_one_half": mae / std::f64::consts::SQRT_2,
            "noise_of_average": mae / 2.0,
            "mean_rgb": average.mean(),
            "files": [args.out.display().to_string(), path_a.display().to_string(),
                      path_b.display().to_string()],
        })
    } else {
        let (image, seconds) = view(args.seed)?;
        write(&args.out, &image)?;
        serde_json::json!({
            "scene": scene.name, "camera": camera_json, "size": args.size,
            "spp": args.spp, "seed": args.seed, "threads": threads, "seconds": seconds,
            "mean_rgb": image.mean(), "files": [args.out.display().to_string()],
        })
    };
    println!("{report:#}");
    Ok(())
}
