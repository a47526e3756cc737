//! The solution document: per-surface radiosity with the solve's reports, as `radiosity solve`
//! writes it and Python's `Solution.to_json()` returns it. One type serves both, so that the
//! two cannot drift apart; its keys are a contract (new ones may be added, none renamed).

use crate::check::CheckReport;
use crate::error::{Error, Result};
use crate::formfactor::FormFactorReport;
use crate::pipeline::{Solved, StageTimes};
use crate::scene::Scene;
use crate::solve::hierarchical::HierarchyReport;
use crate::solve::{SolveReport, SolverKind, surface_radiosity};
use serde::Serialize;

/// The solution of one scene, ready to serialise ([`SolutionDocument::to_json`]).
#[derive(Clone, Debug, Serialize)]
pub struct SolutionDocument<'a> {
    /// The independent path-traced check of the solution (`solve --check`), if one was run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub check: Option<CheckReport>,
    /// Elements of the mesh that was solved (after any refinement).
    pub elements: usize,
    /// What the dense form-factor stage did (`None` for the hierarchical solver).
    pub form_factors: Option<&'a FormFactorReport>,
    /// Nodes, links and rays of a hierarchical solve (`None` for a dense one).
    pub hierarchy: Option<&'a HierarchyReport>,
    /// With two light groups or more, their names, in the order of each surface's
    /// `group_radiosity` (a solve per group: [`crate::solve::groups`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub light_groups: Option<&'a [String]>,
    /// The scene's lights that are not surfaces (point, spot, luminaire, sun, sky), with their
    /// flux; absent when there are none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub lights: Vec<LightEntry<'a>>,
    /// Peak resident memory of the process so far (Linux `VmHWM`), in bytes, for sizing runs.
    pub peak_memory_bytes: Option<u64>,
    /// What the solver did: iterations, residuals, time.
    pub report: &'a SolveReport,
    /// The scene's short name.
    pub scene: &'a str,
    /// `"dense"` or `"hierarchical"`: which kind of solver the options resolved to.
    pub solver_choice: &'static str,
    /// Every surface of the scene, in the scene's order.
    pub surfaces: Vec<SurfaceEntry<'a>>,
    /// Wall time of each stage, in seconds.
    pub times: &'a StageTimes,
    /// The units of the numbers above.
    pub units: Units,
}

/// One light that is not a surface.
#[derive(Clone, Debug, Serialize)]
pub struct LightEntry<'a> {
    /// Its name in the scene.
    pub name: &'a str,
    /// `"point"` (spots and luminaires too), `"sun"` or `"sky"`.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// Its light group.
    pub group: &'a str,
    /// Luminous flux in lumens, integrated over its intensity (`null` for the sun and sky).
    pub flux_lm: Option<f64>,
    /// A luminaire's flux as its photometric file states it, times the dimming.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stated_flux_lm: Option<f64>,
}

/// One surface's area-averaged radiosity.
#[derive(Clone, Debug, Serialize)]
pub struct SurfaceEntry<'a> {
    /// Geometric area of one side, m².
    pub area: f64,
    /// With photometric values asked for: the front's mean illuminance in lux,
    /// 683 · Y(H) with H = (B − E)/ρ the irradiance per channel; `null` where the surface
    /// reflects nothing in some channel (its irradiance cannot be told from its radiosity).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub illuminance_lx: Option<Option<f64>>,
    /// With photometric values asked for: the front's mean luminance in cd/m²,
    /// 683 · Y(B) / π (an ideal diffuse surface's luminance is the same from every side).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub luminance_cd_m2: Option<f64>,
    /// Mean radiosity of the back side of a two-sided surface, W/m² per channel (RGB).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub back_radiosity: Option<[f64; 3]>,
    /// With two light groups or more, the front's mean radiosity of each group alone, in the
    /// order of the document's `light_groups` (they sum to `radiosity`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub group_radiosity: Option<Vec<[f64; 3]>>,
    /// The surface's name in the scene.
    pub name: &'a str,
    /// Mean radiosity of the front side, W/m² per channel (RGB).
    pub radiosity: [f64; 3],
}

/// The units the document's numbers are in.
#[derive(Clone, Debug, Serialize)]
pub struct Units {
    /// `"m^2"`.
    pub area: &'static str,
    /// `"W/m^2 (radiance is radiosity/pi)"`.
    pub radiosity: &'static str,
    /// With photometric values: how they are made from the radiometric ones.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub photometric: Option<&'static str>,
}

/// How the photometric values are made, for readers of the JSON.
pub const PHOTOMETRIC_UNITS: &str = "luminance_cd_m2 = 683 * Y(radiosity) / pi, illuminance_lx = 683 * Y(irradiance); Y = 0.2126 R + 0.7152 G + 0.0722 B (Rec. 709)";

impl<'a> SolutionDocument<'a> {
    /// The document of `solved`, a solution of `scene`, without a check.
    pub fn new(scene: &'a Scene, solved: &'a Solved) -> SolutionDocument<'a> {
        let mesh = solved.prepared().mesh();
        let per_surface = surface_radiosity(mesh, &solved.solution().radiosity);
        let per_group = solved
            .groups()
            .map_or_else(Vec::new, |g| g.surface_radiosity(mesh));
        let surfaces = scene
            .surfaces
            .iter()
            .zip(per_surface)
            .enumerate()
            .map(|(i, (s, r))| SurfaceEntry {
                area: r.area,
                illuminance_lx: None,
                luminance_cd_m2: None,
                back_radiosity: r.back,
                group_radiosity: (!per_group.is_empty())
                    .then(|| per_group.iter().map(|g: &Vec<_>| g[i].front).collect()),
                name: &s.name,
                radiosity: r.front,
            })
            .collect();
        SolutionDocument {
            check: None,
            elements: mesh.len(),
            form_factors: solved.prepared().form_factors().map(|ff| &ff.report),
            hierarchy: solved.hierarchy(),
            light_groups: solved.groups().map(|g| g.names.as_slice()),
            lights: scene
                .lights
                .iter()
                .map(|l| LightEntry {
                    name: &l.name,
                    kind: match l.kind {
                        crate::scene::lights::LightKind::Point { .. } => "point",
                        crate::scene::lights::LightKind::Sun { .. } => "sun",
                        crate::scene::lights::LightKind::Sky(_) => "sky",
                    },
                    group: &l.group,
                    flux_lm: l.flux_lm,
                    stated_flux_lm: l.stated_flux_lm,
                })
                .collect(),
            peak_memory_bytes: crate::memory::peak_resident_bytes(),
            report: &solved.solution().report,
            scene: &scene.name,
            solver_choice: if solved.prepared().solver() == SolverKind::Hierarchical {
                "hierarchical"
            } else {
                "dense"
            },
            surfaces,
            times: solved.prepared().times(),
            units: Units {
                area: "m^2",
                radiosity: "W/m^2 (radiance is radiosity/pi)",
                photometric: None,
            },
        }
    }

    /// Adds each surface's mean luminance (cd/m²) and illuminance (lux) of its front side
    /// (`solve --photometric`).
    pub fn with_photometry(mut self, scene: &Scene, solved: &Solved) -> SolutionDocument<'a> {
        use crate::scene::lights::photometric;
        let mesh = solved.prepared().mesh();
        let b = &solved.solution().radiosity;
        let reflectance = crate::mesh::reflectance::element_reflectances(scene, mesh);
        let emission = crate::mesh::reflectance::element_emissions(scene, mesh);
        for (s, entry) in self.surfaces.iter_mut().enumerate() {
            let (mut area, mut h, mut known) = (0.0, [0.0; 3], true);
            for &id in &mesh.surface_elements[s] {
                let i = id.0 as usize;
                let e = mesh.element(id);
                if e.side != crate::mesh::Side::Front {
                    continue;
                }
                area += e.area;
                for c in 0..3 {
                    if reflectance[i][c] > 0.0 {
                        h[c] += e.area * (b[i][c] - emission[i][c]).max(0.0) / reflectance[i][c];
                    } else {
                        known = false;
                    }
                }
            }
            entry.luminance_cd_m2 = Some(photometric(entry.radiosity) / std::f64::consts::PI);
            entry.illuminance_lx = Some((known && area > 0.0).then(|| photometric(h) / area));
        }
        self.units.photometric = Some(PHOTOMETRIC_UNITS);
        self
    }

    /// Pretty-printed JSON with a final newline, every object's keys in alphabetical order
    /// (as the command line has always written it).
    pub fn to_json(&self) -> Result<String> {
        // Through a `Value`, whose maps are sorted, so that nested reports' keys are too.
        let value = serde_json::to_value(self).map_err(not_serialisable)?;
        let mut text = serde_json::to_string_pretty(&value).map_err(not_serialisable)?;
        text.push('\n');
        Ok(text)
    }
}

/// Serialising plain numbers, strings and maps with string keys does not fail (serde_json
/// writes a non-finite float as null); this is here so that a change of the types cannot
/// turn into a panic.
fn not_serialisable(error: serde_json::Error) -> Error {
    Error::InvalidOption {
        problem: format!("the solution cannot be written as JSON: {error}"),
        fix: "report this as a bug, with the scene".into(),
    }
}
