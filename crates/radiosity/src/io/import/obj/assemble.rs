//! The assembly of the scanned faces into polygons: their materials and their group names.

use std::collections::{BTreeMap, HashMap};

use super::scan::ObjScan;
use super::{DEFAULT_MATERIAL, DEFAULT_REFLECTANCE, invalid};
use crate::error::{Error, Result};
use crate::io::import::{ImportedMaterial, ImportedPolygon};

/// What the assembly made: the polygons, and the materials they index (the libraries' ones,
/// then the default material if some face has none).
pub(super) struct Assembly {
    pub(super) materials: Vec<ImportedMaterial>,
    pub(super) polygons: Vec<ImportedPolygon>,
    default_material: Option<usize>,
    /// Faces without a material, by group name (sorted, so the warnings come in a fixed order).
    no_material: BTreeMap<String, usize>,
}

/// Builds one polygon per scanned face, in file order.
///
/// `materials` lists the libraries' materials, the stand-ins for undefined ones included, and
/// `index_of` finds one by name. Faces before any `o`/`g` (or after one without a name) are
/// named `stem`, the file stem.
pub(super) fn assemble(
    scan: &ObjScan,
    materials: Vec<ImportedMaterial>,
    index_of: impl Fn(&str) -> Option<usize>,
    stem: &str,
    file: &str,
) -> Result<Assembly> {
    let mut assembly = Assembly {
        materials,
        polygons: Vec::with_capacity(scan.faces.len()),
        default_material: None,
        no_material: BTreeMap::new(),
    };
    // Group names are handled by index: the scan's names, then the stem unless a group
    // already has its name (then both are one group, as a name is all that tells them apart).
    let stem_group = scan
        .groups
        .iter()
        .position(|g| g == stem)
        .unwrap_or(scan.groups.len());
    let base_name = |group: usize| scan.groups.get(group).map_or(stem, String::as_str);
    let used: Vec<Option<usize>> = scan
        .used_materials
        .iter()
        .map(|(name, _)| index_of(name))
        .collect();
    let mut names = GroupNames::default();
    let mut no_material: HashMap<usize, usize> = HashMap::new();

    for face in &scan.faces {
        let group = face.group.unwrap_or(stem_group);
        let material = match face.material.and_then(|m| used.get(m).copied().flatten()) {
            Some(material) => material,
            None => {
                *no_material.entry(group).or_insert(0) += 1;
                assembly.default_material()
            }
        };
        let name = names.name(group, material, || {
            let material_name = assembly
                .materials
                .get(material)
                .map_or("?", |m| m.name.as_str());
            (base_name(group), material_name)
        });
        let corners = scan
            .corners
            .get(face.corners.clone())
            .ok_or_else(|| broken(file))?;
        let vertices = corners
            .iter()
            .map(|c| scan.positions.get(c.position).copied())
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| broken(file))?;
        // A face has texture coordinates only if every corner gives one: making up the
        // missing ones would stretch the texture over it in a way the file never said.
        let uvs = if corners.iter().all(|c| c.texcoord.is_some()) {
            Some(
                corners
                    .iter()
                    .map(|c| c.texcoord.and_then(|t| scan.texcoords.get(t).copied()))
                    .collect::<Option<Vec<_>>>()
                    .ok_or_else(|| broken(file))?,
            )
        } else {
            None
        };
        assembly.polygons.push(ImportedPolygon {
            vertices,
            uvs,
            material,
            group: name,
            two_sided: false,
        });
    }
    assembly.no_material = no_material
        .into_iter()
        .map(|(group, count)| (base_name(group).to_owned(), count))
        .collect();
    Ok(assembly)
}

/// An error for a face whose indices the scan did not check (a bug, not a file problem).
fn broken(file: &str) -> Error {
    invalid(
        file,
        "OBJ data",
        "a face refers to a vertex or texture coordinate the scan did not keep",
        "this is a bug in the importer; please report it with the file",
    )
}

/// The group name of each (group, material) pair.
#[derive(Default)]
struct GroupNames {
    /// By (group index, material index).
    names: HashMap<(usize, usize), String>,
    /// The first material each group comes with: that pair keeps the plain name.
    first_material: HashMap<usize, usize>,
}

impl GroupNames {
    /// The plain group name for the first material the group comes with, `group/material`
    /// for the others, so that each (group, material) pair has a name of its own and no more.
    /// `names` gives the group's and the material's name, asked for only for a new pair.
    fn name<'a>(
        &mut self,
        group: usize,
        material: usize,
        names: impl FnOnce() -> (&'a str, &'a str),
    ) -> String {
        if let Some(existing) = self.names.get(&(group, material)) {
            return existing.clone();
        }
        let first = *self.first_material.entry(group).or_insert(material);
        let (base, material_name) = names();
        let name = if first == material {
            base.to_owned()
        } else {
            format!("{base}/{material_name}")
        };
        self.names.insert((group, material), name.clone());
        name
    }
}

impl Assembly {
    /// The material for faces before any `usemtl`, created on first use.
    fn default_material(&mut self) -> usize {
        if let Some(index) = self.default_material {
            return index;
        }
        let mut name = DEFAULT_MATERIAL.to_owned();
        let mut k = 2;
        while self.materials.iter().any(|m| m.name == name) {
            name = format!("{DEFAULT_MATERIAL}-{k}");
            k += 1;
        }
        self.materials.push(ImportedMaterial {
            name,
            reflectance: [DEFAULT_REFLECTANCE; 3],
            emitted_radiance: [0.0; 3],
            reflectance_texture: None,
            emission_texture: None,
            two_sided: false,
        });
        let index = self.materials.len() - 1;
        self.default_material = Some(index);
        index
    }

    /// One warning per group with faces that have no material.
    pub(super) fn warn_no_material(&self, file: &str, warnings: &mut Vec<String>) {
        let material = self
            .default_material
            .and_then(|i| self.materials.get(i))
            .map_or(DEFAULT_MATERIAL, |m| m.name.as_str());
        for (group, count) in &self.no_material {
            let (faces, have, they) = if *count == 1 {
                ("face", "has", "it")
            } else {
                ("faces", "have", "they")
            };
            let (come, get) = if *count == 1 {
                ("comes", "gets")
            } else {
                ("come", "get")
            };
            warnings.push(format!(
                "{file}: {count} {faces} of \"{group}\" {have} no material ({they} {come} before \
                 any usemtl); {they} {get} reflectance {DEFAULT_REFLECTANCE}, as material \
                 \"{material}\"."
            ));
        }
    }
}
