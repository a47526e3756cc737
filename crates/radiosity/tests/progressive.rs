//! Progressive refinement stepped (Cohen, Chen, Wallace & Greenberg 1988): intermediate
//! states, the ambient term, and the display radiosity B_i + ρ_i · ambient.
//!
//! The ambient term is R · Σ ΔB_i A_i / Σ A_i with R = 1 / (1 − ρ_avg). In a closed scene of
//! uniform reflectance ρ every shot of power P adds ρP to the shot power Σ B_i A_i and takes
//! (1 − ρ)P from the unshot power Σ ΔB_i A_i, so Σ B_i A_i + ρ/(1 − ρ) Σ ΔB_i A_i is the same
//! after every shot: E·A/(1 − ρ), the converged total. The display radiosity adds exactly
//! ρ · R · Σ ΔB_i A_i = ρ/(1 − ρ) Σ ΔB_i A_i to the total, so its area-weighted mean is the
//! converged mean at every step (up to the form factors' row sums): the tests check this on
//! a synthetic closed system with exact row sums and on the white furnace.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

use radiosity::formfactor::FormFactors;
use radiosity::prelude::*;
use radiosity::solve::{Progressive, System, solve, solve_progressive_steps, surface_radiosity};

fn prepared(scene: &Scene, elements: usize) -> Prepared {
    let options = PipelineOptions {
        mesh: MeshOptions {
            target_elements: elements,
            max_element_area: None,
        },
        solve: SolveOptions {
            solver: SolverKind::Progressive,
            ..Default::default()
        },
        ..Default::default()
    };
    prepare(scene, &options, Monitor::none()).unwrap()
}

fn options(tolerance: f64) -> SolveOptions {
    SolveOptions {
        solver: SolverKind::Progressive,
        tolerance,
        max_iterations: 10_000,
    }
}

/// Area-weighted mean radiosity per channel.
fn mean(b: &[[f64; 3]], areas: &[f64]) -> [f64; 3] {
    let total: f64 = areas.iter().sum();
    let mut m = [0.0; 3];
    for (x, a) in b.iter().zip(areas) {
        for c in 0..3 {
            m[c] += x[c] * a / total;
        }
    }
    m
}

/// The largest relative difference over the channels.
fn rel(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3)
        .map(|c| (a[c] - b[c]).abs() / b[c].abs().max(1e-300))
        .fold(0.0, f64::max)
}

/// Area-weighted mean over the non-emitting surfaces of the relative error of each surface's
/// mean radiosity (RGB mean), against `exact`.
fn surface_error(mesh: &Mesh, scene: &Scene, b: &[[f64; 3]], exact: &[[f64; 3]]) -> f64 {
    let got = surface_radiosity(mesh, b);
    let want = surface_radiosity(mesh, exact);
    let mut sum = 0.0;
    let mut area = 0.0;
    for (s, (g, w)) in got.iter().zip(&want).enumerate() {
        let emission = scene
            .material_of(radiosity::scene::SurfaceId(s as u32))
            .emission;
        if emission.iter().any(|&e| e > 0.0) {
            continue;
        }
        let g = (g.front[0] + g.front[1] + g.front[2]) / 3.0;
        let w3 = (w.front[0] + w.front[1] + w.front[2]) / 3.0;
        sum += w.area * (g - w3).abs() / w3;
        area += w.area;
    }
    sum / area
}

fn cornell() -> (Scene, Prepared) {
    let scene = radiosity::scene::builtin::cornell_box();
    let prepared = prepared(&scene, 1000);
    (scene, prepared)
}

fn system<'a>(scene: &Scene, prepared: &'a Prepared) -> System<'a> {
    System::new(scene, prepared.mesh(), prepared.form_factors().unwrap())
}

#[test]
fn the_stepped_solver_is_the_solver() {
    let (scene, prepared) = cornell();
    let system = system(&scene, &prepared);
    let solved = solve(&system, &options(1e-6), Monitor::none()).unwrap();
    // Stepping in odd pieces gives the same shots in the same order as one long run.
    let mut pieces = Progressive::new(&system);
    while pieces.shots() < solved.report.iterations {
        let left = solved.report.iterations - pieces.shots();
        assert!(pieces.step(left.min(37)) > 0);
    }
    assert_eq!(pieces.radiosity(), &solved.radiosity[..]);
    // Without a stop, the stepped solve is the solve, bit for bit.
    let (stepped, state) =
        solve_progressive_steps(&system, &options(1e-6), None, None, Monitor::none()).unwrap();
    assert_eq!(stepped.radiosity, solved.radiosity);
    assert_eq!(stepped.report.iterations, solved.report.iterations);
    assert_eq!(
        stepped.report.residual_history,
        solved.report.residual_history
    );
    assert!(state.converged);
    assert_eq!(state.shots, solved.report.iterations);
}

/// The progressive solver as it was before it could be stepped (commit 8f7ba96), written
/// with the public System: shots of the brightest unshot power, the residual every n shots.
fn original_progressive(system: &System<'_>, tolerance: f64) -> (Vec<[f64; 3]>, usize, Vec<f64>) {
    let n = system.len();
    let areas = &system.areas;
    let mut b = system.emission.clone();
    let mut unshot = system.emission.clone();
    let mut history = vec![system.relative_residual(&b)];
    let mut shots = 0;
    while !(history.last().unwrap().is_finite() && *history.last().unwrap() <= tolerance) {
        for _ in 0..n {
            let mut best = None;
            let mut best_power = 0.0;
            for (i, (u, a)) in unshot.iter().zip(areas).enumerate() {
                let power = (u[0] + u[1] + u[2]) * a;
                if power > best_power {
                    best_power = power;
                    best = Some(i);
                }
            }
            let Some(i) = best else { break };
            let shoot = unshot[i];
            unshot[i] = [0.0; 3];
            for (j, &f) in system.form_factors.row(i).iter().enumerate() {
                if f == 0.0 {
                    continue;
                }
                let f_ji = f64::from(f) * areas[i] / areas[j];
                for c in 0..3 {
                    let received = system.reflectance[j][c] * f_ji * shoot[c];
                    b[j][c] += received;
                    unshot[j][c] += received;
                }
            }
            shots += 1;
        }
        history.push(system.relative_residual(&b));
    }
    (b, shots, history)
}

#[test]
fn the_solve_gives_what_it_gave_before_it_could_be_stepped() {
    let (scene, prepared) = cornell();
    let system = system(&scene, &prepared);
    for tolerance in [1e-4, 1e-6] {
        let (b, shots, history) = original_progressive(&system, tolerance);
        let now = solve(&system, &options(tolerance), Monitor::none()).unwrap();
        assert_eq!(now.radiosity, b);
        assert_eq!(now.report.iterations, shots);
        assert_eq!(now.report.residual_history, history);
    }
}

#[test]
fn a_stopped_solve_is_an_intermediate_state_and_frames_come_every_k_shots() {
    let (scene, prepared) = cornell();
    let system = system(&scene, &prepared);
    let n = system.len();
    let mut frames = Vec::new();
    let mut hook = |state: &Progressive<'_, '_>| {
        frames.push((state.shots(), state.ambient()));
        Ok(())
    };
    let stop = n + 250;
    let (solution, state) = solve_progressive_steps(
        &system,
        &options(1e-6),
        Some(stop),
        Some((100, &mut hook)),
        Monitor::none(),
    )
    .unwrap();
    assert_eq!(state.shots, stop);
    assert_eq!(solution.report.iterations, stop);
    assert!(!state.converged);
    // Residuals before the first shot, after n shots and at the stop.
    assert_eq!(solution.report.residual_history.len(), 3);
    assert_eq!(
        solution.report.residual,
        system.relative_residual(&solution.radiosity)
    );
    assert!(solution.report.residual > 1e-6);
    let shots: Vec<usize> = frames.iter().map(|f| f.0).collect();
    assert_eq!(shots, (1..=stop / 100).map(|k| 100 * k).collect::<Vec<_>>());
    // The unshot power only falls, and the ambient with it.
    for pair in frames.windows(2) {
        for c in 0..3 {
            assert!(pair[1].1[c] <= pair[0].1[c], "{pair:?}");
        }
    }
    // The same state as stepping by hand.
    let mut by_hand = Progressive::new(&system);
    by_hand.step(stop);
    assert_eq!(by_hand.radiosity(), &solution.radiosity[..]);
    assert_eq!(by_hand.display_radiosity(), state.display_radiosity);
    assert_eq!(by_hand.ambient(), state.ambient);
    // A hook's error stops the solve.
    let mut failing = |_: &Progressive<'_, '_>| {
        Err(Error::Cancelled {
            stage: "test frame",
        })
    };
    let err = solve_progressive_steps(
        &system,
        &options(1e-6),
        None,
        Some((10, &mut failing)),
        Monitor::none(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::Cancelled { .. }), "{err}");
}

#[test]
fn bad_stops_are_refused() {
    let (scene, prepared) = cornell();
    let system = system(&scene, &prepared);
    let gs = SolveOptions {
        solver: SolverKind::GaussSeidel,
        ..options(1e-4)
    };
    for (opts, shots, every) in [
        (options(1e-4), Some(0), None),
        (gs, Some(10), None),
        (options(1e-4), None, Some(0)),
    ] {
        let mut hook = |_: &Progressive<'_, '_>| Ok(());
        let frames = every.map(|k| (k, &mut hook as &mut dyn FnMut(&Progressive<'_, '_>) -> _));
        let err =
            solve_progressive_steps(&system, &opts, shots, frames, Monitor::none()).unwrap_err();
        assert!(matches!(err, Error::InvalidOption { .. }), "{err}");
    }
}

#[test]
fn the_ambient_term_vanishes_once_converged() {
    let (scene, prepared) = cornell();
    let system = system(&scene, &prepared);
    let initial = Progressive::new(&system).ambient();
    for tolerance in [1e-4, 1e-6] {
        let (solution, state) =
            solve_progressive_steps(&system, &options(tolerance), None, None, Monitor::none())
                .unwrap();
        assert!(state.converged);
        let m = mean(&solution.radiosity, &system.areas);
        let relative: [f64; 3] = std::array::from_fn(|c| state.ambient[c] / m[c]);
        eprintln!(
            "tolerance {tolerance:.0e}: residual {:.2e} after {} shots; ambient {:?} W/m², \
             relative to the mean radiosity {relative:?}; before the first shot {initial:?}",
            solution.report.residual, state.shots, state.ambient
        );
        // The residual E − M·B = ρ F ΔB is made of the unshot radiosity: at a residual r the
        // ambient is a fixed multiple of r relative to the mean radiosity, set by the box's
        // interreflection (measured on red: 9.2e-4 at a residual of 3.95e-5, 2.06e-5 at
        // 9.1e-7, 23 times both), so it must fall with the residual at that rate.
        let bound = 30.0 * solution.report.residual;
        for c in 0..3 {
            assert!(
                relative[c] <= bound,
                "tolerance {tolerance}, channel {c}: {relative:?}"
            );
            for (b, d) in solution.radiosity.iter().zip(&state.display_radiosity) {
                assert!((d[c] - b[c]).abs() <= bound * m[c]);
            }
        }
    }
}

#[test]
fn the_display_radiosity_adds_the_unshot_power_times_the_interreflection() {
    // Σ ρ_i A_i · ambient = ρ_avg · R · Σ ΔB_i A_i = ρ_avg / (1 − ρ_avg) · unshot power, at
    // every step of any scene.
    let (scene, prepared) = cornell();
    let system = system(&scene, &prepared);
    let total_area: f64 = system.areas.iter().sum();
    let mut state = Progressive::new(&system);
    for k in [0, 1, 10, 100, 1000] {
        state.step(k - state.shots());
        let raw = mean(state.radiosity(), &system.areas);
        let display = mean(&state.display_radiosity(), &system.areas);
        let unshot = state.unshot_power();
        let r = state.interreflection_factor();
        for c in 0..3 {
            let rho_avg = 1.0 - 1.0 / r[c];
            let added = (display[c] - raw[c]) * total_area;
            let expected = rho_avg / (1.0 - rho_avg) * unshot[c];
            assert!(
                (added - expected).abs() <= 1e-9 * expected,
                "{k} shots, channel {c}: {added} vs {expected}"
            );
        }
    }
}

/// Five unit patches that each see the four others equally (F_ij = 1/4, exact in f32): a
/// closed scene of uniform reflectance, lit by patch 0 alone.
fn closed_five() -> (FormFactors, [f64; 3]) {
    let rows: Vec<Vec<f64>> = (0..5)
        .map(|i| (0..5).map(|j| if i == j { 0.0 } else { 0.25 }).collect())
        .collect();
    (FormFactors::from_rows(&rows).unwrap(), [0.5, 0.25, 0.75])
}

#[test]
fn in_a_closed_uniform_scene_the_display_radiosity_conserves_the_converged_power() {
    let (ff, rho) = closed_five();
    let mut emission = vec![[0.0; 3]; 5];
    emission[0] = [4.0, 2.0, 1.0];
    let system = System {
        form_factors: &ff,
        areas: vec![1.0; 5],
        reflectance: vec![rho; 5],
        emission,
        sender_scales: Default::default(),
    };
    // Closed: every unit of power is reflected ρ, ρ², …: the total is E·A / (1 − ρ).
    let total: [f64; 3] =
        std::array::from_fn(|c| 5.0 * system.emission[0][c] / 5.0 / (1.0 - rho[c]));
    let mut state = Progressive::new(&system);
    for k in 0..40 {
        state.step(k - state.shots());
        let raw = mean(state.radiosity(), &system.areas);
        let display = mean(&state.display_radiosity(), &system.areas);
        for c in 0..3 {
            let exact = total[c] / 5.0;
            assert!(
                (display[c] - exact).abs() <= 1e-12 * exact,
                "{k} shots, channel {c}: display mean {} vs {exact}",
                display[c]
            );
            if k < 10 {
                assert!(
                    raw[c] < exact * (1.0 - 1e-3),
                    "{k} shots: raw mean {}",
                    raw[c]
                );
            }
        }
    }
}

#[test]
fn in_the_white_furnace_the_display_mean_is_the_converged_mean_at_every_step() {
    // Uniform ρ = 0.5 and E = 1 W/m² on every face of a closed cube: B = 2 W/m² everywhere.
    // Before any shot B = E = 1 and the ambient is R · E = 2, so the display radiosity is
    // 1 + 0.5 · 2 = 2 already; it stays at the converged mean up to the row sums of the
    // form factors (within 0.5 % of 1; measured within 3e-6 of the converged mean and of
    // 2 W/m²).
    let scene = radiosity::scene::builtin::builtin_scene("furnace")
        .unwrap()
        .unwrap();
    let prepared = prepared(&scene, 300);
    let system = system(&scene, &prepared);
    let gauss_seidel = SolveOptions {
        solver: SolverKind::GaussSeidel,
        ..options(1e-10)
    };
    let converged = solve(&system, &gauss_seidel, Monitor::none()).unwrap();
    let exact = mean(&converged.radiosity, &system.areas);
    let n = system.len();
    let mut state = Progressive::new(&system);
    let mut worst_display = 0.0f64;
    for k in [0, 1, 10, 100, n / 2, n, 2 * n] {
        state.step(k - state.shots());
        let raw = rel(mean(state.radiosity(), &system.areas), exact);
        let display = rel(mean(&state.display_radiosity(), &system.areas), exact);
        let to_two = rel(mean(&state.display_radiosity(), &system.areas), [2.0; 3]);
        eprintln!(
            "furnace {k:4} shots: mean error raw {raw:.2e}, display {display:.2e} (vs 2 W/m²: {to_two:.2e})"
        );
        worst_display = worst_display.max(display);
        assert!(to_two < 1e-5, "{k} shots: {to_two}");
        if k <= n / 2 {
            assert!(
                display < raw / 10.0,
                "{k} shots: display {display}, raw {raw}"
            );
        }
    }
    // Measured: 3.1e-6 at most, the converged mean itself being 3e-6 off 2 W/m².
    assert!(worst_display < 1e-5, "{worst_display}");
}

#[test]
fn after_a_few_shots_the_ambient_brings_the_cornell_box_closer_to_its_solution() {
    let (scene, prepared) = cornell();
    let system = system(&scene, &prepared);
    let converged = solve(&system, &options(1e-8), Monitor::none()).unwrap();
    let exact_mean = mean(&converged.radiosity, &system.areas);
    let mut state = Progressive::new(&system);
    eprintln!(
        "{} elements; shots | mean error raw, display | per-surface error raw, display",
        system.len()
    );
    for k in [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000] {
        state.step(k - state.shots());
        let raw = state.radiosity();
        let display = state.display_radiosity();
        let mean_raw = rel(mean(raw, &system.areas), exact_mean);
        let mean_display = rel(mean(&display, &system.areas), exact_mean);
        let surf_raw = surface_error(prepared.mesh(), &scene, raw, &converged.radiosity);
        let surf_display = surface_error(prepared.mesh(), &scene, &display, &converged.radiosity);
        eprintln!("{k:5} | {mean_raw:.4} {mean_display:.4} | {surf_raw:.4} {surf_display:.4}");
        // Measured: mean 0.449 → 0.284 after 1 shot, 0.246 → 0.116 after 10, 0.197 → 0.091
        // after 100; per surface 0.556 → 0.358 after 10, 0.437 → 0.262 after 100.
        assert!(
            mean_display < 0.7 * mean_raw,
            "{k} shots: mean {mean_display} vs {mean_raw}"
        );
        // Until the light has shot all its elements, the ambient also brightens the
        // surfaces it has not reached yet; from then on every surface is closer.
        if k >= 5 {
            assert!(
                surf_display < 0.75 * surf_raw,
                "{k} shots: per surface {surf_display} vs {surf_raw}"
            );
        }
    }
}

#[test]
fn a_progressive_solve_with_nothing_left_to_shoot_stops_and_says_so() {
    // The white furnace's f32 form factors leave a residual floor near 1.5e-8. Asked for
    // 1e-8, progressive refinement shoots until every unshot radiosity has underflowed to 0
    // (about 170 000 shots); with nothing left to shoot it must end with NotConverged (it
    // used to loop for ever, the shot count never reaching its limit).
    let scene = radiosity::scene::builtin::builtin_scene("furnace")
        .unwrap()
        .unwrap();
    let prepared = prepared(&scene, 300);
    let system = system(&scene, &prepared);
    match solve(&system, &options(1e-8), Monitor::none()) {
        Err(Error::NotConverged { iterations, .. }) => {
            assert!(iterations < 10_000 * system.len(), "{iterations}");
            let mut state = Progressive::new(&system);
            state.step(iterations);
            assert_eq!(state.unshot_power(), [0.0; 3]);
            assert_eq!(state.step(1), 0);
        }
        Ok(solution) => panic!(
            "expected NotConverged below the residual floor, but the solve converged: \
             residual {:.3e} after {} shots",
            solution.report.residual, solution.report.iterations
        ),
        Err(other) => panic!("expected NotConverged, got: {other}"),
    }
}

#[test]
fn after_a_few_shots_the_ambient_brings_the_cornell_box_image_closer_to_its_solution() {
    let (scene, prepared) = cornell();
    let system = system(&scene, &prepared);
    let converged = solve(&system, &options(1e-6), Monitor::none()).unwrap();
    let camera = scene.camera(None).unwrap();
    let render_options = RenderOptions {
        width: 64,
        height: 64,
        samples_per_pixel: 1,
        final_gather: None,
        ..Default::default()
    };
    let image = |b: &[[f64; 3]]| {
        prepared
            .render_radiosity(&scene, b, &camera, &render_options, Monitor::none())
            .unwrap()
    };
    let reference = image(&converged.radiosity);
    let error = |b: &[[f64; 3]]| {
        radiosity::tools::compare::compare(&image(b), &reference, 4, 1)
            .unwrap()
            .relative_mae_overall
    };
    let mut state = Progressive::new(&system);
    eprintln!("shots | image rel. MAE without the ambient, with it");
    for k in [10, 100, 1000, 2000] {
        state.step(k - state.shots());
        let raw = error(state.radiosity());
        let display = error(&state.display_radiosity());
        eprintln!("{k:5} | {raw:.4} {display:.4}");
        // Measured (1 045 elements, 64 × 64, no final gather): 0.214 → 0.155 after 10 shots,
        // 0.164 → 0.119 after 100, 0.051 → 0.035 after 1 000, 0.015 → 0.010 after 2 000.
        assert!(display < 0.8 * raw, "{k} shots: {display} vs {raw}");
    }
}
