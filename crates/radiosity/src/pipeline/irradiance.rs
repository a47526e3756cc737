//! Irradiance at points that need not lie on a surface — a work plane, a named surface's
//! grid — from a solved scene: what lighting designers read as illuminance (lux =
//! 683 · Y(irradiance), [`crate::scene::lights::photometric`]).
//!
//! Direct light is exact where it can be (point sources, suns, and emitting surfaces by their
//! contour form factors, with shadow rays), the rest (interreflected light and the sky) is
//! gathered with cosine-weighted rays that read the solution where they land
//! ([`crate::light::GatherScene::irradiance_at`]).

use super::Solved;
use crate::error::{Error, Result};
use crate::light::GatherScene;
use crate::progress::Monitor;
use crate::sampling::rng::{Pcg32, splitmix64, stratified_2d};
use crate::scene::Scene;
use glam::DVec3;
use rayon::prelude::*;

/// A point and the unit normal of the side that receives light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Receiver {
    /// Position in metres.
    pub position: DVec3,
    /// Unit normal of the receiving side.
    pub normal: DVec3,
}

/// How hard to look at each receiver.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IrradianceOptions {
    /// Shadow rays per emitting surface (stratified over it).
    pub shadow_rays: u32,
    /// Cosine-weighted rays for the interreflected light and the sky (stratified).
    pub hemisphere_rays: u32,
    /// Seed of the rays; the same seed gives the same values on any thread count.
    pub seed: u64,
}

impl Default for IrradianceOptions {
    /// 16 shadow rays per emitter, 1024 hemisphere rays: the gathered part's noise is then
    /// about 1/√1024 ≈ 3 % of the gathered light at one point, far less over a grid's mean.
    fn default() -> IrradianceOptions {
        IrradianceOptions {
            shadow_rays: 16,
            hemisphere_rays: 1024,
            seed: 0,
        }
    }
}

/// The most rays of either kind per receiver.
pub const MAX_RECEIVER_RAYS: u32 = 1 << 16;

/// Receivers between two progress reports.
const CHUNK: usize = 64;

impl Solved {
    /// Irradiance (W/m² per channel) at each receiver, from this solution of `scene` (the
    /// scene it was solved for). Reports progress as stage "irradiance" (receivers) and
    /// honours cancellation between chunks. Refused: a receiver with a non-finite position
    /// or a zero normal, ray counts of 0 shadow rays or above [`MAX_RECEIVER_RAYS`].
    pub fn irradiance_at(
        &self,
        scene: &Scene,
        receivers: &[Receiver],
        options: &IrradianceOptions,
        monitor: Monitor<'_>,
    ) -> Result<Vec<[f64; 3]>> {
        if options.shadow_rays == 0
            || options.shadow_rays > MAX_RECEIVER_RAYS
            || options.hemisphere_rays > MAX_RECEIVER_RAYS
        {
            return Err(Error::InvalidOption {
                problem: format!(
                    "{} shadow rays and {} hemisphere rays per point were asked for",
                    options.shadow_rays, options.hemisphere_rays
                ),
                fix: format!(
                    "give between 1 and {MAX_RECEIVER_RAYS} shadow rays and at most \
                     {MAX_RECEIVER_RAYS} hemisphere rays"
                ),
            });
        }
        if let Some((k, r)) = receivers.iter().enumerate().find(|(_, r)| {
            !r.position.is_finite() || !r.normal.is_finite() || r.normal.length() < 1e-12
        }) {
            return Err(Error::InvalidOption {
                problem: format!(
                    "point {} at {:?} with normal {:?} is not finite or has no normal",
                    k + 1,
                    r.position.to_array(),
                    r.normal.to_array()
                ),
                fix: "give finite points and a non-zero normal".into(),
            });
        }
        let prepared = &self.prepared;
        let shaded = self.shaded();
        let seed = splitmix64(options.seed ^ 0x006c_7578);
        let gather = GatherScene::new(
            scene,
            &prepared.mesh,
            shaded.element_radiosity,
            &prepared.occluders,
            seed,
        );
        monitor.progress.start("irradiance", receivers.len() as u64);
        let mut out = Vec::with_capacity(receivers.len());
        for (c, chunk) in receivers.chunks(CHUNK).enumerate() {
            monitor.check("irradiance")?;
            let values: Vec<[f64; 3]> = chunk
                .par_iter()
                .enumerate()
                .map(|(k, r)| {
                    let index = (c * CHUNK + k) as u64;
                    let mut rng = Pcg32::new(seed, index);
                    let (mut light, mut hemisphere) = (Vec::new(), Vec::new());
                    stratified_2d(&mut rng, options.shadow_rays as usize, &mut light);
                    if options.hemisphere_rays > 0 {
                        stratified_2d(&mut rng, options.hemisphere_rays as usize, &mut hemisphere);
                    }
                    gather.irradiance_at(
                        &shaded,
                        &prepared.occluders,
                        r.position,
                        r.normal.normalize(),
                        &light,
                        &hemisphere,
                    )
                })
                .collect();
            out.extend(values);
            monitor.progress.advance(chunk.len() as u64);
        }
        monitor.progress.finish();
        Ok(out)
    }
}
