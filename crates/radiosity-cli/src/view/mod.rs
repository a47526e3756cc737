//! The viewer's HTTP server: the embedded page, the model in memory and, for a progressive
//! solve, its live state, on 127.0.0.1 only. A thread per request; `/events` streams hold
//! theirs until the client leaves or the server stops.

pub mod assets;
mod csp;
pub mod live;
mod routes;
pub mod static_site;

use anyhow::{Context, Result};
use live::{Live, Next};
use routes::{Body, Reply, Site};
use std::io::{Cursor, Write};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

/// Requests answered at once (each on its own thread), event streams included; more are
/// answered 503 at once.
const MAX_IN_FLIGHT: usize = 64;

/// How long an idle event stream waits before a keep-alive comment (which finds closed
/// connections).
const KEEP_ALIVE: Duration = Duration::from_secs(5);

pub struct Server {
    http: tiny_http::Server,
    site: Arc<Site>,
    in_flight: Arc<AtomicUsize>,
}

impl Server {
    /// Listens on 127.0.0.1:`port` (0: a free port) to serve `model` and, if given, `live`.
    pub fn bind(port: u16, model: Vec<u8>, live: Option<Arc<Live>>) -> Result<Server> {
        let http = tiny_http::Server::http(("127.0.0.1", port)).map_err(|e| {
            anyhow::anyhow!(
                "could not listen on 127.0.0.1:{port}: {e}. Fix: give another --port, or \
                 --port 0 for a free one"
            )
        })?;
        let port = http
            .server_addr()
            .to_ip()
            .map(|a| a.port())
            .context("the listener has no IP address")?;
        let index = assets::get("index.html").unwrap_or_default();
        Ok(Server {
            http,
            site: Arc::new(Site {
                port,
                model: Arc::new(model),
                live,
                csp: csp::policy(index),
            }),
            in_flight: Arc::new(AtomicUsize::new(0)),
        })
    }

    pub fn port(&self) -> u16 {
        self.site.port
    }

    /// The page's address.
    pub fn url(&self) -> String {
        format!("http://127.0.0.1:{}/", self.port())
    }

    /// Answers requests until `stop` is set, then ends the event streams.
    pub fn run(self, stop: &AtomicBool) {
        while !stop.load(Ordering::SeqCst) {
            let request = match self.http.recv_timeout(Duration::from_millis(100)) {
                Ok(Some(request)) => request,
                // A failed accept concerns one connection, not the server.
                Ok(None) | Err(_) => continue,
            };
            let taken = self
                .in_flight
                .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| {
                    (n < MAX_IN_FLIGHT).then_some(n + 1)
                });
            if taken.is_err() {
                let _ = request.respond(response(
                    &self.site,
                    busy("too many requests at once; try again\n"),
                ));
                continue;
            }
            let site = Arc::clone(&self.site);
            let in_flight = Arc::clone(&self.in_flight);
            let spawned = std::thread::Builder::new()
                .name("view-request".into())
                .spawn(move || {
                    handle(&site, request);
                    in_flight.fetch_sub(1, Ordering::SeqCst);
                });
            if spawned.is_err() {
                self.in_flight.fetch_sub(1, Ordering::SeqCst);
            }
        }
        if let Some(live) = &self.site.live {
            live.stop();
        }
    }
}

fn busy(text: &str) -> Reply {
    Reply {
        status: 503,
        content_type: "text/plain; charset=utf-8",
        body: Body::Text(text.into()),
        no_store: true,
        headers: vec![("Retry-After", "1".into())],
    }
}

fn handle(site: &Site, request: tiny_http::Request) {
    let method = request.method().as_str().to_owned();
    // Exactly one Host header: with two, which one a proxy or the browser meant is unclear.
    let hosts: Vec<&tiny_http::Header> = request
        .headers()
        .iter()
        .filter(|h| h.field.equiv("Host"))
        .collect();
    let host = match hosts.as_slice() {
        [host] => Some(host.value.as_str().to_owned()),
        _ => None,
    };
    let reply = routes::route(site, &method, request.url(), host.as_deref());
    if matches!(reply.body, Body::Events) && method == "GET" {
        stream_events(site, request, &reply);
        return;
    }
    // A client that leaves before its answer is written is no concern of the server's.
    let _ = request.respond(response(site, reply));
}

/// Bytes of a body, shared or static, for a `Cursor`.
enum Bytes {
    Static(&'static [u8]),
    Shared(Arc<Vec<u8>>),
}

impl AsRef<[u8]> for Bytes {
    fn as_ref(&self) -> &[u8] {
        match self {
            Bytes::Static(bytes) => bytes,
            Bytes::Shared(bytes) => bytes,
        }
    }
}

/// The headers of every answer: the reply's type and caching, and the protections.
fn headers(site: &Site, reply: &Reply) -> Vec<(&'static str, String)> {
    let mut headers = vec![
        ("Content-Type", reply.content_type.to_owned()),
        (
            "Cache-Control",
            if reply.no_store {
                "no-store"
            } else {
                "no-cache"
            }
            .to_owned(),
        ),
        ("X-Content-Type-Options", "nosniff".to_owned()),
        ("Content-Security-Policy", site.csp.clone()),
        ("Referrer-Policy", "no-referrer".to_owned()),
        ("Cross-Origin-Resource-Policy", "same-origin".to_owned()),
        ("X-Frame-Options", "DENY".to_owned()),
    ];
    headers.extend(reply.headers.iter().cloned());
    headers
}

fn response(site: &Site, reply: Reply) -> tiny_http::Response<Cursor<Bytes>> {
    let headers: Vec<tiny_http::Header> = headers(site, &reply)
        .into_iter()
        .filter_map(|(name, value)| tiny_http::Header::from_bytes(name, value).ok())
        .collect();
    let bytes = match reply.body {
        Body::Static(bytes) => Bytes::Static(bytes),
        Body::Shared(bytes) => Bytes::Shared(bytes),
        Body::Text(text) => Bytes::Shared(Arc::new(text.into_bytes())),
        // HEAD of the stream: its headers only.
        Body::Events => Bytes::Static(b""),
    };
    let length = bytes.as_ref().len();
    tiny_http::Response::new(
        tiny_http::StatusCode(reply.status),
        headers,
        Cursor::new(bytes),
        Some(length),
        None,
    )
    // Always a Content-Length (tiny_http would switch large bodies to chunked).
    .with_chunked_threshold(usize::MAX)
}

/// `/events`: the response written directly (tiny_http's chunked encoder would hold events
/// back in its buffer), without a length, one event per frame, until the client leaves or
/// the server stops.
fn stream_events(site: &Site, request: tiny_http::Request, reply: &Reply) {
    let Some(mut client) = site.live.as_ref().and_then(|live| live.client()) else {
        let _ = request.respond(response(
            site,
            busy("too many event streams are open; close a viewer tab\n"),
        ));
        return;
    };
    let mut writer = request.into_writer();
    let mut head = String::from("HTTP/1.1 200 OK\r\nConnection: close\r\n");
    for (name, value) in headers(site, reply) {
        head.push_str(&format!("{name}: {value}\r\n"));
    }
    // `retry`: a browser that loses the stream waits before reconnecting instead of looping.
    head.push_str("\r\nretry: 10000\n\n");
    if writer
        .write_all(head.as_bytes())
        .and_then(|()| writer.flush())
        .is_err()
    {
        return;
    }
    loop {
        let text = match client.next(KEEP_ALIVE) {
            Next::Frame(frame) => format!("event: frame\ndata: {}\n\n", frame.json()),
            Next::Idle => ": keep-alive\n\n".to_owned(),
            Next::Stop => return,
        };
        if writer
            .write_all(text.as_bytes())
            .and_then(|()| writer.flush())
            .is_err()
        {
            return;
        }
    }
}
