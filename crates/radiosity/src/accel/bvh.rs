//! The obvhs CWBVH over a triangle list, in scaled f32 coordinates.

use super::BVH_UNITS;
use glam::{DVec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::cwbvh::node::CwBvhNode;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;
use std::time::Duration;

pub(super) struct Bvh {
    cwbvh: CwBvh,
    /// The same tree with its child boxes decompressed, for occlusion rays.
    wide: Vec<WideNode>,
    /// Triangles in BVH order, relative to `origin`, in BVH units.
    triangles: Vec<Triangle>,
    /// Index in the input list of each BVH-order triangle.
    input_index: Vec<u32>,
    origin: DVec3,
    /// BVH units per metre.
    units_per_metre: f64,
    /// The extent of the largest surface, metres: with `origin`, what the trims of segment
    /// ends are computed from ([`crate::mesh::lift_at`]).
    largest_surface: f64,
}

impl Bvh {
    /// Coordinates are stored relative to `origin` (metres) and scaled so that
    /// `largest_surface` (metres) is [`BVH_UNITS`] long.
    pub(super) fn new(input: Vec<[DVec3; 3]>, origin: DVec3, largest_surface: f64) -> Bvh {
        let units_per_metre = BVH_UNITS / largest_surface;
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
        let wide = cwbvh.nodes.iter().map(WideNode::new).collect();
        Bvh {
            cwbvh,
            wide,
            triangles,
            input_index,
            origin,
            units_per_metre,
            largest_surface,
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

    /// The ray that tests the open segment from `from` to `to`: unit direction, each end
    /// trimmed by the lift there. `None` when the segment is too short to test (it is clear).
    pub(super) fn segment_ray(&self, from: DVec3, to: DVec3) -> Option<Ray> {
        let d = to - from;
        let length = d.length();
        let start = crate::mesh::lift_at(self.origin, self.largest_surface, from);
        let end = crate::mesh::lift_at(self.origin, self.largest_surface, to);
        (length > start + end).then(|| self.ray(from, d / length, start, length - end))
    }

    /// True when no triangle crosses the ray between its `tmin` and `tmax`.
    pub(super) fn ray_clear(&self, ray: Ray) -> bool {
        if self.triangles.is_empty() {
            return true;
        }
        self.wide_clear(&ray).unwrap_or_else(|| {
            self.cwbvh
                .ray_traverse_miss(ray, |ray, id| self.triangles[id].intersect(ray))
        })
    }

    /// [`Bvh::ray_clear`] over the decompressed nodes; `None` when the tree is too deep for
    /// the traversal stack.
    fn wide_clear(&self, ray: &Ray) -> Option<bool> {
        let (o, inv) = (ray.origin, ray.inv_direction);
        let mut stack = [0u32; WIDE_STACK];
        let mut len = 1;
        while len > 0 {
            len -= 1;
            let node = &self.wide[stack[len] as usize];
            // Slabs: the near plane of each axis is the box's min where the ray goes up it.
            let pick = |axis: usize, negative: bool| {
                if negative {
                    (&node.hi[axis], &node.lo[axis])
                } else {
                    (&node.lo[axis], &node.hi[axis])
                }
            };
            let (nx, fx) = pick(0, ray.direction.x < 0.0);
            let (ny, fy) = pick(1, ray.direction.y < 0.0);
            let (nz, fz) = pick(2, ray.direction.z < 0.0);
            let mut hits = 0u32;
            for k in 0..8 {
                // Plain comparisons compile to single min/max instructions; no NaN arises
                // (the inverse direction is finite and non-zero, as obvhs makes it).
                let near = max(
                    max((nx[k] - o.x) * inv.x, (ny[k] - o.y) * inv.y),
                    max((nz[k] - o.z) * inv.z, ray.tmin),
                );
                let far = min(
                    min((fx[k] - o.x) * inv.x, (fy[k] - o.y) * inv.y),
                    min((fz[k] - o.z) * inv.z, ray.tmax),
                );
                hits |= u32::from(near <= far) << k;
            }
            while hits != 0 {
                let k = hits.trailing_zeros() as usize;
                hits &= hits - 1;
                let (first, count) = (node.index[k] as usize, node.count[k] as usize);
                if count == 0 {
                    if len == WIDE_STACK {
                        return None;
                    }
                    stack[len] = node.index[k];
                    len += 1;
                } else if self.triangles[first..first + count]
                    .iter()
                    .any(|t| t.intersect(ray) < f32::INFINITY)
                {
                    return Some(false);
                }
            }
        }
        Some(true)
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

#[inline(always)]
fn max(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

#[inline(always)]
fn min(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

/// Entries of the occlusion traversal stack: each level of the 8-wide tree pushes at most 7,
/// so 64 holds nine levels (a deeper ray falls back to obvhs's traversal). The stack is
/// zeroed for every ray: at 128 entries that cost 12 % of the ray rate on the Cornell box.
const WIDE_STACK: usize = 64;

/// Padding of decompressed child boxes, BVH units: well above the f32 rounding of the
/// decompression at [`BVH_UNITS`], so a box can only grow. A larger box costs a few more box
/// hits, never a different answer: triangles decide.
const WIDE_PAD: f32 = 2e-3;

/// A CWBVH node with its eight child boxes decompressed to f32, structure of arrays, so that
/// one loop tests all eight.
#[derive(Clone, Copy)]
struct WideNode {
    /// Child box minima and maxima per axis; an empty slot has an empty box (min +∞, max −∞).
    lo: [[f32; 8]; 3],
    hi: [[f32; 8]; 3],
    /// Inner child: its node index. Leaf child: its first triangle (in BVH order).
    index: [u32; 8],
    /// Triangles of a leaf child; 0 for an inner child.
    count: [u8; 8],
}

impl WideNode {
    fn new(node: &CwBvhNode) -> WideNode {
        let mut wide = WideNode {
            lo: [[f32::INFINITY; 8]; 3],
            hi: [[f32::NEG_INFINITY; 8]; 3],
            index: [0; 8],
            count: [0; 8],
        };
        for k in 0..8 {
            if node.is_child_empty(k) {
                continue;
            }
            let aabb = node.child_aabb(k);
            for axis in 0..3 {
                wide.lo[axis][k] = aabb.min[axis] - WIDE_PAD;
                wide.hi[axis][k] = aabb.max[axis] + WIDE_PAD;
            }
            if node.is_leaf(k) {
                let (first, count) = node.child_primitives(k);
                wide.index[k] = first;
                wide.count[k] = count as u8;
            } else {
                wide.index[k] = node.child_node_index(k);
            }
        }
        wide
    }
}
