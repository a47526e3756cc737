//! `radiosity scenes`: the built-in scenes.

use anyhow::Result;
use radiosity::scene::builtin::BUILTIN_SCENES;
use std::io::Write;

pub fn run() -> Result<()> {
    let mut out = std::io::stdout().lock();
    for scene in BUILTIN_SCENES {
        writeln!(out, "{:<10} {}", scene.name, scene.description)?;
    }
    Ok(())
}
