//! Tests of `radiosity export`: the files are read back here with nothing but the standard
//! library and serde_json (GLB chunks, glTF accessors, binary PLY), so that a bug in the writer
//! cannot be hidden by the same bug in a reader; and the Khronos glTF validator checks the
//! glTF files against the specification.
//!
//! Each test works in its own directory under the system temporary directory, removed at the
//! end, and meshes coarsely so that an export takes well under a second.

use radiosity::mesh::{Mesh, MeshOptions};
use radiosity::scene::Scene;
use radiosity::scene::builtin::cornell_box;
use serde_json::Value;
use std::fs;
use std::ops::Range;
use std::path::Path;
use std::process::{Command, Output};

mod common;

use common::{Scratch, describe};
/// The element target of every export here.
const ELEMENTS: usize = 100;

/// The radiance of the Cornell box's light, W/(m²·sr) (its emission is π times this).
const LIGHT_RADIANCE: [f32; 3] = [17.0, 12.0, 4.0];

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// Runs `radiosity export SCENE -o OUTPUT --quality draft --elements 100 EXTRA...` in `dir`:
/// the draft preset's uniform mesh is the one `mesh_of` builds, so the files can be compared
/// with it vertex for vertex.
fn export(dir: &Scratch, scene: &str, output: &str, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_radiosity"))
        .args([
            "export",
            scene,
            "-o",
            output,
            "--quality",
            "draft",
            "--elements",
        ])
        .arg(ELEMENTS.to_string())
        .args(extra)
        .current_dir(dir.dir())
        .output()
        .expect("start the radiosity binary")
}

fn export_ok(dir: &Scratch, scene: &str, output: &str, extra: &[&str]) -> Output {
    let out = export(dir, scene, output, extra);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&out));
    out
}

/// The mesh `radiosity export --elements 100` builds of `scene`.
fn mesh_of(scene: &Scene) -> Mesh {
    let options = MeshOptions {
        target_elements: ELEMENTS,
        max_element_area: None,
    };
    Mesh::build(scene, &options).expect("mesh the scene")
}

/// Triangles over both sheets: a back element covers its front twin's triangles again.
fn sheet_triangles(mesh: &Mesh) -> usize {
    mesh.element_triangles.iter().map(|r| r.len()).sum()
}

// ---------------------------------------------------------------------------------------------
// Readers
// ---------------------------------------------------------------------------------------------

/// A glTF primitive as read back: its material and its ranges of the concatenated arrays.
#[derive(Debug, PartialEq)]
struct Primitive {
    material: String,
    base_color: [f64; 4],
    /// emissiveFactor × emissiveStrength: the emitted radiance.
    emission: [f64; 3],
    vertices: Range<usize>,
    triangles: Range<usize>,
}

/// One export as read back, primitives concatenated in order; indices are into the
/// concatenated vertex arrays.
#[derive(Debug, Default, PartialEq)]
struct Exported {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    /// COLOR_0 (glTF only).
    colours: Vec<[f32; 3]>,
    /// `_RADIANCE` (glTF) or the vertex colour (PLY).
    radiance: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
    primitives: Vec<Primitive>,
}

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"))
}

fn f32_at(bytes: &[u8], at: usize) -> f32 {
    f32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"))
}

fn usize_of(value: &Value) -> usize {
    value.as_u64().expect("an unsigned integer") as usize
}

/// Reads a GLB: header, JSON chunk (padded with spaces), BIN chunk (padded with zeros).
fn read_glb(path: &Path) -> (Value, Vec<u8>) {
    let bytes = fs::read(path).expect("read the GLB");
    assert_eq!(&bytes[0..4], b"glTF", "magic");
    assert_eq!(u32_at(&bytes, 4), 2, "GLB version");
    assert_eq!(
        u32_at(&bytes, 8) as usize,
        bytes.len(),
        "total length in the header"
    );
    let json_len = u32_at(&bytes, 12) as usize;
    assert_eq!(&bytes[16..20], b"JSON", "first chunk type");
    assert_eq!(json_len % 4, 0, "JSON chunk padded to 4 bytes");
    let json_bytes = &bytes[20..20 + json_len];
    let doc: Value = serde_json::from_slice(json_bytes).expect("the JSON chunk parses");
    let bin_start = 20 + json_len;
    let bin_len = u32_at(&bytes, bin_start) as usize;
    assert_eq!(
        &bytes[bin_start + 4..bin_start + 8],
        b"BIN\0",
        "second chunk type"
    );
    assert_eq!(bin_len % 4, 0, "BIN chunk padded to 4 bytes");
    assert_eq!(
        bin_start + 8 + bin_len,
        bytes.len(),
        "nothing after the BIN chunk"
    );
    let bin = bytes[bin_start + 8..].to_vec();
    let declared = usize_of(&doc["buffers"][0]["byteLength"]);
    assert!(
        declared <= bin.len() && bin.len() - declared < 4,
        "buffer byteLength"
    );
    assert!(
        doc["buffers"][0].get("uri").is_none(),
        "the GLB buffer is the BIN chunk"
    );
    (doc, bin)
}

/// Reads a .gltf and the buffer its (relative) URI names.
fn read_gltf(path: &Path) -> (Value, Vec<u8>) {
    let doc: Value =
        serde_json::from_slice(&fs::read(path).expect("read the glTF")).expect("it parses");
    let uri = doc["buffers"][0]["uri"]
        .as_str()
        .expect("an external buffer");
    let bin_path = path.parent().expect("a directory").join(uri);
    let bin = fs::read(&bin_path).expect("read the .bin the URI names");
    assert_eq!(
        usize_of(&doc["buffers"][0]["byteLength"]),
        bin.len(),
        "buffer byteLength"
    );
    (doc, bin)
}

/// The elements of a FLOAT VEC3 accessor, following its buffer view (offset, stride).
fn read_vec3(doc: &Value, bin: &[u8], index: usize) -> Vec<[f32; 3]> {
    let acc = &doc["accessors"][index];
    assert_eq!(acc["componentType"], 5126, "FLOAT");
    assert_eq!(acc["type"], "VEC3");
    let view = &doc["bufferViews"][usize_of(&acc["bufferView"])];
    assert_eq!(view["target"], 34962, "ARRAY_BUFFER");
    let base =
        view.get("byteOffset").map_or(0, usize_of) + acc.get("byteOffset").map_or(0, usize_of);
    let stride = view.get("byteStride").map_or(12, usize_of);
    assert_eq!(base % 4, 0, "aligned");
    let count = usize_of(&acc["count"]);
    let view_end = view.get("byteOffset").map_or(0, usize_of) + usize_of(&view["byteLength"]);
    assert!(
        base + (count - 1) * stride + 12 <= view_end,
        "inside its view"
    );
    (0..count)
        .map(|k| {
            let at = base + k * stride;
            [f32_at(bin, at), f32_at(bin, at + 4), f32_at(bin, at + 8)]
        })
        .collect()
}

/// The elements of an UNSIGNED_INT SCALAR index accessor.
fn read_indices(doc: &Value, bin: &[u8], index: usize) -> Vec<u32> {
    let acc = &doc["accessors"][index];
    assert_eq!(acc["componentType"], 5125, "UNSIGNED_INT");
    assert_eq!(acc["type"], "SCALAR");
    let view = &doc["bufferViews"][usize_of(&acc["bufferView"])];
    assert_eq!(view["target"], 34963, "ELEMENT_ARRAY_BUFFER");
    assert!(
        view.get("byteStride").is_none(),
        "index views have no stride"
    );
    let base =
        view.get("byteOffset").map_or(0, usize_of) + acc.get("byteOffset").map_or(0, usize_of);
    assert_eq!(base % 4, 0, "aligned");
    (0..usize_of(&acc["count"]))
        .map(|k| u32_at(bin, base + 4 * k))
        .collect()
}

fn f64s<const N: usize>(value: &Value) -> [f64; N] {
    let array = value.as_array().expect("an array");
    assert_eq!(array.len(), N);
    std::array::from_fn(|k| array[k].as_f64().expect("a number"))
}

/// Follows the document's one mesh, primitive by primitive.
fn from_gltf(doc: &Value, bin: &[u8]) -> Exported {
    let mut out = Exported::default();
    let meshes = doc["meshes"].as_array().expect("meshes");
    assert_eq!(meshes.len(), 1, "one mesh");
    assert_eq!(doc["nodes"][0]["mesh"], 0);
    assert_eq!(doc["scenes"][usize_of(&doc["scene"])]["nodes"][0], 0);
    for primitive in meshes[0]["primitives"].as_array().expect("primitives") {
        let mode = primitive.get("mode").map_or(4, usize_of);
        assert_eq!(mode, 4, "TRIANGLES");
        let attribute = |name: &str| usize_of(&primitive["attributes"][name]);
        let positions = read_vec3(doc, bin, attribute("POSITION"));
        let accessor = &doc["accessors"][attribute("POSITION")];
        let (lo, hi) = bounds(&positions);
        assert_eq!(
            f64s::<3>(&accessor["min"]),
            lo.map(f64::from),
            "POSITION min"
        );
        assert_eq!(
            f64s::<3>(&accessor["max"]),
            hi.map(f64::from),
            "POSITION max"
        );
        let normals = read_vec3(doc, bin, attribute("NORMAL"));
        let colours = read_vec3(doc, bin, attribute("COLOR_0"));
        let radiance = read_vec3(doc, bin, attribute("_RADIANCE"));
        let n = positions.len();
        assert!(normals.len() == n && colours.len() == n && radiance.len() == n);
        let indices = read_indices(doc, bin, usize_of(&primitive["indices"]));
        assert_eq!(indices.len() % 3, 0);
        assert!(
            indices.iter().all(|&i| (i as usize) < n),
            "indices inside the primitive"
        );

        let material = &doc["materials"][usize_of(&primitive["material"])];
        let pbr = &material["pbrMetallicRoughness"];
        assert_eq!(pbr["metallicFactor"].as_f64(), Some(0.0), "not metallic");
        assert_eq!(
            pbr.get("roughnessFactor").map_or(Some(1.0), Value::as_f64),
            Some(1.0)
        );
        let strength =
            material["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"]
                .as_f64()
                .unwrap_or(1.0);
        let factor = material.get("emissiveFactor").map_or([0.0; 3], f64s::<3>);
        assert!(
            factor.iter().all(|f| (0.0..=1.0).contains(f)),
            "emissiveFactor in [0, 1]"
        );

        let first_vertex = out.positions.len();
        let first_triangle = out.triangles.len();
        out.positions.extend(positions);
        out.normals.extend(normals);
        out.colours.extend(colours);
        out.radiance.extend(radiance);
        out.triangles.extend(
            indices
                .chunks(3)
                .map(|t| [0, 1, 2].map(|k| t[k] + first_vertex as u32)),
        );
        out.primitives.push(Primitive {
            material: material["name"]
                .as_str()
                .expect("a material name")
                .to_string(),
            base_color: f64s::<4>(&pbr["baseColorFactor"]),
            emission: factor.map(|f| f * strength),
            vertices: first_vertex..out.positions.len(),
            triangles: first_triangle..out.triangles.len(),
        });
    }
    out
}

/// Reads the binary little-endian PLY the exporter writes, checking its header.
fn read_ply(path: &Path) -> Exported {
    let bytes = fs::read(path).expect("read the PLY");
    let end = b"end_header\n";
    let header_end = bytes
        .windows(end.len())
        .position(|w| w == end)
        .expect("an end_header line")
        + end.len();
    let header = std::str::from_utf8(&bytes[..header_end]).expect("an ASCII header");
    assert!(header.is_ascii());
    let lines: Vec<&str> = header.lines().collect();
    assert_eq!(lines[0], "ply");
    assert_eq!(lines[1], "format binary_little_endian 1.0");
    assert!(
        lines.iter().any(|l| l.starts_with("comment")
            && l.contains("linear")
            && l.contains("radiance in W/(m^2*sr)")),
        "a comment gives the colours' meaning and unit:\n{header}"
    );
    let body: Vec<&str> = lines
        .iter()
        .copied()
        .filter(|l| !l.starts_with("comment"))
        .collect();
    let count = |prefix: &str| -> usize {
        body.iter()
            .find_map(|l| l.strip_prefix(prefix))
            .expect("an element line")
            .parse()
            .expect("a count")
    };
    let vertices = count("element vertex ");
    let faces = count("element face ");
    let expected_properties = [
        "property float x",
        "property float y",
        "property float z",
        "property float nx",
        "property float ny",
        "property float nz",
        "property float red",
        "property float green",
        "property float blue",
    ];
    assert_eq!(&body[3..12], &expected_properties, "vertex properties");
    assert_eq!(body[12], format!("element face {faces}"));
    assert_eq!(body[13], "property list uchar uint vertex_indices");
    assert_eq!(body[14], "end_header");
    assert_eq!(
        bytes.len(),
        header_end + vertices * 36 + faces * 13,
        "file size"
    );

    let mut out = Exported::default();
    let mut at = header_end;
    let vec3 = |at: &mut usize| {
        let v = [
            f32_at(&bytes, *at),
            f32_at(&bytes, *at + 4),
            f32_at(&bytes, *at + 8),
        ];
        *at += 12;
        v
    };
    for _ in 0..vertices {
        out.positions.push(vec3(&mut at));
        out.normals.push(vec3(&mut at));
        out.radiance.push(vec3(&mut at));
    }
    for _ in 0..faces {
        assert_eq!(bytes[at], 3, "triangles only");
        let t = [0, 1, 2].map(|k| u32_at(&bytes, at + 1 + 4 * k));
        assert!(t.iter().all(|&i| (i as usize) < vertices));
        out.triangles.push(t);
        at += 13;
    }
    out
}

fn bounds(points: &[[f32; 3]]) -> ([f32; 3], [f32; 3]) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Unit normals, and every triangle counter-clockwise about the normals of its vertices (so
/// that viewers cull the right side).
fn assert_normals_and_winding(e: &Exported) {
    for n in &e.normals {
        assert!((dot(*n, *n).sqrt() - 1.0).abs() < 1e-5, "unit normal {n:?}");
    }
    for t in &e.triangles {
        let [a, b, c] = t.map(|i| e.positions[i as usize]);
        let geometric = cross(sub(b, a), sub(c, a));
        for &i in t {
            assert!(
                dot(geometric, e.normals[i as usize]) > 0.0,
                "winding of {t:?}"
            );
        }
    }
}

fn assert_colours_valid(e: &Exported) {
    for l in &e.radiance {
        assert!(
            l.iter().all(|x| x.is_finite() && *x >= 0.0),
            "radiance {l:?}"
        );
    }
}

/// A glTF export and a PLY export hold the same vertices and triangles, bit for bit (PLY has
/// no COLOR_0 and no primitives; its colour is `_RADIANCE`).
fn assert_same_as_ply(gltf: &Exported, ply: &Exported) {
    assert_eq!(gltf.positions, ply.positions, "positions");
    assert_eq!(gltf.normals, ply.normals, "normals");
    assert_eq!(gltf.radiance, ply.radiance, "radiance");
    assert_eq!(gltf.triangles, ply.triangles, "triangles");
}

// ---------------------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------------------

#[test]
fn cornell_box_exports_agree_with_the_mesh_and_with_each_other() {
    let dir = Scratch::new("cornell");
    let glb_run = export_ok(&dir, "cornell", "box.glb", &[]);
    export_ok(&dir, "cornell", "box.gltf", &["--quiet"]);
    export_ok(&dir, "cornell", "box.ply", &["--quiet"]);
    assert_eq!(
        dir.entries(),
        ["box.bin", "box.glb", "box.gltf", "box.ply"],
        "no temporaries"
    );

    let scene = cornell_box();
    let mesh = mesh_of(&scene);
    let (glb_doc, glb_bin) = read_glb(&dir.path("box.glb"));
    let (gltf_doc, gltf_bin) = read_gltf(&dir.path("box.gltf"));
    let glb = from_gltf(&glb_doc, &glb_bin);
    let gltf = from_gltf(&gltf_doc, &gltf_bin);
    let ply = read_ply(&dir.path("box.ply"));

    // Counts: what the mesh has, in every format.
    assert_eq!(glb.positions.len(), mesh.vertices.len(), "vertices");
    assert_eq!(glb.triangles.len(), sheet_triangles(&mesh), "triangles");
    let stderr = String::from_utf8_lossy(&glb_run.stderr);
    let summary = format!(
        "({} vertices, {} triangles, ",
        mesh.vertices.len(),
        sheet_triangles(&mesh)
    );
    assert!(
        stderr.contains("wrote box.glb") && stderr.contains(&summary),
        "{stderr}"
    );

    // The same solve gives the same numbers in every container.
    assert_eq!(glb, gltf, "GLB and glTF hold the same data");
    assert_same_as_ply(&gltf, &ply);

    // Positions round-trip: the mesh's vertices as f32, and the box's extent.
    let key = |p: &[f32; 3]| p.map(f32::to_bits);
    let mut written: Vec<_> = ply.positions.iter().map(key).collect();
    let mut meshed: Vec<_> = mesh
        .vertices
        .iter()
        .map(|v| key(&v.as_vec3().to_array()))
        .collect();
    written.sort_unstable();
    meshed.sort_unstable();
    assert_eq!(written, meshed, "the mesh's vertex positions");
    let (lo, hi) = bounds(&ply.positions);
    for (got, want) in lo
        .iter()
        .chain(&hi)
        .zip([0.0, 0.0, 0.0, 0.556, 0.5488, 0.5592])
    {
        assert!(
            (f64::from(*got) - want).abs() < 1e-6,
            "bounds {lo:?} {hi:?}"
        );
    }

    assert_normals_and_winding(&gltf);
    assert_normals_and_winding(&ply);
    assert_colours_valid(&gltf);
    assert_colours_valid(&ply);
    // COLOR_0 is the radiance clamped to [0, 1] (glTF requires the range of COLOR_0).
    for (c, l) in gltf.colours.iter().zip(&gltf.radiance) {
        assert_eq!(*c, l.map(|x| x.min(1.0)), "COLOR_0 against _RADIANCE");
    }

    // One primitive per material, carrying the scene's materials.
    let mut names: Vec<&str> = gltf
        .primitives
        .iter()
        .map(|p| p.material.as_str())
        .collect();
    let mut scene_names: Vec<&str> = scene.materials.iter().map(|m| m.name.as_str()).collect();
    names.sort_unstable();
    scene_names.sort_unstable();
    assert_eq!(names, scene_names, "one primitive per material");
    for p in &gltf.primitives {
        let m = scene
            .materials
            .iter()
            .find(|m| m.name == p.material)
            .expect("a scene material");
        for k in 0..3 {
            assert!((p.base_color[k] - m.reflectance[k]).abs() < 1e-6, "{p:?}");
            let radiance = m.emission[k] / std::f64::consts::PI;
            assert!(
                (p.emission[k] - radiance).abs() < 1e-4 * radiance.max(1.0),
                "{p:?}"
            );
        }
        assert_eq!(p.base_color[3], 1.0);
    }

    // The light is a pure emitter: B = E = π·L, at every one of its vertices.
    let light = gltf
        .primitives
        .iter()
        .find(|p| p.material == "light")
        .expect("the light");
    assert!(!light.vertices.is_empty());
    for v in light.vertices.clone() {
        for (k, want) in LIGHT_RADIANCE.iter().enumerate() {
            assert!(
                (gltf.radiance[v][k] - want).abs() < 1e-3,
                "{:?}",
                gltf.radiance[v]
            );
            assert!(
                (ply.radiance[v][k] - want).abs() < 1e-3,
                "{:?}",
                ply.radiance[v]
            );
            assert_eq!(gltf.colours[v][k], 1.0, "clamped COLOR_0");
        }
    }
    // Walls are lit, below the light's brightness.
    let white = gltf
        .primitives
        .iter()
        .find(|p| p.material == "white")
        .expect("white walls");
    assert!(
        white
            .vertices
            .clone()
            .any(|v| gltf.radiance[v].iter().all(|&x| x > 0.0))
    );

    // The asset says what the numbers are, and the extension it uses.
    let asset = &gltf_doc["asset"];
    assert_eq!(asset["version"], "2.0");
    assert_eq!(
        asset["generator"],
        format!("radiosity {}", env!("CARGO_PKG_VERSION"))
    );
    let units = asset["extras"]["units"].as_str().expect("a units note");
    assert!(
        units.contains("W/(m²·sr)") && units.contains("COLOR_0"),
        "{units}"
    );
    assert_eq!(
        gltf_doc["extensionsUsed"],
        serde_json::json!(["KHR_materials_emissive_strength"])
    );
}

#[test]
fn two_sided_surfaces_export_both_sheets_with_their_own_vertices() {
    let dir = Scratch::new("two-sided");
    // A two-sided panel at y = 0.5 between a light below it (facing up) and the floor.
    let scene_json = serde_json::json!({
        "units": "m",
        "materials": {
            "lamp": { "emission": [10.0, 10.0, 10.0] },
            "grey": { "reflectance": [0.5, 0.5, 0.5] },
            "panel": { "reflectance": [0.8, 0.6, 0.4] }
        },
        "surfaces": [
            { "name": "floor", "material": "grey",
              "polygon": [[-1, 0, -1], [-1, 0, 1], [1, 0, 1], [1, 0, -1]] },
            { "name": "lamp", "material": "lamp",
              "polygon": [[-0.2, 0.2, -0.2], [-0.2, 0.2, 0.2], [0.2, 0.2, 0.2], [0.2, 0.2, -0.2]] },
            { "name": "panel", "material": "panel", "two_sided": true,
              "polygon": [[-0.5, 0.5, -0.5], [-0.5, 0.5, 0.5], [0.5, 0.5, 0.5], [0.5, 0.5, -0.5]] }
        ]
    });
    let scene_path = dir.path("panel.json");
    fs::write(
        &scene_path,
        serde_json::to_string(&scene_json).expect("json"),
    )
    .expect("write");
    export_ok(&dir, "panel.json", "panel.glb", &["--quiet"]);
    export_ok(&dir, "panel.json", "panel.ply", &["--quiet"]);

    let scene = radiosity::io::scene_file::load_scene(&scene_path).expect("load the scene");
    let mesh = mesh_of(&scene);
    let (doc, bin) = read_glb(&dir.path("panel.glb"));
    let glb = from_gltf(&doc, &bin);
    let ply = read_ply(&dir.path("panel.ply"));
    assert_eq!(glb.positions.len(), mesh.vertices.len());
    assert_eq!(glb.triangles.len(), sheet_triangles(&mesh));
    assert_same_as_ply(&glb, &ply);
    assert_normals_and_winding(&glb);
    assert_colours_valid(&glb);

    let panel = glb
        .primitives
        .iter()
        .find(|p| p.material == "panel")
        .expect("the panel");
    let panel_surface = scene
        .surfaces
        .iter()
        .position(|s| s.name == "panel")
        .expect("panel");
    let front_triangles: usize = mesh.surface_elements[panel_surface]
        .iter()
        .filter(|e| mesh.element(**e).side == radiosity::mesh::Side::Front)
        .map(|e| mesh.element_triangles[e.0 as usize].len())
        .sum();
    assert_eq!(panel.triangles.len(), 2 * front_triangles, "both sheets");
    let up = panel
        .vertices
        .clone()
        .filter(|&v| glb.normals[v] == [0.0, 1.0, 0.0])
        .count();
    let down = panel
        .vertices
        .clone()
        .filter(|&v| glb.normals[v] == [0.0, -1.0, 0.0])
        .count();
    assert_eq!(
        up + down,
        panel.vertices.len(),
        "flat sheets have the element normal"
    );
    assert_eq!(up, down, "each sheet has its own copy of every vertex");
    // The lamp below lights the panel's underside far more than its top.
    let mean = |facing: f32| {
        let vs: Vec<usize> = panel
            .vertices
            .clone()
            .filter(|&v| glb.normals[v][1] == facing)
            .collect();
        vs.iter().map(|&v| glb.radiance[v][0]).sum::<f32>() / vs.len() as f32
    };
    assert!(
        mean(-1.0) > 2.0 * mean(1.0),
        "underside {} top {}",
        mean(-1.0),
        mean(1.0)
    );
}

#[test]
fn the_khronos_validator_reports_no_errors() {
    let tool = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/gltf-validator");
    let install = "run `npm ci --prefix tools/gltf-validator` (needs Node.js 16 or later)";
    let node = Command::new("node").arg("--version").output();
    assert!(
        node.is_ok_and(|o| o.status.success()),
        "the glTF validator needs `node` on the PATH: install Node.js, then {install}"
    );
    assert!(
        tool.join("node_modules/gltf-validator").is_dir(),
        "the glTF validator is not installed: {install}"
    );

    let dir = Scratch::new("validator");
    export_ok(&dir, "cornell", "box.glb", &["--quiet"]);
    export_ok(&dir, "cornell", "box.gltf", &["--quiet"]);
    // With light groups: an attribute per group.
    let groups = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/two-groups.json");
    export_ok(
        &dir,
        groups.to_str().expect("UTF-8"),
        "groups.glb",
        &["--quiet"],
    );
    let out = Command::new("node")
        .arg(tool.join("validate.mjs"))
        .args([
            dir.path("box.glb"),
            dir.path("box.gltf"),
            dir.path("groups.glb"),
        ])
        .output()
        .expect("run the validator");
    let report = describe(&out);
    assert_eq!(
        out.status.code(),
        Some(0),
        "the validator found errors:\n{report}"
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    // Warnings are allowed, but print them: `cargo test -- --nocapture` shows the report.
    assert_eq!(
        stdout.matches(": 0 errors,").count(),
        3,
        "all three files validated:\n{report}"
    );
    println!("{report}");
}

#[test]
fn an_unsupported_extension_fails_before_solving_and_writes_nothing() {
    let dir = Scratch::new("bad-extension");
    for output in ["box.obj", "box"] {
        let out = export(&dir, "cornell", output, &["--quiet"]);
        assert_eq!(out.status.code(), Some(1), "{}", describe(&out));
        let stderr = String::from_utf8_lossy(&out.stderr);
        for ext in [".glb", ".gltf", ".ply"] {
            assert!(stderr.contains(ext), "names {ext}: {stderr}");
        }
        assert!(stderr.contains(output), "names the output: {stderr}");
    }
    assert!(dir.entries().is_empty(), "left behind: {:?}", dir.entries());
}

#[test]
fn extensions_are_case_insensitive() {
    let dir = Scratch::new("case");
    export_ok(&dir, "cornell", "BOX.GLB", &["--quiet"]);
    let (doc, bin) = read_glb(&dir.path("BOX.GLB"));
    assert!(!from_gltf(&doc, &bin).triangles.is_empty());
}

#[test]
fn a_gltf_that_cannot_be_written_leaves_no_buffer_behind() {
    let dir = Scratch::new("gltf-fails");
    // The .gltf name is taken by a directory: the .bin is written first, then must go again.
    fs::create_dir(dir.path("box.gltf")).expect("create the blocking directory");
    let out = export(&dir, "cornell", "box.gltf", &["--quiet"]);
    assert_eq!(out.status.code(), Some(1), "{}", describe(&out));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("box.gltf"),
        "{}",
        describe(&out)
    );
    assert_eq!(dir.entries(), ["box.gltf"], "only the blocking directory");
}

/// A scene of two light groups exports one radiance attribute per group beside the total
/// (the groups sum to it, since each is the same system with its emitters alone), each
/// vertex's surface, and a summary naming the groups' attributes and the surfaces; the
/// Khronos validator accepts the file.
#[test]
fn light_groups_and_surfaces_are_exported_per_vertex() {
    let dir = Scratch::new("groups");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/two-groups.json");
    let scene = scene.to_str().expect("a UTF-8 path");
    // A tight tolerance, so that the solves' stopping points (each within the tolerance of
    // its own exact answer) do not hide a wrong attribute.
    let tight = ["--quiet", "--tolerance", "1e-9"];
    export_ok(&dir, scene, "room.glb", &tight);
    let (doc, bin) = read_glb(&dir.path("room.glb"));
    // The same room with the ceiling lamp all but off (a billionth: still an emitter, so that
    // the form factors get the same emitter rays and the matrix is the same): its radiance is
    // the desk group's share.
    let text = fs::read_to_string(scene).expect("read the scene");
    let desk_only = text.replace("[40, 36, 30]", "[4e-8, 3.6e-8, 3e-8]");
    assert_ne!(desk_only, text);
    fs::write(dir.path("desk-only.json"), desk_only).expect("write the variant");
    export_ok(&dir, "desk-only.json", "desk.glb", &tight);
    let (desk_doc, desk_bin) = read_glb(&dir.path("desk.glb"));
    let summary = &doc["asset"]["extras"]["radiosity"];
    assert_eq!(summary["version"], 1);
    assert_eq!(summary["units"], "m");
    let groups = summary["groups"].as_array().expect("groups");
    let names: Vec<&str> = groups.iter().map(|g| g["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["ceiling", "desk"]);
    assert_eq!(groups[0]["attribute"], "_RADIANCE_G0");
    assert_eq!(groups[1]["attribute"], "_RADIANCE_G1");
    assert_eq!(groups[1]["emitters"][0], "desk lamp");
    // The desk lamp: 0.2 × 0.2 m² at [60, 30, 10] W/m².
    let power = f64s::<3>(&groups[1]["power_w"]);
    for (p, e) in power.iter().zip([60.0, 30.0, 10.0]) {
        assert!((p - 0.04 * e).abs() < 1e-9, "{power:?}");
    }
    let surfaces = summary["surfaces"].as_array().expect("surfaces");
    assert_eq!(surfaces.len(), 9);
    assert_eq!(summary["cameras"].as_array().map(Vec::len), Some(2));

    let mut vertices = 0;
    let desk_primitives = desk_doc["meshes"][0]["primitives"]
        .as_array()
        .expect("primitives");
    for (p, primitive) in doc["meshes"][0]["primitives"]
        .as_array()
        .expect("primitives")
        .iter()
        .enumerate()
    {
        let attribute = |name: &str| usize_of(&primitive["attributes"][name]);
        let desk = read_vec3(
            &desk_doc,
            &desk_bin,
            usize_of(&desk_primitives[p]["attributes"]["_RADIANCE"]),
        );
        let total = read_vec3(&doc, &bin, attribute("_RADIANCE"));
        let g0 = read_vec3(&doc, &bin, attribute("_RADIANCE_G0"));
        let g1 = read_vec3(&doc, &bin, attribute("_RADIANCE_G1"));
        let positions = read_vec3(&doc, &bin, attribute("POSITION"));
        let largest = total.iter().flatten().fold(0.0f32, |m, &x| m.max(x));
        for k in 0..total.len() {
            for c in 0..3 {
                // The desk group's share is the room with only the desk lamp on (the mesh is
                // the same: emission does not change the draft preset's uniform mesh).
                assert!(
                    (g1[k][c].max(0.0) - desk[k][c]).abs() <= 1e-5 * largest,
                    "vertex {k}: desk share {} ≠ desk-only {}",
                    g1[k][c],
                    desk[k][c]
                );
                // The shares are linear (a boundary vertex's may dip below 0); their sum,
                // clipped at 0, is the vertex's radiance.
                let sum = (g0[k][c] + g1[k][c]).max(0.0);
                assert!(
                    (sum - total[k][c]).abs() <= 1e-5 * largest,
                    "vertex {k}: {} + {} ≠ {}",
                    g0[k][c],
                    g1[k][c],
                    total[k][c]
                );
            }
        }
        // `_SURFACE`: a float scalar per vertex naming a surface whose plane holds the vertex
        // (the room is axis-aligned: each surface is flat in one coordinate).
        let acc = &doc["accessors"][attribute("_SURFACE")];
        assert_eq!(acc["type"], "SCALAR");
        assert_eq!(usize_of(&acc["count"]), positions.len());
        let view = &doc["bufferViews"][usize_of(&acc["bufferView"])];
        let base = usize_of(&view["byteOffset"]) + acc.get("byteOffset").map_or(0, usize_of);
        for (k, p) in positions.iter().enumerate() {
            let s = f32_at(&bin, base + 4 * k);
            assert_eq!(s.fract(), 0.0);
            let name = surfaces[s as usize]["name"].as_str().unwrap();
            let expected = match name {
                "floor" => Some((1, 0.0)),
                "ceiling" => Some((1, 2.5)),
                "west wall" => Some((0, 0.0)),
                "east wall" => Some((0, 4.0)),
                "north wall" => Some((2, 0.0)),
                "south wall" => Some((2, 4.0)),
                "table top" => Some((1, 0.75)),
                "ceiling lamp" => Some((1, 2.48)),
                "desk lamp" => Some((1, 1.2)),
                _ => None,
            };
            let (axis, at) = expected.expect("a surface of the scene");
            assert!((p[axis] - at).abs() < 1e-5, "vertex {k} of {name} at {p:?}");
        }
        vertices += positions.len();
    }
    assert!(vertices > 0);
    // The per-surface shares sum to the surface's radiosity too.
    for s in surfaces {
        let total = f64s::<3>(&s["radiosity_w_m2"]);
        let shares = s["group_radiosity_w_m2"].as_array().expect("shares");
        assert_eq!(shares.len(), 2);
        let (a, b) = (f64s::<3>(&shares[0]), f64s::<3>(&shares[1]));
        for c in 0..3 {
            assert!(
                (a[c] + b[c] - total[c]).abs() <= 1e-5 * total[c].max(1e-3),
                "{s}"
            );
        }
    }
}
