//! Adaptive subdivision: elements small only where light changes.
//!
//! Two kinds of marks decide which elements [`Mesh::refine`] splits (conformingly, so the
//! shading has no T-vertex cracks):
//!
//! - shadow boundaries, known before any solve: elements across which a shadow's edge runs
//!   (of a few points of the element, one sees all its shadow rays to an emitter arrive and
//!   another none), and elements with an edge on a contact line, where the umbra of a surface
//!   standing on another begins and the irradiance of both falls fastest (contact darkening).
//!   Merely lying in a penumbra is not enough: on the Cornell box, whose light is large,
//!   marking every element that sees the light partly split most of the floor and walls
//!   (4 370 elements from 1 000) for no gain in the image, and marking every element across
//!   which the direct irradiance changes by half made 5 553;
//! - the radiosity gradient, after a solve: both elements of a shared edge whose luminances
//!   differ by more than a threshold relative to the brighter one; the mesh is then refined
//!   and solved again.
//!
//! No element is split below a smallest area, the base element area divided by 4 per level of
//! depth allowed.

use crate::accel::Visibility;
use crate::error::{Error, Result};
use crate::formfactor::clear_between;
use crate::mesh::sample::uniform_point;
use crate::mesh::{ElementId, Mesh};
use crate::sampling::rng::{Pcg32, stratified_2d};
use crate::sampling::triangle_point;
use crate::scene::{Scene, SurfaceId};
use glam::DVec3;
use rayon::prelude::*;
use std::collections::HashMap;

/// Settings of adaptive subdivision. The default does none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefineOptions {
    /// Rounds of splitting at shadow boundaries and contact lines, before the solve.
    pub shadow_rounds: u32,
    /// Rounds of splitting where the solved radiosity changes fast, each followed by a new
    /// solve (dense solvers only: the hierarchical solver refines its own links).
    pub gradient_rounds: u32,
    /// Relative luminance difference between two elements sharing an edge above which both
    /// are split (gradient rounds).
    pub gradient_threshold: f64,
    /// Elements are not split below the base element area divided by 4^max_depth.
    pub max_depth: u32,
    /// A round that would take the mesh past this many elements is not made: refinement
    /// multiplies the elements where it splits, and a dense solve's cost grows as their
    /// square, so a scene whose base mesh is already large stops early instead of asking
    /// for a matrix it cannot hold. Default: the dense limit of `--solver auto`.
    pub max_elements: usize,
}

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            shadow_rounds: 0,
            gradient_rounds: 0,
            gradient_threshold: 0.2,
            max_depth: 2,
            max_elements: crate::solve::AUTO_DENSE_ELEMENTS,
        }
    }
}

/// The most rounds or depth levels allowed: each level can quadruple the elements it touches.
pub const MAX_REFINE_LEVELS: u32 = 8;

/// Shadow rays per element and emitter when looking for shadow edges: 4 points of the element
/// × 4 points of the emitter, enough to tell a lit point from one in the umbra.
const SHADOW_POINTS: usize = 4;

impl RefineOptions {
    /// Refuses more than [`MAX_REFINE_LEVELS`] rounds or levels, and a gradient threshold that is
    /// not a positive number.
    pub fn validate(&self) -> Result<()> {
        let levels_ok = self.shadow_rounds <= MAX_REFINE_LEVELS
            && self.gradient_rounds <= MAX_REFINE_LEVELS
            && self.max_depth <= MAX_REFINE_LEVELS;
        if !(levels_ok && self.gradient_threshold > 0.0 && self.gradient_threshold.is_finite()) {
            return Err(Error::InvalidOption {
                problem: format!(
                    "adaptive subdivision with {} shadow rounds, {} gradient rounds, depth {} and \
                     gradient threshold {}",
                    self.shadow_rounds,
                    self.gradient_rounds,
                    self.max_depth,
                    self.gradient_threshold
                ),
                fix: format!(
                    "give at most {MAX_REFINE_LEVELS} rounds and levels and a positive threshold"
                ),
            });
        }
        Ok(())
    }

    /// Whether the options split anything at all.
    pub fn is_active(&self) -> bool {
        self.max_depth > 0 && (self.shadow_rounds > 0 || self.gradient_rounds > 0)
    }

    /// The smallest element area refinement may make, for base elements of `element_area` m².
    pub fn smallest_area(&self, element_area: f64) -> f64 {
        element_area / 4f64.powi(self.max_depth as i32)
    }
}

/// An element is split by its own mark only while it is more than twice the smallest area, so
/// that its quarters stay above half of it (the closure of [`Mesh::refine`] may still split
/// or fan a smaller neighbour, to keep the mesh conforming).
pub(crate) fn splittable(mesh: &Mesh, i: usize, smallest: f64) -> bool {
    !mesh.footprint[i] && mesh.elements[i].area > 2.0 * smallest
}

/// Runs the shadow-boundary rounds on `mesh`.
pub fn refine_at_shadows(
    scene: &Scene,
    mut mesh: Mesh,
    occluders: &dyn Visibility,
    options: &RefineOptions,
    smallest: f64,
    seed: u64,
) -> Mesh {
    for round in 0..options.shadow_rounds {
        let marks = shadow_marks(scene, &mesh, occluders, smallest, seed ^ u64::from(round));
        if !marks.contains(&true) {
            break;
        }
        let refined = mesh.refine(scene, &marks);
        if refined.len() > options.max_elements {
            break;
        }
        mesh = refined;
    }
    mesh
}

/// Elements on a shadow boundary or a contact line (see the module documentation).
pub fn shadow_marks(
    scene: &Scene,
    mesh: &Mesh,
    occluders: &dyn Visibility,
    smallest: f64,
    seed: u64,
) -> Vec<bool> {
    let emitters: Vec<usize> = (0..scene.surfaces.len())
        .filter(|&s| scene.material_of(SurfaceId(s as u32)).is_emitter())
        .collect();
    (0..mesh.len())
        .into_par_iter()
        .map(|i| {
            if !splittable(mesh, i, smallest)
                || emitters.contains(&(mesh.elements[i].surface.0 as usize))
            {
                return false;
            }
            on_contact_line(mesh, i, 1e-6 * mesh.elements[i].diameter)
                || emitters
                    .iter()
                    .any(|&s| crosses_shadow_edge(scene, mesh, occluders, i, s, seed))
        })
        .collect()
}

/// True when two corners of element i lie on contact lines.
fn on_contact_line(mesh: &Mesh, i: usize, eps: f64) -> bool {
    let on_line = |p: DVec3| {
        mesh.contact_lines.iter().any(|&[a, b]| {
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared().max(1e-300)).clamp(0.0, 1.0);
            p.distance(a + ab * t) <= eps
        })
    };
    let corners = mesh.elements[i].corners();
    corners
        .iter()
        .filter(|v| on_line(mesh.vertices[v.0 as usize]))
        .count()
        >= 2
}

/// True when a shadow's edge runs across element i: of a few points of it, one sees every
/// shadow ray to emitting surface s arrive and another sees none arrive.
fn crosses_shadow_edge(
    scene: &Scene,
    mesh: &Mesh,
    occluders: &dyn Visibility,
    i: usize,
    s: usize,
    seed: u64,
) -> bool {
    let surface = &scene.surfaces[s];
    let poly = &surface.polygon;
    let areas: Vec<f64> = poly
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|k| poly.points[k as usize]);
            0.5 * (b - a).cross(c - a).length()
        })
        .collect();
    let total: f64 = areas.iter().sum();
    if total <= 0.0 {
        return false;
    }
    // Its own stream per element and emitter: the marks do not depend on the thread count.
    let mut rng = Pcg32::new(seed ^ 0x7368_6164_6f77, ((i as u64) << 20) ^ s as u64);
    let (mut here, mut there) = (Vec::new(), Vec::new());
    stratified_2d(&mut rng, SHADOW_POINTS, &mut here);
    // Whether some point of the element sees the emitter wholly, and some point not at all.
    let (mut lit, mut dark) = (false, false);
    for &(u1, u2) in &here {
        let (x, nx) = uniform_point(mesh, ElementId(i as u32), u1, u2);
        stratified_2d(&mut rng, SHADOW_POINTS, &mut there);
        let (mut seen, mut blocked) = (false, false);
        for &(v1, v2) in &there {
            let y = emitter_point(poly, &areas, total, v1, v2);
            let d = y - x;
            if !(surface.two_sided || poly.normal.dot(d) < 0.0) || nx.dot(d) <= 0.0 {
                continue;
            }
            // Lifted towards x: off the emitter on the side that faces x.
            let towards_x = -d.normalize_or_zero();
            if clear_between(mesh, occluders, x, nx, y, towards_x) {
                seen = true;
            } else {
                blocked = true;
            }
        }
        lit |= seen && !blocked;
        dark |= blocked && !seen;
    }
    lit && dark
}

/// An area-uniform point of a polygon from (v1, v2) ∈ [0, 1)²: v1 picks the triangle by area
/// (the last one when rounding leaves the target past the end).
fn emitter_point(
    poly: &crate::scene::polygon::PlanarPolygon,
    areas: &[f64],
    total: f64,
    v1: f64,
    v2: f64,
) -> DVec3 {
    let mut target = v1 * total;
    let last = poly.triangles.len().saturating_sub(1);
    for (k, (t, &area)) in poly.triangles.iter().zip(areas).enumerate() {
        if target <= area || k == last {
            let [a, b, c] = t.map(|q| poly.points[q as usize]);
            return triangle_point(a, b, c, (target / area.max(1e-300)).clamp(0.0, 1.0), v2);
        }
        target -= area;
    }
    poly.points[0]
}

/// Luminance of an RGB radiosity (Rec. 709 weights).
fn luminance(b: &[f64; 3]) -> f64 {
    0.2126 * b[0] + 0.7152 * b[1] + 0.0722 * b[2]
}

/// Calls `pair(i, j)` once for every edge that elements i and j share (i listed before j).
fn for_each_shared_edge(mesh: &Mesh, mut pair: impl FnMut(usize, usize)) {
    // Vertex ids are per sheet, so an edge key never joins two surfaces or two sides.
    let mut first_user: HashMap<(u32, u32), usize> = HashMap::new();
    for (i, e) in mesh.elements.iter().enumerate() {
        let corners = e.corners();
        for k in 0..corners.len() {
            let (a, b) = (corners[k].0, corners[(k + 1) % corners.len()].0);
            let key = (a.min(b), a.max(b));
            match first_user.get(&key) {
                Some(&j) => pair(j, i),
                None => {
                    first_user.insert(key, i);
                }
            }
        }
    }
}

/// Both elements of every shared edge whose radiosities differ by more than `threshold`
/// relative to the brighter one, when they can be split.
pub fn gradient_marks(
    mesh: &Mesh,
    radiosity: &[[f64; 3]],
    threshold: f64,
    smallest: f64,
) -> Vec<bool> {
    let mut marks = vec![false; mesh.len()];
    for_each_shared_edge(mesh, |j, i| {
        let (yi, yj) = (luminance(&radiosity[i]), luminance(&radiosity[j]));
        if (yi - yj).abs() > threshold * yi.max(yj) {
            for m in [i, j] {
                if splittable(mesh, m, smallest) {
                    marks[m] = true;
                }
            }
        }
    });
    marks
}

/// Per element, the largest difference of radiosity (largest channel) to an element that
/// shares an edge with it: how much B changes across it, as far as the mesh can tell.
pub fn neighbour_spread(mesh: &Mesh, radiosity: &[[f64; 3]]) -> Vec<f64> {
    let mut spread = vec![0.0f64; mesh.len()];
    for_each_shared_edge(mesh, |i, j| {
        let d = (0..3)
            .map(|c| (radiosity[i][c] - radiosity[j][c]).abs())
            .fold(0.0, f64::max);
        spread[i] = spread[i].max(d);
        spread[j] = spread[j].max(d);
    });
    spread
}
