//! Every subcommand and every output format (images: PNG, EXR, PFM; HDR is read, never
//! written) gives the same bytes on 1 and 2 threads (issue
//! 16: "the 1-vs-2-thread byte-identity checks cover every subcommand and format"). The work
//! is split over threads by rows, elements, pixels and grid points, each with its own random
//! stream, so the thread count may change only how long it takes. JSON documents are compared
//! without their timing fields (seconds, rates, stage times, peak memory), which are measured,
//! not computed; every other file byte for byte.

mod common;

use common::{Scratch, describe, run_in};
use serde_json::Value;
use std::path::Path;

/// Small enough to run in a debug build in seconds, large enough to split over threads.
const MESH: [&str; 2] = ["--elements", "60"];

/// Removes what is measured rather than computed: times, rates and memory, wherever they are.
fn without_timings(value: &mut Value) {
    match value {
        Value::Object(map) => {
            map.retain(|key, _| {
                !(key == "times"
                    || key == "seconds"
                    || key == "peak_memory_bytes"
                    || key.ends_with("_seconds")
                    || key.ends_with("per_second"))
            });
            for v in map.values_mut() {
                without_timings(v);
            }
        }
        Value::Array(items) => items.iter_mut().for_each(without_timings),
        _ => {}
    }
}

/// Runs `args` (outputs named relative to the working directory) on 1 and on 2 threads, each
/// in its own directory, and compares every file in `outputs`.
fn same_on_one_and_two_threads(args: &[&str], outputs: &[&str]) {
    let (one, two) = (Scratch::new("threads1"), Scratch::new("threads2"));
    for (dir, threads) in [(one.dir(), "1"), (two.dir(), "2")] {
        let mut all = vec!["--threads", threads];
        all.extend(args);
        let output = run_in(dir, &all);
        assert!(output.status.success(), "{all:?}: {}", describe(&output));
    }
    for name in outputs {
        let read = |dir: &Path| {
            std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{args:?}: {name}: {e}"))
        };
        let (a, b) = (read(one.dir()), read(two.dir()));
        assert!(!a.is_empty(), "{args:?}: {name} is empty");
        if name.ends_with(".json") {
            let parse = |bytes: &[u8]| -> Value {
                let mut v = serde_json::from_slice(bytes).expect("a JSON output");
                without_timings(&mut v);
                v
            };
            assert_eq!(parse(&a), parse(&b), "{args:?}: {name} differs");
        } else {
            assert!(a == b, "{args:?}: {name} differs between 1 and 2 threads");
        }
    }
}

fn with_mesh<'a>(args: &[&'a str]) -> Vec<&'a str> {
    let mut all = args.to_vec();
    all.extend(MESH);
    all
}

#[test]
fn render_in_every_image_format() {
    for name in ["a.png", "a.exr", "a.pfm"] {
        let args = with_mesh(&[
            "render", "cornell", "--width", "24", "--height", "24", "-q", "-o", name,
        ]);
        same_on_one_and_two_threads(&args, &[name]);
    }
    let args = with_mesh(&[
        "render",
        "cornell",
        "--width",
        "24",
        "--height",
        "24",
        "-q",
        "--false-colour",
        "lux",
        "-o",
        "lux.png",
    ]);
    same_on_one_and_two_threads(&args, &["lux.png"]);
}

#[test]
fn solve_with_its_element_table_and_every_solver() {
    for solver in [
        "gauss-seidel",
        "jacobi",
        "direct",
        "progressive",
        "hierarchical",
    ] {
        let args = with_mesh(&[
            "solve",
            "cornell",
            "--solver",
            solver,
            "-o",
            "s.json",
            "--elements-out",
            "e.csv",
        ]);
        same_on_one_and_two_threads(&args, &["s.json", "e.csv"]);
    }
}

#[test]
fn solve_a_gltf_scene_with_lights_that_are_not_surfaces() {
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../radiosity/tests/data/gltf/lights.gltf"
    );
    let args = with_mesh(&["solve", scene, "--photometric", "-o", "s.json"]);
    same_on_one_and_two_threads(&args, &["s.json"]);
}

#[test]
fn export_in_every_model_format_and_as_a_page() {
    for name in ["m.glb", "m.gltf", "m.ply"] {
        same_on_one_and_two_threads(&with_mesh(&["export", "cornell", "-o", name]), &[name]);
    }
    same_on_one_and_two_threads(
        &with_mesh(&["export", "cornell", "--html", "page"]),
        &["page/index.html", "page/model.glb"],
    );
}

#[test]
fn view_factors_as_csv_and_json() {
    same_on_one_and_two_threads(
        &with_mesh(&["viewfactors", "cornell", "-o", "f.csv"]),
        &["f.csv"],
    );
    same_on_one_and_two_threads(
        &with_mesh(&["viewfactors", "cornell", "--format", "json", "-o", "f.json"]),
        &["f.json"],
    );
}

#[test]
fn grid_as_csv_json_and_image() {
    let args = with_mesh(&[
        "grid",
        "cornell",
        "--surface",
        "floor",
        "--spacing",
        // The Cornell box is in millimetres.
        "50",
        "--rays",
        "64",
        "-o",
        "g.csv",
        "--json",
        "g.json",
        "--image",
        "g.png",
    ]);
    same_on_one_and_two_threads(&args, &["g.csv", "g.json", "g.png"]);
}

#[test]
fn check_and_compare() {
    let args = with_mesh(&[
        "check",
        "cornell",
        "--samples",
        "64",
        "--json",
        "-o",
        "c.json",
    ]);
    same_on_one_and_two_threads(&args, &["c.json"]);
    // compare reads two images of its own: the same two renders in each directory.
    let (one, two) = (Scratch::new("compare1"), Scratch::new("compare2"));
    for dir in [one.dir(), two.dir()] {
        for (name, elements) in [("a.exr", "150"), ("b.exr", "300")] {
            let output = run_in(
                dir,
                &[
                    "render",
                    "cornell",
                    "--width",
                    "32",
                    "--height",
                    "32",
                    "-q",
                    "--elements",
                    elements,
                    "-o",
                    name,
                ],
            );
            assert!(output.status.success(), "{}", describe(&output));
        }
    }
    for (dir, threads) in [(one.dir(), "1"), (two.dir(), "2")] {
        let output = run_in(
            dir,
            &[
                "--threads",
                threads,
                "compare",
                "a.exr",
                "b.exr",
                "-o",
                "d.png",
            ],
        );
        assert!(output.status.success(), "{}", describe(&output));
    }
    let read = |dir: &Path| std::fs::read(dir.join("d.png")).expect("the difference image");
    assert!(
        read(one.dir()) == read(two.dir()),
        "compare's image differs between 1 and 2 threads"
    );
}
