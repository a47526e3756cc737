//! Light groups: the emitters that are dimmed together.
//!
//! The radiosity equation B = E + ρ F B is linear in the emission E, so with the emitters split
//! into groups (E = Σ_g E_g) the solution is the sum of one solution per group, and any dimming
//! of the groups, B(w) = Σ_g w_g B_g, needs no new solve. A group is named in the scene file
//! (`"group"` on an emitting material or surface); by default each emitting material is its own
//! group, named after it.

use super::{Scene, SurfaceId};

/// The light groups of a scene, in the order their first emitting surface appears.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LightGroups {
    /// The groups' names, unique.
    pub names: Vec<String>,
    /// Per surface ([`SurfaceId`] order), the index into `names` of its group; `None` for a
    /// surface whose material does not emit.
    pub of_surface: Vec<Option<usize>>,
    /// Per light of [`Scene::lights`], the index into `names` of its group.
    pub of_light: Vec<usize>,
}

impl LightGroups {
    /// How many groups there are.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// True when nothing emits and there are no lights.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The group of `surface`, if it emits.
    pub fn of(&self, surface: SurfaceId) -> Option<usize> {
        self.of_surface.get(surface.0 as usize).copied().flatten()
    }
}

impl Scene {
    /// The scene's light groups, from its materials' and surfaces' `light_group` (or each
    /// emitting material's name) and what emits now (so a material made to emit after
    /// loading joins the group of its name), then the lights' groups ([`Scene::lights`]; a
    /// light may share a group with emitting surfaces).
    pub fn light_groups(&self) -> LightGroups {
        let mut names: Vec<String> = Vec::new();
        let of_surface = self
            .surfaces
            .iter()
            .map(|surface| {
                let material = &self.materials[surface.material.0 as usize];
                if !material.is_emitter() {
                    return None;
                }
                let name = surface
                    .light_group
                    .as_ref()
                    .or(material.light_group.as_ref())
                    .unwrap_or(&material.name);
                Some(match names.iter().position(|n| n == name) {
                    Some(k) => k,
                    None => {
                        names.push(name.clone());
                        names.len() - 1
                    }
                })
            })
            .collect();
        let of_light = self
            .lights
            .iter()
            .map(|light| match names.iter().position(|n| *n == light.group) {
                Some(k) => k,
                None => {
                    names.push(light.group.clone());
                    names.len() - 1
                }
            })
            .collect();
        LightGroups {
            names,
            of_surface,
            of_light,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::parse_scene;

    const SCENE: &str = r#"{
        "materials": {
            "lamp": {"reflectance": 0.5, "emission": 10},
            "desk lamp": {"reflectance": 0.5, "emission": 3, "group": "task"},
            "wall": {"reflectance": 0.7}
        },
        "surfaces": [
            {"name": "floor", "material": "wall", "polygon": [[0,0,0],[1,0,0],[1,0,1]]},
            {"name": "lamp a", "material": "lamp", "polygon": [[0,1,0],[1,1,1],[1,1,0]]},
            {"name": "desk", "material": "desk lamp", "polygon": [[0,2,0],[1,2,1],[1,2,0]]},
            {"name": "lamp b", "material": "lamp", "group": "task",
             "polygon": [[0,3,0],[1,3,1],[1,3,0]]}
        ]
    }"#;

    /// A material's name is its group unless the material or the surface names another; the
    /// groups come in the order of their first surface.
    #[test]
    fn groups_come_from_the_file_or_the_material_name() {
        let scene = parse_scene(SCENE, "groups", "test").unwrap();
        let groups = scene.light_groups();
        assert_eq!(groups.names, ["lamp", "task"]);
        assert_eq!(groups.of_surface, [None, Some(0), Some(1), Some(1)]);
    }

    /// A group on what does not emit, or an empty name, is refused with the element named.
    #[test]
    fn a_group_on_a_non_emitter_is_refused() {
        let on_material = SCENE.replace(
            r#""wall": {"reflectance": 0.7}"#,
            r#""wall": {"reflectance": 0.7, "group": "x"}"#,
        );
        let error = parse_scene(&on_material, "groups", "test")
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("material \"wall\"") && error.contains("emits nothing"),
            "{error}"
        );
        let on_surface = SCENE.replace(
            r#""material": "wall","#,
            r#""material": "wall", "group": "x","#,
        );
        let error = parse_scene(&on_surface, "groups", "test")
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("surface \"floor\"") && error.contains("emits nothing"),
            "{error}"
        );
        let empty = SCENE.replace(r#""group": "task"}"#, r#""group": ""}"#);
        let error = parse_scene(&empty, "groups", "test")
            .unwrap_err()
            .to_string();
        assert!(error.contains("empty"), "{error}");
    }
}
