//! docs/method.md's vertex rules, and the rendered image's radiance.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

mod common;

use glam::DVec3;
use radiosity::mesh::{Mesh, MeshOptions, VertexId};
use radiosity::scene::desc::SceneDesc;
use radiosity::shade::vertex_radiosity;

/// A 1 m square meshed into an n × n grid of quads.
fn square_grid(n: usize) -> Mesh {
    let desc: SceneDesc = serde_json::from_str(
        r#"{"materials": {"m": {"reflectance": 0.5}},
            "surfaces": [{"name": "s", "material": "m",
                          "polygon": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]]}]}"#,
    )
    .unwrap();
    let mesh = Mesh::build(
        &common::scene(&desc),
        &MeshOptions {
            target_elements: n * n,
            max_element_area: None,
        },
    )
    .unwrap();
    assert_eq!(mesh.len(), n * n);
    mesh
}

fn vertex_at(mesh: &Mesh, x: f64, y: f64) -> VertexId {
    let p = DVec3::new(x, y, 0.0);
    VertexId(
        mesh.vertices
            .iter()
            .position(|v| v.distance(p) < 1e-12)
            .unwrap() as u32,
    )
}

fn element_at(mesh: &Mesh, x: f64, y: f64) -> usize {
    let p = DVec3::new(x, y, 0.0);
    (0..mesh.len())
        .find(|&e| mesh.elements[e].centroid.distance(p) < 1e-9)
        .unwrap()
}

#[test]
fn worked_example_of_the_notes_on_a_two_by_two_grid() {
    // Elements 1, 2 along the boundary y = 0 and 3, 4 behind them; e is the centre vertex.
    let mesh = square_grid(2);
    let (b1, b2, b3, b4) = (8.0, 4.0, 2.0, 1.0);
    let mut b = vec![[0.0; 3]; 4];
    b[element_at(&mesh, 0.25, 0.25)] = [b1; 3];
    b[element_at(&mesh, 0.75, 0.25)] = [b2; 3];
    b[element_at(&mesh, 0.25, 0.75)] = [b3; 3];
    b[element_at(&mesh, 0.75, 0.75)] = [b4; 3];
    let v = vertex_radiosity(&mesh, &b);
    let centre = v[vertex_at(&mesh, 0.5, 0.5).0 as usize][0];
    assert_eq!(centre, (b1 + b2 + b3 + b4) / 4.0);
    let boundary = v[vertex_at(&mesh, 0.5, 0.0).0 as usize][0];
    assert_eq!(boundary, (3.0 * b1 + 3.0 * b2 - b3 - b4) / 4.0);
    // A corner has one element: (B_c + B_e)/2 = B_1.
    let corner = v[vertex_at(&mesh, 0.0, 0.0).0 as usize][0];
    assert_eq!(corner, 2.0 * b1 - centre);
}

#[test]
fn boundary_vertices_use_the_interior_vertex_straight_behind_them() {
    let mesh = square_grid(4);
    let b: Vec<[f64; 3]> = (0..mesh.len())
        .map(|e| [1.0 + e as f64, 2.0 * e as f64, 0.5])
        .collect();
    let v = vertex_radiosity(&mesh, &b);
    let at = |x: f64, y: f64| element_at(&mesh, x, y);
    // Interior vertex (0.5, 0.25): the plain average of its four elements.
    let around = [
        at(0.375, 0.125),
        at(0.625, 0.125),
        at(0.375, 0.375),
        at(0.625, 0.375),
    ];
    for c in 0..3 {
        let mean = around.iter().map(|&e| b[e][c]).sum::<f64>() / 4.0;
        assert!((v[vertex_at(&mesh, 0.5, 0.25).0 as usize][c] - mean).abs() < 1e-12);
        // Boundary vertex (0.5, 0): elements (0.375, 0.125) and (0.625, 0.125) at the
        // boundary, the two behind them, and v_I = (0.5, 0.25).
        let expected =
            (3.0 * b[around[0]][c] + 3.0 * b[around[1]][c] - b[around[2]][c] - b[around[3]][c])
                / 4.0;
        let got = v[vertex_at(&mesh, 0.5, 0.0).0 as usize][c];
        assert!(
            (got - expected.max(0.0)).abs() < 1e-12,
            "channel {c}: {got} vs {expected}"
        );
    }
}

#[test]
fn extrapolated_vertex_values_are_clamped_at_zero() {
    let mesh = square_grid(2);
    let mut b = vec![[0.0; 3]; 4];
    b[element_at(&mesh, 0.25, 0.75)] = [10.0; 3];
    b[element_at(&mesh, 0.75, 0.75)] = [10.0; 3];
    let v = vertex_radiosity(&mesh, &b);
    // (3·0 + 3·0 − 10 − 10)/4 < 0, so 0.
    assert_eq!(v[vertex_at(&mesh, 0.5, 0.0).0 as usize], [0.0; 3]);
}

#[test]
fn rendered_radiance_of_a_uniform_furnace_is_b_over_pi() {
    // Inside the white furnace every surface has B = 2 W/m², so every pixel sees L = 2/π.
    let scene = radiosity::scene::builtin::builtin_scene("furnace")
        .unwrap()
        .unwrap();
    use radiosity::prelude::*;
    let options = PipelineOptions {
        mesh: MeshOptions {
            target_elements: 300,
            max_element_area: None,
        },
        solve: SolveOptions {
            tolerance: 1e-8,
            ..Default::default()
        },
        ..Default::default()
    };
    let solved = solve_scene(&scene, &options, Monitor::none()).unwrap();
    for shading in [Shading::Smooth, Shading::Flat] {
        let image = solved
            .render(
                &scene.camera(None).unwrap(),
                &RenderOptions {
                    width: 24,
                    height: 24,
                    samples_per_pixel: 4,
                    shading,
                    seed: 1,
                    final_gather: None,
                },
                Monitor::none(),
            )
            .unwrap();
        let expected = 2.0 / std::f64::consts::PI;
        for p in &image.pixels {
            for c in 0..3 {
                assert!(
                    (f64::from(p[c]) - expected).abs() < 5e-3 * expected,
                    "{shading:?}: {p:?}"
                );
            }
        }
    }
}
