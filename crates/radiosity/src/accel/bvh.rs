//! The obvhs CWBVH over a triangle list, in scaled f32 coordinates.

use super::{BVH_UNITS, SEGMENT_EPSILON};
use glam::{DVec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;
use std::time::Duration;

pub(super) struct Bvh {
    cwbvh: CwBvh,
    /// Triangles in BVH order, relative to `origin`, in BVH units.
    triangles: Vec<Triangle>,
    /// Index in the input list of each BVH-order triangle.
    input_index: Vec<u32>,
    origin: DVec3,
    /// BVH units per metre.
    units_per_metre: f64,
    /// Trim of segment ends, metres.
    epsilon: f64,
}

impl Bvh {
    /// `scale` is the scene's diagonal in metres.
    pub(super) fn new(input: Vec<[DVec3; 3]>, scale: f64) -> Bvh {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in input.iter().flatten() {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let origin = if input.is_empty() {
            DVec3::ZERO
        } else {
            (lo + hi) * 0.5
        };
        let units_per_metre = BVH_UNITS / scale;
        let tris: Vec<Triangle> = input
            .iter()
            .map(|t| {
                let p = |k: usize| to_f32((t[k] - origin) * units_per_metre);
                Triangle {
                    v0: p(0),
                    v1: p(1),
                    v2: p(2),
                }
            })
            .collect();
        // The slow preset (spatial pre-splits, wider PLOC search) traces 17 % faster than the
        // medium one on the Cornell box, and building is a small part of the pipeline.
        let mut build_time = Duration::ZERO;
        let cwbvh = build_cwbvh_from_tris(&tris, BvhBuildParams::slow_build(), &mut build_time);
        let triangles = cwbvh
            .primitive_indices
            .iter()
            .map(|&i| tris[i as usize])
            .collect();
        let input_index = cwbvh.primitive_indices.clone();
        Bvh {
            cwbvh,
            triangles,
            input_index,
            origin,
            units_per_metre,
            epsilon: SEGMENT_EPSILON * scale,
        }
    }

    pub(super) fn len(&self) -> usize {
        self.triangles.len()
    }

    /// A ray in BVH units; `tmin` and `tmax` in metres.
    fn ray(&self, origin: DVec3, direction: DVec3, tmin: f64, tmax: f64) -> Ray {
        Ray::new(
            to_f32((origin - self.origin) * self.units_per_metre),
            to_f32(direction),
            (tmin * self.units_per_metre) as f32,
            (tmax * self.units_per_metre).min(f64::from(f32::MAX)) as f32,
        )
    }

    /// The ray that tests the open segment from `from` to `to`: unit direction, both ends
    /// trimmed by the epsilon. `None` when the segment is too short to test (it is clear).
    pub(super) fn segment_ray(&self, from: DVec3, to: DVec3) -> Option<Ray> {
        let d = to - from;
        let length = d.length();
        (length > 2.0 * self.epsilon)
            .then(|| self.ray(from, d / length, self.epsilon, length - self.epsilon))
    }

    /// True when no triangle crosses the ray between its `tmin` and `tmax`.
    pub(super) fn ray_clear(&self, ray: Ray) -> bool {
        self.triangles.is_empty()
            || self
                .cwbvh
                .ray_traverse_miss(ray, |ray, id| self.triangles[id].intersect(ray))
    }

    pub(super) fn segment_clear(&self, from: DVec3, to: DVec3) -> bool {
        self.segment_ray(from, to)
            .is_none_or(|ray| self.ray_clear(ray))
    }

    /// The triangles in BVH order and BVH coordinates.
    pub(super) fn triangles(&self) -> &[Triangle] {
        &self.triangles
    }

    /// The nearest hit as (input triangle index, distance in metres).
    pub(super) fn closest_hit(&self, origin: DVec3, direction: DVec3) -> Option<(u32, f64)> {
        if self.triangles.is_empty() {
            return None;
        }
        let ray = self.ray(origin, direction, 0.0, f64::INFINITY);
        let mut hit = RayHit::none();
        self.cwbvh
            .ray_traverse(ray, &mut hit, |ray, id| self.triangles[id].intersect(ray))
            .then(|| {
                (
                    self.input_index[hit.primitive_id as usize],
                    f64::from(hit.t) / self.units_per_metre,
                )
            })
    }
}

fn to_f32(v: DVec3) -> Vec3A {
    Vec3A::new(v.x as f32, v.y as f32, v.z as f32)
}
