//! Long calls: the work runs on a worker thread while the calling thread waits with the GIL
//! released, checking for Ctrl-C and calling the progress callback.
//!
//! Ctrl-C (or any exception from the callback) sets the core's [`CancelToken`]; the stage
//! stops at its next check and the exception is raised once the worker has returned. In a
//! forked child process the work runs in a thread pool of its own: rayon's global pool was
//! started by the parent, and its threads do not exist in the child.

use crate::errors;
use pyo3::prelude::*;
use radiosity::progress::{CancelToken, Monitor, Progress};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock, PoisonError};
use std::time::Duration;

/// How often the waiting thread looks at signals and progress.
const POLL: Duration = Duration::from_millis(50);

/// The process id when the module was imported: another id means a forked child.
static IMPORT_PID: OnceLock<u32> = OnceLock::new();

/// Remembers the importing process; called once from the module's initialisation.
pub fn remember_import_pid() {
    let _ = IMPORT_PID.set(std::process::id());
}

fn forked() -> bool {
    IMPORT_PID
        .get()
        .is_some_and(|&pid| pid != std::process::id())
}

/// The pool of a forked child, made once per process.
static CHILD_POOL: Mutex<Option<(u32, Arc<rayon::ThreadPool>)>> = Mutex::new(None);

fn child_pool() -> radiosity::Result<Arc<rayon::ThreadPool>> {
    let pid = std::process::id();
    let mut slot = lock(&CHILD_POOL);
    if let Some((owner, pool)) = slot.as_ref()
        && *owner == pid
    {
        return Ok(Arc::clone(pool));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .build()
        .map(Arc::new)
        .map_err(|e| radiosity::Error::InvalidOption {
            problem: format!("worker threads could not be started in the forked process: {e}"),
            fix: "start the process with the \"spawn\" or \"forkserver\" method of multiprocessing"
                .into(),
        })?;
    *slot = Some((pid, Arc::clone(&pool)));
    Ok(pool)
}

fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panic elsewhere cannot leave these simple values half-written.
    mutex.lock().unwrap_or_else(PoisonError::into_inner)
}

enum Event {
    Start(&'static str, u64),
    Finish,
}

/// What the worker reports; read by the waiting thread.
#[derive(Default)]
struct Collector {
    events: Mutex<Vec<Event>>,
    done: AtomicU64,
}

impl Progress for Collector {
    fn start(&self, stage: &'static str, total: u64) {
        self.done.store(0, Ordering::Relaxed);
        lock(&self.events).push(Event::Start(stage, total));
    }
    fn advance(&self, units: u64) {
        self.done.fetch_add(units, Ordering::Relaxed);
    }
    fn finish(&self) {
        lock(&self.events).push(Event::Finish);
    }
}

/// Calls `callback(stage, done, total)` on the calling thread.
struct Reporter<'a, 'py> {
    callback: Option<&'a Bound<'py, PyAny>>,
    current: Option<(&'static str, u64)>,
    last_done: u64,
}

impl Reporter<'_, '_> {
    fn call(&mut self, stage: &str, done: u64, total: u64) -> PyResult<()> {
        if let Some(callback) = self.callback {
            callback.call1((stage, done.min(total), total))?;
        }
        Ok(())
    }

    fn report(&mut self, collector: &Collector) -> PyResult<()> {
        if self.callback.is_none() {
            return Ok(());
        }
        let events: Vec<Event> = std::mem::take(&mut *lock(&collector.events));
        let mut started_now = false;
        for event in events {
            match event {
                Event::Start(stage, total) => {
                    self.current = Some((stage, total));
                    self.last_done = 0;
                    started_now = true;
                    self.call(stage, 0, total)?;
                }
                Event::Finish => {
                    if let Some((stage, total)) = self.current.take() {
                        self.call(stage, total, total)?;
                    }
                }
            }
        }
        if let Some((stage, total)) = self.current {
            let done = collector.done.load(Ordering::Relaxed);
            if done != self.last_done && !started_now {
                self.last_done = done;
                self.call(stage, done, total)?;
            }
        }
        Ok(())
    }
}

/// Runs `work` with the GIL released, honouring Ctrl-C and reporting progress to `progress`
/// (a callable taking `(stage, done, total)`).
pub fn run<T: Send>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce(Monitor<'_>) -> radiosity::Result<T> + Send,
) -> PyResult<T> {
    let collector = Collector::default();
    let token = CancelToken::new();
    let forked = forked();
    let mut reporter = Reporter {
        callback: progress,
        current: None,
        last_done: 0,
    };
    std::thread::scope(|scope| {
        let (sender, receiver) = mpsc::channel();
        // `detach` needs what it borrows to be `Sync`; a `Receiver` is not.
        let receiver = Mutex::new(receiver);
        let (collector, token) = (&collector, &token);
        let worker = scope.spawn(move || {
            let monitor = Monitor {
                progress: collector,
                cancel: Some(token),
            };
            let result = if forked {
                child_pool().and_then(|pool| pool.install(|| work(monitor)))
            } else {
                work(monitor)
            };
            // The receiver outlives the worker inside this scope.
            let _ = sender.send(result);
        });
        let mut failure: Option<PyErr> = None;
        let outcome = loop {
            match py.detach(|| lock(&receiver).recv_timeout(POLL)) {
                Ok(result) => break Some(result),
                Err(RecvTimeoutError::Disconnected) => break None,
                Err(RecvTimeoutError::Timeout) => {}
            }
            if failure.is_none()
                && let Err(error) = py.check_signals().and_then(|()| reporter.report(collector))
            {
                token.cancel();
                failure = Some(error);
            }
        };
        // Join a panicked worker before anything else, or the scope would re-raise its panic.
        let panicked = match outcome {
            Some(_) => None,
            None => Some(panic_message(worker.join())),
        };
        if let Some(error) = failure {
            return Err(error);
        }
        match outcome {
            Some(Ok(value)) => {
                reporter.report(collector)?;
                Ok(value)
            }
            Some(Err(error)) => Err(errors::to_py(py, error)),
            None => Err(pyo3::panic::PanicException::new_err(format!(
                "internal error in the radiosity engine (please report it): {}",
                panicked.unwrap_or_default()
            ))),
        }
    })
}

fn panic_message(joined: std::thread::Result<()>) -> String {
    match joined {
        Err(payload) => payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into()),
        Ok(()) => "the worker stopped without a result".into(),
    }
}
