//! The candela distribution of a type C photometry: a table over vertical angles γ and
//! horizontal angles C, interpolated bilinearly, and its flux.
//!
//! The parsers hand over the horizontal planes the file stores; [`expand_symmetry`] mirrors
//! them into the whole circle, so that lookups and the flux never need to know which symmetry
//! the file used.

use glam::DVec3;
use std::f64::consts::PI;

/// Two angles closer than this (degrees) are the same angle: files write angles with a few
/// decimals, and mirrored angles come back through floating point.
const SAME_ANGLE_DEG: f64 = 1e-6;

/// Candela as a function of direction, type C photometry.
///
/// Vertical angles γ run from 0 (nadir, local −Z) to 180 (zenith, local +Z); horizontal angles
/// C are measured counter-clockwise seen from above, from C = 0 on local +X to C = 90 on
/// local +Y. The table is held over the whole circle of C (the file's symmetry already
/// expanded), or over the single plane C = 0 for a rotationally symmetric luminaire.
#[derive(Clone, Debug, PartialEq)]
pub struct CandelaDistribution {
    /// Vertical angles in degrees, strictly ascending, within [0, 180].
    vertical_deg: Vec<f64>,
    /// Horizontal angles in degrees, strictly ascending, within [0, 360], spanning at most
    /// 360; one angle for rotational symmetry. Between the last angle and the first + 360
    /// the table is interpolated around the circle.
    horizontal_deg: Vec<f64>,
    /// `candela[h][v]`: intensity in cd on horizontal plane `h` at vertical angle `v`.
    candela: Vec<Vec<f64>>,
}

impl CandelaDistribution {
    /// Build one directly (for tests and for callers with their own tables): vertical angles
    /// ascending within [0, 180] (at least two), horizontal angles ascending within [0, 360]
    /// and spanning at most 360 (or a single angle for rotational symmetry); `candela[h][v]`
    /// ≥ 0 and finite, one row per horizontal angle with one value per vertical angle.
    ///
    /// Horizontal angles that stop short of a full turn (0, 10, ..., 350) are closed by
    /// interpolating from the last angle to the first one plus 360, so a table over 0..360 may
    /// give the 360° plane or leave it out. Returns the problem as a sentence if the table is
    /// unusable.
    pub fn new(
        vertical_deg: Vec<f64>,
        horizontal_deg: Vec<f64>,
        candela: Vec<Vec<f64>>,
    ) -> Result<Self, String> {
        check_ascending("vertical", &vertical_deg, 180.0)?;
        if vertical_deg.len() < 2 {
            return Err(format!(
                "the table needs at least two vertical angles to interpolate between, it has {}",
                vertical_deg.len()
            ));
        }
        check_ascending("horizontal", &horizontal_deg, 360.0)?;
        if let (Some(first), Some(last)) = (horizontal_deg.first(), horizontal_deg.last())
            && last - first > 360.0 + SAME_ANGLE_DEG
        {
            return Err(format!(
                "the horizontal angles span {first}..{last} degrees, more than a full turn"
            ));
        }
        if candela.len() != horizontal_deg.len() {
            return Err(format!(
                "the table has {} rows of candela values but {} horizontal angles; give one \
                 row per horizontal angle",
                candela.len(),
                horizontal_deg.len()
            ));
        }
        for (h, row) in candela.iter().enumerate() {
            if row.len() != vertical_deg.len() {
                return Err(format!(
                    "row {h} (horizontal angle {}) has {} candela values but there are {} \
                     vertical angles",
                    horizontal_deg[h],
                    row.len(),
                    vertical_deg.len()
                ));
            }
            if let Some((v, value)) = row
                .iter()
                .enumerate()
                .find(|(_, c)| !c.is_finite() || **c < 0.0)
            {
                return Err(format!(
                    "the candela value {value} at horizontal angle {} and vertical angle {} is \
                     not a finite number ≥ 0",
                    horizontal_deg[h], vertical_deg[v]
                ));
            }
        }
        Ok(CandelaDistribution {
            vertical_deg,
            horizontal_deg,
            candela,
        })
    }

    /// Luminous intensity in cd towards `direction` (any length > 0), given in the
    /// luminaire's frame: nadir (γ = 0) is local −Z, zenith local +Z; C = 0° is local +X,
    /// C = 90° is local +Y (C measured counter-clockwise seen from +Z). Bilinear
    /// interpolation in (C, γ) between the table's angles, wrapping around C = 360 → 0; 0
    /// outside the table's vertical range (and for a zero or non-finite direction).
    pub fn candela(&self, direction: DVec3) -> f64 {
        let length = direction.length();
        if !(length.is_finite() && length > 0.0) {
            return 0.0;
        }
        let gamma = (-direction.z / length).clamp(-1.0, 1.0).acos().to_degrees();
        let Some((v0, v1, t)) = self.vertical_cell(gamma) else {
            return 0.0;
        };
        // Straight up or down C is undefined; take C = 0 there, whatever the zeros' signs
        // (atan2(0, −0) would be 180).
        let c = if direction.x == 0.0 && direction.y == 0.0 {
            0.0
        } else {
            direction
                .y
                .atan2(direction.x)
                .to_degrees()
                .rem_euclid(360.0)
        };
        let (h0, h1, s) = self.horizontal_cell(c);
        let along = |h: usize| self.candela[h][v0] * (1.0 - t) + self.candela[h][v1] * t;
        along(h0) * (1.0 - s) + along(h1) * s
    }

    /// Total luminous flux in lumens: the integral of the interpolated distribution over the
    /// sphere, Φ = ∫∫ I(C, γ) sin γ dγ dC.
    ///
    /// The rule: the bilinear interpolant is integrated exactly, cell by cell. Across C it is
    /// linear and sin γ does not depend on C, so a cell contributes ΔC × the mean of its two
    /// planes' integrals; along γ each plane is linear in γ on [γ0, γ1], and
    /// ∫ (a + b γ) sin γ dγ has a closed form. So the only error is that of linear
    /// interpolation itself, on average h²/12 times the second derivative for an angle step h
    /// (in radians): for I0 cos γ at 5° steps the flux comes out 0.064 % low, at 2.5° 0.016 %.
    pub fn flux_lm(&self) -> f64 {
        let plane = |row: &[f64]| -> f64 {
            let mut sum = 0.0;
            for v in 0..self.vertical_deg.len().saturating_sub(1) {
                let (w0, w1) = linear_sin_weights(self.vertical_deg[v], self.vertical_deg[v + 1]);
                sum += w0 * row[v] + w1 * row[v + 1];
            }
            sum
        };
        let integrals: Vec<f64> = self.candela.iter().map(|row| plane(row)).collect();
        let n = self.horizontal_deg.len();
        if n == 1 {
            return 2.0 * PI * integrals[0];
        }
        let mut flux = 0.0;
        for h in 0..n {
            // The last interval wraps around to the first plane one turn on.
            let (next, next_angle) = if h + 1 < n {
                (h + 1, self.horizontal_deg[h + 1])
            } else {
                (0, self.horizontal_deg[0] + 360.0)
            };
            let width = (next_angle - self.horizontal_deg[h]).to_radians();
            flux += width * 0.5 * (integrals[h] + integrals[next]);
        }
        flux
    }

    /// Largest candela value in the table.
    pub fn max_candela(&self) -> f64 {
        self.candela
            .iter()
            .flatten()
            .fold(0.0_f64, |max, &c| max.max(c))
    }

    /// The vertical angles in degrees, ascending.
    pub fn vertical_deg(&self) -> &[f64] {
        &self.vertical_deg
    }

    /// The horizontal angles in degrees over the whole circle (the file's symmetry expanded),
    /// ascending; a single angle for rotational symmetry.
    pub fn horizontal_deg(&self) -> &[f64] {
        &self.horizontal_deg
    }

    /// The indices of the vertical angles around `gamma` and the weight of the upper one;
    /// `None` outside the table's range.
    fn vertical_cell(&self, gamma: f64) -> Option<(usize, usize, f64)> {
        let angles = &self.vertical_deg;
        let (first, last) = (*angles.first()?, *angles.last()?);
        if gamma < first - SAME_ANGLE_DEG || gamma > last + SAME_ANGLE_DEG {
            return None;
        }
        let gamma = gamma.clamp(first, last);
        // The first angle above gamma; the cell is the one ending there.
        let upper = angles
            .partition_point(|&a| a <= gamma)
            .clamp(1, angles.len() - 1);
        let (a0, a1) = (angles[upper - 1], angles[upper]);
        Some((upper - 1, upper, ((gamma - a0) / (a1 - a0)).clamp(0.0, 1.0)))
    }

    /// The indices of the horizontal planes around `c` (degrees in [0, 360)) and the weight of
    /// the second; the interval past the last plane wraps to the first.
    fn horizontal_cell(&self, c: f64) -> (usize, usize, f64) {
        let angles = &self.horizontal_deg;
        let n = angles.len();
        if n == 1 {
            return (0, 0, 0.0);
        }
        let (first, last) = (angles[0], angles[n - 1]);
        if c >= first && c <= last {
            let upper = angles.partition_point(|&a| a <= c).clamp(1, n - 1);
            let (a0, a1) = (angles[upper - 1], angles[upper]);
            return (upper - 1, upper, ((c - a0) / (a1 - a0)).clamp(0.0, 1.0));
        }
        // Between the last plane and the first one a turn later.
        let gap = first + 360.0 - last;
        let past_last = if c > last { c - last } else { c + 360.0 - last };
        let s = if gap > 0.0 {
            (past_last / gap).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (n - 1, 0, s)
    }
}

/// ∫ from g0 to g1 (degrees) of the linear interpolant's two hat functions times sin γ dγ:
/// the weights of the values at g0 and g1, so that ∫ I sin γ dγ = w0 I(g0) + w1 I(g1).
fn linear_sin_weights(g0_deg: f64, g1_deg: f64) -> (f64, f64) {
    let (g0, g1) = (g0_deg.to_radians(), g1_deg.to_radians());
    let h = g1 - g0;
    // ∫ sin = cos g0 − cos g1; ∫ (γ − g0) sin γ dγ = sin g1 − sin g0 − h cos g1.
    let total = g0.cos() - g1.cos();
    let upper = (g1.sin() - g0.sin() - h * g1.cos()) / h;
    (total - upper, upper)
}

/// Checks that `angles` are finite, strictly ascending and within [0, `max`].
fn check_ascending(which: &str, angles: &[f64], max: f64) -> Result<(), String> {
    if angles.is_empty() {
        return Err(format!("the table has no {which} angles"));
    }
    for (i, &a) in angles.iter().enumerate() {
        if !a.is_finite() || !(0.0..=max).contains(&a) {
            return Err(format!(
                "{which} angle {a} is outside 0..{max} degrees (type C photometry)"
            ));
        }
        if i > 0 && a <= angles[i - 1] {
            return Err(format!(
                "the {which} angles must ascend, but {a} follows {}",
                angles[i - 1]
            ));
        }
    }
    Ok(())
}

/// The symmetry with which a file stores only some horizontal planes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Symmetry {
    /// The same in every plane: one plane is stored.
    Rotational,
    /// Symmetric about both the C0–C180 and the C90–C270 plane: one quadrant is stored.
    Quadrant,
    /// Symmetric about the C0–C180 plane: C and 360 − C are the same.
    AboutC0C180,
    /// Symmetric about the C90–C270 plane: C and 180 − C are the same.
    AboutC90C270,
    /// No symmetry: every plane is stored.
    None,
}

/// The stored planes (`angles[h]`, `rows[h]`) mirrored into the whole circle by `symmetry`:
/// angles taken into [0, 360), sorted, duplicates (the planes a mirror maps onto themselves)
/// kept once, and the C = 0 plane repeated at 360 so that the table closes. A rotational
/// table keeps its first plane alone, at C = 0.
pub(crate) fn expand_symmetry(
    angles: &[f64],
    rows: Vec<Vec<f64>>,
    symmetry: Symmetry,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let mirrors: &[fn(f64) -> f64] = match symmetry {
        Symmetry::Rotational => {
            return (vec![0.0], rows.into_iter().take(1).collect());
        }
        Symmetry::None => &[|c| c],
        Symmetry::AboutC0C180 => &[|c| c, |c| 360.0 - c],
        Symmetry::AboutC90C270 => &[|c| c, |c| 180.0 - c],
        Symmetry::Quadrant => &[|c| c, |c| 180.0 - c, |c| 180.0 + c, |c| 360.0 - c],
    };
    let mut planes: Vec<(f64, &Vec<f64>)> = Vec::with_capacity(angles.len() * mirrors.len());
    for (&angle, row) in angles.iter().zip(&rows) {
        for mirror in mirrors {
            let mut c = mirror(angle).rem_euclid(360.0);
            if 360.0 - c < SAME_ANGLE_DEG {
                c = 0.0;
            }
            planes.push((c, row));
        }
    }
    planes.sort_by(|a, b| a.0.total_cmp(&b.0));
    planes.dedup_by(|later, earlier| (later.0 - earlier.0).abs() < SAME_ANGLE_DEG);
    let mut out_angles: Vec<f64> = planes.iter().map(|p| p.0).collect();
    let mut out_rows: Vec<Vec<f64>> = planes.iter().map(|p| p.1.clone()).collect();
    if out_angles.first() == Some(&0.0)
        && let Some(row) = out_rows.first().cloned()
    {
        out_angles.push(360.0);
        out_rows.push(row);
    }
    (out_angles, out_rows)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// Direction in the luminaire frame for type C angles (degrees).
    fn dir(c: f64, gamma: f64) -> DVec3 {
        let (c, g) = (c.to_radians(), gamma.to_radians());
        DVec3::new(g.sin() * c.cos(), g.sin() * c.sin(), -g.cos())
    }

    fn steps(from: f64, to: f64, step: f64) -> Vec<f64> {
        let n = ((to - from) / step).round() as usize;
        (0..=n).map(|i| from + step * i as f64).collect()
    }

    #[test]
    fn isotropic_flux_is_four_pi_i0_exactly() {
        let v = steps(0.0, 180.0, 10.0);
        let d = CandelaDistribution::new(v.clone(), vec![0.0], vec![vec![100.0; v.len()]]).unwrap();
        // Constant is linear, so the exact rule has no error at all.
        assert!((d.flux_lm() - 4.0 * PI * 100.0).abs() < 1e-9);
        assert_eq!(d.candela(DVec3::new(0.3, -0.2, 0.9)), 100.0);
        assert_eq!(d.max_candela(), 100.0);
    }

    #[test]
    fn lambertian_flux_error_matches_the_stated_rule() {
        for (step, expected_error) in [(5.0, -0.000635), (2.5, -0.000159)] {
            let v = steps(0.0, 90.0, step);
            let row: Vec<f64> = v.iter().map(|g: &f64| g.to_radians().cos()).collect();
            let d = CandelaDistribution::new(v, vec![0.0], vec![row]).unwrap();
            let error = d.flux_lm() / PI - 1.0;
            assert!((error - expected_error).abs() < 0.00001, "{step}: {error}");
        }
    }

    #[test]
    fn frame_and_wrap_around_360() {
        // Intensity = C in degrees on planes 0..350 (no 360 plane): the interval 350..360
        // wraps to plane 0, whose value is 0.
        let h = steps(0.0, 350.0, 10.0);
        let v = vec![0.0, 90.0, 180.0];
        let rows: Vec<Vec<f64>> = h.iter().map(|c| vec![*c; 3]).collect();
        let d = CandelaDistribution::new(v, h, rows).unwrap();
        assert!((d.candela(DVec3::new(1.0, 0.0, -1.0)) - 0.0).abs() < 1e-9);
        assert!((d.candela(DVec3::new(0.0, 1.0, -1.0)) - 90.0).abs() < 1e-9);
        assert!((d.candela(DVec3::new(-1.0, 0.0, 0.3)) - 180.0).abs() < 1e-9);
        assert!((d.candela(DVec3::new(0.0, -2.0, 0.0)) - 270.0).abs() < 1e-9);
        assert!((d.candela(dir(355.0, 30.0)) - 175.0).abs() < 1e-9);
        assert!((d.candela(dir(345.0, 30.0)) - 345.0).abs() < 1e-9);
    }

    #[test]
    fn zero_outside_the_vertical_range_and_bilinear_inside() {
        let d = CandelaDistribution::new(
            vec![0.0, 90.0],
            vec![0.0, 180.0, 360.0],
            vec![vec![10.0, 20.0], vec![30.0, 40.0], vec![10.0, 20.0]],
        )
        .unwrap();
        assert_eq!(d.candela(DVec3::Z), 0.0);
        assert_eq!(d.candela(dir(0.0, 120.0)), 0.0);
        // C = 90 (half way 0..180), γ = 45 (half way): mean of the four corners.
        assert!((d.candela(dir(90.0, 45.0)) - 25.0).abs() < 1e-9);
        // C = 45 is a quarter of the way to 180, γ = 45 half way to 90.
        assert!((d.candela(dir(45.0, 45.0)) - 20.0).abs() < 1e-9);
        // At the nadir C is undefined; the C = 0 plane answers.
        assert!((d.candela(dir(180.0, 0.0)) - 10.0).abs() < 1e-9);
        assert_eq!(d.max_candela(), 40.0);
    }

    #[test]
    fn invalid_tables_are_refused_with_the_reason() {
        let bad = |v: Vec<f64>, h: Vec<f64>, c: Vec<Vec<f64>>| {
            CandelaDistribution::new(v, h, c).unwrap_err()
        };
        assert!(bad(vec![0.0, 0.0], vec![0.0], vec![vec![1.0, 1.0]]).contains("ascend"));
        assert!(bad(vec![0.0, 190.0], vec![0.0], vec![vec![1.0, 1.0]]).contains("outside"));
        assert!(bad(vec![0.0], vec![0.0], vec![vec![1.0]]).contains("at least two"));
        assert!(bad(vec![0.0, 90.0], vec![0.0], vec![vec![1.0, -1.0]]).contains("≥ 0"));
        assert!(bad(vec![0.0, 90.0], vec![0.0], vec![vec![1.0, f64::NAN]]).contains("finite"));
        assert!(bad(vec![0.0, 90.0], vec![0.0, 90.0], vec![vec![1.0, 1.0]]).contains("rows"));
        assert!(bad(vec![0.0, 90.0], vec![0.0], vec![vec![1.0]]).contains("vertical angles"));
    }

    #[test]
    fn symmetries_expand_to_the_whole_circle() {
        let rows = |angles: &[f64]| angles.iter().map(|c| vec![*c]).collect::<Vec<_>>();
        let (a, r) = expand_symmetry(
            &[0.0, 45.0, 90.0],
            rows(&[0.0, 45.0, 90.0]),
            Symmetry::Quadrant,
        );
        assert_eq!(
            a,
            vec![0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0, 360.0]
        );
        let values: Vec<f64> = r.iter().map(|row| row[0]).collect();
        assert_eq!(
            values,
            vec![0.0, 45.0, 90.0, 45.0, 0.0, 45.0, 90.0, 45.0, 0.0]
        );
        let (a, r) = expand_symmetry(
            &[0.0, 90.0, 180.0],
            rows(&[0.0, 90.0, 180.0]),
            Symmetry::AboutC0C180,
        );
        assert_eq!(a, vec![0.0, 90.0, 180.0, 270.0, 360.0]);
        assert_eq!(r[3][0], 90.0);
        let (a, r) = expand_symmetry(
            &[90.0, 180.0, 270.0],
            rows(&[90.0, 180.0, 270.0]),
            Symmetry::AboutC90C270,
        );
        assert_eq!(a, vec![0.0, 90.0, 180.0, 270.0, 360.0]);
        assert_eq!((r[0][0], r[4][0]), (180.0, 180.0));
        let (a, _) = expand_symmetry(
            &[0.0, 120.0, 240.0, 360.0],
            rows(&[0.0, 1.0, 2.0, 3.0]),
            Symmetry::None,
        );
        assert_eq!(a, vec![0.0, 120.0, 240.0, 360.0]);
    }
}
