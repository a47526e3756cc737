//! Mesh files in: OBJ/MTL and glTF 2.0, read into plain data ([`MeshDesc`]) that
//! [`crate::scene`] validates like a JSON scene.
//!
//! A mesh file whose name ends in `.gz` is gunzipped as it is read, and its format is that of
//! the name without `.gz` (`conference.obj.gz` is an OBJ). The files it refers to (an OBJ's
//! `.mtl`, a `.gltf`'s buffers and images) are looked up next to it as usual, uncompressed.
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
use crate::scene::imported::is_gzip;
pub use crate::scene::imported::{
    ImportedMaterial, ImportedPolygon, MeshDesc, MeshFormat, Texture, without_gz,
};

/// Reads a mesh file of any supported format.
pub fn read_mesh_file(path: &Path) -> Result<MeshDesc> {
    match MeshFormat::of(path) {
        Some(MeshFormat::Obj) => obj::read_obj(path),
        Some(MeshFormat::Gltf) => gltf::read_gltf(path),
        None => Err(Error::InvalidOption {
            problem: format!("{} is not a mesh file this engine reads", path.display()),
            fix: "give an .obj (with its .mtl), .gltf or .glb file, or one of them gzipped \
                  (.obj.gz, .gltf.gz, .glb.gz)"
                .into(),
        }),
    }
}

/// The bytes of a mesh file, gunzipped if its name ends in `.gz`.
///
/// # Errors
/// [`Error::Io`] (with `action`, and `fix` of the I/O error) if the file cannot be read;
/// [`Error::InvalidScene`], naming the file, if it ends in `.gz` but is not a complete gzip
/// stream (a bad header, corrupt or truncated data, a wrong checksum).
pub(crate) fn read_mesh_bytes(
    path: &Path,
    action: &'static str,
    fix: impl Fn(&std::io::Error) -> &'static str,
) -> Result<Vec<u8>> {
    let bytes = super::input::read_regular_file(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        action,
        fix: match source.kind() {
            std::io::ErrorKind::InvalidInput | std::io::ErrorKind::OutOfMemory => {
                super::input::fix_for(&source).unwrap_or(fix(&source))
            }
            _ if super::input::is_outside_scene(&source) => {
                super::input::fix_for(&source).unwrap_or(fix(&source))
            }
            _ => fix(&source),
        },
        source,
    })?;
    if !is_gzip(path) {
        return Ok(bytes);
    }
    super::input::read_to_end_within_memory(flate2::read::MultiGzDecoder::new(bytes.as_slice()))
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::OutOfMemory {
                return Error::Io {
                    path: path.to_path_buf(),
                    action: "decompressing the mesh file",
                    fix: super::input::fix_for(&e).unwrap_or("free memory"),
                    source: e,
                };
            }
            let what = match e.kind() {
                std::io::ErrorKind::UnexpectedEof => {
                    "it is truncated (the gzip stream ends early)".into()
                }
                _ => format!("its gzip data is corrupt ({e})"),
            };
            Error::InvalidScene {
                file: path.display().to_string(),
                element: "gzip compression".into(),
                problem: format!(
                    "the name ends in .gz but the file cannot be decompressed: {what}"
                ),
                fix: "re-create it from the original file with `gzip -9 -n`, or give the \
                  uncompressed file"
                    .into(),
            }
        })
}

/// An [`Error::InvalidScene`] for this file: the one constructor every importer uses.
fn invalid(file: &str, element: impl Into<String>, problem: impl Into<String>, fix: &str) -> Error {
    Error::InvalidScene {
        file: file.to_owned(),
        element: element.into(),
        problem: problem.into(),
        fix: fix.to_owned(),
    }
}
