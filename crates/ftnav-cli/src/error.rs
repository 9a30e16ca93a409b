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
            CliError::Failure(e) => write!(f, "{e:#}"),
            CliError::Interrupted => f.write_str("interrupted"),
        }
    }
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
