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
use std::io::{BufWriter, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

/// Connections served at once (each on its own thread), event streams included; more are
/// answered 503 at once.
const MAX_IN_FLIGHT: usize = 64;

/// How long an idle event stream waits before a keep-alive comment (which finds closed
/// connections).
const KEEP_ALIVE: Duration = Duration::from_secs(5);

/// The most bytes of request line and headers read (browsers send about 1 KiB); beyond it the
/// answer is 431.
const MAX_HEAD_BYTES: usize = 16 * 1024;

/// The most headers parsed; beyond it the answer is 431.
const MAX_HEADERS: usize = 64;

/// How long a connection may take to send its request head: a client that opens a
/// connection and sends nothing holds a thread no longer than this.
const READ_TIMEOUT: Duration = Duration::from_secs(10);

/// How often the accept loop looks at the stop flag.
const ACCEPT_POLL: Duration = Duration::from_millis(20);

/// The viewer's server: one request per connection, answered with `Connection: close`.
///
/// Built on `std::net` with `httparse` for the request head rather than on `tiny_http`, whose
/// task pool can leave a new connection queued behind a keep-alive connection's long-running
/// task (its count of idle workers still includes a worker that has just been woken for
/// another task, so no thread is added): about one page load in six stalled on a module
/// request under load, measured with headless Chromium and with `curl --parallel` (2 of 30
/// rounds) when it was replaced. A connection per request costs nothing on loopback and keeps
/// every thread's life to one answer (or one event stream).
pub struct Server {
    listener: TcpListener,
    site: Arc<Site>,
    in_flight: Arc<AtomicUsize>,
}

impl Server {
    /// Listens on 127.0.0.1:`port` (0: a free port) to serve `model` and, if given, `live`.
    pub fn bind(port: u16, model: Vec<u8>, live: Option<Arc<Live>>) -> Result<Server> {
        let listener = TcpListener::bind(("127.0.0.1", port)).map_err(|e| {
            anyhow::anyhow!(
                "could not listen on 127.0.0.1:{port}: {e}. Fix: give another --port, or \
                 --port 0 for a free one"
            )
        })?;
        // Non-blocking, so that the accept loop can see the stop flag.
        listener
            .set_nonblocking(true)
            .context("could not make the listener non-blocking")?;
        let port = listener
            .local_addr()
            .context("the listener has no address")?
            .port();
        let index = assets::get("index.html").unwrap_or_default();
        Ok(Server {
            listener,
            site: Arc::new(Site {
                port,
                model: Arc::new(model),
                live,
                csp: csp::policy(index),
            }),
            in_flight: Arc::new(AtomicUsize::new(0)),
        })
    }

    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.site.port
    }

    /// The page's address.
    pub fn url(&self) -> String {
        format!("http://127.0.0.1:{}/", self.port())
    }

    /// Answers connections until `stop` is set (Ctrl-C), each on a thread of its own; then
    /// ends the event streams, so that their threads finish too.
    pub fn run(self, stop: &AtomicBool) {
        while !stop.load(Ordering::SeqCst) {
            let stream = match self.listener.accept() {
                Ok((stream, _)) => stream,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                    std::thread::sleep(ACCEPT_POLL);
                    continue;
                }
                // A connection that failed before it was accepted (reset, out of descriptors
                // for a moment): the next one may do.
                Err(_) => {
                    std::thread::sleep(ACCEPT_POLL);
                    continue;
                }
            };
            let taken = self
                .in_flight
                .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| {
                    (n < MAX_IN_FLIGHT).then_some(n + 1)
                });
            if taken.is_err() {
                answer_at_once(
                    &self.site,
                    stream,
                    busy("too many requests at once; try again\n"),
                );
                continue;
            }
            let site = Arc::clone(&self.site);
            let in_flight = Arc::clone(&self.in_flight);
            let spawned = std::thread::Builder::new()
                .name("view-request".into())
                .spawn(move || {
                    serve_connection(&site, stream);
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

/// 503 with a Retry-After.
fn busy(text: &str) -> Reply {
    Reply {
        status: 503,
        content_type: "text/plain; charset=utf-8",
        body: Body::Text(text.into()),
        no_store: true,
        headers: vec![("Retry-After", "1".into())],
    }
}

/// Answers without reading the request (the server is busy): best effort, on the accept
/// thread, so bounded by a short write timeout.
fn answer_at_once(site: &Site, stream: TcpStream, reply: Reply) {
    let _ = stream.set_nonblocking(false);
    let _ = stream.set_write_timeout(Some(Duration::from_secs(1)));
    let _ = write_reply(site, stream, "GET", reply);
}

/// Reads one request head, routes it and answers it (or streams `/events`), then closes.
fn serve_connection(site: &Site, stream: TcpStream) {
    // Accepted sockets may inherit the listener's non-blocking mode on some systems.
    if stream.set_nonblocking(false).is_err()
        || stream.set_read_timeout(Some(READ_TIMEOUT)).is_err()
    {
        return;
    }
    let _ = stream.set_nodelay(true);
    let head = match read_head(&stream) {
        Ok(head) => head,
        Err(Some(reply)) => {
            let _ = write_reply(site, stream, "GET", reply);
            return;
        }
        Err(None) => return, // the client left or timed out: nobody to answer
    };
    let mut headers = [httparse::EMPTY_HEADER; MAX_HEADERS];
    let mut request = httparse::Request::new(&mut headers);
    let parsed = request.parse(&head);
    let (Ok(httparse::Status::Complete(_)), Some(method), Some(target)) =
        (parsed, request.method, request.path)
    else {
        let reply = match parsed {
            Err(httparse::Error::TooManyHeaders) => Reply::text(431, "too many headers\n"),
            _ => Reply::text(400, "malformed request\n"),
        };
        let _ = write_reply(site, stream, "GET", reply);
        return;
    };
    // Exactly one Host header, as text; several, or none (HTTP/1.0), is refused by the router.
    let hosts: Vec<&[u8]> = request
        .headers
        .iter()
        .filter(|h| h.name.eq_ignore_ascii_case("Host"))
        .map(|h| h.value)
        .collect();
    let host = match hosts.as_slice() {
        [host] => std::str::from_utf8(host).ok(),
        _ => None,
    };
    let reply = routes::route(site, method, target, host);
    if matches!(reply.body, Body::Events) && method == "GET" {
        stream_events(site, stream, &reply);
        return;
    }
    let _ = write_reply(site, stream, method, reply);
}

/// The request line and headers, up to the blank line; `Err(Some(reply))` for one that is too
/// long, `Err(None)` when the client leaves or sends nothing in time.
fn read_head(mut stream: &TcpStream) -> std::result::Result<Vec<u8>, Option<Reply>> {
    let mut head = Vec::with_capacity(1024);
    let mut buffer = [0u8; 2048];
    loop {
        let read = stream.read(&mut buffer).map_err(|_| None)?;
        if read == 0 {
            return Err(None);
        }
        head.extend_from_slice(&buffer[..read]);
        if head.windows(4).any(|w| w == b"\r\n\r\n") {
            return Ok(head);
        }
        if head.len() > MAX_HEAD_BYTES {
            return Err(Some(Reply::text(431, "the request head is too long\n")));
        }
    }
}

/// The response headers every answer carries.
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

/// The status line of `status`.
fn status_line(status: u16) -> String {
    let reason = match status {
        200 => "OK",
        400 => "Bad Request",
        404 => "Not Found",
        405 => "Method Not Allowed",
        421 => "Misdirected Request",
        431 => "Request Header Fields Too Large",
        503 => "Service Unavailable",
        _ => "",
    };
    format!("HTTP/1.1 {status} {reason}\r\n")
}

/// Writes `reply` with its length (no body for HEAD) and closes the connection.
fn write_reply(site: &Site, stream: TcpStream, method: &str, reply: Reply) -> std::io::Result<()> {
    let body: &[u8] = match &reply.body {
        Body::Static(bytes) => bytes,
        Body::Shared(bytes) => bytes,
        Body::Text(text) => text.as_bytes(),
        Body::Events => b"",
    };
    let mut head = status_line(reply.status);
    for (name, value) in headers(site, &reply) {
        head.push_str(&format!("{name}: {value}\r\n"));
    }
    head.push_str(&format!(
        "Content-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    ));
    let mut writer = BufWriter::new(&stream);
    writer.write_all(head.as_bytes())?;
    if method != "HEAD" {
        writer.write_all(body)?;
    }
    writer.flush()?;
    drop(writer);
    stream.shutdown(std::net::Shutdown::Write)
}

/// `/events`: a response without a length, one event per frame, until the client leaves or
/// the server stops.
fn stream_events(site: &Site, stream: TcpStream, reply: &Reply) {
    let Some(mut client) = site.live.as_ref().and_then(|live| live.client()) else {
        let _ = write_reply(
            site,
            stream,
            "GET",
            busy("too many event streams are open; close a viewer tab\n"),
        );
        return;
    };
    let mut writer = &stream;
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
