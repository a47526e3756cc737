//! `radiosity render --quality`: presets, and explicit options overriding their parts.
#![allow(clippy::unwrap_used)] // tests may panic on failure

mod common;

use common::{run_in, stderr_of};
/// The element count in the render's summary line ("…: 1045 elements; …").
fn elements_in(summary: &str) -> usize {
    let before = summary.split(" elements").next().unwrap();
    before.rsplit(' ').next().unwrap().parse().unwrap()
}

const TINY: [&str; 4] = ["--width", "8", "--height", "8"];

#[test]
fn explicit_options_override_the_preset() {
    let dir = tempfile::tempdir().unwrap();
    // `high` asks for 1 000 base elements (4 159 after its adaptive subdivision on the Cornell
    // box); --elements wins.
    let mut args = vec![
        "render",
        "--quality",
        "high",
        "--elements",
        "100",
        "--samples",
        "1",
    ];
    args.extend(TINY);
    args.extend(["-o", "out.pfm"]);
    let out = run_in(dir.path(), &args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr_of(&out));
    let n = elements_in(&stderr_of(&out));
    // Adaptive subdivision adds to the 100 asked for (contact lines, shadow edges, gradients:
    // measured 1 227), so the bound is half the preset's own 4 159.
    assert!(n < 2000, "{n} elements for a target of 100");
    assert!(dir.path().join("out.pfm").exists());
}

#[test]
fn every_preset_renders() {
    let dir = tempfile::tempdir().unwrap();
    for quality in ["draft", "default", "high"] {
        let mut args = vec!["render", "--quality", quality, "--elements", "100"];
        args.extend(TINY);
        args.extend(["-o", "out.pfm", "-q"]);
        let out = run_in(dir.path(), &args);
        assert_eq!(out.status.code(), Some(0), "{quality}: {}", stderr_of(&out));
    }
}

#[test]
fn unknown_presets_and_conflicting_gather_options_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    for extra in [
        &["--quality", "ultra"][..],
        &["--no-gather", "--shadow-rays", "2"][..],
    ] {
        let mut args = vec!["render", "-o", "out.pfm"];
        args.extend(extra);
        let out = run_in(dir.path(), &args);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {}", stderr_of(&out));
        assert!(!dir.path().join("out.pfm").exists());
    }
}

#[test]
fn zero_shadow_rays_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec!["render", "--shadow-rays", "0", "-o", "out.pfm"];
    args.extend(TINY);
    let out = run_in(dir.path(), &args);
    // A usage error (issue 16, item 9): the option's parser names it and its range.
    assert_eq!(out.status.code(), Some(2), "{}", stderr_of(&out));
    let message = stderr_of(&out);
    assert!(
        message.contains("--shadow-rays") && message.contains("from 1 to 4096"),
        "{message}"
    );
    assert!(!dir.path().join("out.pfm").exists());
}
