//! The dense element-to-element form-factor matrix.

use super::analytic::point_to_polygon;
use super::{Estimator, FormFactorOptions, FormFactorReport};
use crate::accel::Visibility;
use crate::error::{Error, Result};
use crate::mesh::points::PointTable;
use crate::mesh::sample::{QuadratureLevel, QuadraturePoint, quadrature, uniform_point};
use crate::mesh::{ElementId, Mesh};
use crate::progress::Monitor;
use crate::sampling::rng::{Pcg32, stratified_2d};
use crate::scene::Scene;
use glam::DVec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Dense n × n form factors, row-major in f32 (the solvers accumulate in f64).
#[derive(Clone, Debug)]
pub struct FormFactors {
    n: usize,
    data: Vec<f32>,
    /// What the stage that computed the matrix did.
    pub report: FormFactorReport,
}

impl FormFactors {
    /// Elements: the matrix is n × n.
    pub fn len(&self) -> usize {
        self.n
    }
    /// True for a matrix of no elements.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
    /// Row i: the fractions of the power leaving element i that reach each element j.
    pub fn row(&self, i: usize) -> &[f32] {
        &self.data[i * self.n..(i + 1) * self.n]
    }
    /// F_ij: the fraction of the power leaving element i that reaches element j.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        f64::from(self.data[i * self.n + j])
    }
    /// Builds a matrix from given rows (for tests and for users with their own factors).
    pub fn from_rows(rows: &[Vec<f64>]) -> Result<FormFactors> {
        let n = rows.len();
        if rows.iter().any(|r| r.len() != n) {
            return Err(Error::InvalidOption {
                problem: "the form-factor rows are not all of length n".into(),
                fix: "give a square matrix".into(),
            });
        }
        let data = rows.iter().flatten().map(|&v| v as f32).collect();
        let mut ff = FormFactors {
            n,
            data,
            report: empty_report("given", n),
        };
        ff.report_row_sums();
        Ok(ff)
    }

    fn report_row_sums(&mut self) {
        let sums: Vec<f64> = (0..self.n)
            .map(|i| self.row(i).iter().map(|&f| f64::from(f)).sum())
            .collect();
        let n = sums.len().max(1) as f64;
        self.report.row_sum_min = sums.iter().copied().fold(f64::INFINITY, f64::min);
        self.report.row_sum_max = sums.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        self.report.row_sum_mean = sums.iter().sum::<f64>() / n;
    }
}

fn empty_report(estimator: &'static str, n: usize) -> FormFactorReport {
    FormFactorReport {
        estimator,
        elements: n,
        seconds: 0.0,
        rays: 0,
        rays_per_second: 0.0,
        row_sum_min: 0.0,
        row_sum_max: 0.0,
        row_sum_mean: 0.0,
        reciprocity_error_max: 0.0,
        reciprocity_enforced: false,
        matrix_bytes: dense_matrix_bytes(n),
    }
}

/// Bytes the dense matrix for `n` elements needs.
pub fn dense_matrix_bytes(n: usize) -> u64 {
    (n as u64) * (n as u64) * 4
}

/// Computes every F_ij of the mesh, with visibility through `rays`.
pub fn compute_form_factors(
    scene: &Scene,
    mesh: &Mesh,
    rays: &dyn Visibility,
    options: &FormFactorOptions,
    monitor: Monitor<'_>,
) -> Result<FormFactors> {
    let start = Instant::now();
    let n = mesh.len();
    guard_memory(n)?;
    let emits: Vec<bool> = mesh
        .elements
        .iter()
        .map(|e| scene.material_of(e.surface).is_emitter())
        .collect();
    let polygons: Vec<([DVec3; 4], usize)> = (0..n)
        .map(|j| mesh.element_polygon(ElementId(j as u32)))
        .collect();
    let mean_area = mesh.elements.iter().map(|e| e.area).sum::<f64>() / n.max(1) as f64;
    let context = RowContext {
        mesh,
        points: PointTable::new(mesh),
        mean_area: mean_area.max(f64::MIN_POSITIVE),
        rays,
        options,
        emits: &emits,
        polygons: &polygons,
    };

    let mut data = vec![0f32; n * n];
    // Per row i, one bit per j: some visibility ray of pair (i, j) was blocked.
    let words = n.div_ceil(64).max(1);
    let mut blocked = vec![0u64; n * words];
    let ray_count = AtomicU64::new(0);
    monitor.progress.start("form factors", 2 * n as u64);
    data.par_chunks_mut(n.max(1))
        .zip(blocked.par_chunks_mut(words))
        .enumerate()
        .try_for_each(|(i, (row, bits))| -> Result<()> {
            monitor.check("form factors")?;
            let cast = context.row(i, row, bits);
            ray_count.fetch_add(cast, Ordering::Relaxed);
            monitor.progress.advance(1);
            Ok(())
        })?;
    // Second pass: pairs whose reverse pair found a blocker are estimated again, from rays of
    // their own stream, PARTLY_HIDDEN_RAYS times as many (see `RowContext::second_pass`).
    let reverse_blocked = |i: usize, j: usize| blocked[j * words + i / 64] >> (i % 64) & 1 == 1;
    data.par_chunks_mut(n.max(1))
        .enumerate()
        .try_for_each(|(i, row)| -> Result<()> {
            monitor.check("form factors")?;
            let cast = context.second_pass(i, row, |j| reverse_blocked(i, j));
            ray_count.fetch_add(cast, Ordering::Relaxed);
            monitor.progress.advance(1);
            Ok(())
        })?;
    monitor.progress.finish();

    let mut ff = FormFactors {
        n,
        data,
        report: empty_report(options.estimator.name(), n),
    };
    let areas: Vec<f64> = mesh.elements.iter().map(|e| e.area).collect();
    ff.report.reciprocity_error_max = reciprocity_error(&ff, &areas);
    if options.enforce_reciprocity {
        let sizes: Vec<f64> = mesh.elements.iter().map(|e| e.diameter).collect();
        enforce_reciprocity(&mut ff, &areas, &sizes);
        ff.report.reciprocity_enforced = true;
    }
    ff.report_row_sums();
    ff.report.rays = ray_count.into_inner();
    ff.report.seconds = start.elapsed().as_secs_f64();
    ff.report.rays_per_second = ff.report.rays as f64 / ff.report.seconds.max(1e-9);
    Ok(ff)
}

/// Refuses a matrix that would not fit in memory, before allocating it. Half of the memory
/// available is the limit: the rest of the pipeline and the rest of the machine need room,
/// and a matrix near that size already means hours of form factors.
fn guard_memory(n: usize) -> Result<()> {
    check_dense_fits(n, crate::memory::available_bytes())
}

/// Refuses a dense matrix for `n` elements that needs more than half of `available` bytes of
/// memory (`None`: unknown, allow).
pub fn check_dense_fits(n: usize, available: Option<u64>) -> Result<()> {
    crate::memory::refuse_beyond_half(
        || format!("the dense form-factor matrix for {n} elements"),
        dense_matrix_bytes(n),
        available,
        "use `solver=hierarchical` (or `solver=auto`, the default), which needs no dense \
         matrix, or ask for fewer elements (`elements`)",
    )
}

/// Kernel-evaluated candidate point pairs per visibility ray (see `contour_pair`), by the
/// pair's quadrature level: the bias of the resampled fraction grows with how much the kernel
/// varies over the pair, which is below a few per cent beyond 12 sizes (one candidate: the
/// area-uniform share is then as good) and largest for near and touching pairs, the fewest.
/// At 4 for every pair the high preset's darkest contact tile under the short block came out
/// 10.3 % dark against Mitsuba (tests/quality.rs bounds it at 10 %); with 16 for near pairs
/// it is within the bound, and far pairs, the most numerous, cost less than at 4.
const CANDIDATES: [usize; 3] = [1, 4, 16];

/// The most a large element multiplies its pairs' visibility rays by (see
/// `RowContext::rays_for`).
const LARGE_ELEMENT_RAYS: f64 = 16.0;

/// How many times its first-pass rays a pair gets in the second pass, when its reverse pair
/// found a blocker (see `RowContext::second_pass`): a quarter of the visibility variance
/// where shadows are, at the cost of the partly and wholly hidden pairs' rays.
const PARTLY_HIDDEN_RAYS: usize = 4;

/// Salt of the second pass's random streams: independent of the first pass's.
const SECOND_PASS: u64 = 0x5ec0_4d9a_55e5_f00d;

/// What every row computation reads.
struct RowContext<'a> {
    mesh: &'a Mesh,
    points: PointTable,
    /// The mean element area, m².
    mean_area: f64,
    rays: &'a dyn Visibility,
    options: &'a FormFactorOptions,
    emits: &'a [bool],
    polygons: &'a [([DVec3; 4], usize)],
}

/// Quadrature fine enough for a pair at this distance, relative to the larger element.
///
/// The centroid rule's relative error on a pair is about 0.15·(size/distance)² (measured on
/// opposed unit squares), so it is used only beyond 12 sizes, where that is below 0.1 %; the
/// degree-2 rule's error falls as (size/distance)⁴ and serves down to 2 sizes.
fn quadrature_level(distance: f64, size: f64) -> QuadratureLevel {
    if distance > 12.0 * size {
        QuadratureLevel::Centroid
    } else if distance > 2.0 * size {
        QuadratureLevel::Degree2
    } else {
        QuadratureLevel::Fine
    }
}

impl RowContext<'_> {
    /// Visibility rays for a pair whose unoccluded form factor is about `f`.
    ///
    /// Pairs with an emitter get the full emitter count: direct-light penumbrae are what the
    /// eye sees. Other pairs get rays in proportion to their share of the row: the variance a
    /// pair adds to B_i is F_ij² V(1 − V)/m, so m ∝ F_ij spends rays where they reduce the
    /// error; a pair at twice the mean form factor of the row or more gets the full count.
    /// Elements larger than the mean get that many times more, up to [`LARGE_ELEMENT_RAYS`]
    /// times: the power a pair carries is A_i F_ij B_j, so its error weighs on the
    /// solution's surfaces in proportion to A_i, and a large element's visibility varies
    /// more over it (a source meshed into two large elements and a hundred slivers, with a
    /// blocker close above, varied ±10 % from seed to seed at the plain count).
    fn rays_for(&self, i: usize, j: usize, f: f64) -> usize {
        let size = (self.mesh.elements[i].area / self.mean_area).clamp(1.0, LARGE_ELEMENT_RAYS);
        if self.emits[i] || self.emits[j] {
            return (f64::from(self.options.emitter_rays_per_pair.max(1)) * size).ceil() as usize;
        }
        let full = self.options.rays_per_pair.max(1) as f64;
        let mean_factor = 1.0 / self.polygons.len().max(1) as f64;
        ((full * f / (2.0 * mean_factor)).ceil().clamp(1.0, full) * size).ceil() as usize
    }

    /// True when element j lies wholly on or behind element i's plane, or i behind j's:
    /// then no light passes between them.
    fn cannot_exchange(&self, i: usize, j: usize) -> bool {
        let ei = &self.mesh.elements[i];
        let ej = &self.mesh.elements[j];
        // Relative to the pair's own sizes, not the scene's.
        let tolerance = 1e-9 * ei.diameter.max(ej.diameter);
        let behind = |plane: &crate::mesh::Element, poly: &([DVec3; 4], usize)| {
            poly.0[..poly.1]
                .iter()
                .all(|p| (*p - plane.centroid).dot(plane.normal) <= tolerance)
        };
        behind(ei, &self.polygons[j]) || behind(ej, &self.polygons[i])
    }

    /// Fills row i with the options' estimator, setting bit j of `blocked` where a visibility
    /// ray of pair (i, j) was blocked; returns the rays cast.
    fn row(&self, i: usize, row: &mut [f32], blocked: &mut [u64]) -> u64 {
        let mut scratch = ContourScratch::new(self.mesh, i, self.options.seed);
        for (j, out) in row.iter_mut().enumerate() {
            *out = 0.0;
            if j == i || self.cannot_exchange(i, j) {
                continue;
            }
            let (value, hidden) = self.pair(i, j, 1, &mut scratch);
            *out = value as f32;
            if hidden {
                blocked[j / 64] |= 1 << (j % 64);
            }
        }
        scratch.rays_cast
    }

    /// The second pass over row i: every pair (i, j) for which `again(j)` holds — its reverse
    /// pair (j, i) found a blocker, so it is likely partly hidden — is estimated anew from
    /// [`PARTLY_HIDDEN_RAYS`] times its rays, drawn from a stream of its own, and the first
    /// estimate is dropped. Returns the rays cast.
    ///
    /// Unbiased: whether a pair is estimated again depends only on the reverse pair's rays,
    /// which are independent of this pair's first and second rays, so each estimate kept is
    /// unbiased given the choice. Choosing by the pair's own first rays would not be: a pair
    /// kept when its few rays all arrived is kept where it looked lit (+5 % at V = 0.9 with 4
    /// rays). Wholly visible pairs, the most, cost nothing more; partly hidden ones, whose
    /// variance V(1 − V)/m the noise of occluded view factors comes from, get a quarter of it.
    fn second_pass(&self, i: usize, row: &mut [f32], again: impl Fn(usize) -> bool) -> u64 {
        let mut scratch = ContourScratch::new(self.mesh, i, self.options.seed ^ SECOND_PASS);
        for (j, out) in row.iter_mut().enumerate() {
            if *out == 0.0 && (j == i || self.cannot_exchange(i, j)) || !again(j) {
                continue;
            }
            // A stream of the pair's own, not the row's: whether one pair is estimated again
            // then changes no other pair's rays (a visibility ray that rounding flips, at
            // another scale or in another file format, flips one pair's choice, not a row's).
            scratch.rng = Pcg32::new(
                self.options.seed ^ SECOND_PASS,
                (i as u64) * (self.mesh.len() as u64) + j as u64,
            );
            *out = self.pair(i, j, PARTLY_HIDDEN_RAYS, &mut scratch).0 as f32;
        }
        scratch.rays_cast
    }

    /// F_ij by the options' estimator with `factor` times the usual rays, and whether a
    /// visibility ray was blocked.
    fn pair(&self, i: usize, j: usize, factor: usize, scratch: &mut ContourScratch) -> (f64, bool) {
        match self.options.estimator {
            Estimator::MonteCarlo if !self.is_near_pair(i, j) => {
                self.monte_carlo_pair(i, j, factor, scratch)
            }
            _ => self.contour_pair(i, j, factor, scratch),
        }
    }

    /// F_ij by the contour formula from quadrature points of i, times sampled visibility from
    /// `factor` times the usual rays; and whether a ray was blocked.
    fn contour_pair(
        &self,
        i: usize,
        j: usize,
        factor: usize,
        scratch: &mut ContourScratch,
    ) -> (f64, bool) {
        let rays_for = |unoccluded| factor * self.rays_for(i, j, unoccluded);
        let (unoccluded, value) = contour_pair(
            self.mesh,
            &self.points,
            self.rays,
            i,
            j,
            &self.polygons[j],
            rays_for,
            scratch,
        );
        (value, value < unoccluded)
    }

    fn clear_between(&self, x: DVec3, nx: DVec3, y: DVec3, ny: DVec3) -> bool {
        clear_between(self.mesh, self.rays, x, nx, y, ny)
    }

    /// True for pairs closer than the larger element's size. There the area-to-area kernel
    /// cos θ_i cos θ_j / (π r²) is nearly singular, and for touching elements its variance is
    /// unbounded: no number of Monte Carlo samples converges, so the Monte Carlo estimator
    /// hands such pairs to the contour formula.
    fn is_near_pair(&self, i: usize, j: usize) -> bool {
        let (ei, ej) = (&self.mesh.elements[i], &self.mesh.elements[j]);
        ei.centroid.distance(ej.centroid) < ei.diameter.max(ej.diameter)
    }

    /// F_ij by stratified area-to-area Monte Carlo from `factor` times the usual point pairs,
    /// and whether a ray was blocked. Not for near pairs (see [`Self::is_near_pair`]).
    fn monte_carlo_pair(
        &self,
        i: usize,
        j: usize,
        factor: usize,
        scratch: &mut ContourScratch,
    ) -> (f64, bool) {
        let mesh = self.mesh;
        let m = factor
            * self
                .rays_for(i, j, 0.0)
                .max(self.options.rays_per_pair as usize);
        let rng = &mut scratch.rng;
        stratified_2d(rng, m, &mut scratch.strata_i);
        stratified_2d(rng, m, &mut scratch.strata);
        // Pair the strata of i with a random permutation of the strata of j.
        for k in (1..scratch.strata.len()).rev() {
            let r = rng.below(k as u32 + 1) as usize;
            scratch.strata.swap(k, r);
        }
        let (mut sum, mut hidden) = (0.0, false);
        for (&(a1, a2), &(b1, b2)) in scratch.strata_i.iter().zip(&scratch.strata) {
            let (x, nx) = uniform_point(mesh, ElementId(i as u32), a1, a2);
            let (y, ny) = uniform_point(mesh, ElementId(j as u32), b1, b2);
            let d = y - x;
            let r2 = d.length_squared();
            if r2 <= 0.0 {
                continue;
            }
            let cos_x = nx.dot(d);
            let cos_y = -ny.dot(d);
            if cos_x <= 0.0 || cos_y <= 0.0 {
                continue;
            }
            scratch.rays_cast += 1;
            if self.clear_between(x, nx, y, ny) {
                // d is not normalised: cos θ_x cos θ_y / r² = (n_x·d)(−n_y·d) / r⁴.
                sum += cos_x * cos_y / (std::f64::consts::PI * r2 * r2);
            } else {
                hidden = true;
            }
        }
        let count = scratch.strata_i.len().max(1) as f64;
        (sum / count * mesh.elements[j].area, hidden)
    }
}

/// F_ij by the contour formula from quadrature points of i (in `scratch`, made for i) to the
/// polygon of j: (unoccluded, with visibility), the unoccluded value times the
/// kernel-weighted visible fraction from `rays_for(unoccluded F_ij)` rays (0 rays: counted as
/// visible). Shared by the dense matrix and the
/// hierarchy's element-to-element links.
#[allow(clippy::too_many_arguments)]
pub(crate) fn contour_pair(
    mesh: &Mesh,
    points: &PointTable,
    rays: &dyn Visibility,
    i: usize,
    j: usize,
    polygon: &([DVec3; 4], usize),
    rays_for: impl Fn(f64) -> usize,
    scratch: &mut ContourScratch,
) -> (f64, f64) {
    let (ei, ej) = (&mesh.elements[i], &mesh.elements[j]);
    let (poly, corners) = polygon;
    let poly = &poly[..*corners];
    let level = quadrature_level(
        ei.centroid.distance(ej.centroid),
        ei.diameter.max(ej.diameter),
    );
    scratch.build_rule(mesh, level);
    let rule = &scratch.rules[level as usize];
    let mut unoccluded = 0.0;
    for q in rule {
        // x must see j's front: behind its plane the contour would count its back.
        let value = if (q.position - ej.centroid).dot(ej.normal) > 0.0 {
            q.weight * point_to_polygon(q.position, q.normal, poly)
        } else {
            0.0
        };
        unoccluded += value;
    }
    if unoccluded <= 0.0 {
        return (0.0, 0.0);
    }
    // Visibility: the kernel-weighted fraction of the exchange that is not blocked,
    // V = ∫_i ∫_j k V dA dA / ∫_i ∫_j k dA dA with k = cos θ_x cos θ_y / r² (zero behind
    // either plane). `CANDIDATES[level]` × m stratified pairs of area-uniform points x of i and y
    // of j are drawn and their kernels evaluated (cheap: no ray); m of them are then picked
    // in proportion to k (systematic resampling) and only those cast a ray, so the share that
    // arrives estimates Σ k V / Σ k over all the candidates. It is exact wherever j is wholly
    // seen or wholly hidden, lies in [0, 1], and its bias (that of a ratio of sums over the
    // candidates) falls as 1/(CANDIDATES[level] · m).
    //
    // Measured on coaxial disks and squares with blockers (tests/occluded_view_factors.rs):
    // the share of arriving rays to area-uniform points weighs every point of j alike where
    // the light is weighted by k (a blocker before the middle of a large receiver, where k
    // peaks, was found only about half: +6 % on the occluded factor); rays from the contour's
    // few quadrature points sample visibility, which is not smooth over i, at a handful of
    // places; the kernel-weighted ratio over the m rays alone kept +1 to +2 % behind a
    // blocker larger than the source (most pairs get one or two rays, and one ray weighs
    // by area again); and the unbiased U − A_j/(π m) Σ k (1 − V) is not exact where j is
    // wholly hidden (light reached the floor beneath a box) and needs clamping at 0, which
    // biased it by +3 to +4 %.
    let m = rays_for(unoccluded);
    if m == 0 {
        return (unoccluded, unoccluded);
    }
    let candidates = m * CANDIDATES[level as usize];
    stratified_2d(&mut scratch.rng, candidates, &mut scratch.strata);
    stratified_2d(&mut scratch.rng, candidates, &mut scratch.strata_i);
    // Pair the strata of i with a random permutation of those of j.
    for k in (1..scratch.strata.len()).rev() {
        let r = scratch.rng.below(k as u32 + 1) as usize;
        scratch.strata.swap(k, r);
    }
    scratch.candidates.clear();
    let mut total_kernel = 0.0;
    for (&(a1, a2), &(b1, b2)) in scratch.strata_i.iter().zip(&scratch.strata) {
        let (x, nx) = points.sample(mesh, ElementId(i as u32), a1, a2);
        let (y, ny) = points.sample(mesh, ElementId(j as u32), b1, b2);
        let kernel = super::analytic::kernel(x, nx, y, ny);
        if kernel > 0.0 {
            total_kernel += kernel;
            scratch.candidates.push((total_kernel, x, nx, y, ny));
        }
    }
    if total_kernel <= 0.0 {
        // No pair of points faced each other although the contour sees j: the part in
        // front is too small for the candidates to find, and too small to shade.
        return (unoccluded, unoccluded);
    }
    let offset = scratch.rng.next_f64();
    let (mut seen, mut next) = (0usize, 0usize);
    for s in 0..m {
        let target = (s as f64 + offset) / m as f64 * total_kernel;
        while next + 1 < scratch.candidates.len() && scratch.candidates[next].0 < target {
            next += 1;
        }
        let (_, x, nx, y, ny) = scratch.candidates[next];
        scratch.rays_cast += 1;
        if clear_between(mesh, rays, x, nx, y, ny) {
            seen += 1;
        }
    }
    (unoccluded, unoccluded * seen as f64 / m as f64)
}

/// True when nothing blocks the segment between two surface points. Both ends are lifted
/// off their surfaces along the normals first, so the ray never starts inside the flat
/// BVH boxes of its own surface: that alone halves traversal work between walls.
pub(crate) fn clear_between(
    mesh: &Mesh,
    rays: &dyn Visibility,
    x: DVec3,
    nx: DVec3,
    y: DVec3,
    ny: DVec3,
) -> bool {
    crate::accel::segment_clear_lifted(rays, mesh.lift_frame(), x, nx, y, ny)
}

/// Per-row state of the contour estimator: element i's quadrature rules (each made when a
/// pair first needs it), its random stream, and buffers reused across the row.
pub(crate) struct ContourScratch {
    element: usize,
    rules: [Vec<QuadraturePoint>; 3],
    built: [bool; 3],
    rng: Pcg32,
    strata: Vec<(f64, f64)>,
    strata_i: Vec<(f64, f64)>,
    /// Candidate pairs (cumulative kernel, x, n_x, y, n_y) for the visibility rays.
    candidates: Vec<(f64, DVec3, DVec3, DVec3, DVec3)>,
    pub(crate) rays_cast: u64,
}

impl ContourScratch {
    pub(crate) fn new(_mesh: &Mesh, i: usize, seed: u64) -> ContourScratch {
        ContourScratch {
            element: i,
            rules: Default::default(),
            built: [false; 3],
            rng: Pcg32::new(seed, i as u64),
            strata: Vec::new(),
            strata_i: Vec::new(),
            candidates: Vec::new(),
            rays_cast: 0,
        }
    }

    /// A scratch for element 0 with seed 0, to be [`ContourScratch::reset`] before use.
    pub(crate) fn empty() -> ContourScratch {
        ContourScratch {
            element: 0,
            rules: Default::default(),
            built: [false; 3],
            rng: Pcg32::new(0, 0),
            strata: Vec::new(),
            strata_i: Vec::new(),
            candidates: Vec::new(),
            rays_cast: 0,
        }
    }

    /// Makes this scratch the one [`ContourScratch::new`] would give for element i and
    /// `seed`, keeping its buffers.
    pub(crate) fn reset(&mut self, i: usize, seed: u64) {
        self.element = i;
        self.built = [false; 3];
        self.rng = Pcg32::new(seed, i as u64);
        self.rays_cast = 0;
    }

    fn build_rule(&mut self, mesh: &Mesh, level: QuadratureLevel) {
        let k = level as usize;
        if !self.built[k] {
            quadrature(
                mesh,
                ElementId(self.element as u32),
                level,
                &mut self.rules[k],
            );
            self.built[k] = true;
        }
    }
}

/// Largest relative reciprocity mismatch over pairs with a noticeable form factor.
fn reciprocity_error(ff: &FormFactors, areas: &[f64]) -> f64 {
    (0..ff.n)
        .into_par_iter()
        .map(|i| {
            let mut worst: f64 = 0.0;
            for j in (i + 1)..ff.n {
                let (fij, fji) = (ff.get(i, j), ff.get(j, i));
                if fij > 1e-4 || fji > 1e-4 {
                    let (a, b) = (areas[i] * fij, areas[j] * fji);
                    worst = worst.max((a - b).abs() / (a + b));
                }
            }
            worst
        })
        .reduce(|| 0.0, f64::max)
}

/// Replaces A_i F_ij and A_j F_ji by one weighted mean, in cache-friendly tiles.
///
/// The contour formula is exact over the element seen; the error of F_ij comes from the
/// quadrature over element i and grows with its size as size², so an estimate's weight is
/// size⁻⁴ (inverse-variance weighting): the smaller element's estimate dominates, and
/// same-size pairs are averaged, which also halves their visibility noise.
fn enforce_reciprocity(ff: &mut FormFactors, areas: &[f64], sizes: &[f64]) {
    const TILE: usize = 64;
    let n = ff.n;
    for bi in (0..n).step_by(TILE) {
        for bj in (bi..n).step_by(TILE) {
            for i in bi..(bi + TILE).min(n) {
                for j in bj.max(i + 1)..(bj + TILE).min(n) {
                    // Weights size⁻⁴ as a ratio, which cannot overflow for any pair of sizes
                    // a scene can hold.
                    let (wi, wj) = (1.0, (sizes[i] / sizes[j]).powi(4).min(1e300));
                    let g =
                        (wi * areas[i] * ff.get(i, j) + wj * areas[j] * ff.get(j, i)) / (wi + wj);
                    ff.data[i * n + j] = (g / areas[i]) as f32;
                    ff.data[j * n + i] = (g / areas[j]) as f32;
                }
            }
        }
    }
}
