//! Scenes: loaded from a file, parsed from JSON text (a Python dict, dumped), or built in.

use crate::errors::py_err;
use crate::mesh::PyMesh;
use numpy::PyArray1;
use pyo3::prelude::*;
use radiosity::io::scene_file::{LoadOptions, load_scene_with, parse_scene_in_with};
use radiosity::mesh::MeshOptions;
use radiosity::scene::Scene;
use radiosity::scene::builtin::{BUILTIN_SCENES, builtin_scene as core_builtin};
use std::path::PathBuf;
use std::sync::Arc;

/// A validated scene: planar polygons with diffuse materials, and cameras, in metres.
#[pyclass(module = "radiosity._radiosity", name = "Scene", frozen)]
pub struct PyScene {
    pub scene: Arc<Scene>,
}

#[pymethods]
impl PyScene {
    /// Short name: the file stem, or the built-in scene's name.
    #[getter]
    fn name(&self) -> &str {
        &self.scene.name
    }

    /// Where the scene came from, as error messages name it.
    #[getter]
    fn source(&self) -> &str {
        &self.scene.source
    }

    /// Surface names in scene order: the rows and columns of `view_factors`.
    #[getter]
    fn surfaces(&self) -> Vec<String> {
        self.scene.surfaces.iter().map(|s| s.name.clone()).collect()
    }

    /// Area of each surface (one side) in m², in scene order.
    #[getter]
    fn surface_areas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let areas: Vec<f64> = self.scene.surfaces.iter().map(|s| s.polygon.area).collect();
        PyArray1::from_vec(py, areas)
    }

    /// Material names in scene order.
    #[getter]
    fn materials(&self) -> Vec<String> {
        self.scene
            .materials
            .iter()
            .map(|m| m.name.clone())
            .collect()
    }

    /// Camera names, sorted; `render(camera=None)` picks "default", else the first, else
    /// a camera framing the whole scene.
    #[getter]
    fn cameras(&self) -> Vec<String> {
        self.scene.cameras.keys().cloned().collect()
    }

    /// What was dropped or clamped while loading (degenerate faces, reflectances ≥ 1, ...).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.scene.warnings.clone()
    }

    /// Total area of all surfaces in m² (each surface once).
    #[getter]
    fn total_area(&self) -> f64 {
        self.scene.total_area()
    }

    /// Metres per unit of the scene description (0.001 for a scene in mm).
    #[getter]
    fn metres_per_unit(&self) -> f64 {
        self.scene.metres_per_unit
    }

    /// Subdivides every surface into elements of constant radiosity.
    ///
    /// `elements` is the target element count over the whole scene (the back sheet of a
    /// two-sided surface comes on top); `max_element_area` (m²) caps each element's area.
    #[pyo3(signature = (elements = MeshOptions::default().target_elements, max_element_area = None))]
    fn mesh(
        slf: &Bound<'_, Self>,
        elements: usize,
        max_element_area: Option<f64>,
    ) -> PyResult<PyMesh> {
        let options = MeshOptions {
            target_elements: elements,
            max_element_area,
        };
        PyMesh::build(slf.py(), Arc::clone(&slf.get().scene), options)
    }

    fn __repr__(&self) -> String {
        format!(
            "<radiosity.Scene {:?}: {} surfaces, {} materials, {} cameras, {:.4} m²>",
            self.scene.name,
            self.scene.surfaces.len(),
            self.scene.materials.len(),
            self.scene.cameras.len(),
            self.scene.total_area()
        )
    }
}

/// Reads and validates a scene file: JSON, or an `.obj`, `.gltf` or `.glb` on its own. The
/// files it names must lie in its folder unless `allow_outside_paths`.
#[pyfunction]
#[pyo3(signature = (path, units = None, allow_outside_paths = false))]
pub fn load_scene(
    py: Python<'_>,
    path: PathBuf,
    units: Option<String>,
    allow_outside_paths: bool,
) -> PyResult<PyScene> {
    let options = LoadOptions {
        mesh_units: units,
        allow_outside_paths,
    };
    let scene = py
        .detach(|| load_scene_with(&path, &options))
        .map_err(py_err(py))?;
    Ok(PyScene {
        scene: Arc::new(scene),
    })
}

/// Parses and validates scene JSON; mesh includes are relative to `base_dir` (none: refused)
/// and must lie in it unless `allow_outside_paths`.
#[pyfunction]
#[pyo3(signature = (json, name, source, base_dir = None, allow_outside_paths = false))]
pub fn parse_scene(
    py: Python<'_>,
    json: &str,
    name: &str,
    source: &str,
    base_dir: Option<PathBuf>,
    allow_outside_paths: bool,
) -> PyResult<PyScene> {
    let options = LoadOptions {
        allow_outside_paths,
        ..LoadOptions::default()
    };
    let scene = py
        .detach(|| parse_scene_in_with(json, name, source, base_dir.as_deref(), &options))
        .map_err(py_err(py))?;
    Ok(PyScene {
        scene: Arc::new(scene),
    })
}

/// The built-in scene called `name`, or `None`.
#[pyfunction]
pub fn builtin_scene(py: Python<'_>, name: &str) -> PyResult<Option<PyScene>> {
    match core_builtin(name) {
        None => Ok(None),
        Some(result) => Ok(Some(PyScene {
            scene: Arc::new(result.map_err(py_err(py))?),
        })),
    }
}

/// `(name, description)` of every built-in scene.
#[pyfunction]
pub fn builtin_scenes() -> Vec<(&'static str, &'static str)> {
    BUILTIN_SCENES
        .iter()
        .map(|b| (b.name, b.description))
        .collect()
}
