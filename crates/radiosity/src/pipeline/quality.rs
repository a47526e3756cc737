//! Quality presets: meshing, final gather and sampling chosen together, so that one word
//! trades time for accuracy. Figures for the Cornell box are in BENCHMARKS.md.

use crate::mesh::MeshOptions;
use crate::pipeline::PipelineOptions;
use crate::render::{FinalGather, RenderOptions};
use crate::solve::adaptive::RefineOptions;

/// How hard to work for the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Quality {
    /// The interpolated solution on a coarse mesh, no gather: a quick look (within 5 % of a
    /// converged path tracer on the Cornell box, relative mean absolute error).
    Draft,
    /// A coarse solve with a final gather of direct light (shadow rays per pixel sample), the
    /// solved indirect irradiance interpolated, and indirect light gathered near contact
    /// lines from the contact field (every bounce across the contact, finer than the
    /// elements).
    #[default]
    Default,
    /// The default's gather on an adaptively refined solve, with twice the shadow rays and
    /// four times the contact rays. (Gathering indirect light at every sample, `indirect_rays`, measured no
    /// better on the Cornell box at several times the cost: its noise offsets its gain.)
    High,
}

crate::error::names!(Quality, "quality", {
    Draft => "draft",
    Default => "default",
    High => "high",
});

impl Quality {
    /// Target element count of the base mesh (before adaptive subdivision).
    pub fn elements(self) -> usize {
        match self {
            Quality::Draft => 1000,
            Quality::Default => 1000,
            Quality::High => 1000,
        }
    }

    /// Adaptive subdivision of the preset. `high`: two rounds of splitting at contact lines
    /// and sharp shadow edges, then two where the solved luminance of neighbours differs by
    /// more than 30 % (each followed by a solve), down to 1/64 of the base element area; its
    /// 1 000 base elements become 4 159 on the Cornell box, and every surface's solved
    /// radiosity comes within 0.7 % of a path tracer (with one gradient round to 1/16 of the
    /// area, 2 830 elements, the short block's dark front face was 1.7 % too bright). The
    /// other presets do none: on the Cornell box every setting measured either took the
    /// default preset past its 2 s or, with a coarser base mesh to pay for it, its large
    /// surfaces past 1 % of the Monte Carlo gather the tests used then (BENCHMARKS.md).
    pub fn refine(self) -> RefineOptions {
        match self {
            Quality::Draft | Quality::Default => RefineOptions::default(),
            Quality::High => RefineOptions {
                shadow_rounds: 2,
                gradient_rounds: 2,
                gradient_threshold: 0.3,
                max_depth: 3,
                ..RefineOptions::default()
            },
        }
    }

    /// Target element count of the base mesh of `solve`, `export` and `check` (which have no
    /// image): `draft` is the uniform 2 000 elements those commands used before they had
    /// presets.
    pub fn solve_elements(self) -> usize {
        match self {
            Quality::Draft => 2000,
            Quality::Default => 1000,
            Quality::High => 2000,
        }
    }

    /// Adaptive subdivision for a solution that is read for its numbers (`solve`, `export`,
    /// `check`). `default` refines as the render's `high` preset does, from 1 000 elements,
    /// `high` the same from 2 000. On the Cornell box (`radiosity check`, BENCHMARKS.md) the
    /// uniform 2 000 of `draft` leave the short block's dark face +8 % against the path
    /// tracer (1.5 s), `default` every surface within 0.9 % (4 198 elements: 0.19 %
    /// area-weighted, short_side_2 +0.89 %; 9 s on free cores, 36 s under load), `high`
    /// within 0.8 % (8 250 elements, 35 s): the dense matrix is recomputed after each
    /// gradient round.
    /// Either stops where a round would pass the dense limit (see
    /// [`RefineOptions::max_elements`]); the hierarchical solver does not refine this way
    /// but subdivides below the mesh by its own error estimate
    /// ([`crate::solve::hierarchical::HierarchicalOptions::subdivision_rounds`]).
    pub fn solve_refine(self) -> RefineOptions {
        match self {
            Quality::Draft => RefineOptions::default(),
            Quality::Default | Quality::High => Quality::High.refine(),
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
            refine: self.refine(),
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
