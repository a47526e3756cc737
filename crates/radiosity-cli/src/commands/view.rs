//! `radiosity view`: solve a scene (or open a `.glb` that `radiosity export` wrote) and serve
//! the viewer's page with the model on 127.0.0.1 until Ctrl-C. With `--solver progressive`
//! the page is served before the solve starts, and the solve publishes its state every
//! `--frame-shots` shots.

use super::options;
use super::solve::summary;
use crate::args::ViewArgs;
use crate::progress::Bars;
use crate::scene_arg;
use crate::view::Server;
use crate::view::live::{Live, radiance_bytes};
use anyhow::{Context, Result, bail};
use radiosity::io::export::ExportMesh;
use radiosity::io::input::{fix_for, read_regular_file};
use radiosity::pipeline::{
    PipelineOptions, Prepared, prepare, solve_prepared_progressive, solve_scene,
};
use radiosity::progress::{CancelToken, Monitor};
use radiosity::scene::Scene;
use radiosity::shade::vertex_radiosity;
use radiosity::solve::{Progressive, SolverKind, System};
use std::io::Write;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

pub fn run(args: &ViewArgs) -> Result<()> {
    // Ctrl-C stops the server, or the solve before it (at its next check); a second Ctrl-C,
    // for a stage that does not check soon, stops the program at once.
    let stop = Arc::new(AtomicBool::new(false));
    let serving = Arc::new(AtomicBool::new(false));
    let cancel = CancelToken::new();
    {
        let (stop, cancel, serving) = (Arc::clone(&stop), cancel.clone(), Arc::clone(&serving));
        ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                eprintln!("stopped at once (second Ctrl-C)");
                std::process::exit(130);
            }
            if !serving.load(Ordering::SeqCst) {
                eprintln!("stopping at the solve's next check (Ctrl-C again to stop at once)");
            }
            cancel.cancel();
        })
        .context("could not install the Ctrl-C handler")?;
    }
    let argument = args.scene.as_deref().unwrap_or("cornell");
    let run = Run {
        args,
        stop: &stop,
        serving: &serving,
        cancel: &cancel,
    };
    let result = if is_glb(argument) {
        serve_glb(Path::new(argument), &run)
    } else {
        serve_scene(argument, &run)
    };
    match result {
        Err(error) if !is_cancelled(&error) => Err(error),
        _ => {
            println!("stopped");
            std::io::stdout().flush().ok();
            Ok(())
        }
    }
}

fn is_glb(argument: &str) -> bool {
    Path::new(argument)
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("glb"))
}

fn is_cancelled(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| {
        matches!(
            cause.downcast_ref::<radiosity::Error>(),
            Some(radiosity::Error::Cancelled { .. })
        )
    })
}

/// Serves a `.glb` file as it is (read whole, only if it is a regular file).
fn serve_glb(path: &Path, run: &Run<'_>) -> Result<()> {
    let args = run.args;
    let bytes = read_regular_file(path).map_err(|e| {
        let fix = fix_for(&e).unwrap_or("check the path and its permissions");
        anyhow::anyhow!(
            "{}: could not read the model: {e}. Fix: {fix}",
            path.display()
        )
    })?;
    if bytes.len() < 12 || &bytes[..4] != b"glTF" {
        bail!(
            "{}: not a binary glTF file (it does not start with `glTF`). Fix: give a .glb that \
             `radiosity export` wrote, or a scene file to solve",
            path.display()
        );
    }
    let name = path.file_stem().map_or_else(
        || path.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    let server = Server::bind(args.port, bytes, None)?;
    run.announce(&server, &name)?;
    server.run(run.stop);
    Ok(())
}

/// Solves the scene and serves its export; a progressive solve is served while it runs.
fn serve_scene(argument: &str, run: &Run<'_>) -> Result<()> {
    let args = run.args;
    let scene = scene_arg::load(argument, &args.mesh)?;
    let preset = args.quality.quality;
    let options = options::pipeline_with_elements(
        &args.mesh,
        Some(&args.solver),
        preset.solve_elements(),
        preset.solve_refine(),
    );
    if args.solver.solver == SolverKind::Progressive {
        return serve_progressive(&scene, &options, run);
    }
    let bars = Bars::new(args.mesh.quiet);
    let monitor = Monitor {
        progress: &bars,
        cancel: Some(run.cancel),
    };
    let solved = solve_scene(&scene, &options, monitor)?;
    if !args.mesh.quiet {
        if args.solver.solver == SolverKind::Auto {
            eprintln!("{}", options::auto_choice(&solved));
        }
        eprintln!("solved: {}", summary(&solved));
    }
    let glb = ExportMesh::new(&scene, &solved).glb_bytes(&model_name(&scene))?;
    drop(solved);
    let server = Server::bind(args.port, glb, None)?;
    run.announce(&server, &scene.name)?;
    server.run(run.stop);
    Ok(())
}

/// The name the core's messages give the model in memory.
fn model_name(scene: &Scene) -> std::path::PathBuf {
    std::path::PathBuf::from(format!("{}.glb", scene.name))
}

/// Meshes and computes the form factors, serves the mesh lit by its emitters (frame 0), then
/// solves on a worker thread that publishes a frame every `--frame-shots` shots and the end
/// state, which is served until Ctrl-C.
fn serve_progressive(scene: &Scene, options: &PipelineOptions, run: &Run<'_>) -> Result<()> {
    let (args, cancel) = (run.args, run.cancel);
    scene.require_emitter()?;
    options
        .solve
        .validate(options.mesh.estimated_elements(scene)?)?;
    radiosity::solve::validate_progressive(options.solve.solver, None, Some(args.frame_shots))?;
    let bars = Bars::new(args.mesh.quiet);
    let monitor = Monitor {
        progress: &bars,
        cancel: Some(cancel),
    };
    let prepared = prepare(scene, options, monitor)?;
    let form_factors = prepared
        .form_factors()
        .context("progressive refinement was prepared without its form factors")?;
    // Frame 0: nothing shot yet, the emitters' own light (and the reflected direct light of
    // lights that are not surfaces) and the ambient term.
    let first = {
        let direct = radiosity::sources::element_direct(
            scene,
            prepared.mesh(),
            prepared.occluders(),
            options.form_factors.seed,
            monitor,
        )?;
        let system = System::new(scene, prepared.mesh(), form_factors).with_direct(&direct.total);
        Progressive::new(&system).display_radiosity()
    };
    let export = ExportMesh::from_vertex_radiosity(
        scene,
        prepared.mesh(),
        &vertex_radiosity(prepared.mesh(), &first),
    );
    let glb = export.glb_bytes(&model_name(scene))?;
    let live = Arc::new(Live::new(radiance_bytes(&export.radiance)));
    let server = Server::bind(args.port, glb, Some(Arc::clone(&live)))?;
    run.announce(&server, &scene.name)?;
    std::thread::scope(|threads| {
        threads.spawn(|| solve_live(scene, prepared, options, args, &export, &live, cancel));
        server.run(run.stop);
        // The solve stops at its next check; the scope waits for it.
        cancel.cancel();
    });
    Ok(())
}

/// The worker of [`serve_progressive`]: the solve, publishing its frames into `live`.
fn solve_live(
    scene: &Scene,
    prepared: Prepared,
    options: &PipelineOptions,
    args: &ViewArgs,
    export: &ExportMesh<'_>,
    live: &Live,
    cancel: &CancelToken,
) {
    let mut hook = |prepared: &Prepared, state: &Progressive<'_, '_>| -> radiosity::Result<()> {
        cancel.check("progressive refinement")?;
        let vertices = vertex_radiosity(prepared.mesh(), &state.display_radiosity());
        live.publish(
            state.shots(),
            state.residual(),
            radiance_bytes(&export.radiance_of(&vertices)),
            false,
            false,
        );
        Ok(())
    };
    let bars = Bars::new(args.mesh.quiet);
    let monitor = Monitor {
        progress: &bars,
        cancel: Some(cancel),
    };
    let solved = solve_prepared_progressive(
        scene,
        prepared,
        &options.solve,
        None,
        Some((args.frame_shots, &mut hook)),
        monitor,
    );
    match solved {
        Ok(solved) => {
            let (shots, converged) = solved
                .progressive()
                .map_or((0, false), |s| (s.shots, s.converged));
            live.publish(
                shots,
                solved.solution().report.residual,
                radiance_bytes(&export.radiance_of(solved.vertex_radiosity())),
                converged,
                true,
            );
            if !args.mesh.quiet {
                eprintln!("solved: {}", summary(&solved));
            }
        }
        Err(radiosity::Error::Cancelled { .. }) => {}
        Err(error) => {
            eprintln!("error: the solve stopped: {error}; the page keeps showing its last frame")
        }
    }
}

/// One run of the command: its arguments and what Ctrl-C sets.
struct Run<'a> {
    args: &'a ViewArgs,
    /// Set by Ctrl-C: the server stops.
    stop: &'a AtomicBool,
    /// Set once the page is served (Ctrl-C before it says that the solve stops at its next
    /// check).
    serving: &'a AtomicBool,
    /// Cancelled by Ctrl-C: the solve stops at its next check.
    cancel: &'a CancelToken,
}

impl Run<'_> {
    /// Prints the page's address (the line tests and scripts read) and opens the browser.
    fn announce(&self, server: &Server, name: &str) -> Result<()> {
        let url = server.url();
        let mut stdout = std::io::stdout();
        writeln!(stdout, "serving {name} at {url} (Ctrl-C to stop)")?;
        stdout.flush()?;
        self.serving.store(true, Ordering::SeqCst);
        if !self.args.no_open
            && let Err(error) = open_in_browser(&url)
        {
            eprintln!("warning: could not open a browser ({error}); open {url} in one");
        }
        Ok(())
    }
}

/// Hands `url` to the desktop's opener, which starts the default browser: `xdg-open` (the
/// freedesktop.org standard on Linux and the BSDs), `open` on macOS, `start` on Windows.
/// The `webbrowser` crate does the same through 40 more crates (url, idna, icu_*: 550 lines of
/// Cargo.lock, measured when it was replaced) for what is one process spawn here.
fn open_in_browser(url: &str) -> std::io::Result<()> {
    let mut command = if cfg!(target_os = "macos") {
        std::process::Command::new("open")
    } else if cfg!(windows) {
        let mut start = std::process::Command::new("cmd");
        // `start`'s first quoted argument is the window title: give an empty one.
        start.args(["/C", "start", ""]);
        start
    } else {
        std::process::Command::new("xdg-open")
    };
    // Its output is discarded so that it cannot write into the server's terminal; it is
    // reaped by a thread of its own (it may run as long as the browser on some desktops), so
    // that it neither holds up the server nor lingers as a zombie.
    let mut child = command
        .arg(url)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()?;
    std::thread::spawn(move || child.wait());
    Ok(())
}
