//! Reading scene files (JSON, or a mesh file on its own) into validated [`Scene`]s.

use crate::error::{Error, Result};
use crate::io::import::MeshFormat;
use crate::io::import::read_mesh_file;
use crate::io::input::{Confinement, with_confinement};
use crate::scene::desc::{MeshIncludeDesc, SceneDesc};
use crate::scene::{MeshIncludes, Scene};
use std::collections::BTreeMap;
use std::path::Path;

// Parsing JSON text is the scene stage's (it needs no file); reading files is this module's.
pub use crate::scene::desc::parse_scene_desc;
pub use crate::scene::parse_scene;

/// Parses scene JSON whose mesh includes are relative to `base_dir` (without one, a scene
/// with includes is refused), reading them with this crate's importers.
/// The files it names must lie in `base_dir` or its subfolders (see [`LoadOptions`]).
pub fn parse_scene_in(
    json: &str,
    name: &str,
    source: &str,
    base_dir: Option<&Path>,
) -> Result<Scene> {
    parse_scene_in_with(json, name, source, base_dir, &LoadOptions::default())
}

/// [`parse_scene_in`] with options (`mesh_units` does not apply: the scene is JSON).
pub fn parse_scene_in_with(
    json: &str,
    name: &str,
    source: &str,
    base_dir: Option<&Path>,
    options: &LoadOptions,
) -> Result<Scene> {
    let desc = parse_scene_desc(json, source)?;
    let confinement = match base_dir {
        Some(dir) if !options.allow_outside_paths => {
            Some(Confinement::of_folder(dir, source).map_err(|e| folder_error(dir, e))?)
        }
        _ => None,
    };
    with_confinement(confinement, || {
        Scene::from_desc_in(&desc, name, source, base_dir.map(includes))
    })
}

/// How to read a scene file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadOptions {
    /// The length unit of a mesh file given as the scene (OBJ has none; glTF is metres).
    pub mesh_units: Option<String>,
    /// Lets the scene name files outside its own folder and its subfolders: absolute paths,
    /// `../` and symbolic links that lead out. By default every file a scene names (mesh
    /// includes, `mtllib`, texture maps, glTF buffers and images, photometric files) must
    /// lie, symbolic links resolved, in the scene file's folder or below it, so that a
    /// scene from elsewhere cannot make the program read `/etc/passwd` or `~/.ssh`.
    pub allow_outside_paths: bool,
}

/// The error for a scene folder that cannot be resolved.
fn folder_error(dir: &Path, source: std::io::Error) -> Error {
    Error::Io {
        path: dir.to_path_buf(),
        action: "resolving the scene's folder",
        fix: "check that the scene's folder exists and can be searched",
        source,
    }
}

/// Reads and validates a scene file: JSON, or an `.obj`, `.gltf` or `.glb` on its own.
pub fn load_scene(path: &Path) -> Result<Scene> {
    load_scene_with(path, &LoadOptions::default())
}

/// [`load_scene`] with options.
pub fn load_scene_with(path: &Path, options: &LoadOptions) -> Result<Scene> {
    if options.allow_outside_paths {
        return load_unconfined(path, options);
    }
    let confinement = match Confinement::of_scene(path) {
        Ok(confinement) => confinement,
        // A scene that does not exist gives its own error below, before anything it names
        // is read.
        Err(_) if !path.exists() => return load_unconfined(path, options),
        Err(e) => {
            let dir = path.parent().unwrap_or(Path::new("."));
            return Err(folder_error(dir, e));
        }
    };
    with_confinement(Some(confinement), || load_unconfined(path, options))
}

/// Reads the scene at `path` with whatever confinement the caller set.
fn load_unconfined(path: &Path, options: &LoadOptions) -> Result<Scene> {
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    let source = path.display().to_string();
    let base_dir = path.parent().unwrap_or(Path::new("."));
    if MeshFormat::of(path).is_some() {
        if !path.exists() {
            return Err(missing(path));
        }
        let desc = SceneDesc {
            units: "m".into(),
            materials: BTreeMap::new(),
            surfaces: Vec::new(),
            meshes: vec![MeshIncludeDesc {
                mesh: path
                    .file_name()
                    .map(|f| f.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                units: options.mesh_units.clone(),
                transform: Default::default(),
                materials: BTreeMap::new(),
            }],
            lights: Vec::new(),
            cameras: BTreeMap::new(),
        };
        return Scene::from_desc_in(&desc, &name, &source, Some(includes(base_dir)));
    }
    // The unit of a mesh file given as the scene; a JSON scene states its own, and applying
    // one given from outside would silently disagree with it (or be ignored, as it was).
    if let Some(units) = &options.mesh_units {
        return Err(Error::InvalidOption {
            problem: format!(
                "{source}: --units {units} (Python: units=\"{units}\") is the length unit of a \
                 mesh file (.obj, .gltf, .glb) given as the scene, but this is a JSON scene"
            ),
            // Not `units` in backquotes: that would name the option for the front ends to
            // spell, and serde's lists of a scene's fields name `units` too.
            fix: "leave out --units (units=): a JSON scene gives its length unit in its own \
                  \"units\" field, and each mesh it includes under \"meshes\" in the \
                  include's \"units\" (docs/scene-format.md)"
                .into(),
        });
    }
    // The scene itself is the file the user named: only what it names is confined.
    let bytes =
        with_confinement(None, || crate::io::input::read_regular_file(path)).map_err(|source| {
            match source.kind() {
                std::io::ErrorKind::NotFound => missing(path),
                _ => Error::Io {
                    path: path.to_path_buf(),
                    action: "reading the scene",
                    fix: crate::io::input::fix_for(&source)
                        .unwrap_or("check that the file is readable"),
                    source,
                },
            }
        })?;
    // JSON is UTF-8: a byte that is not is named by its place, with the fix for its usual
    // cause (an editor saving Latin-1), rather than as an I/O error.
    let text = String::from_utf8(bytes).map_err(|e| {
        let fault = crate::io::utf8::first_invalid(e.as_bytes());
        Error::InvalidScene {
            file: source.clone(),
            element: fault.map_or_else(|| "the file".into(), |f| f.place()),
            problem: "the scene file is not valid UTF-8, which JSON requires".into(),
            fix: crate::io::utf8::FIX_NOT_UTF8.into(),
        }
    })?;
    let desc = parse_scene_desc(&text, &source)?;
    Scene::from_desc_in(&desc, &name, &source, Some(includes(base_dir)))
}

/// Mesh includes relative to `base_dir`, read by this crate's importers.
fn includes(base_dir: &Path) -> MeshIncludes<'_> {
    MeshIncludes {
        base_dir,
        read: &read_mesh_file,
        read_file: &crate::io::input::read_regular_file,
    }
}

fn missing(path: &Path) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        action: "reading the scene",
        fix: "check the path, or run `radiosity scenes` for the built-in scene names",
        source: std::io::Error::from(std::io::ErrorKind::NotFound),
    }
}
