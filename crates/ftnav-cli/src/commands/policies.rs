//! Resolving `--policy` names into policies: built-in ones, the shipped learned ones, and
//! policy files.

use crate::error::{input, CliResult};
use ftnav_learn::policy::braitenberg::Braitenberg;
use ftnav_learn::policy::file::PolicyFile;
use ftnav_learn::policy::reactive::Reactive;
use ftnav_learn::policy::Policy;
use std::path::Path;

/// The built-in policy names.
pub const POLICY_NAMES: [&str; 4] = ["braitenberg", "reactive", "simple", "fault-tolerant"];

/// The shipped simple policy (`policies/simple.json`), embedded at build time.
const SHIPPED_SIMPLE: &str = include_str!("../../../../policies/simple.json");
/// The shipped fault-tolerant policy (`policies/fault-tolerant.json`).
const SHIPPED_FAULT_TOLERANT: &str = include_str!("../../../../policies/fault-tolerant.json");

/// The shipped policy file of a learned policy name.
pub fn shipped(name: &str) -> Option<PolicyFile> {
    let (text, path) = match name {
        "simple" => (SHIPPED_SIMPLE, "policies/simple.json"),
        "fault-tolerant" => (SHIPPED_FAULT_TOLERANT, "policies/fault-tolerant.json"),
        _ => return None,
    };
    Some(PolicyFile::from_json(text, path).expect("shipped policies are valid"))
}

/// Parses a comma-separated `--policy` list.
pub fn resolve_policies(list: &str) -> CliResult<Vec<Box<dyn Policy>>> {
    list.split(',').map(str::trim).map(resolve_policy).collect()
}

/// One policy by name or policy-file path.
pub fn resolve_policy(name: &str) -> CliResult<Box<dyn Policy>> {
    match name {
        "braitenberg" => return Ok(Box::new(Braitenberg::default())),
        "reactive" => return Ok(Box::new(Reactive::default())),
        _ => {}
    }
    if let Some(file) = shipped(name) {
        return Ok(file.policy());
    }
    if name.ends_with(".json") || Path::new(name).exists() {
        let file =
            PolicyFile::load(Path::new(name)).map_err(|e| input(format!("--policy: {e}")))?;
        return Ok(file.policy());
    }
    Err(input(format!(
        "--policy: unknown policy `{name}`; valid: {}, or a policy file (FILE.json)",
        POLICY_NAMES.join(", ")
    )))
}

/// A learned policy's file by name (the shipped `simple`, `fault-tolerant`) or path, with
/// the name shown in messages.
pub fn resolve_policy_file(name: &str) -> CliResult<(PolicyFile, String)> {
    if let Some(file) = shipped(name) {
        return Ok((file, format!("policies/{name}.json")));
    }
    if matches!(name, "braitenberg" | "reactive") {
        return Err(input(format!(
            "--policy: `{name}` is not a learned policy; valid: simple, fault-tolerant, or a policy file (FILE.json)"
        )));
    }
    if name.ends_with(".json") || Path::new(name).exists() {
        let file =
            PolicyFile::load(Path::new(name)).map_err(|e| input(format!("--policy: {e}")))?;
        return Ok((file, name.to_string()));
    }
    Err(input(format!(
        "--policy: unknown policy `{name}`; valid: simple, fault-tolerant, or a policy file (FILE.json)"
    )))
}
