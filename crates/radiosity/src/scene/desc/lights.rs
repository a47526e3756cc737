//! The `"lights"` of a scene file as plain data: point and spot lights, photometric
//! luminaires, the sun and the sky, before [`crate::scene::lights`] validates them. The format is
//! documented field by field in `docs/scene-format.md` ("Lights").

use super::Spectrum;
use serde::{Deserialize, Serialize};

/// One light that is not an emitting surface, tagged by `"type"`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "type", rename_all = "kebab-case")]
pub enum LightDesc {
    /// A point light shining equally in every direction.
    Point(PointLightDesc),
    /// A point light limited to a cone, with glTF's smooth falloff between its two angles.
    Spot(SpotLightDesc),
    /// A point luminaire whose candela distribution comes from an IES or EULUMDAT file.
    Luminaire(LuminaireDesc),
    /// The sun: parallel light from one direction.
    Sun(SunDesc),
    /// The sky: light from every direction above the horizon, at infinity.
    Sky(SkyDesc),
}

impl LightDesc {
    /// The name given, if any.
    pub fn name(&self) -> Option<&str> {
        match self {
            LightDesc::Point(d) => d.name.as_deref(),
            LightDesc::Spot(d) => d.name.as_deref(),
            LightDesc::Luminaire(d) => d.name.as_deref(),
            LightDesc::Sun(d) => d.name.as_deref(),
            LightDesc::Sky(d) => d.name.as_deref(),
        }
    }

    /// Gives it the name `name`.
    pub fn set_name(&mut self, name: String) {
        let slot = match self {
            LightDesc::Point(d) => &mut d.name,
            LightDesc::Spot(d) => &mut d.name,
            LightDesc::Luminaire(d) => &mut d.name,
            LightDesc::Sun(d) => &mut d.name,
            LightDesc::Sky(d) => &mut d.name,
        };
        *slot = Some(name);
    }
}

/// How bright a point, spot or luminaire is: exactly one of `intensity` (radiometric, per
/// channel), `candela` or `lumens` (photometric, with a `colour`).
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PointLightDesc {
    /// Name, for messages and the light-group default. Default `"light N"`.
    #[serde(default)]
    pub name: Option<String>,
    /// Light group (see `MaterialDesc::group`). Default `"lights"`.
    #[serde(default)]
    pub group: Option<String>,
    /// Position, in the scene's units.
    pub position: [f64; 3],
    /// Radiant intensity in W/sr per channel.
    #[serde(default)]
    pub intensity: Option<Spectrum>,
    /// Luminous intensity in candela (lm/sr), with `colour`.
    #[serde(default)]
    pub candela: Option<f64>,
    /// Luminous flux in lumens, with `colour`: the intensity is the flux over the solid angle
    /// the light shines into (4π for a point light).
    #[serde(default)]
    pub lumens: Option<f64>,
    /// Colour of a photometric light, linear RGB, scaled to a luminance of 1 (so it sets the
    /// hue, not the brightness). Default white.
    #[serde(default)]
    pub colour: Option<[f64; 3]>,
}

/// A spot light: a point light with a direction and cone angles.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpotLightDesc {
    /// As [`PointLightDesc::name`].
    #[serde(default)]
    pub name: Option<String>,
    /// As [`PointLightDesc::group`].
    #[serde(default)]
    pub group: Option<String>,
    /// Position, in the scene's units.
    pub position: [f64; 3],
    /// Direction of the cone's axis (any length). Give this or `target`.
    #[serde(default)]
    pub direction: Option<[f64; 3]>,
    /// A point on the cone's axis, in the scene's units. Give this or `direction`.
    #[serde(default)]
    pub target: Option<[f64; 3]>,
    /// Angle from the axis, in degrees, within which the intensity is full. Default 0.
    #[serde(default)]
    pub inner_cone: Option<f64>,
    /// Angle from the axis, in degrees, beyond which there is no light. Default 45.
    #[serde(default)]
    pub outer_cone: Option<f64>,
    /// As [`PointLightDesc::intensity`]: on the axis.
    #[serde(default)]
    pub intensity: Option<Spectrum>,
    /// As [`PointLightDesc::candela`]: on the axis.
    #[serde(default)]
    pub candela: Option<f64>,
    /// As [`PointLightDesc::lumens`]: the flux within the cone, falloff included.
    #[serde(default)]
    pub lumens: Option<f64>,
    /// As [`PointLightDesc::colour`].
    #[serde(default)]
    pub colour: Option<[f64; 3]>,
}

/// A luminaire described by a photometric file, placed and aimed.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LuminaireDesc {
    /// As [`PointLightDesc::name`].
    #[serde(default)]
    pub name: Option<String>,
    /// As [`PointLightDesc::group`].
    #[serde(default)]
    pub group: Option<String>,
    /// An IES LM-63 (`.ies`) or EULUMDAT (`.ldt`) file, relative to the scene file.
    pub file: String,
    /// Position of the photometric centre, in the scene's units.
    pub position: [f64; 3],
    /// Direction of the luminaire's nadir (γ = 0 in the file). Default [0, -1, 0] (down).
    #[serde(default)]
    pub aim: Option<[f64; 3]>,
    /// Turn in degrees of the file's C = 0 half-plane about the luminaire's axis,
    /// counter-clockwise seen from above the luminaire (from the side opposite its aim). At 0,
    /// C = 0 points along the scene's +x projected across the aim (+z for an aim along x).
    /// Default 0.
    #[serde(default)]
    pub rotate: Option<f64>,
    /// Factor on the file's candela values (a dimmer, or a maintenance factor). Default 1.
    #[serde(default)]
    pub dimming: Option<f64>,
    /// As [`PointLightDesc::colour`].
    #[serde(default)]
    pub colour: Option<[f64; 3]>,
    /// An area luminaire: the light is spread over the luminous opening the file states
    /// (length × width) as `area_samples` × `area_samples` points, each with its share of the
    /// candela; what a receiver close to a large luminaire sees. Default 1 (a point).
    #[serde(default)]
    pub area_samples: Option<u32>,
}

/// Which way is up and which way is north, for the sun and the sky.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SiteDesc {
    /// Latitude in degrees, north positive.
    pub latitude: f64,
    /// Longitude in degrees, east positive.
    pub longitude: f64,
    /// The instant, ISO 8601 with a UTC offset: "2026-06-21T12:00:00Z" or
    /// "2026-06-21T14:00+02:00".
    pub time: String,
}

/// The sun: its direction (given, or from a site and a time) and its irradiance.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SunDesc {
    /// As [`PointLightDesc::name`].
    #[serde(default)]
    pub name: Option<String>,
    /// As [`PointLightDesc::group`]. Default `"sun"`.
    #[serde(default)]
    pub group: Option<String>,
    /// Direction towards the sun (any length). Give this or `site`.
    #[serde(default)]
    pub direction: Option<[f64; 3]>,
    /// Where and when: the sun's direction is computed. Give this or `direction`.
    #[serde(default)]
    pub site: Option<SiteDesc>,
    /// Irradiance normal to the beam, W/m² per channel.
    #[serde(default)]
    pub irradiance: Option<Spectrum>,
    /// Illuminance normal to the beam, lux, with `colour`.
    #[serde(default)]
    pub lux: Option<f64>,
    /// As [`PointLightDesc::colour`].
    #[serde(default)]
    pub colour: Option<[f64; 3]>,
    /// The scene's up direction. Default [0, 1, 0].
    #[serde(default)]
    pub up: Option<[f64; 3]>,
    /// The scene's north (made perpendicular to `up`). Default [0, 0, -1].
    #[serde(default)]
    pub north: Option<[f64; 3]>,
}

/// The sky: a luminance distribution over the upper hemisphere, scaled by one value.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SkyDesc {
    /// As [`PointLightDesc::name`].
    #[serde(default)]
    pub name: Option<String>,
    /// As [`PointLightDesc::group`]. Default `"sky"`.
    #[serde(default)]
    pub group: Option<String>,
    /// `"uniform"` (default), `"cie-overcast"` or `"cie-clear"`.
    #[serde(default)]
    pub model: Option<String>,
    /// Zenith radiance, W/(m²·sr) per channel.
    #[serde(default)]
    pub radiance: Option<Spectrum>,
    /// Zenith luminance, cd/m², with `colour`.
    #[serde(default)]
    pub zenith_luminance: Option<f64>,
    /// The sky's irradiance on an unobstructed horizontal plane, W/m² per channel.
    #[serde(default)]
    pub horizontal_irradiance: Option<Spectrum>,
    /// The sky's illuminance on an unobstructed horizontal plane, lux, with `colour`.
    #[serde(default)]
    pub horizontal_illuminance: Option<f64>,
    /// As [`PointLightDesc::colour`].
    #[serde(default)]
    pub colour: Option<[f64; 3]>,
    /// Direction towards the sun, for `"cie-clear"`; default: the scene's sun.
    #[serde(default)]
    pub sun_direction: Option<[f64; 3]>,
    /// Reflectance of a ground plane below the horizon, lit by this sky and the sun (the
    /// radiance below the horizon is ρ·E_horizontal/π). Default: no ground (black).
    #[serde(default)]
    pub ground_reflectance: Option<f64>,
    /// As [`SunDesc::up`].
    #[serde(default)]
    pub up: Option<[f64; 3]>,
    /// As [`SunDesc::north`].
    #[serde(default)]
    pub north: Option<[f64; 3]>,
}
