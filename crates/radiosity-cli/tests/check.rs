//! `radiosity check` and `radiosity solve --check`: the report's documented keys and numbers,
//! its independence of the thread count, and the Cornell box at the default settings.
#![allow(clippy::unwrap_used)] // tests may panic on failure

mod common;

use common::{describe, entries, run_in, stdout_of};
use serde_json::Value;

/// A coarse mesh and a small fixed sample: each call takes well under a second.
const FAST: [&str; 6] = ["--elements", "200", "--samples", "256", "--quiet", "--json"];

fn check_json(dir: &std::path::Path, extra: &[&str]) -> Value {
    let mut args = vec!["check", "cornell"];
    args.extend(FAST);
    args.extend(extra);
    let out = run_in(dir, &args);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&out));
    serde_json::from_str(&stdout_of(&out)).unwrap()
}

fn number(value: &Value, key: &str) -> f64 {
    let x = value[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {value}"));
    assert!(x.is_finite(), "{key} = {x}");
    x
}

/// The per-surface keys the README documents.
const SURFACE_KEYS: [&str; 12] = [
    "name",
    "area",
    "sides",
    "solved",
    "solved_sum",
    "estimate",
    "estimate_sum",
    "standard_error",
    "standard_error_sum",
    "relative_difference",
    "z",
    "samples",
];

/// Checks the document's shape and arithmetic.
fn assert_consistent(report: &Value, samples_per_surface: Option<u64>) {
    for key in [
        "scene", "method", "scalar", "seed", "batches", "elements", "surfaces", "summary",
    ] {
        assert!(report.get(key).is_some(), "no {key:?} in {report}");
    }
    let surfaces = report["surfaces"].as_array().unwrap();
    assert_eq!(surfaces.len(), 19, "the Cornell box has 19 surfaces");
    let mut beyond = 0;
    let (mut weighted, mut area_sum) = (0.0, 0.0);
    let (mut power_error, mut power_noise, mut power) = (0.0, 0.0, 0.0);
    for s in surfaces {
        for key in SURFACE_KEYS {
            assert!(s.get(key).is_some(), "no {key:?} in {s}");
        }
        let (solved, estimate, se) = (
            number(s, "solved_sum"),
            number(s, "estimate_sum"),
            number(s, "standard_error_sum"),
        );
        let (z, rel, area) = (
            number(s, "z"),
            number(s, "relative_difference"),
            number(s, "area"),
        );
        for key in ["solved", "estimate", "standard_error"] {
            let rgb = s[key].as_array().unwrap();
            assert_eq!(rgb.len(), 3);
            assert!(rgb.iter().all(|x| x.as_f64().is_some_and(f64::is_finite)));
        }
        let rgb_sum: f64 = s["solved"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .sum();
        assert!((rgb_sum - solved).abs() <= 1e-9 * solved.abs().max(1e-300));
        let difference = solved - estimate;
        if difference.abs() <= 1e-12 * solved.abs() {
            assert_eq!((z, rel), (0.0, 0.0), "{s}");
        } else {
            assert!(se > 0.0, "{s}");
            let expected = difference / se;
            assert!(
                (z - expected).abs() <= 1e-9 * expected.abs(),
                "z {z}, expected {expected}"
            );
            assert!((rel - difference / estimate).abs() <= 1e-12, "{s}");
        }
        if let Some(n) = samples_per_surface {
            assert_eq!(s["samples"].as_u64(), Some(n), "{s}");
        }
        beyond += usize::from(z.abs() > 3.0);
        if estimate > 0.0 {
            weighted += area * rel.abs();
            area_sum += area;
        }
        // The light is the Cornell box's only emitter.
        if s["name"] != "light" {
            power_error += area * difference.abs();
            power_noise += area * se;
            power += area * estimate;
        }
    }
    let summary = &report["summary"];
    assert_eq!(summary["surfaces"].as_u64(), Some(19));
    assert_eq!(
        summary["beyond_3_standard_errors"].as_u64(),
        Some(beyond as u64)
    );
    let mean = number(summary, "area_weighted_mean_abs_relative_difference");
    assert!(
        (mean - weighted / area_sum).abs() <= 1e-12,
        "{mean} vs {}",
        weighted / area_sum
    );
    let by_power = number(summary, "power_weighted_mean_abs_relative_difference");
    assert!(
        (by_power - power_error / power).abs() <= 1e-12,
        "{by_power}"
    );
    let noise = number(summary, "power_weighted_mean_relative_standard_error");
    assert!((noise - power_noise / power).abs() <= 1e-12, "{noise}");
    let worst = summary["worst"].as_array().unwrap();
    assert!(!worst.is_empty() && worst.len() <= 5);
    let errors: Vec<f64> = worst
        .iter()
        .map(|w| number(w, "relative_difference").abs())
        .collect();
    assert!(
        errors.windows(2).all(|w| w[0] >= w[1]),
        "worst not sorted: {errors:?}"
    );
    number(summary, "seconds");
    number(summary, "samples");
}

#[test]
fn check_json_has_the_documented_keys_and_consistent_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let report = check_json(dir.path(), &[]);
    // 256 points: 8 per batch, 32 batches.
    assert_consistent(&report, Some(256));
    assert_eq!(report["samples_per_surface"].as_u64(), Some(256));
    assert_eq!(report["target_relative_error"], Value::Null);
    assert_eq!(report["summary"]["samples"].as_u64(), Some(19 * 256));
    assert_eq!(report["scene"], "cornell");
}

/// The report without its one timing field.
fn without_timing(mut report: Value) -> Value {
    report["summary"]["seconds"] = Value::Null;
    report
}

#[test]
fn the_same_seed_gives_the_same_report_on_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let one = check_json(dir.path(), &["--threads", "1", "--seed", "5"]);
    let two = check_json(dir.path(), &["--threads", "2", "--seed", "5"]);
    assert_eq!(
        serde_json::to_string(&without_timing(one.clone())).unwrap(),
        serde_json::to_string(&without_timing(two)).unwrap()
    );
    let other = check_json(dir.path(), &["--threads", "2", "--seed", "6"]);
    assert_ne!(
        one["surfaces"][0]["estimate"],
        other["surfaces"][0]["estimate"]
    );
}

#[test]
fn the_cornell_box_at_the_default_settings() {
    // 2 000 elements, each surface's sample sized by the pilot for 0.5 % (about 4 s).
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &["check", "cornell", "--quiet", "-o", "report.json"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", describe(&out));
    assert_eq!(entries(dir.path()), ["report.json"]);
    let report: Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("report.json")).unwrap()).unwrap();
    assert_consistent(&report, None);
    assert_eq!(number(&report, "target_relative_error"), 0.005);
    assert!(report["elements"].as_u64().unwrap() > 1500);
    let summary = &report["summary"];
    assert_eq!(summary["pilot_samples"].as_u64(), Some(19 * 32 * 128));
    assert!(summary["samples"].as_u64() > summary["pilot_samples"].as_u64());
    // Every surface's estimate is sized for 0.5 % (up to the pilot's own noise, and the
    // exact light at 0).
    for s in report["surfaces"].as_array().unwrap() {
        let relative = number(s, "standard_error_sum") / number(s, "estimate_sum");
        assert!(relative <= 0.01, "{}: {:.2} %", s["name"], 100.0 * relative);
    }
    // The solve is documented within 1 % on the large surfaces (tests/quality.rs): the
    // area-weighted mean, which they dominate, must be too.
    assert!(number(summary, "area_weighted_mean_abs_relative_difference") < 0.01);
    // The table goes to standard output alongside the file.
    let table = stdout_of(&out);
    assert!(table.contains("short_side_2") && table.contains("beyond 3 standard errors:"));
}

#[test]
fn solve_check_adds_the_report_under_its_own_key() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "solve",
        "cornell",
        "--elements",
        "200",
        "--quiet",
        "--check",
        "--check-samples",
        "128",
    ];
    let out = run_in(dir.path(), &args);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&out));
    let document: Value = serde_json::from_str(&stdout_of(&out)).unwrap();
    // The solution document's keys are all still there.
    for key in [
        "scene",
        "units",
        "surfaces",
        "elements",
        "report",
        "form_factors",
        "times",
    ] {
        assert!(document.get(key).is_some(), "no {key:?}");
    }
    assert_consistent(&document["check"], Some(128));
    assert_eq!(document["check"]["elements"], document["elements"]);
}

#[test]
fn solve_check_target_error_sizes_the_check_as_check_does() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "solve",
        "cornell",
        "--elements",
        "200",
        "--quality",
        "draft",
        "--quiet",
        "--check",
        "--check-target-error",
        "0.02",
    ];
    let out = run_in(dir.path(), &args);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&out));
    let document: Value = serde_json::from_str(&stdout_of(&out)).unwrap();
    let check = &document["check"];
    assert_eq!(check["target_relative_error"].as_f64(), Some(0.02));
    assert!(check["samples_per_surface"].is_null());
    // With fixed samples as well the command refuses: one or the other sizes the check.
    let out = run_in(
        dir.path(),
        &[
            "solve",
            "cornell",
            "--check",
            "--check-samples",
            "128",
            "--check-target-error",
            "0.02",
        ],
    );
    assert_eq!(out.status.code(), Some(2), "{}", describe(&out));
}

#[test]
fn too_few_samples_fail_before_the_solve_and_name_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &["check", "cornell", "--samples", "10", "-o", "r.json"],
    );
    // A usage error (issue 16, item 9), refused by the option's parser.
    assert_eq!(out.status.code(), Some(2), "{}", describe(&out));
    let message = common::stderr_of(&out);
    assert!(
        message.contains("--samples") && message.contains("at least 64"),
        "{message}"
    );
    assert!(entries(dir.path()).is_empty());
}
