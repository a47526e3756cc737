//! The scene file format as plain data: what `serde` reads, before any validation.
//!
//! Following pbrt-v4's habit, parsing only fills these structs; [`super::Scene::from_desc`]
//! checks them and builds the validated scene. The format is documented field by field in
//! `docs/scene-format.md`.

pub mod lights;

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A whole scene file.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SceneDesc {
    /// Length unit of every coordinate in the file: "mm", "cm", "m", "in" or "ft". Default "m".
    #[serde(default = "default_units")]
    pub units: String,
    /// Materials by name.
    #[serde(deserialize_with = "unique_names")]
    pub materials: BTreeMap<String, MaterialDesc>,
    /// Planar polygons, each with a material.
    #[serde(default)]
    pub surfaces: Vec<SurfaceDesc>,
    /// Mesh files (OBJ/MTL, glTF) placed in the scene.
    #[serde(default)]
    pub meshes: Vec<MeshIncludeDesc>,
    /// Lights that are not surfaces (point, spot, luminaire, sun, sky); optional.
    #[serde(default)]
    pub lights: Vec<lights::LightDesc>,
    /// Named pinhole cameras; optional.
    #[serde(default, deserialize_with = "unique_names")]
    pub cameras: BTreeMap<String, CameraDesc>,
}

/// A JSON object read into a map, refusing a name given twice: a plain map would keep the last
/// one silently, and a user who pasted a material twice would not learn which one counts.
fn unique_names<'de, D, T>(deserializer: D) -> Result<BTreeMap<String, T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    struct UniqueNames<T>(std::marker::PhantomData<T>);
    impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for UniqueNames<T> {
        type Value = BTreeMap<String, T>;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("an object of named entries")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some(name) = map.next_key::<String>()? {
                if out.contains_key(&name) {
                    return Err(serde::de::Error::custom(format!(
                        "the name {name:?} is given twice; give each entry a unique name"
                    )));
                }
                let value = map.next_value()?;
                out.insert(name, value);
            }
            Ok(out)
        }
    }
    deserializer.deserialize_map(UniqueNames(std::marker::PhantomData))
}

fn default_units() -> String {
    "m".to_string()
}

/// A grey value or an RGB triple.
///
/// Read by hand rather than as an untagged enum, whose only message for a wrong value is
/// "data did not match any variant of untagged enum Spectrum": this one lists both forms.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
#[serde(untagged)]
pub enum Spectrum {
    /// The same value in every channel.
    Grey(f64),
    /// Red, green and blue.
    Rgb([f64; 3]),
}

/// What a [`Spectrum`] may be, for serde's "expected ..." in messages.
const SPECTRUM_FORMS: &str = "a number (one value for all three channels, e.g. 0.8) or an \
    array of three numbers (red, green and blue, e.g. [0.8, 0.6, 0.2]; x, y and z for a scale)";

impl<'de> Deserialize<'de> for Spectrum {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Forms;
        impl<'de> serde::de::Visitor<'de> for Forms {
            type Value = Spectrum;

            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(SPECTRUM_FORMS)
            }

            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Spectrum, E> {
                Ok(Spectrum::Grey(v))
            }

            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Spectrum, E> {
                Ok(Spectrum::Grey(v as f64))
            }

            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Spectrum, E> {
                Ok(Spectrum::Grey(v as f64))
            }

            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Spectrum, A::Error> {
                let mut rgb = [0.0; 3];
                let mut count = 0;
                while let Some(value) = seq.next_element::<f64>()? {
                    if let Some(slot) = rgb.get_mut(count) {
                        *slot = value;
                    }
                    count += 1;
                }
                if count != 3 {
                    return Err(serde::de::Error::invalid_length(count, &self));
                }
                Ok(Spectrum::Rgb(rgb))
            }
        }
        deserializer.deserialize_any(Forms)
    }
}

impl Spectrum {
    /// The value as RGB.
    pub fn rgb(self) -> [f64; 3] {
        match self {
            Spectrum::Grey(v) => [v; 3],
            Spectrum::Rgb(rgb) => rgb,
        }
    }
}

/// An ideal diffuse (Lambertian) material.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialDesc {
    /// Diffuse reflectance ρ per channel, each in [0, 1). Default 0.
    #[serde(default)]
    pub reflectance: Option<Spectrum>,
    /// Emitted exitance E in W/m² per channel, ≥ 0 (radiance is E/π). Default 0.
    #[serde(default)]
    pub emission: Option<Spectrum>,
    /// The light group of an emitting material: the emitters a viewer dims together
    /// (`radiosity view`, the export's per-group radiance, Python `Solution.mix`). Default:
    /// the material's own name. Only emitting materials may name one.
    #[serde(default)]
    pub group: Option<String>,
}

/// One planar polygon of the scene.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SurfaceDesc {
    /// Unique name, used in messages and in the per-surface output.
    pub name: String,
    /// Name of an entry of `materials`.
    pub material: String,
    /// Outer ring, counter-clockwise seen from the front (normal by the right-hand rule).
    pub polygon: Vec<[f64; 3]>,
    /// Holes inside the outer ring, in either orientation.
    #[serde(default)]
    pub holes: Vec<Vec<[f64; 3]>>,
    /// Both sides emit and reflect (each side has its own radiosity). Default false: the back
    /// is black and opaque.
    #[serde(default)]
    pub two_sided: bool,
    /// The light group of this surface, in place of its material's (see
    /// [`MaterialDesc::group`]); only a surface whose material emits may name one.
    #[serde(default)]
    pub group: Option<String>,
}

/// A pinhole camera.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CameraDesc {
    /// Eye position, in the scene's units.
    pub eye: [f64; 3],
    /// A point the camera looks at, in the scene's units.
    pub target: [f64; 3],
    /// Approximate up direction. Default +y.
    #[serde(default = "default_up")]
    pub up: [f64; 3],
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y: f64,
}

fn default_up() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

/// A mesh file placed in the scene: its polygons become surfaces, its materials materials.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeshIncludeDesc {
    /// Path of an `.obj`, `.gltf` or `.glb` file, relative to the scene file.
    pub mesh: String,
    /// Length unit of the mesh file. Default: "m" for glTF (metric by definition), the scene's
    /// `units` for OBJ (which has none).
    #[serde(default)]
    pub units: Option<String>,
    /// Placement in the scene, applied after the unit conversion.
    #[serde(default)]
    pub transform: TransformDesc,
    /// Replacements for the file's materials, by the file's material names.
    #[serde(default, deserialize_with = "unique_names")]
    pub materials: BTreeMap<String, MaterialDesc>,
}

/// Scale, then rotate (degrees about x, then y, then z), then translate (in the scene's units).
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TransformDesc {
    /// A uniform factor or one per axis. Default 1.
    #[serde(default)]
    pub scale: Option<Spectrum>,
    /// Rotation angles in degrees about the x, y and z axes, applied in that order. Default 0.
    #[serde(default)]
    pub rotate: Option<[f64; 3]>,
    /// Translation in the scene's units. Default 0.
    #[serde(default)]
    pub translate: Option<[f64; 3]>,
}

/// Parses scene JSON into plain data without validating it.
pub fn parse_scene_desc(json: &str, source: &str) -> crate::error::Result<SceneDesc> {
    // A byte-order mark (written by some Windows editors) carries no meaning in UTF-8 and JSON
    // forbids it: skipped, so that it does not fail as "expected value" at line 1, column 1.
    let json = json.strip_prefix('\u{feff}').unwrap_or(json);
    let parse_error = |path: String, e: serde_json::Error| {
        let message = strip_position(&e.to_string());
        // An unknown field's path ends with the field, which the message names already: the
        // element is its parent (`materials.chalk`, or none at the top).
        let unknown = message
            .strip_prefix("unknown field `")
            .and_then(|rest| rest.split('`').next());
        let path = match unknown.and_then(|field| path.strip_suffix(field)) {
            Some(parent) => parent.trim_end_matches('.').to_string(),
            None => path,
        };
        crate::error::Error::Parse {
            file: source.to_string(),
            line: e.line(),
            column: e.column(),
            message: match path.as_str() {
                "" | "." => message,
                // The field's path (`materials.chalk.reflectance`) names the element.
                _ => format!("{path}: {message}"),
            },
        }
    };
    let mut deserializer = serde_json::Deserializer::from_str(json);
    let desc = serde_path_to_error::deserialize(&mut deserializer)
        .map_err(|e| parse_error(e.path().to_string(), e.into_inner()))?;
    deserializer
        .end()
        .map_err(|e| parse_error(String::new(), e))?;
    Ok(desc)
}

/// serde_json appends " at line L column C"; the error already carries both.
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(at) => message[..at].to_string(),
        None => message.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::parse_scene_desc;

    /// An unknown field is named once: by its parent's path, or with none at the top.
    #[test]
    fn an_unknown_field_is_named_by_its_parent() {
        let message = |json: &str| {
            parse_scene_desc(json, "s.json")
                .expect_err("an unknown field")
                .to_string()
        };
        let top = message(r#"{"colour": 1, "materials": {}, "surfaces": []}"#);
        let after_position = |m: &str| m.splitn(4, ':').nth(3).unwrap_or("").to_string();
        assert!(
            after_position(&top).starts_with(" unknown field `colour`"),
            "{top}"
        );
        let nested = message(r#"{"materials": {"m": {"colour": 1}}, "surfaces": []}"#);
        assert!(
            after_position(&nested).starts_with(" materials.m: unknown field `colour`"),
            "{nested}"
        );
    }

    /// A UTF-8 byte-order mark before the JSON is skipped; one anywhere else is still an error
    /// with its position.
    #[test]
    fn a_byte_order_mark_is_skipped() {
        let json = r#"{"materials": {"m": {"emission": 1}}, "surfaces": []}"#;
        let desc = parse_scene_desc(&format!("\u{feff}{json}"), "bom.json").expect("parses");
        assert_eq!(desc.materials.len(), 1);
        let error = parse_scene_desc(&format!("{{\u{feff}{}", &json[1..]), "bom.json")
            .expect_err("a mark inside the object is not JSON")
            .to_string();
        assert!(error.starts_with("bom.json:1:"), "{error}");
    }
}
