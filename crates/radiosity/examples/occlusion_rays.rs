//! Occlusion rays as the form-factor stage casts them, timed through our BVH and written out
//! so that another ray tracer can cast exactly the same ones (`scripts/embree_ratio.py` feeds
//! them to Embree).
//!
//! ```text
//! cargo run --release --example occlusion_rays -- [--scene FILE] [--elements N] [--rays N]
//!     [--repeats R] [--seed S] [--out FILE]
//! ```
//!
//! Without `--scene` the built-in Cornell box is used. The scene is meshed to about
//! `--elements` elements (default 4000) and its occluders built as the pipeline builds them.
//! Each ray is a Monte Carlo form-factor ray: a uniformly random pair of distinct elements, an
//! area-uniform point on each, kept when the two points face each other (cos θ > 0 at both
//! ends), both ends lifted off their surfaces along the normals by the segment epsilon, then
//! [`Visibility::segment_clear`]. Rays too short to test are redrawn, so all of them are cast.
//!
//! Timings, each the median of `--repeats` passes over all rays: `segment_clear` (what the
//! engine calls, f64 metres in) multi-threaded through rayon's pool (`RAYON_NUM_THREADS` sets
//! its size) and single-threaded, and the traversal alone over the prepared f32 rays
//! (`Occluders::ray_clear`), single-threaded. Single-threaded passes also report the CPU time
//! of their thread, which on a shared machine leaves out the time other processes held the
//! core. One JSON object goes to stdout.
//!
//! `--out FILE` writes the occluders and the rays, little-endian:
//!
//! ```text
//! offset  size        content
//! 0       8           magic b"RADOCC01"
//! 8       4           u32 triangle count T
//! 12      4           u32 ray count N
//! 16      36 T        f32 triangles: v0 xyz, v1 xyz, v2 xyz (BVH coordinates)
//! 16+36T  28 N        f32 rays: origin xyz, unit direction xyz, tfar; tnear is 0 (the origin
//!                     is already the trimmed start, tfar the trimmed length)
//! 16+36T+28N  N       u8 per ray: 1 when our BVH found it blocked, else 0
//! ```
//!
//! Our own rays trim the start by `tmin`
//! instead of moving the origin; the file moves it (in f64, then rounds) because embreex's
//! `run` casts from t = 0.

use radiosity::accel::{Occluders, SEGMENT_EPSILON, SegmentRay, Visibility};
use radiosity::io::scene_file::load_scene;
use radiosity::mesh::sample::uniform_point;
use radiosity::mesh::{ElementId, Mesh, MeshOptions};
use radiosity::sampling::rng::Pcg32;
use radiosity::scene::Scene;
use rayon::prelude::*;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

struct Args {
    scene: Option<PathBuf>,
    elements: usize,
    rays: usize,
    repeats: usize,
    seed: u64,
    out: Option<PathBuf>,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        scene: None,
        elements: 4000,
        rays: 2_000_000,
        repeats: 5,
        seed: 1,
        out: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        let number = |v: String| v.parse::<u64>().map_err(|e| format!("{flag} {v}: {e}"));
        match flag.as_str() {
            "--scene" => args.scene = Some(value()?.into()),
            "--elements" => args.elements = number(value()?)? as usize,
            "--rays" => args.rays = number(value()?)? as usize,
            "--repeats" => args.repeats = (number(value()?)? as usize).max(1),
            "--seed" => args.seed = number(value()?)?,
            "--out" => args.out = Some(value()?.into()),
            _ => return Err(format!("unknown argument {flag}")),
        }
    }
    Ok(args)
}

/// `count` segments between facing points of random element pairs, ends lifted, each long
/// enough to be cast.
fn segments(
    mesh: &Mesh,
    occluders: &Occluders,
    count: usize,
    seed: u64,
) -> Vec<(glam::DVec3, glam::DVec3)> {
    let mut rng = Pcg32::new(seed, 0);
    let n = mesh.len() as u32;
    let lift = SEGMENT_EPSILON * mesh.scale;
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let (i, j) = (rng.below(n), rng.below(n));
        if i == j {
            continue;
        }
        let (x, nx) = uniform_point(mesh, ElementId(i), rng.next_f64(), rng.next_f64());
        let (y, ny) = uniform_point(mesh, ElementId(j), rng.next_f64(), rng.next_f64());
        let d = y - x;
        if nx.dot(d) <= 0.0 || ny.dot(d) >= 0.0 {
            continue;
        }
        let (from, to) = (x + nx * lift, y + ny * lift);
        if occluders.segment_ray(from, to).is_some() {
            out.push((from, to));
        }
    }
    out
}

/// Seconds this thread has run on a CPU (Linux's schedstat, nanosecond resolution): on a
/// shared machine it leaves out the time other processes held the core.
fn thread_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = stat.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 * 1e-9)
}

/// Median wall-clock seconds of `repeats` runs of `pass`, the median of this thread's CPU
/// seconds over them (meaningful when `pass` runs on this thread only), and the count the
/// last one returned.
fn time(repeats: usize, mut pass: impl FnMut() -> usize) -> (f64, Option<f64>, usize) {
    let mut count = 0;
    let mut wall = Vec::new();
    let mut cpu = Vec::new();
    for _ in 0..repeats {
        let c = thread_cpu_seconds();
        let t = Instant::now();
        count = std::hint::black_box(pass());
        wall.push(t.elapsed().as_secs_f64());
        if let (Some(a), Some(b)) = (c, thread_cpu_seconds()) {
            cpu.push(b - a);
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied()
    };
    let wall_median = median(&mut wall).unwrap_or(f64::NAN);
    (wall_median, median(&mut cpu), count)
}

fn write_file(
    path: &PathBuf,
    occluders: &Occluders,
    rays: &[SegmentRay],
    blocked: &[bool],
) -> std::io::Result<()> {
    let triangles = occluders.bvh_triangles();
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    w.write_all(b"RADOCC01")?;
    w.write_all(&(triangles.len() as u32).to_le_bytes())?;
    w.write_all(&(rays.len() as u32).to_le_bytes())?;
    for v in triangles.iter().flatten().flatten() {
        w.write_all(&v.to_le_bytes())?;
    }
    for r in rays {
        let (o, d) = (r.origin.map(f64::from), r.direction.map(f64::from));
        let t = f64::from(r.tmin);
        let start = [o[0] + d[0] * t, o[1] + d[1] * t, o[2] + d[2] * t];
        for v in start.iter().chain(&d) {
            w.write_all(&(*v as f32).to_le_bytes())?;
        }
        w.write_all(&((f64::from(r.tmax) - t) as f32).to_le_bytes())?;
    }
    let flags: Vec<u8> = blocked.iter().map(|&b| u8::from(b)).collect();
    w.write_all(&flags)?;
    w.flush()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = parse_args()?;
    let scene: Scene = match &args.scene {
        Some(path) => load_scene(path)?,
        None => radiosity::scene::builtin::cornell_box(),
    };
    let t = Instant::now();
    let mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: args.elements,
            max_element_area: None,
        },
    )?;
    let mesh_seconds = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let occluders = Occluders::new(&scene, &mesh);
    let bvh_seconds = t.elapsed().as_secs_f64();
    let segments = segments(&mesh, &occluders, args.rays, args.seed);
    let rays: Vec<SegmentRay> = segments
        .iter()
        .filter_map(|&(a, b)| occluders.segment_ray(a, b))
        .collect();
    let blocked: Vec<bool> = segments
        .par_iter()
        .map(|&(a, b)| !occluders.segment_clear(a, b))
        .collect();
    let blocked_count = blocked.iter().filter(|&&b| b).count();

    let (mt, _, mt_clear) = time(args.repeats, || {
        segments
            .par_iter()
            .filter(|&&(a, b)| occluders.segment_clear(a, b))
            .count()
    });
    let (st, st_cpu, st_clear) = time(args.repeats, || {
        segments
            .iter()
            .filter(|&&(a, b)| occluders.segment_clear(a, b))
            .count()
    });
    let (traverse, traverse_cpu, traverse_clear) = time(args.repeats, || {
        rays.iter().filter(|r| occluders.ray_clear(r)).count()
    });
    let n = segments.len();
    for clear in [mt_clear, st_clear, traverse_clear] {
        assert_eq!(n - clear, blocked_count, "passes disagree on blocked rays");
    }
    if let Some(path) = &args.out {
        write_file(path, &occluders, &rays, &blocked)?;
    }
    let report = serde_json::json!({
        "scene": args.scene.as_ref().map_or("builtin:cornell".to_string(), |p| p.display().to_string()),
        "elements": mesh.len(),
        "occluder_triangles": occluders.len(),
        "rays": n,
        "blocked": blocked_count,
        "threads": rayon::current_num_threads(),
        "repeats": args.repeats,
        "mesh_seconds": mesh_seconds,
        "bvh_seconds": bvh_seconds,
        "multi_thread_seconds": mt,
        "single_thread_seconds": st,
        "traversal_only_seconds": traverse,
        "multi_thread_rays_per_second": n as f64 / mt,
        "single_thread_rays_per_second": n as f64 / st,
        "traversal_only_rays_per_second": n as f64 / traverse,
        "single_thread_cpu_seconds": st_cpu,
        "traversal_only_cpu_seconds": traverse_cpu,
    });
    println!("{report}");
    Ok(())
}
