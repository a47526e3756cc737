//! `radiosity._radiosity`: the compiled half of the `radiosity` Python package.
//!
//! Thin bindings over the core crate, one file per core module: scenes, meshes, form factors
//! and solves, images. The Python half (`python/radiosity/`) accepts paths and dicts
//! wherever a scene is wanted and wraps images for Jupyter; the exception classes are there
//! too, and [`errors`] maps the core's error type onto them once.

mod check;
mod errors;
mod image;
mod mesh;
mod run;
mod scene;
mod solve;

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

/// A (rows, 3) float64 array from rows of three.
pub(crate) fn rows3<'py>(
    py: Python<'py>,
    rows: &[[f64; 3]],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    PyArray1::from_vec(py, flat).reshape([rows.len(), 3])
}

#[pymodule]
fn _radiosity(module: &Bound<'_, PyModule>) -> PyResult<()> {
    run::remember_import_pid();
    module.add_class::<scene::PyScene>()?;
    module.add_class::<mesh::PyMesh>()?;
    module.add_class::<solve::PySolution>()?;
    module.add_class::<solve::PySolveReport>()?;
    module.add_function(wrap_pyfunction!(scene::load_scene, module)?)?;
    module.add_function(wrap_pyfunction!(scene::parse_scene, module)?)?;
    module.add_function(wrap_pyfunction!(scene::builtin_scene, module)?)?;
    module.add_function(wrap_pyfunction!(scene::builtin_scenes, module)?)?;
    module.add_function(wrap_pyfunction!(solve::view_factors, module)?)?;
    module.add_function(wrap_pyfunction!(solve::solve, module)?)?;
    module.add_function(wrap_pyfunction!(check::check, module)?)?;
    module.add_function(wrap_pyfunction!(solve::solver_names, module)?)?;
    module.add_function(wrap_pyfunction!(solve::quality_names, module)?)?;
    module.add_function(wrap_pyfunction!(solve::quality_elements, module)?)?;
    module.add_function(wrap_pyfunction!(image::write_image, module)?)?;
    module.add_function(wrap_pyfunction!(image::read_image, module)?)?;
    module.add_function(wrap_pyfunction!(image::encode_png, module)?)?;
    solve::add_defaults(module)?;
    module.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
