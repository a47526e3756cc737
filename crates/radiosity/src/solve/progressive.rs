//! Progressive refinement (Cohen, Chen, Wallace & Greenberg, "A progressive refinement
//! approach to fast radiosity image generation", SIGGRAPH 1988).
//!
//! Instead of gathering into every element per sweep, shoot: the element with the most
//! unshot power ΔB_i·A_i sends it to all others, ΔB_j += ρ_j F_ji ΔB_i with
//! F_ji = F_ij A_i / A_j (reciprocity), and its unshot radiosity becomes 0. The brightest
//! sources go first, so early states are already useful images; the fixed point is the same
//! B = E + ρ F B as Jacobi's and Gauss-Seidel's.

use super::{SolveOptions, System};
use crate::error::{Error, Result};
use crate::progress::Monitor;

/// Returns (B, shots, residual history). The residual is checked every n shots (one check
/// costs as much as n shots), and the history holds one entry per check.
pub(super) fn progressive(
    system: &System<'_>,
    areas: &[f64],
    options: &SolveOptions,
    monitor: Monitor<'_>,
) -> Result<(Vec<[f64; 3]>, usize, Vec<f64>)> {
    let n = system.len();
    let mut b = system.emission.clone();
    let mut unshot = system.emission.clone();
    let mut history = vec![system.relative_residual(&b)];
    let check_every = n.max(1);
    let max_shots = options.max_iterations.saturating_mul(check_every);
    let converged = |r: f64| r.is_finite() && r <= options.tolerance;
    monitor
        .progress
        .start("solve (progressive)", options.max_iterations as u64);
    let mut shots = 0;
    while !converged(history.last().copied().unwrap_or(f64::NAN)) {
        let residual = history.last().copied().unwrap_or(f64::NAN);
        if !residual.is_finite() || shots >= max_shots {
            monitor.progress.finish();
            return Err(Error::NotConverged {
                solver: "progressive",
                iterations: shots,
                residual,
                tolerance: options.tolerance,
            });
        }
        monitor.check("solve")?;
        for _ in 0..check_every {
            let Some(i) = brightest_unshot(&unshot, areas) else {
                break;
            };
            let shoot = unshot[i];
            unshot[i] = [0.0; 3];
            for (j, &f) in system.form_factors.row(i).iter().enumerate() {
                if f == 0.0 {
                    continue;
                }
                let f_ji = f64::from(f) * areas[i] / areas[j];
                for c in 0..3 {
                    let received = system.reflectance[j][c] * f_ji * shoot[c];
                    b[j][c] += received;
                    unshot[j][c] += received;
                }
            }
            shots += 1;
        }
        history.push(system.relative_residual(&b));
        monitor.progress.advance(1);
    }
    monitor.progress.finish();
    Ok((b, shots, history))
}

/// The element with the largest unshot power Σ_c ΔB_i,c · A_i, if any is left.
fn brightest_unshot(unshot: &[[f64; 3]], areas: &[f64]) -> Option<usize> {
    let mut best = None;
    let mut best_power = 0.0;
    for (i, (u, a)) in unshot.iter().zip(areas).enumerate() {
        let power = (u[0] + u[1] + u[2]) * a;
        if power > best_power {
            best_power = power;
            best = Some(i);
        }
    }
    best
}
