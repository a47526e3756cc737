//! The plain data a mesh file gives (OBJ/MTL or glTF, read by [`crate::io::import`]):
//! materials, textures and polygons in the file's own unit, before the scene builder cleans,
//! clamps and validates them.

use std::path::Path;

/// A decoded texture: linear RGB (sRGB decoded), row-major from the top-left.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Where it came from, for messages.
    pub source: String,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width` × `height` pixels, row-major from the top-left.
    pub pixels: Vec<[f32; 3]>,
}

/// A material as a mesh file gives it.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedMaterial {
    /// Name of the material in the file.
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
    /// Index into [`MeshDesc::textures`] of the texture that multiplies `emitted_radiance`
    /// (OBJ `map_Ke`, glTF `emissiveTexture`), read with the same texture coordinates.
    pub emission_texture: Option<usize>,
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
    /// Both sides are live: set by [`super::clean`] when the file holds the face twice, back to back
    /// (importers leave it false; a material's `two_sided` applies on top).
    pub two_sided: bool,
}

/// A light a mesh file carries (glTF `KHR_lights_punctual`), after the file's transforms, in
/// the file's length unit, with the extension's units converted to radiometric ones
/// (W/sr and W/m² per channel: colour × intensity / 683).
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedLight {
    /// The light's (or its node's) name.
    pub name: String,
    /// What it is.
    pub kind: ImportedLightKind,
}

/// The kinds of light a mesh file can carry.
#[derive(Clone, Debug, PartialEq)]
pub enum ImportedLightKind {
    /// A point light: position, W/sr per channel.
    Point {
        /// Position in the file's unit.
        position: [f64; 3],
        /// W/sr per channel.
        intensity: [f64; 3],
    },
    /// A spot light.
    Spot {
        /// Position in the file's unit.
        position: [f64; 3],
        /// Direction of the cone's axis.
        direction: [f64; 3],
        /// Inner and outer cone angles in degrees.
        cones_deg: [f64; 2],
        /// W/sr per channel on the axis.
        intensity: [f64; 3],
    },
    /// A directional light.
    Directional {
        /// Direction towards the light.
        towards: [f64; 3],
        /// W/m² per channel normal to the beam.
        irradiance: [f64; 3],
    },
}

/// Everything read from one mesh file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshDesc {
    /// The file, for messages.
    pub source: String,
    /// Materials, indexed by [`ImportedPolygon::material`].
    pub materials: Vec<ImportedMaterial>,
    /// Textures, indexed by [`ImportedMaterial::reflectance_texture`] and
    /// [`ImportedMaterial::emission_texture`].
    pub textures: Vec<Texture>,
    /// Faces, in file order.
    pub polygons: Vec<ImportedPolygon>,
    /// Lights, in the order the scene walk met them.
    pub lights: Vec<ImportedLight>,
    /// Things the user should know that did not stop the import (an unsupported map, a
    /// missing texture file, a material the file uses but does not define).
    pub warnings: Vec<String>,
}

/// Mesh file formats, chosen by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// Wavefront OBJ (`.obj`), with its MTL materials.
    Obj,
    /// glTF 2.0 (`.gltf` or `.glb`).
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

/// Whether a path names a gzipped file (its name ends in `.gz`, any case).
pub(crate) fn is_gzip(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gz"))
}

/// The file name without a final `.gz` (`dir/room.obj.gz` gives `room.obj`), which decides
/// the format and the names taken from the file name.
pub fn without_gz(path: &Path) -> &Path {
    match path.file_stem() {
        Some(stem) if is_gzip(path) => Path::new(stem),
        _ => path,
    }
}
