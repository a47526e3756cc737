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

pub mod clean;
pub mod gltf;
pub mod obj;

use crate::error::{Error, Result};
use std::path::Path;

/// A decoded texture: linear RGB (sRGB decoded), row-major from the top-left.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Where it came from, for messages.
    pub source: String,
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<[f32; 3]>,
}

/// A material as a mesh file gives it.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedMaterial {
    pub name: String,
    /// Diffuse reflectance factor per channel, as in the file (OBJ `Kd`, glTF
    /// `baseColorFactor` RGB). Not clamped: it may be 1 or more.
    pub reflectance: [f64; 3],
    /// Emitted radiance per channel as in the file (OBJ `Ke`, glTF `emissiveFactor` ×
    /// `KHR_materials_emissive_strength`), in W/(m²·sr); the scene builder turns it into
    /// exitance E = π·L.
    pub emitted_radiance: [f64; 3],
    /// Index into [`MeshDesc::textures`] of the texture that multiplies `reflectance`
    /// (OBJ `map_Kd`, glTF `baseColorTexture`).
    pub reflectance_texture: Option<usize>,
    /// Both sides of its faces are live (glTF `doubleSided`; OBJ has no such flag).
    pub two_sided: bool,
}

/// One planar face of a mesh file, after the file's transforms, in the file's length unit.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedPolygon {
    /// Counter-clockwise seen from the front (the file's winding).
    pub vertices: Vec<[f64; 3]>,
    /// Texture coordinates per vertex in OBJ's convention: u to the right, v up, (0, 0) the
    /// bottom-left corner of the image. (glTF's v runs downwards; its importer converts.)
    pub uvs: Option<Vec<[f64; 2]>>,
    /// Index into [`MeshDesc::materials`].
    pub material: usize,
    /// The object or group it belongs to (OBJ `o`/`g`, glTF node or mesh name), for names.
    pub group: String,
    /// Both sides are live: set by [`clean`] when the file holds the face twice, back to back
    /// (importers leave it false; a material's `two_sided` applies on top).
    pub two_sided: bool,
}

/// Everything read from one mesh file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshDesc {
    /// The file, for messages.
    pub source: String,
    pub materials: Vec<ImportedMaterial>,
    pub textures: Vec<Texture>,
    pub polygons: Vec<ImportedPolygon>,
    /// Things the user should know that did not stop the import (an unsupported map, a
    /// missing texture file, a material the file uses but does not define).
    pub warnings: Vec<String>,
}

/// Mesh file formats, chosen by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    Obj,
    Gltf,
}

impl MeshFormat {
    /// The format of a path by its extension, if it is a mesh file; a final `.gz` is looked
    /// through (`room.obj.gz` is an OBJ).
    pub fn of(path: &Path) -> Option<MeshFormat> {
        let ext = without_gz(path).extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "obj" => Some(MeshFormat::Obj),
            "gltf" | "glb" => Some(MeshFormat::Gltf),
            _ => None,
        }
    }
}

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

/// Whether a path names a gzipped file (its name ends in `.gz`, any case).
fn is_gzip(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gz"))
}

/// The file name without a final `.gz` (`dir/room.obj.gz` gives `room.obj`), which decides
/// the format and the names taken from the file name.
pub(crate) fn without_gz(path: &Path) -> &Path {
    match path.file_stem() {
        Some(stem) if is_gzip(path) => Path::new(stem),
        _ => path,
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
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        action,
        fix: fix(&source),
        source,
    })?;
    if !is_gzip(path) {
        return Ok(bytes);
    }
    let mut text = Vec::new();
    std::io::Read::read_to_end(
        &mut flate2::read::MultiGzDecoder::new(bytes.as_slice()),
        &mut text,
    )
    .map_err(|e| {
        let what = match e.kind() {
            std::io::ErrorKind::UnexpectedEof => {
                "it is truncated (the gzip stream ends early)".into()
            }
            _ => format!("its gzip data is corrupt ({e})"),
        };
        Error::InvalidScene {
            file: path.display().to_string(),
            element: "gzip compression".into(),
            problem: format!("the name ends in .gz but the file cannot be decompressed: {what}"),
            fix: "re-create it from the original file with `gzip -9 -n`, or give the \
                  uncompressed file"
                .into(),
        }
    })?;
    Ok(text)
}
