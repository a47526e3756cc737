//! Lights that are not emitting surfaces, validated: point and spot lights, photometric
//! luminaires, the sun and the sky, all in radiometric units per colour channel (W/sr, W/m²,
//! W/(m²·sr)), with the photometric conversion stated once here.
//!
//! Photometry: a linear-RGB radiometric value X has the luminous value
//! [`LUMENS_PER_WATT`] · Y(X), with Y the Rec. 709 / sRGB luminance weights
//! ([`LUMINANCE_WEIGHTS`]; ITU-R BT.709-6, table 3 item 3.3). 683 lm/W is the luminous
//! efficacy that defines the candela (SI brochure, 9th ed.: 540 THz). So a light given in
//! candela, lumens or lux with a `colour` gets, per channel, value × colour / Y(colour) / 683:
//! its luminous value is exactly the one given, and the colour sets only the hue.

use super::Scene;
use super::desc::Spectrum;
use super::desc::lights::{
    LightDesc, LuminaireDesc, PointLightDesc, SkyDesc, SpotLightDesc, SunDesc,
};
use super::photometry::CandelaDistribution;
use super::sky::{Sky, SkyModel};
use glam::{DMat3, DVec3};
use std::f64::consts::PI;
use std::path::Path;
use std::sync::Arc;

/// The most points along each side of an area luminaire's opening (`area_samples`).
pub const MAX_AREA_SAMPLES: u32 = 16;

/// Lumens per watt of radiant power at 540 THz: the factor from radiometric to photometric.
pub const LUMENS_PER_WATT: f64 = 683.0;

/// Weights of linear R, G and B in luminance Y (Rec. 709 primaries, D65 white).
pub const LUMINANCE_WEIGHTS: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// Luminance weight Y of a linear-RGB value.
pub fn luminance(rgb: [f64; 3]) -> f64 {
    (0..3).map(|c| LUMINANCE_WEIGHTS[c] * rgb[c]).sum()
}

/// The photometric value of a radiometric RGB one: lm for W, cd for W/sr, lux for W/m²,
/// cd/m² for W/(m²·sr).
pub fn photometric(rgb: [f64; 3]) -> f64 {
    LUMENS_PER_WATT * luminance(rgb)
}

/// A light that is not a surface.
#[derive(Clone, Debug)]
pub struct Light {
    /// Name, for messages.
    pub name: String,
    /// Light group: the lights (and emitting surfaces) dimmed together.
    pub group: String,
    /// What it is and where.
    pub kind: LightKind,
    /// Luminous flux it emits in lumens (point, spot and luminaire; `None` for the sun and
    /// the sky, which are at infinity): 683 · Y of the radiant flux ∫ I dω.
    pub flux_lm: Option<f64>,
    /// A luminaire's flux as its photometric file states it (times the dimming), to compare
    /// with `flux_lm`, which integrates the file's candela table.
    pub stated_flux_lm: Option<f64>,
}

/// The kinds of light.
#[derive(Clone, Debug)]
pub enum LightKind {
    /// A point source: radiant intensity `intensity` · [`Emission::factor`] towards each
    /// direction, W/sr per channel.
    Point {
        /// Position in metres.
        position: DVec3,
        /// W/sr per channel: on the axis for a spot, per candela of the file for a luminaire.
        intensity: [f64; 3],
        /// How the intensity varies with direction.
        emission: Emission,
        /// An area luminaire's sub-sources: offsets (m, scene frame) from `position` of
        /// points that each carry `intensity / opening.len()`, spread over the luminous
        /// opening; empty for a single point.
        opening: Vec<DVec3>,
    },
    /// Parallel light from `direction` (unit, towards the sun), `irradiance` W/m² per channel
    /// on a plane normal to the beam.
    Sun {
        /// Unit vector towards the sun, in the scene's frame.
        direction: DVec3,
        /// W/m² per channel normal to the beam.
        irradiance: [f64; 3],
    },
    /// A sky at infinity.
    Sky(SkyLight),
}

/// How a point source's intensity varies with direction.
#[derive(Clone, Debug)]
pub enum Emission {
    /// The same in every direction.
    Isotropic,
    /// glTF `KHR_lights_punctual`'s spot: full within `cos_inner` of the axis, none beyond
    /// `cos_outer`, and between them the square of the linear ramp in cos θ.
    Spot {
        /// Unit axis of the cone.
        axis: DVec3,
        /// cos of the inner cone angle.
        cos_inner: f64,
        /// cos of the outer cone angle (< cos_inner).
        cos_outer: f64,
    },
    /// A candela table in the luminaire's frame.
    Photometric {
        /// Candela by direction in the luminaire's frame.
        distribution: Arc<CandelaDistribution>,
        /// Scene directions to the luminaire's frame (nadir −z, C = 0 along +x).
        to_local: DMat3,
    },
}

impl Emission {
    /// The factor on the light's intensity towards unit `direction` (away from the light).
    pub fn factor(&self, direction: DVec3) -> f64 {
        match self {
            Emission::Isotropic => 1.0,
            Emission::Spot {
                axis,
                cos_inner,
                cos_outer,
            } => spot_falloff(axis.dot(direction), *cos_inner, *cos_outer),
            Emission::Photometric {
                distribution,
                to_local,
            } => distribution.candela(*to_local * direction),
        }
    }
}

/// glTF's spot falloff at cos θ = `cos_angle` from the axis: ((cos θ − cos o)/(cos i − cos o))²
/// clamped to [0, 1] (KHR_lights_punctual, "Inner and Outer Cone Angles").
pub fn spot_falloff(cos_angle: f64, cos_inner: f64, cos_outer: f64) -> f64 {
    let scale = 1.0 / (cos_inner - cos_outer).max(1e-3);
    let t = ((cos_angle - cos_outer) * scale).clamp(0.0, 1.0);
    t * t
}

/// A sky, with its frame and optional ground.
#[derive(Clone, Debug)]
pub struct SkyLight {
    /// The luminance model, in its local frame (+z zenith, +y north, +x east).
    pub sky: Sky,
    /// Scene directions to the sky's local frame.
    pub to_local: DMat3,
    /// Reflectance of the ground plane below the horizon (0: none, black).
    pub ground_reflectance: f64,
    /// Radiance below the horizon, W/(m²·sr) per channel: ρ_ground · E_horizontal / π, with
    /// E_horizontal this sky's and the scene's suns' on an unobstructed horizontal plane.
    pub ground_radiance: [f64; 3],
}

impl SkyLight {
    /// Radiance arriving from unit scene direction `direction` (pointing away from the
    /// receiver, towards the sky), W/(m²·sr) per channel.
    pub fn radiance(&self, direction: DVec3) -> [f64; 3] {
        let local = self.to_local * direction;
        if local.z > 0.0 {
            self.sky.radiance(local)
        } else {
            self.ground_radiance
        }
    }
}

impl Light {
    /// Radiant intensity (W/sr per channel) of a point source towards unit `direction`.
    pub fn intensity_towards(&self, direction: DVec3) -> [f64; 3] {
        match &self.kind {
            LightKind::Point {
                intensity,
                emission,
                ..
            } => {
                let f = emission.factor(direction);
                intensity.map(|i| i * f)
            }
            _ => [0.0; 3],
        }
    }
}

/// What validation needs besides a light's own fields.
pub(super) struct LightContext<'a> {
    /// Metres per scene unit.
    pub scale: f64,
    /// The scene file (for messages).
    pub source: &'a str,
    /// The folder photometric files are relative to (`None`: a scene given as a string).
    pub base_dir: Option<&'a Path>,
    /// Reads a photometric file (the scene loader's guarded reader).
    pub read_file: &'a dyn Fn(&Path) -> std::io::Result<Vec<u8>>,
}

/// A light's fault: which field, what is wrong, and the fix.
pub(super) type Fault = (String, String);

/// Validates the scene's `"lights"` in order; the sky's clear model takes the direction of
/// the scene's first sun when it gives none.
pub(super) fn lights_from_desc(
    descs: &[LightDesc],
    context: &LightContext<'_>,
) -> std::result::Result<Vec<Light>, crate::error::Error> {
    let mut lights = Vec::with_capacity(descs.len());
    let mut names = std::collections::HashSet::new();
    for (index, desc) in descs.iter().enumerate() {
        let (given, default_group) = match desc {
            LightDesc::Point(d) => (d.name.clone(), "lights"),
            LightDesc::Spot(d) => (d.name.clone(), "lights"),
            LightDesc::Luminaire(d) => (d.name.clone(), "lights"),
            LightDesc::Sun(d) => (d.name.clone(), "sun"),
            LightDesc::Sky(d) => (d.name.clone(), "sky"),
        };
        let name = given.unwrap_or_else(|| format!("light {}", index + 1));
        let element = format!("light {name:?} (number {} in \"lights\")", index + 1);
        let invalid = |(problem, fix): Fault| crate::error::Error::InvalidScene {
            file: context.source.to_string(),
            element: element.clone(),
            problem,
            fix,
        };
        if name.is_empty() {
            return Err(invalid((
                "the light has an empty name".into(),
                "give it a non-empty \"name\", or leave the name out".into(),
            )));
        }
        if !names.insert(name.clone()) {
            return Err(invalid((
                "the name is used by another light".into(),
                "give every light a unique \"name\"".into(),
            )));
        }
        let group_given = match desc {
            LightDesc::Point(d) => d.group.clone(),
            LightDesc::Spot(d) => d.group.clone(),
            LightDesc::Luminaire(d) => d.group.clone(),
            LightDesc::Sun(d) => d.group.clone(),
            LightDesc::Sky(d) => d.group.clone(),
        };
        if group_given.as_deref() == Some("") {
            return Err(invalid((
                "the light group's name is empty".into(),
                "give \"group\" a name, or remove it".into(),
            )));
        }
        let group = group_given.unwrap_or_else(|| default_group.to_string());
        let first_sun = lights.iter().find_map(|l: &Light| match l.kind {
            LightKind::Sun { direction, .. } => Some(direction),
            _ => None,
        });
        let mut stated_flux_lm = None;
        let kind = match desc {
            LightDesc::Point(d) => point_light(d, context.scale),
            LightDesc::Spot(d) => spot_light(d, context.scale),
            LightDesc::Luminaire(d) => luminaire(d, context, &mut stated_flux_lm),
            LightDesc::Sun(d) => sun(d),
            LightDesc::Sky(d) => sky(d, first_sun),
        }
        .map_err(invalid)?;
        let flux_lm = match &kind {
            LightKind::Point {
                intensity,
                emission,
                ..
            } => Some(
                photometric(*intensity)
                    * match emission {
                        Emission::Isotropic => 4.0 * PI,
                        Emission::Spot {
                            cos_inner,
                            cos_outer,
                            ..
                        } => spot_solid_angle(*cos_inner, *cos_outer),
                        Emission::Photometric { distribution, .. } => distribution.flux_lm(),
                    },
            ),
            _ => None,
        };
        lights.push(Light {
            name,
            group,
            kind,
            flux_lm,
            stated_flux_lm,
        });
    }
    light_ground(&mut lights);
    Ok(lights)
}

/// Sets each sky's ground radiance ρ_g · E_h / π from the horizontal irradiance of the sky
/// and of every sun above its horizon (the ground is an unobstructed plane at infinity).
fn light_ground(lights: &mut [Light]) {
    let suns: Vec<(DVec3, [f64; 3])> = lights
        .iter()
        .filter_map(|l| match l.kind {
            LightKind::Sun {
                direction,
                irradiance,
            } => Some((direction, irradiance)),
            _ => None,
        })
        .collect();
    // The suns' light on the ground goes to the first sky with a ground only: the skies'
    // radiances add up, and each sun lights the one ground plane once.
    let mut suns_placed = false;
    for light in lights.iter_mut() {
        if let LightKind::Sky(sky) = &mut light.kind {
            let mut horizontal = sky.sky.horizontal_irradiance();
            let with_suns = sky.ground_reflectance > 0.0 && !suns_placed;
            suns_placed |= with_suns;
            for (direction, irradiance) in suns.iter().filter(|_| with_suns) {
                let elevation_sine = (sky.to_local * *direction).z.max(0.0);
                for c in 0..3 {
                    horizontal[c] += irradiance[c] * elevation_sine;
                }
            }
            let rho = sky.ground_reflectance;
            sky.ground_radiance = horizontal.map(|e| rho * e / PI);
        }
    }
}

fn finite_point(p: [f64; 3], field: &str, scale: f64) -> std::result::Result<DVec3, Fault> {
    let v = DVec3::from_array(p);
    if !v.is_finite() {
        return Err((
            format!("\"{field}\" {p:?} is not finite"),
            format!("give \"{field}\" as three finite numbers in the scene's units"),
        ));
    }
    Ok(v * scale)
}

fn unit_direction(d: [f64; 3], field: &str) -> std::result::Result<DVec3, Fault> {
    let v = DVec3::from_array(d);
    let length = v.length();
    if !(length.is_finite() && length > 1e-12) {
        return Err((
            format!("\"{field}\" {d:?} has no direction (zero or not finite)"),
            format!("give \"{field}\" as three finite numbers, not all 0"),
        ));
    }
    Ok(v / length)
}

/// Colour scaled to a luminance of 1, for photometric values.
fn chromaticity(colour: Option<[f64; 3]>) -> std::result::Result<[f64; 3], Fault> {
    let c = colour.unwrap_or([1.0; 3]);
    let y = luminance(c);
    if c.iter().any(|v| !v.is_finite() || *v < 0.0) || y.is_nan() || y <= 0.0 {
        return Err((
            format!("\"colour\" {c:?} is negative, not finite or black"),
            "give \"colour\" as linear RGB of 0 or more with some green or red in it, e.g. \
             [1, 0.9, 0.8]; the brightness comes from the photometric value"
                .into(),
        ));
    }
    Ok(c.map(|v| v / y))
}

/// The largest value a light's intensity, power, irradiance or radiance may have, in its own
/// unit, as for a material's emission ([`super::MAX_EMISSION`]): values near `f64::MAX`
/// overflow in what is derived from them (flux over 4π, irradiance at a point close by).
const MAX_LIGHT_VALUE: f64 = super::MAX_EMISSION;

fn too_large(field: &str, value: String, unit: &str) -> Fault {
    (
        format!("\"{field}\" {value} is too large: above {MAX_LIGHT_VALUE:e} {unit} it overflows"),
        format!("give \"{field}\" as at most {MAX_LIGHT_VALUE:e} {unit}"),
    )
}

fn non_negative_rgb(s: Spectrum, field: &str, unit: &str) -> std::result::Result<[f64; 3], Fault> {
    let rgb = s.rgb();
    if rgb.iter().any(|v| !v.is_finite() || *v < 0.0) {
        return Err((
            format!("\"{field}\" {rgb:?} is negative or not finite"),
            format!("give \"{field}\" as 0 or more {unit} per channel"),
        ));
    }
    if rgb.iter().any(|v| *v > MAX_LIGHT_VALUE) {
        return Err(too_large(field, format!("{rgb:?}"), unit));
    }
    Ok(rgb)
}

fn non_negative(v: f64, field: &str, unit: &str) -> std::result::Result<f64, Fault> {
    if !v.is_finite() || v < 0.0 {
        return Err((
            format!("\"{field}\" {v} is negative or not finite"),
            format!("give \"{field}\" as 0 or more {unit}"),
        ));
    }
    if v > MAX_LIGHT_VALUE {
        return Err(too_large(field, format!("{v:e}"), unit));
    }
    Ok(v)
}

/// The one brightness of a point, spot or luminaire: W/sr per channel, given as `intensity`
/// or as `candela`, or as `lumens` over `solid_angle` (the intensity-weighted solid angle the
/// light shines into, sr).
fn point_brightness(
    intensity: Option<Spectrum>,
    candela: Option<f64>,
    lumens: Option<f64>,
    colour: Option<[f64; 3]>,
    solid_angle: f64,
) -> std::result::Result<[f64; 3], Fault> {
    let given = [intensity.is_some(), candela.is_some(), lumens.is_some()];
    if given.iter().filter(|&&g| g).count() != 1 {
        return Err((
            "a point or spot light needs exactly one of \"intensity\", \"candela\" and \"lumens\""
                .into(),
            "give \"intensity\" in W/sr per channel, or \"candela\" (cd) or \"lumens\" (lm) \
             with an optional \"colour\""
                .into(),
        ));
    }
    if let Some(i) = intensity {
        if colour.is_some() {
            return Err((
                "\"colour\" goes with \"candela\" or \"lumens\", not with \"intensity\"".into(),
                "give the colour in \"intensity\" itself (W/sr per channel)".into(),
            ));
        }
        return non_negative_rgb(i, "intensity", "W/sr");
    }
    let hue = chromaticity(colour)?;
    let cd = match (candela, lumens) {
        (Some(cd), _) => non_negative(cd, "candela", "cd")?,
        (_, Some(lm)) => non_negative(lm, "lumens", "lm")? / solid_angle,
        _ => 0.0,
    };
    Ok(hue.map(|h| cd * h / LUMENS_PER_WATT))
}

fn point_light(d: &PointLightDesc, scale: f64) -> std::result::Result<LightKind, Fault> {
    Ok(LightKind::Point {
        position: finite_point(d.position, "position", scale)?,
        intensity: point_brightness(d.intensity, d.candela, d.lumens, d.colour, 4.0 * PI)?,
        emission: Emission::Isotropic,
        opening: Vec::new(),
    })
}

/// ∫ falloff dω over the sphere for glTF's spot (sr): 2π ∫ f(cos θ) d(cos θ), by Simpson's
/// rule over cos θ in [cos o, cos i] (the falloff is a quadratic there, so it is exact) plus
/// the full cap inside the inner cone.
fn spot_solid_angle(cos_inner: f64, cos_outer: f64) -> f64 {
    // Where the falloff reaches 1: the inner cone, or further in when cos i − cos o is below
    // the falloff's clamp of 1e-3 (then the ramp is the clamped one, up to cos θ = 1).
    let full = (cos_outer + (cos_inner - cos_outer).max(1e-3)).min(1.0);
    let cap = 2.0 * PI * (1.0 - full);
    let ramp = |c: f64| spot_falloff(c, cos_inner, cos_outer);
    let mid = 0.5 * (full + cos_outer);
    let simpson = (full - cos_outer) / 6.0 * (ramp(cos_outer) + 4.0 * ramp(mid) + ramp(full));
    cap + 2.0 * PI * simpson
}

fn spot_light(d: &SpotLightDesc, scale: f64) -> std::result::Result<LightKind, Fault> {
    let position = finite_point(d.position, "position", scale)?;
    let axis = match (d.direction, d.target) {
        (Some(direction), None) => unit_direction(direction, "direction")?,
        (None, Some(target)) => {
            let target = finite_point(target, "target", scale)?;
            unit_direction((target - position).to_array(), "target − position")?
        }
        _ => {
            return Err((
                "a spot light needs exactly one of \"direction\" and \"target\"".into(),
                "give \"direction\" (the cone's axis) or \"target\" (a point on it)".into(),
            ));
        }
    };
    let inner = d.inner_cone.unwrap_or(0.0);
    let outer = d.outer_cone.unwrap_or(45.0);
    if !(inner.is_finite() && outer.is_finite() && 0.0 <= inner && inner < outer && outer <= 90.0) {
        return Err((
            format!("cone angles inner {inner}° and outer {outer}° are not 0 ≤ inner < outer ≤ 90"),
            "give \"inner_cone\" below \"outer_cone\", both in degrees from the axis, the \
             outer at most 90"
                .into(),
        ));
    }
    let (cos_inner, cos_outer) = (inner.to_radians().cos(), outer.to_radians().cos());
    Ok(LightKind::Point {
        position,
        intensity: point_brightness(
            d.intensity,
            d.candela,
            d.lumens,
            d.colour,
            spot_solid_angle(cos_inner, cos_outer),
        )?,
        emission: Emission::Spot {
            axis,
            cos_inner,
            cos_outer,
        },
        opening: Vec::new(),
    })
}

/// The frame of a luminaire aimed along `aim` (nadir) and turned by `rotate` degrees: scene
/// directions to local ones (nadir −z, C = 0 along +x).
fn luminaire_frame(aim: DVec3, rotate_deg: f64) -> DMat3 {
    let up = -aim;
    let reference = if aim.x.abs() > 0.9 {
        DVec3::Z
    } else {
        DVec3::X
    };
    let c0 = (reference - reference.dot(aim) * aim).normalize();
    let (s, c) = rotate_deg.to_radians().sin_cos();
    // Counter-clockwise seen from above: a right-handed turn about `up`.
    let x = c0 * c + up.cross(c0) * s;
    let y = up.cross(x);
    // Rows are the local axes, so the matrix takes scene directions to local ones.
    DMat3::from_cols(x, y, up).transpose()
}

fn luminaire(
    d: &LuminaireDesc,
    context: &LightContext<'_>,
    stated_flux_lm: &mut Option<f64>,
) -> std::result::Result<LightKind, Fault> {
    let position = finite_point(d.position, "position", context.scale)?;
    let aim = unit_direction(d.aim.unwrap_or([0.0, -1.0, 0.0]), "aim")?;
    let rotate = d.rotate.unwrap_or(0.0);
    if !rotate.is_finite() {
        return Err((
            "\"rotate\" is not finite".into(),
            "give \"rotate\" in degrees".into(),
        ));
    }
    let dimming = non_negative(d.dimming.unwrap_or(1.0), "dimming", "(a factor)")?;
    let hue = chromaticity(d.colour)?;
    let Some(base) = context.base_dir else {
        return Err((
            format!(
                "the photometric file {:?} needs a scene file to be relative to",
                d.file
            ),
            "load the scene from a file in the folder that holds the photometric file".into(),
        ));
    };
    let photometry =
        super::photometry::read_photometry_with(&base.join(&d.file), context.read_file).map_err(
            |e| {
                (
                    format!("its photometric file cannot be used: {e}"),
                    "fix the file, or point \"file\" at another one".to_string(),
                )
            },
        )?;
    *stated_flux_lm = photometry.stated_flux_lm.map(|f| f * dimming);
    let to_local = luminaire_frame(aim, rotate);
    let opening = match d.area_samples.unwrap_or(1) {
        1 => Vec::new(),
        n @ 2..=MAX_AREA_SAMPLES => {
            // LM-63: length along the C = 0–180 plane (local x), width along C = 90–270
            // (local y); EULUMDAT's length and width likewise.
            let [width, length, _] = photometry.luminous_size_m;
            if !(width > 0.0 && length > 0.0) {
                return Err((
                    format!(
                        "\"area_samples\" {n} asks to spread the light over the luminous \
                         opening, but {:?} states none (width {width} m, length {length} m)",
                        d.file
                    ),
                    "leave \"area_samples\" out (a point source), or use a file that states \
                     its opening"
                        .into(),
                ));
            }
            let to_scene = to_local.transpose();
            let step = |k: u32, size: f64| ((f64::from(k) + 0.5) / f64::from(n) - 0.5) * size;
            (0..n)
                .flat_map(|i| (0..n).map(move |j| (i, j)))
                .map(|(i, j)| to_scene * DVec3::new(step(i, length), step(j, width), 0.0))
                .collect()
        }
        n => {
            return Err((
                format!("\"area_samples\" {n} is not between 1 and {MAX_AREA_SAMPLES}"),
                "give the number of points along each side of the luminous opening, e.g. 4".into(),
            ));
        }
    };
    Ok(LightKind::Point {
        position,
        intensity: hue.map(|h| h * dimming / LUMENS_PER_WATT),
        emission: Emission::Photometric {
            distribution: Arc::new(photometry.distribution),
            to_local,
        },
        opening,
    })
}

/// Scene directions to the site's frame (+z up, +y north, +x east).
fn site_frame(up: Option<[f64; 3]>, north: Option<[f64; 3]>) -> std::result::Result<DMat3, Fault> {
    let up = unit_direction(up.unwrap_or([0.0, 1.0, 0.0]), "up")?;
    let north = DVec3::from_array(north.unwrap_or([0.0, 0.0, -1.0]));
    let north = north - north.dot(up) * up;
    if !north.is_finite() || north.length() <= 1e-9 {
        return Err((
            "\"north\" is zero, not finite or along \"up\"".into(),
            "give \"north\" as a direction across \"up\"".into(),
        ));
    }
    let north = north.normalize();
    let east = north.cross(up);
    Ok(DMat3::from_cols(east, north, up).transpose())
}

fn sun(d: &SunDesc) -> std::result::Result<LightKind, Fault> {
    let to_local = site_frame(d.up, d.north)?;
    let direction = match (&d.direction, &d.site) {
        (Some(direction), None) => unit_direction(*direction, "direction")?,
        (None, Some(site)) => {
            let utc = super::time::parse_utc(&site.time).map_err(|problem| {
                (
                    format!("\"time\" {:?}: {problem}", site.time),
                    "give the time as ISO 8601 with its offset, e.g. \"2026-06-21T12:00:00Z\" \
                     or \"2026-06-21T14:00+02:00\""
                        .to_string(),
                )
            })?;
            let angles = super::sky::sun_position(site.latitude, site.longitude, utc).map_err(
                |problem| {
                    (
                        problem,
                        "give latitude in [−90, 90] and longitude in [−180, 180] degrees"
                            .to_string(),
                    )
                },
            )?;
            if angles.elevation_deg <= 0.0 {
                return Err((
                    format!(
                        "the sun is {:.1}° below the horizon at that time and place",
                        -angles.elevation_deg
                    ),
                    "pick a time of day when the sun is up, or leave the sun out".into(),
                ));
            }
            to_local.transpose() * angles.direction()
        }
        _ => {
            return Err((
                "the sun needs exactly one of \"direction\" and \"site\"".into(),
                "give \"direction\" (towards the sun) or \"site\" (latitude, longitude, time)"
                    .into(),
            ));
        }
    };
    let irradiance = match (d.irradiance, d.lux) {
        (Some(e), None) if d.colour.is_none() => non_negative_rgb(e, "irradiance", "W/m²")?,
        (None, Some(lux)) => {
            let hue = chromaticity(d.colour)?;
            let lux = non_negative(lux, "lux", "lx")?;
            hue.map(|h| lux * h / LUMENS_PER_WATT)
        }
        _ => {
            return Err((
                "the sun needs exactly one of \"irradiance\" (without \"colour\") and \"lux\""
                    .into(),
                "give \"irradiance\" in W/m² per channel, or \"lux\" with an optional \
                 \"colour\", both normal to the beam"
                    .into(),
            ));
        }
    };
    Ok(LightKind::Sun {
        direction,
        irradiance,
    })
}

fn sky(d: &SkyDesc, scene_sun: Option<DVec3>) -> std::result::Result<LightKind, Fault> {
    let to_local = site_frame(d.up, d.north)?;
    let model = match d.model.as_deref().unwrap_or("uniform") {
        "uniform" => SkyModel::Uniform,
        "cie-overcast" => SkyModel::CieOvercast,
        "cie-clear" => SkyModel::CieClear,
        other => {
            return Err((
                format!("unknown sky model {other:?}"),
                "use \"uniform\", \"cie-overcast\" or \"cie-clear\"".into(),
            ));
        }
    };
    let sun_scene = match d.sun_direction {
        Some(s) => Some(unit_direction(s, "sun_direction")?),
        None => scene_sun,
    };
    let sun_local = match (model, sun_scene) {
        (SkyModel::CieClear, None) => {
            return Err((
                "a clear sky needs the sun's direction".into(),
                "give \"sun_direction\", or put a \"sun\" light before the sky".into(),
            ));
        }
        (_, Some(s)) => to_local * s,
        (_, None) => DVec3::Z,
    };
    let given = [
        d.radiance.is_some(),
        d.zenith_luminance.is_some(),
        d.horizontal_irradiance.is_some(),
        d.horizontal_illuminance.is_some(),
    ];
    if given.iter().filter(|&&g| g).count() != 1 {
        return Err((
            "a sky needs exactly one of \"radiance\", \"zenith_luminance\", \
             \"horizontal_irradiance\" and \"horizontal_illuminance\""
                .into(),
            "give the zenith's radiance (W/(m²·sr)) or luminance (cd/m²), or the sky's \
             irradiance (W/m²) or illuminance (lux) on an unobstructed horizontal plane"
                .into(),
        ));
    }
    let radiometric = d.radiance.is_some() || d.horizontal_irradiance.is_some();
    if radiometric && d.colour.is_some() {
        return Err((
            "\"colour\" goes with a photometric value, not a radiometric one".into(),
            "give the colour in the radiometric value itself (per channel)".into(),
        ));
    }
    let hue = chromaticity(d.colour)?;
    let sky = if let Some(r) = d.radiance {
        Sky {
            model,
            zenith_radiance: non_negative_rgb(r, "radiance", "W/(m²·sr)")?,
            sun_direction: sun_local,
        }
    } else if let Some(l) = d.zenith_luminance {
        let l = non_negative(l, "zenith_luminance", "cd/m²")?;
        Sky {
            model,
            zenith_radiance: hue.map(|h| l * h / LUMENS_PER_WATT),
            sun_direction: sun_local,
        }
    } else {
        let target = match (d.horizontal_irradiance, d.horizontal_illuminance) {
            (Some(e), _) => non_negative_rgb(e, "horizontal_irradiance", "W/m²")?,
            (_, Some(lux)) => {
                let lux = non_negative(lux, "horizontal_illuminance", "lx")?;
                hue.map(|h| lux * h / LUMENS_PER_WATT)
            }
            _ => [0.0; 3],
        };
        Sky::with_horizontal_irradiance(model, sun_local, target)
    };
    let ground = match d.ground_reflectance {
        None => 0.0,
        Some(g) if g.is_finite() && (0.0..1.0).contains(&g) => g,
        Some(g) => {
            return Err((
                format!("\"ground_reflectance\" {g} is outside [0, 1)"),
                "give the ground's reflectance, e.g. 0.2 for grass or concrete".into(),
            ));
        }
    };
    // The ground's radiance needs the suns too: set once all lights are known
    // (`light_ground`).
    Ok(LightKind::Sky(SkyLight {
        ground_reflectance: ground,
        ground_radiance: [0.0; 3],
        sky,
        to_local,
    }))
}

impl Scene {
    /// True when the scene has a light of any kind: an emitting surface or a light.
    pub fn is_lit(&self) -> bool {
        self.has_emitter() || !self.lights.is_empty()
    }
}
