//! Inputs kept from fuzzing (`scripts/fuzz`, FUZZING.md): every file in
//! `tests/data/fuzz/TARGET/` goes through the same entry points as the fuzz target TARGET
//! (`fuzz/src/bin/TARGET.rs`), and must come back as `Ok` or a typed `Err`, without a panic,
//! within a time bound. The inputs that found a defect also have a test of their own below,
//! asserting the error they now give.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may panic on failure

mod common;

use radiosity::Error;
use radiosity::io::image_file::read_image;
use radiosity::io::scene_file::load_scene;
use radiosity::mesh::{Mesh, MeshOptions};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// The fuzz targets, each with the file name its input is written under.
const TARGETS: [(&str, &str); 8] = [
    ("scene_json", "input.json"),
    ("obj_mtl", "input.obj"),
    ("gltf", "input.gltf"),
    ("glb", "input.glb"),
    ("png", "input.png"),
    ("exr", "input.exr"),
    ("pfm", "input.pfm"),
    ("hdr", "input.hdr"),
];

/// Between the OBJ and the MTL in an `obj_mtl` input (as in `fuzz/src/lib.rs`).
const OBJ_MTL_SEPARATOR: &[u8] = b"\n#--- input.mtl ---\n";

/// How long one input may take (the fuzzer's hang limit is 2 s, on an optimised build).
const TIME_LIMIT: Duration = Duration::from_secs(20);

/// What the target did with the input: the error's message, or `None` for `Ok`.
type Outcome = Option<String>;

/// Runs `data` through `target` as the fuzz target does (the scene meshed at 64 elements),
/// in a scratch folder of its own.
fn run_target(target: &str, file_name: &str, data: &[u8]) -> Result<Outcome, Error> {
    let dir = common::scratch_dir(&format!("fuzz-{target}"));
    let mut data = data;
    if target == "obj_mtl" {
        let (obj, mtl) = match data
            .windows(OBJ_MTL_SEPARATOR.len())
            .position(|w| w == OBJ_MTL_SEPARATOR)
        {
            Some(at) => (&data[..at], &data[at + OBJ_MTL_SEPARATOR.len()..]),
            None => (data, &[][..]),
        };
        std::fs::write(dir.join("input.mtl"), mtl).unwrap();
        data = obj;
    }
    let path = dir.join(file_name);
    std::fs::write(&path, data).unwrap();
    let result = match target {
        "png" | "exr" | "pfm" | "hdr" => read_image(&path).map(|_| ()),
        _ => load_scene(&path).and_then(|scene| {
            let options = MeshOptions {
                target_elements: 64,
                max_element_area: None,
            };
            if options.estimated_elements(&scene)? <= 20_000 {
                Mesh::build(&scene, &options)?;
            }
            Ok(())
        }),
    };
    Ok(result.err().map(|e| e.to_string()))
}

/// [`run_target`] on another thread, failing the test with the file's name if it panics or
/// runs past [`TIME_LIMIT`].
fn run_bounded(target: &'static str, file_name: &'static str, input: &Path) -> Outcome {
    let data = std::fs::read(input).unwrap();
    let (send, receive) = mpsc::channel();
    let start = Instant::now();
    std::thread::spawn(move || {
        let outcome = std::panic::catch_unwind(|| run_target(target, file_name, &data));
        let _ = send.send(outcome);
    });
    match receive.recv_timeout(TIME_LIMIT) {
        Ok(Ok(Ok(outcome))) => outcome,
        Ok(Ok(Err(e))) => panic!("{}: the scratch folder failed: {e}", input.display()),
        Ok(Err(_)) => panic!("{}: the {target} reader panicked", input.display()),
        Err(_) => panic!(
            "{}: the {target} reader took more than {:?} (still running after {:?})",
            input.display(),
            TIME_LIMIT,
            start.elapsed()
        ),
    }
}

fn inputs(target: &str) -> Vec<PathBuf> {
    let dir = common::repo(&format!("crates/radiosity/tests/data/fuzz/{target}"));
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| entry.unwrap().path())
        .filter(|p| p.extension().is_none_or(|e| e != "md"))
        .collect();
    files.sort();
    files
}

/// The size of a kept `exr` input.
fn len(name: &str) -> u64 {
    let path = common::repo(&format!("crates/radiosity/tests/data/fuzz/exr/{name}"));
    std::fs::metadata(path).unwrap().len()
}

/// One file of `target`'s folder by name, its outcome.
fn outcome_of(target: &'static str, name: &str) -> Outcome {
    let file_name = TARGETS.iter().find(|(t, _)| *t == target).unwrap().1;
    let input = common::repo(&format!("crates/radiosity/tests/data/fuzz/{target}/{name}"));
    assert!(input.is_file(), "{} is missing", input.display());
    run_bounded(target, file_name, &input)
}

#[test]
fn every_kept_input_gives_ok_or_an_error_without_panic_or_hang() {
    for (target, file_name) in TARGETS {
        let files = inputs(target);
        // Each folder keeps at least the inputs that found new coverage, so an empty one
        // means the data went missing.
        assert!(!files.is_empty(), "no kept inputs for the {target} target");
        for input in &files {
            run_bounded(target, file_name, input);
        }
    }
}

/// The scene in `tests/data/fuzz/scene_json/NAME`, meshed at 64 elements like the fuzz target.
fn mesh_kept_scene(name: &str) -> Result<Mesh, Error> {
    let path = common::repo(&format!(
        "crates/radiosity/tests/data/fuzz/scene_json/{name}"
    ));
    let scene = load_scene(&path)?;
    Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: 64,
            max_element_area: None,
        },
    )
}

/// Found by `scene_json`: one corner of the Cornell box's lamp typed `548E8` for `548.8` made
/// the lamp a sliver quad 5.5e7 m long; its grid had 10^10 cells (from its side lengths, not
/// its area) and the process aborted allocating 30 GB. The grid now keeps to its area.
#[test]
fn a_sliver_quad_is_meshed_by_its_area_not_its_side_lengths() {
    assert_eq!(
        outcome_of("scene_json", "sliver-quad-548E8.json"),
        None,
        "the sliver scene is valid"
    );
    let mesh = mesh_kept_scene("sliver-quad-548E8.json").unwrap();
    assert!(
        (32..=128).contains(&mesh.len()),
        "{} elements for a target of 64",
        mesh.len()
    );
}

/// Issue 16, item 2 (its reproducer; the fuzzer did not reach it in its runs): a polygon
/// spanning ±1e50 m panicked in the BVH builder (its f32 boxes were infinite). It is now
/// refused, naming the surface.
#[test]
fn a_scene_beyond_single_precision_is_refused_naming_the_surface() {
    let message = outcome_of("scene_json", "span-1e50.json").expect("an error");
    assert!(message.contains("surface \"big\""), "{message}");
    assert!(message.contains("single-precision"), "{message}");
    assert!(message.contains("it is 2.828e50 m across"), "{message}");
    assert!(message.contains("smallest surface (\"lamp\""), "{message}");
    match mesh_kept_scene("span-1e50.json") {
        Err(Error::InvalidScene { element, fix, .. }) => {
            assert_eq!(element, "surface \"big\"");
            assert!(fix.contains("mistyped exponent"), "{fix}");
        }
        other => panic!("expected InvalidScene, got {other:?}"),
    }
}

/// Found by `exr` (625-byte files, minimised to 311–497 bytes): a data window of 8 × 4
/// pixels turned into 50 million pixels wide (or inverted) made the `exr` crate allocate 1.9
/// to 3.2 GB before it found the data missing (an abort under the fuzzer's 4 GB limit; up to
/// 7.7 s and 2 GB resident without it). They are now refused from the header.
#[test]
fn an_exr_declaring_more_pixels_than_its_file_can_hold_is_refused_from_the_header() {
    for name in [
        "chunk-size-2GB.exr",
        "data-window-50M-wide.exr",
        "inverted-data-window.exr",
    ] {
        let start = Instant::now();
        let message = outcome_of("exr", name).expect("an error");
        assert!(
            message.contains("cannot read as OpenEXR")
                && message.contains("more than its compression")
                && message.contains(&format!("in a file of {} bytes", len(name))),
            "{name}: {message}"
        );
        assert!(
            start.elapsed() < Duration::from_secs(2),
            "{name}: {:?}",
            start.elapsed()
        );
    }
}
