//! Nearness to contact lines, for the final gather's contact band: a hash grid over the
//! lines, so that an image sample looks only at the lines near it. Scanning every line at
//! every sample took a sixth of a conference-room render (its furniture stands on thousands
//! of short footprint edges).

use glam::DVec3;
use std::collections::HashMap;

pub(super) struct ContactLines {
    lines: Vec<[DVec3; 2]>,
    /// Lines farther than this from a point are never reported.
    reach: f64,
    cell: f64,
    /// Lines passing within `reach` of some point of each cell.
    cells: HashMap<[i64; 3], Vec<u32>>,
}

/// The finest grid, in cells along the scene's diagonal: keeps the cells a long line crosses
/// bounded when the reach is tiny against the scene.
const MAX_CELLS_PER_DIAGONAL: f64 = 1024.0;

impl ContactLines {
    /// `scale` is the scene's diagonal (m).
    pub(super) fn new(lines: &[[DVec3; 2]], reach: f64, scale: f64) -> ContactLines {
        let reach = reach.max(0.0);
        let cell = reach
            .max(scale / MAX_CELLS_PER_DIAGONAL)
            .max(f64::MIN_POSITIVE);
        let mut grid = ContactLines {
            lines: lines.to_vec(),
            reach,
            cell,
            cells: HashMap::new(),
        };
        let mut seen = Vec::new();
        for (k, &[a, b]) in lines.iter().enumerate() {
            // Points every cell along the line: a point within `reach` of the line is within
            // reach + cell/2 of one of them.
            let steps = ((b - a).length() / cell).ceil().max(1.0) as usize;
            let halo = DVec3::splat(reach + 0.5 * cell);
            seen.clear();
            for s in 0..=steps {
                let at = a + (b - a) * (s as f64 / steps as f64);
                let (lo, hi) = (grid.key(at - halo), grid.key(at + halo));
                for x in lo[0]..=hi[0] {
                    for y in lo[1]..=hi[1] {
                        for z in lo[2]..=hi[2] {
                            seen.push([x, y, z]);
                        }
                    }
                }
            }
            seen.sort_unstable();
            seen.dedup();
            for key in &seen {
                grid.cells.entry(*key).or_default().push(k as u32);
            }
        }
        grid
    }

    fn key(&self, p: DVec3) -> [i64; 3] {
        let c = (p / self.cell).floor();
        [c.x as i64, c.y as i64, c.z as i64]
    }

    /// Distance from `p` to the nearest line if one lies within the reach.
    pub(super) fn distance_within_reach(&self, p: DVec3) -> Option<f64> {
        let candidates = self.cells.get(&self.key(p))?;
        let nearest = candidates
            .iter()
            .map(|&k| {
                let [a, b] = self.lines[k as usize];
                let ab = b - a;
                let t = ((p - a).dot(ab) / ab.length_squared().max(1e-300)).clamp(0.0, 1.0);
                p.distance(a + ab * t)
            })
            .fold(f64::INFINITY, f64::min);
        (nearest <= self.reach).then_some(nearest)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The grid answers exactly what a scan of every line answers.
    #[test]
    fn grid_matches_a_scan_of_every_line() {
        let mut rng = crate::sampling::rng::Pcg32::new(7, 11);
        let mut point =
            || DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 4.0 - DVec3::splat(2.0);
        let lines: Vec<[DVec3; 2]> = (0..200).map(|_| [point(), point()]).collect();
        let short: Vec<[DVec3; 2]> = (0..200)
            .map(|_| {
                let a = point();
                [a, a + (point() * 0.01)]
            })
            .collect();
        for set in [&lines, &short] {
            let reach = 0.05;
            let grid = ContactLines::new(set, reach, 7.0);
            for _ in 0..5000 {
                let p = point();
                let scan = set
                    .iter()
                    .map(|&[a, b]| {
                        let ab = b - a;
                        let t = ((p - a).dot(ab) / ab.length_squared().max(1e-300)).clamp(0.0, 1.0);
                        p.distance(a + ab * t)
                    })
                    .fold(f64::INFINITY, f64::min);
                let expected = (scan <= reach).then_some(scan);
                assert_eq!(grid.distance_within_reach(p), expected, "at {p}");
            }
        }
    }
}
