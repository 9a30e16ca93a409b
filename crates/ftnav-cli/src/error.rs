//! The command-line tool's error type and its exit codes.

use std::fmt;

/// An error of a command: either bad input (exit code 2) or a failure while running (1).
#[derive(Debug)]
pub enum CliError {
    /// The user's input is wrong: a flag, a file, a value. One line, naming it.
    Input(String),
    /// Something failed while running.
    Failure(anyhow::Error),
    /// Stopped by Ctrl-C after saving what can be resumed.
    Interrupted,
}

impl CliError {
    /// Exit code of the process for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Failure(_) => 1,
            CliError::Interrupted => 130,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) => f.write_str(m),
            CliError::Failure(e) => f.write_str(&chain_text(e)),
            CliError::Interrupted => f.write_str("interrupted"),
        }
    }
}

/// The error and its causes joined by `: ` (as `{:#}` does), leaving out a cause whose text
/// the message before already ends with: the library errors show their cause's text in
/// their own message and also keep the cause as their `source()`.
fn chain_text(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let cause = cause.to_string();
        if !text.ends_with(&cause) {
            text.push_str(": ");
            text.push_str(&cause);
        }
    }
    text
}

impl From<ftnav_report::experiment::ExperimentError> for CliError {
    fn from(e: ftnav_report::experiment::ExperimentError) -> Self {
        CliError::Failure(e.into())
    }
}

impl From<anyhow::Error> for CliError {
    fn from(e: anyhow::Error) -> Self {
        CliError::Failure(e)
    }
}

/// Shorthand for a bad-input error.
pub fn input(msg: impl Into<String>) -> CliError {
    CliError::Input(msg.into())
}

/// The result type of commands.
pub type CliResult<T = ()> = Result<T, CliError>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failure_shows_each_cause_once() {
        let path = std::path::Path::new("/nonexistent/ftnav-map.toml");
        let e = ftnav_sim::world::arena::load_map(path).unwrap_err();
        let shown = e.to_string();
        let failure = CliError::Failure(anyhow::Error::new(e));
        assert_eq!(failure.to_string(), shown);
        let io = std::io::Error::other("disk full");
        let failure = CliError::Failure(anyhow::Error::new(io).context("cannot write x"));
        assert_eq!(failure.to_string(), "cannot write x: disk full");
    }
}
