//! Meshes: the elements of constant radiosity, as numpy arrays.

use crate::errors::py_err;
use crate::rows3;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use radiosity::mesh::{Mesh, MeshOptions, Side};
use radiosity::scene::Scene;
use radiosity::solve::hierarchical::check_fits;
use std::sync::Arc;

/// A meshed scene: every surface subdivided into elements (triangles or quadrilaterals) of
/// constant radiosity. Element `i` is row `i` of every per-element array here and in
/// `Solution.radiosity`.
#[pyclass(module = "radiosity._radiosity", name = "Mesh", frozen)]
pub struct PyMesh {
    pub scene: Arc<Scene>,
    pub options: MeshOptions,
    pub mesh: Arc<Mesh>,
}

impl PyMesh {
    /// Meshes `scene`, refusing first a mesh that not even the hierarchical solver could
    /// hold (a dense solve checks its matrix when it is asked for).
    pub fn build(py: Python<'_>, scene: Arc<Scene>, options: MeshOptions) -> PyResult<PyMesh> {
        let mesh = py
            .detach(|| {
                let estimated = options.estimated_elements(&scene)?;
                check_fits(estimated, radiosity::memory::available_bytes())?;
                Mesh::build(&scene, &options)
            })
            .map_err(py_err(py))?;
        Ok(PyMesh {
            scene,
            options,
            mesh: Arc::new(mesh),
        })
    }
}

#[pymethods]
impl PyMesh {
    /// The scene this mesh subdivides.
    #[getter]
    fn scene(&self) -> crate::scene::PyScene {
        crate::scene::PyScene {
            scene: Arc::clone(&self.scene),
        }
    }

    /// Number of elements.
    #[getter]
    fn n_elements(&self) -> usize {
        self.mesh.elements.len()
    }

    /// Number of vertices.
    #[getter]
    fn n_vertices(&self) -> usize {
        self.mesh.vertices.len()
    }

    fn __len__(&self) -> usize {
        self.mesh.elements.len()
    }

    /// Element areas in m², shape (n_elements,), float64.
    #[getter]
    fn areas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.mesh.elements.iter().map(|e| e.area).collect())
    }

    /// Element centroids in metres, shape (n_elements, 3), float64.
    #[getter]
    fn centroids<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<[f64; 3]> = self
            .mesh
            .elements
            .iter()
            .map(|e| e.centroid.to_array())
            .collect();
        rows3(py, &rows)
    }

    /// Unit normals of the side each element emits and reflects from, shape (n_elements, 3).
    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<[f64; 3]> = self
            .mesh
            .elements
            .iter()
            .map(|e| e.normal.to_array())
            .collect();
        rows3(py, &rows)
    }

    /// Index into `Scene.surfaces` of each element's surface, shape (n_elements,), int64.
    #[getter]
    fn surface_index<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(
            py,
            self.mesh
                .elements
                .iter()
                .map(|e| i64::from(e.surface.0))
                .collect(),
        )
    }

    /// True for elements on the back side of a two-sided surface, shape (n_elements,), bool.
    #[getter]
    fn is_back<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_vec(
            py,
            self.mesh
                .elements
                .iter()
                .map(|e| e.side == Side::Back)
                .collect(),
        )
    }

    /// Vertex positions in metres, shape (n_vertices, 3), float64.
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<[f64; 3]> = self.mesh.vertices.iter().map(|v| v.to_array()).collect();
        rows3(py, &rows)
    }

    fn __repr__(&self) -> String {
        format!(
            "<radiosity.Mesh of {:?}: {} elements, {} vertices>",
            self.scene.name,
            self.mesh.elements.len(),
            self.mesh.vertices.len()
        )
    }
}
