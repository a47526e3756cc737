#![warn(missing_docs)]
//! # radiosity
//!
//! Diffuse global illumination by the radiosity method, following `docs/method.md`:
//!
//! ```text
//! Scene ──> Mesh ──> FormFactors ──> Solution ──> vertex radiosity ──> Image
//! (JSON)   (elements)  (F_ij, with    (B = E + ρ F B,    (the method's   (L = B/π)
//!                      occlusion)      per channel)       vertex rules)
//! ```
//!
//! Each arrow is a function of its own, so a new camera re-renders without re-solving and
//! new materials re-solve without recomputing form factors:
//!
//! ```
//! use radiosity::prelude::*;
//!
//! let scene = radiosity::scene::builtin::cornell_box();
//! let options = PipelineOptions {
//!     mesh: MeshOptions { target_elements: 200, ..Default::default() },
//!     ..Default::default()
//! };
//! let solved = solve_scene(&scene, &options, Monitor::none())?;
//! let camera = scene.camera(None)?;
//! let image = solved.render(
//!     &camera,
//!     &RenderOptions { width: 32, height: 32, samples_per_pixel: 1, ..Default::default() },
//!     Monitor::none(),
//! )?;
//! assert_eq!(image.pixels.len(), 32 * 32);
//! # Ok::<(), radiosity::Error>(())
//! ```
//!
//! Units: lengths in metres inside the engine (scene files say their own unit), radiosity B
//! and emission E in W/m², pixel values are radiance L = B/π in W/(m²·sr).

// The stages in the order data flows; a module imports only from those above it
// (`scripts/check-layers.py` enforces it). See docs/architecture.md. Each has its own group
// so that rustfmt keeps this order.

// Foundations: progress and cancellation, the error type, memory guards.
pub mod progress;

pub mod error;

pub mod memory;

// Random numbers and sample points, seeded.
pub mod sampling;

// The validated scene.
pub mod scene;

// Elements, and the mechanics of refining them.
pub mod mesh;

// Ray casting.
pub mod accel;

// Direct light from point sources, suns and skies.
pub mod sources;

// Form factors with occlusion.
pub mod formfactor;

// The solvers, the hierarchical one included, and where to refine.
pub mod solve;

// The solution over the mesh: vertex radiosity and interpolation.
pub mod shade;

// View-dependent lighting: the final gather and the contact field.
pub mod light;

// Camera, film and the pixel loop.
pub mod render;

// The stages tied together, and the quality presets.
pub mod pipeline;

// The independent path tracer: per-surface error bars.
pub mod check;

// Files in and out.
pub mod io;

// Image comparison and benchmarks.
pub mod tools;

pub use error::{Error, Result};

/// The names most programs need.
pub mod prelude {
    pub use crate::accel::{Occluders, RayCaster, RayQuery, Visibility};
    pub use crate::error::{Error, Result};
    pub use crate::formfactor::{Estimator, FormFactorOptions, FormFactors, compute_form_factors};
    pub use crate::io::image_file::{Image, read_image, write_image};
    pub use crate::io::scene_file::{load_scene, parse_scene};
    pub use crate::mesh::{Mesh, MeshOptions};
    pub use crate::pipeline::quality::Quality;
    pub use crate::pipeline::{
        PipelineOptions, Prepared, Solved, prepare, solve_prepared, solve_scene,
    };
    pub use crate::progress::{CancelToken, Monitor, NoProgress, Progress};
    pub use crate::render::{FinalGather, RenderOptions};
    pub use crate::scene::{Camera, Scene};
    pub use crate::shade::Shading;
    pub use crate::solve::{SolveOptions, SolverKind};
}
