//! `check`: the core's independent path tracer against a solution, as a JSON document that
//! the Python half turns into a typed dict (the same document `radiosity check --json`
//! prints, so the two cannot drift apart).

use crate::errors::py_err;
use crate::run::run;
use crate::solve::PySolution;
use pyo3::prelude::*;
use radiosity::check::CheckOptions;

/// Path traces every surface of the solution's scene and reports each one's area-averaged
/// radiosity with a standard error against the solution: a JSON string.
#[pyfunction]
#[pyo3(signature = (solution, *, samples = None, target_error = CheckOptions::default().target_relative_error, seed = CheckOptions::default().seed, progress = None))]
pub fn check<'py>(
    py: Python<'py>,
    solution: &Bound<'py, PySolution>,
    samples: Option<usize>,
    target_error: f64,
    seed: u64,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<String> {
    let options = CheckOptions {
        samples,
        target_relative_error: target_error,
        seed,
    };
    options.validate().map_err(py_err(py))?;
    let solution = solution.get();
    let (scene, solved) = (&*solution.scene, &solution.solved);
    let report = run(py, progress, |monitor| {
        radiosity::check::check(scene, solved, &options, monitor)
    })?;
    serde_json::to_string(&report).map_err(|e| {
        pyo3::exceptions::PyRuntimeError::new_err(format!(
            "internal error in the radiosity engine (please report it): the check report did \
             not serialise: {e}"
        ))
    })
}
