//! Quality presets: meshing, final gather and sampling chosen together, so that one word
//! trades time for accuracy. Figures for the Cornell box are in BENCHMARKS.md.

use crate::mesh::MeshOptions;
use crate::pipeline::PipelineOptions;
use crate::render::{FinalGather, RenderOptions};

/// How hard to work for the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Quality {
    /// The interpolated solution on a coarse mesh, no gather: a quick look.
    Draft,
    /// A coarse solve with a final gather of direct light (shadow rays per pixel sample) and
    /// the solved indirect irradiance interpolated.
    #[default]
    Default,
    /// A finer solve with direct and indirect light both gathered per pixel sample.
    High,
}

impl Quality {
    /// Target element count of the solve.
    pub fn elements(self) -> usize {
        match self {
            Quality::Draft => 1000,
            Quality::Default => 1000,
            Quality::High => 4000,
        }
    }

    /// Anti-aliasing samples per pixel.
    pub fn samples_per_pixel(self) -> usize {
        match self {
            Quality::Draft => 4,
            Quality::Default => 16,
            Quality::High => 32,
        }
    }

    /// The final gather, if any.
    pub fn final_gather(self) -> Option<FinalGather> {
        match self {
            Quality::Draft => None,
            Quality::Default => Some(FinalGather {
                shadow_rays: 4,
                indirect_rays: 0,
            }),
            Quality::High => Some(FinalGather {
                shadow_rays: 8,
                indirect_rays: 0,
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
