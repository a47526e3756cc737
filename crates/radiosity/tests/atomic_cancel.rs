//! `cancel_writes` (the first SIGINT, SIGTERM or SIGHUP of the command-line program) while an
//! output is written: the write is not persisted, and neither the output nor its temporary is
//! left. The cancellation is process-wide and cannot be undone, so this test has its binary to
//! itself (the second signal's case is in atomic_abandon.rs).

use radiosity::Error;
use radiosity::io::atomic::{
    cancel_writes, write_atomically, write_bytes_atomically, write_error, writes_cancelled,
};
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
fn a_cancel_during_a_write_leaves_no_output_and_no_temporary() {
    let scratch = tempfile::tempdir().expect("a scratch folder");
    let dir = scratch.path();
    let kept = dir.join("kept.txt");
    write_bytes_atomically(&kept, "writing", b"before").expect("an ordinary write");
    assert!(!writes_cancelled());

    let out = dir.join("out.bin");
    let result = write_atomically(&out, "writing the test output", |w| {
        w.write_all(&[1u8; 1 << 20])
            .map_err(|e| write_error(&out, "writing", e))?;
        cancel_writes();
        // The writer does not look: the rest is written, then not persisted.
        w.write_all(&[2u8; 1 << 20])
            .map_err(|e| write_error(&out, "writing", e))
    });
    match result {
        Err(Error::Cancelled { stage }) => assert_eq!(stage, "writing the test output"),
        other => panic!("expected Cancelled, got {other:?}"),
    }
    assert_eq!(entries(dir), ["kept.txt"]);

    // Once cancelled, a write neither starts nor replaces what is there.
    let result = write_bytes_atomically(&kept, "writing", b"after");
    assert!(matches!(result, Err(Error::Cancelled { .. })), "{result:?}");
    assert_eq!(fs::read(&kept).expect("read back"), b"before");
    assert_eq!(entries(dir), ["kept.txt"]);
}
