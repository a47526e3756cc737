//! Structured grids over convex quadrilaterals.

use super::{MeshBuilder, VertexId};
use crate::scene::SurfaceId;
use crate::scene::polygon::PlanarPolygon;
use glam::DVec3;

/// The four corners if the polygon is a convex quadrilateral without holes.
pub(super) fn convex_quad(poly: &PlanarPolygon) -> Option<[DVec3; 4]> {
    if poly.ring_starts.len() != 1 || poly.points.len() != 4 {
        return None;
    }
    let p = [
        poly.points[0],
        poly.points[1],
        poly.points[2],
        poly.points[3],
    ];
    let convex = (0..4).all(|k| {
        let e0 = p[(k + 1) % 4] - p[k];
        let e1 = p[(k + 2) % 4] - p[(k + 1) % 4];
        e0.cross(e1).dot(poly.normal) > 0.0
    });
    convex.then_some(p)
}

/// Bilinear point of the quad p0..p3 at parameters (s, t) in [0, 1]².
pub(crate) fn bilinear(p: &[DVec3; 4], s: f64, t: f64) -> DVec3 {
    (1.0 - s) * (1.0 - t) * p[0] + s * (1.0 - t) * p[1] + s * t * p[2] + (1.0 - s) * t * p[3]
}

/// Meshes the quad into nu × nv cells of about `element_area` m² each, as square as the
/// quad's proportions allow; with `cap`, no cell is larger than `element_area`.
pub(super) fn mesh_quad(
    builder: &mut MeshBuilder,
    surface: SurfaceId,
    p: [DVec3; 4],
    element_area: f64,
    cap: bool,
) {
    let side = element_area.sqrt();
    let len_s = 0.5 * (p[0].distance(p[1]) + p[3].distance(p[2]));
    let len_t = 0.5 * (p[0].distance(p[3]) + p[1].distance(p[2]));
    let (mut nu, mut nv) = (cells_along(len_s, side), cells_along(len_t, side));
    let quad_area = 0.5
        * ((p[1] - p[0]).cross(p[3] - p[0]).length() + (p[1] - p[2]).cross(p[3] - p[2]).length());
    (nu, nv) = within_area(nu, nv, quad_area / element_area);
    // Rounding can leave cells above the area asked for (a hard cap when the user gave
    // --max-element-area): refine the coarser direction until the cells fit.
    while cap && quad_area / ((nu * nv) as f64) > element_area * (1.0 + 1e-9) {
        if len_s / nu as f64 >= len_t / nv as f64 {
            nu += 1;
        } else {
            nv += 1;
        }
    }
    let mut ids = Vec::with_capacity((nu + 1) * (nv + 1));
    for j in 0..=nv {
        for i in 0..=nu {
            let q = bilinear(&p, i as f64 / nu as f64, j as f64 / nv as f64);
            ids.push(builder.add_vertex(q));
        }
    }
    let at = |i: usize, j: usize| -> VertexId { ids[j * (nu + 1) + i] };
    for j in 0..nv {
        for i in 0..nu {
            builder.add_element(
                surface,
                &[at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)],
            );
        }
    }
}

/// How many times more cells than its area asks for a quad's grid may have.
const MAX_CELL_EXCESS: f64 = 16.0;

/// The grid's `nu` × `nv` cells, fewer if they are more than [`MAX_CELL_EXCESS`] times the
/// `wanted` cells (the quad's area over the element area), keeping the ratio of `nu` to `nv`.
///
/// The counts come from the side lengths, which for a sliver (a quad whose long sides nearly
/// fold onto each other) say nothing of its area: one corner typed `548E8` for `548.8` gave
/// 10^10 cells for a quad whose area asked for 64, and the memory ran out before the mesh was
/// built. A rectangle, or a parallelogram of angles above 3.6°, is not changed.
fn within_area(nu: usize, nv: usize, wanted: f64) -> (usize, usize) {
    let wanted = wanted.max(1.0);
    if (nu as f64) * (nv as f64) <= MAX_CELL_EXCESS * wanted {
        return (nu, nv);
    }
    let ratio = nu as f64 / nv as f64;
    let nu = ((wanted * ratio).sqrt().round() as usize).clamp(1, 1 << 20);
    let nv = ((wanted / nu as f64).round() as usize).clamp(1, 1 << 20);
    (nu, nv)
}

/// Number of cells of size about `side` along a length, at least 1.
fn cells_along(length: f64, side: f64) -> usize {
    ((length / side).round() as usize).clamp(1, 1 << 20)
}
