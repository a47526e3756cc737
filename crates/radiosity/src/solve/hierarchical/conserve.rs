//! No link set may make the iteration gain power: the sender scales that make each
//! hierarchical sweep non-expanding in power, whatever the links' factor errors.
//!
//! A link from sender q into receiver p moves F·B_q per unit area to the elements under p,
//! and those reflect a fraction ρ of it. Per colour channel it returns the power R·B_q, where
//! R = F·Σ_e A_e ρ_e for a flat receiver (every element under p gathers F·B_q) and for a
//! cluster's light onto itself; a cluster receiver's elements gather F·B_q·ĉ(n_e, u) (ĉ the
//! order-2 harmonic clamped cosine, see `sh`), whose size is at most
//! F·max ρ·(Σ_e A_e ĉ(n_e, u) + 0.08·A_p), because ĉ ≥ −0.04 everywhere (|ĉ| ≤ ĉ + 0.08).
//! B_q is the area-weighted mean of q's elements, so the link returns the share R/A_q of the
//! power of every element under q, and what element e's power becomes in one sweep is at most
//!
//!   S_e = Σ over q ∈ {e and its ancestors} Σ over links from q of R/A_q
//!
//! times its power. With every S_e ≤ 1 a sweep cannot make Σ_e A_e |ΔB_e| grow: the residual
//! can only shrink, and no power is created. Exact factors give S_e ≤ max ρ < 1 but for the
//! spread a coarse link averages over; point estimates between close pieces, coincident
//! duplicate surfaces (each copy gathers all that the other does: the dense matrix's row sums
//! reach 1.6 on `tests/data/panel_room_doubled.json`) and visibility noise can take S_e past
//! 1, and the iteration then diverges (a hospital model at 50 000 elements: "relative
//! residual inf"). Every link from q is scaled by a t_q ≤ 1 chosen so that Σ_q s_q t_q ≤ 1
//! for every element and channel (see [`sender_scales`]); elements whose shares already stay
//! within 1 keep their links unscaled. The scales are recomputed from the unscaled factors
//! after every refinement pass, so they never compound.

use super::LinkRows;
use super::link::Visible;
use super::sh;
use super::tree::{NodeKind, Tree};

/// |ĉ(n, u)| ≤ ĉ(n, u) + this for the order-2 clamped cosine ĉ(t) = 0.09375 + 0.5·t +
/// 0.46875·t² (t = n·u), whose minimum is −0.0396 at t = −0.53.
const CLAMPED_COSINE_SLACK: f64 = 0.08;

/// What the scales changed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CapReport {
    /// The largest share S_e (any channel) that the unscaled links give an element's power.
    pub max_share: f64,
    /// Senders whose links were scaled down.
    pub capped_senders: usize,
}

/// Per node, the area-weighted mean and the largest reflectance of its elements.
pub fn node_reflectances(tree: &Tree, reflectance: &[[f64; 3]]) -> Vec<([f64; 3], [f64; 3])> {
    let mut out = vec![([0.0; 3], [0.0; 3]); tree.nodes.len()];
    for id in (0..tree.nodes.len()).rev() {
        let node = &tree.nodes[id];
        out[id] = if node.is_leaf() {
            let rho = reflectance[node.element(tree).0 as usize];
            (rho, rho)
        } else {
            let [a, b] = node.children.map(|c| c as usize);
            let (na, nb) = (&tree.nodes[a], &tree.nodes[b]);
            let area = node.area.max(f64::MIN_POSITIVE);
            let mut mean = [0.0; 3];
            let mut max = [0.0; 3];
            for c in 0..3 {
                mean[c] = (na.area * out[a].0[c] + nb.area * out[b].0[c]) / area;
                max[c] = out[a].1[c].max(out[b].1[c]);
            }
            (mean, max)
        };
    }
    out
}

/// The reflected power per unit of the sender's radiosity that one link returns, per
/// channel (R in the module's documentation).
fn reach(
    tree: &Tree,
    rho: &[([f64; 3], [f64; 3])],
    p: usize,
    sender: u32,
    factor: f64,
    visible: Visible,
) -> [f64; 3] {
    let node = &tree.nodes[p];
    let (mean, max) = rho[p];
    match (visible, node.kind) {
        (Visible::Hidden, _) => [0.0; 3],
        (Visible::Around, _) | (_, NodeKind::Leaf | NodeKind::Planar) => {
            mean.map(|r| factor * node.area * r)
        }
        (_, NodeKind::Cluster) => {
            let u = (tree.nodes[sender as usize].centroid - node.centroid).normalize_or_zero();
            if u == glam::DVec3::ZERO {
                return [0.0; 3];
            }
            let facets = tree.facets(p as u32);
            // A cluster of few facets gathers exactly per facet (see `iterate`).
            let area = if facets.is_empty() {
                let projected = sh::dot(&tree.projected_area[p], &sh::basis(u));
                (projected + CLAMPED_COSINE_SLACK * node.area).max(0.0)
            } else {
                tree.projected(p as u32, u)
            };
            max.map(|r| factor * area * r)
        }
    }
}

/// Per node, the factor its links as a sender are multiplied by in the gather.
pub fn sender_scales(
    tree: &Tree,
    rows: &LinkRows,
    rho: &[([f64; 3], [f64; 3])],
) -> (Vec<f64>, CapReport) {
    let n = tree.nodes.len();
    // s_q: the share of each of q's elements' power that q's own links return.
    let mut share = vec![[0.0f64; 3]; n];
    for p in 0..n {
        for link in rows.row(p) {
            let r = reach(
                tree,
                rho,
                p,
                link.sender,
                f64::from(link.factor),
                link.visible,
            );
            let q = link.sender as usize;
            let area = tree.nodes[q].area.max(f64::MIN_POSITIVE);
            for c in 0..3 {
                share[q][c] += r[c] / area;
            }
        }
    }
    // Top down, every node takes as much of what its path leaves as its links need:
    // t_q = min(1, b_q / s_q) over the channels, where b_q is 1 less the scaled shares of q's
    // ancestors, and q's children are left b_q − s_q·t_q. Every element's Σ s·t then stays
    // within 1, and no link is scaled on a path whose shares already stay within 1 (nodes
    // are in preorder, so parents come first).
    let mut budget = vec![[1.0f64; 3]; n];
    let mut path = vec![[0.0f64; 3]; n];
    let mut scales = vec![1.0f64; n];
    let (mut max_share, mut capped_senders) = (0.0f64, 0);
    for id in 0..n {
        let s = share[id];
        let b = budget[id].map(|b| b.max(0.0));
        let mut t = 1.0f64;
        for c in 0..3 {
            if s[c] > b[c] {
                // A hair below b/s, so that rounding cannot leave a share above 1.
                t = t.min((1.0 - 1e-9) * b[c] / s[c]);
            }
        }
        if t < 1.0 {
            capped_senders += 1;
        }
        scales[id] = t;
        let mut left = [0.0; 3];
        let mut total = [0.0; 3];
        for c in 0..3 {
            left[c] = b[c] - s[c] * t;
            total[c] = path[id][c] + s[c];
            max_share = max_share.max(total[c]);
        }
        for &c in tree.nodes[id].children() {
            budget[c as usize] = left;
            path[c as usize] = total;
        }
    }
    (
        scales,
        CapReport {
            max_share,
            capped_senders,
        },
    )
}
