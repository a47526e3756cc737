//! Export of a solved scene as a lit mesh: glTF 2.0 (`.glb`, or `.gltf` with a `.bin` beside
//! it) or PLY, with the solution baked into per-vertex colours.
//!
//! The point is to look at (and reuse) a solution outside the engine, in Blender, three.js or
//! any glTF viewer, and to hand the numbers to other tools. What is stored:
//!
//! - the mesh's triangles in metres, both sheets of two-sided surfaces (each sheet has its own
//!   vertices and winding, so each side shows its own radiosity and back-face culling works);
//! - per vertex the outgoing radiance L = B/π in W/(m²·sr), linear RGB, from the solution's
//!   vertex radiosity ([`Solved::vertex_radiosity`]). Radiance, not radiosity, because that is
//!   what a viewer's pixel shows of a diffuse surface. It is not tone-mapped: PLY stores it
//!   exactly as the vertex colour; glTF stores it exactly as the attribute `_RADIANCE` and,
//!   because the specification requires COLOR_0 to lie in [0, 1], clamped to 1 as COLOR_0
//!   (what a viewer would show of brighter values anyway);
//! - per vertex the surface normal, and (glTF) one primitive per scene material carrying the
//!   material's reflectance and emission, so the scene can be re-lit or re-solved elsewhere;
//! - (glTF) per vertex its scene surface (`_SURFACE`) and, with two light groups or more, each
//!   group's share of the radiance (`_RADIANCE_G0`, …: linear, so a viewer relights by mixing
//!   them), with a summary of the groups, surfaces and cameras in `asset.extras.radiosity`
//!   (docs/viewer.md lists every field). PLY, a plain vertex-colour format, has neither.
//!
//! Note that glTF defines COLOR_0 as a multiplier of the base colour, so a PBR viewer that
//! honours it shows reflectance × COLOR_0 under its own lights, not the solution as computed;
//! the radiance as such is what a vertex-colour or emission-only view shows.
//!
//! glTF is built with `gltf-json` (the crate the importer's `gltf` already depends on), so the
//! document's field names and shapes come from a typed model of the specification rather than
//! from hand-written JSON.

use crate::error::{Error, Result};
use crate::io::atomic::{write_atomically, write_bytes_atomically, write_error};
use crate::mesh::{ElementId, Mesh, Side, VertexId};
use crate::pipeline::Solved;
use crate::scene::{MaterialId, Scene};

mod summary;
use glam::DVec3;
use gltf_json as json;
use json::validation::Checked::Valid;
use json::validation::USize64;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::io::{self, Write};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The file extensions [`write_export`] accepts, in the order messages list them.
pub const SUPPORTED_EXTENSIONS: [&str; 3] = ["glb", "gltf", "ply"];

/// What the asset's `extras` say about the numbers, so that nobody has to guess the units of
/// a colour that is not in [0, 1].
const UNITS_NOTE: &str = "_RADIANCE is outgoing radiance in W/(m²·sr), linear, unclamped; \
     COLOR_0 is the same clamped to [0, 1], as glTF requires of COLOR_0; \
     radiosity = π·_RADIANCE (W/m²); positions in metres";

/// The application-specific attribute (glTF wants those to start with `_`; `gltf-json` adds
/// the underscore) that holds the exact radiance.
const RADIANCE_ATTRIBUTE: &str = "RADIANCE";

/// The glTF extension that lets emission exceed 1: without it an emitter's radiance could only
/// be stored clamped.
const EMISSIVE_STRENGTH: &str = "KHR_materials_emissive_strength";

/// Bytes of one vertex attribute (three f32) and of one triangle (three u32).
const VEC3_BYTES: usize = 12;

/// Bytes of one scalar f32 vertex attribute (`_SURFACE`).
const SCALAR_BYTES: usize = 4;

/// The attribute (after `gltf-json`'s underscore: `_SURFACE`) holding each vertex's surface.
const SURFACE_ATTRIBUTE: &str = "SURFACE";

/// The attribute name (without the underscore) of light group `g`'s radiance.
fn group_attribute(g: usize) -> String {
    format!("{RADIANCE_ATTRIBUTE}_G{g}")
}

/// An output format, from the output path's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportFormat {
    /// Binary glTF: JSON and buffer in one file.
    Glb,
    /// glTF JSON with the buffer in a `.bin` file beside it.
    Gltf,
    /// Binary little-endian PLY.
    Ply,
}

impl ExportFormat {
    /// The format a path's extension names (case-insensitive), or [`Error::InvalidOption`]
    /// listing the supported ones. Callers check this before solving, so that a typo in the
    /// output name does not cost a whole solve.
    pub fn from_path(path: &Path) -> Result<ExportFormat> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("glb") => Ok(ExportFormat::Glb),
            Some("gltf") => Ok(ExportFormat::Gltf),
            Some("ply") => Ok(ExportFormat::Ply),
            other => Err(Error::InvalidOption {
                problem: match other {
                    Some(ext) => format!("{}: cannot export to a .{ext} file", path.display()),
                    None => format!(
                        "{}: the output has no extension to choose the format by",
                        path.display()
                    ),
                },
                fix: format!(
                    "give the output one of the extensions {}",
                    SUPPORTED_EXTENSIONS
                        .iter()
                        .map(|e| format!(".{e}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            }),
        }
    }
}

/// The vertices and triangles of one material, as ranges into [`ExportMesh`]'s arrays.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MaterialGroup {
    /// The scene material the group's triangles carry.
    pub material: MaterialId,
    /// Its vertices: indices into the mesh's per-vertex arrays.
    pub vertices: Range<u32>,
    /// Its triangles: indices into the mesh's triangle list.
    pub triangles: Range<u32>,
}

/// The exported geometry, in the order every format writes it: vertices grouped by material
/// (in scene order), so that each glTF primitive is one contiguous range of every array.
#[derive(Clone, Debug)]
pub struct ExportMesh<'a> {
    scene: &'a Scene,
    /// Positions in metres.
    pub positions: Vec<[f32; 3]>,
    /// Unit normals of the side each vertex belongs to.
    pub normals: Vec<[f32; 3]>,
    /// Outgoing radiance L = B/π per vertex, W/(m²·sr), linear RGB, never negative.
    pub radiance: Vec<[f32; 3]>,
    /// Vertex indices (into the arrays above), counter-clockwise seen from the lit side.
    pub triangles: Vec<[u32; 3]>,
    /// One group per material that has geometry, in scene order; materials no surface uses
    /// have no group (a glTF primitive cannot be empty).
    pub groups: Vec<MaterialGroup>,
    /// The mesh vertex each exported vertex is (several sheets never share one), so that any
    /// other vertex radiosity over the same mesh maps onto the export ([`ExportMesh::radiance_of`]).
    pub mesh_vertices: Vec<VertexId>,
    /// The scene surface each vertex belongs to (a vertex belongs to one sheet of one
    /// surface): glTF's `_SURFACE`, an index into the viewer summary's `surfaces`.
    pub surfaces: Vec<u32>,
    /// With two light groups or more, each group's own radiance per vertex (same units and
    /// order as `radiance`): glTF's `_RADIANCE_G0`, `_RADIANCE_G1`, …. Linear shares, not
    /// clipped: Σ_g w_g L_g clipped at 0 is the radiance of the scene with group g dimmed by
    /// w_g (with every w_g = 1, `radiance` itself).
    pub group_radiance: Vec<Vec<[f32; 3]>>,
    /// What a viewer needs beside the mesh (groups, surfaces, cameras, units): glTF's
    /// `asset.extras.radiosity`, documented in docs/viewer.md.
    pub summary: serde_json::Value,
}

impl<'a> ExportMesh<'a> {
    /// Collects the solved mesh: every sheet's triangles, its vertices with their normals and
    /// radiance.
    pub fn new(scene: &'a Scene, solved: &Solved) -> ExportMesh<'a> {
        let mesh = solved.prepared().mesh();
        let mut out = ExportMesh::from_vertex_radiosity(scene, mesh, solved.vertex_radiosity());
        if let Some(groups) = solved.groups() {
            out.group_radiance = (0..groups.names.len())
                .filter_map(|g| solved.group_vertex_radiosity(g))
                .map(|vertex| out.linear_radiance_of(&vertex))
                .collect();
        }
        out.summary = summary::viewer_summary(
            scene,
            mesh,
            Some(solved.shown_radiosity()),
            solved.groups(),
            Some(solved.prepared().solver().name()),
        );
        out
    }

    /// Collects `mesh` (built from `scene`) with any radiosity per mesh vertex, W/m²: what a
    /// solve in progress shows ([`crate::shade::vertex_radiosity`] of its display radiosity).
    pub fn from_vertex_radiosity(
        scene: &'a Scene,
        mesh: &Mesh,
        vertex_radiosity: &[[f64; 3]],
    ) -> ExportMesh<'a> {
        let mut surfaces_of: Vec<Vec<usize>> = vec![Vec::new(); scene.materials.len()];
        for (index, surface) in scene.surfaces.iter().enumerate() {
            surfaces_of[surface.material.0 as usize].push(index);
        }
        let mut out = ExportMesh {
            scene,
            positions: Vec::new(),
            normals: Vec::new(),
            radiance: Vec::new(),
            triangles: Vec::new(),
            groups: Vec::new(),
            mesh_vertices: Vec::new(),
            surfaces: Vec::new(),
            group_radiance: Vec::new(),
            summary: summary::viewer_summary(scene, mesh, None, None, None),
        };
        // Mesh vertex → exported index. Vertices belong to one sheet, hence to one material,
        // so one table serves every group.
        let mut exported = vec![u32::MAX; mesh.vertices.len()];
        for (material, surfaces) in surfaces_of.iter().enumerate() {
            let first_vertex = out.positions.len() as u32;
            let first_triangle = out.triangles.len() as u32;
            for &surface in surfaces {
                for &element in &mesh.surface_elements[surface] {
                    for_each_sheet_triangle(mesh, element, |triangle| {
                        let indices = triangle
                            .map(|v| out.vertex(mesh, vertex_radiosity, &mut exported, v, element));
                        out.triangles.push(indices);
                    });
                }
            }
            if out.triangles.len() as u32 > first_triangle {
                out.groups.push(MaterialGroup {
                    material: MaterialId(material as u32),
                    vertices: first_vertex..out.positions.len() as u32,
                    triangles: first_triangle..out.triangles.len() as u32,
                });
            }
        }
        out
    }

    /// Vertices of the exported mesh.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Triangles of the exported mesh.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The exported index of mesh vertex `v`, adding the vertex on first use. `element` is the
    /// element being exported, whose normal stands in should the vertex's mean normal vanish.
    fn vertex(
        &mut self,
        mesh: &Mesh,
        vertex_radiosity: &[[f64; 3]],
        exported: &mut [u32],
        v: VertexId,
        element: ElementId,
    ) -> u32 {
        let slot = &mut exported[v.0 as usize];
        if *slot == u32::MAX {
            *slot = self.positions.len() as u32;
            self.positions
                .push(mesh.vertices[v.0 as usize].as_vec3().to_array());
            self.normals.push(
                vertex_normal(mesh, v, mesh.element(element).normal)
                    .as_vec3()
                    .to_array(),
            );
            self.radiance.push(radiance(vertex_radiosity[v.0 as usize]));
            self.mesh_vertices.push(v);
            self.surfaces.push(mesh.element(element).surface.0);
        }
        *slot
    }

    /// Outgoing radiance per exported vertex, in the export's vertex order, of another
    /// radiosity per vertex of the same mesh (W/m²): a later state of a progressive solve,
    /// or one light group's share.
    pub fn radiance_of(&self, vertex_radiosity: &[[f64; 3]]) -> Vec<[f32; 3]> {
        self.mesh_vertices
            .iter()
            .map(|v| radiance(vertex_radiosity[v.0 as usize]))
            .collect()
    }

    /// [`ExportMesh::radiance_of`] without the clip at 0: a light group's share, which may
    /// dip below 0 at a boundary vertex where the share's extrapolation undershoots; the sum
    /// of the shares, clipped, is the vertex's radiance.
    fn linear_radiance_of(&self, vertex_radiosity: &[[f64; 3]]) -> Vec<[f32; 3]> {
        self.mesh_vertices
            .iter()
            .map(|v| {
                vertex_radiosity[v.0 as usize].map(|b| {
                    let l = (b / PI) as f32;
                    if l.is_finite() { l } else { 0.0 }
                })
            })
            .collect()
    }

    /// The binary glTF (`.glb`) of the export, in memory, as [`ExportMesh::write`] writes it
    /// to a `.glb` file (`name` only names it in messages).
    pub fn glb_bytes(&self, name: &Path) -> Result<Vec<u8>> {
        self.require_triangles()?;
        let (root, bin) = self.gltf_document(None);
        let json = root
            .to_vec()
            .map_err(|e| write_error(name, "writing the glTF binary", io::Error::other(e)))?;
        glb_container(name, &json, &bin)
    }

    /// Refuses to export a mesh without triangles (a glTF file of it would be invalid).
    fn require_triangles(&self) -> Result<()> {
        if self.groups.is_empty() {
            return Err(Error::InvalidScene {
                file: self.scene.source.clone(),
                element: "the scene".into(),
                problem: "the mesh has no triangles to export".into(),
                fix: "give the scene at least one surface with an area".into(),
            });
        }
        Ok(())
    }

    /// Writes the export to `path` in the format its extension names; returns the files
    /// written (two for `.gltf`: the JSON and its `.bin`).
    ///
    /// Every file is written atomically; when the second file of a `.gltf` cannot be
    /// written, the first is removed again, so that a failed export leaves nothing behind.
    pub fn write(&self, path: &Path) -> Result<Vec<PathBuf>> {
        let format = ExportFormat::from_path(path)?;
        self.require_triangles()?;
        match format {
            ExportFormat::Glb => {
                let glb = self.glb_bytes(path)?;
                write_bytes_atomically(path, "writing the glTF binary", &glb)?;
                Ok(vec![path.to_path_buf()])
            }
            ExportFormat::Gltf => {
                let action = "writing the glTF file";
                let bin_path = path.with_extension("bin");
                let uri = relative_uri(&bin_path)?;
                let (root, bin) = self.gltf_document(Some(uri));
                let mut json = root
                    .to_vec_pretty()
                    .map_err(|e| write_error(path, action, io::Error::other(e)))?;
                json.push(b'\n');
                // The buffer first: a reader that finds the JSON then also finds its buffer.
                write_bytes_atomically(&bin_path, "writing the glTF buffer", &bin)?;
                if let Err(error) = write_bytes_atomically(path, action, &json) {
                    // Best effort: the write error is what the user needs to see.
                    let _ = std::fs::remove_file(&bin_path);
                    return Err(error);
                }
                Ok(vec![path.to_path_buf(), bin_path])
            }
            ExportFormat::Ply => {
                self.write_ply(path)?;
                Ok(vec![path.to_path_buf()])
            }
        }
    }

    /// The glTF document and its binary buffer. `uri` names an external buffer file (.gltf);
    /// `None` means the buffer is the GLB's BIN chunk.
    ///
    /// The radiance goes in twice. The glTF specification says COLOR_0 "MUST be clamped to
    /// [0.0, 1.0]" (the Khronos validator reports anything above 1 as an error), so COLOR_0
    /// holds the radiance clamped to 1 (which is what viewers would show anyway) and the
    /// application-specific `_RADIANCE` holds it exactly.
    ///
    /// Buffer layout: all positions, all normals, all COLOR_0, all `_RADIANCE`, all indices,
    /// one buffer view each. Every primitive's accessors point into these views at its own
    /// offset, so the vertex views carry a byteStride (required when several accessors share
    /// a vertex view).
    /// Everything is 4-byte data, so every offset is 4-byte aligned without padding.
    fn gltf_document(&self, uri: Option<String>) -> (json::Root, Vec<u8>) {
        let n = self.positions.len();
        let clamped: Vec<[f32; 3]> = self
            .radiance
            .iter()
            .map(|l| l.map(|x| x.min(1.0)))
            .collect();
        let vec3_arrays = 4 + self.group_radiance.len();
        let mut bin = Vec::with_capacity(
            vec3_arrays * n * VEC3_BYTES + n * SCALAR_BYTES + self.triangles.len() * VEC3_BYTES,
        );
        let mut arrays = vec![&self.positions, &self.normals, &clamped, &self.radiance];
        arrays.extend(self.group_radiance.iter());
        for array in arrays {
            for v in array.iter() {
                for x in v {
                    bin.extend_from_slice(&x.to_le_bytes());
                }
            }
        }
        // f32 represents every surface index exactly up to 2^24 surfaces; three.js and most
        // viewers read float attributes without conversion.
        for &surface in &self.surfaces {
            bin.extend_from_slice(&(surface as f32).to_le_bytes());
        }
        // Each primitive's attribute accessors start at its own first vertex, so its indices
        // count from there. The groups cover the triangles in order, so this writes them all.
        for group in &self.groups {
            for t in &self.triangles[group.triangles.start as usize..group.triangles.end as usize] {
                for i in t {
                    bin.extend_from_slice(&(i - group.vertices.start).to_le_bytes());
                }
            }
        }

        let mut root = json::Root::default();
        let buffer = root.push(json::Buffer {
            byte_length: USize64::from(bin.len()),
            name: None,
            uri,
            extensions: None,
            extras: None,
        });
        let vertex_bytes = n * VEC3_BYTES;
        let mut view = |offset: usize, length: usize, stride: Option<usize>| {
            let target = match stride {
                Some(_) => json::buffer::Target::ArrayBuffer,
                None => json::buffer::Target::ElementArrayBuffer,
            };
            let stride = stride.map(json::buffer::Stride);
            root.push(json::buffer::View {
                buffer,
                byte_length: USize64::from(length),
                byte_offset: Some(USize64::from(offset)),
                byte_stride: stride,
                name: None,
                target: Some(Valid(target)),
                extensions: None,
                extras: None,
            })
        };
        let vec3 = Some(VEC3_BYTES);
        let position_view = view(0, vertex_bytes, vec3);
        let normal_view = view(vertex_bytes, vertex_bytes, vec3);
        let colour_view = view(2 * vertex_bytes, vertex_bytes, vec3);
        let radiance_view = view(3 * vertex_bytes, vertex_bytes, vec3);
        let group_views: Vec<_> = (0..self.group_radiance.len())
            .map(|g| view((4 + g) * vertex_bytes, vertex_bytes, vec3))
            .collect();
        let surface_offset = vec3_arrays * vertex_bytes;
        let surface_view = view(surface_offset, n * SCALAR_BYTES, Some(SCALAR_BYTES));
        let index_view = view(
            surface_offset + n * SCALAR_BYTES,
            self.triangles.len() * VEC3_BYTES,
            None,
        );

        let mut uses_emissive_strength = false;
        let mut primitives = Vec::with_capacity(self.groups.len());
        for group in &self.groups {
            let vertices = group.vertices.start as usize..group.vertices.end as usize;
            let (lo, hi) = bounds(&self.positions[vertices.clone()]);
            let vertex_offset = vertices.start * VEC3_BYTES;
            let mut attribute = |view, min_max: Option<([f32; 3], [f32; 3])>| {
                root.push(accessor(
                    view,
                    vertex_offset,
                    vertices.len(),
                    json::accessor::ComponentType::F32,
                    json::accessor::Type::Vec3,
                    min_max,
                ))
            };
            let positions = attribute(position_view, Some((lo, hi)));
            let normals = attribute(normal_view, None);
            let colours = attribute(colour_view, None);
            let radiance = attribute(radiance_view, None);
            let group_accessors: Vec<_> = group_views
                .iter()
                .map(|&view| attribute(view, None))
                .collect();
            let surfaces = root.push(accessor(
                surface_view,
                vertices.start * SCALAR_BYTES,
                vertices.len(),
                json::accessor::ComponentType::F32,
                json::accessor::Type::Scalar,
                None,
            ));
            let triangles = group.triangles.start as usize..group.triangles.end as usize;
            let indices = root.push(accessor(
                index_view,
                triangles.start * VEC3_BYTES,
                triangles.len() * 3,
                json::accessor::ComponentType::U32,
                json::accessor::Type::Scalar,
                None,
            ));
            let (material, strong) =
                gltf_material(&self.scene.materials[group.material.0 as usize]);
            uses_emissive_strength |= strong;
            let material = root.push(material);
            let mut attributes = BTreeMap::new();
            attributes.insert(Valid(json::mesh::Semantic::Positions), positions);
            attributes.insert(Valid(json::mesh::Semantic::Normals), normals);
            attributes.insert(Valid(json::mesh::Semantic::Colors(0)), colours);
            attributes.insert(
                Valid(json::mesh::Semantic::Extras(RADIANCE_ATTRIBUTE.into())),
                radiance,
            );
            for (g, accessor) in group_accessors.into_iter().enumerate() {
                attributes.insert(
                    Valid(json::mesh::Semantic::Extras(group_attribute(g))),
                    accessor,
                );
            }
            attributes.insert(
                Valid(json::mesh::Semantic::Extras(SURFACE_ATTRIBUTE.into())),
                surfaces,
            );
            primitives.push(json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: None,
                indices: Some(indices),
                material: Some(material),
                mode: Valid(json::mesh::Mode::Triangles),
                targets: None,
            });
        }
        let mesh = root.push(json::Mesh {
            extensions: None,
            extras: None,
            name: Some(self.scene.name.clone()),
            primitives,
            weights: None,
        });
        let node = root.push(json::Node {
            mesh: Some(mesh),
            name: Some(self.scene.name.clone()),
            ..Default::default()
        });
        let scene = root.push(json::Scene {
            extensions: None,
            extras: None,
            name: Some(self.scene.name.clone()),
            nodes: vec![node],
        });
        root.scene = Some(scene);
        if uses_emissive_strength {
            root.extensions_used.push(EMISSIVE_STRENGTH.to_string());
        }
        root.asset = json::Asset {
            generator: Some(format!("radiosity {}", env!("CARGO_PKG_VERSION"))),
            extras: asset_extras(self.scene, &self.summary),
            ..Default::default()
        };
        (root, bin)
    }

    /// Writes binary little-endian PLY: smaller and faster to read than ASCII, and exact.
    fn write_ply(&self, path: &Path) -> Result<()> {
        let action = "writing the PLY file";
        // Header lines are ASCII by convention; a scene name is reduced to printable ASCII so
        // that it cannot break the header.
        let name: String = self
            .scene
            .name
            .chars()
            .map(|c| {
                if c.is_ascii_graphic() || c == ' ' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let header = format!(
            "ply\n\
             format binary_little_endian 1.0\n\
             comment generated by radiosity {version} from scene {name}\n\
             comment positions in metres; nx ny nz is the unit normal of the lit side\n\
             comment red green blue are linear outgoing radiance in W/(m^2*sr), not 0-1 colours\n\
             comment radiosity = pi * colour, in W/m^2\n\
             element vertex {vertices}\n\
             property float x\n\
             property float y\n\
             property float z\n\
             property float nx\n\
             property float ny\n\
             property float nz\n\
             property float red\n\
             property float green\n\
             property float blue\n\
             element face {faces}\n\
             property list uchar uint vertex_indices\n\
             end_header\n",
            version = env!("CARGO_PKG_VERSION"),
            vertices = self.positions.len(),
            faces = self.triangles.len(),
        );
        write_atomically(path, action, |w| {
            let io = |e| write_error(path, action, e);
            w.write_all(header.as_bytes()).map_err(io)?;
            let mut record = [0u8; 9 * 4];
            for ((p, n), l) in self.positions.iter().zip(&self.normals).zip(&self.radiance) {
                for (k, x) in p.iter().chain(n).chain(l).enumerate() {
                    record[4 * k..4 * k + 4].copy_from_slice(&x.to_le_bytes());
                }
                w.write_all(&record).map_err(io)?;
            }
            let mut face = [0u8; 1 + 3 * 4];
            face[0] = 3;
            for t in &self.triangles {
                for (k, i) in t.iter().enumerate() {
                    face[1 + 4 * k..5 + 4 * k].copy_from_slice(&i.to_le_bytes());
                }
                w.write_all(&face).map_err(io)?;
            }
            Ok(())
        })
    }
}

/// Outgoing radiance L = B/π, W/(m²·sr). `max` also turns a NaN into 0. Negative values can
/// only be solver round-off (radiosity is never negative), and a negative colour means
/// nothing to a viewer.
fn radiance(radiosity: [f64; 3]) -> [f32; 3] {
    radiosity.map(|b| (b / PI).max(0.0) as f32)
}

/// Writes an already solved scene to `path`, in the format its extension names (`.glb`,
/// `.gltf` or `.ply`, case-insensitive). See the module documentation for what the files hold.
pub fn write_export(path: &Path, scene: &Scene, solved: &Solved) -> Result<()> {
    ExportMesh::new(scene, solved).write(path).map(|_| ())
}

/// Calls `f` with each triangle of `element`'s sheet, as mesh vertices counter-clockwise about
/// the element's normal.
///
/// Mesh triangles are stored once, in front winding with front-sheet vertices. A back element
/// has its own vertex copies and its front twin's corners reversed, so its triangles are the
/// twin's, mapped corner for corner onto the copies and wound the other way.
fn for_each_sheet_triangle(mesh: &Mesh, element: ElementId, mut f: impl FnMut([VertexId; 3])) {
    let e = mesh.element(element);
    let range = mesh.element_triangles[element.0 as usize].clone();
    match e.side {
        Side::Front => {
            for t in range {
                f(mesh.triangles[t as usize].vertices);
            }
        }
        Side::Back => {
            let Some(first) = range.clone().next() else {
                return;
            };
            let twin = mesh.element(mesh.triangles[first as usize].front);
            let (front, back) = (twin.corners(), e.corners());
            let last = back.len() - 1;
            let copy = |v: VertexId| front.iter().position(|&c| c == v).map(|j| back[last - j]);
            for t in range {
                let [a, b, c] = mesh.triangles[t as usize].vertices;
                match (copy(a), copy(b), copy(c)) {
                    (Some(a), Some(b), Some(c)) => f([a, c, b]),
                    // Triangles are fans over their element's corners, so this cannot happen.
                    _ => debug_assert!(false, "triangle {t} is not over its element's corners"),
                }
            }
        }
    }
}

/// The area-weighted mean of the normals of the elements at `v`, normalised: the element
/// normal wherever the sheet is flat, and a smooth compromise at the shared vertices of a
/// slightly twisted quad. `fallback` is used should the mean vanish.
fn vertex_normal(mesh: &Mesh, v: VertexId, fallback: DVec3) -> DVec3 {
    let sum = mesh
        .adjacency
        .elements_at(v)
        .iter()
        .map(|&e| mesh.element(e))
        .fold(DVec3::ZERO, |sum, e| sum + e.normal * e.area);
    sum.try_normalize().unwrap_or(fallback)
}

/// Component-wise minimum and maximum (glTF requires them on POSITION accessors).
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

fn accessor(
    view: json::Index<json::buffer::View>,
    byte_offset: usize,
    count: usize,
    component: json::accessor::ComponentType,
    kind: json::accessor::Type,
    min_max: Option<([f32; 3], [f32; 3])>,
) -> json::Accessor {
    let array = |v: [f32; 3]| json::Value::from(v.to_vec());
    json::Accessor {
        buffer_view: Some(view),
        byte_offset: Some(USize64::from(byte_offset)),
        count: USize64::from(count),
        component_type: Valid(json::accessor::GenericComponentType(component)),
        extensions: None,
        extras: None,
        type_: Valid(kind),
        min: min_max.map(|(lo, _)| array(lo)),
        max: min_max.map(|(_, hi)| array(hi)),
        name: None,
        normalized: false,
        sparse: None,
    }
}

/// A scene material as a glTF PBR material: diffuse (metallic 0, roughness 1) with the
/// reflectance as base colour and the emitted radiance E/π as emission. glTF's emissive factor
/// stops at 1, so a brighter emitter is stored as its colour scaled to a largest channel of 1
/// times an emissive strength (KHR_materials_emissive_strength), which keeps the product, and
/// so the radiance, exact. Returns whether the extension was needed.
fn gltf_material(material: &crate::scene::Material) -> (json::Material, bool) {
    let [r, g, b] = material.reflectance.map(|x| x as f32);
    let radiance = material.emission.map(|e| e / PI);
    let peak = radiance.iter().fold(0.0f64, |m, &x| m.max(x));
    let (factor, strength) = if peak > 1.0 {
        (radiance.map(|x| (x / peak) as f32), Some(peak as f32))
    } else {
        (radiance.map(|x| x as f32), None)
    };
    // The struct has one field per enabled gltf-json extension feature; the update fills
    // those other crates in the build may enable, although today there are none.
    #[allow(clippy::needless_update)]
    let extensions = strength.map(|s| json::extensions::material::Material {
        emissive_strength: Some(json::extensions::material::EmissiveStrength {
            emissive_strength: json::extensions::material::EmissiveStrengthFactor(s),
        }),
        ..Default::default()
    });
    let gltf = json::Material {
        name: Some(material.name.clone()),
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor([r, g, b, 1.0]),
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(1.0),
            ..Default::default()
        },
        emissive_factor: json::material::EmissiveFactor(factor),
        extensions,
        ..Default::default()
    };
    (gltf, strength.is_some())
}

/// The asset's `extras`: the units note and where the scene came from.
fn asset_extras(scene: &Scene, summary: &serde_json::Value) -> json::Extras {
    let extras = serde_json::json!({
        "units": UNITS_NOTE,
        "scene": scene.name,
        "source": scene.source,
        "radiosity": summary,
    });
    // Serialising a `Value` cannot fail (its keys are strings); should it ever, the file is
    // still valid without its extras.
    serde_json::value::to_raw_value(&extras).ok()
}

/// The URI of `path`'s file name, relative to its directory: RFC 3986 unreserved characters as
/// they are, every other byte percent-encoded, so that spaces, `#` or non-ASCII names survive.
fn relative_uri(path: &Path) -> Result<String> {
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| Error::InvalidOption {
            problem: format!("{}: the file name is not valid UTF-8", path.display()),
            fix: "give the .gltf output a UTF-8 file name (its .bin is referenced by name)".into(),
        })?;
    let mut uri = String::with_capacity(name.len());
    for byte in name.bytes() {
        if byte.is_ascii_alphanumeric() || b"-._~".contains(&byte) {
            uri.push(byte as char);
        } else {
            uri.push_str(&format!("%{byte:02X}"));
        }
    }
    Ok(uri)
}

/// Wraps the JSON and the buffer in the GLB container (the `gltf` crate's [`gltf::binary::Glb`]):
/// a 12-byte header, the JSON chunk padded with spaces and the BIN chunk padded with zeros,
/// each to a multiple of 4 bytes.
fn glb_container(path: &Path, json: &[u8], bin: &[u8]) -> Result<Vec<u8>> {
    let pad = |n: usize| n.div_ceil(4) * 4;
    let total = 12 + 8 + pad(json.len()) + 8 + pad(bin.len());
    // The crate stores the lengths with `as u32`: check that they fit first.
    let Ok(length) = u32::try_from(total) else {
        return Err(Error::InvalidOption {
            problem: format!(
                "{}: the export would be {total} bytes, more than a GLB file can hold (4 GiB)",
                path.display()
            ),
            fix: "export to .gltf (its buffer is a separate file) or ask for fewer elements".into(),
        });
    };
    let glb = gltf::binary::Glb {
        // `to_vec` writes the header from the chunks; filled in for completeness.
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length,
        },
        json: json.into(),
        bin: Some(bin.into()),
    };
    // Writing into a `Vec` cannot fail; reported like a write error should it ever.
    glb.to_vec()
        .map_err(|e| write_error(path, "writing the GLB file", io::Error::other(e)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::MeshOptions;
    use crate::pipeline::{PipelineOptions, solve_scene};
    use crate::progress::{Monitor, NoProgress};
    use crate::scene::builtin::cornell_box;

    fn solved_cornell() -> (Scene, Solved) {
        let scene = cornell_box();
        let options = PipelineOptions {
            mesh: MeshOptions {
                target_elements: 60,
                max_element_area: None,
            },
            ..Default::default()
        };
        let monitor = Monitor {
            progress: &NoProgress,
            cancel: None,
        };
        let solved = solve_scene(&scene, &options, monitor).expect("solve the Cornell box");
        (scene, solved)
    }

    #[test]
    fn every_sheet_triangle_is_exported_once_with_its_winding() {
        let (scene, solved) = solved_cornell();
        let export = ExportMesh::new(&scene, &solved);
        let mesh = solved.prepared().mesh();
        let sheet_triangles: usize = mesh.element_triangles.iter().map(|r| r.len()).sum();
        assert_eq!(export.triangle_count(), sheet_triangles);
        assert_eq!(export.vertex_count(), mesh.vertices.len());
        for t in &export.triangles {
            let p = t.map(|i| glam::Vec3::from_array(export.positions[i as usize]));
            let n = glam::Vec3::from_array(export.normals[t[0] as usize]);
            assert!((p[1] - p[0]).cross(p[2] - p[0]).dot(n) > 0.0, "{t:?}");
        }
    }

    #[test]
    fn the_glb_reads_back_with_the_gltf_crate() {
        let (scene, solved) = solved_cornell();
        let export = ExportMesh::new(&scene, &solved);
        let (root, bin) = export.gltf_document(None);
        let json = root.to_vec().expect("serialise");
        let glb = glb_container(Path::new("t.glb"), &json, &bin).expect("container");
        assert_eq!(glb.len() % 4, 0);
        let (document, buffers, _) = gltf::import_slice(&glb).expect("valid glTF");
        let mesh = document.meshes().next().expect("one mesh");
        let mut vertices = 0;
        for primitive in mesh.primitives() {
            let reader = primitive.reader(|b| Some(&buffers[b.index()]));
            let positions: Vec<_> = reader.read_positions().expect("positions").collect();
            let indices: Vec<u32> = reader.read_indices().expect("indices").into_u32().collect();
            assert!(indices.iter().all(|&i| (i as usize) < positions.len()));
            vertices += positions.len();
        }
        assert_eq!(vertices, export.vertex_count());
        assert_eq!(mesh.primitives().len(), scene.materials.len());
    }

    #[test]
    fn bright_emission_is_carried_by_the_strength_extension() {
        let (scene, _) = solved_cornell();
        let light = scene
            .materials
            .iter()
            .find(|m| m.name == "light")
            .expect("the Cornell box has a light");
        let (material, strong) = gltf_material(light);
        assert!(strong);
        let strength = material
            .extensions
            .and_then(|e| e.emissive_strength)
            .expect("strength")
            .emissive_strength
            .0;
        let emitted = material.emissive_factor.0.map(|f| f * strength);
        for (got, want) in emitted.iter().zip([17.0, 12.0, 4.0]) {
            assert!((got - want).abs() < 1e-4, "{emitted:?}");
        }
        assert!(
            material
                .emissive_factor
                .0
                .iter()
                .all(|&f| (0.0..=1.0).contains(&f))
        );
    }

    #[test]
    fn extensions_choose_the_format_case_insensitively() {
        assert_eq!(
            ExportFormat::from_path(Path::new("a.GLB")).ok(),
            Some(ExportFormat::Glb)
        );
        assert_eq!(
            ExportFormat::from_path(Path::new("a.gltf")).ok(),
            Some(ExportFormat::Gltf)
        );
        assert_eq!(
            ExportFormat::from_path(Path::new("a.Ply")).ok(),
            Some(ExportFormat::Ply)
        );
        let message = ExportFormat::from_path(Path::new("a.obj"))
            .expect_err("obj is not an export format")
            .to_string();
        assert!(message.contains(".glb, .gltf, .ply"), "{message}");
        assert!(ExportFormat::from_path(Path::new("a")).is_err());
    }

    #[test]
    fn uris_escape_what_is_not_unreserved() {
        assert_eq!(
            relative_uri(Path::new("dir/my scene#1é.bin")).expect("utf-8"),
            "my%20scene%231%C3%A9.bin"
        );
    }
}
