//! Skies at infinity: relative luminance distributions (uniform, CIE overcast, CIE clear), their
//! horizontal irradiance, and the sun's position for a place and an instant.
//!
//! Everything here works in a *local frame* with +Z the zenith (and, for [`sun_position`], +Y
//! north and +X east); the scene places that frame.

mod cie;
mod sun;

pub use sun::{SolarAngles, sun_position};

use glam::DVec3;
use std::f64::consts::PI;

/// A sky's relative luminance distribution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SkyModel {
    /// Same luminance in every direction above the horizon.
    Uniform,
    /// CIE standard overcast sky (Moon & Spencer 1942; CIE S 011/ISO 15469 type 1):
    /// `L(θ) = Lz (1 + 2 cos θ) / 3`, θ from the zenith.
    CieOvercast,
    /// CIE standard clear sky (CIE 110-1994 / ISO 15469 type 12, Kittler's gradation and
    /// indicatrix), for the sun in [`Sky::sun_direction`]. See the formula in the `cie` module:
    /// `L/Lz = f(χ) φ(Z) / (f(Zs) φ(0))` with `φ(Z) = 1 − exp(−0.32 / cos Z)` and
    /// `f(χ) = 1 + 10 (exp(−3χ) − exp(−3π/2)) + 0.45 cos² χ`.
    CieClear,
}

/// A sky at infinity: model, the zenith luminance scale, and the sun direction (needed by
/// [`SkyModel::CieClear`]) in a local frame where +Z is the zenith.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky {
    /// The relative luminance distribution.
    pub model: SkyModel,
    /// Radiance at the zenith, W/(m²·sr) per RGB channel.
    pub zenith_radiance: [f64; 3],
    /// Unit vector towards the sun in the local frame (z ≥ −1); ignored by
    /// [`SkyModel::Uniform`] and [`SkyModel::CieOvercast`]. A vector that is not unit length is
    /// normalised; a zero or non-finite one is taken as the zenith.
    pub sun_direction: DVec3,
}

/// Gauss–Legendre nodes in cos θ for [`Sky::horizontal_irradiance`]'s numerical rule.
const QUADRATURE_MU: usize = 96;
/// Equally spaced azimuths for [`Sky::horizontal_irradiance`]'s numerical rule.
const QUADRATURE_PHI: usize = 192;

impl Sky {
    /// Radiance per channel towards `direction` (unit, local frame, +Z zenith): the zenith
    /// radiance times [`Sky::relative_luminance`]; 0 below the horizon (z ≤ 0).
    pub fn radiance(&self, direction: DVec3) -> [f64; 3] {
        let r = self.relative_luminance(direction);
        self.zenith_radiance.map(|l| l * r)
    }

    /// The ratio `L(direction)/Lz` of the model, ≥ 0; 1 at the zenith; 0 below the horizon
    /// (z ≤ 0) and for a zero or non-finite direction.
    pub fn relative_luminance(&self, direction: DVec3) -> f64 {
        // The caller promises a unit vector; normalising anyway costs little and keeps a
        // slightly long vector from giving cos θ > 1.
        let Some(d) = direction.try_normalize() else {
            return 0.0;
        };
        if d.z <= 0.0 {
            return 0.0;
        }
        match self.model {
            SkyModel::Uniform => 1.0,
            SkyModel::CieOvercast => cie::overcast(d.z),
            SkyModel::CieClear => {
                let sun = self.sun();
                let chi = d.dot(sun).clamp(-1.0, 1.0).acos();
                let sun_zenith = sun.z.clamp(-1.0, 1.0).acos();
                cie::CLEAR.relative(d.z, chi, sun_zenith)
            }
        }
    }

    /// The sun direction as used: normalised, the zenith if it cannot be.
    fn sun(&self) -> DVec3 {
        self.sun_direction
            .try_normalize()
            .filter(|v| v.is_finite())
            .unwrap_or(DVec3::Z)
    }

    /// Horizontal irradiance of an unobstructed horizontal plane from the sky (the sun's beam
    /// excluded), per channel: `E = ∫ L cos θ dω` over the upper hemisphere.
    ///
    /// Closed forms where they exist: `π Lz` for the uniform sky, `7π Lz / 9` for the overcast
    /// sky (`2π ∫₀¹ (1 + 2μ)/3 · μ dμ = 2π/3 · (1/2 + 2/3)`). The clear sky is integrated
    /// numerically: with μ = cos θ,
    /// `E/Lz = ∫₀^{2π} ∫₀¹ L/Lz dμ dφ`, by a product of a 96-node Gauss–Legendre rule in μ and
    /// a 192-point rectangle rule in φ (exact for trigonometric polynomials of degree < 192, so
    /// spectrally accurate in the periodic azimuth). The circumsolar term `exp(−3χ)` has a
    /// cusp at the sun, which limits the convergence to algebraic. Measured against a rule
    /// eight times finer in both directions (768 × 1536), the relative error is below 4e-6
    /// for suns 2° to 89° high (largest, 3.5e-6, at 15°); the test
    /// `clear_sky_quadrature_has_converged` holds it under 1e-5 by doubling the rule, far
    /// inside the 0.1 % asked for.
    pub fn horizontal_irradiance(&self) -> [f64; 3] {
        let factor = self.relative_irradiance();
        self.zenith_radiance.map(|l| l * factor)
    }

    /// `E / Lz` of the model: closed form where there is one.
    fn relative_irradiance(&self) -> f64 {
        match self.model {
            SkyModel::Uniform => PI,
            SkyModel::CieOvercast => 7.0 * PI / 9.0,
            SkyModel::CieClear => self.relative_irradiance_numerical(QUADRATURE_MU, QUADRATURE_PHI),
        }
    }

    /// `∫ (L/Lz) cos θ dω` by the product rule described at [`Sky::horizontal_irradiance`],
    /// `n_mu` Gauss–Legendre nodes in cos θ by `n_phi` azimuths.
    fn relative_irradiance_numerical(&self, n_mu: usize, n_phi: usize) -> f64 {
        let (nodes, weights) = gauss_legendre_unit(n_mu);
        let d_phi = 2.0 * PI / n_phi as f64;
        let mut sum = 0.0;
        for (&mu, &w) in nodes.iter().zip(&weights) {
            let sin_theta = (1.0 - mu * mu).max(0.0).sqrt();
            // Half a step off the sun's azimuth or not, the periodic rule is as accurate; the
            // offset keeps no node exactly on the cusp at the sun.
            let ring: f64 = (0..n_phi)
                .map(|k| {
                    let phi = (k as f64 + 0.5) * d_phi;
                    let d = DVec3::new(sin_theta * phi.cos(), sin_theta * phi.sin(), mu);
                    self.relative_luminance(d)
                })
                .sum();
            // dω cos θ = dμ dφ · μ, and the integrand carries the μ.
            sum += w * mu * ring * d_phi;
        }
        sum
    }

    /// The sky of `model` whose horizontal irradiance ([`Sky::horizontal_irradiance`]) is
    /// `target` per channel, so that a sky can be given as "10 000 lux on the horizontal". A
    /// sky with a non-positive or non-finite integral (none of the models has one) gets a zero
    /// zenith radiance.
    pub fn with_horizontal_irradiance(
        model: SkyModel,
        sun_direction: DVec3,
        target: [f64; 3],
    ) -> Sky {
        let mut sky = Sky {
            model,
            zenith_radiance: [1.0; 3],
            sun_direction,
        };
        let factor = sky.relative_irradiance();
        let ok = factor.is_finite() && factor > 0.0;
        sky.zenith_radiance = target.map(|e| if ok { e / factor } else { 0.0 });
        sky
    }
}

/// Nodes and weights of the `n`-point Gauss–Legendre rule on [0, 1].
///
/// The nodes are the roots of the Legendre polynomial Pₙ, found by Newton's method from the
/// asymptotic first guess `cos(π (i − 1/4) / (n + 1/2))` (Abramowitz & Stegun 22.16.6 gives
/// the root bounds that make it converge); the weights are `2 / ((1 − x²) Pₙ'(x)²)`
/// (A&S 25.4.29). Both are mapped from [−1, 1] to [0, 1].
fn gauss_legendre_unit(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = Vec::with_capacity(n);
    let mut weights = Vec::with_capacity(n);
    for i in 1..=n {
        let mut x = (PI * (i as f64 - 0.25) / (n as f64 + 0.5)).cos();
        let mut derivative = 1.0;
        for _ in 0..100 {
            // Pₙ(x) and Pₙ₋₁(x) by the three-term recurrence (k+1)P_{k+1} = (2k+1)xP_k − kP_{k−1}.
            let (mut p0, mut p1) = (1.0, x);
            for k in 1..n {
                let k = k as f64;
                let p2 = ((2.0 * k + 1.0) * x * p1 - k * p0) / (k + 1.0);
                p0 = p1;
                p1 = p2;
            }
            let (pn, pn_1) = if n == 0 { (1.0, 0.0) } else { (p1, p0) };
            derivative = n as f64 * (x * pn - pn_1) / (x * x - 1.0);
            let step = pn / derivative;
            x -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        nodes.push(0.5 * (x + 1.0));
        weights.push(1.0 / ((1.0 - x * x) * derivative * derivative));
    }
    (nodes, weights)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sky(model: SkyModel, sun: DVec3) -> Sky {
        Sky {
            model,
            zenith_radiance: [1.0, 2.0, 0.5],
            sun_direction: sun,
        }
    }

    /// A sun at `elevation_deg` above the horizon, at azimuth 0 (towards +Y).
    fn sun_at(elevation_deg: f64) -> DVec3 {
        let e = elevation_deg.to_radians();
        DVec3::new(0.0, e.cos(), e.sin())
    }

    fn direction(zenith_deg: f64, azimuth_deg: f64) -> DVec3 {
        let (z, a) = (zenith_deg.to_radians(), azimuth_deg.to_radians());
        DVec3::new(z.sin() * a.sin(), z.sin() * a.cos(), z.cos())
    }

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        // An n-point rule is exact to degree 2n − 1; round-off is the only error (1e-13).
        let (x, w) = gauss_legendre_unit(8);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-13);
        let m15: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(15)).sum();
        assert!((m15 - 1.0 / 16.0).abs() < 1e-13, "{m15}");
    }

    #[test]
    fn uniform_sky_irradiance_is_pi_l() {
        let s = sky(SkyModel::Uniform, DVec3::Z);
        let e = s.horizontal_irradiance();
        for (e, l) in e.iter().zip(s.zenith_radiance) {
            assert!((e - PI * l).abs() < 1e-12);
        }
        assert_eq!(s.radiance(direction(80.0, 33.0)), s.zenith_radiance);
        assert_eq!(s.radiance(direction(95.0, 33.0)), [0.0; 3]);
    }

    #[test]
    fn overcast_sky_irradiance_is_seven_ninths_pi_lz() {
        let s = sky(SkyModel::CieOvercast, DVec3::Z);
        let e = s.horizontal_irradiance();
        for (e, l) in e.iter().zip(s.zenith_radiance) {
            assert!((e - 7.0 * PI / 9.0 * l).abs() < 1e-12);
        }
        // The horizon is a third as bright as the zenith.
        assert!((s.relative_luminance(direction(89.999_999, 0.0)) - 1.0 / 3.0).abs() < 1e-6);
    }

    #[test]
    fn numerical_quadrature_matches_the_closed_forms() {
        // Asked: 1e-4. Both integrands are polynomials in μ of degree ≤ 2 and constant in φ, so
        // the rule is exact up to round-off (1e-13).
        for (model, exact) in [
            (SkyModel::Uniform, PI),
            (SkyModel::CieOvercast, 7.0 * PI / 9.0),
        ] {
            let s = sky(model, sun_at(30.0));
            let numeric = s.relative_irradiance_numerical(QUADRATURE_MU, QUADRATURE_PHI);
            assert!(
                (numeric - exact).abs() < 1e-4 * exact,
                "{model:?}: {numeric}"
            );
            assert!((numeric - exact).abs() < 1e-12, "{model:?}: {numeric}");
        }
    }

    #[test]
    fn clear_sky_quadrature_has_converged() {
        // The rule's error is estimated by doubling the resolution in both directions; the
        // contract asks for 0.1 %, this demands 1e-5 (the measured change is at most 3.1e-6).
        for elevation in [2.0, 15.0, 40.0, 70.0, 89.0] {
            let s = sky(SkyModel::CieClear, sun_at(elevation));
            let coarse = s.relative_irradiance_numerical(QUADRATURE_MU, QUADRATURE_PHI);
            let fine = s.relative_irradiance_numerical(2 * QUADRATURE_MU, 2 * QUADRATURE_PHI);
            assert!(
                ((coarse - fine) / fine).abs() < 1e-5,
                "sun at {elevation}°: {coarse} vs {fine}"
            );
        }
    }

    #[test]
    fn clear_sky_is_one_at_the_zenith_and_symmetric_about_the_suns_plane() {
        for elevation in [10.0, 35.0, 60.0] {
            let s = sky(SkyModel::CieClear, sun_at(elevation));
            // Normalisation: exactly 1 up to round-off in the ratio of two equal products.
            assert!((s.relative_luminance(DVec3::Z) - 1.0).abs() < 1e-12);
            assert_eq!(s.radiance(DVec3::Z), s.zenith_radiance);
            // The sun lies in the y–z plane: mirroring x must not change the luminance (only
            // the rounding of the two directions' dot products differs, hence 1e-12).
            for &(z, a) in &[(20.0, 30.0), (70.0, 100.0), (85.0, 170.0), (45.0, 60.0)] {
                let l = s.relative_luminance(direction(z, a));
                let m = s.relative_luminance(direction(z, -a));
                assert!((l - m).abs() < 1e-12 * l, "{l} vs {m}");
            }
            assert_eq!(s.relative_luminance(direction(91.0, 0.0)), 0.0);
        }
    }

    /// The brightest and darkest of a 0.5° grid over the sky (zenith angles below 89.5°).
    fn extremes(s: &Sky) -> (DVec3, DVec3) {
        let mut bright = (f64::NEG_INFINITY, DVec3::Z);
        let mut dark = (f64::INFINITY, DVec3::Z);
        for i in 0..180 {
            for j in 0..720 {
                let d = direction(f64::from(i) * 0.5, f64::from(j) * 0.5);
                let l = s.relative_luminance(d);
                if l > bright.0 {
                    bright = (l, d);
                }
                if l < dark.0 {
                    dark = (l, d);
                }
            }
        }
        (bright.1, dark.1)
    }

    #[test]
    fn clear_sky_is_brightest_at_the_sun_and_darkest_about_ninety_degrees_away() {
        for elevation in [20.0, 45.0, 70.0] {
            let sun = sun_at(elevation);
            let s = sky(SkyModel::CieClear, sun);
            let (bright, dark) = extremes(&s);
            // The indicatrix peaks at χ = 0 and the gradation varies slowly, so the maximum is
            // at the sun to within the 0.5° grid (plus a little pull towards the horizon): 1°.
            let to_bright = bright.dot(sun).clamp(-1.0, 1.0).acos().to_degrees();
            assert!(
                to_bright < 1.0,
                "sun at {elevation}°: brightest {to_bright}° away"
            );
            // exp(−3χ) falls and cos² χ rises again: the indicatrix f alone is least at
            // χ ≈ 100°; the gradation brightens the sky towards the horizon, which pulls the
            // minimum up towards the zenith, in the sun's vertical plane opposite the sun. On
            // this grid it lies 89°, 80° and 69° from a sun 20°, 45° and 70° high: "about 90°
            // away", the more so the lower the sun. Bounds 65°–95° allow for the grid (0.5°).
            let to_dark = dark.dot(sun).clamp(-1.0, 1.0).acos().to_degrees();
            assert!(
                (65.0..=95.0).contains(&to_dark),
                "sun at {elevation}°: darkest {to_dark}° away"
            );
            assert!(dark.x.abs() < 0.01 && dark.y < 0.0, "{dark}");
        }
    }

    #[test]
    fn with_horizontal_irradiance_round_trips() {
        let target = [10_000.0, 12_000.0, 8_000.0];
        for model in [SkyModel::Uniform, SkyModel::CieOvercast, SkyModel::CieClear] {
            let s = Sky::with_horizontal_irradiance(model, sun_at(35.0), target);
            let e = s.horizontal_irradiance();
            for c in 0..3 {
                // The same factor divides and multiplies: round-off only.
                assert!((e[c] / target[c] - 1.0).abs() < 1e-12, "{model:?}: {e:?}");
            }
        }
        let s = Sky::with_horizontal_irradiance(SkyModel::Uniform, DVec3::Z, [PI; 3]);
        assert!((s.zenith_radiance[0] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn clear_sky_irradiance_per_zenith_luminance_is_plausible() {
        // A bound that follows from the definition alone: L/Lz lies between the sky's least
        // and greatest values, so E/Lz = ∫ (L/Lz) cos θ dω lies between π times them.
        let s = sky(SkyModel::CieClear, sun_at(30.0));
        let (bright, dark) = extremes(&s);
        let e = s.relative_irradiance_numerical(QUADRATURE_MU, QUADRATURE_PHI);
        assert!(e > PI * s.relative_luminance(dark) && e < PI * s.relative_luminance(bright));
    }
}
