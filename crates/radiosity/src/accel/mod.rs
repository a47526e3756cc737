//! Ray casting against the meshed scene: a facade over the obvhs compressed wide BVH
//! (Ylitie, Karras & Laine 2017, built with PLOC, Meister & Bittner 2018), and a brute-force
//! twin that tests check it against.
//!
//! Geometry is stored in f32 relative to the scene's centre, which keeps the most precision
//! where the scene is, and scaled so that the scene's diagonal is [`BVH_UNITS`] long: obvhs
//! culls BVH nodes entered before t = 1e-4 in its own units, which must stay far below the
//! segment epsilon. Segment tests trim both ends by a small epsilon proportional to the scene
//! size, so that a ray between two points on surfaces does not hit those surfaces.

mod brute_force;

pub use brute_force::{BruteForce, intersect_triangle};

use crate::mesh::Mesh;
use glam::{DVec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;
use std::time::Duration;

/// Length of the scene's diagonal in the BVH's coordinates: obvhs's fixed node epsilon of 1e-4
/// is then 1e-7 of the scene, a hundred times below [`SEGMENT_EPSILON`].
pub const BVH_UNITS: f64 = 1000.0;

/// Relative size of the epsilon that trims segment ends (times the scene diagonal).
pub const SEGMENT_EPSILON: f64 = 1e-5;

/// A closest hit: which mesh triangle, at what distance along the (unit) direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Index into [`Mesh::triangles`].
    pub triangle: u32,
    /// Distance from the origin in metres.
    pub t: f64,
}

/// What visibility and rendering need from a ray caster.
pub trait RayQuery: Sync {
    /// True when nothing blocks the open segment between `from` and `to` (ends trimmed).
    fn segment_clear(&self, from: DVec3, to: DVec3) -> bool;
    /// The nearest triangle hit by the ray from `origin` along unit `direction`.
    fn closest_hit(&self, origin: DVec3, direction: DVec3) -> Option<Hit>;
}

/// BVH ray caster over a mesh's triangles.
pub struct RayCaster {
    bvh: CwBvh,
    /// Triangles in BVH order, relative to `origin`.
    triangles: Vec<Triangle>,
    /// Mesh triangle index of each BVH-order triangle.
    mesh_index: Vec<u32>,
    origin: DVec3,
    /// BVH units per metre.
    units_per_metre: f64,
    epsilon: f64,
}

impl RayCaster {
    pub fn new(mesh: &Mesh) -> RayCaster {
        let units_per_metre = BVH_UNITS / mesh.scale;
        let (origin, tris) = relative_triangles(mesh, units_per_metre);
        let mut build_time = Duration::ZERO;
        let bvh = build_cwbvh_from_tris(&tris, BvhBuildParams::medium_build(), &mut build_time);
        let triangles = bvh
            .primitive_indices
            .iter()
            .map(|&i| tris[i as usize])
            .collect();
        let mesh_index = bvh.primitive_indices.clone();
        RayCaster {
            bvh,
            triangles,
            mesh_index,
            origin,
            units_per_metre,
            epsilon: SEGMENT_EPSILON * mesh.scale,
        }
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
}

impl RayQuery for RayCaster {
    fn segment_clear(&self, from: DVec3, to: DVec3) -> bool {
        let d = to - from;
        let length = d.length();
        if length <= 2.0 * self.epsilon {
            return true;
        }
        let ray = self.ray(from, d / length, self.epsilon, length - self.epsilon);
        self.bvh
            .ray_traverse_miss(ray, |ray, id| self.triangles[id].intersect(ray))
    }

    fn closest_hit(&self, origin: DVec3, direction: DVec3) -> Option<Hit> {
        let ray = self.ray(origin, direction, 0.0, f64::INFINITY);
        let mut hit = RayHit::none();
        if self
            .bvh
            .ray_traverse(ray, &mut hit, |ray, id| self.triangles[id].intersect(ray))
        {
            Some(Hit {
                triangle: self.mesh_index[hit.primitive_id as usize],
                t: f64::from(hit.t) / self.units_per_metre,
            })
        } else {
            None
        }
    }
}

fn to_f32(v: DVec3) -> Vec3A {
    Vec3A::new(v.x as f32, v.y as f32, v.z as f32)
}

/// The mesh's triangles in f32, relative to the centre of its bounds, in BVH units.
fn relative_triangles(mesh: &Mesh, units_per_metre: f64) -> (DVec3, Vec<Triangle>) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in &mesh.vertices {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let origin = if mesh.vertices.is_empty() {
        DVec3::ZERO
    } else {
        (lo + hi) * 0.5
    };
    let tris = mesh
        .triangles
        .iter()
        .map(|t| {
            let p = |k: usize| {
                to_f32((mesh.vertices[t.vertices[k].0 as usize] - origin) * units_per_metre)
            };
            Triangle {
                v0: p(0),
                v1: p(1),
                v2: p(2),
            }
        })
        .collect();
    (origin, tris)
}
