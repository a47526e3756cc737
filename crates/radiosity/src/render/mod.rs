//! Images from the solution: primary visibility by ray casting from a pinhole camera, pixel
//! radiance L = B/π (Lambertian), anti-aliased by stratified supersampling with a box filter.

mod camera;
pub mod film;

pub use crate::light::{FinalGather, GatherScene};
pub use crate::shade::Shaded;
pub use camera::RayGenerator;
pub use film::Image;

use crate::accel::Visibility;
use crate::error::{Error, Result};
use crate::light::gather::Sample;
use crate::progress::Monitor;
use crate::sampling::rng::{Pcg32, stratified_2d};
use crate::scene::Camera;
use crate::shade::Shading;
use glam::DVec3;
use rayon::prelude::*;

/// Settings of a render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
    /// Stratified samples per pixel (rounded to a square), box-filtered.
    pub samples_per_pixel: usize,
    /// How radiosity is interpolated across an element.
    pub shading: Shading,
    /// Seed of all the render's random draws; the same seed gives the same image on any thread
    /// count.
    pub seed: u64,
    /// Recompute the light arriving at each visible point from the solution (sharp shadows
    /// and contact darkening over coarse elements); `None` shows the interpolated solution.
    pub final_gather: Option<FinalGather>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 512,
            height: 512,
            samples_per_pixel: 16,
            shading: Shading::Smooth,
            seed: 0,
            final_gather: None,
        }
    }
}

/// The most pixels a render may ask for (16384 × 16384, the cap of the image readers).
pub const MAX_PIXELS: usize = 1 << 28;

/// The most samples per pixel a render may ask for.
pub const MAX_SAMPLES_PER_PIXEL: usize = 1 << 16;

impl RenderOptions {
    /// Checks the options before any work is done: sizes, samples, and the image's memory.
    pub fn validate(&self) -> Result<()> {
        let pixels = self.width.checked_mul(self.height);
        let bytes = pixels.and_then(|p| p.checked_mul(std::mem::size_of::<[f32; 3]>()));
        let too_big = match (bytes, crate::memory::available_bytes()) {
            (None, _) => true,
            // Beyond the cap a render is hours of work even where its memory would fit.
            _ if pixels.is_some_and(|p| p > MAX_PIXELS) => true,
            (Some(b), Some(available)) => b as u64 > available / 2,
            (Some(_), None) => false,
        };
        if self.width == 0 || self.height == 0 || too_big {
            return Err(Error::InvalidOption {
                problem: format!(
                    "an image of {}×{} pixels was asked for",
                    self.width, self.height
                ),
                fix: format!(
                    "give a positive `width` and `height` whose image fits in memory and \
                     has at most {MAX_PIXELS} pixels (16384×16384)"
                ),
            });
        }
        if self.samples_per_pixel == 0 || self.samples_per_pixel > MAX_SAMPLES_PER_PIXEL {
            return Err(Error::InvalidOption {
                problem: format!(
                    "{} samples per pixel were asked for",
                    self.samples_per_pixel
                ),
                fix: format!("give `samples` between 1 and {MAX_SAMPLES_PER_PIXEL}"),
            });
        }
        if let Some(gather) = &self.final_gather {
            gather.validate()?;
        }
        Ok(())
    }
}

/// Renders linear radiance (W/(m²·sr)) as seen by `camera`, showing the interpolated (or
/// flat) solution. A final gather needs the scene: see [`render_gathered`].
pub fn render(
    shaded: &Shaded<'_>,
    camera: &Camera,
    options: &RenderOptions,
    monitor: Monitor<'_>,
) -> Result<Image> {
    if options.final_gather.is_some() {
        return Err(Error::InvalidOption {
            problem: "a final gather was asked of a render without the scene".into(),
            fix: "call render_gathered (or Solved::render_scene) with the scene and its occluders"
                .into(),
        });
    }
    render_pixels(camera, options, monitor, |d, _, _| Sample {
        radiance: shaded
            .radiosity_along(camera.eye, d, options.shading)
            .map(|b| b / std::f64::consts::PI),
        emitter: false,
    })
}

/// Renders with the final gather of `options.final_gather` (or without one if it is `None`).
/// `gather` comes from [`GatherScene::new`] for the same solution; `occluders` answer the
/// shadow rays.
pub fn render_gathered(
    shaded: &Shaded<'_>,
    gather: &GatherScene,
    occluders: &dyn Visibility,
    camera: &Camera,
    options: &RenderOptions,
    monitor: Monitor<'_>,
) -> Result<Image> {
    let Some(settings) = options.final_gather else {
        return render(shaded, camera, options, monitor);
    };
    let everywhere = settings.indirect_rays > 0;
    render_pixels(camera, options, monitor, |d, light, hemisphere| {
        crate::light::gather::radiance_along(
            shaded,
            gather,
            occluders,
            camera.eye,
            d,
            options.shading,
            light,
            hemisphere,
            everywhere,
        )
    })
}

/// Renders the irradiance (W/m² per channel) on the surfaces `camera` sees, with the final
/// gather of `options.final_gather` (its default where `None`): what an illuminance image
/// (lux = 683·Y) shows. Pixels whose samples all miss the scene are NaN.
pub fn render_irradiance(
    shaded: &Shaded<'_>,
    gather: &GatherScene,
    occluders: &dyn Visibility,
    camera: &Camera,
    options: &RenderOptions,
    monitor: Monitor<'_>,
) -> Result<Image> {
    let settings = options.final_gather.unwrap_or_default();
    let everywhere = settings.indirect_rays > 0;
    let options = RenderOptions {
        final_gather: Some(settings),
        ..*options
    };
    // The pixel loop box-filters, so a miss is counted as NaN and poisons the pixel's mean
    // only where no sample hit: those pixels are NaN, partly covered ones the hits' mean
    // (see `render_pixels`' filter, which skips NaN samples).
    render_pixels(camera, &options, monitor, |d, light, hemisphere| Sample {
        radiance: crate::light::gather::irradiance_along(
            shaded,
            gather,
            occluders,
            camera.eye,
            d,
            options.shading,
            light,
            hemisphere,
            everywhere,
        )
        .unwrap_or([f64::NAN; 3]),
        emitter: false,
    })
}

/// Extra samples of a pixel that shows the edge of an emitter (a 16 × 16 grid).
const EDGE_SAMPLES: usize = 256;

/// The pixel loop: stratified samples per pixel, box-filtered, rows in parallel with one
/// random stream per row (so the image does not depend on the thread count). `radiance` gets
/// the sample's unit direction and its gather strata (light, hemisphere), and returns
/// radiance in W/(m²·sr).
fn render_pixels<F>(
    camera: &Camera,
    options: &RenderOptions,
    monitor: Monitor<'_>,
    radiance: F,
) -> Result<Image>
where
    F: Fn(DVec3, &[(f64, f64)], &[(f64, f64)]) -> Sample + Sync,
{
    options.validate()?;
    let generator = RayGenerator::new(camera, options.width, options.height);
    let (shadow, indirect) = options.final_gather.map_or((0, 0), |g| {
        (g.shadow_rays as usize, g.hemisphere_rays() as usize)
    });
    let mut image = Image::new(options.width, options.height);
    monitor.progress.start("render", options.height as u64);
    image
        .pixels
        .par_chunks_mut(options.width)
        .enumerate()
        .try_for_each(|(y, row)| -> Result<()> {
            monitor.check("render")?;
            let mut rng = Pcg32::new(options.seed, y as u64);
            let mut strata = Vec::with_capacity(options.samples_per_pixel);
            let mut light = Vec::new();
            let mut hemisphere = Vec::new();
            let mut edge = Vec::new();
            for (x, pixel) in row.iter_mut().enumerate() {
                stratified_2d(&mut rng, options.samples_per_pixel, &mut strata);
                let n = strata.len();
                if shadow > 0 {
                    crate::light::gather::pixel_strata(&mut rng, n, shadow, &mut light);
                }
                if indirect > 0 {
                    crate::light::gather::pixel_strata(&mut rng, n, indirect, &mut hemisphere);
                }
                // Adds the radiance of the samples at `points` (with their gather strata)
                // to `sum`; returns how many of them saw an emitter, and how many gave a
                // value (a NaN sample, an irradiance image's miss, is left out of the mean).
                let add_samples = |points: &[(f64, f64)],
                                   light: &[(f64, f64)],
                                   hemisphere: &[(f64, f64)],
                                   sum: &mut [f64; 3]| {
                    let (mut emitter_hits, mut valid) = (0, 0);
                    for (k, &(u, v)) in points.iter().enumerate() {
                        let d = generator.direction(x as f64 + u, y as f64 + v);
                        let l = light.get(k * shadow..(k + 1) * shadow).unwrap_or(&[]);
                        let h = hemisphere
                            .get(k * indirect..(k + 1) * indirect)
                            .unwrap_or(&[]);
                        let sample = radiance(d, l, h);
                        emitter_hits += usize::from(sample.emitter);
                        if sample.radiance.iter().any(|r| r.is_nan()) {
                            continue;
                        }
                        valid += 1;
                        for (s, r) in sum.iter_mut().zip(sample.radiance) {
                            *s += r;
                        }
                    }
                    (emitter_hits, valid)
                };
                let mut sum = [0.0; 3];
                let (emitter_hits, mut count) = add_samples(&strata, &light, &hemisphere, &mut sum);
                // A pixel on the edge of a light: the light is so much brighter than the rest
                // that the coverage error of a few samples dominates the whole image's error,
                // so such pixels get EDGE_SAMPLES more (only with a gather, which knows what
                // emits).
                if emitter_hits > 0 && emitter_hits < n {
                    stratified_2d(&mut rng, EDGE_SAMPLES, &mut edge);
                    if shadow > 0 {
                        crate::light::gather::pixel_strata(
                            &mut rng,
                            EDGE_SAMPLES,
                            shadow,
                            &mut light,
                        );
                    }
                    if indirect > 0 {
                        crate::light::gather::pixel_strata(
                            &mut rng,
                            EDGE_SAMPLES,
                            indirect,
                            &mut hemisphere,
                        );
                    }
                    count += add_samples(&edge, &light, &hemisphere, &mut sum).1;
                }
                *pixel = if count == 0 {
                    [f32::NAN; 3]
                } else {
                    let scale = 1.0 / count as f64;
                    sum.map(|s| (s * scale) as f32)
                };
            }
            monitor.progress.advance(1);
            Ok(())
        })?;
    monitor.progress.finish();
    Ok(image)
}
