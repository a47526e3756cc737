//! Helpers shared by the integration tests.
#![allow(dead_code)]
#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

use radiosity::formfactor::surfaces::{SurfaceViewFactors, surface_view_factors};
use radiosity::prelude::*;
use radiosity::scene::desc::SceneDesc;
use std::path::{Path, PathBuf};

/// A path inside the repository, from its root (`scenes/cornell.json`).
pub fn repo(path: &str) -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join(path)
}

/// A fresh directory under the system temp dir (a [`tempfile::TempDir`]), removed when
/// dropped, also when the test fails. It dereferences to its [`Path`].
pub struct Scratch(tempfile::TempDir);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        self.0.path()
    }
}

/// A [`Scratch`] directory named after the test (`name`) for easier debugging.
pub fn scratch_dir(name: &str) -> Scratch {
    Scratch(
        tempfile::Builder::new()
            .prefix(&format!("radiosity-test-{name}-"))
            .tempdir()
            .expect("create a temporary directory"),
    )
}

pub fn scene(desc: &SceneDesc) -> Scene {
    Scene::from_desc(desc, "test", "test scene").expect("test scenes are valid")
}

pub fn view_factors(
    desc: &SceneDesc,
    elements: usize,
    options: &FormFactorOptions,
) -> SurfaceViewFactors {
    let scene = scene(desc);
    let mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: elements,
            max_element_area: None,
        },
    )
    .expect("meshing");
    let rays = RayCaster::new(&mesh);
    let ff =
        compute_form_factors(&scene, &mesh, &rays, options, Monitor::none()).expect("form factors");
    surface_view_factors(&scene, &mesh, &ff)
}

pub fn relative_error(value: f64, exact: f64) -> f64 {
    (value - exact).abs() / exact.abs()
}

/// Standard base64 (RFC 4648) with padding, for data: URIs in hand-made glTF files.
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}
