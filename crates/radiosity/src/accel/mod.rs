//! Ray casting for visibility and rendering: a facade over the obvhs compressed wide BVH
//! (Ylitie, Karras & Laine 2017, built with PLOC, Meister & Bittner 2018), and a brute-force
//! twin that tests check it against. Occlusion rays walk the same tree through nodes of our
//! own, with the child boxes decompressed to f32 once (see `bvh.rs`): that traced them about
//! 1.5 times as fast as obvhs's own any-hit traversal (BENCHMARKS.md, "Occlusion rays against
//! Embree").
//!
//! Two casters serve two jobs:
//! - [`RayCaster`] holds the mesh's own triangles, so a closest hit names the element seen
//!   (rendering);
//! - [`Occluders`] holds the scene's input polygons, triangulated, for the segment tests of
//!   form factors. Elements of a planar surface lie in its polygon's plane, so the polygon
//!   blocks exactly what its elements would, with a small fraction of the triangles: on the
//!   Cornell box 36 triangles instead of thousands. Surfaces that are not exactly planar (the
//!   measured Cornell red wall is twisted by 0.8 mm) keep their mesh triangles, so that points
//!   sampled on their elements lie on the geometry rays are tested against.
//!
//! Geometry is stored in f32 relative to the surfaces' area-weighted median centroid
//! ([`Mesh::origin`]), which keeps the most precision where the scene is (a far-away speck
//! does not move it), and scaled so that the largest surface is [`BVH_UNITS`] long: obvhs
//! culls BVH nodes entered before t = 1e-4 in its own units, which must stay far below the
//! lifts. Segment tests trim each end by the lift there ([`Mesh::lift_at`]: a number of f32
//! rounding units of the coordinates, local to the point), so that a ray between two points
//! on surfaces does not hit those surfaces, whatever the scene's scale and extent.

pub(crate) mod brute_force;
mod bvh;

pub use brute_force::{BruteForce, intersect_triangle};

use crate::mesh::Mesh;
use crate::scene::Scene;
use bvh::Bvh;
use glam::DVec3;

/// Length of the largest surface's extent in the BVH's coordinates: obvhs's fixed node
/// epsilon of 1e-4 is then 1e-7 of it, far below the lift ([`crate::mesh::LIFT_ULPS`] f32
/// units of it, 7.6e-6) at any point.
pub const BVH_UNITS: f64 = 1000.0;

/// The relative epsilon that trimmed segment ends (times the scene diagonal) before the
/// trims became local ([`crate::mesh::Mesh::lift_at`]); kept for the callers of
/// [`BruteForce::from_triangles`], whose trim it still sets.
pub const SEGMENT_EPSILON: f64 = 1e-5;

/// Largest distance from its plane, relative to its own extent, at which a surface's polygon
/// still stands in for its elements as an occluder.
const PLANAR_ENOUGH: f64 = 1e-9;

/// A closest hit: which mesh triangle, at what distance along the (unit) direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Index into [`Mesh::triangles`].
    pub triangle: u32,
    /// Distance from the origin in metres.
    pub t: f64,
}

/// Segment visibility, what form factors need.
pub trait Visibility: Sync {
    /// True when nothing blocks the open segment between `from` and `to` (ends trimmed).
    fn segment_clear(&self, from: DVec3, to: DVec3) -> bool;

    /// Every triangle that can block a segment, in metres, when the caster can list them:
    /// callers may then prove a whole region clear (shaft culling) instead of sampling it.
    /// `None` (the default) when unknown.
    fn blockers(&self) -> Option<&[[DVec3; 3]]> {
        None
    }
}

/// Whether nothing blocks the segment between surface points `x` and `y` (unit normals `nx`,
/// `ny` on their live sides), each end lifted off its surface by the lift there first: a
/// segment that grazes either surface's plane could otherwise find that plane in its way
/// at f32 precision, and it never starts inside its own surface's flat BVH boxes.
pub(crate) fn segment_clear_lifted(
    rays: &dyn Visibility,
    lift: crate::mesh::LiftFrame,
    x: DVec3,
    nx: DVec3,
    y: DVec3,
    ny: DVec3,
) -> bool {
    rays.segment_clear(x + nx * lift.at(x), y + ny * lift.at(y))
}

/// Closest hits on the mesh, what rendering needs.
pub trait RayQuery: Visibility {
    /// The nearest mesh triangle hit by the ray from `origin` along unit `direction`.
    fn closest_hit(&self, origin: DVec3, direction: DVec3) -> Option<Hit>;
}

/// BVH ray caster over a mesh's triangles.
pub struct RayCaster {
    bvh: Bvh,
}

impl RayCaster {
    /// A ray caster over the triangles of `mesh`.
    pub fn new(mesh: &Mesh) -> RayCaster {
        let triangles = mesh
            .triangles
            .iter()
            .map(|t| t.vertices.map(|v| mesh.vertices[v.0 as usize]))
            .collect();
        RayCaster {
            bvh: Bvh::new(triangles, mesh.origin, mesh.largest_surface),
        }
    }
}

impl Visibility for RayCaster {
    fn segment_clear(&self, from: DVec3, to: DVec3) -> bool {
        self.bvh.segment_clear(from, to)
    }
}

impl RayQuery for RayCaster {
    fn closest_hit(&self, origin: DVec3, direction: DVec3) -> Option<Hit> {
        self.bvh
            .closest_hit(origin, direction)
            .map(|(triangle, t)| Hit { triangle, t })
    }
}

/// The occluding geometry of a meshed scene: input polygons where they are planar, mesh
/// triangles where they are not.
pub struct Occluders {
    bvh: Bvh,
    /// The triangles of `bvh` in metres, in input order (what [`Visibility::blockers`] lists).
    triangles: Vec<[DVec3; 3]>,
}

impl Occluders {
    /// The occluders of `scene` as meshed in `mesh`: a surface's input polygon where it deviates
    /// from its plane by at most 1e-9 of its own extent, the triangles of its front elements
    /// where it deviates more.
    pub fn new(scene: &Scene, mesh: &Mesh) -> Occluders {
        let mut triangles = Vec::new();
        for (s, surface) in scene.surfaces.iter().enumerate() {
            let poly = &surface.polygon;
            if poly.max_plane_deviation <= PLANAR_ENOUGH * poly.extent() {
                triangles.extend(
                    poly.triangles
                        .iter()
                        .map(|t| t.map(|k| poly.points[k as usize])),
                );
            } else {
                // One sheet is enough: a two-sided surface's back lies on the same triangles.
                for id in &mesh.surface_elements[s] {
                    if mesh.element(*id).side == crate::mesh::Side::Front {
                        triangles.extend(mesh.element_triangle_points(*id));
                    }
                }
            }
        }
        Occluders {
            bvh: Bvh::new(triangles.clone(), mesh.origin, mesh.largest_surface),
            triangles,
        }
    }

    /// Triangles in the BVH.
    pub fn len(&self) -> usize {
        self.bvh.len()
    }

    /// True when there are no occluder triangles.
    pub fn is_empty(&self) -> bool {
        self.bvh.len() == 0
    }

    /// The occluder triangles as the BVH stores them: f32, relative to the scene's centre,
    /// scaled to a diagonal of [`BVH_UNITS`]. Another ray tracer given these and the rays of
    /// [`Occluders::segment_ray`] traces exactly what [`Visibility::segment_clear`] does.
    pub fn bvh_triangles(&self) -> Vec<[[f32; 3]; 3]> {
        self.bvh
            .triangles()
            .iter()
            .map(|t| [t.v0.into(), t.v1.into(), t.v2.into()])
            .collect()
    }

    /// The ray [`Visibility::segment_clear`] casts for the segment from `from` to `to`, in
    /// the coordinates of [`Occluders::bvh_triangles`]; `None` when the segment is too short
    /// to test (it counts as clear).
    pub fn segment_ray(&self, from: DVec3, to: DVec3) -> Option<SegmentRay> {
        self.bvh.segment_ray(from, to).map(|r| SegmentRay {
            origin: r.origin.into(),
            direction: r.direction.into(),
            tmin: r.tmin,
            tmax: r.tmax,
        })
    }

    /// True when nothing blocks `ray` between its `tmin` and `tmax`: the traversal of
    /// [`Visibility::segment_clear`] without the conversion from metres.
    pub fn ray_clear(&self, ray: &SegmentRay) -> bool {
        self.bvh.ray_clear(obvhs::ray::Ray::new(
            ray.origin.into(),
            ray.direction.into(),
            ray.tmin,
            ray.tmax,
        ))
    }
}

/// A segment test in BVH coordinates (see [`Occluders::segment_ray`]): the open interval
/// `tmin < t < tmax` along a unit `direction` from `origin`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentRay {
    /// Start of the ray, in BVH coordinates.
    pub origin: [f32; 3],
    /// Unit direction of the ray, in BVH coordinates.
    pub direction: [f32; 3],
    /// Start of the open interval tested, as a distance along `direction` in BVH units.
    pub tmin: f32,
    /// End of the open interval tested, as a distance along `direction` in BVH units.
    pub tmax: f32,
}

impl Visibility for Occluders {
    fn segment_clear(&self, from: DVec3, to: DVec3) -> bool {
        self.bvh.segment_clear(from, to)
    }

    fn blockers(&self) -> Option<&[[DVec3; 3]]> {
        Some(&self.triangles)
    }
}
