//! `radiosity solve`: per-surface radiosity as JSON.

use super::options;
use crate::args::SolveArgs;
use crate::scene_arg;
use anyhow::Result;
use radiosity::check::CheckOptions;
use radiosity::io::atomic::refuse_overwriting_input;
use radiosity::io::solution_file::SolutionDocument;
use radiosity::pipeline::Solved;
use radiosity::scene::Scene;

pub fn run(args: &SolveArgs) -> Result<()> {
    let check = args.check.then(|| CheckOptions {
        samples: args.check_samples,
        target_relative_error: args
            .check_target_error
            .unwrap_or(CheckOptions::default().target_relative_error),
        seed: args.mesh.seed,
    });
    if let Some(options) = &check {
        // Refuse bad check options before the solve spends time.
        options.validate()?;
    }
    scene_arg::refuse_outputs_onto(&args.scene, args.output.iter().chain(&args.elements_out))?;
    if let (Some(output), Some(elements)) = (&args.output, &args.elements_out)
        && !super::is_stdout(output)
    {
        refuse_overwriting_input(elements, output, "--output file")?;
    }
    let scene = scene_arg::load(&args.scene, &args.mesh)?;
    let solved = options::solve_with_progress(&scene, &args.mesh, &args.solver, &args.quality)?;
    if let Some(path) = &args.elements_out {
        let csv = elements_csv(&scene, &solved);
        radiosity::io::atomic::write_bytes_atomically(
            path,
            "writing the element table",
            csv.as_bytes(),
        )?;
    }
    let mut document = SolutionDocument::new(&scene, &solved);
    if args.photometric {
        document = document.with_photometry(&scene, &solved);
    }
    if let Some(options) = &check {
        document.check = Some(super::check::run_check(
            &scene,
            &solved,
            options,
            args.mesh.quiet,
        )?);
    }
    let text = document.to_json()?;
    match args.output.as_deref().filter(|p| !super::is_stdout(p)) {
        Some(path) => {
            radiosity::io::atomic::write_bytes_atomically(
                path,
                "writing the solution",
                text.as_bytes(),
            )?;
            if !args.mesh.quiet {
                eprintln!("wrote {} ({})", path.display(), summary(&solved));
            }
        }
        None => super::write_stdout(text.as_bytes())?,
    }
    Ok(())
}

pub fn summary(solved: &Solved) -> String {
    let r = &solved.solution().report;
    let transport = match (solved.prepared().form_factors(), &solved.hierarchy()) {
        (Some(ff), _) => format!(
            "form factors {:.2} s ({:.1} M rays/s)",
            ff.report.seconds,
            ff.report.rays_per_second / 1e6
        ),
        (None, Some(h)) => format!(
            "{} links in {:.2} s ({:.1} M rays/s)",
            h.links,
            h.link_seconds,
            h.rays_per_second / 1e6
        ),
        (None, None) => String::new(),
    };
    // Scaled senders mean unsound factors (usually coincident or overlapping surfaces):
    // worth a user's look even though the solve is stable.
    let bound = r.power_bound.map_or(String::new(), |b| {
        format!(
            "; {} senders scaled down so that no bounce gains power (largest share {:.3}: \
             look for coincident or overlapping surfaces)",
            b.capped_senders, b.max_share
        )
    });
    let groups = solved.groups().map_or(String::new(), |g| {
        format!(
            "; {} light groups solved in {:.2} s more",
            g.names.len(),
            g.seconds
        )
    });
    format!(
        "{} elements; {transport}; {} {} sweeps to residual {:.1e} in {:.2} s{bound}{groups}",
        solved.prepared().mesh().len(),
        r.solver,
        r.iterations,
        r.residual,
        r.seconds
    )
}

/// One row per element: id, surface, side, area (m²), centroid (m), unit normal and
/// radiosity (W/m²).
fn elements_csv(scene: &Scene, solved: &Solved) -> String {
    use std::fmt::Write as _;
    let mesh = solved.prepared().mesh();
    let mut out = String::from("element,surface,side,area_m2,cx,cy,cz,nx,ny,nz,r,g,b\n");
    for (i, e) in mesh.elements.iter().enumerate() {
        let b = solved.solution().radiosity[i];
        let side = match e.side {
            radiosity::mesh::Side::Front => "front",
            radiosity::mesh::Side::Back => "back",
        };
        let name = super::viewfactors::csv_field(&scene.surfaces[e.surface.0 as usize].name);
        let (c, n) = (e.centroid, e.normal);
        let _ = writeln!(
            out,
            "{i},{name},{side},{},{},{},{},{},{},{},{},{},{}",
            e.area, c.x, c.y, c.z, n.x, n.y, n.z, b[0], b[1], b[2]
        );
    }
    out
}
