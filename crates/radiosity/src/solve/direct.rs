//! A direct dense solve, the exact reference the iterative solvers are tested against.

use super::System;
use crate::error::{Error, Result};
use crate::progress::Monitor;

/// Above this many elements the O(n³) factorisation takes too long to be useful.
pub const MAX_DIRECT_ELEMENTS: usize = 6000;

/// Solves M·B = E per channel by LU factorisation with partial pivoting.
pub(super) fn solve_direct(system: &System<'_>, monitor: Monitor<'_>) -> Result<Vec<[f64; 3]>> {
    let n = system.len();
    if n > MAX_DIRECT_ELEMENTS {
        return Err(Error::InvalidOption {
            problem: format!(
                "the direct solver is limited to {MAX_DIRECT_ELEMENTS} elements, the mesh has {n}"
            ),
            fix: "use `solver=gauss-seidel`".into(),
        });
    }
    let mut b = vec![[0.0; 3]; n];
    for c in 0..3 {
        monitor.check("solve")?;
        let mut m = vec![0.0; n * n];
        for i in 0..n {
            let rho = system.reflectance[i][c];
            for (j, &f) in system.form_factors.row(i).iter().enumerate() {
                m[i * n + j] = -rho * (f64::from(f) * system.sender_scale(j));
            }
            m[i * n + i] += 1.0;
        }
        let mut rhs: Vec<f64> = system.emission.iter().map(|e| e[c]).collect();
        gaussian_elimination(&mut m, &mut rhs, n);
        for i in 0..n {
            b[i][c] = rhs[i];
        }
    }
    Ok(b)
}

/// In-place Gaussian elimination with partial pivoting; `rhs` becomes the solution.
/// M is strictly diagonally dominant for any valid scene, so pivots never vanish.
fn gaussian_elimination(m: &mut [f64], rhs: &mut [f64], n: usize) {
    for k in 0..n {
        let pivot = (k..n)
            .max_by(|&a, &b| m[a * n + k].abs().total_cmp(&m[b * n + k].abs()))
            .unwrap_or(k);
        if pivot != k {
            for j in 0..n {
                m.swap(k * n + j, pivot * n + j);
            }
            rhs.swap(k, pivot);
        }
        let diag = m[k * n + k];
        for i in (k + 1)..n {
            let factor = m[i * n + k] / diag;
            if factor == 0.0 {
                continue;
            }
            for j in k..n {
                m[i * n + j] -= factor * m[k * n + j];
            }
            rhs[i] -= factor * rhs[k];
        }
    }
    for k in (0..n).rev() {
        let mut sum = rhs[k];
        for j in (k + 1)..n {
            sum -= m[k * n + j] * rhs[j];
        }
        rhs[k] = sum / m[k * n + k];
    }
}
