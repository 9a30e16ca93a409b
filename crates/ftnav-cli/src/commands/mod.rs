//! One module per command.

pub mod bench;
mod common;
pub mod eval;
pub mod export;
pub mod policies;
pub mod replay;
pub mod reproduce;
pub mod train;

use crate::cli::{Cli, Command};
use crate::error::CliResult;

/// Runs the parsed command.
pub fn run(cli: Cli) -> CliResult {
    match cli.command {
        Command::Bench(args) => bench::run(&args),
        Command::Eval(args) => eval::run(&args),
        Command::Train(args) => train::run(&args),
        Command::Reproduce(args) => reproduce::run(&args),
        Command::Export(args) => export::run(&args),
        Command::Replay(args) => replay::run(&args),
    }
}
