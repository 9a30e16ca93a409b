//! `ftnav`: learn and test fault-tolerant navigation behaviours for small robots.
//!
//! The command line as a library: [`run`] parses the arguments into validated settings,
//! runs the command, and maps errors to exit codes (2: bad input, 1: failure). The `ftnav`
//! binary (`main.rs`) and the Python package's `ftnav` command both call it.

mod cli;
mod commands;
mod error;
mod output;
mod progress;

use clap::Parser;
use std::ffi::OsString;

/// Runs the command line `args` (the program name first, as `std::env::args_os`) and
/// returns the process exit code: 0 on success (and for `--help`, `--version`), 2 for bad
/// input, 1 for a failure. Messages go to stdout and stderr as the `ftnav` binary prints
/// them; the Python package's `ftnav` command calls this in-process.
pub fn run<I, T>(args: I) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match cli::Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            // --help and --version are not errors.
            if !e.use_stderr() {
                let _ = e.print();
                return 0;
            }
            // One line, naming the flag: clap's `error:` line without its usage and tips.
            eprintln!("{}", one_line(&e.to_string()));
            return 2;
        }
    };
    match commands::run(cli) {
        Ok(()) => 0,
        Err(e) => {
            // An interrupted command has already said how to continue.
            if !matches!(e, error::CliError::Interrupted) {
                eprintln!("error: {e}");
            }
            e.exit_code()
        }
    }
}

/// clap's error as one line: its `error:` line, with the list that follows a trailing
/// colon (the missing arguments) or the possible values joined onto it.
fn one_line(text: &str) -> String {
    let mut lines = text.lines().skip_while(|l| !l.starts_with("error:"));
    let Some(first) = lines.next() else {
        return "error: a command is needed: bench, eval, train, reproduce or export (see ftnav --help)".into();
    };
    if !first.ends_with(':') {
        // Keep what is allowed, when clap lists it below.
        return match text
            .lines()
            .map(str::trim)
            .find(|l| l.starts_with("[possible values:"))
        {
            Some(values) => format!("{first} {values}"),
            None => first.to_string(),
        };
    }
    let items: Vec<&str> = lines
        .take_while(|l| !l.trim().is_empty())
        .map(str::trim)
        .collect();
    format!("{first} {}", items.join(", "))
}
