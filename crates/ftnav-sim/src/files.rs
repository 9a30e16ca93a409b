//! Reading input files and writing output files, the same way everywhere in ftnav.
//!
//! - [`read_input`]: only a regular file is read (a FIFO, a folder or a device is refused
//!   before it is opened, so nothing blocks), and only up to a stated size.
//! - [`write_atomic`] / [`write_atomic_with`]: the workspace's one atomic write — a temporary
//!   file in the destination's folder, written, synced, then renamed over the destination;
//!   on any failure the temporary file is removed and the destination is left as it was.

use std::fs::File;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use thiserror::Error;

/// Largest configuration or map file read (bytes): 16 MiB.
pub const MAX_TEXT_INPUT_BYTES: u64 = 16 << 20;

/// Why an input file could not be read. The message names no file: callers put the path
/// (and the flag or field it came from) in front. The operating system's errors are kept
/// (shared, so that the error stays `Clone`); their text is the message.
#[derive(Debug, Clone, Error)]
pub enum InputError {
    /// The path does not exist or cannot be inspected.
    #[error(transparent)]
    Missing(Arc<io::Error>),
    /// The path is not a regular file.
    #[error("is {0}, not a regular file")]
    NotAFile(&'static str),
    /// The file is larger than the limit.
    #[error("is larger than the limit of {}", size_text(*.limit))]
    TooLarge {
        /// The limit, bytes.
        limit: u64,
    },
    /// Reading failed, or the contents are not UTF-8.
    #[error(transparent)]
    Read(Arc<io::Error>),
}

/// A size limit in words: whole MiB from 1 MiB on, else bytes.
fn size_text(limit: u64) -> String {
    if limit >= 1 << 20 {
        format!("{} MiB", limit >> 20)
    } else {
        format!("{limit} bytes")
    }
}

/// Equal when of the same kind with the same text (operating-system errors are compared by
/// their kind and message).
impl PartialEq for InputError {
    fn eq(&self, other: &Self) -> bool {
        let same_io =
            |a: &io::Error, b: &io::Error| a.kind() == b.kind() && a.to_string() == b.to_string();
        match (self, other) {
            (InputError::Missing(a), InputError::Missing(b))
            | (InputError::Read(a), InputError::Read(b)) => same_io(a, b),
            (InputError::NotAFile(a), InputError::NotAFile(b)) => a == b,
            (InputError::TooLarge { limit: a }, InputError::TooLarge { limit: b }) => a == b,
            _ => false,
        }
    }
}

impl Eq for InputError {}

/// What kind of file system object `meta` describes, in words.
fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
        if t.is_block_device() || t.is_char_device() {
            return "a device";
        }
    }
    if meta.is_dir() {
        "a folder"
    } else {
        "not a regular file"
    }
}

/// Checks that `path` is a regular file (following symbolic links) without opening it.
pub fn check_regular_file(path: &Path) -> Result<u64, InputError> {
    let meta = std::fs::metadata(path).map_err(|e| InputError::Missing(Arc::new(e)))?;
    if meta.is_file() {
        Ok(meta.len())
    } else {
        Err(InputError::NotAFile(kind_of(&meta)))
    }
}

/// Reads a regular file of at most `limit` bytes as UTF-8 text.
pub fn read_input(path: &Path, limit: u64) -> Result<String, InputError> {
    let len = check_regular_file(path)?;
    if len > limit {
        return Err(InputError::TooLarge { limit });
    }
    let file = File::open(path).map_err(|e| InputError::Read(Arc::new(e)))?;
    let mut text = String::new();
    // The file may grow between the check and the read: read one byte past the limit.
    file.take(limit + 1)
        .read_to_string(&mut text)
        .map_err(|e| InputError::Read(Arc::new(e)))?;
    if text.len() as u64 > limit {
        return Err(InputError::TooLarge { limit });
    }
    Ok(text)
}

/// A fresh temporary path beside `path` (distinct across threads and calls of this
/// process): `.NAME.PID-N.tmp`, plus `.EXT` when `path` has an extension (writers that pick
/// the format from the extension, like an image encoder, still see it).
fn temp_path_for(path: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    dir.join(format!(".{name}.{}-{n}.tmp{ext}", std::process::id()))
}

/// Writes `path` atomically: `write` fills a temporary file in the same folder (given its
/// path; it must create the file), which is then synced and renamed over `path`. On any
/// failure the temporary file is removed and `path` is untouched. A destination that is a
/// folder is refused before anything is written.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&Path) -> io::Result<()>,
) -> io::Result<()> {
    if path.is_dir() {
        return Err(io::Error::other("it is a folder"));
    }
    let tmp = temp_path_for(path);
    let result = write(&tmp)
        .and_then(|()| File::open(&tmp)?.sync_all())
        .and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes `bytes` to `path` atomically (see [`write_atomic_with`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(path, |tmp| {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })
}

/// Writes a set of files into `dir` all or nothing: every file is first written (and
/// synced) into a temporary folder inside `dir`; then each file already in `dir` is moved
/// aside into that folder and the new one moved in. If any step fails, the files moved
/// aside are put back, so `dir` holds either all the new files or all the old ones; the
/// temporary folder is removed in both cases. A name taken by anything but a regular file
/// (a folder, a FIFO) is refused before anything is written.
pub fn write_files_atomic(dir: &Path, files: &[(&str, &[u8])]) -> io::Result<()> {
    for (name, _) in files {
        let path = dir.join(name);
        if let Ok(m) = std::fs::symlink_metadata(&path) {
            if !m.is_file() {
                let what = if m.is_dir() {
                    "a folder"
                } else {
                    "not a regular file"
                };
                return Err(io::Error::other(format!(
                    "cannot write {}: it is {what}",
                    path.display()
                )));
            }
        }
    }
    let tmp = dir.join(format!(".ftnav-tmp.{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir(&tmp)
        .map_err(|e| io::Error::new(e.kind(), format!("cannot create {}: {e}", tmp.display())))?;
    let result = stage_and_swap(dir, &tmp, files);
    let _ = std::fs::remove_dir_all(&tmp);
    result
}

fn stage_and_swap(dir: &Path, tmp: &Path, files: &[(&str, &[u8])]) -> io::Result<()> {
    let with_path = |path: &Path, what: &str| {
        let shown = path.display().to_string();
        let what = what.to_string();
        move |e: io::Error| io::Error::new(e.kind(), format!("cannot {what} {shown}: {e}"))
    };
    let new = tmp.join("new");
    let old = tmp.join("old");
    std::fs::create_dir(&new)?;
    std::fs::create_dir(&old)?;
    for (name, bytes) in files {
        let path = new.join(name);
        write_atomic(&path, bytes).map_err(with_path(&path, "write"))?;
    }
    // (name, whether an old file was moved aside) of every name swapped so far.
    let mut done: Vec<(&str, bool)> = Vec::new();
    let swapped = files.iter().try_for_each(|(name, _)| {
        let target = dir.join(name);
        let had_old = target.exists();
        if had_old {
            std::fs::rename(&target, old.join(name)).map_err(with_path(&target, "replace"))?;
        }
        done.push((name, had_old));
        std::fs::rename(new.join(name), &target).map_err(with_path(&target, "write"))
    });
    if swapped.is_err() {
        for (name, had_old) in done.into_iter().rev() {
            let target = dir.join(name);
            if had_old {
                let _ = std::fs::rename(old.join(name), &target);
            } else {
                let _ = std::fs::remove_file(&target);
            }
        }
    }
    swapped
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_is_written_whole_or_not_at_all() {
        let d = scratch("set");
        write_files_atomic(&d, &[("a", b"1"), ("b", b"2")]).unwrap();
        write_files_atomic(&d, &[("a", b"3"), ("b", b"4")]).unwrap();
        assert_eq!(std::fs::read(d.join("a")).unwrap(), b"3");
        // A folder in the way of the second file: nothing changes, nothing is left over.
        std::fs::create_dir(d.join("c")).unwrap();
        let e = write_files_atomic(&d, &[("a", b"5"), ("c", b"6")]).unwrap_err();
        assert!(e.to_string().contains("it is a folder"), "{e}");
        assert_eq!(std::fs::read(d.join("a")).unwrap(), b"3");
        let mut names: Vec<String> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, ["a", "b", "c"]);
        let _ = std::fs::remove_dir_all(&d);
    }

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ftnav-files-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let d = scratch("replace");
        let p = d.join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_failing_write_leaves_the_destination_and_no_temporary() {
        let d = scratch("fail");
        let p = d.join("a.txt");
        write_atomic(&p, b"kept").unwrap();
        let e = write_atomic_with(&p, |tmp| {
            std::fs::write(tmp, b"half")?;
            Err(io::Error::other("disk full"))
        });
        assert!(e.is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"kept");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        // A folder in the way is refused, and nothing is left behind.
        let blocked = d.join("sub");
        std::fs::create_dir(&blocked).unwrap();
        assert!(write_atomic(&blocked, b"x").is_err());
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 2);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn only_regular_files_are_read() {
        let d = scratch("read");
        assert_eq!(read_input(&d, 10), Err(InputError::NotAFile("a folder")));
        let p = d.join("t");
        std::fs::write(&p, "hello").unwrap();
        assert_eq!(read_input(&p, 10).unwrap(), "hello");
        assert_eq!(read_input(&p, 4), Err(InputError::TooLarge { limit: 4 }));
        assert!(matches!(
            read_input(&d.join("missing"), 10),
            Err(InputError::Missing(_))
        ));
        #[cfg(unix)]
        assert_eq!(
            read_input(Path::new("/dev/null"), 10),
            Err(InputError::NotAFile("a device"))
        );
        std::fs::remove_dir_all(&d).unwrap();
    }
}
