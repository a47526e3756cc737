//! One level of conforming refinement of marked elements (red–green refinement).
//!
//! A marked element is split into four at its edge midpoints (a quad also at its centre).
//! An unmarked neighbour then has a midpoint on some of its edges: with one, it is split into
//! triangles fanned from that midpoint (two for a triangle, three for a quad), so that it
//! meets the finer elements vertex to vertex; with two or more it is marked too, and so on
//! until nothing changes (the closure). The refined mesh therefore has no T-vertices, and the
//! vertex rules of docs/method.md apply to it unchanged: its shading has no cracks.
//!
//! Vertices stay per sheet, so a split never crosses into another surface or the other side
//! of a two-sided one; the back sheet is rebuilt from the refined front sheet.

use super::{ElementId, Mesh, MeshBuilder, Side, VertexId};
use crate::scene::Scene;
use std::collections::{HashMap, HashSet};

/// An edge of a sheet, by its two vertex ids in increasing order.
type EdgeKey = (u32, u32);

fn edge_key(a: VertexId, b: VertexId) -> EdgeKey {
    (a.0.min(b.0), a.0.max(b.0))
}

impl Mesh {
    /// The mesh with the marked elements (`marked[i]` for element i) split one level, plus
    /// whatever the closure splits to stay conforming. A mark on either side of a two-sided
    /// surface splits both sides. Element ids change; surfaces keep their order.
    pub fn refine(&self, scene: &Scene, marked: &[bool]) -> Mesh {
        let split = self.closed_marks(scene, marked);
        let mut split_edges: HashSet<EdgeKey> = HashSet::new();
        for (i, e) in self.elements.iter().enumerate() {
            if split[i] {
                split_edges.extend(edges(e.corners()));
            }
        }
        let mut out = Rebuild {
            mesh: self,
            builder: MeshBuilder::default(),
            vertices: HashMap::new(),
            midpoints: HashMap::new(),
        };
        for (s, ids) in self.surface_elements.iter().enumerate() {
            let first = out.builder.elements.len();
            for &id in ids {
                if self.element(id).side == Side::Front {
                    out.element(id, split[id.0 as usize], &split_edges);
                }
            }
            let front = first..out.builder.elements.len();
            let mut new_ids: Vec<ElementId> = front.clone().map(|e| ElementId(e as u32)).collect();
            if scene.surfaces[s].two_sided {
                new_ids.extend(out.builder.add_back_sheet(front));
            }
            out.builder.surface_elements.push(new_ids);
        }
        let mut builder = out.builder;
        builder.contact_lines = self.contact_lines.clone();
        builder.finish(scene)
    }

    /// The front elements to split in four: the marks (moved from back elements to their
    /// front twins), closed so that every other element has at most one split edge.
    fn closed_marks(&self, scene: &Scene, marked: &[bool]) -> Vec<bool> {
        let mut split = vec![false; self.len()];
        for (s, ids) in self.surface_elements.iter().enumerate() {
            // A two-sided surface lists its front sheet, then the back twins in the same order.
            let fronts = if scene.surfaces[s].two_sided {
                ids.len() / 2
            } else {
                ids.len()
            };
            for (k, &id) in ids.iter().enumerate() {
                if marked.get(id.0 as usize).copied().unwrap_or(false) {
                    split[ids[k % fronts.max(1)].0 as usize] = true;
                }
            }
        }
        let mut split_edges: HashSet<EdgeKey> = HashSet::new();
        for (i, e) in self.elements.iter().enumerate() {
            if split[i] {
                split_edges.extend(edges(e.corners()));
            }
        }
        loop {
            let mut changed = false;
            for (i, e) in self.elements.iter().enumerate() {
                if split[i] || e.side == Side::Back {
                    continue;
                }
                let count = edges(e.corners())
                    .filter(|k| split_edges.contains(k))
                    .count();
                if count >= 2 {
                    split[i] = true;
                    split_edges.extend(edges(e.corners()));
                    changed = true;
                }
            }
            if !changed {
                return split;
            }
        }
    }
}

/// The edges of a polygon of corners, as keys.
fn edges(corners: &[VertexId]) -> impl Iterator<Item = EdgeKey> + '_ {
    (0..corners.len()).map(move |k| edge_key(corners[k], corners[(k + 1) % corners.len()]))
}

/// The refined mesh being built from the old one.
struct Rebuild<'a> {
    mesh: &'a Mesh,
    builder: MeshBuilder,
    /// Old vertex → new vertex.
    vertices: HashMap<u32, VertexId>,
    /// Split edge → its midpoint's new vertex.
    midpoints: HashMap<EdgeKey, VertexId>,
}

impl Rebuild<'_> {
    fn vertex(&mut self, v: VertexId) -> VertexId {
        let p = self.mesh.vertices[v.0 as usize];
        *self
            .vertices
            .entry(v.0)
            .or_insert_with(|| self.builder.add_vertex(p))
    }

    fn midpoint(&mut self, a: VertexId, b: VertexId) -> VertexId {
        let p = 0.5 * (self.mesh.vertices[a.0 as usize] + self.mesh.vertices[b.0 as usize]);
        *self
            .midpoints
            .entry(edge_key(a, b))
            .or_insert_with(|| self.builder.add_vertex(p))
    }

    /// Adds the pieces of front element `id`: four if `split`, a fan from the midpoint of its
    /// one split edge if it has one, else the element as it was.
    fn element(&mut self, id: ElementId, split: bool, split_edges: &HashSet<EdgeKey>) {
        let e = self.mesh.element(id);
        let (surface, footprint) = (e.surface, self.mesh.footprint[id.0 as usize]);
        let old: Vec<VertexId> = e.corners().to_vec();
        let c: Vec<VertexId> = old.iter().map(|&v| self.vertex(v)).collect();
        let n = c.len();
        let mids: Vec<VertexId> = if split {
            (0..n)
                .map(|k| self.midpoint(old[k], old[(k + 1) % n]))
                .collect()
        } else {
            Vec::new()
        };
        let mut pieces: Vec<Vec<VertexId>> = Vec::new();
        if split && n == 4 {
            let centre = (0..4)
                .map(|k| self.mesh.vertices[old[k].0 as usize])
                .sum::<glam::DVec3>()
                * 0.25;
            let o = self.builder.add_vertex(centre);
            let [m01, m12, m23, m30] = [mids[0], mids[1], mids[2], mids[3]];
            pieces.push(vec![c[0], m01, o, m30]);
            pieces.push(vec![m01, c[1], m12, o]);
            pieces.push(vec![o, m12, c[2], m23]);
            pieces.push(vec![m30, o, m23, c[3]]);
        } else if split {
            let [m01, m12, m20] = [mids[0], mids[1], mids[2]];
            pieces.push(vec![c[0], m01, m20]);
            pieces.push(vec![m01, c[1], m12]);
            pieces.push(vec![m20, m12, c[2]]);
            pieces.push(vec![m01, m12, m20]);
        } else if let Some(k) =
            (0..n).find(|&k| split_edges.contains(&edge_key(old[k], old[(k + 1) % n])))
        {
            // Fan from the midpoint m of edge k → k+1 over the remaining corners.
            let m = self.midpoint(old[k], old[(k + 1) % n]);
            for t in 1..n {
                pieces.push(vec![m, c[(k + t) % n], c[(k + t + 1) % n]]);
            }
        } else {
            pieces.push(c);
        }
        self.builder.in_footprint = footprint;
        for piece in pieces {
            self.builder.add_element(surface, &piece);
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::mesh::MeshOptions;

    fn cornell_mesh() -> (crate::scene::Scene, super::Mesh) {
        let scene = crate::scene::builtin::cornell_box();
        let options = MeshOptions {
            target_elements: 300,
            ..Default::default()
        };
        let mesh = super::Mesh::build(&scene, &options).unwrap_or_else(|e| panic!("{e}"));
        (scene, mesh)
    }

    #[test]
    fn refining_keeps_every_surface_area_and_leaves_no_t_vertices() {
        let (scene, mesh) = cornell_mesh();
        // Every third element marked: quads, triangles and the closure all come into play.
        let marked: Vec<bool> = (0..mesh.len()).map(|i| i % 3 == 0).collect();
        let refined = mesh.refine(&scene, &marked);
        assert!(refined.len() > mesh.len() + mesh.len() / 3 * 3 - 1);
        for (s, (old, new)) in mesh
            .surface_elements
            .iter()
            .zip(&refined.surface_elements)
            .enumerate()
        {
            let area = |m: &super::Mesh, ids: &[super::ElementId]| -> f64 {
                ids.iter().map(|&id| m.element(id).area).sum()
            };
            let (a, b) = (area(&mesh, old), area(&refined, new));
            // Exact up to rounding on planar surfaces. The measured red wall is twisted by
            // 0.8 mm over 0.55 m, and a twisted quad's triangulated area changes with its
            // triangulation by about (0.8 / 550)² ≈ 2e-6 of it.
            let planar = scene.surfaces[s].polygon.max_plane_deviation <= 1e-12;
            let tolerance = if planar { 1e-9 } else { 1e-5 };
            assert!(
                (a - b).abs() <= tolerance * a,
                "surface {s}: area {a} became {b}"
            );
        }
        // Conforming: no corner of an element that meets an edge's end lies inside that edge
        // (a hanging vertex always belongs to an element at one of the edge's ends). Pieces
        // that share no vertex, such as the floor and its footprints, may meet at a jump on
        // purpose (see `contact`), so only vertex-connected elements are compared.
        let adjacency = &refined.adjacency;
        for id in 0..refined.len() {
            let corners = refined.elements[id].corners();
            for k in 0..corners.len() {
                let (va, vb) = (corners[k], corners[(k + 1) % corners.len()]);
                let (a, b) = (
                    refined.vertices[va.0 as usize],
                    refined.vertices[vb.0 as usize],
                );
                let near = adjacency
                    .elements_at(va)
                    .iter()
                    .chain(adjacency.elements_at(vb));
                for other in near {
                    for v in refined.element(*other).corners() {
                        let p = refined.vertices[v.0 as usize];
                        let t = (p - a).dot(b - a) / (b - a).length_squared();
                        let off = (a + (b - a) * t).distance(p);
                        assert!(
                            !(t > 1e-9 && t < 1.0 - 1e-9 && off < 1e-9),
                            "T-vertex on an edge of element {id}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn refining_nothing_changes_nothing() {
        let (scene, mesh) = cornell_mesh();
        let refined = mesh.refine(&scene, &vec![false; mesh.len()]);
        assert_eq!(refined.len(), mesh.len());
        assert_eq!(refined.vertices.len(), mesh.vertices.len());
    }
}
