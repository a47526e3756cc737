//! The glTF container: the GLB header, the JSON, and its schema validation.

use ::gltf::{Document, Gltf};

use super::{FIX_BROKEN, invalid};
use crate::error::{Error, Result};

/// The UTF-8 encoding of U+FEFF, the byte-order mark.
const UTF8_BOM: &[u8] = b"\xEF\xBB\xBF";

/// Parses and validates the document. The GLB header is checked here first, because the
/// `gltf` crate subtracts 12 from the header's length without checking it.
pub(super) fn parse(bytes: &[u8], file: &str) -> Result<Gltf> {
    if bytes.is_empty() {
        return Err(invalid(
            file,
            "glTF file",
            "the file is empty",
            "export the model again as .gltf or .glb",
        ));
    }
    // A .gltf saved by an editor that writes a UTF-8 byte-order mark: JSON forbids it, but it
    // carries no meaning, so it is skipped (as the OBJ and scene readers do).
    let mut slice = bytes.strip_prefix(UTF8_BOM).unwrap_or(bytes);
    if bytes.starts_with(b"glTF") {
        let word = |at: usize| {
            bytes
                .get(at..at + 4)
                .and_then(|b| b.try_into().ok())
                .map(u32::from_le_bytes)
        };
        let truncated = |problem: String| {
            invalid(
                file,
                "GLB header",
                problem,
                "the file is truncated (an interrupted download or copy?); get or export it again",
            )
        };
        let (Some(version), Some(length)) = (word(4), word(8)) else {
            return Err(truncated(format!(
                "the file ends after {} bytes, inside the 12-byte GLB header",
                bytes.len()
            )));
        };
        if version != 2 {
            return Err(invalid(
                file,
                "GLB header",
                format!("the file is binary glTF version {version}; only glTF 2.0 is supported"),
                "convert it to glTF 2.0 (Blender imports and exports both)",
            ));
        }
        let length = length as usize;
        if length < 20 {
            return Err(invalid(
                file,
                "GLB header",
                format!(
                    "the header gives a total length of {length} bytes, too short for the JSON \
                     chunk every GLB needs"
                ),
                FIX_BROKEN,
            ));
        }
        if length > bytes.len() {
            return Err(truncated(format!(
                "the header gives a total length of {length} bytes but the file has only {}",
                bytes.len()
            )));
        }
        slice = &bytes[..length];
    }
    check_utf8(slice, file)?;
    let gltf =
        Gltf::from_slice_without_validation(slice).map_err(|e| parse_error(e, slice, file))?;
    validate(&gltf.document, file)?;
    Ok(gltf)
}

/// Extensions a file may require although the `gltf` crate does not implement them, because
/// ignoring them leaves the geometry and the diffuse colour intact (lights, shading models the
/// engine cannot use anyway, texture transforms: warned about), or because this importer's own
/// accessor reader already handles them (`KHR_mesh_quantization`: integer positions and UVs).
const IGNORABLE_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_unlit",
    "KHR_materials_specular",
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_materials_volume",
    "KHR_materials_clearcoat",
    "KHR_materials_sheen",
    "KHR_materials_iridescence",
    "KHR_materials_anisotropy",
    "KHR_materials_dispersion",
    "KHR_materials_variants",
];

/// Runs the `gltf-json` schema validation, after checking what it would get wrong: required
/// extensions (it rejects every one it does not implement, even those safe to ignore) and the
/// one index it uses before checking it (a primitive's POSITION accessor, which would
/// otherwise panic).
fn validate(document: &Document, file: &str) -> Result<()> {
    use ::gltf_json::validation::{Checked, Validate};
    let unsupported: Vec<&str> = document
        .extensions_required()
        .filter(|e| {
            !::gltf_json::extensions::ENABLED_EXTENSIONS.contains(e)
                && !IGNORABLE_EXTENSIONS.contains(e)
        })
        .collect();
    if !unsupported.is_empty() {
        return Err(invalid(
            file,
            "extensionsRequired",
            format!(
                "the file requires {}, which this importer does not support",
                unsupported.join(", ")
            ),
            "export the model again without that extension (for mesh compression such as \
             KHR_draco_mesh_compression or EXT_meshopt_compression, export it uncompressed)",
        ));
    }
    let root = document.as_json();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position = primitive
                .attributes
                .get(&Checked::Valid(::gltf_json::mesh::Semantic::Positions));
            if let Some(index) = position.filter(|i| i.value() >= root.accessors.len()) {
                return Err(invalid(
                    file,
                    format!("meshes[{m}].primitives[{p}].attributes.POSITION"),
                    format!(
                        "it names accessor {}, but the file has {} accessor(s)",
                        index.value(),
                        root.accessors.len()
                    ),
                    FIX_BROKEN,
                ));
            }
        }
    }
    let mut errors = Vec::new();
    root.validate(root, ::gltf_json::Path::new, &mut |path, error| {
        let path = path();
        // Every required extension was accepted above.
        if !path.0.starts_with("extensionsRequired") {
            errors.push((path, error));
        }
    });
    if errors.is_empty() {
        Ok(())
    } else {
        Err(validation_error(&errors, file))
    }
}

/// Turns a `gltf` parse error into a message that says what to do.
/// The JSON (a `.gltf`, or a GLB's first chunk) must be UTF-8: a byte that is not is named by
/// its place, instead of serde's "invalid unicode code point" with a fix for truncation.
fn check_utf8(slice: &[u8], file: &str) -> Result<()> {
    let (json, start) = if slice.starts_with(b"glTF") {
        let length = slice
            .get(12..16)
            .and_then(|b| b.try_into().ok())
            .map(u32::from_le_bytes);
        match length.and_then(|n| slice.get(20..20usize.saturating_add(n as usize))) {
            Some(json) => (json, 20),
            // A broken chunk header: the gltf crate's own message says so.
            None => return Ok(()),
        }
    } else {
        (slice, 0)
    };
    let Some(fault) = crate::io::utf8::first_invalid(json) else {
        return Ok(());
    };
    let place = if start == 0 {
        fault.place()
    } else {
        format!(
            "{} of the GLB's JSON chunk (file offset {})",
            fault.place(),
            start + fault.offset
        )
    };
    Err(invalid(
        file,
        "glTF JSON",
        format!("the JSON is not valid UTF-8, which glTF requires, at {place}"),
        "export the model again, or save the .gltf as UTF-8 (an editor or exporter set to \
         Latin-1 or Windows-1252 writes an accented letter in a name as one byte like this one)",
    ))
}

fn parse_error(error: ::gltf::Error, slice: &[u8], file: &str) -> Error {
    match error {
        ::gltf::Error::Deserialize(e) => {
            if let Some(version) = json_version(slice)
                && !version.starts_with('2')
            {
                return invalid(
                    file,
                    "asset.version",
                    format!("the file is glTF {version}; only glTF 2.0 is supported"),
                    "convert it to glTF 2.0 (Blender imports and exports both)",
                );
            }
            invalid(
                file,
                "glTF JSON",
                format!("the file is not valid glTF 2.0 JSON: {e}"),
                "check that it is a .gltf or .glb file and not truncated; export it again if it is \
                 damaged",
            )
        }
        ::gltf::Error::Binary(e) => invalid(
            file,
            "GLB container",
            format!("the binary glTF container is broken: {e}"),
            "the file is truncated or damaged; get or export it again",
        ),
        other => invalid(file, "glTF file", other.to_string(), FIX_BROKEN),
    }
}

/// `asset.version` of a JSON document that failed to deserialize as glTF 2.0, to recognise
/// glTF 1.0 files.
fn json_version(slice: &[u8]) -> Option<String> {
    let json: &[u8] = if slice.starts_with(b"glTF") {
        let length = u32::from_le_bytes(slice.get(12..16)?.try_into().ok()?) as usize;
        slice.get(20..20usize.checked_add(length)?)?
    } else {
        slice
    };
    let value: serde_json::Value = serde_json::from_slice(json).ok()?;
    value
        .get("asset")?
        .get("version")?
        .as_str()
        .map(str::to_owned)
}

/// Lists the first schema violations, with their JSON paths.
fn validation_error(
    errors: &[(::gltf_json::Path, ::gltf_json::validation::Error)],
    file: &str,
) -> Error {
    let shown: Vec<String> = errors
        .iter()
        .take(5)
        .map(|(path, error)| format!("{path}: {error}"))
        .collect();
    let more = errors.len().saturating_sub(shown.len());
    let mut problem = format!("the file breaks the glTF 2.0 schema: {}", shown.join("; "));
    if more > 0 {
        problem.push_str(&format!(" (and {more} more)"));
    }
    invalid(file, "glTF JSON", problem, FIX_BROKEN)
}

#[cfg(test)]
mod tests {
    /// A .gltf that starts with a UTF-8 byte-order mark parses as the same file without it.
    #[test]
    fn a_byte_order_mark_before_the_json_is_skipped() {
        let json = br#"{"asset": {"version": "2.0"}}"#;
        let mut marked = super::UTF8_BOM.to_vec();
        marked.extend_from_slice(json);
        let plain = super::parse(json, "plain.gltf").expect("parses");
        let with_mark = super::parse(&marked, "marked.gltf").expect("parses with the mark");
        assert_eq!(
            plain.document.as_json().asset.version,
            with_mark.document.as_json().asset.version
        );
    }
}
