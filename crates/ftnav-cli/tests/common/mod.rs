//! Helpers shared by the integration tests of the `ftnav` binary (one file per command).
//!
//! Each test file compiles this module on its own and uses only some of the helpers.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `ftnav` binary with `args`.
pub fn ftnav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ftnav"))
        .args(args)
        .output()
        .expect("the ftnav binary runs")
}

/// A fresh temporary folder path for this test process (removed if it exists).
pub fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ftnav-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The standard error of a run, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Files in a folder (none if it does not exist).
pub fn files_in(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default()
}

/// `results.json` of `dir` without its run-dependent keys (`timing`, `command_line`).
pub fn results_without_timing(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let obj = v.as_object_mut().unwrap();
    obj.remove("timing");
    obj.remove("command_line");
    v
}

/// Runs a bad command: exit code 2, a one-line message that mentions `needle`, and
/// nothing left in the output folder.
pub fn assert_bad_input(args: &[&str], out: &Path, needle: &str) {
    let o = ftnav(args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains(needle), "{args:?}: `{needle}` not in: {err}");
    assert!(!err.contains("panicked"), "{err}");
    let visible: Vec<String> = files_in(out)
        .into_iter()
        .filter(|f| !f.starts_with('.'))
        .collect();
    assert!(visible.is_empty(), "{args:?} left {visible:?}");
}

/// One line on stderr, exit 2, and it names `needle`.
pub fn assert_one_line_error(args: &[&str], needle: &str) {
    let o = ftnav(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: {err}");
    assert!(
        lines[0].contains(needle),
        "{args:?}: `{needle}` not in: {err}"
    );
}
