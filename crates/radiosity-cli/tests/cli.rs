//! Contract tests of the `radiosity` command-line program: the shape of its outputs, the numbers
//! of two scenes with known answers, and how it fails.
//!
//! Every test runs the built binary in a fresh temporary directory, with scenes written there as
//! JSON text, and keeps meshes and images tiny so that each call takes a few milliseconds.
//!
//! Failures must exit with status 1, name the file and the element at fault, say how to fix it,
//! and leave no output (not even a temporary file); usage errors exit with status 2.

use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;
use tempfile::TempDir;

mod common;

use common::{describe, entries, run_in, stderr_of, stdout_of};
/// A coarse mesh, without progress output.
const FAST_MESH: [&str; 3] = ["--elements", "60", "--quiet"];

/// A tiny image with one sample per pixel.
const FAST_IMAGE: [&str; 6] = ["--width", "16", "--height", "16", "--samples", "1"];

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

fn assert_success(output: &Output) {
    assert_eq!(output.status.code(), Some(0), "{}", describe(output));
}

fn tempdir() -> TempDir {
    tempfile::tempdir().expect("create a temporary directory")
}

fn text(path: &Path) -> &str {
    path.to_str().expect("temporary paths are UTF-8")
}

fn read_json(path: &Path) -> Value {
    let bytes = fs::read(path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()));
    serde_json::from_slice(&bytes).unwrap_or_else(|e| panic!("parse {}: {e}", path.display()))
}

fn number(value: &Value, what: &str) -> f64 {
    value
        .as_f64()
        .unwrap_or_else(|| panic!("{what} is not a number: {value}"))
}

fn array<'a>(value: &'a Value, what: &str) -> &'a Vec<Value> {
    value
        .as_array()
        .unwrap_or_else(|| panic!("{what} is not an array: {value}"))
}

fn relative_difference(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

/// A small valid scene: a 1 m² lamp facing a 1 m² floor 1 m below it, and a camera.
///
/// The floor's material is called "chalk" and the lamp's "lamp"; element names are distinctive
/// so that a message can be searched for them (quoted, as the program quotes them).
fn lit_scene() -> Value {
    json!({
        "units": "m",
        "materials": {
            "lamp": { "emission": 10.0 },
            "chalk": { "reflectance": 0.5 }
        },
        "surfaces": [
            {
                "name": "lamp_panel",
                "material": "lamp",
                "polygon": [[0, 1, 0], [1, 1, 0], [1, 1, 1], [0, 1, 1]]
            },
            {
                "name": "floor",
                "material": "chalk",
                "polygon": [[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 0]]
            }
        ],
        "cameras": {
            "default": { "eye": [0.5, 0.5, -2.0], "target": [0.5, 0.5, 0.5], "fov_y": 40 }
        }
    })
}

/// Pretty JSON: one key per line, so that line numbers in messages can be checked.
fn scene_text(scene: &Value) -> String {
    serde_json::to_string_pretty(scene).expect("serialise a scene")
}

/// The floor surface of [`lit_scene`].
fn floor(scene: &mut Value) -> &mut Value {
    &mut scene["surfaces"][1]
}

const SCENE_FILE: &str = "scene.json";

/// Writes `text` as `scene.json` into a fresh directory.
fn scene_dir(text: &str) -> (TempDir, PathBuf) {
    let dir = tempdir();
    let path = dir.path().join(SCENE_FILE);
    fs::write(&path, text).expect("write the scene");
    (dir, path)
}

/// The output file of each subcommand in the rejection tests.
fn output_name(command: &str) -> &'static str {
    match command {
        "solve" => "out.json",
        "render" => "out.png",
        _ => "out.csv",
    }
}

/// Runs `solve`, `render` and `viewfactors` on a scene that must be rejected.
///
/// Each must exit with status 1, write a message to standard error that names the scene file
/// (its full path), contains every one of `needles` (case-insensitive) and a fix, and leave the
/// directory holding nothing but the scene. `render_extra` is added to the render command.
/// Returns the message of `solve`.
fn assert_rejected(scene: &str, render_extra: &[&str], needles: &[&str], fix: &str) -> String {
    let mut solve_message = String::new();
    for command in ["solve", "render", "viewfactors"] {
        let (dir, path) = scene_dir(scene);
        let out = dir.path().join(output_name(command));
        let mut args = vec![command, text(&path), "-o", text(&out)];
        args.extend(FAST_MESH);
        if command == "render" {
            args.extend(FAST_IMAGE);
            args.extend(render_extra);
        }
        let output = run_in(dir.path(), &args);
        let message = stderr_of(&output);
        let context = format!("`radiosity {}`\n{}", args.join(" "), describe(&output));
        assert_eq!(output.status.code(), Some(1), "{context}");
        assert!(
            message.contains(text(&path)),
            "the message must name the file {}\n{context}",
            path.display()
        );
        let lower = message.to_lowercase();
        for needle in needles {
            assert!(
                lower.contains(&needle.to_lowercase()),
                "the message must mention {needle:?}\n{context}"
            );
        }
        assert!(
            message.contains(fix),
            "the message must say how to fix it ({fix:?})\n{context}"
        );
        assert!(!out.exists(), "{} was written\n{context}", out.display());
        assert_eq!(
            entries(dir.path()),
            vec![SCENE_FILE.to_string()],
            "the directory must hold only the scene (no output, no temporary file)\n{context}"
        );
        if command == "solve" {
            solve_message = message;
        }
    }
    solve_message
}

/// A scene that fails validation: exit 1, file and element named, "Fix:", no output.
fn assert_invalid(scene: &Value, render_extra: &[&str], needles: &[&str]) -> String {
    assert_rejected(&scene_text(scene), render_extra, needles, "Fix")
}

/// A scene that is not valid JSON or breaks the schema: exit 1, the file, line and column, a
/// pointer to the format's documentation, no output. Returns (message, line, column).
fn assert_unparsable(scene: &str, needles: &[&str]) -> (String, usize, usize) {
    let message = assert_rejected(scene, &[], needles, "docs/scene-format.md");
    let (line, column) = position_after_path(&message);
    (message, line, column)
}

/// `FILE:LINE:COLUMN:` in a parse message; FILE ends in `scene.json`.
fn position_after_path(message: &str) -> (usize, usize) {
    let marker = format!("{SCENE_FILE}:");
    let at = message
        .find(&marker)
        .unwrap_or_else(|| panic!("no `{marker}LINE:COLUMN` in {message:?}"));
    let mut parts = message[at + marker.len()..].splitn(3, ':');
    let mut next = |what: &str| -> usize {
        parts
            .next()
            .and_then(|p| p.trim().parse().ok())
            .unwrap_or_else(|| panic!("no {what} number after the file name in {message:?}"))
    };
    let line = next("line");
    let column = next("column");
    (line, column)
}

/// 1-based number of the first line of `text` that contains `needle`.
fn line_containing(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("{needle:?} is not in the scene text"))
        + 1
}

/// Runs `radiosity solve SCENE -o DIR/NAME.json ARGS` and returns the document.
fn solve_json(dir: &Path, name: &str, scene: &str, extra: &[&str]) -> Value {
    let out = dir.join(format!("{name}.json"));
    let mut args = vec!["solve", scene, "-o", text(&out)];
    args.extend(extra);
    let output = run_in(dir, &args);
    assert_success(&output);
    read_json(&out)
}

/// Per-surface radiosity by surface name.
fn radiosity_by_surface(document: &Value) -> BTreeMap<String, [f64; 3]> {
    array(&document["surfaces"], "surfaces")
        .iter()
        .map(|s| {
            let name = s["name"].as_str().expect("a surface name").to_string();
            let b = array(&s["radiosity"], "radiosity");
            assert_eq!(b.len(), 3, "radiosity of {name} is not RGB: {s}");
            let rgb = [
                number(&b[0], "radiosity"),
                number(&b[1], "radiosity"),
                number(&b[2], "radiosity"),
            ];
            (name, rgb)
        })
        .collect()
}

fn assert_close_radiosity(
    a: &BTreeMap<String, [f64; 3]>,
    b: &BTreeMap<String, [f64; 3]>,
    relative: f64,
    what: &str,
) {
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "{what}: different surfaces"
    );
    for (name, x) in a {
        let y = &b[name];
        for c in 0..3 {
            assert!(
                relative_difference(x[c], y[c]) <= relative,
                "{what}: surface {name} channel {c}: {} vs {} differ by more than {} %",
                x[c],
                y[c],
                relative * 100.0
            );
        }
    }
}

/// The solve document without wall-clock and memory measurements (the only fields allowed to
/// vary between runs).
fn without_timings(mut document: Value) -> Value {
    if let Some(object) = document.as_object_mut() {
        object.remove("times");
        object.remove("peak_memory_bytes");
    }
    for section in ["report", "form_factors"] {
        if let Some(object) = document[section].as_object_mut() {
            object.remove("seconds");
            object.remove("rays_per_second");
        }
    }
    document
}

// ---------------------------------------------------------------------------------------------
// 1. `radiosity solve`: the document and the white furnace
// ---------------------------------------------------------------------------------------------

#[test]
fn solve_json_has_surfaces_elements_and_report() {
    let dir = tempdir();
    let document = solve_json(dir.path(), "furnace", "furnace", &FAST_MESH);

    let surfaces = array(&document["surfaces"], "surfaces");
    assert!(!surfaces.is_empty(), "no surfaces in {document}");
    for s in surfaces {
        assert!(s.is_object(), "a surface is not an object: {s}");
        assert!(s["name"].is_string(), "surface name is not a string: {s}");
        number(&s["area"], "area");
        let b = array(&s["radiosity"], "radiosity");
        assert_eq!(b.len(), 3, "radiosity is not RGB: {s}");
        for v in b {
            number(v, "a radiosity channel");
        }
    }
    let elements = document["elements"]
        .as_u64()
        .unwrap_or_else(|| panic!("elements is not an integer: {}", document["elements"]));
    assert!(elements > 0);

    let report = &document["report"];
    assert!(report["solver"].is_string(), "report.solver: {report}");
    assert!(report["iterations"].is_u64(), "report.iterations: {report}");
    number(&report["residual"], "report.residual");
    assert!(number(&report["seconds"], "report.seconds") >= 0.0);
}

#[test]
fn solve_furnace_gives_unit_areas_and_white_furnace_radiosity() {
    let dir = tempdir();
    let tolerance = 1e-6;
    let mut args = vec!["--tolerance", "1e-6"];
    args.extend(FAST_MESH);
    let document = solve_json(dir.path(), "furnace", "furnace", &args);

    let surfaces = array(&document["surfaces"], "surfaces");
    assert_eq!(surfaces.len(), 6, "a cube has 6 faces: {document}");
    // B = E / (1 − ρ) = 1 / (1 − 0.5) everywhere in a closed, uniform box.
    let exact = 2.0;
    for s in surfaces {
        let area = number(&s["area"], "area");
        assert!((area - 1.0).abs() <= 1e-9, "area of {s} is not 1 m²");
        for v in array(&s["radiosity"], "radiosity") {
            let b = number(v, "radiosity");
            assert!(
                relative_difference(b, exact) <= 0.005,
                "radiosity {b} of {} is not within 0.5 % of {exact}",
                s["name"]
            );
        }
    }
    let residual = number(&document["report"]["residual"], "residual");
    assert!(
        residual <= tolerance,
        "residual {residual} above the tolerance {tolerance}"
    );
}

// ---------------------------------------------------------------------------------------------
// 2. `radiosity viewfactors`
// ---------------------------------------------------------------------------------------------

/// F between opposite faces of a unit cube (exact, to six figures).
const F_OPPOSITE: f64 = 0.199825;
/// F between adjacent faces of a unit cube.
const F_ADJACENT: f64 = 0.200044;

fn opposite_face(name: &str) -> &'static str {
    match name {
        "floor" => "ceiling",
        "ceiling" => "floor",
        "left" => "right",
        "right" => "left",
        "back" => "front",
        "front" => "back",
        other => panic!("unexpected furnace face {other:?}"),
    }
}

#[test]
fn viewfactors_json_of_the_furnace_matches_the_unit_cube() {
    let dir = tempdir();
    let out = dir.path().join("F.json");
    let mut args = vec![
        "viewfactors",
        "furnace",
        "--format",
        "json",
        "-o",
        text(&out),
    ];
    args.extend(FAST_MESH);
    assert_success(&run_in(dir.path(), &args));
    let vf = read_json(&out);

    for key in ["surfaces", "areas", "matrix", "row_sums"] {
        assert!(vf.get(key).is_some(), "no {key:?} in {vf}");
    }
    let names: Vec<&str> = array(&vf["surfaces"], "surfaces")
        .iter()
        .map(|n| n.as_str().expect("a surface name"))
        .collect();
    assert_eq!(names.len(), 6);
    assert_eq!(array(&vf["areas"], "areas").len(), 6);
    let matrix = array(&vf["matrix"], "matrix");
    assert_eq!(matrix.len(), 6);
    let row_sums = array(&vf["row_sums"], "row_sums");
    assert_eq!(row_sums.len(), 6);

    for (i, row) in matrix.iter().enumerate() {
        let row = array(row, "a matrix row");
        assert_eq!(row.len(), 6, "row {i} is not 6 long");
        let sum = number(&row_sums[i], "row sum");
        assert!(
            (sum - 1.0).abs() <= 0.005,
            "row sum {sum} of {} is not within 0.5 % of 1 (closed box)",
            names[i]
        );
        for (j, f) in row.iter().enumerate() {
            let f = number(f, "a view factor");
            if i == j {
                assert_eq!(
                    f, 0.0,
                    "a planar face does not see itself: F[{i}][{i}] = {f}"
                );
                continue;
            }
            let (expected, kind) = if names[j] == opposite_face(names[i]) {
                (F_OPPOSITE, "opposite")
            } else {
                (F_ADJACENT, "adjacent")
            };
            assert!(
                relative_difference(f, expected) <= 0.005,
                "F({} → {}) = {f}, {kind} faces should be {expected} within 0.5 %",
                names[i],
                names[j]
            );
        }
    }
}

#[test]
fn viewfactors_csv_is_the_default_for_a_csv_output() {
    let dir = tempdir();
    let out = dir.path().join("F.csv");
    let mut args = vec!["viewfactors", "furnace", "-o", text(&out)];
    args.extend(FAST_MESH);
    assert_success(&run_in(dir.path(), &args));
    let csv = fs::read_to_string(&out).expect("read the CSV");

    let mut lines = csv.lines();
    let header = lines.next().expect("a header row");
    assert!(
        header.starts_with("surface,area_m2,"),
        "header {header:?} must start with `surface,area_m2,`"
    );
    assert!(
        header.ends_with(",row_sum"),
        "header {header:?} must end with `,row_sum`"
    );
    assert_eq!(header.split(',').count(), 2 + 6 + 1, "header {header:?}");
    let rows: Vec<&str> = lines.filter(|l| !l.is_empty()).collect();
    assert_eq!(rows.len(), 6, "6 data rows expected:\n{csv}");
    for row in rows {
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!(fields.len(), 9, "row {row:?}");
        let sum: f64 = fields[8].parse().expect("a numeric row sum");
        assert!((sum - 1.0).abs() <= 0.005, "row sum in {row:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// 3. `radiosity scenes`
// ---------------------------------------------------------------------------------------------

#[test]
fn scenes_lists_cornell_and_furnace() {
    let dir = tempdir();
    let output = run_in(dir.path(), &["scenes"]);
    assert_success(&output);
    let listed: Vec<String> = stdout_of(&output)
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect();
    for name in ["cornell", "furnace"] {
        assert!(
            listed.iter().any(|n| n == name),
            "{name} is not listed: {listed:?}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 4. `radiosity render`: image formats
// ---------------------------------------------------------------------------------------------

fn render_furnace(dir: &Path, file: &str) -> (Output, PathBuf) {
    let out = dir.join(file);
    let mut args = vec!["render", "furnace", "-o", text(&out)];
    args.extend(FAST_IMAGE);
    args.extend(FAST_MESH);
    (run_in(dir, &args), out)
}

#[test]
fn render_png_has_the_requested_size() {
    let dir = tempdir();
    let (output, out) = render_furnace(dir.path(), "x.png");
    assert_success(&output);
    let bytes = fs::read(&out).expect("read the PNG");
    assert!(bytes.len() > 33, "PNG too short: {} bytes", bytes.len());
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    // The first chunk is IHDR: length 13, type, then width and height as big-endian u32.
    assert_eq!(&bytes[8..12], &13u32.to_be_bytes(), "IHDR length");
    assert_eq!(&bytes[12..16], b"IHDR");
    assert_eq!(&bytes[16..20], &16u32.to_be_bytes(), "width");
    assert_eq!(&bytes[20..24], &16u32.to_be_bytes(), "height");
    assert_eq!(entries(dir.path()), vec!["x.png".to_string()]);
}

#[test]
fn render_exr_starts_with_the_openexr_magic() {
    let dir = tempdir();
    let (output, out) = render_furnace(dir.path(), "x.exr");
    assert_success(&output);
    let bytes = fs::read(&out).expect("read the EXR");
    assert!(bytes.len() > 4);
    assert_eq!(&bytes[..4], &[0x76, 0x2f, 0x31, 0x01], "OpenEXR magic");
    assert_eq!(entries(dir.path()), vec!["x.exr".to_string()]);
}

#[test]
fn render_unknown_extension_fails_listing_the_supported_ones_and_writes_nothing() {
    let dir = tempdir();
    let (output, out) = render_furnace(dir.path(), "x.bmp");
    assert_eq!(output.status.code(), Some(1), "{}", describe(&output));
    let message = stderr_of(&output);
    assert!(message.contains("bmp"), "names the extension: {message}");
    for supported in [".png", ".exr", ".pfm"] {
        assert!(message.contains(supported), "lists {supported}: {message}");
    }
    assert!(!out.exists());
    assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
}

// ---------------------------------------------------------------------------------------------
// 5. Bad input: exit 1, file and element named, a fix, no output
// ---------------------------------------------------------------------------------------------

#[test]
fn the_valid_test_scene_is_accepted_by_every_command() {
    // Guards the rejection tests below: each breaks exactly one thing of this scene.
    let (dir, path) = scene_dir(&scene_text(&lit_scene()));
    for command in ["solve", "render", "viewfactors"] {
        let out = dir.path().join(output_name(command));
        let mut args = vec![command, text(&path), "-o", text(&out)];
        args.extend(FAST_MESH);
        if command == "render" {
            args.extend(FAST_IMAGE);
        }
        assert_success(&run_in(dir.path(), &args));
        assert!(out.exists(), "{command} wrote no {}", out.display());
    }
}

#[test]
fn truncated_json_is_rejected_with_line_and_column() {
    let full = scene_text(&lit_scene());
    let truncated = &full[..full.len() / 2];
    let (message, line, column) = assert_unparsable(truncated, &[]);
    let lines = truncated.lines().count();
    assert!(
        (1..=lines).contains(&line) && column >= 1,
        "line {line} column {column} is not a position in the {lines}-line file: {message}"
    );
}

#[test]
fn unknown_key_is_rejected_naming_the_key_and_its_line() {
    let mut scene = lit_scene();
    scene["materials"]["chalk"]["colour"] = json!(0.5);
    let json_text = scene_text(&scene);
    let expected_line = line_containing(&json_text, "\"colour\"");
    let (message, line, _) = assert_unparsable(&json_text, &["colour"]);
    assert_eq!(line, expected_line, "the line of \"colour\": {message}");
}

#[test]
fn nan_reflectance_is_a_parse_error_with_line_and_column() {
    let mut scene = lit_scene();
    let placeholder = 0.123_456_789;
    scene["materials"]["chalk"]["reflectance"] = json!(placeholder);
    let json_text = scene_text(&scene).replace(&placeholder.to_string(), "NaN");
    let expected_line = line_containing(&json_text, "NaN");
    let (message, line, column) = assert_unparsable(&json_text, &[]);
    assert_eq!(line, expected_line, "the line of NaN: {message}");
    assert!(column >= 1, "{message}");
}

#[test]
fn reflectance_of_one_is_rejected_naming_the_material() {
    let mut scene = lit_scene();
    scene["materials"]["chalk"]["reflectance"] = json!(1.0);
    assert_invalid(&scene, &[], &["material \"chalk\"", "reflectance"]);
}

#[test]
fn reflectance_above_one_is_rejected_naming_the_material() {
    let mut scene = lit_scene();
    scene["materials"]["chalk"]["reflectance"] = json!(1.5);
    assert_invalid(&scene, &[], &["material \"chalk\"", "reflectance", "1.5"]);
}

#[test]
fn negative_reflectance_is_rejected_naming_the_material() {
    let mut scene = lit_scene();
    scene["materials"]["chalk"]["reflectance"] = json!(-0.1);
    assert_invalid(&scene, &[], &["material \"chalk\"", "reflectance", "-0.1"]);
}

#[test]
fn negative_emission_is_rejected_naming_the_material() {
    let mut scene = lit_scene();
    scene["materials"]["chalk"]["emission"] = json!(-1.0);
    assert_invalid(&scene, &[], &["material \"chalk\"", "emission"]);
}

#[test]
fn unknown_material_is_rejected_naming_the_surface_and_the_material() {
    let mut scene = lit_scene();
    floor(&mut scene)["material"] = json!("unobtainium");
    assert_invalid(&scene, &[], &["surface \"floor\"", "\"unobtainium\""]);
}

#[test]
fn duplicate_surface_name_is_rejected_naming_the_surface() {
    let mut scene = lit_scene();
    let mut twin = floor(&mut scene).clone();
    twin["polygon"] = json!([[0, 0.5, 0], [0, 0.5, 1], [1, 0.5, 1], [1, 0.5, 0]]);
    scene["surfaces"]
        .as_array_mut()
        .expect("surfaces")
        .push(twin);
    assert_invalid(&scene, &[], &["surface \"floor\"", "already used"]);
}

#[test]
fn grossly_non_planar_quad_is_rejected_naming_the_surface() {
    let mut scene = lit_scene();
    // One corner of the 1 m quad lifted by 0.5 m.
    floor(&mut scene)["polygon"] = json!([[0, 0, 0], [0, 0, 1], [1, 0.5, 1], [1, 0, 0]]);
    assert_invalid(&scene, &[], &["surface \"floor\"", "planar"]);
}

#[test]
fn bow_tie_quad_is_rejected_as_self_intersecting() {
    let mut scene = lit_scene();
    floor(&mut scene)["polygon"] = json!([[0, 0, 0], [1, 0, 1], [0, 0, 1], [1, 0, 0]]);
    assert_invalid(&scene, &[], &["surface \"floor\"", "cross"]);
}

#[test]
fn zero_area_polygon_is_rejected_naming_the_surface() {
    let mut scene = lit_scene();
    floor(&mut scene)["polygon"] = json!([[0, 0, 0], [0.5, 0, 0.5], [1, 0, 1]]);
    assert_invalid(&scene, &[], &["surface \"floor\"", "zero area"]);
}

#[test]
fn two_vertex_polygon_is_rejected_naming_the_surface() {
    let mut scene = lit_scene();
    floor(&mut scene)["polygon"] = json!([[0, 0, 0], [1, 0, 1]]);
    assert_invalid(&scene, &[], &["surface \"floor\"", "3 vertices"]);
}

#[test]
fn hole_outside_its_polygon_is_rejected_naming_the_surface() {
    let mut scene = lit_scene();
    floor(&mut scene)["holes"] = json!([[[2, 0, 2], [2, 0, 3], [3, 0, 3]]]);
    assert_invalid(&scene, &[], &["surface \"floor\"", "hole"]);
}

#[test]
fn unknown_units_are_rejected_naming_the_units() {
    let mut scene = lit_scene();
    scene["units"] = json!("furlong");
    assert_invalid(&scene, &[], &["units", "\"furlong\""]);
}

#[test]
fn camera_with_eye_at_its_target_is_rejected_naming_the_camera() {
    let mut scene = lit_scene();
    scene["cameras"]["stare"] = json!({
        "eye": [0.5, 0.5, 0.5],
        "target": [0.5, 0.5, 0.5],
        "fov_y": 40
    });
    assert_invalid(&scene, &["--camera", "stare"], &["camera \"stare\""]);
}

#[test]
fn render_unknown_camera_fails_listing_the_cameras() {
    let dir = tempdir();
    let out = dir.path().join("out.png");
    let mut args = vec!["render", "cornell", "--camera", "nosuch", "-o", text(&out)];
    args.extend(FAST_IMAGE);
    args.extend(FAST_MESH);
    let output = run_in(dir.path(), &args);
    assert_eq!(output.status.code(), Some(1), "{}", describe(&output));
    let message = stderr_of(&output);
    assert!(
        message.contains("\"nosuch\""),
        "names the camera: {message}"
    );
    assert!(message.contains("default"), "lists the cameras: {message}");
    assert!(message.contains("Fix"), "says how to fix it: {message}");
    assert!(!out.exists());
    assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
}

#[test]
fn missing_scene_file_is_rejected_naming_the_path() {
    for command in ["solve", "render", "viewfactors"] {
        let dir = tempdir();
        let scene = dir.path().join("nosuch.json");
        let out = dir.path().join(output_name(command));
        let mut args = vec![command, text(&scene), "-o", text(&out)];
        args.extend(FAST_MESH);
        if command == "render" {
            args.extend(FAST_IMAGE);
        }
        let output = run_in(dir.path(), &args);
        assert_eq!(output.status.code(), Some(1), "{}", describe(&output));
        let message = stderr_of(&output);
        assert!(message.contains(text(&scene)), "names the path: {message}");
        assert!(message.contains("Fix"), "says how to fix it: {message}");
        assert!(!out.exists());
        assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
    }
}

#[test]
fn missing_relative_scene_file_is_rejected_naming_the_path() {
    let dir = tempdir();
    let output = run_in(
        dir.path(),
        &["solve", "nosuch.json", "-o", "out.json", "--elements", "60"],
    );
    assert_eq!(output.status.code(), Some(1), "{}", describe(&output));
    let message = stderr_of(&output);
    assert!(message.contains("nosuch.json"), "names the path: {message}");
    assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
}

/// [`lit_scene`] with the lamp turned off.
fn dark_scene() -> Value {
    let mut scene = lit_scene();
    scene["materials"]["lamp"] = json!({ "reflectance": 0.3 });
    scene
}

#[test]
fn scene_without_emitter_cannot_be_solved_or_rendered() {
    let scene = scene_text(&dark_scene());
    for command in ["solve", "render"] {
        let (dir, path) = scene_dir(&scene);
        let out = dir.path().join(output_name(command));
        let mut args = vec![command, text(&path), "-o", text(&out)];
        args.extend(FAST_MESH);
        if command == "render" {
            args.extend(FAST_IMAGE);
        }
        let output = run_in(dir.path(), &args);
        assert_eq!(output.status.code(), Some(1), "{}", describe(&output));
        let message = stderr_of(&output);
        assert!(message.contains(text(&path)), "names the file: {message}");
        assert!(message.contains("Fix"), "says how to fix it: {message}");
        assert!(
            message.contains("\"emission\""),
            "tells how to add a light (a material with an \"emission\"): {message}"
        );
        assert!(!out.exists());
        assert_eq!(entries(dir.path()), vec![SCENE_FILE.to_string()]);
    }
}

#[test]
fn scene_without_emitter_still_has_view_factors() {
    let (dir, path) = scene_dir(&scene_text(&dark_scene()));
    let out = dir.path().join("F.json");
    let mut args = vec!["viewfactors", text(&path), "-o", text(&out)];
    args.extend(FAST_MESH);
    assert_success(&run_in(dir.path(), &args));
    let vf = read_json(&out);
    assert_eq!(array(&vf["surfaces"], "surfaces").len(), 2, "{vf}");
    // Two parallel unit squares 1 m apart: F ≈ 0.1998 both ways.
    for row in array(&vf["matrix"], "matrix") {
        let row = array(row, "a matrix row");
        let seen = number(&row[0], "F").max(number(&row[1], "F"));
        assert!(
            relative_difference(seen, 0.199825) <= 0.01,
            "F between parallel unit squares 1 m apart: {vf}"
        );
    }
}

/// The text of one polygon message ends in a full stop, and `Error::InvalidScene` adds another
/// before "Fix:"; the result reads "…diameter of 1.500.. Fix: …".
#[test]
fn invalid_polygon_message_has_no_doubled_full_stop() {
    let mut scene = lit_scene();
    floor(&mut scene)["polygon"] = json!([[0, 0, 0], [0.5, 0, 0.5], [1, 0, 1]]);
    let message = assert_invalid(&scene, &[], &["surface \"floor\""]);
    assert!(!message.contains(".."), "doubled full stop in {message:?}");
}

// ---------------------------------------------------------------------------------------------
// 6. Usage errors: exit 2
// ---------------------------------------------------------------------------------------------

#[test]
fn usage_errors_exit_with_status_2() {
    let cases: [&[&str]; 5] = [
        &["frobnicate"],
        &["solve", "furnace", "--no-such-option"],
        &["solve", "furnace", "--solver", "nosuch"],
        &["solve", "furnace", "--elements", "abc"],
        &["--threads", "0", "solve", "furnace", "--elements", "60"],
    ];
    for args in cases {
        let dir = tempdir();
        let output = run_in(dir.path(), args);
        assert_eq!(
            output.status.code(),
            Some(2),
            "`radiosity {}`\n{}",
            args.join(" "),
            describe(&output)
        );
        assert!(!stderr_of(&output).is_empty(), "no message for {args:?}");
        assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
    }
}

// ---------------------------------------------------------------------------------------------
// 7. Thread count does not change results
// ---------------------------------------------------------------------------------------------

fn cornell_on_threads(dir: &Path, threads: &str) -> Value {
    let mut args = vec!["--threads", threads];
    args.extend(FAST_MESH);
    solve_json(dir, &format!("threads{threads}"), "cornell", &args)
}

#[test]
fn threads_do_not_change_surface_radiosity_iterations_or_residual() {
    let dir = tempdir();
    let one = cornell_on_threads(dir.path(), "1");
    let two = cornell_on_threads(dir.path(), "2");
    assert_eq!(
        serde_json::to_string(&one["surfaces"]).expect("serialise"),
        serde_json::to_string(&two["surfaces"]).expect("serialise"),
        "surfaces differ between 1 and 2 threads"
    );
    assert_eq!(one["report"]["iterations"], two["report"]["iterations"]);
    assert_eq!(
        one["report"]["residual"].to_string(),
        two["report"]["residual"].to_string(),
        "residual differs between 1 and 2 threads"
    );
}

#[test]
fn threads_do_not_change_any_non_timing_field_of_the_solve_json() {
    let dir = tempdir();
    let one = without_timings(cornell_on_threads(dir.path(), "1"));
    let two = without_timings(cornell_on_threads(dir.path(), "2"));
    let one_text = serde_json::to_string_pretty(&one).expect("serialise");
    let two_text = serde_json::to_string_pretty(&two).expect("serialise");
    let differing: Vec<(&str, &str)> = one_text
        .lines()
        .zip(two_text.lines())
        .filter(|(a, b)| a != b)
        .collect();
    assert!(
        one_text == two_text,
        "1 and 2 threads differ outside the timings (1 thread | 2 threads): {differing:#?}"
    );
}

// ---------------------------------------------------------------------------------------------
// 8. Solvers agree; Jacobi needs more sweeps than Gauss-Seidel
// ---------------------------------------------------------------------------------------------

#[test]
fn jacobi_needs_more_sweeps_than_gauss_seidel_and_all_solvers_agree() {
    let dir = tempdir();
    let solve_with = |solver: &str| {
        solve_json(
            dir.path(),
            solver,
            "cornell",
            &[
                "--solver",
                solver,
                "--tolerance",
                "1e-6",
                "--elements",
                "100",
                "--quiet",
            ],
        )
    };
    let jacobi = solve_with("jacobi");
    let gauss_seidel = solve_with("gauss-seidel");
    let direct = solve_with("direct");

    let sweeps = |d: &Value| {
        d["report"]["iterations"]
            .as_u64()
            .unwrap_or_else(|| panic!("report.iterations: {}", d["report"]))
    };
    assert!(
        sweeps(&jacobi) > sweeps(&gauss_seidel),
        "Jacobi {} sweeps, Gauss-Seidel {}",
        sweeps(&jacobi),
        sweeps(&gauss_seidel)
    );
    for d in [&jacobi, &gauss_seidel] {
        assert!(number(&d["report"]["residual"], "residual") <= 1e-6);
    }

    let j = radiosity_by_surface(&jacobi);
    let g = radiosity_by_surface(&gauss_seidel);
    let x = radiosity_by_surface(&direct);
    assert_close_radiosity(&j, &g, 1e-3, "jacobi vs gauss-seidel");
    assert_close_radiosity(&j, &x, 1e-3, "jacobi vs direct");
    assert_close_radiosity(&g, &x, 1e-3, "gauss-seidel vs direct");
}

#[test]
fn auto_solver_says_what_it_chose() {
    let dir = tempdir();
    let small = dir.path().join("small.json");
    let output = run_in(
        dir.path(),
        &["solve", "cornell", "--elements", "300", "-o", text(&small)],
    );
    assert_success(&output);
    assert!(
        stderr_of(&output).contains("solver: gauss-seidel (auto"),
        "{}",
        describe(&output)
    );
    assert_eq!(read_json(&small)["report"]["solver"], "gauss-seidel");

    // Past the dense limit the hierarchical solver takes over, and no matrix is made.
    let big = dir.path().join("big.json");
    let output = run_in(
        dir.path(),
        &["solve", "cornell", "--elements", "12000", "-o", text(&big)],
    );
    assert_success(&output);
    assert!(
        stderr_of(&output).contains("solver: hierarchical (auto"),
        "{}",
        describe(&output)
    );
    let json = read_json(&big);
    assert_eq!(json["report"]["solver"], "hierarchical");
    assert!(json["form_factors"].is_null());
    assert!(number(&json["hierarchy"]["links"], "links") > 0.0);
    assert_eq!(json["solver_choice"], "hierarchical");
}

#[test]
fn bench_runs_dense_and_hierarchical_cases() {
    let dir = tempdir();
    let output = run_in(
        dir.path(),
        &[
            "bench",
            "--elements",
            "200",
            "--hierarchical",
            "3000",
            "--width",
            "16",
            "--height",
            "16",
            "--json",
            "-q",
        ],
    );
    assert_success(&output);
    let json: Value = serde_json::from_str(&stdout_of(&output)).expect("bench prints JSON");
    let dense = &array(&json["cases"], "cases")[0];
    assert!(number(&dense["form_factor_rays"], "rays") > 0.0);
    let hier = &array(&json["hierarchical_cases"], "hierarchical cases")[0];
    let elements = number(&hier["elements"], "elements");
    assert!((2500.0..3600.0).contains(&elements), "{elements} leaves");
    let links = number(&hier["links"], "links");
    assert!(
        links > elements && links < elements * elements / 4.0,
        "{links} links"
    );
    assert!(number(&hier["visibility_rays"], "rays") > 0.0);
    assert!(hier["peak_memory_bytes"].is_u64() || hier["peak_memory_bytes"].is_null());
}

/// More elements than memory holds: refused before any meshing, saying how much would be
/// needed and what to do, with no output left behind. A billion elements fit no machine
/// even hierarchically; 300 000 fit hierarchically but their dense matrix (360 GB) does not.
#[test]
fn too_many_elements_for_memory_are_refused_before_meshing() {
    for (solver, elements, needle, fix) in [
        ("auto", "1000000000", "mesh and hierarchy of", "--elements"),
        (
            "jacobi",
            "300000",
            "dense form-factor matrix",
            "--solver hierarchical",
        ),
    ] {
        let dir = tempdir();
        let out = dir.path().join("out.json");
        let args = [
            "solve",
            "furnace",
            "--solver",
            solver,
            "--elements",
            elements,
            "--quiet",
            "-o",
            text(&out),
        ];
        let output = run_in(dir.path(), &args);
        assert_eq!(output.status.code(), Some(1), "{}", describe(&output));
        let message = stderr_of(&output);
        assert!(
            message.contains(needle),
            "says what would not fit: {message}"
        );
        assert!(message.contains(fix), "says how to fix it: {message}");
        assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
    }
}

/// `--quality` of `solve`: `draft` is the uniform mesh that `solve` made before it had
/// presets, `default` refines a coarser base where the light changes (the per-surface
/// accuracy of that pipeline is asserted against the path tracer in the library's
/// tests/quality.rs, which solves it as the render's high preset).
#[test]
fn solve_presets_mesh_as_documented() {
    let dir = TempDir::new().expect("temp dir");
    let draft = solve_json(
        dir.path(),
        "draft",
        "cornell",
        &["--quiet", "--quality", "draft"],
    );
    let uniform = solve_json(
        dir.path(),
        "uniform",
        "cornell",
        &["--quiet", "--quality", "draft", "--elements", "2000"],
    );
    assert_eq!(
        draft["elements"], uniform["elements"],
        "draft is the uniform 2000"
    );
    let refined = solve_json(dir.path(), "default", "cornell", &["--quiet"]);
    let (n_draft, n_refined) = (
        draft["elements"].as_u64().expect("elements"),
        refined["elements"].as_u64().expect("elements"),
    );
    // 1 000 base elements split at shadows, contacts and gradients: more than draft's
    // uniform 2 000, and within the dense limit the refinement stops at.
    assert!(
        n_refined > n_draft && n_refined <= 10_000,
        "{n_draft} -> {n_refined}"
    );
    // The short block's face that looks away from the light, lit only by the walls, is too
    // bright on the uniform mesh (+8 % against the path tracer, BENCHMARKS.md); refinement
    // makes it darker, never brighter.
    let face = |d: &Value| radiosity_by_surface(d)["short_side_2"].iter().sum::<f64>();
    assert!(
        face(&refined) < face(&draft),
        "{} vs {}",
        face(&refined),
        face(&draft)
    );
}

/// With two light groups, `solve` lists them and gives each surface each group's share, which
/// sum to its radiosity; the summary says the groups were solved.
#[test]
fn solve_reports_each_light_groups_share() {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/two-groups.json");
    let dir = tempdir();
    let out = run_in(
        dir.path(),
        &[
            "solve",
            scene.to_str().expect("a UTF-8 path"),
            "--quality",
            "draft",
            "--elements",
            "200",
            "--tolerance",
            "1e-9",
            "-o",
            "room.json",
        ],
    );
    assert_success(&out);
    assert!(
        stderr_of(&out).contains("2 light groups"),
        "{}",
        describe(&out)
    );
    let doc = read_json(&dir.path().join("room.json"));
    assert_eq!(doc["light_groups"], json!(["ceiling", "desk"]));
    for surface in array(&doc["surfaces"], "surfaces") {
        let shares = array(&surface["group_radiosity"], "group_radiosity");
        assert_eq!(shares.len(), 2);
        for c in 0..3 {
            let total = number(&surface["radiosity"][c], "radiosity");
            let sum = number(&shares[0][c], "share") + number(&shares[1][c], "share");
            assert!(relative_difference(sum, total) < 1e-6, "{surface}");
        }
    }
    // One group: no list, no shares (the document is as it always was).
    let out = run_in(
        dir.path(),
        &["solve", "cornell", "--quality", "draft", "-o", "box.json"],
    );
    assert_success(&out);
    let doc = read_json(&dir.path().join("box.json"));
    assert!(doc.get("light_groups").is_none());
    assert!(doc["surfaces"][0].get("group_radiosity").is_none());
}

/// A non-finite exposure would write a black (NaN) or white (inf) PNG: a usage error, before
/// any work, and nothing is written.
#[test]
fn a_non_finite_exposure_is_a_usage_error() {
    let dir = tempdir();
    for exposure in ["NaN", "inf", "-inf", "bright"] {
        let option = format!("--exposure={exposure}");
        let out = run_in(dir.path(), &["render", "cornell", "-o", "x.png", &option]);
        assert_eq!(out.status.code(), Some(2), "{exposure}: {}", describe(&out));
        assert!(stderr_of(&out).contains("--exposure"), "{}", describe(&out));
        assert!(!dir.path().join("x.png").exists());
    }
}

/// An output that is the scene itself is refused before any work, and the scene is left as it
/// was, through any spelling of the path or a link to it.
#[test]
fn an_output_onto_the_scene_is_refused() {
    let (dir, scene) = scene_dir(&scene_text(&lit_scene()));
    let before = fs::read(&scene).expect("read the scene");
    let name = scene
        .file_name()
        .and_then(|n| n.to_str())
        .expect("a name")
        .to_string();
    let dotted = format!("./{name}");
    #[cfg(unix)]
    std::os::unix::fs::symlink(&scene, dir.path().join("link.json")).expect("symlink");
    let cases: Vec<Vec<&str>> = vec![
        vec!["solve", &name, "-o", &name],
        vec!["solve", &name, "-o", &dotted],
        vec!["solve", &name, "--elements-out", &name],
        vec!["viewfactors", &name, "-o", &name],
        #[cfg(unix)]
        vec!["solve", &name, "-o", "link.json"],
    ];
    for args in cases {
        let out = run_in(dir.path(), &args);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", describe(&out));
        assert!(
            stderr_of(&out).contains("itself"),
            "{args:?}: {}",
            describe(&out)
        );
        assert_eq!(
            fs::read(&scene).expect("read the scene"),
            before,
            "{args:?}"
        );
    }
    // A model exported once and given back as the scene: `export` may not write over it.
    let made = run_in(
        dir.path(),
        &[
            "export",
            "cornell",
            "--quality",
            "draft",
            "--elements",
            "100",
            "-o",
            "room.glb",
        ],
    );
    assert_success(&made);
    let model = fs::read(dir.path().join("room.glb")).expect("read the model");
    let out = run_in(dir.path(), &["export", "room.glb", "-o", "room.glb"]);
    assert_eq!(out.status.code(), Some(1), "{}", describe(&out));
    assert!(stderr_of(&out).contains("itself"), "{}", describe(&out));
    assert_eq!(fs::read(dir.path().join("room.glb")).expect("read"), model);
}

/// `-o` through a symbolic link writes the file it points to (the link stays a link), and
/// `-o` a FIFO writes into the pipe instead of replacing it with a file (a FIFO rather than
/// `/dev/null`, so that a regression cannot replace the machine's /dev/null).
#[cfg(unix)]
#[test]
fn outputs_follow_links_and_write_into_pipes() {
    let dir = tempdir();
    fs::create_dir(dir.path().join("real")).expect("mkdir");
    std::os::unix::fs::symlink("real/box.json", dir.path().join("box.json")).expect("symlink");
    let solve = [
        "solve",
        "cornell",
        "--quality",
        "draft",
        "--elements",
        "100",
        "-o",
    ];
    let out = run_in(dir.path(), &[&solve[..], &["box.json"]].concat());
    assert_success(&out);
    let link = fs::symlink_metadata(dir.path().join("box.json")).expect("the link");
    assert!(link.file_type().is_symlink(), "the link was replaced");
    assert!(read_json(&dir.path().join("real/box.json"))["surfaces"].is_array());

    let fifo = dir.path().join("pipe.json");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(
        made.is_ok_and(|s| s.success()),
        "mkfifo (coreutils) makes the pipe"
    );
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || fs::read_to_string(fifo))
    };
    let out = run_in(dir.path(), &[&solve[..], &["pipe.json"]].concat());
    assert_success(&out);
    let text = reader.join().expect("the reader").expect("read the pipe");
    assert!(serde_json::from_str::<Value>(&text).is_ok_and(|v| v["surfaces"].is_array()));
    use std::os::unix::fs::FileTypeExt as _;
    let kind = fs::symlink_metadata(&fifo).expect("the pipe").file_type();
    assert!(kind.is_fifo(), "the pipe is still a pipe");
    assert!(
        entries(dir.path()).iter().all(|e| !e.contains(".tmp-")),
        "no temporaries left"
    );
}
