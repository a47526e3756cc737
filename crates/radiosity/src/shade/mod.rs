//! From element radiosity to vertex radiosity, for continuous (Gouraud-style) shading.
//!
//! docs/method.md's rules, per sheet (one side of one surface):
//! - an interior vertex takes the plain average of the elements around it;
//! - a boundary vertex v_b takes B_b with (B_b + B_I)/2 = mean of its elements, where v_I is
//!   the nearest interior vertex among the corners of those elements; values are clamped at 0.
//!   Where no such interior vertex exists (a sheet one element wide), the plain average is used.

use crate::mesh::{Mesh, VertexId};

/// How the image interpolates radiosity across an element.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Shading {
    /// Vertex radiosity interpolated across each element (bilinear on quads, linear on
    /// triangles).
    #[default]
    Smooth,
    /// Each element shows its own constant radiosity.
    Flat,
}

/// Radiosity at every mesh vertex, in W/m² per channel.
pub fn vertex_radiosity(mesh: &Mesh, element_radiosity: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let adjacency = &mesh.adjacency;
    let mean_of = |v: VertexId| -> [f64; 3] {
        let around = adjacency.elements_at(v);
        let mut sum = [0.0; 3];
        for e in around {
            for c in 0..3 {
                sum[c] += element_radiosity[e.0 as usize][c];
            }
        }
        let k = around.len().max(1) as f64;
        sum.map(|s| s / k)
    };
    // Interior vertices first: boundary vertices are defined in terms of them.
    let mut values: Vec<[f64; 3]> = (0..mesh.vertices.len())
        .map(|v| mean_of(VertexId(v as u32)))
        .collect();
    for v in 0..mesh.vertices.len() {
        let vb = VertexId(v as u32);
        if !adjacency.is_boundary(vb) {
            continue;
        }
        let Some(vi) = nearest_interior(mesh, vb) else {
            continue; // keep the plain average
        };
        let mean = values[v];
        let interior = values[vi.0 as usize];
        for c in 0..3 {
            values[v][c] = (2.0 * mean[c] - interior[c]).max(0.0);
        }
    }
    values
}

/// The interior vertex nearest to `vb` among the corners of the elements at `vb`.
fn nearest_interior(mesh: &Mesh, vb: VertexId) -> Option<VertexId> {
    let position = mesh.vertices[vb.0 as usize];
    let mut best: Option<(f64, VertexId)> = None;
    for e in mesh.adjacency.elements_at(vb) {
        for &c in mesh.element(*e).corners() {
            if mesh.adjacency.is_boundary(c) {
                continue;
            }
            let d = mesh.vertices[c.0 as usize].distance_squared(position);
            if best.is_none_or(|(bd, bv)| d < bd || (d == bd && c < bv)) {
                best = Some((d, c));
            }
        }
    }
    best.map(|(_, v)| v)
}
