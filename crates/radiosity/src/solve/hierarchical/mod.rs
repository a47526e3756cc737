//! Hierarchical radiosity with clustering: light exchanged between pieces of the scene at the
//! coarsest level that keeps the error of each exchange below a threshold (Hanrahan, Salzman
//! & Aupperle 1991), with clusters of surfaces above the surfaces so that a scene of many
//! small polygons does not start from links between every pair of them (Smits, Arvo &
//! Greenberg 1994; Sillion 1995).
//!
//! The mesh's elements are the leaves (so shading and rendering read the solution as they
//! read a dense solve's). Where even the leaf links miss the link error, the elements are too
//! coarse: the solve reports by how much ([`HierarchicalSolution::subdivision_excess`]), and
//! the pipeline splits those elements conformingly and solves the finer mesh again
//! ([`HierarchicalOptions::subdivision_rounds`]), which is Hanrahan, Salzman & Aupperle's
//! subdivision below the input surfaces, done between solves so that the result is a mesh
//! like any other. Each pass re-examines every link against the current radiosities
//! and splits those whose uncertain part is too large a share of their receiver's
//! irradiance (see `link`); between passes the system is iterated:
//! each node gathers over its links (Jacobi), then push-pull hands gathered irradiance down
//! to the leaves, where B = E + ρ·G, and pulls area-weighted means back up. The solve ends
//! when a pass splits nothing and the iteration has converged.
//!
//! Every random choice is seeded by the pair it belongs to and parallel work is joined in a
//! fixed order, so the same seed gives bit-identical results on any number of threads.

mod conserve;
mod iterate;
mod link;
mod sh;
mod shaft;
mod tree;

use crate::accel::Visibility;
use crate::error::{Error, Result};
use crate::mesh::Mesh;
use crate::progress::Monitor;
use crate::scene::Scene;
use crate::solve::{SolveOptions, SolveReport};
use link::{Link, Linker, Links};
use rayon::prelude::*;
use std::time::Instant;
use tree::Tree;

/// Receivers gathering less than this fraction of the typical irradiance count as dark: their
/// links are judged as if they gathered that much.
const DARK_FRACTION: f64 = 0.01;

/// Peak bytes per leaf element of a hierarchical solve, mesh and BVH included, with room to
/// spare: measured 3.6 kB per leaf on the Cornell box at 100 k leaves (360 MB) and on the
/// conference room at 265 k (0.95 GB).
pub const BYTES_PER_ELEMENT: u64 = 4096;

/// Refuses a hierarchical solve of `elements` leaves that would not fit in half of the
/// memory available (`None`: unknown, allowed).
pub fn check_fits(elements: usize, available: Option<u64>) -> Result<()> {
    crate::memory::refuse_beyond_half(
        || format!("the mesh and hierarchy of {elements} elements"),
        (elements as u64).saturating_mul(BYTES_PER_ELEMENT),
        available,
        "ask for fewer elements (`elements`), or run on a machine with more memory",
    )
}

/// Settings of the hierarchical solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HierarchicalOptions {
    /// A link is refined while the uncertain part of what it carries (its B·F times the
    /// relative error of its factor) exceeds this fraction of the irradiance its receiver
    /// gathers; smaller is more accurate and makes more links.
    pub link_error: f64,
    /// Visibility rays for a link above the leaves.
    pub link_rays: u32,
    /// Visibility rays for a link between two leaf elements (the contour estimator's).
    pub leaf_rays: u32,
    /// Visibility rays for a leaf link with an emitter: direct-light penumbrae are what the
    /// eye sees.
    pub emitter_rays: u32,
    /// The most refinement passes.
    pub max_refinements: usize,
    /// Rounds of subdivision below the mesh (Hanrahan, Salzman & Aupperle 1991): after a
    /// solve, the elements whose links exceed the link error even at the leaves
    /// ([`HierarchicalSolution::subdivision_excess`]) are split conformingly and the finer
    /// mesh is solved again, once per round. Elements are not split below the smallest area
    /// of [`crate::solve::adaptive::RefineOptions::smallest_area`]. 0: the mesh's elements stay
    /// the leaves.
    pub subdivision_rounds: u32,
    /// Subdivision stops adding elements at this many times the first mesh's elements
    /// (the most condemned elements are split first): each level can quadruple what it
    /// touches, and a scene lit by many small lights would condemn most of its floor.
    pub max_subdivision_growth: f64,
}

impl Default for HierarchicalOptions {
    fn default() -> Self {
        HierarchicalOptions {
            link_error: 1e-2,
            link_rays: 6,
            leaf_rays: 4,
            emitter_rays: 16,
            max_refinements: 12,
            subdivision_rounds: 1,
            max_subdivision_growth: 2.0,
        }
    }
}

impl HierarchicalOptions {
    /// Refuses a link error outside (0, 1), more subdivision rounds than
    /// [`MAX_REFINE_LEVELS`](crate::solve::adaptive::MAX_REFINE_LEVELS), a subdivision growth
    /// below 1 or above 1e6, and ray counts outside 1..=
    /// [`MAX_RAYS_PER_PAIR`](crate::formfactor::MAX_RAYS_PER_PAIR).
    pub fn validate(&self) -> Result<()> {
        if !(self.link_error > 0.0 && self.link_error < 1.0) {
            return Err(Error::InvalidOption {
                problem: format!("the link error {} is outside (0, 1)", self.link_error),
                fix: "give a relative error such as 0.01 (`link_error`)".into(),
            });
        }
        if self.subdivision_rounds > crate::solve::adaptive::MAX_REFINE_LEVELS
            || !(self.max_subdivision_growth >= 1.0 && self.max_subdivision_growth <= 1e6)
        {
            return Err(Error::InvalidOption {
                problem: format!(
                    "{} subdivision rounds below the mesh, growing it at most {}-fold",
                    self.subdivision_rounds, self.max_subdivision_growth
                ),
                fix: format!(
                    "give at most {} rounds and a growth of at least 1",
                    crate::solve::adaptive::MAX_REFINE_LEVELS
                ),
            });
        }
        for (name, value) in [
            ("link rays", self.link_rays),
            ("leaf rays", self.leaf_rays),
            ("emitter rays", self.emitter_rays),
        ] {
            if value == 0 || value > crate::formfactor::MAX_RAYS_PER_PAIR {
                return Err(Error::InvalidOption {
                    problem: format!(
                        "{name} {value} is outside 1..={}",
                        crate::formfactor::MAX_RAYS_PER_PAIR
                    ),
                    fix: "ask for between 1 and a few hundred rays".into(),
                });
            }
        }
        Ok(())
    }
}

/// What the hierarchical solve built and cast.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HierarchyReport {
    /// Leaf nodes: the elements of the final mesh.
    pub leaves: usize,
    /// Nodes of the hierarchy: leaves, pieces of flat surfaces and clusters.
    pub nodes: usize,
    /// Cluster nodes: groups of elements of several sheets, facing in different directions.
    pub clusters: usize,
    /// Links of the final hierarchy.
    pub links: usize,
    /// Links between two leaf elements.
    pub leaf_links: usize,
    /// Links with a cluster at one end or both.
    pub cluster_links: usize,
    /// Refinement passes that split at least one link, after the initial linking.
    pub refinement_passes: usize,
    /// Visibility rays cast while linking.
    pub rays: u64,
    /// Visibility rays per second of the linking's wall time.
    pub rays_per_second: f64,
    /// Wall time spent linking (form factors and visibility), seconds.
    pub link_seconds: f64,
    /// Wall time spent gathering and pushing-pulling, seconds.
    pub iterate_seconds: f64,
    /// Bytes held by the links.
    pub link_bytes: u64,
    /// The link error asked for ([`HierarchicalOptions::link_error`]).
    pub link_error: f64,
    /// Clusters no larger than the coarsest element, which are never split (the outermost
    /// ones), and the fraction of the scene's area under them: light that the elements of
    /// one such cluster exchange among themselves is not computed.
    pub terminal_clusters: usize,
    /// Fraction of the scene's area under the terminal clusters (see `terminal_clusters`).
    pub terminal_area_fraction: f64,
    /// The largest share of an element's power that the final links return to it as
    /// reflected power, before the senders' scales (see `conserve`): above 1, the iteration
    /// could gain power.
    pub max_power_share: f64,
    /// Senders whose links were scaled down so that no element gives away more than it has.
    pub capped_senders: usize,
    /// Elements of the mesh before subdivision below it, and the rounds that split some
    /// (`leaves` is the final count).
    pub first_leaves: usize,
    /// Rounds of subdivision below the mesh that split some elements (see `first_leaves`).
    pub subdivision_rounds: usize,
}

/// The hierarchical solution, per mesh element.
pub struct HierarchicalSolution {
    /// B per element, W/m².
    pub radiosity: Vec<[f64; 3]>,
    /// Gathered irradiance G per element (B = E + ρ G), W/m².
    pub irradiance: Vec<[f64; 3]>,
    /// Per element, how far the worst link into it exceeds what it allows if it cannot be
    /// split (`Linker::leaf_excess`): above 1, the element is too coarse for the link error
    /// and the pipeline subdivides it (see [`HierarchicalOptions::subdivision_rounds`]).
    pub subdivision_excess: Vec<f64>,
    /// What the solve did.
    pub report: SolveReport,
    /// What the hierarchy built and cast.
    pub hierarchy: HierarchyReport,
    /// The final links, to gather other emissions over ([`FinalLinks::solve_emission`]).
    pub links: FinalLinks,
}

/// The links of a finished hierarchical solve with the tree they join: the hierarchy's
/// counterpart of the dense matrix, so that other emissions over the same geometry (light
/// groups) are solved by iteration alone, linear in the emission because the links stay.
pub struct FinalLinks {
    tree: Tree,
    rows: LinkRows,
    sender_scales: Vec<f64>,
    reflectance: Vec<[f64; 3]>,
}

impl FinalLinks {
    /// Radiosity per element with `emission` (per element, W/m²) in place of the scene's,
    /// over the same links, iterated to `solve.tolerance`.
    pub fn solve_emission(
        &self,
        emission: &[[f64; 3]],
        solve: &SolveOptions,
        monitor: Monitor<'_>,
    ) -> Result<(Vec<[f64; 3]>, usize)> {
        let mut state = iterate::State::new(&self.tree, emission, &self.reflectance);
        state.set_sender_scales(self.sender_scales.clone());
        let mut sweeps = 0;
        iterate_to_tolerance(
            &mut state,
            &self.tree,
            &self.rows,
            solve,
            &mut sweeps,
            &mut Vec::new(),
            monitor,
        )?;
        Ok((state.per_element(&self.tree).0, sweeps))
    }
}

/// Sweeps until the relative residual is at most the tolerance; refused (not converged) at
/// the sweep limit or on a non-finite residual. `sweeps` and `history` count on from what
/// they hold.
fn iterate_to_tolerance(
    state: &mut iterate::State,
    tree: &Tree,
    rows: &LinkRows,
    solve: &SolveOptions,
    sweeps: &mut usize,
    history: &mut Vec<f64>,
    monitor: Monitor<'_>,
) -> Result<()> {
    loop {
        monitor.check("hierarchical solve")?;
        let residual = state.sweep(tree, rows);
        *sweeps += 1;
        history.push(residual);
        if residual.is_finite() && residual <= solve.tolerance {
            return Ok(());
        }
        if *sweeps >= solve.max_iterations || !residual.is_finite() {
            return Err(Error::NotConverged {
                solver: "hierarchical",
                iterations: *sweeps,
                residual,
                tolerance: solve.tolerance,
            });
        }
    }
}

/// Links grouped by receiver (compressed rows).
pub(crate) struct LinkRows {
    offsets: Vec<u32>,
    links: Vec<Link>,
}

impl LinkRows {
    /// Groups the (receiver, link) pairs of `parts`, taken in order, by receiver, keeping
    /// their order within a receiver. Each part is freed once placed, so that the pairs and
    /// the rows are not all held at once.
    fn new(nodes: usize, parts: Vec<Links>) -> LinkRows {
        let mut offsets = vec![0u32; nodes + 1];
        for part in &parts {
            for (p, _) in &part.links {
                offsets[*p as usize + 1] += 1;
            }
        }
        for k in 0..nodes {
            offsets[k + 1] += offsets[k];
        }
        let mut next = offsets.clone();
        let mut links = vec![
            Link {
                sender: 0,
                factor: 0.0,
                visible: link::Visible::Partial,
            };
            offsets[nodes] as usize
        ];
        for part in parts {
            for (p, l) in part.links {
                let slot = &mut next[p as usize];
                links[*slot as usize] = l;
                *slot += 1;
            }
        }
        LinkRows { offsets, links }
    }

    fn row(&self, p: usize) -> &[Link] {
        &self.links[self.offsets[p] as usize..self.offsets[p + 1] as usize]
    }
}

/// Solves the scene hierarchically over the leaves of `mesh`, with visibility through `rays`.
pub fn solve_hierarchical(
    scene: &Scene,
    mesh: &Mesh,
    rays: &dyn Visibility,
    options: &HierarchicalOptions,
    solve: &SolveOptions,
    seed: u64,
    monitor: Monitor<'_>,
) -> Result<HierarchicalSolution> {
    solve_hierarchical_lit(scene, mesh, rays, &[], options, solve, seed, monitor)
}

/// [`solve_hierarchical`] with the elements' direct irradiance `direct` from lights that are
/// not surfaces (W/m², [`crate::sources::element_direct`]; empty for none) reflected into
/// the source term, E + ρ·H.
#[allow(clippy::too_many_arguments)]
pub fn solve_hierarchical_lit(
    scene: &Scene,
    mesh: &Mesh,
    rays: &dyn Visibility,
    direct: &[[f64; 3]],
    options: &HierarchicalOptions,
    solve: &SolveOptions,
    seed: u64,
    monitor: Monitor<'_>,
) -> Result<HierarchicalSolution> {
    options.validate()?;
    scene.require_emitter()?;
    let start = Instant::now();
    let tree = Tree::build(mesh);
    let reflectance = crate::mesh::reflectance::element_reflectances(scene, mesh);
    let mut emission = crate::mesh::reflectance::element_emissions(scene, mesh);
    // Which elements get the emitter rays on their links: the surfaces that emit, not every
    // element the lights reach (under a sky that would be nearly all of them).
    let emits: Vec<bool> = emission
        .iter()
        .map(|e| e.iter().any(|&c| c > 0.0))
        .collect();
    crate::solve::add_reflected_direct(&mut emission, &reflectance, direct);
    let linker = Linker {
        mesh,
        tree: &tree,
        rays,
        polygons: (0..mesh.len())
            .map(|j| mesh.element_polygon(crate::mesh::ElementId(j as u32)))
            .collect(),
        emits,
        link_rays: options.link_rays as usize,
        leaf_rays: options.leaf_rays as usize,
        emitter_rays: options.emitter_rays as usize,
        seed,
        shafts: rays.blockers().and_then(|blockers| {
            let points: Vec<glam::DVec3> = scene
                .surfaces
                .iter()
                .flat_map(|s| s.polygon.points.iter().copied())
                .collect();
            shaft::Shafts::new(&tree, mesh, blockers, &points)
        }),
        points: crate::mesh::points::PointTable::new(mesh),
    };
    let mut state = iterate::State::new(&tree, &emission, &reflectance);
    let node_rho = conserve::node_reflectances(&tree, &reflectance);
    let emitted: f64 = mesh
        .elements
        .iter()
        .zip(&emission)
        .map(|(e, em)| e.area * em.iter().copied().fold(0.0, f64::max))
        .sum();
    // The irradiance an average surface would get from the emitted power alone: the
    // reference for the first linking, before any irradiance is known, and (a hundredth of
    // it) the floor below which a receiver counts as dark.
    let total_area: f64 = mesh.elements.iter().map(|e| e.area).sum();
    let typical_irradiance = emitted / total_area.max(f64::MIN_POSITIVE);

    let mut link_seconds = 0.0;
    let mut iterate_seconds = 0.0;
    let mut rays_cast = 0u64;
    let mut history = Vec::new();
    let mut sweeps = 0usize;
    let mut refinement_passes = 0usize;
    let mut rows: Option<LinkRows> = None;
    let mut cap = conserve::CapReport::default();
    let mut final_scales = Vec::new();
    monitor
        .progress
        .start("hierarchical solve", options.max_refinements as u64 + 1);
    for pass in 0..=options.max_refinements {
        monitor.check("hierarchical solve")?;
        let t = Instant::now();
        let budget = budget(&state, &tree, options, typical_irradiance, pass == 0);
        let (parts, refined, cast) = match &rows {
            None => {
                let mut out = Links::default();
                linker.refine(tree.root, tree.root, &budget, &mut out);
                let rays = out.rays;
                (vec![out], 1, rays)
            }
            Some(rows) => revisit(&linker, rows, &budget),
        };
        rays_cast += cast;
        if pass > 0 && refined == 0 {
            link_seconds += t.elapsed().as_secs_f64();
            break;
        }
        if pass > 0 {
            refinement_passes += 1;
        }
        // The old rows go before the new ones are made.
        drop(rows.take());
        let new_rows = LinkRows::new(tree.nodes.len(), parts);
        let (scales, caps) = conserve::sender_scales(&tree, &new_rows, &node_rho);
        final_scales.clone_from(&scales);
        state.set_sender_scales(scales);
        cap = caps;
        rows = Some(new_rows);
        link_seconds += t.elapsed().as_secs_f64();

        let t = Instant::now();
        let Some(current) = rows.as_ref() else {
            break;
        };
        iterate_to_tolerance(
            &mut state,
            &tree,
            current,
            solve,
            &mut sweeps,
            &mut history,
            monitor,
        )?;
        iterate_seconds += t.elapsed().as_secs_f64();
        monitor.progress.advance(1);
    }
    monitor.progress.finish();

    let rows = rows.unwrap_or(LinkRows {
        offsets: vec![0; tree.nodes.len() + 1],
        links: Vec::new(),
    });
    let hierarchy = report(
        &tree,
        &rows,
        options,
        refinement_passes,
        rays_cast,
        link_seconds,
        iterate_seconds,
        cap,
    );
    let (radiosity, irradiance) = state.per_element(&tree);
    let subdivision_excess = leaf_excess(
        &linker,
        &rows,
        &budget(&state, &tree, options, typical_irradiance, false),
        &radiosity,
    );
    let residual = history.last().copied().unwrap_or(0.0);
    Ok(HierarchicalSolution {
        radiosity,
        irradiance,
        subdivision_excess,
        report: SolveReport {
            solver: "hierarchical",
            iterations: sweeps,
            residual,
            residual_history: history,
            seconds: start.elapsed().as_secs_f64(),
            tolerance: solve.tolerance,
            // The hierarchy's own bound is in its report (`hierarchical::conserve`).
            power_bound: None,
        },
        hierarchy,
        links: FinalLinks {
            tree,
            rows,
            sender_scales: final_scales,
            reflectance,
        },
    })
}

/// What the oracle weighs links against, from the current radiosities (or, for the first
/// linking, when nothing is known yet, the typical irradiance).
fn budget(
    state: &iterate::State,
    tree: &Tree,
    options: &HierarchicalOptions,
    typical_irradiance: f64,
    first: bool,
) -> link::Budget {
    let (b_max, b_min) = state.node_b_range(tree);
    link::Budget {
        b_max,
        b_min,
        allowed_irradiance: state
            .node_g_max(tree)
            .into_iter()
            .map(|g| {
                let g = if first { typical_irradiance } else { g };
                options.link_error * g.max(DARK_FRACTION * typical_irradiance)
            })
            .collect(),
    }
}

/// Per element, the largest [`Linker::leaf_excess`] of the links into its leaf (as
/// receiver) and out of it (as sender).
fn leaf_excess(
    linker: &Linker<'_>,
    rows: &LinkRows,
    budget: &link::Budget,
    radiosity: &[[f64; 3]],
) -> Vec<f64> {
    let tree = linker.tree;
    let sender_spread: Vec<f64> = crate::solve::adaptive::neighbour_spread(linker.mesh, radiosity)
        .into_iter()
        .map(|d| 0.5 * d)
        .collect();
    let mut excess = vec![0.0f64; linker.mesh.len()];
    for (p, node) in tree.nodes.iter().enumerate() {
        if !node.is_leaf() {
            continue;
        }
        let i = node.element(tree).0 as usize;
        for link in rows.row(p) {
            let (receiver, sender) = linker.leaf_excess(p as u32, link, budget, &sender_spread);
            excess[i] = excess[i].max(receiver);
            let q = tree.node(link.sender);
            if q.is_leaf() {
                let j = q.element(tree).0 as usize;
                excess[j] = excess[j].max(sender);
            }
        }
    }
    excess
}

/// Receivers re-examined together: one output buffer per this many rows.
const REVISIT_ROWS: usize = 256;

/// Re-examines every link in parallel; returns the new (receiver, link) pairs in a fixed
/// order (in parts of [`REVISIT_ROWS`] receivers), how many links were refined and the rays
/// cast.
fn revisit(
    linker: &Linker<'_>,
    rows: &LinkRows,
    budget: &link::Budget,
) -> (Vec<Links>, usize, u64) {
    let nodes = rows.offsets.len() - 1;
    let parts: Vec<(Links, usize)> = (0..nodes.div_ceil(REVISIT_ROWS))
        .into_par_iter()
        .map(|chunk| {
            let mut out = Links::default();
            let mut refined = 0;
            for p in chunk * REVISIT_ROWS..((chunk + 1) * REVISIT_ROWS).min(nodes) {
                for link in rows.row(p) {
                    if linker.revisit(p as u32, *link, budget, &mut out) {
                        refined += 1;
                    }
                }
            }
            out.links.shrink_to_fit();
            (out, refined)
        })
        .collect();
    let (mut refined, mut rays) = (0, 0);
    let mut links = Vec::with_capacity(parts.len());
    for (out, r) in parts {
        refined += r;
        rays += out.rays;
        links.push(out);
    }
    (links, refined, rays)
}

#[allow(clippy::too_many_arguments)]
fn report(
    tree: &Tree,
    rows: &LinkRows,
    options: &HierarchicalOptions,
    refinement_passes: usize,
    rays: u64,
    link_seconds: f64,
    iterate_seconds: f64,
    cap: conserve::CapReport,
) -> HierarchyReport {
    use tree::NodeKind;
    let (mut leaf_links, mut cluster_links) = (0, 0);
    for (p, node) in tree.nodes.iter().enumerate() {
        for link in rows.row(p) {
            let sender = tree.node(link.sender);
            if node.is_leaf() && sender.is_leaf() {
                leaf_links += 1;
            }
            if node.kind == NodeKind::Cluster || sender.kind == NodeKind::Cluster {
                cluster_links += 1;
            }
        }
    }
    let (terminal_clusters, terminal_area_fraction) = tree.terminal_clusters();
    HierarchyReport {
        first_leaves: tree.leaf_order.len(),
        subdivision_rounds: 0,
        max_power_share: cap.max_share,
        capped_senders: cap.capped_senders,
        terminal_clusters,
        terminal_area_fraction,
        leaves: tree.leaf_order.len(),
        nodes: tree.nodes.len(),
        clusters: tree
            .nodes
            .iter()
            .filter(|n| n.kind == NodeKind::Cluster)
            .count(),
        links: rows.links.len(),
        leaf_links,
        cluster_links,
        refinement_passes,
        rays,
        rays_per_second: rays as f64 / link_seconds.max(1e-9),
        link_seconds,
        iterate_seconds,
        link_bytes: (rows.links.len() * std::mem::size_of::<Link>()
            + rows.offsets.len() * std::mem::size_of::<u32>()) as u64,
        link_error: options.link_error,
    }
}
