//! `radiosity export`: solve, then write the lit mesh (.glb, .gltf + .bin, or .ply) with the
//! outgoing radiance per vertex, for viewers and other tools; with `--html DIR`, the viewer's
//! page as static files with the model beside it.

use super::options;
use super::solve::summary;
use crate::args::ExportArgs;
use crate::scene_arg;
use anyhow::Result;
use radiosity::error::human_bytes;
use radiosity::io::export::{ExportFormat, ExportMesh};

pub fn run(args: &ExportArgs) -> Result<()> {
    // Check the output name before the long work: a typo should not cost a solve.
    if let Some(output) = &args.output {
        ExportFormat::from_path(output)?;
    }
    if let Some(dir) = &args.html {
        crate::view::static_site::check_target(dir)?;
    }
    scene_arg::refuse_outputs_onto(&args.scene, &args.output)?;
    let scene = scene_arg::load(&args.scene, &args.mesh)?;
    let solved = options::solve_with_progress(&scene, &args.mesh, &args.solver, &args.quality)?;
    let export = ExportMesh::new(&scene, &solved);
    let mut files = Vec::new();
    if let Some(output) = &args.output {
        files = export.write(output)?;
    }
    if let Some(dir) = &args.html {
        let model = export.glb_bytes(&dir.join("model.glb"))?;
        let count = match crate::view::static_site::write(dir, &model) {
            Ok(count) => count,
            Err(error) => {
                // Both outputs or neither: the model written above goes too.
                for file in &files {
                    let _ = std::fs::remove_file(file);
                }
                return Err(error);
            }
        };
        if !args.mesh.quiet {
            eprintln!(
                "wrote the viewer's page to {} ({count} files with model.glb, {}): open it from \
                 any static web server",
                dir.display(),
                human_bytes(model.len() as u64)
            );
        }
    }
    if !args.mesh.quiet && !files.is_empty() {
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
