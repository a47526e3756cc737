//! Meshing: areas are preserved, element counts follow the target, no T-vertices.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

mod common;

use radiosity::mesh::{Mesh, MeshOptions, Side};
use radiosity::scene::desc::SceneDesc;
use std::collections::HashMap;

/// Every edge of every element: shared by at most two elements of its sheet, and no vertex of
/// the same piece lies strictly inside it (a T-vertex). A piece is a set of elements joined
/// by shared vertices: a surface split at a contact line has two pieces on purpose, whose
/// vertices along the line are distinct because radiosity jumps there.
fn assert_conforming(mesh: &Mesh) {
    for ids in &mesh.surface_elements {
        for side in [Side::Front, Side::Back] {
            let sheet: Vec<_> = ids
                .iter()
                .filter(|e| mesh.element(**e).side == side)
                .collect();
            for piece in pieces(mesh, &sheet) {
                assert_piece_conforming(mesh, &piece);
            }
        }
    }
}

/// The elements of `sheet` grouped by shared vertices (union-find over vertex ids).
fn pieces(
    mesh: &Mesh,
    sheet: &[&radiosity::mesh::ElementId],
) -> Vec<Vec<radiosity::mesh::ElementId>> {
    let mut parent: Vec<usize> = (0..sheet.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut owner: HashMap<u32, usize> = HashMap::new();
    for (k, e) in sheet.iter().enumerate() {
        for v in mesh.element(**e).corners() {
            if let Some(&other) = owner.get(&v.0) {
                let (a, b) = (root(&mut parent, k), root(&mut parent, other));
                parent[a] = b;
            } else {
                owner.insert(v.0, k);
            }
        }
    }
    let mut groups: HashMap<usize, Vec<radiosity::mesh::ElementId>> = HashMap::new();
    for (k, e) in sheet.iter().enumerate() {
        let r = root(&mut parent, k);
        groups.entry(r).or_default().push(**e);
    }
    groups.into_values().collect()
}

fn assert_piece_conforming(mesh: &Mesh, sheet: &[radiosity::mesh::ElementId]) {
    let mut uses: HashMap<(u32, u32), u32> = HashMap::new();
    let mut vertices = Vec::new();
    for e in sheet {
        let corners = mesh.element(*e).corners();
        for k in 0..corners.len() {
            let (a, b) = (corners[k].0, corners[(k + 1) % corners.len()].0);
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
            vertices.push(a);
        }
    }
    vertices.sort_unstable();
    vertices.dedup();
    for (&(a, b), &count) in &uses {
        assert!(count <= 2, "edge used {count} times");
        let (pa, pb) = (mesh.vertices[a as usize], mesh.vertices[b as usize]);
        for &v in &vertices {
            if v == a || v == b {
                continue;
            }
            let p = mesh.vertices[v as usize];
            let t = (p - pa).dot(pb - pa) / (pb - pa).length_squared();
            let off = (pa + (pb - pa) * t).distance(p);
            assert!(
                !(t > 1e-9 && t < 1.0 - 1e-9 && off < 1e-9 * mesh.scale),
                "T-vertex {v} on edge {a}-{b}"
            );
        }
    }
}

#[test]
fn cornell_box_mesh_preserves_area_and_follows_the_target() {
    let scene = radiosity::scene::builtin::cornell_box();
    for target in [100, 1000, 4000] {
        let mesh = Mesh::build(
            &scene,
            &MeshOptions {
                target_elements: target,
                max_element_area: None,
            },
        )
        .unwrap();
        // The measured red wall is twisted by 0.8 mm: its grid cells follow the bilinear patch
        // through its corners, whose area differs from the polygon's two triangles by about
        // 1e-6 relative. Every planar surface matches to rounding.
        let area: f64 = mesh.elements.iter().map(|e| e.area).sum();
        assert!(
            (area - scene.total_area()).abs() < 1e-5 * area,
            "{area} vs {}",
            scene.total_area()
        );
        let n = mesh.len() as f64;
        assert!(
            n > 0.7 * target as f64 && n < 1.5 * target as f64,
            "target {target}: {n} elements"
        );
        for (s, ids) in mesh.surface_elements.iter().enumerate() {
            let sum: f64 = ids.iter().map(|e| mesh.element(*e).area).sum();
            let planar = scene.surfaces[s].polygon.max_plane_deviation < 1e-9;
            let tolerance = if planar { 1e-9 } else { 1e-5 };
            assert!(
                (sum - scene.surfaces[s].polygon.area).abs() < tolerance * sum,
                "{}",
                scene.surfaces[s].name
            );
        }
        if target <= 1000 {
            assert_conforming(&mesh);
        }
    }
}

#[test]
fn maximum_element_area_is_honoured() {
    let scene = radiosity::scene::builtin::cornell_box();
    let mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: 10,
            max_element_area: Some(0.002),
        },
    )
    .unwrap();
    // The cap holds for the mean cell of each grid; cells of a trapezoid (the Cornell floor
    // tapers by 0.6 %) differ by its taper, so allow 1 %.
    let largest = mesh.elements.iter().map(|e| e.area).fold(0.0, f64::max);
    assert!(largest <= 0.002 * 1.01, "largest element {largest} m²");
    // And a polygon meshed by subdivision (a square with a hole) honours it too.
    let json = r#"{"materials": {"m": {"reflectance": 0.5}},
        "surfaces": [{"name": "frame", "material": "m",
                      "polygon": [[0,0,0],[2,0,0],[2,2,0],[0,2,0]],
                      "holes": [[[0.5,0.5,0],[0.5,1.5,0],[1.5,1.5,0],[1.5,0.5,0]]]}]}"#;
    let framed = radiosity::io::scene_file::parse_scene(json, "f", "f.json").unwrap();
    let mesh = Mesh::build(
        &framed,
        &MeshOptions {
            target_elements: 1,
            max_element_area: Some(0.05),
        },
    )
    .unwrap();
    let largest = mesh.elements.iter().map(|e| e.area).fold(0.0, f64::max);
    assert!(
        largest <= 0.05 * (1.0 + 1e-9),
        "largest element {largest} m²"
    );
}

#[test]
fn polygons_with_holes_and_concave_outlines_mesh_conformingly() {
    let desc: SceneDesc = serde_json::from_str(
        r#"{"materials": {"m": {"reflectance": 0.5}},
            "surfaces": [
              {"name": "frame", "material": "m",
               "polygon": [[0,0,0],[2,0,0],[2,2,0],[0,2,0]],
               "holes": [[[0.5,0.5,0],[0.5,1.5,0],[1.5,1.5,0],[1.5,0.5,0]]]},
              {"name": "ell", "material": "m", "two_sided": true,
               "polygon": [[0,0,1],[2,0,1],[2,1,1],[1,1,1],[1,2,1],[0,2,1]]}]}"#,
    )
    .unwrap();
    let scene = common::scene(&desc);
    let mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: 300,
            max_element_area: None,
        },
    )
    .unwrap();
    assert_conforming(&mesh);
    let frame: f64 = mesh.surface_elements[0]
        .iter()
        .map(|e| mesh.element(*e).area)
        .sum();
    assert!((frame - 3.0).abs() < 1e-9);
    // The two-sided L has a front and a back sheet of 3 m² each, with opposite normals.
    let ell = &mesh.surface_elements[1];
    let front: f64 = ell
        .iter()
        .filter(|e| mesh.element(**e).side == Side::Front)
        .map(|e| mesh.element(*e).area)
        .sum();
    let back: f64 = ell
        .iter()
        .filter(|e| mesh.element(**e).side == Side::Back)
        .map(|e| mesh.element(*e).area)
        .sum();
    assert!((front - 3.0).abs() < 1e-9 && (back - 3.0).abs() < 1e-9);
    for e in ell.iter().map(|e| mesh.element(*e)) {
        let expected = if e.side == Side::Front { 1.0 } else { -1.0 };
        assert!((e.normal.z - expected).abs() < 1e-12);
    }
}

#[test]
fn same_seed_gives_bit_identical_form_factors_on_one_and_two_threads() {
    use radiosity::prelude::*;
    let scene = radiosity::scene::builtin::cornell_box();
    let mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: 300,
            max_element_area: None,
        },
    )
    .unwrap();
    let rays = RayCaster::new(&mesh);
    let run = |threads: usize, estimator: Estimator| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let options = FormFactorOptions {
                estimator,
                seed: 7,
                ..Default::default()
            };
            compute_form_factors(&scene, &mesh, &rays, &options, Monitor::none()).unwrap()
        })
    };
    for estimator in [Estimator::Contour, Estimator::MonteCarlo] {
        let (one, two) = (run(1, estimator), run(2, estimator));
        for i in 0..one.len() {
            let same = one
                .row(i)
                .iter()
                .zip(two.row(i))
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(
                same,
                "{estimator:?}: row {i} differs between 1 and 2 threads"
            );
        }
    }
    // A different seed changes the sampled visibility (the blocks cast shadows).
    let other = {
        let options = FormFactorOptions {
            seed: 8,
            ..Default::default()
        };
        compute_form_factors(&scene, &mesh, &rays, &options, Monitor::none()).unwrap()
    };
    let first = run(1, Estimator::Contour);
    assert!((0..first.len()).any(|i| first.row(i) != other.row(i)));
}
