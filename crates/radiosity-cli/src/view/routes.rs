//! From a request's method, target and Host to what is answered. Every answer comes from the
//! embedded page ([`super::assets`]), the model in memory or the live state: no path is ever
//! looked up on the file system, and a target is matched only against exact names, so
//! percent-encoding, `..`, `//`, backslashes or drive letters can only miss (404).

use super::assets;
use super::live::Live;
use std::sync::Arc;

/// What the server holds for its clients: read-only once serving starts.
pub struct Site {
    /// The port the listener is bound to: the only one a Host header may name.
    pub port: u16,
    /// The model, `/model.glb`.
    pub model: Arc<Vec<u8>>,
    /// The progressive solve's state, when the solve is watched live.
    pub live: Option<Arc<Live>>,
    /// The Content-Security-Policy of every answer.
    pub csp: String,
}

/// An answer's body.
pub enum Body {
    Static(&'static [u8]),
    Shared(Arc<Vec<u8>>),
    Text(String),
    /// The Server-Sent Events stream of `/events` (GET only; HEAD gets headers).
    Events,
}

pub struct Reply {
    pub status: u16,
    pub content_type: &'static str,
    pub body: Body,
    /// `Cache-Control: no-store` (the model and the live routes change between runs).
    pub no_store: bool,
    /// Further headers.
    pub headers: Vec<(&'static str, String)>,
}

impl Reply {
    pub fn text(status: u16, text: impl Into<String>) -> Reply {
        Reply {
            status,
            content_type: "text/plain; charset=utf-8",
            body: Body::Text(text.into()),
            no_store: true,
            headers: Vec::new(),
        }
    }

    fn not_found() -> Reply {
        Reply::text(404, "not found\n")
    }
}

/// The answer to `method` on `target` (the request line's target, query included) with the
/// request's Host header.
pub fn route(site: &Site, method: &str, target: &str, host: Option<&str>) -> Reply {
    if !host_is_allowed(host, site.port) {
        return Reply::text(
            421,
            format!(
                "this server answers only requests for 127.0.0.1:{port} or localhost:{port}\n",
                port = site.port
            ),
        );
    }
    if method != "GET" && method != "HEAD" {
        let mut reply = Reply::text(405, "only GET and HEAD are allowed\n");
        reply.headers.push(("Allow", "GET, HEAD".into()));
        return reply;
    }
    let path = target.split_once('?').map_or(target, |(path, _)| path);
    let Some(name) = asset_name(path) else {
        return Reply::not_found();
    };
    match name {
        "model.glb" => Reply {
            status: 200,
            content_type: assets::content_type(name),
            body: Body::Shared(Arc::clone(&site.model)),
            no_store: true,
            headers: Vec::new(),
        },
        "events" | "radiance.bin" | "progress.json" => match &site.live {
            Some(live) => live_route(live, name),
            None => Reply::not_found(),
        },
        _ => match assets::get(name) {
            Some(bytes) => Reply {
                status: 200,
                content_type: assets::content_type(name),
                body: Body::Static(bytes),
                no_store: false,
                headers: Vec::new(),
            },
            None => Reply::not_found(),
        },
    }
}

fn live_route(live: &Live, name: &str) -> Reply {
    let reply = |content_type, body| Reply {
        status: 200,
        content_type,
        body,
        no_store: true,
        headers: Vec::new(),
    };
    match name {
        "events" => reply("text/event-stream", Body::Events),
        "progress.json" => reply("application/json", Body::Text(live.progress_json())),
        _ => {
            let (frame, radiance) = live.radiance();
            let mut answer = reply("application/octet-stream", Body::Shared(radiance));
            answer
                .headers
                .push(("X-Radiosity-Frame", frame.to_string()));
            answer
        }
    }
}

/// The name looked up for a request path: `/` is `index.html`; otherwise the path without its
/// leading `/`, accepted only when made of plain segments (letters, digits, `.`, `-`, `_`;
/// no empty, `.` or `..` segment). Anything else (`%`, `\`, `:`, `//`, an absolute-form
/// target) is refused here, before any lookup.
fn asset_name(path: &str) -> Option<&str> {
    if path == "/" {
        return Some("index.html");
    }
    let name = path.strip_prefix('/')?;
    let plain = name.split('/').all(|segment| {
        !segment.is_empty()
            && segment != "."
            && segment != ".."
            && segment
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'.' || b == b'-' || b == b'_')
    });
    plain.then_some(name)
}

/// Only `127.0.0.1:PORT` and `localhost:PORT` (what the printed URL and a browser on this
/// machine send): another name could be a DNS rebinding page reading the model.
fn host_is_allowed(host: Option<&str>, port: u16) -> bool {
    let Some(host) = host else {
        return false;
    };
    let host = host.trim();
    let Some((name, given_port)) = host.rsplit_once(':') else {
        return false;
    };
    given_port == port.to_string()
        && (name == "127.0.0.1" || name.eq_ignore_ascii_case("localhost"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn site() -> Site {
        Site {
            port: 8123,
            model: Arc::new(b"glTF".to_vec()),
            live: None,
            csp: String::new(),
        }
    }

    fn status(method: &str, target: &str, host: Option<&str>) -> u16 {
        route(&site(), method, target, host).status
    }

    const HOST: Option<&str> = Some("127.0.0.1:8123");

    #[test]
    fn the_page_and_the_model_are_served() {
        assert_eq!(status("GET", "/", HOST), 200);
        assert_eq!(status("GET", "/index.html", HOST), 200);
        assert_eq!(
            status("HEAD", "/model.glb?x=1", Some("localhost:8123")),
            200
        );
        assert_eq!(status("GET", "/events", HOST), 404);
        assert_eq!(status("POST", "/", HOST), 405);
    }

    /// A page file whose name the router refuses (a space, `+`, `@`...) would be a 404.
    #[test]
    fn every_embedded_file_is_reachable() {
        for (name, bytes) in assets::table() {
            let reply = route(&site(), "GET", &format!("/{name}"), HOST);
            assert_eq!(reply.status, 200, "{name}");
            assert!(
                matches!(reply.body, Body::Static(b) if b == *bytes),
                "{name}"
            );
        }
    }

    #[test]
    fn nothing_else_is_reachable() {
        for target in [
            "/../Cargo.toml",
            "/%2e%2e/Cargo.toml",
            "/..%2fCargo.toml",
            "/%2E%2E%5CCargo.toml",
            "//etc/passwd",
            "/etc/passwd",
            "/vendor/../../Cargo.toml",
            "/./index.html",
            "/C:/Windows",
            "/C:\\Windows",
            "http://127.0.0.1:8123/index.html",
            "*",
            "",
            "/src/main.rs",
            "/index.html/",
        ] {
            assert_eq!(status("GET", target, HOST), 404, "{target}");
        }
    }

    #[test]
    fn other_hosts_are_refused() {
        for host in [
            None,
            Some("evil.example:8123"),
            Some("127.0.0.1"),
            Some("127.0.0.1:80"),
            Some("127.0.0.1.evil.example:8123"),
            Some("[::1]:8123"),
        ] {
            assert_eq!(status("GET", "/", host), 421, "{host:?}");
        }
    }
}
