//! Links and the refinement oracle (Hanrahan, Salzman & Aupperle 1991, with the B·F·A
//! criterion and the visibility classes of their §4; clusters after Smits, Arvo & Greenberg
//! 1994 and Sillion 1995).
//!
//! A link from receiver p to sender q says "p gathers factor × B_q": for a leaf or planar
//! receiver the factor is the form factor F_pq with visibility; for a cluster receiver it is
//! the irradiance per unit radiosity arriving from q's direction, which each element of the
//! cluster later weighs by its own cosine (see `sh`).
//!
//! Refinement of a pair (p, q):
//! - pieces that cannot see each other (one wholly behind the other's plane) get no link;
//! - two leaves always link, with the contour formula of the dense estimator;
//! - pieces closer than their sizes are split, because a point estimate means nothing there,
//!   unless neither can be split (a leaf, or a cluster no larger than an element: see
//!   `Tree::splittable`), when they link with the bounded estimate whatever its error;
//! - otherwise the estimate F and visibility V (rays between area-uniform points, each
//!   weighted by the kernel cos θ_p cos θ_q / r², so that V is the visible fraction of the
//!   transport and not of the point pairs) give what the link carries, and its uncertain
//!   part (see [`Budget`] and `Linker::uncertainty`), taken on the unoccluded F so that the
//!   decision does not depend on how many rays happened to arrive, is weighed against the
//!   receiver's own irradiance; above the threshold the larger piece is split. Links whose
//!   rays all agreed (all arrived, or none) count as less uncertain.
//!
//! Children do not inherit a parent's "fully visible" from its rays (Hanrahan et al. do):
//! with 6 rays per coarse link that missed the blocks of the Cornell box often enough that
//! the floor under them came out lit, +10 % on the floor's mean (measured). Instead, where
//! the scene has few blockers besides its walls, every pair first asks the conservative shaft
//! test (`shaft`): where no blocker can cross the shaft between the two pieces, the pair is
//! fully visible for certain and casts no rays. The rays would all have arrived there, so the
//! links are the same as with rays (tests/hierarchical.rs checks that).

use super::shaft::Shafts;
use super::tree::{Node, NodeKind, Tree};
use crate::accel::Visibility;
use crate::accel::brute_force::intersect_triangle;
use crate::formfactor::{ContourScratch, clear_between, contour_pair};
use crate::mesh::points::PointTable;
use crate::mesh::sample::uniform_point;
use crate::mesh::{ElementId, Mesh};
use crate::sampling::rng::{Pcg32, splitmix64};
use glam::DVec3;

/// How much of a link's sender is seen, as far as its rays tell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Visible {
    /// Every ray arrived.
    Full,
    /// Some rays were blocked, or the link is between leaves.
    Partial,
    /// No ray arrived: the link carries nothing, and its factor is the unoccluded estimate,
    /// kept so that later passes can judge whether a gap the rays missed would matter.
    Hidden,
    /// A terminal cluster's light onto itself: the factor is the mean irradiance over its
    /// elements per unit of its mean radiosity, measured by rays, and every element gathers
    /// it whatever its normal (see `Linker::self_factor`).
    Around,
}

/// One light transport from a sender node into the receiver that holds the link.
#[derive(Clone, Copy, Debug)]
pub struct Link {
    pub sender: u32,
    pub factor: f32,
    pub visible: Visible,
}

/// Weight of a sender's radiosity spread (brightest − darkest element) in a link's error.
/// The spread bounds what using the sender's mean can cost, but the cost is systematic (the
/// parts of a sender next to a receiver are the ones it sees best), so it counts heavily:
/// measured on the Cornell box at 2 000 leaves and link error 0.01, the ceiling pieces (the
/// worst surfaces) came out −1.7 % below the dense solve with weight 1, −1.4 % with 4 and
/// −0.8 % with 16, for 155 k, 171 k and 235 k links.
const SENDER_SPREAD: f64 = 16.0;

/// Pairs of pieces with more leaves than this between them are refined in parallel.
const PARALLEL_LEAVES: usize = 4096;

/// Pieces whose centroids are closer than this many times the sum of their radii are split.
const NEAR: f64 = 2.0;

/// Relative error of a visibility estimate whose rays all agreed (all arrived, or none).
const AGREED_VISIBILITY_ERROR: f64 = 0.1;

/// Relative variation of a sender's factor across a receiver whose radius equals the
/// distance (the factor's gradient is about 2/r for a point sender).
const RECEIVER_SPREAD: f64 = 2.0;

/// Relative error of the pieces' midpoint rule at (sum of radii / distance) = 1.
const GEOMETRIC_ERROR: f64 = 0.5;

/// Rays that measure the light a terminal cluster sends to itself: see
/// `Linker::self_factor`. The fraction's standard error is at most 0.5/√256 = 3 %.
const AROUND_RAYS: usize = 256;

/// The most ray–triangle tests that measurement may make; it happens once per terminal
/// cluster (a fraction of a second at most). The same measurement between touching
/// terminal clusters was tried and dropped: the conference room has 1.65 M such pairs with
/// 209 elements each on average, 88 G tests at 256 rays.
const SELF_AROUND_TESTS: usize = 64_000_000;

thread_local! {
    /// Contour scratch for the two directions of a leaf pair, reused across the pairs a
    /// thread links (each pair resets them, so the result does not depend on the thread).
    static SCRATCH: std::cell::RefCell<[ContourScratch; 2]> = std::cell::RefCell::new([
        ContourScratch::empty(),
        ContourScratch::empty(),
    ]);
}

/// What refinement reads.
pub struct Linker<'a> {
    pub mesh: &'a Mesh,
    pub tree: &'a Tree,
    pub rays: &'a dyn Visibility,
    pub polygons: Vec<([DVec3; 4], usize)>,
    /// Whether each element emits (leaf links with an emitter get more rays).
    pub emits: Vec<bool>,
    pub link_rays: usize,
    pub leaf_rays: usize,
    pub emitter_rays: usize,
    pub seed: u64,
    /// The shaft test, when the visibility can list its blockers.
    pub shafts: Option<Shafts>,
    /// Ray end points.
    pub points: PointTable,
}

/// What the oracle weighs links against.
pub struct Budget {
    /// The largest and smallest radiosity (largest channel) of the elements under each node.
    pub b_max: Vec<f64>,
    pub b_min: Vec<f64>,
    /// Each node's allowed error of one link, as irradiance: the link error times the larger
    /// of the irradiance the node gathers and a floor (so that links into dark corners are
    /// not refined without end).
    pub allowed_irradiance: Vec<f64>,
}

impl Budget {
    /// The part of what a link from `q` carries, per unit of its factor, that may be wrong:
    /// the factor's relative uncertainty times q's brightest element, plus the spread of q's
    /// radiosity (weighted by [`SENDER_SPREAD`]), because a receiver gathers q's mean where
    /// the truth weighs q's parts by their own factors: on the Cornell box the walls are
    /// brightest next to the ceiling that gathers from them, and with every sender refined to
    /// its leaves the systematic loss of the ceiling (−1.7 % at 2 000 leaves) went away.
    fn uncertain_radiosity(&self, q: u32, uncertainty: f64) -> f64 {
        let q = q as usize;
        self.b_max[q] * uncertainty + SENDER_SPREAD * (self.b_max[q] - self.b_min[q])
    }

    /// The power a link into `p` may carry in its uncertain part.
    fn allowed(&self, p: u32, node: &Node) -> f64 {
        self.allowed_irradiance[p as usize] * node.area
    }
}

/// The geometric estimate of a pair.
struct Estimate {
    /// Unoccluded form-factor estimate from p to q (receiver cosine included).
    f: f64,
    /// What a link into p stores before visibility: f, or for a cluster receiver the
    /// irradiance per unit radiosity before its elements' cosines.
    factor: f64,
    near: bool,
}

/// Output of refinement: (receiver, link) pairs, and the rays cast.
#[derive(Default)]
pub struct Links {
    pub links: Vec<(u32, Link)>,
    pub rays: u64,
}

impl Linker<'_> {
    fn node(&self, id: u32) -> &Node {
        self.tree.node(id)
    }

    /// True when q lies wholly behind p's plane or p behind q's.
    fn cannot_exchange(&self, p: &Node, q: &Node) -> bool {
        // Relative to the two nodes' own sizes: the scene's would grow with a far-away speck.
        let tolerance = 1e-9 * (p.hi - p.lo).length().max((q.hi - q.lo).length());
        let behind = |plane: &Node, other: &Node| {
            if plane.kind == NodeKind::Cluster {
                return false;
            }
            (0..8).all(|k| {
                let corner = DVec3::new(
                    if k & 1 == 0 { other.lo.x } else { other.hi.x },
                    if k & 2 == 0 { other.lo.y } else { other.hi.y },
                    if k & 4 == 0 { other.lo.z } else { other.hi.z },
                );
                (corner - plane.centroid).dot(plane.normal) <= tolerance
            })
        };
        behind(p, q) || behind(q, p)
    }

    fn estimate(&self, p_id: u32, q_id: u32) -> Estimate {
        let (p, q) = (self.node(p_id), self.node(q_id));
        let d = q.centroid - p.centroid;
        let r2 = d.length_squared();
        let r = r2.sqrt();
        let near = r < NEAR * (p.radius + q.radius);
        if r2 <= 0.0 {
            return Estimate {
                f: 0.0,
                factor: 0.0,
                near: true,
            };
        }
        let u = d / r;
        if p.kind != NodeKind::Cluster && q.kind != NodeKind::Cluster {
            let f = self.planar_estimate(p, q);
            return Estimate { f, factor: f, near };
        }
        let send = match q.kind {
            NodeKind::Cluster => self.tree.projected(q_id, -u),
            _ => q.area * q.normal.dot(-u).max(0.0),
        };
        let receive = match p.kind {
            NodeKind::Cluster => self.tree.projected(p_id, u) / p.area.max(1e-300),
            _ => p.normal.dot(u).max(0.0),
        };
        // The on-axis disk form factor A/(πr² + A) keeps the estimate below 1 when close.
        let per_receiving_cosine = send / (std::f64::consts::PI * r2 + send);
        let f = per_receiving_cosine * receive;
        let factor = if p.kind == NodeKind::Cluster {
            per_receiving_cosine
        } else {
            f
        };
        Estimate { f, factor, near }
    }

    /// Up to four pieces of a flat node (its descendants two levels down), as (centroid,
    /// area, normal): a quadrature over the node.
    fn pieces(&self, node: &Node, out: &mut [(DVec3, f64, DVec3); 4]) -> usize {
        let mut count = 0;
        let mut push = |n: &Node| {
            out[count] = (n.centroid, n.area, n.normal);
            count += 1;
        };
        if node.is_leaf() {
            push(node);
            return count;
        }
        for &c in node.children() {
            let child = self.node(c);
            if child.is_leaf() {
                push(child);
            } else {
                for &g in child.children() {
                    push(self.node(g));
                }
            }
        }
        count
    }

    /// Unoccluded F from flat node p to flat node q by a 4 × 4-piece midpoint rule: a
    /// single centroid pair errs by about 0.15·(size/distance)² (see the dense estimator's
    /// quadrature levels), halving both pieces cuts that fourfold.
    fn planar_estimate(&self, p: &Node, q: &Node) -> f64 {
        let mut pp = [(DVec3::ZERO, 0.0, DVec3::ZERO); 4];
        let mut qq = pp;
        let (np, nq) = (self.pieces(p, &mut pp), self.pieces(q, &mut qq));
        let mut f = 0.0;
        for &(x, ax, nx) in &pp[..np] {
            for &(y, ay, ny) in &qq[..nq] {
                let d = y - x;
                let r2 = d.length_squared();
                if r2 <= 0.0 {
                    continue;
                }
                let r = r2.sqrt();
                let cos_x = nx.dot(d) / r;
                let cos_y = -ny.dot(d) / r;
                if cos_x <= 0.0 || cos_y <= 0.0 {
                    continue;
                }
                f += ax * cos_x * ay * cos_y / (std::f64::consts::PI * r2);
            }
        }
        f / p.area.max(1e-300)
    }

    /// The relative error a link's factor may have for the leaves under its receiver: the
    /// variation of the factor across the receiver, which pushing one value down to every
    /// leaf ignores and which grows as receiver size / distance; the midpoint rule's error of
    /// the mean, as (size/distance)²; and the visibility estimate's (small when every ray
    /// agreed, whole when they did not).
    fn uncertainty(&self, p: &Node, q: &Node, visibility_agreed: bool) -> f64 {
        let r2 = p.centroid.distance_squared(q.centroid).max(1e-300);
        let size = p.radius + q.radius;
        let spread = if p.is_leaf() {
            0.0
        } else {
            RECEIVER_SPREAD * p.radius / r2.sqrt()
        };
        let geometric = (spread + GEOMETRIC_ERROR * size * size / r2).min(1.0);
        let visibility = if visibility_agreed {
            AGREED_VISIBILITY_ERROR
        } else {
            1.0
        };
        geometric + visibility
    }

    /// True when the shaft test proves every segment between nodes p and q clear.
    fn certainly_clear(&self, p: u32, q: u32) -> bool {
        self.shafts.as_ref().is_some_and(|s| s.clear(p, q))
    }

    fn rng(&self, p: u32, q: u32) -> Pcg32 {
        Pcg32::new(
            self.seed,
            splitmix64((u64::from(p) << 32) | u64::from(q)) ^ 0x6c69_6e6b,
        )
    }

    /// Visibility of q from p by `link_rays` rays between area-uniform points of p and q
    /// (facing pairs only): the kernel-weighted visible fraction (what the link's factor is
    /// multiplied by), and whether all rays arrived.
    fn node_visibility(&self, p_id: u32, q_id: u32, rays: &mut u64) -> (f64, bool) {
        if self.certainly_clear(p_id, q_id) {
            return (1.0, true);
        }
        let (p, q) = (self.node(p_id), self.node(q_id));
        let mut rng = self.rng(p_id, q_id);
        let k = self.link_rays.max(1);
        let (mut facing, mut clear) = (0usize, 0usize);
        // Each pair weighted by the form factor's kernel cos θ_x cos θ_y / r²: the visible
        // fraction of the transport, Σ k V / Σ k, not of the area pairs (which treats a
        // pair that carries nothing like one that carries most of the light).
        let (mut kernel, mut kernel_clear) = (0.0f64, 0.0f64);
        let offset_q = rng.next_f64();
        for s in 0..k {
            let up = (s as f64 + rng.next_f64()) / k as f64;
            // The sender's strata are visited in a rotated order, so the pairs are not
            // correlated along both pieces.
            let uq = ((s as f64 + offset_q) * 0.618_033_988_749_895).fract();
            let ep = self.tree.element_at(p, up);
            let eq = self.tree.element_at(q, uq);
            let (x, nx) = self
                .points
                .sample(self.mesh, ep, rng.next_f64(), rng.next_f64());
            let (y, ny) = self
                .points
                .sample(self.mesh, eq, rng.next_f64(), rng.next_f64());
            let d = y - x;
            if nx.dot(d) <= 0.0 || ny.dot(d) >= 0.0 {
                continue;
            }
            facing += 1;
            *rays += 1;
            let r2 = d.length_squared();
            // d is not normalised: cos θ_x cos θ_y / r² = (n_x·d)(−n_y·d) / r⁴.
            let k = nx.dot(d) * -ny.dot(d) / (r2 * r2);
            kernel += k;
            if clear_between(self.mesh, self.rays, x, nx, y, ny) {
                clear += 1;
                kernel_clear += k;
            }
        }
        if facing == 0 || kernel <= 0.0 {
            // No sample pair faced each other although the estimate says light passes: call
            // it half seen, so that the oracle splits the pair if it matters.
            return (0.5, false);
        }
        ((kernel_clear / kernel).clamp(0.0, 1.0), clear == facing)
    }

    /// Links a terminal cluster to itself with [`Visible::Around`], if any light returns.
    fn link_self(&self, id: u32, out: &mut Links) {
        let factor = self.self_factor(id, &mut out.rays);
        if factor > 0.0 {
            out.links.push((
                id,
                Link {
                    sender: id,
                    factor: factor as f32,
                    visible: Visible::Around,
                },
            ));
        }
    }

    /// The fraction of the light leaving a terminal cluster's elements that lands on its own
    /// elements. A terminal cluster is never split into pairs of its parts, so what they
    /// exchange (a chair's seat lighting its back) comes back through one self-link: every
    /// element gathers this fraction of the cluster's mean radiosity, which returns in
    /// expectation exactly the power the cluster sends to itself. Rays leave area-uniform
    /// points in cosine-distributed directions; the nearest of the cluster's triangles is
    /// found by testing them all (a cluster this small holds few), and a ray counts when the
    /// side it hits is live (a one-sided surface's back receives nothing) and nothing else is
    /// in between.
    fn self_factor(&self, id: u32, rays: &mut u64) -> f64 {
        let node = self.node(id);
        let leaves = &self.tree.leaf_order[node.leaves.start as usize..node.leaves.end as usize];
        let mut rng = self.rng(id, id);
        // Relative to the cluster's own size, not the scene's.
        let floor = 1e-9 * (node.hi - node.lo).length();
        let mut landed = 0usize;
        for s in 0..AROUND_RAYS {
            let u = (s as f64 + rng.next_f64()) / AROUND_RAYS as f64;
            let from = self.tree.element_at(node, u);
            let (x, nx) = uniform_point(self.mesh, from, rng.next_f64(), rng.next_f64());
            let d = crate::sampling::cosine_direction(nx, rng.next_f64(), rng.next_f64());
            let (mut nearest, mut live, mut normal) = (f64::INFINITY, false, DVec3::ZERO);
            for &e in leaves {
                let element = ElementId(e);
                if element == from {
                    continue;
                }
                let n = self.mesh.element(element).normal;
                for t in self.mesh.element_triangle_points(element) {
                    let Some(hit) = intersect_triangle(x, d, &t) else {
                        continue;
                    };
                    if hit <= floor || hit > nearest * (1.0 + 1e-12) {
                        continue;
                    }
                    // Both sides of a two-sided surface share its triangles: either live
                    // side facing the ray receives.
                    let facing = d.dot(n) < 0.0;
                    if hit < nearest * (1.0 - 1e-12) {
                        (nearest, live, normal) = (hit, facing, n);
                    } else if facing {
                        (live, normal) = (true, n);
                    }
                }
            }
            if !live {
                continue;
            }
            *rays += 1;
            if clear_between(self.mesh, self.rays, x, nx, x + d * nearest, normal) {
                landed += 1;
            }
        }
        landed as f64 / AROUND_RAYS as f64
    }

    /// F between two leaf elements: the dense estimator's contour formula with visibility,
    /// and like the dense matrix with reciprocity: the contour value from the sender's side,
    /// A_j F_ji / A_i, is averaged in with the dense estimator's size⁻⁴ weights (the error of
    /// each estimate grows as the square of the size of the element it integrates over).
    /// Also returns whether every visibility ray of both directions arrived.
    fn leaf_factor(&self, p_id: u32, q_id: u32, rays: &mut u64) -> (f64, bool) {
        let (p, q) = (self.node(p_id), self.node(q_id));
        let (i, j) = (
            p.element(self.tree).0 as usize,
            q.element(self.tree).0 as usize,
        );
        let pair_seed = splitmix64(((i as u64) << 32) | j as u64);
        SCRATCH.with_borrow_mut(|[scratch, back]| {
            scratch.reset(i, self.seed ^ pair_seed);
            back.reset(j, self.seed ^ pair_seed);
            self.symmetric_factor(p_id, q_id, i, j, scratch, back, rays)
        })
    }

    /// [`Linker::leaf_factor`] for elements i (of node p) and j (of node q), with scratch made
    /// for each.
    #[allow(clippy::too_many_arguments)]
    fn symmetric_factor(
        &self,
        p_id: u32,
        q_id: u32,
        i: usize,
        j: usize,
        scratch: &mut ContourScratch,
        back: &mut ContourScratch,
        rays: &mut u64,
    ) -> (f64, bool) {
        let m = if self.certainly_clear(p_id, q_id) {
            0
        } else if self.emits[i] || self.emits[j] {
            self.emitter_rays
        } else {
            self.leaf_rays
        };
        let (unoccluded, seen) = contour_pair(
            self.mesh,
            &self.points,
            self.rays,
            i,
            j,
            &self.polygons[j],
            |_| m,
            scratch,
        );
        *rays += scratch.rays_cast;
        if seen <= 0.0 {
            return (0.0, false);
        }
        let (reverse, _) = contour_pair(
            self.mesh,
            &self.points,
            self.rays,
            j,
            i,
            &self.polygons[i],
            |_| 0,
            back,
        );
        let (ei, ej) = (&self.mesh.elements[i], &self.mesh.elements[j]);
        let wj = (ei.diameter / ej.diameter).powi(4).min(1e300);
        let symmetric = (unoccluded + wj * reverse * ej.area / ei.area) / (1.0 + wj);
        (symmetric * seen / unoccluded, seen >= unoccluded)
    }

    /// Links for the pair (receiver p, sender q), refined where the oracle asks.
    pub fn refine(&self, p: u32, q: u32, budget: &Budget, out: &mut Links) {
        let (np, nq) = (self.node(p), self.node(q));
        if p == q {
            if np.kind == NodeKind::Cluster && self.tree.splittable(np) {
                let pairs: Vec<(u32, u32)> = np
                    .children()
                    .iter()
                    .flat_map(|&a| np.children().iter().map(move |&b| (a, b)))
                    .collect();
                self.refine_pairs(&pairs, np.leaves.len() > PARALLEL_LEAVES, budget, out);
            } else if np.kind == NodeKind::Cluster
                && np.leaves.len() * AROUND_RAYS <= SELF_AROUND_TESTS
            {
                self.link_self(p, out);
            }
            return;
        }
        if self.cannot_exchange(np, nq) {
            return;
        }
        if np.is_leaf() && nq.is_leaf() {
            let (f, all_seen) = self.leaf_factor(p, q, &mut out.rays);
            if f > 0.0 {
                // `Full` on a leaf link records that every ray arrived (the subdivision
                // below the mesh reads it); leaf links are never revisited.
                let visible = if all_seen {
                    Visible::Full
                } else {
                    Visible::Partial
                };
                out.links.push((
                    p,
                    Link {
                        sender: q,
                        factor: f as f32,
                        visible,
                    },
                ));
            }
            return;
        }
        let estimate = self.estimate(p, q);
        let splittable = self.tree.splittable(np) || self.tree.splittable(nq);
        if splittable && (estimate.near || estimate.f <= 0.0) {
            self.split(p, q, budget, out);
            return;
        }
        if estimate.f <= 0.0 {
            return;
        }
        if splittable && self.split_whatever_rays_say(p, q, estimate.f, budget) {
            self.split(p, q, budget, out);
            return;
        }
        let (v, full) = self.node_visibility(p, q, &mut out.rays);
        let weight = self.uncertainty(np, nq, full || v == 0.0);
        // A link is judged by what it would carry unoccluded, whatever its rays found. A
        // hidden one: if that is a lot, the few rays may have missed a gap, and the children
        // look again. A partly visible one: judged by what its rays let through, a pair whose
        // few rays happened to be blocked was kept and one whose rays happened to arrive was
        // split, so the kept links' visibility came out low (between the walls and the
        // ceiling behind the lamps of the panel room 3–11 % below 32-ray leaf sums) and every
        // lit surface lost 1–3 % (panel room at 12 000 elements: area-weighted 2.17 % against
        // dense Gauss-Seidel, 1.51 % judged unoccluded; curved room 0.97 %, 0.42 %).
        let error = budget.uncertain_radiosity(q, weight) * estimate.f * np.area;
        // Pieces at the resolution floor link whatever their error: nothing finer exists.
        if !splittable || error <= budget.allowed(p, np) {
            let (factor, visible) = if v == 0.0 {
                (estimate.factor, Visible::Hidden)
            } else if full {
                (estimate.factor, Visible::Full)
            } else {
                (estimate.factor * v, Visible::Partial)
            };
            out.links.push((
                p,
                Link {
                    sender: q,
                    factor: factor as f32,
                    visible,
                },
            ));
            return;
        }
        self.split(p, q, budget, out);
    }

    /// True when the pair's error exceeds what its receiver allows whatever its visibility
    /// rays would find, so that casting them is wasted: the error in `refine` is smallest
    /// when the rays agree (all arrive, or none), and this is that error, the same products
    /// in the same order, so the links are exactly those that casting the rays first would
    /// give.
    fn split_whatever_rays_say(&self, p: u32, q: u32, f: f64, budget: &Budget) -> bool {
        let (np, nq) = (self.node(p), self.node(q));
        let agreed = budget.uncertain_radiosity(q, self.uncertainty(np, nq, true)) * f * np.area;
        agreed > budget.allowed(p, np)
    }

    /// Refines the pair by splitting the larger of the two pieces that can be split (at
    /// least one can: see [`Tree::splittable`]).
    fn split(&self, p: u32, q: u32, budget: &Budget, out: &mut Links) {
        let (np, nq) = (self.node(p), self.node(q));
        let (sp, sq) = (self.tree.splittable(np), self.tree.splittable(nq));
        debug_assert!(sp || sq, "split of a pair at the resolution floor");
        let split_receiver = sp && (!sq || np.radius >= nq.radius);
        let pairs: Vec<(u32, u32)> = if split_receiver {
            np.children().iter().map(|&c| (c, q)).collect()
        } else {
            nq.children().iter().map(|&c| (p, c)).collect()
        };
        let big = np.leaves.len() + nq.leaves.len() > PARALLEL_LEAVES;
        self.refine_pairs(&pairs, big, budget, out);
    }

    /// Refines several pairs, in parallel when `parallel`, appending their links in the
    /// pairs' order (so that the result does not depend on the thread count).
    fn refine_pairs(&self, pairs: &[(u32, u32)], parallel: bool, budget: &Budget, out: &mut Links) {
        if !parallel {
            for &(a, b) in pairs {
                self.refine(a, b, budget, out);
            }
            return;
        }
        use rayon::prelude::*;
        let parts: Vec<Links> = pairs
            .par_iter()
            .map(|&(a, b)| {
                let mut part = Links::default();
                self.refine(a, b, budget, &mut part);
                part
            })
            .collect();
        for part in parts {
            out.links.extend(part.links);
            out.rays += part.rays;
        }
    }

    /// Re-examines an existing link against new radiosities: the link itself if it still
    /// carries little enough, else its refinement. Returns whether it was refined.
    pub fn revisit(&self, p: u32, link: Link, budget: &Budget, out: &mut Links) -> bool {
        let (np, nq) = (self.node(p), self.node(link.sender));
        if np.is_leaf() && nq.is_leaf() {
            out.links.push((p, link));
            return false;
        }
        let f = if np.kind == NodeKind::Cluster {
            let u = (nq.centroid - np.centroid).normalize_or_zero();
            f64::from(link.factor) * self.tree.projected(p, u) / np.area.max(1e-300)
        } else {
            f64::from(link.factor)
        };
        let weight = self.uncertainty(np, nq, link.visible != Visible::Partial);
        let error = budget.uncertain_radiosity(link.sender, weight) * f * np.area;
        let splittable = self.tree.splittable(np) || self.tree.splittable(nq);
        if !splittable || error <= budget.allowed(p, np) {
            out.links.push((p, link));
            return false;
        }
        self.split(p, link.sender, budget, out);
        true
    }

    /// How far a link into a leaf element exceeds what the receiver allows, as ratios (above
    /// 1: split below the mesh, Hanrahan, Salzman & Aupperle 1991 §4), for the receiver and
    /// for the sender. A leaf's factors are contour integrals: exact means for a constant
    /// sender, so the variation of the factor across the receiver costs its mean nothing (the
    /// oracle above the leaves weighs it because a coarse link pushes one value to every leaf).
    /// What remains wrong in the receiver's mean is
    /// - the visibility estimate of a partly seen pair, a fraction with a standard error of
    ///   up to 1/(2√m) for its m rays: the receiver is condemned, its children get rays of
    ///   their own;
    /// - the sender's variation: a receiver weighs the parts of q by its kernel, a mean over q
    ///   it is handed; with B varying by ΔB_q across q (`sender_spread`: half the largest
    ///   difference to an edge neighbour) the kernel's centroid lies about r_q²/r from q's,
    ///   so the gathered light errs by about F·ΔB_q·r_q/r: the sender is condemned.
    pub fn leaf_excess(
        &self,
        p: u32,
        link: &Link,
        budget: &Budget,
        sender_spread: &[f64],
    ) -> (f64, f64) {
        let (np, nq) = (self.node(p), self.node(link.sender));
        if !np.is_leaf() || link.visible == Visible::Hidden || link.visible == Visible::Around {
            return (0.0, 0.0);
        }
        let allowed = budget.allowed(p, np).max(f64::MIN_POSITIVE);
        // A leaf is flat: its links store the form factor, receiver cosine included.
        let carried = f64::from(link.factor) * np.area;
        let receiver = if link.visible == Visible::Partial && nq.is_leaf() {
            let m = if self.emits[np.element(self.tree).0 as usize]
                || self.emits[nq.element(self.tree).0 as usize]
            {
                self.emitter_rays
            } else {
                self.leaf_rays
            };
            let uncertainty = 0.5 / (m.max(1) as f64).sqrt();
            budget.b_max[link.sender as usize] * uncertainty * carried / allowed
        } else {
            0.0
        };
        let sender = if nq.is_leaf() {
            let r = np.centroid.distance(nq.centroid).max(1e-300);
            let spread = sender_spread[nq.element(self.tree).0 as usize];
            spread * (nq.radius / r).min(1.0) * carried / allowed
        } else {
            0.0
        };
        (receiver, sender)
    }
}
