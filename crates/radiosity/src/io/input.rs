//! Reading input files whole: only regular files, and only what memory can hold.
//!
//! `std::fs::read` reads whatever a path names. A scene, mesh include, `mtllib`, glTF buffer
//! or texture that names `/dev/zero` or `/dev/urandom` then fills memory until the process is
//! killed, and a FIFO (or `/dev/stdin` on a terminal) blocks forever. So every input is
//! looked at first (`metadata` follows symlinks but opens nothing, so a FIFO cannot block
//! it): anything but a regular file is refused, and so is a file larger than half of the
//! memory available, before a byte is read. The errors are `std::io::Error`s, so each
//! reader keeps its own messages that name the file; [`fix_for`] gives the fix for these
//! kinds.

use std::io::{Error, ErrorKind, Read};
use std::path::Path;

/// The bytes of the regular file at `path`.
///
/// # Errors
/// The file's own I/O errors; [`ErrorKind::InvalidInput`] for a path that is not a regular
/// file (a directory, FIFO, device or socket); [`ErrorKind::OutOfMemory`] for a file larger
/// than half of the available memory.
pub fn read_regular_file(path: &Path) -> std::io::Result<Vec<u8>> {
    let metadata = std::fs::metadata(path)?;
    let kind = metadata.file_type();
    if !kind.is_file() {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            format!("it is {}, not a regular file", describe(&kind)),
        ));
    }
    let size = metadata.len();
    check_fits(size, "the file")?;
    let mut bytes = Vec::new();
    // A file that grows while it is read (a log, a device behind a symlink swap) stops at
    // the size that was checked, plus one byte to notice.
    std::fs::File::open(path)?
        .take(size.saturating_add(1))
        .read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// Reads all of `reader` (a decompressor), refusing to hold more than half of the available
/// memory: a small `.gz` can expand to anything.
pub fn read_to_end_within_memory(mut reader: impl Read) -> std::io::Result<Vec<u8>> {
    let limit = crate::memory::available_bytes().map_or(u64::MAX, |a| a / 2);
    let mut bytes = Vec::new();
    (&mut reader)
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)?;
    check_fits(bytes.len() as u64, "the decompressed data")?;
    Ok(bytes)
}

/// The fix for the errors this module makes (and for a missing file), or `None`.
pub fn fix_for(error: &Error) -> Option<&'static str> {
    match error.kind() {
        ErrorKind::InvalidInput => Some(
            "give the path of a regular file (a directory, FIFO, device or socket cannot be \
             read as an input; save standard input or a pipe to a file first)",
        ),
        ErrorKind::OutOfMemory => {
            Some("free memory, or reduce the file (fewer or smaller meshes, smaller textures)")
        }
        ErrorKind::NotFound => Some("check the path: no file exists there"),
        _ => None,
    }
}

/// Refuses a decoded texture of `width` × `height` pixels whose linear RGB copies (the
/// decoder's float image and the texture's own pixels, 12 bytes a pixel each) would take more
/// than half of the available memory: a small PNG can claim 12 000 × 12 000 pixels, which
/// the `image` crate's 512 MiB decode limit lets through but costs 3.5 GB as linear RGB.
pub fn check_texture_fits(width: u64, height: u64) -> std::result::Result<(), String> {
    let bytes = width.saturating_mul(height).saturating_mul(24);
    check_fits(
        bytes,
        &format!("the texture of {width}x{height} pixels as linear RGB"),
    )
    .map_err(|e| format!("cannot be held in memory: {e}; use a smaller texture"))
}

/// Refuses `size` bytes beyond half of the available memory.
fn check_fits(size: u64, what: &str) -> std::io::Result<()> {
    match crate::memory::available_bytes() {
        Some(available) if size > available / 2 => Err(Error::new(
            ErrorKind::OutOfMemory,
            format!(
                "{what} is {size} bytes, more than half of the {available} bytes of memory \
                 available"
            ),
        )),
        _ => Ok(()),
    }
}

/// "a directory", "a FIFO (named pipe)", ... for a file type that is not a regular file.
fn describe(kind: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if kind.is_dir() {
        "a directory"
    } else if kind.is_fifo() {
        "a FIFO (named pipe)"
    } else if kind.is_char_device() {
        "a character device"
    } else if kind.is_block_device() {
        "a block device"
    } else if kind.is_socket() {
        "a socket"
    } else {
        "not a file"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_and_fifos_are_refused_before_reading() {
        // /dev/zero would fill memory; a FIFO with no writer would block forever.
        let zero = read_regular_file(Path::new("/dev/zero")).unwrap_err();
        assert_eq!(zero.kind(), ErrorKind::InvalidInput);
        assert_eq!(
            zero.to_string(),
            "it is a character device, not a regular file"
        );
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe");
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .expect("mkfifo runs");
        assert!(made.success());
        let error = read_regular_file(&fifo).unwrap_err();
        assert_eq!(
            error.to_string(),
            "it is a FIFO (named pipe), not a regular file"
        );
        let error = read_regular_file(dir.path()).unwrap_err();
        assert_eq!(error.to_string(), "it is a directory, not a regular file");
        assert!(fix_for(&error).unwrap().contains("regular file"));
    }

    #[test]
    fn regular_files_and_symlinks_to_them_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a.txt");
        std::fs::write(&file, b"hello").unwrap();
        let link = dir.path().join("link.txt");
        std::os::unix::fs::symlink(&file, &link).unwrap();
        assert_eq!(read_regular_file(&file).unwrap(), b"hello");
        assert_eq!(read_regular_file(&link).unwrap(), b"hello");
        let missing = read_regular_file(&dir.path().join("none")).unwrap_err();
        assert_eq!(missing.kind(), ErrorKind::NotFound);
    }

    #[test]
    fn a_stream_is_read_whole_when_it_fits() {
        let bytes = read_to_end_within_memory(&b"0123456789"[..]).unwrap();
        assert_eq!(bytes, b"0123456789");
    }
}
