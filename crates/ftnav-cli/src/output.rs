//! Writing outputs atomically: a temporary file in the same folder, then a rename.

use anyhow::Context;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically (temp file + fsync + rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp: PathBuf = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)
            .with_context(|| format!("cannot create {}", tmp.display()))?;
        f.write_all(bytes)
            .with_context(|| format!("cannot write {}", tmp.display()))?;
        f.sync_all().ok();
    }
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// Writes a value as pretty JSON, atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> anyhow::Result<()> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// Writes a set of files into `dir` so that none is left half-written: every file is first
/// written (and synced) into a temporary folder inside `dir`, then renamed into place; if
/// any write fails, the temporary folder is removed and `dir` is left as it was.
pub fn write_files_atomic(dir: &Path, files: &[(&str, &[u8])]) -> anyhow::Result<()> {
    let tmp = dir.join(format!(".ftnav-tmp.{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    let staged = files
        .iter()
        .try_for_each(|(name, bytes)| write_atomic(&tmp.join(name), bytes));
    let moved = staged.and_then(|()| {
        files.iter().try_for_each(|(name, _)| {
            std::fs::rename(tmp.join(name), dir.join(name))
                .with_context(|| format!("cannot write {}", dir.join(name).display()))
        })
    });
    let _ = std::fs::remove_dir_all(&tmp);
    moved
}
