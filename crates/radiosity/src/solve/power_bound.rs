//! No dense system may make the iteration gain power: sender scales t_j ≤ 1 that bound
//! what one bounce can return, whatever the form factors' errors.
//!
//! In the gather B_i = E_i + ρ_i Σ_j F_ij B_j, sender j's radiosity reaches receiver i as
//! A_i F_ij B_j of power, of which ρ_i is reflected: one bounce turns j's power A_j B_j into
//!
//!   S_j = Σ_i ρ_i A_i F_ij / A_j
//!
//! times itself (per channel). Progressive refinement shoots by reciprocity instead
//! (ΔB_i += ρ_i F_ji ΔB_j with F_ij = F_ji A_j / A_i), which turns j's power into
//! S'_j = Σ_i ρ_i F_ji times itself. Exact factors give both at most max ρ < 1, since a
//! sender's factors sum to at most 1 and reciprocity holds. Estimated factors need not:
//! coincident duplicate surfaces each gather all the light that reaches either copy (row
//! sums up to 1.8 between the doubled boards of `tests/data/doubled_shelf_room.json`, where
//! dense Gauss-Seidel diverged: "relative residual inf after 518 sweeps"), and point
//! estimates between close pieces can overshoot. With some S_j > 1 a bounce creates power.
//!
//! So every sender's factors are scaled by t_j = min(1, 1 / S_j, 1 / S'_j): then neither
//! form of the iteration can make Σ_j A_j |ΔB_j| grow, the A-weighted 1-norm of ρ F diag(t)
//! is at most 1, and Jacobi, Gauss-Seidel (Stein–Rosenberg) and the shooting cannot diverge.
//! Senders whose shares stay within 1 keep their factors exactly (t_j = 1 multiplies
//! exactly), so a scene with sound factors solves bit for bit as without the bound. The same
//! bound for the hierarchy's links is `hierarchical::conserve`.

use crate::formfactor::FormFactors;
use rayon::prelude::*;

/// Rows summed per parallel block: blocks are added in order, so the shares (and so which
/// senders are scaled) do not depend on how many threads ran.
const ROWS_PER_BLOCK: usize = 256;

/// Per block of rows: the gather's column sums over the block (one per sender), and the
/// shooting's shares of the block's own rows.
type BlockShares = (Vec<[f64; 3]>, Vec<[f64; 3]>);

/// The scales of a dense system and what they changed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SenderScales {
    /// t_j per element; empty when every t_j is 1 (nothing to scale).
    pub scales: Vec<f64>,
    /// The largest share max(S_j, S'_j) over senders and channels, before scaling.
    pub max_share: f64,
    /// Senders whose factors were scaled down (t_j < 1).
    pub capped: usize,
}

/// The sender scales of the system F with reflectances ρ and areas A (see the module docs).
pub fn sender_scales(
    form_factors: &FormFactors,
    areas: &[f64],
    reflectance: &[[f64; 3]],
) -> SenderScales {
    let n = form_factors.len();
    // Per block of rows: Σ_i ρ_i A_i F_ij per sender j (the gather's shares, by column),
    // and Σ_j ρ_j F_ij per row i (the shooting's shares of sender i, whole in its block).
    let blocks: Vec<BlockShares> = (0..n.div_ceil(ROWS_PER_BLOCK))
        .into_par_iter()
        .map(|block| {
            let rows = block * ROWS_PER_BLOCK..((block + 1) * ROWS_PER_BLOCK).min(n);
            let mut gathered = vec![[0.0; 3]; n];
            let mut shot = Vec::with_capacity(rows.len());
            for i in rows {
                let weight = reflectance[i].map(|rho| rho * areas[i]);
                let mut shares = [0.0; 3];
                for (j, &f) in form_factors.row(i).iter().enumerate() {
                    if f == 0.0 {
                        continue;
                    }
                    let f = f64::from(f);
                    for c in 0..3 {
                        gathered[j][c] += weight[c] * f;
                        shares[c] += reflectance[j][c] * f;
                    }
                }
                shot.push(shares);
            }
            (gathered, shot)
        })
        .collect();
    let mut gathered = vec![[0.0; 3]; n];
    let mut shot = Vec::with_capacity(n);
    for (block_gathered, block_shot) in blocks {
        for (total, part) in gathered.iter_mut().zip(&block_gathered) {
            for c in 0..3 {
                total[c] += part[c];
            }
        }
        shot.extend(block_shot);
    }
    let mut max_share = 0.0f64;
    let mut capped = 0;
    let scales: Vec<f64> = (0..n)
        .map(|j| {
            let share = (0..3)
                .map(|c| {
                    let gather_share = if areas[j] > 0.0 {
                        gathered[j][c] / areas[j]
                    } else {
                        0.0
                    };
                    gather_share.max(shot[j][c])
                })
                .fold(0.0f64, f64::max);
            max_share = max_share.max(share);
            if share > 1.0 {
                capped += 1;
                1.0 / share
            } else {
                1.0
            }
        })
        .collect();
    SenderScales {
        scales: if capped > 0 { scales } else { Vec::new() },
        max_share,
        capped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sound_factors_are_left_alone() {
        // Two facing unit plates that see each other half of the time: shares ρ·0.5.
        let ff = FormFactors::from_rows(&[vec![0.0, 0.5], vec![0.5, 0.0]]).unwrap();
        let s = sender_scales(&ff, &[1.0, 1.0], &[[0.9; 3], [0.5; 3]]);
        assert!(s.scales.is_empty());
        assert_eq!(s.capped, 0);
        assert!((s.max_share - 0.45).abs() < 1e-12, "{}", s.max_share);
    }

    #[test]
    fn over_sharing_senders_are_scaled_to_a_share_of_one() {
        // Three unit elements; the first two are "coincident copies" that each gather all of
        // the third's light (F = 1 each) and the third gathers 0.9 from each: row sum 1.8.
        let ff = FormFactors::from_rows(&[
            vec![0.0, 0.0, 1.0],
            vec![0.0, 0.0, 1.0],
            vec![0.9, 0.9, 0.0],
        ])
        .unwrap();
        let rho = [[0.8; 3]; 3];
        let s = sender_scales(&ff, &[1.0; 3], &rho);
        // Gather shares: sender 2 reaches elements 0 and 1 with F = 1 each: 1.6; senders 0
        // and 1 reach element 2 with 0.9: 0.72. Shooting shares: row 2 sums 1.8 · 0.8 = 1.44.
        assert_eq!(s.capped, 1);
        assert!((s.max_share - 1.6).abs() < 1e-6, "{}", s.max_share);
        assert_eq!(s.scales[0], 1.0);
        assert_eq!(s.scales[1], 1.0);
        assert!((s.scales[2] - 1.0 / 1.6).abs() < 1e-6);
    }
}
