//! The emitters as the path tracer samples them: area-uniform points (the scene's emitting
//! sides and their area sampling are shared with the final gather, from
//! `sampling/emitters.rs`: geometry of the scene, nothing of the solution), and points drawn
//! in proportion to the point-to-area form-factor kernel, which only the tracer uses.

use crate::formfactor::analytic::kernel;
use crate::sampling::emitters::{AreaTriangles, emitting_sides};
use crate::sampling::rng::Pcg32;
use crate::scene::{Scene, SurfaceId};
use glam::DVec3;

/// Tries of the kernel's rejection sampler before it gives up on a point (see
/// [`Light::point_by_kernel`]). The acceptance rate is the kernel's mean over its bound: high
/// for a light seen from afar, low only for a receiver close to the light's plane, which
/// then sees the light under a large solid angle, so that the caller's fallback (a
/// cosine-weighted ray) does well exactly where rejection does badly.
const KERNEL_TRIES: usize = 64;

/// Largest distance of a polygon's points from its plane, relative to the scene, for the
/// polygon to be sampled as one planar light (else each triangle is a light of its own).
const PLANAR_ENOUGH: f64 = 1e-9;

/// One emitting side of a surface (or one triangle of a non-planar emitter): triangles
/// counter-clockwise about the emitting side's normal.
pub(super) struct Light {
    pub surface: usize,
    /// The triangles, sampled by area.
    shape: AreaTriangles,
    /// The emitting side's unit normal, and a bounding sphere of the light.
    normal: DVec3,
    centre: DVec3,
    radius: f64,
    /// Emitted exitance E per channel (W/m²): the surface's (its material's, or its mean
    /// over an emission texture).
    pub emission: [f64; 3],
    /// True when the light is a whole side of its surface (a planar one), so that a ray
    /// reaching that side of the surface reaches this light.
    pub whole_side: bool,
}

/// Every emitting side of every emitting surface of `scene`; `scale` is the scene's size
/// (the mesh's), which planarity is judged against. `emission` is each surface's
/// ([`crate::mesh::reflectance::surface_emissions`]): for a surface with an emission texture
/// its mean, so that its power is exact while the texture's variation within it is seen only
/// through the elements the paths hit, not through the lights sampled.
pub(super) fn lights(scene: &Scene, scale: f64, emission: &[[f64; 3]]) -> Vec<Light> {
    let mut lights = Vec::new();
    for (s, surface) in scene.surfaces.iter().enumerate() {
        let material = scene.material_of(SurfaceId(s as u32));
        if !material.is_emitter() {
            continue;
        }
        let poly = &surface.polygon;
        // The kernel's bound needs one plane per light: a polygon that bends is sampled
        // triangle by triangle.
        let planar = poly.max_plane_deviation <= PLANAR_ENOUGH * scale;
        for triangles in emitting_sides(&poly.points, &poly.triangles, surface.two_sided) {
            if planar {
                lights.extend(Light::new(s, triangles, emission[s], true));
            } else {
                for t in triangles {
                    lights.extend(Light::new(s, vec![t], emission[s], false));
                }
            }
        }
    }
    lights
}

impl Light {
    /// `None` for a light of zero area (nothing to sample, nothing emitted).
    fn new(
        surface: usize,
        triangles: Vec<[DVec3; 3]>,
        emission: [f64; 3],
        whole_side: bool,
    ) -> Option<Light> {
        let normal: DVec3 = triangles
            .iter()
            .map(|&[a, b, c]| (b - a).cross(c - a))
            .sum();
        let shape = AreaTriangles::new(triangles);
        let area = shape.area();
        if area.is_nan() || area <= 0.0 || normal.length_squared() == 0.0 {
            return None;
        }
        let points = shape.triangles().iter().flatten();
        let count = (3 * shape.triangles().len()) as f64;
        let centre = points.clone().sum::<DVec3>() / count;
        let radius = points.map(|q| q.distance(centre)).fold(0.0, f64::max);
        Some(Light {
            surface,
            shape,
            normal: normal.normalize(),
            centre,
            radius,
            emission,
            whole_side,
        })
    }

    /// The light's emitting side's unit normal.
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// The light's triangles, counter-clockwise about its emitting side's normal.
    pub fn triangles(&self) -> &[[DVec3; 3]] {
        self.shape.triangles()
    }

    pub fn area(&self) -> f64 {
        self.shape.area()
    }

    /// An area-uniform point of the light from (u1, u2) ∈ [0, 1)².
    pub fn point(&self, u1: f64, u2: f64) -> DVec3 {
        self.shape.point(u1, u2).0
    }

    /// The form-factor kernel k(q) = cos θ cos θ′ / r² (without the 1/π) from `p`, unit
    /// normal `n`, to the light's point `q`, whose normal is the light's: what
    /// [`Light::point_by_kernel`] draws by.
    pub fn kernel(&self, p: DVec3, n: DVec3, q: DVec3) -> f64 {
        kernel(p, n, q, self.normal)
    }

    /// A point of the light drawn with density proportional to the form-factor kernel
    /// cos θ cos θ′ / (π r²) seen from `p` (unit normal `n`), by rejection from area-uniform
    /// points under a bound of the kernel (von Neumann's method). [`Sample::Unlit`] when the
    /// kernel is zero over the whole light; [`Sample::GaveUp`] after [`KERNEL_TRIES`] tries
    /// (the caller then estimates the visibility another, unbiased, way).
    pub fn point_by_kernel(&self, rng: &mut Pcg32, p: DVec3, n: DVec3) -> Sample {
        // Height above the light's plane (cos θ′ = h/r), a lower bound of r, and the largest
        // n·(q − p) over the light (linear in q, so at a vertex).
        let h = self.normal.dot(p - self.centre);
        let r_min = h.max(p.distance(self.centre) - self.radius);
        let reach = self
            .triangles()
            .iter()
            .flatten()
            .map(|&v| n.dot(v - p))
            .fold(0.0, f64::max);
        // A point in the light's plane, up to rounding, is not lit by it.
        if h <= 1e-9 * self.radius || reach <= 0.0 {
            return Sample::Unlit;
        }
        // k = (n·d)(h)/r⁴ ≤ min(r·h, reach·h)/r⁴ with r ≥ r_min.
        let bound = (h / r_min.powi(3)).min(reach * h / r_min.powi(4));
        for _ in 0..KERNEL_TRIES {
            let q = self.point(rng.next_f64(), rng.next_f64());
            let k = self.kernel(p, n, q);
            if rng.next_f64() * bound < k {
                return Sample::Point(q);
            }
        }
        Sample::GaveUp
    }
}

/// What [`Light::point_by_kernel`] found.
pub(super) enum Sample {
    Point(DVec3),
    Unlit,
    GaveUp,
}
