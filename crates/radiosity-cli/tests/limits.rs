//! Issue 16, items 2, 3 and 6: coordinates in the documented range that the solver cannot
//! hold, small files that decode to gigabytes, and work that has no end are refused with an
//! error that names the element and the fix, quickly, and never by a panic or an abort.
//!
//! Some runs happen under an address-space limit (`ulimit -v`, through `sh`), so that the
//! memory guards see a small machine: without the guards these runs abort (exit 134) when an
//! allocation fails, or run for hours.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::{Scratch, describe, stderr_of};

/// Far more than any of these runs needs: each refuses early or solves a tiny scene.
const LIMIT: Duration = Duration::from_secs(60);

/// Runs `radiosity ARGS` in `dir` under an address-space limit of `limit_kib` KiB (`None`:
/// none), killing it (and failing) past [`LIMIT`]. Returns the output and the time it took.
fn run_limited(dir: &Path, limit_kib: Option<u64>, args: &[&str]) -> (Output, Duration) {
    let binary = env!("CARGO_BIN_EXE_radiosity");
    let mut command = match limit_kib {
        Some(kib) => {
            let mut c = Command::new("sh");
            c.arg("-c")
                .arg(format!("ulimit -v {kib} && exec \"$0\" \"$@\""))
                .arg(binary)
                .args(args);
            c
        }
        None => {
            let mut c = Command::new(binary);
            c.args(args);
            c
        }
    };
    let mut child = command
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the radiosity binary");
    let start = Instant::now();
    loop {
        if child.try_wait().expect("poll the child").is_some() {
            let elapsed = start.elapsed();
            return (
                child.wait_with_output().expect("collect the output"),
                elapsed,
            );
        }
        if start.elapsed() > LIMIT {
            let _ = child.kill();
            let output = child.wait_with_output().expect("collect the output");
            panic!(
                "radiosity {args:?} ran past {LIMIT:?}:\n{}",
                describe(&output)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Exit 1 (a failure, not a panic's 101 or an abort's 134), a message holding every needle.
fn assert_refused(output: &Output, needles: &[&str]) {
    assert_eq!(output.status.code(), Some(1), "{}", describe(output));
    let stderr = stderr_of(output);
    for needle in needles {
        assert!(stderr.contains(needle), "{needle:?} not in:\n{stderr}");
    }
}

/// The white furnace (a closed unit box, ρ = 0.5, E = 1: B = 2 everywhere) with its
/// coordinates times `scale`, plus `extra` surfaces (JSON, each with a leading comma).
fn furnace(scale: f64, extra: &str) -> String {
    let corner =
        |x: f64, y: f64, z: f64| format!("[{:e}, {:e}, {:e}]", x * scale, y * scale, z * scale);
    let quad = |name: &str, p: [[f64; 3]; 4]| {
        format!(
            r#"{{ "name": "{name}", "material": "grey", "polygon": [{}, {}, {}, {}] }}"#,
            corner(p[0][0], p[0][1], p[0][2]),
            corner(p[1][0], p[1][1], p[1][2]),
            corner(p[2][0], p[2][1], p[2][2]),
            corner(p[3][0], p[3][1], p[3][2])
        )
    };
    // Counter-clockwise seen from inside the box.
    let walls = [
        quad(
            "floor",
            [[0., 0., 1.], [1., 0., 1.], [1., 0., 0.], [0., 0., 0.]],
        ),
        quad(
            "ceiling",
            [[0., 1., 0.], [1., 1., 0.], [1., 1., 1.], [0., 1., 1.]],
        ),
        quad(
            "back",
            [[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]],
        ),
        quad(
            "front",
            [[0., 1., 1.], [1., 1., 1.], [1., 0., 1.], [0., 0., 1.]],
        ),
        quad(
            "left",
            [[0., 0., 1.], [0., 0., 0.], [0., 1., 0.], [0., 1., 1.]],
        ),
        quad(
            "right",
            [[1., 0., 0.], [1., 0., 1.], [1., 1., 1.], [1., 1., 0.]],
        ),
    ];
    format!(
        r#"{{ "units": "m",
             "materials": {{ "grey": {{ "reflectance": 0.5, "emission": 1.0 }} }},
             "surfaces": [ {} {extra} ] }}"#,
        walls.join(",\n")
    )
}

/// The subcommands that build a BVH from a scene, with the arguments that keep them small.
const BVH_COMMANDS: [(&str, &[&str]); 5] = [
    ("solve", &["--elements", "40", "-o", "out.json"]),
    (
        "render",
        &[
            "--elements",
            "40",
            "--width",
            "16",
            "--height",
            "16",
            "-o",
            "out.png",
        ],
    ),
    (
        "check",
        &["--elements", "40", "--samples", "64", "-o", "out.json"],
    ),
    ("viewfactors", &["--elements", "40", "-o", "out.csv"]),
    ("export", &["--elements", "40", "-o", "out.glb"]),
];

#[test]
fn a_polygon_spanning_huge_coordinates_is_refused_by_every_subcommand() {
    // ±1e50 m panicked in the contact index's BVH builder (exit 101); ±1e30 and ±1e38 solved
    // the 1 m box to zeros with exit 0. Every one is now an error naming the surfaces.
    let scratch = Scratch::new("limits-huge");
    for extent in ["1e30", "1e38", "1e39", "1e50", "1e100"] {
        let huge = format!(
            r#", {{ "name": "huge", "material": "grey",
                   "polygon": [[-{extent}, -{extent}, 5], [{extent}, -{extent}, 5],
                               [{extent}, {extent}, 5], [-{extent}, {extent}, 5]] }}"#
        );
        std::fs::write(scratch.path("scene.json"), furnace(1.0, &huge)).unwrap();
        for (command, options) in BVH_COMMANDS {
            let mut args = vec![command, "scene.json"];
            args.extend_from_slice(options);
            let (output, _) = run_limited(scratch.dir(), None, &args);
            let stderr = stderr_of(&output);
            assert_refused(&output, &["scene.json", "surface \"", "\"huge\"", "Fix:"]);
            // At 1e100 the areas (1e200 m²) make the emitters' power infinite, which is
            // checked before the extent: either refusal names "huge" and the fix.
            let why: &[&str] = if extent == "1e100" {
                &["double precision", "give out inf W"]
            } else {
                &["single-precision ray casting cannot hold"]
            };
            assert!(
                why.iter().any(|w| stderr.contains(w)),
                "{extent} {command}: {stderr}"
            );
            assert_eq!(
                scratch.entries(),
                ["scene.json"],
                "{command} wrote something"
            );
        }
    }
}

#[test]
fn a_speck_far_below_the_scene_size_is_refused_naming_it() {
    // A 1e-30 m square inside a 1 m box: mixed tiny and huge.
    let scratch = Scratch::new("limits-speck");
    let speck = r#", { "name": "speck", "material": "grey",
        "polygon": [[1e-30, 1e-30, 0.5], [2e-30, 1e-30, 0.5], [2e-30, 2e-30, 0.5]] }"#;
    std::fs::write(scratch.path("scene.json"), furnace(1.0, speck)).unwrap();
    let (output, _) = run_limited(
        scratch.dir(),
        None,
        &["solve", "scene.json", "--elements", "40", "-o", "out.json"],
    );
    assert_refused(
        &output,
        &[
            "surface \"speck\"",
            "single-precision ray casting cannot hold",
            "Fix:",
        ],
    );
    assert!(!scratch.path("out.json").exists());
}

/// The radiosity of every surface of a solution JSON.
fn radiosities(path: &Path) -> Vec<f64> {
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(path).expect("the solution")).expect("JSON");
    json["surfaces"]
        .as_array()
        .expect("surfaces")
        .iter()
        .map(|s| s["radiosity"][0].as_f64().expect("a number"))
        .collect()
}

#[test]
fn a_furnace_of_1e50_metres_solves_to_the_closed_form() {
    // All coordinates near 1e50 m: the contact index held them in f32 metres, overflowed
    // to infinities, and its BVH builder panicked. In units of the scene's size it holds any
    // scene that f64 does.
    let scratch = Scratch::new("limits-1e50");
    for scale in [1e50, 1e-3] {
        std::fs::write(scratch.path("scene.json"), furnace(scale, "")).unwrap();
        let (output, _) = run_limited(
            scratch.dir(),
            None,
            &[
                "solve",
                "scene.json",
                "--elements",
                "60",
                "--quiet",
                "-o",
                "out.json",
            ],
        );
        assert!(output.status.success(), "{scale}: {}", describe(&output));
        let b = radiosities(&scratch.path("out.json"));
        assert_eq!(b.len(), 6);
        for value in b {
            // B = E / (1 − ρ) = 2.
            assert!((value - 2.0).abs() < 0.01, "{scale}: B = {value}");
        }
    }
}

#[test]
fn a_furnace_beyond_1e60_metres_is_refused() {
    // A box of side 1e80 m overflowed the form factors to a NaN residual and blamed
    // duplicate polygons.
    let scratch = Scratch::new("limits-1e80");
    std::fs::write(scratch.path("scene.json"), furnace(1e80, "")).unwrap();
    let (output, _) = run_limited(
        scratch.dir(),
        None,
        &["solve", "scene.json", "--elements", "40", "-o", "out.json"],
    );
    // Refused at load either for its extent or, checked first, for its emitters' power,
    // which the areas of 1e160 m² make infinite: both name a surface and the fix.
    assert_refused(&output, &["scene.json: surface \"", "Fix:"]);
    let stderr = stderr_of(&output);
    assert!(
        stderr.contains("the scene spans 1.732e80 m") || stderr.contains("give out inf W"),
        "{stderr}"
    );
    assert!(!scratch.path("out.json").exists());
}

// ----------------------------------------------------------------------------------------
// Small files that decode to gigabytes
// ----------------------------------------------------------------------------------------

/// A binary glTF of `json` and its BIN chunk.
fn glb(json: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    let mut text = serde_json::to_vec(json).expect("JSON");
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    for word in [
        0x4654_6C67u32,
        2,
        total as u32,
        text.len() as u32,
        0x4E4F_534A,
    ] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&text);
    for word in [bin.len() as u32, 0x004E_4942] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&bin);
    out
}

/// A unit quad at y = 0 facing up: 4 positions (48 bytes) then 6 u16 indices (12 bytes).
fn quad_bin() -> Vec<u8> {
    let mut bin = Vec::new();
    for p in [[0f32, 0., 0.], [0., 0., 1.], [1., 0., 1.], [1., 0., 0.]] {
        for c in p {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2, 0, 2, 3] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    bin
}

/// A lit JSON scene that includes `mesh` above a lamp.
fn scene_with_mesh(mesh: &str) -> String {
    format!(
        r#"{{ "materials": {{ "lamp": {{ "reflectance": [0, 0, 0], "emission": [5, 5, 5] }} }},
           "surfaces": [ {{ "name": "lamp", "material": "lamp",
                "polygon": [[0, 1, 0], [1, 1, 0], [1, 1, 1], [0, 1, 1]] }} ],
           "meshes": [ {{ "mesh": "{mesh}" }} ] }}"#
    )
}

#[test]
fn sparse_accessors_that_claim_millions_of_vertices_are_refused_before_allocating() {
    // A 10 kB glb: 64 accessors without data, each claiming 2^20 zero vertices (24 MiB as
    // f64) with one sparse value; 3 GiB decoded in all. Under a 1.5 GB address-space limit
    // an unguarded import aborts when an allocation fails.
    let scratch = Scratch::new("limits-sparse");
    let accessors = 64;
    let sparse = serde_json::json!({
        "count": 1,
        "indices": { "bufferView": 1, "componentType": 5123 },
        "values": { "bufferView": 0 }
    });
    let mut list: Vec<serde_json::Value> = (0..accessors)
        .map(|_| {
            serde_json::json!({ "componentType": 5126, "count": 1 << 20, "type": "VEC3",
                                "sparse": sparse, "min": [0, 0, 0], "max": [1, 0, 1] })
        })
        .collect();
    list.push(
        serde_json::json!({ "bufferView": 1, "componentType": 5123, "count": 6,
                                  "type": "SCALAR" }),
    );
    let primitives: Vec<serde_json::Value> = (0..accessors)
        .map(|k| serde_json::json!({ "attributes": { "POSITION": k }, "indices": accessors }))
        .collect();
    let json = serde_json::json!({
        "asset": { "version": "2.0" },
        "buffers": [{ "byteLength": 60 }],
        "bufferViews": [{ "buffer": 0, "byteOffset": 0, "byteLength": 48 },
                        { "buffer": 0, "byteOffset": 48, "byteLength": 12 }],
        "accessors": list,
        "meshes": [{ "primitives": primitives }],
        "nodes": [{ "mesh": 0 }],
        "scenes": [{ "nodes": [0] }]
    });
    let bytes = glb(&json, &quad_bin());
    assert!(bytes.len() < 16_000, "{} bytes", bytes.len());
    std::fs::write(scratch.path("sparse.glb"), bytes).unwrap();
    let (output, _) = run_limited(
        scratch.dir(),
        Some(1_500_000),
        &["solve", "sparse.glb", "-o", "out.json"],
    );
    assert_refused(
        &output,
        &[
            "sparse.glb",
            "accessors decode to",
            "sparse part",
            "memory",
            "Fix:",
        ],
    );
    assert!(!scratch.path("out.json").exists());
}

#[test]
fn a_buffer_file_larger_than_its_byte_length_is_read_only_that_far() {
    // byteLength 60, a 4 GiB file (sparse on disk): the whole file went through the reader,
    // which under a 2 GB address-space limit refused it as too large for memory.
    let scratch = Scratch::new("limits-buffer");
    let json = serde_json::json!({
        "asset": { "version": "2.0" },
        "buffers": [{ "byteLength": 60, "uri": "quad.bin" }],
        "bufferViews": [{ "buffer": 0, "byteOffset": 0, "byteLength": 48 },
                        { "buffer": 0, "byteOffset": 48, "byteLength": 12 }],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
              "min": [0, 0, 0], "max": [1, 0, 1] },
            { "bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR" }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1 }] }],
        "nodes": [{ "mesh": 0 }],
        "scenes": [{ "nodes": [0] }]
    });
    std::fs::write(
        scratch.path("quad.gltf"),
        serde_json::to_vec(&json).unwrap(),
    )
    .unwrap();
    let mut file = std::fs::File::create(scratch.path("quad.bin")).unwrap();
    file.write_all(&quad_bin()).unwrap();
    file.set_len(4 << 30).unwrap();
    drop(file);
    std::fs::write(scratch.path("scene.json"), scene_with_mesh("quad.gltf")).unwrap();
    let (output, elapsed) = run_limited(
        scratch.dir(),
        Some(2_000_000),
        &[
            "solve",
            "scene.json",
            "--elements",
            "20",
            "--quiet",
            "-o",
            "out.json",
        ],
    );
    assert!(output.status.success(), "{}", describe(&output));
    assert!(elapsed < Duration::from_secs(30), "{elapsed:?}");
    // The lamp (5 W/m²) and the quad's two triangles, lit by it.
    let b = radiosities(&scratch.path("out.json"));
    assert_eq!(b.len(), 3, "{b:?}");
    assert!(b[1] > 0.5 && b[2] > 0.5, "{b:?}");
}

/// CRC-32 (PNG's, polynomial 0xEDB88320) of `bytes`.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// A PNG of `width` × `height` grey RGB pixels, compressed (a few hundred kB for 13 000²).
fn grey_png(width: u32, height: u32) -> Vec<u8> {
    let chunk = |out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]| {
        out.extend_from_slice(&(data.len() as u32).to_be_bytes());
        let mut typed = kind.to_vec();
        typed.extend_from_slice(data);
        out.extend_from_slice(&typed);
        out.extend_from_slice(&crc32(&typed).to_be_bytes());
    };
    let mut header = Vec::new();
    header.extend_from_slice(&width.to_be_bytes());
    header.extend_from_slice(&height.to_be_bytes());
    header.extend_from_slice(&[8, 2, 0, 0, 0]);
    let mut row = vec![0x80u8; 1 + 3 * width as usize];
    row[0] = 0; // filter: none
    let mut zlib = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
    for _ in 0..height {
        zlib.write_all(&row).expect("compress a row");
    }
    let data = zlib.finish().expect("the compressed pixels");
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    chunk(&mut out, b"IHDR", &header);
    chunk(&mut out, b"IDAT", &data);
    chunk(&mut out, b"IEND", &[]);
    out
}

#[test]
fn a_huge_texture_is_refused_from_its_header_before_decoding() {
    // 13 000 × 13 000 RGB (507 MB decoded, within the image crate's 512 MiB limit) from a
    // small PNG. The size was checked after decoding: under a 700 MB address-space limit
    // the decoder's allocation failed and the process aborted.
    let scratch = Scratch::new("limits-texture");
    std::fs::write(scratch.path("huge.png"), grey_png(13_000, 13_000)).unwrap();
    assert!(std::fs::metadata(scratch.path("huge.png")).unwrap().len() < 2_000_000);
    std::fs::write(
        scratch.path("quad.obj"),
        "mtllib quad.mtl\nv 0 0 0\nv 0 0 1\nv 1 0 1\nv 1 0 0\nvt 0 0\nvt 0 1\nvt 1 1\nvt 1 0\n\
         usemtl a\nf 1/1 2/2 3/3 4/4\n",
    )
    .unwrap();
    std::fs::write(
        scratch.path("quad.mtl"),
        "newmtl a\nKd 0.5 0.5 0.5\nmap_Kd huge.png\n",
    )
    .unwrap();
    std::fs::write(scratch.path("scene.json"), scene_with_mesh("quad.obj")).unwrap();
    let (output, _) = run_limited(
        scratch.dir(),
        Some(700_000),
        &["solve", "scene.json", "--elements", "20", "-o", "out.json"],
    );
    assert!(output.status.success(), "{}", describe(&output));
    let stderr = stderr_of(&output);
    assert!(
        stderr.contains("huge.png")
            && stderr.contains("13000x13000 pixels")
            && stderr.contains("use a smaller texture"),
        "{stderr}"
    );
}

// ----------------------------------------------------------------------------------------
// Unbounded work
// ----------------------------------------------------------------------------------------

/// A glb of a closed unit box (12 triangles) instanced by `instances` nodes in a grid.
fn rooms_glb(instances: usize) -> Vec<u8> {
    let (json, bin) = rooms(instances);
    glb(&json, &bin)
}

/// The glTF JSON and the buffer of [`rooms_glb`].
fn rooms(instances: usize) -> (serde_json::Value, Vec<u8>) {
    let corners = [
        [0f32, 0., 0.],
        [1., 0., 0.],
        [1., 1., 0.],
        [0., 1., 0.],
        [0., 0., 1.],
        [1., 0., 1.],
        [1., 1., 1.],
        [0., 1., 1.],
    ];
    let faces: [[u16; 3]; 12] = [
        [0, 2, 1],
        [0, 3, 2],
        [4, 5, 6],
        [4, 6, 7],
        [0, 1, 5],
        [0, 5, 4],
        [2, 3, 7],
        [2, 7, 6],
        [1, 2, 6],
        [1, 6, 5],
        [3, 0, 4],
        [3, 4, 7],
    ];
    let mut bin = Vec::new();
    for c in corners.iter().flatten() {
        bin.extend_from_slice(&c.to_le_bytes());
    }
    for i in faces.iter().flatten() {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let nodes: Vec<serde_json::Value> = (0..instances)
        .map(|i| serde_json::json!({ "mesh": 0, "translation": [2 * (i % 64), 2 * (i / 64), 0] }))
        .collect();
    let json = serde_json::json!({
        "asset": { "version": "2.0" },
        "buffers": [{ "byteLength": bin.len() }],
        "bufferViews": [{ "buffer": 0, "byteOffset": 0, "byteLength": 96 },
                        { "buffer": 0, "byteOffset": 96, "byteLength": 72 }],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3",
              "min": [0, 0, 0], "max": [1, 1, 1] },
            { "bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR" }],
        "materials": [{ "emissiveFactor": [1, 1, 1] }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1,
                                      "material": 0 }] }],
        "nodes": nodes,
        "scenes": [{ "nodes": (0..instances).collect::<Vec<_>>() }]
    });
    (json, bin)
}

#[test]
fn viewfactors_on_4096_instances_is_refused_before_the_dense_matrix() {
    // 49 152 faces, one element each whatever --elements says: a 9.7 GB dense matrix. The
    // guard read only the machine's free memory, so under a 4 GB address-space limit (or in
    // a container) it let the matrix through to hours of work and an abort.
    let scratch = Scratch::new("limits-viewfactors");
    std::fs::write(scratch.path("rooms.glb"), rooms_glb(4096)).unwrap();
    let (output, elapsed) = run_limited(
        scratch.dir(),
        Some(4_000_000),
        &["viewfactors", "rooms.glb", "--quiet", "-o", "vf.csv"],
    );
    assert_refused(
        &output,
        &[
            "dense form-factor matrix for 49152 elements",
            "Fix:",
            "--elements",
        ],
    );
    assert!(elapsed < Duration::from_secs(30), "{elapsed:?}");
    assert!(!scratch.path("vf.csv").exists());
}

#[test]
fn a_small_glb_that_instances_a_room_16384_times_is_refused_at_once() {
    // Fourteen levels of two nodes, each naming both nodes of the next level as children:
    // 2 kB that would instance the room 2^14 = 16 384 times. glTF requires the nodes to form
    // trees, and the reader refuses the shared children before instancing anything.
    let scratch = Scratch::new("limits-instances");
    let depth = 14;
    let mut nodes: Vec<serde_json::Value> = Vec::new();
    for k in 0..depth {
        let children = [2 * (k + 1), 2 * (k + 1) + 1];
        let step = 1.1 * f64::from(1u32 << k);
        nodes.push(serde_json::json!({ "children": children, "translation": [step, 0, 0] }));
        nodes.push(serde_json::json!({ "children": children, "translation": [0, step, 0] }));
    }
    nodes.push(serde_json::json!({ "mesh": 0 }));
    nodes.push(serde_json::json!({ "mesh": 0, "translation": [0, 0, 2] }));
    let (mut json, bin) = rooms(1);
    json["nodes"] = serde_json::Value::Array(nodes);
    json["scenes"] = serde_json::json!([{ "nodes": [0] }]);
    let small = glb(&json, &bin);
    assert!(small.len() < 4096, "{} bytes", small.len());
    std::fs::write(scratch.path("rooms.glb"), small).unwrap();
    let (output, elapsed) = run_limited(
        scratch.dir(),
        None,
        &["solve", "rooms.glb", "-o", "out.json"],
    );
    assert_refused(&output, &["rooms.glb", "several parents", "Fix:"]);
    assert!(elapsed < Duration::from_secs(10), "{elapsed:?}");
}

#[test]
fn a_render_of_30000_by_30000_pixels_is_refused_at_once() {
    // 9e8 pixels fit in the memory of a large machine (10.8 GB as f32 RGB) but are hours of
    // work: a render has at most 2^28 pixels (16384 × 16384).
    let scratch = Scratch::new("limits-render");
    let (output, elapsed) = run_limited(
        scratch.dir(),
        None,
        &[
            "render", "cornell", "--width", "30000", "--height", "30000", "-o", "big.png",
        ],
    );
    let code = output.status.code();
    assert!(matches!(code, Some(1 | 2)), "{}", describe(&output));
    let stderr = stderr_of(&output);
    assert!(
        stderr.contains("30000×30000") && stderr.contains("268435456 pixels (16384×16384)"),
        "{stderr}"
    );
    assert!(elapsed < Duration::from_secs(10), "{elapsed:?}");
    assert!(scratch.entries().is_empty(), "{:?}", scratch.entries());
}
