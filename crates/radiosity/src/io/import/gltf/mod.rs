//! glTF 2.0 import (`.gltf` with external or embedded data, and binary `.glb`).
//!
//! The [`gltf`] crate parses and validates the JSON (every index in range, enums
//! known, required extensions supported) and gives typed access to the document. The data
//! itself (buffers, images, accessors) is read here rather than through `gltf::import` and the
//! crate's accessor readers, because those trust the file in ways a loader of untrusted input
//! must not (all found by the fuzz tests or by reading `gltf` 1.4.1): a GLB header's length is
//! allocated before it is checked (up to 4 GiB) and underflows on lengths below 12, a URI whose
//! percent-decoding is not UTF-8 panics, a buffer view or accessor that runs past its buffer
//! panics or wraps, an image with a `bufferView` but no `mimeType` panics, the validation
//! itself indexes a primitive's POSITION accessor before checking it, and one missing texture
//! fails the whole import. Here every offset is checked, a broken buffer is an error that names
//! it, and a broken texture is only a warning (the material keeps its colour factor).
//!
//! What is read, and why:
//!
//! - The default scene (else the first scene, else every root node) with node transforms
//!   composed in `f64`, so a mesh used by several nodes is emitted once per node. A transform
//!   with a negative determinant mirrors the mesh, which reverses its winding; the importer
//!   reverses it back so that the front stays the front.
//! - Triangle lists, strips and fans (strips and fans converted with the spec's vertex
//!   order). Points and lines have no area, so they cannot take part in radiosity: they are
//!   skipped with a warning.
//! - Materials: `baseColorFactor` as diffuse reflectance (raw, not clamped: the scene builder
//!   clamps), `baseColorTexture` decoded to linear RGB, and `emissiveFactor` ×
//!   `KHR_materials_emissive_strength` as emitted radiance, times `emissiveTexture` (also
//!   sRGB, decoded to linear) where there is one. The engine is diffuse only, so
//!   metallic and roughness are ignored (with one warning).
//! - Degenerate and duplicate triangles are kept: [`super::clean`] handles them for every
//!   format.

mod accessor;
mod container;
mod texture;
mod uri;

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::mesh::{Mode, Semantic};
use ::gltf::{Document, Gltf};
use glam::{DMat4, DQuat, DVec3};

use self::accessor::{components_of, read_accessor, view_bytes};
use self::container::parse;
use self::texture::decode_texture;
use self::uri::{load_buffers, read_uri, uri_problem};
use super::invalid;
use super::{ImportedMaterial, ImportedPolygon, MeshDesc};
use crate::error::{Error, Result};

/// The fix suggested for a file whose data contradicts its own JSON.
const FIX_BROKEN: &str = "the file is damaged or was written by a faulty exporter; export it \
                          again, and check it with the Khronos glTF-Validator";

/// Rough heap and inline size of one [`ImportedPolygon`] (three vertices, three UVs, the
/// group name, allocator overhead), for the memory guard on instancing.
const BYTES_PER_POLYGON: u64 = 320;

/// Name of the material given to primitives without one (glTF's default material).
const DEFAULT_MATERIAL: &str = "default";

/// What a texture is for, in warnings: its name and the factor used without it.
type TextureRole = (&'static str, &'static str);
/// `baseColorTexture`.
const BASE_COLOUR: TextureRole = ("base colour", "baseColorFactor");
/// `emissiveTexture`.
const EMISSIVE: TextureRole = ("emissive", "emissiveFactor");

/// Reads a `.gltf` or `.glb` file into plain data.
///
/// Polygons are triangles in metres (glTF's unit), after the node transforms, counter-clockwise
/// seen from the front. Problems that do not stop the import (ignored metallic values, skipped
/// line primitives, a texture that cannot be decoded) are returned as warnings.
///
/// # Errors
/// [`Error::Io`] if the file itself cannot be read; [`Error::InvalidScene`], naming the file,
/// if it is not usable glTF 2.0 (bad JSON, a truncated GLB, a missing or short buffer file, an
/// unsupported required extension, an accessor that runs past its buffer, an index out of
/// range, a cycle in the node hierarchy); [`Error::OutOfMemory`] if instancing multiplies the
/// triangles beyond the memory available.
pub fn read_gltf(path: &Path) -> Result<MeshDesc> {
    let file = path.display().to_string();
    let bytes = super::read_mesh_bytes(
        path,
        "reading the glTF file",
        |_| "check that the path is right and that the file is readable",
    )?;
    let Gltf { document, blob } = parse(&bytes, &file)?;
    let base = path.parent().unwrap_or_else(|| Path::new("."));
    let buffers = load_buffers(&document, blob, base, &file)?;

    let mut importer = Importer {
        file: file.clone(),
        base,
        document: &document,
        buffers: &buffers,
        desc: MeshDesc {
            source: file,
            ..MeshDesc::default()
        },
        uv_sets: Vec::new(),
        default_material: None,
        image_textures: HashMap::new(),
        meshes: HashMap::new(),
        skipped_modes: BTreeMap::new(),
        skinned_nodes: 0,
        morphed_primitives: 0,
        available_bytes: crate::memory::available_bytes(),
        decoded_bytes: std::cell::Cell::new(0),
    };
    importer.read_materials();
    importer.walk_scene()?;
    importer.finish_warnings();
    Ok(importer.desc)
}

// ---------------------------------------------------------------------------------------------
// Scene walk
// ---------------------------------------------------------------------------------------------

/// One primitive of a mesh in the mesh's own coordinates, read once and instanced per node.
struct LocalPrimitive {
    positions: Vec<[f64; 3]>,
    /// Per vertex, already in OBJ's convention (v up).
    uvs: Option<Vec<[f64; 2]>>,
    /// Vertex indices, each checked against `positions` (and `uvs`).
    triangles: Vec<[usize; 3]>,
    material: usize,
}

/// State of one import.
struct Importer<'a> {
    file: String,
    base: &'a Path,
    document: &'a Document,
    buffers: &'a [Vec<u8>],
    desc: MeshDesc,
    /// Per glTF material: the TEXCOORD set its decoded base colour texture reads, if it has
    /// one that could be decoded.
    uv_sets: Vec<Option<u32>>,
    /// Index in `desc.materials` of glTF's default material, once a primitive needs it.
    default_material: Option<usize>,
    /// glTF image index to texture index (`None`: it failed, and was reported once).
    image_textures: HashMap<usize, Option<usize>>,
    /// glTF mesh index to its primitives, read on first use.
    meshes: HashMap<usize, Vec<LocalPrimitive>>,
    /// Primitives skipped for their mode: mode name to count, for one warning each.
    skipped_modes: BTreeMap<&'static str, usize>,
    skinned_nodes: usize,
    morphed_primitives: usize,
    /// Memory available when the import started, if known: instancing multiplies triangles,
    /// so a small file can describe more polygons than fit in memory.
    available_bytes: Option<u64>,
    /// Bytes the accessors read so far decode to: an accessor's count is only a number (a
    /// sparse accessor has no data behind it), so a 10 kB file could claim gigabytes.
    decoded_bytes: std::cell::Cell<u64>,
}

/// Bytes one decoded accessor component costs: the `f64` that `read_accessor` returns and
/// the copy it is collected into.
const BYTES_PER_DECODED_COMPONENT: u64 = 16;

impl Importer<'_> {
    /// Counts `accessor`'s decoded size against the memory guard before it is read: refuses
    /// when all the accessors read so far, with this one, need more than half of the memory
    /// available when the import started.
    fn charge_accessor(&self, accessor: &::gltf::Accessor<'_>, components: usize) -> Result<()> {
        let bytes = (accessor.count() as u64)
            .saturating_mul(components as u64)
            .saturating_mul(BYTES_PER_DECODED_COMPONENT);
        let total = self.decoded_bytes.get().saturating_add(bytes);
        crate::memory::refuse_beyond_half(
            || {
                format!(
                    "importing {}: its accessors decode to {total} bytes so far (accessor {} \
                     claims {} elements{})",
                    self.file,
                    accessor.index(),
                    accessor.count(),
                    if accessor.sparse().is_some() {
                        ", most of them from a sparse part"
                    } else {
                        ""
                    }
                )
            },
            total,
            self.available_bytes,
            "the file claims more vertices than fit in memory: if it is a real model, \
             simplify it or free memory; otherwise it is damaged, so export it again",
        )?;
        self.decoded_bytes.set(total);
        Ok(())
    }

    fn warn(&mut self, message: String) {
        self.desc.warnings.push(message);
    }

    /// Reads every material of the file, in file order, so that glTF material `i` is
    /// `desc.materials[i]`.
    fn read_materials(&mut self) {
        let document = self.document;
        let mut metallic = Vec::new();
        for material in document.materials() {
            let position = self.desc.materials.len();
            let name = material
                .name()
                .filter(|n| !n.is_empty())
                .map_or_else(|| format!("material {position}"), str::to_owned);
            let pbr = material.pbr_metallic_roughness();
            let [r, g, b, _] = pbr.base_color_factor().map(f64::from);
            if pbr.metallic_factor() > 0.0 {
                metallic.push(format!("\"{name}\" ({})", pbr.metallic_factor()));
            }
            let strength = f64::from(material.emissive_strength().unwrap_or(1.0));
            let emitted = material.emissive_factor().map(|e| f64::from(e) * strength);
            let (texture, uv_set) = match pbr.base_color_texture() {
                Some(info) => {
                    let texture = self.texture(&info.texture().source(), &name, BASE_COLOUR);
                    (texture, texture.map(|_| info.tex_coord()))
                }
                None => (None, None),
            };
            // A polygon carries one set of texture coordinates: the emissive texture shares
            // the base colour's (when that is used), else it brings its own.
            let (emission_texture, uv_set) = match material.emissive_texture() {
                Some(info) => {
                    let emission = self.texture(&info.texture().source(), &name, EMISSIVE);
                    match (emission, uv_set) {
                        (None, _) => (None, uv_set),
                        (Some(t), None) => (Some(t), Some(info.tex_coord())),
                        (Some(t), Some(set)) if set == info.tex_coord() => (Some(t), uv_set),
                        (Some(_), Some(set)) => {
                            self.warn(format!(
                                "{}: material \"{name}\" has its emissiveTexture on TEXCOORD_{} \
                                 and its baseColorTexture on TEXCOORD_{set}; only one set is \
                                 read, so the emissiveTexture is ignored and the whole surface \
                                 emits emissiveFactor × strength ({}, {}, {}).",
                                self.file,
                                info.tex_coord(),
                                emitted[0],
                                emitted[1],
                                emitted[2]
                            ));
                            (None, uv_set)
                        }
                    }
                }
                None => (None, uv_set),
            };
            self.uv_sets.push(uv_set);
            self.desc.materials.push(ImportedMaterial {
                name,
                reflectance: [r, g, b],
                emitted_radiance: emitted,
                reflectance_texture: texture,
                emission_texture,
                two_sided: material.double_sided(),
            });
        }
        if !metallic.is_empty() {
            let shown = metallic.len().min(5);
            let mut list = metallic[..shown].join(", ");
            if metallic.len() > shown {
                list.push_str(&format!(" and {} more", metallic.len() - shown));
            }
            self.warn(format!(
                "{}: {} material(s) have a metallicFactor above 0 ({list}); this engine is \
                 diffuse only, so metallic (and roughness) is ignored and the base colour is \
                 used as diffuse reflectance.",
                self.file,
                metallic.len()
            ));
        }
    }

    /// The texture decoded from a glTF image, decoding it on first use. A failure is a
    /// warning: the material keeps its colour factor.
    fn texture(
        &mut self,
        image: &::gltf::Image<'_>,
        material: &str,
        role: TextureRole,
    ) -> Option<usize> {
        if let Some(&known) = self.image_textures.get(&image.index()) {
            return known;
        }
        let label = match image.name() {
            Some(name) => format!("image {} (\"{name}\")", image.index()),
            None => format!("image {}", image.index()),
        };
        // The image's JSON, not `Image::source`, which panics on an image with a bufferView
        // but no mimeType, or with neither a bufferView nor a uri.
        let json = self.document.as_json().images.get(image.index());
        let view = json
            .and_then(|j| j.buffer_view)
            .and_then(|v| self.document.views().nth(v.value()));
        let uri = json.and_then(|j| j.uri.as_deref());
        let loaded = match (view, uri) {
            (Some(view), _) => view_bytes(&view, self.buffers)
                .map(|bytes| (bytes.to_vec(), format!("{} {label}", self.file))),
            (None, Some(uri)) if uri.starts_with("data:") => read_uri(uri, self.base, u64::MAX)
                .map(|bytes| (bytes, format!("{} {label}", self.file)))
                .map_err(uri_problem),
            (None, Some(uri)) => {
                let shown = self.base.join(uri).display().to_string();
                read_uri(uri, self.base, u64::MAX)
                    .map(|bytes| (bytes, shown))
                    .map_err(uri_problem)
            }
            (None, None) => Err("the image has neither a bufferView nor a uri".to_owned()),
        };
        let result = loaded.and_then(|(bytes, source)| decode_texture(&bytes, source));
        let index = match result {
            Ok(texture) => {
                self.desc.textures.push(texture);
                Some(self.desc.textures.len() - 1)
            }
            Err(problem) => {
                self.warn(format!(
                    "{}: the {} texture of material \"{material}\" ({label}) cannot be used: \
                     {problem}. The material uses its {} alone.",
                    self.file, role.0, role.1
                ));
                None
            }
        };
        self.image_textures.insert(image.index(), index);
        index
    }

    /// glTF's default material (spec: base colour 1, metallic 1, no emission), created when
    /// the first primitive without a material is read.
    fn default_material(&mut self) -> usize {
        if let Some(index) = self.default_material {
            return index;
        }
        let taken = self
            .desc
            .materials
            .iter()
            .any(|m| m.name == DEFAULT_MATERIAL);
        let name = if taken {
            "glTF default material".to_owned()
        } else {
            DEFAULT_MATERIAL.to_owned()
        };
        self.desc.materials.push(ImportedMaterial {
            name,
            reflectance: [1.0; 3],
            emitted_radiance: [0.0; 3],
            reflectance_texture: None,
            emission_texture: None,
            // The glTF default material is single-sided.
            two_sided: false,
        });
        self.uv_sets.push(None);
        let index = self.desc.materials.len() - 1;
        self.default_material = Some(index);
        index
    }

    /// Walks the scene graph depth first (without recursion, so deep hierarchies cannot
    /// overflow the stack), composing transforms and instancing meshes.
    fn walk_scene(&mut self) -> Result<()> {
        let document = self.document;
        let roots: Vec<::gltf::Node<'_>> = match document
            .default_scene()
            .or_else(|| document.scenes().next())
        {
            Some(scene) => scene.nodes().collect(),
            None => {
                let mut is_child = vec![false; document.nodes().len()];
                for node in document.nodes() {
                    for child in node.children() {
                        if let Some(flag) = is_child.get_mut(child.index()) {
                            *flag = true;
                        }
                    }
                }
                document
                    .nodes()
                    .filter(|n| !is_child.get(n.index()).copied().unwrap_or(false))
                    .collect()
            }
        };
        let node_count = document.nodes().len();
        let mut stack: Vec<(::gltf::Node<'_>, DMat4)> = roots
            .into_iter()
            .rev()
            .map(|node| (node, DMat4::IDENTITY))
            .collect();
        let mut visits = 0usize;
        while let Some((node, parent)) = stack.pop() {
            visits += 1;
            if visits > node_count {
                return Err(invalid(
                    &self.file,
                    format!("node {}", node.index()),
                    "the node hierarchy has a cycle, or a node with several parents; glTF \
                     requires the nodes to form disjoint trees",
                    FIX_BROKEN,
                ));
            }
            let world = parent * local_matrix(&node);
            if node.skin().is_some() {
                self.skinned_nodes += 1;
            }
            if let Some(mesh) = node.mesh() {
                self.instance(&node, &mesh, &world)?;
            }
            if let Some(light) = node.light() {
                self.light(&node, &light, &world);
            }
            let children: Vec<_> = node.children().collect();
            for child in children.into_iter().rev() {
                stack.push((child, world));
            }
        }
        Ok(())
    }

    /// Records a `KHR_lights_punctual` light at its node, in the extension's units converted
    /// to radiometric ones: point and spot intensity in candela and directional illuminance in
    /// lux, times the linear colour, over 683 lm/W. A light shines along its node's −z.
    fn light(
        &mut self,
        node: &::gltf::Node<'_>,
        light: &::gltf::khr_lights_punctual::Light<'_>,
        world: &DMat4,
    ) {
        use crate::scene::imported::{ImportedLight, ImportedLightKind};
        use ::gltf::khr_lights_punctual::Kind;
        let name = light
            .name()
            .or(node.name())
            .map_or_else(|| format!("light {}", light.index()), str::to_owned);
        let scale = f64::from(light.intensity()) / crate::scene::lights::LUMENS_PER_WATT;
        let rgb = light.color().map(|c| f64::from(c) * scale);
        let position = world.transform_point3(glam::DVec3::ZERO).to_array();
        let along = world
            .transform_vector3(glam::DVec3::NEG_Z)
            .normalize_or_zero();
        if light.range().is_some() {
            self.warn(format!(
                "{}: light {name:?} has a range, which is ignored: its light falls off with the \
                 inverse square of distance without a cut-off",
                self.file
            ));
        }
        let kind = match light.kind() {
            Kind::Point => ImportedLightKind::Point {
                position,
                intensity: rgb,
            },
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => ImportedLightKind::Spot {
                position,
                direction: along.to_array(),
                // The extension allows an outer angle of π/2, which as f32 is a hair above 90°.
                cones_deg: [inner_cone_angle, outer_cone_angle]
                    .map(|a| f64::from(a).to_degrees().min(90.0)),
                intensity: rgb,
            },
            Kind::Directional => ImportedLightKind::Directional {
                towards: (-along).to_array(),
                irradiance: rgb,
            },
        };
        self.desc.lights.push(ImportedLight { name, kind });
    }

    /// Emits one copy of a mesh, transformed by a node's world matrix.
    fn instance(
        &mut self,
        node: &::gltf::Node<'_>,
        mesh: &::gltf::Mesh<'_>,
        world: &DMat4,
    ) -> Result<()> {
        if !self.meshes.contains_key(&mesh.index()) {
            let primitives = self.read_mesh(mesh)?;
            self.meshes.insert(mesh.index(), primitives);
        }
        let group = node
            .name()
            .filter(|n| !n.is_empty())
            .or_else(|| mesh.name().filter(|n| !n.is_empty()))
            .map_or_else(|| format!("node {}", node.index()), str::to_owned);
        // A mirroring transform reverses the winding; reading the vertices in reverse order
        // restores it, so the front stays the front.
        let order = if world.determinant() < 0.0 {
            [0, 2, 1]
        } else {
            [0, 1, 2]
        };
        let Some(primitives) = self.meshes.get(&mesh.index()) else {
            return Ok(());
        };
        let total =
            self.desc.polygons.len() + primitives.iter().map(|p| p.triangles.len()).sum::<usize>();
        let needed_bytes = (total as u64).saturating_mul(BYTES_PER_POLYGON);
        if let Some(available_bytes) = self.available_bytes.filter(|&a| needed_bytes > a) {
            return Err(Error::OutOfMemory {
                what: format!(
                    "importing {} ({total} triangles so far, counting every instance of its \
                     meshes)",
                    self.file
                ),
                needed_bytes,
                available_bytes,
                fix: "simplify the model or use fewer instances of its meshes, or free memory"
                    .to_owned(),
            });
        }
        for primitive in primitives {
            // Transform each vertex once per instance, not once per triangle corner.
            let positions: Vec<[f64; 3]> = primitive
                .positions
                .iter()
                .map(|&p| world.transform_point3(DVec3::from(p)).to_array())
                .collect();
            if positions.iter().flatten().any(|c| !c.is_finite()) {
                return Err(invalid(
                    &self.file,
                    format!("node \"{group}\""),
                    "its transform moves vertices to non-finite positions",
                    FIX_BROKEN,
                ));
            }
            for triangle in &primitive.triangles {
                let corners = order.map(|k| triangle[k]);
                self.desc.polygons.push(ImportedPolygon {
                    vertices: corners.iter().map(|&i| positions[i]).collect(),
                    uvs: primitive
                        .uvs
                        .as_ref()
                        .map(|uvs| corners.iter().map(|&i| uvs[i]).collect()),
                    material: primitive.material,
                    group: group.clone(),
                    two_sided: false,
                });
            }
        }
        Ok(())
    }

    /// Reads every primitive of a mesh in the mesh's own coordinates.
    fn read_mesh(&mut self, mesh: &::gltf::Mesh<'_>) -> Result<Vec<LocalPrimitive>> {
        let label = match mesh.name().filter(|n| !n.is_empty()) {
            Some(name) => format!("mesh \"{name}\""),
            None => format!("mesh {}", mesh.index()),
        };
        let mut primitives = Vec::new();
        for primitive in mesh.primitives() {
            let element = format!("{label} primitive {}", primitive.index());
            if let Some(read) = self.read_primitive(&primitive, &element)? {
                primitives.push(read);
            }
        }
        Ok(primitives)
    }

    /// Reads one primitive: positions, the UVs its material's texture needs, and triangles.
    /// Returns `None` for primitives that have no area (points, lines) or no positions.
    fn read_primitive(
        &mut self,
        primitive: &::gltf::Primitive<'_>,
        element: &str,
    ) -> Result<Option<LocalPrimitive>> {
        let mode = primitive.mode();
        let skipped = match mode {
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan => None,
            Mode::Points => Some("points"),
            Mode::Lines => Some("lines"),
            Mode::LineLoop => Some("line loops"),
            Mode::LineStrip => Some("line strips"),
        };
        if let Some(name) = skipped {
            *self.skipped_modes.entry(name).or_insert(0) += 1;
            return Ok(None);
        }
        if primitive.morph_targets().next().is_some() {
            self.morphed_primitives += 1;
        }
        let file = self.file.clone();
        let broken = |problem: String| invalid(&file, element, problem, FIX_BROKEN);

        let Some(accessor) = primitive.get(&Semantic::Positions) else {
            self.warn(format!(
                "{}: {element} has no POSITION attribute, so it has no geometry; it is skipped.",
                self.file
            ));
            return Ok(None);
        };
        if accessor.dimensions() != Dimensions::Vec3 {
            return Err(broken(format!(
                "its POSITION accessor {} is {:?}, not VEC3",
                accessor.index(),
                accessor.dimensions()
            )));
        }
        self.charge_accessor(&accessor, 3)?;
        let positions: Vec<[f64; 3]> = read_accessor(&accessor, 3, self.buffers)
            .map_err(broken)?
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2]])
            .collect();
        if positions.iter().flatten().any(|c| !c.is_finite()) {
            return Err(broken(
                "a POSITION value is NaN or infinite, which glTF forbids".to_owned(),
            ));
        }
        let vertex_count = positions.len();

        let material = match primitive.material().index() {
            Some(index) if index < self.uv_sets.len() => index,
            _ => self.default_material(),
        };
        let uvs = match self.uv_sets.get(material).copied().flatten() {
            Some(set) => self.read_uvs(primitive, set, vertex_count, element, material)?,
            None => None,
        };

        let indices: Vec<usize> = match primitive.indices() {
            Some(accessor) => {
                let integer = matches!(
                    accessor.data_type(),
                    DataType::U8 | DataType::U16 | DataType::U32
                );
                if accessor.dimensions() != Dimensions::Scalar || !integer {
                    return Err(broken(format!(
                        "its index accessor {} is not SCALAR unsigned integers",
                        accessor.index()
                    )));
                }
                self.charge_accessor(&accessor, 1)?;
                let raw = read_accessor(&accessor, 1, self.buffers).map_err(broken)?;
                // Exact: u32 values are integers that f64 holds exactly.
                let indices: Vec<usize> = raw.into_iter().map(|v| v as usize).collect();
                if let Some(bad) = indices.iter().find(|&&i| i >= vertex_count) {
                    return Err(broken(format!(
                        "it uses vertex index {bad}, but it has only {vertex_count} vertices"
                    )));
                }
                indices
            }
            None => (0..vertex_count).collect(),
        };

        let triangles = assemble(mode, &indices);
        if mode == Mode::Triangles && !indices.len().is_multiple_of(3) {
            self.warn(format!(
                "{}: {element} has {} vertex indices, not a multiple of 3; the last {} are \
                 ignored.",
                self.file,
                indices.len(),
                indices.len() % 3
            ));
        }
        Ok(Some(LocalPrimitive {
            positions,
            uvs,
            triangles,
            material,
        }))
    }

    /// Reads `TEXCOORD_<set>` and converts it to OBJ's convention (v' = 1 − v), or warns if
    /// the primitive lacks it (the texture is then not applied to it).
    fn read_uvs(
        &mut self,
        primitive: &::gltf::Primitive<'_>,
        set: u32,
        vertex_count: usize,
        element: &str,
        material: usize,
    ) -> Result<Option<Vec<[f64; 2]>>> {
        let Some(accessor) = primitive.get(&Semantic::TexCoords(set)) else {
            let name = self
                .desc
                .materials
                .get(material)
                .map_or("?", |m| m.name.as_str())
                .to_owned();
            self.warn(format!(
                "{}: {element} uses the textured material \"{name}\" but has no TEXCOORD_{set}; \
                 it gets the material's baseColorFactor without the texture.",
                self.file
            ));
            return Ok(None);
        };
        let broken = |problem: String| invalid(&self.file, element, problem, FIX_BROKEN);
        if components_of(accessor.dimensions()) != Some(2) {
            return Err(broken(format!(
                "its TEXCOORD_{set} accessor {} is {:?}, not VEC2",
                accessor.index(),
                accessor.dimensions()
            )));
        }
        self.charge_accessor(&accessor, 2)?;
        let uvs: Vec<[f64; 2]> = read_accessor(&accessor, 2, self.buffers)
            .map_err(broken)?
            .chunks_exact(2)
            .map(|t| [t[0], 1.0 - t[1]])
            .collect();
        if uvs.len() < vertex_count {
            return Err(broken(format!(
                "its TEXCOORD_{set} has {} values for {vertex_count} vertices",
                uvs.len()
            )));
        }
        if uvs.iter().flatten().any(|c| !c.is_finite()) {
            return Err(broken(format!(
                "a TEXCOORD_{set} value is NaN or infinite, which glTF forbids"
            )));
        }
        Ok(Some(uvs))
    }

    /// Warnings about the whole file, added once at the end.
    fn finish_warnings(&mut self) {
        let file = self.file.clone();
        let skipped = std::mem::take(&mut self.skipped_modes);
        for (mode, count) in skipped {
            self.warn(format!(
                "{file}: {count} primitive(s) drawn as {mode} were skipped: they have no area, so \
                 they cannot exchange light."
            ));
        }
        if self.skinned_nodes > 0 {
            self.warn(format!(
                "{file}: {} node(s) have a skin, which is ignored: their meshes are placed in the \
                 bind pose by the node transforms.",
                self.skinned_nodes
            ));
        }
        if self.morphed_primitives > 0 {
            self.warn(format!(
                "{file}: {} primitive(s) have morph targets, which are ignored: the base \
                 geometry is used.",
                self.morphed_primitives
            ));
        }
        let used: Vec<&str> = self
            .document
            .extensions_used()
            .chain(self.document.extensions_required())
            .collect();
        if used.contains(&"KHR_lights_punctual") {
            self.warn(format!(
                "{file}: the file has KHR_lights_punctual lights; punctual lights are not area \
                 lights, so they are ignored. Give a material an emissiveFactor (or add an \
                 emitting surface) to light the scene."
            ));
        }
        if used.contains(&"KHR_texture_transform") {
            self.warn(format!(
                "{file}: the file uses KHR_texture_transform, which is ignored: textures are \
                 mapped with the untransformed texture coordinates."
            ));
        }
        if used.contains(&"KHR_materials_pbrSpecularGlossiness") {
            self.warn(format!(
                "{file}: the file uses KHR_materials_pbrSpecularGlossiness, which is ignored: \
                 the metallic-roughness baseColorFactor is used as reflectance."
            ));
        }
        if let Some(index) = self.default_material {
            let triangles = self
                .desc
                .polygons
                .iter()
                .filter(|p| p.material == index)
                .count();
            let name = self
                .desc
                .materials
                .get(index)
                .map_or(DEFAULT_MATERIAL, |m| m.name.as_str())
                .to_owned();
            self.warn(format!(
                "{file}: {triangles} triangle(s) have no material; they get glTF's default \
                 material, named \"{name}\": white (reflectance 1, which the scene builder \
                 clamps) and not emitting. Its metallic value is ignored."
            ));
        }
        if self.desc.polygons.is_empty() {
            self.warn(format!(
                "{file}: the scene holds no triangles, so nothing was imported."
            ));
        }
    }
}

/// A node's local transform in `f64`: its matrix, or T·R·S with the rotation normalised (the
/// spec requires unit quaternions; exporters round them).
fn local_matrix(node: &::gltf::Node<'_>) -> DMat4 {
    match node.transform() {
        ::gltf::scene::Transform::Matrix { matrix } => {
            DMat4::from_cols_array_2d(&matrix.map(|column| column.map(f64::from)))
        }
        ::gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let [x, y, z, w] = rotation.map(f64::from);
            let quat = DQuat::from_xyzw(x, y, z, w);
            let length = quat.length();
            let quat = if length.is_finite() && length > 0.0 {
                quat / length
            } else {
                DQuat::IDENTITY
            };
            DMat4::from_scale_rotation_translation(
                DVec3::from(scale.map(f64::from)),
                quat,
                DVec3::from(translation.map(f64::from)),
            )
        }
    }
}

/// Triangles from vertex indices, per the glTF spec's definitions of the modes (which keep
/// every triangle's winding the same as the first's).
fn assemble(mode: Mode, indices: &[usize]) -> Vec<[usize; 3]> {
    match mode {
        Mode::Triangles => indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect(),
        Mode::TriangleStrip => indices
            .windows(3)
            .enumerate()
            .map(|(i, w)| {
                if i % 2 == 0 {
                    [w[0], w[1], w[2]]
                } else {
                    [w[0], w[2], w[1]]
                }
            })
            .collect(),
        Mode::TriangleFan => match indices.split_first() {
            Some((&first, rest)) => rest.windows(2).map(|w| [w[0], w[1], first]).collect(),
            None => Vec::new(),
        },
        _ => Vec::new(),
    }
}
