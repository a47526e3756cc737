//! Small scenes with closed-form answers, public so that tests, benchmarks and users can build
//! on them (as obvhs and pbrt do with their test scenes). All are in metres.

use super::desc::{MaterialDesc, SceneDesc, Spectrum, SurfaceDesc};
use std::collections::BTreeMap;

fn grey(reflectance: f64, emission: f64) -> MaterialDesc {
    MaterialDesc {
        reflectance: Some(Spectrum::Grey(reflectance)),
        emission: Some(Spectrum::Grey(emission)),
        group: None,
    }
}

fn surface(name: &str, material: &str, polygon: Vec<[f64; 3]>) -> SurfaceDesc {
    SurfaceDesc {
        name: name.into(),
        material: material.into(),
        polygon,
        holes: Vec::new(),
        two_sided: false,
        group: None,
    }
}

fn scene(materials: Vec<(&str, MaterialDesc)>, surfaces: Vec<SurfaceDesc>) -> SceneDesc {
    SceneDesc {
        units: "m".into(),
        materials: materials
            .into_iter()
            .map(|(n, m)| (n.to_string(), m))
            .collect::<BTreeMap<_, _>>(),
        surfaces,
        meshes: Vec::new(),
        lights: Vec::new(),
        cameras: BTreeMap::new(),
    }
}

/// Unit squares \[0,1\]² at z = 0 (facing +z, "a") and z = `distance` (facing −z, "b").
pub fn opposed_squares(distance: f64) -> SceneDesc {
    scene(
        vec![("grey", grey(0.5, 1.0))],
        vec![
            surface(
                "a",
                "grey",
                vec![[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]],
            ),
            surface(
                "b",
                "grey",
                vec![
                    [0., 0., distance],
                    [0., 1., distance],
                    [1., 1., distance],
                    [1., 0., distance],
                ],
            ),
        ],
    )
}

/// Unit squares sharing the edge x ∈ \[0,1\], y = z = 0: "a" in z = 0 facing +z, "b" in y = 0
/// facing +y.
pub fn perpendicular_squares() -> SceneDesc {
    scene(
        vec![("grey", grey(0.5, 1.0))],
        vec![
            surface(
                "a",
                "grey",
                vec![[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]],
            ),
            surface(
                "b",
                "grey",
                vec![[0., 0., 0.], [0., 0., 1.], [1., 0., 1.], [1., 0., 0.]],
            ),
        ],
    )
}

/// A small square "patch" of side `patch` at the origin facing +z, and a regular polygon
/// "disk" with `sides` sides and the area of a disk of radius `radius`, centred on the z axis
/// at height `height`, facing −z.
pub fn patch_facing_disk(height: f64, radius: f64, patch: f64, sides: usize) -> SceneDesc {
    let n = sides.max(3) as f64;
    // Circumradius of the regular n-gon whose area equals π r².
    let circumradius =
        radius * (2.0 * std::f64::consts::PI / (n * (std::f64::consts::TAU / n).sin())).sqrt();
    let disk = (0..sides.max(3))
        .map(|k| {
            let a = -(k as f64) * std::f64::consts::TAU / n;
            [circumradius * a.cos(), circumradius * a.sin(), height]
        })
        .collect();
    let h = patch * 0.5;
    scene(
        vec![("grey", grey(0.5, 1.0))],
        vec![
            surface(
                "patch",
                "grey",
                vec![[-h, -h, 0.], [h, -h, 0.], [h, h, 0.], [-h, h, 0.]],
            ),
            surface("disk", "grey", disk),
        ],
    )
}

/// [`opposed_squares`] at distance 1 with an opaque rectangle "blocker"
/// [0.3, 0.8] × [−0.2, 0.6] in the plane z = 0.5 that hides part of b from a.
pub fn blocked_squares() -> SceneDesc {
    let mut desc = opposed_squares(1.0);
    desc.surfaces.push(surface(
        "blocker",
        "grey",
        vec![
            [0.3, -0.2, 0.5],
            [0.8, -0.2, 0.5],
            [0.8, 0.6, 0.5],
            [0.3, 0.6, 0.5],
        ],
    ));
    desc
}

/// A closed axis-aligned box [0, x] × [0, y] × [0, z] seen from inside, every face with the
/// same reflectance and emission: the white furnace, whose exact radiosity is E / (1 − ρ).
pub fn closed_box(size: [f64; 3], reflectance: f64, emission: f64) -> SceneDesc {
    let [x, y, z] = size;
    let faces = vec![
        (
            "floor",
            vec![[0., 0., 0.], [0., 0., z], [x, 0., z], [x, 0., 0.]],
        ),
        (
            "ceiling",
            vec![[0., y, 0.], [x, y, 0.], [x, y, z], [0., y, z]],
        ),
        (
            "left",
            vec![[0., 0., 0.], [0., y, 0.], [0., y, z], [0., 0., z]],
        ),
        (
            "right",
            vec![[x, 0., 0.], [x, 0., z], [x, y, z], [x, y, 0.]],
        ),
        ("back", vec![[0., 0., z], [0., y, z], [x, y, z], [x, 0., z]]),
        (
            "front",
            vec![[0., 0., 0.], [x, 0., 0.], [x, y, 0.], [0., y, 0.]],
        ),
    ];
    scene(
        vec![("grey", grey(reflectance, emission))],
        faces
            .into_iter()
            .map(|(n, p)| surface(n, "grey", p))
            .collect(),
    )
}
