//! The `ftnav` command of the wheel: the command line of the `ftnav` binary
//! ([`ftnav_cli::run`]) run in-process.

use pyo3::prelude::*;

/// Runs the `ftnav` command line with `args` (the program name first, as `sys.argv`) and
/// returns its exit code (0 success, 1 failure, 2 bad input, 130 interrupted), with the
/// GIL released while the command runs.
#[pyfunction]
pub fn run_cli(py: Python<'_>, args: Vec<String>) -> u8 {
    py.detach(|| ftnav_cli::run(args))
}
