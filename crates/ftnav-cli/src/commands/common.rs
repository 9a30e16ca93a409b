//! What the commands share: run errors as flag errors, `--config`, `--threads`, `--out`.

use crate::error::{input, CliError, CliResult};
use ftnav_learn::run::{ConfigSource, RunError, SimOverrides};
use ftnav_sim::env::SimConfig;
use std::path::Path;

/// A run that cannot be assembled: bad input, named after the flag it came from.
pub fn run_error(e: RunError) -> CliError {
    match e {
        RunError::Config(_) | RunError::Json(_) | RunError::Env(_) => {
            input(format!("--config: {e}"))
        }
        RunError::Train(_) => input(e.to_string()),
        RunError::ReadCheckpoint { .. } | RunError::Checkpoint { .. } => {
            input(format!("--resume: {e}"))
        }
        RunError::OtherSettings { .. } => input(format!("{e}; remove it or choose another --out")),
    }
}

/// The `--config FILE` overrides, none without the flag.
pub fn config_overrides(path: Option<&Path>) -> SimOverrides {
    SimOverrides {
        config: path.map(|p| ConfigSource::TomlFile(p.to_path_buf())),
        ..SimOverrides::default()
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
