//! `radiosity bench`: stage timings on the Cornell box at fixed element counts.

use crate::args::BenchArgs;
use crate::progress::Bars;
use anyhow::Result;
use radiosity::error::human_bytes;
use radiosity::formfactor::FormFactorOptions;
use radiosity::progress::Monitor;
use radiosity::render::RenderOptions;
use radiosity::solve::hierarchical::HierarchicalOptions;
use radiosity::tools::bench::{
    CaseReport, HierarchicalCaseReport, run_case, run_hierarchical_case,
};
use std::io::Write;

pub fn run(args: &BenchArgs) -> Result<()> {
    let scene = radiosity::scene::builtin::cornell_box();
    let bars = Bars::new(args.quiet);
    let monitor = Monitor {
        progress: &bars,
        cancel: Some(crate::signals::token()),
    };
    let render = RenderOptions {
        width: args.width,
        height: args.height,
        ..Default::default()
    };
    let mut reports = Vec::new();
    for &elements in &args.elements {
        let name = format!("cornell-{elements}");
        if !args.quiet {
            eprintln!("running {name}");
        }
        let report = run_case(
            &name,
            &scene,
            elements,
            &FormFactorOptions::default(),
            &render,
            monitor,
        )?;
        if !args.json {
            print_case(&report)?;
        }
        reports.push(report);
    }
    // Each case is the solver at its stated leaf count: no subdivision below the mesh,
    // which would grow the leaves by up to the default growth and time two solves.
    let hierarchical = HierarchicalOptions {
        link_error: args.link_error,
        subdivision_rounds: 0,
        ..Default::default()
    };
    let mut hierarchical_reports = Vec::new();
    let mut cases: Vec<(String, radiosity::scene::Scene, usize)> = args
        .hierarchical
        .iter()
        .map(|&n| (format!("cornell-hierarchical-{n}"), scene.clone(), n))
        .collect();
    for path in &args.scenes {
        let loaded = radiosity::io::scene_file::load_scene(path)?;
        for warning in &loaded.warnings {
            if !args.quiet {
                eprintln!("warning: {warning}");
            }
        }
        // The default target: big models get one element per face, which is the point.
        cases.push((
            path.display().to_string(),
            loaded,
            radiosity::mesh::MeshOptions::default().target_elements,
        ));
    }
    for (name, case_scene, elements) in &cases {
        if !args.quiet {
            eprintln!("running {name}");
        }
        let report =
            run_hierarchical_case(name, case_scene, *elements, &hierarchical, &render, monitor)?;
        if !args.json {
            print_hierarchical_case(&report)?;
        }
        hierarchical_reports.push(report);
    }
    if args.json {
        let text = serde_json::to_string_pretty(&serde_json::json!({
            "threads": rayon::current_num_threads(),
            "cases": reports,
            "hierarchical_cases": hierarchical_reports,
        }))?;
        writeln!(std::io::stdout().lock(), "{text}")?;
    }
    Ok(())
}

fn print_hierarchical_case(r: &HierarchicalCaseReport) -> Result<()> {
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "{} ({} leaf elements from {} surfaces, hierarchical, link error {})",
        r.name, r.elements, r.surfaces, r.link_error
    )?;
    writeln!(
        out,
        "  mesh {:.3} s, BVH {:.3} s; linking {:.2} s ({} links: {} between leaves, {} with a \
         cluster; {} passes; {} rays, {:.2} M/s); iteration {:.2} s ({} sweeps)",
        r.mesh_seconds,
        r.bvh_seconds,
        r.link_seconds,
        r.links,
        r.leaf_links,
        r.cluster_links,
        r.refinement_passes,
        r.visibility_rays,
        r.visibility_rays_per_second / 1e6,
        r.iterate_seconds,
        r.sweeps
    )?;
    writeln!(
        out,
        "  solve {:.2} s; render {:.2} s; whole {:.2} s",
        r.solve_seconds, r.render_seconds, r.pipeline_seconds
    )?;
    if let Some(peak) = r.peak_memory_bytes {
        writeln!(out, "  peak memory {}", human_bytes(peak))?;
    }
    Ok(())
}

fn print_case(r: &CaseReport) -> Result<()> {
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "{} ({} elements, {} triangles, {} threads)",
        r.name,
        r.elements,
        r.triangles,
        rayon::current_num_threads()
    )?;
    writeln!(
        out,
        "  mesh {:.3} s, BVH {:.3} s",
        r.mesh_seconds, r.bvh_seconds
    )?;
    writeln!(
        out,
        "  form factors {:.2} s, {} rays ({:.2} M/s in the stage); occlusion rays alone {:.2} M/s",
        r.form_factor_seconds,
        r.form_factor_rays,
        r.form_factor_rays_per_second / 1e6,
        r.occlusion_rays_per_second / 1e6
    )?;
    for s in &r.solvers {
        writeln!(
            out,
            "  {:<12} {:>4} sweeps {:.3} s (residual {:.1e})",
            s.solver, s.sweeps, s.seconds, s.residual
        )?;
    }
    writeln!(
        out,
        "  render {}×{} {:.2} s; whole `radiosity render` {:.2} s",
        r.render_width, r.render_height, r.render_seconds, r.pipeline_seconds
    )?;
    if let Some(peak) = r.peak_memory_bytes {
        writeln!(out, "  peak memory {}", human_bytes(peak))?;
    }
    Ok(())
}
