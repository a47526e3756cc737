//! glTF 2.0 import: small files generated here (embedded base64 buffers, external `.bin`
//! files and `.glb` containers), the two real glTF scenes of `scenes/third-party/`, and
//! damaged files that must give errors rather than panics.
#![allow(clippy::unwrap_used)] // tests may panic on failure

mod common;

use std::path::{Path, PathBuf};

use approx::{abs_diff_eq, assert_abs_diff_eq};
use common::{base64, scratch_dir};
use radiosity::error::Error;
use radiosity::io::import::gltf::read_gltf;
use radiosity::io::import::{ImportedPolygon, MeshDesc};
use serde_json::{Value, json};

// ---------------------------------------------------------------------------------------------
// Building test files
// ---------------------------------------------------------------------------------------------

/// Accumulates one binary buffer with its buffer views and accessors.
#[derive(Default)]
struct Bin {
    bytes: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    fn view(&mut self, data: &[u8]) -> usize {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        self.views.push(json!({
            "buffer": 0,
            "byteOffset": self.bytes.len(),
            "byteLength": data.len(),
        }));
        self.bytes.extend_from_slice(data);
        self.views.len() - 1
    }

    fn floats<const N: usize>(&mut self, data: &[[f32; N]], ty: &str) -> usize {
        let bytes: Vec<u8> = data
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let view = self.view(&bytes);
        let mut min = [f32::INFINITY; N];
        let mut max = [f32::NEG_INFINITY; N];
        for v in data {
            for c in 0..N {
                min[c] = min[c].min(v[c]);
                max[c] = max[c].max(v[c]);
            }
        }
        self.accessors.push(json!({
            "bufferView": view,
            "componentType": 5126,
            "count": data.len(),
            "type": ty,
            "min": min.to_vec(),
            "max": max.to_vec(),
        }));
        self.accessors.len() - 1
    }

    fn positions(&mut self, data: &[[f32; 3]]) -> usize {
        self.floats(data, "VEC3")
    }

    fn uvs(&mut self, data: &[[f32; 2]]) -> usize {
        self.floats(data, "VEC2")
    }

    fn indices(&mut self, data: &[u16]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessors.push(json!({
            "bufferView": view,
            "componentType": 5123,
            "count": data.len(),
            "type": "SCALAR",
        }));
        self.accessors.len() - 1
    }
}

/// How the buffer is stored.
#[derive(Clone, Copy, Debug)]
enum Container {
    /// `.gltf` with a base64 `data:` URI.
    Embedded,
    /// `.gltf` with a `.bin` file next to it.
    External,
    /// `.glb` with a BIN chunk.
    Glb,
}

const ALL_CONTAINERS: [Container; 3] = [Container::Embedded, Container::External, Container::Glb];

/// A GLB: 12-byte header, JSON chunk (padded with spaces), BIN chunk (padded with zeros).
fn glb_bytes(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut json = serde_json::to_vec(json).unwrap();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
    }
    out
}

/// Completes `doc` (asset, buffer, views, accessors) and writes it to `dir` as `name`.
fn write(dir: &Path, name: &str, mut doc: Value, bin: Bin, container: Container) -> PathBuf {
    doc["asset"] = json!({ "version": "2.0" });
    doc["bufferViews"] = Value::Array(bin.views);
    doc["accessors"] = Value::Array(bin.accessors);
    let length = bin.bytes.len();
    match container {
        Container::Embedded => {
            let uri = format!(
                "data:application/octet-stream;base64,{}",
                base64(&bin.bytes)
            );
            doc["buffers"] = json!([{ "byteLength": length, "uri": uri }]);
            let path = dir.join(format!("{name}.gltf"));
            std::fs::write(&path, serde_json::to_vec_pretty(&doc).unwrap()).unwrap();
            path
        }
        Container::External => {
            let bin_name = format!("{name}.bin");
            std::fs::write(dir.join(&bin_name), &bin.bytes).unwrap();
            doc["buffers"] = json!([{ "byteLength": length, "uri": bin_name }]);
            let path = dir.join(format!("{name}.gltf"));
            std::fs::write(&path, serde_json::to_vec_pretty(&doc).unwrap()).unwrap();
            path
        }
        Container::Glb => {
            doc["buffers"] = json!([{ "byteLength": length }]);
            let path = dir.join(format!("{name}.glb"));
            std::fs::write(&path, glb_bytes(&doc, &bin.bytes)).unwrap();
            path
        }
    }
}

/// The unit quad in the z = 0 plane, counter-clockwise seen from +z.
const QUAD: [[f32; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
];
const QUAD_INDICES: [u16; 6] = [0, 1, 2, 0, 2, 3];

/// A diffuse material (metallic 0, so no metallic warning).
fn diffuse(name: &str, rgb: [f64; 3]) -> Value {
    json!({
        "name": name,
        "pbrMetallicRoughness": {
            "baseColorFactor": [rgb[0], rgb[1], rgb[2], 1.0],
            "metallicFactor": 0.0,
        },
    })
}

/// A document with the unit quad as mesh 0 (material 0), used by the given nodes.
fn quad_scene(bin: &mut Bin, nodes: Value) -> Value {
    let positions = bin.positions(&QUAD);
    let indices = bin.indices(&QUAD_INDICES);
    let node_count = nodes.as_array().map_or(0, Vec::len);
    json!({
        "scene": 0,
        "scenes": [{ "nodes": (0..node_count).collect::<Vec<_>>() }],
        "nodes": nodes,
        "meshes": [{
            "name": "quad mesh",
            "primitives": [{
                "attributes": { "POSITION": positions },
                "indices": indices,
                "material": 0,
            }],
        }],
        "materials": [diffuse("grey", [0.5, 0.5, 0.5])],
    })
}

// ---------------------------------------------------------------------------------------------
// Geometry helpers
// ---------------------------------------------------------------------------------------------

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Area-weighted normal (twice the area, pointing to the side the winding is CCW from).
fn normal(p: &ImportedPolygon) -> [f64; 3] {
    assert_eq!(p.vertices.len(), 3, "glTF polygons are triangles");
    let v = &p.vertices;
    cross(sub(v[1], v[0]), sub(v[2], v[0]))
}

fn area(p: &ImportedPolygon) -> f64 {
    let n = normal(p);
    0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
}

fn unit_normal(p: &ImportedPolygon) -> [f64; 3] {
    let n = normal(p);
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    [n[0] / l, n[1] / l, n[2] / l]
}

fn group_area(desc: &MeshDesc, group: &str) -> f64 {
    desc.polygons
        .iter()
        .filter(|p| p.group == group)
        .map(area)
        .sum()
}

fn read(path: &Path) -> MeshDesc {
    read_gltf(path).unwrap_or_else(|e| panic!("{} should import: {e}", path.display()))
}

// ---------------------------------------------------------------------------------------------
// Geometry and transforms
// ---------------------------------------------------------------------------------------------

#[test]
fn unit_quad_in_every_container() {
    let dir = scratch_dir("quad");
    for container in ALL_CONTAINERS {
        let mut bin = Bin::default();
        let doc = quad_scene(&mut bin, json!([{ "name": "floor", "mesh": 0 }]));
        let path = write(&dir, &format!("quad-{container:?}"), doc, bin, container);
        let desc = read(&path);
        assert_eq!(desc.source, path.display().to_string());
        assert_eq!(desc.polygons.len(), 2, "{container:?}");
        let total: f64 = desc.polygons.iter().map(area).sum();
        assert!((total - 1.0).abs() < 1e-12, "{container:?}: area {total}");
        let expected = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
            [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
        ];
        for (polygon, want) in desc.polygons.iter().zip(expected) {
            assert_eq!(polygon.vertices, want.to_vec(), "{container:?}");
            assert_eq!(polygon.group, "floor");
            assert_eq!(polygon.material, 0);
            assert_eq!(polygon.uvs, None, "no texture, so no UVs");
            assert_abs_diff_eq!(
                unit_normal(polygon)[..],
                [0.0, 0.0, 1.0][..],
                epsilon = 1e-12
            );
        }
        assert_eq!(desc.materials.len(), 1);
        assert_eq!(desc.materials[0].name, "grey");
        assert_eq!(desc.materials[0].reflectance, [0.5, 0.5, 0.5]);
        assert_eq!(desc.materials[0].emitted_radiance, [0.0; 3]);
        assert!(desc.textures.is_empty());
        assert!(desc.warnings.is_empty(), "{:?}", desc.warnings);
    }
}

#[test]
fn instancing_gives_one_copy_per_node() {
    let dir = scratch_dir("instances");
    let mut bin = Bin::default();
    let doc = quad_scene(
        &mut bin,
        json!([
            { "name": "moved", "mesh": 0, "translation": [2.0, 0.0, 0.0] },
            { "name": "scaled", "mesh": 0, "scale": [2.0, 2.0, 2.0] },
        ]),
    );
    let desc = read(&write(&dir, "instances", doc, bin, Container::Glb));
    assert_eq!(desc.polygons.len(), 4);
    assert!((group_area(&desc, "moved") - 1.0).abs() < 1e-12);
    assert!((group_area(&desc, "scaled") - 4.0).abs() < 1e-12);
    let moved: Vec<_> = desc
        .polygons
        .iter()
        .filter(|p| p.group == "moved")
        .collect();
    let scaled: Vec<_> = desc
        .polygons
        .iter()
        .filter(|p| p.group == "scaled")
        .collect();
    assert_eq!(moved.len(), 2);
    assert_eq!(scaled.len(), 2);
    assert_eq!(
        moved[0].vertices,
        vec![[2.0, 0.0, 0.0], [3.0, 0.0, 0.0], [3.0, 1.0, 0.0]]
    );
    assert_eq!(
        moved[1].vertices,
        vec![[2.0, 0.0, 0.0], [3.0, 1.0, 0.0], [2.0, 1.0, 0.0]]
    );
    assert_eq!(
        scaled[0].vertices,
        vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 2.0, 0.0]]
    );
    assert_eq!(
        scaled[1].vertices,
        vec![[0.0, 0.0, 0.0], [2.0, 2.0, 0.0], [0.0, 2.0, 0.0]]
    );
    for p in &desc.polygons {
        assert_abs_diff_eq!(unit_normal(p)[..], [0.0, 0.0, 1.0][..], epsilon = 1e-12);
        assert_eq!(p.material, 0, "instances share the material");
    }
    assert_eq!(desc.materials.len(), 1);
}

#[test]
fn hierarchy_composes_matrix_and_trs_parent_first() {
    // Parent: rotation of 90° about +z, then translation (0, 0, 5). Child: a column-major
    // matrix scaling x by 3 and translating by (1, 0, 0). World = parent · child.
    let dir = scratch_dir("hierarchy");
    let mut bin = Bin::default();
    let mut doc = quad_scene(&mut bin, json!([]));
    let h = std::f64::consts::FRAC_1_SQRT_2;
    doc["nodes"] = json!([
        { "name": "parent", "children": [1], "rotation": [0.0, 0.0, h, h],
          "translation": [0.0, 0.0, 5.0] },
        { "mesh": 0, "matrix": [3.0, 0.0, 0.0, 0.0,  0.0, 1.0, 0.0, 0.0,
                                0.0, 0.0, 1.0, 0.0,  1.0, 0.0, 0.0, 1.0] },
    ]);
    doc["scenes"] = json!([{ "nodes": [0] }]);
    let desc = read(&write(&dir, "hierarchy", doc, bin, Container::Embedded));
    assert_eq!(desc.polygons.len(), 2);
    // The child has no name, so the group is the mesh name.
    assert!(desc.polygons.iter().all(|p| p.group == "quad mesh"));
    // Quad corner (1, 1, 0): child → (4, 1, 0); rotation → (−1, 4, 0); translation → (−1, 4, 5).
    let v = desc.polygons[0].vertices[2];
    assert_abs_diff_eq!(v[..], [-1.0, 4.0, 5.0][..], epsilon = 1e-6);
    let v = desc.polygons[0].vertices[0];
    assert_abs_diff_eq!(v[..], [0.0, 1.0, 5.0][..], epsilon = 1e-6);
    assert!((group_area(&desc, "quad mesh") - 3.0).abs() < 1e-6);
    for p in &desc.polygons {
        assert_abs_diff_eq!(unit_normal(p)[..], [0.0, 0.0, 1.0][..], epsilon = 1e-9);
    }
}

#[test]
fn group_falls_back_to_node_index() {
    let dir = scratch_dir("groups");
    let mut bin = Bin::default();
    let mut doc = quad_scene(&mut bin, json!([{ "mesh": 0 }, { "mesh": 0, "name": "" }]));
    doc["meshes"][0]
        .as_object_mut()
        .unwrap()
        .remove("name")
        .unwrap();
    let desc = read(&write(&dir, "groups", doc, bin, Container::Glb));
    let groups: Vec<&str> = desc.polygons.iter().map(|p| p.group.as_str()).collect();
    assert_eq!(groups, ["node 0", "node 0", "node 1", "node 1"]);
}

#[test]
fn mirroring_node_keeps_the_front_side() {
    // A quad facing +z and a triangle facing +x, both mirrored by scale (−1, 1, 1). Mirroring
    // x keeps the +z normal and turns the +x normal into −x; without the winding fix both
    // would come out reversed.
    let dir = scratch_dir("mirror");
    let mut bin = Bin::default();
    let mut doc = quad_scene(
        &mut bin,
        json!([
            { "name": "plain", "mesh": 0 },
            { "name": "mirrored", "mesh": 0, "scale": [-1.0, 1.0, 1.0] },
        ]),
    );
    let triangle = bin.positions(&[[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 1.0]]);
    doc["meshes"][0]["primitives"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "attributes": { "POSITION": triangle }, "material": 0 }));
    let desc = read(&write(&dir, "mirror", doc, bin, Container::External));
    assert_eq!(desc.polygons.len(), 6);
    let plain: Vec<_> = desc
        .polygons
        .iter()
        .filter(|p| p.group == "plain")
        .collect();
    let mirrored: Vec<_> = desc
        .polygons
        .iter()
        .filter(|p| p.group == "mirrored")
        .collect();
    assert_abs_diff_eq!(
        unit_normal(plain[0])[..],
        [0.0, 0.0, 1.0][..],
        epsilon = 1e-12
    );
    assert_abs_diff_eq!(
        unit_normal(plain[2])[..],
        [1.0, 0.0, 0.0][..],
        epsilon = 1e-12
    );
    assert_abs_diff_eq!(
        unit_normal(mirrored[0])[..],
        [0.0, 0.0, 1.0][..],
        epsilon = 1e-12
    );
    assert_abs_diff_eq!(
        unit_normal(mirrored[1])[..],
        [0.0, 0.0, 1.0][..],
        epsilon = 1e-12
    );
    assert_abs_diff_eq!(
        unit_normal(mirrored[2])[..],
        [-1.0, 0.0, 0.0][..],
        epsilon = 1e-12
    );
    // The mirrored vertices are the plain ones with x negated (in reversed order).
    for (a, b) in plain.iter().zip(&mirrored) {
        let mut flipped: Vec<[f64; 3]> = a.vertices.iter().map(|v| [-v[0], v[1], v[2]]).collect();
        flipped.swap(1, 2);
        assert_eq!(b.vertices, flipped);
    }
    assert!((group_area(&desc, "mirrored") - 1.5).abs() < 1e-12);
}

#[test]
fn strips_fans_and_unindexed_triangles() {
    // The unit quad three ways; every triangle must face +z, total area 1 each.
    let dir = scratch_dir("modes");
    let mut bin = Bin::default();
    let positions = bin.positions(&QUAD);
    let strip = bin.indices(&[0, 1, 3, 2]);
    let fan = bin.indices(&[0, 1, 2, 3]);
    let unindexed = bin.positions(&[
        QUAD[0], QUAD[1], QUAD[2], QUAD[0], QUAD[2], QUAD[3], QUAD[0],
    ]);
    let line = bin.indices(&[0, 1]);
    let doc = json!({
        "nodes": [
            { "name": "strip", "mesh": 0 },
            { "name": "fan", "mesh": 1 },
            { "name": "list", "mesh": 2 },
            { "name": "line", "mesh": 3 },
        ],
        "meshes": [
            { "primitives": [{ "attributes": { "POSITION": positions }, "indices": strip,
                               "mode": 5, "material": 0 }] },
            { "primitives": [{ "attributes": { "POSITION": positions }, "indices": fan,
                               "mode": 6, "material": 0 }] },
            { "primitives": [{ "attributes": { "POSITION": unindexed }, "material": 0 }] },
            { "primitives": [{ "attributes": { "POSITION": positions }, "indices": line,
                               "mode": 1, "material": 0 }] },
        ],
        "materials": [diffuse("grey", [0.5, 0.5, 0.5])],
    });
    // No "scenes": every root node is drawn.
    let desc = read(&write(&dir, "modes", doc, bin, Container::Glb));
    for group in ["strip", "fan", "list"] {
        let polygons: Vec<_> = desc.polygons.iter().filter(|p| p.group == group).collect();
        assert_eq!(polygons.len(), 2, "{group}");
        assert!((group_area(&desc, group) - 1.0).abs() < 1e-12, "{group}");
        for p in polygons {
            assert!(
                abs_diff_eq!(unit_normal(p)[..], [0.0, 0.0, 1.0][..], epsilon = 1e-12),
                "{group}: normal {:?}",
                unit_normal(p)
            );
        }
    }
    assert_eq!(desc.polygons.len(), 6, "the line primitive adds nothing");
    assert_eq!(desc.warnings.len(), 2, "{:?}", desc.warnings);
    assert!(
        desc.warnings
            .iter()
            .any(|w| w.contains("lines") && w.contains("skipped") && w.contains("modes.glb"))
    );
    assert!(
        desc.warnings
            .iter()
            .any(|w| w.contains("not a multiple of 3"))
    );
}

/// Adds to mesh 0 a triangle whose POSITION accessor has no buffer view: all zeros except two
/// sparse substitutions (8-bit indices), giving (0, 0, 0), (1, 0, 0), (0, 1, 0).
fn add_sparse_triangle(bin: &mut Bin, doc: &mut Value) {
    let index_view = bin.view(&[1, 2]);
    let values: Vec<u8> = [1.0f32, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let value_view = bin.view(&values);
    bin.accessors.push(json!({
        "componentType": 5126,
        "count": 3,
        "type": "VEC3",
        "min": [0.0, 0.0, 0.0],
        "max": [1.0, 1.0, 0.0],
        "sparse": {
            "count": 2,
            "indices": { "bufferView": index_view, "componentType": 5121 },
            "values": { "bufferView": value_view },
        },
    }));
    let accessor = bin.accessors.len() - 1;
    doc["meshes"][0]["primitives"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "attributes": { "POSITION": accessor }, "material": 0 }));
}

#[test]
fn sparse_accessors_substitute_values() {
    let dir = scratch_dir("sparse");
    let mut bin = Bin::default();
    let mut doc = quad_scene(&mut bin, json!([{ "name": "quad", "mesh": 0 }]));
    // Stored vertex 2 is junk; a sparse substitution (16-bit index) puts (1, 1, 0) back.
    let stored = bin.positions(&[QUAD[0], QUAD[1], [5.0, 5.0, 5.0], QUAD[3]]);
    let index_view = bin.view(&2u16.to_le_bytes());
    let values: Vec<u8> = [1.0f32, 1.0, 0.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let value_view = bin.view(&values);
    bin.accessors[stored]["sparse"] = json!({
        "count": 1,
        "indices": { "bufferView": index_view, "componentType": 5123 },
        "values": { "bufferView": value_view },
    });
    doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(stored);
    add_sparse_triangle(&mut bin, &mut doc);
    let desc = read(&write(&dir, "sparse", doc, bin, Container::Glb));
    assert_eq!(desc.polygons.len(), 3);
    assert_eq!(
        desc.polygons[0].vertices,
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]
    );
    assert_eq!(
        desc.polygons[2].vertices,
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    );
    assert!((group_area(&desc, "quad") - 1.5).abs() < 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Materials and textures
// ---------------------------------------------------------------------------------------------

#[test]
fn emissive_strength_and_metallic_warning() {
    let dir = scratch_dir("materials");
    let mut bin = Bin::default();
    let mut doc = quad_scene(&mut bin, json!([{ "name": "lamp", "mesh": 0 }]));
    doc["extensionsUsed"] = json!(["KHR_materials_emissive_strength", "KHR_lights_punctual"]);
    // Required, but safe to ignore: the import goes on, with a warning.
    doc["extensionsRequired"] = json!(["KHR_lights_punctual"]);
    doc["materials"] = json!([
        {
            "name": "lamp",
            "pbrMetallicRoughness": {
                "baseColorFactor": [0.5, 0.25, 0.125, 1.0],
                "metallicFactor": 0.0,
            },
            "emissiveFactor": [1.0, 0.5, 0.0],
            "extensions": { "KHR_materials_emissive_strength": { "emissiveStrength": 4.0 } },
        },
        { "name": "plain glow", "emissiveFactor": [0.25, 0.5, 1.0],
          "pbrMetallicRoughness": { "metallicFactor": 0.0 } },
        { "name": "steel", "pbrMetallicRoughness": { "baseColorFactor": [2.0, 1.0, 0.5, 1.0],
                                                     "metallicFactor": 0.5 } },
        { "name": "spec default" },
    ]);
    let desc = read(&write(&dir, "materials", doc, bin, Container::Embedded));
    assert_eq!(desc.materials.len(), 4);
    let lamp = &desc.materials[0];
    assert_eq!(lamp.name, "lamp");
    assert_eq!(lamp.reflectance, [0.5, 0.25, 0.125]);
    assert_eq!(lamp.emitted_radiance, [4.0, 2.0, 0.0]);
    assert_eq!(lamp.reflectance_texture, None);
    // Without the extension the strength is 1.
    assert_eq!(desc.materials[1].emitted_radiance, [0.25, 0.5, 1.0]);
    assert_eq!(desc.materials[1].reflectance, [1.0, 1.0, 1.0]);
    // Raw, not clamped.
    assert_eq!(desc.materials[2].reflectance, [2.0, 1.0, 0.5]);
    // The spec's defaults: base colour 1, metallic 1.
    assert_eq!(desc.materials[3].reflectance, [1.0, 1.0, 1.0]);

    let metallic: Vec<_> = desc
        .warnings
        .iter()
        .filter(|w| w.contains("metallic"))
        .collect();
    assert_eq!(metallic.len(), 1, "{:?}", desc.warnings);
    assert!(metallic[0].contains("steel") && metallic[0].contains("spec default"));
    assert!(metallic[0].contains("materials.gltf"));
    assert!(metallic[0].contains("diffuse reflectance"));
    let lights: Vec<_> = desc
        .warnings
        .iter()
        .filter(|w| w.contains("punctual"))
        .collect();
    assert_eq!(lights.len(), 1, "{:?}", desc.warnings);
    assert!(lights[0].contains("ignored"));
    assert_eq!(desc.warnings.len(), 2, "{:?}", desc.warnings);
}

#[test]
fn primitive_without_material_gets_default() {
    let dir = scratch_dir("default");
    let mut bin = Bin::default();
    let mut doc = quad_scene(&mut bin, json!([{ "name": "quad", "mesh": 0 }]));
    let triangle = bin.positions(&[[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]]);
    doc["meshes"][0]["primitives"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "attributes": { "POSITION": triangle } }));
    let desc = read(&write(&dir, "default", doc, bin, Container::Glb));
    assert_eq!(desc.materials.len(), 2);
    let default = &desc.materials[1];
    assert_eq!(default.name, "default");
    assert_eq!(default.reflectance, [1.0, 1.0, 1.0]);
    assert_eq!(default.emitted_radiance, [0.0; 3]);
    assert_eq!(default.reflectance_texture, None);
    let materials: Vec<usize> = desc.polygons.iter().map(|p| p.material).collect();
    assert_eq!(materials, [0, 0, 1]);
    assert!(
        desc.warnings
            .iter()
            .any(|w| w.contains("1 triangle(s) have no material") && w.contains("\"default\"")),
        "{:?}",
        desc.warnings
    );

    // A file without any material: "default" only.
    let mut bin = Bin::default();
    let mut doc = quad_scene(&mut bin, json!([{ "mesh": 0 }]));
    doc.as_object_mut().unwrap().remove("materials");
    doc["meshes"][0]["primitives"][0]
        .as_object_mut()
        .unwrap()
        .remove("material");
    let desc = read(&write(&dir, "no-materials", doc, bin, Container::Embedded));
    assert_eq!(desc.materials.len(), 1);
    assert_eq!(desc.materials[0].name, "default");
    assert_eq!(desc.materials[0].reflectance, [1.0, 1.0, 1.0]);
    assert!(desc.polygons.iter().all(|p| p.material == 0));
}

/// A 2×2 RGB PNG: top row (188, 188, 188), (0, 0, 0); bottom row (255, 255, 255), (188, 0, 255).
fn test_png() -> Vec<u8> {
    let mut image = image::RgbImage::new(2, 2);
    image.put_pixel(0, 0, image::Rgb([188, 188, 188]));
    image.put_pixel(1, 0, image::Rgb([0, 0, 0]));
    image.put_pixel(0, 1, image::Rgb([255, 255, 255]));
    image.put_pixel(1, 1, image::Rgb([188, 0, 255]));
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .unwrap();
    bytes
}

/// A textured quad: glTF UVs (x, 1 − y) at quad corner (x, y), so that after the importer's
/// v' = 1 − v every vertex's UV equals its (x, y). `image` is the JSON image object;
/// `buffer_view_image` puts the PNG into the buffer instead.
fn textured_quad(bin: &mut Bin, image: Option<Value>, tex_coord: u32) -> Value {
    let mut doc = quad_scene(
        bin,
        json!([{ "name": "rug", "mesh": 0, "scale": [-1.0, 1.0, 1.0] }]),
    );
    let uvs = bin.uvs(&[[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]]);
    let image = image.unwrap_or_else(|| {
        let view = bin.view(&test_png());
        json!({ "bufferView": view, "mimeType": "image/png", "name": "checker" })
    });
    doc["meshes"][0]["primitives"][0]["attributes"][format!("TEXCOORD_{tex_coord}")] = json!(uvs);
    doc["images"] = json!([image]);
    doc["textures"] = json!([{ "source": 0 }]);
    doc["materials"] = json!([{
        "name": "rug",
        "pbrMetallicRoughness": {
            "baseColorFactor": [0.8, 0.8, 0.8, 1.0],
            "baseColorTexture": { "index": 0, "texCoord": tex_coord },
            "metallicFactor": 0.0,
        },
    }]);
    doc
}

fn check_texture(desc: &MeshDesc) {
    assert_eq!(desc.textures.len(), 1, "{:?}", desc.warnings);
    assert_eq!(desc.materials[0].reflectance_texture, Some(0));
    assert_eq!(desc.materials[0].reflectance, [f64::from(0.8f32); 3]);
    let texture = &desc.textures[0];
    assert_eq!((texture.width, texture.height), (2, 2));
    let grey = texture.pixels[0];
    // sRGB 188 is linear 0.5029.
    for c in grey {
        assert!((c - 0.5).abs() < 0.01, "{grey:?}");
        assert!((c - 0.502_886).abs() < 1e-4, "{grey:?}");
    }
    assert_eq!(texture.pixels[1], [0.0, 0.0, 0.0]);
    assert_eq!(texture.pixels[2], [1.0, 1.0, 1.0]);
    let mixed = texture.pixels[3];
    assert!((mixed[0] - 0.502_886).abs() < 1e-4 && mixed[1] == 0.0 && mixed[2] == 1.0);
}

/// Every vertex of the textured quad (mirrored in x) has UV (−x, y).
fn check_uvs(desc: &MeshDesc) {
    assert_eq!(desc.polygons.len(), 2);
    for p in &desc.polygons {
        let uvs = p.uvs.as_ref().expect("textured polygons have UVs");
        assert_eq!(uvs.len(), 3);
        for (v, uv) in p.vertices.iter().zip(uvs) {
            assert_eq!(*uv, [-v[0], v[1]], "vertex {v:?}");
        }
        assert_abs_diff_eq!(unit_normal(p)[..], [0.0, 0.0, 1.0][..], epsilon = 1e-12);
    }
}

#[test]
fn base_color_texture_from_buffer_view_file_and_data_uri() {
    let dir = scratch_dir("texture");
    // In the GLB's buffer.
    let mut bin = Bin::default();
    let doc = textured_quad(&mut bin, None, 0);
    let desc = read(&write(&dir, "view", doc, bin, Container::Glb));
    check_texture(&desc);
    check_uvs(&desc);
    assert!(desc.textures[0].source.contains("view.glb"));
    assert!(desc.warnings.is_empty(), "{:?}", desc.warnings);

    // A PNG file next to the .gltf (its name percent-encoded in the URI).
    std::fs::write(dir.join("rug texture.png"), test_png()).unwrap();
    let mut bin = Bin::default();
    let doc = textured_quad(&mut bin, Some(json!({ "uri": "rug%20texture.png" })), 0);
    let desc = read(&write(&dir, "file", doc, bin, Container::External));
    check_texture(&desc);
    check_uvs(&desc);

    // A data: URI, read through TEXCOORD_1 since the texture asks for it.
    let uri = format!("data:image/png;base64,{}", base64(&test_png()));
    let mut bin = Bin::default();
    let doc = textured_quad(&mut bin, Some(json!({ "uri": uri })), 1);
    let desc = read(&write(&dir, "data", doc, bin, Container::Embedded));
    check_texture(&desc);
    check_uvs(&desc);
}

#[test]
fn broken_texture_is_a_warning() {
    let dir = scratch_dir("texture-missing");
    let mut bin = Bin::default();
    let doc = textured_quad(&mut bin, Some(json!({ "uri": "missing.png" })), 0);
    let path = write(&dir, "missing", doc, bin, Container::Embedded);
    let desc = read(&path);
    assert!(desc.textures.is_empty());
    assert_eq!(desc.materials[0].reflectance_texture, None);
    assert_eq!(desc.materials[0].reflectance, [f64::from(0.8f32); 3]);
    assert_eq!(desc.polygons.len(), 2);
    assert!(desc.polygons.iter().all(|p| p.uvs.is_none()));
    assert_eq!(desc.warnings.len(), 1, "{:?}", desc.warnings);
    let warning = &desc.warnings[0];
    assert!(warning.contains("missing.gltf") && warning.contains("missing.png"));
    assert!(warning.contains("baseColorFactor alone"));

    // Not an image at all.
    std::fs::write(dir.join("fake.png"), b"this is not a PNG").unwrap();
    let mut bin = Bin::default();
    let doc = textured_quad(&mut bin, Some(json!({ "uri": "fake.png" })), 0);
    let desc = read(&write(&dir, "fake", doc, bin, Container::External));
    assert!(desc.textures.is_empty());
    assert_eq!(desc.warnings.len(), 1, "{:?}", desc.warnings);

    // Textured material but no TEXCOORD_0: the texture decodes, the primitive gets no UVs.
    let mut bin = Bin::default();
    let mut doc = textured_quad(&mut bin, None, 0);
    doc["meshes"][0]["primitives"][0]["attributes"]
        .as_object_mut()
        .unwrap()
        .remove("TEXCOORD_0");
    let desc = read(&write(&dir, "no-uvs", doc, bin, Container::Glb));
    assert_eq!(desc.textures.len(), 1);
    assert!(desc.polygons.iter().all(|p| p.uvs.is_none()));
    assert!(desc.warnings.iter().any(|w| w.contains("no TEXCOORD_0")));
}

// ---------------------------------------------------------------------------------------------
// Errors and damaged files
// ---------------------------------------------------------------------------------------------

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let path = scratch_dir("missing").join("nowhere.glb");
    match read_gltf(&path) {
        Err(Error::Io { path: p, .. }) => assert_eq!(p, path),
        other => panic!("expected Error::Io, got {other:?}"),
    }
    let message = read_gltf(&path).unwrap_err().to_string();
    assert!(message.contains("nowhere.glb"), "{message}");
}

#[test]
fn missing_buffer_file_names_both_files() {
    let dir = scratch_dir("missing-bin");
    let mut bin = Bin::default();
    let doc = quad_scene(&mut bin, json!([{ "mesh": 0 }]));
    let path = write(&dir, "lonely", doc, bin, Container::External);
    std::fs::remove_file(dir.join("lonely.bin")).unwrap();
    let error = read_gltf(&path).unwrap_err();
    assert!(matches!(error, Error::InvalidScene { .. }), "{error:?}");
    let message = error.to_string();
    assert!(message.contains("lonely.gltf"), "{message}");
    eprintln!("missing buffer: {message}");
    assert!(message.contains("lonely.bin"), "{message}");
    assert!(
        message.contains("Fix:") && message.contains(".glb"),
        "{message}"
    );

    // A buffer file shorter than its byteLength.
    std::fs::write(dir.join("lonely.bin"), [0u8; 10]).unwrap();
    let message = read_gltf(&path).unwrap_err().to_string();
    assert!(
        message.contains("lonely.gltf") && message.contains("truncated"),
        "{message}"
    );
}

#[test]
fn bad_json_and_bad_data_name_the_file() {
    let dir = scratch_dir("bad");
    let path = dir.join("broken.gltf");
    std::fs::write(
        &path,
        b"{ \"asset\": { \"version\": \"2.0\" }, \"nodes\": [ ",
    )
    .unwrap();
    let error = read_gltf(&path).unwrap_err();
    assert!(matches!(error, Error::InvalidScene { .. }), "{error:?}");
    let message = error.to_string();
    assert!(
        message.contains("broken.gltf") && message.contains("Fix:"),
        "{message}"
    );
    eprintln!("bad JSON: {message}");

    // glTF 1.0 is recognised.
    std::fs::write(&path, br#"{ "asset": { "version": "1.0" }, "scenes": {} }"#).unwrap();
    let message = read_gltf(&path).unwrap_err().to_string();
    assert!(message.contains("glTF 1.0"), "{message}");

    // A required extension this importer lacks.
    let mut bin = Bin::default();
    let mut doc = quad_scene(&mut bin, json!([{ "mesh": 0 }]));
    doc["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
    doc["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    let message = read_gltf(&write(&dir, "draco", doc, bin, Container::Embedded))
        .unwrap_err()
        .to_string();
    assert!(message.contains("KHR_draco_mesh_compression"), "{message}");
    eprintln!("extension: {message}");

    // An index past the vertices.
    let mut bin = Bin::default();
    let positions = bin.positions(&QUAD);
    let indices = bin.indices(&[0, 1, 7]);
    let doc = json!({
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": positions },
                                      "indices": indices }] }],
    });
    let message = read_gltf(&write(&dir, "index", doc, bin, Container::Glb))
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("index.glb") && message.contains("index 7"),
        "{message}"
    );

    // An accessor that runs past its buffer view.
    let mut bin = Bin::default();
    let doc = quad_scene(&mut bin, json!([{ "mesh": 0 }]));
    bin.accessors[0]["count"] = json!(400);
    let message = read_gltf(&write(&dir, "overrun", doc, bin, Container::Glb))
        .unwrap_err()
        .to_string();
    assert!(message.contains("runs past"), "{message}");
    eprintln!("overrun: {message}");

    // A node that is its own ancestor.
    let mut bin = Bin::default();
    let mut doc = quad_scene(&mut bin, json!([]));
    doc["nodes"] = json!([{ "mesh": 0, "children": [1] }, { "children": [0] }]);
    doc["scenes"] = json!([{ "nodes": [0] }]);
    let message = read_gltf(&write(&dir, "cycle", doc, bin, Container::Embedded))
        .unwrap_err()
        .to_string();
    assert!(message.contains("cycle"), "{message}");
}

#[test]
fn truncated_and_garbled_files_give_errors_not_panics() {
    let dir = scratch_dir("fuzz");
    let mut bin = Bin::default();
    let doc = textured_quad(&mut bin, None, 0);
    let glb = std::fs::read(write(&dir, "whole", doc, bin, Container::Glb)).unwrap();
    let mut bin = Bin::default();
    let doc = quad_scene(&mut bin, json!([{ "mesh": 0, "scale": [1.0, -1.0, 1.0] }]));
    let gltf = std::fs::read(write(&dir, "whole", doc, bin, Container::Embedded)).unwrap();
    assert!(read_gltf(&dir.join("whole.glb")).is_ok());

    let glb_path = dir.join("cut.glb");
    let mut errors = 0;
    for end in 0..glb.len() {
        std::fs::write(&glb_path, &glb[..end]).unwrap();
        if read_gltf(&glb_path).is_err() {
            errors += 1;
        }
    }
    assert_eq!(errors, glb.len(), "every truncated GLB is an error");
    let gltf_path = dir.join("cut.gltf");
    for end in (0..gltf.len()).step_by(7) {
        std::fs::write(&gltf_path, &gltf[..end]).unwrap();
        assert!(read_gltf(&gltf_path).is_err(), "truncated at {end}");
    }

    // Every byte of the GLB replaced by a few values (header, JSON, chunk lengths, binary
    // data, the PNG): any result but a panic is fine.
    let mut rng = radiosity::sampling::rng::Pcg32::new(0x2545_f491, 0);
    let mut next = || rng.next_u32();
    for at in 0..glb.len() {
        for value in [0x00, 0xff, (next() & 0xff) as u8] {
            let mut garbled = glb.clone();
            garbled[at] = value;
            std::fs::write(&glb_path, &garbled).unwrap();
            let _ = read_gltf(&glb_path);
        }
    }
    // Random bytes, with and without the GLB magic.
    for round in 0..200 {
        let length = (next() % 256) as usize;
        let mut bytes: Vec<u8> = (0..length).map(|_| (next() & 0xff) as u8).collect();
        if round % 2 == 0 && bytes.len() >= 12 {
            bytes[..4].copy_from_slice(b"glTF");
            bytes[4..8].copy_from_slice(&2u32.to_le_bytes());
        }
        std::fs::write(&glb_path, &bytes).unwrap();
        let _ = read_gltf(&glb_path);
    }
    // Hostile but well-formed numbers in the JSON.
    for (field, value) in [
        ("count", json!(4_000_000_000u64)),
        ("byteOffset", json!(4_000_000_000u64)),
        ("count", json!(0)),
    ] {
        let mut bin = Bin::default();
        let doc = quad_scene(&mut bin, json!([{ "mesh": 0 }]));
        bin.accessors[0][field] = value;
        let _ = read_gltf(&write(&dir, "hostile", doc, bin, Container::Glb));
    }
}

/// JSON pointers to every value in `value`.
fn pointers(value: &Value, prefix: String, out: &mut Vec<String>) {
    match value {
        Value::Object(map) => {
            for (key, child) in map {
                pointers(child, format!("{prefix}/{key}"), out);
            }
        }
        Value::Array(items) => {
            for (i, child) in items.iter().enumerate() {
                pointers(child, format!("{prefix}/{i}"), out);
            }
        }
        _ => {}
    }
    out.push(prefix);
}

#[test]
fn hostile_json_values_give_errors_not_panics() {
    // A document using most of what the importer reads (indices, UVs, a texture in a buffer
    // view, a sparse accessor, a mirrored node), with every value replaced in turn by
    // something hostile or every object losing each key in turn. Any result but a panic is
    // fine; the unmodified document must import.
    let dir = scratch_dir("hostile");
    let mut bin = Bin::default();
    let mut doc = textured_quad(&mut bin, None, 0);
    add_sparse_triangle(&mut bin, &mut doc);
    let bytes = bin.bytes.clone();
    doc["asset"] = json!({ "version": "2.0" });
    doc["bufferViews"] = Value::Array(bin.views);
    doc["accessors"] = Value::Array(bin.accessors);
    doc["buffers"] = json!([{ "byteLength": bytes.len() }]);
    let path = dir.join("hostile.glb");
    std::fs::write(&path, glb_bytes(&doc, &bytes)).unwrap();
    let desc = read(&path);
    assert_eq!(desc.polygons.len(), 3);

    let replacements = [
        json!(0),
        json!(1),
        json!(3),
        json!(255),
        json!(65535),
        json!(4_294_967_295u64),
        json!(18_446_744_073_709_551_615u64),
        json!(-1),
        json!(0.5),
        json!(1e30),
        json!(5121),
        json!(5125),
        json!("%FF%FE.png"),
        json!("data:,"),
        json!("http://example.com/x.bin"),
        json!(null),
        json!([]),
        json!({}),
    ];
    let mut all = Vec::new();
    pointers(&doc, String::new(), &mut all);
    let mut runs = 0;
    for pointer in &all {
        if pointer.is_empty() {
            continue;
        }
        let mut variants = Vec::new();
        for replacement in &replacements {
            let mut mutated = doc.clone();
            *mutated.pointer_mut(pointer).unwrap() = replacement.clone();
            variants.push(mutated);
        }
        if let Some(Value::Object(map)) = doc.pointer(pointer) {
            for key in map.keys() {
                let mut mutated = doc.clone();
                if let Some(Value::Object(m)) = mutated.pointer_mut(pointer) {
                    m.remove(key);
                }
                variants.push(mutated);
            }
        }
        for mutated in variants {
            std::fs::write(&path, glb_bytes(&mutated, &bytes)).unwrap();
            let _ = read_gltf(&path);
            runs += 1;
        }
    }
    assert!(runs > 500, "{runs} variants");
}

// ---------------------------------------------------------------------------------------------
// The real scenes
// ---------------------------------------------------------------------------------------------

fn bounding_box(desc: &MeshDesc) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in desc.polygons.iter().flat_map(|p| &p.vertices) {
        for c in 0..3 {
            lo[c] = lo[c].min(v[c]);
            hi[c] = hi[c].max(v[c]);
        }
    }
    (lo, hi)
}

/// Reads one of the repository's third-party scenes (`scenes/third-party/`, byte-identical
/// copies of the shared scene collection).
fn third_party_scene(path: &str) -> MeshDesc {
    read(
        &Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenes/third-party"
        ))
        .join(path),
    )
}

#[test]
fn living_room_scene() {
    let desc = third_party_scene("living-room/living_room.glb");
    assert_eq!(desc.polygons.len(), 5088);
    assert!(desc.polygons.iter().all(|p| p.vertices.len() == 3));
    assert_eq!(desc.materials.len(), 7);
    let names: Vec<&str> = desc.materials.iter().map(|m| m.name.as_str()).collect();
    for name in ["wall", "ceiling", "window_frame", "exterior_wall", "grass"] {
        assert!(names.contains(&name), "{names:?}");
    }
    assert!(
        desc.materials
            .iter()
            .all(|m| m.emitted_radiance == [0.0; 3])
    );
    assert!(desc.textures.is_empty());
    let (lo, hi) = bounding_box(&desc);
    assert_abs_diff_eq!(lo[..], [-5.0, -1.5, -2.5][..], epsilon = 0.01);
    assert_abs_diff_eq!(hi[..], [5.0, 4.0, 12.0][..], epsilon = 0.01);
    eprintln!("living room warnings: {:?}", desc.warnings);
}

#[test]
fn zdm2_scene() {
    let desc = third_party_scene("zdm2/zdm2.glb");
    assert_eq!(desc.polygons.len(), 58772);
    assert_eq!(desc.materials.len(), 1);
    assert_eq!(desc.materials[0].name, "default");
    assert_eq!(desc.materials[0].reflectance, [1.0, 1.0, 1.0]);
    assert!(
        desc.polygons
            .iter()
            .all(|p| p.material == 0 && p.uvs.is_none())
    );
    let (lo, hi) = bounding_box(&desc);
    assert_abs_diff_eq!(lo[..], [-33.88, -11.97, -29.29][..], epsilon = 0.01);
    assert_abs_diff_eq!(hi[..], [43.32, 23.98, 30.31][..], epsilon = 0.01);
    eprintln!("zdm2 warnings: {:?}", desc.warnings);
}

// ---------------------------------------------------------------------------------------------
// Emissive textures
// ---------------------------------------------------------------------------------------------

/// sRGB 188 decoded to linear.
const SRGB_188: f64 = 0.502_886;

/// A 16×2 PNG: the left 8 columns sRGB (188, 0, 0), the right 8 (0, 0, 255).
fn red_blue_png() -> Vec<u8> {
    let mut image = image::RgbImage::new(16, 2);
    for (x, _, pixel) in image.enumerate_pixels_mut() {
        *pixel = if x < 8 {
            image::Rgb([188, 0, 0])
        } else {
            image::Rgb([0, 0, 255])
        };
    }
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .unwrap();
    bytes
}

/// Three quads in z = 0 with the red/blue emissive texture, emissiveFactor (1, 0.5, 1) ×
/// strength 2: "red" (x 0..0.5, y 0..1) mapped inside the red half (u 0.0625..0.4375), "blue"
/// (x 0.5..1) inside the blue half (u 0.5625..0.9375), both clear of the texels' bilinear
/// blend, and "both" (x 0..1, y 2..3) spanning the whole texture (u 0..1).
fn emissive_document(bin: &mut Bin) -> Value {
    let quad = |x0: f32, x1: f32, y0: f32| {
        [
            [x0, y0, 0.0],
            [x1, y0, 0.0],
            [x1, y0 + 1.0, 0.0],
            [x0, y0 + 1.0, 0.0],
        ]
    };
    // glTF UVs: v runs downwards; the rows are equal, so any v in the image will do.
    let uv = |u0: f32, u1: f32| [[u0, 0.75], [u1, 0.75], [u1, 0.25], [u0, 0.25]];
    let mut meshes = Vec::new();
    for (x0, x1, y0, u0, u1) in [
        (0.0, 0.5, 0.0, 0.0625, 0.4375),
        (0.5, 1.0, 0.0, 0.5625, 0.9375),
        (0.0, 1.0, 2.0, 0.0, 1.0),
    ] {
        let positions = bin.positions(&quad(x0, x1, y0));
        let uvs = bin.uvs(&uv(u0, u1));
        let indices = bin.indices(&QUAD_INDICES);
        meshes.push(json!({ "primitives": [{
            "attributes": { "POSITION": positions, "TEXCOORD_0": uvs },
            "indices": indices,
            "material": 0,
        }]}));
    }
    let image = bin.view(&red_blue_png());
    json!({
        "extensionsUsed": ["KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{ "nodes": [0, 1, 2] }],
        "nodes": [
            { "name": "red", "mesh": 0 },
            { "name": "blue", "mesh": 1 },
            { "name": "both", "mesh": 2 },
        ],
        "meshes": meshes,
        "images": [{ "bufferView": image, "mimeType": "image/png", "name": "red-blue" }],
        "samplers": [{ "magFilter": 9729, "minFilter": 9729 }],
        "textures": [{ "source": 0, "sampler": 0 }],
        "materials": [{
            "name": "screen",
            "pbrMetallicRoughness": { "baseColorFactor": [0.5, 0.5, 0.5, 1.0],
                                      "metallicFactor": 0.0 },
            "emissiveFactor": [1.0, 0.5, 1.0],
            "emissiveTexture": { "index": 0 },
            "extensions": { "KHR_materials_emissive_strength": { "emissiveStrength": 2.0 } },
        }],
    })
}

/// Σ A·E per channel over the elements of the surfaces whose name starts with `group`, with
/// their area.
fn group_power(
    scene: &radiosity::scene::Scene,
    mesh: &radiosity::mesh::Mesh,
    emission: &[[f64; 3]],
    group: &str,
) -> ([f64; 3], f64) {
    let (mut power, mut area) = ([0.0; 3], 0.0);
    for (s, surface) in scene.surfaces.iter().enumerate() {
        if !surface.name.starts_with(&format!("{group}#")) {
            continue;
        }
        area += surface.polygon.area;
        for id in &mesh.surface_elements[s] {
            let e = &mesh.elements[id.0 as usize];
            for c in 0..3 {
                power[c] += e.area * emission[id.0 as usize][c];
            }
        }
    }
    (power, area)
}

#[test]
fn emissive_texture_modulates_element_emission() {
    use radiosity::mesh::reflectance::{element_emissions, surface_emissions};
    use radiosity::mesh::{Mesh, MeshOptions};
    use std::f64::consts::PI;

    let dir = scratch_dir("emissive-texture");
    let mut bin = Bin::default();
    let doc = emissive_document(&mut bin);
    let path = write(&dir, "emissive", doc, bin, Container::Embedded);
    let desc = read(&path);
    assert!(desc.warnings.is_empty(), "{:?}", desc.warnings);
    assert_eq!(desc.textures.len(), 1);
    assert_eq!(desc.materials[0].emission_texture, Some(0));
    assert_eq!(desc.materials[0].reflectance_texture, None);
    assert_eq!(desc.materials[0].emitted_radiance, [2.0, 1.0, 2.0]);
    let texels = &desc.textures[0].pixels;
    assert!(
        (f64::from(texels[0][0]) - SRGB_188).abs() < 1e-5,
        "{texels:?}"
    );
    assert_eq!(texels[15], [0.0, 0.0, 1.0]);

    let scene = radiosity::prelude::load_scene(&path).unwrap();
    assert!(scene.has_emitter());
    assert_eq!(scene.surfaces.len(), 6, "three quads of two triangles");
    assert!(scene.surfaces.iter().all(|s| s.emission_texture.is_some()));
    let mesh = Mesh::build(
        &scene,
        &MeshOptions {
            target_elements: 400,
            max_element_area: None,
        },
    )
    .unwrap();
    let emission = element_emissions(&scene, &mesh);
    // E = π · factor × strength × texel.
    let red = [PI * 2.0 * SRGB_188, 0.0, 0.0];
    let blue = [0.0, 0.0, PI * 2.0];
    let mut seen = [0usize; 2];
    for (e, emitted) in mesh.elements.iter().zip(&emission) {
        let name = &scene.surfaces[e.surface.0 as usize].name;
        let expected = if name.starts_with("red#") {
            seen[0] += 1;
            red
        } else if name.starts_with("blue#") {
            seen[1] += 1;
            blue
        } else {
            continue;
        };
        assert_abs_diff_eq!(emitted[..], expected[..], epsilon = 1e-5);
    }
    assert!(seen[0] > 10 && seen[1] > 10, "{seen:?}");

    // Power: each half emits its area × factor × π × texel; the emitters the final gather and
    // the path tracer sample carry the surface's mean, so the same power.
    let per_surface = surface_emissions(&scene, &mesh, &emission);
    for (group, texel) in [("red", red), ("blue", blue)] {
        let (power, area) = group_power(&scene, &mesh, &emission, group);
        assert_abs_diff_eq!(area, 0.5, epsilon = 1e-12);
        for c in 0..3 {
            assert_abs_diff_eq!(power[c], area * texel[c], epsilon = 1e-5);
        }
    }
    for (s, surface) in scene.surfaces.iter().enumerate() {
        let mut sum = [0.0; 3];
        for id in &mesh.surface_elements[s] {
            let e = &mesh.elements[id.0 as usize];
            for c in 0..3 {
                sum[c] += e.area * emission[id.0 as usize][c];
            }
        }
        for c in 0..3 {
            let exact = surface.polygon.area * per_surface[s][c];
            assert!((sum[c] - exact).abs() <= 1e-12 * (1.0 + exact), "{s} {c}");
        }
    }

    // The quad across the whole texture: over one period of the (wrapping) bilinear texture
    // the mean is the texels' mean, half red and half blue; the 4 × 4 samples per element
    // approximate the blend between them.
    let (power, area) = group_power(&scene, &mesh, &emission, "both");
    assert_abs_diff_eq!(area, 1.0, epsilon = 1e-12);
    let mean = [0.5 * red[0], 0.0, 0.5 * blue[2]];
    eprintln!("spanning quad: power {power:?}, area × mean {mean:?}");
    for c in [0, 2] {
        assert!(
            (power[c] - mean[c]).abs() < 1e-3 * mean[c],
            "channel {c}: {} vs {}",
            power[c],
            mean[c]
        );
    }
    assert_eq!(power[1], 0.0);
}

#[test]
fn missing_emissive_texture_is_a_warning() {
    let dir = scratch_dir("emissive-missing");
    let mut bin = Bin::default();
    let mut doc = emissive_document(&mut bin);
    doc["images"] = json!([{ "uri": "missing.png" }]);
    let path = write(&dir, "missing-emissive", doc, bin, Container::Embedded);
    let desc = read(&path);
    assert!(desc.textures.is_empty());
    assert_eq!(desc.materials[0].emission_texture, None);
    assert_eq!(desc.materials[0].emitted_radiance, [2.0, 1.0, 2.0]);
    assert!(desc.polygons.iter().all(|p| p.uvs.is_none()));
    assert_eq!(desc.warnings.len(), 1, "{:?}", desc.warnings);
    let warning = &desc.warnings[0];
    assert!(warning.contains("missing-emissive.gltf") && warning.contains("missing.png"));
    assert!(
        warning.contains("emissive texture of material \"screen\""),
        "{warning}"
    );
    assert!(warning.contains("emissiveFactor alone"), "{warning}");

    // The scene emits the factor alone, uniformly: E = π · (2, 1, 2).
    let scene = radiosity::prelude::load_scene(&path).unwrap();
    let mesh = radiosity::mesh::Mesh::build(
        &scene,
        &radiosity::mesh::MeshOptions {
            target_elements: 50,
            max_element_area: None,
        },
    )
    .unwrap();
    let pi = std::f64::consts::PI;
    for e in radiosity::mesh::reflectance::element_emissions(&scene, &mesh) {
        assert_abs_diff_eq!(e[..], [2.0 * pi, pi, 2.0 * pi][..], epsilon = 1e-12);
    }
}
