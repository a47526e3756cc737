//! Real third-party scenes (scenes/third-party/, copied from the project's shared scene
//! collection with their licences): they load, their defects give warnings, and they solve.

#![allow(clippy::unwrap_used)] // tests may panic on failure

mod common;

use common::repo;
use radiosity::io::scene_file::{LoadOptions, load_scene_with};
use radiosity::prelude::*;

fn small() -> PipelineOptions {
    PipelineOptions {
        mesh: MeshOptions {
            target_elements: 300,
            max_element_area: None,
        },
        ..Default::default()
    }
}

#[test]
fn cornell_obj_drops_its_duplicate_faces_and_solves() {
    let scene = load_scene(&repo(
        "scenes/third-party/cornell-box/CornellBox-Original.obj",
    ))
    .unwrap();
    // The short and tall boxes' "Bottom Face" quads repeat a side face with the same winding.
    assert!(
        scene.warnings.iter().any(|w| w.contains("2 duplicate")),
        "{:?}",
        scene.warnings
    );
    let solved = solve_scene(&scene, &small(), Monitor::none()).unwrap();
    assert!(solved.solution().report.residual <= 1e-4);
    // The light is a pure emitter of radiance (17, 12, 4): B = π·L.
    let light = scene
        .surfaces
        .iter()
        .position(|s| s.name.starts_with("light"))
        .unwrap();
    let e = scene
        .material_of(radiosity::scene::SurfaceId(light as u32))
        .emission;
    for (c, l) in [17.0, 12.0, 4.0].into_iter().enumerate() {
        assert!((e[c] - std::f64::consts::PI * l).abs() < 1e-9);
    }
}

#[test]
fn reflectance_of_one_is_clamped_with_a_warning_naming_the_material() {
    let scene = load_scene(&repo(
        "scenes/third-party/cornell-box/CornellBox-Empty-White.obj",
    ))
    .unwrap();
    let clamped: Vec<_> = scene
        .warnings
        .iter()
        .filter(|w| w.contains("clamped"))
        .collect();
    assert!(!clamped.is_empty(), "{:?}", scene.warnings);
    assert!(clamped.iter().all(|w| w.contains("material \"")));
    for m in &scene.materials {
        assert!(
            m.reflectance
                .iter()
                .all(|&r| r <= radiosity::scene::MAX_IMPORTED_REFLECTANCE)
        );
    }
}

#[test]
fn a_model_without_lights_cannot_be_solved_but_has_view_factors() {
    let path = repo("scenes/third-party/living-room/living_room.glb");
    let scene = load_scene(&path).unwrap();
    // 3 537 of its 5 088 triangles have zero area (scenes README).
    assert!(
        scene.warnings.iter().any(|w| w.contains("3537 degenerate")),
        "{:?}",
        scene.warnings
    );
    let err = solve_scene(&scene, &small(), Monitor::none())
        .err()
        .unwrap();
    let text = err.to_string();
    assert!(
        text.contains("no surface emits light") && text.contains("\"emission\""),
        "{text}"
    );
    assert!(prepare(&scene, &small(), Monitor::none()).is_ok());
}

#[test]
fn json_lights_combine_with_an_included_mesh() {
    let scene = load_scene(&repo("scenes/living-room.json")).unwrap();
    let lights = scene
        .surfaces
        .iter()
        .filter(|s| s.name.starts_with("bulb"))
        .count();
    assert_eq!(lights, 2);
    assert!(scene.surfaces.len() > 1000);
    let solved = solve_scene(&scene, &small(), Monitor::none()).unwrap();
    // Energy goes somewhere: the room's surfaces are lit.
    let lit = solved
        .solution()
        .radiosity
        .iter()
        .filter(|b| b[1] > 0.0)
        .count();
    assert!(lit > solved.solution().radiosity.len() / 2);
}

#[test]
fn obj_units_scale_the_geometry() {
    let path = repo("scenes/third-party/cornell-box/CornellBox-Original.obj");
    let metres = load_scene_with(&path, &LoadOptions::default()).unwrap();
    let cm = load_scene_with(
        &path,
        &LoadOptions {
            mesh_units: Some("cm".into()),
            ..Default::default()
        },
    )
    .unwrap();
    let ratio = metres.total_area() / cm.total_area();
    assert!((ratio - 1e4).abs() < 1e-6 * 1e4, "area ratio {ratio}");
    assert!(
        load_scene_with(
            &path,
            &LoadOptions {
                mesh_units: Some("furlong".into()),
                ..Default::default()
            }
        )
        .is_err()
    );
}

#[test]
fn every_shipped_scene_loads_from_the_repository() {
    // Every scene file under scenes/ reads with what the repository holds (the meshes they
    // include are in scenes/third-party/, the conference room's OBJ gzipped).
    let mut names = Vec::new();
    for entry in std::fs::read_dir(repo("scenes")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let scene = load_scene(&path)
                .unwrap_or_else(|e| panic!("{} does not load: {e}", path.display()));
            assert!(!scene.surfaces.is_empty(), "{}", path.display());
            assert!(scene.is_lit(), "{}", path.display());
            names.push(path.file_name().unwrap().to_string_lossy().into_owned());
        }
    }
    names.sort();
    for name in [
        "conference-room.json",
        "living-room.json",
        "zdm2.json",
        "cornell.json",
    ] {
        assert!(
            names.iter().any(|n| n == name),
            "{name} not among {names:?}"
        );
    }
}

#[test]
fn holodeck_loads_with_its_texture_and_warnings() {
    let scene = load_scene_with(
        &repo("scenes/third-party/holodeck/holodeck.obj"),
        &LoadOptions {
            mesh_units: Some("cm".into()),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(scene.textures.len(), 1, "wall.png only");
    assert!(scene.surfaces.iter().any(|s| s.texture.is_some()));
    assert!(
        scene.warnings.iter().any(|w| w.contains("map_Ks")),
        "{:?}",
        scene.warnings
    );
    assert!(scene.has_emitter());
}

#[test]
fn a_model_included_twice_keeps_surface_names_unique() {
    let dir = common::scratch_dir("twice");
    let obj = repo("scenes/third-party/cornell-box/CornellBox-Original.obj");
    let mtl = repo("scenes/third-party/cornell-box/CornellBox-Original.mtl");
    std::fs::copy(&obj, dir.join("box.obj")).unwrap();
    std::fs::copy(&mtl, dir.join("CornellBox-Original.mtl")).unwrap();
    let scene_json = r#"{"materials": {}, "meshes": [
        {"mesh": "box.obj"},
        {"mesh": "box.obj", "transform": {"translate": [5, 0, 0]}}]}"#;
    std::fs::write(dir.join("two.json"), scene_json).unwrap();
    let scene = load_scene(&dir.join("two.json")).unwrap();
    let mut names: Vec<&str> = scene.surfaces.iter().map(|s| s.name.as_str()).collect();
    let count = names.len();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), count, "duplicate surface names");
    assert!(names.iter().any(|n| n.ends_with("~2")));
}

#[test]
fn a_concave_non_planar_face_is_triangulated_inside_its_outline() {
    // An L-shaped hexagon with one corner lifted out of the plane: split by ear clipping in
    // its best-fit plane, its triangles cover the L (area 3 when flat) and face +z.
    let dir = common::scratch_dir("ell");
    let obj = "v 2 1 0\nv 1 1 0.3\nv 1 2 0\nv 0 2 0\nv 0 0 0\nv 2 0 0\nf 1 2 3 4 5 6\n";
    std::fs::write(dir.join("ell.obj"), obj).unwrap();
    let scene = load_scene(&dir.join("ell.obj")).unwrap();
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("split 1 non-planar")),
        "{:?}",
        scene.warnings
    );
    assert_eq!(scene.surfaces.len(), 4);
    let area = scene.total_area();
    // (A fan from the first vertex would cover 4 in projection, one triangle facing down.)
    assert!(area > 3.0 && area < 3.3, "area {area}");
    assert!(
        scene.surfaces.iter().all(|s| s.polygon.normal.z > 0.5),
        "every triangle faces up"
    );
}

#[test]
fn gltf_double_sided_materials_give_two_sided_surfaces() {
    let dir = common::scratch_dir("double");
    let floats: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
    for (double, expected) in [(true, true), (false, false)] {
        let gltf = serde_json::json!({
            "asset": {"version": "2.0"},
            "scenes": [{"nodes": [0]}], "scene": 0,
            "nodes": [{"mesh": 0, "name": "leaf"}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
            "materials": [{"name": "paper", "doubleSided": double,
                           "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0}}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                           "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]}],
            "bufferViews": [{"buffer": 0, "byteLength": 36}],
            "buffers": [{"byteLength": 36, "uri": format!("data:application/octet-stream;base64,{}", common::base64(&bytes))}],
        });
        let path = dir.join(format!("leaf-{double}.gltf"));
        std::fs::write(&path, gltf.to_string()).unwrap();
        let scene = load_scene(&path).unwrap();
        assert_eq!(scene.surfaces.len(), 1);
        assert_eq!(
            scene.surfaces[0].two_sided, expected,
            "doubleSided {double}"
        );
    }
}
