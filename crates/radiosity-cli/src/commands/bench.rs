//! `radiosity bench`: stage timings on the Cornell box at fixed element counts.

use crate::args::BenchArgs;
use crate::progress::Bars;
use anyhow::Result;
use radiosity::bench::{CaseReport, run_case};
use radiosity::error::human_bytes;
use radiosity::formfactor::FormFactorOptions;
use radiosity::progress::Monitor;
use radiosity::render::RenderOptions;
use std::io::Write;

pub fn run(args: &BenchArgs) -> Result<()> {
    let scene = radiosity::scene::builtin::cornell_box();
    let bars = Bars::new(args.quiet);
    let monitor = Monitor {
        progress: &bars,
        cancel: None,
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
    if args.json {
        let text = serde_json::to_string_pretty(&serde_json::json!({
            "threads": rayon::current_num_threads(),
            "cases": reports,
        }))?;
        writeln!(std::io::stdout().lock(), "{text}")?;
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
