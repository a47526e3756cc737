//! Writing output files all at once or not at all.
//!
//! A render can fail (or be cancelled, or the disk can fill up) half-way through writing an image
//! or a report. If we wrote straight to the destination, the user would be left with a truncated
//! file that looks like a result. Instead every output is written to a temporary file in the same
//! directory (made by the `tempfile` crate), flushed and synced to disk, and only then renamed
//! over the destination (`tempfile`'s `persist`). A rename within one directory is atomic on the
//! file systems we care about, so the destination holds either the previous content (or nothing)
//! or the complete new content, never a mixture.

use std::fs::File;
use std::io::{self, BufWriter, ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, MutexGuard};

use crate::error::{Error, Result};

/// Longest part of the destination's file name kept in the temporary name, so that the temporary
/// name stays under the usual 255-byte file-name limit even for long destination names.
const MAX_NAME_IN_TEMP: usize = 200;

/// Set by [`cancel_writes`]: no atomic write starts or finishes any more.
static CANCELLED: AtomicBool = AtomicBool::new(false);

/// The temporary files being written now, so that [`abandon_writes`] can remove them. Its lock
/// is also held while a write is persisted (renamed over its destination), so that a write
/// either finishes before an abandon or never.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn pending() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic while the lock was held leaves the list as valid as before it.
    PENDING
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Stops all atomic writes of this process, for a program that was asked to stop (SIGINT,
/// SIGTERM): a write that has not started is refused and one in progress is not persisted;
/// both return [`Error::Cancelled`] and leave neither the destination changed nor a
/// temporary behind. Cannot be undone; safe to call from any thread, at any time.
pub fn cancel_writes() {
    CANCELLED.store(true, Ordering::SeqCst);
}

/// True once [`cancel_writes`] (or [`abandon_writes`]) was called.
pub fn writes_cancelled() -> bool {
    CANCELLED.load(Ordering::SeqCst)
}

/// For a program about to exit at once (a second signal): cancels all writes as
/// [`cancel_writes`], removes the temporary files of the writes in progress, then runs `then`
/// (which usually exits the process) while no write can persist or start. No temporary is left
/// behind, and no destination changes after this call; a write that was persisted before it
/// stays complete.
pub fn abandon_writes<R>(then: impl FnOnce() -> R) -> R {
    cancel_writes();
    let mut pending = pending();
    for temporary in pending.drain(..) {
        let _ = std::fs::remove_file(&temporary);
    }
    then()
}

/// Builds an [`Error::Io`] for a failed write to `path`, with a fix that fits the cause.
///
/// Public so that writers in other modules report I/O failures inside their `write` closure the
/// same way.
pub fn write_error(path: &Path, action: &'static str, source: io::Error) -> Error {
    let fix = match source.kind() {
        ErrorKind::NotFound => "check that the directory exists and is writable",
        ErrorKind::PermissionDenied | ErrorKind::ReadOnlyFilesystem => {
            "check that the directory is writable (permissions, read-only file system)"
        }
        ErrorKind::StorageFull | ErrorKind::QuotaExceeded => {
            "free some disk space or write to another directory"
        }
        ErrorKind::IsADirectory => "give a file name, not a directory",
        _ => "check that the directory exists and is writable",
    };
    Error::Io {
        path: path.to_path_buf(),
        action,
        fix,
        source,
    }
}

/// The directory the temporary file goes in: the destination's own, so that the final rename
/// does not cross file systems (which would not be atomic, and fails outright on most systems).
fn temp_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    }
}

/// The start of the temporary file's name, `.{filename}.tmp-` (`tempfile` appends random
/// characters): hidden (leading dot), so a directory listing during a long write does not show
/// it as a result, and recognisable, should a crash ever leave one behind.
fn temp_prefix(file_name: &std::ffi::OsStr) -> String {
    let name = file_name.to_string_lossy();
    let mut end = name.len().min(MAX_NAME_IN_TEMP);
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    format!(".{}.tmp-", &name[..end])
}

/// Writes a file atomically: `write` fills a buffered temporary file next to `path`, which is then
/// flushed, synced and renamed over `path`.
///
/// `action` says what is being written ("writing the image") and appears in error messages.
/// On any error (from `write`, from flushing, syncing or renaming) the temporary file is removed
/// and `path` is left untouched: a previous file there stays as it was, and a missing one stays
/// missing. The temporary file is also removed when `write` panics. Errors from `write` are
/// returned as they are; the closure should report its own I/O failures with [`write_error`]
/// naming `path`. Errors of the machinery itself are [`Error::Io`] naming `path` (the destination
/// the user asked for, not the temporary name).
///
/// The new file gets the permissions a plain `File::create` would give it (0o666 less the
/// umask on Unix), not the owner-only ones `tempfile` uses by default.
///
/// If `path` is a symbolic link, the file it points to is written (in the target's own
/// folder, so the rename stays atomic) and the link stays a link. A character device or a FIFO
/// (`-o /dev/null`, a pipe) is written directly, as a stream cannot be replaced by a rename
/// (which would turn the node into a plain file); a block device, a socket or a folder is
/// refused.
///
/// After [`cancel_writes`] the write is refused, or not persisted if it is in progress, with
/// [`Error::Cancelled`] (its stage is `action`).
pub fn write_atomically(
    path: &Path,
    action: &'static str,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<()>,
) -> Result<()> {
    let Some(file_name) = path.file_name() else {
        return Err(Error::Io {
            path: path.to_path_buf(),
            action,
            fix: "give a path that ends in a file name",
            source: io::Error::new(ErrorKind::InvalidInput, "the path has no file name"),
        });
    };
    let target = match output_target(path, action)? {
        Target::File(target) => target,
        Target::Stream(stream) => {
            if writes_cancelled() {
                return Err(Error::Cancelled { stage: action });
            }
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(&stream)
                .map_err(|e| write_error(path, action, e))?;
            let mut writer = BufWriter::new(file);
            write(&mut writer)?;
            return writer.flush().map_err(|e| write_error(path, action, e));
        }
    };
    let dir = temp_dir(&target);

    let prefix = temp_prefix(file_name);
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).rand_bytes(8);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    // `tempfile` creates the file with `create_new` (so it never truncates someone else's file)
    // and removes it when the `TempPath` is dropped: on every early return below, and on a
    // panic in `write`.
    // Created and listed under the lock, so that `abandon_writes` finds every temporary.
    let (file, mut listed) = {
        let mut pending = pending();
        if writes_cancelled() {
            return Err(Error::Cancelled { stage: action });
        }
        let (file, temp_path) = builder
            .tempfile_in(dir)
            .map_err(|e| write_error(path, action, e))?
            .into_parts();
        pending.push(temp_path.to_path_buf());
        (file, Listed(Some(temp_path)))
    };

    let mut writer = BufWriter::new(file);
    write(&mut writer)?;
    writer.flush().map_err(|e| write_error(path, action, e))?;
    let file = writer
        .into_inner()
        .map_err(|e| write_error(path, action, e.into_error()))?;
    // Sync before the rename: otherwise a crash soon after could leave the new name pointing at
    // a file whose data never reached the disk.
    file.sync_all().map_err(|e| write_error(path, action, e))?;
    drop(file);

    // Persisted under the lock: a cancel before it keeps the destination as it was (dropping
    // the `TempPath` removes the temporary); an abandon waits until the rename is done. On
    // failure `persist` hands the `TempPath` back inside the error, which removes it too.
    {
        let mut pending = pending();
        let Some(temp_path) = listed.0.take() else {
            return Err(Error::Cancelled { stage: action });
        };
        pending.retain(|p| p.as_path() != &*temp_path);
        if writes_cancelled() {
            drop(temp_path);
            return Err(Error::Cancelled { stage: action });
        }
        temp_path
            .persist(&target)
            .map_err(|e| write_error(path, action, e.error))?;
    }

    // Make the rename itself durable. Not possible everywhere (directories cannot be opened as
    // files on Windows), and the data is complete either way, so failures are ignored.
    #[cfg(unix)]
    if let Ok(dir) = File::open(dir) {
        let _ = dir.sync_all();
    }
    Ok(())
}

/// A temporary file listed in [`PENDING`]: on an early return (or a panic) it is removed and
/// unlisted under the lock, so that no abandon can miss it in between.
struct Listed(Option<tempfile::TempPath>);

impl Drop for Listed {
    fn drop(&mut self) {
        if let Some(temp_path) = self.0.take() {
            let mut pending = pending();
            pending.retain(|p| p.as_path() != &*temp_path);
            drop(temp_path);
        }
    }
}

/// Where an output goes.
enum Target {
    /// A regular file (or one to create), replaced atomically.
    File(std::path::PathBuf),
    /// A character device or FIFO, written to as it is.
    Stream(std::path::PathBuf),
}

/// Where an output to `path` goes: `path` itself, or for a symbolic link (followed through any
/// chain) what it points to, which may not exist yet. Refused: a folder, a block device and a
/// socket.
fn output_target(path: &Path, action: &'static str) -> Result<Target> {
    let mut target = path.to_path_buf();
    // A chain of links ends within a few steps; a loop does not, and is refused like the
    // system refuses one (ELOOP after 40).
    for _ in 0..40 {
        let metadata = match std::fs::symlink_metadata(&target) {
            Ok(metadata) => metadata,
            Err(e) if e.kind() == ErrorKind::NotFound => return Ok(Target::File(target)),
            Err(e) => return Err(write_error(path, action, e)),
        };
        let kind = metadata.file_type();
        if kind.is_symlink() {
            let link = std::fs::read_link(&target).map_err(|e| write_error(path, action, e))?;
            target = if link.is_absolute() {
                link
            } else {
                temp_dir(&target).join(link)
            };
            continue;
        }
        if kind.is_dir() {
            return Err(write_error(
                path,
                action,
                io::Error::new(ErrorKind::IsADirectory, "the path is a directory"),
            ));
        }
        if kind.is_file() {
            return Ok(Target::File(target));
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt as _;
            if kind.is_char_device() || kind.is_fifo() {
                return Ok(Target::Stream(target));
            }
        }
        return Err(Error::Io {
            path: path.to_path_buf(),
            action,
            fix: "give the path of a regular file, or of one that does not exist yet",
            source: io::Error::new(
                ErrorKind::InvalidInput,
                "it is neither a regular file nor a stream (a block device or a socket?)",
            ),
        });
    }
    Err(write_error(
        path,
        action,
        io::Error::new(ErrorKind::InvalidInput, "too many levels of symbolic links"),
    ))
}

/// Refuses to write `output` when it is the same file as `input` (through any spelling or
/// link): the output would replace what it was made from. Either may be missing (then they
/// differ).
pub fn refuse_overwriting_input(output: &Path, input: &Path, what: &str) -> Result<()> {
    let (Ok(out), Ok(inp)) = (std::fs::canonicalize(output), std::fs::canonicalize(input)) else {
        return Ok(());
    };
    if out == inp {
        return Err(Error::InvalidOption {
            problem: format!(
                "the output {} is the {what} {} itself, which it would overwrite",
                output.display(),
                input.display()
            ),
            fix: "give the output another name".into(),
        });
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically; see [`write_atomically`].
pub fn write_bytes_atomically(path: &Path, action: &'static str, bytes: &[u8]) -> Result<()> {
    write_atomically(path, action, |writer| {
        writer
            .write_all(bytes)
            .map_err(|e| write_error(path, action, e))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;
    use std::path::PathBuf;

    /// A fresh, empty directory for one test (tests run in parallel).
    fn scratch_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "radiosity-atomic-test-{}-{}",
            name,
            std::process::id()
        ));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("create the test directory");
        dir
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .expect("list the test directory")
            .map(|e| {
                e.expect("read a directory entry")
                    .file_name()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        names.sort();
        names
    }

    #[test]
    fn success_writes_the_file_and_leaves_no_temporary() {
        let dir = scratch_dir("success");
        let path = dir.join("out.txt");
        write_bytes_atomically(&path, "writing the test file", b"hello").expect("write");
        assert_eq!(fs::read(&path).expect("read back"), b"hello");
        assert_eq!(entries(&dir), vec!["out.txt".to_string()]);

        // Replacing an existing file.
        write_atomically(&path, "writing the test file", |w| {
            w.write_all(b"second")
                .map_err(|e| write_error(&path, "writing the test file", e))
        })
        .expect("overwrite");
        assert_eq!(fs::read(&path).expect("read back"), b"second");
        assert_eq!(entries(&dir), vec!["out.txt".to_string()]);
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn failing_closure_leaves_nothing() {
        let dir = scratch_dir("failing");
        let path = dir.join("out.png");
        let result = write_atomically(&path, "writing the image", |w| {
            w.write_all(&[7u8; 100_000])
                .map_err(|e| write_error(&path, "writing the image", e))?;
            Err(Error::Image {
                path: path.clone(),
                message: "encoder failed half-way".into(),
            })
        });
        assert!(matches!(result, Err(Error::Image { .. })), "{result:?}");
        assert!(!path.exists());
        assert!(entries(&dir).is_empty(), "left behind: {:?}", entries(&dir));
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn failing_closure_keeps_the_previous_file() {
        let dir = scratch_dir("keeps");
        let path = dir.join("out.txt");
        write_bytes_atomically(&path, "writing the test file", b"old").expect("write");
        let result = write_atomically(&path, "writing the test file", |w| {
            w.write_all(b"new, half")
                .map_err(|e| write_error(&path, "writing the test file", e))?;
            Err(Error::Cancelled { stage: "test" })
        });
        assert!(matches!(result, Err(Error::Cancelled { .. })));
        assert_eq!(fs::read(&path).expect("read back"), b"old");
        assert_eq!(entries(&dir), vec!["out.txt".to_string()]);
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn panicking_closure_leaves_no_temporary() {
        let dir = scratch_dir("panic");
        let path = dir.join("out.txt");
        let outcome = std::panic::catch_unwind(|| {
            let _ = write_atomically(&path, "writing the test file", |w| {
                let _ = w.write_all(b"partial");
                panic!("writer bug");
            });
        });
        assert!(outcome.is_err());
        assert!(entries(&dir).is_empty(), "left behind: {:?}", entries(&dir));
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn missing_directory_gives_io_error_naming_the_path() {
        let dir = scratch_dir("missing");
        let path = dir.join("no/such/dir/out.exr");
        let err = write_bytes_atomically(&path, "writing the image", b"x").expect_err("must fail");
        match &err {
            Error::Io {
                path: p,
                action,
                fix,
                ..
            } => {
                assert_eq!(p, &path);
                assert_eq!(*action, "writing the image");
                assert!(fix.contains("directory exists"), "{fix}");
            }
            other => panic!("expected Error::Io, got {other:?}"),
        }
        let message = err.to_string();
        assert!(message.contains("out.exr"), "{message}");
        assert!(message.contains("writing the image failed"), "{message}");
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn directory_as_destination_is_an_error() {
        let dir = scratch_dir("isdir");
        let err = write_bytes_atomically(&dir, "writing the image", b"x").expect_err("must fail");
        assert!(matches!(err, Error::Io { .. }), "{err:?}");
        assert!(entries(&dir).is_empty());
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn relative_path_in_current_directory() {
        // Only checks the temporary name: a bare file name has an empty parent.
        assert_eq!(temp_dir(Path::new("out.png")), Path::new("."));
        let name = temp_prefix(std::ffi::OsStr::new("out.png"));
        assert!(name.starts_with(".out.png.tmp-"), "{name}");
    }

    #[test]
    fn long_names_are_shortened_in_the_temporary() {
        let long = "é".repeat(120) + ".png";
        let prefix = temp_prefix(std::ffi::OsStr::new(&long));
        // `tempfile` adds 8 random characters.
        assert!(prefix.len() + 8 < 255);
    }

    #[test]
    fn the_temporary_is_hidden_next_to_the_destination() {
        let dir = scratch_dir("hidden");
        let path = dir.join("out.txt");
        write_atomically(&path, "writing the test file", |w| {
            let names = entries(&dir);
            assert_eq!(names.len(), 1, "{names:?}");
            assert!(names[0].starts_with(".out.txt.tmp-"), "{names:?}");
            w.write_all(b"x")
                .map_err(|e| write_error(&path, "writing the test file", e))
        })
        .expect("write");
        assert_eq!(entries(&dir), vec!["out.txt".to_string()]);
        let _ = fs::remove_dir_all(&dir);
    }

    #[cfg(unix)]
    #[test]
    fn permissions_are_those_of_a_plain_create() {
        use std::os::unix::fs::PermissionsExt as _;
        let dir = scratch_dir("mode");
        let plain = dir.join("plain.txt");
        fs::write(&plain, b"x").expect("write plainly");
        let path = dir.join("out.txt");
        write_bytes_atomically(&path, "writing the test file", b"x").expect("write");
        let mode = |p: &Path| fs::metadata(p).expect("metadata").permissions().mode() & 0o777;
        assert_eq!(mode(&path), mode(&plain));
        let _ = fs::remove_dir_all(&dir);
    }

    /// A dangling link is followed to the file it names, which is created; a loop of links
    /// is refused, with nothing written.
    #[cfg(unix)]
    #[test]
    fn links_are_followed_and_loops_refused() {
        let dir = scratch_dir("links");
        std::os::unix::fs::symlink("made.txt", dir.join("link.txt")).expect("symlink");
        write_bytes_atomically(&dir.join("link.txt"), "writing", b"hello").expect("write");
        assert_eq!(
            fs::read(dir.join("made.txt")).expect("the target"),
            b"hello"
        );
        assert!(
            fs::symlink_metadata(dir.join("link.txt"))
                .expect("link")
                .is_symlink()
        );
        std::os::unix::fs::symlink("b", dir.join("a")).expect("symlink");
        std::os::unix::fs::symlink("a", dir.join("b")).expect("symlink");
        let error = write_bytes_atomically(&dir.join("a"), "writing", b"x").expect_err("a loop");
        assert!(error.to_string().contains("symbolic links"), "{error}");
        assert_eq!(entries(&dir), ["a", "b", "link.txt", "made.txt"]);
        fs::remove_dir_all(&dir).ok();
    }
}
