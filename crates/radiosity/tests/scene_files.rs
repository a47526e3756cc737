//! Scene files: validation errors that a plain parser would miss, and sidedness.

#![allow(clippy::unwrap_used)] // tests may panic on failure

use radiosity::prelude::*;
use radiosity::solve::surface_radiosity;

#[test]
fn a_material_or_camera_named_twice_is_an_error_with_its_position() {
    for json in [
        r#"{"materials": {"w": {"reflectance": 0.5},
                          "w": {"reflectance": 0.6}}, "surfaces": []}"#,
        r#"{"materials": {"w": {"reflectance": 0.5}}, "surfaces": [],
            "cameras": {"c": {"eye": [0,0,1], "target": [0,0,0], "fov_y": 40},
                        "c": {"eye": [0,0,2], "target": [0,0,0], "fov_y": 40}}}"#,
    ] {
        let err = parse_scene(json, "dup", "dup.json").unwrap_err();
        let text = err.to_string();
        assert!(
            matches!(
                err,
                Error::Parse { line: 2, .. } | Error::Parse { line: 3, .. }
            ),
            "{text}"
        );
        assert!(
            text.contains("given twice") && text.contains("dup.json"),
            "{text}"
        );
    }
}

#[test]
fn non_planar_messages_quote_the_files_own_units() {
    // A 1000 mm square with one corner lifted by 100 mm: the message speaks in mm.
    let json = r#"{"units": "mm", "materials": {"w": {"reflectance": 0.5}},
        "surfaces": [{"name": "bent", "material": "w",
                      "polygon": [[0,0,0],[1000,0,0],[1000,1000,200],[0,1000,0]]}]}"#;
    let text = parse_scene(json, "bent", "bent.json")
        .unwrap_err()
        .to_string();
    assert!(
        text.contains("surface \"bent\"") && text.contains("not planar"),
        "{text}"
    );
    // The diagonal from (0,0,0) to (1000,1000,200) is 1428 mm.
    assert!(text.contains("1428"), "the diameter in mm: {text}");
}

#[test]
fn a_two_sided_surface_reports_its_geometric_area_and_both_sides() {
    let json = r#"{"materials": {"lamp": {"reflectance": 0, "emission": [3, 2, 1]}},
        "surfaces": [{"name": "plate", "material": "lamp", "two_sided": true,
                      "polygon": [[0,0,0],[2,0,0],[2,1,0],[0,1,0]]}]}"#;
    let scene = parse_scene(json, "plate", "plate.json").unwrap();
    let options = PipelineOptions {
        mesh: MeshOptions {
            target_elements: 8,
            max_element_area: None,
        },
        ..Default::default()
    };
    let solved = solve_scene(&scene, &options, Monitor::none()).unwrap();
    let per_surface = surface_radiosity(solved.prepared().mesh(), &solved.solution().radiosity);
    assert!((per_surface[0].area - 2.0).abs() < 1e-12);
    assert_eq!(per_surface[0].front, [3.0, 2.0, 1.0]);
    assert_eq!(per_surface[0].back, Some([3.0, 2.0, 1.0]));
}
