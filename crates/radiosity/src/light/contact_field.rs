//! Indirect irradiance near contact lines, resolved finer than the elements and over every
//! bounce.
//!
//! Where a block stands on the floor in its own shadow, all the light of the corner is
//! indirect, and much of it comes from the other side of the corner, itself darkened by the
//! first: contact darkening is a many-bounce effect between the two surfaces. The image
//! sample's contact gather takes one bounce; its rays that land near the contact need the
//! indirect light there, and the coarse solution's interpolated value is too bright by as
//! much as the darkening (on the Cornell box at 1 000 elements, along the short block's
//! front base, 4 × 4-pixel tiles 29 % too bright with one bounce gathered, 11 % with two,
//! 7 % with three).
//!
//! So each element within the contact band gets a small lattice of nodes (`k` per edge), and
//! the indirect irradiance H at the nodes is the solution of the band's own equation
//!
//!   H(x) = (1/R) Σ_rays ρ(q) · (H_direct(q) + H(q)),
//!
//! with R fixed cosine-weighted rays per node, H(q) read from the lattice where q lies in
//! the band (blended by the band's weight) and from the solution elsewhere. The rays are cast
//! once; the equation is linear in the node values, and Jacobi iterations converge as fast as
//! the light's reflectance lets them, a fraction of the cost of another bounce each.

use crate::accel::Visibility;
use crate::error::Result;
use crate::mesh::{ElementId, Mesh};
use crate::progress::Monitor;
use crate::sampling::rng::{Pcg32, stratified_2d};
use crate::shade::Shaded;
use crate::shade::interpolate::{barycentric, bilinear_weights, inverse_bilinear};
use glam::DVec3;
use rayon::prelude::*;

/// A reflecting surface point seen along a gather ray, with what it reflects of the light.
pub(super) struct ReflectingHit {
    pub element: ElementId,
    pub position: DVec3,
    pub reflectance: [f64; 3],
    /// Direct irradiance (W/m²) there, one shadow ray per emitter.
    pub direct: [f64; 3],
}

/// What the field reads of the final gather (which stores the field): the weight of the
/// contact band at a point, the solution's interpolated indirect irradiance, and the
/// reflecting surface a gather ray reaches.
pub(super) trait BandLight: Sync {
    /// 1 well inside the contact band, falling to 0 at its outer edge.
    fn contact_weight(&self, p: DVec3) -> f64;
    /// The solution's indirect irradiance at `p` on element `id`, interpolated.
    fn interpolated_indirect(&self, mesh: &Mesh, id: ElementId, p: DVec3) -> [f64; 3];
    /// The reflecting point seen from `p` (normal `n`) along the cosine direction (u1, u2),
    /// with its direct irradiance from one shadow ray per emitter in `stratum`.
    #[allow(clippy::too_many_arguments)]
    fn reflecting_hit(
        &self,
        shaded: &Shaded<'_>,
        occluders: &dyn Visibility,
        p: DVec3,
        n: DVec3,
        u1: f64,
        u2: f64,
        stratum: (f64, f64),
    ) -> Option<ReflectingHit>;
    /// Radiance (W/(m²·sr)) a ray that leaves the scene along unit `d` brings: the sky's,
    /// 0 without one.
    fn sky_radiance(&self, d: DVec3) -> [f64; 3];
}

/// Rays per node (a 6 × 6 stratification): its value is read by many hits of the image's
/// gather, so its own noise averages out (144 rays measured no better on the Cornell box).
/// The field cost 4 % of the Cornell box's render at the default preset.
const RAYS_PER_NODE: usize = 36;

/// Node lattice sizes tried, finest first, until the nodes fit the budget.
const LATTICE_SIZES: [usize; 3] = [4, 3, 2];

/// Jacobi iterations at most, and the relative change at which they stop: each iteration is
/// one more bounce within the band, and a bounce there loses at least 1 − ρ of the light.
const MAX_ITERATIONS: usize = 24;
const CONVERGED: f64 = 1e-4;

/// Nodes are set this fraction of the way in from the element's boundary, so that none lies
/// exactly on a contact line, where half its rays would graze the other surface.
const INSET: f64 = 1e-3;

/// The lattice of nodes over the elements near contact lines, with their solved indirect
/// irradiance (W/m²).
pub(super) struct ContactField {
    /// Nodes per lattice edge.
    k: usize,
    /// Index of each element's first node, or `NONE` for elements outside the band.
    first_node: Vec<u32>,
    values: Vec<[f64; 3]>,
}

const NONE: u32 = u32::MAX;

/// Nodes per unit of progress (and per cancellation check).
const PROGRESS_CHUNK: usize = 256;

/// What one node's rays found, as a linear function of the node values:
/// `constant + Σ coefficient · values[node]`.
#[derive(Default)]
struct NodeEquation {
    constant: [f64; 3],
    terms: Vec<(u32, [f32; 3])>,
}

impl ContactField {
    /// A field without nodes: every lookup falls back to the solution.
    pub(super) fn empty() -> ContactField {
        ContactField {
            k: 0,
            first_node: Vec::new(),
            values: Vec::new(),
        }
    }

    /// Number of nodes.
    pub(super) fn len(&self) -> usize {
        self.values.len()
    }

    /// Builds and solves the field over the elements of `shaded.mesh` within the contact
    /// band of `gather`, with at most `max_nodes` nodes (a coarser lattice, or none, when the
    /// band needs more). Reports the nodes' rays as the stage "contact field".
    pub(super) fn solve(
        gather: &impl BandLight,
        shaded: &Shaded<'_>,
        occluders: &dyn Visibility,
        max_nodes: usize,
        seed: u64,
        monitor: Monitor<'_>,
    ) -> Result<ContactField> {
        let mesh = shaded.mesh;
        let finest = LATTICE_SIZES[0];
        let in_band: Vec<bool> = (0..mesh.len())
            .into_par_iter()
            .map(|i| {
                let id = ElementId(i as u32);
                (0..nodes_per_element(mesh, id, finest))
                    .any(|n| gather.contact_weight(node_position(mesh, id, finest, n)) > 0.0)
            })
            .collect();
        let Some(k) = LATTICE_SIZES.into_iter().find(|&k| {
            let nodes: usize = (0..mesh.len())
                .filter(|&i| in_band[i])
                .map(|i| nodes_per_element(mesh, ElementId(i as u32), k))
                .sum();
            nodes <= max_nodes
        }) else {
            return Ok(ContactField::empty());
        };
        let mut first_node = vec![NONE; mesh.len()];
        let mut owners: Vec<(ElementId, usize)> = Vec::new();
        for i in 0..mesh.len() {
            if in_band[i] {
                let id = ElementId(i as u32);
                first_node[i] = owners.len() as u32;
                owners.extend((0..nodes_per_element(mesh, id, k)).map(|n| (id, n)));
            }
        }
        let mut field = ContactField {
            k,
            first_node,
            values: owners
                .par_iter()
                .map(|&(id, n)| {
                    gather.interpolated_indirect(mesh, id, node_position(mesh, id, k, n))
                })
                .collect(),
        };
        monitor.progress.start("contact field", owners.len() as u64);
        let chunks: Vec<Vec<NodeEquation>> = owners
            .par_chunks(PROGRESS_CHUNK)
            .enumerate()
            .map(|(chunk, nodes)| -> Result<Vec<NodeEquation>> {
                monitor.check("contact field")?;
                let first = chunk * PROGRESS_CHUNK;
                let equations = nodes
                    .iter()
                    .enumerate()
                    .map(|(k, &(id, n))| {
                        field.node_equation(gather, shaded, occluders, id, n, first + k, seed)
                    })
                    .collect();
                monitor.progress.advance(nodes.len() as u64);
                Ok(equations)
            })
            .collect::<Result<_>>()?;
        monitor.progress.finish();
        let equations: Vec<NodeEquation> = chunks.into_iter().flatten().collect();
        field.iterate(&equations);
        // The one-ray direct estimates at the hits can leave a node below 0; light cannot be.
        for v in &mut field.values {
            *v = v.map(|h| h.max(0.0));
        }
        Ok(field)
    }

    /// Casts a node's rays and writes down what they see.
    #[allow(clippy::too_many_arguments)]
    fn node_equation(
        &self,
        gather: &impl BandLight,
        shaded: &Shaded<'_>,
        occluders: &dyn Visibility,
        id: ElementId,
        n: usize,
        node: usize,
        seed: u64,
    ) -> NodeEquation {
        let mesh = shaded.mesh;
        let p = node_position(mesh, id, self.k, n);
        let normal = mesh.element(id).normal;
        // Its own stream, so that the field does not depend on the thread count.
        let mut rng = Pcg32::new(seed ^ 0x0063_6f6e_7461_6374, node as u64);
        let mut directions = Vec::with_capacity(RAYS_PER_NODE);
        stratified_2d(&mut rng, RAYS_PER_NODE, &mut directions);
        let mut light = Vec::with_capacity(RAYS_PER_NODE);
        stratified_2d(&mut rng, RAYS_PER_NODE, &mut light);
        // Both sets come in grid order: shuffled, so that a ray's light sample does not
        // depend on its direction (the one-ray direct estimate at its hit needs that).
        for k in (1..light.len()).rev() {
            let j = rng.below(k as u32 + 1) as usize;
            light.swap(k, j);
        }
        let mut equation = NodeEquation::default();
        let scale = 1.0 / directions.len() as f64;
        for (&(u1, u2), stratum) in directions.iter().zip(&light) {
            let Some(hit) = gather.reflecting_hit(shaded, occluders, p, normal, u1, u2, *stratum)
            else {
                // Out of the scene: the sky's light, which the solution's interpolated
                // indirect light holds elsewhere, arrives here directly (π·L per ray).
                let d = crate::sampling::cosine_direction(normal, u1, u2);
                let start = p + normal * mesh.lift_at(p);
                if shaded.rays.closest_hit(start, d).is_none() {
                    let l = gather.sky_radiance(d);
                    for (k, l) in equation.constant.iter_mut().zip(l) {
                        *k += scale * std::f64::consts::PI * l;
                    }
                }
                continue;
            };
            let weight = gather.contact_weight(hit.position);
            let lattice = if weight > 0.0 {
                self.lookup(mesh, hit.element, hit.position)
            } else {
                None
            };
            let rho = hit.reflectance;
            let outside = if lattice.is_some() { 1.0 - weight } else { 1.0 };
            let interpolated = if outside > 0.0 {
                gather.interpolated_indirect(mesh, hit.element, hit.position)
            } else {
                [0.0; 3]
            };
            for c in 0..3 {
                equation.constant[c] +=
                    scale * rho[c] * (hit.direct[c] + outside * interpolated[c]);
            }
            if let Some((nodes, weights)) = lattice {
                for (m, w) in nodes.into_iter().zip(weights) {
                    if w != 0.0 {
                        let coefficient = rho.map(|r| (scale * weight * w * r) as f32);
                        equation.terms.push((m, coefficient));
                    }
                }
            }
        }
        equation.merge_terms();
        equation.terms.shrink_to_fit();
        equation
    }

    /// Jacobi iterations of the node equations from the solution's values.
    fn iterate(&mut self, equations: &[NodeEquation]) {
        for _ in 0..MAX_ITERATIONS {
            let values = &self.values;
            let next: Vec<[f64; 3]> = equations.par_iter().map(|e| e.evaluate(values)).collect();
            let (change, size) = next
                .iter()
                .zip(values)
                .fold((0.0_f64, 0.0_f64), |acc, (a, b)| {
                    let d: f64 = (0..3).map(|c| (a[c] - b[c]).abs()).sum();
                    let s: f64 = a.iter().sum();
                    (acc.0 + d, acc.1 + s)
                });
            self.values = next;
            if change <= CONVERGED * size {
                break;
            }
        }
    }

    /// The field's indirect irradiance at `p` on element `id`, if that element has nodes.
    pub(super) fn value_at(&self, mesh: &Mesh, id: ElementId, p: DVec3) -> Option<[f64; 3]> {
        let (nodes, weights) = self.lookup(mesh, id, p)?;
        let mut out = [0.0; 3];
        for (m, w) in nodes.into_iter().zip(weights) {
            let v = self.values[m as usize];
            for c in 0..3 {
                out[c] += w * v[c];
            }
        }
        Some(out)
    }

    /// The nodes around `p` on element `id` and their interpolation weights (unused slots
    /// have weight 0), if the element has nodes.
    fn lookup(&self, mesh: &Mesh, id: ElementId, p: DVec3) -> Option<([u32; 4], [f64; 4])> {
        let first = *self.first_node.get(id.0 as usize)?;
        if first == NONE {
            return None;
        }
        let e = mesh.element(id);
        let corners = e.corners();
        let position = |c: usize| mesh.vertices[corners[c].0 as usize];
        let k = self.k;
        let cells = (k - 1) as f64;
        let cell = |x: f64, limit: usize| ((x * cells).floor().max(0.0) as usize).min(limit);
        if e.is_quad() {
            let q = [position(0), position(1), position(2), position(3)];
            let (s, t) = inverse_bilinear(p, &q, e.normal);
            let (i, j) = (cell(s, k - 2), cell(t, k - 2));
            let (fs, ft) = (s * cells - i as f64, t * cells - j as f64);
            let w = bilinear_weights(fs.clamp(0.0, 1.0), ft.clamp(0.0, 1.0));
            let at = |i: usize, j: usize| first + (j * k + i) as u32;
            Some(([at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)], w))
        } else {
            let w = barycentric(p, position(0), position(1), position(2));
            let (u, v) = (w[1] * cells, w[2] * cells);
            let i = cell(w[1], k - 2);
            let j = cell(w[2], k - 2 - i);
            let (fu, fv) = ((u - i as f64).max(0.0), (v - j as f64).max(0.0));
            let at = |i: usize, j: usize| first + triangle_node(k, i, j) as u32;
            if fu + fv > 1.0 && i + j + 2 < k {
                // The cell's upper triangle.
                Some((
                    [at(i + 1, j + 1), at(i, j + 1), at(i + 1, j), 0],
                    [fu + fv - 1.0, 1.0 - fu, 1.0 - fv, 0.0],
                ))
            } else {
                let total = (fu + fv).max(1.0);
                let (fu, fv) = (fu / total, fv / total);
                Some((
                    [at(i, j), at(i + 1, j), at(i, j + 1), 0],
                    [1.0 - fu - fv, fu, fv, 0.0],
                ))
            }
        }
    }
}

/// Nodes of a lattice with `k` per edge over element `id`.
fn nodes_per_element(mesh: &Mesh, id: ElementId, k: usize) -> usize {
    if mesh.element(id).is_quad() {
        k * k
    } else {
        k * (k + 1) / 2
    }
}

/// Index of node (i, j), i + j < k, of a triangle's lattice: row j holds k − j nodes.
fn triangle_node(k: usize, i: usize, j: usize) -> usize {
    j * k - j * j.saturating_sub(1) / 2 + i
}

/// Position of node `n` of the lattice with `k` per edge over element `id`.
fn node_position(mesh: &Mesh, id: ElementId, k: usize, n: usize) -> DVec3 {
    let e = mesh.element(id);
    let corners = e.corners();
    let position = |c: usize| mesh.vertices[corners[c].0 as usize];
    let cells = (k - 1) as f64;
    let p = if e.is_quad() {
        let (i, j) = (n % k, n / k);
        let w = bilinear_weights(i as f64 / cells, j as f64 / cells);
        (0..4).map(|c| position(c) * w[c]).sum()
    } else {
        let mut j = 0;
        while triangle_node(k, 0, j + 1) <= n && j + 1 < k {
            j += 1;
        }
        let i = n - triangle_node(k, 0, j);
        let (a, b, c) = (position(0), position(1), position(2));
        a + (b - a) * (i as f64 / cells) + (c - a) * (j as f64 / cells)
    };
    e.centroid + (p - e.centroid) * (1.0 - INSET)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_nodes_are_numbered_row_by_row() {
        let k = 4;
        let mut expected = 0;
        for j in 0..k {
            for i in 0..k - j {
                assert_eq!(triangle_node(k, i, j), expected);
                expected += 1;
            }
        }
        assert_eq!(expected, k * (k + 1) / 2);
    }
}

impl NodeEquation {
    /// Many rays land near the same nodes: one term per node keeps the iterations short.
    fn merge_terms(&mut self) {
        self.terms.sort_unstable_by_key(|&(m, _)| m);
        self.terms.dedup_by(|later, kept| {
            if later.0 == kept.0 {
                for c in 0..3 {
                    kept.1[c] += later.1[c];
                }
                true
            } else {
                false
            }
        });
    }

    fn evaluate(&self, values: &[[f64; 3]]) -> [f64; 3] {
        let mut v = self.constant;
        for &(m, coefficient) in &self.terms {
            let h = values[m as usize];
            for c in 0..3 {
                v[c] += f64::from(coefficient[c]) * h[c];
            }
        }
        v
    }
}

#[cfg(test)]
mod furnace {
    use super::*;
    use crate::light::GatherScene;
    use crate::prelude::*;

    /// A closed 1 m furnace with a 0.3 m block on its floor (`tests/data/furnace_with_block.json`),
    /// every surface emitting 1 W/m² and reflecting half, solved at 600 elements.
    fn furnace_with_a_block() -> (Scene, Solved) {
        let json = include_str!("../../tests/data/furnace_with_block.json");
        let scene =
            crate::io::scene_file::parse_scene(json, "furnace", "furnace_with_block.json").unwrap();
        let options = PipelineOptions {
            mesh: MeshOptions {
                target_elements: 600,
                ..Default::default()
            },
            ..Default::default()
        };
        let solved = solve_scene(&scene, &options, Monitor::none()).unwrap();
        (scene, solved)
    }

    /// Whatever the geometry, B = E/(1 − ρ) = 2 W/m² everywhere in the furnace's view, so the
    /// indirect irradiance is ρ·B = 1 W/m² at every node that sees the room, right into the
    /// contact.
    #[test]
    fn the_field_of_a_furnace_is_its_closed_form_right_into_the_contact() {
        let (scene, solved) = furnace_with_a_block();
        let shaded = solved.shaded();
        let occluders = solved.prepared().occluders();
        let mut gather =
            GatherScene::new(&scene, shaded.mesh, shaded.element_radiosity, occluders, 0);
        gather
            .resolve_contacts(&shaded, occluders, 1_000_000, Monitor::none())
            .unwrap();
        let field = &gather.contact_field;
        let mesh = shaded.mesh;
        let floor = scene
            .surfaces
            .iter()
            .position(|s| s.name == "floor")
            .unwrap() as u32;
        let (mut sum, mut count, mut worst) = (0.0, 0, 0.0_f64);
        for i in 0..mesh.len() {
            let first = field.first_node[i];
            let e = mesh.element(ElementId(i as u32));
            let c = e.centroid;
            let beneath =
                e.surface.0 == floor && (0.35..0.65).contains(&c.x) && (0.35..0.65).contains(&c.z);
            if first == NONE || beneath {
                continue;
            }
            for n in 0..nodes_per_element(mesh, ElementId(i as u32), field.k) {
                let h = field.values[first as usize + n];
                assert!(h[0] == h[1] && h[1] == h[2]);
                sum += h[0];
                count += 1;
                worst = worst.max((h[0] - 1.0).abs());
            }
        }
        assert!(count > 500, "only {count} nodes in the band");
        let mean = sum / count as f64;
        // No bias: the mean of ~1 000 nodes, each within a few percent (below), is known to
        // about 0.1 %. Measured 1.003; with the ratio estimate of one shadow ray per hit,
        // 0.963, and with shadow rays that grazed the floor's plane from the block's base,
        // nodes along the contact 15 % low.
        assert!((mean - 1.0).abs() <= 0.01, "mean node value {mean}");
        // Each node's own noise: 36 rays in a uniform furnace vary only through the
        // one-ray estimate of the direct light's occlusion by the block. Measured 5.8 %.
        assert!(worst <= 0.10, "a node is {:.1} % off", 100.0 * worst);
    }

    #[test]
    fn the_field_reports_its_nodes_and_stops_when_cancelled() {
        struct Recorder(std::sync::Mutex<Vec<(&'static str, u64)>>);
        impl crate::progress::Progress for Recorder {
            fn start(&self, stage: &'static str, total: u64) {
                self.0.lock().unwrap().push((stage, total));
            }
            fn advance(&self, _units: u64) {}
            fn finish(&self) {}
        }
        let (scene, solved) = furnace_with_a_block();
        let shaded = solved.shaded();
        let occluders = solved.prepared().occluders();
        let mut gather =
            GatherScene::new(&scene, shaded.mesh, shaded.element_radiosity, occluders, 0);
        let recorder = Recorder(std::sync::Mutex::new(Vec::new()));
        let monitor = Monitor {
            progress: &recorder,
            cancel: None,
        };
        gather
            .resolve_contacts(&shaded, occluders, 1_000_000, monitor)
            .unwrap();
        let nodes = gather.contact_nodes() as u64;
        assert!(nodes > 0);
        assert_eq!(*recorder.0.lock().unwrap(), vec![("contact field", nodes)]);

        let token = crate::progress::CancelToken::new();
        token.cancel();
        let monitor = Monitor {
            progress: &crate::progress::NoProgress,
            cancel: Some(&token),
        };
        let err = gather
            .resolve_contacts(&shaded, occluders, 1_000_000, monitor)
            .unwrap_err();
        assert!(
            matches!(
                err,
                crate::Error::Cancelled {
                    stage: "contact field"
                }
            ),
            "{err}"
        );
    }
}
