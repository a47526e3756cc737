//! `radiosity export --html DIR`: the viewer's page as static files, the model beside it as
//! `DIR/model.glb`. Written whole or not at all: into a fresh folder beside DIR, renamed into
//! place once complete (an earlier export there is moved aside first, and removed after).

use super::assets;
use anyhow::{Result, bail};
use std::fs;
use std::path::{Path, PathBuf};

/// Refuses a DIR that is a file, or a non-empty folder that is not an earlier viewer export:
/// checked before the solve, and again when writing.
pub fn check_target(dir: &Path) -> Result<()> {
    let Ok(metadata) = fs::symlink_metadata(dir) else {
        return Ok(());
    };
    if !metadata.is_dir() {
        bail!(
            "{}: --html names a file, not a folder. Fix: give a folder to write the page into \
             (it is created if missing)",
            dir.display()
        );
    }
    let mut entries = fs::read_dir(dir).map_err(|e| {
        anyhow::anyhow!(
            "{}: could not read the folder for --html: {e}. Fix: check its permissions",
            dir.display()
        )
    })?;
    if entries.next().is_none() || is_viewer_export(dir) {
        return Ok(());
    }
    bail!(
        "{}: the folder is not empty and is not an earlier `radiosity export --html` (no \
         index.html and model.glb in it), so it is left alone. Fix: give a new or empty folder, \
         or remove this one",
        dir.display()
    )
}

/// A folder an earlier `--html` export wrote: the page's index.html and a binary glTF model.
fn is_viewer_export(dir: &Path) -> bool {
    let model = fs::read(dir.join("model.glb")).ok();
    dir.join("index.html").is_file() && model.is_some_and(|m| m.starts_with(b"glTF"))
}

/// Writes the page and `model` into `dir`; returns the number of files.
pub fn write(dir: &Path, model: &[u8]) -> Result<usize> {
    check_target(dir)?;
    let (parent, name) = split(dir)?;
    let staging = unique_beside(&parent, &name, "new")?;
    let written = fill(&staging, model).and_then(|count| {
        replace(dir, &staging, &parent, &name)?;
        Ok(count)
    });
    if written.is_err() {
        let _ = fs::remove_dir_all(&staging);
    }
    written
}

fn split(dir: &Path) -> Result<(PathBuf, String)> {
    let Some(name) = dir.file_name() else {
        bail!(
            "{}: --html needs a folder name to write into. Fix: name a folder (e.g. viewer)",
            dir.display()
        );
    };
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((parent, name.to_string_lossy().into_owned()))
}

/// Creates a new folder `.<name>.<what>-<pid>-<n>` in `parent`.
fn unique_beside(parent: &Path, name: &str, what: &str) -> Result<PathBuf> {
    for n in 0..1000 {
        let path = parent.join(format!(".{name}.{what}-{}-{n}", std::process::id()));
        match fs::create_dir(&path) {
            Ok(()) => return Ok(path),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => bail!(
                "{}: could not create a folder to write the page in: {e}. Fix: check that the \
                 folder exists and can be written",
                parent.display()
            ),
        }
    }
    bail!(
        "{}: could not find a free name for a temporary folder. Fix: remove the .{name}.* \
         folders there",
        parent.display()
    )
}

fn fill(staging: &Path, model: &[u8]) -> Result<usize> {
    let mut count = 0;
    let files = assets::table()
        .iter()
        .map(|(path, bytes)| (path.as_str(), *bytes))
        .chain(std::iter::once(("model.glb", model)));
    for (path, bytes) in files {
        let target = staging.join(path);
        let written = target
            .parent()
            .map_or(Ok(()), fs::create_dir_all)
            .and_then(|()| fs::write(&target, bytes));
        if let Err(e) = written {
            bail!(
                "{}: could not write the page: {e}. Fix: check the free space and permissions \
                 there",
                target.display()
            );
        }
        count += 1;
    }
    Ok(count)
}

/// Puts `staging` in place of `dir`: an earlier export is moved aside, then removed.
fn replace(dir: &Path, staging: &Path, parent: &Path, name: &str) -> Result<()> {
    let old = if dir.exists() {
        let old = unique_beside(parent, name, "old")?;
        fs::remove_dir(&old)?;
        if let Err(e) = fs::rename(dir, &old) {
            bail!(
                "{}: could not move the earlier export aside: {e}. Fix: check the permissions of \
                 the folder",
                dir.display()
            );
        }
        Some(old)
    } else {
        None
    };
    if let Err(e) = fs::rename(staging, dir) {
        if let Some(old) = &old {
            let _ = fs::rename(old, dir);
        }
        bail!(
            "{}: could not move the page into place: {e}. Fix: check the permissions of the \
             folder",
            dir.display()
        );
    }
    if let Some(old) = old {
        let _ = fs::remove_dir_all(old);
    }
    Ok(())
}
