//! `radiosity render --solver progressive` stopped early (`--shots N`) or filmed
//! (`--progress-images DIR --every K`): intermediate states shown with the ambient term.

use std::fs;
use std::path::Path;
use std::process::Output;

mod common;

use common::{describe, entries, run_in};
const FAST: [&str; 9] = [
    "--elements",
    "60",
    "--width",
    "16",
    "--height",
    "16",
    "--samples",
    "1",
    "--no-gather",
];

fn render(dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["render", "cornell"];
    args.extend(FAST);
    args.extend(extra);
    run_in(dir, &args)
}

#[test]
fn shots_stop_the_solve_and_say_the_image_is_intermediate() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let output = render(
        dir.path(),
        &[
            "--solver",
            "progressive",
            "--shots",
            "20",
            "-o",
            "early.png",
        ],
    );
    assert_eq!(output.status.code(), Some(0), "{}", describe(&output));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("early.png is an intermediate state of progressive refinement")
            && stderr.contains("20 shots")
            && stderr.contains("ambient term"),
        "{}",
        describe(&output)
    );
    assert!(stderr.contains("progressive 20 sweeps"), "{stderr}");
    assert_eq!(entries(dir.path()), ["early.png"]);
}

#[test]
fn enough_shots_give_the_converged_image_unchanged() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let plain = render(dir.path(), &["--solver", "progressive", "-o", "plain.png"]);
    assert_eq!(plain.status.code(), Some(0), "{}", describe(&plain));
    assert!(!String::from_utf8_lossy(&plain.stderr).contains("intermediate"));
    let capped = render(
        dir.path(),
        &[
            "--solver",
            "progressive",
            "--shots",
            "1000000",
            "-o",
            "capped.png",
        ],
    );
    assert_eq!(capped.status.code(), Some(0), "{}", describe(&capped));
    assert!(!String::from_utf8_lossy(&capped.stderr).contains("intermediate"));
    assert_eq!(
        fs::read(dir.path().join("plain.png")).expect("plain.png"),
        fs::read(dir.path().join("capped.png")).expect("capped.png"),
        "a solve that converges before --shots is the plain solve"
    );
}

#[test]
fn progress_images_come_every_k_shots() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let output = render(
        dir.path(),
        &[
            "--solver",
            "progressive",
            "--shots",
            "60",
            "--progress-images",
            "frames",
            "--every",
            "20",
            "-o",
            "end.exr",
            "--quiet",
        ],
    );
    assert_eq!(output.status.code(), Some(0), "{}", describe(&output));
    assert!(output.stderr.is_empty(), "{}", describe(&output));
    assert_eq!(entries(dir.path()), ["end.exr", "frames"]);
    assert_eq!(
        entries(&dir.path().join("frames")),
        ["shots-000020.exr", "shots-000040.exr", "shots-000060.exr"]
    );
    // The last frame is the final image.
    assert_eq!(
        fs::read(dir.path().join("end.exr")).expect("end.exr"),
        fs::read(dir.path().join("frames/shots-000060.exr")).expect("last frame")
    );
}

#[test]
fn a_failed_run_removes_its_progress_images() {
    let dir = tempfile::tempdir().expect("temporary directory");
    // The frames are written, then the final image cannot be (no such directory).
    let output = render(
        dir.path(),
        &[
            "--solver",
            "progressive",
            "--shots",
            "40",
            "--progress-images",
            "frames",
            "--every",
            "20",
            "-o",
            "missing/end.png",
        ],
    );
    assert_eq!(output.status.code(), Some(1), "{}", describe(&output));
    assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
    // A directory that existed stays, emptied of this run's frames only.
    fs::create_dir(dir.path().join("kept")).expect("mkdir");
    fs::write(dir.path().join("kept/mine.txt"), "x").expect("write");
    let output = render(
        dir.path(),
        &[
            "--solver",
            "progressive",
            "--shots",
            "40",
            "--progress-images",
            "kept",
            "--every",
            "20",
            "-o",
            "missing/end.png",
        ],
    );
    assert_eq!(output.status.code(), Some(1), "{}", describe(&output));
    assert_eq!(entries(&dir.path().join("kept")), ["mine.txt"]);
}

#[test]
fn bad_shot_options_are_usage_errors() {
    let cases: [&[&str]; 8] = [
        &["--solver", "progressive", "--shots", "0"],
        &["--solver", "progressive", "--shots=-3"],
        &["--solver", "progressive", "--shots", "many"],
        &["--shots", "10"],
        &["--solver", "gauss-seidel", "--shots", "10"],
        &["--progress-images", "frames", "--every", "10"],
        &["--solver", "progressive", "--progress-images", "frames"],
        &[
            "--solver",
            "progressive",
            "--progress-images",
            "frames",
            "--every",
            "0",
        ],
    ];
    for extra in cases {
        let dir = tempfile::tempdir().expect("temporary directory");
        let output = render(dir.path(), extra);
        assert_eq!(
            output.status.code(),
            Some(2),
            "{extra:?}\n{}",
            describe(&output)
        );
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(
            stderr.contains("--shots")
                || stderr.contains("--every")
                || stderr.contains("--progress-images"),
            "{extra:?}: {stderr}"
        );
        assert!(
            entries(dir.path()).is_empty(),
            "{extra:?}: {:?}",
            entries(dir.path())
        );
    }
}
