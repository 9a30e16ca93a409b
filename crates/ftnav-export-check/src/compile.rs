//! Compiling the generated C with the system's compilers: a host shared library for the
//! FFI checks, and AVR firmware for the emulator.

use ftnav_export::GeneratedFile;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A test-only C file compiled with the generated ones: the sizes of the caller-owned
/// policy state, detector and wheel trim, so that Rust can allocate them without knowing their fields,
/// and the calls per policy step (more than one: the policy makes perception moves).
pub const SHIM: &str = "#include <stddef.h>\n#include \"ftnav_policy.h\"\n\
size_t ftnav_state_size(void);\n\
size_t ftnav_state_size(void) { return sizeof(ftnav_state); }\n\
size_t ftnav_detector_size(void);\n\
size_t ftnav_detector_size(void) { return sizeof(ftnav_detector); }\n\
size_t ftnav_trim_size(void);\n\
size_t ftnav_trim_size(void) { return sizeof(ftnav_trim); }\n\
size_t ftnav_calls_per_step(void);\n\
size_t ftnav_calls_per_step(void) { return FTNAV_CALLS_PER_STEP; }\n";

/// The flags every compile of the generated C uses: warnings are errors.
pub const STRICT: [&str; 4] = ["-std=c99", "-Wall", "-Wextra", "-Werror"];

/// Writes `files` into `dir`.
pub fn write_files(dir: &Path, files: &[GeneratedFile]) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    for f in files {
        std::fs::write(dir.join(&f.name), &f.contents)?;
    }
    Ok(())
}

/// Runs a command; on failure returns its stderr.
pub fn run(cmd: &mut Command) -> Result<String, String> {
    let shown = format!("{cmd:?}");
    let out = cmd.output().map_err(|e| format!("{shown}: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "{shown} failed:\n{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The host C compiler: `$CC`, or `cc`.
pub fn host_cc() -> String {
    std::env::var("CC").unwrap_or_else(|_| "cc".into())
}

/// Compiles the generated files in `dir` (with the size shim) into `dir/libpolicy.so`
/// with `-std=c99 -Wall -Wextra -Werror -O2`.
pub fn host_library(dir: &Path) -> Result<PathBuf, String> {
    std::fs::write(dir.join("shim.c"), SHIM).map_err(|e| e.to_string())?;
    let lib = dir.join("libpolicy.so");
    run(Command::new(host_cc())
        .args(STRICT)
        .args(["-O2", "-fPIC", "-shared", "-o"])
        .arg(&lib)
        .arg(dir.join("ftnav_policy.c"))
        .arg(dir.join("shim.c"))
        .arg("-lm"))?;
    Ok(lib)
}

/// Whether a program can be found on the PATH.
pub fn have_tool(name: &str) -> bool {
    Command::new(name)
        .arg("--version")
        .output()
        .map(|o| o.status.success() || !o.stdout.is_empty() || !o.stderr.is_empty())
        .unwrap_or(false)
}

/// A test-only C file that includes the generated source to reach its static table tanh,
/// next to libm's tanhf: `ftnav_check_tanh` and `ftnav_check_tanhf`.
pub const TANH_PROBE: &str = "#include \"ftnav_policy.c\"\n\
float ftnav_check_tanh(float x);\n\
float ftnav_check_tanhf(float x);\n\
float ftnav_check_tanh(float x) { return table_tanh(x); }\n\
float ftnav_check_tanhf(float x) { return tanhf(x); }\n";

/// Compiles [`TANH_PROBE`] against the generated files in `dir` into
/// `dir/libtanh.so`.
pub fn tanh_library(dir: &Path) -> Result<PathBuf, String> {
    std::fs::write(dir.join("tanh_probe.c"), TANH_PROBE).map_err(|e| e.to_string())?;
    let lib = dir.join("libtanh.so");
    run(Command::new(host_cc())
        .args(STRICT)
        .args(["-O2", "-fPIC", "-shared", "-I"])
        .arg(dir)
        .arg("-o")
        .arg(&lib)
        .arg(dir.join("tanh_probe.c"))
        .arg("-lm"))?;
    Ok(lib)
}
