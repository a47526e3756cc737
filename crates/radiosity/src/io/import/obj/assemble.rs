//! tobj's parse of the normalised OBJ, and the assembly of its models into polygons.

use std::cell::Cell;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use super::mtl::Library;
use super::{DEFAULT_MATERIAL, DEFAULT_REFLECTANCE, TOBJ_UNNAMED, invalid};
use crate::error::{Error, Result};
use crate::io::import::{ImportedMaterial, ImportedPolygon};

// ---------------------------------------------------------------------------------------------
// tobj and assembly
// ---------------------------------------------------------------------------------------------

/// tobj's options: faces as they are (quads stay quads), separate position and texture
/// coordinate indices, no points or lines. The struct update sets the fields that tobj's
/// optional `merging` and `reordering` features add, should another crate enable them.
#[allow(clippy::needless_update)]
fn load_options() -> tobj::LoadOptions {
    tobj::LoadOptions {
        triangulate: false,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
        ..tobj::LoadOptions::default()
    }
}

/// Parses the normalised OBJ with tobj. The one library it sees lists every material of
/// [`Library`] in order, so tobj's material ids are indices into it.
pub(super) fn run_tobj(
    normalized: &str,
    library: &Library,
    file: &str,
) -> Result<Vec<tobj::Model>> {
    let materials: Vec<tobj::Material> = library
        .materials
        .iter()
        .map(|m| tobj::Material {
            name: m.name.clone(),
            ..tobj::Material::default()
        })
        .collect();
    let pending = Cell::new(Some(materials));
    let loader = |_: &Path| -> tobj::MTLLoadResult {
        let materials = pending.take().unwrap_or_default();
        let names = materials
            .iter()
            .enumerate()
            .map(|(i, m)| (m.name.clone(), i))
            .collect();
        Ok((materials, names))
    };
    let mut text = String::with_capacity(normalized.len() + 20);
    text.push_str("mtllib materials\n");
    text.push_str(normalized);
    let mut reader = std::io::Cursor::new(text.as_bytes());
    let (models, _) = tobj::load_obj_buf(&mut reader, &load_options(), loader).map_err(|e| {
        invalid(
            file,
            "OBJ data",
            format!("the OBJ reader (tobj) rejected the file: {e}"),
            "export the file again; if it opens in other programs, report this as a bug",
        )
    })?;
    Ok(models)
}

/// Turns tobj's models into polygons.
pub(super) struct Assembler {
    pub(super) file: String,
    /// The file stem, for faces before any `o`/`g`.
    pub(super) stem: String,
    /// Whether the file itself names a group like tobj's default name.
    pub(super) literal_unnamed: bool,
    pub(super) materials: Vec<ImportedMaterial>,
    pub(super) polygons: Vec<ImportedPolygon>,
    pub(super) default_material: Option<usize>,
    /// Faces without a material, by group.
    pub(super) no_material: BTreeMap<String, usize>,
    /// The group name given to each (tobj name, material) pair.
    pub(super) group_names: HashMap<(String, usize), String>,
    /// The first material seen with each tobj name: that pair keeps the plain name.
    pub(super) first_material: HashMap<String, usize>,
}

impl Assembler {
    pub(super) fn assemble(&mut self, models: &[tobj::Model], face_has_uvs: &[bool]) -> Result<()> {
        let mut face = 0usize;
        for model in models {
            let mesh = &model.mesh;
            let arities: Vec<usize> = if mesh.face_arities.is_empty() {
                vec![3; mesh.indices.len() / 3]
            } else {
                mesh.face_arities.iter().map(|&n| n as usize).collect()
            };
            let material = match mesh.material_id {
                Some(id) if id < self.materials.len() => id,
                _ => {
                    let index = self.default_material();
                    let group = self.base_name(&model.name);
                    *self.no_material.entry(group).or_insert(0) += arities.len();
                    index
                }
            };
            let group = self.group_name(&model.name, material);
            let uvs_indexed = mesh.texcoord_indices.len() == mesh.indices.len();
            let mut start = 0usize;
            for &arity in &arities {
                let end = start + arity;
                let corners = mesh.indices.get(start..end).ok_or_else(|| self.broken())?;
                let vertices = corners
                    .iter()
                    .map(|&i| position(&mesh.positions, i as usize))
                    .collect::<Option<Vec<_>>>()
                    .ok_or_else(|| self.broken())?;
                let has_uvs = face_has_uvs
                    .get(face)
                    .copied()
                    .ok_or_else(|| self.broken())?;
                let uvs = if has_uvs && uvs_indexed {
                    let indices = mesh
                        .texcoord_indices
                        .get(start..end)
                        .ok_or_else(|| self.broken())?;
                    Some(
                        indices
                            .iter()
                            .map(|&i| texcoord(&mesh.texcoords, i as usize))
                            .collect::<Option<Vec<_>>>()
                            .ok_or_else(|| self.broken())?,
                    )
                } else {
                    None
                };
                self.polygons.push(ImportedPolygon {
                    vertices,
                    uvs,
                    material,
                    group: group.clone(),
                    two_sided: false,
                });
                start = end;
                face += 1;
            }
        }
        if face != face_has_uvs.len() {
            return Err(self.broken());
        }
        Ok(())
    }

    /// An error for tobj output that contradicts the scan (a bug, not a file problem).
    fn broken(&self) -> Error {
        invalid(
            &self.file,
            "OBJ data",
            "the faces tobj assembled do not match the file's face statements",
            "this is a bug in the importer; please report it with the file",
        )
    }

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
            two_sided: false,
        });
        let index = self.materials.len() - 1;
        self.default_material = Some(index);
        index
    }

    /// A tobj model name, with tobj's default replaced by the file stem.
    fn base_name(&self, name: &str) -> String {
        if name == TOBJ_UNNAMED && !self.literal_unnamed {
            self.stem.clone()
        } else {
            name.to_owned()
        }
    }

    /// The group name of a (tobj name, material) pair: the plain name for the first material
    /// the name comes with, `name/material` for the others. tobj splits a group at each
    /// `usemtl`, so this keeps one name per group and material, no more.
    fn group_name(&mut self, name: &str, material: usize) -> String {
        let base = self.base_name(name);
        let key = (base.clone(), material);
        if let Some(existing) = self.group_names.get(&key) {
            return existing.clone();
        }
        let first = *self.first_material.entry(base.clone()).or_insert(material);
        let group = if first == material {
            base
        } else {
            let material_name = self
                .materials
                .get(material)
                .map_or("?", |m| m.name.as_str());
            format!("{base}/{material_name}")
        };
        self.group_names.insert(key, group.clone());
        group
    }
}

/// Position `i` of tobj's flat array, in `f64`.
fn position<F: Copy>(positions: &[F], i: usize) -> Option<[f64; 3]>
where
    f64: From<F>,
{
    let p = positions.get(i.checked_mul(3)?..i.checked_mul(3)?.checked_add(3)?)?;
    Some([f64::from(p[0]), f64::from(p[1]), f64::from(p[2])])
}

/// Texture coordinate `i` of tobj's flat array, in `f64`.
fn texcoord<F: Copy>(texcoords: &[F], i: usize) -> Option<[f64; 2]>
where
    f64: From<F>,
{
    let t = texcoords.get(i.checked_mul(2)?..i.checked_mul(2)?.checked_add(2)?)?;
    Some([f64::from(t[0]), f64::from(t[1])])
}
