//! Writing outputs: one file atomically ([`ftnav_sim::files::write_atomic`], the
//! workspace's one atomic write), or a set of files all or nothing.

use crate::error::{input, CliError, CliResult};
use anyhow::Context;
use std::path::Path;

/// Writes `bytes` to `path` atomically (temp file in the same folder + fsync + rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    ftnav_sim::files::write_atomic(path, bytes)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Writes a value as pretty JSON, atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> anyhow::Result<()> {
    write_atomic(path, &json_bytes(value)?)
}

/// A value as pretty JSON with a final newline.
pub fn json_bytes<T: serde::Serialize>(value: &T) -> anyhow::Result<Vec<u8>> {
    let mut text = serde_json::to_vec_pretty(value)?;
    text.push(b'\n');
    Ok(text)
}

/// Checks, before a command does its work, that each of `names` in `dir` is absent or a
/// regular file, so that writing it at the end cannot fail on a folder (or a FIFO) in the
/// way. Bad input (exit 2), naming the path.
pub fn check_output_names(dir: &Path, names: &[&str]) -> CliResult {
    for name in names {
        let path = dir.join(name);
        match std::fs::symlink_metadata(&path) {
            Err(_) => {}
            Ok(m) if m.is_file() => {}
            Ok(m) => {
                let what = if m.is_dir() {
                    "a folder"
                } else {
                    "not a regular file"
                };
                return Err(input(format!(
                    "--out: cannot write {}: it is {what}; move it away or choose another folder",
                    path.display()
                )));
            }
        }
    }
    Ok(())
}

/// Writes a set of files into `dir` all or nothing
/// ([`ftnav_sim::files::write_files_atomic`]), after [`check_output_names`] (so a folder in
/// the way is bad input, exit 2).
pub fn write_files_atomic(dir: &Path, files: &[(&str, &[u8])]) -> CliResult {
    let names: Vec<&str> = files.iter().map(|(n, _)| *n).collect();
    check_output_names(dir, &names)?;
    ftnav_sim::files::write_files_atomic(dir, files)
        .map_err(|e| CliError::Failure(anyhow::Error::new(e)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_is_written_whole_or_not_at_all() {
        let d = tempfile::tempdir().unwrap();
        write_files_atomic(d.path(), &[("a", b"1"), ("b", b"2")]).unwrap();
        write_files_atomic(d.path(), &[("a", b"3"), ("b", b"4")]).unwrap();
        assert_eq!(std::fs::read(d.path().join("a")).unwrap(), b"3");
        // A folder in the way of the second file: nothing changes, nothing is left over.
        std::fs::create_dir(d.path().join("c")).unwrap();
        let e = write_files_atomic(d.path(), &[("a", b"5"), ("c", b"6")]).unwrap_err();
        assert_eq!(e.exit_code(), 2, "{e}");
        assert!(e.to_string().contains("it is a folder"), "{e}");
        assert_eq!(std::fs::read(d.path().join("a")).unwrap(), b"3");
        let mut names: Vec<String> = std::fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, ["a", "b", "c"]);
    }
}
