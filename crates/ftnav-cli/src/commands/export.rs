//! `ftnav export`: a learned policy as C99 and an Arduino sketch.

use super::common::prepare_out_dir;
use super::policies::resolve_policy_file;
use crate::cli::ExportArgs;
use crate::error::{input, CliResult};
use crate::output::write_files_atomic;
use ftnav_export::{export, Target};

/// Runs `ftnav export`.
pub fn run(args: &ExportArgs) -> CliResult {
    let target = Target::parse(args.target.trim()).ok_or_else(|| {
        input(format!(
            "--target: unknown target `{}`; valid: {}",
            args.target,
            Target::NAMES.join(", ")
        ))
    })?;
    let (file, shown) = resolve_policy_file(args.policy.trim())?;
    let files = export(&file, &shown, target).map_err(|e| input(format!("--policy: {e}")))?;
    prepare_out_dir(&args.out)?;
    let parts: Vec<(&str, &[u8])> = files
        .iter()
        .map(|f| (f.name.as_str(), f.contents.as_bytes()))
        .collect();
    write_files_atomic(&args.out, &parts)?;
    for f in &files {
        println!("{}", args.out.join(&f.name).display());
    }
    Ok(())
}
