//! Resolving `--policy` names into policies: built-in ones, the shipped learned ones, and
//! policy files.

use crate::error::{input, CliResult};
use ftnav_learn::policy::file::PolicyFile;
use ftnav_learn::policy::{BuiltIn, Named, Policy};
use std::path::Path;

/// The built-in policy names.
pub const POLICY_NAMES: [&str; 6] = [
    "braitenberg",
    "reactive",
    "simple",
    "fault-tolerant",
    "paper-simple",
    "paper-fault-tolerant",
];

/// The shipped learned policies (`policies/NAME.json`, embedded at build time) and their
/// training histories (`policies/NAME.training.csv`): the default preset's `simple` and
/// `fault-tolerant`, the paper preset's `paper-simple` and `paper-fault-tolerant`.
const SHIPPED: [(&str, &str, &str); 4] = [
    (
        "simple",
        include_str!("../../../../policies/simple.json"),
        include_str!("../../../../policies/simple.training.csv"),
    ),
    (
        "fault-tolerant",
        include_str!("../../../../policies/fault-tolerant.json"),
        include_str!("../../../../policies/fault-tolerant.training.csv"),
    ),
    (
        "paper-simple",
        include_str!("../../../../policies/paper-simple.json"),
        include_str!("../../../../policies/paper-simple.training.csv"),
    ),
    (
        "paper-fault-tolerant",
        include_str!("../../../../policies/paper-fault-tolerant.json"),
        include_str!("../../../../policies/paper-fault-tolerant.training.csv"),
    ),
];

/// The shipped policy file of a learned policy name.
pub fn shipped(name: &str) -> Option<PolicyFile> {
    let (_, text, _) = SHIPPED.iter().find(|(n, _, _)| *n == name)?;
    let path = format!("policies/{name}.json");
    Some(PolicyFile::from_json(text, &path).expect("shipped policies are valid"))
}

/// The shipped training history (`training.csv` text) of a learned policy name.
pub fn shipped_training_csv(name: &str) -> Option<&'static str> {
    SHIPPED
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, _, csv)| *csv)
}

/// A shipped learned policy with its training history, for the experiment.
pub fn shipped_learned(name: &str) -> CliResult<ftnav_report::experiment::Learned> {
    let file = shipped(name).ok_or_else(|| input(format!("no shipped policy `{name}`")))?;
    let path = format!("policies/{name}.training.csv");
    let text = shipped_training_csv(name).unwrap_or_default();
    let history =
        ftnav_learn::history::read_training_csv(text, &path).map_err(|e| input(e.to_string()))?;
    Ok(ftnav_report::experiment::Learned {
        file,
        history,
        source: format!("shipped policies/{name}.json"),
    })
}

/// Parses a comma-separated `--policy` list.
pub fn resolve_policies(list: &str) -> CliResult<Vec<Box<dyn Policy>>> {
    list.split(',').map(str::trim).map(resolve_policy).collect()
}

/// One policy by name or policy-file path.
pub fn resolve_policy(name: &str) -> CliResult<Box<dyn Policy>> {
    if let Some(b) = BuiltIn::parse(name) {
        return Ok(b.policy());
    }
    if let Some(file) = shipped(name) {
        return Ok(Box::new(Named::new(name, file.policy())));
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
    let learned = || {
        SHIPPED
            .iter()
            .map(|(n, _, _)| *n)
            .collect::<Vec<_>>()
            .join(", ")
    };
    if BuiltIn::parse(name).is_some() {
        return Err(input(format!(
            "--policy: `{name}` is not a learned policy; valid: {}, or a policy file (FILE.json)",
            learned()
        )));
    }
    if name.ends_with(".json") || Path::new(name).exists() {
        let file =
            PolicyFile::load(Path::new(name)).map_err(|e| input(format!("--policy: {e}")))?;
        return Ok((file, name.to_string()));
    }
    Err(input(format!(
        "--policy: unknown policy `{name}`; valid: {}, or a policy file (FILE.json)",
        learned()
    )))
}
