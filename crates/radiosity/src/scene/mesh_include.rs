//! Mesh files placed in a scene: their polygons become surfaces and their materials
//! materials, with the clean-up and clamping that real files need.

use super::MeshIncludes;
use super::clean::clean_polygons;
use super::desc::{MaterialDesc, MeshIncludeDesc, Spectrum, TransformDesc};
use super::imported::{MeshDesc, MeshFormat, Texture};
use super::polygon::{PlanarityTolerance, build_polygon};
use super::{Material, MaterialId, Surface, SurfaceTexture, metres_per_unit};
use crate::error::{Error, Result};
use glam::{DMat4, DQuat, DVec3};
use std::collections::HashMap;

/// The largest reflectance an imported material keeps: files often say 1 (a perfect white
/// that would never converge); real white paints reflect about 0.8–0.9.
pub const MAX_IMPORTED_REFLECTANCE: f64 = 0.95;

/// What a scene is assembled from.
#[derive(Default)]
pub(super) struct Parts {
    pub materials: Vec<Material>,
    pub surfaces: Vec<Surface>,
    pub textures: Vec<Texture>,
    pub warnings: Vec<String>,
    /// The mesh files' lights, placed, in the scene's units.
    pub lights: Vec<super::desc::lights::LightDesc>,
    /// Every surface name so far: outputs are keyed by name, so names must stay unique even
    /// when one model is included twice or a JSON surface borrows a mesh's naming.
    pub names: std::collections::HashSet<String>,
}

impl Parts {
    /// `name`, or `name~2`, `name~3`, ... if it is taken; recorded as taken.
    pub fn unique_name(&mut self, name: String) -> String {
        let mut candidate = name.clone();
        let mut k = 2;
        while self.names.contains(&candidate) {
            candidate = format!("{name}~{k}");
            k += 1;
        }
        self.names.insert(candidate.clone());
        candidate
    }
}

/// Reads `include.mesh` (relative to `includes.base_dir`) and appends its surfaces to `parts`.
/// `scene_scale` is the JSON scene's metres per unit, `scene_units` its unit name.
pub(super) fn place_mesh(
    include: &MeshIncludeDesc,
    scene_units: &str,
    includes: &MeshIncludes<'_>,
    scene_source: &str,
    parts: &mut Parts,
) -> Result<()> {
    let path = includes.base_dir.join(&include.mesh);
    let element = format!("mesh {:?}", include.mesh);
    let invalid = |problem: String, fix: String| Error::InvalidScene {
        file: scene_source.to_string(),
        element: element.clone(),
        problem,
        fix,
    };
    let format = MeshFormat::of(&path).ok_or_else(|| {
        invalid(
            "the file is not a mesh file this engine reads".into(),
            "give an .obj (with its .mtl), .gltf or .glb file".into(),
        )
    })?;
    let units = match (&include.units, format) {
        (Some(u), _) => u.as_str(),
        (None, MeshFormat::Gltf) => "m",
        (None, MeshFormat::Obj) => scene_units,
    };
    let mesh_scale = metres_per_unit(units).ok_or_else(|| {
        invalid(
            format!("unknown length unit {units:?}"),
            "use one of \"mm\", \"cm\", \"m\", \"in\", \"ft\"".into(),
        )
    })?;
    let scene_scale = metres_per_unit(scene_units).unwrap_or(1.0);
    let transform = transform_matrix(&include.transform, scene_scale)
        .map_err(|p| invalid(p, "give finite numbers; a scale must not be 0".into()))?;
    let mut mesh = (includes.read)(&path)?;
    place_lights(&mesh, mesh_scale, transform, scene_scale, parts);
    append(
        &mut mesh,
        mesh_scale,
        transform,
        &include.materials,
        scene_source,
        parts,
    )
}

/// The mesh file's lights as scene lights: placed by `transform` (on metres), then in the
/// scene's units (`scene_scale` metres each).
fn place_lights(
    mesh: &MeshDesc,
    mesh_scale: f64,
    transform: DMat4,
    scene_scale: f64,
    parts: &mut Parts,
) {
    use super::desc::lights::{LightDesc, PointLightDesc, SpotLightDesc, SunDesc};
    use super::imported::ImportedLightKind;
    let point = |p: [f64; 3]| {
        (transform.transform_point3(DVec3::from_array(p) * mesh_scale) / scene_scale).to_array()
    };
    let vector = |v: [f64; 3]| transform.transform_vector3(DVec3::from_array(v)).to_array();
    for light in &mesh.lights {
        let name = Some(light.name.clone());
        parts.lights.push(match &light.kind {
            ImportedLightKind::Point {
                position,
                intensity,
            } => LightDesc::Point(PointLightDesc {
                name,
                position: point(*position),
                intensity: Some(Spectrum::Rgb(*intensity)),
                ..Default::default()
            }),
            ImportedLightKind::Spot {
                position,
                direction,
                cones_deg,
                intensity,
            } => LightDesc::Spot(SpotLightDesc {
                name,
                position: point(*position),
                direction: Some(vector(*direction)),
                inner_cone: Some(cones_deg[0]),
                outer_cone: Some(cones_deg[1]),
                intensity: Some(Spectrum::Rgb(*intensity)),
                ..Default::default()
            }),
            ImportedLightKind::Directional {
                towards,
                irradiance,
            } => LightDesc::Sun(SunDesc {
                name,
                direction: Some(vector(*towards)),
                irradiance: Some(Spectrum::Rgb(*irradiance)),
                ..Default::default()
            }),
        });
    }
}

/// The placement as a matrix acting on points in metres.
fn transform_matrix(t: &TransformDesc, scene_scale: f64) -> std::result::Result<DMat4, String> {
    let scale = DVec3::from_array(t.scale.map(Spectrum::rgb).unwrap_or([1.0; 3]));
    let [rx, ry, rz] = t.rotate.unwrap_or([0.0; 3]).map(f64::to_radians);
    let rotation =
        DQuat::from_rotation_z(rz) * DQuat::from_rotation_y(ry) * DQuat::from_rotation_x(rx);
    let translation = DVec3::from_array(t.translate.unwrap_or([0.0; 3])) * scene_scale;
    if !(scale.is_finite() && rotation.is_finite() && translation.is_finite())
        || scale.x * scale.y * scale.z == 0.0
    {
        return Err("the transform has a non-finite number or a zero scale".into());
    }
    Ok(DMat4::from_scale_rotation_translation(
        scale,
        rotation,
        translation,
    ))
}

/// Refuses a vertex out of the format's range (NaN, infinite or beyond ±1e100), in the file
/// or once the include's units and transform are applied: the clean-up would drop its face as
/// degenerate (and, by the scale its extent sets, weld every other face away), which names
/// neither the cause nor the vertex.
fn check_coordinates(
    mesh: &MeshDesc,
    mesh_scale: f64,
    transform: DMat4,
    scene_source: &str,
) -> Result<()> {
    use super::polygon::MAX_COORDINATE;
    let in_range = |p: DVec3| p.is_finite() && p.abs().max_element() <= MAX_COORDINATE;
    for (face, poly) in mesh.polygons.iter().enumerate() {
        for (vertex, p) in poly.vertices.iter().enumerate() {
            let element = format!(
                "face {} (group {:?}), vertex {}",
                face + 1,
                poly.group,
                vertex + 1
            );
            let v = DVec3::from_array(*p);
            if !in_range(v) {
                return Err(Error::InvalidScene {
                    file: mesh.source.clone(),
                    element,
                    problem: format!(
                        "the vertex {p:?} has a coordinate that is out of range (NaN, infinite \
                         or beyond ±{MAX_COORDINATE:e})"
                    ),
                    fix: format!(
                        "correct the vertex in the file (a damaged export?); every coordinate \
                         must be finite and within ±{MAX_COORDINATE:e}"
                    ),
                });
            }
            let placed = transform.transform_point3(v * mesh_scale);
            if !in_range(placed) {
                return Err(Error::InvalidScene {
                    file: scene_source.to_string(),
                    element: format!("mesh {:?}: {element}", mesh.source),
                    problem: format!(
                        "the vertex {p:?} is at {:?} m once the include's units and transform \
                         are applied, out of range (NaN, infinite or beyond ±{MAX_COORDINATE:e})",
                        placed.to_array()
                    ),
                    fix: "give the include a smaller \"transform\" (\"scale\", \"translate\") \
                          or the mesh's true \"units\""
                        .into(),
                });
            }
        }
    }
    Ok(())
}

/// Appends a read mesh: cleans it, converts units, applies the transform, clamps materials.
fn append(
    mesh: &mut MeshDesc,
    mesh_scale: f64,
    transform: DMat4,
    overrides: &std::collections::BTreeMap<String, MaterialDesc>,
    scene_source: &str,
    parts: &mut Parts,
) -> Result<()> {
    let source = mesh.source.clone();
    parts.warnings.append(&mut mesh.warnings);
    check_coordinates(mesh, mesh_scale, transform, scene_source)?;
    let report = clean_polygons(&mut mesh.polygons);
    if report.degenerate + report.duplicate > 0 {
        parts.warnings.push(format!(
            "{source}: dropped {} degenerate (zero-area) and {} duplicate polygons",
            report.degenerate, report.duplicate
        ));
    }
    if report.back_to_back > 0 {
        parts.warnings.push(format!(
            "{source}: merged {} back-to-back face pairs into two-sided faces",
            report.back_to_back
        ));
    }

    let texture_base = parts.textures.len();
    parts.textures.append(&mut mesh.textures);
    let material_ids = append_materials(mesh, overrides, scene_source, &source, parts)?;
    for name in overrides.keys() {
        if !mesh.materials.iter().any(|m| &m.name == name) {
            parts.warnings.push(format!(
                "{scene_source}: the override for material {name:?} matches no material of {source}"
            ));
        }
    }

    // A mirroring transform turns counter-clockwise into clockwise: restore the winding.
    let mirrored = transform.determinant() < 0.0;
    let mut per_group: HashMap<String, usize> = HashMap::new();
    let (mut split, mut dropped) = (0usize, 0usize);
    for poly in &mesh.polygons {
        let mut points: Vec<DVec3> = poly
            .vertices
            .iter()
            .map(|p| transform.transform_point3(DVec3::from_array(*p) * mesh_scale))
            .collect();
        let mut uvs = poly.uvs.clone();
        if mirrored {
            points.reverse();
            if let Some(uv) = uvs.as_mut() {
                uv.reverse();
            }
        }
        let material = material_ids[poly.material.min(material_ids.len().saturating_sub(1))];
        // A scene file's override replaces the material, textures included.
        let imported = mesh
            .materials
            .get(poly.material)
            .filter(|m| !overrides.contains_key(&m.name));
        let texture = imported.and_then(|m| m.reflectance_texture);
        let emission_texture = imported.and_then(|m| m.emission_texture);
        let two_sided = poly.two_sided
            || mesh
                .materials
                .get(poly.material)
                .is_some_and(|m| m.two_sided);
        let counter = per_group.entry(poly.group.clone()).or_default();
        let mut push =
            |points: Vec<DVec3>, uvs: Option<Vec<[f64; 2]>>, counter: &mut usize| -> bool {
                match build_polygon(&points, &[], PlanarityTolerance::default()) {
                    Ok(polygon) => {
                        // Both textures read the polygon's one set of coordinates.
                        let mapped = |t: Option<usize>| match (t, &uvs) {
                            (Some(t), Some(uvs)) if uvs.len() == polygon.points.len() => {
                                Some(SurfaceTexture {
                                    texture: texture_base + t,
                                    uvs: uvs.clone(),
                                })
                            }
                            _ => None,
                        };
                        let (texture, emission_texture) =
                            (mapped(texture), mapped(emission_texture));
                        let name = parts.unique_name(format!("{}#{}", poly.group, *counter));
                        parts.surfaces.push(Surface {
                            name,
                            material,
                            polygon,
                            two_sided,
                            texture,
                            emission_texture,
                            light_group: None,
                        });
                        *counter += 1;
                        true
                    }
                    Err(_) => false,
                }
            };
        if push(points.clone(), uvs.clone(), counter) {
            continue;
        }
        // A non-planar face: triangulate it in its best-fit plane (ear clipping, so concave
        // faces stay inside their outline), keeping the original 3-D points, and keep the
        // triangles that are valid on their own. Self-intersecting faces are dropped.
        let any_plane = PlanarityTolerance {
            relative: f64::INFINITY,
        };
        match build_polygon(&points, &[], any_plane) {
            Ok(flat) if points.len() > 3 => {
                split += 1;
                for t in &flat.triangles {
                    let [a, b, c] = t.map(|k| k as usize);
                    let tri = vec![flat.points[a], flat.points[b], flat.points[c]];
                    let tri_uv = uvs.as_ref().map(|u| vec![u[a], u[b], u[c]]);
                    if !push(tri, tri_uv, counter) {
                        dropped += 1;
                    }
                }
            }
            _ => dropped += 1,
        }
    }
    if split > 0 || dropped > 0 {
        parts.warnings.push(format!(
            "{source}: split {split} non-planar polygons into triangles and dropped {dropped} invalid ones"
        ));
    }
    Ok(())
}

/// Converts the file's materials (or their overrides) and returns their ids, in file order.
fn append_materials(
    mesh: &MeshDesc,
    overrides: &std::collections::BTreeMap<String, MaterialDesc>,
    scene_source: &str,
    source: &str,
    parts: &mut Parts,
) -> Result<Vec<MaterialId>> {
    let mut ids = Vec::with_capacity(mesh.materials.len());
    for m in &mesh.materials {
        let material = match overrides.get(&m.name) {
            Some(o) => super::material_from_desc(&m.name, o).map_err(|(problem, fix)| {
                Error::InvalidScene {
                    file: scene_source.to_string(),
                    element: format!("override of material {:?}", m.name),
                    problem,
                    fix,
                }
            })?,
            None => {
                let mut reflectance = m
                    .reflectance
                    .map(|r| if r.is_finite() { r.max(0.0) } else { 0.0 });
                if reflectance.iter().any(|&r| r > MAX_IMPORTED_REFLECTANCE) {
                    parts.warnings.push(format!(
                        "{source}: material {:?} has reflectance {:?}; clamped to at most {MAX_IMPORTED_REFLECTANCE} (a reflectance of 1 or more creates energy)",
                        m.name, m.reflectance
                    ));
                    reflectance = reflectance.map(|r| r.min(MAX_IMPORTED_REFLECTANCE));
                }
                let emission = m.emitted_radiance.map(|l| {
                    if l.is_finite() && l > 0.0 {
                        std::f64::consts::PI * l
                    } else if l > 0.0 {
                        f64::INFINITY
                    } else {
                        0.0
                    }
                });
                if emission.iter().any(|e| *e > super::MAX_EMISSION) {
                    return Err(Error::InvalidScene {
                        file: source.to_string(),
                        element: format!("material {:?}", m.name),
                        problem: format!(
                            "the emitted radiance {:?} (OBJ Ke, or glTF emissiveFactor × \
                             emissive_strength) gives an exitance above {:e} W/m², which \
                             overflows",
                            m.emitted_radiance,
                            super::MAX_EMISSION
                        ),
                        fix: format!(
                            "lower Ke (or the emissive strength) in the file to at most {:e}, \
                             or override the material under the include's \"materials\" in a \
                             JSON scene with an \"emission\" of at most {:e} W/m²",
                            super::MAX_EMISSION / std::f64::consts::PI,
                            super::MAX_EMISSION
                        ),
                    });
                }
                Material {
                    name: m.name.clone(),
                    reflectance,
                    emission,
                    light_group: None,
                }
            }
        };
        ids.push(MaterialId(parts.materials.len() as u32));
        parts.materials.push(material);
    }
    if ids.is_empty() {
        ids.push(MaterialId(parts.materials.len() as u32));
        parts.materials.push(Material {
            name: format!("{source} default"),
            reflectance: [0.8; 3],
            emission: [0.0; 3],
            light_group: None,
        });
    }
    Ok(ids)
}
