//! An independent path tracer of a meshed scene: it reads the scene's polygons and
//! materials, the mesh's triangles (the geometry the solve meshed) and the ray caster, and
//! nothing of the solution (no radiosity, no form factors, no links), so that its estimate
//! can check the solve.
//!
//! Radiosity at a point is B = E + ρ·H with H = direct + indirect irradiance (the rendering
//! equation for ideal diffuse surfaces, Kajiya 1986, estimated as in Shirley & Wang 1992 and
//! Veach 1997 ch. 2-3):
//! - direct: per light (not the point's own surface: a planar surface cannot light itself),
//!   E times the unoccluded analytic point-to-polygon form factor F (Lambert's contour
//!   integral) times the fraction of shadow rays that reach points q of the light drawn with
//!   density k(q)/F, k the form-factor kernel cos θ cos θ′ / (π r²). The visible form factor
//!   is ∫ k·V dA = F·E[V], so this is unbiased, and exact wherever the light is wholly
//!   visible or wholly hidden;
//! - indirect: cosine-weighted rays (Malley's method), whose estimate of H is the reflected
//!   radiosity ρ(q)·(direct(q) + indirect(q)) of the point hit, recursively along a path with
//!   Russian roulette after [`ROULETTE_AFTER`] bounces (Arvo & Kirk 1990: unbiased). Emission
//!   at the hits is not counted (the direct term has it), hits on the ray's own surface are
//!   passed through, and the back of a one-sided surface is black, as in the solve.
//! - lights that are not surfaces ([`crate::scene::lights`]): a point source adds
//!   I(ω)·cos θ / d² and a sun E·cos θ, each with one shadow ray (next-event estimation,
//!   exact where unshadowed); a sky is met by the cosine-weighted rays that leave the scene,
//!   each bringing π·L_sky along it (no separate sampling of the sky, so nothing of the
//!   solve's own sky estimate is shared).

use super::light::{Light, Sample, lights};
use crate::accel::{Occluders, RayCaster, RayQuery, SEGMENT_EPSILON, Visibility};
use crate::error::Result;
use crate::mesh::reflectance::{element_emissions, element_reflectances, surface_emissions};
use crate::mesh::sample::uniform_point;
use crate::mesh::{ElementId, Mesh};
use crate::progress::Monitor;
use crate::sampling::cosine_direction;
use crate::sampling::emitters::by_running_area;
use crate::sampling::rng::{Pcg32, splitmix64, stratified_2d};
use crate::scene::Scene;
use crate::scene::lights::LightKind;
use glam::DVec3;

/// Bounces after which a path may end by Russian roulette: the first bounces carry most of
/// the indirect light, so ending them early would only add variance.
pub const ROULETTE_AFTER: usize = 3;

/// Independent batches per surface: their spread gives the standard error (the batch-means
/// method; 32 batches make the error's own relative uncertainty about 1/√(2·31) ≈ 13 %).
pub const BATCHES: usize = 32;
/// Stratified cosine-weighted rays, and shadow rays per light, at each point of a surface.
pub const HEMISPHERE_RAYS: usize = 4;
/// Shadow rays per light at each point of a surface (see [`HEMISPHERE_RAYS`]).
pub const LIGHT_SAMPLES: usize = 4;

/// Points between two looks at the cancel token within one batch.
const CANCEL_EVERY: usize = 256;

/// Mixed into the seed so that the check's streams differ from the form factors' and the
/// renderer's under the same `--seed` ("path" in ASCII).
const SALT: u64 = 0x7061_7468;

/// Where a ray went.
enum Traced {
    /// A live side: position, its normal, surface, element.
    Hit((DVec3, DVec3, usize, ElementId)),
    /// Out of the scene.
    Escaped,
    /// The back of a one-sided surface.
    Black,
}

/// One surface's area-averaged radiosity by one batch, per channel (W/m²).
pub(super) type BatchMean = [f64; 3];

/// The path tracer over one solved scene's geometry.
pub(super) struct PathTracer<'a> {
    mesh: &'a Mesh,
    rays: &'a RayCaster,
    occluders: &'a Occluders,
    lights: Vec<Light>,
    /// The scene's point sources, suns and skies, as the scene defines them.
    sources: Vec<crate::scene::lights::Light>,
    /// Length of a ray that surely leaves the scene (m).
    far: f64,
    /// ρ and E per element: the material's, ρ times the element's mean texture (as the solve
    /// sees the materials; nothing of the solution).
    reflectance: Vec<[f64; 3]>,
    emission: Vec<[f64; 3]>,
    /// Offset of ray origins from the surface (m). Still 1e-5 of the scene's diagonal, not
    /// the local lift the solve and the render use (`Mesh::lift_at`): with the local lift
    /// this tracer's Cornell image came out 0.11 % brighter than Mitsuba's (`tests/quality.rs`
    /// bounds the means at 0.1 %; 0.005 % with this one), and the cause is not found yet. So
    /// a check of a scene with a far-away speck is not to be trusted.
    epsilon: f64,
    seed: u64,
}

impl<'a> PathTracer<'a> {
    pub fn new(
        scene: &Scene,
        mesh: &'a Mesh,
        rays: &'a RayCaster,
        occluders: &'a Occluders,
        seed: u64,
    ) -> PathTracer<'a> {
        let emission = element_emissions(scene, mesh);
        let surface_emission = surface_emissions(scene, mesh, &emission);
        PathTracer {
            mesh,
            rays,
            occluders,
            lights: lights(scene, mesh.scale, &surface_emission),
            sources: scene.lights.clone(),
            far: 4.0 * mesh.scale,
            reflectance: element_reflectances(scene, mesh),
            emission,
            epsilon: SEGMENT_EPSILON * mesh.scale,
            seed: splitmix64(seed ^ SALT),
        }
    }

    /// Direct irradiance (W/m²) at `p`, unit normal `n`, on surface `own`, from every other
    /// light: its unoccluded form factor times the visibility of `samples` points of it drawn
    /// in proportion to the form-factor kernel (one shadow ray each).
    fn direct(&self, rng: &mut Pcg32, p: DVec3, n: DVec3, own: usize, samples: usize) -> [f64; 3] {
        let mut h = [0.0; 3];
        for light in &self.lights {
            if light.surface == own {
                continue;
            }
            let form_factor: f64 = light
                .triangles()
                .iter()
                .map(|t| crate::formfactor::analytic::point_to_polygon(p, n, t))
                .sum();
            if form_factor <= 0.0 {
                continue;
            }
            let mut seen = 0.0;
            for _ in 0..samples {
                seen += self.visibility(rng, light, p, n, own, form_factor);
            }
            let visible = form_factor * seen / samples as f64;
            for (h, e) in h.iter_mut().zip(light.emission) {
                *h += e * visible;
            }
        }
        let start = p + n * self.epsilon;
        for source in &self.sources {
            match &source.kind {
                LightKind::Point {
                    position, opening, ..
                } => {
                    // An area luminaire's opening points each carry their share.
                    let (points, share) = if opening.is_empty() {
                        (std::slice::from_ref(&DVec3::ZERO), 1.0)
                    } else {
                        (opening.as_slice(), 1.0 / opening.len() as f64)
                    };
                    for offset in points {
                        let at = *position + *offset;
                        let to = at - p;
                        let d2 = to.length_squared();
                        let cos = n.dot(to);
                        if cos > 0.0 && d2 > 0.0 && self.occluders.segment_clear(start, at) {
                            let d = d2.sqrt();
                            let i = source.intensity_towards(-to / d);
                            for c in 0..3 {
                                h[c] += share * i[c] * cos / (d * d2);
                            }
                        }
                    }
                }
                LightKind::Sun {
                    direction,
                    irradiance,
                } => {
                    let cos = n.dot(*direction);
                    if cos > 0.0
                        && self
                            .occluders
                            .segment_clear(start, p + *direction * self.far)
                    {
                        for c in 0..3 {
                            h[c] += irradiance[c] * cos;
                        }
                    }
                }
                LightKind::Sky(_) => {}
            }
        }
        h
    }

    /// Sky radiance (W/(m²·sr)) along unit `d` out of the scene, summed over the scene's skies.
    fn sky_radiance(&self, d: DVec3) -> [f64; 3] {
        let mut l = [0.0; 3];
        for source in &self.sources {
            if let LightKind::Sky(sky) = &source.kind {
                let r = sky.radiance(d);
                for c in 0..3 {
                    l[c] += r[c];
                }
            }
        }
        l
    }

    /// One unbiased estimate of the visible fraction of `light`'s form factor from `p`: the
    /// visibility of a kernel-distributed point; where the rejection sampler gives up (a
    /// receiver close to the light's plane), a fresh estimate drawn independently of that
    /// failure, so that the mixture keeps expectation ∫ k·V dA / F:
    /// - a light that is a whole side of its surface: whether a cosine-weighted ray reaches
    ///   that side, over F (the ray reaches it with probability ∫ k·V dA, and F is large
    ///   wherever rejection gives up, so this stays bounded);
    /// - a triangle of a bent light: the importance-weighted visibility V·k·A/(πF) of an
    ///   area-uniform point.
    fn visibility(
        &self,
        rng: &mut Pcg32,
        light: &Light,
        p: DVec3,
        n: DVec3,
        own: usize,
        form_factor: f64,
    ) -> f64 {
        match light.point_by_kernel(rng, p, n) {
            Sample::Point(q) => f64::from(u8::from(self.occluders.segment_clear(p, q))),
            // p in the light's plane (up to the mesh's f32 rounding): the form factor is
            // rounding noise.
            Sample::Unlit => 0.0,
            Sample::GaveUp if light.whole_side => {
                let d = cosine_direction(n, rng.next_f64(), rng.next_f64());
                match self.trace(p, n, own, d) {
                    Some((_, normal, surface, _))
                        if surface == light.surface && normal.dot(light.normal()) > 0.0 =>
                    {
                        1.0 / form_factor
                    }
                    _ => 0.0,
                }
            }
            Sample::GaveUp => {
                let q = light.point(rng.next_f64(), rng.next_f64());
                if self.occluders.segment_clear(p, q) {
                    light.kernel(p, n, q) * light.area() / (std::f64::consts::PI * form_factor)
                } else {
                    0.0
                }
            }
        }
    }

    /// The surface point seen from `p` (normal `n`, surface `own`) along unit `d`: position,
    /// normal of the side seen, surface, element. `None` when the ray leaves the scene or
    /// meets the back of a one-sided surface (black).
    fn trace(
        &self,
        p: DVec3,
        n: DVec3,
        own: usize,
        d: DVec3,
    ) -> Option<(DVec3, DVec3, usize, ElementId)> {
        match self.trace_or_escape(p, n, own, d) {
            Traced::Hit(hit) => Some(hit),
            Traced::Escaped | Traced::Black => None,
        }
    }

    /// [`Self::trace`], telling a ray that leaves the scene from one that meets the back of a
    /// one-sided surface.
    fn trace_or_escape(&self, p: DVec3, n: DVec3, own: usize, d: DVec3) -> Traced {
        let mut start = p + n * self.epsilon;
        for _ in 0..8 {
            let Some(hit) = self.rays.closest_hit(start, d) else {
                return Traced::Escaped;
            };
            let tri = &self.mesh.triangles[hit.triangle as usize];
            let position = start + d * hit.t;
            let surface = self.mesh.element(tri.front).surface.0 as usize;
            if surface == own {
                // The ray's own surface, hit only through the f32 geometry: pass through.
                start = position + d * self.epsilon;
                continue;
            }
            let [a, b, c] = tri.vertices.map(|v| self.mesh.vertices[v.0 as usize]);
            let geometric = (b - a).cross(c - a);
            let front = geometric.dot(d) < 0.0;
            let Some(element) = (if front { Some(tri.front) } else { tri.back }) else {
                return Traced::Black;
            };
            let normal = geometric.normalize() * if front { 1.0 } else { -1.0 };
            return Traced::Hit((position, normal, surface, element));
        }
        Traced::Black
    }

    /// Reflected radiosity ρ·H (W/m²) of the point seen from `p` along `d`, by one path.
    fn reflected_along(
        &self,
        rng: &mut Pcg32,
        p: DVec3,
        n: DVec3,
        own: usize,
        d: DVec3,
    ) -> [f64; 3] {
        let mut out = [0.0; 3];
        let mut weight = [1.0; 3];
        let (mut q, mut nq, mut s, mut e) = match self.trace_or_escape(p, n, own, d) {
            Traced::Hit(hit) => hit,
            Traced::Escaped => return self.sky_radiance(d).map(|l| std::f64::consts::PI * l),
            Traced::Black => return out,
        };
        let mut bounce = 1;
        loop {
            let rho = self.reflectance[e.0 as usize];
            for c in 0..3 {
                weight[c] *= rho[c];
            }
            if weight.iter().all(|&w| w <= 0.0) {
                break;
            }
            let h = self.direct(rng, q, nq, s, 1);
            for c in 0..3 {
                out[c] += weight[c] * h[c];
            }
            if bounce >= ROULETTE_AFTER {
                let survive = rho.iter().copied().fold(0.0, f64::max).clamp(0.05, 0.95);
                if rng.next_f64() >= survive {
                    break;
                }
                for w in &mut weight {
                    *w /= survive;
                }
            }
            let d = cosine_direction(nq, rng.next_f64(), rng.next_f64());
            (q, nq, s, e) = match self.trace_or_escape(q, nq, s, d) {
                Traced::Hit(next) => next,
                Traced::Escaped => {
                    let l = self.sky_radiance(d);
                    for c in 0..3 {
                        out[c] += weight[c] * std::f64::consts::PI * l[c];
                    }
                    break;
                }
                Traced::Black => break,
            };
            bounce += 1;
        }
        out
    }

    /// Radiance (W/(m²·sr) per channel) seen from `eye` along unit `d`, by one estimate: B/π
    /// of the first surface point the ray meets (ideal diffuse surfaces), B from
    /// [`Self::radiosity_at`]; black where the ray leaves the scene or meets the back of a
    /// one-sided surface, as in the renderer.
    pub fn radiance_along(
        &self,
        rng: &mut Pcg32,
        eye: DVec3,
        d: DVec3,
        strata: &mut Vec<(f64, f64)>,
    ) -> [f64; 3] {
        let Some((p, normal, surface, element)) = self.seen(eye, d) else {
            return if self.rays.closest_hit(eye, d).is_none() {
                self.sky_radiance(d)
            } else {
                [0.0; 3]
            };
        };
        self.radiosity_at(rng, p, normal, surface, element, strata)
            .map(|b| b / std::f64::consts::PI)
    }

    /// Whether the first point seen from `eye` along unit `d` emits.
    pub fn sees_emitter(&self, eye: DVec3, d: DVec3) -> bool {
        self.seen(eye, d)
            .is_some_and(|(_, _, _, e)| self.emission[e.0 as usize].iter().any(|&x| x > 0.0))
    }

    /// The first point seen from `eye` along unit `d`: position, normal of the side seen,
    /// surface, element; `None` for a miss or the back of a one-sided surface.
    fn seen(&self, eye: DVec3, d: DVec3) -> Option<(DVec3, DVec3, usize, ElementId)> {
        let hit = self.rays.closest_hit(eye, d)?;
        let tri = &self.mesh.triangles[hit.triangle as usize];
        let [a, b, c] = tri.vertices.map(|v| self.mesh.vertices[v.0 as usize]);
        let geometric = (b - a).cross(c - a);
        let front = geometric.dot(d) < 0.0;
        let element = if front { Some(tri.front) } else { tri.back }?;
        let normal = geometric.normalize() * if front { 1.0 } else { -1.0 };
        let surface = self.mesh.element(element).surface.0 as usize;
        Some((eye + d * hit.t, normal, surface, element))
    }

    /// Radiosity (W/m² per channel) at `p` on element `e` of surface `s`:
    /// E + ρ·(direct + indirect).
    fn radiosity_at(
        &self,
        rng: &mut Pcg32,
        p: DVec3,
        n: DVec3,
        s: usize,
        e: ElementId,
        strata: &mut Vec<(f64, f64)>,
    ) -> [f64; 3] {
        let rho = self.reflectance[e.0 as usize];
        let mut b = self.emission[e.0 as usize];
        if rho.iter().all(|&r| r <= 0.0) {
            return b;
        }
        let mut h = self.direct(rng, p, n, s, LIGHT_SAMPLES);
        stratified_2d(rng, HEMISPHERE_RAYS, strata);
        let hemisphere = std::mem::take(strata);
        for &(u1, u2) in &hemisphere {
            let d = cosine_direction(n, u1, u2);
            let r = self.reflected_along(rng, p, n, s, d);
            for c in 0..3 {
                h[c] += r[c] / HEMISPHERE_RAYS as f64;
            }
        }
        *strata = hemisphere;
        for c in 0..3 {
            b[c] += rho[c] * h[c];
        }
        b
    }

    /// One batch's estimate of surface `s`'s area-averaged radiosity from `points` points:
    /// area-uniform over its elements (every side the solve has for the surface), stratified
    /// along their running area in mesh order (neighbours in space, mostly) so that each point
    /// has a slice of 1/`points` of the surface. `stream` numbers the batch among all the
    /// check draws, so each has a random stream of its own whatever thread runs it.
    pub fn batch(
        &self,
        s: usize,
        stream: u64,
        points: usize,
        monitor: Monitor<'_>,
    ) -> Result<BatchMean> {
        let ids = &self.mesh.surface_elements[s];
        let mut cumulative = Vec::with_capacity(ids.len());
        let mut total = 0.0;
        for &id in ids {
            total += self.mesh.element(id).area;
            cumulative.push(total);
        }
        if ids.is_empty() || points == 0 || total.is_nan() || total <= 0.0 {
            // Nothing meshed: nothing to estimate (the report says so by its zero area).
            return Ok([0.0; 3]);
        }
        let mut rng = Pcg32::new(self.seed, stream);
        let mut strata = Vec::new();
        let mut sum = [0.0; 3];
        for k in 0..points {
            if k % CANCEL_EVERY == 0 {
                monitor.check("check")?;
            }
            let target = (k as f64 + rng.next_f64()) / points as f64 * total;
            let (e, u) = by_running_area(&cumulative, target);
            let id = ids[e];
            let (p, mut n) = uniform_point(self.mesh, id, u, rng.next_f64());
            if n.dot(self.mesh.element(id).normal) < 0.0 {
                n = -n;
            }
            let b = self.radiosity_at(&mut rng, p, n, s, id, &mut strata);
            for c in 0..3 {
                sum[c] += b[c];
            }
        }
        Ok(sum.map(|x| x / points as f64))
    }
}
