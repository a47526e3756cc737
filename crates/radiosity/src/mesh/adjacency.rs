//! Vertex–element incidence and boundary vertices, for continuous shading.

use super::{Element, ElementId, VertexId};
use std::collections::HashMap;

/// Which elements meet at each vertex, and which vertices lie on a sheet's boundary.
#[derive(Clone, Debug, Default)]
pub struct Adjacency {
    offsets: Vec<u32>,
    incident: Vec<ElementId>,
    boundary: Vec<bool>,
}

impl Adjacency {
    pub(super) fn build(vertex_count: usize, elements: &[Element]) -> Adjacency {
        let mut counts = vec![0u32; vertex_count + 1];
        for e in elements {
            for v in e.corners() {
                counts[v.0 as usize + 1] += 1;
            }
        }
        for k in 1..counts.len() {
            counts[k] += counts[k - 1];
        }
        let offsets = counts.clone();
        let mut fill = counts;
        let mut incident = vec![ElementId(0); offsets[vertex_count] as usize];
        // An edge used by only one element is a boundary edge; vertices are per sheet, so
        // the key cannot mix the two sides of a two-sided surface.
        let mut edge_uses: HashMap<(u32, u32), u32> = HashMap::new();
        for (index, e) in elements.iter().enumerate() {
            let corners = e.corners();
            for (k, v) in corners.iter().enumerate() {
                incident[fill[v.0 as usize] as usize] = ElementId(index as u32);
                fill[v.0 as usize] += 1;
                let w = corners[(k + 1) % corners.len()];
                let key = (v.0.min(w.0), v.0.max(w.0));
                *edge_uses.entry(key).or_default() += 1;
            }
        }
        let mut boundary = vec![false; vertex_count];
        for ((a, b), uses) in edge_uses {
            if uses == 1 {
                boundary[a as usize] = true;
                boundary[b as usize] = true;
            }
        }
        Adjacency {
            offsets,
            incident,
            boundary,
        }
    }

    /// The elements that have `v` as a corner.
    pub fn elements_at(&self, v: VertexId) -> &[ElementId] {
        let i = v.0 as usize;
        &self.incident[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// True when `v` lies on the boundary of its sheet.
    pub fn is_boundary(&self, v: VertexId) -> bool {
        self.boundary[v.0 as usize]
    }
}
