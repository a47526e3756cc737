//! Surface-to-surface view factors: each scene surface taken whole.

use super::FormFactors;
use crate::mesh::Mesh;
use crate::scene::Scene;

/// The view-factor matrix between whole surfaces, for thermal analysis.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SurfaceViewFactors {
    /// Surface names, in scene order.
    pub surfaces: Vec<String>,
    /// Areas in m² (both sides for a two-sided surface).
    pub areas: Vec<f64>,
    /// `matrix[i][j]`: the fraction of the power leaving surface i that reaches surface j.
    pub matrix: Vec<Vec<f64>>,
    /// Σ_j `matrix[i][j]`: 1 for a surface that sees only other surfaces of a closed scene.
    pub row_sums: Vec<f64>,
}

/// Aggregates element factors: F_IJ = (1/A_I) Σ_{i∈I} A_i Σ_{j∈J} F_ij.
pub fn surface_view_factors(scene: &Scene, mesh: &Mesh, ff: &FormFactors) -> SurfaceViewFactors {
    let count = scene.surfaces.len();
    let mut surface_of = vec![0usize; mesh.len()];
    for (s, ids) in mesh.surface_elements.iter().enumerate() {
        for id in ids {
            surface_of[id.0 as usize] = s;
        }
    }
    let mut areas = vec![0.0; count];
    let mut power = vec![vec![0.0; count]; count];
    for (i, e) in mesh.elements.iter().enumerate() {
        let si = surface_of[i];
        areas[si] += e.area;
        for (j, &f) in ff.row(i).iter().enumerate() {
            power[si][surface_of[j]] += e.area * f64::from(f);
        }
    }
    let matrix: Vec<Vec<f64>> = power
        .iter()
        .zip(&areas)
        .map(|(row, &a)| {
            row.iter()
                .map(|p| if a > 0.0 { p / a } else { 0.0 })
                .collect()
        })
        .collect();
    let row_sums = matrix.iter().map(|r| r.iter().sum()).collect();
    SurfaceViewFactors {
        surfaces: scene.surfaces.iter().map(|s| s.name.clone()).collect(),
        areas,
        matrix,
        row_sums,
    }
}
