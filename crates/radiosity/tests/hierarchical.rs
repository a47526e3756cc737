//! The hierarchical solver: agreement with the dense solve, the white furnace, the power
//! balance of an open scene measured independently, and thread-count independence.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

mod common;

use common::scene;
use radiosity::prelude::*;
use radiosity::scene::shapes;
use radiosity::solve::hierarchical::{HierarchicalOptions, solve_hierarchical};
use radiosity::solve::surface_radiosity;

/// A link error at which the hierarchy is refined close to element level. The coarse links'
/// accuracy is not yet good enough for these checks at the default (see BENCHMARKS.md).
/// What these tests check at this setting is the machinery: links, push-pull, leaf factors
/// and their reciprocity.
const FINE_LINK_ERROR: f64 = 1e-5;

/// Options whose leaves are the mesh's elements (no subdivision below it), so that a dense
/// solve with the same mesh options solves the same elements: what the machinery tests
/// compare. [`agreement`] takes the defaults, subdivision included.
fn options(elements: usize, solver: SolverKind, link_error: f64) -> PipelineOptions {
    let mut options = with_subdivision(elements, solver, link_error);
    options.hierarchical.subdivision_rounds = 0;
    options
}

fn with_subdivision(elements: usize, solver: SolverKind, link_error: f64) -> PipelineOptions {
    PipelineOptions {
        mesh: MeshOptions {
            target_elements: elements,
            max_element_area: None,
        },
        solve: SolveOptions {
            solver,
            tolerance: 1e-6,
            ..Default::default()
        },
        hierarchical: HierarchicalOptions {
            link_error,
            ..Default::default()
        },
        ..Default::default()
    }
}

#[test]
fn agrees_with_gauss_seidel_on_the_cornell_box() {
    // Refined finely, the hierarchy's leaf links use the dense estimator's contour formula, so
    // the two solves differ by visibility noise and by what the coarser links approximate.
    let scene = radiosity::scene::builtin::cornell_box();
    let dense = solve_scene(
        &scene,
        &options(1000, SolverKind::GaussSeidel, 1e-6),
        Monitor::none(),
    )
    .unwrap();
    let hier = solve_scene(
        &scene,
        &options(1000, SolverKind::Hierarchical, FINE_LINK_ERROR),
        Monitor::none(),
    )
    .unwrap();
    assert_eq!(hier.solution().report.solver, "hierarchical");
    let report = hier.hierarchy().unwrap();
    let n = hier.prepared().mesh().len();
    assert!(
        report.links < n * n / 2,
        "{} links for {n} elements",
        report.links
    );
    let d = surface_radiosity(dense.prepared().mesh(), &dense.solution().radiosity);
    let h = surface_radiosity(hier.prepared().mesh(), &hier.solution().radiosity);
    for (k, (a, b)) in h.iter().zip(&d).enumerate() {
        // The block sides hold a few dozen elements at this resolution; refined to the
        // leaves, where both solvers use the same contour factors with their own visibility
        // rays, their means still differed by up to 1.7 % (and moved by as much with the
        // number of rays), the large surfaces by under 0.2 %.
        let tolerance = if hier.prepared().mesh().surface_elements[k].len() < 60 {
            0.03
        } else {
            0.01
        };
        for c in 0..3 {
            let rel = (a.front[c] - b.front[c]).abs() / b.front[c];
            assert!(
                rel < tolerance,
                "{}: hierarchical {} vs dense {} ({rel:.4})",
                scene.surfaces[k].name,
                a.front[c],
                b.front[c]
            );
        }
    }
}

#[test]
fn white_furnace_holds() {
    // A closed box of reflectance ρ emitting E everywhere: B = E / (1 − ρ) exactly.
    for (rho, size) in [(0.5, [1.0, 1.0, 1.0]), (0.8, [2.0, 1.0, 0.5])] {
        let scene = scene(&shapes::closed_box(size, rho, 1.0));
        let solved = solve_scene(
            &scene,
            &options(600, SolverKind::Hierarchical, FINE_LINK_ERROR),
            Monitor::none(),
        )
        .unwrap();
        let exact = 1.0 / (1.0 - rho);
        for (i, b) in solved.solution().radiosity.iter().enumerate() {
            let err = (b[0] - exact).abs() / exact;
            assert!(err < 5e-3, "ρ {rho}: element {i}: B = {} ({err:.2e})", b[0]);
        }
    }
}

/// Cosine-distributed direction about `n`.
fn cosine_direction(n: glam::DVec3, u1: f64, u2: f64) -> glam::DVec3 {
    let t = if n.x.abs() < 0.9 {
        glam::DVec3::X
    } else {
        glam::DVec3::Y
    };
    let a = n.cross(t).normalize();
    let b = n.cross(a);
    let r = u1.sqrt();
    let phi = 2.0 * std::f64::consts::PI * u2;
    (a * (r * phi.cos()) + b * (r * phi.sin()) + n * (1.0 - u1).sqrt()).normalize()
}

#[test]
fn power_balance_of_the_open_cornell_box() {
    // Emitted = absorbed + escaped, with the escaping power measured independently of the
    // links: cosine-distributed rays from each element that leave the box without hitting
    // anything. Absorbed power is Σ A (1 − ρ) G from the hierarchy's gathered irradiance, so
    // the check fails if the links gather more or less light than the geometry passes.
    let scene = radiosity::scene::builtin::cornell_box();
    let mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: 800,
            max_element_area: None,
        },
    )
    .unwrap();
    let occluders = Occluders::new(&scene, &mesh);
    let caster = RayCaster::new(&mesh);
    let solution = solve_hierarchical(
        &scene,
        &mesh,
        &occluders,
        &HierarchicalOptions {
            link_error: FINE_LINK_ERROR,
            ..Default::default()
        },
        &SolveOptions {
            tolerance: 1e-8,
            ..Default::default()
        },
        0,
        Monitor::none(),
    )
    .unwrap();
    let reflectance = radiosity::mesh::reflectance::element_reflectances(&scene, &mesh);
    // 1024 rays per element put the Monte Carlo error of the escaping power near 0.05 % of
    // the emitted power.
    let rays = 1024;
    let mut rng = radiosity::sampling::rng::Pcg32::new(7, 0);
    let lift = 1e-6 * mesh.scale;
    let escape: Vec<f64> = (0..mesh.len())
        .map(|i| {
            let mut out = 0;
            for _ in 0..rays {
                let id = radiosity::mesh::ElementId(i as u32);
                let (x, n) = radiosity::mesh::sample::uniform_point(
                    &mesh,
                    id,
                    rng.next_f64(),
                    rng.next_f64(),
                );
                let d = cosine_direction(n, rng.next_f64(), rng.next_f64());
                if caster.closest_hit(x + n * lift, d).is_none() {
                    out += 1;
                }
            }
            f64::from(out) / f64::from(rays)
        })
        .collect();
    for c in 0..3 {
        let (mut emitted, mut absorbed, mut escaped) = (0.0, 0.0, 0.0);
        for (i, e) in mesh.elements.iter().enumerate() {
            emitted += e.area * scene.material_of(e.surface).emission[c];
            absorbed += e.area * (1.0 - reflectance[i][c]) * solution.irradiance[i][c];
            escaped += e.area * solution.radiosity[i][c] * escape[i];
        }
        let err = (emitted - absorbed - escaped).abs() / emitted;
        assert!(
            err < 5e-3,
            "channel {c}: emitted {emitted}, absorbed {absorbed}, escaped {escaped} ({err:.4})"
        );
        assert!(escaped > 0.05 * emitted, "the open front lets light out");
    }
}

#[test]
fn same_result_on_one_and_two_threads() {
    let scene = radiosity::scene::builtin::cornell_box();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let options = options(
                3000,
                SolverKind::Hierarchical,
                HierarchicalOptions::default().link_error,
            );
            let solved = solve_scene(&scene, &options, Monitor::none()).unwrap();
            (
                solved.solution().radiosity.clone(),
                solved.hierarchy().unwrap().links,
                solved.solution().report.iterations,
            )
        })
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.1, two.1, "link counts");
    assert_eq!(one.2, two.2, "sweeps");
    assert!(one.0 == two.0, "radiosities differ between 1 and 2 threads");
}

#[test]
fn auto_picks_the_hierarchical_solver_for_big_meshes() {
    assert_eq!(SolverKind::Auto.resolve(2_000), SolverKind::GaussSeidel);
    assert_eq!(
        SolverKind::Auto.resolve(radiosity::solve::AUTO_DENSE_ELEMENTS + 1),
        SolverKind::Hierarchical
    );
    // And the pipeline follows: no dense matrix is made.
    let scene = radiosity::scene::builtin::cornell_box();
    let opts = options(
        radiosity::solve::AUTO_DENSE_ELEMENTS + 2_000,
        SolverKind::Auto,
        HierarchicalOptions::default().link_error,
    );
    let prepared = prepare(&scene, &opts, Monitor::none()).unwrap();
    assert_eq!(prepared.solver(), SolverKind::Hierarchical);
    assert!(prepared.form_factors().is_none());
}

#[test]
fn the_default_link_error_stays_within_its_measured_bound() {
    // A regression guard, not the target: at the default link error the worst per-surface
    // mean was measured 1.8 % from the dense solve at 2 000 elements (on a block side, whose
    // few dozen elements move by about 1 % with the visibility rays alone; see
    // BENCHMARKS.md). The target is 1 %.
    let scene = radiosity::scene::builtin::cornell_box();
    let link_error = HierarchicalOptions::default().link_error;
    let dense = solve_scene(
        &scene,
        &options(2000, SolverKind::GaussSeidel, link_error),
        Monitor::none(),
    )
    .unwrap();
    let hier = solve_scene(
        &scene,
        &options(2000, SolverKind::Hierarchical, link_error),
        Monitor::none(),
    )
    .unwrap();
    let d = surface_radiosity(dense.prepared().mesh(), &dense.solution().radiosity);
    let h = surface_radiosity(hier.prepared().mesh(), &hier.solution().radiosity);
    let mut worst: f64 = 0.0;
    for (a, b) in h.iter().zip(&d) {
        for c in 0..3 {
            worst = worst.max((a.front[c] - b.front[c]).abs() / b.front[c]);
        }
    }
    println!("worst per-surface difference at the default: {worst:.4}");
    assert!(worst < 0.03, "worst per-surface difference {worst:.4}");
    let links = hier.hierarchy().unwrap().links;
    let n = hier.prepared().mesh().len();
    assert!(links < n * n / 8, "{links} links for {n} elements");
}

fn scene_of_box(rho: f64, emission: f64) -> Scene {
    scene(&shapes::closed_box([1.0, 1.0, 1.0], rho, emission))
}

/// A closed box with a speck in it: 400 small two-sided triangles, crumpled together in a
/// 4 cm cube, all of the box's material. The white furnace still holds exactly there (every
/// point's hemisphere sees B = E / (1 − ρ)), so it checks the terminal clusters: the speck
/// is smaller than one element, so it is never split into pairs of triangles, and what its
/// triangles exchange among themselves must come back through its self-link.
#[test]
fn a_speck_smaller_than_an_element_stays_one_cluster_and_keeps_the_furnace() {
    let (rho, emission) = (0.5, 1.0);
    let mut desc = shapes::closed_box([1.0, 1.0, 1.0], rho, emission);
    let material = desc.surfaces[0].material.clone();
    let mut rng = radiosity::sampling::rng::Pcg32::new(5, 17);
    let mut point =
        |centre: [f64; 3], half: f64| centre.map(|c| c + half * (2.0 * rng.next_f64() - 1.0));
    let mut speck_area = 0.0;
    for k in 0..400 {
        let centre = point([0.5, 0.5, 0.5], 0.015);
        let corners = [
            point(centre, 0.005),
            point(centre, 0.005),
            point(centre, 0.005),
        ];
        let [a, b, c] = corners.map(glam::DVec3::from_array);
        speck_area += 0.5 * (b - a).cross(c - a).length();
        desc.surfaces.push(radiosity::scene::desc::SurfaceDesc {
            name: format!("speck_{k}"),
            material: material.clone(),
            polygon: corners.to_vec(),
            holes: Vec::new(),
            two_sided: true,
            group: None,
        });
    }
    let scene = scene(&desc);
    let solved = solve_scene(
        &scene,
        &options(300, SolverKind::Hierarchical, FINE_LINK_ERROR),
        Monitor::none(),
    )
    .unwrap();
    let report = solved.hierarchy().unwrap();
    let mesh = solved.prepared().mesh();
    // Terminal clusters hold the speck and nothing else; not quite all of it, since the
    // median splits of the cluster tree may pair a speck triangle with a wall (then it is a
    // leaf under a big cluster, unsplittable anyway).
    let total_area: f64 = mesh.elements.iter().map(|e| e.area).sum();
    let speck_fraction = 2.0 * speck_area / total_area;
    assert!(report.terminal_clusters >= 1, "{report:?}");
    assert!(
        report.terminal_area_fraction <= speck_fraction * (1.0 + 1e-9)
            && report.terminal_area_fraction > 0.95 * speck_fraction,
        "terminal area {} vs the speck's {speck_fraction}",
        report.terminal_area_fraction
    );
    // Refined pair by pair, the speck's 800 sides would add up to 800² / 2 links to those of
    // the empty box; as clusters they add links to the walls' elements.
    let empty = solve_scene(
        &scene_of_box(rho, emission),
        &options(300, SolverKind::Hierarchical, FINE_LINK_ERROR),
        Monitor::none(),
    )
    .unwrap();
    let empty_links = empty.hierarchy().unwrap().links;
    let speck_sides = 800;
    assert!(
        report.links < empty_links + speck_sides * speck_sides / 16,
        "{} links with the speck, {empty_links} without",
        report.links
    );
    let exact = emission / (1.0 - rho);
    let (mut speck_power, mut speck_area_meshed) = (0.0, 0.0);
    for (i, b) in solved.solution().radiosity.iter().enumerate() {
        let element = &mesh.elements[i];
        if element.surface.0 >= 6 {
            speck_power += b[0] * element.area;
            speck_area_meshed += element.area;
            continue;
        }
        let err = (b[0] - exact).abs() / exact;
        assert!(err < 5e-3, "wall element {i}: B = {} ({err:.2e})", b[0]);
    }
    // With median splits for the cluster tree the speck fell into many touching terminal
    // clusters, linked by point estimates, and its mean came out 12 % low (measured); as
    // one cluster of the SAH tree, what remains is the 3 % standard error (at most) of one
    // 256-ray self fraction and the noise of the cluster links' visibility rays.
    let speck_mean = speck_power / speck_area_meshed;
    let err = (speck_mean - exact).abs() / exact;
    println!("speck mean B = {speck_mean} ({err:.4})");
    assert!(err < 0.03, "speck mean B = {speck_mean} ({err:.3})");
}

/// The occluders without their list of blockers: the solver cannot cull shafts and casts
/// rays for every link.
struct RaysOnly(Occluders);

impl radiosity::accel::Visibility for RaysOnly {
    fn segment_clear(&self, from: glam::DVec3, to: glam::DVec3) -> bool {
        self.0.segment_clear(from, to)
    }
}

/// The Cornell box with its red wall made flat (its top back corner moved 3.2 mm, so that
/// the four corners lie in one plane): every wall is then one polygon, and only the blocks are
/// left as blockers for the shaft test.
fn flat_cornell_box() -> Scene {
    let mut desc: serde_json::Value =
        serde_json::from_str(include_str!("../../../scenes/cornell.json")).unwrap();
    let surfaces = desc["surfaces"].as_array_mut().unwrap();
    let red = surfaces
        .iter_mut()
        .find(|s| s["name"] == "left_wall_red")
        .unwrap();
    // p2 = p1 + p3 − p0.
    let p = |k: usize, c: usize| red["polygon"][k][c].as_f64().unwrap();
    let corner: Vec<f64> = (0..3).map(|c| p(1, c) + p(3, c) - p(0, c)).collect();
    red["polygon"][2] = serde_json::json!(corner);
    radiosity::io::scene_file::parse_scene(&desc.to_string(), "flat-cornell", "test").unwrap()
}

#[test]
fn shaft_culling_saves_rays_and_changes_nothing() {
    // Where the shaft test proves a pair clear, its rays would all have arrived, so the links
    // are the ones the rays give and the solution is identical. (One case could differ: a pair
    // none of whose sample point pairs face each other counts as half seen with rays and as
    // seen with the shaft; it did not happen here.)
    let scene = flat_cornell_box();
    let mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: 2000,
            max_element_area: None,
        },
    )
    .unwrap();
    let solve = |rays: &dyn radiosity::accel::Visibility| {
        solve_hierarchical(
            &scene,
            &mesh,
            rays,
            &HierarchicalOptions::default(),
            &SolveOptions::default(),
            0,
            Monitor::none(),
        )
        .unwrap()
    };
    let culled = solve(&Occluders::new(&scene, &mesh));
    let rays_only = solve(&RaysOnly(Occluders::new(&scene, &mesh)));
    println!(
        "rays {} with shafts, {} without; links {} and {}",
        culled.hierarchy.rays,
        rays_only.hierarchy.rays,
        culled.hierarchy.links,
        rays_only.hierarchy.links
    );
    // Measured: 26 % fewer; a regression guard well below that.
    assert!(
        (culled.hierarchy.rays as f64) < 0.85 * rays_only.hierarchy.rays as f64,
        "{} rays with shafts, {} without",
        culled.hierarchy.rays,
        rays_only.hierarchy.rays
    );
    assert_eq!(culled.hierarchy.links, rays_only.hierarchy.links);
    assert!(
        culled.radiosity == rays_only.radiosity,
        "radiosities differ"
    );
}

fn repo(path: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join(path)
}

fn load(path: &str) -> Scene {
    radiosity::io::scene_file::load_scene(&repo(path)).unwrap()
}

/// A test scene whose file repeats surfaces as coincident `NAME_twin` copies, with the copies
/// that the loader drops (`scene::duplicates`) put back: the solvers must stay stable on
/// such input even without that clean-up (scenes built through the API, or copies a hair
/// apart that no exact test catches).
fn load_with_twins(path: &str) -> Scene {
    let mut scene = load(path);
    let text = std::fs::read_to_string(repo(path)).unwrap();
    let desc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut restored = 0;
    for entry in desc["surfaces"].as_array().unwrap() {
        let name = entry["name"].as_str().unwrap();
        let Some(original) = name.strip_suffix("_twin") else {
            continue;
        };
        // Right after its original, where the file has it, so the scene is the file's.
        let at = scene
            .surfaces
            .iter()
            .position(|s| s.name == original)
            .unwrap();
        let mut twin = scene.surfaces[at].clone();
        twin.name = name.to_string();
        scene.surfaces.insert(at + 1, twin);
        restored += 1;
    }
    assert!(restored > 0, "{path} has no twins to restore");
    assert!(scene.warnings.iter().any(|w| w.contains("coincide")));
    scene
}

/// How a hierarchical solve of a scene compares with dense Gauss-Seidel on the same leaves,
/// per surface (the three channels summed, both sides of two-sided surfaces averaged).
struct Agreement {
    /// Σ_s A_s |rel_s| / Σ_s A_s, rel_s relative to the larger of the surface's dense B and a
    /// hundredth of the scene's mean (a face hidden against another has B ≈ 0).
    area_weighted: f64,
    /// The largest |rel| of a lit surface (dense B at least a tenth of the scene's mean: the
    /// relative error of a face left dark is noise) holding at least 0.5 % of the area.
    worst_big: f64,
    worst_name: String,
    /// Σ A B of the hierarchy over that of the dense solve, less 1.
    power: f64,
    hierarchy: radiosity::solve::hierarchical::HierarchyReport,
}

/// Dense Gauss-Seidel on the leaves a hierarchical solve ended with (its subdivision below
/// the mesh included), at the tests' tolerance.
fn dense_on_leaves_of(scene: &Scene, hier: &Solved) -> Vec<[f64; 3]> {
    let mesh = hier.prepared().mesh();
    let form_factors = compute_form_factors(
        scene,
        mesh,
        hier.prepared().occluders(),
        &FormFactorOptions::default(),
        Monitor::none(),
    )
    .unwrap();
    let system = radiosity::solve::System::new(scene, mesh, &form_factors);
    let options = options(0, SolverKind::GaussSeidel, 0.01).solve;
    radiosity::solve::solve(&system, &options, Monitor::none())
        .unwrap()
        .radiosity
}

fn agreement(scene: &Scene, elements: usize) -> Agreement {
    let link_error = HierarchicalOptions::default().link_error;
    let hier = solve_scene(
        scene,
        &with_subdivision(elements, SolverKind::Hierarchical, link_error),
        Monitor::none(),
    )
    .unwrap();
    let dense_radiosity = dense_on_leaves_of(scene, &hier);
    let mean = |s: &radiosity::solve::SurfaceRadiosity| {
        let front: f64 = s.front.iter().sum();
        match s.back {
            Some(back) => 0.5 * (front + back.iter().sum::<f64>()),
            None => front,
        }
    };
    let d = surface_radiosity(hier.prepared().mesh(), &dense_radiosity);
    let h = surface_radiosity(hier.prepared().mesh(), &hier.solution().radiosity);
    let total: f64 = d.iter().map(|s| s.area).sum();
    let (pd, ph): (f64, f64) = d
        .iter()
        .zip(&h)
        .map(|(a, b)| (a.area * mean(a), b.area * mean(b)))
        .fold((0.0, 0.0), |(x, y), (a, b)| (x + a, y + b));
    let floor = 0.01 * pd / total;
    let (mut weighted, mut worst_big, mut worst_name) = (0.0, 0.0f64, String::new());
    for (k, (a, b)) in d.iter().zip(&h).enumerate() {
        let rel = (mean(b) - mean(a)) / mean(a).max(floor);
        weighted += a.area * rel.abs();
        let lit = mean(a) >= 10.0 * floor;
        if lit && a.area >= 0.005 * total && rel.abs() > worst_big.abs() {
            worst_big = rel;
            worst_name = scene.surfaces[k].name.clone();
        }
    }
    let agreement = Agreement {
        area_weighted: weighted / total,
        worst_big,
        worst_name,
        power: ph / pd - 1.0,
        hierarchy: hier.hierarchy().unwrap().clone(),
    };
    println!(
        "{}: {} elements ({} before subdivision), area-weighted {:.4}, worst big surface {:+.4} ({}), power {:+.4}, {} links, max share {:.3}, {} capped",
        scene.name,
        hier.prepared().mesh().len(),
        agreement.hierarchy.first_leaves,
        agreement.area_weighted,
        agreement.worst_big,
        agreement.worst_name,
        agreement.power,
        agreement.hierarchy.links,
        agreement.hierarchy.max_power_share,
        agreement.hierarchy.capped_senders,
    );
    agreement
}

/// Asserts measured bounds (regression guards, with the measured figures in the callers).
fn assert_agrees(a: &Agreement, area_weighted: f64, worst_big: f64) {
    assert!(
        a.area_weighted < area_weighted,
        "area-weighted {:.4}",
        a.area_weighted
    );
    assert!(
        a.worst_big.abs() < worst_big,
        "{} off by {:+.4}",
        a.worst_name,
        a.worst_big
    );
}

#[test]
fn agrees_with_gauss_seidel_in_a_room_of_small_ceiling_panels() {
    let a = agreement(&load("scenes/panel-room.json"), 2000);
    // Measured at 2 046 elements: area-weighted 0.39 %, worst lit big surface −0.90 %
    // (table_top_top), power −0.23 %; no sender scaled (largest share 0.78). Before the
    // oracle judged links on their unoccluded factor: 0.78 %, −1.1 %. Since the leaf links
    // and the dense matrix both take the kernel-weighted visible fraction (formfactor::dense,
    // contour_pair) while coarse links keep their own rays: area-weighted 0.99 %, worst
    // −1.37 % (table_top_bottom), power −0.56 %; which side moved is not yet measured. With
    // the subdivision below the mesh (2 046 → 4 054 leaves; dense solved on those): 1.06 %,
    // −1.48 % (table_top_bottom), power −0.61 %.
    assert_agrees(&a, 0.012, 0.02);
}

#[test]
fn lamp_pairs_smaller_than_an_element_do_not_light_the_ceiling_through_their_backs() {
    // Each pair of 15 cm panels is one cluster. With its projected area as order-2 harmonics
    // it sent 6.25 % of its area straight up, onto the ceiling 2 cm above: measured at 4 000
    // elements, the ceiling +3.7 % and the total power +1.0 % against dense Gauss-Seidel;
    // a cluster of few normals keeps them exactly (tree::Facet).
    let a = agreement(
        &load("crates/radiosity/tests/data/lamp_pairs_room.json"),
        2000,
    );
    assert!(a.hierarchy.terminal_clusters >= 32, "{:?}", a.hierarchy);
    // Now at 2 111 elements: area-weighted 0.53 %, worst +0.84 % (wall_xw), power +0.30 %;
    // subdivided to 3 824 leaves: 0.22 %, −0.87 % (cabinet_zm), power −0.08 %.
    assert_agrees(&a, 0.009, 0.02);
    assert!(a.power.abs() < 0.006, "power {:+.4}", a.power);
}

#[test]
fn agrees_with_gauss_seidel_around_tessellated_curved_objects() {
    let a = agreement(&load("scenes/curved-room.json"), 1500);
    // Measured at 2 284 elements (the objects' 700 polygons one or two elements each):
    // area-weighted 1.29 %, worst −2.2 % (ceiling), power −0.62 %. At 12 464 elements 0.42 %
    // and −0.71 % (BENCHMARKS.md). Subdivided to 2 663 leaves: 0.86 %, −1.50 % (ceiling),
    // power −0.31 %.
    assert_agrees(&a, 0.018, 0.03);
}

#[test]
fn agrees_with_gauss_seidel_in_the_living_room() {
    // A regression guard, not the target (1 % area-weighted, 3 % per big surface): measured
    // at 4 420 elements 5.3 % area-weighted, worst lit big surface −4.5 % (Cube#442), power
    // −0.32 %. Most of the area-weighted figure is faces that the dense solve leaves almost
    // dark (B under a tenth of the scene's mean), whose relative errors are large for little
    // light: at the CLI's default 6 298 elements they made 1.65 of its 2.37 % (before the
    // oracle fix; 2.22 % after), the lit surfaces of 0.5 % of the area or more 0.25 %.
    // Subdivided to 6 842 leaves: 4.64 %, −5.15 % (Cube#442), power −0.12 %.
    let a = agreement(&load("scenes/living-room.json"), 1000);
    assert_agrees(&a, 0.07, 0.06);
}

#[test]
fn agrees_with_gauss_seidel_on_the_cornell_box_at_the_default_link_error() {
    let a = agreement(&radiosity::scene::builtin::cornell_box(), 2000);
    // Measured at 1 922 elements: area-weighted 0.29 %, worst −0.84 % (tall_side_2);
    // subdivided to 3 226 leaves: 0.33 %, −1.39 % (short_side_1).
    assert_agrees(&a, 0.006, 0.015);
}

#[test]
fn coincident_duplicates_agree_with_gauss_seidel() {
    // The panel room with every furniture polygon twice: both copies gather all the light
    // that reaches them (dense row sums up to 1.63), in the dense matrix as in the links.
    let a = agreement(
        &load_with_twins("crates/radiosity/tests/data/panel_room_doubled.json"),
        2000,
    );
    // Measured at 2 136 elements: area-weighted 0.58 %, worst −2.1 % (the table top's
    // underside, both copies), power −0.34 %; largest share 0.993, so nothing scaled.
    // Subdivided to 4 095 leaves: 0.80 %, −1.66 %, power −0.49 %; share 1.034, 8 scaled.
    assert_agrees(&a, 0.01, 0.03);
}

#[test]
fn the_loader_drops_coincident_twins_and_leaves_the_single_scene() {
    // panel_room_doubled.json is scenes/panel-room.json with every furniture polygon given
    // again as a coincident `_twin` (scenes/make-test-rooms.py): loaded, it is that room.
    let doubled = load("crates/radiosity/tests/data/panel_room_doubled.json");
    let single = load("scenes/panel-room.json");
    assert_eq!(doubled.surfaces.len(), single.surfaces.len());
    for (a, b) in doubled.surfaces.iter().zip(&single.surfaces) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.polygon.points, b.polygon.points);
        assert_eq!(a.two_sided, b.two_sided);
    }
    let warning = doubled
        .warnings
        .iter()
        .find(|w| w.contains("coincide"))
        .expect("a warning about the dropped copies");
    assert!(warning.contains("32 surfaces"), "{warning}");
    assert!(warning.contains("\"table_top_top_twin\" (a copy of \"table_top_top\")"));
    assert!(!single.warnings.iter().any(|w| w.contains("coincide")));
}

#[test]
fn dense_gauss_seidel_cannot_gain_power_on_coincident_duplicates() {
    // The doubled shelf room with its coincident copies put back: between the boards 3 cm
    // apart each copy gathers from both copies of the other board. Without the power bound
    // of `solve::power_bound` dense Gauss-Seidel diverged here ("relative residual inf
    // after 518 sweeps" at 3 000 elements).
    let scene = load_with_twins("crates/radiosity/tests/data/doubled_shelf_room.json");
    let solved = solve_scene(
        &scene,
        &options(1200, SolverKind::GaussSeidel, 0.01),
        Monitor::none(),
    )
    .unwrap();
    let report = &solved.solution().report;
    let bound = report.power_bound.expect("the bound scaled some senders");
    println!(
        "{} elements, {} sweeps, max share {:.3}, {} senders capped",
        solved.prepared().mesh().len(),
        report.iterations,
        bound.max_share,
        bound.capped_senders
    );
    assert!(bound.max_share > 1.0 && bound.capped_senders > 0);
    assert!(report.residual <= 1e-6);
    assert!(
        solved
            .solution()
            .radiosity
            .iter()
            .flatten()
            .all(|b| b.is_finite() && *b >= 0.0)
    );
}

#[test]
fn coincident_duplicates_cannot_make_the_iteration_gain_power() {
    // The doubled panel room with a shelf of two boards 3 cm apart, also twice: between the
    // boards each copy gathers from both copies of the other board (Σ_j F_ij ≈ 1.8), so with
    // ρ = 0.75 each bounce there gains power. Dense Gauss-Seidel diverges on it ("relative
    // residual inf after 518 sweeps" at 3 000 elements), and so did the hierarchy (after
    // 1 036 sweeps) before the sender scales of `hierarchy::conserve`; now it converges.
    let scene = load_with_twins("crates/radiosity/tests/data/doubled_shelf_room.json");
    let solved = solve_scene(
        &scene,
        &options(
            3000,
            SolverKind::Hierarchical,
            HierarchicalOptions::default().link_error,
        ),
        Monitor::none(),
    )
    .unwrap();
    let report = solved.hierarchy().unwrap();
    println!(
        "{} sweeps, max share {:.3}, {} senders capped",
        solved.solution().report.iterations,
        report.max_power_share,
        report.capped_senders
    );
    assert!(report.max_power_share > 1.0, "the duplicates over-share");
    assert!(report.capped_senders > 0);
    assert!(solved.solution().report.residual <= 1e-6);
    // What the surfaces absorb, Σ A (1 − ρ) G with G = (B − E)/ρ (lamps, ρ = 0, left out).
    // Coincident copies both absorb what reaches them, so this exceeds the emitted power
    // (measured 1.20 times it); the scales bound how much the reflected light can return,
    // not that double count.
    let mesh = solved.prepared().mesh();
    let reflectance = radiosity::mesh::reflectance::element_reflectances(&scene, mesh);
    let emission = radiosity::mesh::reflectance::element_emissions(&scene, mesh);
    for c in 0..3 {
        let (mut emitted, mut absorbed) = (0.0, 0.0);
        for (i, e) in mesh.elements.iter().enumerate() {
            emitted += e.area * emission[i][c];
            if reflectance[i][c] > 0.0 {
                let g = (solved.solution().radiosity[i][c] - emission[i][c]) / reflectance[i][c];
                absorbed += e.area * (1.0 - reflectance[i][c]) * g;
            }
        }
        println!("channel {c}: emitted {emitted}, absorbed {absorbed}");
        assert!(absorbed.is_finite() && absorbed < 1.3 * emitted);
    }
}

#[test]
fn halving_the_link_error_reduces_the_error_against_the_path_tracer() {
    // The Cornell box meshed coarsely (317 elements) so that the leaves' own resolution
    // matters: the subdivision below the mesh is what lets the link error reach below it.
    // The reference is the library's path tracer (reads nothing of any solution), sized for
    // 0.2 % per surface: measured 0.19 % area-weighted.
    let scene = radiosity::scene::builtin::cornell_box();
    let draft = solve_scene(
        &scene,
        &options(2000, SolverKind::GaussSeidel, 0.01),
        Monitor::none(),
    )
    .unwrap();
    let reference = radiosity::check::estimate(
        &scene,
        &draft,
        &radiosity::check::CheckOptions {
            target_relative_error: 0.002,
            ..Default::default()
        },
        Monitor::none(),
    )
    .unwrap();
    let total: f64 = scene.surfaces.iter().map(|s| s.polygon.area).sum();
    let mean = reference
        .iter()
        .zip(&scene.surfaces)
        .map(|(e, s)| e.sum * s.polygon.area)
        .sum::<f64>()
        / total;
    let error = |link_error: f64| {
        let mut opts = with_subdivision(300, SolverKind::Hierarchical, link_error);
        opts.solve.tolerance = 1e-5;
        let solved = solve_scene(&scene, &opts, Monitor::none()).unwrap();
        let report = solved.hierarchy().unwrap();
        assert!(report.leaves > report.first_leaves, "{report:?}");
        assert!(report.leaves as f64 <= 2.0 * report.first_leaves as f64);
        let surfaces = surface_radiosity(solved.prepared().mesh(), &solved.solution().radiosity);
        let weighted: f64 = surfaces
            .iter()
            .zip(&reference)
            .map(|(s, e)| {
                let b: f64 = s.front.iter().sum();
                s.area * (b - e.sum).abs() / e.sum.max(0.01 * mean)
            })
            .sum();
        let error = weighted / total;
        println!(
            "link error {link_error}: {} leaves ({} before), area-weighted {:.4}",
            report.leaves, report.first_leaves, error
        );
        error
    };
    let (coarse, default, fine) = (error(0.02), error(0.01), error(0.005));
    // Measured 0.84 %, 0.81 %, 0.51 % with 542, 582 and 595 leaves; the reference's noise
    // is shared by the three, so their differences are the solutions'. (The CLI's default
    // preset, whose shadow rounds make 912 elements of the same 300: 0.58 %, 0.47 %, 0.35 %
    // with subdivision, 0.65 %, 0.56 %, 0.52 % without; BENCHMARKS.md.)
    assert!(default < coarse, "{default:.4} vs {coarse:.4}");
    assert!(fine < 0.8 * default, "{fine:.4} vs {default:.4}");
    assert!(fine < 0.8 * coarse, "{fine:.4} vs {coarse:.4}");
}
