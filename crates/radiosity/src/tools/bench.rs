//! The benchmark behind `radiosity bench`: the whole pipeline on fixed cases, stage by stage.
//!
//! Timings are wall-clock medians where a stage is repeated; the caller prints them. Speed is
//! measured here, never asserted in tests.

use crate::accel::Visibility;
use crate::error::Result;
use crate::formfactor::FormFactorOptions;
use crate::mesh::sample::uniform_point;
use crate::mesh::{ElementId, Mesh, MeshOptions};
use crate::pipeline::{PipelineOptions, prepare};
use crate::progress::Monitor;
use crate::render::{RenderOptions, Shaded, render};
use crate::sampling::rng::Pcg32;
use crate::scene::Scene;
use crate::shade::vertex_radiosity;
use crate::solve::{SolveOptions, SolverKind, System, solve};
use rayon::prelude::*;
use std::time::Instant;

/// Element counts of the Cornell box cases with dense form factors, unless others are asked
/// for (`radiosity bench --elements`).
pub const DEFAULT_DENSE_ELEMENTS: [usize; 3] = [1000, 4000, 16000];

/// Leaf element counts of the Cornell box cases solved hierarchically, unless others are
/// asked for (`radiosity bench --hierarchical`).
pub const DEFAULT_HIERARCHICAL_ELEMENTS: [usize; 3] = [16000, 100000, 400000];

/// Render width of each case in pixels, unless another is asked for (`radiosity bench
/// --width`).
pub const DEFAULT_WIDTH: usize = 512;

/// Render height of each case in pixels, unless another is asked for (`radiosity bench
/// --height`).
pub const DEFAULT_HEIGHT: usize = 512;

/// The options of a case: the scene meshed to `elements` (no largest area), solved by
/// `solver`, everything else the defaults.
fn case_options(elements: usize, solver: SolverKind) -> PipelineOptions {
    PipelineOptions {
        mesh: MeshOptions {
            target_elements: elements,
            max_element_area: None,
        },
        solve: SolveOptions {
            solver,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// One solver's run in a benchmark case (`sweeps` counts shots for progressive refinement).
#[derive(Clone, Debug, serde::Serialize)]
pub struct SolverRun {
    /// Name of the solver.
    pub solver: &'static str,
    /// Sweeps until convergence (shots for progressive refinement).
    pub sweeps: usize,
    /// Wall time of the solve, in seconds.
    pub seconds: f64,
    /// Final relative residual, the largest over the channels.
    pub residual: f64,
}

/// The figures of one benchmark case.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CaseReport {
    /// Name of the case.
    pub name: String,
    /// Elements of the mesh.
    pub elements: usize,
    /// Ray-traced triangles of the mesh.
    pub triangles: usize,
    /// Triangles of the occluder BVH that form factors trace against.
    pub occluder_triangles: usize,
    /// Wall time of meshing, in seconds.
    pub mesh_seconds: f64,
    /// Wall time of building the ray caster and the occluders, in seconds.
    pub bvh_seconds: f64,
    /// Wall time of the form factors, in seconds.
    pub form_factor_seconds: f64,
    /// Visibility rays cast by the form-factor stage, and their number per second of that
    /// stage (contour evaluation included).
    pub form_factor_rays: u64,
    /// Visibility rays per second of the form-factor stage's wall time.
    pub form_factor_rays_per_second: f64,
    /// Occlusion rays per second of pure ray casting: random segments between element points.
    pub occlusion_rays_per_second: f64,
    /// Jacobi, Gauss-Seidel and progressive refinement on the same system, in that order.
    pub solvers: Vec<SolverRun>,
    /// Width of the render, in pixels.
    pub render_width: usize,
    /// Height of the render, in pixels.
    pub render_height: usize,
    /// Wall time of the vertex radiosity and the render, in seconds.
    pub render_seconds: f64,
    /// What `radiosity render` at this size costs: mesh + BVH + form factors + Gauss-Seidel
    /// solve + shading + render.
    pub pipeline_seconds: f64,
    /// Peak resident memory of the process at the end of the case (Linux `VmHWM`), in bytes;
    /// `None` (JSON null) where it is not known.
    pub peak_memory_bytes: Option<u64>,
}

/// Runs one case: the scene meshed to `elements`, solved by Jacobi and Gauss-Seidel, rendered.
pub fn run_case(
    name: &str,
    scene: &Scene,
    elements: usize,
    form_factors: &FormFactorOptions,
    render_options: &RenderOptions,
    monitor: Monitor<'_>,
) -> Result<CaseReport> {
    let options = PipelineOptions {
        form_factors: *form_factors,
        ..case_options(elements, SolverKind::GaussSeidel)
    };
    let mut prepared = prepare(scene, &options, monitor)?;
    let dense = prepared.dense_parts(scene, monitor)?;
    let (mesh, rays, ff) = (dense.mesh, dense.rays, dense.form_factors);
    let (mesh_seconds, bvh_seconds) = (dense.times.mesh, dense.times.bvh);
    let occlusion_rays_per_second = occlusion_rate(mesh, dense.occluders, 2_000_000);
    let system = System::new(scene, mesh, ff);
    let mut solvers = Vec::new();
    // Gauss-Seidel's solution is the one rendered: solve it last, keep it.
    let mut solve_with = |solver: SolverKind| -> Result<crate::solve::Solution> {
        let solution = solve(
            &system,
            &SolveOptions {
                solver,
                ..Default::default()
            },
            monitor,
        )?;
        solvers.push(SolverRun {
            solver: solver.name(),
            sweeps: solution.report.iterations,
            seconds: solution.report.seconds,
            residual: solution.report.residual,
        });
        Ok(solution)
    };
    solve_with(SolverKind::Jacobi)?;
    let solution = solve_with(SolverKind::GaussSeidel)?;
    solve_with(SolverKind::Progressive)?;
    let t = Instant::now();
    let vertex = vertex_radiosity(mesh, &solution.radiosity);
    let shaded = Shaded {
        mesh,
        element_radiosity: &solution.radiosity,
        vertex_radiosity: &vertex,
        rays,
    };
    let _image = render(&shaded, &scene.camera(None)?, render_options, monitor)?;
    let render_seconds = t.elapsed().as_secs_f64();
    Ok(CaseReport {
        name: name.to_string(),
        elements: mesh.len(),
        triangles: mesh.triangles.len(),
        occluder_triangles: dense.occluders.len(),
        mesh_seconds,
        bvh_seconds,
        form_factor_seconds: ff.report.seconds,
        form_factor_rays: ff.report.rays,
        form_factor_rays_per_second: ff.report.rays_per_second,
        occlusion_rays_per_second,
        pipeline_seconds: mesh_seconds
            + bvh_seconds
            + ff.report.seconds
            + solution.report.seconds
            + render_seconds,
        solvers,
        render_width: render_options.width,
        render_height: render_options.height,
        render_seconds,
        peak_memory_bytes: crate::memory::peak_resident_bytes(),
    })
}

/// Occlusion rays per second over `count` random segments between points on random pairs of
/// elements (the rays form factors cast), in parallel. The median of three runs.
pub fn occlusion_rate(mesh: &Mesh, rays: &dyn Visibility, count: usize) -> f64 {
    if mesh.is_empty() {
        return 0.0;
    }
    let mut rng = Pcg32::new(1, 0);
    let n = mesh.len() as u32;
    let segments: Vec<_> = (0..count)
        .map(|_| {
            let (i, j) = (rng.below(n), rng.below(n));
            let (a, _) = uniform_point(mesh, ElementId(i), rng.next_f64(), rng.next_f64());
            let (b, _) = uniform_point(mesh, ElementId(j), rng.next_f64(), rng.next_f64());
            (a, b)
        })
        .collect();
    let mut rates: Vec<f64> = (0..3)
        .map(|_| {
            let t = Instant::now();
            let clear = segments
                .par_iter()
                .filter(|(a, b)| rays.segment_clear(*a, *b))
                .count();
            std::hint::black_box(clear);
            count as f64 / t.elapsed().as_secs_f64()
        })
        .collect();
    rates.sort_by(f64::total_cmp);
    rates[1]
}

/// The figures of one hierarchical benchmark case.
#[derive(Clone, Debug, serde::Serialize)]
pub struct HierarchicalCaseReport {
    /// Name of the case.
    pub name: String,
    /// Leaf elements.
    pub elements: usize,
    /// Input polygons of the scene (what clustering starts from).
    pub surfaces: usize,
    /// Wall time of meshing, in seconds.
    pub mesh_seconds: f64,
    /// Wall time of building the ray caster and the occluders, in seconds.
    pub bvh_seconds: f64,
    /// Linking: form factors and visibility of every refinement pass.
    pub link_seconds: f64,
    /// Gathering and push-pull.
    pub iterate_seconds: f64,
    /// The whole hierarchical solve (tree, linking, iteration).
    pub solve_seconds: f64,
    /// Wall time of the render, in seconds.
    pub render_seconds: f64,
    /// Links of the final hierarchy.
    pub links: usize,
    /// Links between two leaf elements.
    pub leaf_links: usize,
    /// Links with a cluster at one end or both.
    pub cluster_links: usize,
    /// Cluster nodes of the hierarchy.
    pub clusters: usize,
    /// Refinement passes that split at least one link, after the initial linking.
    pub refinement_passes: usize,
    /// Sweeps of the iteration until convergence.
    pub sweeps: usize,
    /// Visibility rays cast while linking.
    pub visibility_rays: u64,
    /// Visibility rays per second of the linking's wall time.
    pub visibility_rays_per_second: f64,
    /// Bytes held by the links.
    pub link_bytes: u64,
    /// The link error asked for.
    pub link_error: f64,
    /// Mesh + BVH + hierarchical solve + render.
    pub pipeline_seconds: f64,
    /// Peak resident memory of the process at the end of the case (Linux `VmHWM`), in bytes;
    /// `None` (JSON null) where it is not known.
    pub peak_memory_bytes: Option<u64>,
}

/// Runs one hierarchical case: the scene meshed to `elements`, solved hierarchically, rendered
/// from its default (or automatic) camera.
pub fn run_hierarchical_case(
    name: &str,
    scene: &Scene,
    elements: usize,
    hierarchical: &crate::solve::hierarchical::HierarchicalOptions,
    render_options: &RenderOptions,
    monitor: Monitor<'_>,
) -> Result<HierarchicalCaseReport> {
    let options = PipelineOptions {
        hierarchical: *hierarchical,
        ..case_options(elements, SolverKind::Hierarchical)
    };
    let solved = crate::pipeline::solve_scene(scene, &options, monitor)?;
    let Some(h) = solved.hierarchy() else {
        unreachable!("solved hierarchically")
    };
    let t = Instant::now();
    let _image = solved.render(&scene.camera(None)?, render_options, monitor)?;
    let render_seconds = t.elapsed().as_secs_f64();
    let times = solved.prepared().times();
    let solve_seconds = solved.solution().report.seconds;
    Ok(HierarchicalCaseReport {
        name: name.to_string(),
        elements: solved.prepared().mesh().len(),
        surfaces: scene.surfaces.len(),
        mesh_seconds: times.mesh,
        bvh_seconds: times.bvh,
        link_seconds: h.link_seconds,
        iterate_seconds: h.iterate_seconds,
        solve_seconds,
        render_seconds,
        links: h.links,
        leaf_links: h.leaf_links,
        cluster_links: h.cluster_links,
        clusters: h.clusters,
        refinement_passes: h.refinement_passes,
        sweeps: solved.solution().report.iterations,
        visibility_rays: h.rays,
        visibility_rays_per_second: h.rays_per_second,
        link_bytes: h.link_bytes,
        link_error: h.link_error,
        pipeline_seconds: times.mesh + times.bvh + solve_seconds + render_seconds,
        peak_memory_bytes: crate::memory::peak_resident_bytes(),
    })
}
