//! The dense element-to-element form-factor matrix.

use super::analytic::point_to_polygon;
use super::{Estimator, FormFactorOptions, FormFactorReport};
use crate::accel::RayQuery;
use crate::error::{Error, Result};
use crate::mesh::sample::{QuadratureLevel, QuadraturePoint, quadrature, uniform_point};
use crate::mesh::{ElementId, Mesh};
use crate::progress::Monitor;
use crate::rng::{Pcg32, stratified_2d};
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
    pub report: FormFactorReport,
}

impl FormFactors {
    pub fn len(&self) -> usize {
        self.n
    }
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
    /// Row i: the fractions of the power leaving element i that reach each element j.
    pub fn row(&self, i: usize) -> &[f32] {
        &self.data[i * self.n..(i + 1) * self.n]
    }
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
        matrix_bytes: (n * n * 4) as u64,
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
    rays: &dyn RayQuery,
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
    let context = RowContext {
        mesh,
        rays,
        options,
        emits: &emits,
        polygons: &polygons,
    };

    let mut data = vec![0f32; n * n];
    let ray_count = AtomicU64::new(0);
    monitor.progress.start("form factors", n as u64);
    data.par_chunks_mut(n.max(1))
        .enumerate()
        .try_for_each(|(i, row)| -> Result<()> {
            monitor.check("form factors")?;
            let cast = match options.estimator {
                Estimator::Contour => context.contour_row(i, row),
                Estimator::MonteCarlo => context.monte_carlo_row(i, row),
            };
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
        enforce_reciprocity(&mut ff, &areas);
        ff.report.reciprocity_enforced = true;
    }
    ff.report_row_sums();
    ff.report.rays = ray_count.into_inner();
    ff.report.seconds = start.elapsed().as_secs_f64();
    ff.report.rays_per_second = ff.report.rays as f64 / ff.report.seconds.max(1e-9);
    Ok(ff)
}

/// Refuses a matrix that would not fit in memory, before allocating it.
fn guard_memory(n: usize) -> Result<()> {
    let needed = dense_matrix_bytes(n);
    if let Some(available) = crate::memory::available_bytes()
        && needed > available
    {
        return Err(Error::OutOfMemory {
            what: format!("the dense form-factor matrix for {n} elements"),
            needed_bytes: needed,
            available_bytes: available,
            fix: "ask for fewer elements (--elements)".into(),
        });
    }
    Ok(())
}

/// What every row computation reads.
struct RowContext<'a> {
    mesh: &'a Mesh,
    rays: &'a dyn RayQuery,
    options: &'a FormFactorOptions,
    emits: &'a [bool],
    polygons: &'a [([DVec3; 4], usize)],
}

/// Quadrature fine enough for a pair at this distance, relative to the larger element.
fn quadrature_level(distance: f64, size: f64) -> QuadratureLevel {
    if distance > 4.0 * size {
        QuadratureLevel::Centroid
    } else if distance > 1.5 * size {
        QuadratureLevel::Degree2
    } else {
        QuadratureLevel::Fine
    }
}

impl RowContext<'_> {
    fn rays_for(&self, i: usize, j: usize) -> u32 {
        if self.emits[i] || self.emits[j] {
            self.options.emitter_rays_per_pair.max(1)
        } else {
            self.options.rays_per_pair.max(1)
        }
    }

    /// True when element j lies wholly on or behind element i's plane, or i behind j's:
    /// then no light passes between them.
    fn cannot_exchange(&self, i: usize, j: usize) -> bool {
        let ei = &self.mesh.elements[i];
        let ej = &self.mesh.elements[j];
        let tolerance = 1e-9 * self.mesh.scale;
        let behind = |plane: &crate::mesh::Element, poly: &([DVec3; 4], usize)| {
            poly.0[..poly.1]
                .iter()
                .all(|p| (*p - plane.centroid).dot(plane.normal) <= tolerance)
        };
        behind(ei, &self.polygons[j]) || behind(ej, &self.polygons[i])
    }

    /// Fills row i with the contour estimator; returns the rays cast.
    fn contour_row(&self, i: usize, row: &mut [f32]) -> u64 {
        let mesh = self.mesh;
        let ei = &mesh.elements[i];
        let mut rng = Pcg32::new(self.options.seed, i as u64);
        let levels = [
            QuadratureLevel::Centroid,
            QuadratureLevel::Degree2,
            QuadratureLevel::Fine,
        ];
        let mut rules: [Vec<QuadraturePoint>; 3] = Default::default();
        for (rule, level) in rules.iter_mut().zip(levels) {
            quadrature(mesh, ElementId(i as u32), level, rule);
        }
        let mut strata = Vec::new();
        let mut point_values = Vec::new();
        let mut rays_cast = 0u64;
        for (j, out) in row.iter_mut().enumerate() {
            *out = 0.0;
            if j == i || self.cannot_exchange(i, j) {
                continue;
            }
            let ej = &mesh.elements[j];
            let (poly, corners) = &self.polygons[j];
            let poly = &poly[..*corners];
            let level = quadrature_level(
                ei.centroid.distance(ej.centroid),
                ei.diameter.max(ej.diameter),
            );
            let rule = &rules[level as usize];
            point_values.clear();
            let mut unoccluded = 0.0;
            for q in rule {
                // x must see j's front: behind its plane the contour would count its back.
                let value = if (q.position - ej.centroid).dot(ej.normal) > 0.0 {
                    q.weight * point_to_polygon(q.position, q.normal, poly)
                } else {
                    0.0
                };
                point_values.push(value);
                unoccluded += value;
            }
            if unoccluded <= 0.0 {
                continue;
            }
            // Visibility: the fraction of rays that arrive, each ray weighted by the
            // contour value of the point it leaves from.
            let m = self.rays_for(i, j) as usize;
            stratified_2d(&mut rng, m, &mut strata);
            let (mut seen, mut total) = (0.0, 0.0);
            for (k, &(u1, u2)) in strata.iter().enumerate() {
                let q = k % rule.len();
                let weight = point_values[q];
                if weight <= 0.0 {
                    continue;
                }
                let (y, _) = uniform_point(mesh, ElementId(j as u32), u1, u2);
                rays_cast += 1;
                total += weight;
                if self.rays.segment_clear(rule[q].position, y) {
                    seen += weight;
                }
            }
            let visibility = if total > 0.0 { seen / total } else { 1.0 };
            *out = (unoccluded * visibility) as f32;
        }
        rays_cast
    }

    /// Fills row i with stratified area-to-area Monte Carlo; returns the rays cast.
    fn monte_carlo_row(&self, i: usize, row: &mut [f32]) -> u64 {
        let mesh = self.mesh;
        let mut rng = Pcg32::new(self.options.seed, i as u64);
        let mut strata_i = Vec::new();
        let mut strata_j = Vec::new();
        let mut rays_cast = 0u64;
        for (j, out) in row.iter_mut().enumerate() {
            *out = 0.0;
            if j == i || self.cannot_exchange(i, j) {
                continue;
            }
            let m = self.rays_for(i, j) as usize;
            stratified_2d(&mut rng, m, &mut strata_i);
            stratified_2d(&mut rng, m, &mut strata_j);
            // Pair the strata of i with a random permutation of the strata of j.
            for k in (1..strata_j.len()).rev() {
                let r = rng.below(k as u32 + 1) as usize;
                strata_j.swap(k, r);
            }
            let mut sum = 0.0;
            for (&(a1, a2), &(b1, b2)) in strata_i.iter().zip(&strata_j) {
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
                rays_cast += 1;
                if self.rays.segment_clear(x, y) {
                    sum += cos_x * cos_y / (std::f64::consts::PI * r2 * r2);
                }
            }
            *out = (sum / strata_i.len() as f64 * mesh.elements[j].area) as f32;
        }
        rays_cast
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

/// Replaces A_i F_ij and A_j F_ji by their mean, in cache-friendly tiles.
fn enforce_reciprocity(ff: &mut FormFactors, areas: &[f64]) {
    const TILE: usize = 64;
    let n = ff.n;
    for bi in (0..n).step_by(TILE) {
        for bj in (bi..n).step_by(TILE) {
            for i in bi..(bi + TILE).min(n) {
                for j in bj.max(i + 1)..(bj + TILE).min(n) {
                    let g = 0.5 * (areas[i] * ff.get(i, j) + areas[j] * ff.get(j, i));
                    ff.data[i * n + j] = (g / areas[i]) as f32;
                    ff.data[j * n + i] = (g / areas[j]) as f32;
                }
            }
        }
    }
}
