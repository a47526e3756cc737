//! The validated scene: planar polygons with materials, and cameras, in metres.
//!
//! [`Scene::from_desc`] is the only way to build one, so every `Scene` has finite, planar,
//! non-degenerate polygons, reflectances in [0, 1), non-negative emission and usable cameras.

pub mod builtin;
pub mod clean;
pub mod desc;
mod duplicates;
pub mod imported;
pub mod light_groups;
pub mod lights;
mod mesh_include;
pub mod photometry;
pub mod polygon;
pub mod shapes;
pub mod sky;
pub mod time;

use crate::error::{Error, Result};
use desc::{CameraDesc, MaterialDesc, SceneDesc, Spectrum};
use glam::DVec3;
use imported::{MeshDesc, Texture};
pub use mesh_include::MAX_IMPORTED_REFLECTANCE;
use polygon::{PlanarPolygon, PlanarityTolerance, build_polygon};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// The largest bounding-box diagonal a scene may have, in metres. Form factors multiply
/// areas and divide by distances to the fourth power: beyond about 1e75 m these overflow f64
/// (a box of side 1e80 m gave a NaN residual and a misleading message); 1e60 leaves room.
pub const MAX_SCENE_EXTENT: f64 = 1e60;

/// Refuses a scene whose extent the solver cannot hold: a diagonal beyond
/// [`MAX_SCENE_EXTENT`]. The error (element, problem, fix) names the surface that stretches
/// the scene. What single-precision visibility cannot hold (a surface far smaller than the
/// largest, or one far away from the rest) is refused when the scene is meshed
/// ([`crate::mesh::MIN_RELATIVE_EXTENT`], [`crate::mesh::MAX_REACH`]), relative to the
/// surfaces themselves: a speck far away does not stop the rest from solving.
fn check_extent(surfaces: &[Surface]) -> std::result::Result<(), (String, String, String)> {
    let extent = |points: &[DVec3]| {
        let (lo, hi) = points.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        (lo, hi, (hi - lo).length())
    };
    let all: Vec<DVec3> = surfaces
        .iter()
        .flat_map(|s| s.polygon.points.iter().copied())
        .collect();
    let (_, _, diagonal) = extent(&all);
    if diagonal <= MAX_SCENE_EXTENT {
        return Ok(());
    }
    // The surface that stretches the box: the one with the vertex farthest from the median
    // (per axis) of the surfaces' centres, where most of the scene is.
    let median = |axis: usize| {
        let mut c: Vec<f64> = surfaces
            .iter()
            .map(|s| {
                let (lo, hi, _) = extent(&s.polygon.points);
                (lo[axis] + hi[axis]) * 0.5
            })
            .collect();
        c.sort_by(f64::total_cmp);
        c[c.len() / 2]
    };
    let centre = DVec3::new(median(0), median(1), median(2));
    let farthest = surfaces
        .iter()
        .map(|s| {
            s.polygon
                .points
                .iter()
                .map(|p| (*p - centre).length())
                .fold(0.0, f64::max)
        })
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
        .map_or(0, |(k, _)| k);
    let far = &surfaces[farthest].name;
    Err((
        format!("surface {far:?}"),
        format!(
            "the scene spans {diagonal:.3e} m, more than the {MAX_SCENE_EXTENT:e} m for \
             which form factors (areas times areas over distances to the fourth power) \
             stay finite in double precision"
        ),
        format!(
            "remove surface {far:?} or bring it closer, or scale the whole scene down so \
             that it spans at most {MAX_SCENE_EXTENT:e} m"
        ),
    ))
}

/// Index of a surface in [`Scene::surfaces`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SurfaceId(pub u32);

/// Index of a material in [`Scene::materials`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MaterialId(pub u32);

/// An ideal diffuse material.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name of the material.
    pub name: String,
    /// Diffuse reflectance ρ per RGB channel, in [0, 1).
    pub reflectance: [f64; 3],
    /// Emitted exitance E in W/m² per RGB channel; radiance is E/π.
    pub emission: [f64; 3],
    /// The light group the scene file names for it ([`Scene::light_groups`]); `None`: the
    /// material's own name.
    pub light_group: Option<String>,
}

impl Material {
    /// True when the material emits in some channel.
    pub fn is_emitter(&self) -> bool {
        self.emission.iter().any(|&e| e > 0.0)
    }
}

/// A planar polygon with a material.
#[derive(Clone, Debug)]
pub struct Surface {
    /// Name of the surface.
    pub name: String,
    /// The surface's material.
    pub material: MaterialId,
    /// Geometry in metres; the front is the side its normal points to.
    pub polygon: PlanarPolygon,
    /// Both sides are live (each has its own radiosity); otherwise the back is black.
    pub two_sided: bool,
    /// A texture that multiplies the material's reflectance, averaged over each element.
    pub texture: Option<SurfaceTexture>,
    /// A texture that multiplies the material's emission, averaged over each element
    /// ([`crate::mesh::reflectance::element_emissions`]). It modulates the emission only: a
    /// surface emits (and is an emitter) when its material's emission is above 0.
    pub emission_texture: Option<SurfaceTexture>,
    /// The light group the scene file names for this surface, in place of its material's
    /// ([`Scene::light_groups`]).
    pub light_group: Option<String>,
}

/// A texture mapped onto a surface.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceTexture {
    /// Index into [`Scene::textures`].
    pub texture: usize,
    /// Texture coordinates of each polygon point (OBJ convention: v up, (0, 0) bottom-left).
    pub uvs: Vec<[f64; 2]>,
}

/// A pinhole camera, in metres.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Position of the eye.
    pub eye: DVec3,
    /// The point the camera looks at.
    pub target: DVec3,
    /// The direction that is up in the image (need not be perpendicular to the view).
    pub up: DVec3,
    /// Vertical field of view in degrees.
    pub fov_y_degrees: f64,
}

/// A validated scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// A short name: the file stem, or the built-in scene's name.
    pub name: String,
    /// Where it came from, for messages: a path or `built-in scene "cornell"`.
    pub source: String,
    /// Metres per unit of the scene description (1000 mm = 1 m gives 0.001).
    pub metres_per_unit: f64,
    /// Materials, indexed by [`MaterialId`].
    pub materials: Vec<Material>,
    /// Surfaces, indexed by [`SurfaceId`].
    pub surfaces: Vec<Surface>,
    /// Cameras by name, in metres.
    pub cameras: BTreeMap<String, Camera>,
    /// Textures of imported materials (linear RGB).
    pub textures: Vec<Texture>,
    /// Lights that are not surfaces: point, spot, luminaires, sun, sky.
    pub lights: Vec<lights::Light>,
    /// What the user should know about the input that did not stop loading it (dropped
    /// degenerate polygons, clamped reflectances, ignored texture maps).
    pub warnings: Vec<String>,
}

/// Metres per unit for the unit names the format accepts.
pub fn metres_per_unit(units: &str) -> Option<f64> {
    match units {
        "mm" => Some(0.001),
        "cm" => Some(0.01),
        "m" => Some(1.0),
        "in" => Some(0.0254),
        "ft" => Some(0.3048),
        _ => None,
    }
}

/// Where a scene's mesh includes are and how to read them. Reading files is the job of
/// [`crate::io`] (it passes [`crate::io::import::read_mesh_file`]); this stage only validates
/// what it is given.
#[derive(Clone, Copy)]
pub struct MeshIncludes<'a> {
    /// The folder the includes' paths are relative to (the scene file's).
    pub base_dir: &'a Path,
    /// Reads one mesh file into plain data.
    pub read: &'a dyn Fn(&Path) -> Result<MeshDesc>,
    /// Reads any other file the scene names (a luminaire's photometric file) whole.
    pub read_file: &'a dyn Fn(&Path) -> std::io::Result<Vec<u8>>,
}

/// Parses scene JSON. `name` is the scene's short name, `source` names it in messages.
/// Mesh includes are not allowed (there is no file to be relative to): see
/// [`load_scene`](crate::io::scene_file::load_scene).
pub fn parse_scene(json: &str, name: &str, source: &str) -> Result<Scene> {
    let desc = desc::parse_scene_desc(json, source)?;
    Scene::from_desc(&desc, name, source)
}

impl Scene {
    /// Validates a scene description. `name` is the short name, `source` says where it came
    /// from. Mesh includes are not allowed: use [`Scene::from_desc_in`].
    pub fn from_desc(desc: &SceneDesc, name: &str, source: &str) -> Result<Scene> {
        Scene::from_desc_in(desc, name, source, None)
    }

    /// Validates a scene description whose mesh includes `includes` reads (relative to its
    /// folder); without it, a scene with mesh includes is an error.
    pub fn from_desc_in(
        desc: &SceneDesc,
        name: &str,
        source: &str,
        includes: Option<MeshIncludes<'_>>,
    ) -> Result<Scene> {
        let invalid = |element: String, problem: String, fix: String| Error::InvalidScene {
            file: source.to_string(),
            element,
            problem,
            fix,
        };
        let scale = metres_per_unit(&desc.units).ok_or_else(|| {
            invalid(
                "\"units\"".into(),
                format!("unknown length unit {:?}", desc.units),
                "use one of \"mm\", \"cm\", \"m\", \"in\", \"ft\"".into(),
            )
        })?;

        let mut parts = mesh_include::Parts::default();
        let mut material_ids = HashMap::new();
        for (mat_name, mat) in &desc.materials {
            let material = material_from_desc(mat_name, mat).map_err(|(problem, fix)| {
                invalid(format!("material {mat_name:?}"), problem, fix)
            })?;
            material_ids.insert(mat_name.clone(), MaterialId(parts.materials.len() as u32));
            parts.materials.push(material);
        }

        if desc.surfaces.is_empty() && desc.meshes.is_empty() {
            return Err(invalid(
                "\"surfaces\"".into(),
                "the scene has no surfaces".into(),
                "add at least one surface with a \"name\", a \"material\" and a \"polygon\", \
                 or a mesh file under \"meshes\""
                    .into(),
            ));
        }
        let mut seen_names = HashMap::new();
        for (index, s) in desc.surfaces.iter().enumerate() {
            let element = format!(
                "surface {:?} (number {} in \"surfaces\")",
                s.name,
                index + 1
            );
            if s.name.is_empty() {
                return Err(invalid(
                    element,
                    "the surface has an empty name".into(),
                    "give every surface a unique, non-empty \"name\"".into(),
                ));
            }
            if let Some(first) = seen_names.insert(s.name.clone(), index) {
                return Err(invalid(
                    element,
                    format!("the name is already used by surface number {}", first + 1),
                    "give every surface a unique \"name\"".into(),
                ));
            }
            let material = *material_ids.get(&s.material).ok_or_else(|| {
                invalid(
                    element.clone(),
                    format!("material {:?} is not defined", s.material),
                    format!(
                        "define it under \"materials\" or use one of: {}",
                        desc.materials
                            .keys()
                            .cloned()
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })?;
            // Validate in the file's own unit, so that messages quote its numbers; then scale.
            let points = |ring: &[[f64; 3]]| -> Vec<DVec3> {
                ring.iter().map(|p| DVec3::from_array(*p)).collect()
            };
            let outer = points(&s.polygon);
            let holes: Vec<Vec<DVec3>> = s.holes.iter().map(|h| points(h)).collect();
            let polygon = build_polygon(&outer, &holes, PlanarityTolerance::default())
                .map(|p| p.scaled(scale))
                .map_err(|problem| {
                    // The polygon module writes whole sentences; the error adds its own stops.
                    let sentence = |t: String| t.trim_end_matches('.').to_string();
                    invalid(
                        element.clone(),
                        sentence(problem.to_string()),
                        sentence(problem.fix()),
                    )
                })?;
            if s.group.is_some() && !parts.materials[material.0 as usize].is_emitter() {
                return Err(invalid(
                    element,
                    format!(
                        "the surface names light group {:?}, but its material {:?} emits nothing",
                        s.group.as_deref().unwrap_or_default(),
                        s.material
                    ),
                    "remove \"group\", or give the material an \"emission\"".into(),
                ));
            }
            if s.group.as_deref() == Some("") {
                return Err(invalid(
                    element,
                    "the light group's name is empty".into(),
                    "give \"group\" a name, or remove it".into(),
                ));
            }
            parts.names.insert(s.name.clone());
            parts.surfaces.push(Surface {
                name: s.name.clone(),
                material,
                polygon,
                two_sided: s.two_sided,
                texture: None,
                emission_texture: None,
                light_group: s.group.clone(),
            });
        }

        for include in &desc.meshes {
            let Some(includes) = &includes else {
                return Err(invalid(
                    format!("mesh {:?}", include.mesh),
                    "a mesh include needs a scene file to be relative to".into(),
                    "load the scene from a file (or give the mesh file itself as the scene)".into(),
                ));
            };
            mesh_include::place_mesh(include, &desc.units, includes, source, &mut parts)?;
        }
        if let Some(warning) = duplicates::drop_coincident_duplicates(&mut parts.surfaces) {
            parts.warnings.push(format!("{source}: {warning}"));
        }
        if parts.surfaces.is_empty() {
            return Err(invalid(
                "the scene".into(),
                "no usable surface is left after dropping degenerate polygons".into(),
                "check that the mesh files hold faces with an area".into(),
            ));
        }
        check_emitted_power(&parts)
            .map_err(|(element, problem, fix)| invalid(element, problem, fix))?;

        check_extent(&parts.surfaces)
            .map_err(|(element, problem, fix)| invalid(element, problem, fix))?;

        // The scene file's lights, then those the mesh files carry. A file's light whose
        // name is taken (files repeat names; a model included twice repeats all of them) is
        // renamed `name~2`, `name~3`, ... as surfaces are: only the scene file's own names
        // must be unique.
        let mut all_lights: Vec<desc::lights::LightDesc> = desc.lights.clone();
        // Unnamed lights of the scene file are "light N" (their number), taken too.
        let mut taken: std::collections::HashSet<String> = all_lights
            .iter()
            .enumerate()
            .map(|(k, l)| {
                l.name()
                    .map_or_else(|| format!("light {}", k + 1), str::to_owned)
            })
            .collect();
        for mut light in parts.lights.drain(..) {
            if let Some(name) = light.name().map(str::to_owned) {
                let mut candidate = name.clone();
                let mut k = 1;
                while taken.contains(&candidate) {
                    k += 1;
                    candidate = format!("{name}~{k}");
                }
                light.set_name(candidate.clone());
                taken.insert(candidate);
            }
            all_lights.push(light);
        }
        let lights = lights::lights_from_desc(
            &all_lights,
            &lights::LightContext {
                scale,
                source,
                base_dir: includes.as_ref().map(|i| i.base_dir),
                read_file: includes
                    .as_ref()
                    .map_or(&|p: &Path| std::fs::read(p), |i| i.read_file),
            },
        )?;

        let mut cameras = BTreeMap::new();
        for (cam_name, cam) in &desc.cameras {
            let camera = validate_camera(cam, scale).map_err(|(problem, fix)| {
                invalid(format!("camera {cam_name:?}"), problem.into(), fix.into())
            })?;
            cameras.insert(cam_name.clone(), camera);
        }

        Ok(Scene {
            name: name.to_string(),
            source: source.to_string(),
            metres_per_unit: scale,
            materials: parts.materials,
            surfaces: parts.surfaces,
            cameras,
            textures: parts.textures,
            lights,
            warnings: parts.warnings,
        })
    }

    /// The material of `surface`.
    pub fn material_of(&self, surface: SurfaceId) -> &Material {
        &self.materials[self.surfaces[surface.0 as usize].material.0 as usize]
    }

    /// True when some surface emits light.
    pub fn has_emitter(&self) -> bool {
        (0..self.surfaces.len()).any(|i| self.material_of(SurfaceId(i as u32)).is_emitter())
    }

    /// The error for scenes that must be lit but are not.
    pub fn require_emitter(&self) -> Result<()> {
        if self.has_emitter() || !self.lights.is_empty() {
            return Ok(());
        }
        Err(Error::InvalidScene {
            file: self.source.clone(),
            element: "the scene".into(),
            problem: "no surface emits light and there are no lights, so the solution would \
                      be black"
                .into(),
            fix: "add a light under \"lights\" (a point, spot, luminaire, sun or sky; \
                  docs/scene-format.md), or a material with an \"emission\" (W/m², e.g. \"lamp\": \
                  {\"emission\": [50, 50, 50]}) and a surface using it, e.g. a small \
                  \"polygon\" just below the ceiling whose vertices run counter-clockwise \
                  seen from below; for a model file, write a JSON scene that includes it under \
                  \"meshes\" and adds the light (docs/scene-format.md shows one)"
                .into(),
        })
    }

    /// Axis-aligned bounds of all surfaces, in metres.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for s in &self.surfaces {
            for &p in &s.polygon.points {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        (lo, hi)
    }

    /// Total area of all surfaces in m² (each surface once, whatever its sidedness).
    pub fn total_area(&self) -> f64 {
        self.surfaces.iter().map(|s| s.polygon.area).sum()
    }

    /// The named camera, or a camera that frames the whole scene when `name` is `None` and the
    /// scene defines none (then "default", else the first in name order).
    pub fn camera(&self, name: Option<&str>) -> Result<Camera> {
        match name {
            Some(n) => self.cameras.get(n).cloned().ok_or_else(|| Error::InvalidOption {
                problem: format!("{} has no camera named {n:?}", self.source),
                fix: if self.cameras.is_empty() {
                    "leave out `camera` to use an automatic camera framing the scene, or add one \
                     under \"cameras\""
                        .into()
                } else {
                    format!(
                        "use one of: {}",
                        self.cameras.keys().cloned().collect::<Vec<_>>().join(", ")
                    )
                },
            }),
            None => Ok(self
                .cameras
                .get("default")
                .or_else(|| self.cameras.values().next())
                .cloned()
                .unwrap_or_else(|| self.framing_camera())),
        }
    }

    /// A camera that frames the scene from the side where most surface area faces it (an
    /// open box is seen through its opening); inside the scene's centre when no side shows a
    /// front (a closed room).
    fn framing_camera(&self) -> Camera {
        let (lo, hi) = self.bounds();
        let centre = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-6);
        let fov_y_degrees: f64 = 40.0;
        let distance = radius / (fov_y_degrees.to_radians() * 0.5).sin();
        let views = [
            (DVec3::Z, DVec3::Y),
            (-DVec3::Z, DVec3::Y),
            (DVec3::X, DVec3::Y),
            (-DVec3::X, DVec3::Y),
            (-DVec3::Y, DVec3::Z),
            (DVec3::Y, DVec3::Z),
        ];
        // Projected area of fronts facing the camera minus that of backs facing it: a wall
        // seen from behind hides what lies beyond, so a closed room nets zero from outside.
        let facing = |forward: DVec3| -> f64 {
            self.surfaces
                .iter()
                .filter(|s| !s.two_sided)
                .map(|s| -s.polygon.normal.dot(forward) * s.polygon.area)
                .sum()
        };
        let (best, score) = views
            .iter()
            .map(|&(forward, up)| ((forward, up), facing(forward)))
            .fold(((DVec3::Z, DVec3::Y), f64::NEG_INFINITY), |a, b| {
                if b.1 > a.1 { b } else { a }
            });
        let ((forward, up), _) = (best, score);
        // From outside, a closed room shows only the backs of its walls.
        let outside_sees_fronts = score > 0.05 * self.total_area();
        if outside_sees_fronts {
            Camera {
                eye: centre - forward * distance,
                target: centre,
                up,
                fov_y_degrees,
            }
        } else {
            Camera {
                eye: centre,
                target: centre + DVec3::Z,
                up: DVec3::Y,
                fov_y_degrees: 90.0,
            }
        }
    }
}

/// The largest emission a material may have, W/m² per channel. The sun's surface emits
/// 6.3e7 W/m²; the solver is scaled so that 1e200 solves like 1 (tests/conservation.rs),
/// but values near `f64::MAX` overflow where they are used (an emission of 1e308 became an
/// infinite emission and a solve "relative residual NaN after 0 sweeps"), so they are
/// refused at load. The bound leaves room for π, areas and interreflection.
pub const MAX_EMISSION: f64 = 1e250;

/// The largest power the emitters may give out together, W per channel (Σ E·A·π): the same
/// overflow as [`MAX_EMISSION`], reached by a moderate emission on a huge area; its headroom
/// covers interreflection (B up to E/(1 − ρ)) and the solver's sums over elements.
pub const MAX_EMITTED_POWER: f64 = 1e280;

/// Refuses emitters whose power Σ E·A·π overflows (see [`MAX_EMITTED_POWER`]), naming the
/// surface that gives the most, as (element, problem, fix).
fn check_emitted_power(
    parts: &mesh_include::Parts,
) -> std::result::Result<(), (String, String, String)> {
    let mut total = [0.0f64; 3];
    let mut largest: Option<(f64, usize)> = None;
    for (index, surface) in parts.surfaces.iter().enumerate() {
        let emission = parts.materials[surface.material.0 as usize].emission;
        let sides = if surface.two_sided { 2.0 } else { 1.0 };
        let power = emission.map(|e| e * surface.polygon.area * std::f64::consts::PI * sides);
        for (t, p) in total.iter_mut().zip(power) {
            *t += p;
        }
        let most = power.iter().copied().fold(0.0, f64::max);
        if largest.is_none_or(|(m, _)| most > m || most.is_nan()) {
            largest = Some((most, index));
        }
    }
    if total.iter().all(|t| *t <= MAX_EMITTED_POWER) {
        return Ok(());
    }
    let (power, index) = largest.unwrap_or((f64::INFINITY, 0));
    let surface = &parts.surfaces[index];
    let material = &parts.materials[surface.material.0 as usize];
    Err((
        format!("surface {:?} (material {:?})", surface.name, material.name),
        format!(
            "the emitters give out {:e} W together (this surface {power:e} W: emission × area \
             {:e} m² × π), above {MAX_EMITTED_POWER:e} W, where the solve's sums overflow",
            total.iter().copied().fold(0.0, f64::max),
            surface.polygon.area
        ),
        "lower the emission, or give the geometry in a unit that keeps its areas moderate".into(),
    ))
}

/// A material from its description, or (problem, fix).
pub(crate) fn material_from_desc(
    name: &str,
    mat: &MaterialDesc,
) -> std::result::Result<Material, (String, String)> {
    let reflectance = mat.reflectance.map(Spectrum::rgb).unwrap_or([0.0; 3]);
    let emission = mat.emission.map(Spectrum::rgb).unwrap_or([0.0; 3]);
    if let Some(bad) = reflectance
        .iter()
        .find(|r| !r.is_finite() || **r < 0.0 || **r >= 1.0)
    {
        return Err((
            format!("reflectance {bad} is outside [0, 1)"),
            "give each reflectance channel a value of at least 0 and below 1 (a real \
             white paint is about 0.8); a value of 1 or more would create energy"
                .into(),
        ));
    }
    if let Some(bad) = emission.iter().find(|e| !e.is_finite() || **e < 0.0) {
        return Err((
            format!("emission {bad} is negative or not finite"),
            "give emission as an exitance of 0 or more W/m² per channel".into(),
        ));
    }
    if let Some(bad) = emission.iter().find(|e| **e > MAX_EMISSION) {
        return Err((
            format!("emission {bad:e} W/m² is too large: above {MAX_EMISSION:e} it overflows"),
            format!(
                "give emission as at most {MAX_EMISSION:e} W/m² per channel (the sun's surface \
                 emits 6.3e7)"
            ),
        ));
    }
    let material = Material {
        name: name.to_string(),
        reflectance,
        emission,
        light_group: mat.group.clone(),
    };
    match mat.group.as_deref() {
        Some("") => Err((
            "the light group's name is empty".into(),
            "give \"group\" a name, or remove it".into(),
        )),
        Some(group) if !material.is_emitter() => Err((
            format!("the material names light group {group:?} but emits nothing"),
            "remove \"group\", or give the material an \"emission\"".into(),
        )),
        _ => Ok(material),
    }
}

fn validate_camera(cam: &CameraDesc, scale: f64) -> std::result::Result<Camera, (&str, &str)> {
    let eye = DVec3::from_array(cam.eye) * scale;
    let target = DVec3::from_array(cam.target) * scale;
    let up = DVec3::from_array(cam.up);
    if !(eye.is_finite() && target.is_finite() && up.is_finite() && cam.fov_y.is_finite()) {
        return Err((
            "a coordinate is not finite",
            "give finite numbers for eye, target, up and fov_y",
        ));
    }
    let forward = target - eye;
    if forward.length() <= 1e-12 {
        return Err((
            "eye and target are the same point",
            "move \"target\" to the point the camera looks at",
        ));
    }
    if forward.normalize().cross(up).length() < 1e-6 {
        return Err((
            "\"up\" is parallel to the viewing direction",
            "give an \"up\" that is not along target − eye, e.g. [0, 1, 0]",
        ));
    }
    if !(cam.fov_y > 0.0 && cam.fov_y < 180.0) {
        return Err((
            "fov_y is not between 0 and 180 degrees",
            "give the vertical field of view in degrees, e.g. 40",
        ));
    }
    Ok(Camera {
        eye,
        target,
        up: up.normalize(),
        fov_y_degrees: cam.fov_y,
    })
}
