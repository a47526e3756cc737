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
    /// Bounding-box diagonal of the scene, in metres: how far is "beyond the scene" for rays
    /// that leave it. No tolerance depends on it (a far-away speck would change them all):
    /// see [`Mesh::lift_at`].
    pub scale: f64,
    /// The surfaces' area-weighted median centroid, m: the origin of the single-precision ray
    /// casters, where they keep the most precision. A far-away speck, with next to no area,
    /// does not move it, where it moves the centre of the bounding box half-way to itself.
    pub origin: DVec3,
    /// The largest surface's bounding-box diagonal, m: with a point's distance from
    /// [`Mesh::origin`], it bounds the coordinates of any triangle through that point, and so
    /// the f32 rounding of that triangle's plane there.
    pub largest_surface: f64,
    /// Segments along which one surface stands on another (the mesh is split there), in
    /// metres: where light changes fastest, for the final gather to look at closely.
    pub contact_lines: Vec<[DVec3; 2]>,
    /// Per element: true when it lies on a footprint (another surface stands on it there, so
    /// it is hidden and refining it would buy nothing).
    pub footprint: Vec<bool>,
}

/// How far, in units of f32 rounding (`f32::EPSILON` times the coordinates' magnitude), a
/// point is lifted off its surface before a ray leaves it, and a segment's ends are trimmed:
/// the ray casters hold triangles in f32, whose planes are rounded by a few such units, and
/// the intersection test adds a few more. 64 is a wide margin over that, and at 64 the lift
/// on the Cornell box (8 µm) is near the 9.5 µm that 1e-5 of the scene's diagonal gave.
pub const LIFT_ULPS: f64 = 64.0;

/// The lift at `p` for ray casters with origin `origin` whose largest triangle lies within a
/// surface of extent `largest_surface` (see [`LIFT_ULPS`]): local, so that it scales with the
/// scene, and a surface far away changes nothing near the origin.
pub fn lift_at(origin: DVec3, largest_surface: f64, p: DVec3) -> f64 {
    let reach = (p - origin).abs().max_element() + largest_surface;
    LIFT_ULPS * f64::from(f32::EPSILON) * reach
}

/// What [`lift_at`] needs of a mesh, small enough to copy into whatever casts rays.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LiftFrame {
    /// See [`Mesh::origin`].
    pub origin: DVec3,
    /// See [`Mesh::largest_surface`].
    pub largest_surface: f64,
}

impl LiftFrame {
    /// The lift at `p`, metres (see [`LIFT_ULPS`]).
    pub fn at(&self, p: DVec3) -> f64 {
        lift_at(self.origin, self.largest_surface, p)
    }
}

/// The origin and length scale of [`Mesh::lift_at`]: the surfaces' area-weighted median
/// centroid (per axis) and the largest surface's extent. A median, not a mean: a speck of
/// 5e-5 m² 1e11 m away moves the area-weighted mean 800 km, and the median not at all.
fn precision_frame(scene: &Scene) -> (DVec3, f64) {
    let mut weighted: Vec<(DVec3, f64)> = Vec::with_capacity(scene.surfaces.len());
    let mut largest: f64 = 0.0;
    for s in &scene.surfaces {
        let poly = &s.polygon;
        let centroid = poly.points.iter().copied().sum::<DVec3>() / poly.points.len().max(1) as f64;
        if poly.area.is_finite() && poly.area > 0.0 && centroid.is_finite() {
            weighted.push((centroid, poly.area));
        }
        largest = largest.max(poly.extent());
    }
    let origin = if weighted.is_empty() {
        let (lo, hi) = scene.bounds();
        let centre = (lo + hi) * 0.5;
        if centre.is_finite() {
            centre
        } else {
            DVec3::ZERO
        }
    } else {
        let total: f64 = weighted.iter().map(|w| w.1).sum();
        let mut axis = [0.0; 3];
        for (a, out) in axis.iter_mut().enumerate() {
            weighted.sort_by(|p, q| p.0[a].total_cmp(&q.0[a]));
            let mut below = 0.0;
            *out = weighted[weighted.len() - 1].0[a];
            for (c, w) in &weighted {
                below += w;
                if below >= 0.5 * total {
                    *out = c[a];
                    break;
                }
            }
        }
        DVec3::from_array(axis)
    };
    (origin, largest.max(f64::MIN_POSITIVE))
}

/// The farthest a vertex may lie from [`Mesh::origin`], in units of the largest surface's
/// extent. The ray casters hold coordinates in f32 with that extent as 1000 units, and their
/// intersection test multiplies three coordinates: at 1e27 extents (1e30 units) that product
/// still stays below f32's 3.4e38 for triangles of the largest surface's size, and beyond it
/// a ray could overflow to infinity and miss. No real scene comes near: a city of 10 km with
/// a 1 cm part is 1e6 of its smallest, and this bound is about its largest.
pub const MAX_REACH: f64 = 1e27;

/// The smallest a surface may be, relative to the largest. The ray casters scale the largest
/// to 1000 units, and their intersection test multiplies two edge vectors: a surface of 1e-12
/// of it (1e-9 units) still gives products of 1e-18, far above f32's smallest normal number
/// (1.2e-38), and a surface far smaller vanishes from visibility. In metres it is 1e-11 m in
/// a 10 m room: only a unit mistake or a node translated past all reason comes near it
/// (a polygon spanning ±1e50 m beside a 1 m box).
pub const MIN_RELATIVE_EXTENT: f64 = 1e-12;

/// Refuses a scene whose farthest vertex lies beyond [`MAX_REACH`] largest-surface extents
/// from the surfaces' median centre, or one with a surface below [`MIN_RELATIVE_EXTENT`] of
/// the largest: single-precision ray casting cannot hold it.
fn check_single_precision_reach(scene: &Scene) -> Result<()> {
    let (origin, largest) = precision_frame(scene);
    // Which of the smallest and the largest surface is the odd one out: the one farther, in
    // orders of magnitude, from the median surface (a mistyped exponent makes one huge, a
    // stray speck one tiny).
    let mut sizes: Vec<(f64, &str)> = scene
        .surfaces
        .iter()
        .map(|s| (s.polygon.extent(), s.name.as_str()))
        .collect();
    sizes.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let (Some(&(small, small_name)), Some(&(large, large_name))) = (sizes.first(), sizes.last())
        && small < MIN_RELATIVE_EXTENT * largest
    {
        // The lower median: with two surfaces, the smaller is the reference.
        let median = sizes[(sizes.len() - 1) / 2].0;
        let large_is_odd = (large / median).ln() > (median / small.max(f64::MIN_POSITIVE)).ln();
        let (blamed, problem) = if large_is_odd {
            (
                large_name,
                format!(
                    "it is {large:.3e} m across, more than {:.0e} times the smallest surface \
                     (\"{small_name}\", {small:.3e} m across): single-precision ray casting \
                     cannot hold both",
                    1.0 / MIN_RELATIVE_EXTENT
                ),
            )
        } else {
            (
                small_name,
                format!(
                    "it is {small:.3e} m across, less than {MIN_RELATIVE_EXTENT:.0e} of the \
                     largest surface (\"{large_name}\", {large:.3e} m across): single-precision \
                     ray casting cannot hold both"
                ),
            )
        };
        return Err(Error::InvalidScene {
            file: scene.source.clone(),
            element: format!("surface \"{blamed}\""),
            problem,
            fix: format!(
                "check the coordinates of \"{blamed}\" (a mistyped exponent?), its mesh's units \
                 and transform, or remove it"
            ),
        });
    }
    for s in &scene.surfaces {
        for p in &s.polygon.points {
            let reach = (*p - origin).abs().max_element();
            if !reach.is_finite() || reach > MAX_REACH * largest {
                return Err(Error::InvalidScene {
                    file: scene.source.clone(),
                    element: format!("surface \"{}\"", s.name),
                    problem: format!(
                        "its vertex at ({:e}, {:e}, {:e}) m lies {reach:.1e} m from the centre \
                         of the other surfaces, more than {MAX_REACH:.0e} times the largest \
                         surface ({largest:.3e} m across): single-precision ray casting cannot \
                         hold both",
                        p.x, p.y, p.z
                    ),
                    fix: "remove the far-away surface, or move it nearer (check the file's \
                          units and its nodes' translations)"
                        .into(),
                });
            }
        }
    }
    Ok(())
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

        check_single_precision_reach(scene)?;
        let mut builder = MeshBuilder::default();
        let contacts = contact::ContactIndex::new(scene);
        for (index, surface) in scene.surfaces.iter().enumerate() {
            let id = SurfaceId(index as u32);
            let front = builder.elements.len();
            let poly = &surface.polygon;
            let cap = options
                .max_element_area
                .is_some_and(|max| max <= element_area * (1.0 + 1e-12));
            if let Some(pieces) = contact::split_at_contacts(scene, index, &contacts) {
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

    /// How far a ray from surface point `p` starts off the surface (along its normal), and
    /// how much of a segment's end at `p` is not tested, in metres (see [`LIFT_ULPS`]).
    pub fn lift_at(&self, p: DVec3) -> f64 {
        lift_at(self.origin, self.largest_surface, p)
    }

    /// What [`Mesh::lift_at`] needs, to copy.
    pub fn lift_frame(&self) -> LiftFrame {
        LiftFrame {
            origin: self.origin,
            largest_surface: self.largest_surface,
        }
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
        let (origin, largest_surface) = precision_frame(scene);
        Mesh {
            vertices: self.vertices,
            elements: self.elements,
            triangles: self.triangles,
            element_triangles: self.element_triangles,
            surface_elements: self.surface_elements,
            adjacency,
            scale: (hi - lo).length().max(f64::MIN_POSITIVE),
            origin,
            largest_surface,
            contact_lines: self.contact_lines,
            footprint: self.footprint,
        }
    }
}
