//! Mesh files in: OBJ/MTL and glTF 2.0, read into plain data ([`MeshDesc`]) that
//! [`crate::scene`] validates like a JSON scene.
//!
//! Importers only read: they apply the file's own transforms (glTF nodes, instancing) and
//! decode textures, but keep raw material values (a reflectance of 1 or more is clamped later,
//! with a warning, by the scene builder) and keep every polygon, degenerate or duplicate ones
//! included: [`clean`] drops those and counts them, the same way for every format.

pub mod gltf;
pub mod obj;

use crate::error::{Error, Result};
use std::path::Path;

// The plain data an importer produces, and the clean-up every format shares, belong to the
// scene stage (which validates them like a JSON scene); they are re-exported here so that an
// importer's users find them beside it.
pub use crate::scene::clean;
pub use crate::scene::imported::{
    ImportedMaterial, ImportedPolygon, MeshDesc, MeshFormat, Texture,
};

/// Reads a mesh file of any supported format.
pub fn read_mesh_file(path: &Path) -> Result<MeshDesc> {
    match MeshFormat::of(path) {
        Some(MeshFormat::Obj) => obj::read_obj(path),
        Some(MeshFormat::Gltf) => gltf::read_gltf(path),
        None => Err(Error::InvalidOption {
            problem: format!("{} is not a mesh file this engine reads", path.display()),
            fix: "give an .obj (with its .mtl), .gltf or .glb file".into(),
        }),
    }
}
