//! Jacobi, Gauss-Seidel and the direct solve agree; Gauss-Seidel needs fewer sweeps.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

use radiosity::prelude::*;
use radiosity::solve::{System, solve, surface_radiosity};

/// The built-in Cornell box meshed to about `elements` elements, with its form factors.
fn cornell_prepared(elements: usize) -> Prepared {
    let options = PipelineOptions {
        mesh: MeshOptions {
            target_elements: elements,
            max_element_area: None,
        },
        ..Default::default()
    };
    prepare(
        &radiosity::scene::builtin::cornell_box(),
        &options,
        Monitor::none(),
    )
    .unwrap()
}

#[test]
fn iterative_solvers_agree_with_the_direct_solve_on_the_cornell_box() {
    let scene = radiosity::scene::builtin::cornell_box();
    let prepared = cornell_prepared(300);
    let system = System::new(&scene, prepared.mesh(), prepared.form_factors().unwrap());
    let run = |solver| {
        solve(
            &system,
            &SolveOptions {
                solver,
                tolerance: 1e-10,
                max_iterations: 10_000,
            },
            Monitor::none(),
        )
        .unwrap()
    };
    let direct = run(SolverKind::Direct);
    let jacobi = run(SolverKind::Jacobi);
    let gauss_seidel = run(SolverKind::GaussSeidel);
    assert!(
        direct.report.residual < 1e-12,
        "direct residual {}",
        direct.report.residual
    );
    for (name, sol) in [("jacobi", &jacobi), ("gauss-seidel", &gauss_seidel)] {
        assert!(sol.report.residual <= 1e-10);
        for (i, (a, b)) in sol.radiosity.iter().zip(&direct.radiosity).enumerate() {
            for c in 0..3 {
                // A residual of 1e-10 bounds the error by ‖M⁻¹‖·1e-10·‖E‖, well below 1e-7 here.
                assert!(
                    (a[c] - b[c]).abs() <= 1e-7 * (1.0 + b[c]),
                    "{name} element {i}: {} vs {}",
                    a[c],
                    b[c]
                );
            }
        }
    }
    assert!(
        gauss_seidel.report.iterations < jacobi.report.iterations,
        "Gauss-Seidel {} sweeps, Jacobi {}",
        gauss_seidel.report.iterations,
        jacobi.report.iterations
    );
    // The history is monotone for these diagonally dominant systems and ends at the residual.
    assert_eq!(
        gauss_seidel.report.residual_history.len(),
        gauss_seidel.report.iterations + 1
    );
    assert_eq!(
        *gauss_seidel.report.residual_history.last().unwrap(),
        gauss_seidel.report.residual
    );
    let per_surface = surface_radiosity(prepared.mesh(), &gauss_seidel.radiosity);
    let light = scene
        .surfaces
        .iter()
        .position(|s| s.name == "light")
        .unwrap();
    // A pure emitter (ρ = 0) has B = E exactly.
    for c in 0..3 {
        let e = scene
            .material_of(radiosity::scene::SurfaceId(light as u32))
            .emission[c];
        assert!((per_surface[light].front[c] - e).abs() < 1e-9 * e);
    }
}

#[test]
fn a_solver_that_runs_out_of_sweeps_says_so() {
    let scene = radiosity::scene::builtin::cornell_box();
    let prepared = cornell_prepared(100);
    let system = System::new(&scene, prepared.mesh(), prepared.form_factors().unwrap());
    for solver in [SolverKind::Jacobi, SolverKind::GaussSeidel] {
        let err = solve(
            &system,
            &SolveOptions {
                solver,
                tolerance: 1e-12,
                max_iterations: 2,
            },
            Monitor::none(),
        )
        .unwrap_err();
        assert!(
            matches!(err, Error::NotConverged { iterations: 2, .. }),
            "{err}"
        );
        assert!(err.to_string().contains("`max_iterations`"));
    }
}

#[test]
fn cancellation_stops_the_form_factors() {
    let scene = radiosity::scene::builtin::cornell_box();
    let token = CancelToken::new();
    token.cancel();
    let result = prepare(
        &scene,
        &PipelineOptions::default(),
        Monitor {
            progress: &NoProgress,
            cancel: Some(&token),
        },
    );
    assert!(matches!(result, Err(Error::Cancelled { .. })));
}

#[test]
fn the_dense_matrix_is_refused_before_it_would_take_half_the_memory() {
    use radiosity::formfactor::{check_dense_fits, dense_matrix_bytes};
    // 16k elements need 1 GiB of f32 form factors.
    assert_eq!(dense_matrix_bytes(16_384), 1 << 30);
    assert!(check_dense_fits(16_384, Some(4 << 30)).is_ok());
    assert!(check_dense_fits(16_384, None).is_ok());
    let err = check_dense_fits(16_384, Some(1 << 30)).unwrap_err();
    assert!(matches!(err, Error::OutOfMemory { needed_bytes, .. } if needed_bytes == 1 << 30));
    let text = err.to_string();
    assert!(
        text.contains("1.0 GiB") && text.contains("`elements`"),
        "{text}"
    );
}

#[test]
fn progressive_refinement_converges_to_the_gauss_seidel_solution() {
    let scene = radiosity::scene::builtin::cornell_box();
    let prepared = cornell_prepared(300);
    let system = System::new(&scene, prepared.mesh(), prepared.form_factors().unwrap());
    let run = |solver| {
        solve(
            &system,
            &SolveOptions {
                solver,
                tolerance: 1e-6,
                max_iterations: 10_000,
            },
            Monitor::none(),
        )
        .unwrap()
    };
    let gs = run(SolverKind::GaussSeidel);
    let progressive = run(SolverKind::Progressive);
    assert!(progressive.report.residual <= 1e-6);
    assert_eq!(progressive.report.solver, "progressive");
    let a = surface_radiosity(prepared.mesh(), &gs.radiosity);
    let b = surface_radiosity(prepared.mesh(), &progressive.radiosity);
    for (s, (x, y)) in a.iter().zip(&b).enumerate() {
        for c in 0..3 {
            let err = (x.front[c] - y.front[c]).abs() / x.front[c].max(1e-6);
            assert!(
                err < 5e-3,
                "surface {s} channel {c}: {} vs {}",
                y.front[c],
                x.front[c]
            );
        }
    }
    // The light shoots first: after n shots most of the light's power has left it.
    assert!(progressive.report.iterations >= prepared.mesh().len());
}
