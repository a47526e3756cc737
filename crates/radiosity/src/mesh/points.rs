//! Area-uniform points on elements from a table made once per solve: the triangles of each
//! element with their areas and normals, which `mesh::sample::uniform_point` recomputes for
//! every point (a fifth of the hierarchy's linking time went there, and two thirds of the
//! dense form factors' once visibility drew candidate pairs). The arithmetic is the
//! same, so the points are bit-identical.

use crate::mesh::sample::uniform_point;
use crate::mesh::{ElementId, Mesh};
use crate::sampling::triangle_point;
use glam::DVec3;

/// One triangle of an element, with positive area.
struct Triangle {
    a: DVec3,
    b: DVec3,
    c: DVec3,
    area: f64,
    normal: DVec3,
}

pub struct PointTable {
    triangles: Vec<Triangle>,
    /// Element e's triangles are `triangles[first[e]..first[e + 1]]`.
    first: Vec<u32>,
    area: Vec<f64>,
}

impl PointTable {
    pub fn new(mesh: &Mesh) -> PointTable {
        let mut triangles = Vec::with_capacity(2 * mesh.len());
        let mut first = Vec::with_capacity(mesh.len() + 1);
        first.push(0);
        for e in 0..mesh.len() {
            for [a, b, c] in mesh.element_triangle_points(ElementId(e as u32)) {
                let cross = (b - a).cross(c - a);
                let area = 0.5 * cross.length();
                if area <= 0.0 {
                    continue;
                }
                let normal = cross / (2.0 * area);
                triangles.push(Triangle {
                    a,
                    b,
                    c,
                    area,
                    normal,
                });
            }
            first.push(triangles.len() as u32);
        }
        PointTable {
            triangles,
            first,
            area: mesh.elements.iter().map(|e| e.area).collect(),
        }
    }

    /// What `uniform_point(mesh, id, u1, u2)` gives.
    pub fn sample(&self, mesh: &Mesh, id: ElementId, u1: f64, u2: f64) -> (DVec3, DVec3) {
        let e = id.0 as usize;
        let triangles = &self.triangles[self.first[e] as usize..self.first[e + 1] as usize];
        if triangles.is_empty() {
            return uniform_point(mesh, id, u1, u2);
        }
        let mut target = u1 * self.area[e];
        let mut last = (DVec3::ZERO, DVec3::ZERO);
        for t in triangles {
            last = (
                triangle_point(t.a, t.b, t.c, (target / t.area).clamp(0.0, 1.0), u2),
                t.normal,
            );
            if target <= t.area {
                break;
            }
            target -= t.area;
        }
        last
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::mesh::MeshOptions;
    use crate::sampling::rng::Pcg32;

    #[test]
    fn the_table_gives_the_meshs_points_exactly() {
        let scene = crate::scene::builtin::cornell_box();
        let mesh = Mesh::build(
            &scene,
            &MeshOptions {
                target_elements: 500,
                max_element_area: None,
            },
        )
        .unwrap();
        let table = PointTable::new(&mesh);
        let mut rng = Pcg32::new(9, 0);
        for _ in 0..20_000 {
            let id = ElementId(rng.below(mesh.len() as u32));
            let (u1, u2) = (rng.next_f64(), rng.next_f64());
            assert_eq!(
                table.sample(&mesh, id, u1, u2),
                uniform_point(&mesh, id, u1, u2)
            );
        }
    }
}
