//! Final gather ("regathering", as Lightscape called it): at every point a pixel sees, the
//! light arriving there is computed afresh from the solved scene instead of being read from
//! the element mesh, so shadows and contact darkening are as sharp as the pixels even over
//! coarse elements.
//!
//! Radiance leaving a visible point p (normal n, reflectance ρ, emission E) is
//!
//!   L(p) = (E + ρ · (H_direct(p) + H_indirect(p))) / π,
//!
//! with H the irradiance in W/m²:
//!
//! - H_direct: from every emitting surface s, E_s · F(p → s) · V, where F is the exact
//!   unoccluded point-to-polygon form factor (Lambert's contour formula) and V the visible
//!   fraction of s seen from p, weighted by the kernel cos θ_p cos θ_s / r², estimated with
//!   shadow rays stratified over the emitter's area. Fully lit points are therefore exact and
//!   noise appears only in penumbrae, where it falls as the rays are stratified.
//! - H_indirect, either
//!   - interpolated from the solution: per element, H_ind = (B − E)/ρ − H_direct(element),
//!     the solved reflected light less the direct part computed the same way as at pixels,
//!     then spread to vertices by docs/method.md's rules (no rays per pixel: smooth and cheap),
//!     and within the contact band read from the contact field instead (smooth shading); or
//!   - gathered: cosine-weighted rays over the hemisphere, each taking the reflected
//!     radiosity of the point it hits, ρ · (H_direct + H_indirect) there (E being counted
//!     once, directly), with H_direct from one shadow ray and H_indirect interpolated, or,
//!     near contact lines, read from the contact field (`light/contact_field.rs`), which
//!     holds the light that bounces to and fro across a contact. With cosine-weighted
//!     directions the estimator of ∫ L cos θ dω is the plain mean.
//!
//! Randomness comes from the render's per-row generators and the contact field's per-node
//! ones, so images are bit-identical for a seed on any thread count.

use super::contact_field::{BandLight, ContactField, ReflectingHit};
use super::contact_lines::ContactLines;
use crate::accel::{Visibility, segment_clear_lifted};
use crate::error::{Error, Result};
use crate::formfactor::analytic::kernel;
use crate::mesh::sample::{QuadratureLevel, QuadraturePoint, quadrature};
use crate::mesh::{ElementId, Mesh};
use crate::progress::Monitor;
use crate::sampling::cosine_direction;
use crate::sampling::emitters::{AreaTriangles, emitting_sides};
use crate::sampling::rng::Pcg32;
use crate::scene::Scene;
use crate::shade::{Shaded, interpolate_field};
use crate::shade::{Shading, vertex_radiosity};
use crate::sources::LightSources;
use glam::DVec3;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Settings of the final gather.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FinalGather {
    /// Shadow rays per emitting surface per image sample (at least 1).
    pub shadow_rays: u32,
    /// Hemisphere rays per image sample for indirect light everywhere; 0 interpolates the
    /// indirect irradiance of the solution instead (except near contact lines, see
    /// `contact_rays`).
    pub indirect_rays: u32,
    /// Hemisphere rays per image sample near contact lines (where a block stands on the
    /// floor) when `indirect_rays` is 0: there the indirect light changes faster than the
    /// elements can follow (contact darkening), so it is gathered, blending into the
    /// interpolated value over a band a few elements wide; the rays' hits there read the
    /// contact field, solved over every bounce before the render. 0 turns this off (with
    /// smooth shading the field is still read instead of the interpolated solution).
    pub contact_rays: u32,
}

/// A gather of direct light only: 4 shadow rays per emitter, the indirect light
/// interpolated from the solution. What a render gets for the counts a user leaves out when
/// the preset has no final gather of its own.
impl Default for FinalGather {
    fn default() -> FinalGather {
        FinalGather {
            shadow_rays: 4,
            indirect_rays: 0,
            contact_rays: 0,
        }
    }
}

/// The most rays of either kind a final gather may ask for per image sample.
pub const MAX_GATHER_RAYS: u32 = 4096;

/// Shadow rays per quadrature point when the direct irradiance of elements is computed (for
/// the indirect split): 8 × 24 points per quad element keeps its sampling error well below
/// the solve's own.
const ELEMENT_SHADOW_RAYS: usize = 8;

impl FinalGather {
    /// Hemisphere strata per image sample.
    pub fn hemisphere_rays(&self) -> u32 {
        if self.indirect_rays > 0 {
            self.indirect_rays
        } else {
            self.contact_rays
        }
    }

    /// Refuses a gather with no shadow rays, or with more than [`MAX_GATHER_RAYS`] rays of any
    /// kind per sample.
    pub fn validate(&self) -> Result<()> {
        if self.shadow_rays == 0
            || self.shadow_rays > MAX_GATHER_RAYS
            || self.indirect_rays > MAX_GATHER_RAYS
            || self.contact_rays > MAX_GATHER_RAYS
        {
            return Err(Error::InvalidOption {
                problem: format!(
                    "a final gather with {} shadow rays, {} indirect rays and {} contact rays per sample was asked for",
                    self.shadow_rays, self.indirect_rays, self.contact_rays
                ),
                fix: format!(
                    "give between 1 and {MAX_GATHER_RAYS} shadow rays and at most {MAX_GATHER_RAYS} indirect and contact rays"
                ),
            });
        }
        Ok(())
    }
}

/// An emitting side of a surface as the gather samples it.
struct Emitter {
    surface: u32,
    /// Triangles counter-clockwise about the emitting side's normal, sampled by area.
    shape: AreaTriangles,
    /// Each triangle's unit normal.
    normals: Vec<DVec3>,
    emission: [f64; 3],
}

impl Emitter {
    /// The area-uniform point of the emitter for (u1, u2) ∈ [0, 1)², with its normal; u1
    /// picks the triangle by area and is reused within it, so stratified inputs stay
    /// stratified.
    fn point(&self, u1: f64, u2: f64) -> (DVec3, DVec3) {
        let (q, k) = self.shape.point(u1, u2);
        (q, self.normals[k])
    }
}

/// Tries at most this many points of an emitter for one stratum before giving up on it.
const EMITTER_TRIES: u32 = 16;

impl Emitter {
    fn area(&self) -> f64 {
        self.shape.area()
    }

    /// A point of the emitter that `p` (unit normal `n`) sees the front of, for the stratum
    /// (u1, u2), with its normal and form-factor kernel cos θ_p cos θ_q / r² (> 0), with d
    /// unnormalised: (n · d)(−n_q · d) / r⁴. Where the emitter straddles `p`'s tangent plane,
    /// points behind it are redrawn (`rng::redraw`, so that accepted points are uniform over
    /// the part in view): the visible fraction is that part's, and a stratum that fell
    /// behind would otherwise weigh nothing, which with few strata drops the emitter's light
    /// now and then.
    fn point_in_view(&self, p: DVec3, n: DVec3, u1: f64, u2: f64) -> Option<(DVec3, DVec3, f64)> {
        crate::sampling::rng::redraws(u1, u2, EMITTER_TRIES).find_map(|(v1, v2)| {
            let (q, nq) = self.point(v1, v2);
            let w = kernel(p, n, q, nq);
            (w > 0.0).then_some((q, nq, w))
        })
    }
}

/// What the gather needs of the scene and its solution, computed once per render.
pub struct GatherScene {
    emitters: Vec<Emitter>,
    /// Point sources, suns and skies ([`crate::sources`]): point sources and suns are direct
    /// light, exact at each point; the sky's light reaches pixels through the solution
    /// (interpolated like the indirect light) and through the rays that leave the scene.
    sources: LightSources,
    /// ρ and E of each element.
    reflectance: Vec<[f64; 3]>,
    emission: Vec<[f64; 3]>,
    /// Reflected radiosity B − E per element, W/m².
    reflected: Vec<[f64; 3]>,
    /// Indirect irradiance per element and per vertex, W/m².
    indirect: Vec<[f64; 3]>,
    indirect_vertex: Vec<[f64; 3]>,
    /// Half-width (m) of the band around contact lines where indirect light is gathered.
    contact_band: f64,
    contact_lines: ContactLines,
    /// Indirect irradiance near contact lines over every bounce, finer than the elements
    /// (empty until [`GatherScene::resolve_contacts`]).
    pub(super) contact_field: ContactField,
    seed: u64,
    /// How far shadow rays' ends are lifted off their surfaces.
    lift: crate::mesh::LiftFrame,
}

/// A point seen along a ray.
struct SurfacePoint {
    element: ElementId,
    position: DVec3,
    /// Unit normal of the side seen.
    normal: DVec3,
}

impl GatherScene {
    /// Prepares the gather for a solved scene: emitters, reflected radiosity, and the
    /// indirect irradiance of each element (see the module documentation).
    pub fn new(
        scene: &Scene,
        mesh: &Mesh,
        element_radiosity: &[[f64; 3]],
        occluders: &dyn Visibility,
        seed: u64,
    ) -> GatherScene {
        let emission = crate::mesh::reflectance::element_emissions(scene, mesh);
        // A surface with an emission texture is sampled with its mean emission (its total
        // power exact); the texture's variation within it is seen only through the solution.
        let surface_emission = crate::mesh::reflectance::surface_emissions(scene, mesh, &emission);
        let mut emitters = Vec::new();
        for (s, surface) in scene.surfaces.iter().enumerate() {
            let material = scene.material_of(crate::scene::SurfaceId(s as u32));
            if !material.is_emitter() {
                continue;
            }
            let poly = &surface.polygon;
            for triangles in emitting_sides(&poly.points, &poly.triangles, surface.two_sided) {
                let normals = triangles
                    .iter()
                    .map(|&[a, b, c]| (b - a).cross(c - a).normalize_or_zero())
                    .collect();
                let shape = AreaTriangles::new(triangles);
                if shape.area() > 0.0 {
                    emitters.push(Emitter {
                        surface: s as u32,
                        shape,
                        normals,
                        emission: surface_emission[s],
                    });
                }
            }
        }
        let reflectance = crate::mesh::reflectance::element_reflectances(scene, mesh);
        let reflected: Vec<[f64; 3]> = element_radiosity
            .iter()
            .zip(&emission)
            .map(|(b, e)| [0, 1, 2].map(|c| (b[c] - e[c]).max(0.0)))
            .collect();
        // Two typical element sizes: the elements next to a contact are the ones whose
        // interpolated indirect light is wrong.
        let contact_band = 2.0 * (scene.total_area() / mesh.len().max(1) as f64).sqrt();
        let mut gather = GatherScene {
            emitters,
            sources: LightSources::for_mesh(scene, mesh),
            reflectance,
            emission,
            reflected,
            indirect: Vec::new(),
            indirect_vertex: Vec::new(),
            contact_band,
            contact_lines: ContactLines::new(&mesh.contact_lines, contact_band, mesh.scale),
            contact_field: ContactField::empty(),
            seed,
            lift: mesh.lift_frame(),
        };
        let indirect: Vec<[f64; 3]> = (0..mesh.len())
            .into_par_iter()
            .map(|i| gather.element_indirect(mesh, ElementId(i as u32), occluders, seed))
            .collect();
        gather.indirect_vertex = vertex_radiosity(mesh, &indirect);
        gather.indirect = indirect;
        gather
    }

    /// H_ind = (B − E)/ρ − H_direct over element `id`, clamped at 0 (0 where ρ is 0: the
    /// value is never used there).
    fn element_indirect(
        &self,
        mesh: &Mesh,
        id: ElementId,
        occluders: &dyn Visibility,
        seed: u64,
    ) -> [f64; 3] {
        let i = id.0 as usize;
        let rho = self.reflectance[i];
        if rho.iter().all(|&r| r <= 0.0) {
            return [0.0; 3];
        }
        let mut points: Vec<QuadraturePoint> = Vec::new();
        quadrature(mesh, id, QuadratureLevel::Fine, &mut points);
        // Its own stream: elements are independent work items.
        let mut rng = Pcg32::new(seed ^ 0x6761_7468_6572, u64::from(id.0));
        let mut strata = Vec::new();
        let mut direct = [0.0; 3];
        let surface = mesh.element(id).surface.0;
        for q in &points {
            crate::sampling::rng::stratified_2d(&mut rng, ELEMENT_SHADOW_RAYS, &mut strata);
            let h = self.emitters_direct(q.position, q.normal, surface, &strata, occluders);
            for c in 0..3 {
                direct[c] += q.weight * h[c];
            }
        }
        // Point sources and suns as the solve took them (the same points, penumbrae
        // included), so that what is subtracted is exactly what the solve added.
        let mut punctual = [[0.0; 3]];
        self.sources
            .punctual_over_element(mesh, id, occluders, &points, false, &mut punctual);
        for c in 0..3 {
            direct[c] += punctual[0][c];
        }
        [0, 1, 2].map(|c| {
            if rho[c] > 0.0 {
                (self.reflected[i][c] / rho[c] - direct[c]).max(0.0)
            } else {
                0.0
            }
        })
    }

    /// Direct irradiance (W/m²) at `p` with unit normal `n`: from every emitter but the
    /// surface `own` (a planar surface cannot light itself), with shadow rays at `strata`,
    /// and from every point source and sun, exact with one shadow ray each.
    fn direct(
        &self,
        p: DVec3,
        n: DVec3,
        own: u32,
        strata: &[(f64, f64)],
        occluders: &dyn Visibility,
    ) -> [f64; 3] {
        let mut h = [self.emitters_direct(p, n, own, strata, occluders)];
        self.sources.punctual_at(occluders, p, n, false, &mut h);
        h[0]
    }

    /// The emitting surfaces' share of [`Self::direct`].
    fn emitters_direct(
        &self,
        p: DVec3,
        n: DVec3,
        own: u32,
        strata: &[(f64, f64)],
        occluders: &dyn Visibility,
    ) -> [f64; 3] {
        let mut h = [0.0; 3];
        for emitter in &self.emitters {
            if emitter.surface == own {
                continue;
            }
            let form_factor: f64 = emitter
                .shape
                .triangles()
                .iter()
                .map(|t| crate::formfactor::analytic::point_to_polygon(p, n, t))
                .sum();
            if form_factor <= 0.0 {
                continue;
            }
            let visible = if let [(u1, u2)] = strata {
                form_factor - self.hidden_form_factor(emitter, p, n, *u1, *u2, occluders)
            } else {
                form_factor * self.visible_fraction(emitter, p, n, strata, occluders)
            };
            for (h, e) in h.iter_mut().zip(emitter.emission) {
                *h += e * visible;
            }
        }
        // No clamping: the one-ray estimate is F where its point is seen and below F, often
        // below 0, where it is hidden, and clamping each would brighten every umbra (the
        // pixel's radiosity is clamped once, in `radiosity_at`).
        h
    }

    /// The form-factor kernel's visible fraction of `emitter` from `p` (unit normal `n`)
    /// with a shadow ray at each stratum: exactly 1 when the emitter is wholly in view
    /// whatever the samples, and smooth in penumbrae, but biased by O(1/strata) (a ratio of
    /// estimates), so only for several strata.
    fn visible_fraction(
        &self,
        emitter: &Emitter,
        p: DVec3,
        n: DVec3,
        strata: &[(f64, f64)],
        occluders: &dyn Visibility,
    ) -> f64 {
        let mut seen = 0.0;
        let mut total = 0.0;
        for &(u1, u2) in strata {
            let Some((q, nq, w)) = emitter.point_in_view(p, n, u1, u2) else {
                continue;
            };
            total += w;
            if segment_clear_lifted(occluders, self.lift, p, n, q, nq) {
                seen += w;
            }
        }
        if total > 0.0 { seen / total } else { 0.0 }
    }

    /// An unbiased one-ray estimate of the form factor to the part of `emitter` that `p` does
    /// not see: A · cos θ_p cos θ_q / (π r²) at an area-uniform point q if it is hidden, else
    /// 0. Subtracted from the exact form factor it is exact where the emitter is wholly in
    /// view. The gather's rays take one shadow ray per hit, where the ratio of
    /// `visible_fraction` would lose 4 % of the light in a closed furnace with a block
    /// standing in it (`light/contact_field.rs`'s furnace test).
    fn hidden_form_factor(
        &self,
        emitter: &Emitter,
        p: DVec3,
        n: DVec3,
        u1: f64,
        u2: f64,
        occluders: &dyn Visibility,
    ) -> f64 {
        let (q, nq) = emitter.point(u1, u2);
        let k = kernel(p, n, q, nq);
        if k <= 0.0 || segment_clear_lifted(occluders, self.lift, p, n, q, nq) {
            return 0.0;
        }
        emitter.area() * k / PI
    }
}

/// Angle (radians) by which a camera ray that found no surface is nudged to tell a seam
/// between polygons from the sky: far below a pixel (1e-3 rad at 1000 pixels over 60°).
const SEAM_NUDGE: f64 = 1e-5;

/// Per-sample random numbers of one pixel: light strata and hemisphere strata, `per_sample`
/// of each kind for each image sample, stratified over the whole pixel and shuffled so that
/// a sample's position in the pixel and its strata are independent.
pub(crate) fn pixel_strata(
    rng: &mut Pcg32,
    samples: usize,
    per_sample: usize,
    out: &mut Vec<(f64, f64)>,
) {
    crate::sampling::rng::stratified_2d(rng, samples * per_sample, out);
    for k in (1..out.len()).rev() {
        let j = rng.below(k as u32 + 1) as usize;
        out.swap(k, j);
    }
}

/// Radiance (W/(m²·sr)) seen along a ray with the final gather: `light` holds the shadow-ray
/// strata, `hemisphere` the indirect-ray strata (empty: interpolate the indirect light).
#[allow(clippy::too_many_arguments)]
pub(crate) fn radiance_along(
    shaded: &Shaded<'_>,
    gather: &GatherScene,
    occluders: &dyn Visibility,
    origin: DVec3,
    direction: DVec3,
    shading: Shading,
    light: &[(f64, f64)],
    hemisphere: &[(f64, f64)],
    everywhere: bool,
) -> Sample {
    let seen = surface_point(shaded, origin, direction).or_else(|| {
        // A ray through the seam where polygons meet can slip between the f32 triangles:
        // black in a closed room, but with a sky it would show a bright speck. A miss is
        // believed only if two rays a hair to either side miss too.
        if !gather.sources.has_sky() || shaded.rays.closest_hit(origin, direction).is_some() {
            return None;
        }
        let side = direction.any_orthonormal_vector();
        let up = direction.cross(side);
        [side, up].into_iter().find_map(|offset| {
            let nudged = (direction + offset * SEAM_NUDGE).normalize();
            surface_point(shaded, origin, nudged)
        })
    });
    let Some(hit) = seen else {
        // Out of the scene: the sky, if there is one (black otherwise).
        let escaped = shaded.rays.closest_hit(origin, direction).is_none();
        return Sample {
            radiance: if escaped {
                gather.sources.sky_radiance(direction)
            } else {
                [0.0; 3]
            },
            emitter: false,
        };
    };
    let emitter = gather.emission[hit.element.0 as usize]
        .iter()
        .any(|&e| e > 0.0);
    let b = gather.radiosity_at(
        shaded,
        occluders,
        hit.element,
        hit.position,
        hit.normal,
        shading,
        light,
        hemisphere,
        everywhere,
    );
    Sample {
        radiance: b.map(|v| v / PI),
        emitter,
    }
}

/// Irradiance (W/m² per channel) arriving at the surface point seen along a ray, on its live
/// side: what the gather's [`GatherScene::radiosity_at`] multiplies by ρ, without ρ and E (an
/// illuminance image shows the light on a surface, not how the surface returns it). `None`
/// where the ray meets nothing or a black back side. Strata as [`radiance_along`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn irradiance_along(
    shaded: &Shaded<'_>,
    gather: &GatherScene,
    occluders: &dyn Visibility,
    origin: DVec3,
    direction: DVec3,
    shading: Shading,
    light: &[(f64, f64)],
    hemisphere: &[(f64, f64)],
    everywhere: bool,
) -> Option<[f64; 3]> {
    let hit = surface_point(shaded, origin, direction)?;
    Some(gather.irradiance_on_surface(
        shaded,
        occluders,
        hit.element,
        hit.position,
        hit.normal,
        shading,
        light,
        hemisphere,
        everywhere,
    ))
}

impl GatherScene {
    /// H_direct + H_indirect at point `p` of `element` (live-side normal `n`), the light
    /// [`Self::radiosity_at`] reflects, computed the same way (shadow rays at `light`,
    /// interpolated or gathered indirect light). On a black element the indirect part is
    /// gathered (its solution holds no reflected light to read it from) when hemisphere
    /// strata are given, else only the direct light counts.
    #[allow(clippy::too_many_arguments)]
    pub fn irradiance_on_surface(
        &self,
        shaded: &Shaded<'_>,
        occluders: &dyn Visibility,
        element: ElementId,
        p: DVec3,
        n: DVec3,
        shading: Shading,
        light: &[(f64, f64)],
        hemisphere: &[(f64, f64)],
        everywhere: bool,
    ) -> [f64; 3] {
        let i = element.0 as usize;
        let surface = shaded.mesh.element(element).surface.0;
        let direct = self.direct(p, n, surface, light, occluders);
        let black = self.reflectance[i].iter().all(|&r| r <= 0.0);
        let contact = self.contact_weight(p);
        let interpolated = || match shading {
            Shading::Flat => self.indirect[i],
            Shading::Smooth => self.indirect_with_weight(shaded.mesh, element, p, contact),
        };
        let weight = if everywhere || black { 1.0 } else { contact };
        let indirect = if hemisphere.is_empty() || weight <= 0.0 {
            if black { [0.0; 3] } else { interpolated() }
        } else {
            let gathered = self.gather_indirect(shaded, occluders, p, n, light, hemisphere);
            if weight >= 1.0 {
                gathered
            } else {
                let smooth = interpolated();
                [0, 1, 2].map(|c| weight * gathered[c] + (1.0 - weight) * smooth[c])
            }
        };
        [0, 1, 2].map(|c| (direct[c] + indirect[c]).max(0.0))
    }

    /// Radiosity (W/m²) leaving point `p` of element `element`, whose live side has unit
    /// normal `n`, gathered afresh: E + ρ·(H_direct + H_indirect) as in the module
    /// documentation. `light` are the strata of the shadow rays (one ray each, per emitter),
    /// `hemisphere` those of the indirect rays (empty: interpolate the indirect irradiance);
    /// they gather `everywhere`, or else only near contact lines.
    #[allow(clippy::too_many_arguments)]
    pub fn radiosity_at(
        &self,
        shaded: &Shaded<'_>,
        occluders: &dyn Visibility,
        element: ElementId,
        p: DVec3,
        n: DVec3,
        shading: Shading,
        light: &[(f64, f64)],
        hemisphere: &[(f64, f64)],
        everywhere: bool,
    ) -> [f64; 3] {
        let i = element.0 as usize;
        let rho = self.reflectance[i];
        let mut out = self.emission[i];
        if rho.iter().all(|&r| r <= 0.0) {
            return out;
        }
        let surface = shaded.mesh.element(element).surface.0;
        let direct = self.direct(p, n, surface, light, occluders);
        // Looked up once: both the gather's blend and the contact field's use it.
        let contact = self.contact_weight(p);
        let interpolated = || match shading {
            Shading::Flat => self.indirect[i],
            Shading::Smooth => self.indirect_with_weight(shaded.mesh, element, p, contact),
        };
        let weight = if everywhere { 1.0 } else { contact };
        let indirect = if hemisphere.is_empty() || weight <= 0.0 {
            interpolated()
        } else {
            let gathered = self.gather_indirect(shaded, occluders, p, n, light, hemisphere);
            if weight >= 1.0 {
                gathered
            } else {
                let smooth = interpolated();
                [0, 1, 2].map(|c| weight * gathered[c] + (1.0 - weight) * smooth[c])
            }
        };
        for c in 0..3 {
            out[c] += rho[c] * (direct[c] + indirect[c]);
        }
        // One-ray estimates of direct light can dip below 0 (see `direct`); light cannot.
        out.map(|v| v.max(0.0))
    }
}

impl GatherScene {
    /// Irradiance (W/m² per channel) at any point `p` facing unit `n`, on a surface or not
    /// (a work plane): from every emitting surface by its exact form factor and the shadow
    /// rays at `light`, from every point source and sun exactly, and from everything else —
    /// the reflected light of the solution and the sky — by cosine-weighted rays at
    /// `hemisphere` (each hit's reflected radiosity recomputed from its own direct light, as
    /// the gather does at pixels). With no hemisphere strata only the direct part.
    pub fn irradiance_at(
        &self,
        shaded: &Shaded<'_>,
        occluders: &dyn Visibility,
        p: DVec3,
        n: DVec3,
        light: &[(f64, f64)],
        hemisphere: &[(f64, f64)],
    ) -> [f64; 3] {
        // No surface is excluded: the point belongs to none.
        let direct = self.direct(p, n, u32::MAX, light, occluders);
        if hemisphere.is_empty() {
            return direct.map(|v| v.max(0.0));
        }
        let indirect = self.gather_indirect(shaded, occluders, p, n, light, hemisphere);
        [0, 1, 2].map(|c| (direct[c] + indirect[c]).max(0.0))
    }

    /// Indirect irradiance (W/m²) at `p` gathered with cosine-weighted rays. At each hit the
    /// reflected radiosity is recomputed from its own direct light (one shadow ray, reusing
    /// the light strata) plus its interpolated indirect light: the shadows next to a contact
    /// are finer than the elements, and they are what the contact sees.
    fn gather_indirect(
        &self,
        shaded: &Shaded<'_>,
        occluders: &dyn Visibility,
        p: DVec3,
        n: DVec3,
        light: &[(f64, f64)],
        hemisphere: &[(f64, f64)],
    ) -> [f64; 3] {
        let mut sum = [0.0; 3];
        for (k, &(u1, u2)) in hemisphere.iter().enumerate() {
            let stratum = if light.is_empty() {
                (0.5, 0.5)
            } else {
                light[k % light.len()]
            };
            let Some(hit) = self.reflecting_hit(shaded, occluders, p, n, u1, u2, stratum) else {
                if self.sources.has_sky() {
                    // A ray that leaves the scene brings the sky's radiance: its estimate of
                    // the irradiance is π·L, as a hit's is its radiosity.
                    let d = cosine_direction(n, u1, u2);
                    let start = p + n * shaded.mesh.lift_at(p);
                    if shaded.rays.closest_hit(start, d).is_none() {
                        let l = self.sources.sky_radiance(d);
                        for c in 0..3 {
                            sum[c] += PI * l[c];
                        }
                    }
                }
                continue;
            };
            let indirect = self.indirect_at(shaded.mesh, hit.element, hit.position);
            for c in 0..3 {
                sum[c] += hit.reflectance[c] * (hit.direct[c] + indirect[c]);
            }
        }
        // Irradiance is never negative; a mean of one-ray direct estimates can be, barely.
        sum.map(|s| (s / hemisphere.len() as f64).max(0.0))
    }

    /// The best indirect irradiance known at `p` on element `id` without rays: the contact
    /// field's within the contact band (blending into the solution's over the band's outer
    /// half), the solution's elsewhere.
    pub(super) fn indirect_at(&self, mesh: &Mesh, id: ElementId, p: DVec3) -> [f64; 3] {
        let weight = if self.contact_field.len() == 0 {
            0.0
        } else {
            self.contact_weight(p)
        };
        self.indirect_with_weight(mesh, id, p, weight)
    }

    /// [`GatherScene::indirect_at`] with the contact weight at `p` already known.
    fn indirect_with_weight(&self, mesh: &Mesh, id: ElementId, p: DVec3, weight: f64) -> [f64; 3] {
        let interpolated = self.interpolated_indirect(mesh, id, p);
        if weight <= 0.0 {
            return interpolated;
        }
        match self.contact_field.value_at(mesh, id, p) {
            Some(field) => [0, 1, 2].map(|c| weight * field[c] + (1.0 - weight) * interpolated[c]),
            None => interpolated,
        }
    }

    /// Solves the indirect light near contact lines over every bounce (see
    /// `light/contact_field.rs`) with at most `max_nodes` nodes, for the gather to read
    /// instead of the solution's there. Without it the gather takes one bounce near contacts.
    pub fn resolve_contacts(
        &mut self,
        shaded: &Shaded<'_>,
        occluders: &dyn Visibility,
        max_nodes: usize,
        monitor: Monitor<'_>,
    ) -> Result<()> {
        self.contact_field =
            ContactField::solve(self, shaded, occluders, max_nodes, self.seed, monitor)?;
        Ok(())
    }

    /// Nodes of the contact field (0 before [`GatherScene::resolve_contacts`], or when the
    /// band needed more nodes than allowed).
    pub fn contact_nodes(&self) -> usize {
        self.contact_field.len()
    }
}

/// The element and point seen along a ray (its live side), if any.
fn surface_point(shaded: &Shaded<'_>, origin: DVec3, direction: DVec3) -> Option<SurfacePoint> {
    let hit = shaded.rays.closest_hit(origin, direction)?;
    let tri = &shaded.mesh.triangles[hit.triangle as usize];
    let [a, b, c] = tri.vertices.map(|v| shaded.mesh.vertices[v.0 as usize]);
    let geometric = (b - a).cross(c - a);
    let front = geometric.dot(direction) < 0.0;
    let element = if front { Some(tri.front) } else { tri.back }?;
    let normal = geometric.normalize_or_zero() * if front { 1.0 } else { -1.0 };
    Some(SurfacePoint {
        element,
        position: origin + direction * hit.t,
        normal,
    })
}

/// What one image sample saw.
pub(crate) struct Sample {
    /// W/(m²·sr).
    pub radiance: [f64; 3],
    /// Whether it hit an emitting element.
    pub emitter: bool,
}

// The contact field reads the gather through this trait, so that it does not depend on the
// module that stores it; the gather calls the same methods.
impl BandLight for GatherScene {
    /// 1 within half the contact band of a contact line, falling linearly to 0 at its edge.
    fn contact_weight(&self, p: DVec3) -> f64 {
        let Some(distance) = self.contact_lines.distance_within_reach(p) else {
            return 0.0;
        };
        let half = 0.5 * self.contact_band;
        (1.0 - (distance - half) / half).clamp(0.0, 1.0)
    }

    fn sky_radiance(&self, d: DVec3) -> [f64; 3] {
        self.sources.sky_radiance(d)
    }

    /// The solution's indirect irradiance at `p` on element `id`, interpolated.
    fn interpolated_indirect(&self, mesh: &Mesh, id: ElementId, p: DVec3) -> [f64; 3] {
        interpolate_field(mesh, &self.indirect_vertex, id, p)
    }

    /// The reflecting point seen from `p` (unit normal `n`) in the cosine-weighted direction
    /// of (u1, u2), with its direct light from one shadow ray per emitter at `stratum`; `None`
    /// if the ray leaves the scene or meets a black surface.
    fn reflecting_hit(
        &self,
        shaded: &Shaded<'_>,
        occluders: &dyn Visibility,
        p: DVec3,
        n: DVec3,
        u1: f64,
        u2: f64,
        stratum: (f64, f64),
    ) -> Option<ReflectingHit> {
        // Start just off the surface, on the side seen: the ray caster has no minimum
        // distance, and the point lies on the surface only to f32 precision.
        let start = p + n * shaded.mesh.lift_at(p);
        let hit = surface_point(shaded, start, cosine_direction(n, u1, u2))?;
        let reflectance = self.reflectance[hit.element.0 as usize];
        if reflectance.iter().all(|&r| r <= 0.0) {
            return None;
        }
        let surface = shaded.mesh.element(hit.element).surface.0;
        let direct = self.direct(hit.position, hit.normal, surface, &[stratum], occluders);
        Some(ReflectingHit {
            element: hit.element,
            position: hit.position,
            reflectance,
            direct,
        })
    }
}
