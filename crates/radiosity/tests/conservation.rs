//! The white furnace and row sums: closed scenes conserve energy.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

mod common;

use common::scene;
use radiosity::formfactor::Estimator;
use radiosity::prelude::*;
use radiosity::scene::shapes;
use radiosity::solve::{System, solve};

fn furnace_case(
    size: [f64; 3],
    rho: f64,
    e: f64,
    elements: usize,
    estimator: Estimator,
    solver: SolverKind,
) {
    let scene = scene(&shapes::closed_box(size, rho, e));
    let mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: elements,
            max_element_area: None,
        },
    )
    .unwrap();
    let rays = RayCaster::new(&mesh);
    let options = FormFactorOptions {
        estimator,
        // Monte Carlo noise falls as 1/√samples; 64 sample pairs per element pair keep every
        // element of the furnace within 0.5 % (16 left some at 0.5 %).
        rays_per_pair: 64,
        emitter_rays_per_pair: 64,
        ..Default::default()
    };
    let ff = compute_form_factors(&scene, &mesh, &rays, &options, Monitor::none()).unwrap();
    let system = System::new(&scene, &mesh, &ff);
    let solution = solve(
        &system,
        &SolveOptions {
            solver,
            tolerance: 1e-8,
            max_iterations: 100_000,
        },
        Monitor::none(),
    )
    .unwrap();
    let exact = e / (1.0 - rho);
    for (i, b) in solution.radiosity.iter().enumerate() {
        for c in 0..3 {
            let err = (b[c] - exact).abs() / exact;
            assert!(
                err < 5e-3,
                "{estimator:?}/{solver:?} element {i}: B = {} vs {exact} ({err:.2e})",
                b[c]
            );
        }
    }
}

#[test]
fn white_furnace_cube_every_solver() {
    for solver in [
        SolverKind::Jacobi,
        SolverKind::GaussSeidel,
        SolverKind::Direct,
    ] {
        furnace_case([1.0; 3], 0.5, 1.0, 300, Estimator::Contour, solver);
    }
}

#[test]
fn white_furnace_high_albedo_elongated_box() {
    // ρ = 0.9 amplifies any row-sum error tenfold: B = E/(1 − ρ) = 10.
    furnace_case(
        [2.0, 1.0, 0.5],
        0.9,
        1.0,
        500,
        Estimator::Contour,
        SolverKind::GaussSeidel,
    );
}

#[test]
fn white_furnace_monte_carlo_estimator() {
    furnace_case(
        [1.0; 3],
        0.5,
        1.0,
        300,
        Estimator::MonteCarlo,
        SolverKind::GaussSeidel,
    );
}

#[test]
fn closed_box_rows_sum_to_one_and_reciprocity_holds() {
    let scene = scene(&shapes::closed_box([1.0, 0.7, 1.3], 0.5, 1.0));
    let mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: 400,
            max_element_area: None,
        },
    )
    .unwrap();
    let rays = RayCaster::new(&mesh);
    let ff = compute_form_factors(
        &scene,
        &mesh,
        &rays,
        &FormFactorOptions::default(),
        Monitor::none(),
    )
    .unwrap();
    for i in 0..ff.len() {
        let sum: f64 = ff.row(i).iter().map(|&f| f64::from(f)).sum();
        assert!((sum - 1.0).abs() < 5e-3, "row {i} sums to {sum}");
        for j in 0..ff.len() {
            let (a, b) = (
                mesh.elements[i].area * ff.get(i, j),
                mesh.elements[j].area * ff.get(j, i),
            );
            // Exact up to the f32 storage of F (relative 6e-8).
            assert!(
                (a - b).abs() <= 1e-6 * a.max(b) + 1e-15,
                "A_{i} F_{i}{j} = {a}, A_{j} F_{j}{i} = {b}"
            );
        }
    }
    assert!(
        (ff.report.row_sum_min - 1.0).abs() < 5e-3 && (ff.report.row_sum_max - 1.0).abs() < 5e-3
    );
}

#[test]
fn cornell_box_energy_balance() {
    // Power balance of the solution: everything emitted is absorbed by the surfaces or leaves
    // through the open front. Σ_i A_i (B_i − E_i) = Σ_i A_i ρ_i H_i with H_i the irradiance,
    // so absorbed = Σ A_i (1 − ρ_i) H_i and escaped = Σ A_i B_i (1 − Σ_j F_ij).
    let scene = radiosity::scene::builtin::cornell_box();
    let options = PipelineOptions {
        mesh: MeshOptions {
            target_elements: 400,
            max_element_area: None,
        },
        solve: SolveOptions {
            tolerance: 1e-9,
            ..Default::default()
        },
        ..Default::default()
    };
    let solved = solve_scene(&scene, &options, Monitor::none()).unwrap();
    let mesh = solved.prepared().mesh();
    let ff = solved.prepared().form_factors().unwrap();
    for c in 0..3 {
        let (mut emitted, mut absorbed, mut escaped) = (0.0, 0.0, 0.0);
        for (i, e) in mesh.elements.iter().enumerate() {
            let m = scene.material_of(e.surface);
            let b = solved.solution().radiosity[i][c];
            let irradiance: f64 = (0..mesh.len())
                .map(|j| ff.get(i, j) * solved.solution().radiosity[j][c])
                .sum();
            emitted += e.area * m.emission[c];
            absorbed += e.area * (1.0 - m.reflectance[c]) * irradiance;
            let row_sum: f64 = ff.row(i).iter().map(|&f| f64::from(f)).sum();
            escaped += e.area * b * (1.0 - row_sum);
        }
        // The irradiance uses reciprocity (H_i A_i = Σ_j B_j A_j F_ji), which holds to f32
        // rounding; the balance is therefore exact to about 1e-6.
        let err = (emitted - absorbed - escaped).abs() / emitted;
        assert!(
            err < 1e-5,
            "channel {c}: emitted {emitted}, absorbed {absorbed}, escaped {escaped}"
        );
        assert!(
            escaped > 0.05 * emitted && escaped < 0.6 * emitted,
            "the open front lets some light out"
        );
    }
}

#[test]
fn huge_and_tiny_emissions_converge_like_ordinary_ones() {
    // The residual norms are taken on values scaled by the largest emission, so E = 1e200
    // (whose square overflows) and E = 1e-200 (whose square underflows) solve like E = 1.
    for e in [1e200, 1e-200] {
        furnace_case(
            [1.0; 3],
            0.5,
            e,
            60,
            Estimator::Contour,
            SolverKind::GaussSeidel,
        );
        furnace_case([1.0; 3], 0.5, e, 60, Estimator::Contour, SolverKind::Jacobi);
    }
}
