//! Jacobi and Gauss-Seidel, exactly as docs/method.md writes them:
//! B_i = −Σ_{j≠i} (M_ij / M_ii) B_j + E_i / M_ii.

use super::{SolveOptions, System};
use crate::error::{Error, Result};
use crate::progress::Monitor;
use rayon::prelude::*;

type Iterate = (Vec<[f64; 3]>, usize, Vec<f64>);

/// The update of row i given the gather Σ_j F_ij B_j and the current B_i.
#[inline]
fn update(system: &System<'_>, i: usize, gather: [f64; 3], bi: [f64; 3]) -> [f64; 3] {
    let fii = system.factor(i, i);
    let rho = system.reflectance[i];
    let e = system.emission[i];
    let mut out = [0.0; 3];
    for c in 0..3 {
        let m_ii = 1.0 - rho[c] * fii;
        out[c] = (e[c] + rho[c] * (gather[c] - fii * bi[c])) / m_ii;
    }
    out
}

fn not_converged(
    solver: &'static str,
    options: &SolveOptions,
    residual: f64,
    sweeps: usize,
) -> Error {
    Error::NotConverged {
        solver,
        iterations: sweeps,
        residual,
        tolerance: options.tolerance,
    }
}

/// Jacobi: every B_j from the previous sweep, rows in parallel. The residual of the current
/// iterate falls out of the sweep, since r_i = E_i − B_i + ρ_i Σ_j F_ij B_j uses the same gather.
pub(super) fn jacobi(
    system: &System<'_>,
    options: &SolveOptions,
    monitor: Monitor<'_>,
) -> Result<Iterate> {
    let n = system.len();
    let mut b = system.emission.clone();
    let mut next = vec![[0.0; 3]; n];
    let mut history = Vec::new();
    monitor
        .progress
        .start("solve (jacobi)", options.max_iterations as u64);
    for sweep in 0..=options.max_iterations {
        monitor.check("solve")?;
        let scale = system.channel_scale();
        let per_row: Vec<[f64; 3]> = next
            .par_iter_mut()
            .enumerate()
            .map(|(i, out)| {
                let g = system.gather(i, &b);
                let mut r2 = [0.0; 3];
                for c in 0..3 {
                    let r = (system.emission[i][c] - b[i][c] + system.reflectance[i][c] * g[c])
                        * scale[c];
                    r2[c] = r * r;
                }
                *out = update(system, i, g, b[i]);
                r2
            })
            .collect();
        let squares = super::sum_in_order(&per_row);
        let residual = system.relative(squares);
        history.push(residual);
        if !residual.is_finite() {
            break;
        }
        if residual <= options.tolerance {
            monitor.progress.finish();
            return Ok((b, sweep, history));
        }
        if sweep == options.max_iterations {
            break;
        }
        std::mem::swap(&mut b, &mut next);
        monitor.progress.advance(1);
    }
    monitor.progress.finish();
    // The history holds the residual before each sweep: one more entry than sweeps made.
    Err(not_converged(
        "jacobi",
        options,
        history.last().copied().unwrap_or(f64::NAN),
        history.len().saturating_sub(1),
    ))
}

/// Gauss-Seidel: in place, so B_j for j < i is already this sweep's. Sequential by nature; the
/// residual after each sweep is one parallel matrix-vector product.
pub(super) fn gauss_seidel(
    system: &System<'_>,
    options: &SolveOptions,
    monitor: Monitor<'_>,
) -> Result<Iterate> {
    let n = system.len();
    let mut b = system.emission.clone();
    let mut history = vec![system.relative_residual(&b)];
    monitor
        .progress
        .start("solve (gauss-seidel)", options.max_iterations as u64);
    let mut sweeps = 0;
    // A NaN residual must never count as converged, so test "converged" and negate it.
    let converged = |r: f64| r.is_finite() && r <= options.tolerance;
    while !converged(history.last().copied().unwrap_or(f64::NAN)) {
        let residual = history.last().copied().unwrap_or(f64::NAN);
        if !residual.is_finite() || sweeps == options.max_iterations {
            monitor.progress.finish();
            return Err(not_converged("gauss-seidel", options, residual, sweeps));
        }
        monitor.check("solve")?;
        for i in 0..n {
            let g = system.gather(i, &b);
            b[i] = update(system, i, g, b[i]);
        }
        sweeps += 1;
        history.push(system.relative_residual(&b));
        monitor.progress.advance(1);
    }
    monitor.progress.finish();
    Ok((b, sweeps, history))
}
