//! `ftnav`: learn and test fault-tolerant navigation behaviours for small robots.
//!
//! The binary: [`ftnav_cli::run`] on the process's arguments.

use std::process::ExitCode;

fn main() -> ExitCode {
    ExitCode::from(ftnav_cli::run(std::env::args_os()))
}
