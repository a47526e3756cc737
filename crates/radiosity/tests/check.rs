//! `radiosity::check`: the path tracer against a closed form, the report's arithmetic, its
//! independence of the thread count, and cancellation.
#![allow(clippy::unwrap_used)] // tests may panic on failure

use radiosity::check::{CheckOptions, CheckReport, check, estimate};
use radiosity::prelude::*;

fn solve(scene: &Scene, elements: usize) -> Solved {
    let options = PipelineOptions {
        mesh: MeshOptions {
            target_elements: elements,
            ..Default::default()
        },
        ..Default::default()
    };
    solve_scene(scene, &options, Monitor::none()).unwrap()
}

#[test]
fn white_furnace_estimate_matches_the_closed_form() {
    // A closed cube, every face ρ = 0.5 and E = 1 W/m²: B = E/(1 − ρ) = 2 W/m² per channel
    // everywhere, whatever the geometry (each point sees the whole box).
    let scene = radiosity::scene::builtin::builtin_scene("furnace")
        .unwrap()
        .unwrap();
    let solved = solve(&scene, 96);
    // A fixed sample, so that the bound below does not depend on a pilot's sizing.
    let options = CheckOptions {
        samples: Some(8192),
        ..Default::default()
    };
    let estimates = estimate(&scene, &solved, &options, Monitor::none()).unwrap();
    assert_eq!(estimates.len(), 6);
    let exact = 1.0 / (1.0 - 0.5);
    let (mut worst_z, mut worst_relative) = (0.0_f64, 0.0_f64);
    for (s, e) in estimates.iter().enumerate() {
        for c in 0..3 {
            let (mean, se) = (e.mean[c], e.standard_error[c]);
            worst_z = worst_z.max(((mean - exact) / se).abs());
            worst_relative = worst_relative.max((mean / exact - 1.0).abs());
            assert!(se > 0.0, "surface {s} channel {c}: no spread, no error bar");
            assert!(
                (mean - exact).abs() <= 3.0 * se,
                "surface {s} channel {c}: {mean} ± {se}, exact {exact}: {:.1} standard errors",
                (mean - exact) / se
            );
            assert!(
                (mean - exact).abs() <= 0.005 * exact,
                "surface {s} channel {c}: {mean}, exact {exact}: {:+.3} %",
                100.0 * (mean / exact - 1.0)
            );
        }
        assert!((e.sum - 3.0 * exact).abs() <= 3.0 * e.sum_standard_error);
    }
    eprintln!(
        "furnace: worst {:.2} standard errors, {:.3} %",
        worst_z,
        100.0 * worst_relative
    );
}

fn cornell_report(threads: usize, solved: &Solved, options: &CheckOptions) -> CheckReport {
    let scene = radiosity::scene::builtin::cornell_box();
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| check(&scene, solved, options, Monitor::none()).unwrap())
}

#[test]
fn the_report_does_not_depend_on_the_thread_count_and_is_self_consistent() {
    let scene = radiosity::scene::builtin::cornell_box();
    let solved = solve(&scene, 200);
    let options = CheckOptions {
        samples: Some(640),
        seed: 7,
        ..Default::default()
    };
    let mut one = cornell_report(1, &solved, &options);
    let mut three = cornell_report(3, &solved, &options);
    one.summary.seconds = 0.0;
    three.summary.seconds = 0.0;
    assert_eq!(one, three);
    // Another seed draws other points.
    let other = cornell_report(2, &solved, &CheckOptions { seed: 8, ..options });
    assert_ne!(one.surfaces[0].estimate, other.surfaces[0].estimate);

    assert_eq!(one.surfaces.len(), scene.surfaces.len());
    let mut beyond = 0;
    for s in &one.surfaces {
        assert_eq!(s.samples, 640);
        let rel = s.relative_difference.unwrap();
        let z = s.z.unwrap();
        assert!(rel.is_finite() && z.is_finite(), "{}", s.name);
        let difference = s.solved_sum - s.estimate_sum;
        if difference.abs() <= 1e-12 * s.solved_sum.abs() {
            // Agreement to rounding (the light: E in both) reads as exact.
            assert_eq!((z, rel), (0.0, 0.0), "{}", s.name);
        } else {
            let expected = difference / s.standard_error_sum;
            assert!(
                (z - expected).abs() <= 1e-9 * expected.abs(),
                "{}: z {z}, (solved − estimate)/se {expected}",
                s.name
            );
            assert!(
                (rel - difference / s.estimate_sum).abs() <= 1e-12,
                "{}",
                s.name
            );
        }
        assert!((s.solved.iter().sum::<f64>() - s.solved_sum).abs() <= 1e-9 * s.solved_sum);
        beyond += usize::from(z.abs() > 3.0);
    }
    assert_eq!(one.summary.beyond_3_standard_errors, beyond);
    assert_eq!(one.summary.pilot_samples, 0);
    assert_eq!(one.summary.samples, 640 * scene.surfaces.len());
    // The light (a pure emitter, ρ = 0) is exact in both: E summed over channels.
    let light = one.surfaces.iter().find(|s| s.name == "light").unwrap();
    assert_eq!(light.standard_error_sum, 0.0);
    assert_eq!(light.z, Some(0.0));
    let worst = &one.summary.worst[0];
    let largest = one
        .surfaces
        .iter()
        .map(|s| s.relative_difference.unwrap().abs())
        .fold(0.0, f64::max);
    assert_eq!(worst.relative_difference.unwrap().abs(), largest);
}

#[test]
fn a_black_unlit_surface_reports_zeros_not_nan() {
    // The Cornell box with the short block's top made black: nothing reflected, nothing
    // emitted, so the estimate and the solution are both exactly 0.
    let mut scene = radiosity::scene::builtin::cornell_box();
    let k = scene.materials.len();
    let mut black = scene.materials[0].clone();
    black.name = "black".into();
    black.reflectance = [0.0; 3];
    black.emission = [0.0; 3];
    scene.materials.push(black);
    let top = scene
        .surfaces
        .iter()
        .position(|s| s.name == "short_top")
        .unwrap();
    scene.surfaces[top].material = radiosity::scene::MaterialId(k as u32);
    let solved = solve(&scene, 200);
    let options = CheckOptions {
        samples: Some(64),
        ..Default::default()
    };
    let report = check(&scene, &solved, &options, Monitor::none()).unwrap();
    let s = &report.surfaces[top];
    assert_eq!((s.solved_sum, s.estimate_sum), (0.0, 0.0));
    assert_eq!((s.relative_difference, s.z), (Some(0.0), Some(0.0)));
    assert!(
        report
            .summary
            .area_weighted_mean_abs_relative_difference
            .is_finite()
    );
}

#[test]
fn the_check_stops_when_cancelled() {
    let scene = radiosity::scene::builtin::cornell_box();
    let solved = solve(&scene, 100);
    let token = CancelToken::new();
    token.cancel();
    let monitor = Monitor {
        progress: &NoProgress,
        cancel: Some(&token),
    };
    let result = check(&scene, &solved, &CheckOptions::default(), monitor);
    assert!(
        matches!(result, Err(Error::Cancelled { stage: "check" })),
        "{result:?}"
    );
}

#[test]
fn too_few_samples_are_refused_with_the_fix() {
    let options = CheckOptions {
        samples: Some(10),
        ..Default::default()
    };
    let message = options.validate().unwrap_err().to_string();
    assert!(message.contains("--samples 64"), "{message}");
}
