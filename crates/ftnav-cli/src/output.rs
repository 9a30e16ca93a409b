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

/// Writes a set of files into `dir` all or nothing: every file is first written (and
/// synced) into a temporary folder inside `dir`; then each file already in `dir` is moved
/// aside into that folder and the new one moved in. If any step fails, the files moved
/// aside are put back, so `dir` holds either all the new files or all the old ones; the
/// temporary folder is removed in both cases.
pub fn write_files_atomic(dir: &Path, files: &[(&str, &[u8])]) -> CliResult {
    let names: Vec<&str> = files.iter().map(|(n, _)| *n).collect();
    check_output_names(dir, &names)?;
    let tmp = dir.join(format!(".ftnav-tmp.{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir(&tmp)
        .with_context(|| format!("cannot create {}", tmp.display()))
        .map_err(CliError::Failure)?;
    let result = stage_and_swap(dir, &tmp, files);
    let _ = std::fs::remove_dir_all(&tmp);
    result.map_err(CliError::Failure)
}

fn stage_and_swap(dir: &Path, tmp: &Path, files: &[(&str, &[u8])]) -> anyhow::Result<()> {
    let new = tmp.join("new");
    let old = tmp.join("old");
    std::fs::create_dir(&new)?;
    std::fs::create_dir(&old)?;
    for (name, bytes) in files {
        write_atomic(&new.join(name), bytes)?;
    }
    // (name, whether an old file was moved aside) of every name swapped so far.
    let mut done: Vec<(&str, bool)> = Vec::new();
    let swapped = files.iter().try_for_each(|(name, _)| {
        let target = dir.join(name);
        let had_old = target.exists();
        if had_old {
            std::fs::rename(&target, old.join(name))
                .with_context(|| format!("cannot replace {}", target.display()))?;
        }
        done.push((name, had_old));
        std::fs::rename(new.join(name), &target)
            .with_context(|| format!("cannot write {}", target.display()))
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
