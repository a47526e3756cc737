//! `radiosity grid`: illuminance at the points of a grid on a work plane or over a named
//! surface, from one solve of the scene.
//!
//! The grid is laid in a 2-D frame (u, v) of the plane, seen from its front (u to the right,
//! v up, u × v = the normal): row 0 is the highest v, as [`grid_image`] draws it. Points sit at
//! the centres of S × S cells, the grid centred on the extent it covers (the scene's bounding
//! box for a plane, the polygon's for a surface).

use super::options;
use crate::args::{GridArgs, GridPlane, MAX_GRID_POINTS};
use crate::progress::Bars;
use crate::scene_arg;
use anyhow::{Result, bail};
use glam::DVec3;
use radiosity::io::atomic::{refuse_overwriting_input, write_bytes_atomically};
use radiosity::pipeline::irradiance::{IrradianceOptions, Receiver};
use radiosity::progress::Monitor;
use radiosity::scene::Scene;
use radiosity::scene::lights::photometric;
use radiosity::tools::grid_image::{MAX_IMAGE_SIDE, grid_image};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Width the colour bar of the image may take at most, pixels, for the check before the solve.
const LEGEND_ALLOWANCE: usize = 512;

/// Offset of every point along its normal, as a fraction of the ray casters' lift there
/// (`Mesh::lift_at`: 64 f32 rounding units of its coordinates, so 8 of them), so that a point
/// on a surface (a plane at the floor) is in front of it and not in it. Local to the point:
/// a fraction of the scene's diagonal grew with a far-away speck.
const LIFT: f64 = 1.0 / 8.0;

/// A grid: the frame, the cells, and which of them are points.
#[derive(Debug)]
pub struct Grid {
    /// What the grid lies on, for messages and the JSON.
    pub on: On,
    /// Columns and rows.
    pub nx: usize,
    pub ny: usize,
    /// Row-major (row 0 at the top), `nx · ny`: the point's position in scene units, or
    /// `None` for a cell outside the surface.
    pub cells: Vec<Option<DVec3>>,
    /// The receiving side's unit normal.
    pub normal: DVec3,
}

#[derive(Debug)]
pub enum On {
    Plane(GridPlane),
    Surface(String),
}

/// The grid's columns (u) and rows (v) over the extents `[u0, u1]` and `[v0, v1]` at spacing
/// `s`: the coordinate of each column left to right and of each row top (high v) to bottom.
fn axis_points(lo: f64, hi: f64, s: f64) -> Vec<f64> {
    let n = count(hi - lo, s);
    let first = lo + 0.5 * ((hi - lo) - (n - 1) as f64 * s);
    (0..n).map(|k| first + k as f64 * s).collect()
}

/// Points along an extent at spacing `s`: one per whole cell, at least one.
fn count(extent: f64, s: f64) -> usize {
    // Saturates for an absurd ratio; the point limit refuses it.
    ((extent / s) * (1.0 + 1e-12)).floor().max(1.0) as usize
}

/// Refuses a grid of more than [`MAX_GRID_POINTS`], naming the spacing that fits.
fn check_size(extent_u: f64, extent_v: f64, spacing: f64) -> Result<()> {
    let points = |s: f64| count(extent_u, s).saturating_mul(count(extent_v, s));
    let n = points(spacing);
    if n <= MAX_GRID_POINTS {
        return Ok(());
    }
    // Two significant figures, rounded up, then grown until it fits.
    let rough = spacing * (n as f64 / MAX_GRID_POINTS as f64).sqrt();
    let exponent = rough.log10().floor() as i32 - 1;
    let step = 10f64.powi(exponent);
    let mut steps = (rough / step * (1.0 - 1e-9)).ceil();
    while points(steps * step) > MAX_GRID_POINTS {
        steps += 1.0;
    }
    let decimals = usize::try_from(-exponent).unwrap_or(0);
    let fit = format!("{:.decimals$}", steps * step);
    let fit = if fit.contains('.') {
        fit.trim_end_matches('0').trim_end_matches('.')
    } else {
        &fit
    };
    bail!(
        "a grid of {n} points ({} × {}) at --spacing {spacing} is more than the \
         {MAX_GRID_POINTS} allowed. Fix: give --spacing {fit} or more",
        count(extent_u, spacing),
        count(extent_v, spacing)
    )
}

/// The frame (u, v) of a plane with unit normal `n`, seen from its front: v is "up" (+y,
/// or −z for a plane facing up or down, so that a floor is seen as a plan with x to the
/// right), u = v × n.
fn frame(n: DVec3) -> (DVec3, DVec3) {
    let hint = if n.y.abs() > 0.9 {
        DVec3::NEG_Z
    } else {
        DVec3::Y
    };
    let v = (hint - n * n.dot(hint)).normalize();
    (v.cross(n), v)
}

/// The scene's bounds in its own units.
fn bounds_in_units(scene: &Scene) -> (DVec3, DVec3) {
    let (lo, hi) = scene.bounds();
    (lo / scene.metres_per_unit, hi / scene.metres_per_unit)
}

fn describe_bounds(lo: DVec3, hi: DVec3) -> String {
    format!(
        "x {} to {}, y {} to {}, z {} to {}",
        lo.x, hi.x, lo.y, hi.y, lo.z, hi.z
    )
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// The grid of `--plane`: the scene's bounding box in the other two axes.
pub fn plane_grid(scene: &Scene, plane: GridPlane, spacing: f64, height: f64) -> Result<Grid> {
    let (lo, hi) = bounds_in_units(scene);
    let n = DVec3::AXES[plane.axis];
    let at = plane.value + height;
    let slack = 1e-9 * (hi - lo).length().max(1e-300);
    // The plane given must meet the scene; --height may lift it off (a work plane over the
    // only floor).
    if !(lo[plane.axis] - slack..=hi[plane.axis] + slack).contains(&plane.value) {
        bail!(
            "the plane {axis} = {} is outside the scene, whose bounds are {} (scene units). \
             Fix: give --plane {axis}=VALUE with VALUE from {} to {} (and --height to offset it)",
            plane.value,
            describe_bounds(lo, hi),
            lo[plane.axis],
            hi[plane.axis],
            axis = AXES[plane.axis],
        );
    }
    let (u, v) = frame(n);
    // u and v are ± axes: the box's extent along them is that of its corners.
    let range = |d: DVec3| {
        let (a, b) = (d.dot(lo), d.dot(hi));
        (a.min(b), a.max(b))
    };
    let ((u0, u1), (v0, v1)) = (range(u), range(v));
    check_size(u1 - u0, v1 - v0, spacing)?;
    let columns = axis_points(u0, u1, spacing);
    let mut rows = axis_points(v0, v1, spacing);
    rows.reverse();
    let mut cells = Vec::with_capacity(columns.len() * rows.len());
    for &b in &rows {
        for &a in &columns {
            cells.push(Some(n * at + u * a + v * b));
        }
    }
    Ok(Grid {
        on: On::Plane(plane),
        nx: columns.len(),
        ny: rows.len(),
        cells,
        normal: n,
    })
}

/// The grid of `--surface`: the points inside the named surface's polygon and outside its
/// holes, `height` in front of it.
pub fn surface_grid(scene: &Scene, name: &str, spacing: f64, height: f64) -> Result<Grid> {
    let Some(surface) = scene.surfaces.iter().find(|s| s.name == name) else {
        const LISTED: usize = 8;
        let names: Vec<String> = scene
            .surfaces
            .iter()
            .take(LISTED)
            .map(|s| format!("{:?}", s.name))
            .collect();
        let more = scene.surfaces.len().saturating_sub(LISTED);
        let more = if more > 0 {
            format!(" and {more} more")
        } else {
            String::new()
        };
        bail!(
            "{} has no surface named {name:?}. Fix: give one of its surfaces: {}{more}",
            scene.source,
            names.join(", ")
        );
    };
    let polygon = &surface.polygon;
    let n = polygon.normal;
    let (u, v) = frame(n);
    // Scene units: the polygon is held in metres.
    let points: Vec<DVec3> = polygon
        .points
        .iter()
        .map(|&p| p / scene.metres_per_unit)
        .collect();
    let outer_end = polygon.ring_starts.get(1).copied().unwrap_or(points.len());
    let origin = points[..outer_end].iter().copied().sum::<DVec3>() / outer_end.max(1) as f64;
    let flat: Vec<(f64, f64)> = points
        .iter()
        .map(|&p| (u.dot(p - origin), v.dot(p - origin)))
        .collect();
    let rings: Vec<&[(f64, f64)]> = polygon
        .ring_starts
        .iter()
        .enumerate()
        .map(|(k, &start)| {
            let end = polygon
                .ring_starts
                .get(k + 1)
                .copied()
                .unwrap_or(flat.len());
            &flat[start..end]
        })
        .collect();
    let (mut u0, mut u1, mut v0, mut v1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(a, b) in &flat[..outer_end] {
        (u0, u1, v0, v1) = (u0.min(a), u1.max(a), v0.min(b), v1.max(b));
    }
    check_size(u1 - u0, v1 - v0, spacing)?;
    let columns = axis_points(u0, u1, spacing);
    let mut rows = axis_points(v0, v1, spacing);
    rows.reverse();
    let mut cells = Vec::with_capacity(columns.len() * rows.len());
    for &b in &rows {
        for &a in &columns {
            let inside = rings.iter().filter(|ring| crosses(ring, a, b)).count() % 2 == 1;
            cells.push(inside.then(|| origin + u * a + v * b + n * height));
        }
    }
    if cells.iter().all(Option::is_none) {
        bail!(
            "no grid point at --spacing {spacing} falls inside surface {name:?} (its area is \
             {} square scene units). Fix: give a smaller --spacing",
            polygon.area / (scene.metres_per_unit * scene.metres_per_unit)
        );
    }
    Ok(Grid {
        on: On::Surface(name.to_string()),
        nx: columns.len(),
        ny: rows.len(),
        cells,
        normal: n,
    })
}

/// Whether a ray from (x, y) towards +x crosses `ring` an odd number of times (even-odd rule:
/// over all rings, inside the outer ring and outside the holes).
fn crosses(ring: &[(f64, f64)], x: f64, y: f64) -> bool {
    let mut inside = false;
    for (k, &(xa, ya)) in ring.iter().enumerate() {
        let (xb, yb) = ring[(k + 1) % ring.len()];
        if (ya > y) != (yb > y) && x < xa + (y - ya) / (yb - ya) * (xb - xa) {
            inside = !inside;
        }
    }
    inside
}

/// Minimum, mean and maximum lux and the ratios lighting standards quote.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    pub points: usize,
    pub min: f64,
    pub average: f64,
    pub max: f64,
    /// Emin / Eavg (`None` when the average is 0).
    pub uniformity: Option<f64>,
    /// Emin / Emax (`None` when the maximum is 0).
    pub diversity: Option<f64>,
}

pub fn summary(lux: &[f64]) -> Summary {
    let min = lux.iter().copied().fold(f64::INFINITY, f64::min);
    let max = lux.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let average = lux.iter().sum::<f64>() / lux.len().max(1) as f64;
    let ratio = |a: f64, b: f64| (b > 0.0).then(|| a / b);
    Summary {
        points: lux.len(),
        min,
        average,
        max,
        uniformity: ratio(min, average),
        diversity: ratio(min, max),
    }
}

/// Image cells of at most 32 pixels, the grid's longer side about 1024 pixels.
pub fn cell_pixels(nx: usize, ny: usize) -> usize {
    (1024 / nx.max(ny).max(1)).clamp(1, 32)
}

fn is_png(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
}

/// The unit name of `metres_per_unit`, or the length it stands for.
fn unit_name(metres_per_unit: f64) -> String {
    ["m", "mm", "cm", "in", "ft"]
        .into_iter()
        .find(|u| radiosity::scene::metres_per_unit(u) == Some(metres_per_unit))
        .map_or_else(|| format!("{metres_per_unit} m"), str::to_string)
}

pub fn run(args: &GridArgs) -> Result<()> {
    let argument = args.scene.as_deref().unwrap_or("cornell");
    let outputs: Vec<&PathBuf> = [&args.output, &args.json, &args.image]
        .into_iter()
        .flatten()
        .collect();
    scene_arg::refuse_outputs_onto(argument, outputs.iter().copied())?;
    for (k, a) in outputs.iter().enumerate() {
        for b in &outputs[k + 1..] {
            if a == b {
                bail!(
                    "{} is given for two outputs. Fix: give each output its own name",
                    a.display()
                );
            }
            refuse_overwriting_input(b, a, "output")?;
        }
    }
    if let Some(path) = &args.image
        && !is_png(path)
    {
        bail!(
            "{}: the grid's image is written as PNG only. Fix: give a file name that ends in .png",
            path.display()
        );
    }
    let options = IrradianceOptions {
        hemisphere_rays: args.rays,
        seed: args.mesh.seed,
        ..IrradianceOptions::default()
    };
    if options.hemisphere_rays > radiosity::pipeline::irradiance::MAX_RECEIVER_RAYS {
        bail!(
            "--rays {} is more than the {} allowed per point. Fix: give fewer",
            args.rays,
            radiosity::pipeline::irradiance::MAX_RECEIVER_RAYS
        );
    }
    let scene = scene_arg::load(argument, &args.mesh)?;
    let grid = match (&args.plane, &args.surface) {
        (Some(plane), _) => plane_grid(&scene, *plane, args.spacing, args.height)?,
        (None, Some(name)) => surface_grid(&scene, name, args.spacing, args.height)?,
        (None, None) => bail!("give --plane AXIS=VALUE or --surface NAME"),
    };
    let cell_px = cell_pixels(grid.nx, grid.ny);
    if args.image.is_some()
        && (grid.nx * cell_px + LEGEND_ALLOWANCE > MAX_IMAGE_SIDE
            || grid.ny * cell_px > MAX_IMAGE_SIDE)
    {
        bail!(
            "a grid of {} × {} points is too large for --image (at most {} columns and {} \
             rows). Fix: give a larger --spacing, or leave out --image",
            grid.nx,
            grid.ny,
            MAX_IMAGE_SIDE - LEGEND_ALLOWANCE,
            MAX_IMAGE_SIDE
        );
    }

    let solved = options::solve_with_progress(&scene, &args.mesh, &args.solver, &args.quality)?;
    let mesh = solved.prepared().mesh();
    let mpu = scene.metres_per_unit;
    let receivers: Vec<Receiver> = grid
        .cells
        .iter()
        .flatten()
        .map(|&p| Receiver {
            position: p * mpu + grid.normal * (LIFT * mesh.lift_at(p * mpu)),
            normal: grid.normal,
        })
        .collect();
    let bars = Bars::new(args.mesh.quiet);
    let monitor = Monitor {
        progress: &bars,
        cancel: Some(crate::signals::token()),
    };
    let irradiance = solved.irradiance_at(&scene, &receivers, &options, monitor)?;
    let lux: Vec<f64> = irradiance.iter().map(|&e| photometric(e)).collect();
    let stats = summary(&lux);
    let points: Vec<DVec3> = grid.cells.iter().flatten().copied().collect();

    // Everything is made before anything is written.
    let csv = args
        .output
        .as_ref()
        .map(|_| csv_text(&points, &lux, &irradiance));
    let document = args
        .json
        .as_ref()
        .map(|_| {
            serde_json::to_string_pretty(&json_document(
                &scene,
                &grid,
                args,
                &points,
                &lux,
                &irradiance,
                &stats,
            ))
        })
        .transpose()?;
    let image = match &args.image {
        Some(_) => {
            let mut values = Vec::with_capacity(grid.cells.len());
            let mut next = lux.iter();
            for cell in &grid.cells {
                values.push(match cell {
                    Some(_) => next.next().copied().unwrap_or(f64::NAN),
                    None => f64::NAN,
                });
            }
            Some(grid_image(&values, grid.nx, grid.ny, cell_px, "lx")?)
        }
        None => None,
    };
    if let (Some(path), Some(text)) = (&args.output, &csv) {
        if super::is_stdout(path) {
            super::write_stdout(text.as_bytes())?;
        } else {
            write_bytes_atomically(path, "writing the grid's CSV", text.as_bytes())?;
        }
    }
    if let (Some(path), Some(text)) = (&args.json, &document) {
        write_bytes_atomically(path, "writing the grid's JSON", text.as_bytes())?;
    }
    if let (Some(path), Some(image)) = (&args.image, &image) {
        radiosity::tools::compare::write_png(path, image)?;
    }

    let where_ = match &grid.on {
        On::Plane(p) => format!("plane {} = {}", AXES[p.axis], p.value + args.height),
        On::Surface(name) => format!("surface {name:?}"),
    };
    if outputs.is_empty() {
        use std::io::Write;
        std::io::stdout()
            .lock()
            .write_all(table(&where_, &grid, args.spacing, &stats).as_bytes())?;
    }
    if !args.mesh.quiet {
        let wrote: Vec<String> = outputs
            .iter()
            .map(|p| {
                if super::is_stdout(p) {
                    "the CSV to standard output".to_string()
                } else {
                    p.display().to_string()
                }
            })
            .collect();
        let wrote = if wrote.is_empty() {
            String::new()
        } else {
            format!("; wrote {}", wrote.join(", "))
        };
        eprintln!(
            "grid: {} points on {where_}: {:.4} lx min, {:.4} average, {:.4} max, \
             uniformity {}{wrote}",
            stats.points,
            stats.min,
            stats.average,
            stats.max,
            stats
                .uniformity
                .map_or("-".to_string(), |u| format!("{u:.3}"))
        );
    }
    Ok(())
}

fn csv_text(points: &[DVec3], lux: &[f64], irradiance: &[[f64; 3]]) -> String {
    let mut out = String::from("x,y,z,lux,E_r,E_g,E_b\n");
    for ((p, l), e) in points.iter().zip(lux).zip(irradiance) {
        let _ = writeln!(
            out,
            "{},{},{},{l},{},{},{}",
            p.x, p.y, p.z, e[0], e[1], e[2]
        );
    }
    out
}

fn json_document(
    scene: &Scene,
    grid: &Grid,
    args: &GridArgs,
    points: &[DVec3],
    lux: &[f64],
    irradiance: &[[f64; 3]],
    stats: &Summary,
) -> Value {
    let mut cells = Vec::with_capacity(points.len());
    let mut k = 0;
    for (index, cell) in grid.cells.iter().enumerate() {
        if let Some(p) = cell {
            cells.push(json!({
                "column": index % grid.nx,
                "row": index / grid.nx,
                "position": p.to_array(),
                "lux": lux[k],
                "irradiance": irradiance[k],
            }));
            k += 1;
        }
    }
    let mut document = json!({
        "scene": scene.source,
        "spacing": args.spacing,
        "units": {
            "position": unit_name(scene.metres_per_unit),
            "illuminance": "lx",
            "irradiance": "W/m^2",
        },
        "nx": grid.nx,
        "ny": grid.ny,
        "hemisphere_rays": args.rays,
        "points": cells,
        "summary": {
            "points": stats.points,
            "min_lux": stats.min,
            "average_lux": stats.average,
            "max_lux": stats.max,
            "uniformity": stats.uniformity,
            "diversity": stats.diversity,
        },
    });
    let on = match &grid.on {
        On::Plane(p) => (
            "plane",
            json!({
                "axis": AXES[p.axis],
                "value": p.value,
                "height": args.height,
                "normal": grid.normal.to_array(),
            }),
        ),
        On::Surface(name) => (
            "surface",
            json!({
                "name": name,
                "height": args.height,
                "normal": grid.normal.to_array(),
            }),
        ),
    };
    if let Some(object) = document.as_object_mut() {
        object.insert(on.0.to_string(), on.1);
    }
    document
}

fn table(where_: &str, grid: &Grid, spacing: f64, stats: &Summary) -> String {
    let ratio = |r: Option<f64>| r.map_or("-".to_string(), |r| format!("{r:.3}"));
    let mut out = String::new();
    let _ = writeln!(
        out,
        "grid        {where_}, spacing {spacing}, {} × {}",
        grid.nx, grid.ny
    );
    let _ = writeln!(out, "points      {}", stats.points);
    let _ = writeln!(out, "min         {:.4} lx", stats.min);
    let _ = writeln!(out, "average     {:.4} lx", stats.average);
    let _ = writeln!(out, "max         {:.4} lx", stats.max);
    let _ = writeln!(out, "uniformity  {} (Emin/Eavg)", ratio(stats.uniformity));
    let _ = writeln!(out, "diversity   {} (Emin/Emax)", ratio(stats.diversity));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_sit_at_cell_centres_centred_on_the_extent() {
        assert_eq!(
            axis_points(0.0, 1.0, 0.25),
            vec![0.125, 0.375, 0.625, 0.875]
        );
        let p = axis_points(0.0, 1.0, 0.3);
        assert_eq!(p.len(), 3);
        assert!((p[0] - 0.2).abs() < 1e-12 && (p[2] - 0.8).abs() < 1e-12);
        assert_eq!(axis_points(2.0, 2.0, 0.5), vec![2.0]);
    }

    #[test]
    fn frames_are_right_handed_and_floors_are_plans() {
        for n in [
            DVec3::X,
            DVec3::Y,
            DVec3::Z,
            -DVec3::Y,
            DVec3::new(1.0, 2.0, 3.0).normalize(),
        ] {
            let (u, v) = frame(n);
            assert!((u.cross(v) - n).length() < 1e-12, "{n}");
        }
        assert_eq!(frame(DVec3::Y).0, DVec3::X);
    }

    #[test]
    fn too_fine_a_grid_names_a_spacing_that_fits() {
        let message = check_size(10.0, 10.0, 0.001).unwrap_err().to_string();
        assert!(message.contains("100000000 points"), "{message}");
        let fit: f64 = message
            .split("--spacing ")
            .nth(2)
            .and_then(|s| s.split(' ').next())
            .and_then(|s| s.parse().ok())
            .unwrap();
        assert!(check_size(10.0, 10.0, fit).is_ok());
        assert!(fit < 0.0102, "{fit}");
    }

    #[test]
    fn summary_ratios() {
        let s = summary(&[1.0, 2.0, 3.0]);
        assert_eq!((s.min, s.average, s.max), (1.0, 2.0, 3.0));
        assert_eq!((s.uniformity, s.diversity), (Some(0.5), Some(1.0 / 3.0)));
        assert_eq!(summary(&[0.0, 0.0]).uniformity, None);
    }
}
