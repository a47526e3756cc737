//! The emitters as the path tracer samples them: area-uniform points, and points drawn in
//! proportion to the point-to-area form-factor kernel.

use crate::mesh::sample::triangle_point;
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
    pub triangles: Vec<[DVec3; 3]>,
    /// Running sum of the triangles' areas, for picking one by area.
    cumulative_area: Vec<f64>,
    /// The emitting side's unit normal, and a bounding sphere of the light.
    normal: DVec3,
    centre: DVec3,
    radius: f64,
    /// Emitted exitance E per channel (W/m²): the material's.
    pub emission: [f64; 3],
    /// True when the light is a whole side of its surface (a planar one), so that a ray
    /// reaching that side of the surface reaches this light.
    pub whole_side: bool,
}

/// Every emitting side of every emitting surface of `scene`; `scale` is the scene's size
/// (the mesh's), which planarity is judged against.
pub(super) fn lights(scene: &Scene, scale: f64) -> Vec<Light> {
    let mut lights = Vec::new();
    for (s, surface) in scene.surfaces.iter().enumerate() {
        let material = scene.material_of(SurfaceId(s as u32));
        if !material.is_emitter() {
            continue;
        }
        let poly = &surface.polygon;
        let front: Vec<[DVec3; 3]> = poly
            .triangles
            .iter()
            .map(|t| t.map(|k| poly.points[k as usize]))
            .collect();
        let mut sides = vec![front.clone()];
        if surface.two_sided {
            sides.push(front.iter().map(|&[a, b, c]| [a, c, b]).collect());
        }
        // The kernel's bound needs one plane per light: a polygon that bends is sampled
        // triangle by triangle.
        let planar = poly.max_plane_deviation <= PLANAR_ENOUGH * scale;
        for triangles in sides {
            if planar {
                lights.extend(Light::new(s, triangles, material.emission, true));
            } else {
                for t in triangles {
                    lights.extend(Light::new(s, vec![t], material.emission, false));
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
        let mut sum = 0.0;
        let mut cumulative_area = Vec::with_capacity(triangles.len());
        let mut normal = DVec3::ZERO;
        for &[a, b, c] in &triangles {
            let cross = (b - a).cross(c - a);
            sum += 0.5 * cross.length();
            cumulative_area.push(sum);
            normal += cross;
        }
        if sum.is_nan() || sum <= 0.0 || normal.length_squared() == 0.0 {
            return None;
        }
        let points = triangles.iter().flatten();
        let count = (3 * triangles.len()) as f64;
        let centre = points.clone().sum::<DVec3>() / count;
        let radius = points.map(|q| q.distance(centre)).fold(0.0, f64::max);
        Some(Light {
            surface,
            triangles,
            cumulative_area,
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

    pub fn area(&self) -> f64 {
        self.cumulative_area.last().copied().unwrap_or(0.0)
    }

    /// An area-uniform point of the light from (u1, u2) ∈ [0, 1)².
    pub fn point(&self, u1: f64, u2: f64) -> DVec3 {
        let target = u1 * self.area();
        let k = self
            .cumulative_area
            .partition_point(|&a| a < target)
            .min(self.triangles.len() - 1);
        let start = if k == 0 {
            0.0
        } else {
            self.cumulative_area[k - 1]
        };
        let area = self.cumulative_area[k] - start;
        let u = if area > 0.0 {
            ((target - start) / area).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let [a, b, c] = self.triangles[k];
        triangle_point(a, b, c, u, u2)
    }

    /// The form-factor kernel k(q) = cos θ cos θ′ / r⁴ · r² (without the 1/π) from `p`, unit
    /// normal `n`, to the light's point `q`: what [`Light::point_by_kernel`] draws by.
    pub fn kernel(&self, p: DVec3, n: DVec3, q: DVec3) -> f64 {
        let d = q - p;
        let r2 = d.length_squared();
        if r2 <= 0.0 {
            return 0.0;
        }
        n.dot(d).max(0.0) * (-self.normal.dot(d)).max(0.0) / (r2 * r2)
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
            .triangles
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
