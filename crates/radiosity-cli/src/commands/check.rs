//! `radiosity check`: solve, then path trace every surface independently and show where the
//! solution and the estimate disagree by more than its error bars.

use super::options;
use crate::args::CheckArgs;
use crate::progress::Bars;
use crate::scene_arg;
use anyhow::Result;
use radiosity::check::{CheckOptions, CheckReport, check};
use radiosity::pipeline::Solved;
use radiosity::progress::Monitor;
use radiosity::scene::Scene;
use std::fmt::Write as _;

pub fn run(args: &CheckArgs) -> Result<()> {
    let options = CheckOptions {
        samples: args.samples,
        target_relative_error: args.target_error,
        seed: args.mesh.seed,
    };
    // Refuse bad check options before the solve spends time.
    options.validate()?;
    scene_arg::refuse_outputs_onto(&args.scene, &args.output)?;
    let scene = scene_arg::load(&args.scene, &args.mesh)?;
    let solved = options::solve_with_progress(&scene, &args.mesh, &args.solver, &args.quality)?;
    let report = run_check(&scene, &solved, &options, args.mesh.quiet)?;
    let mut json = serde_json::to_string_pretty(&report)?;
    json.push('\n');
    // `-o -`: the JSON is the standard output (and the table is not shown).
    if args.output.as_deref().is_some_and(super::is_stdout) {
        return super::write_stdout(json.as_bytes());
    }
    if let Some(path) = &args.output {
        radiosity::io::atomic::write_bytes_atomically(
            path,
            "writing the check report",
            json.as_bytes(),
        )?;
        if !args.mesh.quiet {
            eprintln!("wrote {}", path.display());
        }
    }
    let text = if args.json { json } else { table(&report) };
    use std::io::Write;
    std::io::stdout().lock().write_all(text.as_bytes())?;
    Ok(())
}

/// The check of `solved` with a progress bar on standard error (none with `quiet`).
pub fn run_check(
    scene: &Scene,
    solved: &Solved,
    options: &CheckOptions,
    quiet: bool,
) -> Result<CheckReport> {
    let bars = Bars::new(quiet);
    let monitor = Monitor {
        progress: &bars,
        cancel: Some(crate::signals::token()),
    };
    Ok(check(scene, solved, options, monitor)?)
}

/// A radiosity for the table: four decimals, or three significant figures below 0.001, so
/// that the faint light of a nearly dark surface does not read as 0.
fn value(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-3 {
        format!("{x:.2e}")
    } else {
        format!("{x:.4}")
    }
}

/// The report for people: one row per surface, then the summary lines.
pub fn table(report: &CheckReport) -> String {
    let width = report
        .surfaces
        .iter()
        .map(|s| s.name.chars().count())
        .chain([7])
        .max()
        .unwrap_or(7);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:width$}  {:>9}  {:>11}  {:>24}  {:>9}  {:>6}",
        "surface", "area m²", "solved", "path traced ± s.e.", "rel.diff", "z"
    );
    for s in &report.surfaces {
        let relative = s
            .relative_difference
            .map_or_else(|| "n/a".into(), |r| format!("{:+.2} %", 100.0 * r));
        let z = s.z.map_or_else(|| "n/a".into(), |z| format!("{z:+.1}"));
        let _ = writeln!(
            out,
            "{:width$}  {:>9.4}  {:>11}  {:>13} ± {:<8}  {:>9}  {:>6}",
            s.name,
            s.area,
            value(s.solved_sum),
            value(s.estimate_sum),
            value(s.standard_error_sum),
            relative,
            z
        );
    }
    let summary = &report.summary;
    let _ = writeln!(
        out,
        "\nvalues: area-averaged radiosity, {} (solved: the solution; path traced: an \
         independent estimate, ± one standard error)",
        report.scalar
    );
    let _ = writeln!(
        out,
        "area-weighted mean |rel. diff|: {:.2} % over {} surfaces",
        100.0 * summary.area_weighted_mean_abs_relative_difference,
        summary.surfaces
    );
    let _ = writeln!(
        out,
        "power-weighted mean |rel. diff| (surfaces that emit nothing): {:.2} % (an exact solve \
         would show about {:.2} % from the estimate's noise: 0.8 × the power-weighted relative \
         s.e., {:.2} %)",
        100.0 * summary.power_weighted_mean_abs_relative_difference,
        100.0
            * (2.0 / std::f64::consts::PI).sqrt()
            * summary.power_weighted_mean_relative_standard_error,
        100.0 * summary.power_weighted_mean_relative_standard_error
    );
    let worst: Vec<String> = summary
        .worst
        .iter()
        .map(|w| {
            let r = w
                .relative_difference
                .map_or_else(|| "n/a".into(), |r| format!("{:+.2} %", 100.0 * r));
            let z = w.z.map_or_else(|| "n/a".into(), |z| format!("{z:+.1}"));
            format!("{} {r} (z {z})", w.name)
        })
        .collect();
    let _ = writeln!(
        out,
        "worst: {}",
        if worst.is_empty() {
            "none".into()
        } else {
            worst.join(", ")
        }
    );
    let _ = writeln!(
        out,
        "beyond 3 standard errors: {} of {} surfaces",
        summary.beyond_3_standard_errors, summary.surfaces
    );
    let _ = writeln!(
        out,
        "samples: {} points ({} of them the pilot's), {} batches per surface, seed {}, {:.2} s",
        summary.samples, summary.pilot_samples, report.batches, report.seed, summary.seconds
    );
    out
}
