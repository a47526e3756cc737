//! MTL material libraries: finding them, reading them, and their textures.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use super::DEFAULT_REFLECTANCE;
use super::scan::{Line, ObjScan, shorten};
use crate::io::image_file::srgb_to_linear;
use crate::io::import::{ImportedMaterial, Texture};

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

/// MTL texture statements besides the `map_*` family; `map_Kd` and `map_Ke` are the only
/// maps read.
const OTHER_MAPS: [&str; 5] = ["bump", "disp", "decal", "refl", "norm"];

/// The files an `mtllib` statement names: the whole argument if such a file exists (names may
/// hold spaces), else each whitespace-separated name (the statement may list several).
pub(super) fn library_paths(base: &Path, argument: &str) -> Vec<PathBuf> {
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

/// The materials and textures of every library an OBJ file names.
#[derive(Default)]
pub(super) struct Library {
    pub(super) materials: Vec<ImportedMaterial>,
    by_name: HashMap<String, usize>,
    pub(super) textures: Vec<Texture>,
    /// Decoded textures by resolved path, or why the file could not be decoded.
    texture_cache: HashMap<PathBuf, std::result::Result<usize, String>>,
    /// Unsupported maps per (library, kind in lower case).
    ignored_maps: BTreeMap<(String, String), IgnoredMap>,
}

/// The uses of one unsupported map kind in one library.
struct IgnoredMap {
    /// The kind as first written (`map_Ks`, `bump`).
    kind: String,
    /// (material, options as written) per statement.
    uses: Vec<(String, String)>,
}

impl Library {
    /// The index in [`Library::materials`] of the material of this name.
    pub(super) fn index(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// Reads one MTL file. Nothing in it is fatal: unreadable values are warnings, and the
    /// material keeps its default for them.
    pub(super) fn read_mtl(&mut self, bytes: &[u8], path: &Path, warnings: &mut Vec<String>) {
        let mtl = path.display().to_string();
        let base = path.parent().unwrap_or_else(|| Path::new("."));
        if let Some(fault) = crate::io::utf8::first_invalid(bytes) {
            warnings.push(super::not_utf8_warning(&mtl, &fault));
        }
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
                "map_kd" | "map_ke" => {
                    let (kind, factor) = if lower == "map_kd" {
                        ("map_Kd", "Kd")
                    } else {
                        ("map_Ke", "Ke")
                    };
                    let (options, written) = split_map(line.rest(keyword));
                    if !options.is_empty() {
                        warnings.push(format!(
                            "{place}: material \"{name}\": the {kind} options {options} are not \
                             supported and were ignored; the texture is applied as it is."
                        ));
                    }
                    if written.is_empty() {
                        warnings.push(format!(
                            "{place}: material \"{name}\": {kind} names no file; the material \
                             has no texture."
                        ));
                        continue;
                    }
                    let texture = self.texture(base, written).map_err(|problem| {
                        format!(
                            "{place}: material \"{name}\": its {kind} texture {} cannot be \
                             used ({problem}); the material is used without a texture, with \
                             its {factor} alone.",
                            resolve(base, written).display()
                        )
                    });
                    let slot = current.and_then(|i| self.materials.get_mut(i));
                    match (texture, slot) {
                        (Ok(texture), Some(material)) if lower == "map_kd" => {
                            material.reflectance_texture = Some(texture);
                        }
                        (Ok(texture), Some(material)) => {
                            material.emission_texture = Some(texture);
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
            emission_texture: None,
            two_sided: false,
        });
        Some(index)
    }

    /// The index of the decoded texture at `written` (relative to `base`), decoding it once.
    fn texture(&mut self, base: &Path, written: &str) -> std::result::Result<usize, String> {
        let path = resolve(base, written);
        // Keyed by the file itself, not the spelling: `a.png`, `./a.png` and `sub/../a.png`
        // decode once (five spellings of a large texture exhausted memory).
        let key = std::fs::canonicalize(&path).unwrap_or_else(|_| path.clone());
        if let Some(cached) = self.texture_cache.get(&key) {
            return cached.clone();
        }
        let decoded = decode_texture(&path).map(|texture| {
            self.textures.push(texture);
            self.textures.len() - 1
        });
        self.texture_cache.insert(key, decoded.clone());
        decoded
    }

    /// One warning per library and unsupported map kind, naming the materials.
    pub(super) fn finish_warnings(&self, warnings: &mut Vec<String>) {
        for ((mtl, _), IgnoredMap { kind, uses }) in &self.ignored_maps {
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
            let consequence =
                " The engine is diffuse only: only Kd, map_Kd, Ke and map_Ke are used.";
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
    let bytes =
        crate::io::input::read_regular_file(path).map_err(|e| format!("cannot be read: {e}"))?;
    let reader = || {
        image::ImageReader::new(std::io::Cursor::new(&bytes))
            .with_guessed_format()
            .map_err(|e| format!("cannot be read: {e}"))
    };
    // The header's size goes through the memory guard before a pixel is decoded.
    let (width, height) = reader()?
        .into_dimensions()
        .map_err(|e| format!("cannot be decoded: {e}; only PNG and JPEG textures are read"))?;
    crate::io::input::check_texture_fits(width.into(), height.into())?;
    let image = reader()?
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
pub(super) fn add_undefined_materials(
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
            emission_texture: None,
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
