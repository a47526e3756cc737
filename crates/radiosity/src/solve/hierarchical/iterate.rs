//! One Jacobi sweep of the hierarchical system: every node gathers over its links from the
//! previous radiosities, then push-pull carries the gathered irradiance down to the leaves
//! (B = E + ρ·G there) and area-weighted means back up.
//!
//! Nodes are numbered in preorder, so a subtree is a contiguous range of nodes and its
//! elements a contiguous range of the tree's leaf order: push-pull splits both slices at each
//! node and runs the two halves of big subtrees in parallel, which cannot change a result.

use super::LinkRows;
use super::link::Visible;
use super::sh::{self, Sh9};
use super::tree::{MAX_FACETS, Node, NodeKind, Tree, same_normal};
use glam::DVec3;
use rayon::prelude::*;

/// Subtrees with more leaves than this are pushed and pulled in parallel.
const PARALLEL_LEAVES: u32 = 4096;

pub struct State {
    /// Pulled radiosity of each node.
    node_b: Vec<[f64; 3]>,
    /// E and ρ of each element, in leaf order.
    emission: Vec<[f64; 3]>,
    reflectance: Vec<[f64; 3]>,
    /// B and G of each element, in leaf order.
    leaf_b: Vec<[f64; 3]>,
    leaf_g: Vec<[f64; 3]>,
    /// Slot of each cluster node in the harmonics buffers (u32::MAX for other nodes).
    cluster_slot: Vec<u32>,
    clusters: usize,
    /// Per node, the factor every link from it is multiplied by (see `conserve`).
    sender_scale: Vec<f64>,
    /// 1 / max |E| per channel: residuals are squared after this scaling (as the dense
    /// solvers' are).
    scale: [f64; 3],
}

/// Gathered light of one sweep: irradiance of leaf and planar nodes, harmonics of the
/// irradiance (as a function of the normal) of clusters.
struct Gathered {
    scalar: Vec<[f64; 3]>,
    harmonics: Vec<[Sh9; 3]>,
    /// Per cluster slot, the irradiance of each of the cluster's facets (clusters of few
    /// normals, see `tree::Facet`; their harmonics stay 0).
    facets: Vec<[[f64; 3]; MAX_FACETS]>,
}

impl State {
    pub fn new(tree: &Tree, emission: &[[f64; 3]], reflectance: &[[f64; 3]]) -> State {
        let ordered = |v: &[[f64; 3]]| -> Vec<[f64; 3]> {
            tree.leaf_order.iter().map(|&e| v[e as usize]).collect()
        };
        let mut cluster_slot = vec![u32::MAX; tree.nodes.len()];
        let mut clusters = 0;
        for (slot, node) in cluster_slot.iter_mut().zip(&tree.nodes) {
            if node.kind == NodeKind::Cluster {
                *slot = clusters as u32;
                clusters += 1;
            }
        }
        let scale = crate::solve::channel_scale(emission);
        let leaf_e = ordered(emission);
        let mut state = State {
            node_b: vec![[0.0; 3]; tree.nodes.len()],
            leaf_b: leaf_e.clone(),
            leaf_g: vec![[0.0; 3]; leaf_e.len()],
            emission: leaf_e,
            reflectance: ordered(reflectance),
            cluster_slot,
            clusters,
            sender_scale: vec![1.0; tree.nodes.len()],
            scale,
        };
        // B = E to start with: push-pull with nothing gathered.
        let nothing = Gathered {
            scalar: vec![[0.0; 3]; tree.nodes.len()],
            harmonics: vec![[[0.0; 9]; 3]; clusters],
            facets: vec![[[0.0; 3]; MAX_FACETS]; clusters],
        };
        state.push_pull(tree, &nothing);
        state
    }

    /// The largest and smallest radiosity (largest channel) of the elements under each node:
    /// what the oracle weighs a link from the node by: the node's mean would understate a
    /// sender whose bright part is near the receiver.
    pub fn node_b_range(&self, tree: &Tree) -> (Vec<f64>, Vec<f64>) {
        let mut hi = vec![0.0f64; tree.nodes.len()];
        let mut lo = vec![0.0f64; tree.nodes.len()];
        for id in (0..tree.nodes.len()).rev() {
            let node = &tree.nodes[id];
            (hi[id], lo[id]) = if node.is_leaf() {
                let b = self.leaf_b[node.leaves.start as usize]
                    .iter()
                    .copied()
                    .fold(0.0, f64::max);
                (b, b)
            } else {
                let [a, b] = node.children.map(|c| c as usize);
                (hi[a].max(hi[b]), lo[a].min(lo[b]))
            };
        }
        (hi, lo)
    }

    /// The largest channel of each node's gathered irradiance, pulled (area-weighted) from
    /// its leaves. Children have higher ids than their parents, so one backward pass does.
    pub fn node_g_max(&self, tree: &Tree) -> Vec<f64> {
        let mut g = vec![0.0; tree.nodes.len()];
        for id in (0..tree.nodes.len()).rev() {
            let node = &tree.nodes[id];
            g[id] = if node.is_leaf() {
                self.leaf_g[node.leaves.start as usize]
                    .iter()
                    .copied()
                    .fold(0.0, f64::max)
            } else {
                let [a, b] = node.children.map(|c| c as usize);
                let (na, nb) = (&tree.nodes[a], &tree.nodes[b]);
                (na.area * g[a] + nb.area * g[b]) / node.area.max(f64::MIN_POSITIVE)
            };
        }
        g
    }

    /// The scales of the links from each node, from `conserve::sender_scales`.
    pub fn set_sender_scales(&mut self, scales: Vec<f64>) {
        debug_assert_eq!(scales.len(), self.sender_scale.len());
        self.sender_scale = scales;
    }

    /// One gather and push-pull; returns the relative residual ‖B_new − B_old‖₂ / ‖E‖₂ of the
    /// hierarchical system at the old B (the largest over the channels that emit).
    pub fn sweep(&mut self, tree: &Tree, rows: &LinkRows) -> f64 {
        let gathered = self.gather(tree, rows);
        let old = self.leaf_b.clone();
        self.push_pull(tree, &gathered);
        let mut squares = [0.0; 3];
        for (new, old) in self.leaf_b.iter().zip(&old) {
            for c in 0..3 {
                let d = (new[c] - old[c]) * self.scale[c];
                squares[c] += d * d;
            }
        }
        crate::solve::relative_norm(squares, &self.emission, self.scale)
    }

    fn gather(&self, tree: &Tree, rows: &LinkRows) -> Gathered {
        let b = &self.node_b;
        let scalar: Vec<[f64; 3]> = (0..tree.nodes.len())
            .into_par_iter()
            .with_min_len(256)
            .map(|p| {
                if tree.nodes[p].kind == NodeKind::Cluster {
                    return [0.0; 3];
                }
                let mut g = [0.0; 3];
                for link in rows.row(p) {
                    if link.visible == Visible::Hidden {
                        continue;
                    }
                    let q = link.sender as usize;
                    let f = f64::from(link.factor) * self.sender_scale[q];
                    let bq = &b[q];
                    for c in 0..3 {
                        g[c] += f * bq[c];
                    }
                }
                g
            })
            .collect();
        let cluster_nodes: Vec<usize> = (0..tree.nodes.len())
            .filter(|&p| self.cluster_slot[p] != u32::MAX)
            .collect();
        let per_cluster: Vec<([Sh9; 3], [[f64; 3]; MAX_FACETS])> = cluster_nodes
            .par_iter()
            .with_min_len(64)
            .map(|&p| {
                let mut h = [[0.0; 9]; 3];
                let mut lit = [[0.0; 3]; MAX_FACETS];
                let facets = tree.facets(p as u32);
                let centre = tree.nodes[p].centroid;
                for link in rows.row(p) {
                    if link.visible == Visible::Hidden {
                        continue;
                    }
                    let q = link.sender as usize;
                    let f = f64::from(link.factor) * self.sender_scale[q];
                    let bq = &b[q];
                    if link.visible == Visible::Around {
                        // The same irradiance whatever an element's normal (see
                        // `Linker::self_factor`): the constant function f·B.
                        if facets.is_empty() {
                            for c in 0..3 {
                                h[c][0] += f * bq[c] / sh::Y00;
                            }
                        } else {
                            for g in &mut lit[..facets.len()] {
                                for c in 0..3 {
                                    g[c] += f * bq[c];
                                }
                            }
                        }
                        continue;
                    }
                    let sender = &tree.nodes[q];
                    let u = (sender.centroid - centre).normalize_or_zero();
                    if u == DVec3::ZERO {
                        continue;
                    }
                    if !facets.is_empty() {
                        for (g, facet) in lit.iter_mut().zip(facets) {
                            let cos = facet.normal.dot(u).max(0.0);
                            for c in 0..3 {
                                g[c] += f * bq[c] * cos;
                            }
                        }
                        continue;
                    }
                    let y = sh::basis(u);
                    for c in 0..3 {
                        sh::add_clamped_cosine_of(&mut h[c], &y, f * bq[c]);
                    }
                }
                (h, lit)
            })
            .collect();
        let (harmonics, facets): (Vec<[Sh9; 3]>, Vec<[[f64; 3]; MAX_FACETS]>) =
            per_cluster.into_iter().unzip();
        debug_assert_eq!(harmonics.len(), self.clusters);
        Gathered {
            scalar,
            harmonics,
            facets,
        }
    }

    fn push_pull(&mut self, tree: &Tree, gathered: &Gathered) {
        let root = tree.root as usize;
        debug_assert_eq!(root, 0);
        let job = PushPull {
            tree,
            gathered,
            cluster_slot: &self.cluster_slot,
            emission: &self.emission,
            reflectance: &self.reflectance,
        };
        job.run(
            tree.root,
            Down::Scalar([0.0; 3]),
            &mut self.node_b[root..],
            &mut self.leaf_b,
            &mut self.leaf_g,
        );
    }

    /// B and G per element, in element order.
    pub fn per_element(&self, tree: &Tree) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
        let n = tree.leaf_order.len();
        let mut b = vec![[0.0; 3]; n];
        let mut g = vec![[0.0; 3]; n];
        for (k, &e) in tree.leaf_order.iter().enumerate() {
            b[e as usize] = self.leaf_b[k];
            g[e as usize] = self.leaf_g[k];
        }
        (b, g)
    }
}

/// Irradiance handed down from the ancestors. Copied down the recursion on the stack (the
/// cluster variant's 600 bytes sit there once per level); boxing it would allocate per node
/// and sweep.
#[derive(Clone, Copy)]
#[allow(clippy::large_enum_variant)]
enum Down {
    Scalar([f64; 3]),
    /// Below clusters: harmonics of the irradiance as a function of the normal, plus the
    /// exact irradiance of the normals that clusters of few facets gathered for.
    Harmonics([Sh9; 3], FacetLight),
}

/// Irradiance per normal, handed down from clusters of few facets. The facets of a cluster
/// include every normal below it, so the topmost such cluster's facets hold them all.
#[derive(Clone, Copy)]
struct FacetLight {
    count: usize,
    normal: [DVec3; MAX_FACETS],
    light: [[f64; 3]; MAX_FACETS],
}

impl FacetLight {
    const NONE: FacetLight = FacetLight {
        count: 0,
        normal: [DVec3::ZERO; MAX_FACETS],
        light: [[0.0; 3]; MAX_FACETS],
    };

    fn add(&mut self, normal: DVec3, light: [f64; 3]) {
        let k = match self.slot(normal) {
            Some(k) => k,
            None if self.count < MAX_FACETS => {
                self.normal[self.count] = normal;
                self.count += 1;
                self.count - 1
            }
            // Facets are told apart within a tolerance, which does not chain: normals a
            // hair apart can make a child's facets differ from its cluster's, so that more
            // than MAX_FACETS arrive (the conference room does this). Their light goes to
            // the nearest normal rather than being dropped: no power is lost, and the angle
            // between them is a few tolerances.
            None => self.nearest(normal),
        };
        for (sum, add) in self.light[k].iter_mut().zip(light) {
            *sum += add;
        }
    }

    /// The irradiance these facets hand to a flat node of normal `n`.
    fn at(&self, n: DVec3) -> [f64; 3] {
        match self.slot(n) {
            Some(k) => self.light[k],
            // Every normal below the topmost such cluster is one of its facets, up to the
            // tolerance's failure to chain ([`FacetLight::add`]): then the nearest is the one.
            None if self.count > 0 => self.light[self.nearest(n)],
            None => [0.0; 3],
        }
    }

    /// The facet whose normal is `n`'s, if any.
    fn slot(&self, n: DVec3) -> Option<usize> {
        self.normal[..self.count]
            .iter()
            .position(|&m| same_normal(m, n))
    }

    /// The facet whose normal is nearest `n` (there is at least one).
    fn nearest(&self, n: DVec3) -> usize {
        let mut best = 0;
        for k in 1..self.count {
            if self.normal[k].dot(n) > self.normal[best].dot(n) {
                best = k;
            }
        }
        best
    }
}

/// The irradiance that a cluster's `h` and `lit` hand to a flat node of normal `n`.
fn flat_irradiance(h: &[Sh9; 3], lit: &FacetLight, n: DVec3) -> [f64; 3] {
    let exact = lit.at(n);
    [
        sh::eval(&h[0], n) + exact[0],
        sh::eval(&h[1], n) + exact[1],
        sh::eval(&h[2], n) + exact[2],
    ]
}

struct PushPull<'a> {
    tree: &'a Tree,
    gathered: &'a Gathered,
    cluster_slot: &'a [u32],
    /// In leaf order, like the slices `run` writes.
    emission: &'a [[f64; 3]],
    reflectance: &'a [[f64; 3]],
}

impl PushPull<'_> {
    /// Pushes `down` plus this node's gathered light to the leaves below `id` and returns the
    /// node's pulled radiosity. `nodes` starts at node `id`, the leaf slices at its first leaf.
    fn run(
        &self,
        id: u32,
        down: Down,
        nodes: &mut [[f64; 3]],
        leaf_b: &mut [[f64; 3]],
        leaf_g: &mut [[f64; 3]],
    ) -> [f64; 3] {
        let node = self.tree.node(id);
        let own = self.gathered.scalar[id as usize];
        let passed = match (node.kind, down) {
            (NodeKind::Cluster, down) => {
                let (mut h, mut lit) = match down {
                    Down::Harmonics(h, lit) => (h, lit),
                    Down::Scalar(_) => ([[0.0; 9]; 3], FacetLight::NONE),
                };
                let slot = self.cluster_slot[id as usize] as usize;
                for (c, sum) in h.iter_mut().enumerate() {
                    sh::add(sum, &self.gathered.harmonics[slot][c]);
                }
                for (facet, light) in self.tree.facets(id).iter().zip(&self.gathered.facets[slot]) {
                    lit.add(facet.normal, *light);
                }
                Down::Harmonics(h, lit)
            }
            (_, Down::Scalar(g)) => Down::Scalar([g[0] + own[0], g[1] + own[1], g[2] + own[2]]),
            // A cluster's irradiance reaches a flat child through the child's normal.
            (_, Down::Harmonics(h, lit)) => {
                let g = flat_irradiance(&h, &lit, node.normal);
                Down::Scalar([g[0] + own[0], g[1] + own[1], g[2] + own[2]])
            }
        };
        if node.is_leaf() {
            let Down::Scalar(g) = passed else {
                unreachable!("a leaf is never a cluster")
            };
            let k = node.leaves.start as usize;
            let (e, rho) = (self.emission[k], self.reflectance[k]);
            let b = [
                e[0] + rho[0] * g[0],
                e[1] + rho[1] * g[1],
                e[2] + rho[2] * g[2],
            ];
            leaf_b[0] = b;
            leaf_g[0] = g;
            nodes[0] = b;
            return b;
        }
        let [left, right] = node.children;
        let left_node = self.tree.node(left);
        let right_node = self.tree.node(right);
        let (_, rest) = nodes.split_at_mut(1);
        let (left_nodes, right_nodes) = rest.split_at_mut((right - left) as usize);
        let split = (left_node.leaves.end - node.leaves.start) as usize;
        let (left_b, right_b) = leaf_b.split_at_mut(split);
        let (left_g, right_g) = leaf_g.split_at_mut(split);
        let child_down = |child: &Node| match passed {
            Down::Harmonics(h, lit) if child.kind != NodeKind::Cluster => {
                Down::Scalar(flat_irradiance(&h, &lit, child.normal))
            }
            other => other,
        };
        let (dl, dr) = (child_down(left_node), child_down(right_node));
        let (bl, br) = if node.leaves.len() as u32 > PARALLEL_LEAVES {
            rayon::join(
                || self.run(left, dl, left_nodes, left_b, left_g),
                || self.run(right, dr, right_nodes, right_b, right_g),
            )
        } else {
            (
                self.run(left, dl, left_nodes, left_b, left_g),
                self.run(right, dr, right_nodes, right_b, right_g),
            )
        };
        let (al, ar) = (left_node.area, right_node.area);
        let a = (al + ar).max(f64::MIN_POSITIVE);
        let b = [
            (al * bl[0] + ar * br[0]) / a,
            (al * bl[1] + ar * br[1]) / a,
            (al * bl[2] + ar * br[2]) / a,
        ];
        nodes[0] = b;
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unit normals 10⁻⁴ rad apart (each its own facet: the tolerance is about 4.5·10⁻⁵ rad).
    fn normal(k: usize) -> DVec3 {
        DVec3::new(1e-4 * k as f64, 0.0, 1.0).normalize()
    }

    /// More distinct normals than a cluster has facets: their light is all kept, none lost,
    /// and each normal reads back light (the nearest facet's).
    #[test]
    fn facet_light_beyond_its_capacity_keeps_all_the_power() {
        let mut lit = FacetLight::NONE;
        let n = MAX_FACETS + 3;
        for k in 0..n {
            lit.add(normal(k), [1.0, 2.0, 3.0]);
        }
        assert_eq!(lit.count, MAX_FACETS);
        let total: f64 = lit.light[..lit.count].iter().map(|l| l[0]).sum();
        assert_eq!(total, n as f64);
        for k in 0..n {
            assert!(lit.at(normal(k))[2] >= 3.0, "normal {k}");
        }
        // A normal far from all of them still reads its nearest (there is no other owner).
        assert!(lit.at(DVec3::X)[0] > 0.0);
        assert_eq!(FacetLight::NONE.at(DVec3::Z), [0.0; 3]);
    }
}
