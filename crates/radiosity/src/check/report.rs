//! The check's report: per surface the solved against the path-traced radiosity, and totals.

use super::{BATCHES, CheckOptions, Estimate, PILOT_POINTS};
use crate::pipeline::Solved;
use crate::scene::{Scene, SurfaceId};

/// How many of the worst surfaces the summary lists.
pub const WORST_LISTED: usize = 5;

/// Relative size below which a difference between solved and estimated radiosity is taken as
/// rounding (two area averages of the same exact value, a pure emitter's, differ by about
/// 1e-16), so that it reads as zero rather than as an infinite z-score.
const ROUNDING: f64 = 1e-12;

/// What the scalar columns (`solved_sum`, `estimate_sum`, ...) are, for readers of the JSON.
pub const SCALAR: &str = "sum of the R, G and B channels, W/m^2";

/// The check of one solved scene: every surface, then the totals. Serialised as the JSON of
/// `radiosity check` and the `"check"` key of `radiosity solve --check`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CheckReport {
    /// Name of the scene.
    pub scene: String,
    /// The estimator, in words, with its references.
    pub method: &'static str,
    /// What the `*_sum` fields are.
    pub scalar: &'static str,
    /// Seed of all the check's random draws.
    pub seed: u64,
    /// Batches per surface that each standard error comes from.
    pub batches: usize,
    /// The fixed points per surface asked for, if any.
    pub samples_per_surface: Option<usize>,
    /// The relative standard error the pilot sized each surface for (`None` with fixed
    /// samples).
    pub target_relative_error: Option<f64>,
    /// Elements of the solved mesh.
    pub elements: usize,
    /// Every surface, in the scene's order.
    pub surfaces: Vec<SurfaceCheck>,
    /// Totals over all surfaces.
    pub summary: CheckSummary,
}

/// One surface: its solved and its path-traced area-averaged radiosity (W/m², over every side
/// the solve meshed for it: one for a one-sided surface), the estimate's standard error, and
/// their difference.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SurfaceCheck {
    /// Name of the surface.
    pub name: String,
    /// Geometric area, one side (m²), as `radiosity solve` reports it.
    pub area: f64,
    /// 1, or 2 for a two-sided surface (whose values average both sides).
    pub sides: usize,
    /// Area-averaged radiosity of the solution, per channel and summed.
    pub solved: [f64; 3],
    /// Sum of `solved` over the channels.
    pub solved_sum: f64,
    /// The path tracer's estimate and its standard error, per channel and of the sum.
    pub estimate: [f64; 3],
    /// Sum of `estimate` over the channels.
    pub estimate_sum: f64,
    /// Standard error of `estimate`, per channel.
    pub standard_error: [f64; 3],
    /// Standard error of `estimate_sum`.
    pub standard_error_sum: f64,
    /// (solved − estimate) / estimate of the sums; 0 when both are 0 (black or unlit), `None`
    /// (JSON null) when only the estimate is 0.
    pub relative_difference: Option<f64>,
    /// (solved − estimate) / standard error of the sums; 0 when they agree to rounding,
    /// `None` when they differ and the estimate is exact (standard error 0).
    pub z: Option<f64>,
    /// Points the estimate drew (all batches; the pilot's not included).
    pub samples: usize,
}

/// The totals over all surfaces.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CheckSummary {
    /// Surfaces checked.
    pub surfaces: usize,
    /// Σ area·|relative difference| / Σ area over the surfaces with a positive estimate (the
    /// black and unlit ones, exactly 0 in both, would only dilute it).
    pub area_weighted_mean_abs_relative_difference: f64,
    /// Σ area·|solved − estimate| / Σ area·estimate over the surfaces that emit nothing: the
    /// relative error of the power they reflect, to which dark surfaces (whose relative
    /// differences can be huge on tiny values, a leak of 1e-5 W/m² into a hidden face)
    /// contribute only in proportion to their light.
    pub power_weighted_mean_abs_relative_difference: f64,
    /// Σ area·standard error / Σ area·estimate over the same surfaces: the noise that the
    /// mean above contains. A solve exact on every surface would still show about 0.8 of
    /// this (the mean |x| of a normal variable is √(2/π) ≈ 0.8 of its standard deviation),
    /// so only a mean well above that is the solve's error.
    pub power_weighted_mean_relative_standard_error: f64,
    /// The surfaces with the largest |relative difference|, worst first.
    pub worst: Vec<WorstSurface>,
    /// Surfaces whose solution is more than 3 standard errors from the estimate (|z| > 3, or
    /// z undefined): about 0.3 % of them by chance alone if the solve were exact.
    pub beyond_3_standard_errors: usize,
    /// Points drawn over all surfaces, the pilot's included, and the pilot's alone.
    pub samples: usize,
    /// Points drawn by the pilot runs (0 with fixed samples).
    pub pilot_samples: usize,
    /// Wall time of the check (not the solve), seconds.
    pub seconds: f64,
}

/// One of the surfaces with the largest |relative difference| ([`CheckSummary::worst`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WorstSurface {
    /// Name of the surface.
    pub name: String,
    /// `None` (JSON null) where the estimate is exactly 0 and the solution is not.
    pub relative_difference: Option<f64>,
    /// (solved − estimate) / standard error of the sums, as in [`SurfaceCheck::z`].
    pub z: Option<f64>,
}

const METHOD: &str = "path tracing of the meshed geometry (Kajiya 1986): per point, direct \
light from each emitter as its analytic form factor times the visibility of kernel-distributed \
points, indirect light by cosine-weighted paths with Russian roulette (Arvo & Kirk 1990); \
standard errors by batch means; reads the geometry and materials only, nothing of the solution";

impl CheckReport {
    /// The report of `estimates` (one per surface, in scene order) against `solved`.
    pub fn new(
        scene: &Scene,
        solved: &Solved,
        options: &CheckOptions,
        estimates: &[Estimate],
        seconds: f64,
    ) -> CheckReport {
        let mesh = solved.prepared().mesh();
        let mut surfaces = Vec::with_capacity(estimates.len());
        for (s, (ids, estimate)) in mesh.surface_elements.iter().zip(estimates).enumerate() {
            let (mut area, mut front_area, mut sum) = (0.0, 0.0, [0.0; 3]);
            let mut back = false;
            for &id in ids {
                let e = mesh.element(id);
                area += e.area;
                match e.side {
                    crate::mesh::Side::Front => front_area += e.area,
                    crate::mesh::Side::Back => back = true,
                }
                for (sum, b) in sum
                    .iter_mut()
                    .zip(solved.solution().radiosity[id.0 as usize])
                {
                    *sum += e.area * b;
                }
            }
            let solved_rgb = if area > 0.0 {
                sum.map(|x| x / area)
            } else {
                [0.0; 3]
            };
            let solved_sum: f64 = solved_rgb.iter().sum();
            let (relative_difference, z) = compare(solved_sum, estimate);
            let name = scene
                .surfaces
                .get(s)
                .map_or_else(|| format!("surface {s}"), |x| x.name.clone());
            surfaces.push(SurfaceCheck {
                name,
                area: front_area,
                sides: if back { 2 } else { 1 },
                solved: solved_rgb,
                solved_sum,
                estimate: estimate.mean,
                estimate_sum: estimate.sum,
                standard_error: estimate.standard_error,
                standard_error_sum: estimate.sum_standard_error,
                relative_difference,
                z,
                samples: estimate.points_per_batch * BATCHES,
            });
        }
        let pilot_samples = if options.samples.is_some() {
            0
        } else {
            PILOT_POINTS * BATCHES * surfaces.len()
        };
        let summary = CheckSummary {
            surfaces: surfaces.len(),
            area_weighted_mean_abs_relative_difference: weighted_error(&surfaces),
            power_weighted_mean_abs_relative_difference: power_weighted(scene, &surfaces, |s| {
                (s.solved_sum - s.estimate_sum).abs()
            }),
            power_weighted_mean_relative_standard_error: power_weighted(scene, &surfaces, |s| {
                s.standard_error_sum
            }),
            worst: worst(&surfaces),
            beyond_3_standard_errors: surfaces
                .iter()
                .filter(|s| s.z.is_none_or(|z| z.abs() > 3.0))
                .count(),
            samples: pilot_samples + surfaces.iter().map(|s| s.samples).sum::<usize>(),
            pilot_samples,
            seconds,
        };
        CheckReport {
            scene: scene.name.clone(),
            method: METHOD,
            scalar: SCALAR,
            seed: options.seed,
            batches: BATCHES,
            samples_per_surface: options.samples.map(|n| n.div_ceil(BATCHES) * BATCHES),
            target_relative_error: options
                .samples
                .is_none()
                .then_some(options.target_relative_error),
            elements: mesh.len(),
            surfaces,
            summary,
        }
    }
}

/// Relative difference and z-score of `solved` against `estimate`'s sum, defined wherever a
/// number means something (see [`SurfaceCheck`]): never NaN.
fn compare(solved: f64, estimate: &Estimate) -> (Option<f64>, Option<f64>) {
    let reference = estimate.sum;
    let mut difference = solved - reference;
    if difference.abs() <= ROUNDING * solved.abs().max(reference.abs()) {
        difference = 0.0;
    }
    let relative = if reference != 0.0 {
        Some(difference / reference)
    } else if difference == 0.0 {
        Some(0.0)
    } else {
        None
    };
    let se = estimate.sum_standard_error;
    let z = if difference == 0.0 {
        Some(0.0)
    } else if se > 0.0 {
        Some(difference / se)
    } else {
        None
    };
    (relative, z)
}

fn weighted_error(surfaces: &[SurfaceCheck]) -> f64 {
    let (mut weighted, mut area) = (0.0, 0.0);
    for s in surfaces {
        if let Some(r) = s.relative_difference
            && s.estimate_sum > 0.0
        {
            weighted += s.area * r.abs();
            area += s.area;
        }
    }
    if area > 0.0 { weighted / area } else { 0.0 }
}

/// Σ area·`value` / Σ area·estimate over the surfaces that emit nothing.
fn power_weighted(
    scene: &Scene,
    surfaces: &[SurfaceCheck],
    value: impl Fn(&SurfaceCheck) -> f64,
) -> f64 {
    let (mut error, mut power) = (0.0, 0.0);
    for (s, check) in surfaces.iter().enumerate() {
        let emits = scene
            .surfaces
            .get(s)
            .is_some_and(|_| scene.material_of(SurfaceId(s as u32)).is_emitter());
        if emits || check.estimate_sum < 0.0 {
            continue;
        }
        error += check.area * value(check);
        power += check.area * check.estimate_sum;
    }
    if power > 0.0 { error / power } else { 0.0 }
}

/// The [`WORST_LISTED`] surfaces of largest |relative difference| (an undefined one, a solve
/// lit where the estimate is exactly dark, counts as the worst), ties in scene order.
fn worst(surfaces: &[SurfaceCheck]) -> Vec<WorstSurface> {
    let mut order: Vec<(f64, usize)> = surfaces
        .iter()
        .enumerate()
        .map(|(k, s)| (s.relative_difference.map_or(f64::INFINITY, f64::abs), k))
        .filter(|&(error, _)| error > 0.0)
        .collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    order
        .into_iter()
        .take(WORST_LISTED)
        .map(|(_, k)| WorstSurface {
            name: surfaces[k].name.clone(),
            relative_difference: surfaces[k].relative_difference,
            z: surfaces[k].z,
        })
        .collect()
}
