//! Form factors F_ij between elements, with occlusion.
//!
//! F_ij is the fraction of the power leaving element i that arrives at element j (docs/method.md).
//! Two estimators fill a dense n × n matrix, one row per element, rows in parallel:
//!
//! - [`Estimator::Contour`] (the default and accurate baseline): Lambert's exact contour
//!   formula from quadrature points on element i to element j, times the fraction of rays from
//!   those points to stratified points on j that are unblocked.
//! - [`Estimator::MonteCarlo`]: stratified area-to-area Monte Carlo of the double integral
//!   cos θ_i cos θ_j / (π r²) with a visibility ray per sample pair.
//!
//! Afterwards reciprocity A_i F_ij = A_j F_ji is enforced by averaging the two estimates of
//! the pair, and row sums Σ_j F_ij are reported.

pub mod analytic;
mod dense;
pub mod surfaces;

pub(crate) use dense::{ContourScratch, clear_between, contour_pair};
pub use dense::{FormFactors, check_dense_fits, compute_form_factors, dense_matrix_bytes};

/// Which estimator computes the element-to-element form factors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Estimator {
    /// Exact contour integral from quadrature points, times sampled visibility.
    Contour,
    /// Stratified area-to-area Monte Carlo.
    MonteCarlo,
}

crate::error::names!(Estimator, "form-factor estimator", {
    Contour => "contour",
    MonteCarlo => "monte-carlo",
});

/// Settings of the form-factor stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FormFactorOptions {
    /// Which estimator computes the factors.
    pub estimator: Estimator,
    /// Contour: the most visibility rays an element pair gets; pairs get rays in proportion
    /// to their form factor, at least one. Monte Carlo: sample pairs per element pair.
    pub rays_per_pair: u32,
    /// Visibility rays per pair when one of the two elements emits: penumbrae of direct light
    /// are what the eye sees, so they get more rays.
    pub emitter_rays_per_pair: u32,
    /// Seed of all random sampling; the same seed gives the same matrix on any thread count.
    pub seed: u64,
    /// Average A_i F_ij and A_j F_ji so that reciprocity holds exactly.
    pub enforce_reciprocity: bool,
}

impl Default for FormFactorOptions {
    fn default() -> Self {
        FormFactorOptions {
            estimator: Estimator::Contour,
            rays_per_pair: 4,
            emitter_rays_per_pair: 16,
            seed: 0,
            enforce_reciprocity: true,
        }
    }
}

/// The most rays or samples a pair may ask for: far beyond any useful accuracy, and small
/// enough that the per-pair buffers stay small.
pub const MAX_RAYS_PER_PAIR: u32 = 65_536;

impl FormFactorOptions {
    /// Checks the options before any work is done.
    pub fn validate(&self) -> crate::Result<()> {
        for (name, value) in [
            ("rays_per_pair", self.rays_per_pair),
            ("emitter_rays_per_pair", self.emitter_rays_per_pair),
        ] {
            if value == 0 || value > MAX_RAYS_PER_PAIR {
                return Err(crate::Error::InvalidOption {
                    problem: format!("`{name}={value}` is outside 1..={MAX_RAYS_PER_PAIR}"),
                    fix: "ask for between 1 and a few hundred rays per element pair".into(),
                });
            }
        }
        Ok(())
    }
}

/// What the form-factor stage did.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FormFactorReport {
    /// Estimator used: `contour` or `monte-carlo`.
    pub estimator: &'static str,
    /// Elements: the matrix is `elements` × `elements`.
    pub elements: usize,
    /// Wall time in seconds.
    pub seconds: f64,
    /// Visibility rays cast.
    pub rays: u64,
    /// Rays per second of wall time over the whole stage.
    pub rays_per_second: f64,
    /// Smallest, largest and mean Σ_j F_ij (1 for every row of a closed scene).
    pub row_sum_min: f64,
    /// Largest Σ_j F_ij over the rows.
    pub row_sum_max: f64,
    /// Mean Σ_j F_ij over the rows.
    pub row_sum_mean: f64,
    /// Largest |A_i F_ij − A_j F_ji| / (A_i F_ij + A_j F_ji) over pairs with F > 1e-4, before
    /// reciprocity was enforced.
    pub reciprocity_error_max: f64,
    /// Whether reciprocity was then enforced (it holds exactly when it was).
    pub reciprocity_enforced: bool,
    /// Bytes held by the matrix.
    pub matrix_bytes: u64,
}
