//! Form factors, view factors, solves and renders: the long calls, each through [`run`].

use crate::errors::{invalid_option, py_err, to_py};
use crate::mesh::PyMesh;
use crate::rows3;
use crate::run::run;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use radiosity::error::UnknownName;
use radiosity::formfactor::FormFactorOptions;
use radiosity::formfactor::surfaces::surface_view_factors;
use radiosity::mesh::MeshOptions;
use radiosity::pipeline::irradiance::{IrradianceOptions, Receiver};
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

/// Parses an option enum's name with the core's `FromStr`, or says which names there are
/// (as an `OptionError`).
fn by_name<T: std::str::FromStr<Err = UnknownName>>(py: Python<'_>, name: &str) -> PyResult<T> {
    name.parse::<T>()
        .map_err(|unknown| to_py(py, unknown.into()))
}

/// The names `solve(solver=...)` accepts: the core's [`SolverKind::NAMES`], the command
/// line's `--solver` values.
#[pyfunction]
pub fn solver_names() -> Vec<&'static str> {
    SolverKind::NAMES.to_vec()
}

/// The names `solve(quality=...)` accepts: the core's [`Quality::NAMES`], the command line's
/// `--quality` values of `solve`, `check` and `export`, with the same meaning (the core's
/// [`Quality::solve_elements`] and [`Quality::solve_refine`]).
#[pyfunction]
pub fn quality_names() -> Vec<&'static str> {
    Quality::NAMES.to_vec()
}

/// The core's defaults of the options that the Python half (`radiosity/__init__.py`) also
/// takes, as module constants, so that its keyword defaults are these.
pub fn add_defaults(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let solve = SolveOptions::default();
    let form_factors = FormFactorOptions::default();
    module.add("DEFAULT_QUALITY", Quality::default().name())?;
    module.add("DEFAULT_SOLVER", solve.solver.name())?;
    module.add("DEFAULT_TOLERANCE", solve.tolerance)?;
    module.add("DEFAULT_MAX_ITERATIONS", solve.max_iterations)?;
    module.add("DEFAULT_ESTIMATOR", form_factors.estimator.name())?;
    module.add("DEFAULT_RAYS_PER_PAIR", form_factors.rays_per_pair)?;
    module.add(
        "DEFAULT_EMITTER_RAYS_PER_PAIR",
        form_factors.emitter_rays_per_pair,
    )?;
    module.add(
        "DEFAULT_LINK_ERROR",
        HierarchicalOptions::default().link_error,
    )?;
    module.add("DEFAULT_ELEMENTS", MeshOptions::default().target_elements)?;
    module.add(
        "DEFAULT_EXPOSURE",
        radiosity::io::image_file::DEFAULT_EXPOSURE,
    )?;
    module.add(
        "DEFAULT_TARGET_ERROR",
        radiosity::check::CheckOptions::default().target_relative_error,
    )?;
    Ok(())
}

/// The base element count of a solution preset: what `solve` meshes a scene with when
/// `elements` is not given (the command line's default for `--elements` at that `--quality`).
#[pyfunction]
pub fn quality_elements(py: Python<'_>, quality: &str) -> PyResult<usize> {
    Ok(by_name::<Quality>(py, quality)?.solve_elements())
}

fn form_factor_options(
    py: Python<'_>,
    estimator: &str,
    rays_per_pair: u32,
    emitter_rays_per_pair: u32,
    seed: u64,
) -> PyResult<FormFactorOptions> {
    Ok(FormFactorOptions {
        estimator: by_name(py, estimator)?,
        rays_per_pair,
        emitter_rays_per_pair,
        seed,
        enforce_reciprocity: true,
    })
}

/// Surface-to-surface view factors F[I, J] of the mesh's scene, occlusion included.
#[pyfunction]
#[pyo3(signature = (mesh, *, estimator = FormFactorOptions::default().estimator.name(), rays_per_pair = FormFactorOptions::default().rays_per_pair, emitter_rays_per_pair = FormFactorOptions::default().emitter_rays_per_pair, seed = FormFactorOptions::default().seed, progress = None))]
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
        let dense = prepared.dense_parts(scene, monitor)?;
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
    /// Senders whose form factors a dense solve scaled down so that no bounce could gain
    /// power (0 for sound factors; more hints at coincident or overlapping surfaces).
    #[getter]
    fn capped_senders(&self) -> usize {
        self.report.power_bound.map_or(0, |b| b.capped_senders)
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
/// `quality` (a name of [`Quality::NAMES`]) adds that preset's adaptive subdivision of the mesh, as
/// the command line's `--quality` does; `None` solves the mesh as it is.
#[pyfunction]
#[pyo3(signature = (mesh, *, quality = None, solver = SolveOptions::default().solver.name(), tolerance = SolveOptions::default().tolerance, max_iterations = SolveOptions::default().max_iterations, estimator = FormFactorOptions::default().estimator.name(), rays_per_pair = FormFactorOptions::default().rays_per_pair, emitter_rays_per_pair = FormFactorOptions::default().emitter_rays_per_pair, seed = FormFactorOptions::default().seed, link_error = HierarchicalOptions::default().link_error, shots = None, progress = None))]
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
            solver: by_name(py, solver)?,
            tolerance,
            max_iterations,
        },
        hierarchical: HierarchicalOptions {
            link_error,
            ..Default::default()
        },
        // Adaptive subdivision is the solution preset's, as on the command line.
        refine: match quality {
            Some(name) => by_name::<Quality>(py, name)?.solve_refine(),
            None => Default::default(),
        },
    };
    let scene = Arc::clone(&inner.scene);
    let solved = match shots {
        // Progressive refinement stopped after `shots` shots: an intermediate state.
        Some(shots) => {
            // A negative count, which the core's counts cannot hold, is refused here; the
            // rest (the solver, at least 1 shot) is the core's check, as on the command line,
            // before any work.
            let Ok(shots) = usize::try_from(shots) else {
                return Err(invalid_option(
                    py,
                    format!("shots={shots} is below 1"),
                    "give shots=1 or more (a few hundred already give a useful image)",
                ));
            };
            radiosity::solve::validate_progressive(options.solve.solver, Some(shots), None)
                .map_err(py_err(py))?;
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

impl PySolution {
    /// [`PySolution::irradiance`]'s values: points from scene units to metres, then the
    /// library's irradiance with progress and Ctrl-C.
    #[allow(clippy::too_many_arguments)]
    fn irradiance_values(
        &self,
        py: Python<'_>,
        points: Vec<[f64; 3]>,
        normal: [f64; 3],
        rays: u32,
        shadow_rays: u32,
        seed: u64,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Vec<[f64; 3]>> {
        let scale = self.scene.metres_per_unit;
        let normal = glam::DVec3::from_array(normal);
        let receivers: Vec<Receiver> = points
            .iter()
            .map(|p| Receiver {
                position: glam::DVec3::from_array(*p) * scale,
                normal,
            })
            .collect();
        let options = IrradianceOptions {
            shadow_rays,
            hemisphere_rays: rays,
            seed,
        };
        let (scene, solved) = (&self.scene, &self.solved);
        run(py, progress, |monitor| {
            solved.irradiance_at(scene, &receivers, &options, monitor)
        })
    }

    /// Each group's radiosity per element: the solved groups, or with one group the solution.
    fn per_group(&self, py: Python<'_>) -> PyResult<Vec<Vec<[f64; 3]>>> {
        if self.solved.is_intermediate() {
            return Err(invalid_option(
                py,
                "an intermediate progressive state has no light groups (it is one state of the \
                 whole scene)"
                    .into(),
                "solve to the tolerance (no `shots`) to relight by group",
            ));
        }
        Ok(match self.solved.groups() {
            Some(groups) => groups.radiosity.clone(),
            None => vec![self.solved.solution().radiosity.clone()],
        })
    }
}

/// Reads mix weights: a sequence (one per group) or a dict by group name (others stay 1), each
/// a number or an RGB triple.
fn group_weights(
    py: Python<'_>,
    names: &[String],
    weights: &Bound<'_, PyAny>,
) -> PyResult<Vec<[f64; 3]>> {
    let weight = |value: &Bound<'_, PyAny>| -> PyResult<[f64; 3]> {
        if let Ok(w) = value.extract::<f64>() {
            return Ok([w; 3]);
        }
        value.extract::<[f64; 3]>().map_err(|_| {
            invalid_option(
                py,
                format!("a light group's weight is {value}"),
                "give each weight as a number or as an RGB triple of numbers",
            )
        })
    };
    if let Ok(by_name) = weights.cast::<PyDict>() {
        let mut out = vec![[1.0; 3]; names.len()];
        for (key, value) in by_name.iter() {
            let key: String = key.extract()?;
            let Some(g) = names.iter().position(|n| *n == key) else {
                return Err(invalid_option(
                    py,
                    format!("there is no light group {key:?}"),
                    format!("use one of: {}", names.join(", ")),
                ));
            };
            out[g] = weight(&value)?;
        }
        return Ok(out);
    }
    weights
        .try_iter()?
        .map(|item| weight(&item?))
        .collect::<PyResult<Vec<_>>>()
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

    /// The scene's light groups, by name, in order: the emitters dimmed together (a
    /// `"group"` on an emitting material or surface; by default each emitting material).
    #[getter]
    fn groups(&self) -> Vec<String> {
        self.scene.light_groups().names
    }

    /// Each light group's own radiosity per element in W/m², shape (n_groups, n_elements, 3):
    /// the solve with only that group's emitters on. With one group, the solution itself.
    /// Raises for an intermediate progressive state, which is one state of the whole scene.
    #[getter]
    fn group_radiosity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray3<f64>>> {
        let per_group = self.per_group(py)?;
        let elements = self.solved.prepared().mesh().len();
        let flat: Vec<f64> = per_group.iter().flatten().flatten().copied().collect();
        PyArray1::from_vec(py, flat).reshape([per_group.len(), elements, 3])
    }

    /// Radiosity per element in W/m², shape (n_elements, 3), with each light group's emission
    /// scaled by its weight: B = Σ_g w_g B_g, no new solve (the equation is linear in E).
    /// `weights`: one per group, in `groups` order, or a dict by group name (groups it leaves
    /// out stay at 1); a weight is a number or an RGB triple (a dimmer times a colour).
    fn mix<'py>(
        &self,
        py: Python<'py>,
        weights: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let names = self.scene.light_groups().names;
        let weights = group_weights(py, &names, weights)?;
        let mixed = match self.solved.groups() {
            Some(groups) => groups.mix(&weights).map_err(py_err(py))?,
            None => {
                let one = radiosity::solve::groups::GroupSolutions {
                    names,
                    radiosity: self.per_group(py)?,
                    iterations: Vec::new(),
                    seconds: 0.0,
                };
                one.mix(&weights).map_err(py_err(py))?
            }
        };
        rows3(py, &mixed)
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
        dict.set_item("direct_light", t.direct_light)?;
        Ok(dict)
    }

    /// Renders the solution: pixel radiance L = B/π in W/(m²·sr), shape (height, width, 3),
    /// float32, row 0 at the top.
    #[pyo3(signature = (camera = None, *, width = RenderOptions::default().width, height = RenderOptions::default().height, samples = RenderOptions::default().samples_per_pixel, flat = false, seed = RenderOptions::default().seed, progress = None))]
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
            shading: Shading::from_flat_flag(flat),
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
    /// per-surface area-averaged radiosity with the solve's reports; with `photometric`,
    /// each surface's luminance (cd/m²) and illuminance (lux) too (`solve --photometric`).
    #[pyo3(signature = (*, photometric = false))]
    fn to_json(&self, py: Python<'_>, photometric: bool) -> PyResult<String> {
        let mut document =
            radiosity::io::solution_file::SolutionDocument::new(&self.scene, &self.solved);
        if photometric {
            document = document.with_photometry(&self.scene, &self.solved);
        }
        document.to_json().map_err(py_err(py))
    }

    /// Irradiance in W/m² per channel, shape (n, 3), at `points` (in the scene's units),
    /// each receiving light on the side `normal` faces: direct light exact, interreflected
    /// light and the sky gathered with `rays` cosine-weighted rays per point.
    #[pyo3(signature = (points, *, normal = [0.0, 1.0, 0.0], rays = IrradianceOptions::default().hemisphere_rays, shadow_rays = IrradianceOptions::default().shadow_rays, seed = 0, progress = None))]
    #[allow(clippy::too_many_arguments)]
    fn irradiance<'py>(
        &self,
        py: Python<'py>,
        points: Vec<[f64; 3]>,
        normal: [f64; 3],
        rays: u32,
        shadow_rays: u32,
        seed: u64,
        progress: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let values =
            self.irradiance_values(py, points, normal, rays, shadow_rays, seed, progress)?;
        rows3(py, &values)
    }

    /// Illuminance in lux, shape (n,), at `points` (scene units) facing `normal`: 683 lm/W
    /// times the Rec. 709 luminance of [`Solution.irradiance`].
    #[pyo3(signature = (points, *, normal = [0.0, 1.0, 0.0], rays = IrradianceOptions::default().hemisphere_rays, shadow_rays = IrradianceOptions::default().shadow_rays, seed = 0, progress = None))]
    #[allow(clippy::too_many_arguments)]
    fn illuminance<'py>(
        &self,
        py: Python<'py>,
        points: Vec<[f64; 3]>,
        normal: [f64; 3],
        rays: u32,
        shadow_rays: u32,
        seed: u64,
        progress: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let values =
            self.irradiance_values(py, points, normal, rays, shadow_rays, seed, progress)?;
        let lux: Vec<f64> = values
            .iter()
            .map(|e| radiosity::scene::lights::photometric(*e))
            .collect();
        Ok(PyArray1::from_vec(py, lux))
    }

    /// The scene's lights that are not surfaces: name, type, group, and luminous flux in
    /// lumens (`flux_lm`, None for the sun and sky; `stated_flux_lm` a luminaire's file's).
    #[getter]
    fn lights<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        use radiosity::scene::lights::LightKind;
        self.scene
            .lights
            .iter()
            .map(|l| {
                let dict = PyDict::new(py);
                dict.set_item("name", &l.name)?;
                dict.set_item(
                    "type",
                    match l.kind {
                        LightKind::Point { .. } => "point",
                        LightKind::Sun { .. } => "sun",
                        LightKind::Sky(_) => "sky",
                    },
                )?;
                dict.set_item("group", &l.group)?;
                dict.set_item("flux_lm", l.flux_lm)?;
                dict.set_item("stated_flux_lm", l.stated_flux_lm)?;
                Ok(dict)
            })
            .collect()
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
