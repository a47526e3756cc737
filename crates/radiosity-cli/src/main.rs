//! `radiosity`: the command-line program over the `radiosity` library.
//!
//! Exit status: 0 on success, 1 on a failure (with a message naming the file, the element and
//! the fix), 2 on a usage error (clap's convention), 128 + the signal's number when SIGINT
//! (130), SIGTERM (143) or SIGHUP (129) stopped it.

mod args;
mod commands;
mod progress;
mod scene_arg;
mod signals;
mod view;

use clap::Parser;
use radiosity::error::{OptionStyle, render_options};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    cli.check_usage();
    if let Err(error) = configure_threads(cli.threads) {
        eprintln!("error: {error:#}");
        return ExitCode::from(2);
    }
    // `view` handles Ctrl-C itself (it stops its server).
    if !matches!(cli.command, args::Command::View(_))
        && let Err(error) = signals::install()
    {
        eprintln!("error: could not install the handler of SIGINT, SIGTERM and SIGHUP: {error}");
        return ExitCode::from(1);
    }
    let result = commands::run(cli.command);
    if let Some(status) = signals::received_status() {
        let name = signals::name(signals::received());
        match result {
            Ok(()) => eprintln!("stopped by {name}, after the command had finished"),
            Err(_) => eprintln!("stopped by {name}"),
        }
        return ExitCode::from(status);
    }
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            if is_broken_pipe(&error) {
                return ExitCode::SUCCESS;
            }
            // The core names options as `max_iterations`: spelt here as the flags.
            let message = paragraph(&error);
            eprintln!(
                "error: {}",
                render_options(&message, OptionStyle::CommandLine)
            );
            ExitCode::from(1)
        }
    }
}

fn configure_threads(threads: Option<usize>) -> anyhow::Result<()> {
    if let Some(n) = threads {
        if n == 0 {
            anyhow::bail!("--threads must be at least 1");
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()?;
    }
    Ok(())
}

/// The error and its causes as one paragraph, each cause once. The core's messages already
/// quote their I/O cause ("reading the scene failed: No such file or directory (os error
/// 2). Fix ..."), which anyhow's `{:#}` would then append a second time.
fn paragraph(error: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in error.chain() {
        let part = cause.to_string();
        if text.contains(&part) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&part);
    }
    text
}

/// A closed pipe (`radiosity solve … | head`) is not an error worth reporting.
fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
