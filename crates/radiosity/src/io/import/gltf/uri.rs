//! URIs (`data:`, `file:`, relative paths) and the buffers they hold.

use std::path::{Path, PathBuf};

use ::gltf::Document;

use super::{FIX_BROKEN, invalid};
use crate::error::Result;

/// Why the data behind a URI could not be read.
pub(super) enum UriError {
    /// A file that could not be read.
    Io(PathBuf, std::io::Error),
    /// A URI that cannot be resolved (bad base64, an unsupported scheme, ...).
    Bad(String),
}

/// Reads what a URI points to: a `data:` URI, a `file:` URI, or a path relative to the glTF
/// file (percent-encoded, as URIs are). Of a file, at most `limit` bytes are read.
pub(super) fn read_uri(
    uri: &str,
    base: &Path,
    limit: u64,
) -> std::result::Result<Vec<u8>, UriError> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let Some((header, data)) = rest.split_once(',') else {
            return Err(UriError::Bad(
                "the data: URI has no ',' before its data".to_owned(),
            ));
        };
        return if header.ends_with(";base64") {
            decode_base64(data).ok_or_else(|| {
                UriError::Bad("the data: URI holds characters that are not base64".to_owned())
            })
        } else {
            Ok(percent_decode(data))
        };
    }
    let path_text = if let Some(rest) = uri.strip_prefix("file://") {
        rest
    } else if let Some(rest) = uri.strip_prefix("file:") {
        rest
    } else if let Some(scheme) = uri_scheme(uri) {
        return Err(UriError::Bad(format!(
            "the URI uses the scheme '{scheme}:', which this importer does not fetch; download \
             the data and refer to it by a relative path"
        )));
    } else {
        uri
    };
    let decoded = String::from_utf8(percent_decode(path_text)).map_err(|_| {
        UriError::Bad(format!(
            "the URI '{uri}' does not decode to a UTF-8 file name"
        ))
    })?;
    let path = base.join(decoded);
    crate::io::input::read_regular_file_at_most(&path, limit).map_err(|e| UriError::Io(path, e))
}

/// The scheme of an absolute URI (`http`, `https`, ...), if it has one. A single letter
/// before the colon is taken as a Windows drive, not a scheme.
fn uri_scheme(uri: &str) -> Option<&str> {
    let (scheme, _) = uri.split_once(':')?;
    let mut chars = scheme.chars();
    let first = chars.next()?;
    let valid = first.is_ascii_alphabetic()
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'));
    (valid && scheme.len() > 1).then_some(scheme)
}

/// Decodes `%XX` escapes; a `%` not followed by two hex digits is kept as it is (the
/// `urlencoding` crate's `decode_binary`).
fn percent_decode(text: &str) -> Vec<u8> {
    urlencoding::decode_binary(text.as_bytes()).into_owned()
}

/// Decodes base64 (standard or URL-safe alphabet, padding optional, whitespace ignored).
/// Returns `None` on any other character.
///
/// The `base64` crate decodes; what it is handed is first brought to its standard alphabet
/// without padding: whitespace dropped, `-` and `_` read as `+` and `/`, nothing read from the
/// first `=` on, and a single character left over at the end (6 bits, no whole byte) dropped.
fn decode_base64(text: &str) -> Option<Vec<u8>> {
    let body = text.split_once('=').map_or(text, |(body, _)| body);
    let needs_mapping = body
        .bytes()
        .any(|b| matches!(b, b'-' | b'_' | b' ' | b'\t' | b'\r' | b'\n'));
    let mut standard: std::borrow::Cow<'_, [u8]> = if needs_mapping {
        body.bytes()
            .filter(|b| !matches!(b, b' ' | b'\t' | b'\r' | b'\n'))
            .map(|b| match b {
                b'-' => b'+',
                b'_' => b'/',
                other => other,
            })
            .collect::<Vec<u8>>()
            .into()
    } else {
        body.as_bytes().into()
    };
    if standard.len() % 4 == 1 {
        let last = standard[standard.len() - 1];
        if !(last.is_ascii_alphanumeric() || last == b'+' || last == b'/') {
            return None;
        }
        let keep = standard.len() - 1;
        standard.to_mut().truncate(keep);
    }
    base64::decode_config(
        &standard,
        base64::STANDARD_NO_PAD.decode_allow_trailing_bits(true),
    )
    .ok()
}

/// Loads every buffer: the GLB's BIN chunk, data URIs, or files next to the glTF file.
pub(super) fn load_buffers(
    document: &Document,
    mut blob: Option<Vec<u8>>,
    base: &Path,
    file: &str,
) -> Result<Vec<Vec<u8>>> {
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let element = match buffer.name() {
            Some(name) => format!("buffer {} (\"{name}\")", buffer.index()),
            None => format!("buffer {}", buffer.index()),
        };
        let data = match buffer.source() {
            ::gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                invalid(
                    file,
                    element.as_str(),
                    "it has no uri, so it must be the BIN chunk of a .glb, but the file has no \
                     (unused) BIN chunk",
                    FIX_BROKEN,
                )
            })?,
            ::gltf::buffer::Source::Uri(uri) => {
                // A buffer is its byteLength: a larger file (or one that names a huge
                // file) costs no more than that.
                read_uri(uri, base, buffer.length() as u64).map_err(|error| match error {
                    // Not `Error::Io`: its message could name only the buffer file, and the
                    // user needs both that and the glTF file that refers to it.
                    UriError::Io(path, source) => invalid(
                        file,
                        element.as_str(),
                        format!("its file {} cannot be read: {source}", path.display()),
                        match crate::io::input::fix_for(&source) {
                            Some(fix) if crate::io::input::is_outside_scene(&source) => fix,
                            _ => {
                                "a .gltf file names its buffer files in buffers[].uri, \
                                 relative to itself: keep the .bin file next to the .gltf \
                                 with that name, or export a single .glb instead"
                            }
                        },
                    ),
                    UriError::Bad(problem) => invalid(file, element.as_str(), problem, FIX_BROKEN),
                })?
            }
        };
        if data.len() < buffer.length() {
            return Err(invalid(
                file,
                element,
                format!(
                    "it should hold {} bytes but only {} could be read",
                    buffer.length(),
                    data.len()
                ),
                "the buffer file or the .glb is truncated (an interrupted download or copy?); \
                 get or export it again",
            ));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// A URI problem as a message, for warnings about textures.
pub(super) fn uri_problem(error: UriError) -> String {
    match error {
        UriError::Io(path, e) => format!("{} cannot be read: {e}", path.display()),
        UriError::Bad(problem) => problem,
    }
}

#[cfg(test)]
mod tests {
    use super::{decode_base64, percent_decode};

    #[test]
    fn base64_is_lenient_as_before() {
        let d = |s: &str| decode_base64(s);
        assert_eq!(d("aGVsbG8="), Some(b"hello".to_vec()));
        assert_eq!(d("aGVsbG8"), Some(b"hello".to_vec()));
        assert_eq!(d("aGVs\r\n bG8=\n"), Some(b"hello".to_vec()));
        assert_eq!(d(""), Some(Vec::new()));
        // Both alphabets, mixed.
        assert_eq!(d("-_+/"), Some(vec![0xfb, 0xff, 0xbf]));
        // Nothing is read from the first '=' on, not even characters that are not base64.
        assert_eq!(d("aGk=!!!"), Some(b"hi".to_vec()));
        assert_eq!(d("aGk=aGk="), Some(b"hi".to_vec()));
        // Trailing bits that do not make a byte are dropped, a lone last character too.
        assert_eq!(d("aGl"), Some(b"hi".to_vec()));
        assert_eq!(d("aGkB"), Some(vec![b'h', b'i', 0x01]));
        assert_eq!(d("aGlsZ"), Some(b"hil".to_vec()));
        // Anything else is an error, also as the lone last character.
        assert_eq!(d("aGk*"), None);
        assert_eq!(d("aGlsb"), Some(b"hil".to_vec()));
        assert_eq!(d("aGls!"), None);
        assert_eq!(d("aé"), None);
    }

    #[test]
    fn percent_decoding_keeps_what_is_not_an_escape() {
        assert_eq!(percent_decode("a%20b"), b"a b");
        assert_eq!(percent_decode("%C3%A9"), "é".as_bytes());
        assert_eq!(percent_decode("100%"), b"100%");
        assert_eq!(percent_decode("%4"), b"%4");
        assert_eq!(percent_decode("%zz%41"), b"%zzA");
        assert_eq!(percent_decode("%4z"), b"%4z");
        assert_eq!(percent_decode("a+b"), b"a+b");
        assert_eq!(percent_decode("%ff"), [0xff]);
    }
}
