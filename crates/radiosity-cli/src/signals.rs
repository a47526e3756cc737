//! SIGINT, SIGTERM and SIGHUP during a command (all but `view`, which keeps its own Ctrl-C
//! handling): the first cancels the running stage through [`token`] and every output write
//! (`radiosity::io::atomic::cancel_writes`), so that the command stops at its next check with
//! nothing written; the program then exits with 128 + the signal's number (130, 143, 129). A
//! second signal exits at once with that status, after removing the temporaries of the writes
//! in progress (`radiosity::io::atomic::abandon_writes`).

use radiosity::progress::CancelToken;
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicI32, Ordering};

/// The token every long stage of a command checks.
pub fn token() -> &'static CancelToken {
    static TOKEN: OnceLock<CancelToken> = OnceLock::new();
    TOKEN.get_or_init(CancelToken::new)
}

/// The first signal received (0: none).
static RECEIVED: AtomicI32 = AtomicI32::new(0);

/// Starts the thread that handles the signals.
pub fn install() -> std::io::Result<()> {
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])?;
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            for signal in signals.forever() {
                let first = RECEIVED
                    .compare_exchange(0, signal, Ordering::SeqCst, Ordering::SeqCst)
                    .is_ok();
                if first {
                    token().cancel();
                    radiosity::io::atomic::cancel_writes();
                    eprintln!(
                        "{}: stopping at the next check, writing nothing ({} again to stop at \
                         once)",
                        name(signal),
                        name(signal)
                    );
                } else {
                    radiosity::io::atomic::abandon_writes(|| {
                        eprintln!("{}: stopped at once", name(signal));
                        std::process::exit(exit_status(RECEIVED.load(Ordering::SeqCst)));
                    });
                }
            }
        })?;
    Ok(())
}

/// The exit status for the signal received, if one was.
pub fn received_status() -> Option<u8> {
    match RECEIVED.load(Ordering::SeqCst) {
        0 => None,
        signal => u8::try_from(exit_status(signal)).ok(),
    }
}

/// The name of a signal this module handles, for messages.
pub fn name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        SIGHUP => "SIGHUP",
        _ => "signal",
    }
}

/// The shell's convention: 128 + the signal's number.
fn exit_status(signal: i32) -> i32 {
    128 + signal
}

/// The first signal received (0: none), for the final message.
pub fn received() -> i32 {
    RECEIVED.load(Ordering::SeqCst)
}
