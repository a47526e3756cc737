//! The OBJ/MTL importer on the third-party Cornell box, on small files written for these tests,
//! on the holodeck (`scenes/third-party/holodeck/`), on gzipped files and on broken input.
#![allow(clippy::unwrap_used)] // tests may panic on failure

mod common;

use std::path::Path;

use common::{Scratch, scratch_dir};
use radiosity::sampling::rng::Pcg32;

use radiosity::Error;
use radiosity::io::import::obj::read_obj;
use radiosity::io::import::{ImportedPolygon, MeshDesc, MeshFormat, read_mesh_file};

const CORNELL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../scenes/third-party/cornell-box/CornellBox-Original.obj"
);
const CORNELL_WHITE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../scenes/third-party/cornell-box/CornellBox-Empty-White.obj"
);
const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/obj");
const HOLODECK: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../scenes/third-party/holodeck/holodeck.obj"
);

/// Newell's normal: twice the vector area of a planar polygon, pointing to its front.
fn vector_area(vertices: &[[f64; 3]]) -> [f64; 3] {
    let mut n = [0.0; 3];
    for (i, a) in vertices.iter().enumerate() {
        let b = vertices[(i + 1) % vertices.len()];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    n.map(|c| c / 2.0)
}

fn area(polygon: &ImportedPolygon) -> f64 {
    let n = vector_area(&polygon.vertices);
    (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
}

/// The unit normal of a polygon (its front side, by the winding).
fn normal(polygon: &ImportedPolygon) -> [f64; 3] {
    let n = vector_area(&polygon.vertices);
    let length = area(polygon);
    n.map(|c| c / length)
}

fn material<'a>(mesh: &'a MeshDesc, name: &str) -> &'a radiosity::io::import::ImportedMaterial {
    mesh.materials
        .iter()
        .find(|m| m.name == name)
        .unwrap_or_else(|| panic!("no material {name:?} in {:?}", mesh.materials))
}

fn assert_close(value: f64, expected: f64, tolerance: f64, what: &str) {
    assert!(
        (value - expected).abs() <= tolerance,
        "{what}: {value} vs {expected} (tolerance {tolerance})"
    );
}

/// Total area of the faces of an OBJ file, computed straight from its `v` and `f` lines
/// (relative and absolute indices), independently of the importer.
fn area_from_text(text: &str) -> f64 {
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut total = 0.0;
    for line in text.lines() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let v: Vec<f64> = words.take(3).map(|w| w.parse().unwrap()).collect();
                vertices.push([v[0], v[1], v[2]]);
            }
            Some("f") => {
                let corners: Vec<[f64; 3]> = words
                    .map(|w| {
                        let i: isize = w.split('/').next().unwrap().parse().unwrap();
                        let i = if i < 0 {
                            vertices.len() as isize + i
                        } else {
                            i - 1
                        };
                        vertices[i as usize]
                    })
                    .collect();
                let n = vector_area(&corners);
                total += (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            }
            _ => {}
        }
    }
    total
}

#[test]
fn cornell_box_original() {
    let mesh = read_obj(Path::new(CORNELL)).unwrap();
    assert!(mesh.source.ends_with("CornellBox-Original.obj"));
    assert_eq!(mesh.warnings, Vec::<String>::new());

    // 18 quads stay 18 polygons: the importer keeps faces whole (no triangulation). Triangulated,
    // they are the README's 36 triangles.
    assert_eq!(mesh.polygons.len(), 18);
    assert!(mesh.polygons.iter().all(|p| p.vertices.len() == 4));
    let triangles: usize = mesh.polygons.iter().map(|p| p.vertices.len() - 2).sum();
    assert_eq!(triangles, 36);
    assert!(mesh.polygons.iter().all(|p| p.uvs.is_none()));
    assert!(mesh.textures.is_empty());

    // The floor is a trapezoid in y = 0: edges of 2.01 (z = 0.99) and 1.99 (z = -1.04), 2.03
    // apart: area (2.01 + 1.99) / 2 * 2.03 = 4.06. Counter-clockwise seen from above: faces +y.
    let floor = &mesh.polygons[0];
    assert_eq!(floor.group, "floor");
    assert_eq!(mesh.materials[floor.material].name, "floor");
    assert_close(area(floor), 4.06, 1e-6, "floor area");
    let n = normal(floor);
    assert_close(n[1], 1.0, 1e-9, "floor normal y");
    // Positions are parsed as f64: exactly the file's decimal numbers.
    assert_eq!(floor.vertices[0], [-1.01, 0.0, 0.99]);

    // The light: 0.47 x 0.38 at y = 1.98, facing down, with its own material.
    let light = mesh.polygons.last().unwrap();
    assert_eq!(light.group, "light");
    assert_close(area(light), 0.47 * 0.38, 1e-6, "light area");
    assert_close(normal(light)[1], -1.0, 1e-9, "light normal y");
    assert!(light.vertices.iter().all(|v| (v[1] - 1.98).abs() < 1e-6));

    // All 18 faces, computed from the file's text without the importer.
    let text = std::fs::read_to_string(CORNELL).unwrap();
    let expected = area_from_text(&text);
    let total: f64 = mesh.polygons.iter().map(area).sum();
    assert_close(total, expected, 1e-5, "total area");
    // 5 walls of about 4 m² each, 2 boxes, the light.
    assert!((20.0..30.0).contains(&total), "{total}");

    // Materials: the 8 of the MTL, in its order, with the values as written.
    let names: Vec<&str> = mesh.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "leftWall",
            "rightWall",
            "floor",
            "ceiling",
            "backWall",
            "shortBox",
            "tallBox",
            "light"
        ]
    );
    assert_eq!(material(&mesh, "leftWall").reflectance, [0.63, 0.065, 0.05]);
    assert_eq!(
        material(&mesh, "rightWall").reflectance,
        [0.14, 0.45, 0.091]
    );
    assert_eq!(material(&mesh, "leftWall").emitted_radiance, [0.0; 3]);
    let light_material = material(&mesh, "light");
    assert_eq!(light_material.emitted_radiance, [17.0, 12.0, 4.0]);
    assert_eq!(light_material.reflectance, [0.78; 3]);
    assert_eq!(mesh.materials[light.material].name, "light");
    assert!(
        mesh.materials
            .iter()
            .all(|m| m.reflectance_texture.is_none())
    );

    // Groups: the file puts `g shortBox` and `g tallBox` after those boxes' faces, so the short
    // box's faces belong to the group `leftWall` (named apart by their material) and the tall
    // box's to `shortBox`. The importer reports the file as it is.
    let groups: Vec<&str> = mesh.polygons.iter().map(|p| p.group.as_str()).collect();
    let mut expected_groups = vec!["floor", "ceiling", "backWall", "rightWall", "leftWall"];
    expected_groups.extend(["leftWall/shortBox"; 6]);
    expected_groups.extend(["shortBox"; 6]);
    expected_groups.push("light");
    assert_eq!(groups, expected_groups);
    for p in &mesh.polygons[5..11] {
        assert_eq!(mesh.materials[p.material].name, "shortBox");
    }
    for p in &mesh.polygons[11..17] {
        assert_eq!(mesh.materials[p.material].name, "tallBox");
    }

    // The known defect is kept for the clean-up stage: the short box's "Bottom Face" indexes
    // the right face's vertices, so polygons 8 and 10 are the same quad.
    assert_eq!(mesh.polygons[8].vertices, mesh.polygons[10].vertices);
}

#[test]
fn cornell_box_empty_white_keeps_reflectance_one() {
    let mesh = read_obj(Path::new(CORNELL_WHITE)).unwrap();
    assert_eq!(mesh.warnings, Vec::<String>::new());
    assert_eq!(mesh.polygons.len(), 6);
    assert_eq!(mesh.materials.len(), 6);
    for name in ["leftWall", "rightWall", "floor", "ceiling", "backWall"] {
        // Not clamped here: the scene builder clamps, with a warning.
        assert_eq!(material(&mesh, name).reflectance, [1.0; 3], "{name}");
    }
    assert_eq!(material(&mesh, "light").emitted_radiance, [10.0; 3]);
    assert_eq!(material(&mesh, "light").reflectance, [0.78; 3]);
}

/// Writes a 2x2 sRGB PNG: top row (188, 188, 188), (255, 0, 0); bottom row (0, 0, 0),
/// (0, 128, 255).
fn write_checker(path: &Path) {
    let pixels = vec![188, 188, 188, 255, 0, 0, 0, 0, 0, 0, 128, 255];
    let image = image::RgbImage::from_raw(2, 2, pixels).unwrap();
    image.save(path).unwrap();
}

/// Copies the test OBJ and MTL to a scratch directory, with the texture if asked.
fn textured_copy(name: &str, with_texture: bool) -> Scratch {
    let dir = scratch_dir(name);
    for file in ["textured.obj", "textured.mtl"] {
        std::fs::copy(Path::new(DATA).join(file), dir.join(file)).unwrap();
    }
    if with_texture {
        write_checker(&dir.join("checker.png"));
    }
    dir
}

#[test]
fn polygons_uvs_materials_and_texture() {
    let dir = textured_copy("textured", true);
    let mesh = read_obj(&dir.join("textured.obj")).unwrap();

    // A triangle, two quads, a pentagon and a triangle, in file order.
    let sizes: Vec<usize> = mesh.polygons.iter().map(|p| p.vertices.len()).collect();
    assert_eq!(sizes, [3, 4, 4, 5, 3]);
    let groups: Vec<&str> = mesh.polygons.iter().map(|p| p.group.as_str()).collect();
    assert_eq!(groups, ["loose", "panel", "panel", "panel/lamp", "ghost"]);
    let materials: Vec<&str> = mesh
        .polygons
        .iter()
        .map(|p| mesh.materials[p.material].name.as_str())
        .collect();
    assert_eq!(
        materials,
        ["default", "checker", "checker", "lamp", "ghost"]
    );

    // Positions and winding as in the file.
    let quad = &mesh.polygons[1];
    assert_eq!(
        quad.vertices,
        [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [0.0, 1.0, 0.0]
        ]
    );
    assert_close(area(quad), 2.0, 1e-12, "quad area");
    assert_close(normal(quad)[2], 1.0, 1e-12, "quad faces +z");
    assert_close(area(&mesh.polygons[0]), 1.0, 1e-12, "triangle area");
    let pentagon = &mesh.polygons[3];
    assert_eq!(pentagon.vertices[2], [0.5, 1.5, 1.0]);
    assert_close(area(pentagon), 1.25, 1e-12, "pentagon area");
    assert_close(normal(pentagon)[2], -1.0, 1e-12, "pentagon faces -z");

    // UVs: only the face whose every corner has one; OBJ convention kept (v up).
    assert_eq!(
        quad.uvs.as_deref(),
        Some(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]][..])
    );
    assert_eq!(mesh.polygons[2].uvs, None, "corner 2 has no vt");
    // The second quad repeats the first: duplicates are kept for the clean-up stage.
    assert_eq!(mesh.polygons[2].vertices, quad.vertices);
    assert_eq!(mesh.polygons[0].uvs, None);
    assert_eq!(pentagon.uvs, None);

    // Materials: the library's three, then the undefined one, then the default.
    let names: Vec<&str> = mesh.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["checker", "lamp", "grey", "ghost", "default"]);
    let checker = material(&mesh, "checker");
    assert_eq!(checker.reflectance, [1.0; 3]);
    assert_eq!(checker.emitted_radiance, [0.0; 3]);
    let lamp = material(&mesh, "lamp");
    assert_eq!(lamp.reflectance, [0.8; 3], "no Kd: 0.8");
    assert_eq!(lamp.emitted_radiance, [5.0; 3], "`Ke 5` is grey");
    assert_eq!(lamp.reflectance_texture, None);
    assert_eq!(material(&mesh, "grey").reflectance, [0.5; 3]);
    assert_eq!(material(&mesh, "ghost").reflectance, [0.8; 3]);
    assert_eq!(material(&mesh, "default").reflectance, [0.8; 3]);

    // The texture, decoded from sRGB to linear, row-major from the top-left.
    assert_eq!(mesh.textures.len(), 1);
    assert_eq!(checker.reflectance_texture, Some(0));
    let texture = &mesh.textures[0];
    assert_eq!((texture.width, texture.height), (2, 2));
    assert!(
        texture.source.ends_with("checker.png"),
        "{}",
        texture.source
    );
    let p = &texture.pixels;
    // sRGB 188 is linear 0.5029 (mid grey); 128 is 0.2159.
    assert!((p[0][0] - 0.5029).abs() < 1e-3, "{:?}", p[0]);
    assert_eq!(p[0][0], p[0][2]);
    assert_eq!(p[1], [1.0, 0.0, 0.0]);
    assert_eq!(p[2], [0.0, 0.0, 0.0]);
    assert!((p[3][1] - 0.2159).abs() < 1e-3, "{:?}", p[3]);
    assert_eq!(p[3][2], 1.0);

    // Warnings, each a sentence naming its file.
    let w = &mesh.warnings;
    let find = |needles: &[&str]| {
        w.iter()
            .find(|m| needles.iter().all(|n| m.contains(n)))
            .unwrap_or_else(|| panic!("no warning with {needles:?} in {w:#?}"))
    };
    assert!(find(&["map_Kd options -s 1 1 1", "\"checker\""]).contains("textured.mtl:4"));
    // map_Ke is read like map_Kd: its options are ignored, and lamp.png is missing.
    assert!(find(&["map_Ke options -mm 0 0.5", "\"lamp\""]).contains("textured.mtl:8"));
    assert!(find(&["map_Ke texture", "lamp.png", "\"lamp\""]).contains("its Ke alone"));
    assert_eq!(lamp.emission_texture, None);
    find(&["map_Ks", "\"lamp\""]);
    find(&["bump", "-bm 0.5", "\"lamp\""]);
    find(&["textured.mtl:14", "\"grey\"", "Kd", "three"]);
    find(&["textured.obj", "\"ghost\" (1 face)", "not defined"]);
    find(&["textured.obj", "1 face of \"loose\" has no material", "0.8"]);
    assert_eq!(w.len(), 8, "{w:#?}");
    assert!(w.iter().all(|m| m.ends_with('.')), "{w:#?}");
    assert!(!w.iter().any(|m| m.contains("checker.png")), "{w:#?}");
}

#[test]
fn missing_texture_is_a_warning_naming_material_and_path() {
    // In tests/data/obj the texture does not exist.
    let mesh = read_obj(&Path::new(DATA).join("textured.obj")).unwrap();
    assert!(mesh.textures.is_empty());
    let checker = material(&mesh, "checker");
    assert_eq!(checker.reflectance_texture, None);
    assert_eq!(checker.reflectance, [1.0; 3]);
    let warning = mesh
        .warnings
        .iter()
        .find(|w| w.contains("checker.png"))
        .unwrap_or_else(|| panic!("{:#?}", mesh.warnings));
    assert!(warning.contains("material \"checker\""), "{warning}");
    assert!(warning.contains("textured.mtl"), "{warning}");
    assert!(warning.contains("map_Kd"), "{warning}");
    assert_eq!(mesh.polygons.len(), 5);

    // An unreadable texture (not an image) is a warning too.
    let dir = textured_copy("bad-texture", false);
    std::fs::write(dir.join("checker.png"), b"not a png").unwrap();
    let mesh = read_obj(&dir.join("textured.obj")).unwrap();
    assert!(mesh.textures.is_empty());
    assert!(
        mesh.warnings
            .iter()
            .any(|w| w.contains("checker.png") && w.contains("\"checker\"")),
        "{:#?}",
        mesh.warnings
    );
}

#[test]
fn missing_library_and_undefined_materials_are_warnings() {
    let dir = scratch_dir("no-mtl");
    let path = dir.join("lonely.obj");
    std::fs::write(
        &path,
        "mtllib nowhere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\nusemtl blue\n\
         f 1 2 3\nf 3 2 1\n",
    )
    .unwrap();
    let mesh = read_obj(&path).unwrap();
    assert_eq!(mesh.polygons.len(), 3);
    let names: Vec<&str> = mesh.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["red", "blue"]);
    assert!(mesh.materials.iter().all(|m| m.reflectance == [0.8; 3]));
    assert_eq!(mesh.warnings.len(), 2, "{:#?}", mesh.warnings);
    assert!(
        mesh.warnings[0].contains("nowhere.mtl"),
        "{}",
        mesh.warnings[0]
    );
    assert!(
        mesh.warnings[1].contains("\"red\" (1 face), \"blue\" (2 faces)"),
        "{}",
        mesh.warnings[1]
    );
    // Faces before any g get the file stem as group.
    assert!(mesh.polygons.iter().all(|p| p.group.starts_with("lonely")));
    assert_eq!(mesh.polygons[0].group, "lonely");
    assert_eq!(mesh.polygons[1].group, "lonely/blue");
}

#[test]
fn holodeck() {
    let path = Path::new(HOLODECK);
    let mesh = read_obj(path).unwrap();
    let quads = mesh
        .polygons
        .iter()
        .filter(|p| p.vertices.len() == 4)
        .count();
    let triangles = mesh
        .polygons
        .iter()
        .filter(|p| p.vertices.len() == 3)
        .count();
    assert_eq!((quads, triangles), (1906, 203));
    assert_eq!(mesh.polygons.len(), 2109);
    assert_eq!(mesh.materials.len(), 7);

    let light = material(&mesh, "light");
    assert_eq!(light.emitted_radiance, [1.0; 3]);
    assert_eq!(light.reflectance, [0.8314, 0.8471, 0.5608]);
    let screens = material(&mesh, "screens");
    assert_eq!(screens.emitted_radiance, [1.0; 3]);
    assert_eq!(screens.reflectance, [0.0; 3]);
    let walls = material(&mesh, "holodeckwirefrane");
    assert_eq!(walls.reflectance, [0.1; 3]);

    // The light is one quad of about 67 x 89 facing down; the screens three quads.
    let lights: Vec<&ImportedPolygon> = mesh
        .polygons
        .iter()
        .filter(|p| mesh.materials[p.material].name == "light")
        .collect();
    assert_eq!(lights.len(), 1);
    assert_eq!(lights[0].vertices.len(), 4);
    assert!(
        (5000.0..7000.0).contains(&area(lights[0])),
        "{}",
        area(lights[0])
    );
    assert!(normal(lights[0])[1] < -0.99);
    let screens: Vec<usize> = mesh
        .polygons
        .iter()
        .filter(|p| mesh.materials[p.material].name == "screens")
        .map(|p| p.vertices.len())
        .collect();
    assert_eq!(screens, [4, 4, 4], "3 quads: the README's 6 triangles");

    // map_Kd wall.png is read (512 x 512); map_Ks is not, and map_Ke's screen.png is missing.
    assert_eq!(mesh.textures.len(), 1);
    assert_eq!(
        (mesh.textures[0].width, mesh.textures[0].height),
        (512, 512)
    );
    assert!(mesh.textures[0].source.ends_with("wall.png"));
    assert_eq!(walls.reflectance_texture, Some(0));
    let textured = mesh
        .polygons
        .iter()
        .filter(|p| {
            p.material
                == mesh
                    .materials
                    .iter()
                    .position(|m| m.name == "holodeckwirefrane")
                    .unwrap()
        })
        .collect::<Vec<_>>();
    assert!(!textured.is_empty());
    assert!(textured.iter().all(|p| p.uvs.is_some()));
    let w = &mesh.warnings;
    assert!(
        w.iter()
            .any(|m| m.contains("map_Ke options -mm 0 0.4") && m.contains("\"screens\"")),
        "{w:#?}"
    );
    assert!(
        w.iter()
            .any(|m| m.contains("map_Ks") && m.contains("\"holodeckwirefrane\"")),
        "{w:#?}"
    );
    assert!(
        w.iter()
            .any(|m| m.contains("map_Ke texture") && m.contains("screen.png")),
        "{w:#?}"
    );
    assert_eq!(w.len(), 3, "{w:#?}");
    assert!(w.iter().all(|m| m.contains("holodeck.mtl")));
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let path = Path::new("/nonexistent-radiosity-dir/missing.obj");
    match read_obj(path) {
        Err(Error::Io {
            path: p,
            action,
            fix,
            ..
        }) => {
            assert_eq!(p, path);
            assert_eq!(action, "reading the OBJ file");
            assert!(fix.contains("check the path"), "{fix}");
        }
        other => panic!("expected Error::Io, got {other:?}"),
    }
    let message = read_obj(path).unwrap_err().to_string();
    assert!(message.contains("missing.obj"), "{message}");
}

/// Writes `text` to a file and reads it.
fn read_text(dir: &Path, name: &str, text: &[u8]) -> radiosity::Result<MeshDesc> {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    read_obj(&path)
}

#[test]
fn malformed_files_are_errors_that_name_file_and_line() {
    let dir = scratch_dir("malformed");
    let three = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let cases: Vec<(String, &str, &str)> = vec![
        (String::new(), "no faces", "faces"),
        ("# only a comment\nv 0 0 0\n".into(), "no faces", "faces"),
        ("f 1 2 3\n".into(), "defines 0 vertices", "line 1, column 3"),
        (
            format!("{three}f 1 2 9\n"),
            "vertex index 9",
            "line 4, column 7",
        ),
        (format!("{three}f 1 2 -4\n"), "vertex index -4", "line 4"),
        (
            format!("{three}f 0 1 2\n"),
            "start at 1",
            "line 4, column 3",
        ),
        (
            format!("{three}f 1 2 x\n"),
            "\"x\" is not a vertex index",
            "line 4",
        ),
        (
            format!("{three}f 1/1 2/1 3/1\n"),
            "texture coordinate index 1",
            "line 4",
        ),
        (
            format!("{three}f 1/1/1/1 2 3\n"),
            "more than three",
            "line 4",
        ),
        // Naive index arithmetic overflows on this one (tobj's did: a panic in debug builds).
        (
            format!("{three}vt 0 0\nf 1/-9223372036854775808 2/1 3/1\n"),
            "texture coordinate index -9223372036854775808",
            "line 5, column 3",
        ),
        (format!("{three}f 1//n 2 3\n"), "normal index", "line 4"),
        (
            format!("{three}f 1 2 99999999999999999999999\n"),
            "not a vertex index",
            "line 4",
        ),
        ("v 1 2\nf 1 1 1\n".into(), "z coordinate", "line 1"),
        (
            "v 1 2 three\n".into(),
            "\"three\" is not a number",
            "line 1, column 7",
        ),
        (
            "v nan 0 0\n".into(),
            "not a finite number",
            "line 1, column 3",
        ),
        ("v 1e309 0 0\n".into(), "not a finite number", "line 1"),
        ("v 1 2 3 0\n".into(), "weight", "line 1, column 9"),
        ("v 1 2 3 4 5\n".into(), "2 more numbers", "line 1"),
        (format!("{three}vt\n"), "texture coordinate u", "line 4"),
        ("\0\u{1}binary".into(), "binary", "OBJ file"),
    ];
    for (text, problem_part, element_part) in &cases {
        match read_text(&dir, "bad.obj", text.as_bytes()) {
            Err(Error::InvalidScene {
                file,
                element,
                problem,
                fix,
            }) => {
                assert!(file.ends_with("bad.obj"), "{file}");
                assert!(problem.contains(problem_part), "{text:?}: {problem}");
                assert!(element.contains(element_part), "{text:?}: {element}");
                assert!(!fix.is_empty());
            }
            other => panic!("{text:?}: expected InvalidScene, got {other:?}"),
        }
    }
}

#[test]
fn odd_but_valid_files_are_read() {
    let dir = scratch_dir("odd");
    // Tabs and indentation, a 1-D texture coordinate, vertex colours, a weight, a comment
    // after a number, a bare usemtl, a line, a point, a two-corner face, non-UTF-8 bytes in a
    // comment, an unknown statement, and a huge but well-formed normal index (unused).
    let text = b"\xef\xbb\xbf# caf\xe9\n  v 0 0 0 1 0 0\n\tv 2 0 0 2\nv 0 1 0 # top\nvt 0.5\n\
        g\tleft  side \nusemtl\nusemtl\tMaterial #25\nf 1/1/9223372036854775807 2 3\nl 1 2 3\n\
        p 1\nf 1 2\nfrobnicate 7\n";
    let mesh = read_text(&dir, "odd.obj", text).unwrap();
    assert_eq!(mesh.polygons.len(), 1);
    let p = &mesh.polygons[0];
    assert_eq!(
        p.vertices,
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    );
    assert_eq!(p.group, "left  side");
    assert_eq!(mesh.materials[p.material].name, "Material #25");
    assert_eq!(p.uvs, None);
    let w = mesh.warnings.join("\n");
    for part in [
        "not valid UTF-8",
        "1 face(s) with fewer than 3 vertices",
        "1 `l`, 1 `p`",
        "1 `usemtl` statement(s) name no material",
        "\"frobnicate\" (1)",
        "\"Material #25\" (1 face)",
    ] {
        assert!(w.contains(part), "{part:?} not in\n{w}");
    }
}

/// A number below `n` from the crate's own generator, for the fuzz tests.
fn below(rng: &mut Pcg32, n: usize) -> usize {
    rng.below(u32::try_from(n).unwrap()) as usize
}

/// Every result of a broken file is an error or a mesh whose every polygon is well formed.
fn check_result(result: &radiosity::Result<MeshDesc>, max_polygons: usize, what: &str) {
    match result {
        Ok(mesh) => {
            assert!(mesh.polygons.len() <= max_polygons, "{what}");
            for p in &mesh.polygons {
                assert!(p.vertices.len() >= 3, "{what}");
                assert!(p.material < mesh.materials.len(), "{what}");
                assert!(p.vertices.iter().flatten().all(|c| c.is_finite()), "{what}");
                if let Some(uvs) = &p.uvs {
                    assert_eq!(uvs.len(), p.vertices.len(), "{what}");
                }
            }
            for m in &mesh.materials {
                if let Some(t) = m.reflectance_texture {
                    assert!(t < mesh.textures.len(), "{what}");
                }
            }
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

#[test]
fn truncated_and_garbled_files_never_panic() {
    let dir = scratch_dir("fuzz");
    // Every prefix of the Cornell box, next to its MTL.
    let cornell = std::fs::read(CORNELL).unwrap();
    let mtl = Path::new(CORNELL).with_extension("mtl");
    std::fs::copy(&mtl, dir.join("CornellBox-Original.mtl")).unwrap();
    let mut oks = 0;
    for len in 0..=cornell.len() {
        let result = read_text(&dir, "cut.obj", &cornell[..len]);
        check_result(&result, 18, &format!("cut to {len}"));
        oks += usize::from(result.is_ok());
    }
    assert!(oks > 0);
    // Every prefix of the MTL, with the whole OBJ.
    let mtl_bytes = std::fs::read(&mtl).unwrap();
    std::fs::write(dir.join("whole.obj"), &cornell).unwrap();
    for len in 0..=mtl_bytes.len() {
        std::fs::write(dir.join("CornellBox-Original.mtl"), &mtl_bytes[..len]).unwrap();
        let result = read_obj(&dir.join("whole.obj"));
        assert_eq!(result.unwrap().polygons.len(), 18, "MTL cut to {len}");
    }

    // Random byte edits and line shuffles of the textured test file and its MTL.
    let obj = std::fs::read(Path::new(DATA).join("textured.obj")).unwrap();
    let mtl = std::fs::read(Path::new(DATA).join("textured.mtl")).unwrap();
    let alphabet = b"0123456789-/ .#\n\tvfgtnue\xff\x80";
    let mut rng = Pcg32::new(0x5eed, 0);
    for round in 0..1500 {
        let mut bytes = if round % 3 == 0 {
            mtl.clone()
        } else {
            obj.clone()
        };
        for _ in 0..1 + below(&mut rng, 8) {
            let at = below(&mut rng, bytes.len());
            match below(&mut rng, 3) {
                0 => bytes[at] = alphabet[below(&mut rng, alphabet.len())],
                1 => {
                    bytes.remove(at);
                }
                _ => bytes.insert(at, alphabet[below(&mut rng, alphabet.len())]),
            }
        }
        let (obj_bytes, mtl_bytes) = if round % 3 == 0 {
            (&obj, &bytes)
        } else {
            (&bytes, &mtl)
        };
        std::fs::write(dir.join("textured.mtl"), mtl_bytes).unwrap();
        let result = read_text(&dir, "textured.obj", obj_bytes);
        check_result(&result, 5, &format!("round {round}"));
    }

    // Lines made of OBJ-looking tokens.
    let words = [
        "v",
        "vt",
        "vn",
        "f",
        "g",
        "o",
        "usemtl",
        "mtllib",
        "1",
        "-1",
        "0",
        "2/2",
        "1//1",
        "-9223372036854775808",
        "9223372036854775807",
        "1/-1/1",
        "nan",
        "inf",
        "1e30",
        "/",
        "//",
        "x",
        "#",
        "l",
        "s",
        "\t",
    ];
    for round in 0..3000 {
        let mut text = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n");
        for _ in 0..1 + below(&mut rng, 6) {
            for _ in 0..1 + below(&mut rng, 6) {
                text.push_str(words[below(&mut rng, words.len())]);
                text.push(' ');
            }
            text.push('\n');
        }
        let result = read_text(&dir, "words.obj", text.as_bytes());
        check_result(&result, 6, &format!("words round {round}: {text:?}"));
    }
}

/// Gzips `from` into `to` (`gzip -9`, as the shipped `.obj.gz` is made).
fn gzip(from: &Path, to: &Path) {
    use std::io::Write;
    let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    encoder.write_all(&std::fs::read(from).unwrap()).unwrap();
    std::fs::write(to, encoder.finish().unwrap()).unwrap();
}

/// What was read, with the `.gz` taken out of the file names it quotes.
fn without_gz(mut mesh: MeshDesc) -> MeshDesc {
    mesh.source = mesh.source.replace(".gz", "");
    for w in &mut mesh.warnings {
        *w = w.replace(".gz", "");
    }
    mesh
}

#[test]
fn a_gzipped_obj_reads_as_the_plain_one_with_its_mtl_and_texture() {
    // The textured test file with its MTL and texture next to it, plain and gzipped.
    let dir = textured_copy("gzip", true);
    let plain = dir.join("textured.obj");
    let gzipped = dir.join("textured.obj.gz");
    gzip(&plain, &gzipped);
    assert_eq!(MeshFormat::of(&gzipped), Some(MeshFormat::Obj));
    assert_eq!(MeshFormat::of(&dir.join("T.OBJ.GZ")), Some(MeshFormat::Obj));
    let expected = read_mesh_file(&plain).unwrap();
    let mesh = read_mesh_file(&gzipped).unwrap();
    assert!(mesh.source.ends_with("textured.obj.gz"), "{}", mesh.source);
    // The groups named after the file (faces before any `g`) do not get the `.gz` either.
    assert_eq!(mesh.polygons, expected.polygons);
    assert_eq!(mesh.materials, expected.materials);
    assert_eq!(mesh.textures.len(), 1, "checker.png, found next to the .gz");
    assert_eq!(without_gz(mesh), expected);
}

#[test]
fn a_gzipped_glb_reads_as_the_plain_one() {
    let plain = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/third-party/living-room/living_room.glb"
    ));
    let dir = scratch_dir("gzip-glb");
    let gzipped = dir.join("living_room.glb.gz");
    gzip(plain, &gzipped);
    assert_eq!(MeshFormat::of(&gzipped), Some(MeshFormat::Gltf));
    let expected = read_mesh_file(plain).unwrap();
    let mut mesh = read_mesh_file(&gzipped).unwrap();
    assert!(!mesh.polygons.is_empty());
    mesh.source = expected.source.clone();
    for w in &mut mesh.warnings {
        *w = w.replace(&gzipped.display().to_string(), &plain.display().to_string());
    }
    assert_eq!(mesh, expected);
}

#[test]
fn a_corrupt_gz_is_an_error_naming_the_file_and_the_problem() {
    let dir = scratch_dir("gzip-corrupt");
    let plain = Path::new(CORNELL);
    let good = dir.join("good.obj.gz");
    gzip(plain, &good);
    let bytes = std::fs::read(&good).unwrap();
    // Not gzip at all; cut short; a byte of the compressed data changed; the checksum wrong.
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 0x55;
    let mut bad_crc = bytes.clone();
    let crc = bytes.len() - 8;
    bad_crc[crc] ^= 0xff;
    let cases: [(&str, Vec<u8>, &[&str]); 5] = [
        ("text.obj.gz", std::fs::read(plain).unwrap(), &["corrupt"]),
        ("empty.obj.gz", Vec::new(), &["truncated"]),
        (
            "cut.obj.gz",
            bytes[..bytes.len() / 2].to_vec(),
            &["truncated"],
        ),
        ("flipped.obj.gz", flipped, &["corrupt", "truncated"]),
        ("crc.glb.gz", bad_crc, &["corrupt"]),
    ];
    for (name, bytes, problems) in cases {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let error = read_mesh_file(&path).unwrap_err();
        let message = error.to_string();
        match &error {
            Error::InvalidScene {
                file, problem, fix, ..
            } => {
                assert_eq!(file, &path.display().to_string());
                assert!(problem.contains("cannot be decompressed"), "{message}");
                assert!(problems.iter().any(|p| problem.contains(p)), "{message}");
                assert!(fix.contains("gzip"), "{message}");
            }
            other => panic!("{name}: expected InvalidScene, got {other:?}"),
        }
        assert!(message.contains(name), "{message}");
    }
    // The good one reads.
    assert_eq!(read_mesh_file(&good).unwrap().polygons.len(), 18);
}

#[test]
fn group_names_come_from_the_file_and_its_stem() {
    let dir = scratch_dir("groups");
    // Faces before any group and after a `g` without a name take the file stem, even where
    // the file also names a group `unnamed_object` (tobj's name for the unnamed faces); a
    // group's second material gets `group/material`; a trailing `o` with no faces is no group.
    let text = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\ng unnamed_object\nf 1 2 3\n\
        o a\nusemtl m1\nf 1 2 3\nusemtl m2\nf -3 -2 -1\ng\nf 3 2 1\ng a\nusemtl m1\nf 1 3 2\n\
        o trailing\n";
    let mesh = read_text(&dir, "room.obj", text).unwrap();
    let groups: Vec<&str> = mesh.polygons.iter().map(|p| p.group.as_str()).collect();
    assert_eq!(
        groups,
        ["room", "unnamed_object", "a", "a/m2", "room/m2", "a"]
    );
    let w = mesh.warnings.join("\n");
    assert!(w.contains("1 face of \"room\" has no material"), "{w}");
    assert!(
        w.contains("1 face of \"unnamed_object\" has no material"),
        "{w}"
    );
    assert!(!w.contains("0 faces"), "{w}");
    assert!(!w.contains("trailing"), "{w}");
}

#[test]
fn one_texture_under_several_spellings_is_decoded_once() {
    // Five spellings of one large texture once decoded it five times and exhausted memory
    // (issue 16): the cache is keyed by the file, not by how the MTL spells it.
    let dir = scratch_dir("texture-spellings");
    std::fs::create_dir(dir.join("sub")).unwrap();
    write_checker(&dir.join("checker.png"));
    let spellings = [
        "checker.png",
        "./checker.png",
        "sub/../checker.png",
        "./sub/../checker.png",
    ];
    let mut mtl = String::new();
    let mut obj =
        String::from("mtllib looks.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\n");
    for (k, spelling) in spellings.iter().enumerate() {
        mtl.push_str(&format!("newmtl m{k}\nKd 1 1 1\nmap_Kd {spelling}\n"));
        obj.push_str(&format!("usemtl m{k}\nf 1/1 2/2 3/3\n"));
    }
    std::fs::write(dir.join("looks.mtl"), mtl).unwrap();
    std::fs::write(dir.join("looks.obj"), obj).unwrap();
    let mesh = read_obj(&dir.join("looks.obj")).unwrap();
    assert_eq!(mesh.textures.len(), 1, "{:?}", mesh.warnings);
    for k in 0..spellings.len() {
        let textured = material(&mesh, &format!("m{k}")).reflectance_texture;
        assert_eq!(textured, Some(0), "m{k}");
    }
}

/// An OBJ with three quads in z = 0 under one material, `Ke 3 0.5 1` × `map_Ke` of a 16×2
/// texture, sRGB (188, 0, 0) on the left 8 columns and (0, 0, 255) on the right 8: "red"
/// (x 0..0.5) mapped inside the red half (u 0.0625..0.4375), "blue" (x 0.5..1) inside the blue
/// half (u 0.5625..0.9375), both clear of the bilinear blend, and "both" (x 0..1, y 2..3)
/// spanning the whole texture.
fn write_emissive_obj(dir: &Path) -> std::path::PathBuf {
    let mut image = image::RgbImage::new(16, 2);
    for (x, _, pixel) in image.enumerate_pixels_mut() {
        *pixel = image::Rgb(if x < 8 { [188, 0, 0] } else { [0, 0, 255] });
    }
    image.save(dir.join("red-blue.png")).unwrap();
    std::fs::write(
        dir.join("screen.mtl"),
        "newmtl screen\nKd 0.5\nKe 3 0.5 1\nmap_Ke red-blue.png\n",
    )
    .unwrap();
    let mut obj = String::from("mtllib screen.mtl\nusemtl screen\n");
    for (k, (name, x0, x1, y0, u0, u1)) in [
        ("red", 0.0, 0.5, 0.0, 0.0625, 0.4375),
        ("blue", 0.5, 1.0, 0.0, 0.5625, 0.9375),
        ("both", 0.0, 1.0, 2.0, 0.0, 1.0),
    ]
    .into_iter()
    .enumerate()
    {
        let y1 = y0 + 1.0;
        obj.push_str(&format!(
            "g {name}\nv {x0} {y0} 0\nv {x1} {y0} 0\nv {x1} {y1} 0\nv {x0} {y1} 0\n\
             vt {u0} 0.25\nvt {u1} 0.25\nvt {u1} 0.75\nvt {u0} 0.75\n"
        ));
        let i = 4 * k;
        obj.push_str(&format!(
            "f {}/{} {}/{} {}/{} {}/{}\n",
            i + 1,
            i + 1,
            i + 2,
            i + 2,
            i + 3,
            i + 3,
            i + 4,
            i + 4
        ));
    }
    let path = dir.join("screen.obj");
    std::fs::write(&path, obj).unwrap();
    path
}

#[test]
fn map_ke_modulates_element_emission() {
    use radiosity::mesh::reflectance::{element_emissions, surface_emissions};
    use radiosity::mesh::{Mesh, MeshOptions};
    use std::f64::consts::PI;

    let dir = scratch_dir("map-ke");
    let path = write_emissive_obj(&dir);
    let desc = read_obj(&path).unwrap();
    assert!(desc.warnings.is_empty(), "{:#?}", desc.warnings);
    let screen = material(&desc, "screen");
    assert_eq!(screen.emission_texture, Some(0));
    assert_eq!(screen.reflectance_texture, None);
    assert_eq!(screen.emitted_radiance, [3.0, 0.5, 1.0]);
    // sRGB 188 is linear 0.502886.
    let srgb_188 = f64::from(desc.textures[0].pixels[0][0]);
    assert!((srgb_188 - 0.502_886).abs() < 1e-5, "{srgb_188}");

    let scene = radiosity::prelude::load_scene(&path).unwrap();
    assert!(scene.has_emitter());
    assert_eq!(scene.surfaces.len(), 3, "quads stay quads");
    let mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: 400,
            max_element_area: None,
        },
    )
    .unwrap();
    let emission = element_emissions(&scene, &mesh);
    let per_surface = surface_emissions(&scene, &mesh, &emission);
    // E = π · Ke × texel.
    let red = [PI * 3.0 * srgb_188, 0.0, 0.0];
    let blue = [0.0, 0.0, PI];
    let half = [0.5 * red[0], 0.0, 0.5 * blue[2]];
    for (s, surface) in scene.surfaces.iter().enumerate() {
        let group = surface.name.split('#').next().unwrap();
        let (expected, tolerance) = match group {
            "red" => (red, 1e-5),
            "blue" => (blue, 1e-5),
            _ => (half, 1e-3),
        };
        let elements = &mesh.surface_elements[s];
        assert!(elements.len() > 10, "{}", surface.name);
        let mut power = [0.0; 3];
        for id in elements {
            let (e, emitted) = (&mesh.elements[id.0 as usize], emission[id.0 as usize]);
            if group != "both" {
                for c in 0..3 {
                    assert!((emitted[c] - expected[c]).abs() < 1e-5, "{emitted:?}");
                }
            }
            for c in 0..3 {
                power[c] += e.area * emitted[c];
            }
        }
        let area = surface.polygon.area;
        eprintln!(
            "{}: area {area}, Σ A·E {power:?}, area × Ke × π × texel mean {:?}",
            surface.name,
            expected.map(|x| x * area)
        );
        for c in 0..3 {
            let exact = area * expected[c];
            assert!(
                (power[c] - exact).abs() <= tolerance * exact.max(1e-9),
                "{} channel {c}: {} vs {exact}",
                surface.name,
                power[c]
            );
            // The emitters that direct light samples carry the same power.
            let sampled = area * per_surface[s][c];
            assert!((power[c] - sampled).abs() <= 1e-12 * (1.0 + sampled));
        }
    }
}
