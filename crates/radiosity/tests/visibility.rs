//! The BVH ray caster agrees with the brute-force one.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

use glam::DVec3;
use radiosity::accel::{
    BruteForce, Occluders, RayCaster, RayQuery, Visibility, intersect_triangle,
};
use radiosity::mesh::{Mesh, MeshOptions};
use radiosity::sampling::rng::Pcg32;

#[test]
fn bvh_agrees_with_brute_force_on_random_rays_in_the_cornell_box() {
    let scene = radiosity::scene::builtin::cornell_box();
    let mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: 400,
            max_element_area: None,
        },
    )
    .unwrap();
    let bvh = RayCaster::new(&mesh);
    let brute = BruteForce::new(&mesh);
    let (lo, hi) = scene.bounds();
    let mut rng = Pcg32::new(42, 0);
    let mut point = || {
        // Points in a box a little larger than the scene, so rays also start outside it.
        let u = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64());
        lo - (hi - lo) * 0.1 + (hi - lo) * 1.2 * u
    };
    let triangles: Vec<[DVec3; 3]> = mesh
        .triangles
        .iter()
        .map(|t| t.vertices.map(|v| mesh.vertices[v.0 as usize]))
        .collect();
    let (mut blocked, mut hits, mut borderline) = (0, 0, 0);
    for _ in 0..20_000 {
        let (a, b) = (point(), point());
        let clear = brute.segment_clear(a, b);
        // A hit within f32 rounding of a trimmed end may fall either way in f32 traversal.
        let length = a.distance(b);
        let (trim_a, trim_b) = (mesh.lift_at(a), mesh.lift_at(b));
        let near_an_end = triangles.iter().any(|tri| {
            intersect_triangle(a, (b - a) / length, tri)
                .is_some_and(|t| (t - trim_a).abs() < 1e-6 || (t - (length - trim_b)).abs() < 1e-6)
        });
        if near_an_end {
            borderline += 1;
        } else {
            assert_eq!(bvh.segment_clear(a, b), clear, "segment {a:?} -> {b:?}");
        }
        blocked += usize::from(!clear);
        let d = (b - a).normalize();
        let expected = brute.closest_hit(a, d);
        let got = bvh.closest_hit(a, d);
        match (expected, got) {
            (None, None) => {}
            (Some(e), Some(g)) => {
                hits += 1;
                // f32 traversal against f64 reference: the distance agrees to f32 precision.
                assert!((e.t - g.t).abs() < 1e-5, "t {} vs {}", e.t, g.t);
                // The same triangle, unless the ray hits where two triangles meet.
                if e.triangle != g.triangle {
                    let p = a + d * e.t;
                    let tri = mesh.triangles[g.triangle as usize]
                        .vertices
                        .map(|v| mesh.vertices[v.0 as usize]);
                    let on_edge = (0..3).any(|k| {
                        let (u, v) = (tri[k], tri[(k + 1) % 3]);
                        let s = ((p - u).dot(v - u) / (v - u).length_squared()).clamp(0.0, 1.0);
                        (u + (v - u) * s).distance(p) < 1e-5
                    });
                    assert!(
                        on_edge,
                        "different triangles hit away from an edge at {p:?}"
                    );
                }
            }
            (e, g) => panic!("brute force {e:?}, bvh {g:?} for {a:?} along {d:?}"),
        }
    }
    // The test is only meaningful if both outcomes occur often.
    assert!(
        blocked > 2_000 && blocked < 18_000,
        "{blocked} of 20000 blocked"
    );
    assert!(hits > 10_000, "{hits} hits");
    assert!(borderline < 20, "{borderline} borderline segments");
}

#[test]
fn input_polygon_occluders_block_exactly_what_the_mesh_blocks() {
    // Form factors trace against the scene's polygons instead of the mesh: between points on
    // elements, both must agree.
    let scene = radiosity::scene::builtin::cornell_box();
    let mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: 600,
            max_element_area: None,
        },
    )
    .unwrap();
    let occluders = Occluders::new(&scene, &mesh);
    assert!(
        occluders.len() < mesh.triangles.len() / 4,
        "{} occluder triangles",
        occluders.len()
    );
    let brute = BruteForce::new(&mesh);
    let mut rng = Pcg32::new(5, 0);
    let n = mesh.len() as u32;
    let mut blocked = 0;
    for _ in 0..20_000 {
        let (i, j) = (rng.below(n), rng.below(n));
        let (a, na) = radiosity::mesh::sample::uniform_point(
            &mesh,
            radiosity::mesh::ElementId(i),
            rng.next_f64(),
            rng.next_f64(),
        );
        let (b, nb) = radiosity::mesh::sample::uniform_point(
            &mesh,
            radiosity::mesh::ElementId(j),
            rng.next_f64(),
            rng.next_f64(),
        );
        // Segments (nearly) in the plane of an end point carry no light (cos θ ≈ 0), and there
        // f32 and f64 may round either way: between two surfaces in one plane, or along the
        // twisted red wall, whose elements see each other at grazing angles only. The trimmed
        // end lies 1e-5 of the scene (about 10 µm) along the segment from its surface, so
        // at cos θ it is 10 µm·cos θ off the plane, while the BVH's f32 coordinates round by
        // about 0.1 µm: below cos θ ≈ 1e-2 the two casters may disagree. (1e-3 passed by luck
        // of the sample until the floor was split at its contact lines; a floor point 0.6 mm
        // from the red wall, aiming up along it at cos θ = 1.04e-3, then disagreed.)
        let d = (b - a).normalize();
        let same_surface = mesh.elements[i as usize].surface == mesh.elements[j as usize].surface;
        if same_surface || na.dot(d).abs() < 1e-2 || nb.dot(d).abs() < 1e-2 {
            continue;
        }
        let clear = brute.segment_clear(a, b);
        blocked += usize::from(!clear);
        assert_eq!(occluders.segment_clear(a, b), clear, "{a:?} -> {b:?}");
        // The exported f32 ray (what the Embree comparison casts) traces the same way.
        let ray = occluders.segment_ray(a, b);
        assert_eq!(ray.is_none_or(|r| occluders.ray_clear(&r)), clear);
    }
    assert!(blocked > 4_000, "{blocked} of 20000 blocked");
}

/// A speck far away (1e11 m from a 1 m box) changes nothing inside the box: the casters keep
/// their precision about the surfaces' area-weighted median centroid, and their trims are
/// local.
#[test]
fn a_far_away_speck_changes_no_segment_inside_the_scene() {
    let mut desc: radiosity::scene::desc::SceneDesc =
        serde_json::from_str(include_str!("data/scale/lit_box.json")).unwrap();
    let near = radiosity::scene::Scene::from_desc(&desc, "box", "lit box").unwrap();
    desc.surfaces.push(
        serde_json::from_value(serde_json::json!({
            "name": "speck", "material": "white",
            "polygon": [[1e11, 0, 0], [1e11 + 0.01, 0, 0], [1e11, 0.01, 0]]
        }))
        .unwrap(),
    );
    let far = radiosity::scene::Scene::from_desc(&desc, "box", "lit box").unwrap();
    let options = MeshOptions {
        target_elements: 300,
        max_element_area: None,
    };
    let (near_mesh, far_mesh) = (
        Mesh::build(&near, &options).unwrap(),
        Mesh::build(&far, &options).unwrap(),
    );
    assert_eq!(near_mesh.len() + 1, far_mesh.len());
    let (a, b) = (
        Occluders::new(&near, &near_mesh),
        Occluders::new(&far, &far_mesh),
    );
    let (ra, rb) = (RayCaster::new(&near_mesh), RayCaster::new(&far_mesh));
    let mut rng = Pcg32::new(9, 0);
    let mut point = || DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 0.98 + 0.01;
    let (mut blocked, mut differ, mut hits_differ) = (0, 0, 0);
    for _ in 0..20_000 {
        let (p, q) = (point(), point());
        let clear = a.segment_clear(p, q);
        blocked += usize::from(!clear);
        differ += usize::from(clear != b.segment_clear(p, q));
        let d = (q - p).normalize();
        let (h, k) = (ra.closest_hit(p, d), rb.closest_hit(p, d));
        hits_differ += usize::from(match (h, k) {
            (Some(h), Some(k)) => (h.t - k.t).abs() > 1e-5,
            (h, k) => h.is_some() != k.is_some(),
        });
    }
    assert!(
        blocked > 500,
        "{blocked} of 20000 blocked: the test sees no blocker"
    );
    assert_eq!(differ, 0, "{differ} of 20000 segments changed by the speck");
    assert_eq!(
        hits_differ, 0,
        "{hits_differ} of 20000 closest hits changed"
    );
}
