//! Form factors, view factors, solves and renders: the long calls, each through [`run`].

use crate::errors::{invalid_option, py_err};
use crate::mesh::PyMesh;
use crate::rows3;
use crate::run::run;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use radiosity::formfactor::surfaces::surface_view_factors;
use radiosity::formfactor::{Estimator, FormFactorOptions};
use radiosity::pipeline::quality::Quality;
use radiosity::pipeline::{
    PipelineOptions, Solved, prepare, prepare_meshed, solve_meshed, solve_prepared_progressive,
};
use radiosity::render::RenderOptions;
use radiosity::scene::Scene;
use radiosity::shade::Shading;
use radiosity::solve::hierarchical::HierarchicalOptions;
use radiosity::solve::{SolveOptions, SolveReport, SolverKind, surface_radiosity};
use std::path::PathBuf;
use std::sync::Arc;

/// The solver names Python accepts: the command line's `--solver` values. A new solver is
/// one more line here.
const SOLVERS: &[(&str, SolverKind)] = &[
    ("jacobi", SolverKind::Jacobi),
    ("gauss-seidel", SolverKind::GaussSeidel),
    ("direct", SolverKind::Direct),
    ("progressive", SolverKind::Progressive),
    ("hierarchical", SolverKind::Hierarchical),
    ("auto", SolverKind::Auto),
];

/// The solution presets `solve(quality=...)` accepts: the command line's `--quality` values of
/// `solve`, `check` and `export`, with the same meaning (the core's [`Quality::solve_elements`]
/// and [`Quality::solve_refine`]).
const QUALITIES: &[(&str, Quality)] = &[
    ("draft", Quality::Draft),
    ("default", Quality::Default),
    ("high", Quality::High),
];

/// The form-factor estimator names: the command line's `--form-factors` values.
const ESTIMATORS: &[(&str, Estimator)] = &[
    ("contour", Estimator::Contour),
    ("monte-carlo", Estimator::MonteCarlo),
];

/// Looks `name` up in a name table, or says which names there are.
fn by_name<T: Copy>(py: Python<'_>, table: &[(&str, T)], what: &str, name: &str) -> PyResult<T> {
    table
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, value)| *value)
        .ok_or_else(|| {
            let names: Vec<&str> = table.iter().map(|(n, _)| *n).collect();
            invalid_option(
                py,
                format!("unknown {what} {name:?}"),
                format!("use one of: {}", names.join(", ")),
            )
        })
}

/// The names `solve(solver=...)` accepts, in the order of [`SOLVERS`].
#[pyfunction]
pub fn solver_names() -> Vec<&'static str> {
    SOLVERS.iter().map(|(n, _)| *n).collect()
}

/// The names `solve(quality=...)` accepts, in the order of [`QUALITIES`].
#[pyfunction]
pub fn quality_names() -> Vec<&'static str> {
    QUALITIES.iter().map(|(n, _)| *n).collect()
}

/// The base element count of a solution preset: what `solve` meshes a scene with when
/// `elements` is not given (the command line's default for `--elements` at that `--quality`).
#[pyfunction]
pub fn quality_elements(py: Python<'_>, quality: &str) -> PyResult<usize> {
    Ok(by_name(py, QUALITIES, "quality", quality)?.solve_elements())
}

fn form_factor_options(
    py: Python<'_>,
    estimator: &str,
    rays_per_pair: u32,
    emitter_rays_per_pair: u32,
    seed: u64,
) -> PyResult<FormFactorOptions> {
    Ok(FormFactorOptions {
        estimator: by_name(py, ESTIMATORS, "form-factor estimator", estimator)?,
        rays_per_pair,
        emitter_rays_per_pair,
        seed,
        enforce_reciprocity: true,
    })
}

/// Surface-to-surface view factors F[I, J] of the mesh's scene, occlusion included.
#[pyfunction]
#[pyo3(signature = (mesh, *, estimator = "contour", rays_per_pair = 4, emitter_rays_per_pair = 16, seed = 0, progress = None))]
pub fn view_factors<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyMesh>,
    estimator: &str,
    rays_per_pair: u32,
    emitter_rays_per_pair: u32,
    seed: u64,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mesh = mesh.get();
    let options = PipelineOptions {
        mesh: mesh.options,
        form_factors: form_factor_options(
            py,
            estimator,
            rays_per_pair,
            emitter_rays_per_pair,
            seed,
        )?,
        // Surface view factors are sums of the dense matrix's entries.
        solve: SolveOptions {
            solver: SolverKind::GaussSeidel,
            ..Default::default()
        },
        ..Default::default()
    };
    let scene: &Scene = &mesh.scene;
    let vf = run(py, progress, |monitor| {
        let mut prepared = prepare(scene, &options, monitor)?;
        let dense = prepared.dense(scene, monitor)?;
        Ok(surface_view_factors(scene, dense.mesh, dense.form_factors))
    })?;
    let n = vf.matrix.len();
    let flat: Vec<f64> = vf.matrix.into_iter().flatten().collect();
    PyArray1::from_vec(py, flat).reshape([n, n])
}

/// What the solve did: solver, sweeps, residuals, time.
#[pyclass(module = "radiosity._radiosity", name = "SolveReport", frozen)]
pub struct PySolveReport {
    report: SolveReport,
}

#[pymethods]
impl PySolveReport {
    /// The solver's name, as `solve(solver=...)` takes it.
    #[getter]
    fn solver(&self) -> &str {
        self.report.solver
    }
    /// Sweeps performed (0 for the direct solver; shots for progressive refinement).
    #[getter]
    fn iterations(&self) -> usize {
        self.report.iterations
    }
    /// Final relative residual ‖E − M·B‖₂ / ‖E‖₂, the largest over the colour channels.
    #[getter]
    fn residual(&self) -> f64 {
        self.report.residual
    }
    /// Relative residual before the first sweep and after each sweep, float64.
    #[getter]
    fn residuals<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.report.residual_history.clone())
    }
    /// The tolerance the solve stopped at (relative residual).
    #[getter]
    fn tolerance(&self) -> f64 {
        self.report.tolerance
    }
    /// Wall time of the solve in seconds.
    #[getter]
    fn seconds(&self) -> f64 {
        self.report.seconds
    }
    fn __repr__(&self) -> String {
        format!(
            "<radiosity.SolveReport {}: {} iterations, residual {:.3e}, {:.3} s>",
            self.report.solver, self.report.iterations, self.report.residual, self.report.seconds
        )
    }
}

/// A solved scene: radiosity per element and per vertex, ready to render from any camera.
#[pyclass(module = "radiosity._radiosity", name = "Solution", frozen)]
pub struct PySolution {
    pub(crate) scene: Arc<Scene>,
    mesh: Py<PyMesh>,
    pub(crate) solved: Solved,
}

/// Solves the radiosity equation B = E + ρ F B on the mesh.
///
/// `quality` (a name of [`QUALITIES`]) adds that preset's adaptive subdivision of the mesh, as
/// the command line's `--quality` does; `None` solves the mesh as it is.
#[pyfunction]
#[pyo3(signature = (mesh, *, quality = None, solver = "auto", tolerance = 1e-4, max_iterations = 10000, estimator = "contour", rays_per_pair = 4, emitter_rays_per_pair = 16, seed = 0, link_error = 0.01, shots = None, progress = None))]
#[allow(clippy::too_many_arguments)]
pub fn solve<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyMesh>,
    quality: Option<&str>,
    solver: &str,
    tolerance: f64,
    max_iterations: usize,
    estimator: &str,
    rays_per_pair: u32,
    emitter_rays_per_pair: u32,
    seed: u64,
    link_error: f64,
    shots: Option<i64>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<PySolution> {
    let inner = mesh.get();
    let options = PipelineOptions {
        mesh: inner.options,
        form_factors: form_factor_options(
            py,
            estimator,
            rays_per_pair,
            emitter_rays_per_pair,
            seed,
        )?,
        solve: SolveOptions {
            solver: by_name(py, SOLVERS, "solver", solver)?,
            tolerance,
            max_iterations,
        },
        hierarchical: HierarchicalOptions {
            link_error,
            ..Default::default()
        },
        // Adaptive subdivision is the solution preset's, as on the command line.
        refine: match quality {
            Some(name) => by_name(py, QUALITIES, "quality", name)?.solve_refine(),
            None => Default::default(),
        },
    };
    let scene = Arc::clone(&inner.scene);
    let solved = match shots {
        // Progressive refinement stopped after `shots` shots: an intermediate state.
        Some(shots) => {
            if options.solve.solver != SolverKind::Progressive {
                return Err(invalid_option(
                    py,
                    format!("shots stops progressive refinement, not the {solver:?} solver"),
                    "pass solver=\"progressive\", or leave out shots",
                ));
            }
            let shots = match usize::try_from(shots) {
                Ok(n) if n >= 1 => n,
                _ => {
                    return Err(invalid_option(
                        py,
                        format!("shots={shots} is below 1"),
                        "give shots=1 or more (a few hundred already give a useful image)",
                    ));
                }
            };
            run(py, progress, |monitor| {
                let prepared = prepare_meshed(&scene, (*inner.mesh).clone(), &options, monitor)?;
                solve_prepared_progressive(
                    &scene,
                    prepared,
                    &options.solve,
                    Some(shots),
                    None,
                    monitor,
                )
            })?
        }
        None => run(py, progress, |monitor| {
            solve_meshed(&scene, (*inner.mesh).clone(), &options, monitor)
        })?,
    };
    // Adaptive subdivision (the quality preset's) or the hierarchical solver's subdivision
    // below the mesh solved a finer mesh than the one given: the solution's mesh is that one,
    // so that its rows are the rows of `radiosity`.
    let mesh = if solved.prepared().mesh().elements.len() == inner.mesh.elements.len() {
        mesh.clone().unbind()
    } else {
        Py::new(
            py,
            PyMesh {
                scene: Arc::clone(&scene),
                options: inner.options,
                mesh: Arc::new(solved.prepared().mesh().clone()),
            },
        )?
    };
    Ok(PySolution {
        scene,
        mesh,
        solved,
    })
}

#[pymethods]
impl PySolution {
    /// Radiosity B of each element in W/m², shape (n_elements, 3) RGB, float64.
    #[getter]
    fn radiosity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows3(py, &self.solved.solution().radiosity)
    }

    /// True when progressive refinement stopped at `shots` before the tolerance: `render()`
    /// then shows `display_radiosity`, the light not yet shot as an ambient term.
    #[getter]
    fn is_intermediate(&self) -> bool {
        self.solved.is_intermediate()
    }

    /// What images show of each element in W/m², shape (n_elements, 3): `radiosity`, or for
    /// an intermediate state B_i + ρ_i · ambient (Cohen et al. 1988).
    #[getter]
    fn display_radiosity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows3(py, self.solved.shown_radiosity())
    }

    /// The ambient term R · Σ ΔB_i A_i / Σ A_i in W/m², shape (3,), of a solve with `shots`
    /// (R = 1 / (1 − ρ_avg), ΔB the unshot radiosity); None for other solves.
    #[getter]
    fn ambient<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.solved
            .progressive()
            .as_ref()
            .map(|state| PyArray1::from_vec(py, state.ambient.to_vec()))
    }

    /// Radiosity at each mesh vertex (docs/method.md's rules) in W/m², shape (n_vertices, 3), of
    /// what images show (`display_radiosity`).
    #[getter]
    fn vertex_radiosity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows3(py, self.solved.vertex_radiosity())
    }

    /// Area-averaged radiosity of the front of each surface in W/m², shape (n_surfaces, 3).
    #[getter]
    fn surface_radiosity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<[f64; 3]> = surface_radiosity(
            self.solved.prepared().mesh(),
            &self.solved.solution().radiosity,
        )
        .iter()
        .map(|s| s.front)
        .collect();
        rows3(py, &rows)
    }

    /// The solve report: solver, iterations, residuals, seconds.
    #[getter]
    fn report(&self) -> PySolveReport {
        PySolveReport {
            report: self.solved.solution().report.clone(),
        }
    }

    /// The mesh that was solved: the one given to `solve`, or the finer one that the quality
    /// preset's adaptive subdivision or the hierarchical solver's subdivision below the mesh
    /// (one round by default, as the CLI's `--subdivision-rounds`) made of it; element `i` of
    /// it is row `i` of `radiosity`.
    #[getter]
    fn mesh(&self, py: Python<'_>) -> Py<PyMesh> {
        self.mesh.clone_ref(py)
    }

    /// Wall time of each stage in seconds: mesh, bvh, form_factors, solve.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = self.solved.prepared().times();
        let dict = PyDict::new(py);
        dict.set_item("mesh", t.mesh)?;
        dict.set_item("bvh", t.bvh)?;
        dict.set_item("form_factors", t.form_factors)?;
        dict.set_item("solve", t.solve)?;
        Ok(dict)
    }

    /// Renders the solution: pixel radiance L = B/π in W/(m²·sr), shape (height, width, 3),
    /// float32, row 0 at the top.
    #[pyo3(signature = (camera = None, *, width = 512, height = 512, samples = 16, flat = false, seed = 0, progress = None))]
    #[allow(clippy::too_many_arguments)]
    fn render<'py>(
        &self,
        py: Python<'py>,
        camera: Option<&str>,
        width: usize,
        height: usize,
        samples: usize,
        flat: bool,
        seed: u64,
        progress: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let camera = self.scene.camera(camera).map_err(py_err(py))?;
        let options = RenderOptions {
            width,
            height,
            samples_per_pixel: samples,
            shading: if flat { Shading::Flat } else { Shading::Smooth },
            seed,
            // The solution interpolated, as `Solution.render` documents; the final gather of
            // the CLI's quality presets is not exposed to Python yet.
            final_gather: None,
        };
        options.validate().map_err(py_err(py))?;
        let solved = &self.solved;
        let image = run(py, progress, |monitor| {
            solved.render(&camera, &options, monitor)
        })?;
        let flat: Vec<f32> = image.pixels.iter().flatten().copied().collect();
        let array = PyArray1::from_vec(py, flat).reshape([image.height, image.width, 3])?;
        // A `radiosity.Image`: the same array, shown as a PNG in Jupyter.
        let class = py.import("radiosity._image")?.getattr("Image")?;
        array.call_method1("view", (class,))
    }

    /// Writes the meshed, solved scene: `.glb`, `.gltf` or `.ply`, by extension.
    fn export(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let (scene, solved) = (&self.scene, &self.solved);
        py.detach(|| radiosity::io::export::write_export(&path, scene, solved))
            .map_err(py_err(py))
    }

    /// The solution document as JSON text, the same document `radiosity solve -o` writes:
    /// per-surface area-averaged radiosity with the solve's reports.
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        radiosity::io::solution_file::SolutionDocument::new(&self.scene, &self.solved)
            .to_json()
            .map_err(py_err(py))
    }

    fn __repr__(&self) -> String {
        let r = &self.solved.solution().report;
        format!(
            "<radiosity.Solution of {:?}: {} elements, {} in {} iterations, residual {:.3e}>",
            self.scene.name,
            self.solved.prepared().mesh().elements.len(),
            r.solver,
            r.iterations,
            r.residual
        )
    }
}
