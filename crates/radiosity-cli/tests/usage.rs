//! Every invalid option value is a usage error: exit status 2 at once, before any work, with
//! a message that names the option and the value (and says what it takes).

mod common;

use common::{Scratch, describe, run_in, stderr_of};
use std::time::{Duration, Instant};

/// (the option named in the message, the value given, the command line).
const CASES: &[(&str, &str, &[&str])] = &[
    ("--threads", "0", &["--threads", "0", "scenes"]),
    ("--threads", "1025", &["--threads", "1025", "scenes"]),
    (
        "--threads",
        "18446744073709551615",
        &["--threads", "18446744073709551615", "scenes"],
    ),
    (
        "--threads",
        "18446744073709551616",
        &["--threads", "18446744073709551616", "scenes"],
    ),
    ("--elements", "0", &["render", "--elements", "0"]),
    ("--width", "0", &["render", "--width", "0"]),
    ("--height", "0", &["render", "--height", "0"]),
    ("--samples", "0", &["render", "--samples", "0"]),
    ("--samples", "65537", &["render", "--samples", "65537"]),
    ("--tolerance", "0", &["render", "--tolerance", "0"]),
    ("--tolerance", "NaN", &["render", "--tolerance", "NaN"]),
    ("--tolerance", "inf", &["render", "--tolerance", "inf"]),
    ("--tolerance", "-1", &["render", "--tolerance=-1"]),
    (
        "--max-element-area",
        "0",
        &["render", "--max-element-area", "0"],
    ),
    (
        "--max-element-area",
        "NaN",
        &["render", "--max-element-area", "NaN"],
    ),
    ("--link-error", "0", &["render", "--link-error", "0"]),
    ("--link-error", "NaN", &["render", "--link-error", "NaN"]),
    ("--link-error", "inf", &["render", "--link-error", "inf"]),
    ("--link-error", "1", &["render", "--link-error", "1"]),
    ("--rays-per-pair", "0", &["render", "--rays-per-pair", "0"]),
    (
        "--rays-per-pair",
        "65537",
        &["render", "--rays-per-pair", "65537"],
    ),
    (
        "--emitter-rays-per-pair",
        "0",
        &["render", "--emitter-rays-per-pair", "0"],
    ),
    (
        "--subdivision-rounds",
        "9",
        &["render", "--subdivision-rounds", "9"],
    ),
    (
        "--max-iterations",
        "0",
        &["render", "--max-iterations", "0"],
    ),
    ("--shadow-rays", "0", &["render", "--shadow-rays", "0"]),
    (
        "--gather-rays",
        "4097",
        &["render", "--gather-rays", "4097"],
    ),
    (
        "--contact-rays",
        "4097",
        &["render", "--contact-rays", "4097"],
    ),
    ("--exposure", "NaN", &["render", "--exposure", "NaN"]),
    (
        "--shots",
        "0",
        &["render", "--solver", "progressive", "--shots", "0"],
    ),
    ("--format", "hdr", &["render", "-o", "-", "--format", "hdr"]),
    ("--format", "-o -", &["render", "-o", "-"]),
    ("--elements", "0", &["solve", "cornell", "--elements", "0"]),
    (
        "--check-samples",
        "0",
        &["solve", "cornell", "--check", "--check-samples", "0"],
    ),
    (
        "--check-target-error",
        "0",
        &["solve", "cornell", "--check", "--check-target-error", "0"],
    ),
    (
        "--check-target-error",
        "NaN",
        &["solve", "cornell", "--check", "--check-target-error", "NaN"],
    ),
    ("--samples", "0", &["check", "cornell", "--samples", "0"]),
    (
        "--target-error",
        "NaN",
        &["check", "cornell", "--target-error", "NaN"],
    ),
    (
        "--target-error",
        "1",
        &["check", "cornell", "--target-error", "1"],
    ),
    ("--tile", "0", &["compare", "a.exr", "b.exr", "--tile", "0"]),
    ("--hierarchical", "0", &["bench", "--hierarchical", "0"]),
    ("--elements", "0", &["bench", "--elements", "100,0"]),
    ("--width", "0", &["bench", "--width", "0"]),
    ("--link-error", "NaN", &["bench", "--link-error", "NaN"]),
    (
        "--spacing",
        "0",
        &["grid", "--plane", "y=0", "--spacing", "0"],
    ),
    (
        "--spacing",
        "NaN",
        &["grid", "--plane", "y=0", "--spacing", "NaN"],
    ),
    (
        "--height",
        "inf",
        &[
            "grid",
            "--plane",
            "y=0",
            "--spacing",
            "1",
            "--height",
            "inf",
        ],
    ),
    (
        "--rays",
        "65537",
        &[
            "grid",
            "--plane",
            "y=0",
            "--spacing",
            "1",
            "--rays",
            "65537",
        ],
    ),
    (
        "--rays-per-pair",
        "0",
        &["viewfactors", "cornell", "--rays-per-pair", "0"],
    ),
    (
        "--elements",
        "0",
        &["export", "cornell", "-o", "x.glb", "--elements", "0"],
    ),
    ("--frame-shots", "0", &["view", "--frame-shots", "0"]),
];

#[test]
fn every_invalid_option_value_exits_2_naming_the_option_and_the_value() {
    for (option, value, args) in CASES {
        let dir = Scratch::new("usage");
        let start = Instant::now();
        let output = run_in(dir.dir(), args);
        let took = start.elapsed();
        let message = stderr_of(&output);
        let line = args.join(" ");
        assert_eq!(
            output.status.code(),
            Some(2),
            "`radiosity {line}`\n{}",
            describe(&output)
        );
        assert!(
            message.contains(option),
            "`radiosity {line}`: {option} not named:\n{message}"
        );
        assert!(
            message.contains(value),
            "`radiosity {line}`: {value} not named:\n{message}"
        );
        // Refused before any work (2^64 − 1 threads took 22 s to fail).
        assert!(
            took < Duration::from_secs(5),
            "`radiosity {line}` took {took:?}"
        );
        assert!(
            dir.entries().is_empty(),
            "`radiosity {line}` left {:?}",
            dir.entries()
        );
    }
}

/// The bound of --threads is in its help, and its values up to it are taken.
#[test]
fn threads_up_to_the_bound_are_taken() {
    let dir = Scratch::new("threads");
    let output = run_in(dir.dir(), &["--threads", "1024", "scenes"]);
    assert_eq!(output.status.code(), Some(0), "{}", describe(&output));
    let help = run_in(dir.dir(), &["--help"]);
    assert!(
        common::stdout_of(&help).contains("1 to 1024"),
        "{}",
        describe(&help)
    );
}
