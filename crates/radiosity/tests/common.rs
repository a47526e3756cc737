//! Helpers shared by the integration tests.
#![allow(dead_code)]
#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

use radiosity::formfactor::surfaces::{SurfaceViewFactors, surface_view_factors};
use radiosity::prelude::*;
use radiosity::scene::desc::SceneDesc;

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
