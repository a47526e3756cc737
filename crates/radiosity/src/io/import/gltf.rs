//! glTF 2.0 import (`.gltf` with external or embedded data, and binary `.glb`).
//!
//! The [`gltf`] crate parses and validates the JSON (every index in range, enums
//! known, required extensions supported) and gives typed access to the document. The data
//! itself (buffers, images, accessors) is read here rather than through `gltf::import` and the
//! crate's accessor readers, because those trust the file in ways a loader of untrusted input
//! must not (all found by the fuzz tests or by reading `gltf` 1.4.1): a GLB header's length is
//! allocated before it is checked (up to 4 GiB) and underflows on lengths below 12, a URI whose
//! percent-decoding is not UTF-8 panics, a buffer view or accessor that runs past its buffer
//! panics or wraps, an image with a `bufferView` but no `mimeType` panics, the validation
//! itself indexes a primitive's POSITION accessor before checking it, and one missing texture
//! fails the whole import. Here every offset is checked, a broken buffer is an error that names
//! it, and a broken texture is only a warning (the material keeps its colour factor).
//!
//! What is read, and why:
//!
//! - The default scene (else the first scene, else every root node) with node transforms
//!   composed in `f64`, so a mesh used by several nodes is emitted once per node. A transform
//!   with a negative determinant mirrors the mesh, which reverses its winding; the importer
//!   reverses it back so that the front stays the front.
//! - Triangle lists, strips and fans (strips and fans converted with the spec's vertex
//!   order). Points and lines have no area, so they cannot take part in radiosity: they are
//!   skipped with a warning.
//! - Materials: `baseColorFactor` as diffuse reflectance (raw, not clamped: the scene builder
//!   clamps), `baseColorTexture` decoded to linear RGB, and `emissiveFactor` ×
//!   `KHR_materials_emissive_strength` as emitted radiance. The engine is diffuse only, so
//!   metallic and roughness are ignored (with one warning).
//! - Degenerate and duplicate triangles are kept: [`super::clean`] handles them for every
//!   format.

use std::collections::{BTreeMap, HashMap};
use std::fs;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use ::gltf::accessor::{Accessor, DataType, Dimensions};
use ::gltf::mesh::{Mode, Semantic};
use ::gltf::{Document, Gltf};
use glam::{DMat4, DQuat, DVec3};

use super::{ImportedMaterial, ImportedPolygon, MeshDesc, Texture};
use crate::error::{Error, Result};
use crate::io::image_file::srgb_to_linear;

/// The fix suggested for a file whose data contradicts its own JSON.
const FIX_BROKEN: &str = "the file is damaged or was written by a faulty exporter; export it \
                          again, and check it with the Khronos glTF-Validator";

/// Most elements an accessor without a buffer view (all zeros plus sparse values) may claim.
/// Such an accessor has no data backing its count, so a corrupt count would otherwise allocate
/// without bound.
const MAX_ELEMENTS_WITHOUT_VIEW: usize = 1 << 20;

/// Rough heap and inline size of one [`ImportedPolygon`] (three vertices, three UVs, the
/// group name, allocator overhead), for the memory guard on instancing.
const BYTES_PER_POLYGON: u64 = 320;

/// Name of the material given to primitives without one (glTF's default material).
const DEFAULT_MATERIAL: &str = "default";

/// Reads a `.gltf` or `.glb` file into plain data.
///
/// Polygons are triangles in metres (glTF's unit), after the node transforms, counter-clockwise
/// seen from the front. Problems that do not stop the import (ignored metallic values, skipped
/// line primitives, a texture that cannot be decoded) are returned as warnings.
///
/// # Errors
/// [`Error::Io`] if the file itself cannot be read; [`Error::InvalidScene`], naming the file,
/// if it is not usable glTF 2.0 (bad JSON, a truncated GLB, a missing or short buffer file, an
/// unsupported required extension, an accessor that runs past its buffer, an index out of
/// range, a cycle in the node hierarchy); [`Error::OutOfMemory`] if instancing multiplies the
/// triangles beyond the memory available.
pub fn read_gltf(path: &Path) -> Result<MeshDesc> {
    let file = path.display().to_string();
    let bytes = super::read_mesh_bytes(
        path,
        "reading the glTF file",
        |_| "check that the path is right and that the file is readable",
    )?;
    let Gltf { document, blob } = parse(&bytes, &file)?;
    let base = path.parent().unwrap_or_else(|| Path::new("."));
    let buffers = load_buffers(&document, blob, base, &file)?;

    let mut importer = Importer {
        file: file.clone(),
        base,
        document: &document,
        buffers: &buffers,
        desc: MeshDesc {
            source: file,
            ..MeshDesc::default()
        },
        uv_sets: Vec::new(),
        default_material: None,
        image_textures: HashMap::new(),
        meshes: HashMap::new(),
        skipped_modes: BTreeMap::new(),
        skinned_nodes: 0,
        morphed_primitives: 0,
        available_bytes: crate::memory::available_bytes(),
    };
    importer.read_materials();
    importer.walk_scene()?;
    importer.finish_warnings();
    Ok(importer.desc)
}

// ---------------------------------------------------------------------------------------------
// Container and JSON
// ---------------------------------------------------------------------------------------------

/// An [`Error::InvalidScene`] for this file.
fn invalid(file: &str, element: impl Into<String>, problem: impl Into<String>, fix: &str) -> Error {
    Error::InvalidScene {
        file: file.to_owned(),
        element: element.into(),
        problem: problem.into(),
        fix: fix.to_owned(),
    }
}

/// Parses and validates the document. The GLB header is checked here first, because the
/// `gltf` crate subtracts 12 from the header's length without checking it.
fn parse(bytes: &[u8], file: &str) -> Result<Gltf> {
    if bytes.is_empty() {
        return Err(invalid(
            file,
            "glTF file",
            "the file is empty",
            "export the model again as .gltf or .glb",
        ));
    }
    let mut slice = bytes;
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

// ---------------------------------------------------------------------------------------------
// URIs and buffers
// ---------------------------------------------------------------------------------------------

/// Why the data behind a URI could not be read.
enum UriError {
    /// A file that could not be read.
    Io(PathBuf, std::io::Error),
    /// A URI that cannot be resolved (bad base64, an unsupported scheme, ...).
    Bad(String),
}

/// Reads what a URI points to: a `data:` URI, a `file:` URI, or a path relative to the glTF
/// file (percent-encoded, as URIs are).
fn read_uri(uri: &str, base: &Path) -> std::result::Result<Vec<u8>, UriError> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let Some((header, data)) = rest.split_once(',') else {
            return Err(UriError::Bad(
                "the data: URI has no ',' before its data".to_owned(),
            ));
        };
        return if header.ends_with(";base64") {
            decode_base64(data).ok_or_else(|| {
                UriError::Bad("the data: URI holds characters that are not base64".to_owned())
            })
        } else {
            Ok(percent_decode(data))
        };
    }
    let path_text = if let Some(rest) = uri.strip_prefix("file://") {
        rest
    } else if let Some(rest) = uri.strip_prefix("file:") {
        rest
    } else if let Some(scheme) = uri_scheme(uri) {
        return Err(UriError::Bad(format!(
            "the URI uses the scheme '{scheme}:', which this importer does not fetch; download \
             the data and refer to it by a relative path"
        )));
    } else {
        uri
    };
    let decoded = String::from_utf8(percent_decode(path_text)).map_err(|_| {
        UriError::Bad(format!(
            "the URI '{uri}' does not decode to a UTF-8 file name"
        ))
    })?;
    let path = base.join(decoded);
    fs::read(&path).map_err(|e| UriError::Io(path, e))
}

/// The scheme of an absolute URI (`http`, `https`, ...), if it has one. A single letter
/// before the colon is taken as a Windows drive, not a scheme.
fn uri_scheme(uri: &str) -> Option<&str> {
    let (scheme, _) = uri.split_once(':')?;
    let mut chars = scheme.chars();
    let first = chars.next()?;
    let valid = first.is_ascii_alphabetic()
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'));
    (valid && scheme.len() > 1).then_some(scheme)
}

/// Decodes `%XX` escapes; a `%` not followed by two hex digits is kept as it is (the
/// `urlencoding` crate's `decode_binary`).
fn percent_decode(text: &str) -> Vec<u8> {
    urlencoding::decode_binary(text.as_bytes()).into_owned()
}

/// Decodes base64 (standard or URL-safe alphabet, padding optional, whitespace ignored).
/// Returns `None` on any other character.
///
/// The `base64` crate decodes; what it is handed is first brought to its standard alphabet
/// without padding: whitespace dropped, `-` and `_` read as `+` and `/`, nothing read from the
/// first `=` on, and a single character left over at the end (6 bits, no whole byte) dropped.
fn decode_base64(text: &str) -> Option<Vec<u8>> {
    let body = text.split_once('=').map_or(text, |(body, _)| body);
    let needs_mapping = body
        .bytes()
        .any(|b| matches!(b, b'-' | b'_' | b' ' | b'\t' | b'\r' | b'\n'));
    let mut standard: std::borrow::Cow<'_, [u8]> = if needs_mapping {
        body.bytes()
            .filter(|b| !matches!(b, b' ' | b'\t' | b'\r' | b'\n'))
            .map(|b| match b {
                b'-' => b'+',
                b'_' => b'/',
                other => other,
            })
            .collect::<Vec<u8>>()
            .into()
    } else {
        body.as_bytes().into()
    };
    if standard.len() % 4 == 1 {
        let last = standard[standard.len() - 1];
        if !(last.is_ascii_alphanumeric() || last == b'+' || last == b'/') {
            return None;
        }
        let keep = standard.len() - 1;
        standard.to_mut().truncate(keep);
    }
    base64::decode_config(
        &standard,
        base64::STANDARD_NO_PAD.decode_allow_trailing_bits(true),
    )
    .ok()
}

/// Loads every buffer: the GLB's BIN chunk, data URIs, or files next to the glTF file.
fn load_buffers(
    document: &Document,
    mut blob: Option<Vec<u8>>,
    base: &Path,
    file: &str,
) -> Result<Vec<Vec<u8>>> {
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let element = match buffer.name() {
            Some(name) => format!("buffer {} (\"{name}\")", buffer.index()),
            None => format!("buffer {}", buffer.index()),
        };
        let data = match buffer.source() {
            ::gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                invalid(
                    file,
                    element.as_str(),
                    "it has no uri, so it must be the BIN chunk of a .glb, but the file has no \
                     (unused) BIN chunk",
                    FIX_BROKEN,
                )
            })?,
            ::gltf::buffer::Source::Uri(uri) => {
                read_uri(uri, base).map_err(|error| match error {
                    // Not `Error::Io`: its message could name only the buffer file, and the
                    // user needs both that and the glTF file that refers to it.
                    UriError::Io(path, source) => invalid(
                        file,
                        element.as_str(),
                        format!("its file {} cannot be read: {source}", path.display()),
                        "a .gltf file names its buffer files in buffers[].uri, relative to \
                         itself: keep the .bin file next to the .gltf with that name, or export \
                         a single .glb instead",
                    ),
                    UriError::Bad(problem) => invalid(file, element.as_str(), problem, FIX_BROKEN),
                })?
            }
        };
        if data.len() < buffer.length() {
            return Err(invalid(
                file,
                element,
                format!(
                    "it should hold {} bytes but only {} could be read",
                    buffer.length(),
                    data.len()
                ),
                "the buffer file or the .glb is truncated (an interrupted download or copy?); \
                 get or export it again",
            ));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// The bytes of a buffer view, checked against its buffer.
fn view_bytes<'b>(
    view: &::gltf::buffer::View<'_>,
    buffers: &'b [Vec<u8>],
) -> std::result::Result<&'b [u8], String> {
    let buffer = buffers
        .get(view.buffer().index())
        .ok_or_else(|| format!("buffer view {} names a missing buffer", view.index()))?;
    let start = view.offset();
    view.offset()
        .checked_add(view.length())
        .and_then(|end| buffer.get(start..end))
        .ok_or_else(|| {
            format!(
                "buffer view {} (bytes {start}..{start}+{}) runs past the end of buffer {} ({} \
                 bytes)",
                view.index(),
                view.length(),
                view.buffer().index(),
                buffer.len()
            )
        })
}

// ---------------------------------------------------------------------------------------------
// Accessors
// ---------------------------------------------------------------------------------------------

/// Reads one component at the start of `bytes` as `f64`, applying glTF's normalisation rules
/// for normalised integers. `bytes` holds at least the component's size (checked by callers).
fn component(bytes: &[u8], ty: DataType, normalized: bool) -> Option<f64> {
    fn le<const N: usize>(bytes: &[u8]) -> Option<[u8; N]> {
        bytes.get(..N)?.try_into().ok()
    }
    let value = match ty {
        DataType::I8 => {
            let v = f64::from(i8::from_le_bytes(le(bytes)?));
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        DataType::U8 => {
            let v = f64::from(u8::from_le_bytes(le(bytes)?));
            if normalized { v / 255.0 } else { v }
        }
        DataType::I16 => {
            let v = f64::from(i16::from_le_bytes(le(bytes)?));
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U16 => {
            let v = f64::from(u16::from_le_bytes(le(bytes)?));
            if normalized { v / 65535.0 } else { v }
        }
        DataType::U32 => f64::from(u32::from_le_bytes(le(bytes)?)),
        DataType::F32 => f64::from(f32::from_le_bytes(le(bytes)?)),
    };
    Some(value)
}

/// Reads an accessor's elements into a flat `Vec` (`components` values per element),
/// including sparse substitution. Every offset is checked; the error says which accessor
/// broke and how.
fn read_accessor(
    accessor: &Accessor<'_>,
    components: usize,
    buffers: &[Vec<u8>],
) -> std::result::Result<Vec<f64>, String> {
    let index = accessor.index();
    let ty = accessor.data_type();
    let normalized = accessor.normalized();
    let component_size = ty.size();
    let element_size = component_size * components;
    let count = accessor.count();
    let read_element = |bytes: &[u8], at: usize, out: &mut Vec<f64>| -> Option<()> {
        for c in 0..components {
            let offset = at.checked_add(c * component_size)?;
            out.push(component(bytes.get(offset..)?, ty, normalized)?);
        }
        Some(())
    };

    let mut values = match accessor.view() {
        Some(view) => {
            let bytes = view_bytes(&view, buffers)?;
            let stride = view.stride().unwrap_or(element_size);
            if stride < element_size {
                return Err(format!(
                    "accessor {index} has elements of {element_size} bytes but its buffer view \
                     {} has a byte stride of only {stride}",
                    view.index()
                ));
            }
            // Check the whole range before allocating, so a corrupt count cannot allocate
            // more than the file holds.
            let end = match count {
                0 => Some(0),
                _ => (count - 1)
                    .checked_mul(stride)
                    .and_then(|v| v.checked_add(accessor.offset()))
                    .and_then(|v| v.checked_add(element_size)),
            };
            if end.is_none_or(|end| end > bytes.len()) {
                return Err(format!(
                    "accessor {index} ({count} elements of {element_size} bytes, stride \
                     {stride}, from byte {}) runs past the end of its buffer view {} ({} bytes)",
                    accessor.offset(),
                    view.index(),
                    bytes.len()
                ));
            }
            let mut values = Vec::with_capacity(count * components);
            for i in 0..count {
                read_element(bytes, accessor.offset() + i * stride, &mut values)
                    .ok_or_else(|| format!("accessor {index} could not be read"))?;
            }
            values
        }
        None => {
            if count > MAX_ELEMENTS_WITHOUT_VIEW {
                return Err(format!(
                    "accessor {index} has no buffer view yet claims {count} elements, more than \
                     the {MAX_ELEMENTS_WITHOUT_VIEW} this importer accepts for one"
                ));
            }
            vec![0.0; count * components]
        }
    };

    if let Some(sparse) = accessor.sparse() {
        let sparse_count = sparse.count();
        let indices = sparse.indices();
        let index_type = match indices.index_type() {
            ::gltf::accessor::sparse::IndexType::U8 => DataType::U8,
            ::gltf::accessor::sparse::IndexType::U16 => DataType::U16,
            ::gltf::accessor::sparse::IndexType::U32 => DataType::U32,
        };
        let index_bytes = view_bytes(&indices.view(), buffers)?;
        let value_bytes = view_bytes(&sparse.values().view(), buffers)?;
        let mut element = Vec::with_capacity(components);
        for k in 0..sparse_count {
            let broken = || format!("the sparse part of accessor {index} runs past its data");
            let at = k
                .checked_mul(index_type.size())
                .and_then(|v| v.checked_add(indices.offset()))
                .ok_or_else(broken)?;
            let target = index_bytes
                .get(at..)
                .and_then(|b| component(b, index_type, false))
                .ok_or_else(broken)? as usize;
            if target >= count {
                return Err(format!(
                    "the sparse part of accessor {index} replaces element {target}, but the \
                     accessor has only {count}"
                ));
            }
            let at = k
                .checked_mul(element_size)
                .and_then(|v| v.checked_add(sparse.values().offset()))
                .ok_or_else(broken)?;
            element.clear();
            read_element(value_bytes, at, &mut element).ok_or_else(broken)?;
            values[target * components..(target + 1) * components].copy_from_slice(&element);
        }
    }
    Ok(values)
}

/// The number of components of an accessor type, for vectors and scalars only.
fn components_of(dimensions: Dimensions) -> Option<usize> {
    match dimensions {
        Dimensions::Scalar => Some(1),
        Dimensions::Vec2 => Some(2),
        Dimensions::Vec3 => Some(3),
        Dimensions::Vec4 => Some(4),
        _ => None,
    }
}

// ---------------------------------------------------------------------------------------------
// Textures
// ---------------------------------------------------------------------------------------------

/// Decodes a PNG or JPEG into a linear-light [`Texture`]. The `image` crate's default memory
/// limits (512 MiB) guard against headers that claim absurd sizes.
fn decode_texture(bytes: &[u8], source: String) -> std::result::Result<Texture, String> {
    use ::image::DynamicImage as D;
    let reader = ::image::ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| e.to_string())?;
    match reader.format() {
        Some(::image::ImageFormat::Png | ::image::ImageFormat::Jpeg) => {}
        Some(other) => {
            return Err(format!(
                "it is {other:?}, and only PNG and JPEG textures are supported"
            ));
        }
        None => return Err("it is neither a PNG nor a JPEG image".to_owned()),
    }
    let decoded = reader.decode().map_err(|e| e.to_string())?;
    let (width, height) = (decoded.width() as usize, decoded.height() as usize);
    let count = width
        .checked_mul(height)
        .filter(|&n| n > 0)
        .ok_or_else(|| format!("the image has an unusable size ({width}x{height})"))?;
    let sixteen_bits = matches!(
        decoded,
        D::ImageLuma16(_) | D::ImageLumaA16(_) | D::ImageRgb16(_) | D::ImageRgba16(_)
    );
    let pixels: Vec<[f32; 3]> = if sixteen_bits {
        let rgb = decoded.into_rgb16();
        let linear = |v: u16| srgb_to_linear(f32::from(v) / 65535.0);
        rgb.as_raw()
            .chunks_exact(3)
            .map(|s| [linear(s[0]), linear(s[1]), linear(s[2])])
            .collect()
    } else {
        // A table: 256 entries instead of a `powf` per sample.
        let table: Vec<f32> = (0..=255u8)
            .map(|v| srgb_to_linear(f32::from(v) / 255.0))
            .collect();
        let rgb = decoded.into_rgb8();
        rgb.as_raw()
            .chunks_exact(3)
            .map(|s| [s[0], s[1], s[2]].map(|v| table[usize::from(v)]))
            .collect()
    };
    if pixels.len() != count {
        return Err("the decoder returned the wrong number of pixels".to_owned());
    }
    Ok(Texture {
        source,
        width,
        height,
        pixels,
    })
}

// ---------------------------------------------------------------------------------------------
// Scene walk
// ---------------------------------------------------------------------------------------------

/// One primitive of a mesh in the mesh's own coordinates, read once and instanced per node.
struct LocalPrimitive {
    positions: Vec<[f64; 3]>,
    /// Per vertex, already in OBJ's convention (v up).
    uvs: Option<Vec<[f64; 2]>>,
    /// Vertex indices, each checked against `positions` (and `uvs`).
    triangles: Vec<[usize; 3]>,
    material: usize,
}

/// State of one import.
struct Importer<'a> {
    file: String,
    base: &'a Path,
    document: &'a Document,
    buffers: &'a [Vec<u8>],
    desc: MeshDesc,
    /// Per glTF material: the TEXCOORD set its decoded base colour texture reads, if it has
    /// one that could be decoded.
    uv_sets: Vec<Option<u32>>,
    /// Index in `desc.materials` of glTF's default material, once a primitive needs it.
    default_material: Option<usize>,
    /// glTF image index to texture index (`None`: it failed, and was reported once).
    image_textures: HashMap<usize, Option<usize>>,
    /// glTF mesh index to its primitives, read on first use.
    meshes: HashMap<usize, Vec<LocalPrimitive>>,
    /// Primitives skipped for their mode: mode name to count, for one warning each.
    skipped_modes: BTreeMap<&'static str, usize>,
    skinned_nodes: usize,
    morphed_primitives: usize,
    /// Memory available when the import started, if known: instancing multiplies triangles,
    /// so a small file can describe more polygons than fit in memory.
    available_bytes: Option<u64>,
}

impl Importer<'_> {
    fn warn(&mut self, message: String) {
        self.desc.warnings.push(message);
    }

    /// Reads every material of the file, in file order, so that glTF material `i` is
    /// `desc.materials[i]`.
    fn read_materials(&mut self) {
        let document = self.document;
        let mut metallic = Vec::new();
        for material in document.materials() {
            let position = self.desc.materials.len();
            let name = material
                .name()
                .filter(|n| !n.is_empty())
                .map_or_else(|| format!("material {position}"), str::to_owned);
            let pbr = material.pbr_metallic_roughness();
            let [r, g, b, _] = pbr.base_color_factor().map(f64::from);
            if pbr.metallic_factor() > 0.0 {
                metallic.push(format!("\"{name}\" ({})", pbr.metallic_factor()));
            }
            let strength = f64::from(material.emissive_strength().unwrap_or(1.0));
            let emitted = material.emissive_factor().map(|e| f64::from(e) * strength);
            if material.emissive_texture().is_some() {
                self.warn(format!(
                    "{}: material \"{name}\" has an emissiveTexture, which is ignored: the \
                     whole surface emits emissiveFactor × strength ({}, {}, {}).",
                    self.file, emitted[0], emitted[1], emitted[2]
                ));
            }
            let (texture, uv_set) = match pbr.base_color_texture() {
                Some(info) => {
                    let texture = self.texture(&info.texture().source(), &name);
                    (texture, texture.map(|_| info.tex_coord()))
                }
                None => (None, None),
            };
            self.uv_sets.push(uv_set);
            self.desc.materials.push(ImportedMaterial {
                name,
                reflectance: [r, g, b],
                emitted_radiance: emitted,
                reflectance_texture: texture,
                two_sided: material.double_sided(),
            });
        }
        if !metallic.is_empty() {
            let shown = metallic.len().min(5);
            let mut list = metallic[..shown].join(", ");
            if metallic.len() > shown {
                list.push_str(&format!(" and {} more", metallic.len() - shown));
            }
            self.warn(format!(
                "{}: {} material(s) have a metallicFactor above 0 ({list}); this engine is \
                 diffuse only, so metallic (and roughness) is ignored and the base colour is \
                 used as diffuse reflectance.",
                self.file,
                metallic.len()
            ));
        }
    }

    /// The texture decoded from a glTF image, decoding it on first use. A failure is a
    /// warning: the material keeps its colour factor.
    fn texture(&mut self, image: &::gltf::Image<'_>, material: &str) -> Option<usize> {
        if let Some(&known) = self.image_textures.get(&image.index()) {
            return known;
        }
        let label = match image.name() {
            Some(name) => format!("image {} (\"{name}\")", image.index()),
            None => format!("image {}", image.index()),
        };
        // The image's JSON, not `Image::source`, which panics on an image with a bufferView
        // but no mimeType, or with neither a bufferView nor a uri.
        let json = self.document.as_json().images.get(image.index());
        let view = json
            .and_then(|j| j.buffer_view)
            .and_then(|v| self.document.views().nth(v.value()));
        let uri = json.and_then(|j| j.uri.as_deref());
        let loaded = match (view, uri) {
            (Some(view), _) => view_bytes(&view, self.buffers)
                .map(|bytes| (bytes.to_vec(), format!("{} {label}", self.file))),
            (None, Some(uri)) if uri.starts_with("data:") => read_uri(uri, self.base)
                .map(|bytes| (bytes, format!("{} {label}", self.file)))
                .map_err(uri_problem),
            (None, Some(uri)) => {
                let shown = self.base.join(uri).display().to_string();
                read_uri(uri, self.base)
                    .map(|bytes| (bytes, shown))
                    .map_err(uri_problem)
            }
            (None, None) => Err("the image has neither a bufferView nor a uri".to_owned()),
        };
        let result = loaded.and_then(|(bytes, source)| decode_texture(&bytes, source));
        let index = match result {
            Ok(texture) => {
                self.desc.textures.push(texture);
                Some(self.desc.textures.len() - 1)
            }
            Err(problem) => {
                self.warn(format!(
                    "{}: the base colour texture of material \"{material}\" ({label}) cannot be \
                     used: {problem}. The material uses its baseColorFactor alone.",
                    self.file
                ));
                None
            }
        };
        self.image_textures.insert(image.index(), index);
        index
    }

    /// glTF's default material (spec: base colour 1, metallic 1, no emission), created when
    /// the first primitive without a material is read.
    fn default_material(&mut self) -> usize {
        if let Some(index) = self.default_material {
            return index;
        }
        let taken = self
            .desc
            .materials
            .iter()
            .any(|m| m.name == DEFAULT_MATERIAL);
        let name = if taken {
            "glTF default material".to_owned()
        } else {
            DEFAULT_MATERIAL.to_owned()
        };
        self.desc.materials.push(ImportedMaterial {
            name,
            reflectance: [1.0; 3],
            emitted_radiance: [0.0; 3],
            reflectance_texture: None,
            // The glTF default material is single-sided.
            two_sided: false,
        });
        self.uv_sets.push(None);
        let index = self.desc.materials.len() - 1;
        self.default_material = Some(index);
        index
    }

    /// Walks the scene graph depth first (without recursion, so deep hierarchies cannot
    /// overflow the stack), composing transforms and instancing meshes.
    fn walk_scene(&mut self) -> Result<()> {
        let document = self.document;
        let roots: Vec<::gltf::Node<'_>> = match document
            .default_scene()
            .or_else(|| document.scenes().next())
        {
            Some(scene) => scene.nodes().collect(),
            None => {
                let mut is_child = vec![false; document.nodes().len()];
                for node in document.nodes() {
                    for child in node.children() {
                        if let Some(flag) = is_child.get_mut(child.index()) {
                            *flag = true;
                        }
                    }
                }
                document
                    .nodes()
                    .filter(|n| !is_child.get(n.index()).copied().unwrap_or(false))
                    .collect()
            }
        };
        let node_count = document.nodes().len();
        let mut stack: Vec<(::gltf::Node<'_>, DMat4)> = roots
            .into_iter()
            .rev()
            .map(|node| (node, DMat4::IDENTITY))
            .collect();
        let mut visits = 0usize;
        while let Some((node, parent)) = stack.pop() {
            visits += 1;
            if visits > node_count {
                return Err(invalid(
                    &self.file,
                    format!("node {}", node.index()),
                    "the node hierarchy has a cycle, or a node with several parents; glTF \
                     requires the nodes to form disjoint trees",
                    FIX_BROKEN,
                ));
            }
            let world = parent * local_matrix(&node);
            if node.skin().is_some() {
                self.skinned_nodes += 1;
            }
            if let Some(mesh) = node.mesh() {
                self.instance(&node, &mesh, &world)?;
            }
            let children: Vec<_> = node.children().collect();
            for child in children.into_iter().rev() {
                stack.push((child, world));
            }
        }
        Ok(())
    }

    /// Emits one copy of a mesh, transformed by a node's world matrix.
    fn instance(
        &mut self,
        node: &::gltf::Node<'_>,
        mesh: &::gltf::Mesh<'_>,
        world: &DMat4,
    ) -> Result<()> {
        if !self.meshes.contains_key(&mesh.index()) {
            let primitives = self.read_mesh(mesh)?;
            self.meshes.insert(mesh.index(), primitives);
        }
        let group = node
            .name()
            .filter(|n| !n.is_empty())
            .or_else(|| mesh.name().filter(|n| !n.is_empty()))
            .map_or_else(|| format!("node {}", node.index()), str::to_owned);
        // A mirroring transform reverses the winding; reading the vertices in reverse order
        // restores it, so the front stays the front.
        let order = if world.determinant() < 0.0 {
            [0, 2, 1]
        } else {
            [0, 1, 2]
        };
        let Some(primitives) = self.meshes.get(&mesh.index()) else {
            return Ok(());
        };
        let total =
            self.desc.polygons.len() + primitives.iter().map(|p| p.triangles.len()).sum::<usize>();
        let needed_bytes = (total as u64).saturating_mul(BYTES_PER_POLYGON);
        if let Some(available_bytes) = self.available_bytes.filter(|&a| needed_bytes > a) {
            return Err(Error::OutOfMemory {
                what: format!(
                    "importing {} ({total} triangles so far, counting every instance of its \
                     meshes)",
                    self.file
                ),
                needed_bytes,
                available_bytes,
                fix: "simplify the model or use fewer instances of its meshes, or free memory"
                    .to_owned(),
            });
        }
        for primitive in primitives {
            // Transform each vertex once per instance, not once per triangle corner.
            let positions: Vec<[f64; 3]> = primitive
                .positions
                .iter()
                .map(|&p| world.transform_point3(DVec3::from(p)).to_array())
                .collect();
            if positions.iter().flatten().any(|c| !c.is_finite()) {
                return Err(invalid(
                    &self.file,
                    format!("node \"{group}\""),
                    "its transform moves vertices to non-finite positions",
                    FIX_BROKEN,
                ));
            }
            for triangle in &primitive.triangles {
                let corners = order.map(|k| triangle[k]);
                self.desc.polygons.push(ImportedPolygon {
                    vertices: corners.iter().map(|&i| positions[i]).collect(),
                    uvs: primitive
                        .uvs
                        .as_ref()
                        .map(|uvs| corners.iter().map(|&i| uvs[i]).collect()),
                    material: primitive.material,
                    group: group.clone(),
                    two_sided: false,
                });
            }
        }
        Ok(())
    }

    /// Reads every primitive of a mesh in the mesh's own coordinates.
    fn read_mesh(&mut self, mesh: &::gltf::Mesh<'_>) -> Result<Vec<LocalPrimitive>> {
        let label = match mesh.name().filter(|n| !n.is_empty()) {
            Some(name) => format!("mesh \"{name}\""),
            None => format!("mesh {}", mesh.index()),
        };
        let mut primitives = Vec::new();
        for primitive in mesh.primitives() {
            let element = format!("{label} primitive {}", primitive.index());
            if let Some(read) = self.read_primitive(&primitive, &element)? {
                primitives.push(read);
            }
        }
        Ok(primitives)
    }

    /// Reads one primitive: positions, the UVs its material's texture needs, and triangles.
    /// Returns `None` for primitives that have no area (points, lines) or no positions.
    fn read_primitive(
        &mut self,
        primitive: &::gltf::Primitive<'_>,
        element: &str,
    ) -> Result<Option<LocalPrimitive>> {
        let mode = primitive.mode();
        let skipped = match mode {
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan => None,
            Mode::Points => Some("points"),
            Mode::Lines => Some("lines"),
            Mode::LineLoop => Some("line loops"),
            Mode::LineStrip => Some("line strips"),
        };
        if let Some(name) = skipped {
            *self.skipped_modes.entry(name).or_insert(0) += 1;
            return Ok(None);
        }
        if primitive.morph_targets().next().is_some() {
            self.morphed_primitives += 1;
        }
        let file = self.file.clone();
        let broken = |problem: String| invalid(&file, element, problem, FIX_BROKEN);

        let Some(accessor) = primitive.get(&Semantic::Positions) else {
            self.warn(format!(
                "{}: {element} has no POSITION attribute, so it has no geometry; it is skipped.",
                self.file
            ));
            return Ok(None);
        };
        if accessor.dimensions() != Dimensions::Vec3 {
            return Err(broken(format!(
                "its POSITION accessor {} is {:?}, not VEC3",
                accessor.index(),
                accessor.dimensions()
            )));
        }
        let positions: Vec<[f64; 3]> = read_accessor(&accessor, 3, self.buffers)
            .map_err(broken)?
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2]])
            .collect();
        if positions.iter().flatten().any(|c| !c.is_finite()) {
            return Err(broken(
                "a POSITION value is NaN or infinite, which glTF forbids".to_owned(),
            ));
        }
        let vertex_count = positions.len();

        let material = match primitive.material().index() {
            Some(index) if index < self.uv_sets.len() => index,
            _ => self.default_material(),
        };
        let uvs = match self.uv_sets.get(material).copied().flatten() {
            Some(set) => self.read_uvs(primitive, set, vertex_count, element, material)?,
            None => None,
        };

        let indices: Vec<usize> = match primitive.indices() {
            Some(accessor) => {
                let integer = matches!(
                    accessor.data_type(),
                    DataType::U8 | DataType::U16 | DataType::U32
                );
                if accessor.dimensions() != Dimensions::Scalar || !integer {
                    return Err(broken(format!(
                        "its index accessor {} is not SCALAR unsigned integers",
                        accessor.index()
                    )));
                }
                let raw = read_accessor(&accessor, 1, self.buffers).map_err(broken)?;
                // Exact: u32 values are integers that f64 holds exactly.
                let indices: Vec<usize> = raw.into_iter().map(|v| v as usize).collect();
                if let Some(bad) = indices.iter().find(|&&i| i >= vertex_count) {
                    return Err(broken(format!(
                        "it uses vertex index {bad}, but it has only {vertex_count} vertices"
                    )));
                }
                indices
            }
            None => (0..vertex_count).collect(),
        };

        let triangles = assemble(mode, &indices);
        if mode == Mode::Triangles && !indices.len().is_multiple_of(3) {
            self.warn(format!(
                "{}: {element} has {} vertex indices, not a multiple of 3; the last {} are \
                 ignored.",
                self.file,
                indices.len(),
                indices.len() % 3
            ));
        }
        Ok(Some(LocalPrimitive {
            positions,
            uvs,
            triangles,
            material,
        }))
    }

    /// Reads `TEXCOORD_<set>` and converts it to OBJ's convention (v' = 1 − v), or warns if
    /// the primitive lacks it (the texture is then not applied to it).
    fn read_uvs(
        &mut self,
        primitive: &::gltf::Primitive<'_>,
        set: u32,
        vertex_count: usize,
        element: &str,
        material: usize,
    ) -> Result<Option<Vec<[f64; 2]>>> {
        let Some(accessor) = primitive.get(&Semantic::TexCoords(set)) else {
            let name = self
                .desc
                .materials
                .get(material)
                .map_or("?", |m| m.name.as_str())
                .to_owned();
            self.warn(format!(
                "{}: {element} uses the textured material \"{name}\" but has no TEXCOORD_{set}; \
                 it gets the material's baseColorFactor without the texture.",
                self.file
            ));
            return Ok(None);
        };
        let broken = |problem: String| invalid(&self.file, element, problem, FIX_BROKEN);
        if components_of(accessor.dimensions()) != Some(2) {
            return Err(broken(format!(
                "its TEXCOORD_{set} accessor {} is {:?}, not VEC2",
                accessor.index(),
                accessor.dimensions()
            )));
        }
        let uvs: Vec<[f64; 2]> = read_accessor(&accessor, 2, self.buffers)
            .map_err(broken)?
            .chunks_exact(2)
            .map(|t| [t[0], 1.0 - t[1]])
            .collect();
        if uvs.len() < vertex_count {
            return Err(broken(format!(
                "its TEXCOORD_{set} has {} values for {vertex_count} vertices",
                uvs.len()
            )));
        }
        if uvs.iter().flatten().any(|c| !c.is_finite()) {
            return Err(broken(format!(
                "a TEXCOORD_{set} value is NaN or infinite, which glTF forbids"
            )));
        }
        Ok(Some(uvs))
    }

    /// Warnings about the whole file, added once at the end.
    fn finish_warnings(&mut self) {
        let file = self.file.clone();
        let skipped = std::mem::take(&mut self.skipped_modes);
        for (mode, count) in skipped {
            self.warn(format!(
                "{file}: {count} primitive(s) drawn as {mode} were skipped: they have no area, so \
                 they cannot exchange light."
            ));
        }
        if self.skinned_nodes > 0 {
            self.warn(format!(
                "{file}: {} node(s) have a skin, which is ignored: their meshes are placed in the \
                 bind pose by the node transforms.",
                self.skinned_nodes
            ));
        }
        if self.morphed_primitives > 0 {
            self.warn(format!(
                "{file}: {} primitive(s) have morph targets, which are ignored: the base \
                 geometry is used.",
                self.morphed_primitives
            ));
        }
        let used: Vec<&str> = self
            .document
            .extensions_used()
            .chain(self.document.extensions_required())
            .collect();
        if used.contains(&"KHR_lights_punctual") {
            self.warn(format!(
                "{file}: the file has KHR_lights_punctual lights; punctual lights are not area \
                 lights, so they are ignored. Give a material an emissiveFactor (or add an \
                 emitting surface) to light the scene."
            ));
        }
        if used.contains(&"KHR_texture_transform") {
            self.warn(format!(
                "{file}: the file uses KHR_texture_transform, which is ignored: textures are \
                 mapped with the untransformed texture coordinates."
            ));
        }
        if used.contains(&"KHR_materials_pbrSpecularGlossiness") {
            self.warn(format!(
                "{file}: the file uses KHR_materials_pbrSpecularGlossiness, which is ignored: \
                 the metallic-roughness baseColorFactor is used as reflectance."
            ));
        }
        if let Some(index) = self.default_material {
            let triangles = self
                .desc
                .polygons
                .iter()
                .filter(|p| p.material == index)
                .count();
            let name = self
                .desc
                .materials
                .get(index)
                .map_or(DEFAULT_MATERIAL, |m| m.name.as_str())
                .to_owned();
            self.warn(format!(
                "{file}: {triangles} triangle(s) have no material; they get glTF's default \
                 material, named \"{name}\": white (reflectance 1, which the scene builder \
                 clamps) and not emitting. Its metallic value is ignored."
            ));
        }
        if self.desc.polygons.is_empty() {
            self.warn(format!(
                "{file}: the scene holds no triangles, so nothing was imported."
            ));
        }
    }
}

/// A URI problem as a message, for warnings about textures.
fn uri_problem(error: UriError) -> String {
    match error {
        UriError::Io(path, e) => format!("{} cannot be read: {e}", path.display()),
        UriError::Bad(problem) => problem,
    }
}

/// A node's local transform in `f64`: its matrix, or T·R·S with the rotation normalised (the
/// spec requires unit quaternions; exporters round them).
fn local_matrix(node: &::gltf::Node<'_>) -> DMat4 {
    match node.transform() {
        ::gltf::scene::Transform::Matrix { matrix } => {
            DMat4::from_cols_array_2d(&matrix.map(|column| column.map(f64::from)))
        }
        ::gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let [x, y, z, w] = rotation.map(f64::from);
            let quat = DQuat::from_xyzw(x, y, z, w);
            let length = quat.length();
            let quat = if length.is_finite() && length > 0.0 {
                quat / length
            } else {
                DQuat::IDENTITY
            };
            DMat4::from_scale_rotation_translation(
                DVec3::from(scale.map(f64::from)),
                quat,
                DVec3::from(translation.map(f64::from)),
            )
        }
    }
}

/// Triangles from vertex indices, per the glTF spec's definitions of the modes (which keep
/// every triangle's winding the same as the first's).
fn assemble(mode: Mode, indices: &[usize]) -> Vec<[usize; 3]> {
    match mode {
        Mode::Triangles => indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect(),
        Mode::TriangleStrip => indices
            .windows(3)
            .enumerate()
            .map(|(i, w)| {
                if i % 2 == 0 {
                    [w[0], w[1], w[2]]
                } else {
                    [w[0], w[2], w[1]]
                }
            })
            .collect(),
        Mode::TriangleFan => match indices.split_first() {
            Some((&first, rest)) => rest.windows(2).map(|w| [w[0], w[1], first]).collect(),
            None => Vec::new(),
        },
        _ => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::{decode_base64, percent_decode};

    #[test]
    fn base64_is_lenient_as_before() {
        let d = |s: &str| decode_base64(s);
        assert_eq!(d("aGVsbG8="), Some(b"hello".to_vec()));
        assert_eq!(d("aGVsbG8"), Some(b"hello".to_vec()));
        assert_eq!(d("aGVs\r\n bG8=\n"), Some(b"hello".to_vec()));
        assert_eq!(d(""), Some(Vec::new()));
        // Both alphabets, mixed.
        assert_eq!(d("-_+/"), Some(vec![0xfb, 0xff, 0xbf]));
        // Nothing is read from the first '=' on, not even characters that are not base64.
        assert_eq!(d("aGk=!!!"), Some(b"hi".to_vec()));
        assert_eq!(d("aGk=aGk="), Some(b"hi".to_vec()));
        // Trailing bits that do not make a byte are dropped, a lone last character too.
        assert_eq!(d("aGl"), Some(b"hi".to_vec()));
        assert_eq!(d("aGkB"), Some(vec![b'h', b'i', 0x01]));
        assert_eq!(d("aGlsZ"), Some(b"hil".to_vec()));
        // Anything else is an error, also as the lone last character.
        assert_eq!(d("aGk*"), None);
        assert_eq!(d("aGlsb"), Some(b"hil".to_vec()));
        assert_eq!(d("aGls!"), None);
        assert_eq!(d("aé"), None);
    }

    #[test]
    fn percent_decoding_keeps_what_is_not_an_escape() {
        assert_eq!(percent_decode("a%20b"), b"a b");
        assert_eq!(percent_decode("%C3%A9"), "é".as_bytes());
        assert_eq!(percent_decode("100%"), b"100%");
        assert_eq!(percent_decode("%4"), b"%4");
        assert_eq!(percent_decode("%zz%41"), b"%zzA");
        assert_eq!(percent_decode("%4z"), b"%4z");
        assert_eq!(percent_decode("a+b"), b"a+b");
        assert_eq!(percent_decode("%ff"), [0xff]);
    }
}
