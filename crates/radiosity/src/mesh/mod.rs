//! Meshing: each surface is subdivided into elements (patches) of constant radiosity.
//!
//! Convex quadrilaterals become a structured grid of quads (the case docs/method.md's vertex rules
//! are written for); every other polygon is triangulated and each triangle is split uniformly,
//! with one split level per surface so that neighbouring triangles share their edge vertices.
//! Either way the elements of a surface form a conforming mesh: no T-vertices.
//!
//! Where another surface stands on a surface (a block on the floor), the surface is first
//! split along the footprint (see `contact`), so that no element straddles a contact line.
//!
//! Vertices are shared within a *sheet* (one side of one surface) and never across surfaces,
//! because radiosity is discontinuous where surfaces meet. A two-sided surface has two sheets
//! over the same triangles, the back one with its own vertices and reversed winding.

mod adjacency;
mod contact;
mod grid;
pub(crate) mod points;
mod refine;
pub mod reflectance;
pub mod sample;
mod subdivide;

pub use adjacency::Adjacency;

use crate::error::{Error, Result};
use crate::scene::{Scene, SurfaceId};
use glam::DVec3;

/// Index of an element in [`Mesh::elements`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ElementId(pub u32);

/// Index of a vertex in [`Mesh::vertices`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VertexId(pub u32);

/// Which side of its surface an element belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The front sheet: the side the surface's normal points to.
    Front,
    /// The back sheet of a two-sided surface, facing the other way.
    Back,
}

/// A patch of constant radiosity: a triangle or a quadrilateral.
#[derive(Clone, Debug)]
pub struct Element {
    /// The surface the element is a piece of.
    pub surface: SurfaceId,
    /// Which side of the surface the element belongs to.
    pub side: Side,
    /// Corner vertices, counter-clockwise about `normal`; the fourth is unused for triangles.
    pub corners: [VertexId; 4],
    /// Corners used in `corners`: 3 for a triangle, 4 for a quadrilateral.
    pub corner_count: u8,
    /// Area in m².
    pub area: f64,
    /// Unit normal of the side that emits and reflects.
    pub normal: DVec3,
    /// Area-weighted centroid, in metres.
    pub centroid: DVec3,
    /// Largest distance between two corners, in metres.
    pub diameter: f64,
}

impl Element {
    /// The element's corners: 3 or 4, counter-clockwise about `normal`.
    pub fn corners(&self) -> &[VertexId] {
        &self.corners[..self.corner_count as usize]
    }
    /// True for a quadrilateral.
    pub fn is_quad(&self) -> bool {
        self.corner_count == 4
    }
}

/// A triangle of the ray-traced geometry: the element seen from its front, and from its back
/// if the surface is two-sided.
#[derive(Clone, Copy, Debug)]
pub struct MeshTriangle {
    /// Vertices in front-side order (counter-clockwise about the front normal).
    pub vertices: [VertexId; 3],
    /// The front element the triangle belongs to.
    pub front: ElementId,
    /// The back element of a two-sided surface that sees the same triangle; `None` for a
    /// one-sided surface.
    pub back: Option<ElementId>,
}

/// How finely to mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshOptions {
    /// Aim for about this many elements over the whole scene (the back sheet of a two-sided
    /// surface comes on top).
    pub target_elements: usize,
    /// Make no element larger than this many m² (applied together with the target; the
    /// cells of a tapering quad differ from the mean cell by its taper).
    pub max_element_area: Option<f64>,
}

impl Default for MeshOptions {
    fn default() -> Self {
        MeshOptions {
            target_elements: 2000,
            max_element_area: None,
        }
    }
}

impl MeshOptions {
    /// The element area the options ask for, in m².
    pub fn element_area(&self, scene: &Scene) -> Result<f64> {
        if self.target_elements == 0 {
            return Err(Error::InvalidOption {
                problem: "the element target is 0".into(),
                fix: "ask for at least 1 element (`elements=N`)".into(),
            });
        }
        let mut element_area = scene.total_area() / self.target_elements as f64;
        if let Some(max) = self.max_element_area {
            if !(max > 0.0 && max.is_finite()) {
                return Err(Error::InvalidOption {
                    problem: format!("the maximum element area {max} is not positive"),
                    fix: "give a positive area in m²".into(),
                });
            }
            element_area = element_area.min(max);
        }
        Ok(element_area)
    }

    /// About how many elements meshing will make (every surface has at least one), so that
    /// memory can be checked before meshing.
    pub fn estimated_elements(&self, scene: &Scene) -> Result<usize> {
        let element_area = self.element_area(scene)?;
        let sides = |s: &crate::scene::Surface| if s.two_sided { 2.0 } else { 1.0 };
        let estimate: f64 = scene
            .surfaces
            .iter()
            .map(|s| sides(s) * (s.polygon.area / element_area).max(1.0))
            .sum();
        Ok(estimate.min(usize::MAX as f64 / 2.0) as usize)
    }
}

/// The meshed scene.
#[derive(Clone, Debug)]
pub struct Mesh {
    /// Vertex positions in metres.
    pub vertices: Vec<DVec3>,
    /// Elements, indexed by [`ElementId`].
    pub elements: Vec<Element>,
    /// Ray-traced triangles; each belongs to exactly one front element.
    pub triangles: Vec<MeshTriangle>,
    /// For each element, the range of its triangles in `triangles` (front elements own them;
    /// a back element points at its front twin's triangles).
    pub element_triangles: Vec<std::ops::Range<u32>>,
    /// Elements of each surface, in [`Scene::surfaces`] order, front sheet then back sheet.
    pub surface_elements: Vec<Vec<ElementId>>,
    /// Vertex ↔ element incidence within each sheet.
    pub adjacency: Adjacency,
    /// Bounding-box diagonal of the scene, in metres: the length scale for ray epsilons.
    pub scale: f64,
    /// Segments along which one surface stands on another (the mesh is split there), in
    /// metres: where light changes fastest, for the final gather to look at closely.
    pub contact_lines: Vec<[DVec3; 2]>,
    /// Per element: true when it lies on a footprint (another surface stands on it there, so
    /// it is hidden and refining it would buy nothing).
    pub footprint: Vec<bool>,
}

/// The largest mesh the dense solvers are built for; beyond it ids would overflow u32.
const MAX_ELEMENTS: usize = u32::MAX as usize / 4;

impl Mesh {
    /// Subdivides every surface of `scene`.
    pub fn build(scene: &Scene, options: &MeshOptions) -> Result<Mesh> {
        if options.target_elements == 0 {
            return Err(Error::InvalidOption {
                problem: "the element target is 0".into(),
                fix: "ask for at least 1 element (`elements=N`)".into(),
            });
        }
        let element_area = options.element_area(scene)?;
        let estimated = options.estimated_elements(scene)?;
        if estimated > MAX_ELEMENTS {
            return Err(Error::InvalidOption {
                problem: format!("about {estimated} elements were asked for"),
                fix: format!("ask for at most {MAX_ELEMENTS} elements"),
            });
        }

        let (lo, hi) = scene.bounds();
        check_extent(scene, lo, hi)?;
        let scale = (hi - lo).length().max(1e-9);
        let mut builder = MeshBuilder::default();
        let contacts = contact::ContactIndex::new(scene, scale);
        for (index, surface) in scene.surfaces.iter().enumerate() {
            let id = SurfaceId(index as u32);
            let front = builder.elements.len();
            let poly = &surface.polygon;
            let cap = options
                .max_element_area
                .is_some_and(|max| max <= element_area * (1.0 + 1e-12));
            if let Some(pieces) = contact::split_at_contacts(scene, index, scale, &contacts) {
                // Each piece with its own vertices: radiosity jumps at a contact line.
                subdivide::mesh_triangulated(&mut builder, id, &pieces.outside, element_area, cap);
                for footprint in &pieces.footprints {
                    builder.in_footprint = true;
                    mesh_polygon(&mut builder, id, footprint, element_area, cap);
                    builder.in_footprint = false;
                    let ring = &footprint.points;
                    for k in 0..ring.len() {
                        builder
                            .contact_lines
                            .push([ring[k], ring[(k + 1) % ring.len()]]);
                    }
                }
            } else {
                mesh_polygon(&mut builder, id, poly, element_area, cap);
            }
            let front_range = front..builder.elements.len();
            let mut ids: Vec<ElementId> =
                front_range.clone().map(|e| ElementId(e as u32)).collect();
            if surface.two_sided {
                ids.extend(builder.add_back_sheet(front_range));
            }
            builder.surface_elements.push(ids);
        }
        Ok(builder.finish(scene))
    }

    /// The element of `id`.
    pub fn element(&self, id: ElementId) -> &Element {
        &self.elements[id.0 as usize]
    }

    /// Elements in the mesh.
    pub fn len(&self) -> usize {
        self.elements.len()
    }

    /// True when the mesh has no elements.
    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }

    /// The triangles an element covers, as vertex positions in its own winding.
    pub fn element_triangle_points(&self, id: ElementId) -> impl Iterator<Item = [DVec3; 3]> + '_ {
        let element = self.element(id);
        let range = self.element_triangles[id.0 as usize].clone();
        let back = element.side == Side::Back;
        range.map(move |t| {
            let [a, b, c] = self.triangles[t as usize].vertices;
            let p = |v: VertexId| self.vertices[v.0 as usize];
            if back {
                [p(a), p(c), p(b)]
            } else {
                [p(a), p(b), p(c)]
            }
        })
    }

    /// The corner positions of an element, counter-clockwise about its normal.
    pub fn element_polygon(&self, id: ElementId) -> ([DVec3; 4], usize) {
        let e = self.element(id);
        let mut pts = [DVec3::ZERO; 4];
        for (k, v) in e.corners().iter().enumerate() {
            pts[k] = self.vertices[v.0 as usize];
        }
        (pts, e.corner_count as usize)
    }
}

/// The largest scene extent (its bounding box's diagonal, in metres) that the mesh takes.
/// Visibility is computed in single precision relative to the scene's corner: beyond about
/// 3.4e38 m a coordinate is infinite in `f32`, and sums and products of coordinates overflow
/// well before that (a polygon spanning ±1e50 m panicked in the BVH builder).
pub const MAX_SCENE_EXTENT: f64 = 1e30;

/// An [`Error::InvalidScene`] naming the surface that reaches farthest if the scene is larger
/// than [`MAX_SCENE_EXTENT`].
fn check_extent(scene: &Scene, lo: DVec3, hi: DVec3) -> Result<()> {
    let extent = (hi - lo).length();
    if extent <= MAX_SCENE_EXTENT {
        return Ok(());
    }
    let reach = |s: &crate::scene::Surface| {
        s.polygon
            .points
            .iter()
            .map(|p| p.abs().max_element())
            .fold(0.0, f64::max)
    };
    let farthest = scene
        .surfaces
        .iter()
        .max_by(|a, b| reach(a).total_cmp(&reach(b)));
    let (element, reaches) = match farthest {
        Some(s) => (
            format!("surface \"{}\"", s.name),
            format!(" (this surface has a coordinate of ±{:.3e} m)", reach(s)),
        ),
        None => ("surfaces".to_owned(), String::new()),
    };
    Err(Error::InvalidScene {
        file: scene.source.clone(),
        element,
        problem: format!(
            "the scene spans {extent:.3e} m, more than the {MAX_SCENE_EXTENT:.0e} m that its \
             single-precision visibility can hold{reaches}"
        ),
        fix: "check the coordinates of this surface (a mistyped exponent?) and the scene's \
              units, or remove the surface"
            .into(),
    })
}

/// Meshes one polygon: a structured grid if it is a convex quad, else its triangulation
/// subdivided.
fn mesh_polygon(
    builder: &mut MeshBuilder,
    id: SurfaceId,
    poly: &crate::scene::polygon::PlanarPolygon,
    element_area: f64,
    cap: bool,
) {
    if let Some(quad) = grid::convex_quad(poly) {
        grid::mesh_quad(builder, id, quad, element_area, cap);
    } else {
        subdivide::mesh_triangulated(builder, id, poly, element_area, cap);
    }
}

/// Accumulates vertices, elements and triangles while surfaces are meshed.
#[derive(Default)]
pub(crate) struct MeshBuilder {
    vertices: Vec<DVec3>,
    elements: Vec<Element>,
    triangles: Vec<MeshTriangle>,
    element_triangles: Vec<std::ops::Range<u32>>,
    surface_elements: Vec<Vec<ElementId>>,
    contact_lines: Vec<[DVec3; 2]>,
    footprint: Vec<bool>,
    /// Whether the elements being added lie on a footprint.
    in_footprint: bool,
}

impl MeshBuilder {
    pub(crate) fn add_vertex(&mut self, p: DVec3) -> VertexId {
        self.vertices.push(p);
        VertexId(self.vertices.len() as u32 - 1)
    }

    /// Adds a front element over the given corners (3 or 4, counter-clockwise) and its
    /// triangles (a fan from the first corner). Degenerate elements (zero area) are skipped.
    pub(crate) fn add_element(&mut self, surface: SurfaceId, corners: &[VertexId]) {
        let p = |v: VertexId| self.vertices[v.0 as usize];
        let first_tri = self.triangles.len() as u32;
        let mut area = 0.0;
        let mut weighted_normal = DVec3::ZERO;
        let mut weighted_centroid = DVec3::ZERO;
        let id = ElementId(self.elements.len() as u32);
        for k in 1..corners.len() - 1 {
            let (a, b, c) = (corners[0], corners[k], corners[k + 1]);
            let cross = (p(b) - p(a)).cross(p(c) - p(a));
            let tri_area = 0.5 * cross.length();
            if tri_area <= 0.0 {
                continue;
            }
            area += tri_area;
            weighted_normal += cross;
            weighted_centroid += (p(a) + p(b) + p(c)) / 3.0 * tri_area;
            self.triangles.push(MeshTriangle {
                vertices: [a, b, c],
                front: id,
                back: None,
            });
        }
        if area <= 0.0 {
            return;
        }
        let mut diameter: f64 = 0.0;
        for (i, &a) in corners.iter().enumerate() {
            for &b in &corners[i + 1..] {
                diameter = diameter.max(p(a).distance(p(b)));
            }
        }
        let mut corner_array = [corners[0]; 4];
        corner_array[..corners.len()].copy_from_slice(corners);
        self.elements.push(Element {
            surface,
            side: Side::Front,
            corners: corner_array,
            corner_count: corners.len() as u8,
            area,
            normal: weighted_normal.normalize(),
            centroid: weighted_centroid / area,
            diameter,
        });
        self.footprint.push(self.in_footprint);
        self.element_triangles
            .push(first_tri..self.triangles.len() as u32);
    }

    /// Adds back-side twins of the given front elements, with their own vertex copies.
    pub(super) fn add_back_sheet(&mut self, front: std::ops::Range<usize>) -> Vec<ElementId> {
        let mut copies = std::collections::HashMap::new();
        let mut ids = Vec::with_capacity(front.len());
        for f in front {
            let twin = self.elements[f].clone();
            let mut corners = twin.corners;
            for v in corners.iter_mut().take(twin.corner_count as usize) {
                let pos = self.vertices[v.0 as usize];
                *v = *copies.entry(*v).or_insert_with(|| {
                    self.vertices.push(pos);
                    VertexId(self.vertices.len() as u32 - 1)
                });
            }
            corners[..twin.corner_count as usize].reverse();
            let id = ElementId(self.elements.len() as u32);
            let tris = self.element_triangles[f].clone();
            for t in tris.clone() {
                self.triangles[t as usize].back = Some(id);
            }
            self.elements.push(Element {
                side: Side::Back,
                corners,
                normal: -twin.normal,
                ..twin
            });
            self.element_triangles.push(tris);
            self.footprint.push(self.footprint[f]);
            ids.push(id);
        }
        ids
    }

    pub(super) fn finish(self, scene: &Scene) -> Mesh {
        let (lo, hi) = scene.bounds();
        let adjacency = Adjacency::build(self.vertices.len(), &self.elements);
        Mesh {
            vertices: self.vertices,
            elements: self.elements,
            triangles: self.triangles,
            element_triangles: self.element_triangles,
            surface_elements: self.surface_elements,
            adjacency,
            scale: (hi - lo).length().max(1e-9),
            contact_lines: self.contact_lines,
            footprint: self.footprint,
        }
    }
}
