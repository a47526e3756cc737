//! Adaptive subdivision: refined meshes still conserve energy, and the marks fall where the
//! light changes and nowhere else.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

mod common;

use common::scene;
use radiosity::prelude::*;
use radiosity::scene::shapes;
use radiosity::solve::adaptive::{RefineOptions, gradient_marks};
use radiosity::solve::{System, solve};

#[test]
fn a_refined_furnace_still_has_the_exact_solution_everywhere() {
    // Closed box, ρ = 0.5, E = 1: B = E/(1 − ρ) = 2 W/m² on every element whatever the mesh,
    // so split quads, fanned triangles and split triangles must all keep their row sums at 1.
    let scene = scene(&shapes::closed_box([1.0, 0.8, 1.2], 0.5, 1.0));
    let mut mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: 120,
            max_element_area: None,
        },
    )
    .unwrap();
    for round in 0..2 {
        let marks: Vec<bool> = (0..mesh.len()).map(|i| (i + round) % 5 == 0).collect();
        mesh = mesh.refine(&scene, &marks);
    }
    assert!(mesh.elements.iter().any(|e| !e.is_quad()), "no fan split");
    let rays = RayCaster::new(&mesh);
    let ff = compute_form_factors(
        &scene,
        &mesh,
        &rays,
        &FormFactorOptions {
            rays_per_pair: 16,
            emitter_rays_per_pair: 16,
            ..Default::default()
        },
        Monitor::none(),
    )
    .unwrap();
    let system = System::new(&scene, &mesh, &ff);
    let options = SolveOptions {
        solver: SolverKind::GaussSeidel,
        tolerance: 1e-8,
        max_iterations: 100_000,
    };
    let solution = solve(&system, &options, Monitor::none()).unwrap();
    for (i, b) in solution.radiosity.iter().enumerate() {
        // The bound tests/conservation.rs holds the unrefined furnace to.
        let err = (b[0] - 2.0).abs() / 2.0;
        assert!(err < 5e-3, "element {i}: B = {} ({err:.2e})", b[0]);
    }
}

/// A 1 m cube without a bottom face standing on a 4 m floor, lit by a panel above it.
const BOX_ON_FLOOR: &str = include_str!("data/box_on_floor.json");

#[test]
fn shadow_rounds_split_at_the_contact_and_the_shadow_and_leave_the_lit_top_alone() {
    let scene = radiosity::io::scene_file::parse_scene(BOX_ON_FLOOR, "box", "box.json").unwrap();
    let mesh_options = MeshOptions {
        target_elements: 300,
        ..Default::default()
    };
    let base = Mesh::build(&scene, &mesh_options).unwrap();
    let refine = RefineOptions {
        shadow_rounds: 2,
        max_depth: 2,
        ..Default::default()
    };
    let options = PipelineOptions {
        mesh: mesh_options,
        refine,
        ..Default::default()
    };
    let prepared = prepare(&scene, &options, Monitor::none()).unwrap();
    let mesh = prepared.mesh();
    let base_area = mesh_options.element_area(&scene).unwrap();
    let smallest = |m: &Mesh, s: usize| {
        m.surface_elements[s]
            .iter()
            .map(|&id| m.element(id).area)
            .fold(f64::INFINITY, f64::min)
    };
    // The top sees the whole lamp and touches no contact: nothing to refine there, nor on the
    // lamp itself.
    for s in [1, 2] {
        assert_eq!(
            mesh.surface_elements[s].len(),
            base.surface_elements[s].len(),
            "{} was split",
            scene.surfaces[s].name
        );
    }
    // The sides along their bottom edges reach the smallest size two rounds allow, and the
    // floor around the footprint and in the box's shadow is split too.
    for s in [0, 3, 4, 5, 6] {
        let (a, base_smallest) = (smallest(mesh, s), smallest(&base, s));
        let bound = if s == 0 {
            base_smallest / 3.0
        } else {
            base_area / 8.0
        };
        assert!(
            a <= bound,
            "{}: smallest element {a:.2e} m², base {base_smallest:.2e} m²",
            scene.surfaces[s].name
        );
        // Only elements above twice the smallest area are split, and a split at least halves.
        assert!(a >= 0.5 * refine.smallest_area(base_area) * (1.0 - 1e-9));
    }
    // The footprint, hidden under the box, is not refined.
    let in_footprint = |m: &Mesh| {
        m.surface_elements[0]
            .iter()
            .filter(|&&id| {
                let c = m.element(id).centroid;
                (-0.3..=0.7).contains(&c.x) && (-0.4..=0.6).contains(&c.z)
            })
            .count()
    };
    assert_eq!(in_footprint(mesh), in_footprint(&base));
}

#[test]
fn gradient_marks_follow_a_step_and_nothing_else() {
    let desc: radiosity::scene::desc::SceneDesc = serde_json::from_str(
        r#"{"materials": {"m": {"reflectance": 0.5}},
            "surfaces": [{"name": "s", "material": "m",
                          "polygon": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]]}]}"#,
    )
    .unwrap();
    let scene = scene(&desc);
    let mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: 100,
            max_element_area: None,
        },
    )
    .unwrap();
    // A smooth ramp of 2 % per element, with a step of half the value at x = 0.5.
    let radiosity: Vec<[f64; 3]> = mesh
        .elements
        .iter()
        .map(|e| {
            let b = (1.0 + 0.2 * e.centroid.y) * if e.centroid.x < 0.5 { 1.0 } else { 0.5 };
            [b; 3]
        })
        .collect();
    let marks = gradient_marks(&mesh, &radiosity, 0.2, 0.0);
    for (i, e) in mesh.elements.iter().enumerate() {
        let at_step = (e.centroid.x - 0.5).abs() < 0.1;
        assert_eq!(marks[i], at_step, "element at {:?}", e.centroid);
    }
}
