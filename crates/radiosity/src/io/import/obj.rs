//! Wavefront OBJ/MTL import.
//!
//! The geometry is assembled by [`tobj`], without triangulation, so that a planar quad stays one
//! polygon (the mesher grids quads; two triangles would mesh worse). tobj is not handed the
//! file as it is, though, because it trusts its input in ways a loader of untrusted files must
//! not, and because some of what it does is wrong for this engine:
//!
//! - its MTL colour parser unwraps, so `Kd 0.5` or `Ke 1` (one number, which MTL allows)
//!   panics; it also parses MTL values in `f32` and keeps unknown keys in a hash map (no order, no line);
//! - `l` statements with three or more points come out as faces;
//! - a corner without a texture coordinate silently gets another corner's, and a face index
//!   far out of range overflows its arithmetic (a panic in debug builds);
//! - `usemtl` or `mtllib` followed by a tab, or indented, is misread, an inline comment after a
//!   vertex is a parse error, and no error says on which line it happened;
//! - a material that is used but not defined loses its name.
//!
//! So the file is first scanned here, line by line: every statement tobj would reject or
//! misread is checked (an error names the line and column), and a normalised copy holding only
//! what tobj must see (`v`, `vt`, `f` with `v/vt` corners, `g`, `usemtl`) is what tobj parses,
//! with [`tobj::load_obj_buf`] rather than `tobj::load_obj` so that the material libraries
//! come from this module. The MTL files are read here too (a few keys matter: `Kd`, `Ke`,
//! `map_Kd`), in `f64` and with warnings that name the file and line. tobj is built with its
//! `use_f64` feature, so positions keep the file's decimal values exactly.
//!
//! What the importer guarantees, per the contract of [`super`]: positions as in the file (no
//! unit conversion), the file's winding (counter-clockwise is the front), raw material values
//! (a `Kd` of 1 or more is kept; the scene builder clamps it), every face with three or more
//! corners kept (degenerate and duplicate ones included; [`super::clean`] drops those for every
//! format). Faces with fewer than three corners, lines, points and free-form geometry have no
//! area and are skipped with a warning. A missing MTL file or texture, a material used but not
//! defined, unsupported maps: warnings. An unreadable OBJ is an [`Error::Io`], a malformed one
//! an [`Error::InvalidScene`] naming the file and line; nothing panics.

use std::cell::Cell;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};

use super::{ImportedMaterial, ImportedPolygon, MeshDesc, Texture};
use crate::error::{Error, Result};
use crate::io::image_file::srgb_to_linear;

/// Reflectance of a material without `Kd`, and of faces without any material: a light grey,
/// as in Blender's default material.
const DEFAULT_REFLECTANCE: f64 = 0.8;

/// Name of the material given to faces that come before any `usemtl`.
const DEFAULT_MATERIAL: &str = "default";

/// tobj's name for faces before any `o`/`g`; replaced by the file stem.
const TOBJ_UNNAMED: &str = "unnamed_object";

/// The fix suggested for a malformed statement.
const FIX_SYNTAX: &str = "correct that line (the file may be truncated or damaged: export it \
                          again); see the OBJ specification for the statement's form";

/// Statements that carry geometry without area, or free-form geometry this importer does not
/// tessellate: skipped with a warning, since the user loses surfaces.
const SKIPPED_GEOMETRY: [&str; 5] = ["l", "p", "curv", "curv2", "surf"];

/// Statements that are valid OBJ but mean nothing to radiosity (smoothing groups, display and
/// free-form attributes, normals): skipped silently.
const IGNORED_STATEMENTS: &str = "vn vp s mg usemap maplib lod bevel c_interp d_interp \
                                  shadow_obj trace_obj ctech stech cstype deg bmat step parm \
                                  trim hole scrv sp end";

/// Texture map options of the MTL specification and how many arguments each takes
/// (`(min, max)`: `-o`, `-s` and `-t` take one to three numbers).
const MAP_OPTIONS: [(&str, usize, usize); 12] = [
    ("-blendu", 1, 1),
    ("-blendv", 1, 1),
    ("-bm", 1, 1),
    ("-boost", 1, 1),
    ("-cc", 1, 1),
    ("-clamp", 1, 1),
    ("-imfchan", 1, 1),
    ("-mm", 2, 2),
    ("-o", 1, 3),
    ("-s", 1, 3),
    ("-t", 1, 3),
    ("-texres", 1, 1),
];

/// MTL texture statements besides the `map_*` family; `map_Kd` is the only map read.
const OTHER_MAPS: [&str; 5] = ["bump", "disp", "decal", "refl", "norm"];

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
/// means grey) and `map_Kd` decoded to linear RGB. A material that faces use but no library
/// defines gets reflectance 0.8, and faces before any `usemtl` get a material named "default"
/// with reflectance 0.8; both with a warning.
///
/// # Errors
/// [`Error::Io`] if the OBJ file cannot be read; [`Error::InvalidScene`] if it is binary, has a
/// malformed statement (with its line and column) or has no faces at all.
pub fn read_obj(path: &Path) -> Result<MeshDesc> {
    let file = path.display().to_string();
    let bytes = super::read_mesh_bytes(path, "reading the OBJ file", read_fix)?;
    let mut warnings = Vec::new();
    let text = decode_text(&bytes, &file, &mut warnings)?;
    let scan = scan_obj(&text, &file, &mut warnings)?;
    if scan.face_has_uvs.is_empty() {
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
            match std::fs::read(&candidate) {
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

    let models = run_tobj(&scan.normalized, &library, &file)?;
    let stem = super::without_gz(path)
        .file_stem()
        .map_or_else(|| "obj".to_owned(), |s| s.to_string_lossy().into_owned());
    let mut assembler = Assembler {
        file: file.clone(),
        stem,
        literal_unnamed: scan.group_names.contains(TOBJ_UNNAMED),
        materials: library.materials,
        polygons: Vec::new(),
        default_material: None,
        no_material: BTreeMap::new(),
        group_names: HashMap::new(),
        first_material: HashMap::new(),
    };
    assembler.assemble(&models, &scan.face_has_uvs)?;
    for (group, count) in &assembler.no_material {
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
             any usemtl); {they} {get} reflectance {DEFAULT_REFLECTANCE}, as material \"{}\".",
            assembler
                .default_material
                .and_then(|i| assembler.materials.get(i))
                .map_or(DEFAULT_MATERIAL, |m| m.name.as_str())
        ));
    }
    Ok(MeshDesc {
        source: file,
        materials: assembler.materials,
        textures: library.textures,
        polygons: assembler.polygons,
        warnings,
    })
}

/// An [`Error::InvalidScene`] for this file.
fn invalid(file: &str, element: impl Into<String>, problem: impl Into<String>, fix: &str) -> Error {
    Error::InvalidScene {
        file: file.to_owned(),
        element: element.into(),
        problem: problem.into(),
        fix: fix.to_owned(),
    }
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

/// The file as text. OBJ is ASCII in practice, but old exporters write Latin-1 comments and
/// names: bytes that are not UTF-8 are replaced (with a warning) rather than failing the whole
/// file, as tobj would. A NUL byte means a binary file (a `.glb` or an image renamed `.obj`).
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
    let text = String::from_utf8_lossy(bytes);
    if matches!(text, std::borrow::Cow::Owned(_)) {
        warnings.push(format!(
            "{file}: the file is not valid UTF-8; the bytes that are not were replaced by \
             U+FFFD, which may change names in it."
        ));
    }
    Ok(text)
}

// ---------------------------------------------------------------------------------------------
// OBJ scan
// ---------------------------------------------------------------------------------------------

/// What the scan of an OBJ file found.
#[derive(Default)]
struct ObjScan {
    /// The statements tobj must see, normalised (see the module documentation).
    normalized: String,
    /// One entry per face handed to tobj, in file order: whether every corner has a texture
    /// coordinate. tobj makes up the missing ones, so faces without are given no UVs.
    face_has_uvs: Vec<bool>,
    /// `mtllib` arguments in file order, without repeats.
    libraries: Vec<String>,
    /// Materials named by `usemtl`, in order of first use, with the number of faces each has.
    used_materials: Vec<(String, usize)>,
    /// Every `o`/`g` name, to tell tobj's default name from a literal one.
    group_names: HashSet<String>,
}

/// Counters of skipped statements, for warnings once the scan is done.
#[derive(Default)]
struct Skipped {
    short_faces: usize,
    geometry: BTreeMap<&'static str, usize>,
    unknown: BTreeMap<String, usize>,
    bare_usemtl: usize,
}

/// A line split into whitespace-separated tokens that remember their column.
struct Line<'a> {
    text: &'a str,
    number: usize,
}

impl<'a> Line<'a> {
    /// Tokens with their byte offset in the line.
    fn tokens(&self) -> impl Iterator<Item = (usize, &'a str)> + 'a {
        let start = self.text.as_ptr() as usize;
        self.text
            .split_whitespace()
            .map(move |token| (token.as_ptr() as usize - start, token))
    }

    /// "line N, column C" for the token at byte `offset`.
    fn at(&self, offset: usize) -> String {
        let column = self.text.get(..offset).map_or(1, |s| s.chars().count() + 1);
        format!("line {}, column {column}", self.number)
    }

    /// Everything after the keyword, trimmed (names may hold spaces and `#`).
    fn rest(&self, keyword: &str) -> &'a str {
        let text = self.text.trim_start();
        text.get(keyword.len()..).unwrap_or("").trim()
    }
}

/// Scans the OBJ text: checks every statement, counts, and writes the normalised copy.
fn scan_obj(text: &str, file: &str, warnings: &mut Vec<String>) -> Result<ObjScan> {
    let mut scan = ObjScan {
        normalized: String::with_capacity(text.len()),
        ..ObjScan::default()
    };
    let mut skipped = Skipped::default();
    let mut vertices = 0usize;
    let mut texcoords = 0usize;
    let mut material_index: HashMap<String, usize> = HashMap::new();
    let mut current_material: Option<usize> = None;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);

    for (index, raw) in text.lines().enumerate() {
        let whole = Line {
            text: raw,
            number: index + 1,
        };
        let Some((_, keyword)) = whole.tokens().next() else {
            continue;
        };
        if keyword.starts_with('#') {
            continue;
        }
        // Numeric statements may end in a comment; names (usemtl, g) may hold a '#'.
        let data = Line {
            text: raw.split('#').next().unwrap_or(""),
            number: index + 1,
        };
        match keyword {
            "v" => scan_vertex(&data, file, &mut scan.normalized)?,
            "vt" => scan_texcoord(&data, file, &mut scan.normalized)?,
            "f" => {
                if let Some(has_uvs) =
                    scan_face(&data, file, vertices, texcoords, &mut scan.normalized)?
                {
                    scan.face_has_uvs.push(has_uvs);
                    if let Some(used) =
                        current_material.and_then(|i| scan.used_materials.get_mut(i))
                    {
                        used.1 += 1;
                    }
                } else {
                    skipped.short_faces += 1;
                }
            }
            "o" | "g" => {
                let name = whole.rest(keyword);
                scan.group_names.insert(name.to_owned());
                scan.normalized.push_str("g ");
                scan.normalized.push_str(name);
                scan.normalized.push('\n');
            }
            "usemtl" => {
                let name = whole.rest(keyword);
                if name.is_empty() {
                    skipped.bare_usemtl += 1;
                    continue;
                }
                let next = scan.used_materials.len();
                let index = *material_index.entry(name.to_owned()).or_insert(next);
                if index == next {
                    scan.used_materials.push((name.to_owned(), 0));
                }
                current_material = Some(index);
                scan.normalized.push_str("usemtl ");
                scan.normalized.push_str(name);
                scan.normalized.push('\n');
            }
            "mtllib" => {
                let name = whole.rest(keyword);
                if !name.is_empty() && !scan.libraries.iter().any(|l| l == name) {
                    scan.libraries.push(name.to_owned());
                }
            }
            other => {
                if let Some(kind) = SKIPPED_GEOMETRY.iter().find(|k| **k == other) {
                    *skipped.geometry.entry(kind).or_insert(0) += 1;
                } else if !IGNORED_STATEMENTS.split_whitespace().any(|k| k == other) {
                    *skipped.unknown.entry(other.to_owned()).or_insert(0) += 1;
                }
            }
        }
        match keyword {
            "v" => vertices += 1,
            "vt" => texcoords += 1,
            _ => {}
        }
    }
    skipped.warn(file, warnings);
    Ok(scan)
}

impl Skipped {
    fn warn(&self, file: &str, warnings: &mut Vec<String>) {
        if self.short_faces > 0 {
            warnings.push(format!(
                "{file}: {} face(s) with fewer than 3 vertices were skipped: they have no area.",
                self.short_faces
            ));
        }
        if !self.geometry.is_empty() {
            let kinds: Vec<String> = self
                .geometry
                .iter()
                .map(|(kind, count)| format!("{count} `{kind}`"))
                .collect();
            warnings.push(format!(
                "{file}: {} statement(s) were skipped: points, lines and free-form curves and \
                 surfaces have no polygons this importer can light.",
                kinds.join(", ")
            ));
        }
        if self.bare_usemtl > 0 {
            warnings.push(format!(
                "{file}: {} `usemtl` statement(s) name no material and were ignored; the faces \
                 after them keep the material they had.",
                self.bare_usemtl
            ));
        }
        if !self.unknown.is_empty() {
            let shown: Vec<String> = self
                .unknown
                .iter()
                .take(6)
                .map(|(keyword, count)| format!("\"{}\" ({count})", shorten(keyword, 24)))
                .collect();
            let more = self.unknown.len().saturating_sub(shown.len());
            let more = if more > 0 {
                format!(" and {more} other kind(s)")
            } else {
                String::new()
            };
            warnings.push(format!(
                "{file}: lines starting with {}{more} are not OBJ statements this importer knows; \
                 they were ignored.",
                shown.join(", ")
            ));
        }
    }
}

/// At most `limit` characters of `text`, for messages about garbage.
fn shorten(text: &str, limit: usize) -> String {
    if text.chars().count() <= limit {
        text.to_owned()
    } else {
        let mut short: String = text.chars().take(limit).collect();
        short.push('…');
        short
    }
}

/// Parses a number as tobj will (in `f64`), requiring it to be finite.
fn number(line: &Line<'_>, token: Option<(usize, &str)>, file: &str, what: &str) -> Result<f64> {
    let Some((offset, text)) = token else {
        return Err(invalid(
            file,
            line.at(line.text.len()),
            format!("the statement ends where {what} should be"),
            FIX_SYNTAX,
        ));
    };
    match text.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        Ok(_) => Err(invalid(
            file,
            line.at(offset),
            format!("{what} \"{}\" is not a finite number", shorten(text, 32)),
            FIX_SYNTAX,
        )),
        Err(_) => Err(invalid(
            file,
            line.at(offset),
            format!("{what} \"{}\" is not a number", shorten(text, 32)),
            FIX_SYNTAX,
        )),
    }
}

/// `v x y z [w]` or `v x y z r g b`. Vertex colours are dropped: tobj fails on files that give
/// them for some vertices only, and radiosity does not use them.
fn scan_vertex(line: &Line<'_>, file: &str, out: &mut String) -> Result<()> {
    let mut tokens = line.tokens().skip(1);
    let mut coordinates = [""; 3];
    for (slot, axis) in coordinates.iter_mut().zip(["x", "y", "z"]) {
        let token = tokens.next();
        number(
            line,
            token,
            file,
            &format!("the vertex's {axis} coordinate"),
        )?;
        *slot = token.map_or("", |t| t.1);
    }
    let extra: Vec<(usize, &str)> = tokens.collect();
    out.push_str("v ");
    out.push_str(&coordinates.join(" "));
    match extra.as_slice() {
        [] => {}
        [w] => {
            let weight = number(line, Some(*w), file, "the vertex's weight w")?;
            let scaled_finite = coordinates
                .iter()
                .all(|c| c.parse::<f64>().is_ok_and(|c| (c / weight).is_finite()));
            if weight == 0.0 || !scaled_finite {
                return Err(invalid(
                    file,
                    line.at(w.0),
                    format!(
                        "the vertex's weight w = {} makes its position x/w, y/w, z/w infinite",
                        w.1
                    ),
                    FIX_SYNTAX,
                ));
            }
            out.push(' ');
            out.push_str(w.1);
        }
        [red, green, blue] => {
            for (token, channel) in [(red, "red"), (green, "green"), (blue, "blue")] {
                number(
                    line,
                    Some(*token),
                    file,
                    &format!("the vertex colour's {channel}"),
                )?;
            }
        }
        [_, second, ..] => {
            return Err(invalid(
                file,
                line.at(second.0),
                format!(
                    "a vertex has x y z and then {} more numbers; OBJ allows one (the weight w) \
                     or three (a colour)",
                    extra.len()
                ),
                FIX_SYNTAX,
            ));
        }
    }
    out.push('\n');
    Ok(())
}

/// `vt u [v [w]]`: a missing v is 0 (tobj would reject a 1-D coordinate), w is dropped.
fn scan_texcoord(line: &Line<'_>, file: &str, out: &mut String) -> Result<()> {
    let mut tokens = line.tokens().skip(1);
    let u = tokens.next();
    number(line, u, file, "the texture coordinate u")?;
    let v = tokens.next();
    if v.is_some() {
        number(line, v, file, "the texture coordinate v")?;
    }
    out.push_str("vt ");
    out.push_str(u.map_or("0", |t| t.1));
    out.push(' ');
    out.push_str(v.map_or("0", |t| t.1));
    out.push('\n');
    Ok(())
}

/// Checks one face index: a non-zero whole number, counting back from the last element if
/// negative, that refers to one of the `defined` elements before it.
fn check_index(
    line: &Line<'_>,
    offset: usize,
    text: &str,
    defined: usize,
    what: &str,
    file: &str,
) -> Result<()> {
    let problem = match text.parse::<isize>() {
        Err(_) => format!(
            "\"{}\" is not a {what} index (a whole number)",
            shorten(text, 32)
        ),
        Ok(0) => format!("{what} index 0: OBJ indices start at 1 (or count back from -1)"),
        Ok(i) if i.unsigned_abs() <= defined => return Ok(()),
        Ok(i) => {
            let plural = if what == "vertex" {
                "vertices".to_owned()
            } else {
                format!("{what}s")
            };
            format!(
                "{what} index {i} refers to a {what} that does not exist: the file defines \
                 {defined} {plural} before this line"
            )
        }
    };
    Err(invalid(file, line.at(offset), problem, FIX_SYNTAX))
}

/// `f v[/vt][/vn] ...`. Writes the face with `v/vt` corners (normals are not used) and returns
/// whether every corner has a texture coordinate, or `None` for a face with fewer than three
/// corners, which is not written (tobj would drop it anyway).
fn scan_face(
    line: &Line<'_>,
    file: &str,
    vertices: usize,
    texcoords: usize,
    out: &mut String,
) -> Result<Option<bool>> {
    let mut face = String::from("f");
    let mut corners = 0usize;
    let mut all_uvs = true;
    for (offset, token) in line.tokens().skip(1) {
        let mut parts = token.split('/');
        let vertex = parts.next().unwrap_or("");
        let texcoord = parts.next().unwrap_or("");
        let normal = parts.next().unwrap_or("");
        if parts.next().is_some() {
            return Err(invalid(
                file,
                line.at(offset),
                format!(
                    "the face corner \"{}\" has more than three /-separated indices (v/vt/vn)",
                    shorten(token, 32)
                ),
                FIX_SYNTAX,
            ));
        }
        check_index(line, offset, vertex, vertices, "vertex", file)?;
        face.push(' ');
        face.push_str(vertex);
        if texcoord.is_empty() {
            all_uvs = false;
        } else {
            check_index(
                line,
                offset,
                texcoord,
                texcoords,
                "texture coordinate",
                file,
            )?;
            face.push('/');
            face.push_str(texcoord);
        }
        if !normal.is_empty() && normal.parse::<isize>().is_err() {
            return Err(invalid(
                file,
                line.at(offset),
                format!(
                    "the normal index \"{}\" is not a whole number",
                    shorten(normal, 32)
                ),
                FIX_SYNTAX,
            ));
        }
        corners += 1;
    }
    if corners < 3 {
        return Ok(None);
    }
    out.push_str(&face);
    out.push('\n');
    Ok(Some(all_uvs))
}

/// The files an `mtllib` statement names: the whole argument if such a file exists (names may
/// hold spaces), else each whitespace-separated name (the statement may list several).
fn library_paths(base: &Path, argument: &str) -> Vec<PathBuf> {
    let whole = resolve(base, argument);
    if whole.is_file() || !argument.contains(char::is_whitespace) {
        return vec![whole];
    }
    argument
        .split_whitespace()
        .map(|name| resolve(base, name))
        .collect()
}

/// A path as written in a file, relative to `base`. Windows exporters write `\`; where the
/// path as written does not exist, `\` is read as a separator.
fn resolve(base: &Path, written: &str) -> PathBuf {
    let path = base.join(written);
    if !path.exists() && written.contains('\\') {
        let slashed = base.join(written.replace('\\', "/"));
        if slashed.exists() {
            return slashed;
        }
    }
    path
}

// ---------------------------------------------------------------------------------------------
// MTL
// ---------------------------------------------------------------------------------------------

/// The materials and textures of every library an OBJ file names.
#[derive(Default)]
struct Library {
    materials: Vec<ImportedMaterial>,
    by_name: HashMap<String, usize>,
    textures: Vec<Texture>,
    /// Decoded textures by resolved path, or why the file could not be decoded.
    texture_cache: HashMap<PathBuf, std::result::Result<usize, String>>,
    /// Unsupported maps per (library, kind in lower case).
    ignored_maps: BTreeMap<(String, String), IgnoredMap>,
}

/// The uses of one unsupported map kind in one library.
struct IgnoredMap {
    /// The kind as first written (`map_Ke`, `bump`).
    kind: String,
    /// (material, options as written) per statement.
    uses: Vec<(String, String)>,
}

impl Library {
    /// Reads one MTL file. Nothing in it is fatal: unreadable values are warnings, and the
    /// material keeps its default for them.
    fn read_mtl(&mut self, bytes: &[u8], path: &Path, warnings: &mut Vec<String>) {
        let mtl = path.display().to_string();
        let base = path.parent().unwrap_or_else(|| Path::new("."));
        let text = String::from_utf8_lossy(bytes);
        let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
        // The material being defined, or None while statements are to be ignored (before the
        // first newmtl, or in a repeated definition).
        let mut current: Option<usize> = None;
        for (index, raw) in text.lines().enumerate() {
            let line = Line {
                text: raw,
                number: index + 1,
            };
            let Some((_, keyword)) = line.tokens().next() else {
                continue;
            };
            if keyword.starts_with('#') {
                continue;
            }
            let place = format!("{mtl}:{}", line.number);
            let lower = keyword.to_ascii_lowercase();
            if lower == "newmtl" {
                current = self.new_material(line.rest(keyword), &place, warnings);
                continue;
            }
            let Some(material) = current.and_then(|i| self.materials.get_mut(i)) else {
                continue;
            };
            let name = material.name.clone();
            match lower.as_str() {
                "kd" | "ke" => {
                    let value = line.rest(keyword).split('#').next().unwrap_or("");
                    match parse_colour(value) {
                        Ok(colour) if lower == "kd" => material.reflectance = colour,
                        Ok(colour) => material.emitted_radiance = colour,
                        Err(problem) => warnings.push(format!(
                            "{place}: material \"{name}\": {keyword} \"{}\" cannot be read \
                             ({problem}); the material keeps its {} {:?}.",
                            shorten(value, 40),
                            if lower == "kd" {
                                "reflectance"
                            } else {
                                "emitted radiance"
                            },
                            if lower == "kd" {
                                material.reflectance
                            } else {
                                material.emitted_radiance
                            },
                        )),
                    }
                }
                "map_kd" => {
                    let (options, written) = split_map(line.rest(keyword));
                    if !options.is_empty() {
                        warnings.push(format!(
                            "{place}: material \"{name}\": the map_Kd options {options} are not \
                             supported and were ignored; the texture is applied as it is."
                        ));
                    }
                    if written.is_empty() {
                        warnings.push(format!(
                            "{place}: material \"{name}\": map_Kd names no file; the material \
                             has no texture."
                        ));
                        continue;
                    }
                    let texture = self.texture(base, written).map_err(|problem| {
                        format!(
                            "{place}: material \"{name}\": its map_Kd texture {} cannot be \
                             used ({problem}); the material is used without a texture, with \
                             its Kd alone.",
                            resolve(base, written).display()
                        )
                    });
                    let slot = current.and_then(|i| self.materials.get_mut(i));
                    match (texture, slot) {
                        (Ok(texture), Some(material)) => {
                            material.reflectance_texture = Some(texture);
                        }
                        (Err(warning), _) => warnings.push(warning),
                        (Ok(_), None) => {}
                    }
                }
                _ if lower.starts_with("map_") || OTHER_MAPS.contains(&lower.as_str()) => {
                    let (options, _) = split_map(line.rest(keyword));
                    let entry = self
                        .ignored_maps
                        .entry((mtl.clone(), lower.clone()))
                        .or_insert_with(|| IgnoredMap {
                            kind: keyword.to_owned(),
                            uses: Vec::new(),
                        });
                    entry.uses.push((name, options));
                }
                _ => {}
            }
        }
    }

    /// Starts a material, or returns `None` (with a warning) if the name is empty or taken.
    fn new_material(
        &mut self,
        name: &str,
        place: &str,
        warnings: &mut Vec<String>,
    ) -> Option<usize> {
        if name.is_empty() {
            warnings.push(format!(
                "{place}: newmtl names no material; the statements up to the next newmtl are \
                 ignored."
            ));
            return None;
        }
        if self.by_name.contains_key(name) {
            warnings.push(format!(
                "{place}: material \"{name}\" is defined again; the first definition is used \
                 and this one is ignored."
            ));
            return None;
        }
        let index = self.materials.len();
        self.by_name.insert(name.to_owned(), index);
        self.materials.push(ImportedMaterial {
            name: name.to_owned(),
            reflectance: [DEFAULT_REFLECTANCE; 3],
            emitted_radiance: [0.0; 3],
            reflectance_texture: None,
            two_sided: false,
        });
        Some(index)
    }

    /// The index of the decoded texture at `written` (relative to `base`), decoding it once.
    fn texture(&mut self, base: &Path, written: &str) -> std::result::Result<usize, String> {
        let path = resolve(base, written);
        if let Some(cached) = self.texture_cache.get(&path) {
            return cached.clone();
        }
        let decoded = decode_texture(&path).map(|texture| {
            self.textures.push(texture);
            self.textures.len() - 1
        });
        self.texture_cache.insert(path, decoded.clone());
        decoded
    }

    /// One warning per library and unsupported map kind, naming the materials.
    fn finish_warnings(&self, warnings: &mut Vec<String>) {
        for ((mtl, lower), IgnoredMap { kind, uses }) in &self.ignored_maps {
            let mut names: Vec<String> = Vec::new();
            for (name, _) in uses {
                let quoted = format!("\"{name}\"");
                if !names.contains(&quoted) {
                    names.push(quoted);
                }
            }
            let options: Vec<&str> = uses
                .iter()
                .map(|(_, options)| options.as_str())
                .filter(|o| !o.is_empty())
                .collect();
            let options = if options.is_empty() {
                String::new()
            } else {
                format!(", and with them their options {}", options.join("; "))
            };
            let consequence = if lower == "map_ke" {
                " Those materials emit their uniform Ke instead of a textured emission."
            } else {
                " The engine is diffuse only: only Kd, map_Kd and Ke are used."
            };
            warnings.push(format!(
                "{mtl}: {kind} maps are not supported and were ignored in {} {}{options}.\
                 {consequence}",
                if names.len() == 1 {
                    "material"
                } else {
                    "materials"
                },
                names.join(", "),
            ));
        }
    }
}

/// An MTL colour: one number (grey) or three (r g b). `spectral` and `xyz` colours are not
/// supported.
fn parse_colour(value: &str) -> std::result::Result<[f64; 3], String> {
    let tokens: Vec<&str> = value.split_whitespace().collect();
    if let Some(first) = tokens.first()
        && (first.eq_ignore_ascii_case("spectral") || first.eq_ignore_ascii_case("xyz"))
    {
        return Err(format!("{first} colours are not supported; give r g b"));
    }
    let mut numbers = Vec::with_capacity(3);
    for token in &tokens {
        match token.parse::<f64>() {
            Ok(x) if x.is_finite() => numbers.push(x),
            _ => return Err(format!("\"{}\" is not a finite number", shorten(token, 24))),
        }
    }
    match numbers.as_slice() {
        [grey] => Ok([*grey; 3]),
        [r, g, b] => Ok([*r, *g, *b]),
        _ => Err(format!(
            "expected one number or three (r g b), found {}",
            numbers.len()
        )),
    }
}

/// Splits a map statement's argument into its options (as written, for messages) and the file
/// name (the rest: names may hold spaces).
fn split_map(argument: &str) -> (String, &str) {
    let mut rest = argument.trim_start();
    let mut options: Vec<&str> = Vec::new();
    while rest.starts_with('-') {
        let (flag, after) = pop_token(rest);
        let (min, max) = MAP_OPTIONS
            .iter()
            .find(|(name, _, _)| *name == flag)
            .map_or((0, 3), |&(_, min, max)| (min, max));
        let mut taken = vec![flag];
        let mut after = after;
        for k in 0..max {
            let (value, next) = pop_token(after);
            // The first `min` arguments are taken whatever they are (-clamp on, -imfchan r);
            // the optional ones only while they are numbers.
            if value.is_empty() || (k >= min && value.parse::<f64>().is_err()) {
                break;
            }
            taken.push(value);
            after = next;
        }
        options.extend_from_slice(&taken);
        rest = after.trim_start();
    }
    (options.join(" "), rest.trim_end())
}

/// The first whitespace-separated token and what follows it.
fn pop_token(text: &str) -> (&str, &str) {
    let text = text.trim_start();
    match text.find(char::is_whitespace) {
        Some(end) => (&text[..end], &text[end..]),
        None => (text, ""),
    }
}

/// Decodes a texture file to linear RGB (sRGB decoded), row-major from the top-left.
fn decode_texture(path: &Path) -> std::result::Result<Texture, String> {
    let reader = image::ImageReader::open(path)
        .map_err(|e| format!("cannot be read: {e}"))?
        .with_guessed_format()
        .map_err(|e| format!("cannot be read: {e}"))?;
    let image = reader
        .decode()
        .map_err(|e| format!("cannot be decoded: {e}; only PNG and JPEG textures are read"))?;
    let rgb = image.to_rgb32f();
    let (width, height) = rgb.dimensions();
    let pixels = rgb
        .pixels()
        .map(|p| p.0.map(|c| srgb_to_linear(c.clamp(0.0, 1.0))))
        .collect();
    Ok(Texture {
        source: path.display().to_string(),
        width: width as usize,
        height: height as usize,
        pixels,
    })
}

/// Gives every material that faces use but no library defines a grey stand-in of its own
/// name (so the user can still tell the faces apart and fix the library), with one warning.
fn add_undefined_materials(
    library: &mut Library,
    scan: &ObjScan,
    file: &str,
    read_libraries: &[String],
    warnings: &mut Vec<String>,
) {
    let mut missing = Vec::new();
    for (name, faces) in &scan.used_materials {
        if library.by_name.contains_key(name) {
            continue;
        }
        library
            .by_name
            .insert(name.clone(), library.materials.len());
        library.materials.push(ImportedMaterial {
            name: name.clone(),
            reflectance: [DEFAULT_REFLECTANCE; 3],
            emitted_radiance: [0.0; 3],
            reflectance_texture: None,
            two_sided: false,
        });
        let faces = if *faces == 1 {
            "1 face".to_owned()
        } else {
            format!("{faces} faces")
        };
        missing.push(format!("\"{name}\" ({faces})"));
    }
    if missing.is_empty() {
        return;
    }
    let libraries = if read_libraries.is_empty() {
        if scan.libraries.is_empty() {
            "any material library (the file has no mtllib statement)".to_owned()
        } else {
            "any material library (none could be read)".to_owned()
        }
    } else {
        read_libraries.join(", ")
    };
    let (noun, verb, pronoun) = if missing.len() == 1 {
        ("material", "is", "it gets")
    } else {
        ("materials", "are", "they get")
    };
    warnings.push(format!(
        "{file}: {noun} {} {verb} used but not defined in {libraries}; {pronoun} reflectance \
         {DEFAULT_REFLECTANCE} and no emission.",
        missing.join(", ")
    ));
}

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
fn run_tobj(normalized: &str, library: &Library, file: &str) -> Result<Vec<tobj::Model>> {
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
struct Assembler {
    file: String,
    /// The file stem, for faces before any `o`/`g`.
    stem: String,
    /// Whether the file itself names a group like tobj's default name.
    literal_unnamed: bool,
    materials: Vec<ImportedMaterial>,
    polygons: Vec<ImportedPolygon>,
    default_material: Option<usize>,
    /// Faces without a material, by group.
    no_material: BTreeMap<String, usize>,
    /// The group name given to each (tobj name, material) pair.
    group_names: HashMap<(String, usize), String>,
    /// The first material seen with each tobj name: that pair keeps the plain name.
    first_material: HashMap<String, usize>,
}

impl Assembler {
    fn assemble(&mut self, models: &[tobj::Model], face_has_uvs: &[bool]) -> Result<()> {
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
