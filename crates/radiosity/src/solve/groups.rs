//! One solution per light group, from one preparation ([`crate::scene::light_groups`]).
//!
//! The equation is linear in the emission: with E = Σ_g E_g, B = Σ_g B_g where B_g solves the
//! same system with E_g alone, and dimming group g by w_g (a colour per channel) gives
//! B(w) = Σ_g w_g ⊙ B_g with no new solve. The matrix (or the hierarchy's links) depends only
//! on the geometry and the reflectances, so each group costs one more iteration over it:
//! the form factors, the expensive part, are shared.

use super::{Solution, SolveOptions, SurfaceRadiosity, System, solve};
use crate::error::{Error, Result};
use crate::mesh::Mesh;
use crate::progress::Monitor;
use crate::scene::Scene;
use crate::scene::light_groups::LightGroups;

/// The radiosity of each light group alone, per element.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupSolutions {
    /// The groups' names ([`LightGroups::names`]).
    pub names: Vec<String>,
    /// Per group, the radiosity of each element (W/m²) with only that group's emitters on.
    pub radiosity: Vec<Vec<[f64; 3]>>,
    /// Per group, the sweeps its solve took.
    pub iterations: Vec<usize>,
    /// Wall time of all the groups' solves, in seconds.
    pub seconds: f64,
}

impl GroupSolutions {
    /// B(w) = Σ_g w_g ⊙ B_g per element: the solution with group g's emission scaled by
    /// `weights[g]` per channel (a dimmer times a colour). Refused unless there is one finite,
    /// non-negative weight per group.
    pub fn mix(&self, weights: &[[f64; 3]]) -> Result<Vec<[f64; 3]>> {
        if weights.len() != self.names.len() {
            return Err(Error::InvalidOption {
                problem: format!(
                    "{} weights for {} light groups ({})",
                    weights.len(),
                    self.names.len(),
                    self.names.join(", ")
                ),
                fix: "give one weight per light group, in the order of the groups".into(),
            });
        }
        if let Some((g, w)) = weights
            .iter()
            .enumerate()
            .find(|(_, w)| w.iter().any(|x| !x.is_finite() || *x < 0.0))
        {
            return Err(Error::InvalidOption {
                problem: format!(
                    "the weight {w:?} of light group {:?} is negative or not finite",
                    self.names[g]
                ),
                fix: "give each light group a weight of 0 (off) or more (1: as in the scene)"
                    .into(),
            });
        }
        let elements = self.radiosity.first().map_or(0, Vec::len);
        let mut mixed = vec![[0.0; 3]; elements];
        for (group, w) in self.radiosity.iter().zip(weights) {
            for (out, b) in mixed.iter_mut().zip(group) {
                for c in 0..3 {
                    out[c] += w[c] * b[c];
                }
            }
        }
        Ok(mixed)
    }
}

impl GroupSolutions {
    /// Each group's area-averaged radiosity per surface over `mesh` (the mesh it was solved
    /// on), in group order: what the solution document and the viewer summary list.
    pub fn surface_radiosity(&self, mesh: &Mesh) -> Vec<Vec<SurfaceRadiosity>> {
        self.radiosity
            .iter()
            .map(|b| super::surface_radiosity(mesh, b))
            .collect()
    }
}

/// Per group, the source term of every element with only that group's emitters and lights
/// on: its emission, plus ρ times its direct irradiance from the group's lights that are not
/// surfaces (`direct`, by group: [`crate::sources::ElementDirect::by_group`], empty for none).
pub fn group_emissions(
    scene: &Scene,
    mesh: &Mesh,
    groups: &LightGroups,
    direct: &crate::sources::ElementDirect,
) -> Vec<Vec<[f64; 3]>> {
    let all = crate::mesh::reflectance::element_emissions(scene, mesh);
    let reflectance = crate::mesh::reflectance::element_reflectances(scene, mesh);
    (0..groups.len())
        .map(|g| {
            let mut emission: Vec<[f64; 3]> = mesh
                .elements
                .iter()
                .zip(&all)
                .map(|(e, &emission)| {
                    if groups.of(e.surface) == Some(g) {
                        emission
                    } else {
                        [0.0; 3]
                    }
                })
                .collect();
            if let Some(h) = direct.by_group.get(g) {
                super::add_reflected_direct(&mut emission, &reflectance, h);
            }
            emission
        })
        .collect()
}

/// Solves `system` once per emission in `emissions` (the system's own emission is put back
/// afterwards), with the solver and tolerance of `options`.
pub fn solve_each_emission(
    system: &mut System<'_>,
    emissions: Vec<Vec<[f64; 3]>>,
    options: &SolveOptions,
    monitor: Monitor<'_>,
) -> Result<Vec<Solution>> {
    let mut solutions = Vec::with_capacity(emissions.len());
    for emission in emissions {
        let own = std::mem::replace(&mut system.emission, emission);
        let solution = solve(system, options, monitor);
        // The scene's own emission goes back before an error can leave.
        system.emission = own;
        solutions.push(solution?);
    }
    Ok(solutions)
}
