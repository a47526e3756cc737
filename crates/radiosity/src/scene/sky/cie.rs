//! The CIE sky luminance distributions, as ratios to the zenith luminance.
//!
//! The CIE general sky (CIE S 011/E:2003, the same text as ISO 15469:2004) writes the relative
//! luminance of a sky element at zenith angle `Z`, at angular distance `χ` from the sun whose
//! zenith angle is `Zs`, as the product of a *gradation* `φ` (how the sky brightens or darkens
//! from the zenith to the horizon) and an *indicatrix* `f` (how it brightens towards the sun):
//!
//! ```text
//! L(Z, χ) / Lz = f(χ) φ(Z) / (f(Zs) φ(0))
//! φ(Z) = 1 + a exp(b / cos Z)               (φ = 1 at the horizon, where cos Z → 0⁺)
//! f(χ) = 1 + c (exp(d χ) − exp(d π/2)) + e cos² χ
//! ```
//!
//! The denominator is the numerator at the zenith itself (`Z = 0`, `χ = Zs`), so the ratio is 1
//! there by construction. Type 12 of the fifteen standard skies, "CIE standard clear sky, low
//! luminance turbidity", has `a = −1, b = −0.32, c = 10, d = −3, e = 0.45`; these are Kittler's
//! clear-sky gradation `1 − exp(−0.32 / cos Z)` and indicatrix
//! `0.91 + 10 exp(−3χ) + 0.45 cos² χ` that CIE 110-1994 adopted (`1 − 10 exp(−3π/2) = 0.910`).
//!
//! The overcast sky is Moon and Spencer's (1942) `L(Z)/Lz = (1 + 2 cos Z)/3`, which the CIE
//! adopted in 1955 and which ISO 15469 type 1 approximates.

/// Gradation and indicatrix parameters `a, b, c, d, e` of one CIE general sky type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CieParameters {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub d: f64,
    pub e: f64,
}

/// ISO 15469 / CIE S 011 type 12: the CIE standard clear sky (low turbidity).
pub(crate) const CLEAR: CieParameters = CieParameters {
    a: -1.0,
    b: -0.32,
    c: 10.0,
    d: -3.0,
    e: 0.45,
};

impl CieParameters {
    /// The gradation φ at a sky element whose zenith cosine is `cos_z` (> 0).
    fn gradation(&self, cos_z: f64) -> f64 {
        // b < 0 for every standard type, so b / cos Z → −∞ at the horizon and φ → 1 smoothly:
        // no division trouble as long as cos Z > 0, which the caller guarantees.
        1.0 + self.a * (self.b / cos_z).exp()
    }

    /// The indicatrix f at angular distance `chi` (radians) from the sun.
    fn indicatrix(&self, chi: f64) -> f64 {
        let cos_chi = chi.cos();
        1.0 + self.c * ((self.d * chi).exp() - (self.d * std::f64::consts::FRAC_PI_2).exp())
            + self.e * cos_chi * cos_chi
    }

    /// `L/Lz` towards a direction of zenith cosine `cos_z` (> 0) at angular distance `chi`
    /// from a sun of zenith angle `sun_zenith` (radians).
    pub fn relative(&self, cos_z: f64, chi: f64, sun_zenith: f64) -> f64 {
        let zenith = self.indicatrix(sun_zenith) * self.gradation(1.0);
        let value = self.indicatrix(chi) * self.gradation(cos_z) / zenith;
        // Both factors are positive for the clear sky (φ ≥ 1 − e^−0.32 > 0, f ≥ 0.91); the
        // clamp only guards the contract "≥ 0" against other parameter sets.
        value.max(0.0)
    }
}

/// Moon and Spencer's overcast sky, `L/Lz = (1 + 2 cos Z)/3`, for `cos_z` in [0, 1].
pub(crate) fn overcast(cos_z: f64) -> f64 {
    (1.0 + 2.0 * cos_z) / 3.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clear_sky_reduces_to_kittlers_published_form() {
        // CIE 110-1994 prints the clear sky with the constant 0.91 and the gradation
        // 1 − exp(−0.32/cos Z); the general form must reproduce it. The only difference is
        // the rounding of 1 − 10 e^(−3π/2) = 0.91012 to 0.91, hence the 2e-3 relative slack.
        let kittler = |cos_z: f64, chi: f64, zs: f64| {
            let f = |x: f64| 0.91 + 10.0 * (-3.0 * x).exp() + 0.45 * x.cos() * x.cos();
            let phi = |c: f64| 1.0 - (-0.32 / c).exp();
            f(chi) * phi(cos_z) / (f(zs) * phi(1.0))
        };
        for &(cos_z, chi, zs) in &[(0.5, 0.3, 0.7), (0.1, 2.0, 1.2), (0.9, 1.0, 0.2)] {
            let ours = CLEAR.relative(cos_z, chi, zs);
            let theirs = kittler(cos_z, chi, zs);
            assert!((ours / theirs - 1.0).abs() < 2e-3, "{ours} vs {theirs}");
        }
    }
}
