//! The Content-Security-Policy of the page: scripts, styles, fetches and images from the
//! server itself only. The one inline script a module page needs, its import map
//! (`<script type="importmap">`, which browsers only take inline), is allowed by its SHA-256
//! hash, computed from the embedded `index.html`: no other inline script can run.

/// The policy for the page whose `index.html` is `index`.
pub fn policy(index: &[u8]) -> String {
    let mut script_src = String::from("'self'");
    for script in inline_scripts(&String::from_utf8_lossy(index)) {
        script_src.push_str(" 'sha256-");
        script_src.push_str(&hash_source(script));
        script_src.push('\'');
    }
    format!(
        "default-src 'none'; script-src {script_src}; style-src 'self'; img-src 'self' data: blob:; \
         connect-src 'self'; worker-src 'self' blob:; font-src 'self'; base-uri 'none'; \
         form-action 'none'; frame-ancestors 'none'"
    )
}

/// The contents of the `<script>` elements of `html` without a `src` attribute.
fn inline_scripts(html: &str) -> Vec<&str> {
    let lower = html.to_ascii_lowercase();
    let mut found = Vec::new();
    let mut at = 0;
    while let Some(start) = lower[at..].find("<script").map(|i| i + at) {
        let Some(tag_end) = lower[start..].find('>').map(|i| i + start) else {
            break;
        };
        let Some(close) = lower[tag_end..].find("</script").map(|i| i + tag_end) else {
            break;
        };
        let tag = &lower[start..tag_end];
        if !tag.contains(" src=") {
            found.push(&html[tag_end + 1..close]);
        }
        at = close;
    }
    found
}

/// The CSP hash source of `script`: base64 of its SHA-256 (CSP Level 3, "hash-source").
fn hash_source(script: &str) -> String {
    use sha2::Digest;
    base64::encode(sha2::Sha256::digest(script.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hash_source_matches_the_specifications_example() {
        // CSP's own example: 'sha256-' of `alert('Hello, world.');`.
        assert_eq!(
            hash_source("alert('Hello, world.');"),
            "qznLcsROx4GACP2dm0UCKCzCG+HiZ1guq6ZZDob/Tng="
        );
    }

    #[test]
    fn only_inline_scripts_are_hashed() {
        let html = r#"<script type="importmap">{"imports":{}}</script><script type="module" src="./viewer.js"></script>"#;
        assert_eq!(inline_scripts(html), vec![r#"{"imports":{}}"#]);
        let policy = policy(html.as_bytes());
        assert_eq!(policy.matches("'sha256-").count(), 1);
        assert!(policy.contains("connect-src 'self'"));
    }
}
