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
        /// The file.
        path: PathBuf,
        /// What was being done: "reading the scene", "writing the image", ...
        action: &'static str,
        /// What the user can do about it.
        fix: &'static str,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },

    /// A scene file is not valid JSON or does not follow the schema.
    #[error(
        "{file}:{line}:{column}: {message}. Fix: correct the scene file at that line and column; docs/scene-format.md lists every field, its unit and its default"
    )]
    Parse {
        /// The scene file (or the name a scene string was given).
        file: String,
        /// 1-based line of the fault.
        line: usize,
        /// 1-based column of the fault.
        column: usize,
        /// What is wrong there, without the position.
        message: String,
    },

    /// A scene parsed, but a value in it is unusable (a polygon, a material, a camera).
    #[error("{file}: {element}: {problem}. Fix: {fix}")]
    InvalidScene {
        /// The scene or mesh file.
        file: String,
        /// The element at fault: `surface "floor"`, `material "red"`, `camera "default"`.
        element: String,
        /// What is wrong with it, as a sentence without its full stop.
        problem: String,
        /// What the user can do about it.
        fix: String,
    },

    /// A request that cannot be met with the given options (an unknown camera, an image of zero size).
    #[error("{problem}. Fix: {fix}")]
    InvalidOption {
        /// What was asked for and why it cannot be met.
        problem: String,
        /// What to ask for instead; option names are marked up as in [`OPTION_NAMES`] and
        /// spelled by the CLI and Python each their way ([`render_options`]).
        fix: String,
    },

    /// The work would need more memory than is available.
    #[error("{what} would need {needed_bytes} bytes ({}), more than the {available_bytes} bytes ({}) it may use (half of the memory available). Fix: {fix}", human_bytes(*needed_bytes), human_bytes(*available_bytes))]
    OutOfMemory {
        /// The allocation refused: "a dense form-factor matrix of 40 000 elements", ...
        what: String,
        /// Bytes it would need.
        needed_bytes: u64,
        /// Bytes it may use: half of what the machine has available.
        available_bytes: u64,
        /// What to change so that it fits.
        fix: String,
    },

    /// An image could not be encoded or decoded.
    #[error("{}: {message}", path.display())]
    Image {
        /// The image file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },

    /// An iterative solver stopped at its iteration limit before reaching the tolerance.
    #[error(
        "the {solver} solver did not converge: relative residual {residual:.3e} after {iterations} {}, tolerance {tolerance:.1e}. Fix: {}",
        if *solver == "progressive" { "shots" } else { "sweeps" },
        not_converged_fix(solver, *residual)
    )]
    NotConverged {
        /// The solver's name (`gauss-seidel`, ...).
        solver: &'static str,
        /// Sweeps (or shots) done.
        iterations: usize,
        /// The relative residual reached (infinite if the iteration diverged).
        residual: f64,
        /// The relative residual asked for.
        tolerance: f64,
    },

    /// A long stage was cancelled through its [`crate::progress::CancelToken`].
    #[error("cancelled during {stage}")]
    Cancelled {
        /// The stage that was running: "form factors", "render", ...
        stage: &'static str,
    },
}

/// A name that none of an option enum's names matches: says which names there are. As an
/// [`Error`] it is an [`Error::InvalidOption`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} {name:?}; use one of: {}", accepted.join(", "))]
pub struct UnknownName {
    /// What was named: "solver", "quality", "form-factor estimator".
    pub what: &'static str,
    /// The name given.
    pub name: String,
    /// The names accepted, in their enum's order.
    pub accepted: &'static [&'static str],
}

impl From<UnknownName> for Error {
    fn from(unknown: UnknownName) -> Self {
        Error::InvalidOption {
            problem: format!("unknown {} {:?}", unknown.what, unknown.name),
            fix: format!("use one of: {}", unknown.accepted.join(", ")),
        }
    }
}

/// The one list of an option enum's names, which the command line and the Python bindings
/// accept: `ALL` and `NAMES` (in the same order), `name`, `Display` and `FromStr` (whose error,
/// [`UnknownName`], lists the names).
macro_rules! names {
    ($ty:ident, $what:literal, { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $ty {
            /// Every value, in the order of [`Self::NAMES`].
            pub const ALL: &'static [$ty] = &[$($ty::$variant),+];
            /// The names the values are given by, on the command line and in Python.
            pub const NAMES: &'static [&'static str] = &[$($name),+];

            /// The value's name, as the command line and Python take it.
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $ty {
            type Err = $crate::error::UnknownName;

            fn from_str(name: &str) -> Result<Self, Self::Err> {
                match name {
                    $($name => Ok($ty::$variant),)+
                    _ => Err($crate::error::UnknownName {
                        what: $what,
                        name: name.to_string(),
                        accepted: Self::NAMES,
                    }),
                }
            }
        }
    };
}
pub(crate) use names;

/// The options that the core's messages name, by their Python keyword (the command-line flag
/// with `_` for `-`). A message names one as `` `max_iterations` ``, or with a value as
/// `` `solver=gauss-seidel` ``; [`render_options`] spells it for the command line or for
/// Python, and the message as it is (its `Display`) says neither's spelling.
pub const OPTION_NAMES: &[&str] = &[
    "camera",
    "elements",
    "emitter_rays_per_pair",
    "every",
    "height",
    "link_error",
    "max_iterations",
    "progress_images",
    "rays_per_pair",
    "samples",
    "shots",
    "solver",
    "tolerance",
    "width",
];

/// Whose spelling of the options a message should use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OptionStyle {
    /// `--max-iterations`, `--solver gauss-seidel`.
    CommandLine,
    /// `max_iterations=`, `solver="gauss-seidel"`.
    Python,
}

/// `message` with every option it names (see [`OPTION_NAMES`]) spelt in `style`; other text,
/// backquoted or not, stays as it is.
pub fn render_options(message: &str, style: OptionStyle) -> String {
    let mut out = String::with_capacity(message.len() + 16);
    let mut rest = message;
    while let Some(start) = rest.find('`') {
        let after = &rest[start + 1..];
        let Some(end) = after.find('`') else {
            break;
        };
        let quoted = &after[..end];
        let (name, value) = match quoted.split_once('=') {
            Some((name, value)) => (name, Some(value)),
            None => (quoted, None),
        };
        if !OPTION_NAMES.contains(&name) {
            out.push_str(&rest[..start + 1 + end + 1]);
            rest = &after[end + 1..];
            continue;
        }
        out.push_str(&rest[..start]);
        match style {
            OptionStyle::CommandLine => {
                out.push_str("--");
                out.push_str(&name.replace('_', "-"));
                if let Some(value) = value {
                    out.push(' ');
                    out.push_str(value);
                }
            }
            OptionStyle::Python => {
                out.push_str(name);
                out.push('=');
                match value {
                    // A name (`solver="gauss-seidel"`) is a string; a number or a
                    // placeholder (`elements=N`) is not.
                    Some(value) if value.chars().any(|c| c.is_ascii_lowercase()) => {
                        out.push('"');
                        out.push_str(value);
                        out.push('"');
                    }
                    Some(value) => out.push_str(value),
                    None => {}
                }
            }
        }
        rest = &after[end + 1..];
    }
    out.push_str(rest);
    out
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
            ", or use `solver=hierarchical`, which bounds the power each element's links return"
        };
        format!(
            "the iteration gains energy, as it does when surfaces coincide (duplicate \
             polygons, each gathering all the light that reaches it): remove the duplicates{other}"
        )
    } else if solver == "gauss-seidel" || solver == "hierarchical" {
        // Gauss-Seidel is the fastest of the iterations; the hierarchy's sweeps are over its
        // links, and a dense solver instead would need the matrix it avoids.
        "raise `max_iterations` or loosen `tolerance`".into()
    } else if solver == "progressive" {
        // `max_iterations` counts rounds of one shot per element.
        "raise `max_iterations` (each allows one more shot per element), loosen `tolerance`, \
         or use `solver=gauss-seidel`, which solves the same matrix in fewer steps"
            .into()
    } else {
        "raise `max_iterations`, loosen `tolerance`, or use `solver=gauss-seidel`".into()
    }
}

#[cfg(test)]
/// Test support: every name of `T` round-trips through `Display` and `FromStr`, the names are distinct,
/// and an unknown name's error lists them all.
pub(crate) fn names_round_trip<T>(all: &[T], names: &[&str])
where
    T: std::str::FromStr<Err = UnknownName> + std::fmt::Display + PartialEq + std::fmt::Debug,
{
    assert_eq!(all.len(), names.len());
    for (value, name) in all.iter().zip(names) {
        assert_eq!(value.to_string(), *name);
        assert_eq!(name.parse::<T>().as_ref(), Ok(value));
    }
    let mut distinct = names.to_vec();
    distinct.sort();
    distinct.dedup();
    assert_eq!(distinct.len(), names.len(), "{names:?}");
    let unknown = "no-such-name".parse::<T>().unwrap_err();
    assert_eq!(unknown.accepted, names);
    let message = unknown.to_string();
    let option = Error::from(unknown).to_string();
    for name in names {
        assert!(message.contains(name), "{message}");
        assert!(option.contains(name), "{option}");
    }
    assert!(option.contains("\"no-such-name\""), "{option}");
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
        assert!(diverged.contains("`solver=hierarchical`"), "{diverged}");
        assert!(!diverged.contains("max_iterations"), "{diverged}");
        let hierarchical = message("hierarchical", 3.0);
        assert!(!hierarchical.contains("solver="), "{hierarchical}");
    }

    #[test]
    fn a_slow_solve_is_told_to_sweep_more_and_not_to_use_its_own_solver() {
        let slow = message("gauss-seidel", 1e-3);
        assert!(slow.contains("`max_iterations`"), "{slow}");
        assert!(!slow.contains("gauss-seidel`"), "{slow}");
        // The hierarchy is not told to use a dense solver (or its own).
        let hierarchical = message("hierarchical", 1e-3);
        assert!(hierarchical.contains("`max_iterations`"), "{hierarchical}");
        assert!(!hierarchical.contains("solver="), "{hierarchical}");
        // Progressive refinement counts shots, not sweeps.
        let progressive = message("progressive", 1e-3);
        assert!(progressive.contains("after 500 shots"), "{progressive}");
        assert!(
            progressive.contains("one more shot per element"),
            "{progressive}"
        );
        assert!(
            !progressive.contains("`solver=progressive`"),
            "{progressive}"
        );
        assert!(message("jacobi", 1e-3).contains("after 500 sweeps"));
        let jacobi = message("jacobi", 1e-3);
        assert!(jacobi.contains("`solver=gauss-seidel`"), "{jacobi}");
        // The core names no command-line flag; the front ends spell the options.
        assert!(!jacobi.contains("--"), "{jacobi}");
        assert!(
            render_options(&jacobi, OptionStyle::CommandLine).ends_with(
                "Fix: raise --max-iterations, loosen --tolerance, or use --solver gauss-seidel"
            ),
            "{jacobi}"
        );
        assert!(
            render_options(&jacobi, OptionStyle::Python).ends_with(
                "Fix: raise max_iterations=, loosen tolerance=, or use solver=\"gauss-seidel\""
            ),
            "{jacobi}"
        );
    }

    #[test]
    fn options_are_spelt_for_the_command_line_and_for_python() {
        let message = "use `solver=gauss-seidel`, or fewer `elements` (`elements=N`, \
                       `rays_per_pair=0`); `radiosity scenes` and `not_an_option` stay";
        assert_eq!(
            render_options(message, OptionStyle::CommandLine),
            "use --solver gauss-seidel, or fewer --elements (--elements N, --rays-per-pair 0); \
             `radiosity scenes` and `not_an_option` stay"
        );
        assert_eq!(
            render_options(message, OptionStyle::Python),
            "use solver=\"gauss-seidel\", or fewer elements= (elements=N, rays_per_pair=0); \
             `radiosity scenes` and `not_an_option` stay"
        );
        assert_eq!(render_options("a ` b", OptionStyle::Python), "a ` b");
    }
}
