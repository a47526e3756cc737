//! Issue 16, item 7: every file a scene names must lie in the scene's folder or below it,
//! symbolic links resolved, unless `--allow-outside-paths` is given. Each case is refused by
//! default, with a message naming the file, the scene and the option, and accepted with it.

use std::path::Path;
use std::process::Output;

mod common;

use common::{Scratch, describe, run_in, stderr_of};

/// A scene folder `scene/` (with `scene/sub/`) inside a scratch directory that also holds
/// files outside it.
fn layout(name: &str) -> Scratch {
    let scratch = Scratch::new(name);
    std::fs::create_dir_all(scratch.path("scene/sub")).expect("create scene/sub");
    scratch
}

/// A triangle facing up, as OBJ, with `header` lines first.
fn triangle_obj(header: &str) -> String {
    format!("{header}v 0 0 0\nv 0 0 1\nv 1 0 1\nf 1 2 3\n")
}

/// A lit scene with `extra` JSON members (each with a leading comma).
fn scene(extra: &str) -> String {
    format!(
        r#"{{ "materials": {{ "lamp": {{ "reflectance": [0, 0, 0], "emission": [5, 5, 5] }},
                            "white": {{ "reflectance": [0.5, 0.5, 0.5] }} }},
           "surfaces": [
             {{ "name": "lamp", "material": "lamp",
                "polygon": [[0, 1, 0], [1, 1, 0], [1, 1, 1], [0, 1, 1]] }},
             {{ "name": "floor", "material": "white",
                "polygon": [[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 0]] }} ] {extra} }}"#
    )
}

fn include(mesh: &str) -> String {
    scene(&format!(r#", "meshes": [ {{ "mesh": "{mesh}" }} ]"#))
}

/// `radiosity solve scene/scene.json` (plus `extra` options) in the scratch directory.
fn solve(scratch: &Scratch, extra: &[&str]) -> Output {
    let mut args = vec![
        "solve",
        "scene/scene.json",
        "--elements",
        "20",
        "-o",
        "out.json",
    ];
    args.extend_from_slice(extra);
    run_in(scratch.dir(), &args)
}

fn assert_outside_refused(output: &Output, file: &str) {
    assert_eq!(output.status.code(), Some(1), "{}", describe(output));
    let stderr = stderr_of(output);
    for needle in [
        file,
        "outside the folder of the scene scene/scene.json",
        "--allow-outside-paths",
    ] {
        assert!(stderr.contains(needle), "{needle:?} not in:\n{stderr}");
    }
}

fn assert_solved(output: &Output) {
    assert!(output.status.success(), "{}", describe(output));
    assert!(
        !stderr_of(output).contains("outside the folder"),
        "{}",
        describe(output)
    );
}

#[test]
fn mesh_includes_outside_the_folder_are_refused_unless_allowed() {
    let scratch = layout("confine-include");
    std::fs::write(scratch.path("out.obj"), triangle_obj("")).unwrap();
    std::os::unix::fs::symlink(scratch.path("out.obj"), scratch.path("scene/link.obj")).unwrap();
    let absolute = scratch.path("out.obj").display().to_string();
    for mesh in [
        absolute.as_str(),
        "../out.obj",
        "link.obj",
        "sub/../../out.obj",
    ] {
        std::fs::write(scratch.path("scene/scene.json"), include(mesh)).unwrap();
        assert_outside_refused(&solve(&scratch, &[]), "out.obj");
        assert!(!scratch.path("out.json").exists(), "{mesh}");
        assert_solved(&solve(&scratch, &["--allow-outside-paths"]));
        std::fs::remove_file(scratch.path("out.json")).unwrap();
    }
}

#[test]
fn files_in_the_folder_and_its_subfolders_are_read() {
    let scratch = layout("confine-inside");
    std::fs::write(
        scratch.path("scene/sub/in.obj"),
        triangle_obj("mtllib ../in.mtl\n"),
    )
    .unwrap();
    std::fs::write(scratch.path("scene/in.mtl"), "newmtl m\nKd 0.5 0.5 0.5\n").unwrap();
    // A link that stays inside is followed (its relative paths are relative to the link).
    std::os::unix::fs::symlink("in.obj", scratch.path("scene/sub/inside-link.obj")).unwrap();
    for mesh in ["sub/in.obj", "./sub/in.obj", "sub/inside-link.obj"] {
        std::fs::write(scratch.path("scene/scene.json"), include(mesh)).unwrap();
        let output = solve(&scratch, &[]);
        assert_solved(&output);
        // The OBJ in the subfolder reaches its library one level up, still in the folder.
        assert!(
            !stderr_of(&output).contains("cannot be read"),
            "{}",
            describe(&output)
        );
    }
}

#[test]
fn a_material_library_outside_is_not_read() {
    let scratch = layout("confine-mtllib");
    std::fs::write(
        scratch.path("scene/m.obj"),
        triangle_obj("mtllib /etc/passwd\n"),
    )
    .unwrap();
    std::fs::write(scratch.path("scene/scene.json"), include("m.obj")).unwrap();
    // A library that cannot be read is a warning (its materials get a default grey).
    let output = solve(&scratch, &[]);
    assert!(output.status.success(), "{}", describe(&output));
    let stderr = stderr_of(&output);
    assert!(
        stderr.contains("/etc/passwd")
            && stderr.contains("outside the folder of the scene scene/scene.json")
            && stderr.contains("--allow-outside-paths"),
        "{stderr}"
    );
    assert_solved(&solve(&scratch, &["--allow-outside-paths"]));
}

#[test]
fn a_texture_map_outside_is_not_read() {
    let scratch = layout("confine-map");
    // A 1×1 PNG is not needed: the refusal comes before the file is opened.
    std::fs::write(scratch.path("tex.png"), b"not read").unwrap();
    std::fs::write(
        scratch.path("scene/m.obj"),
        "mtllib m.mtl\nv 0 0 0\nv 0 0 1\nv 1 0 1\nvt 0 0\nvt 0 1\nvt 1 1\nusemtl m\n\
         f 1/1 2/2 3/3\n",
    )
    .unwrap();
    std::fs::write(
        scratch.path("scene/m.mtl"),
        "newmtl m\nKd 0.5 0.5 0.5\nmap_Kd ../tex.png\n",
    )
    .unwrap();
    std::fs::write(scratch.path("scene/scene.json"), include("m.obj")).unwrap();
    let output = solve(&scratch, &[]);
    assert!(output.status.success(), "{}", describe(&output));
    let stderr = stderr_of(&output);
    assert!(
        stderr.contains("tex.png") && stderr.contains("outside the folder"),
        "{stderr}"
    );
    // Allowed, the file is read (and is no image).
    let output = solve(&scratch, &["--allow-outside-paths"]);
    assert!(output.status.success(), "{}", describe(&output));
    let stderr = stderr_of(&output);
    assert!(
        !stderr.contains("outside the folder") && stderr.contains("cannot be decoded"),
        "{stderr}"
    );
}

/// A .gltf of one triangle whose buffer is at `uri`.
fn gltf_with_buffer(uri: &str) -> String {
    format!(
        r#"{{ "asset": {{ "version": "2.0" }},
           "buffers": [{{ "byteLength": 36, "uri": "{uri}" }}],
           "bufferViews": [{{ "buffer": 0, "byteOffset": 0, "byteLength": 36 }}],
           "accessors": [{{ "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                            "min": [0, 0, 0], "max": [1, 0, 1] }}],
           "meshes": [{{ "primitives": [{{ "attributes": {{ "POSITION": 0 }} }}] }}],
           "nodes": [{{ "mesh": 0 }}], "scenes": [{{ "nodes": [0] }}] }}"#
    )
}

fn triangle_bin() -> Vec<u8> {
    [[0f32, 0., 0.], [0., 0., 1.], [1., 0., 1.]]
        .iter()
        .flatten()
        .flat_map(|c| c.to_le_bytes())
        .collect()
}

#[test]
fn gltf_buffer_uris_outside_are_refused_unless_allowed() {
    let scratch = layout("confine-gltf");
    std::fs::write(scratch.path("out.bin"), triangle_bin()).unwrap();
    std::fs::write(scratch.path("scene/scene.json"), include("t.gltf")).unwrap();
    let file_uri = format!("file://{}", scratch.path("out.bin").display());
    for uri in [file_uri.as_str(), "../out.bin"] {
        std::fs::write(scratch.path("scene/t.gltf"), gltf_with_buffer(uri)).unwrap();
        assert_outside_refused(&solve(&scratch, &[]), "out.bin");
        assert_solved(&solve(&scratch, &["--allow-outside-paths"]));
    }
    // file:///etc/hostname: refused by default; allowed, it is read (and is too short).
    std::fs::write(
        scratch.path("scene/t.gltf"),
        gltf_with_buffer("file:///etc/hostname"),
    )
    .unwrap();
    assert_outside_refused(&solve(&scratch, &[]), "/etc/hostname");
    let output = solve(&scratch, &["--allow-outside-paths"]);
    if Path::new("/etc/hostname").is_file() {
        let stderr = stderr_of(&output);
        assert!(!stderr.contains("outside the folder"), "{stderr}");
    }
    // In the folder it is read without the option.
    std::fs::write(scratch.path("scene/sub/in.bin"), triangle_bin()).unwrap();
    std::fs::write(scratch.path("scene/t.gltf"), gltf_with_buffer("sub/in.bin")).unwrap();
    assert_solved(&solve(&scratch, &[]));
}

#[test]
fn a_luminaire_file_outside_is_refused_unless_allowed() {
    let scratch = layout("confine-ies");
    let ies = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../radiosity/tests/data/photometry/isotropic.ies");
    std::fs::copy(&ies, scratch.path("lamp.ies")).unwrap();
    let light = |file: &str| {
        scene(&format!(
            r#", "lights": [ {{ "type": "luminaire", "file": "{file}",
                              "position": [0.5, 0.9, 0.5] }} ]"#
        ))
    };
    std::fs::write(scratch.path("scene/scene.json"), light("../lamp.ies")).unwrap();
    assert_outside_refused(&solve(&scratch, &[]), "lamp.ies");
    assert_solved(&solve(&scratch, &["--allow-outside-paths"]));
    std::fs::copy(&ies, scratch.path("scene/sub/lamp.ies")).unwrap();
    std::fs::write(scratch.path("scene/scene.json"), light("sub/lamp.ies")).unwrap();
    assert_solved(&solve(&scratch, &[]));
}

#[test]
fn every_subcommand_that_reads_a_scene_takes_the_option() {
    let scratch = layout("confine-commands");
    std::fs::write(scratch.path("out.obj"), triangle_obj("")).unwrap();
    std::fs::write(scratch.path("scene/scene.json"), include("../out.obj")).unwrap();
    let cases: [&[&str]; 6] = [
        &["solve", "-o", "o.json"],
        &["render", "--width", "8", "--height", "8", "-o", "o.png"],
        &["check", "--samples", "64", "-o", "o.json"],
        &["viewfactors", "-o", "o.csv"],
        &["export", "-o", "o.glb"],
        &[
            "grid",
            "--plane",
            "y=0.5",
            "--spacing",
            "0.5",
            "-o",
            "o.csv",
        ],
    ];
    for case in cases {
        let mut args = vec![case[0], "scene/scene.json", "--elements", "20"];
        args.extend_from_slice(&case[1..]);
        assert_outside_refused(&run_in(scratch.dir(), &args), "out.obj");
        args.push("--allow-outside-paths");
        let output = run_in(scratch.dir(), &args);
        assert!(output.status.success(), "{args:?}: {}", describe(&output));
    }
    // `view` reads its scene through the same loader: it refuses before serving.
    let output = run_in(
        scratch.dir(),
        &["view", "scene/scene.json", "--elements", "20"],
    );
    assert_outside_refused(&output, "out.obj");
}
