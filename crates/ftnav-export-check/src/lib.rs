//! # ftnav-export-check
//!
//! Test-only support for checking `ftnav export`: the generated C is compiled with the
//! system's compilers, loaded into the test process through FFI and compared with
//! ftnav's Rust policies, and built for the ATmega328P and run in simavr.
//!
//! | module | contents |
//! |---|---|
//! | [`compile`] | compiling the generated C (host shared library, AVR firmware) |
//! | [`ffi`] | the workspace's only unsafe code: dlopen and calls into the C |
//! | [`reference`] | the Rust policies with their pre-rounding values and margins |
//! | [`record`] | observations of real evaluation episodes, with the Rust decisions |
//! | [`cpolicy`] | the C policy as an ftnav [`ftnav_learn::policy::Policy`] |
//! | [`avr`] | AVR firmware: recorded observations in flash, UART output, cycle counts |
//!
//! This crate does not inherit the workspace's `unsafe_code = "forbid"` (see its
//! Cargo.toml); nothing in the shipped crates depends on it.

pub mod avr;
pub mod compile;
pub mod cpolicy;
pub mod ffi;
pub mod record;
pub mod reference;

use std::path::PathBuf;

/// The workspace root.
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("the workspace root exists")
}

/// The shipped policy files checked by the tests, read when the tests run: every
/// `policies/*.json` (at least `simple.json` and `fault-tolerant.json`), sorted by name.
pub fn shipped_policies() -> Vec<PathBuf> {
    let dir = workspace_root().join("policies");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("the policies folder exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    for name in ["simple.json", "fault-tolerant.json"] {
        assert!(
            files.iter().any(|f| f.ends_with(name)),
            "policies/{name} is shipped"
        );
    }
    files
}

/// A fresh scratch folder for a test.
pub fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ftnav-export-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("the temp folder is writable");
    dir
}

/// Whether the tests run in CI (`CI` set to anything but `false` or empty): missing tools
/// are then failures instead of skips.
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0")
}
