//! The same scene written as JSON, OBJ/MTL and glTF solves to the same per-surface radiosity.
//!
//! The Cornell box of scenes/cornell.json is written three ways with each quad as two
//! triangles (glTF has only triangles, and identical geometry gives identical meshes), in mm
//! for JSON and OBJ and in metres for glTF; emission as exitance E in JSON and as radiance
//! E/π in OBJ (`Ke`) and glTF (`emissiveFactor` × `KHR_materials_emissive_strength`).

#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // tests may panic on failure

mod common;

use common::base64;
use radiosity::prelude::*;
use radiosity::scene::desc::SceneDesc;
use radiosity::solve::surface_radiosity;
use serde_json::json;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn cornell_desc() -> SceneDesc {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/cornell.json"
    ))
    .unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Each surface's polygon as two triangles (fan from the first vertex).
fn triangles(polygon: &[[f64; 3]]) -> Vec<[[f64; 3]; 3]> {
    (1..polygon.len() - 1)
        .map(|k| [polygon[0], polygon[k], polygon[k + 1]])
        .collect()
}

fn write_json(desc: &SceneDesc, dir: &Path) -> PathBuf {
    let mut surfaces = Vec::new();
    for s in &desc.surfaces {
        for (k, t) in triangles(&s.polygon).into_iter().enumerate() {
            surfaces.push(
                json!({"name": format!("{}#{k}", s.name), "material": s.material, "polygon": t}),
            );
        }
    }
    let doc = json!({"units": "mm", "materials": desc.materials, "surfaces": surfaces});
    let path = dir.join("cornell-triangles.json");
    std::fs::write(&path, serde_json::to_string(&doc).unwrap()).unwrap();
    path
}

fn write_obj(desc: &SceneDesc, dir: &Path) -> PathBuf {
    let mut mtl = String::new();
    for (name, m) in &desc.materials {
        let rho = m.reflectance.map(|r| r.rgb()).unwrap_or([0.0; 3]);
        let e = m.emission.map(|e| e.rgb()).unwrap_or([0.0; 3]);
        let l = e.map(|e| e / std::f64::consts::PI);
        let _ = writeln!(
            mtl,
            "newmtl {name}\nKd {} {} {}\nKe {} {} {}\n",
            rho[0], rho[1], rho[2], l[0], l[1], l[2]
        );
    }
    std::fs::write(dir.join("cornell.mtl"), mtl).unwrap();
    let mut obj = String::from("mtllib cornell.mtl\n");
    let mut next = 1;
    for s in &desc.surfaces {
        let _ = writeln!(obj, "o {}\nusemtl {}", s.name, s.material);
        for t in triangles(&s.polygon) {
            for p in t {
                let _ = writeln!(obj, "v {} {} {}", p[0], p[1], p[2]);
            }
            let _ = writeln!(obj, "f {} {} {}", next, next + 1, next + 2);
            next += 3;
        }
    }
    let path = dir.join("cornell.obj");
    std::fs::write(&path, obj).unwrap();
    path
}

fn write_gltf(desc: &SceneDesc, dir: &Path) -> PathBuf {
    let names: Vec<&String> = desc.materials.keys().collect();
    let materials: Vec<_> = desc
        .materials
        .iter()
        .map(|(name, m)| {
            let rho = m.reflectance.map(|r| r.rgb()).unwrap_or([0.0; 3]);
            let l = m.emission.map(|e| e.rgb()).unwrap_or([0.0; 3]).map(|e| e / std::f64::consts::PI);
            let strength = l.iter().copied().fold(1.0, f64::max);
            json!({
                "name": name,
                "pbrMetallicRoughness": {"baseColorFactor": [rho[0], rho[1], rho[2], 1.0], "metallicFactor": 0.0},
                "emissiveFactor": l.map(|v| v / strength),
                "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": strength}}
            })
        })
        .collect();
    let mut bin: Vec<u8> = Vec::new();
    let (mut accessors, mut views, mut meshes, mut nodes) = (vec![], vec![], vec![], vec![]);
    for (index, s) in desc.surfaces.iter().enumerate() {
        let tris = triangles(&s.polygon);
        let offset = bin.len();
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for t in &tris {
            for p in t {
                for c in 0..3 {
                    let metres = p[c] * 0.001;
                    lo[c] = lo[c].min(f64::from(metres as f32));
                    hi[c] = hi[c].max(f64::from(metres as f32));
                    bin.extend_from_slice(&(metres as f32).to_le_bytes());
                }
            }
        }
        views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": bin.len() - offset}));
        accessors.push(json!({"bufferView": index, "componentType": 5126, "count": tris.len() * 3, "type": "VEC3", "min": lo, "max": hi}));
        let material = names.iter().position(|n| **n == s.material).unwrap();
        meshes.push(
            json!({"primitives": [{"attributes": {"POSITION": index}, "material": material}]}),
        );
        nodes.push(json!({"name": s.name, "mesh": index}));
    }
    let doc = json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes, "meshes": meshes, "materials": materials,
        "accessors": accessors, "bufferViews": views,
        "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(&bin))}],
    });
    let path = dir.join("cornell.gltf");
    std::fs::write(&path, serde_json::to_string(&doc).unwrap()).unwrap();
    path
}

/// Per-surface radiosity, summed over each original surface's two triangles (area-weighted).
fn solve_by_surface(scene: &Scene) -> BTreeMap<String, (f64, [f64; 3])> {
    let options = PipelineOptions {
        mesh: MeshOptions {
            target_elements: 400,
            max_element_area: None,
        },
        solve: SolveOptions {
            tolerance: 1e-8,
            ..Default::default()
        },
        ..Default::default()
    };
    let solved = solve_scene(scene, &options, Monitor::none()).unwrap();
    let per_surface = surface_radiosity(solved.prepared().mesh(), &solved.solution().radiosity);
    let mut out: BTreeMap<String, (f64, [f64; 3])> = BTreeMap::new();
    for (s, r) in scene.surfaces.iter().zip(per_surface) {
        let group = s.name.split('#').next().unwrap().to_string();
        let entry = out.entry(group).or_insert((0.0, [0.0; 3]));
        entry.0 += r.area;
        for c in 0..3 {
            entry.1[c] += r.area * r.front[c];
        }
    }
    for (area, b) in out.values_mut() {
        *b = b.map(|v| v / *area);
    }
    out
}

#[test]
fn json_obj_and_gltf_give_the_same_radiosity() {
    let desc = cornell_desc();
    let dir = common::scratch_dir("equivalence");
    let json_scene = load_scene(&write_json(&desc, &dir)).unwrap();
    let obj_scene = radiosity::io::scene_file::load_scene_with(
        &write_obj(&desc, &dir),
        &radiosity::io::scene_file::LoadOptions {
            mesh_units: Some("mm".into()),
            ..Default::default()
        },
    )
    .unwrap();
    let gltf_scene = load_scene(&write_gltf(&desc, &dir)).unwrap();
    let reference = solve_by_surface(&json_scene);
    assert_eq!(reference.len(), desc.surfaces.len());
    for (format, scene) in [("OBJ", &obj_scene), ("glTF", &gltf_scene)] {
        assert_eq!(
            scene.surfaces.len(),
            json_scene.surfaces.len(),
            "{format}: {:?}",
            scene.warnings
        );
        let got = solve_by_surface(scene);
        for (name, (area, b)) in &reference {
            let (other_area, other_b) = got
                .get(name)
                .unwrap_or_else(|| panic!("{format} lacks {name}"));
            assert!(
                (area - other_area).abs() < 1e-6 * area,
                "{format} {name}: area {other_area} vs {area}"
            );
            // The same geometry, but glTF stores positions in f32: a visibility ray that
            // rounding flips changes one pair's estimate (the form factors' second pass draws
            // each pair's rays from a stream of its own, so a flip does not spread along the
            // row, which once made the formats differ by 1.2e-3).
            for c in 0..3 {
                let err = (b[c] - other_b[c]).abs() / b[c].max(1e-3);
                assert!(
                    err < 1e-3,
                    "{format} {name} channel {c}: {} vs {} ({err:.1e})",
                    other_b[c],
                    b[c]
                );
            }
        }
    }
}
