//! Helpers shared by the command-line tests: running the built binary and reading what it
//! did.
#![allow(dead_code)] // each test file uses a subset

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh directory under the system temp dir (a [`tempfile::TempDir`]), removed when
/// dropped, also when the test fails.
pub struct Scratch(tempfile::TempDir);

impl Scratch {
    /// A directory whose name starts with `radiosity-test-NAME-`, for easier debugging.
    pub fn new(name: &str) -> Scratch {
        Scratch(
            tempfile::Builder::new()
                .prefix(&format!("radiosity-test-{name}-"))
                .tempdir()
                .expect("create the test directory"),
        )
    }

    /// The directory itself.
    pub fn dir(&self) -> &Path {
        self.0.path()
    }

    /// The path of `name` in the directory.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir().join(name)
    }

    /// The names in the directory, sorted, hidden ones included (temporary files show up).
    pub fn entries(&self) -> Vec<String> {
        entries(self.dir())
    }
}

/// Runs `radiosity ARGS` with `dir` as the working directory.
pub fn run_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_radiosity"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("start the radiosity binary")
}

pub fn stderr_of(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

pub fn stdout_of(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// A readable dump of a finished command, for assertion messages.
pub fn describe(output: &Output) -> String {
    format!(
        "status {:?}\n--- stdout ---\n{}\n--- stderr ---\n{}",
        output.status.code(),
        stdout_of(output),
        stderr_of(output)
    )
}

/// The names in `dir`, sorted (hidden files included, so temporary files show up).
pub fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .expect("list the directory")
        .map(|e| {
            e.expect("read a directory entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    names.sort();
    names
}
