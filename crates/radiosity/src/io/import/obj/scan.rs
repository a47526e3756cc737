//! The validating scan of the OBJ text, which writes the normalised copy tobj parses.

use std::collections::{BTreeMap, HashMap, HashSet};

use super::invalid;
use crate::error::Result;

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

/// What the scan of an OBJ file found.
#[derive(Default)]
pub(super) struct ObjScan {
    /// The statements tobj must see, normalised (see the module documentation).
    pub(super) normalized: String,
    /// One entry per face handed to tobj, in file order: whether every corner has a texture
    /// coordinate. tobj makes up the missing ones, so faces without are given no UVs.
    pub(super) face_has_uvs: Vec<bool>,
    /// `mtllib` arguments in file order, without repeats.
    pub(super) libraries: Vec<String>,
    /// Materials named by `usemtl`, in order of first use, with the number of faces each has.
    pub(super) used_materials: Vec<(String, usize)>,
    /// Every `o`/`g` name, to tell tobj's default name from a literal one.
    pub(super) group_names: HashSet<String>,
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
pub(super) struct Line<'a> {
    pub(super) text: &'a str,
    pub(super) number: usize,
}

impl<'a> Line<'a> {
    /// Tokens with their byte offset in the line.
    pub(super) fn tokens(&self) -> impl Iterator<Item = (usize, &'a str)> + 'a {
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
    pub(super) fn rest(&self, keyword: &str) -> &'a str {
        let text = self.text.trim_start();
        text.get(keyword.len()..).unwrap_or("").trim()
    }
}

/// Scans the OBJ text: checks every statement, counts, and writes the normalised copy.
pub(super) fn scan_obj(text: &str, file: &str, warnings: &mut Vec<String>) -> Result<ObjScan> {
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
pub(super) fn shorten(text: &str, limit: usize) -> String {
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
