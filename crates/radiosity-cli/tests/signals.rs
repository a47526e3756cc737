//! SIGINT, SIGTERM and SIGHUP during a long command: it stops through the cancellation token
//! within seconds, exits with 128 + the signal's number, and leaves neither its output nor a
//! temporary file behind.
#![cfg(unix)]

mod common;

use common::Scratch;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Long enough for the handler to be installed (the program installs it before any work).
const SETTLE: Duration = Duration::from_millis(800);
/// The most a cancelled command may take to exit after the signal.
const LIMIT: Duration = Duration::from_secs(15);

/// Mesh options that make the form-factor stage run for about a minute uncancelled (every one
/// of the 4 million element pairs gets 256 Monte Carlo samples), each of its rows (the unit
/// between checks of the token) a small fraction of a second.
const HEAVY: [&str; 7] = [
    "--elements",
    "2000",
    "--form-factors",
    "monte-carlo",
    "--rays-per-pair",
    "256",
    "--quiet",
];

/// One long job per subcommand that writes a file.
fn jobs() -> Vec<(&'static str, Vec<&'static str>)> {
    let job = |args: &[&'static str]| -> Vec<&'static str> {
        args.iter().copied().chain(HEAVY).collect()
    };
    vec![
        ("render", job(&["render", "cornell", "-o", "out.png"])),
        ("solve", job(&["solve", "cornell", "-o", "out.json"])),
        (
            "viewfactors",
            job(&["viewfactors", "cornell", "-o", "out.csv"]),
        ),
        ("export", job(&["export", "cornell", "-o", "out.glb"])),
        ("check", job(&["check", "cornell", "-o", "out.json"])),
        (
            "grid",
            job(&[
                "grid",
                "cornell",
                "--plane",
                "y=100",
                "--spacing",
                "50",
                "-o",
                "out.csv",
            ]),
        ),
    ]
}

fn spawn(dir: &Scratch, args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_radiosity"))
        .args(args)
        .current_dir(dir.dir())
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the radiosity binary")
}

fn send(child: &Child, signal: &str) {
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(status.success(), "kill -{signal} failed");
}

/// Waits for the child's exit, killing it (and failing) past `limit`.
fn wait_within(child: &mut Child, limit: Duration, what: &str) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait for the child") {
            return status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: still running {limit:?} after the signal");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn stderr(child: &mut Child) -> String {
    use std::io::Read;
    let mut text = String::new();
    if let Some(mut pipe) = child.stderr.take() {
        let _ = pipe.read_to_string(&mut text);
    }
    text
}

/// Runs `args`, sends `signal` after the program settled, and checks the exit status, the
/// time it took and that the folder is as empty as before.
fn assert_stops(name: &str, args: &[&str], signal: &str, status: i32) {
    let dir = Scratch::new(&format!("signal-{name}"));
    let mut child = spawn(&dir, args);
    std::thread::sleep(SETTLE);
    assert!(
        child.try_wait().expect("poll the child").is_none(),
        "{name}: finished before the signal: make the job longer"
    );
    let sent = Instant::now();
    send(&child, signal);
    let exit = wait_within(&mut child, LIMIT, name);
    let took = sent.elapsed();
    let message = stderr(&mut child);
    assert_eq!(
        exit.code(),
        Some(status),
        "{name} after SIG{signal} ({took:?}): {exit:?}\n{message}"
    );
    assert!(
        message.contains(&format!("SIG{signal}")),
        "{name}: the message does not name the signal:\n{message}"
    );
    assert!(
        dir.entries().is_empty(),
        "{name} after SIG{signal} left {:?}",
        dir.entries()
    );
}

#[test]
fn each_signal_stops_a_render_with_its_status_and_nothing_written() {
    let (_, args) = &jobs()[0];
    for (signal, status) in [("INT", 130), ("TERM", 143), ("HUP", 129)] {
        assert_stops("render", args, signal, status);
    }
}

#[test]
fn sigterm_stops_every_subcommand_with_nothing_written() {
    for (name, args) in jobs().iter().skip(1) {
        assert_stops(name, args, "TERM", 143);
    }
}

#[test]
fn sigint_stops_every_subcommand_with_nothing_written() {
    for (name, args) in jobs().iter().skip(1) {
        assert_stops(name, args, "INT", 130);
    }
}

/// A second signal stops the program at once, still with the first signal's status and
/// nothing left behind.
#[test]
fn a_second_signal_exits_at_once() {
    let (_, args) = &jobs()[2];
    let dir = Scratch::new("signal-twice");
    let mut child = spawn(&dir, args);
    std::thread::sleep(SETTLE);
    send(&child, "INT");
    send(&child, "TERM");
    let exit = wait_within(&mut child, LIMIT, "viewfactors");
    let message = stderr(&mut child);
    assert_eq!(exit.code(), Some(130), "{message}");
    assert!(dir.entries().is_empty(), "left {:?}", dir.entries());
}
