//! From element radiosity to vertex radiosity, for continuous (Gouraud-style) shading.
//!
//! docs/method.md's rules, per sheet (one side of one surface):
//! - an interior vertex takes the plain average of the elements around it;
//! - a boundary vertex v_b takes B_b with (B_b + B_I)/2 = mean of its elements, where v_I is
//!   the nearest interior vertex among the corners of those elements; values are clamped at 0.
//!   Where no such interior vertex exists (a sheet one element wide), the plain average is used.

pub mod interpolate;

use crate::accel::RayQuery;
use crate::mesh::{ElementId, Mesh, VertexId};
use glam::DVec3;
use interpolate::{barycentric, bilinear_weights, inverse_bilinear};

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

crate::error::names!(Shading, "shading", {
    Smooth => "smooth",
    Flat => "flat",
});

impl Shading {
    /// The shading a front end's flat-shading flag asks for (the command line's `--flat`,
    /// Python's `flat=`); the flag off is the default, smooth shading.
    pub fn from_flat_flag(flat: bool) -> Shading {
        if flat { Shading::Flat } else { Shading::Smooth }
    }
}

/// Radiosity at every mesh vertex, in W/m² per channel.
pub fn vertex_radiosity(mesh: &Mesh, element_radiosity: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let mut values = vertex_radiosity_linear(mesh, element_radiosity);
    for value in &mut values {
        // Extrapolation to the boundary can undershoot below 0 where light falls off fast.
        *value = value.map(|b| b.max(0.0));
    }
    values
}

/// [`vertex_radiosity`] before negative values are clipped to 0: linear in the element
/// radiosity, so that the vertex values of light groups' solutions mix (Σ_g w_g B_g, then
/// clipped) to exactly the vertex values of the mixed solution.
pub fn vertex_radiosity_linear(mesh: &Mesh, element_radiosity: &[[f64; 3]]) -> Vec<[f64; 3]> {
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
            values[v][c] = 2.0 * mean[c] - interior[c];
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

/// What the renderer reads: the mesh, its radiosity per element and per vertex, and rays.
pub struct Shaded<'a> {
    /// The solved mesh.
    pub mesh: &'a Mesh,
    /// Radiosity of each element, per channel, W/m² (indexed by [`ElementId`]).
    pub element_radiosity: &'a [[f64; 3]],
    /// Radiosity at each mesh vertex, per channel, W/m² (indexed by [`VertexId`]).
    pub vertex_radiosity: &'a [[f64; 3]],
    /// Closest hits on the mesh.
    pub rays: &'a dyn RayQuery,
}

impl Shaded<'_> {
    /// Radiosity (W/m²) seen along a ray, or black for a miss or a one-sided back.
    pub fn radiosity_along(&self, origin: DVec3, direction: DVec3, shading: Shading) -> [f64; 3] {
        let Some(hit) = self.rays.closest_hit(origin, direction) else {
            return [0.0; 3];
        };
        let tri = &self.mesh.triangles[hit.triangle as usize];
        let [a, b, c] = tri.vertices.map(|v| self.mesh.vertices[v.0 as usize]);
        let front = (b - a).cross(c - a).dot(direction) < 0.0;
        let element = if front { Some(tri.front) } else { tri.back };
        let Some(element) = element else {
            return [0.0; 3];
        };
        match shading {
            Shading::Flat => self.element_radiosity[element.0 as usize],
            Shading::Smooth => self.interpolate(element, origin + direction * hit.t),
        }
    }

    fn interpolate(&self, id: ElementId, p: DVec3) -> [f64; 3] {
        interpolate_field(self.mesh, self.vertex_radiosity, id, p)
    }
}

/// A per-vertex quantity at point `p` of element `id`: bilinear on quads, linear on triangles.
pub(crate) fn interpolate_field(
    mesh: &Mesh,
    vertex_values: &[[f64; 3]],
    id: ElementId,
    p: DVec3,
) -> [f64; 3] {
    {
        let e = mesh.element(id);
        let corners = e.corners();
        let position = |k: usize| mesh.vertices[corners[k].0 as usize];
        let value = |k: usize| vertex_values[corners[k].0 as usize];
        let mut out = [0.0; 3];
        let mut add = |k: usize, w: f64| {
            let v = value(k);
            for c in 0..3 {
                out[c] += w * v[c];
            }
        };
        if e.is_quad() {
            let q = [position(0), position(1), position(2), position(3)];
            let (s, t) = inverse_bilinear(p, &q, e.normal);
            for (k, w) in bilinear_weights(s, t).into_iter().enumerate() {
                add(k, w);
            }
        } else {
            let w = barycentric(p, position(0), position(1), position(2));
            for (k, wk) in w.into_iter().enumerate() {
                add(k, wk);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shading_names_round_trip_and_the_flag_off_is_the_default() {
        crate::error::names_round_trip(Shading::ALL, Shading::NAMES);
        assert_eq!(Shading::from_flat_flag(false), Shading::default());
        assert_eq!(Shading::from_flat_flag(true), Shading::Flat);
        assert_eq!(
            "gouraud".parse::<Shading>().unwrap_err().to_string(),
            "unknown shading \"gouraud\"; use one of: smooth, flat"
        );
    }
}
