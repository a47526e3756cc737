//! Direct light from the scene's lights that are not surfaces ([`crate::scene::lights`]):
//! point, spot and photometric sources, the sun and the sky.
//!
//! The radiosity equation takes them as a source term: an element that receives direct
//! irradiance H_d reflects ρ·H_d, so it enters the system as emission E + ρ·H_d and the solve
//! carries every later bounce (Cohen & Wallace 1993, §2.5; Lightscape's "direct illumination
//! from point sources"). The direct part itself is computed here:
//!
//! - **Point sources**: H = I(ω)·cos θ / d² at a point, with one shadow ray, exact. Over an
//!   element the average is (1/A) ∫ I cos θ / d² dA, and for a constant I the integral is
//!   I·Ω, Ω the solid angle the element subtends at the light (Van Oosterom & Strackee 1983),
//!   exact however close the light. For a varying I and for shadows, the element's quadrature
//!   points weight I·V by their kernel, and Ω sets the total: exact where the element is wholly
//!   lit or wholly shadowed by an isotropic light.
//! - **Sun**: H = E_sun·max(0, n·s)·V, one shadow ray towards the sun.
//! - **Sky**: H = ∫ L_sky(ω) V(ω) cos θ dω, estimated with cosine-weighted rays (Malley's
//!   method): π times the mean sky radiance of the rays that leave the scene. Unbiased; its
//!   noise falls as the element's rays grow ([`SKY_RAYS_PER_POINT`] at each quadrature point).

// Per-channel loops index the same three channels of several arrays at once.
#![allow(clippy::needless_range_loop)]

use crate::accel::Visibility;
use crate::error::Result;
use crate::mesh::sample::{QuadratureLevel, QuadraturePoint, quadrature};
use crate::mesh::{ElementId, Mesh};
use crate::progress::Monitor;
use crate::sampling::cosine_direction;
use crate::sampling::rng::{Pcg32, stratified_2d};
use crate::scene::Scene;
use crate::scene::lights::{Emission, LightKind, SkyLight};
use glam::DVec3;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Cosine-weighted sky rays at each quadrature point of an element (24 points for a quad at
/// the fine rule, so 384 rays per element: a few per cent of noise on one element, far less
/// on a surface of many).
pub const SKY_RAYS_PER_POINT: usize = 16;

/// Points at which an element's visibility of a point source or sun is taken again when its
/// quadrature points disagree (a shadow's edge crosses it): 16 × 16 strata, so that the lit
/// fraction of an element crossed by a straight edge is within about 1/16² of the truth.
pub const PENUMBRA_POINTS: usize = 256;

/// The seed of the penumbrae's streams, one per element ("penumbra" in ASCII, truncated).
const PENUMBRA_STREAMS: u64 = 0x7065_6e75_6d62;

/// A point source as the direct light needs it.
#[derive(Clone, Debug)]
struct PointSource {
    position: DVec3,
    intensity: [f64; 3],
    emission: Emission,
    group: usize,
}

/// A sun as the direct light needs it.
#[derive(Clone, Debug)]
struct Sun {
    direction: DVec3,
    irradiance: [f64; 3],
    group: usize,
}

/// The scene's lights that are not surfaces, in metres, each with its light group's index
/// ([`crate::scene::light_groups::LightGroups`]).
#[derive(Clone, Debug, Default)]
pub struct LightSources {
    points: Vec<PointSource>,
    suns: Vec<Sun>,
    skies: Vec<(SkyLight, usize)>,
    /// Length of a ray that leaves the scene from any point in it (m).
    far: f64,
    /// How far shadow rays start off their surface.
    lift: crate::mesh::LiftFrame,
}

impl LightSources {
    /// Where a shadow ray from `p` (unit normal `n`) towards unit `d` starts: lifted off the
    /// surface, then stepped back 1.5 lifts along the ray. Segment tests skip a lift's length
    /// at each end ([`crate::mesh::Mesh::lift_at`]); from the lifted point alone, a wall within
    /// that length ahead of `p` — a floor point at the foot of a sunlit wall — would be
    /// skipped and let the sun leak under it. Stepped back, the skipped part lies behind
    /// `p`, where the receiver's own plane is crossed (the start is below it whenever the
    /// step reaches past the lift).
    fn shadow_start(&self, p: DVec3, n: DVec3, d: DVec3) -> DVec3 {
        let lift = self.lift.at(p);
        p + n * lift - d * (1.5 * lift)
    }

    /// The lights of `scene`, meshed at `mesh_scale` (the scene's diagonal, m): shadow rays
    /// are lifted as if the largest surface were that long, about the scene's centre.
    /// [`LightSources::for_mesh`] lifts them as the mesh's ray casters need.
    pub fn new(scene: &Scene, mesh_scale: f64) -> LightSources {
        let (lo, hi) = scene.bounds();
        let centre = (lo + hi) * 0.5;
        let frame = crate::mesh::LiftFrame {
            origin: if centre.is_finite() {
                centre
            } else {
                DVec3::ZERO
            },
            largest_surface: mesh_scale,
        };
        LightSources::with_frame(scene, mesh_scale, frame)
    }

    /// The lights of `scene` for rays cast in `mesh`.
    pub fn for_mesh(scene: &Scene, mesh: &crate::mesh::Mesh) -> LightSources {
        LightSources::with_frame(scene, mesh.scale, mesh.lift_frame())
    }

    fn with_frame(scene: &Scene, mesh_scale: f64, lift: crate::mesh::LiftFrame) -> LightSources {
        let groups = scene.light_groups();
        let mut sources = LightSources {
            far: 4.0 * mesh_scale.max(f64::MIN_POSITIVE),
            lift,
            ..Default::default()
        };
        for (k, light) in scene.lights.iter().enumerate() {
            let group = groups.of_light[k];
            match &light.kind {
                LightKind::Point {
                    position,
                    intensity,
                    emission,
                    opening,
                } if opening.is_empty() => sources.points.push(PointSource {
                    position: *position,
                    intensity: *intensity,
                    emission: emission.clone(),
                    group,
                }),
                // An area luminaire: each point of its opening with its share.
                LightKind::Point {
                    position,
                    intensity,
                    emission,
                    opening,
                } => {
                    let share = 1.0 / opening.len() as f64;
                    for offset in opening {
                        sources.points.push(PointSource {
                            position: *position + *offset,
                            intensity: intensity.map(|i| i * share),
                            emission: emission.clone(),
                            group,
                        });
                    }
                }
                LightKind::Sun {
                    direction,
                    irradiance,
                } => sources.suns.push(Sun {
                    direction: *direction,
                    irradiance: *irradiance,
                    group,
                }),
                LightKind::Sky(sky) => sources.skies.push((sky.clone(), group)),
            }
        }
        sources
    }

    /// True when the scene has no such lights.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty() && self.suns.is_empty() && self.skies.is_empty()
    }

    /// True when the scene has a sky (rays that leave the scene see light).
    pub fn has_sky(&self) -> bool {
        !self.skies.is_empty()
    }

    /// Radiance (W/(m²·sr)) arriving along a ray that leaves the scene in unit direction `d`:
    /// every sky's (0 without one). Suns are not seen this way (a direction has measure 0).
    pub fn sky_radiance(&self, d: DVec3) -> [f64; 3] {
        let mut l = [0.0; 3];
        for (sky, _) in &self.skies {
            let r = sky.radiance(d);
            for c in 0..3 {
                l[c] += r[c];
            }
        }
        l
    }

    /// Irradiance (W/m², per channel) at `p` (unit normal `n` of its live side) from every
    /// point source and sun, one shadow ray each: exact. Added into `out[group]` by light
    /// group when `by_group` is given, else all into `out[0]`.
    pub fn punctual_at(
        &self,
        occluders: &dyn Visibility,
        p: DVec3,
        n: DVec3,
        by_group: bool,
        out: &mut [[f64; 3]],
    ) {
        for light in &self.points {
            let to = light.position - p;
            let d2 = to.length_squared();
            let cos = n.dot(to);
            if cos <= 0.0 || d2 <= 0.0 {
                continue;
            }
            let d = d2.sqrt();
            let f = light.emission.factor(-to / d);
            if f <= 0.0 || !occluders.segment_clear(self.shadow_start(p, n, to / d), light.position)
            {
                continue;
            }
            let k = f * cos / (d * d2);
            let slot = &mut out[if by_group { light.group } else { 0 }];
            for c in 0..3 {
                slot[c] += light.intensity[c] * k;
            }
        }
        for sun in &self.suns {
            let cos = n.dot(sun.direction);
            if cos <= 0.0
                || !occluders.segment_clear(
                    self.shadow_start(p, n, sun.direction),
                    p + sun.direction * self.far,
                )
            {
                continue;
            }
            let slot = &mut out[if by_group { sun.group } else { 0 }];
            for c in 0..3 {
                slot[c] += sun.irradiance[c] * cos;
            }
        }
    }

    /// One estimate of the sky's irradiance (W/m²) at `p` (unit normal `n`) from cosine
    /// directions at `strata`: π · mean of the sky radiance along the rays that leave the
    /// scene unblocked. Added into `out[group]` (or `out[0]`), as [`Self::punctual_at`].
    pub fn sky_at(
        &self,
        occluders: &dyn Visibility,
        p: DVec3,
        n: DVec3,
        strata: &[(f64, f64)],
        by_group: bool,
        out: &mut [[f64; 3]],
    ) {
        if self.skies.is_empty() || strata.is_empty() {
            return;
        }
        let start = p + n * self.lift.at(p);
        let weight = PI / strata.len() as f64;
        for &(u1, u2) in strata {
            let d = cosine_direction(n, u1, u2);
            if !occluders.segment_clear(start, p + d * self.far) {
                continue;
            }
            for (sky, group) in &self.skies {
                let l = sky.radiance(d);
                let slot = &mut out[if by_group { *group } else { 0 }];
                for c in 0..3 {
                    slot[c] += weight * l[c];
                }
            }
        }
    }

    /// Average irradiance over element `id` from the point sources and suns (W/m²), into
    /// `out` by group or in total as [`Self::punctual_at`]: per point source, the exact
    /// solid angle of the element times the kernel-weighted mean of I·V over its quadrature
    /// `points` (see the module documentation); per sun, E·cos θ times the visible fraction.
    /// Where the quadrature points disagree on visibility (a shadow's edge, or a spot's cone
    /// or a luminaire's cut-off, crosses the element) the visibility is taken again at [`PENUMBRA_POINTS`] stratified random
    /// points: the fixed points would bias every edge element the same way. Those points
    /// come from a stream of the element's own that no seed changes, so that the solve's
    /// source term and the final gather, which subtracts this direct part from the solved
    /// light to find the indirect part, get the very same value.
    pub fn punctual_over_element(
        &self,
        mesh: &Mesh,
        id: ElementId,
        occluders: &dyn Visibility,
        points: &[QuadraturePoint],
        by_group: bool,
        out: &mut [[f64; 3]],
    ) {
        let rng = &mut Pcg32::new(PENUMBRA_STREAMS, u64::from(id.0));
        if self.points.is_empty() && self.suns.is_empty() {
            return;
        }
        let element = mesh.element(id);
        let (corners, count) = mesh.element_polygon(id);
        let corners = &corners[..count];
        let normal = element.normal;
        // Stratified uniform points over the element, drawn once if a penumbra needs them.
        let mut penumbra: Option<Vec<QuadraturePoint>> = None;
        let penumbra_points = |rng: &mut Pcg32| -> Vec<QuadraturePoint> {
            let mut strata = Vec::new();
            stratified_2d(rng, PENUMBRA_POINTS, &mut strata);
            let weight = 1.0 / strata.len() as f64;
            strata
                .iter()
                .map(|&(u1, u2)| {
                    let (position, normal) = crate::mesh::sample::uniform_point(mesh, id, u1, u2);
                    QuadraturePoint {
                        position,
                        normal,
                        weight,
                    }
                })
                .collect()
        };
        for light in &self.points {
            // Only the live side facing the light receives it.
            if normal.dot(light.position - corners[0]) <= 0.0 {
                continue;
            }
            let omega = polygon_solid_angle(light.position, corners);
            if omega <= 0.0 {
                continue;
            }
            let gather = |points: &[QuadraturePoint]| {
                let (mut weighted, mut kernel_sum, mut lit, mut dark) = ([0.0; 3], 0.0, 0, 0);
                for q in points {
                    let to = light.position - q.position;
                    let d2 = to.length_squared();
                    let cos = q.normal.dot(to);
                    if cos <= 0.0 || d2 <= 0.0 {
                        continue;
                    }
                    let d = d2.sqrt();
                    let k = q.weight * cos / (d * d2);
                    kernel_sum += k;
                    let f = light.emission.factor(-to / d);
                    if f <= 0.0 {
                        // Outside a spot's cone or a luminaire's cut-off: an edge of the light
                        // crosses the element as a shadow's would.
                        dark += 1;
                        continue;
                    }
                    if occluders.segment_clear(
                        self.shadow_start(q.position, q.normal, to / d),
                        light.position,
                    ) {
                        lit += 1;
                        for c in 0..3 {
                            weighted[c] += k * f * light.intensity[c];
                        }
                    } else {
                        dark += 1;
                    }
                }
                (weighted, kernel_sum, lit > 0 && dark > 0)
            };
            let (mut weighted, mut kernel_sum, mixed) = gather(points);
            if mixed {
                let fine = penumbra.get_or_insert_with(|| penumbra_points(rng));
                (weighted, kernel_sum, _) = gather(fine);
            }
            if kernel_sum <= 0.0 {
                continue;
            }
            let scale = omega / element.area / kernel_sum;
            let slot = &mut out[if by_group { light.group } else { 0 }];
            for c in 0..3 {
                slot[c] += weighted[c] * scale;
            }
        }
        for sun in &self.suns {
            let cos = normal.dot(sun.direction);
            if cos <= 0.0 {
                continue;
            }
            let visible = |points: &[QuadraturePoint]| {
                let (mut seen, mut lit, mut dark) = (0.0, 0, 0);
                for q in points {
                    if occluders.segment_clear(
                        self.shadow_start(q.position, q.normal, sun.direction),
                        q.position + sun.direction * self.far,
                    ) {
                        seen += q.weight;
                        lit += 1;
                    } else {
                        dark += 1;
                    }
                }
                (seen, lit > 0 && dark > 0)
            };
            let (mut seen, mixed) = visible(points);
            if mixed {
                let fine = penumbra.get_or_insert_with(|| penumbra_points(rng));
                seen = visible(fine).0;
            }
            let slot = &mut out[if by_group { sun.group } else { 0 }];
            for c in 0..3 {
                slot[c] += sun.irradiance[c] * cos * seen;
            }
        }
    }
}

/// Solid angle (sr) that the convex planar polygon `corners` subtends at `p`, by fanning it
/// into triangles and Van Oosterom & Strackee's formula for each (IEEE Trans. Biomed. Eng.
/// 30(2), 1983): tan(Ω/2) = |a·(b×c)| / (abc + (a·b)c + (a·c)b + (b·c)a).
pub fn polygon_solid_angle(p: DVec3, corners: &[DVec3]) -> f64 {
    let mut total = 0.0;
    for k in 1..corners.len().saturating_sub(1) {
        let (a, b, c) = (corners[0] - p, corners[k] - p, corners[k + 1] - p);
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let numerator = a.dot(b.cross(c)).abs();
        let denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
        let half = numerator.atan2(denominator);
        total += 2.0 * half;
    }
    total
}

/// Direct irradiance of every element from the lights that are not surfaces.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ElementDirect {
    /// Per light group ([`crate::scene::light_groups::LightGroups`] order), per element,
    /// W/m²; empty when the scene has no such lights.
    pub by_group: Vec<Vec<[f64; 3]>>,
    /// Their sum per element (empty when the scene has no such lights).
    pub total: Vec<[f64; 3]>,
}

impl ElementDirect {
    /// The direct irradiance of element `i` (0 without lights).
    pub fn of(&self, i: usize) -> [f64; 3] {
        self.total.get(i).copied().unwrap_or([0.0; 3])
    }
}

/// Every element's average direct irradiance from the scene's point sources, suns and skies,
/// by light group, at the fine quadrature rule (the same points the final gather uses), with
/// shadow rays through `occluders`; seeded per element, so the same on any thread count.
/// Reports progress as stage "direct light" (elements) and stops at `monitor`'s cancel token
/// between chunks: a scene with thousands of lights makes this the long stage.
pub fn element_direct(
    scene: &Scene,
    mesh: &Mesh,
    occluders: &dyn Visibility,
    seed: u64,
    monitor: Monitor<'_>,
) -> Result<ElementDirect> {
    let sources = LightSources::for_mesh(scene, mesh);
    if sources.is_empty() {
        return Ok(ElementDirect::default());
    }
    let groups = scene.light_groups().len();
    let one = |i: usize| -> Vec<[f64; 3]> {
        let id = ElementId(i as u32);
        let mut out = vec![[0.0; 3]; groups];
        let mut points = Vec::new();
        quadrature(mesh, id, QuadratureLevel::Fine, &mut points);
        sources.punctual_over_element(mesh, id, occluders, &points, true, &mut out);
        if sources.has_sky() {
            let mut rng = Pcg32::new(seed ^ 0x736b_795f, u64::from(id.0));
            let mut strata = Vec::new();
            let mut sky = vec![[0.0; 3]; groups];
            for q in &points {
                stratified_2d(&mut rng, SKY_RAYS_PER_POINT, &mut strata);
                sky.iter_mut().for_each(|s| *s = [0.0; 3]);
                sources.sky_at(occluders, q.position, q.normal, &strata, true, &mut sky);
                for (o, s) in out.iter_mut().zip(&sky) {
                    for c in 0..3 {
                        o[c] += q.weight * s[c];
                    }
                }
            }
        }
        out
    };
    monitor.progress.start("direct light", mesh.len() as u64);
    let mut by_group = vec![vec![[0.0; 3]; mesh.len()]; groups];
    let mut total = vec![[0.0; 3]; mesh.len()];
    for start in (0..mesh.len()).step_by(DIRECT_CHUNK) {
        monitor.check("direct light")?;
        let end = (start + DIRECT_CHUNK).min(mesh.len());
        let chunk: Vec<Vec<[f64; 3]>> = (start..end).into_par_iter().map(one).collect();
        for (k, element) in chunk.iter().enumerate() {
            let i = start + k;
            for (g, h) in element.iter().enumerate() {
                by_group[g][i] = *h;
                for c in 0..3 {
                    total[i][c] += h[c];
                }
            }
        }
        monitor.progress.advance((end - start) as u64);
    }
    monitor.progress.finish();
    Ok(ElementDirect { by_group, total })
}

/// Elements between two progress reports (and looks at the cancel token) of
/// [`element_direct`].
const DIRECT_CHUNK: usize = 1024;

#[cfg(test)]
mod tests {
    use super::polygon_solid_angle;
    use glam::DVec3;
    use std::f64::consts::PI;

    /// A square of side 2 at distance 1 subtends 2π/3 (a sixth of the sphere: a cube's face
    /// seen from its centre), and a tiny one A·cos θ / d².
    #[test]
    fn solid_angles_of_squares() {
        let face = [
            DVec3::new(-1.0, -1.0, 1.0),
            DVec3::new(1.0, -1.0, 1.0),
            DVec3::new(1.0, 1.0, 1.0),
            DVec3::new(-1.0, 1.0, 1.0),
        ];
        assert!((polygon_solid_angle(DVec3::ZERO, &face) - 4.0 * PI / 6.0).abs() < 1e-12);
        let s = 1e-3;
        let tiny = [
            DVec3::new(3.0, 0.0, 4.0),
            DVec3::new(3.0 + s, 0.0, 4.0),
            DVec3::new(3.0 + s, s, 4.0),
            DVec3::new(3.0, s, 4.0),
        ];
        let expected = s * s * (4.0 / 5.0) / 25.0;
        let got = polygon_solid_angle(DVec3::ZERO, &tiny);
        assert!((got / expected - 1.0).abs() < 1e-3, "{got} {expected}");
    }
}
