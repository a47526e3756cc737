//! Progress reporting and cancellation for the long stages.
//!
//! The core never prints: it calls a [`Progress`] that the command-line program turns into
//! progress bars and the Python bindings into a callback. A [`CancelToken`] lets a caller stop
//! work (Ctrl-C in Python); stages check it between units of work and return
//! [`crate::Error::Cancelled`].

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Receives progress of the long stages. Implementations must be cheap and thread-safe: `advance`
/// is called from worker threads.
pub trait Progress: Sync {
    /// A stage starts with `total` units of work (elements, rows, pixel rows, sweeps).
    fn start(&self, stage: &'static str, total: u64);
    /// `units` more units of the current stage are done.
    fn advance(&self, units: u64);
    /// The current stage is finished.
    fn finish(&self);
}

/// A [`Progress`] that ignores everything.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn start(&self, _stage: &'static str, _total: u64) {}
    fn advance(&self, _units: u64) {}
    fn finish(&self) {}
}

/// A shared flag that asks the running stage to stop.
#[derive(Clone, Debug, Default)]
pub struct CancelToken(Arc<AtomicBool>);

impl CancelToken {
    /// A token not yet cancelled.
    pub fn new() -> Self {
        Self::default()
    }
    /// Ask the running stage to stop at its next check.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
    /// True once [`CancelToken::cancel`] was called on this token or a clone of it.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
    /// `Err(Cancelled)` once cancelled.
    pub fn check(&self, stage: &'static str) -> crate::Result<()> {
        if self.is_cancelled() {
            Err(crate::Error::Cancelled { stage })
        } else {
            Ok(())
        }
    }
}

/// What the long stages need from their caller: where to report and when to stop.
#[derive(Clone, Copy)]
pub struct Monitor<'a> {
    /// Where the stages report their progress.
    pub progress: &'a dyn Progress,
    /// The token asked at each check whether to stop; `None`: never stop.
    pub cancel: Option<&'a CancelToken>,
}

impl<'a> Monitor<'a> {
    /// No progress, no cancellation.
    pub fn none() -> Monitor<'static> {
        Monitor {
            progress: &NoProgress,
            cancel: None,
        }
    }
    /// `Err(Cancelled)` once the token is cancelled; always `Ok` without a token.
    pub fn check(&self, stage: &'static str) -> crate::Result<()> {
        match self.cancel {
            Some(token) => token.check(stage),
            None => Ok(()),
        }
    }
}

impl Default for Monitor<'static> {
    fn default() -> Self {
        Monitor::none()
    }
}
