//! A small, seedable, portable random number generator: PCG-XSH-RR 64/32
//! (M. E. O'Neill, "PCG: A Family of Simple Fast Space-Efficient Statistically Good Algorithms
//! for Random Number Generation", 2014).
//!
//! Written here rather than taken from `rand` because results must be bit-identical for a given
//! seed across library versions and thread counts: every unit of parallel work (a form-factor
//! row, a pixel row) gets its own stream derived from the seed and its index.

/// A PCG-XSH-RR 64/32 generator: one stream of random numbers per seed and stream index.
#[derive(Clone, Debug)]
pub struct Pcg32 {
    state: u64,
    increment: u64,
}

const MULTIPLIER: u64 = 6364136223846793005;

impl Pcg32 {
    /// A generator for `stream` (for example a row index) under `seed`.
    pub fn new(seed: u64, stream: u64) -> Pcg32 {
        let mut rng = Pcg32 {
            state: 0,
            increment: (splitmix64(stream ^ 0x9e37_79b9_7f4a_7c15) << 1) | 1,
        };
        rng.next_u32();
        rng.state = rng.state.wrapping_add(splitmix64(seed));
        rng.next_u32();
        rng
    }

    /// The next 32 random bits.
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(MULTIPLIER).wrapping_add(self.increment);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in [0, 1) with 32 random bits.
    pub fn next_f64(&mut self) -> f64 {
        f64::from(self.next_u32()) * (1.0 / 4_294_967_296.0)
    }

    /// Uniform integer in [0, n) (n > 0), by Lemire's multiply-shift (bias below 2⁻³²·n).
    pub fn below(&mut self, n: u32) -> u32 {
        ((u64::from(self.next_u32()) * u64::from(n)) >> 32) as u32
    }
}

/// Mixes a 64-bit value (Steele, Lea & Flood's SplitMix64 finaliser).
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The `k`-th redraw of the point (u1, u2) ∈ [0, 1)² for rejection sampling: (u1, u2) itself
/// for k = 0, else a point hashed from it and k, uniform and independent of it for every
/// purpose of sampling. Accepting the first redraw that lands in a region S gives points
/// uniform over S (a fixed shift along a sequence would not: the points behind S would pile
/// up on its far side), deterministically, and leaves points already in S where they were.
pub fn redraw(u1: f64, u2: f64, k: u32) -> (f64, f64) {
    if k == 0 {
        return (u1, u2);
    }
    let h = splitmix64(u1.to_bits() ^ splitmix64(u2.to_bits() ^ u64::from(k)));
    let unit = |bits: u64| (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    (unit(h), unit(splitmix64(h)))
}

/// The first `tries` redraws of (u1, u2), (u1, u2) itself first: see [`redraw`].
pub fn redraws(u1: f64, u2: f64, tries: u32) -> impl Iterator<Item = (f64, f64)> {
    (0..tries).map(move |k| redraw(u1, u2, k))
}

/// `n` stratified numbers in [0, 1)² on a √n × √n grid (n rounded up to a square), jittered.
pub fn stratified_2d(rng: &mut Pcg32, n: usize, out: &mut Vec<(f64, f64)>) {
    out.clear();
    let side = (n as f64).sqrt().ceil().max(1.0) as usize;
    let inv = 1.0 / side as f64;
    for j in 0..side {
        for i in 0..side {
            out.push((
                (i as f64 + rng.next_f64()) * inv,
                (j as f64 + rng.next_f64()) * inv,
            ));
        }
    }
    // Keep exactly n, chosen without bias when n is not a square.
    while out.len() > n {
        let k = rng.below(out.len() as u32) as usize;
        out.swap_remove(k);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn redraws_accepted_in_a_region_are_uniform_over_it() {
        // Strata of the unit square, each redrawn until its point lands in S = [0, ½) × [0, 1):
        // the accepted points must be uniform over S (mean u1 = ¼), the strata already in S
        // kept as they were.
        let mut rng = Pcg32::new(3, 4);
        let mut strata = Vec::new();
        stratified_2d(&mut rng, 40_000, &mut strata);
        let mut sum = 0.0;
        for &(u1, u2) in &strata {
            let (v1, v2) = (0..64)
                .map(|k| redraw(u1, u2, k))
                .find(|p| p.0 < 0.5)
                .unwrap();
            if u1 < 0.5 {
                assert_eq!((v1, v2), (u1, u2));
            }
            assert!((0.0..1.0).contains(&v1) && (0.0..1.0).contains(&v2));
            sum += v1;
        }
        let mean = sum / strata.len() as f64;
        // Half the points are fresh uniform draws on [0, ½): the mean's standard error is
        // about 0.001. (A fixed shift along the R2 sequence, the first version, gives 0.31.)
        assert!(
            (mean - 0.25).abs() < 0.005,
            "mean u1 of accepted points {mean}"
        );
    }

    #[test]
    fn streams_differ_and_repeat() {
        let a: Vec<u32> = (0..8)
            .scan(Pcg32::new(1, 0), |r, _| Some(r.next_u32()))
            .collect();
        let b: Vec<u32> = (0..8)
            .scan(Pcg32::new(1, 0), |r, _| Some(r.next_u32()))
            .collect();
        let c: Vec<u32> = (0..8)
            .scan(Pcg32::new(1, 1), |r, _| Some(r.next_u32()))
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn uniform_mean_and_variance() {
        let mut rng = Pcg32::new(7, 3);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| rng.next_f64()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        // Standard error of the mean is sqrt(1/12/n) ≈ 6.5e-4; allow 5 of them.
        assert!((mean - 0.5).abs() < 3.3e-3, "mean {mean}");
        assert!((var - 1.0 / 12.0).abs() < 2e-3, "variance {var}");
    }

    #[test]
    fn stratified_covers_every_cell_once() {
        let mut rng = Pcg32::new(3, 9);
        let mut out = Vec::new();
        stratified_2d(&mut rng, 16, &mut out);
        let mut seen = [0u32; 16];
        for (u, v) in &out {
            seen[(u * 4.0) as usize + 4 * (v * 4.0) as usize] += 1;
        }
        assert!(seen.iter().all(|&c| c == 1));
    }
}
