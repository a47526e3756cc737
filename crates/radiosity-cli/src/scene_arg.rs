//! Turning the SCENE argument into a scene: a file path, or a built-in scene's name.

use crate::args::MeshArgs;
use anyhow::{Result, bail};
use radiosity::io::scene_file::{LoadOptions, load_scene_with};
use radiosity::scene::Scene;
use radiosity::scene::builtin::{BUILTIN_SCENES, builtin_scene};
use std::path::Path;

/// Refuses any of `outputs` that is the scene file `argument` names (a built-in scene's
/// name is no file, so nothing is refused for it): before the work, so that the scene survives.
pub fn refuse_outputs_onto<'a>(
    argument: &str,
    outputs: impl IntoIterator<Item = &'a std::path::PathBuf>,
) -> Result<()> {
    for output in outputs {
        if crate::commands::is_stdout(output) {
            continue;
        }
        radiosity::io::atomic::refuse_overwriting_input(output, Path::new(argument), "scene")?;
    }
    Ok(())
}

/// Loads the scene and prints its warnings (unless `--quiet`).
pub fn load(argument: &str, args: &MeshArgs) -> Result<Scene> {
    let scene = load_quietly(argument, args)?;
    if !args.quiet {
        for warning in &scene.warnings {
            eprintln!("warning: {warning}");
        }
    }
    Ok(scene)
}

fn load_quietly(argument: &str, args: &MeshArgs) -> Result<Scene> {
    let path = Path::new(argument);
    let options = LoadOptions {
        mesh_units: args.units.clone(),
        allow_outside_paths: args.allow_outside_paths,
    };
    if path.exists() || radiosity::io::import::MeshFormat::of(path).is_some() {
        return Ok(load_scene_with(path, &options)?);
    }
    if let Some(scene) = builtin_scene(argument) {
        if let Some(units) = &args.units {
            bail!(
                "--units {units} is the length unit of a mesh file given as the scene, but \
                 {argument:?} is a built-in scene (in metres). Fix: leave out --units"
            );
        }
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
