//! The one error type of the core library.
//!
//! Every variant says *where* (file, line, surface, material) and *how to fix it*, so that the
//! command-line program and the Python bindings can show the message as it is.

use std::path::PathBuf;

/// Result alias used throughout the core.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in the engine, with enough context to act on.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {action} failed: {source}. {fix}", path.display())]
    Io {
        path: PathBuf,
        /// What was being done: "reading the scene", "writing the image", ...
        action: &'static str,
        fix: &'static str,
        #[source]
        source: std::io::Error,
    },

    /// A scene file is not valid JSON or does not follow the schema.
    #[error(
        "{file}:{line}:{column}: {message}. Fix: correct the scene file at that line and column; docs/scene-format.md lists every field, its unit and its default"
    )]
    Parse {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },

    /// A scene parsed, but a value in it is unusable (a polygon, a material, a camera).
    #[error("{file}: {element}: {problem}. Fix: {fix}")]
    InvalidScene {
        file: String,
        /// The element at fault: `surface "floor"`, `material "red"`, `camera "default"`.
        element: String,
        problem: String,
        fix: String,
    },

    /// A request that cannot be met with the given options (an unknown camera, an image of zero size).
    #[error("{problem}. Fix: {fix}")]
    InvalidOption { problem: String, fix: String },

    /// The work would need more memory than is available.
    #[error("{what} would need {needed_bytes} bytes ({}), more than the {available_bytes} bytes ({}) it may use (half of the memory available). Fix: {fix}", human_bytes(*needed_bytes), human_bytes(*available_bytes))]
    OutOfMemory {
        what: String,
        needed_bytes: u64,
        available_bytes: u64,
        fix: String,
    },

    /// An image could not be encoded or decoded.
    #[error("{}: {message}", path.display())]
    Image { path: PathBuf, message: String },

    /// An iterative solver stopped at its iteration limit before reaching the tolerance.
    #[error(
        "the {solver} solver did not converge: relative residual {residual:.3e} after {iterations} sweeps, tolerance {tolerance:.1e}. Fix: {}",
        not_converged_fix(solver, *residual)
    )]
    NotConverged {
        solver: &'static str,
        iterations: usize,
        residual: f64,
        tolerance: f64,
    },

    /// A long stage was cancelled through its [`crate::progress::CancelToken`].
    #[error("cancelled during {stage}")]
    Cancelled { stage: &'static str },
}

/// Formats a byte count for people: `1.5 GiB`.
pub fn human_bytes(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut value = bytes as f64;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{bytes} B")
    } else {
        format!("{value:.1} {}", UNITS[unit])
    }
}

/// What to do about a solve that stopped short: a diverging one (residual infinite or grown
/// past 1) gains energy at each bounce, which a scene does when surfaces coincide (duplicate
/// polygons: each copy gathers all the light that reaches it, so rows of the form factors
/// sum past 1), and more sweeps only make it worse; the hierarchical solver bounds what every
/// element's links return (see `hierarchy::conserve`). A slow one needs more sweeps or a
/// looser tolerance, or Gauss-Seidel, which converges about twice as fast as Jacobi.
fn not_converged_fix(solver: &str, residual: f64) -> String {
    if !residual.is_finite() || residual > 1.0 {
        let other = if solver == "hierarchical" {
            ""
        } else {
            ", or use --solver hierarchical, which bounds the power each element's links return"
        };
        format!(
            "the iteration gains energy, as it does when surfaces coincide (duplicate \
             polygons, each gathering all the light that reaches it): remove the duplicates{other}"
        )
    } else if solver == "gauss-seidel" {
        "raise --max-iterations or loosen --tolerance".into()
    } else {
        "raise --max-iterations, loosen --tolerance, or use --solver gauss-seidel".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(solver: &'static str, residual: f64) -> String {
        Error::NotConverged {
            solver,
            iterations: 500,
            residual,
            tolerance: 1e-4,
        }
        .to_string()
    }

    #[test]
    fn a_diverging_solve_is_told_about_duplicates_not_more_sweeps() {
        // Dense Gauss-Seidel on the doubled shelf room ends "relative residual inf".
        let diverged = message("gauss-seidel", f64::INFINITY);
        assert!(diverged.contains("duplicate"), "{diverged}");
        assert!(diverged.contains("--solver hierarchical"), "{diverged}");
        assert!(!diverged.contains("--max-iterations"), "{diverged}");
        let hierarchical = message("hierarchical", 3.0);
        assert!(!hierarchical.contains("--solver"), "{hierarchical}");
    }

    #[test]
    fn a_slow_solve_is_told_to_sweep_more_and_not_to_use_its_own_solver() {
        let slow = message("gauss-seidel", 1e-3);
        assert!(slow.contains("--max-iterations"), "{slow}");
        assert!(!slow.contains("--solver gauss-seidel"), "{slow}");
        let jacobi = message("jacobi", 1e-3);
        assert!(jacobi.contains("--solver gauss-seidel"), "{jacobi}");
    }
}
