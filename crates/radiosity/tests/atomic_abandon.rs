//! `abandon_writes` (a second signal, on which the command-line program exits at once) while
//! an output is written: the temporary is removed while the writer still holds it, and the
//! write is not persisted. Process-wide, so this test has its binary to itself.

use radiosity::Error;
use radiosity::io::atomic::{abandon_writes, write_atomically, write_error, writes_cancelled};
use std::fs;
use std::io::Write;
use std::path::Path;

fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .expect("list the directory")
        .map(|e| {
            e.expect("an entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    names.sort();
    names
}

#[test]
fn abandoning_a_write_removes_its_temporary_at_once() {
    let scratch = tempfile::tempdir().expect("a scratch folder");
    let dir = scratch.path();
    let out = dir.join("out.bin");
    let result = write_atomically(&out, "writing", |w| {
        w.write_all(&[1u8; 1 << 20])
            .map_err(|e| write_error(&out, "writing", e))?;
        w.flush().map_err(|e| write_error(&out, "writing", e))?;
        let during = entries(dir);
        assert!(
            during.len() == 1 && during[0].starts_with(".out.bin.tmp-"),
            "the temporary: {during:?}"
        );
        // What the program would see just before it exits.
        let left = abandon_writes(|| entries(dir));
        assert!(left.is_empty(), "abandon_writes left {left:?}");
        w.write_all(&[2u8; 1 << 20])
            .map_err(|e| write_error(&out, "writing", e))
    });
    assert!(matches!(result, Err(Error::Cancelled { .. })), "{result:?}");
    assert!(writes_cancelled());
    assert!(entries(dir).is_empty(), "left {:?}", entries(dir));
}
