//! Built-in scenes, compiled into the library so that tests and newcomers need no files.

use super::Scene;
use super::parse_scene;
use crate::error::Result;

/// A scene that ships with the engine.
pub struct BuiltinScene {
    /// Short name, by which [`builtin_scene`] finds it and `radiosity scenes` lists it.
    pub name: &'static str,
    /// What the scene is, in one line.
    pub description: &'static str,
    json: &'static str,
}

/// Every built-in scene, in the order `radiosity scenes` lists them.
pub const BUILTIN_SCENES: &[BuiltinScene] = &[
    BuiltinScene {
        name: "cornell",
        description: "the Cornell box as measured by the Cornell Program of Computer Graphics \
                      (mm), RGB reflectances, a pure emitter of radiance (17, 12, 4)",
        json: include_str!("../../../../scenes/cornell.json"),
    },
    BuiltinScene {
        name: "furnace",
        description: "a closed 1 m cube, every face reflectance 0.5 and emission 1 W/m²: \
                      the exact solution is B = E/(1 − ρ) = 2 W/m² everywhere",
        json: include_str!("../../../../scenes/furnace.json"),
    },
];

/// Loads a built-in scene by name, or `None` if there is no such built-in.
pub fn builtin_scene(name: &str) -> Option<Result<Scene>> {
    BUILTIN_SCENES
        .iter()
        .find(|b| b.name == name)
        .map(|b| parse_scene(b.json, b.name, &format!("built-in scene {:?}", b.name)))
}

/// The built-in Cornell box.
pub fn cornell_box() -> Scene {
    // The shipped file is validated by the test suite, so failing here is a build defect.
    #[allow(clippy::expect_used)]
    builtin_scene("cornell")
        .expect("cornell is built in")
        .expect("the built-in Cornell box is valid")
}
