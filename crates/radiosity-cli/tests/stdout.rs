//! `-o -`: the output on standard output, the same bytes as in a file (JSON compared without
//! its wall-clock fields), with progress and messages on standard error only.

mod common;

use common::{Scratch, describe, run_in};
use serde_json::Value;
use std::fs;

const FAST: [&str; 4] = ["--elements", "60", "--seed", "3"];
const IMAGE: [&str; 6] = ["--width", "16", "--height", "12", "--samples", "1"];

/// Runs `args` twice, with `-o -` and with `-o FILE` (not quiet, so that the messages are
/// there to stay off standard output), and returns what standard output and the file held.
fn both(args: &[&str], file: &str) -> (Vec<u8>, Vec<u8>) {
    let dir = Scratch::new("stdout");
    let mut to_stdout: Vec<&str> = args.to_vec();
    to_stdout.extend(["-o", "-"]);
    let piped = run_in(dir.dir(), &to_stdout);
    assert_eq!(piped.status.code(), Some(0), "{}", describe(&piped));
    assert!(dir.entries().is_empty(), "-o - wrote {:?}", dir.entries());
    let mut to_file: Vec<&str> = args.to_vec();
    to_file.extend(["-o", file]);
    let written = run_in(dir.dir(), &to_file);
    assert_eq!(written.status.code(), Some(0), "{}", describe(&written));
    let bytes = fs::read(dir.path(file)).expect("the file output");
    (piped.stdout, bytes)
}

/// The document without its wall-clock and memory measurements, at any depth.
fn without_timings(value: &mut Value) {
    match value {
        Value::Object(map) => {
            map.retain(|key, _| {
                !(key.contains("seconds")
                    || key.ends_with("per_second")
                    || key == "times"
                    || key == "peak_memory_bytes")
            });
            map.values_mut().for_each(without_timings);
        }
        Value::Array(items) => items.iter_mut().for_each(without_timings),
        _ => {}
    }
}

fn json(bytes: &[u8]) -> Value {
    let mut value: Value = serde_json::from_slice(bytes)
        .unwrap_or_else(|e| panic!("not JSON ({e}):\n{}", String::from_utf8_lossy(bytes)));
    without_timings(&mut value);
    value
}

#[test]
fn solve_to_stdout_is_the_json_of_the_file() {
    let mut args = vec!["solve", "cornell"];
    args.extend(FAST);
    let (piped, file) = both(&args, "out.json");
    assert_eq!(json(&piped), json(&file));
    assert!(json(&piped)["surfaces"].is_array());
}

#[test]
fn viewfactors_to_stdout_are_the_files_bytes() {
    let mut args = vec!["viewfactors", "cornell"];
    args.extend(FAST);
    let (piped, file) = both(&args, "out.csv");
    assert!(
        piped.starts_with(b"surface,area_m2,"),
        "{}",
        String::from_utf8_lossy(&piped)
    );
    assert_eq!(piped, file);
    args.extend(["--format", "json"]);
    let (piped, file) = both(&args, "out.json");
    assert_eq!(piped, file);
    assert!(
        json(&piped)["matrix"].is_array(),
        "{}",
        String::from_utf8_lossy(&piped)
    );
}

#[test]
fn render_to_stdout_is_the_files_image() {
    for (format, file, magic) in [
        ("png", "out.png", &b"\x89PNG\r\n\x1a\n"[..]),
        ("exr", "out.exr", &b"\x76\x2f\x31\x01"[..]),
        ("pfm", "out.pfm", &b"PF\n"[..]),
    ] {
        let mut args = vec![
            "render",
            "cornell",
            "--quality",
            "draft",
            "--format",
            format,
        ];
        args.extend(FAST);
        args.extend(IMAGE);
        let (piped, written) = both(&args, file);
        assert!(
            piped.starts_with(magic),
            "{format}: {:?}",
            &piped[..piped.len().min(16)]
        );
        assert_eq!(
            piped, written,
            "{format}: standard output differs from {file}"
        );
    }
}

#[test]
fn render_format_must_agree_with_the_extension() {
    let dir = Scratch::new("stdout-format");
    let output = run_in(
        dir.dir(),
        &["render", "cornell", "-o", "x.exr", "--format", "png"],
    );
    assert_eq!(output.status.code(), Some(1), "{}", describe(&output));
    let message = common::stderr_of(&output);
    assert!(
        message.contains("--format png") && message.contains("x.exr"),
        "{message}"
    );
    assert!(dir.entries().is_empty());
}

#[test]
fn check_to_stdout_is_the_json_report_alone() {
    let mut args = vec!["check", "cornell", "--samples", "64"];
    args.extend(FAST);
    let (piped, file) = both(&args, "out.json");
    // Only the JSON: the table is not printed after it.
    assert_eq!(json(&piped), json(&file));
    assert!(json(&piped)["surfaces"].is_array());
}

#[test]
fn grid_to_stdout_is_the_files_csv() {
    let mut args = vec![
        "grid",
        "cornell",
        "--plane",
        "y=100",
        "--spacing",
        "100",
        "--rays",
        "16",
    ];
    args.extend(FAST);
    let (piped, file) = both(&args, "out.csv");
    assert!(
        piped.starts_with(b"x,y,z,lux"),
        "{}",
        String::from_utf8_lossy(&piped)
    );
    assert_eq!(piped, file);
}
