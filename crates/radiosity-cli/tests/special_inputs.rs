//! Inputs that are not regular files (issue 16: devices filled memory, FIFOs blocked
//! forever): each is refused before it is read, with an error that names the file and what
//! it is, and never hangs. Every run has a time limit, so that a regression fails instead of
//! hanging the suite.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::{Scratch, describe, stderr_of};

/// Far more than any of these runs needs (each refuses before reading).
const LIMIT: Duration = Duration::from_secs(60);

/// Runs `radiosity ARGS` in `dir`, killing it (and failing) past [`LIMIT`].
fn run_limited(dir: &Path, args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_radiosity"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the radiosity binary");
    let start = Instant::now();
    loop {
        if child.try_wait().expect("poll the child").is_some() {
            return child.wait_with_output().expect("collect the output");
        }
        if start.elapsed() > LIMIT {
            let _ = child.kill();
            let output = child.wait_with_output().expect("collect the output");
            panic!(
                "radiosity {args:?} ran past {LIMIT:?}:\n{}",
                describe(&output)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("run mkfifo");
    assert!(status.success(), "mkfifo {}", path.display());
}

/// A lit floor that includes `mesh`.
fn scene_with_mesh(mesh: &str) -> String {
    format!(
        r#"{{ "materials": {{ "white": {{ "reflectance": [0.5, 0.5, 0.5] }},
             "lamp": {{ "reflectance": [0, 0, 0], "emission": [5, 5, 5] }} }},
           "surfaces": [
             {{ "name": "floor", "material": "white",
                "polygon": [[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 0]] }},
             {{ "name": "lamp", "material": "lamp",
                "polygon": [[0, 1, 0], [1, 1, 0], [1, 1, 1], [0, 1, 1]] }} ],
           "meshes": [ {{ "mesh": "{mesh}" }} ] }}"#
    )
}

fn assert_refused(output: &Output, needles: &[&str]) {
    assert_eq!(output.status.code(), Some(1), "{}", describe(output));
    let stderr = stderr_of(output);
    for needle in needles {
        assert!(stderr.contains(needle), "{needle:?} not in:\n{stderr}");
    }
}

#[test]
fn a_device_as_the_scene_is_refused_before_reading() {
    let scratch = Scratch::new("special-scene");
    let output = run_limited(scratch.dir(), &["solve", "/dev/zero", "-o", "out.json"]);
    assert_refused(&output, &["/dev/zero", "character device", "regular file"]);
    assert!(scratch.entries().is_empty(), "{:?}", scratch.entries());
}

#[test]
fn a_fifo_as_a_mesh_include_is_refused_not_waited_on() {
    let scratch = Scratch::new("special-include");
    mkfifo(&scratch.path("pipe.obj"));
    std::fs::write(scratch.path("scene.json"), scene_with_mesh("pipe.obj")).unwrap();
    let output = run_limited(
        scratch.dir(),
        &[
            "solve",
            "scene.json",
            "--elements",
            "40",
            "--quiet",
            "-o",
            "out.json",
        ],
    );
    assert_refused(&output, &["pipe.obj", "FIFO (named pipe)", "regular file"]);
    assert!(!scratch.path("out.json").exists());
}

#[test]
fn a_device_as_a_material_library_is_a_warning_and_the_scene_solves() {
    let scratch = Scratch::new("special-mtllib");
    std::fs::write(
        scratch.path("box.obj"),
        "mtllib /dev/zero\nv 0 0.5 0\nv 1 0.5 0\nv 1 0.5 1\nf 1 3 2\n",
    )
    .unwrap();
    std::fs::write(scratch.path("scene.json"), scene_with_mesh("box.obj")).unwrap();
    // Not --quiet: that silences the warnings too. /dev/zero lies outside the scene's
    // folder: allowed here, so that the device check is what refuses it.
    let output = run_limited(
        scratch.dir(),
        &[
            "solve",
            "scene.json",
            "--allow-outside-paths",
            "--elements",
            "40",
            "-o",
            "out.json",
        ],
    );
    assert!(output.status.success(), "{}", describe(&output));
    let stderr = stderr_of(&output);
    assert!(
        stderr.contains("/dev/zero") && stderr.contains("character device"),
        "{stderr}"
    );
    assert!(scratch.path("out.json").exists());
}

#[test]
fn a_fifo_as_an_image_to_compare_is_refused() {
    let scratch = Scratch::new("special-compare");
    mkfifo(&scratch.path("a.exr"));
    let output = run_limited(scratch.dir(), &["compare", "a.exr", "a.exr"]);
    assert_refused(&output, &["a.exr", "FIFO (named pipe)", "regular file"]);
}

#[test]
fn an_io_cause_is_told_once() {
    // The core's message quotes its I/O cause; the program used to append it again.
    let scratch = Scratch::new("special-once");
    let output = run_limited(scratch.dir(), &["compare", "missing.exr", "missing.exr"]);
    let stderr = stderr_of(&output);
    assert_eq!(output.status.code(), Some(1), "{}", describe(&output));
    assert_eq!(
        stderr.matches("No such file or directory").count(),
        1,
        "{stderr}"
    );
    assert!(stderr.contains("missing.exr") && stderr.contains("no file exists there"));
}
