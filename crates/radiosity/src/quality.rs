//! Quality presets: meshing, final gather and sampling chosen together, so that one word
//! trades time for accuracy. Figures for the Cornell box are in BENCHMARKS.md.

use crate::mesh::MeshOptions;
use crate::pipeline::PipelineOptions;
use crate::render::{FinalGather, RenderOptions};

/// How hard to work for the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Quality {
    /// The interpolated solution on a coarse mesh, no gather: a quick look (within 5 % of a
    /// converged path tracer on the Cornell box, relative mean absolute error).
    Draft,
    /// A coarse solve with a final gather of direct light (shadow rays per pixel sample), the
    /// solved indirect irradiance interpolated, and indirect light gathered near contact
    /// lines.
    #[default]
    Default,
    /// The default's gather on a finer solve, with twice the shadow rays and four times the
    /// contact rays. (Gathering indirect light at every sample, `indirect_rays`, measured no
    /// better on the Cornell box at several times the cost: its noise offsets its gain.)
    High,
}

impl Quality {
    /// Target element count of the solve.
    pub fn elements(self) -> usize {
        match self {
            Quality::Draft => 1000,
            Quality::Default => 1000,
            Quality::High => 2000,
        }
    }

    /// Anti-aliasing samples per pixel.
    pub fn samples_per_pixel(self) -> usize {
        match self {
            Quality::Draft => 4,
            Quality::Default => 16,
            Quality::High => 16,
        }
    }

    /// The final gather, if any.
    pub fn final_gather(self) -> Option<FinalGather> {
        match self {
            Quality::Draft => None,
            Quality::Default => Some(FinalGather {
                shadow_rays: 4,
                indirect_rays: 0,
                contact_rays: 8,
            }),
            Quality::High => Some(FinalGather {
                shadow_rays: 8,
                indirect_rays: 0,
                contact_rays: 32,
            }),
        }
    }

    /// Pipeline options of the preset (every stage up to the solution).
    pub fn pipeline_options(self) -> PipelineOptions {
        PipelineOptions {
            mesh: MeshOptions {
                target_elements: self.elements(),
                ..Default::default()
            },
            ..Default::default()
        }
    }

    /// Render options of the preset for an image of `width` × `height`.
    pub fn render_options(self, width: usize, height: usize) -> RenderOptions {
        RenderOptions {
            width,
            height,
            samples_per_pixel: self.samples_per_pixel(),
            final_gather: self.final_gather(),
            ..Default::default()
        }
    }
}
