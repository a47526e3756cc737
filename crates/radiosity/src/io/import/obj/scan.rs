//! The validating scan of the OBJ text: one pass over its lines that checks every statement
//! (an error names the line and column) and keeps the geometry, with every index resolved.

use std::collections::{BTreeMap, HashMap};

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

/// What the scan of an OBJ file found: its geometry, resolved, and what the materials need.
#[derive(Default)]
pub(super) struct ObjScan {
    /// Every `v`, in file order: x/w, y/w, z/w of the file's decimals parsed as `f64`.
    pub(super) positions: Vec<[f64; 3]>,
    /// Every `vt`, in file order: u and v (0 where the file gives only u).
    pub(super) texcoords: Vec<[f64; 2]>,
    /// The corners of every face, face after face; [`Face::corners`] is a range of this.
    pub(super) corners: Vec<Corner>,
    /// Every face with three or more corners, in file order.
    pub(super) faces: Vec<Face>,
    /// The names of `o`/`g` statements, once each, in order of first use.
    pub(super) groups: Vec<String>,
    /// `mtllib` arguments in file order, without repeats.
    pub(super) libraries: Vec<String>,
    /// Materials named by `usemtl`, in order of first use, with the number of faces each has.
    pub(super) used_materials: Vec<(String, usize)>,
}

/// One face corner, its indices resolved (relative ones included) and checked: 0-based
/// indices into [`ObjScan::positions`] and [`ObjScan::texcoords`].
#[derive(Clone, Copy)]
pub(super) struct Corner {
    pub(super) position: usize,
    /// `None` where the corner gives no texture coordinate (`f 1 2 3`, `f 1//1`).
    pub(super) texcoord: Option<usize>,
}

/// One `f` statement with three or more corners.
pub(super) struct Face {
    /// Its corners, in the file's order, as a range of [`ObjScan::corners`].
    pub(super) corners: std::ops::Range<usize>,
    /// The `o`/`g` it comes after, as an index into [`ObjScan::groups`]; `None` before any,
    /// or after one without a name.
    pub(super) group: Option<usize>,
    /// The `usemtl` it comes after, as an index into [`ObjScan::used_materials`]; `None`
    /// before any.
    pub(super) material: Option<usize>,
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

/// Scans the OBJ text: checks every statement, counts what is skipped, and keeps the geometry.
pub(super) fn scan_obj(text: &str, file: &str, warnings: &mut Vec<String>) -> Result<ObjScan> {
    let mut scan = ObjScan::default();
    let mut skipped = Skipped::default();
    let mut material_index: HashMap<String, usize> = HashMap::new();
    let mut group_index: HashMap<String, usize> = HashMap::new();
    let mut current_material: Option<usize> = None;
    let mut current_group: Option<usize> = None;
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
            "v" => scan.positions.push(scan_vertex(&data, file)?),
            "vt" => scan.texcoords.push(scan_texcoord(&data, file)?),
            "f" => {
                let start = scan.corners.len();
                let defined = (scan.positions.len(), scan.texcoords.len());
                if scan_face(&data, file, defined, &mut scan.corners)? {
                    scan.faces.push(Face {
                        corners: start..scan.corners.len(),
                        group: current_group,
                        material: current_material,
                    });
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
                // `o` and `g` are one thing here: a name for the faces that follow. One
                // without a name puts them back with the faces before any (the file stem).
                let name = whole.rest(keyword);
                current_group = if name.is_empty() {
                    None
                } else {
                    let next = scan.groups.len();
                    let index = *group_index.entry(name.to_owned()).or_insert(next);
                    if index == next {
                        scan.groups.push(name.to_owned());
                    }
                    Some(index)
                };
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

/// Parses a number in `f64` (Rust's parser rounds the decimal correctly, so a position is
/// exactly the file's number), requiring it to be finite. `what` names it in the error; it is
/// a closure so that the message is only built for a file that needs one.
fn number(
    line: &Line<'_>,
    token: Option<(usize, &str)>,
    file: &str,
    what: impl Fn() -> String,
) -> Result<f64> {
    let Some((offset, text)) = token else {
        return Err(invalid(
            file,
            line.at(line.text.len()),
            format!("the statement ends where {} should be", what()),
            FIX_SYNTAX,
        ));
    };
    match text.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        Ok(_) => Err(invalid(
            file,
            line.at(offset),
            format!(
                "{} \"{}\" is not a finite number",
                what(),
                shorten(text, 32)
            ),
            FIX_SYNTAX,
        )),
        Err(_) => Err(invalid(
            file,
            line.at(offset),
            format!("{} \"{}\" is not a number", what(), shorten(text, 32)),
            FIX_SYNTAX,
        )),
    }
}

/// `v x y z [w]` or `v x y z r g b`: the position, x/w, y/w, z/w where a weight is given.
/// Vertex colours are checked and dropped: radiosity does not use them.
fn scan_vertex(line: &Line<'_>, file: &str) -> Result<[f64; 3]> {
    let mut tokens = line.tokens().skip(1);
    let mut position = [0.0; 3];
    for (slot, axis) in position.iter_mut().zip(["x", "y", "z"]) {
        *slot = number(line, tokens.next(), file, || {
            format!("the vertex's {axis} coordinate")
        })?;
    }
    // Up to four more tokens tell the forms apart without collecting them.
    let first = tokens.next();
    let second = tokens.next();
    let third = tokens.next();
    let fourth = tokens.next();
    match (first, second, third, fourth) {
        (None, ..) => Ok(position),
        (Some(w), None, ..) => {
            let weight = number(line, Some(w), file, || "the vertex's weight w".to_owned())?;
            if weight == 0.0 || !position.iter().all(|c| (c / weight).is_finite()) {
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
            Ok(position.map(|c| c / weight))
        }
        (Some(red), Some(green), Some(blue), None) => {
            for (token, channel) in [(red, "red"), (green, "green"), (blue, "blue")] {
                number(line, Some(token), file, || {
                    format!("the vertex colour's {channel}")
                })?;
            }
            Ok(position)
        }
        (Some(_), Some(second), third, fourth) => {
            let extra =
                2 + usize::from(third.is_some()) + usize::from(fourth.is_some()) + tokens.count();
            Err(invalid(
                file,
                line.at(second.0),
                format!(
                    "a vertex has x y z and then {extra} more numbers; OBJ allows one (the \
                     weight w) or three (a colour)"
                ),
                FIX_SYNTAX,
            ))
        }
    }
}

/// `vt u [v [w]]`: a missing v is 0, w is dropped (textures here are 2-D).
fn scan_texcoord(line: &Line<'_>, file: &str) -> Result<[f64; 2]> {
    let mut tokens = line.tokens().skip(1);
    let u = number(line, tokens.next(), file, || {
        "the texture coordinate u".to_owned()
    })?;
    let v = match tokens.next() {
        Some(token) => number(line, Some(token), file, || {
            "the texture coordinate v".to_owned()
        })?,
        None => 0.0,
    };
    Ok([u, v])
}

/// Checks one face index and returns it 0-based: a non-zero whole number, counting back from
/// the last element if negative, that refers to one of the `defined` elements before it.
fn check_index(
    line: &Line<'_>,
    offset: usize,
    text: &str,
    defined: usize,
    what: &str,
    file: &str,
) -> Result<usize> {
    let problem = match text.parse::<isize>() {
        Err(_) => format!(
            "\"{}\" is not a {what} index (a whole number)",
            shorten(text, 32)
        ),
        Ok(0) => format!("{what} index 0: OBJ indices start at 1 (or count back from -1)"),
        // 1 <= |i| <= defined here, so neither subtraction can wrap.
        Ok(i) if i.unsigned_abs() <= defined => {
            return Ok(if i > 0 {
                i.unsigned_abs() - 1
            } else {
                defined - i.unsigned_abs()
            });
        }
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

/// `f v[/vt][/vn] ...`: appends the face's corners to `corners` (normals are checked, not
/// kept) and returns whether it has three or more. One with fewer has no area: its corners
/// are taken back off and the caller counts it as skipped. `defined` is the number of
/// (positions, texture coordinates) before this line, which relative indices count back from.
fn scan_face(
    line: &Line<'_>,
    file: &str,
    defined: (usize, usize),
    corners: &mut Vec<Corner>,
) -> Result<bool> {
    let start = corners.len();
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
        let position = check_index(line, offset, vertex, defined.0, "vertex", file)?;
        let texcoord = if texcoord.is_empty() {
            None
        } else {
            Some(check_index(
                line,
                offset,
                texcoord,
                defined.1,
                "texture coordinate",
                file,
            )?)
        };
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
        corners.push(Corner { position, texcoord });
    }
    if corners.len() - start < 3 {
        corners.truncate(start);
        return Ok(false);
    }
    Ok(true)
}
