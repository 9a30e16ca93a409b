//! One module per command.

pub mod bench;
pub mod eval;
pub mod export;
pub mod policies;
pub mod replay;
pub mod reproduce;
pub mod train;

use crate::cli::{Cli, Command};
use crate::error::{input, CliResult};
use ftnav_sim::env::SimConfig;
use std::path::Path;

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

/// Loads the simulator configuration from `--config FILE`, or the paper's defaults.
pub fn load_sim_config(path: Option<&Path>) -> CliResult<SimConfig> {
    match path {
        None => Ok(SimConfig::default()),
        Some(p) => SimConfig::from_toml_file(p).map_err(|e| input(format!("--config: {e}"))),
    }
}

/// The simulator configuration: `base`, with the `--config` file read over it.
pub fn load_sim_config_over(path: Option<&Path>, base: SimConfig) -> CliResult<SimConfig> {
    match path {
        None => Ok(base),
        Some(p) => {
            SimConfig::from_toml_file_over(p, &base).map_err(|e| input(format!("--config: {e}")))
        }
    }
}

/// Checks that episodes can run with `sim` (the world can be built and the robot can
/// start in it): bad input, naming the field or the map file.
pub fn check_runnable(sim: &SimConfig) -> CliResult {
    sim.check_runnable()
        .map_err(|e| input(format!("--config: {e}")))
}

/// A rayon pool with `threads` workers (default: all cores).
pub fn thread_pool(threads: Option<u64>) -> CliResult<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n as usize);
    }
    b.build()
        .map_err(|e| crate::error::CliError::Failure(anyhow::anyhow!("cannot start threads: {e}")))
}

/// Creates the output folder if needed and checks that files can be written into it.
pub fn prepare_out_dir(dir: &Path) -> CliResult {
    std::fs::create_dir_all(dir).map_err(|e| {
        input(format!(
            "--out: cannot create folder {}: {e}",
            dir.display()
        ))
    })?;
    let probe = dir.join(format!(".ftnav-write-test.{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| {
        input(format!(
            "--out: folder {} is not writable: {e}",
            dir.display()
        ))
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}
