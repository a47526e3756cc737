//! Error messages (issue 16, item 8): each names what is wrong, where (file, line or
//! element) and the fix, once, with exit status 1, and leaves no output behind.

use std::fs;
use std::process::Output;

mod common;

use common::{Scratch, describe, run_in, stderr_of};

/// A closed 1 m box of six one-sided walls facing in, all of material "grey" (reflectance
/// 0.5), with `grey` as the material's JSON and `extra` spliced into the scene object.
fn box_scene(grey: &str, extra: &str) -> String {
    let walls = [
        ("floor", "[[0,0,1],[1,0,1],[1,0,0],[0,0,0]]"),
        ("ceiling", "[[1,1,0],[1,1,1],[0,1,1],[0,1,0]]"),
        ("left", "[[0,0,0],[0,1,0],[0,1,1],[0,0,1]]"),
        ("right", "[[1,0,1],[1,1,1],[1,1,0],[1,0,0]]"),
        ("back", "[[0,0,0],[1,0,0],[1,1,0],[0,1,0]]"),
        ("front", "[[0,0,1],[0,1,1],[1,1,1],[1,0,1]]"),
    ];
    let surfaces: Vec<String> = walls
        .iter()
        .map(|(name, polygon)| {
            format!(r#"{{"name": "{name}", "material": "grey", "polygon": {polygon}}}"#)
        })
        .collect();
    format!(
        "{{\n\"materials\": {{\"grey\": {grey}}},\n\"surfaces\": [\n{}\n]{extra}\n}}\n",
        surfaces.join(",\n")
    )
}

/// Runs `radiosity ARGS` in the scratch directory and expects exit status 1 with every one
/// of `needles` in the message, and no file but `inputs` left in the directory.
fn fails_with(dir: &Scratch, args: &[&str], inputs: &[&str], needles: &[&str]) -> String {
    let out: Output = run_in(dir.dir(), args);
    assert_eq!(out.status.code(), Some(1), "{}", describe(&out));
    let err = stderr_of(&out);
    for needle in needles {
        assert!(err.contains(needle), "{needle:?} not in\n{err}");
    }
    let mut expected: Vec<String> = inputs.iter().map(|s| s.to_string()).collect();
    expected.sort();
    assert_eq!(dir.entries(), expected, "{err}");
    err
}

/// Invalid UTF-8 in a scene JSON: one message (the cause once, not as an I/O error), with the
/// line, column and byte offset, and the fix (save as UTF-8), not "check that the file is
/// readable".
#[test]
fn invalid_utf8_in_a_scene_names_the_byte_and_the_fix() {
    let dir = Scratch::new("utf8-json");
    let text = box_scene(r#"{"reflectance": 0.5, "emission": 1}"#, "");
    let at = text.find("ceiling").expect("a ceiling");
    let mut bytes = text.as_bytes().to_vec();
    bytes.splice(at..at, [b'c', b'a', b'f', 0xe9]);
    fs::write(dir.path("latin1.json"), &bytes).unwrap();
    let line = text[..at].matches('\n').count() + 1;
    let column = at - text[..at].rfind('\n').map_or(0, |i| i + 1) + 1 + 3;
    let err = fails_with(
        &dir,
        &["solve", "latin1.json", "-o", "out.json"],
        &["latin1.json"],
        &[
            "latin1.json",
            &format!(
                "line {line}, column {column} (byte offset {}, 0xe9)",
                at + 3
            ),
            "not valid UTF-8",
            "Fix: save the file as UTF-8",
        ],
    );
    assert_eq!(
        err.matches("not valid UTF-8").count(),
        1,
        "the cause once:\n{err}"
    );
    assert!(!err.contains("readable"), "{err}");
    assert!(!err.contains("stream did not contain"), "{err}");
}

/// Invalid UTF-8 in an OBJ and in its MTL: each warns once with its line and column and the
/// fix, and the mesh is still read (old exporters write Latin-1 comments).
#[test]
fn invalid_utf8_in_obj_and_mtl_warns_with_the_line() {
    let dir = Scratch::new("utf8-obj");
    fs::write(
        dir.path("room.obj"),
        b"mtllib room.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n# caf\xe9\nusemtl lamp\nf 1 2 3\n",
    )
    .unwrap();
    fs::write(
        dir.path("room.mtl"),
        b"newmtl lamp\nKd 0.5 0.5 0.5\n# \xff\xfe\nKe 1 1 1\n",
    )
    .unwrap();
    let out = run_in(dir.dir(), &["solve", "room.obj", "-o", "out.json"]);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&out));
    let err = stderr_of(&out);
    for needle in [
        "warning: room.obj:5:6: the file is not valid UTF-8 (byte offset 45, 0xe9",
        "room.mtl:3:3: the file is not valid UTF-8 (byte offset 29, 0xff",
        "Fix: save the file as UTF-8",
    ] {
        assert!(err.contains(needle), "{needle:?} not in\n{err}");
    }
    assert_eq!(err.matches("not valid UTF-8").count(), 2, "{err}");
}

/// Invalid UTF-8 in a .gltf's JSON: its place and the fix, not serde's "invalid unicode code
/// point" with advice about truncated files.
#[test]
fn invalid_utf8_in_gltf_names_the_byte() {
    let dir = Scratch::new("utf8-gltf");
    fs::write(
        dir.path("m.gltf"),
        b"{\"asset\": {\"version\": \"2.0\"},\n \"nodes\": [{\"name\": \"caf\xe9\"}]}",
    )
    .unwrap();
    let err = fails_with(
        &dir,
        &["solve", "m.gltf", "-o", "out.json"],
        &["m.gltf"],
        &[
            "m.gltf: glTF JSON: the JSON is not valid UTF-8",
            "line 2, column 25 (byte offset 54, 0xe9)",
            "save the .gltf as UTF-8",
        ],
    );
    assert!(!err.contains("truncated"), "{err}");
    assert!(!err.contains("unicode code point"), "{err}");
}

/// A wrong spectrum ("red", two numbers, a string inside the array) names the field's path
/// (the material's name) and the two accepted forms, not serde's untagged-enum text.
#[test]
fn a_wrong_spectrum_lists_the_accepted_forms_and_the_path() {
    for (grey, path, what) in [
        (
            r#"{"reflectance": "red"}"#,
            "materials.grey.reflectance",
            "string \"red\"",
        ),
        (
            r#"{"reflectance": [0.1, 0.2]}"#,
            "materials.grey.reflectance",
            "invalid length 2",
        ),
        (
            r#"{"emission": [1, 2, 3, 4]}"#,
            "materials.grey.emission",
            "invalid length 4",
        ),
        (
            r#"{"emission": {"r": 1}}"#,
            "materials.grey.emission",
            "invalid type: map",
        ),
    ] {
        let dir = Scratch::new("spectrum");
        fs::write(dir.path("s.json"), box_scene(grey, "")).unwrap();
        let err = fails_with(
            &dir,
            &["solve", "s.json", "-o", "out.json"],
            &["s.json"],
            &[
                "s.json:2:",
                path,
                what,
                "a number (one value for all three channels, e.g. 0.8) or an array of three numbers",
            ],
        );
        assert!(!err.contains("untagged"), "{err}");
    }
    // A light's spectrum, too (a light is read by its "type" first, so the path ends at the
    // light; the line and column point at the value).
    let dir = Scratch::new("spectrum-light");
    let light = r#",
"lights": [{"type": "point", "position": [0.5, 0.5, 0.5], "intensity": [1, 1]}]"#;
    fs::write(
        dir.path("s.json"),
        box_scene(r#"{"reflectance": 0.5}"#, light),
    )
    .unwrap();
    let err = fails_with(
        &dir,
        &["solve", "s.json", "-o", "out.json"],
        &["s.json"],
        &[
            "s.json:11:",
            ": lights[0]: invalid length 2",
            "array of three numbers",
        ],
    );
    assert!(!err.contains("untagged"), "{err}");
}

/// A slow solve is told what applies to its own solver: the hierarchy is not told to use
/// Gauss-Seidel, nor Gauss-Seidel itself; progressive refinement counts shots.
#[test]
fn non_convergence_advice_fits_the_solver() {
    for (solver, counted, advice, not) in [
        (
            "gauss-seidel",
            "after 1 sweeps",
            "Fix: raise --max-iterations or loosen --tolerance",
            "--solver",
        ),
        (
            "hierarchical",
            "after 1 sweeps",
            "Fix: raise --max-iterations or loosen --tolerance",
            "--solver",
        ),
        (
            "jacobi",
            "after 1 sweeps",
            "or use --solver gauss-seidel",
            "--solver jacobi",
        ),
        (
            "progressive",
            " shots,",
            "one more shot per element",
            "--solver progressive",
        ),
    ] {
        let dir = Scratch::new("converge");
        fs::write(
            dir.path("s.json"),
            box_scene(r#"{"reflectance": 0.5, "emission": 1}"#, ""),
        )
        .unwrap();
        let args = [
            "solve",
            "s.json",
            "--elements",
            "60",
            "--solver",
            solver,
            "--max-iterations",
            "1",
            "--quiet",
            "-o",
            "out.json",
        ];
        let err = fails_with(
            &dir,
            &args,
            &["s.json"],
            &[
                &format!("the {solver} solver did not converge"),
                counted,
                advice,
            ],
        );
        let fix = &err[err.find("Fix:").expect("a fix")..];
        assert!(!fix.contains(not), "{solver}: {err}");
    }
}

/// An emission of 1e308 (JSON) or MTL `Ke 1e308` overflowed to an infinite emission and
/// "relative residual NaN after 0 sweeps", and a render to an EXR full of inf: refused at
/// load, naming the file, the material and the limit; no image is written.
#[test]
fn an_overflowing_emission_is_refused_at_load() {
    let dir = Scratch::new("emission");
    fs::write(
        dir.path("s.json"),
        box_scene(r#"{"reflectance": 0.5, "emission": 1e308}"#, ""),
    )
    .unwrap();
    for args in [
        &["solve", "s.json", "-o", "out.json"][..],
        &[
            "render", "s.json", "--width", "8", "--height", "8", "-o", "out.exr",
        ][..],
    ] {
        let err = fails_with(
            &dir,
            args,
            &["s.json"],
            &[
                "s.json: material \"grey\": emission 1e308 W/m² is too large",
                "Fix: give emission as at most 1e250 W/m²",
            ],
        );
        assert!(!err.contains("NaN") && !err.contains("residual"), "{err}");
    }

    let dir = Scratch::new("ke");
    fs::write(
        dir.path("lamp.obj"),
        "mtllib lamp.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl hot\nf 1 2 3\n",
    )
    .unwrap();
    fs::write(
        dir.path("lamp.mtl"),
        "newmtl hot\nKd 0.5 0.5 0.5\nKe 1e308 1 1\n",
    )
    .unwrap();
    let err = fails_with(
        &dir,
        &["solve", "lamp.obj", "-o", "out.json"],
        &["lamp.mtl", "lamp.obj"],
        &[
            "lamp.obj: material \"hot\": the emitted radiance [1e308, 1.0, 1.0]",
            "above 1e250 W/m²",
            "Fix: lower Ke",
        ],
    );
    assert!(!err.contains("NaN"), "{err}");

    // A light's value, likewise.
    let dir = Scratch::new("light");
    let light = r#",
"lights": [{"type": "point", "position": [0.5, 0.5, 0.5], "intensity": 1e300}]"#;
    fs::write(
        dir.path("s.json"),
        box_scene(r#"{"reflectance": 0.5}"#, light),
    )
    .unwrap();
    fails_with(
        &dir,
        &["solve", "s.json", "-o", "out.json"],
        &["s.json"],
        &["\"intensity\"", "is too large", "at most 1e250 W/sr"],
    );
}

/// A moderate emission on a huge area: its power E·A·π overflows the solve's sums, so it is
/// refused at load with the surface named; and an emission the solve takes (1e200) but an
/// `f32` image cannot hold is refused by `render` instead of writing pixels of `inf`.
#[test]
fn emitted_power_and_non_finite_pixels_are_refused() {
    let dir = Scratch::new("power");
    let scene = r#"{"materials": {"hot": {"emission": 1e249}, "grey": {"reflectance": 0.5}},
"surfaces": [{"name": "sheet", "material": "hot",
  "polygon": [[0, 0, 0], [1e20, 0, 0], [1e20, 1e20, 0], [0, 1e20, 0]]}]}"#;
    fs::write(dir.path("s.json"), scene).unwrap();
    fails_with(
        &dir,
        &["solve", "s.json", "-o", "out.json"],
        &["s.json"],
        &[
            "s.json: surface \"sheet\" (material \"hot\")",
            "emission × area 1e40 m² × π",
            "above 1e280 W",
            "Fix: lower the emission",
        ],
    );

    let dir = Scratch::new("inf-pixels");
    fs::write(
        dir.path("s.json"),
        box_scene(r#"{"reflectance": 0.5, "emission": 1e200}"#, ""),
    )
    .unwrap();
    for out in ["out.exr", "out.png"] {
        fails_with(
            &dir,
            &[
                "render",
                "s.json",
                "--elements",
                "24",
                "--width",
                "4",
                "--height",
                "4",
                "--quality",
                "draft",
                "--quiet",
                "-o",
                out,
            ],
            &["s.json"],
            &[
                out,
                "not finite, so nothing was written",
                "Fix: lower the scene's emission",
            ],
        );
    }
}

/// The dense-matrix memory guard in `viewfactors` does not advise `--solver hierarchical`,
/// which `viewfactors` does not take.
#[test]
fn viewfactors_memory_refusal_gives_its_own_advice() {
    let dir = Scratch::new("vf");
    let err = fails_with(
        &dir,
        &[
            "viewfactors",
            "furnace",
            "--elements",
            "300000",
            "-o",
            "vf.csv",
        ],
        &[],
        &[
            "dense form-factor matrix",
            "`viewfactors` always builds",
            "fewer elements (--elements N)",
            "--max-element-area",
        ],
    );
    assert!(!err.contains("--solver"), "{err}");
}

/// Coordinates out of range in a mesh file, or after an include's transform, are reported as
/// out of range with the face and vertex, not as "degenerate polygons".
#[test]
fn out_of_range_mesh_coordinates_name_the_vertex() {
    let dir = Scratch::new("range");
    fs::write(
        dir.path("far.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1e101 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\ng speck\nf 1 2 3\ng wall\nf 6 5 4\n",
    )
    .unwrap();
    let err = fails_with(
        &dir,
        &["solve", "far.obj", "-o", "out.json"],
        &["far.obj"],
        &[
            "far.obj: face 1 (group \"speck\"), vertex 3",
            "[0.0, 1e101, 0.0]",
            "out of range",
            "Fix: correct the vertex",
        ],
    );
    assert!(!err.contains("degenerate"), "{err}");

    let dir = Scratch::new("range-transform");
    fs::write(
        dir.path("big.obj"),
        "v 0 0 0\nv 1e60 0 0\nv 0 1e60 0\nf 1 2 3\n",
    )
    .unwrap();
    let include = r#",
"meshes": [{"mesh": "big.obj", "transform": {"scale": 1e250}}]"#;
    fs::write(
        dir.path("s.json"),
        box_scene(r#"{"reflectance": 0.5, "emission": 1}"#, include),
    )
    .unwrap();
    let err = fails_with(
        &dir,
        &["solve", "s.json", "-o", "out.json"],
        &["big.obj", "s.json"],
        &[
            "s.json: mesh \"big.obj\": face 1",
            "vertex 2",
            "once the include's units and transform are applied, out of range",
            "smaller \"transform\"",
        ],
    );
    assert!(
        !err.contains("degenerate") && !err.contains("invalid ones"),
        "{err}"
    );
}

/// `--units` is the unit of a mesh file given as the scene: for a JSON scene or a built-in
/// one it was silently ignored; now it is refused, saying where the unit goes instead.
#[test]
fn units_for_a_json_scene_is_refused() {
    let dir = Scratch::new("units");
    fs::write(
        dir.path("s.json"),
        box_scene(r#"{"reflectance": 0.5, "emission": 1}"#, ""),
    )
    .unwrap();
    fails_with(
        &dir,
        &["solve", "s.json", "--units", "cm", "-o", "out.json"],
        &["s.json"],
        &[
            "s.json: --units cm (Python: units=\"cm\") is the length unit of a mesh file",
            "this is a JSON scene",
            "Fix: leave out --units",
            "\"units\" field",
        ],
    );
    fails_with(
        &dir,
        &["solve", "cornell", "--units", "cm", "-o", "out.json"],
        &["s.json"],
        &[
            "--units cm",
            "\"cornell\" is a built-in scene",
            "Fix: leave out --units",
        ],
    );
    // A mesh file given as the scene still takes it: a triangle of 100 cm sides is 0.5 m².
    fs::write(
        dir.path("t.obj"),
        "mtllib t.mtl\nv 0 0 0\nv 100 0 0\nv 0 100 0\nv 0 0 30\nv 100 0 30\nv 0 100 30\nusemtl lamp\nf 1 2 3\nusemtl wall\nf 6 5 4\n",
    )
    .unwrap();
    fs::write(
        dir.path("t.mtl"),
        "newmtl lamp\nKe 1 1 1\nnewmtl wall\nKd 0.5 0.5 0.5\n",
    )
    .unwrap();
    let out = run_in(
        dir.dir(),
        &["solve", "t.obj", "--units", "cm", "--quiet", "-o", "t.json"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", describe(&out));
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.path("t.json")).unwrap()).unwrap();
    let area = json["surfaces"][0]["area"].as_f64().expect("an area");
    assert!((area - 0.5).abs() < 1e-9, "{area}");
}
