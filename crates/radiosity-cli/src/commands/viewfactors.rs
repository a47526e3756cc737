//! `radiosity viewfactors`: the surface-to-surface view-factor matrix.

use super::options;
use crate::args::{FormatArg, ViewFactorArgs};
use crate::progress::Bars;
use crate::scene_arg;
use anyhow::Result;
use radiosity::formfactor::surfaces::{SurfaceViewFactors, surface_view_factors};
use radiosity::pipeline::prepare;
use radiosity::progress::Monitor;
use std::fmt::Write as _;

pub fn run(args: &ViewFactorArgs) -> Result<()> {
    scene_arg::refuse_outputs_onto(&args.scene, &args.output)?;
    let scene = scene_arg::load(&args.scene, &args.mesh)?;
    let format = args.format.unwrap_or_else(|| match &args.output {
        Some(p)
            if p.extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("json")) =>
        {
            FormatArg::Json
        }
        _ => FormatArg::Csv,
    });
    let mut opts = options::pipeline(&args.mesh, None);
    // Surface view factors are sums of the dense matrix's entries.
    opts.solve.solver = radiosity::solve::SolverKind::GaussSeidel;
    let bars = Bars::new(args.mesh.quiet);
    let monitor = Monitor {
        progress: &bars,
        cancel: Some(crate::signals::token()),
    };
    let mut prepared = prepare(&scene, &opts, monitor).map_err(dense_advice)?;
    let dense = prepared
        .dense_parts(&scene, monitor)
        .map_err(dense_advice)?;
    let vf = surface_view_factors(&scene, dense.mesh, dense.form_factors);
    let text = match format {
        FormatArg::Json => {
            let mut s = serde_json::to_string_pretty(&vf)?;
            s.push('\n');
            s
        }
        FormatArg::Csv => to_csv(&vf),
    };
    match args.output.as_deref().filter(|p| !super::is_stdout(p)) {
        Some(path) => {
            radiosity::io::atomic::write_bytes_atomically(
                path,
                "writing the view factors",
                text.as_bytes(),
            )?;
            if !args.mesh.quiet {
                let ff = &dense.form_factors.report;
                eprintln!(
                    "wrote {} ({} surfaces from {} elements, {:.2} s)",
                    path.display(),
                    vf.surfaces.len(),
                    dense.mesh.len(),
                    ff.seconds
                );
            }
        }
        None => super::write_stdout(text.as_bytes())?,
    }
    Ok(())
}

/// The memory guard's advice for a dense matrix names `--solver hierarchical`, which
/// `viewfactors` does not take (its sums need the dense matrix): the advice for this command
/// instead.
fn dense_advice(error: radiosity::Error) -> radiosity::Error {
    match error {
        radiosity::Error::OutOfMemory {
            what,
            needed_bytes,
            available_bytes,
            ..
        } if what.contains("dense form-factor matrix") => radiosity::Error::OutOfMemory {
            what,
            needed_bytes,
            available_bytes,
            fix: "view factors are sums of the dense matrix, which `viewfactors` always builds: \
                  ask for fewer elements (`elements=N`), or a larger --max-element-area, or \
                  give a scene with fewer surfaces (each surface has at least one element)"
                .into(),
        },
        other => other,
    }
}

/// One row per surface: its name, its area in m², F to every surface, and the row sum.
fn to_csv(vf: &SurfaceViewFactors) -> String {
    let mut out = String::from("surface,area_m2");
    for name in &vf.surfaces {
        let _ = write!(out, ",{}", csv_field(name));
    }
    out.push_str(",row_sum\n");
    for (i, name) in vf.surfaces.iter().enumerate() {
        let _ = write!(out, "{},{}", csv_field(name), vf.areas[i]);
        for f in &vf.matrix[i] {
            let _ = write!(out, ",{f}");
        }
        let _ = writeln!(out, ",{}", vf.row_sums[i]);
    }
    out
}

/// Quotes a CSV field when it needs it (RFC 4180).
pub(super) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
