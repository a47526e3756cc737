//! Tests of `radiosity compare`: differences whose relative errors are known exactly, the
//! difference image, the failures, and the reference render compared with itself.
//!
//! Each test writes its images (as EXR, which keeps the values exactly) into its own directory
//! under the system temporary directory, removed at the end.

use radiosity::io::image_file::{Image, read_image, tone_map_srgb8, write_image};
use radiosity::tools::compare::{colour_map, legend_width};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;

use common::{Scratch, describe};

/// Writes `image` under `name` in `dir` (as EXR: the values exactly) and returns its path.
fn write_exr(dir: &Scratch, name: &str, image: &Image) -> PathBuf {
    let path = dir.path(name);
    write_image(&path, image, 0.0).expect("write a test image");
    path
}

fn compare_cmd(a: &Path, b: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_radiosity"))
        .arg("compare")
        .arg(a)
        .arg(b)
        .args(extra)
        .output()
        .expect("start the radiosity binary")
}

/// Runs `radiosity compare A B --json EXTRA...`, expects success, returns the JSON.
fn compare_json(a: &Path, b: &Path, extra: &[&str]) -> Value {
    let mut args = vec!["--json"];
    args.extend_from_slice(extra);
    let out = compare_cmd(a, b, &args);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&out));
    serde_json::from_slice(&out.stdout).expect("the output is JSON")
}

fn constant(width: usize, height: usize, rgb: [f32; 3]) -> Image {
    Image {
        width,
        height,
        pixels: vec![rgb; width * height],
    }
}

fn num(v: &Value) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("expected a number, got {v}"))
}

fn assert_close(got: f64, want: f64, tolerance: f64, what: &str) {
    assert!(
        (got - want).abs() <= tolerance,
        "{what}: got {got}, want {want} (±{tolerance})"
    );
}

#[test]
fn two_percent_brighter_everywhere() {
    let dir = Scratch::new("two-percent");
    let b = write_exr(&dir, "b.exr", &constant(12, 10, [0.5; 3]));
    let a = write_exr(&dir, "a.exr", &constant(12, 10, [0.5 * 1.02; 3]));
    let json = compare_json(&a, &b, &[]);
    // 0.51 is not exact in f32: within its rounding (6e-8 relative).
    for c in 0..3 {
        assert_close(num(&json["relative_mae"][c]), 0.02, 1e-6, "MAE");
        assert_close(num(&json["relative_rmse"][c]), 0.02, 1e-6, "RMSE");
        assert_close(num(&json["mean_b"][c]), 0.5, 0.0, "mean B");
    }
    assert_close(
        num(&json["relative_mae_overall"]),
        0.02,
        1e-6,
        "overall MAE",
    );
    assert_close(
        num(&json["relative_rmse_overall"]),
        0.02,
        1e-6,
        "overall RMSE",
    );
    assert_eq!(json["width"], 12);
    assert_eq!(json["height"], 10);

    // The text form says the same.
    let out = compare_cmd(&a, &b, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("(12×10)"), "{text}");
    assert!(text.contains("relative MAE  r 2.00 %"), "{text}");
    assert!(text.contains("overall 2.00 %"), "{text}");
}

#[test]
fn zeroed_block_is_the_worst_tile_and_the_top_colour() {
    let dir = Scratch::new("block");
    let (w, h) = (32, 24);
    let (bx, by) = (12, 8);
    let reference = constant(w, h, [0.5; 3]);
    let mut test = reference.clone();
    for y in by..by + 4 {
        for x in bx..bx + 4 {
            test.set(x, y, [0.0; 3]);
        }
    }
    let b = write_exr(&dir, "b.exr", &reference);
    let a = write_exr(&dir, "a.exr", &test);
    let diff = dir.path("diff.png");
    let diff_arg = diff.to_string_lossy().into_owned();
    let json = compare_json(&a, &b, &["-o", &diff_arg, "--worst", "3"]);

    // Σ|A−B| = 16 × 0.5 per channel, Σ B = 0.5 W H: exactly 16 / (W H).
    let want = 16.0 / (w * h) as f64;
    for c in 0..3 {
        assert_eq!(num(&json["relative_mae"][c]), want);
    }
    assert_eq!(num(&json["relative_mae_overall"]), want);
    // RMSE: sqrt(16 × 0.25 / (W H)) / 0.5 = 4 / sqrt(W H).
    assert_close(
        num(&json["relative_rmse_overall"]),
        4.0 / ((w * h) as f64).sqrt(),
        1e-12,
        "RMSE",
    );
    let tiles = json["worst_tiles"].as_array().expect("worst_tiles");
    assert_eq!(tiles.len(), 1, "only one tile differs: {tiles:?}");
    let tile = &tiles[0];
    assert_eq!(
        (tile["x"].clone(), tile["y"].clone()),
        (bx.into(), by.into())
    );
    assert_eq!(
        (tile["width"].clone(), tile["height"].clone()),
        (4.into(), 4.into())
    );
    assert_close(num(&tile["relative_error"]), 1.0, 0.0, "tile error");
    assert_close(num(&tile["mean_a_luminance"]), 0.0, 0.0, "tile A");
    assert_close(num(&tile["mean_b_luminance"]), 0.5, 1e-6, "tile B");

    // The difference image: the image and the colour bar, block at the top colour.
    let png = read_image(&diff).expect("read the difference image");
    assert_eq!((png.width, png.height), (w + legend_width(h), h));
    let bytes = tone_map_srgb8(&png, 0.0);
    let at = |x: usize, y: usize| {
        let i = (y * png.width + x) * 3;
        [bytes[i], bytes[i + 1], bytes[i + 2]]
    };
    assert_eq!(at(bx + 1, by + 2), colour_map(1.0));
    assert_eq!(at(0, 0), colour_map(0.0));
    assert_eq!(at(w - 1, h - 1), colour_map(0.0));
    assert_eq!(dir.entries(), ["a.exr", "b.exr", "diff.png"]);
}

#[test]
fn per_channel_differences() {
    let dir = Scratch::new("channels");
    let mean_b = [0.4f32, 0.3, 0.2];
    let b = write_exr(&dir, "b.exr", &constant(8, 8, mean_b));
    let a = write_exr(&dir, "a.exr", &constant(8, 8, [0.4 * 1.1, 0.3 * 0.95, 0.2]));
    let json = compare_json(&a, &b, &[]);
    let want = [0.1, 0.05, 0.0];
    for c in 0..3 {
        assert_close(num(&json["relative_mae"][c]), want[c], 1e-6, "MAE");
        assert_close(num(&json["relative_rmse"][c]), want[c], 1e-6, "RMSE");
    }
    // Overall: each channel weighted by its mean.
    let overall = (0.1 * 0.4 + 0.05 * 0.3) / (0.4 + 0.3 + 0.2);
    assert_close(
        num(&json["relative_mae_overall"]),
        overall,
        1e-6,
        "overall MAE",
    );
    // Pooled RMSE: sqrt(mean over channels of d²) / mean over channels of B.
    let rmse = ((0.04f64.powi(2) + 0.015f64.powi(2)) / 3.0).sqrt() / 0.3;
    assert_close(
        num(&json["relative_rmse_overall"]),
        rmse,
        1e-6,
        "overall RMSE",
    );
}

#[test]
fn size_mismatch_names_both_files() {
    let dir = Scratch::new("size");
    let a = write_exr(&dir, "render.exr", &constant(16, 8, [0.5; 3]));
    let b = write_exr(&dir, "reference.exr", &constant(16, 16, [0.5; 3]));
    let out = compare_cmd(&a, &b, &[]);
    assert_eq!(out.status.code(), Some(1), "{}", describe(&out));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("render.exr") && err.contains("reference.exr"),
        "{err}"
    );
    assert!(err.contains("16×8") && err.contains("16×16"), "{err}");
    assert!(err.contains("reference's size"), "{err}");
    assert!(out.stdout.is_empty());
}

#[test]
fn missing_file_is_named() {
    let dir = Scratch::new("missing");
    let b = write_exr(&dir, "reference.exr", &constant(4, 4, [0.5; 3]));
    let missing = dir.path("no-such-render.exr");
    for (a, b) in [(&missing, &b), (&b, &missing)] {
        let out = compare_cmd(a, b, &[]);
        assert_eq!(out.status.code(), Some(1), "{}", describe(&out));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("no-such-render.exr"), "{err}");
    }
}

#[test]
fn non_png_output_fails_first_and_writes_nothing() {
    let dir = Scratch::new("jpg");
    let b = write_exr(&dir, "b.exr", &constant(4, 4, [0.5; 3]));
    let diff = dir.path("diff.jpg");
    let diff_arg = diff.to_string_lossy().into_owned();
    // A missing A shows that the extension is checked before anything is read.
    let out = compare_cmd(&dir.path("missing.exr"), &b, &["-o", &diff_arg]);
    assert_eq!(out.status.code(), Some(1), "{}", describe(&out));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("diff.jpg") && err.contains(".png"), "{err}");
    assert!(!err.contains("missing.exr"), "{err}");
    assert_eq!(dir.entries(), ["b.exr"]);
}

#[test]
fn non_finite_pixel_is_named() {
    let dir = Scratch::new("nan");
    let mut bad = constant(6, 4, [0.5; 3]);
    bad.set(3, 2, [0.5, 0.5, f32::INFINITY]);
    let a = write_exr(&dir, "bad.exr", &bad);
    let b = write_exr(&dir, "b.exr", &constant(6, 4, [0.5; 3]));
    let out = compare_cmd(&a, &b, &[]);
    assert_eq!(out.status.code(), Some(1), "{}", describe(&out));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.exr") && err.contains("image A"), "{err}");
    assert!(err.contains("(x 3, y 2)"), "{err}");
}

#[test]
fn reference_render_against_itself() {
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../radiosity/tests/data/reference/cornell_mitsuba_256.exr"
    ));
    let json = compare_json(path, path, &[]);
    assert_eq!(json["width"], 256);
    assert_eq!(json["height"], 256);
    assert_eq!(num(&json["relative_mae_overall"]), 0.0);
    assert_eq!(num(&json["relative_rmse_overall"]), 0.0);
    assert_eq!(json["worst_tiles"].as_array().map(Vec::len), Some(0));
    // The means the reference's settings file records.
    let want = [0.196_543_142, 0.127_522_379, 0.036_428_969];
    for c in 0..3 {
        assert_close(num(&json["mean_b"][c]), want[c], 1e-6, "mean B");
    }

    let out = compare_cmd(path, path, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("overall 0 %"), "{text}");
}
