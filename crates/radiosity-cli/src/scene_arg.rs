//! Turning the SCENE argument into a scene: a file path, or a built-in scene's name.

use anyhow::{Result, bail};
use radiosity::io::scene_file::load_scene;
use radiosity::scene::Scene;
use radiosity::scene::builtin::{BUILTIN_SCENES, builtin_scene};
use std::path::Path;

pub fn load(argument: &str) -> Result<Scene> {
    let path = Path::new(argument);
    if path.exists() {
        return Ok(load_scene(path)?);
    }
    if let Some(scene) = builtin_scene(argument) {
        return Ok(scene?);
    }
    let names: Vec<&str> = BUILTIN_SCENES.iter().map(|b| b.name).collect();
    if path.extension().is_some() || argument.contains(std::path::MAIN_SEPARATOR) {
        bail!(
            "{argument}: no such file. Fix: check the path, or name a built-in scene ({})",
            names.join(", ")
        );
    }
    bail!(
        "{argument:?} is neither a file nor a built-in scene. Fix: give a scene file's path or one of: {}",
        names.join(", ")
    )
}
