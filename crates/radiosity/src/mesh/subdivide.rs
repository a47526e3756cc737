//! Uniform subdivision of triangulated polygons.
//!
//! Each triangle of the polygon's triangulation is split into s² similar triangles. One `s`
//! serves the whole surface and points on a shared triangulation edge are keyed by that edge,
//! so neighbouring triangles meet vertex to vertex.

use super::{MeshBuilder, VertexId};
use crate::scene::SurfaceId;
use crate::scene::polygon::PlanarPolygon;
use std::collections::HashMap;

pub(super) fn mesh_triangulated(
    builder: &mut MeshBuilder,
    surface: SurfaceId,
    poly: &PlanarPolygon,
    element_area: f64,
    cap: bool,
) {
    let triangles = &poly.triangles;
    if triangles.is_empty() {
        return;
    }
    let mean_triangle_area = poly.area / triangles.len() as f64;
    // With a cap the largest triangle decides, so that no element exceeds it.
    let s = if cap {
        let largest = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| poly.points[i as usize]);
                0.5 * (b - a).cross(c - a).length()
            })
            .fold(0.0, f64::max);
        (largest / element_area).sqrt().ceil() as usize
    } else {
        (mean_triangle_area / element_area).sqrt().round() as usize
    }
    .clamp(1, 1 << 12);

    // Corner points of the triangulation, then points on its edges keyed by
    // (low index, high index, steps from the low end), then interior points per triangle.
    let mut corner_ids: HashMap<u32, VertexId> = HashMap::new();
    let mut edge_ids: HashMap<(u32, u32, usize), VertexId> = HashMap::new();
    for tri in triangles {
        let [a, b, c] = tri.map(|i| i as usize);
        let pa = poly.points[a];
        let pb = poly.points[b];
        let pc = poly.points[c];
        // Grid point (i, j) = a + (b − a)·i/s + (c − a)·j/s for i + j ≤ s.
        let mut local = vec![VertexId(0); (s + 1) * (s + 2) / 2];
        let index = |i: usize, j: usize| j * (s + 1) - j * (j.saturating_sub(1)) / 2 + i;
        for j in 0..=s {
            for i in 0..=(s - j) {
                let id = grid_vertex(
                    builder,
                    &mut corner_ids,
                    &mut edge_ids,
                    tri,
                    s,
                    i,
                    j,
                    || pa + (pb - pa) * (i as f64 / s as f64) + (pc - pa) * (j as f64 / s as f64),
                );
                local[index(i, j)] = id;
            }
        }
        for j in 0..s {
            for i in 0..(s - j) {
                builder.add_element(
                    surface,
                    &[
                        local[index(i, j)],
                        local[index(i + 1, j)],
                        local[index(i, j + 1)],
                    ],
                );
                if i + j + 1 < s {
                    builder.add_element(
                        surface,
                        &[
                            local[index(i + 1, j)],
                            local[index(i + 1, j + 1)],
                            local[index(i, j + 1)],
                        ],
                    );
                }
            }
        }
    }
}

/// The vertex at grid point (i, j) of triangle `tri`, shared with neighbours when it lies on
/// a corner or an edge of the triangle.
#[allow(clippy::too_many_arguments)]
fn grid_vertex(
    builder: &mut MeshBuilder,
    corner_ids: &mut HashMap<u32, VertexId>,
    edge_ids: &mut HashMap<(u32, u32, usize), VertexId>,
    tri: &[u32; 3],
    s: usize,
    i: usize,
    j: usize,
    position: impl Fn() -> glam::DVec3,
) -> VertexId {
    let [a, b, c] = *tri;
    let corner = match (i, j) {
        (0, 0) => Some(a),
        (i, 0) if i == s => Some(b),
        (0, j) if j == s => Some(c),
        _ => None,
    };
    if let Some(v) = corner {
        return *corner_ids
            .entry(v)
            .or_insert_with(|| builder.add_vertex(position()));
    }
    // Edges: a–b (j = 0, step i from a), a–c (i = 0, step j from a), b–c (i + j = s, step j from b).
    let edge = if j == 0 {
        Some((a, b, i))
    } else if i == 0 {
        Some((a, c, j))
    } else if i + j == s {
        Some((b, c, j))
    } else {
        None
    };
    match edge {
        Some((from, to, steps)) => {
            let key = if from < to {
                (from, to, steps)
            } else {
                (to, from, s - steps)
            };
            *edge_ids
                .entry(key)
                .or_insert_with(|| builder.add_vertex(position()))
        }
        None => builder.add_vertex(position()),
    }
}
