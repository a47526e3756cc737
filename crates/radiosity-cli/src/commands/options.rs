//! From command-line arguments to library options.

use crate::args::{MeshArgs, SolutionQualityArgs, SolverArgs};
use crate::progress::Bars;
use radiosity::formfactor::FormFactorOptions;
use radiosity::mesh::MeshOptions;
use radiosity::pipeline::PipelineOptions;
use radiosity::pipeline::{
    PreparedFrameHook, Solved, prepare, solve_prepared_progressive, solve_scene,
};
use radiosity::progress::Monitor;
use radiosity::scene::Scene;
use radiosity::solve::adaptive::RefineOptions;
use radiosity::solve::hierarchical::HierarchicalOptions;
use radiosity::solve::{SolveOptions, SolverKind};

pub fn pipeline(mesh: &MeshArgs, solver: Option<&SolverArgs>) -> PipelineOptions {
    pipeline_with_elements(
        mesh,
        solver,
        // Elements when neither --elements nor a quality preset says: the core's default.
        mesh.elements
            .unwrap_or(MeshOptions::default().target_elements),
        RefineOptions::default(),
    )
}

/// As [`pipeline`], with the element target used when --elements is not given and a quality
/// preset's adaptive subdivision.
pub fn pipeline_with_elements(
    mesh: &MeshArgs,
    solver: Option<&SolverArgs>,
    default_elements: usize,
    refine: RefineOptions,
) -> PipelineOptions {
    PipelineOptions {
        mesh: MeshOptions {
            target_elements: mesh.elements.unwrap_or(default_elements),
            max_element_area: mesh.max_element_area,
        },
        form_factors: FormFactorOptions {
            estimator: mesh.form_factors,
            rays_per_pair: mesh.rays_per_pair,
            emitter_rays_per_pair: mesh.emitter_rays_per_pair,
            seed: mesh.seed,
            enforce_reciprocity: true,
        },
        solve: solver.map(solve).unwrap_or_default(),
        hierarchical: HierarchicalOptions {
            link_error: solver.map_or(HierarchicalOptions::default().link_error, |s| s.link_error),
            subdivision_rounds: solver
                .map_or(HierarchicalOptions::default().subdivision_rounds, |s| {
                    s.subdivision_rounds
                }),
            ..Default::default()
        },
        refine,
    }
}

fn solve(args: &SolverArgs) -> SolveOptions {
    SolveOptions {
        solver: args.solver,
        tolerance: args.tolerance,
        max_iterations: args.max_iterations,
    }
}

/// Meshes, computes form factors and solves with the command's options and solution preset,
/// showing progress bars unless `--quiet`: the shared first half of `solve`, `check` and
/// `export`.
pub fn solve_with_progress(
    scene: &Scene,
    mesh: &MeshArgs,
    solver: &SolverArgs,
    quality: &SolutionQualityArgs,
) -> anyhow::Result<Solved> {
    let preset = quality.quality;
    solve_with_elements(
        scene,
        mesh,
        solver,
        preset.solve_elements(),
        preset.solve_refine(),
    )
}

/// As [`solve_with_progress`], with the element target used when --elements is not given.
pub fn solve_with_elements(
    scene: &Scene,
    mesh: &MeshArgs,
    solver: &SolverArgs,
    default_elements: usize,
    refine: RefineOptions,
) -> anyhow::Result<Solved> {
    let bars = Bars::new(mesh.quiet);
    let monitor = Monitor {
        progress: &bars,
        cancel: Some(crate::signals::token()),
    };
    let solved = solve_scene(
        scene,
        &pipeline_with_elements(mesh, Some(solver), default_elements, refine),
        monitor,
    )?;
    if solver.solver == SolverKind::Auto && !mesh.quiet {
        eprintln!("{}", auto_choice(&solved));
    }
    Ok(solved)
}

/// What `--solver auto` chose and why, for the user.
pub fn auto_choice(solved: &Solved) -> String {
    let n = solved.prepared().mesh().len();
    let limit = radiosity::solve::AUTO_DENSE_ELEMENTS;
    if solved.prepared().solver() == SolverKind::Hierarchical {
        format!(
            "solver: hierarchical (auto: {n} elements is more than the {limit} a dense \
             form-factor matrix is used for)"
        )
    } else {
        format!(
            "solver: {} (auto: {n} elements, at most {limit}, fit a dense form-factor matrix; \
             --solver hierarchical scales further)",
            solved.prepared().solver().name()
        )
    }
}

/// As [`solve_with_elements`], for progressive refinement stopped after `shots` shots (if
/// given) and calling `frames`'s hook every so many shots.
pub fn solve_progressive(
    scene: &Scene,
    mesh: &MeshArgs,
    solver: &SolverArgs,
    default_elements: usize,
    refine: RefineOptions,
    shots: Option<usize>,
    frames: Option<PreparedFrameHook<'_>>,
) -> anyhow::Result<Solved> {
    let bars = Bars::new(mesh.quiet);
    let monitor = Monitor {
        progress: &bars,
        cancel: Some(crate::signals::token()),
    };
    let options = pipeline_with_elements(mesh, Some(solver), default_elements, refine);
    scene.require_emitter()?;
    options
        .solve
        .validate(options.mesh.estimated_elements(scene)?)?;
    radiosity::solve::validate_progressive(
        options.solve.solver,
        shots,
        frames.as_ref().map(|f| f.0),
    )?;
    let prepared = prepare(scene, &options, monitor)?;
    Ok(solve_prepared_progressive(
        scene,
        prepared,
        &options.solve,
        shots,
        frames,
        monitor,
    )?)
}
