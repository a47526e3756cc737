//! `radiosity render`: solve and write an image.

use super::options;
use super::solve::summary;
use crate::args::{QualityArg, RenderArgs};
use crate::progress::Bars;
use crate::scene_arg;
use anyhow::Result;
use radiosity::io::image_file::{format_from_path, write_image};
use radiosity::progress::Monitor;
use radiosity::quality::Quality;
use radiosity::render::{FinalGather, RenderOptions};
use radiosity::shade::Shading;
use std::path::PathBuf;
use std::time::Instant;

pub fn run(args: &RenderArgs) -> Result<()> {
    let scene = scene_arg::load(args.scene.as_deref().unwrap_or("cornell"), &args.mesh)?;
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.png", scene.name)));
    // Check what can be checked before the long work.
    format_from_path(&output)?;
    let camera = scene.camera(args.camera.as_deref())?;
    let quality = match args.quality {
        QualityArg::Draft => Quality::Draft,
        QualityArg::Default => Quality::Default,
        QualityArg::High => Quality::High,
    };
    // The preset first, then whatever was given explicitly.
    let preset = quality.render_options(args.width, args.height);
    let final_gather = if args.no_gather {
        None
    } else {
        match (
            preset.final_gather,
            args.shadow_rays,
            args.gather_rays,
            args.contact_rays,
        ) {
            (preset, None, None, None) => preset,
            (preset, shadow, gather, contact) => Some(FinalGather {
                shadow_rays: shadow.unwrap_or(preset.map_or(4, |p| p.shadow_rays)),
                indirect_rays: gather.unwrap_or(preset.map_or(0, |p| p.indirect_rays)),
                contact_rays: contact.unwrap_or(preset.map_or(0, |p| p.contact_rays)),
            }),
        }
    };
    let render_options = RenderOptions {
        samples_per_pixel: args.samples.unwrap_or(preset.samples_per_pixel),
        shading: if args.flat {
            Shading::Flat
        } else {
            Shading::Smooth
        },
        seed: args.mesh.seed,
        final_gather,
        ..preset
    };
    render_options.validate()?;

    let total = Instant::now();
    let solved = options::solve_with_elements(
        &scene,
        &args.mesh,
        &args.solver,
        quality.elements(),
        quality.pipeline_options().refine,
    )?;
    let bars = Bars::new(args.mesh.quiet);
    let monitor = Monitor {
        progress: &bars,
        cancel: None,
    };
    let t = Instant::now();
    let image = solved.render_scene(&scene, &camera, &render_options, monitor)?;
    let render_seconds = t.elapsed().as_secs_f64();
    write_image(&output, &image, args.exposure)?;
    if !args.mesh.quiet {
        eprintln!(
            "wrote {} ({}×{}): {}; render {:.2} s; total {:.2} s",
            output.display(),
            image.width,
            image.height,
            summary(&solved),
            render_seconds,
            total.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
