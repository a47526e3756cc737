//! `radiosity export`: solve, then write the lit mesh (.glb, .gltf + .bin, or .ply) with the
//! outgoing radiance per vertex, for viewers and other tools.

use super::options;
use super::solve::summary;
use crate::args::ExportArgs;
use crate::scene_arg;
use anyhow::Result;
use radiosity::error::human_bytes;
use radiosity::io::export::{ExportFormat, ExportMesh};

pub fn run(args: &ExportArgs) -> Result<()> {
    // Check the output name before the long work: a typo should not cost a solve.
    ExportFormat::from_path(&args.output)?;
    let scene = scene_arg::load(&args.scene, &args.mesh)?;
    let solved = options::solve_with_progress(&scene, &args.mesh, &args.solver, &args.quality)?;
    let export = ExportMesh::new(&scene, &solved);
    let files = export.write(&args.output)?;
    if !args.mesh.quiet {
        // The sizes are for the user's information only: a file that cannot be measured
        // right after it was written counts as empty rather than failing the export.
        let bytes: u64 = files
            .iter()
            .map(|f| std::fs::metadata(f).map(|m| m.len()).unwrap_or(0))
            .sum();
        let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
        eprintln!(
            "wrote {} ({} vertices, {} triangles, {}): {}",
            names.join(" + "),
            export.vertex_count(),
            export.triangle_count(),
            human_bytes(bytes),
            summary(&solved)
        );
    }
    Ok(())
}
