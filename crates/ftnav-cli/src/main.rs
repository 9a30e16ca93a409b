//! `ftnav`: learn and test fault-tolerant navigation behaviours for small robots.
//!
//! A thin layer over the library crates: it parses the command line into validated
//! settings, runs the command, and maps errors to exit codes (2: bad input, 1: failure).

mod cli;
mod commands;
mod error;
mod output;
mod progress;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // --help and --version are not errors.
            if !e.use_stderr() {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // One line, naming the flag: clap's `error:` line without its usage and tips.
            let text = e.to_string();
            match text.lines().find(|l| l.starts_with("error:")) {
                Some(line) => eprintln!("{line}"),
                None => eprintln!("error: a command is needed: bench, eval, train, reproduce or export (see ftnav --help)"),
            }
            return ExitCode::from(2);
        }
    };
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // An interrupted command has already said how to continue.
            if !matches!(e, error::CliError::Interrupted) {
                eprintln!("error: {e}");
            }
            ExitCode::from(e.exit_code())
        }
    }
}
