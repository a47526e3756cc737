//! Wavefront OBJ/MTL import.
//!
//! The OBJ parser is this module's own: one pass over the lines (`scan.rs`) checks every
//! statement (an error names the line and column) and keeps the geometry, positions in `f64`
//! exactly as the file's decimals parse, every face index resolved (relative ones included)
//! and checked; `assemble.rs` then turns each face into one polygon, without triangulation, so
//! that a planar quad stays one polygon (the mesher grids quads; two triangles would mesh
//! worse). The MTL files are read by `mtl.rs` (a few keys matter: `Kd`, `Ke`, `map_Kd`, `map_Ke`), in
//! `f64` and with warnings that name the file and line.
//!
//! The parser is our own because the OBJ crate it replaced, tobj (4.0), trusts its input in
//! ways a loader of untrusted files must not, and some of what it does is wrong for this
//! engine; it had to be handed a normalised copy of the file, written by a scan that already
//! tokenised and checked every statement, and then parsed the copy again. Its defects:
//!
//! - its MTL colour parser unwraps, so `Kd 0.5` or `Ke 1` (one number, which MTL allows)
//!   panics; it also parses MTL values in `f32` and keeps unknown keys in a hash map (no order, no line);
//! - `l` statements with three or more points come out as faces;
//! - a corner without a texture coordinate silently gets another corner's, and a face index
//!   far out of range overflows its arithmetic (a panic in debug builds);
//! - `usemtl` or `mtllib` followed by a tab, or indented, is misread, an inline comment after a
//!   vertex is a parse error, and no error says on which line it happened;
//! - a material that is used but not defined loses its name;
//! - faces before any `o`/`g` are named `unnamed_object`, like a group the file names so, and
//!   a trailing `o`/`g` with no faces after it is an empty object (which the importer then
//!   reported as "0 faces … have no material").
//!
//! Without the second parse the import is also faster (measured on the conference room,
//! `scenes/third-party/conference-room/conference.obj.gz`, 2.23 s before and 1.84 s after for
//! the import and scene build, median of 5: see BENCHMARKS.md).
//!
//! What the importer guarantees, per the contract of [`super`]: positions as in the file (no
//! unit conversion), the file's winding (counter-clockwise is the front), raw material values
//! (a `Kd` of 1 or more is kept; the scene builder clamps it), every face with three or more
//! corners kept (degenerate and duplicate ones included; [`super::clean`] drops those for every
//! format). Faces with fewer than three corners, lines, points and free-form geometry have no
//! area and are skipped with a warning. A missing MTL file or texture, a material used but not
//! defined, unsupported maps: warnings. An unreadable OBJ is an [`Error::Io`](crate::error::Error::Io), a malformed one
//! an [`Error::InvalidScene`](crate::error::Error::InvalidScene) naming the file and line; nothing panics.

mod assemble;
mod mtl;
mod scan;

use std::path::Path;

use self::assemble::assemble;
use self::mtl::{Library, add_undefined_materials, library_paths};
use self::scan::scan_obj;
use super::MeshDesc;
use super::invalid;
use crate::error::Result;

/// Reflectance of a material without `Kd`, and of faces without any material: a light grey,
/// as in Blender's default material.
const DEFAULT_REFLECTANCE: f64 = 0.8;

/// Name of the material given to faces that come before any `usemtl`.
const DEFAULT_MATERIAL: &str = "default";

/// Reads an `.obj` file and the `.mtl` libraries it names into plain data.
///
/// Every face with three or more corners becomes one [`ImportedPolygon`] (quads and n-gons stay
/// whole), with its corners in the file's order, positions in the file's unit, texture
/// coordinates if every corner has one, and its object or group name (`o`/`g`) as `group`.
/// A group whose faces use several materials is named `group/material` for all but its first
/// material, so that each (group, material) pair has its own name; faces before any `o`/`g`
/// get the file stem.
///
/// Materials: every one the libraries define (the first definition of a name wins), with `Kd`
/// as reflectance (0.8 where absent), `Ke` as emitted radiance (0 where absent; one number
/// means grey), `map_Kd` and `map_Ke` decoded to linear RGB. A material that faces use but no library
/// defines gets reflectance 0.8, and faces before any `usemtl` get a material named "default"
/// with reflectance 0.8; both with a warning.
///
/// # Errors
/// [`Error::Io`](crate::error::Error::Io) if the OBJ file cannot be read; [`Error::InvalidScene`](crate::error::Error::InvalidScene) if it is binary, has a
/// malformed statement (with its line and column) or has no faces at all.
///
/// [`ImportedPolygon`]: super::ImportedPolygon
pub fn read_obj(path: &Path) -> Result<MeshDesc> {
    let file = path.display().to_string();
    let bytes = super::read_mesh_bytes(path, "reading the OBJ file", read_fix)?;
    let mut warnings = Vec::new();
    let text = decode_text(&bytes, &file, &mut warnings)?;
    let scan = scan_obj(&text, &file, &mut warnings)?;
    if scan.faces.is_empty() {
        return Err(invalid(
            &file,
            "faces",
            "the file has no faces (no `f` statement with three or more vertices), so there is \
             nothing to light",
            "check that this is the intended Wavefront OBJ mesh; point clouds and line drawings \
             have no surfaces",
        ));
    }

    let base = path.parent().unwrap_or_else(|| Path::new("."));
    let mut library = Library::default();
    let mut read_libraries = Vec::new();
    for name in &scan.libraries {
        for candidate in library_paths(base, name) {
            match crate::io::input::read_regular_file(&candidate) {
                Ok(bytes) => {
                    read_libraries.push(candidate.display().to_string());
                    library.read_mtl(&bytes, &candidate, &mut warnings);
                }
                Err(e) => warnings.push(format!(
                    "{file}: its material library {} cannot be read ({e}); the materials it \
                     should define get reflectance {DEFAULT_REFLECTANCE}.",
                    candidate.display()
                )),
            }
        }
    }
    library.finish_warnings(&mut warnings);
    add_undefined_materials(&mut library, &scan, &file, &read_libraries, &mut warnings);

    let stem = super::without_gz(path)
        .file_stem()
        .map_or_else(|| "obj".to_owned(), |s| s.to_string_lossy().into_owned());
    let assembly = assemble(
        &scan,
        std::mem::take(&mut library.materials),
        |name| library.index(name),
        &stem,
        &file,
    )?;
    assembly.warn_no_material(&file, &mut warnings);
    Ok(MeshDesc {
        source: file,
        materials: assembly.materials,
        textures: library.textures,
        polygons: assembly.polygons,
        lights: Vec::new(),
        warnings,
    })
}

/// What to do about a file that cannot be read, by the kind of failure.
fn read_fix(error: &std::io::Error) -> &'static str {
    match error.kind() {
        std::io::ErrorKind::NotFound => "check the path: no file exists there",
        std::io::ErrorKind::PermissionDenied => "check the file's permissions",
        std::io::ErrorKind::IsADirectory => "give the .obj file, not its directory",
        _ => "check that the path is right and that the file is readable",
    }
}

/// The warning for an OBJ or MTL file that is not UTF-8: where the first bad byte is, and the
/// fix.
pub(super) fn not_utf8_warning(file: &str, fault: &crate::io::utf8::Utf8Fault) -> String {
    format!(
        "{file}:{}:{}: the file is not valid UTF-8 (byte offset {}, 0x{:02x}, is the first \
         byte that is not); such bytes were replaced by U+FFFD, which may change names in it. \
         Fix: {}",
        fault.line,
        fault.column,
        fault.offset,
        fault.byte,
        crate::io::utf8::FIX_NOT_UTF8
    )
}

/// The file as text. OBJ is ASCII in practice, but old exporters write Latin-1 comments and
/// names: bytes that are not UTF-8 are replaced (with a warning) rather than failing the whole
/// file. A NUL byte means a binary file (a `.glb` or an image renamed `.obj`).
fn decode_text<'a>(
    bytes: &'a [u8],
    file: &str,
    warnings: &mut Vec<String>,
) -> Result<std::borrow::Cow<'a, str>> {
    if bytes.contains(&0) {
        return Err(invalid(
            file,
            "OBJ file",
            "the file holds NUL bytes, so it is a binary file, not a text Wavefront OBJ",
            "give a text .obj file (a binary glTF must end in .glb to be read as one)",
        ));
    }
    if let Some(fault) = crate::io::utf8::first_invalid(bytes) {
        warnings.push(not_utf8_warning(file, &fault));
    }
    Ok(String::from_utf8_lossy(bytes))
}
