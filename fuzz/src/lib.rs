//! What the fuzz targets share: a scratch folder in RAM for the readers that take a path, and
//! the cheap step past parsing (meshing a scene at a small element count).
//!
//! Each target in `src/bin/` hands AFL's input to the library's public entry points, the same
//! ones the `radiosity` program calls, and ignores the `Result`: an `Err` is the right answer
//! to most inputs; only a panic (AFL sees an abort), a hang or running out of memory is a finding.

use std::path::{Path, PathBuf};

use radiosity::mesh::{Mesh, MeshOptions};
use radiosity::scene::Scene;

/// The element count a scene is meshed at: small, so that an execution stays fast.
pub const MESH_ELEMENTS: usize = 64;

/// Scenes whose estimate is above this many elements (many surfaces, each at least one
/// element) are not meshed: that is slow, not a defect.
pub const MESH_ELEMENT_LIMIT: usize = 20_000;

/// A folder of this process's own in a RAM-backed file system (`/dev/shm` where it exists),
/// where the target writes the input under the file name a reader expects.
pub struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    /// The folder for `target`, created if needed. It is named after the process that AFL
    /// started (the fork server: the parent of the process that runs the inputs), so that
    /// parallel fuzzers do not share one, and a campaign reuses its own.
    pub fn new(target: &str) -> Scratch {
        let root = if Path::new("/dev/shm").is_dir() {
            PathBuf::from("/dev/shm")
        } else {
            std::env::temp_dir()
        };
        let dir = root.join(format!(
            "radiosity-fuzz-{target}-{}",
            std::os::unix::process::parent_id()
        ));
        if let Err(e) = std::fs::create_dir_all(&dir) {
            // Not the library's fault: stop the campaign rather than report a false crash.
            eprintln!("cannot create the scratch folder {}: {e}", dir.display());
            std::process::exit(2);
        }
        Scratch { dir }
    }

    /// Writes `bytes` to the file `name` in the folder and returns its path.
    pub fn write(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let path = self.dir.join(name);
        if let Err(e) = std::fs::write(&path, bytes) {
            eprintln!("cannot write {}: {e}", path.display());
            std::process::exit(2);
        }
        path
    }
}

/// Meshes `scene` at [`MESH_ELEMENTS`] elements, as `radiosity solve` does before computing
/// form factors (unless the estimate is above [`MESH_ELEMENT_LIMIT`]).
pub fn mesh_small(scene: &Scene) {
    let options = MeshOptions {
        target_elements: MESH_ELEMENTS,
        max_element_area: None,
    };
    match options.estimated_elements(scene) {
        Ok(n) if n <= MESH_ELEMENT_LIMIT => {
            let _ = Mesh::build(scene, &options);
        }
        _ => {}
    }
}

/// Splits an input of the `obj_mtl` target into the OBJ's bytes and the MTL's bytes, at the
/// first [`OBJ_MTL_SEPARATOR`] (no MTL without one).
pub fn split_obj_mtl(data: &[u8]) -> (&[u8], &[u8]) {
    let sep = OBJ_MTL_SEPARATOR.as_bytes();
    match data.windows(sep.len()).position(|w| w == sep) {
        Some(at) => (&data[..at], &data[at + sep.len()..]),
        None => (data, &[]),
    }
}

/// Between the OBJ and the MTL in an input of the `obj_mtl` target (an OBJ comment line).
pub const OBJ_MTL_SEPARATOR: &str = "\n#--- input.mtl ---\n";
