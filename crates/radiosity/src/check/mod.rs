//! Error bars on every surface: an independent Monte Carlo estimate of each surface's
//! area-averaged radiosity, with its standard error, against the solution.
//!
//! The radiosity method's answer carries discretisation error (constant elements, sampled
//! visibility, a finite tolerance) that no residual shows: the residual measures how well the
//! *discrete* equations are solved, not how close they are to the light in the scene. A path
//! tracer estimates the same quantity, the area-averaged radiosity of each surface, from the
//! continuous rendering equation of the same geometry and materials, with a standard error
//! of its own; the difference in units of that error (a z-score) says whether the solve
//! disagrees with the light by more than the estimate's noise.
//!
//! The tracer (`tracer.rs`) reads only the geometry (the mesh's triangles, so it sees the
//! surfaces the solve meshed), the materials and the ray caster: never the radiosities, form
//! factors or links. Its standard error comes from [`BATCHES`] independent batches
//! per surface (batch means). With [`CheckOptions::samples`] unset, a pilot run measures each
//! surface's variance and sizes an independent final run for
//! [`CheckOptions::target_relative_error`]; the pilot's draws are not reused, so the final
//! means stay unbiased.
//!
//! The same tracer also renders reference images of any view ([`render_view`]): pixel
//! radiance B/π of the points the camera's rays meet.
//!
//! Deterministic: each batch has its own [`crate::sampling::rng::Pcg32`] stream numbered by (run,
//! surface, batch), and the batches are reduced in that order, so the same seed gives the
//! same bits on any number of threads.

mod light;
mod report;
mod tracer;
mod view;

pub use report::{CheckReport, CheckSummary, SurfaceCheck, WorstSurface};
pub use tracer::{BATCHES, HEMISPHERE_RAYS, LIGHT_SAMPLES, ROULETTE_AFTER};
pub use view::{EDGE_FACTOR, EDGE_PILOT, ViewOptions, render_view};

use crate::error::{Error, Result};
use crate::pipeline::Solved;
use crate::progress::Monitor;
use crate::scene::Scene;
use rayon::prelude::*;
use std::time::Instant;
use tracer::{BatchMean, PathTracer};

/// Points per batch of the pilot run that sizes each surface's sample: enough for a variance
/// good to about 1/√(32·128 / 2) ≈ 2 %, which sizes the final run well within its bounds.
pub const PILOT_POINTS: usize = 128;
/// Bounds of the final run's points per batch, for surfaces so smooth or so noisy that the
/// pilot asks for less or more (the upper bound caps the cost of a dark, noisy surface).
pub const MIN_POINTS: usize = 128;
/// Upper bound of the final run's points per batch (see [`MIN_POINTS`]).
pub const MAX_POINTS: usize = 262_144;

/// How many samples the check draws, and from which seed.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CheckOptions {
    /// Sample points per surface over all batches, the same for every surface; rounded up
    /// to a multiple of [`BATCHES`]. `None`: sized per surface by a pilot run for
    /// `target_relative_error`.
    pub samples: Option<usize>,
    /// Relative standard error (of the channel sum) that a pilot run sizes each surface's
    /// sample for, within [`MIN_POINTS`]..=[`MAX_POINTS`] points per batch. Unused with
    /// `samples`.
    pub target_relative_error: f64,
    /// Seed of all the check's random draws.
    pub seed: u64,
}

impl Default for CheckOptions {
    /// A 0.5 % target: small enough to tell a solve 1-2 % off from noise at 3 standard
    /// errors, cheap enough for a few seconds on the Cornell box.
    fn default() -> Self {
        CheckOptions {
            samples: None,
            target_relative_error: 0.005,
            seed: 0,
        }
    }
}

impl CheckOptions {
    /// Refuses options that cannot give a standard error.
    pub fn validate(&self) -> Result<()> {
        if let Some(samples) = self.samples
            && samples < 2 * BATCHES
        {
            return Err(Error::InvalidOption {
                problem: format!(
                    "check samples {samples} is below {}: the standard error needs at least \
                     two points in each of the {BATCHES} batches",
                    2 * BATCHES
                ),
                fix: format!(
                    "ask for at least {n} points per surface (--samples {n} on the command \
                     line, samples={n} in Python), or leave the samples out to size them for \
                     a target error",
                    n = 2 * BATCHES
                ),
            });
        }
        let target = self.target_relative_error;
        if !(target.is_finite() && target > 0.0 && target < 1.0) {
            return Err(Error::InvalidOption {
                problem: format!("check target relative error {target} is not in (0, 1)"),
                fix: "give a target relative standard error such as 0.005 (0.5 %)".into(),
            });
        }
        Ok(())
    }
}

/// One surface's path-traced estimate: the mean over batches, per channel and of the channel
/// sum, with standard errors, and the points per batch it came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Mean radiosity over the batches, per channel (W/m²).
    pub mean: [f64; 3],
    /// Standard error of `mean`, per channel (W/m²).
    pub standard_error: [f64; 3],
    /// Of the channel sum, from the batches' sums (the channels are correlated: they share
    /// paths, so their errors do not add in quadrature).
    pub sum: f64,
    /// Standard error of `sum` (W/m²).
    pub sum_standard_error: f64,
    /// Sample points in each of the [`BATCHES`] batches.
    pub points_per_batch: usize,
}

/// Estimates every surface's area-averaged radiosity (per channel, W/m², over every side the
/// solve meshed for it; emitters emitted plus reflected, as the solve reports them) with its
/// standard error, in [`Scene::surfaces`] order. Reads only `solved`'s mesh, ray caster and
/// occluders, and `scene`'s materials.
pub fn estimate(
    scene: &Scene,
    solved: &Solved,
    options: &CheckOptions,
    monitor: Monitor<'_>,
) -> Result<Vec<Estimate>> {
    options.validate()?;
    scene.require_emitter()?;
    let prepared = &solved.prepared();
    let tracer = PathTracer::new(
        scene,
        prepared.mesh(),
        prepared.rays(),
        prepared.occluders(),
        options.seed,
    );
    let surfaces = prepared.mesh().surface_elements.len();
    let runs = if options.samples.is_some() { 1 } else { 2 };
    monitor
        .progress
        .start("check", (runs * surfaces * BATCHES) as u64);
    let result = (|| {
        let points = match options.samples {
            Some(samples) => vec![samples.div_ceil(BATCHES); surfaces],
            None => {
                let pilot = run(&tracer, &vec![PILOT_POINTS; surfaces], 0, monitor)?;
                pilot
                    .iter()
                    .map(|e| points_for(e, options.target_relative_error))
                    .collect()
            }
        };
        run(&tracer, &points, 1, monitor)
    })();
    monitor.progress.finish();
    result
}

/// Points per batch for `target` relative standard error, from a pilot estimate: the error
/// falls as 1/√points.
fn points_for(pilot: &Estimate, target: f64) -> usize {
    if pilot.sum <= 0.0 || pilot.sum_standard_error <= 0.0 {
        // Black and unlit, or exact (an emitter that reflects nothing): the least will do.
        return MIN_POINTS;
    }
    let relative = pilot.sum_standard_error / pilot.sum;
    let wanted = pilot.points_per_batch as f64 * (relative / target).powi(2);
    if wanted.is_finite() {
        (wanted.ceil() as usize).clamp(MIN_POINTS, MAX_POINTS)
    } else {
        MAX_POINTS
    }
}

/// [`BATCHES`] batch means of each surface from `points[s]` points per batch, in parallel
/// over (surface, batch) with a stream each (numbered by `round`, surface and batch), reduced
/// in that order, so the result does not depend on the thread count.
fn run(
    tracer: &PathTracer<'_>,
    points: &[usize],
    round: u64,
    monitor: Monitor<'_>,
) -> Result<Vec<Estimate>> {
    let surfaces = points.len();
    let batches: Vec<BatchMean> = (0..surfaces * BATCHES)
        .into_par_iter()
        .map(|k| {
            let (s, b) = (k / BATCHES, k % BATCHES);
            let stream = (round * surfaces as u64 + s as u64) * BATCHES as u64 + b as u64;
            let mean = tracer.batch(s, stream, points[s], monitor)?;
            monitor.progress.advance(1);
            Ok(mean)
        })
        .collect::<Result<_>>()?;
    Ok(batches
        .chunks(BATCHES)
        .zip(points)
        .map(|(b, &points_per_batch)| batch_statistics(b, points_per_batch))
        .collect())
}

/// Relative spread of batch means below which it is rounding, not sampling: a surface that
/// only emits (ρ = 0) has the same radiosity at every point, and its batch means differ by
/// about 1e-16 of their value from the order of the additions.
const ROUNDING: f64 = 1e-12;

/// Mean and standard error of the mean from independent batch means.
fn batch_statistics(batches: &[BatchMean], points_per_batch: usize) -> Estimate {
    let k = batches.len() as f64;
    let stats = |values: &mut dyn Iterator<Item = f64>| -> (f64, f64) {
        let values: Vec<f64> = values.collect();
        let mean = values.iter().sum::<f64>() / k;
        let variance = values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k - 1.0);
        let se = (variance / k).sqrt();
        (mean, if se <= ROUNDING * mean.abs() { 0.0 } else { se })
    };
    let mut mean = [0.0; 3];
    let mut standard_error = [0.0; 3];
    for c in 0..3 {
        (mean[c], standard_error[c]) = stats(&mut batches.iter().map(|b| b[c]));
    }
    let (sum, sum_standard_error) = stats(&mut batches.iter().map(|b| b.iter().sum::<f64>()));
    Estimate {
        mean,
        standard_error,
        sum,
        sum_standard_error,
        points_per_batch,
    }
}

/// Solves nothing: checks `solved` against the path tracer and reports every surface (see
/// [`CheckReport`]). The stage reports progress as "check" and stops at `monitor`'s cancel
/// token with [`Error::Cancelled`].
pub fn check(
    scene: &Scene,
    solved: &Solved,
    options: &CheckOptions,
    monitor: Monitor<'_>,
) -> Result<CheckReport> {
    let started = Instant::now();
    let estimates = estimate(scene, solved, options, monitor)?;
    Ok(CheckReport::new(
        scene,
        solved,
        options,
        &estimates,
        started.elapsed().as_secs_f64(),
    ))
}
