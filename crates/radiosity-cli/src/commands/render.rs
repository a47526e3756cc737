//! `radiosity render`: solve and write an image.

use super::options;
use super::solve::summary;
use crate::args::RenderArgs;
use crate::progress::Bars;
use crate::scene_arg;
use anyhow::Result;
use radiosity::io::image_file::{encode_image, format_from_path, write_image};
use radiosity::pipeline::quality::Quality;
use radiosity::progress::Monitor;
use radiosity::render::{FinalGather, RenderOptions};
use radiosity::shade::Shading;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub fn run(args: &RenderArgs) -> Result<()> {
    let argument = args.scene.as_deref().unwrap_or("cornell");
    scene_arg::refuse_outputs_onto(argument, &args.output)?;
    let scene = scene_arg::load(argument, &args.mesh)?;
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.png", scene.name)));
    // Check what can be checked before the long work.
    let to_stdout = super::is_stdout(&output);
    if to_stdout {
        if args.false_colour.is_some() || args.progress_images.is_some() {
            anyhow::bail!(
                "-o - (standard output) takes the picture only. Fix: give a file name for \
                 --false-colour and --progress-images"
            );
        }
    } else if args.false_colour.is_some() {
        radiosity::tools::compare::check_png_path(&output)?;
    } else {
        let from_path = format_from_path(&output)?;
        if let Some(format) = args.format
            && format != from_path
        {
            anyhow::bail!(
                "{}: --format {} disagrees with the file's extension. Fix: leave --format out \
                 (the extension picks the format) or give the file a .{} name",
                output.display(),
                format.name(),
                format.name()
            );
        }
    }
    let camera = scene.camera(args.camera.as_deref())?;
    let quality = args.quality;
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
            (preset, shadow, gather, contact) => {
                let base = preset.unwrap_or_default();
                Some(FinalGather {
                    shadow_rays: shadow.unwrap_or(base.shadow_rays),
                    indirect_rays: gather.unwrap_or(base.indirect_rays),
                    contact_rays: contact.unwrap_or(base.contact_rays),
                })
            }
        }
    };
    let render_options = RenderOptions {
        samples_per_pixel: args.samples.unwrap_or(preset.samples_per_pixel),
        shading: Shading::from_flat_flag(args.flat),
        seed: args.mesh.seed,
        final_gather,
        ..preset
    };
    render_options.validate()?;

    let total = Instant::now();
    let mut frames = if args.shots.is_some() || args.progress_images.is_some() {
        Some(Frames::new(args, &output)?)
    } else {
        None
    };
    let mut solve_and_write = || -> Result<()> {
        let solved = match frames.as_mut() {
            Some(frames) => {
                solve_with_frames(args, &scene, &camera, &render_options, quality, frames)?
            }
            None => options::solve_with_elements(
                &scene,
                &args.mesh,
                &args.solver,
                quality.elements(),
                quality.pipeline_options().refine,
            )?,
        };
        render_and_write(
            args,
            &scene,
            &camera,
            &render_options,
            &output,
            &solved,
            total,
        )
    };
    let result = solve_and_write();
    if result.is_err()
        && let Some(frames) = &frames
    {
        frames.remove();
    }
    result
}

/// Renders the solved scene and writes the image, with the summary unless --quiet.
fn render_and_write(
    args: &RenderArgs,
    scene: &radiosity::scene::Scene,
    camera: &radiosity::scene::Camera,
    render_options: &RenderOptions,
    output: &std::path::Path,
    solved: &radiosity::pipeline::Solved,
    total: Instant,
) -> Result<()> {
    let bars = Bars::new(args.mesh.quiet);
    let monitor = Monitor {
        progress: &bars,
        cancel: Some(crate::signals::token()),
    };
    let t = Instant::now();
    let image = if args.false_colour.is_some() {
        let irradiance = solved.render_irradiance(scene, camera, render_options, monitor)?;
        let lux: Vec<f64> = irradiance
            .pixels
            .iter()
            .map(|p| radiosity::scene::lights::photometric(p.map(f64::from)))
            .collect();
        let picture = radiosity::tools::grid_image::grid_image(
            &lux,
            irradiance.width,
            irradiance.height,
            1,
            "lx",
        )?;
        radiosity::tools::compare::write_png(output, &picture)?;
        irradiance
    } else {
        let image = solved.render_scene(scene, camera, render_options, monitor)?;
        check_finite(output, &image)?;
        match args.format.filter(|_| super::is_stdout(output)) {
            Some(format) => {
                let bytes =
                    encode_image(Path::new("standard output"), format, &image, args.exposure)?;
                super::write_stdout(&bytes)?;
            }
            None => write_image(output, &image, args.exposure)?,
        }
        image
    };
    let render_seconds = t.elapsed().as_secs_f64();
    if !args.mesh.quiet {
        if let Some(state) = solved.progressive().filter(|s| !s.converged) {
            eprintln!(
                "note: {} is an intermediate state of progressive refinement, not the solution: \
                 {} shots, residual {:.1e} (tolerance {:.0e}); the {:.1} W not yet shot are shown \
                 as an ambient term of {:.3} W/m² (RGB mean, times each reflectance)",
                output.display(),
                state.shots,
                solved.solution().report.residual,
                solved.solution().report.tolerance,
                state.unshot_power.iter().sum::<f64>() / 3.0,
                state.ambient.iter().sum::<f64>() / 3.0,
            );
        }
        eprintln!(
            "wrote {} ({}×{}): {}; render {:.2} s; total {:.2} s",
            output.display(),
            image.width,
            image.height,
            summary(solved),
            render_seconds,
            total.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// Solves by progressive refinement with --shots and --progress-images, writing the frames.
fn solve_with_frames(
    args: &RenderArgs,
    scene: &radiosity::scene::Scene,
    camera: &radiosity::scene::Camera,
    render_options: &RenderOptions,
    quality: Quality,
    frames: &mut Frames,
) -> Result<radiosity::pipeline::Solved> {
    let mut hook = |prepared: &radiosity::pipeline::Prepared,
                    state: &radiosity::solve::Progressive<'_, '_>|
     -> radiosity::Result<()> {
        let Some(dir) = frames.dir.clone() else {
            return Ok(());
        };
        let image = prepared.render_radiosity(
            scene,
            &state.display_radiosity(),
            camera,
            render_options,
            Monitor::none(),
        )?;
        let path = dir.join(format!("shots-{:06}.{}", state.shots(), frames.extension));
        check_finite(&path, &image)?;
        write_image(&path, &image, args.exposure)?;
        frames.written.push(path);
        Ok(())
    };
    let every = args.every.unwrap_or(1);
    let hook: Option<radiosity::pipeline::PreparedFrameHook<'_>> = if args.progress_images.is_some()
    {
        Some((every, &mut hook))
    } else {
        None
    };
    let solved = options::solve_progressive(
        scene,
        &args.mesh,
        &args.solver,
        quality.elements(),
        quality.pipeline_options().refine,
        args.shots,
        hook,
    )?;
    if !args.mesh.quiet && !frames.written.is_empty() {
        eprintln!(
            "wrote {} images of the solve in progress to {}",
            frames.written.len(),
            frames
                .dir
                .as_ref()
                .map_or(String::new(), |d| d.display().to_string())
        );
    }
    Ok(solved)
}

/// The images of --progress-images: where they go and which were written, to remove them if
/// the run fails.
struct Frames {
    dir: Option<PathBuf>,
    /// The directory was made by this run (and is removed with the frames on failure).
    created: bool,
    extension: String,
    written: Vec<PathBuf>,
}

impl Frames {
    fn new(args: &RenderArgs, output: &std::path::Path) -> Result<Frames> {
        let extension = output
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("png")
            .to_ascii_lowercase();
        let mut created = false;
        if let Some(dir) = &args.progress_images {
            if dir.exists() && !dir.is_dir() {
                anyhow::bail!(
                    "{}: --progress-images names a file, not a directory. Fix: give a directory \
                     (it is created if missing)",
                    dir.display()
                );
            }
            if !dir.exists() {
                std::fs::create_dir_all(dir).map_err(|e| {
                    anyhow::anyhow!(
                        "{}: could not create the directory for --progress-images: {e}. Fix: \
                         check the path and its permissions",
                        dir.display()
                    )
                })?;
                created = true;
            }
        }
        Ok(Frames {
            dir: args.progress_images.clone(),
            created,
            extension,
            written: Vec::new(),
        })
    }

    /// Removes what this run wrote.
    fn remove(&self) {
        for path in &self.written {
            let _ = std::fs::remove_file(path);
        }
        if self.created
            && let Some(dir) = &self.dir
        {
            let _ = std::fs::remove_dir(dir);
        }
    }
}

/// Refuses a rendered image with a pixel that is not finite, before it is written: a PNG
/// would show it black or white and an EXR or PFM would hold `inf` that `compare` rejects
/// later, so an overflow is reported here instead of written silently.
fn check_finite(path: &std::path::Path, image: &radiosity::render::Image) -> radiosity::Result<()> {
    let bad = image
        .pixels
        .iter()
        .position(|p| p.iter().any(|v| !v.is_finite()));
    if let Some(index) = bad {
        let (x, y) = (index % image.width.max(1), index / image.width.max(1));
        return Err(radiosity::Error::Image {
            path: path.to_path_buf(),
            message: format!(
                "the rendered pixel (x {x}, y {y}) is {:?}, not finite, so nothing was written. \
                 Fix: lower the scene's emission and lights (their values overflow); this is \
                 a bug if they are moderate",
                image.pixels[index]
            ),
        });
    }
    Ok(())
}
