//! Resolving `--policy` names into policies.

use crate::error::{input, CliResult};
use ftnav_learn::policy::braitenberg::Braitenberg;
use ftnav_learn::policy::Policy;

/// The built-in policy names.
pub const POLICY_NAMES: [&str; 1] = ["braitenberg"];

/// Parses a comma-separated `--policy` list.
pub fn resolve_policies(list: &str) -> CliResult<Vec<Box<dyn Policy>>> {
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim) {
        out.push(resolve_policy(name)?);
    }
    Ok(out)
}

/// One policy by name.
pub fn resolve_policy(name: &str) -> CliResult<Box<dyn Policy>> {
    match name {
        "braitenberg" => Ok(Box::new(Braitenberg::default())),
        other => Err(input(format!(
            "--policy: unknown policy `{other}`; valid: {}",
            POLICY_NAMES.join(", ")
        ))),
    }
}
