//! The one mapping from the core's [`radiosity::Error`] to the Python exception hierarchy.
//!
//! The classes live in `radiosity/_errors.py` (so that they can also derive from the matching
//! built-in exceptions: `OSError`, `ValueError`, `MemoryError`); the message is the core's
//! own, naming the file, the element at fault and the fix, with the options it names spelt
//! as Python's keywords (`max_iterations=`, not the command line's `--max-iterations`).

use pyo3::prelude::*;
use radiosity::Error;
use radiosity::error::{OptionStyle, render_options};

/// The Python class of each core error.
fn class_name(error: &Error) -> &'static str {
    match error {
        Error::Io { .. } => "FileError",
        Error::Parse { .. } | Error::InvalidScene { .. } => "SceneError",
        Error::InvalidOption { .. } => "OptionError",
        Error::OutOfMemory { .. } => "MemoryLimitError",
        Error::Image { .. } => "ImageError",
        Error::NotConverged { .. } => "ConvergenceError",
        Error::Cancelled { .. } => "CancelledError",
    }
}

/// The Python exception for a core error.
pub fn to_py(py: Python<'_>, error: Error) -> PyErr {
    // The core names options as `max_iterations`: spelt here as the keywords.
    let message = render_options(&error.to_string(), OptionStyle::Python);
    let exception = py
        .import("radiosity._errors")
        .and_then(|module| module.getattr(class_name(&error)))
        .and_then(|class| class.call1((message,)));
    match exception {
        Ok(value) => PyErr::from_value(value),
        // Only if the package is broken: report that instead.
        Err(import_error) => import_error,
    }
}

/// An [`Error::InvalidOption`] as a Python `OptionError`.
pub fn invalid_option(py: Python<'_>, problem: String, fix: impl Into<String>) -> PyErr {
    to_py(
        py,
        Error::InvalidOption {
            problem,
            fix: fix.into(),
        },
    )
}

/// Converts core results at the boundary: `result.map_err(py_err(py))?`.
pub fn py_err(py: Python<'_>) -> impl Fn(Error) -> PyErr + '_ {
    move |error| to_py(py, error)
}
