//! `radiosity grid`: illuminance at grid points against closed forms, the grid's shape over a
//! surface with a hole, the image, and the refusals.

use serde_json::{Value, json};
use std::fs;
use std::path::Path;
use std::process::Output;

mod common;

use common::{Scratch, describe, run_in, stderr_of};

/// A coarse solve without progress output: the floor is black, so the solution matters only
/// for the gathered light, which is then zero.
const FAST: [&str; 6] = [
    "--quality",
    "draft",
    "--elements",
    "16",
    "--quiet",
    "--rays=16",
];

/// Half the side of the floor, metres.
const HALF: f64 = 2.0;
/// The point light's height over the floor, metres, and its luminous intensity, candela.
const LIGHT_HEIGHT: f64 = 2.0;
const CANDELA: f64 = 1000.0;

/// A black 4 m × 4 m floor at y = 0 facing up, under a white point light of [`CANDELA`] at
/// (0, [`LIGHT_HEIGHT`], 0).
fn floor_scene() -> Value {
    json!({
        "units": "m",
        "materials": {"black": {"reflectance": 0.0}},
        "surfaces": [{
            "name": "floor", "material": "black",
            "polygon": [[-HALF, 0, -HALF], [-HALF, 0, HALF], [HALF, 0, HALF], [HALF, 0, -HALF]]
        }],
        "lights": [{"type": "point", "position": [0, LIGHT_HEIGHT, 0], "candela": CANDELA}]
    })
}

fn write_scene(scratch: &Scratch, scene: &Value) {
    fs::write(scratch.path("scene.json"), scene.to_string()).expect("write the scene");
}

fn grid(scratch: &Scratch, args: &[&str]) -> Output {
    let mut all = vec!["grid", "scene.json"];
    all.extend_from_slice(args);
    all.extend_from_slice(&FAST);
    run_in(scratch.dir(), &all)
}

fn assert_success(output: &Output) {
    assert_eq!(output.status.code(), Some(0), "{}", describe(output));
}

/// The CSV's rows: x, y, z, lux, E_r, E_g, E_b.
fn read_csv(path: &Path) -> Vec<[f64; 7]> {
    let text = fs::read_to_string(path).expect("read the CSV");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x,y,z,lux,E_r,E_g,E_b"));
    lines
        .map(|line| {
            let fields: Vec<f64> = line
                .split(',')
                .map(|f| f.parse().unwrap_or_else(|_| panic!("not a number: {line}")))
                .collect();
            fields.try_into().expect("seven fields")
        })
        .collect()
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&fs::read_to_string(path).expect("read the JSON")).expect("parse it")
}

fn number(value: &Value) -> f64 {
    value
        .as_f64()
        .unwrap_or_else(|| panic!("not a number: {value}"))
}

/// Width and height of a PNG, from its IHDR chunk.
fn png_size(path: &Path) -> (usize, usize) {
    let bytes = fs::read(path).expect("read the PNG");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |k: usize| u32::from_be_bytes([bytes[k], bytes[k + 1], bytes[k + 2], bytes[k + 3]]);
    (be(16) as usize, be(20) as usize)
}

/// The illuminance of the point light at (x, h, z) on a horizontal plane at height `h`
/// over the floor: I cos³θ / d² with d the light's height over the plane.
fn cos_cubed_lux(x: f64, z: f64, plane: f64) -> f64 {
    let d = LIGHT_HEIGHT - plane;
    let r2 = x * x + z * z + d * d;
    let cos = d / r2.sqrt();
    CANDELA * cos.powi(3) / (d * d)
}

/// The lux of every point on the floor and on a work plane 0.5 m above it is the point
/// light's cos³ law within 0.1 %, and the summary is that of the rows.
#[test]
fn plane_illuminance_follows_the_cosine_cubed_law() {
    let scratch = Scratch::new("grid-cos3");
    write_scene(&scratch, &floor_scene());
    for (height, height_text) in [(0.0, "0"), (0.5, "0.5")] {
        let output = grid(
            &scratch,
            &[
                "--plane",
                "y=0",
                "--height",
                height_text,
                "--spacing",
                "0.5",
                "-o",
                "out.csv",
                "--json",
                "out.json",
            ],
        );
        assert_success(&output);
        let rows = read_csv(&scratch.path("out.csv"));
        // 8 × 8 cell centres over the 4 m box: ±0.25, ±0.75, ±1.25, ±1.75.
        assert_eq!(rows.len(), 64);
        let mut xs: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        assert_eq!(xs, [-1.75, -1.25, -0.75, -0.25, 0.25, 0.75, 1.25, 1.75]);
        for row in &rows {
            let [x, y, z, lux, r, g, b] = *row;
            assert!((y - height).abs() < 1e-12, "{row:?}");
            let expected = cos_cubed_lux(x, z, height);
            assert!(
                (lux - expected).abs() < 1e-3 * expected,
                "at ({x}, {y}, {z}): {lux} lx, the cos³ law gives {expected}"
            );
            // White light: equal channels, and lux = 683 · Y(E).
            assert!(
                (r - g).abs() < 1e-12 * r && (g - b).abs() < 1e-12 * g,
                "{row:?}"
            );
            assert!((lux - 683.0 * (0.2126 * r + 0.7152 * g + 0.0722 * b)).abs() < 1e-9 * lux);
        }
        let lux: Vec<f64> = rows.iter().map(|r| r[3]).collect();
        let min = lux.iter().copied().fold(f64::INFINITY, f64::min);
        let max = lux.iter().copied().fold(0.0, f64::max);
        let average = lux.iter().sum::<f64>() / lux.len() as f64;
        let document = read_json(&scratch.path("out.json"));
        let summary = &document["summary"];
        assert_eq!(summary["points"], 64);
        let close = |key: &str, value: f64| {
            let got = number(&summary[key]);
            assert!(
                (got - value).abs() <= 1e-12 * value,
                "{key}: {got} vs {value}"
            );
        };
        close("min_lux", min);
        close("average_lux", average);
        close("max_lux", max);
        close("uniformity", min / average);
        close("diversity", min / max);
        // The corners are darkest and the centre brightest: not a flat field.
        assert!(min < 0.5 * max, "{min} {max}");
        assert_eq!(
            (document["nx"].as_u64(), document["ny"].as_u64()),
            (Some(8), Some(8))
        );
        assert_eq!(document["plane"]["axis"], "y");
        assert_eq!(number(&document["plane"]["height"]), height);
        assert_eq!(document["units"]["position"], "m");
        assert_eq!(document["units"]["illuminance"], "lx");
        assert_eq!(document["units"]["irradiance"], "W/m^2");
        let points = document["points"].as_array().expect("points");
        assert_eq!(points.len(), 64);
        for (point, row) in points.iter().zip(&rows) {
            // serde_json's parser may round the last digit.
            assert!((number(&point["lux"]) - row[3]).abs() <= 1e-14 * row[3]);
            assert!((number(&point["position"][0]) - row[0]).abs() <= 1e-14);
        }
    }
}

/// On a floor with a hole (in centimetres), the points are those of the grid inside the
/// floor and outside the hole: none in the hole, as many as the area over the spacing²
/// within a row's worth.
#[test]
fn surface_grid_leaves_out_the_hole() {
    let scratch = Scratch::new("grid-hole");
    let (h0, h1, k0, k1) = (-33.0, 47.0, -21.0, 59.0);
    let mut scene = floor_scene();
    scene["units"] = json!("cm");
    scene["surfaces"][0]["polygon"] = json!([
        [-200, 0, -200],
        [-200, 0, 200],
        [200, 0, 200],
        [200, 0, -200]
    ]);
    scene["surfaces"][0]["holes"] = json!([[[h0, 0, k0], [h1, 0, k0], [h1, 0, k1], [h0, 0, k1]]]);
    scene["lights"][0]["position"] = json!([0, 200, 0]);
    write_scene(&scratch, &scene);
    let output = grid(
        &scratch,
        &[
            "--surface",
            "floor",
            "--spacing",
            "10",
            "-o",
            "out.csv",
            "--json",
            "out.json",
        ],
    );
    assert_success(&output);
    let rows = read_csv(&scratch.path("out.csv"));
    let area = 400.0 * 400.0 - (h1 - h0) * (k1 - k0);
    let expected = area / (10.0 * 10.0);
    let columns = 40.0;
    assert!(
        (rows.len() as f64 - expected).abs() <= columns,
        "{} points, the area over the spacing² is {expected}",
        rows.len()
    );
    // The grid has 40 × 40 cells; the hole takes some of them.
    assert!(rows.len() < 1600, "{}", rows.len());
    for row in &rows {
        let [x, y, z, lux, ..] = *row;
        assert!(
            !(h0 < x && x < h1 && k0 < z && z < k1),
            "a point in the hole: {row:?}"
        );
        assert!(
            x.abs() < 200.0 && z.abs() < 200.0,
            "a point off the floor: {row:?}"
        );
        assert_eq!(y, 0.0);
        // Positions in centimetres, the light 2 m over the floor.
        let expected = cos_cubed_lux(x / 100.0, z / 100.0, 0.0);
        assert!(
            (lux - expected).abs() < 1e-3 * expected,
            "{row:?}: {expected}"
        );
    }
    let document = read_json(&scratch.path("out.json"));
    assert_eq!(document["surface"]["name"], "floor");
    assert_eq!(document["units"]["position"], "cm");
    assert_eq!(
        document["summary"]["points"].as_u64(),
        Some(rows.len() as u64)
    );
    assert_eq!(
        (document["nx"].as_u64(), document["ny"].as_u64()),
        (Some(40), Some(40))
    );
}

/// The image is the grid's cells (32 pixels each for 8 × 8) and the colour bar that
/// `grid_image` draws for the same values.
#[test]
fn image_has_the_cells_and_the_colour_bar() {
    let scratch = Scratch::new("grid-image");
    write_scene(&scratch, &floor_scene());
    let output = grid(
        &scratch,
        &[
            "--plane",
            "y=0",
            "--spacing",
            "0.5",
            "-o",
            "out.csv",
            "--image",
            "out.png",
        ],
    );
    assert_success(&output);
    let lux: Vec<f64> = read_csv(&scratch.path("out.csv"))
        .iter()
        .map(|r| r[3])
        .collect();
    assert_eq!(lux.len(), 64);
    let expected = radiosity::tools::grid_image::grid_image(&lux, 8, 8, 32, "lx")
        .expect("draw the expected image");
    let (width, height) = png_size(&scratch.path("out.png"));
    assert_eq!(height, 8 * 32);
    assert_eq!((width, height), (expected.width, expected.height));
    assert!(width > 8 * 32 + 20, "no colour bar: {width}");
}

/// Each refusal exits with status 1 (2 for clap's usage errors), says what is wrong, and
/// writes no file.
#[test]
fn refusals_name_the_problem_and_write_nothing() {
    let scratch = Scratch::new("grid-errors");
    write_scene(&scratch, &floor_scene());
    let outputs = ["-o", "out.csv", "--json", "out.json", "--image", "out.png"];
    let cases: [(&[&str], i32, &[&str]); 5] = [
        (
            &["--plane", "y=1", "--spacing", "0.5"],
            1,
            &["outside the scene", "x -2 to 2, y 0 to 0, z -2 to 2"],
        ),
        (
            &["--plane", "y=0", "--spacing", "0.001"],
            1,
            &["16000000 points", "--spacing 0.004"],
        ),
        (
            &["--surface", "desk", "--spacing", "0.5"],
            1,
            &["no surface named \"desk\"", "\"floor\""],
        ),
        (
            &["--plane", "y=0", "--spacing", "0"],
            2,
            &["--spacing", "positive"],
        ),
        (
            &["--plane", "w=0", "--spacing", "0.5"],
            2,
            &["--plane", "AXIS=VALUE"],
        ),
    ];
    for (args, code, needles) in cases {
        let mut all = args.to_vec();
        all.extend_from_slice(&outputs);
        let output = grid(&scratch, &all);
        assert_eq!(
            output.status.code(),
            Some(code),
            "{args:?}: {}",
            describe(&output)
        );
        let message = stderr_of(&output);
        for needle in needles {
            assert!(
                message.contains(needle),
                "{args:?}: {needle:?} not in {message}"
            );
        }
        assert_eq!(scratch.entries(), ["scene.json"], "{args:?} wrote a file");
    }
    // An output onto the scene is refused before the work, and the scene survives.
    let before = fs::read(scratch.path("scene.json")).expect("read the scene");
    let output = grid(
        &scratch,
        &["--plane", "y=0", "--spacing", "0.5", "-o", "scene.json"],
    );
    assert_eq!(output.status.code(), Some(1), "{}", describe(&output));
    assert!(
        stderr_of(&output).contains("scene.json"),
        "{}",
        describe(&output)
    );
    assert_eq!(
        fs::read(scratch.path("scene.json")).expect("read it again"),
        before
    );
    assert_eq!(scratch.entries(), ["scene.json"]);
}

/// Without an output option the summary is printed as a table on standard output.
#[test]
fn without_outputs_the_summary_is_printed() {
    let scratch = Scratch::new("grid-table");
    write_scene(&scratch, &floor_scene());
    let output = grid(&scratch, &["--plane", "y=0", "--spacing", "0.5"]);
    assert_success(&output);
    let text = common::stdout_of(&output);
    let value = |key: &str| -> f64 {
        text.lines()
            .find_map(|l| l.strip_prefix(key))
            .and_then(|rest| rest.split_whitespace().next())
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{key} not in {text}"))
    };
    assert_eq!(value("points"), 64.0);
    // The centre points are 0.25 m off the axis on each side: the brightest.
    let brightest = cos_cubed_lux(0.25, 0.25, 0.0);
    assert!(
        (value("max") - brightest).abs() < 1e-3 * brightest,
        "{text}"
    );
    assert!(
        value("uniformity") > 0.0 && value("uniformity") < 1.0,
        "{text}"
    );
    assert_eq!(scratch.entries(), ["scene.json"]);
}

/// `render --false-colour lux` writes the illuminance of what the camera sees as a false-colour
/// PNG with its colour bar (wider than the render), and refuses a non-PNG output before work.
#[test]
fn render_false_colour_lux_writes_a_png_with_a_colour_bar() {
    let scratch = Scratch::new("false-colour");
    let mut scene = floor_scene();
    scene["cameras"] =
        json!({"top": {"eye": [0, 5, 0], "target": [0, 0, 0], "up": [0, 0, -1], "fov_y": 45}});
    write_scene(&scratch, &scene);
    let mut args = vec![
        "render",
        "scene.json",
        "--camera",
        "top",
        "--false-colour",
        "lux",
        "--width",
        "64",
        "--height",
        "48",
        "-o",
        "lux.png",
    ];
    // The solve options of FAST; its last, --rays, is grid's.
    args.extend_from_slice(&FAST[..5]);
    assert_success(&run_in(scratch.dir(), &args));
    let (width, height) = png_size(&scratch.path("lux.png"));
    assert_eq!(height, 48);
    assert!(width > 64, "the colour bar is beside the image: {width}");
    args[11] = "lux.exr";
    let refused = run_in(scratch.dir(), &args);
    assert_ne!(refused.status.code(), Some(0));
    assert!(
        stderr_of(&refused).contains(".png"),
        "{}",
        describe(&refused)
    );
    assert!(!scratch.path("lux.exr").exists());
}
