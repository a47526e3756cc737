//! Light groups: one preparation, one solve per group, and the mix Σ_g w_g ⊙ B_g equal to a
//! solve of the scene with the groups' emissions scaled by the same weights (the equation is
//! linear in E).

#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

use radiosity::prelude::*;
use radiosity::scene::parse_scene;

/// A closed 4 × 3 × 5 m room (y up) with a box on the floor and two ceiling lights in two
/// groups: a warm one above the box (its shadow makes the groups' solutions differ in shape,
/// not just in scale) and a cool one named by its surface, plus a third emitter of the cool
/// lamp's material that keeps its material's group.
const ROOM: &str = r#"{
    "materials": {
        "wall": {"reflectance": [0.7, 0.6, 0.5]},
        "floor": {"reflectance": 0.4},
        "box": {"reflectance": [0.2, 0.5, 0.7]},
        "warm": {"reflectance": 0.5, "emission": [30, 20, 10], "group": "warm lamps"},
        "cool": {"reflectance": 0.5, "emission": [8, 12, 20]}
    },
    "surfaces": [
        {"name": "floor", "material": "floor", "polygon": [[0,0,0],[0,0,5],[4,0,5],[4,0,0]]},
        {"name": "ceiling", "material": "wall", "polygon": [[0,3,0],[4,3,0],[4,3,5],[0,3,5]]},
        {"name": "west", "material": "wall", "polygon": [[0,0,0],[0,3,0],[0,3,5],[0,0,5]]},
        {"name": "east", "material": "wall", "polygon": [[4,0,0],[4,0,5],[4,3,5],[4,3,0]]},
        {"name": "north", "material": "wall", "polygon": [[0,0,0],[4,0,0],[4,3,0],[0,3,0]]},
        {"name": "south", "material": "wall", "polygon": [[0,0,5],[0,3,5],[4,3,5],[4,0,5]]},
        {"name": "box top", "material": "box", "polygon": [[1,1,1],[1,1,2],[2,1,2],[2,1,1]]},
        {"name": "box west", "material": "box", "polygon": [[1,0,1],[1,0,2],[1,1,2],[1,1,1]]},
        {"name": "box east", "material": "box", "polygon": [[2,0,1],[2,1,1],[2,1,2],[2,0,2]]},
        {"name": "box north", "material": "box", "polygon": [[1,0,1],[1,1,1],[2,1,1],[2,0,1]]},
        {"name": "box south", "material": "box", "polygon": [[1,0,2],[2,0,2],[2,1,2],[1,1,2]]},
        {"name": "warm lamp", "material": "warm",
         "polygon": [[1.2,2.98,1.2],[1.8,2.98,1.2],[1.8,2.98,1.8],[1.2,2.98,1.8]]},
        {"name": "cool lamp", "material": "cool", "group": "window",
         "polygon": [[3.0,2.98,3.5],[3.6,2.98,3.5],[3.6,2.98,4.1],[3.0,2.98,4.1]]},
        {"name": "spare lamp", "material": "cool",
         "polygon": [[0.4,2.98,4.0],[0.9,2.98,4.0],[0.9,2.98,4.5],[0.4,2.98,4.5]]}
    ]
}"#;

fn room() -> Scene {
    parse_scene(ROOM, "groups-room", "test scene").unwrap()
}

fn options(solver: SolverKind) -> PipelineOptions {
    PipelineOptions {
        mesh: MeshOptions {
            target_elements: 600,
            max_element_area: None,
        },
        solve: SolveOptions {
            solver,
            // Tight, so that what is compared is the linearity, not two solves' stopping
            // points (each is within the tolerance of its own exact answer).
            tolerance: 1e-9,
            max_iterations: 100_000,
        },
        ..Default::default()
    }
}

/// The scene with each group's emitters' emission scaled by its weight: a material per group
/// would do, but here one material ("cool") is shared by two groups, so the scaled scene gives
/// each group's surfaces a material of their own.
fn scaled(scene: &Scene, weights: &[[f64; 3]]) -> Scene {
    let groups = scene.light_groups();
    let mut out = scene.clone();
    for (s, surface) in scene.surfaces.iter().enumerate() {
        let Some(g) = groups.of_surface[s] else {
            continue;
        };
        let mut material = scene.materials[surface.material.0 as usize].clone();
        material.name = format!("{} × group {g}", material.name);
        material.light_group = Some(groups.names[g].clone());
        for c in 0..3 {
            material.emission[c] *= weights[g][c];
        }
        out.surfaces[s].material = radiosity::scene::MaterialId(out.materials.len() as u32);
        out.materials.push(material);
    }
    out
}

/// Largest |a − b| / max(|b|, floor) over elements and channels, with `floor` a thousandth
/// of the largest value (dark corners would otherwise turn round-off into large ratios).
fn worst_relative(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    let largest = b.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let floor = 1e-3 * largest;
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .map(|(x, y)| (x - y).abs() / y.abs().max(floor))
        .fold(0.0, f64::max)
}

/// Per group (warm lamps, window, cool): off / doubled / as is, all as is, and coloured.
const WEIGHTS: [[[f64; 3]; 3]; 3] = [
    [[0.0; 3], [2.0; 3], [1.0; 3]],
    [[1.0; 3], [1.0; 3], [1.0; 3]],
    [[0.5, 1.0, 1.5], [1.0, 0.25, 2.0], [0.0, 3.0, 0.1]],
];

#[test]
fn the_room_has_the_groups_its_file_names() {
    let scene = room();
    let groups = scene.light_groups();
    // The spare lamp's material names no group: it is the material's own, "cool".
    assert_eq!(groups.names, ["warm lamps", "window", "cool"]);
    let group_of = |name: &str| {
        let s = scene.surfaces.iter().position(|s| s.name == name).unwrap();
        groups.of_surface[s]
    };
    assert_eq!(group_of("warm lamp"), Some(0));
    assert_eq!(group_of("cool lamp"), Some(1));
    assert_eq!(group_of("spare lamp"), Some(2));
    assert_eq!(group_of("floor"), None);
}

/// Mixes the solution's groups with each of [`WEIGHTS`] and solves the scaled scene on the
/// same mesh (and matrix): returns, per weighting, the worst relative difference per element
/// and the area-weighted mean relative difference of the surfaces' mean radiosity.
fn mix_against_scaled_solves(solver: SolverKind, options: &PipelineOptions) -> Vec<(f64, f64)> {
    let scene = room();
    let solved = solve_scene(&scene, options, Monitor::none()).unwrap();
    let groups = solved.groups().expect("three groups").clone();
    assert_eq!(groups.names.len(), 3);
    // With all weights 1 the mix is the scene itself: the groups sum to the solution.
    let all = groups.mix(&[[1.0; 3]; 3]).unwrap();
    let sum = worst_relative(&all, &solved.solution().radiosity);
    assert!(sum < 1e-4, "{solver:?}: Σ_g B_g differs from B by {sum:e}");
    let elements = solved.prepared().mesh().len();
    let mut prepared = solved.into_prepared();
    let mut worst = Vec::new();
    for weights in WEIGHTS {
        let mixed = groups.mix(&weights).unwrap();
        let full = solve_prepared(
            &scaled(&scene, &weights),
            prepared,
            &options.solve,
            Monitor::none(),
        )
        .unwrap();
        let mesh = full.prepared().mesh();
        assert_eq!(mesh.len(), elements, "the same mesh");
        let per_surface = |b: &[[f64; 3]]| radiosity::solve::surface_radiosity(mesh, b);
        let (a, b) = (per_surface(&mixed), per_surface(&full.solution().radiosity));
        let (mut weighted, mut area) = (0.0, 0.0);
        for (x, y) in a.iter().zip(&b) {
            let (sx, sy): (f64, f64) = (x.front.iter().sum(), y.front.iter().sum());
            if sy > 0.0 {
                weighted += y.area * (sx - sy).abs() / sy;
                area += y.area;
            }
        }
        worst.push((
            worst_relative(&mixed, &full.solution().radiosity),
            weighted / area,
        ));
        prepared = full.into_prepared();
    }
    // Shown with --nocapture: the margins the assertions leave.
    eprintln!("{solver:?}: (worst element, surfaces area-weighted) = {worst:?}");
    worst
}

/// Dense solvers: the mix of the per-group solutions equals a solve of the scaled scene on
/// the same mesh and matrix, element by element, within 1e-4 (the issue's bound; the direct
/// solver and the tight tolerance make it hold far tighter).
#[test]
fn the_mix_of_dense_group_solutions_is_the_solve_of_the_scaled_scene() {
    for solver in [
        SolverKind::Direct,
        SolverKind::GaussSeidel,
        SolverKind::Jacobi,
        SolverKind::Progressive,
    ] {
        let mut options = options(solver);
        if solver == SolverKind::Progressive {
            // Shooting converges slowly at the end: a tolerance it reaches in seconds.
            options.solve.tolerance = 1e-7;
            options.solve.max_iterations = 2_000_000;
        }
        let worst = mix_against_scaled_solves(solver, &options);
        for (element, _) in &worst {
            assert!(
                *element < 1e-4,
                "{solver:?}: mix off by {element:e} ({worst:?})"
            );
        }
    }
}

/// The same with the solution preset's adaptive refinement: the groups are solved on the
/// final, refined mesh.
#[test]
fn the_groups_are_solved_on_the_refined_mesh() {
    let mut options = options(SolverKind::GaussSeidel);
    options.refine = radiosity::pipeline::quality::Quality::Default.solve_refine();
    let worst = mix_against_scaled_solves(SolverKind::GaussSeidel, &options);
    for (element, _) in &worst {
        assert!(*element < 1e-4, "mix off by {element:e} ({worst:?})");
    }
}

/// The hierarchical solver gathers each group over its final links, so the groups sum to the
/// solution within the tolerance (checked in `mix_against_scaled_solves`), and weights of 1
/// reproduce it per element. A hierarchical solve of a differently scaled scene makes links of
/// its own (the oracle weighs them by the radiosities), so it agrees with the mix only to the
/// hierarchy's error: per surface, area-weighted, within the 1 % that the hierarchy is held
/// to against a dense solve (docs/method.md).
#[test]
fn hierarchical_groups_are_gathered_over_the_final_links() {
    let mut options = options(SolverKind::Hierarchical);
    options.solve.tolerance = 1e-7;
    let worst = mix_against_scaled_solves(SolverKind::Hierarchical, &options);
    assert!(worst[1].0 < 1e-4, "{worst:?}");
    for (_, surfaces) in &worst {
        assert!(*surfaces < 0.01, "{worst:?}");
    }
}

/// A mix is refused with the wrong number of weights, or a negative or non-finite one.
#[test]
fn bad_weights_are_refused() {
    let scene = room();
    let solved = solve_scene(&scene, &options(SolverKind::Direct), Monitor::none()).unwrap();
    let groups = solved.groups().unwrap();
    let error = groups.mix(&[[1.0; 3]; 2]).unwrap_err().to_string();
    assert!(error.contains("2 weights for 3 light groups"), "{error}");
    let error = groups
        .mix(&[[1.0; 3], [-1.0; 3], [1.0; 3]])
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("\"window\"") && error.contains("negative"),
        "{error}"
    );
    assert!(groups.mix(&[[f64::NAN; 3]; 3]).is_err());
}

/// One group: the solution is its own group, and none are held.
#[test]
fn a_single_group_holds_no_copies() {
    let scene = radiosity::scene::builtin::cornell_box();
    assert_eq!(scene.light_groups().len(), 1);
    let solved = solve_scene(&scene, &options(SolverKind::Direct), Monitor::none()).unwrap();
    assert!(solved.groups().is_none());
}
