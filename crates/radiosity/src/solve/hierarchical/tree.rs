//! The hierarchy of the scene: mesh elements are the leaves, each sheet (one side of one
//! surface) is a binary tree of planar nodes over its elements, and the sheets are grouped
//! into a tree of clusters (Smits, Arvo & Greenberg 1994) by median splits of their centroids,
//! as a BVH is built.
//!
//! The trees are binary rather than the quadtrees of Hanrahan, Salzman & Aupperle (1991):
//! the leaves are the conforming mesh that shading and rendering use, and a median split of
//! any set of elements (grid quads or subdivided triangles) halves it, where a quadtree would
//! need the mesh to come from regular subdivision.

use super::sh::{self, Sh9};
use crate::mesh::{ElementId, Mesh};
use glam::{DVec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::builder::build_bvh2;

/// The most distinct normals a cluster may hold for its projected area and the light it
/// gathers to be kept exactly, per normal, instead of as harmonics (see [`Facet`]).
pub const MAX_FACETS: usize = 8;

/// The elements of a cluster that share one normal: a cluster of few orientations (a lamp
/// fixture, a box, a room's walls) keeps its projected area Σ A max(0, n·d) and the light it
/// gathers exactly per facet. The order-2 harmonics smear a single orientation: a cluster of
/// two down-facing lamps 2 cm below a ceiling "sends" 6.25 % of its area straight up (the
/// truncated clamped cosine at the antipode), onto the ceiling over it, and 9 % sideways at
/// the horizon where the truth is 0.
#[derive(Clone, Copy, Debug)]
pub struct Facet {
    pub normal: DVec3,
    pub area: f64,
}

/// Normals closer than this (1 − cos) are one facet.
const SAME_NORMAL: f64 = 1e-9;

/// Whether two unit normals count as one facet's.
pub fn same_normal(a: DVec3, b: DVec3) -> bool {
    a.dot(b) > 1.0 - SAME_NORMAL
}

/// What a node stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeKind {
    /// One mesh element.
    Leaf,
    /// Several elements of one sheet: a piece of a flat surface.
    Planar,
    /// Elements of several sheets, facing in different directions.
    Cluster,
}

#[derive(Clone, Debug)]
pub struct Node {
    pub kind: NodeKind,
    /// Child node ids (none for a leaf).
    pub children: [u32; 2],
    /// The node's elements are `Tree::leaf_order[leaves]`.
    pub leaves: std::ops::Range<u32>,
    /// Total element area, m².
    pub area: f64,
    /// Area-weighted centroid.
    pub centroid: DVec3,
    /// Radius of a sphere about the centroid holding every element.
    pub radius: f64,
    /// Bounding box of the elements' corners.
    pub lo: DVec3,
    pub hi: DVec3,
    /// Unit normal of a leaf or planar node (area-weighted); zero for a cluster.
    pub normal: DVec3,
}

impl Node {
    pub fn is_leaf(&self) -> bool {
        self.kind == NodeKind::Leaf
    }
    pub fn children(&self) -> &[u32] {
        if self.is_leaf() { &[] } else { &self.children }
    }
    /// The element of a leaf.
    pub fn element(&self, tree: &Tree) -> ElementId {
        ElementId(tree.leaf_order[self.leaves.start as usize])
    }
}

pub struct Tree {
    pub nodes: Vec<Node>,
    /// Element ids in tree order: every node's elements are contiguous.
    pub leaf_order: Vec<u32>,
    /// Running sum of element areas in `leaf_order` (one longer), for area-uniform sampling.
    pub cumulative_area: Vec<f64>,
    /// Projected-area harmonics Σ_e A_e max(0, n_e·d) of each node (used for clusters).
    pub projected_area: Vec<Sh9>,
    /// Each node's facets are `facets[start..start + len]` for `facet_span[node] = (start,
    /// len)`; len 0 for a flat node and for a cluster of more than [`MAX_FACETS`] normals.
    pub facet_span: Vec<(u32, u32)>,
    pub facets: Vec<Facet>,
    pub root: u32,
    /// Clusters no larger than this (radius, m) are never split: see [`Tree::splittable`].
    pub terminal_radius: f64,
}

/// A sheet's elements waiting to be grouped into clusters.
struct Sheet {
    elements: Vec<u32>,
    centroid: DVec3,
}

impl Tree {
    pub fn build(mesh: &Mesh) -> Tree {
        let mut sheets = Vec::new();
        for ids in &mesh.surface_elements {
            for side in [crate::mesh::Side::Front, crate::mesh::Side::Back] {
                let elements: Vec<u32> = ids
                    .iter()
                    .filter(|e| mesh.element(**e).side == side)
                    .map(|e| e.0)
                    .collect();
                if elements.is_empty() {
                    continue;
                }
                let (mut area, mut weighted) = (0.0, DVec3::ZERO);
                for &e in &elements {
                    let el = &mesh.elements[e as usize];
                    area += el.area;
                    weighted += el.centroid * el.area;
                }
                sheets.push(Sheet {
                    elements,
                    centroid: weighted / area.max(f64::MIN_POSITIVE),
                });
            }
        }
        let mut builder = Builder {
            mesh,
            nodes: Vec::with_capacity(2 * mesh.len()),
            leaf_order: Vec::with_capacity(mesh.len()),
            projected_area: Vec::with_capacity(2 * mesh.len()),
            facet_span: Vec::with_capacity(2 * mesh.len()),
            facets: Vec::new(),
        };
        let root = builder.cluster_tree(sheets);
        let Builder {
            nodes,
            leaf_order,
            projected_area,
            facet_span,
            facets,
            ..
        } = builder;
        let mut cumulative_area = Vec::with_capacity(leaf_order.len() + 1);
        let mut sum = 0.0;
        cumulative_area.push(0.0);
        for &e in &leaf_order {
            sum += mesh.elements[e as usize].area;
            cumulative_area.push(sum);
        }
        Tree {
            nodes,
            leaf_order,
            cumulative_area,
            projected_area,
            facet_span,
            facets,
            root,
            terminal_radius: terminal_radius(mesh),
        }
    }

    /// Whether refinement may replace a link of this node by links of its children. Leaves
    /// cannot be split, and neither can a cluster no larger than the mesh's coarsest
    /// element: the element size is the resolution the user asked for, and a model's detail
    /// below it (a 260 k-triangle interior has furniture of thousands of sub-millimetre
    /// triangles) would otherwise be resolved pair by pair, since pieces that close are
    /// always "near". This is Hanrahan, Salzman & Aupperle's minimum area A_ε applied to
    /// clusters; what it gives up is the light such a cluster exchanges with itself.
    pub fn splittable(&self, node: &Node) -> bool {
        match node.kind {
            NodeKind::Leaf => false,
            NodeKind::Planar => true,
            NodeKind::Cluster => node.radius > self.terminal_radius,
        }
    }

    /// The outermost terminal clusters (see [`Tree::splittable`]): how many, and the
    /// fraction of the scene's area they hold.
    pub fn terminal_clusters(&self) -> (usize, f64) {
        let (mut count, mut area) = (0, 0.0);
        let mut stack = vec![self.root];
        while let Some(id) = stack.pop() {
            let node = self.node(id);
            if node.kind != NodeKind::Cluster {
                continue;
            }
            if self.splittable(node) {
                stack.extend_from_slice(node.children());
            } else {
                count += 1;
                area += node.area;
            }
        }
        (
            count,
            area / self.node(self.root).area.max(f64::MIN_POSITIVE),
        )
    }

    pub fn node(&self, id: u32) -> &Node {
        &self.nodes[id as usize]
    }

    /// A cluster's facets (empty for a flat node, or a cluster of many orientations).
    pub fn facets(&self, id: u32) -> &[Facet] {
        let (start, len) = self.facet_span[id as usize];
        &self.facets[start as usize..(start + len) as usize]
    }

    /// The node's projected front area towards unit direction `d`, Σ_e A_e max(0, n_e·d):
    /// exact for a flat node and a cluster of few facets, else from the harmonics.
    pub fn projected(&self, id: u32, d: DVec3) -> f64 {
        let node = self.node(id);
        if node.kind != NodeKind::Cluster {
            return node.area * node.normal.dot(d).max(0.0);
        }
        let facets = self.facets(id);
        if facets.is_empty() {
            return sh::eval(&self.projected_area[id as usize], d);
        }
        facets
            .iter()
            .map(|f| f.area * f.normal.dot(d).max(0.0))
            .sum()
    }

    /// The element under `node` at area fraction `u` ∈ [0, 1) of the node's area, so that a
    /// uniform u picks elements in proportion to their area.
    pub fn element_at(&self, node: &Node, u: f64) -> ElementId {
        let (lo, hi) = (node.leaves.start as usize, node.leaves.end as usize);
        let start = self.cumulative_area[lo];
        let target = start + u * (self.cumulative_area[hi] - start);
        // First k in lo..hi with cumulative_area[k + 1] > target.
        let slice = &self.cumulative_area[lo + 1..=hi];
        let k = slice.partition_point(|&c| c <= target).min(hi - lo - 1);
        ElementId(self.leaf_order[lo + k])
    }
}

/// The bounding radius of a square as large as the mesh's largest element: meshing cuts
/// every surface into elements of at most about the requested area, so the largest element
/// stands for the requested resolution (or, where every input polygon is smaller than that,
/// for the coarsest the model has).
fn terminal_radius(mesh: &Mesh) -> f64 {
    let largest = mesh.elements.iter().map(|e| e.area).fold(0.0, f64::max);
    (largest / 2.0).sqrt()
}

struct Builder<'a> {
    mesh: &'a Mesh,
    nodes: Vec<Node>,
    leaf_order: Vec<u32>,
    projected_area: Vec<Sh9>,
    facet_span: Vec<(u32, u32)>,
    facets: Vec<Facet>,
}

/// The axis along which points spread most.
fn longest_axis(points: impl Iterator<Item = DVec3>) -> usize {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in points {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let extent = hi - lo;
    if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    }
}

impl Builder<'_> {
    /// Groups sheets into clusters by a surface-area-heuristic BVH over their bounding boxes
    /// (obvhs's PLOC builder): it merges what is small and close first, so a compact group of
    /// sheets (a chair of a thousand triangles, a speck of tiny ones) becomes one subtree
    /// and then one terminal cluster (see [`Tree::splittable`]). Median splits of the sheets'
    /// centroids, which the tree used before, cut such a group wherever the count fell, and
    /// its fragments, each unsplittable, exchanged light only through point estimates.
    fn cluster_tree(&mut self, mut sheets: Vec<Sheet>) -> u32 {
        if sheets.len() <= 1 {
            return self.clusters(&mut sheets);
        }
        let mesh = self.mesh;
        let origin = mesh
            .vertices
            .iter()
            .fold(DVec3::splat(f64::INFINITY), |lo, p| lo.min(*p));
        let boxes: Vec<Aabb> = sheets
            .iter()
            .map(|sheet| {
                let (lo, hi) = sheet
                    .elements
                    .iter()
                    .flat_map(|&e| mesh.elements[e as usize].corners())
                    .map(|v| mesh.vertices[v.0 as usize] - origin)
                    .fold(
                        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
                        |(lo, hi), p| (lo.min(p), hi.max(p)),
                    );
                Aabb::new(Vec3A::from(lo.as_vec3()), Vec3A::from(hi.as_vec3()))
            })
            .collect();
        let params = BvhBuildParams {
            max_prims_per_leaf: 1,
            ..BvhBuildParams::medium_build()
        };
        let mut build_time = std::time::Duration::ZERO;
        let bvh = build_bvh2(&boxes, params, &mut build_time);
        self.clusters_of_bvh(&bvh, 0, &mut sheets)
    }

    /// Our nodes for BVH node `index` and below, in preorder.
    fn clusters_of_bvh(&mut self, bvh: &Bvh2, index: usize, sheets: &mut [Sheet]) -> u32 {
        let node = &bvh.nodes[index];
        if node.is_leaf() {
            let first = node.first_index as usize;
            let ids = &bvh.primitive_indices[first..first + node.prim_count as usize];
            let mut group: Vec<Sheet> = ids
                .iter()
                .map(|&i| {
                    let sheet = &mut sheets[i as usize];
                    Sheet {
                        elements: std::mem::take(&mut sheet.elements),
                        centroid: sheet.centroid,
                    }
                })
                .collect();
            return self.clusters(&mut group);
        }
        let id = self.reserve(NodeKind::Cluster);
        let first = node.first_index as usize;
        let a = self.clusters_of_bvh(bvh, first, sheets);
        let b = self.clusters_of_bvh(bvh, first + 1, sheets);
        self.finish_inner(id, [a, b]);
        id
    }

    /// Groups sheets into clusters by median splits; a single sheet is its own planar tree.
    fn clusters(&mut self, sheets: &mut [Sheet]) -> u32 {
        if sheets.len() == 1 {
            let mut elements = std::mem::take(&mut sheets[0].elements);
            return self.planar(&mut elements);
        }
        let axis = longest_axis(sheets.iter().map(|s| s.centroid));
        let mid = sheets.len() / 2;
        sheets.select_nth_unstable_by(mid, |a, b| {
            a.centroid[axis]
                .total_cmp(&b.centroid[axis])
                .then(a.elements[0].cmp(&b.elements[0]))
        });
        let id = self.reserve(NodeKind::Cluster);
        let (left, right) = sheets.split_at_mut(mid);
        let a = self.clusters(left);
        let b = self.clusters(right);
        self.finish_inner(id, [a, b]);
        id
    }

    /// A binary tree of planar nodes over one sheet's elements.
    fn planar(&mut self, elements: &mut [u32]) -> u32 {
        if elements.len() == 1 {
            return self.leaf(elements[0]);
        }
        let mesh = self.mesh;
        let axis = longest_axis(elements.iter().map(|&e| mesh.elements[e as usize].centroid));
        let mid = elements.len() / 2;
        elements.select_nth_unstable_by(mid, |&a, &b| {
            let (ca, cb) = (
                mesh.elements[a as usize].centroid[axis],
                mesh.elements[b as usize].centroid[axis],
            );
            ca.total_cmp(&cb).then(a.cmp(&b))
        });
        let id = self.reserve(NodeKind::Planar);
        let (left, right) = elements.split_at_mut(mid);
        let a = self.planar(left);
        let b = self.planar(right);
        self.finish_inner(id, [a, b]);
        id
    }

    fn reserve(&mut self, kind: NodeKind) -> u32 {
        let start = self.leaf_order.len() as u32;
        self.nodes.push(Node {
            kind,
            children: [0; 2],
            leaves: start..start,
            area: 0.0,
            centroid: DVec3::ZERO,
            radius: 0.0,
            lo: DVec3::ZERO,
            hi: DVec3::ZERO,
            normal: DVec3::ZERO,
        });
        self.projected_area.push([0.0; 9]);
        self.facet_span.push((0, 0));
        self.nodes.len() as u32 - 1
    }

    fn leaf(&mut self, element: u32) -> u32 {
        let id = self.reserve(NodeKind::Leaf);
        let mesh = self.mesh;
        let e = &mesh.elements[element as usize];
        let (lo, hi) = e
            .corners()
            .iter()
            .map(|v| mesh.vertices[v.0 as usize])
            .fold(
                (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
                |(lo, hi), p| (lo.min(p), hi.max(p)),
            );
        let radius = e
            .corners()
            .iter()
            .map(|v| mesh.vertices[v.0 as usize].distance(e.centroid))
            .fold(0.0, f64::max);
        self.leaf_order.push(element);
        let node = &mut self.nodes[id as usize];
        node.leaves.end = node.leaves.start + 1;
        node.area = e.area;
        node.centroid = e.centroid;
        node.radius = radius;
        node.lo = lo;
        node.hi = hi;
        node.normal = e.normal;
        sh::add_clamped_cosine(&mut self.projected_area[id as usize], e.normal, e.area);
        id
    }

    /// A cluster's facets from its children's: a flat child is one facet, a cluster child
    /// brings its own; more than [`MAX_FACETS`] normals, or a child of too many, leave none.
    fn merge_facets(&mut self, id: u32, children: [u32; 2]) {
        let mut merged: Vec<Facet> = Vec::with_capacity(MAX_FACETS);
        for c in children {
            let child = &self.nodes[c as usize];
            let own;
            let list: &[Facet] = if child.kind == NodeKind::Cluster {
                let (start, len) = self.facet_span[c as usize];
                if len == 0 {
                    return;
                }
                &self.facets[start as usize..(start + len) as usize]
            } else {
                own = [Facet {
                    normal: child.normal,
                    area: child.area,
                }];
                &own
            };
            for f in list {
                match merged.iter().position(|m| same_normal(m.normal, f.normal)) {
                    Some(k) => merged[k].area += f.area,
                    None if merged.len() < MAX_FACETS => merged.push(*f),
                    None => return,
                }
            }
        }
        self.facet_span[id as usize] = (self.facets.len() as u32, merged.len() as u32);
        self.facets.extend(merged);
    }

    fn finish_inner(&mut self, id: u32, children: [u32; 2]) {
        let [a, b] = children.map(|c| self.nodes[c as usize].clone());
        let area = a.area + b.area;
        let centroid = (a.centroid * a.area + b.centroid * b.area) / area.max(f64::MIN_POSITIVE);
        let radius = (a.centroid.distance(centroid) + a.radius)
            .max(b.centroid.distance(centroid) + b.radius);
        let kind = self.nodes[id as usize].kind;
        let normal = if kind == NodeKind::Planar {
            (a.normal * a.area + b.normal * b.area).normalize_or_zero()
        } else {
            DVec3::ZERO
        };
        if kind == NodeKind::Cluster {
            self.merge_facets(id, children);
        }
        let mut projected = self.projected_area[children[0] as usize];
        sh::add(&mut projected, &self.projected_area[children[1] as usize]);
        self.projected_area[id as usize] = projected;
        let end = self.leaf_order.len() as u32;
        let node = &mut self.nodes[id as usize];
        node.children = children;
        node.leaves.end = end;
        node.area = area;
        node.centroid = centroid;
        node.radius = radius;
        node.lo = a.lo.min(b.lo);
        node.hi = a.hi.max(b.hi);
        node.normal = normal;
    }
}
