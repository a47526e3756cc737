//! The viewer's page, embedded at build time from `assets/viewer/`: the only files the server
//! serves besides the model it made. Nothing is read from disk at run time, so no request can
//! reach another file.

use include_dir::{Dir, include_dir};
use std::collections::BTreeMap;
use std::sync::OnceLock;

static VIEWER: Dir<'static> = include_dir!("$CARGO_MANIFEST_DIR/assets/viewer");

/// Every embedded file by its path below the page's folder, `/`-separated
/// (`index.html`, `vendor/three/three.module.min.js`).
pub fn table() -> &'static BTreeMap<String, &'static [u8]> {
    static TABLE: OnceLock<BTreeMap<String, &'static [u8]>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut table = BTreeMap::new();
        collect(&VIEWER, &mut table);
        table
    })
}

fn collect(dir: &'static Dir<'static>, table: &mut BTreeMap<String, &'static [u8]>) {
    for file in dir.files() {
        let name: Vec<String> = file
            .path()
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect();
        table.insert(name.join("/"), file.contents());
    }
    for sub in dir.dirs() {
        collect(sub, table);
    }
}

/// The embedded file at `path` (as in [`table`]), if there is one.
pub fn get(path: &str) -> Option<&'static [u8]> {
    table().get(path).copied()
}

/// The Content-Type of a file by its name's extension.
pub fn content_type(path: &str) -> &'static str {
    let name = path.rsplit('/').next().unwrap_or(path);
    let extension = match name.rsplit_once('.') {
        Some((_, extension)) => extension.to_ascii_lowercase(),
        None => String::new(),
    };
    match extension.as_str() {
        "html" | "htm" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "css" => "text/css; charset=utf-8",
        "json" | "map" => "application/json",
        "png" => "image/png",
        "jpg" | "jpeg" => "image/jpeg",
        "svg" => "image/svg+xml",
        "ico" => "image/x-icon",
        "wasm" => "application/wasm",
        "glb" => "model/gltf-binary",
        "txt" | "md" | "" => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_is_embedded() {
        assert!(get("index.html").is_some());
        assert!(
            table()
                .keys()
                .all(|k| !k.contains('\\') && !k.starts_with('/'))
        );
    }

    #[test]
    fn content_types() {
        assert_eq!(content_type("a/b.JS"), "text/javascript; charset=utf-8");
        assert_eq!(content_type("model.glb"), "model/gltf-binary");
        assert_eq!(
            content_type("vendor/three/LICENSE"),
            "text/plain; charset=utf-8"
        );
        assert_eq!(content_type("x.svg"), "image/svg+xml");
    }
}
