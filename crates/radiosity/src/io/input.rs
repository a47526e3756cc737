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

use std::cell::RefCell;
use std::io::{Error, ErrorKind, Read};
use std::path::{Path, PathBuf};

/// The folder that the files a scene names must lie in (issue 16: a scene could make the
/// program read any file the user can read, `/etc/passwd` as an `mtllib`, `../../` mesh
/// includes, a glTF buffer `file:///etc/hostname`, a symlink to `/proc/self/environ`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Confinement {
    /// The scene file's folder, canonical (symlinks resolved).
    pub root: PathBuf,
    /// The scene file, as the user named it, for messages.
    pub scene: String,
}

impl Confinement {
    /// The folder of `scene` (a file's path), canonical.
    ///
    /// # Errors
    /// The folder's own I/O error (it does not exist, or cannot be searched).
    pub fn of_scene(scene: &Path) -> std::io::Result<Confinement> {
        let folder = match scene.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        Confinement::of_folder(folder, &scene.display().to_string())
    }

    /// `folder`, canonical, for the scene that `scene` names in messages.
    ///
    /// # Errors
    /// The folder's own I/O error (it does not exist, or cannot be searched).
    pub fn of_folder(folder: &Path, scene: &str) -> std::io::Result<Confinement> {
        Ok(Confinement {
            root: std::fs::canonicalize(folder)?,
            scene: scene.to_owned(),
        })
    }

    /// Refuses `path` unless its canonical form (every symlink followed) lies in the root.
    /// A path that does not exist is let through: reading it gives its own error.
    fn check(&self, path: &Path) -> std::io::Result<()> {
        let Ok(real) = std::fs::canonicalize(path) else {
            return Ok(());
        };
        if real.starts_with(&self.root) {
            return Ok(());
        }
        Err(Error::new(
            ErrorKind::PermissionDenied,
            OutsideScene {
                real,
                confinement: self.clone(),
            },
        ))
    }
}

/// A file that a scene names outside its folder (the error behind the [`std::io::Error`]).
#[derive(Debug)]
pub struct OutsideScene {
    /// The file it names, canonical.
    pub real: PathBuf,
    /// The folder it had to lie in.
    pub confinement: Confinement,
}

impl std::fmt::Display for OutsideScene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "it is {}, outside the folder of the scene {} ({}); a scene may name only files \
             in its own folder and its subfolders unless --allow-outside-paths \
             (Python: allow_outside_paths=True) is given",
            self.real.display(),
            self.confinement.scene,
            self.confinement.root.display()
        )
    }
}

impl std::error::Error for OutsideScene {}

/// True for the error [`read_regular_file`] gives for a file outside the scene's folder.
pub fn is_outside_scene(error: &Error) -> bool {
    error
        .get_ref()
        .is_some_and(|inner| inner.downcast_ref::<OutsideScene>().is_some())
}

thread_local! {
    /// The confinement of the scene being read on this thread (scenes are read on the
    /// calling thread; `None`: no scene, or outside paths allowed).
    static CONFINEMENT: RefCell<Option<Confinement>> = const { RefCell::new(None) };
}

/// Runs `read` with every file that [`read_regular_file`] reads on this thread confined to
/// `confinement` (`None`: not confined), restoring the previous confinement afterwards.
pub fn with_confinement<T>(confinement: Option<Confinement>, read: impl FnOnce() -> T) -> T {
    struct Restore(Option<Confinement>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let previous = self.0.take();
            CONFINEMENT.with(|c| *c.borrow_mut() = previous);
        }
    }
    let previous = CONFINEMENT.with(|c| c.replace(confinement));
    let _restore = Restore(previous);
    read()
}

/// The bytes of the regular file at `path`.
///
/// # Errors
/// The file's own I/O errors; [`ErrorKind::InvalidInput`] for a path that is not a regular
/// file (a directory, FIFO, device or socket); [`ErrorKind::OutOfMemory`] for a file larger
/// than half of the available memory.
pub fn read_regular_file(path: &Path) -> std::io::Result<Vec<u8>> {
    read_regular_file_at_most(path, u64::MAX)
}

/// The first `limit` bytes of the regular file at `path` (all of it when it is shorter): a
/// glTF buffer file needs only its declared `byteLength`, whatever else the file holds.
///
/// # Errors
/// As [`read_regular_file`], the memory check applying to the bytes that are read.
pub fn read_regular_file_at_most(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    CONFINEMENT.with(|c| c.borrow().as_ref().map_or(Ok(()), |c| c.check(path)))?;
    let metadata = std::fs::metadata(path)?;
    let kind = metadata.file_type();
    if !kind.is_file() {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            format!("it is {}, not a regular file", describe(&kind)),
        ));
    }
    let size = metadata.len().min(limit);
    check_fits(size, "the file")?;
    let mut bytes = Vec::new();
    // A file that grows while it is read (a log, a device behind a symlink swap) stops at
    // the size that was checked, plus one byte to notice.
    std::fs::File::open(path)?
        .take(if size == limit {
            limit
        } else {
            size.saturating_add(1)
        })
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
    if is_outside_scene(error) {
        return Some(
            "move the file into the scene's folder (or a subfolder of it) and name it \
             relative to the scene, or, for a scene you trust, allow files elsewhere with \
             --allow-outside-paths (Python: allow_outside_paths=True)",
        );
    }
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

/// Refuses a decoded texture of `width` × `height` pixels whose copies (the decoder's own
/// image, up to 4 bytes a pixel, then the float image and the texture's own pixels, 12 bytes
/// a pixel each) would take more than half of the available memory: a small PNG can claim
/// 12 000 × 12 000 pixels, which the `image` crate's 512 MiB decode limit lets through but
/// costs 3.5 GB as linear RGB. Called with the header's size, before decoding.
pub fn check_texture_fits(width: u64, height: u64) -> std::result::Result<(), String> {
    let bytes = width.saturating_mul(height).saturating_mul(28);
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
    fn a_confined_read_refuses_files_outside_the_folder() {
        let dir = tempfile::tempdir().unwrap();
        let inside = dir.path().join("scene");
        std::fs::create_dir_all(inside.join("sub")).unwrap();
        std::fs::write(inside.join("sub/a.txt"), b"in").unwrap();
        std::fs::write(dir.path().join("out.txt"), b"out").unwrap();
        std::os::unix::fs::symlink(dir.path().join("out.txt"), inside.join("link.txt")).unwrap();
        let confinement = Confinement::of_scene(&inside.join("s.json")).unwrap();
        with_confinement(Some(confinement), || {
            assert_eq!(read_regular_file(&inside.join("sub/a.txt")).unwrap(), b"in");
            assert_eq!(
                read_regular_file(&inside.join("sub/../sub/a.txt")).unwrap(),
                b"in"
            );
            for outside in [
                inside.join("../out.txt"),
                dir.path().join("out.txt"),
                inside.join("link.txt"),
                PathBuf::from("/etc/hostname"),
            ] {
                let error = read_regular_file(&outside).unwrap_err();
                assert!(is_outside_scene(&error), "{}: {error}", outside.display());
                assert!(error.to_string().contains("--allow-outside-paths"));
                assert!(fix_for(&error).unwrap().contains("--allow-outside-paths"));
            }
        });
        // Outside the closure nothing is confined.
        assert_eq!(read_regular_file(&inside.join("link.txt")).unwrap(), b"out");
    }

    #[test]
    fn at_most_the_limit_is_read() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a.bin");
        std::fs::write(&file, b"0123456789").unwrap();
        assert_eq!(read_regular_file_at_most(&file, 4).unwrap(), b"0123");
        assert_eq!(
            read_regular_file_at_most(&file, 100).unwrap(),
            b"0123456789"
        );
        assert_eq!(read_regular_file_at_most(&file, 0).unwrap(), b"");
    }

    #[test]
    fn a_stream_is_read_whole_when_it_fits() {
        let bytes = read_to_end_within_memory(&b"0123456789"[..]).unwrap();
        assert_eq!(bytes, b"0123456789");
    }
}
