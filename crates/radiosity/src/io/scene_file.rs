//! Reading scene files (JSON) into validated [`Scene`]s.

use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::scene::desc::SceneDesc;
use std::path::Path;

/// Parses scene JSON. `name` is the scene's short name, `source` names it in messages.
pub fn parse_scene(json: &str, name: &str, source: &str) -> Result<Scene> {
    let desc = parse_scene_desc(json, source)?;
    Scene::from_desc(&desc, name, source)
}

/// Parses scene JSON into plain data without validating it.
pub fn parse_scene_desc(json: &str, source: &str) -> Result<SceneDesc> {
    serde_json::from_str(json).map_err(|e| Error::Parse {
        file: source.to_string(),
        line: e.line(),
        column: e.column(),
        message: strip_position(&e.to_string()),
    })
}

/// serde_json appends " at line L column C"; the error already carries both.
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(at) => message[..at].to_string(),
        None => message.to_string(),
    }
}

/// Reads and validates a scene file.
pub fn load_scene(path: &Path) -> Result<Scene> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        action: "reading the scene",
        fix: "check the path, or run `radiosity scenes` for the built-in scene names",
        source,
    })?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    parse_scene(&text, &name, &path.display().to_string())
}
