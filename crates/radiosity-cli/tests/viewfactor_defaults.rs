//! `radiosity viewfactors` at its default settings meets its stated accuracy: within 0.1 % of
//! the closed form for an unoccluded pair
//! (`crates/radiosity/tests/data/reference/closed_forms.csv`).

#![allow(clippy::unwrap_used)] // tests may panic on failure

mod common;

use common::Scratch;
use std::process::Command;

fn view_factor_a_to_b(scene_json: &str, tag: &str) -> f64 {
    let dir = Scratch::new(&format!("vf-defaults-{tag}"));
    let scene = dir.path("pair.json");
    std::fs::write(&scene, scene_json).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_radiosity"))
        .args(["viewfactors", "--format", "json", "-q"])
        .arg(&scene)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    doc["matrix"][0][1].as_f64().unwrap()
}

#[test]
fn opposed_and_perpendicular_unit_squares_at_the_default_settings() {
    let opposed = r#"{"materials": {"g": {"reflectance": 0.5}}, "surfaces": [
        {"name": "a", "material": "g", "polygon": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]]},
        {"name": "b", "material": "g", "polygon": [[0,0,1],[0,1,1],[1,1,1],[1,0,1]]}]}"#;
    let perpendicular = r#"{"materials": {"g": {"reflectance": 0.5}}, "surfaces": [
        {"name": "a", "material": "g", "polygon": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]]},
        {"name": "b", "material": "g", "polygon": [[0,0,0],[0,0,1],[1,0,1],[1,0,0]]}]}"#;
    for (json, exact, tag) in [
        (opposed, 0.199824895698387, "opposed"),
        (perpendicular, 0.200043776075403, "perpendicular"),
    ] {
        let f = view_factor_a_to_b(json, tag);
        let err = (f - exact).abs() / exact;
        assert!(err < 1e-3, "{tag}: F = {f} vs {exact} ({err:.1e})");
    }
}
