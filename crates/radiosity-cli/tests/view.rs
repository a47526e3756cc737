//! Tests of `radiosity view` and `radiosity export --html`: the program is started as a user
//! would, and spoken to over raw TCP with exact request lines (no HTTP client that would
//! normalise `..` or percent-encoding away). Every wait has a time limit, so a server that
//! hangs fails the test instead of hanging it; a server still running when its test ends is
//! killed.

use serde_json::Value;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant};

mod common;

use common::{Scratch, describe, run_in, stderr_of};

/// The longest any single wait here may take.
const LIMIT: Duration = Duration::from_secs(60);

/// A small, fast solve.
const SMALL: &[&str] = &["--quality", "draft", "--elements", "200", "--quiet"];

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// A running `radiosity view`, killed when dropped.
struct Viewer {
    child: Child,
    port: u16,
    url_line: String,
    /// Standard output's lines after the URL line.
    lines: Receiver<String>,
}

impl Viewer {
    /// Starts `radiosity view --no-open ARGS` in `dir` and waits for its URL line.
    fn start(dir: &Path, args: &[&str]) -> Viewer {
        let mut child = Command::new(env!("CARGO_BIN_EXE_radiosity"))
            .arg("view")
            .arg("--no-open")
            .args(args)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start radiosity view");
        let stdout = child.stdout.take().expect("stdout");
        let (send, lines) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if send.send(line).is_err() {
                    break;
                }
            }
        });
        let url_line = match lines.recv_timeout(LIMIT) {
            Ok(line) => line,
            Err(_) => {
                let _ = child.kill();
                let output = child.wait_with_output().expect("wait");
                panic!("no URL line within {LIMIT:?}: {}", describe(&output));
            }
        };
        let port = port_of(&url_line);
        Viewer {
            child,
            port,
            url_line,
            lines,
        }
    }

    fn get(&self, target: &str) -> Response {
        get(self.port, target)
    }

    /// Sends SIGINT (as Ctrl-C does) and waits, at most `limit`, for the exit.
    #[cfg(unix)]
    fn interrupt(mut self, limit: Duration) -> (std::process::ExitStatus, String, String) {
        sigint(&self.child);
        let status = wait_for(&mut self.child, limit);
        let mut stdout = String::new();
        while let Ok(line) = self.lines.recv_timeout(Duration::from_secs(2)) {
            stdout.push_str(&line);
            stdout.push('\n');
        }
        let mut stderr = String::new();
        if let Some(mut pipe) = self.child.stderr.take() {
            pipe.read_to_string(&mut stderr).expect("read stderr");
        }
        (status, stdout, stderr)
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The port of the first `http://127.0.0.1:<port>/` in `line`.
fn port_of(line: &str) -> u16 {
    let prefix = "http://127.0.0.1:";
    let at = line
        .find(prefix)
        .unwrap_or_else(|| panic!("no URL in {line:?}"))
        + prefix.len();
    let digits: String = line[at..]
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    assert_eq!(
        line[at + digits.len()..].chars().next(),
        Some('/'),
        "the URL ends with / in {line:?}"
    );
    digits.parse().expect("a port number")
}

struct Response {
    status: u16,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
}

impl Response {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }
}

fn connect(port: u16) -> TcpStream {
    let stream = TcpStream::connect(("127.0.0.1", port)).expect("connect to the viewer");
    stream.set_read_timeout(Some(LIMIT)).expect("read timeout");
    stream
        .set_write_timeout(Some(LIMIT))
        .expect("write timeout");
    stream
}

/// Sends `request` as it is and reads the whole answer (the connection is closed after it).
fn exchange(port: u16, request: &str) -> Response {
    let mut stream = connect(port);
    stream.write_all(request.as_bytes()).expect("send");
    let mut bytes = Vec::new();
    stream.read_to_end(&mut bytes).expect("read the answer");
    parse(&bytes, request.starts_with("HEAD"))
}

fn parse(bytes: &[u8], head: bool) -> Response {
    let end = bytes
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .unwrap_or_else(|| panic!("no end of headers in {:?}", String::from_utf8_lossy(bytes)));
    let text = String::from_utf8_lossy(&bytes[..end]).into_owned();
    let mut lines = text.split("\r\n");
    let status_line = lines.next().expect("a status line");
    let status = status_line
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("bad status line {status_line:?}"));
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(n, v)| (n.trim().to_owned(), v.trim().to_owned()))
        .collect();
    let body = bytes[end + 4..].to_vec();
    let response = Response {
        status,
        headers,
        body,
    };
    if !head && let Some(length) = response.header("Content-Length") {
        assert_eq!(
            length.parse::<usize>().expect("a length"),
            response.body.len(),
            "Content-Length"
        );
    }
    response
}

fn request(method: &str, target: &str, port: u16) -> String {
    format!("{method} {target} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nConnection: close\r\n\r\n")
}

fn get(port: u16, target: &str) -> Response {
    exchange(port, &request("GET", target, port))
}

fn u32_at(bytes: &[u8], at: usize) -> usize {
    u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes")) as usize
}

/// A GLB's JSON and BIN chunks, checking the magic and the length in its header.
fn glb_chunks(bytes: &[u8]) -> (Value, &[u8]) {
    assert_eq!(&bytes[..4], b"glTF", "GLB magic");
    assert_eq!(u32_at(bytes, 8), bytes.len(), "the GLB header's length");
    let json_len = u32_at(bytes, 12);
    let doc: Value = serde_json::from_slice(&bytes[20..20 + json_len]).expect("the JSON chunk");
    (doc, &bytes[20 + json_len + 8..])
}

/// The GLB's `_RADIANCE` of every vertex, in the file's global vertex order (primitive by
/// primitive), as little-endian bytes: what `/radiance.bin` holds.
fn glb_radiance(bytes: &[u8]) -> Vec<u8> {
    let (doc, bin) = glb_chunks(bytes);
    let mut out = Vec::new();
    for primitive in doc["meshes"][0]["primitives"]
        .as_array()
        .expect("primitives")
    {
        let index = primitive["attributes"]["_RADIANCE"]
            .as_u64()
            .expect("a _RADIANCE attribute") as usize;
        let accessor = &doc["accessors"][index];
        let view = &doc["bufferViews"][accessor["bufferView"].as_u64().expect("a view") as usize];
        assert!(view.get("byteStride").is_none_or(|s| s == 12), "tight VEC3");
        let start = view
            .get("byteOffset")
            .map_or(0, |o| o.as_u64().unwrap_or(0))
            + accessor
                .get("byteOffset")
                .map_or(0, |o| o.as_u64().unwrap_or(0));
        let count = accessor["count"].as_u64().expect("a count");
        out.extend_from_slice(&bin[start as usize..(start + 12 * count) as usize]);
    }
    out
}

/// Vertices of the GLB: the POSITION counts of its primitives (which share no vertex).
fn glb_vertex_count(bytes: &[u8]) -> usize {
    let (doc, _) = glb_chunks(bytes);
    doc["meshes"][0]["primitives"]
        .as_array()
        .expect("primitives")
        .iter()
        .map(|p| {
            let index = p["attributes"]["POSITION"].as_u64().expect("POSITION") as usize;
            doc["accessors"][index]["count"].as_u64().expect("a count") as usize
        })
        .sum()
}

/// The `data` of the `frame` events of `/events` until one is final or `limit` passes.
fn frames(port: u16, limit: Duration) -> Vec<Value> {
    let mut stream = connect(port);
    stream
        .set_read_timeout(Some(Duration::from_millis(500)))
        .expect("read timeout");
    stream
        .write_all(request("GET", "/events", port).as_bytes())
        .expect("send");
    let start = Instant::now();
    let mut text = String::new();
    let mut buffer = [0u8; 4096];
    let mut found = Vec::new();
    while start.elapsed() < limit {
        match stream.read(&mut buffer) {
            Ok(0) => break,
            Ok(n) => text.push_str(&String::from_utf8_lossy(&buffer[..n])),
            Err(_) => continue,
        }
        found = text
            .split("\n\n")
            .filter(|event| event.contains("event: frame"))
            .filter_map(|event| event.lines().find_map(|l| l.strip_prefix("data: ")))
            .filter_map(|data| serde_json::from_str::<Value>(data).ok())
            .collect();
        if found.last().is_some_and(|f| f["final"] == true) {
            break;
        }
    }
    assert!(
        text.starts_with("HTTP/1.1 200"),
        "the stream's answer: {text:?}"
    );
    assert!(text.contains("Content-Type: text/event-stream"), "{text:?}");
    found
}

// ---------------------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------------------

/// The URL line, the page, the model, HEAD and the methods that are refused.
#[test]
fn the_page_and_the_model_are_served() {
    let dir = Scratch::new("view-serve");
    let viewer = Viewer::start(dir.dir(), &[&["cornell"], SMALL].concat());
    let expected = format!(
        "serving cornell at http://127.0.0.1:{}/ (Ctrl-C to stop)",
        viewer.port
    );
    assert_eq!(viewer.url_line, expected);
    assert_ne!(viewer.port, 0);

    let page = viewer.get("/");
    assert_eq!(page.status, 200);
    assert_eq!(
        page.header("Content-Type"),
        Some("text/html; charset=utf-8")
    );
    assert_eq!(page.header("X-Content-Type-Options"), Some("nosniff"));
    let csp = page.header("Content-Security-Policy").expect("a CSP");
    for part in [
        "default-src 'none'",
        "script-src 'self'",
        "connect-src 'self'",
    ] {
        assert!(csp.contains(part), "{part} in {csp}");
    }
    assert!(
        !csp.contains("unsafe-inline") && !csp.contains("unsafe-eval"),
        "{csp}"
    );
    assert!(String::from_utf8_lossy(&page.body).contains("<html"));
    assert_eq!(viewer.get("/index.html").body, page.body);

    let model = viewer.get("/model.glb?frame=3");
    assert_eq!(model.status, 200);
    assert_eq!(model.header("Content-Type"), Some("model/gltf-binary"));
    assert_eq!(model.header("Cache-Control"), Some("no-store"));
    glb_chunks(&model.body);
    assert!(glb_vertex_count(&model.body) > 0);

    let head = exchange(viewer.port, &request("HEAD", "/model.glb", viewer.port));
    assert_eq!(head.status, 200);
    assert!(head.body.is_empty(), "HEAD has no body");
    assert_eq!(
        head.header("Content-Length"),
        Some(model.body.len().to_string().as_str())
    );

    for method in ["POST", "PUT", "DELETE", "OPTIONS"] {
        let answer = exchange(viewer.port, &request(method, "/", viewer.port));
        assert_eq!(answer.status, 405, "{method}");
    }
    // Not live: a solve that is not progressive has no live routes.
    for target in ["/events", "/radiance.bin", "/progress.json"] {
        assert_eq!(viewer.get(target).status, 404, "{target}");
    }
}

/// Loopback only: the listening socket is bound to 127.0.0.1, not to every interface.
#[test]
fn the_server_listens_on_loopback_only() {
    let dir = Scratch::new("view-loopback");
    let viewer = Viewer::start(dir.dir(), &[&["cornell"], SMALL].concat());
    assert!(viewer.url_line.contains("http://127.0.0.1:"));
    let stream = connect(viewer.port);
    assert!(stream.peer_addr().expect("peer").ip().is_loopback());
    #[cfg(target_os = "linux")]
    {
        // /proc/net/tcp lists listening sockets (state 0A) as ADDR:PORT in hex; 127.0.0.1 is
        // 0100007F (little-endian), every interface would be 00000000.
        let table = std::fs::read_to_string("/proc/net/tcp").expect("read /proc/net/tcp");
        let port = format!(":{:04X}", viewer.port);
        let listening: Vec<&str> = table
            .lines()
            .filter_map(|l| {
                let fields: Vec<&str> = l.split_whitespace().collect();
                (fields.len() > 3 && fields[1].ends_with(&port) && fields[3] == "0A")
                    .then_some(fields[1])
            })
            .collect();
        assert_eq!(listening, [format!("0100007F{port}")]);
        let table6 = std::fs::read_to_string("/proc/net/tcp6").unwrap_or_default();
        assert!(
            !table6.lines().any(|l| l
                .split_whitespace()
                .nth(1)
                .is_some_and(|a| a.ends_with(&port))),
            "no IPv6 listener on the port"
        );
    }
}

/// A port in use is an error that says what to do.
#[test]
fn a_port_in_use_is_refused() {
    let dir = Scratch::new("view-port");
    let viewer = Viewer::start(dir.dir(), &[&["cornell"], SMALL].concat());
    let port = viewer.port.to_string();
    let second = run_in(
        dir.dir(),
        &[&["view", "--no-open", "--port", &port, "cornell"], SMALL].concat(),
    );
    assert_eq!(second.status.code(), Some(1), "{}", describe(&second));
    let stderr = stderr_of(&second);
    assert!(
        stderr.contains(&format!("127.0.0.1:{port}")) && stderr.contains("--port 0"),
        "{stderr}"
    );
}

/// At most 16 event streams at once: the next is answered 503 (a server that cannot be made
/// to hold unbounded threads).
#[test]
fn event_streams_are_capped() {
    let dir = Scratch::new("view-cap");
    let viewer = Viewer::start(
        dir.dir(),
        &[&["cornell", "--solver", "progressive"][..], SMALL].concat(),
    );
    let streams: Vec<TcpStream> = (0..16)
        .map(|_| {
            let mut stream = connect(viewer.port);
            stream
                .write_all(request("GET", "/events", viewer.port).as_bytes())
                .expect("send");
            let mut head = [0u8; 12];
            stream
                .read_exact(&mut head)
                .expect("the stream's first bytes");
            assert_eq!(&head, b"HTTP/1.1 200");
            stream
        })
        .collect();
    let refused = viewer.get("/events");
    assert_eq!(refused.status, 503);
    assert!(refused.header("Retry-After").is_some());
    // Other requests are still answered.
    assert_eq!(viewer.get("/progress.json").status, 200);
    drop(streams);
}

/// Nothing but the embedded page and the model can be read, however the path is spelt.
#[test]
fn no_path_reaches_the_file_system() {
    let dir = Scratch::new("view-paths");
    std::fs::write(dir.path("secret.txt"), "secret").expect("write a file");
    let viewer = Viewer::start(dir.dir(), &[&["cornell"], SMALL].concat());
    for target in [
        "/../Cargo.toml",
        "/%2e%2e/Cargo.toml",
        "/..%2fCargo.toml",
        "/%2E%2E%5CCargo.toml",
        "/..\\Cargo.toml",
        "//etc/passwd",
        "/etc/passwd",
        "/%2Fetc%2Fpasswd",
        "/vendor/../../Cargo.toml",
        "/vendor/%2e%2e/%2e%2e/Cargo.toml",
        "/C:/Windows",
        "/C:%5CWindows",
        "/./index.html",
        "/index.html%00",
        // Files that exist but are not assets: the working directory's, the repository's.
        "/secret.txt",
        "/Cargo.toml",
        "/src/main.rs",
        "/crates/radiosity-cli/Cargo.toml",
        "/assets/viewer/index.html",
        "http://127.0.0.1/etc/passwd",
    ] {
        let answer = viewer.get(target);
        assert_eq!(answer.status, 404, "{target}");
        let body = String::from_utf8_lossy(&answer.body);
        assert!(
            !body.contains("[package]") && !body.contains("root:") && !body.contains("secret"),
            "{target}: {body}"
        );
    }
}

/// Another Host (a DNS-rebinding page) or none is refused; both local names are served.
#[test]
fn other_hosts_are_refused() {
    let dir = Scratch::new("view-hosts");
    let viewer = Viewer::start(dir.dir(), &[&["cornell"], SMALL].concat());
    let port = viewer.port;
    for host in [
        format!("evil.example:{port}"),
        format!("127.0.0.1.evil.example:{port}"),
        "127.0.0.1".to_owned(),
        format!("127.0.0.1:{}", port.wrapping_add(1)),
    ] {
        let answer = exchange(
            port,
            &format!("GET /model.glb HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n"),
        );
        assert!(
            answer.status == 421 || answer.status == 403,
            "{host}: {}",
            answer.status
        );
        assert!(!answer.body.starts_with(b"glTF"), "{host}");
    }
    let missing = exchange(port, "GET / HTTP/1.0\r\n\r\n");
    assert!(
        missing.status == 421 || missing.status == 403 || missing.status == 400,
        "no Host: {}",
        missing.status
    );
    let twice = exchange(
        port,
        &format!(
            "GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nHost: evil.example:{port}\r\n\
             Connection: close\r\n\r\n"
        ),
    );
    assert!(
        twice.status == 421 || twice.status == 403,
        "two Hosts: {}",
        twice.status
    );
    let local = exchange(
        port,
        &format!("GET / HTTP/1.1\r\nHost: localhost:{port}\r\nConnection: close\r\n\r\n"),
    );
    assert_eq!(local.status, 200);
}

/// A `.glb` given as SCENE is served byte for byte, without a solve.
#[test]
fn a_glb_is_served_as_it_is() {
    let dir = Scratch::new("view-glb");
    let export = run_in(
        dir.dir(),
        &[&["export", "cornell", "-o", "box.glb"], SMALL].concat(),
    );
    assert!(export.status.success(), "{}", describe(&export));
    let file = std::fs::read(dir.path("box.glb")).expect("read the export");
    let viewer = Viewer::start(dir.dir(), &["box.glb"]);
    assert!(
        viewer
            .url_line
            .starts_with("serving box at http://127.0.0.1:")
    );
    let served = viewer.get("/model.glb");
    assert_eq!(served.status, 200);
    assert!(served.body == file, "the served model is the file");

    // A file that is not a GLB, and a missing one, are refused with a message naming them.
    // A device behind a .glb name is refused before a byte is read (no endless read).
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("/dev/zero", dir.path("zero.glb")).expect("symlink");
        let output = run_in(dir.dir(), &["view", "--no-open", "zero.glb"]);
        assert_eq!(output.status.code(), Some(1), "{}", describe(&output));
        let stderr = stderr_of(&output);
        assert!(
            stderr.contains("zero.glb") && stderr.contains("regular file"),
            "{stderr}"
        );
    }
    std::fs::write(dir.path("fake.glb"), "not a model").expect("write");
    for (name, text) in [
        ("fake.glb", "not a binary glTF"),
        ("missing.glb", "missing.glb"),
    ] {
        let output = run_in(dir.dir(), &["view", "--no-open", name]);
        assert_eq!(output.status.code(), Some(1), "{}", describe(&output));
        assert!(stderr_of(&output).contains(text), "{}", describe(&output));
    }
}

/// `--solver progressive`: the page gets frames while the solve runs, the residual falls, and
/// `/radiance.bin` holds 12 bytes per vertex that change from frame 0 (the model) on.
#[test]
fn a_progressive_solve_is_shown_while_it_runs() {
    let dir = Scratch::new("view-live");
    // 600 elements, a frame every 5 shots: a solve of a few hundred frames, long enough
    // (tenths of a second) for the event stream, opened first, to see several.
    let viewer = Viewer::start(
        dir.dir(),
        &[
            &["cornell", "--solver", "progressive", "--frame-shots", "5"][..],
            &["--quality", "draft", "--elements", "600", "--quiet"],
        ]
        .concat(),
    );
    let port = viewer.port;
    let stream = std::thread::spawn(move || frames(port, LIMIT));
    let model = viewer.get("/model.glb").body;
    let vertices = glb_vertex_count(&model);
    let first = viewer.get("/radiance.bin");
    let events = stream.join().expect("the event stream's reader");
    assert!(events.len() >= 2, "at least two frames: {events:?}");
    let residual = |f: &Value| f["residual"].as_f64().expect("a residual");
    let (head, last) = (&events[0], &events[events.len() - 1]);
    assert!(residual(last) < residual(head), "{events:?}");
    assert!(
        last["shots"].as_u64() > head["shots"].as_u64(),
        "{events:?}"
    );
    assert_eq!(last["final"], true, "the stream ends with the final state");
    assert_eq!(last["converged"], true, "the small solve converges");

    let latest = viewer.get("/radiance.bin?frame=99");
    assert_eq!(latest.status, 200);
    assert_eq!(latest.header("Cache-Control"), Some("no-store"));
    assert_eq!(latest.body.len(), 12 * vertices);
    assert_eq!(first.body.len(), 12 * vertices);
    let frame: usize = latest
        .header("X-Radiosity-Frame")
        .and_then(|f| f.parse().ok())
        .expect("an X-Radiosity-Frame header");
    assert_eq!(Some(frame as u64), last["frame"].as_u64());
    // Frame 0 is the model's own radiance; the solve changed it.
    if first.header("X-Radiosity-Frame") == Some("0") {
        assert!(
            first.body == glb_radiance(&model),
            "frame 0 is the model's radiance"
        );
    }
    assert_ne!(latest.body, glb_radiance(&model), "the radiance changed");
    if first.header("X-Radiosity-Frame") != Some(frame.to_string().as_str()) {
        assert_ne!(
            first.body, latest.body,
            "different frames, different radiance"
        );
    }

    let progress: Value =
        serde_json::from_slice(&viewer.get("/progress.json").body).expect("progress JSON");
    let history = progress["frames"].as_array().expect("frames");
    assert_eq!(history.len(), frame);
    assert!(history.len() >= 2);
    assert!(residual(&history[history.len() - 1]) < residual(&history[0]));
    assert_eq!(progress["converged"], true);
    // A second client, late, still gets the final state.
    let late = frames(viewer.port, Duration::from_secs(5));
    assert_eq!(late.last().map(|f| &f["frame"]), Some(&last["frame"]));
}

/// `export --html DIR`: the page's files as served, and the model; replaced whole on a second
/// run; a folder that is not an earlier export is refused, and a failure leaves nothing.
#[test]
fn export_html_writes_the_page_and_the_model() {
    let dir = Scratch::new("view-html");
    let output = run_in(
        dir.dir(),
        &[
            &["export", "cornell", "--html", "site", "-o", "box.glb"],
            SMALL,
        ]
        .concat(),
    );
    assert!(output.status.success(), "{}", describe(&output));
    assert_eq!(
        dir.entries(),
        ["box.glb", "site"],
        "no temporary folder left"
    );
    let site = dir.path("site");
    let model = std::fs::read(site.join("model.glb")).expect("the model");
    assert!(
        model == std::fs::read(dir.path("box.glb")).expect("-o"),
        "the same model"
    );
    glb_chunks(&model);
    assert!(site.join("index.html").is_file());

    // Every file is what the server serves at its path.
    let viewer = Viewer::start(dir.dir(), &["box.glb"]);
    let mut files = Vec::new();
    collect_files(&site, "", &mut files);
    assert!(files.len() >= 2, "{files:?}");
    for name in &files {
        let served = viewer.get(&format!("/{name}"));
        assert_eq!(served.status, 200, "{name}");
        assert!(
            served.body == std::fs::read(site.join(name)).expect("read"),
            "{name} as served"
        );
    }
    drop(viewer);

    // A second export replaces the first (only --html this time).
    std::fs::write(site.join("stale.txt"), "old").expect("write");
    let again = run_in(
        dir.dir(),
        &[&["export", "cornell", "--html", "site"], SMALL].concat(),
    );
    assert!(again.status.success(), "{}", describe(&again));
    assert!(!site.join("stale.txt").exists(), "replaced whole");
    assert_eq!(dir.entries(), ["box.glb", "site"]);

    // A folder with other files is left alone.
    std::fs::create_dir(dir.path("mine")).expect("mkdir");
    std::fs::write(dir.path("mine/notes.txt"), "keep").expect("write");
    let refused = run_in(
        dir.dir(),
        &[&["export", "cornell", "--html", "mine"], SMALL].concat(),
    );
    assert_eq!(refused.status.code(), Some(1), "{}", describe(&refused));
    assert!(
        stderr_of(&refused).contains("not empty"),
        "{}",
        describe(&refused)
    );
    assert_eq!(common::entries(&dir.path("mine")), ["notes.txt"]);

    // A folder that cannot be made: nothing is written anywhere.
    let failed = run_in(
        dir.dir(),
        &[&["export", "cornell", "--html", "missing/site"], SMALL].concat(),
    );
    assert_eq!(failed.status.code(), Some(1), "{}", describe(&failed));
    assert_eq!(
        dir.entries(),
        ["box.glb", "mine", "site"],
        "nothing left behind"
    );

    // With -o too, a failed --html takes the -o file with it.
    let both = run_in(
        dir.dir(),
        &[
            &[
                "export",
                "cornell",
                "-o",
                "other.glb",
                "--html",
                "missing/site",
            ],
            SMALL,
        ]
        .concat(),
    );
    assert_eq!(both.status.code(), Some(1), "{}", describe(&both));
    assert_eq!(dir.entries(), ["box.glb", "mine", "site"], "no other.glb");

    // Neither -o nor --html: a usage error.
    let usage = run_in(dir.dir(), &["export", "cornell"]);
    assert_eq!(usage.status.code(), Some(2), "{}", describe(&usage));
}

fn collect_files(dir: &Path, prefix: &str, out: &mut Vec<String>) {
    for entry in std::fs::read_dir(dir).expect("list") {
        let entry = entry.expect("entry");
        let name = format!("{prefix}{}", entry.file_name().to_string_lossy());
        if entry.file_type().expect("type").is_dir() {
            collect_files(&entry.path(), &format!("{name}/"), out);
        } else {
            out.push(name);
        }
    }
}

/// Ctrl-C (SIGINT) stops the server: `stopped`, exit status 0, within seconds; also while a
/// progressive solve is running, without a panic.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_the_server_cleanly() {
    let dir = Scratch::new("view-ctrl-c");
    let viewer = Viewer::start(dir.dir(), &[&["cornell"], SMALL].concat());
    assert_eq!(viewer.get("/").status, 200);
    let port = viewer.port;
    let (status, stdout, stderr) = viewer.interrupt(Duration::from_secs(10));
    assert!(status.success(), "{status:?}\n{stdout}\n{stderr}");
    assert_eq!(stdout, "stopped\n");
    assert!(
        TcpStream::connect(("127.0.0.1", port)).is_err(),
        "nothing listens any more"
    );

    // Mid-solve: a slow progressive solve (a frame every shot, a tight tolerance), with an
    // event stream open.
    let viewer = Viewer::start(
        dir.dir(),
        &[
            &["cornell", "--solver", "progressive", "--frame-shots", "1"][..],
            &["--tolerance", "1e-12", "--max-iterations", "100000000"],
            &["--quality", "draft", "--elements", "600", "--quiet"],
        ]
        .concat(),
    );
    let mut stream = connect(viewer.port);
    stream
        .write_all(request("GET", "/events", viewer.port).as_bytes())
        .expect("send");
    let mut start = [0u8; 64];
    let _ = stream.read(&mut start);
    let (status, stdout, stderr) = viewer.interrupt(Duration::from_secs(10));
    assert!(status.success(), "{status:?}\n{stdout}\n{stderr}");
    assert_eq!(stdout, "stopped\n");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// Sends SIGINT to a process.
#[cfg(unix)]
fn sigint(child: &Child) {
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(sent.success(), "kill -INT failed");
}

/// Waits, at most `limit`, for `child` to exit.
#[cfg(unix)]
fn wait_for(child: &mut Child, limit: Duration) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("poll the child") {
            return status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("no exit within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Ctrl-C before the page is served (during a long solve) stops the solve: `stopped`, status
/// 0; a second Ctrl-C stops at once (status 130), for stages that check rarely.
#[cfg(unix)]
#[test]
fn ctrl_c_during_the_solve_stops_it() {
    let dir = Scratch::new("view-ctrl-c-solve");
    // A hierarchical solve of 200 000 elements: seconds of meshing and links.
    let long = [
        "view",
        "--no-open",
        "cornell",
        "--solver",
        "hierarchical",
        "--elements",
        "200000",
        "--quality",
        "draft",
        "--quiet",
    ];
    let start = |dir: &Path| {
        Command::new(env!("CARGO_BIN_EXE_radiosity"))
            .args(long)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start radiosity view")
    };
    let mut child = start(dir.dir());
    std::thread::sleep(Duration::from_millis(500));
    sigint(&child);
    let status = wait_for(&mut child, LIMIT);
    let output = child.wait_with_output().expect("output");
    assert!(status.success(), "{status:?} {}", describe(&output));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.ends_with("stopped\n"), "{stdout}");
    assert!(
        !stderr_of(&output).contains("panicked"),
        "{}",
        describe(&output)
    );

    let mut child = start(dir.dir());
    std::thread::sleep(Duration::from_millis(500));
    sigint(&child);
    std::thread::sleep(Duration::from_millis(200));
    sigint(&child);
    let status = wait_for(&mut child, Duration::from_secs(5));
    // 130 when the second Ctrl-C came before the solve noticed the first; 0 otherwise.
    assert!(status.code() == Some(130) || status.success(), "{status:?}");
}
