//! Policy files (`policy.json`): a learned policy's architecture, weights and provenance.

pub use super::architecture::Architecture;
use super::interface::Policy;
use serde::{Deserialize, Serialize};
use std::path::Path;
use thiserror::Error;

/// The format tag of policy files.
pub const POLICY_FORMAT: &str = "ftnav-policy";
/// The version of the policy-file layout this build reads and writes.
pub const POLICY_FORMAT_VERSION: u32 = 1;

/// Largest policy file read (bytes): 16 MiB (the shipped ones are under 100 kB).
pub const MAX_POLICY_BYTES: u64 = 16 << 20;

/// The contents of a policy file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyFile {
    /// Always [`POLICY_FORMAT`].
    pub format: String,
    /// Layout version, [`POLICY_FORMAT_VERSION`].
    pub format_version: u32,
    /// The ftnav version that wrote it.
    pub ftnav_version: String,
    /// The network.
    pub architecture: Architecture,
    /// Number of weights (checked against the architecture).
    pub parameter_count: usize,
    /// The flat weights.
    pub weights: Vec<f64>,
    /// Master seed of the training run.
    pub seed: u64,
    /// Generations trained (main phase + fine-tuning).
    pub generation: u64,
    /// Mean return of the chosen weights on the validation episodes.
    pub score: f64,
    /// The full training and simulator configuration of the run.
    pub config: serde_json::Value,
}

/// A policy file that cannot be used.
#[derive(Debug, Error)]
pub enum PolicyFileError {
    /// The file could not be read.
    #[error("cannot read policy file {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why it could not be read.
        #[source]
        source: ftnav_sim::files::InputError,
    },
    /// Not JSON of the right shape.
    #[error("policy file {path} is not a valid ftnav policy: {message}")]
    Malformed {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// Written by an incompatible layout version.
    #[error("policy file {path} has format version {found}; this ftnav reads version {POLICY_FORMAT_VERSION}")]
    Version {
        /// The file.
        path: String,
        /// The version found.
        found: u64,
    },
    /// The weights do not fit the architecture.
    #[error("policy file {path}: a {arch} policy has {expected} weights, the file has {found}")]
    Shape {
        /// The file.
        path: String,
        /// The architecture.
        arch: &'static str,
        /// Weights the architecture needs.
        expected: usize,
        /// Weights in the file.
        found: usize,
    },
}

impl PolicyFile {
    /// Parses and checks a policy file's text; `path` names it in errors.
    pub fn from_json(text: &str, path: &str) -> Result<Self, PolicyFileError> {
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| PolicyFileError::Malformed {
                path: path.into(),
                message: e.to_string(),
            })?;
        if value.get("format").and_then(|f| f.as_str()) != Some(POLICY_FORMAT) {
            return Err(PolicyFileError::Malformed {
                path: path.into(),
                message: format!("missing `\"format\": \"{POLICY_FORMAT}\"`"),
            });
        }
        if let Some(v) = value.get("format_version").and_then(|v| v.as_u64()) {
            if v != u64::from(POLICY_FORMAT_VERSION) {
                return Err(PolicyFileError::Version {
                    path: path.into(),
                    found: v,
                });
            }
        }
        // From the text, not the value: a repeated key is an error, not the last one wins.
        drop(value);
        let file: PolicyFile =
            serde_json::from_str(text).map_err(|e| PolicyFileError::Malformed {
                path: path.into(),
                message: e.to_string(),
            })?;
        let expected = file.architecture.parameter_count();
        if file.weights.len() != expected || file.parameter_count != expected {
            return Err(PolicyFileError::Shape {
                path: path.into(),
                arch: file.architecture.name(),
                expected,
                found: file.weights.len(),
            });
        }
        if let Some(i) = file.weights.iter().position(|w| !w.is_finite()) {
            return Err(PolicyFileError::Malformed {
                path: path.into(),
                message: format!("weight {i} is not a finite number"),
            });
        }
        Ok(file)
    }

    /// Reads and checks a policy file.
    pub fn load(path: &Path) -> Result<Self, PolicyFileError> {
        let shown = path.display().to_string();
        let text = ftnav_sim::files::read_input(path, MAX_POLICY_BYTES).map_err(|e| {
            PolicyFileError::Io {
                path: shown.clone(),
                source: e,
            }
        })?;
        Self::from_json(&text, &shown)
    }

    /// The policy it holds.
    pub fn policy(&self) -> Box<dyn Policy> {
        self.architecture.build(&self.weights)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(arch: Architecture, n: usize) -> PolicyFile {
        PolicyFile {
            format: POLICY_FORMAT.into(),
            format_version: POLICY_FORMAT_VERSION,
            ftnav_version: "test".into(),
            architecture: arch,
            parameter_count: n,
            weights: vec![0.01; n],
            seed: 1,
            generation: 2,
            score: 3.0,
            config: serde_json::Value::Null,
        }
    }

    #[test]
    fn round_trip() {
        let f = file(Architecture::Simple, 1122);
        let text = serde_json::to_string(&f).unwrap();
        assert_eq!(PolicyFile::from_json(&text, "p.json").unwrap(), f);
    }

    #[test]
    fn wrong_shape_and_version_are_clear_errors() {
        let text = serde_json::to_string(&file(Architecture::FaultTolerant, 1122)).unwrap();
        let e = PolicyFile::from_json(&text, "p.json")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("2590") && e.contains("1122") && e.contains("p.json"),
            "{e}"
        );
        let mut f = file(Architecture::Simple, 1122);
        f.format_version = 99;
        let e = PolicyFile::from_json(&serde_json::to_string(&f).unwrap(), "q.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("version 99"), "{e}");
        let e = PolicyFile::from_json("{\"weights\": []}", "r.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("r.json") && e.contains("format"), "{e}");
    }
}
