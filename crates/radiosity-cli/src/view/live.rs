//! The state of a progressive solve shown while it runs: the frames so far and the latest
//! vertex radiance, written by the solve's thread only. Clients read it (the Server-Sent
//! Events of `/events`, `/radiance.bin`, `/progress.json`); nothing a client sends changes it.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::Duration;

/// At most this many `/events` streams at once; more are answered 503.
pub const MAX_EVENT_CLIENTS: usize = 16;

/// One published state of the solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub frame: usize,
    pub shots: usize,
    pub residual: f64,
    pub converged: bool,
    /// The solve's end state: no frame follows.
    pub last: bool,
}

impl Frame {
    /// The frame as the data of an SSE `frame` event (the contract's fields, plus `final`).
    pub fn json(&self) -> String {
        serde_json::json!({
            "frame": self.frame,
            "shots": self.shots,
            "residual": finite(self.residual),
            "converged": self.converged,
            "final": self.last,
        })
        .to_string()
    }
}

/// JSON has no infinity or NaN: such a residual is written as null.
fn finite(value: f64) -> Option<f64> {
    value.is_finite().then_some(value)
}

struct State {
    frames: Vec<Frame>,
    /// The latest frame's radiance, little-endian f32 RGB per vertex in the export's order.
    radiance: Arc<Vec<u8>>,
    stopping: bool,
}

pub struct Live {
    state: Mutex<State>,
    changed: Condvar,
    clients: AtomicUsize,
}

impl Live {
    /// The state before the first frame: `radiance` is what the model shows (frame 0).
    pub fn new(radiance: Vec<u8>) -> Live {
        Live {
            state: Mutex::new(State {
                frames: Vec::new(),
                radiance: Arc::new(radiance),
                stopping: false,
            }),
            changed: Condvar::new(),
            clients: AtomicUsize::new(0),
        }
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        // A panic elsewhere while holding the lock leaves consistent data (each update is
        // one assignment): keep serving it.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Publishes a new frame (numbered from 1) and wakes the event streams.
    pub fn publish(
        &self,
        shots: usize,
        residual: f64,
        radiance: Vec<u8>,
        converged: bool,
        last: bool,
    ) {
        let mut state = self.lock();
        let frame = state.frames.len() + 1;
        state.frames.push(Frame {
            frame,
            shots,
            residual,
            converged,
            last,
        });
        state.radiance = Arc::new(radiance);
        drop(state);
        self.changed.notify_all();
    }

    /// Ends every event stream (the server is stopping).
    pub fn stop(&self) {
        self.lock().stopping = true;
        self.changed.notify_all();
    }

    /// The latest frame's number (0 before the first) and radiance.
    pub fn radiance(&self) -> (usize, Arc<Vec<u8>>) {
        let state = self.lock();
        (state.frames.len(), Arc::clone(&state.radiance))
    }

    /// The history so far, as `/progress.json`.
    pub fn progress_json(&self) -> String {
        let state = self.lock();
        let frames: Vec<serde_json::Value> = state
            .frames
            .iter()
            .map(|f| {
                serde_json::json!({"frame": f.frame, "shots": f.shots, "residual": finite(f.residual)})
            })
            .collect();
        let last = state.frames.last();
        serde_json::json!({
            "frames": frames,
            "converged": last.is_some_and(|f| f.converged),
            "final": last.is_some_and(|f| f.last),
        })
        .to_string()
    }

    /// A new event stream, or `None` when [`MAX_EVENT_CLIENTS`] are open.
    pub fn client(self: &Arc<Live>) -> Option<Client> {
        let taken = self
            .clients
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| {
                (n < MAX_EVENT_CLIENTS).then_some(n + 1)
            });
        taken.ok().map(|_| Client {
            live: Arc::clone(self),
            sent: 0,
        })
    }
}

/// What an event stream sends next.
pub enum Next {
    /// A frame the client has not seen (the latest: frames in between are skipped, since only
    /// the latest radiance is served).
    Frame(Frame),
    /// Nothing new within the wait: a keep-alive comment finds closed connections.
    Idle,
    /// The server is stopping: end the stream.
    Stop,
}

/// One `/events` stream's place in the frames.
pub struct Client {
    live: Arc<Live>,
    sent: usize,
}

impl Client {
    /// Waits up to `timeout` for a frame this client has not been sent.
    pub fn next(&mut self, timeout: Duration) -> Next {
        let state = self.live.lock();
        let (state, _) = self
            .live
            .changed
            .wait_timeout_while(state, timeout, |s| {
                !s.stopping && s.frames.len() <= self.sent
            })
            .unwrap_or_else(|e| e.into_inner());
        if state.stopping {
            return Next::Stop;
        }
        match state.frames.last() {
            Some(frame) if state.frames.len() > self.sent => {
                self.sent = state.frames.len();
                Next::Frame(*frame)
            }
            _ => Next::Idle,
        }
    }
}

impl Drop for Client {
    fn drop(&mut self) {
        self.live.clients.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Radiance per vertex as the bytes of `/radiance.bin`: little-endian f32 RGB.
pub fn radiance_bytes(radiance: &[[f32; 3]]) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(radiance.len() * 12);
    for rgb in radiance {
        for c in rgb {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clients_get_the_latest_frame_and_are_capped() {
        let live = Arc::new(Live::new(vec![0; 12]));
        let mut client = live.client().expect("a first client");
        assert!(matches!(client.next(Duration::from_millis(1)), Next::Idle));
        live.publish(10, 0.5, vec![1; 12], false, false);
        live.publish(20, 0.25, vec![2; 12], false, false);
        match client.next(Duration::from_millis(1)) {
            Next::Frame(f) => assert_eq!((f.frame, f.shots), (2, 20)),
            _ => panic!("expected a frame"),
        }
        assert_eq!(live.radiance(), (2, Arc::new(vec![2; 12])));
        let others: Vec<Client> = (1..MAX_EVENT_CLIENTS)
            .filter_map(|_| live.client())
            .collect();
        assert_eq!(others.len(), MAX_EVENT_CLIENTS - 1);
        assert!(live.client().is_none());
        drop(others);
        assert!(live.client().is_some());
        live.stop();
        assert!(matches!(client.next(Duration::from_secs(5)), Next::Stop));
        let progress: serde_json::Value =
            serde_json::from_str(&live.progress_json()).expect("JSON");
        assert_eq!(progress["frames"][1]["residual"], 0.25);
    }
}
