//! `ftnav replay`: the recorded episodes of an `eval` or `reproduce` output as one
//! self-contained interactive page.

use crate::cli::ReplayArgs;
use crate::error::{input, CliResult};
use crate::output::write_atomic;
use ftnav_report::replay::{standalone_page, ReplayData, FILE_NAME};

/// Runs `ftnav replay`.
pub fn run(args: &ReplayArgs) -> CliResult {
    if !args.from.is_dir() {
        return Err(input(format!(
            "--from: {} is not a folder (give the --out folder of `ftnav eval` or `ftnav reproduce`)",
            args.from.display()
        )));
    }
    let path = args.from.join(FILE_NAME);
    if !path.is_file() {
        return Err(input(format!(
            "--from: {} has no {FILE_NAME} (written by `ftnav eval` and `ftnav reproduce`)",
            args.from.display()
        )));
    }
    let data = ReplayData::read(&path).map_err(|e| input(format!("--from: {e}")))?;
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| {
            input(format!(
                "--out: cannot create folder {}: {e}",
                parent.display()
            ))
        })?;
    }
    let title = format!("ftnav replay: {}", args.from.display());
    write_atomic(&args.out, standalone_page(&data, &title).as_bytes())?;
    if !args.quiet {
        eprintln!(
            "wrote {} ({} episodes)",
            args.out.display(),
            data.episode_count()
        );
    }
    Ok(())
}
