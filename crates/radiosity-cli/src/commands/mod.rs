//! One module per subcommand.

mod bench;
mod check;
mod compare;
mod export;
mod grid;
mod options;
mod render;
mod scenes;
mod solve;
mod view;
mod viewfactors;

use crate::args::Command;
use anyhow::Result;
use std::path::Path;

/// `-o -`: the output goes to standard output (for the formats that allow it).
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Writes an output's bytes to standard output, all at once.
fn write_stdout(bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    stdout.write_all(bytes)?;
    stdout.flush()?;
    Ok(())
}

pub fn run(command: Command) -> Result<()> {
    match command {
        Command::Render(args) => render::run(&args),
        Command::Solve(args) => solve::run(&args),
        Command::Viewfactors(args) => viewfactors::run(&args),
        Command::Scenes => scenes::run(),
        Command::Bench(args) => bench::run(&args),
        Command::Export(args) => export::run(&args),
        Command::View(args) => view::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Check(args) => check::run(&args),
        Command::Grid(args) => grid::run(&args),
    }
}
