//! What a viewer needs beside the lit mesh: the light groups and which attribute holds each,
//! the surfaces (name, material, area, radiosity) that `_SURFACE` indexes, the scene's cameras
//! and the units. Stored as the glTF asset's `extras.radiosity` (docs/viewer.md documents
//! every field), so that a `.glb` carries all a viewer shows, with no file beside it.

use crate::io::image_file::DEFAULT_EXPOSURE;
use crate::mesh::Mesh;
use crate::scene::Scene;
use crate::solve::groups::GroupSolutions;
use crate::solve::surface_radiosity;
use serde_json::{Value, json};

/// The version of the summary's layout: a viewer refuses what it does not know.
const VERSION: u32 = 1;

/// The summary of `mesh` (built from `scene`) with the radiosity per element it shows, if
/// known (`None` for a mesh exported before it is solved), its light groups' own solutions
/// (with two groups or more) and the solver's name.
pub fn viewer_summary(
    scene: &Scene,
    mesh: &Mesh,
    element_radiosity: Option<&[[f64; 3]]>,
    groups: Option<&GroupSolutions>,
    solver: Option<&str>,
) -> Value {
    let per_surface = element_radiosity.map(|b| surface_radiosity(mesh, b));
    let per_group = groups.map_or_else(Vec::new, |g| g.surface_radiosity(mesh));
    let surfaces: Vec<Value> = scene
        .surfaces
        .iter()
        .enumerate()
        .map(|(i, surface)| {
            let mut entry = json!({
                "name": surface.name,
                "material": scene.materials[surface.material.0 as usize].name,
                "area_m2": surface.polygon.area,
                "two_sided": surface.two_sided,
            });
            if let Some(solved) = &per_surface {
                entry["radiosity_w_m2"] = json!(solved[i].front);
                if let Some(back) = solved[i].back {
                    entry["back_radiosity_w_m2"] = json!(back);
                }
            }
            if !per_group.is_empty() {
                let shares: Vec<[f64; 3]> = per_group.iter().map(|g| g[i].front).collect();
                entry["group_radiosity_w_m2"] = json!(shares);
            }
            entry
        })
        .collect();
    let cameras: Vec<Value> = scene
        .cameras
        .iter()
        .map(|(name, camera)| {
            json!({
                "name": name,
                "eye": camera.eye.to_array(),
                "target": camera.target.to_array(),
                "up": camera.up.to_array(),
                "fov_y_degrees": camera.fov_y_degrees,
            })
        })
        .collect();
    json!({
        "version": VERSION,
        "scene": scene.name,
        "units": "m",
        "radiance_units": "W/(m²·sr)",
        "radiosity_units": "W/m²",
        "exposure": DEFAULT_EXPOSURE,
        "elements": mesh.len(),
        "solver": solver,
        "solved": element_radiosity.is_some(),
        "groups": light_groups(scene, mesh, groups),
        "surfaces": surfaces,
        "cameras": cameras,
    })
}

/// The light groups with the attribute holding each one's radiance: with one group (or
/// before the groups are solved), `_RADIANCE` itself, as the one group of every emitter.
fn light_groups(scene: &Scene, mesh: &Mesh, groups: Option<&GroupSolutions>) -> Vec<Value> {
    let light_groups = scene.light_groups();
    // Emitted power per group, W per channel: area × exitance over the emitting elements
    // (both sheets of a two-sided emitter emit).
    let mut power = vec![[0.0f64; 3]; light_groups.len()];
    let mut emitters: Vec<Vec<&str>> = vec![Vec::new(); light_groups.len()];
    for (i, surface) in scene.surfaces.iter().enumerate() {
        if let Some(g) = light_groups.of_surface[i] {
            emitters[g].push(&surface.name);
        }
    }
    // Lights that are not surfaces join their groups; a point source's radiant flux is its
    // intensity times the solid angle its luminous flux implies (the sun and the sky, at
    // infinity, add no finite power).
    for (k, light) in scene.lights.iter().enumerate() {
        let g = light_groups.of_light[k];
        emitters[g].push(&light.name);
        if let (crate::scene::lights::LightKind::Point { intensity, .. }, Some(flux)) =
            (&light.kind, light.flux_lm)
        {
            let luminous = crate::scene::lights::photometric(*intensity);
            if luminous > 0.0 {
                for c in 0..3 {
                    power[g][c] += intensity[c] * flux / luminous;
                }
            }
        }
    }
    let element_emission = crate::mesh::reflectance::element_emissions(scene, mesh);
    for (element, emission) in mesh.elements.iter().zip(&element_emission) {
        if let Some(g) = light_groups.of(element.surface) {
            for c in 0..3 {
                power[g][c] += element.area * emission[c];
            }
        }
    }
    match groups {
        Some(solved) if solved.names == light_groups.names => light_groups
            .names
            .iter()
            .enumerate()
            .map(|(g, name)| {
                json!({
                    "name": name,
                    "attribute": format!("_{}", super::group_attribute(g)),
                    "emitters": emitters[g],
                    "power_w": power[g],
                })
            })
            .collect(),
        _ => {
            let total = power.iter().fold([0.0; 3], |mut sum, p| {
                for c in 0..3 {
                    sum[c] += p[c];
                }
                sum
            });
            let name = match light_groups.names.as_slice() {
                [one] => one.clone(),
                _ => "all lights".to_string(),
            };
            vec![json!({
                "name": name,
                "attribute": format!("_{}", super::RADIANCE_ATTRIBUTE),
                "emitters": emitters.concat(),
                "power_w": total,
            })]
        }
    }
}
