//! Reference images by the independent path tracer: what a camera sees of the scene, computed
//! from its geometry, materials and ray casting alone (nothing of a solution), so that the
//! renderer's images can be tested from any viewpoint, not only from a camera some other
//! renderer was run for.
//!
//! Each pixel is the box-filtered mean over its footprint of [`ViewOptions::samples_per_pixel`]
//! stratified camera rays (the renderer's [`RayGenerator`] and pixel strata; more at the
//! edges of lights, see [`EDGE_PILOT`]), and each ray's radiance is B/π of the first point it
//! meets, B estimated there by the check's path tracer (next-event estimation of the lights
//! with their analytic form factors, cosine-weighted indirect paths with Russian roulette;
//! see `tracer.rs`): unbiased, so two images from different seeds are independent estimates
//! whose difference measures the noise of either.
//!
//! Deterministic: rows in parallel, one random stream per row, so the image does not depend
//! on the thread count.

use super::tracer::PathTracer;
use crate::error::{Error, Result};
use crate::pipeline::Prepared;
use crate::progress::Monitor;
use crate::render::Image;
use crate::render::{MAX_SAMPLES_PER_PIXEL, RayGenerator};
use crate::sampling::rng::{Pcg32, splitmix64, stratified_2d};
use crate::scene::{Camera, Scene};
use rayon::prelude::*;

/// Mixed into the seed so that a view's streams differ from the surface check's and the
/// renderer's under the same seed ("view" in ASCII).
const SALT: u64 = 0x7669_6577;

/// Rays of a pilot per pixel that look only for the edge of a light: where some of them meet
/// an emitter and some do not, the pixel gets [`EDGE_FACTOR`] times its samples more. A light
/// is so much brighter than what it lights (the Cornell box's, about 90 times the image's
/// mean) that the coverage noise of the few pixels on its edge would otherwise dominate the
/// image's error and its mean. The pilot and the extra samples draw from a stream of their
/// own, so the decision is independent of the samples it adds to (the estimate stays
/// unbiased), and a view that shows no light's edge gets the same pixels as without it.
pub const EDGE_PILOT: usize = 16;
/// Samples a pixel on a light's edge gets on top of its own, as a multiple of them (see
/// [`EDGE_PILOT`]).
pub const EDGE_FACTOR: usize = 16;

/// Separates the edge pilots' streams from the samples' ("edge" in ASCII).
const EDGE_SALT: u64 = 0x6564_6765;

/// Size, sampling and seed of a path-traced view.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ViewOptions {
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
    /// Stratified camera rays per pixel (rounded to a square, as the renderer's), one path
    /// estimate of B at each point they meet.
    pub samples_per_pixel: usize,
    /// Seed of all the draws; different seeds give independent images.
    pub seed: u64,
}

impl ViewOptions {
    /// Refuses an empty image or a sample count outside 1..=[`MAX_SAMPLES_PER_PIXEL`].
    pub fn validate(&self) -> Result<()> {
        if self.width == 0 || self.height == 0 || self.width.checked_mul(self.height).is_none() {
            return Err(Error::InvalidOption {
                problem: format!(
                    "a path-traced view of {}×{} pixels was asked for",
                    self.width, self.height
                ),
                fix: "give a positive width and height".into(),
            });
        }
        if self.samples_per_pixel == 0 || self.samples_per_pixel > MAX_SAMPLES_PER_PIXEL {
            return Err(Error::InvalidOption {
                problem: format!(
                    "{} samples per pixel were asked of a path-traced view",
                    self.samples_per_pixel
                ),
                fix: format!("give between 1 and {MAX_SAMPLES_PER_PIXEL} samples per pixel"),
            });
        }
        Ok(())
    }
}

/// Path traces what `camera` sees of `scene` (linear radiance, W/(m²·sr)). Reads only
/// `prepared`'s mesh (its triangles, and the elements for their materials), ray caster and
/// occluders, so any mesh of the scene serves: the element count does not change the
/// geometry, only how textures are averaged. Reports progress as "view" by rows and stops at
/// `monitor`'s cancel token with [`Error::Cancelled`].
pub fn render_view(
    scene: &Scene,
    prepared: &Prepared,
    camera: &Camera,
    options: &ViewOptions,
    monitor: Monitor<'_>,
) -> Result<Image> {
    options.validate()?;
    scene.require_emitter()?;
    let tracer = PathTracer::new(
        scene,
        prepared.mesh(),
        prepared.rays(),
        prepared.occluders(),
        options.seed,
    );
    let generator = RayGenerator::new(camera, options.width, options.height);
    let seed = splitmix64(options.seed ^ SALT);
    let edge_seed = splitmix64(seed ^ EDGE_SALT);
    let mut image = Image::new(options.width, options.height);
    monitor.progress.start("view", options.height as u64);
    let result = image
        .pixels
        .par_chunks_mut(options.width)
        .enumerate()
        .try_for_each(|(y, row)| -> Result<()> {
            monitor.check("view")?;
            let mut rng = Pcg32::new(seed, y as u64);
            let mut edge_rng = Pcg32::new(edge_seed, y as u64);
            let (mut pilot, mut edge) = (Vec::new(), Vec::new());
            let mut pixel_strata = Vec::with_capacity(options.samples_per_pixel);
            let mut strata = Vec::new();
            for (x, pixel) in row.iter_mut().enumerate() {
                stratified_2d(&mut rng, options.samples_per_pixel, &mut pixel_strata);
                let mut sum = [0.0; 3];
                let mut add = |rng: &mut Pcg32, points: &[(f64, f64)]| {
                    for &(u, v) in points {
                        let d = generator.direction(x as f64 + u, y as f64 + v);
                        let l = tracer.radiance_along(rng, generator.eye(), d, &mut strata);
                        for (s, l) in sum.iter_mut().zip(l) {
                            *s += l;
                        }
                    }
                };
                add(&mut rng, &pixel_strata);
                let mut count = pixel_strata.len();
                // The edge of a light: see EDGE_PILOT.
                stratified_2d(&mut edge_rng, EDGE_PILOT, &mut pilot);
                let lit = pilot
                    .iter()
                    .filter(|&&(u, v)| {
                        let d = generator.direction(x as f64 + u, y as f64 + v);
                        tracer.sees_emitter(generator.eye(), d)
                    })
                    .count();
                if lit > 0 && lit < pilot.len() {
                    stratified_2d(&mut edge_rng, EDGE_FACTOR * count, &mut edge);
                    add(&mut edge_rng, &edge);
                    count += edge.len();
                }
                let scale = 1.0 / count as f64;
                *pixel = sum.map(|s| (s * scale) as f32);
            }
            monitor.progress.advance(1);
            Ok(())
        });
    monitor.progress.finish();
    result.map(|()| image)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_empty_images_and_no_samples() {
        let ok = ViewOptions {
            width: 4,
            height: 4,
            samples_per_pixel: 1,
            seed: 0,
        };
        assert!(ok.validate().is_ok());
        for bad in [
            ViewOptions { width: 0, ..ok },
            ViewOptions { height: 0, ..ok },
            ViewOptions {
                samples_per_pixel: 0,
                ..ok
            },
            ViewOptions {
                samples_per_pixel: MAX_SAMPLES_PER_PIXEL + 1,
                ..ok
            },
        ] {
            assert!(
                matches!(bad.validate(), Err(Error::InvalidOption { .. })),
                "{bad:?}"
            );
        }
    }
}
