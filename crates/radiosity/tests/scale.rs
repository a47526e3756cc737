//! Scale and extent: the solution of a scene does not depend on its unit or on what else lies
//! far away (issue 16, item 1). The radiosity equation B = E + ρFB is scale-free: form
//! factors are ratios of lengths, and an exitance given in W/m² stays the same when every
//! length is multiplied by s. So the same box solved at any scale must give the same
//! radiosity per surface; before the tolerances became local it was 23 % off at 1 pm and all
//! zeros at 1e-30 m. A speck far away must not change the box either: it grew the scene's
//! diagonal, and with it every epsilon, until a lamp 1 cm below the ceiling fell inside them
//! (a speck 1 km away: ceiling +23 %; 1e11 m away: every wall 0).
//!
//! Tolerance: 0.1 %, as the issue asks. Solves at different scales mesh and sample alike (the
//! same seeds, the same element areas relative to the scene), so only rounding differs; the
//! element size is fixed, so a speck does not change the box's mesh either.

#![allow(clippy::unwrap_used)]

use radiosity::prelude::*;
use radiosity::scene::desc::SceneDesc;

/// The lit box: 1 m, a down-facing lamp 1 cm below the ceiling, a table.
fn lit_box() -> SceneDesc {
    serde_json::from_str(include_str!("data/scale/lit_box.json")).unwrap()
}

fn scaled(mut desc: SceneDesc, s: f64) -> SceneDesc {
    for surface in &mut desc.surfaces {
        let mut value = serde_json::to_value(&*surface).unwrap();
        let polygon = value["polygon"].as_array_mut().unwrap();
        for p in polygon {
            for c in p.as_array_mut().unwrap() {
                *c = serde_json::json!(c.as_f64().unwrap() * s);
            }
        }
        *surface = serde_json::from_value(value).unwrap();
    }
    desc
}

fn with_speck(mut desc: SceneDesc, distance: f64) -> SceneDesc {
    desc.surfaces.push(
        serde_json::from_value(serde_json::json!({
            "name": "speck", "material": "white",
            "polygon": [[distance, 0, 0], [distance + 0.01, 0, 0], [distance, 0.01, 0]]
        }))
        .unwrap(),
    );
    desc
}

/// Per surface (by name): the front's green radiosity, with elements of at most 0.02 m²
/// times `s²`: the element size is fixed, so that a speck's area, which enters the element
/// target, does not change the box's mesh (it did by one element, which moved the solution
/// by its sampling noise, 0.05 to 0.12 %).
fn solve(desc: &SceneDesc, s: f64) -> Vec<(String, f64)> {
    let scene = Scene::from_desc(desc, "box", "lit box").unwrap();
    let options = PipelineOptions {
        mesh: MeshOptions {
            // The target alone would make elements of 0.03 m²: the cap decides.
            target_elements: 200,
            max_element_area: Some(0.02 * s * s),
        },
        ..Default::default()
    };
    let solved = solve_scene(&scene, &options, Monitor::none()).unwrap();
    let mesh = solved.prepared().mesh();
    radiosity::solve::surface_radiosity(mesh, &solved.solution().radiosity)
        .iter()
        .zip(&scene.surfaces)
        .map(|(r, s)| (s.name.clone(), r.front[1]))
        .collect()
}

/// The largest relative difference over the surfaces both solutions have.
fn worst(reference: &[(String, f64)], other: &[(String, f64)]) -> (f64, String) {
    let mut worst = (0.0, String::new());
    for (name, b) in reference {
        let Some((_, o)) = other.iter().find(|(n, _)| n == name) else {
            panic!("surface {name} is missing");
        };
        let d = (o / b - 1.0).abs();
        if d > worst.0 || !d.is_finite() {
            worst = (d, name.clone());
        }
    }
    worst
}

#[test]
fn the_same_box_at_any_scale_has_the_same_radiosity() {
    let reference = solve(&lit_box(), 1.0);
    // Lit: the lamp's 0.4 W (0.04 m² at 10 W/m²) reach the floor below, a little over a
    // fifth of it directly, so about 0.1 W/m² with the walls' light; a solve that lost the
    // lamp would give zeros.
    let floor = reference.iter().find(|(n, _)| n == "floor").unwrap().1;
    assert!(floor > 0.05, "floor {floor} W/m²");
    for s in [1e-30, 1e-12, 1e-6, 1e-3, 1e3, 1e6, 1e12, 1e30] {
        let (d, name) = worst(&reference, &solve(&scaled(lit_box(), s), s));
        assert!(d < 1e-3, "scale {s}: {name} off by {:.3} %", 100.0 * d);
    }
}

#[test]
fn a_speck_far_away_changes_no_other_surface() {
    let reference = solve(&lit_box(), 1.0);
    for distance in [1e3, 1e6, 1e11] {
        let (d, name) = worst(&reference, &solve(&with_speck(lit_box(), distance), 1.0));
        assert!(
            d < 1e-3,
            "speck at {distance} m: {name} off by {:.3} %",
            100.0 * d
        );
    }
}
