//! Policies from Python: the built-in and shipped ones, policy files, and networks from
//! flat weights.

use crate::common::arg_error;
use ftnav_learn::policy::braitenberg::Braitenberg;
use ftnav_learn::policy::file::{Architecture, PolicyFile, POLICY_FORMAT, POLICY_FORMAT_VERSION};
use ftnav_learn::policy::reactive::Reactive;
use ftnav_learn::policy::simple::MAX_COMMAND;
use ftnav_learn::policy::{Named, Policy};
use ftnav_sim::env::Observation;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::path::Path;

/// The shipped learned policies (the files of `policies/`, embedded at build time).
const SHIPPED: [(&str, &str); 4] = [
    ("simple", include_str!("../../policies/simple.json")),
    (
        "fault-tolerant",
        include_str!("../../policies/fault-tolerant.json"),
    ),
    (
        "paper-simple",
        include_str!("../../policies/paper-simple.json"),
    ),
    (
        "paper-fault-tolerant",
        include_str!("../../policies/paper-fault-tolerant.json"),
    ),
];

/// The names `load_policy` knows besides files.
const NAMES: &str =
    "braitenberg, reactive, simple, fault-tolerant, paper-simple, paper-fault-tolerant";

/// A policy: observation in, wheel speeds out.
#[pyclass(name = "Policy", module = "ftnav._ftnav")]
pub struct PyPolicy {
    policy: Box<dyn Policy>,
    file: Option<PolicyFile>,
}

impl PyPolicy {
    /// A fresh instance of the policy (for evaluation workers).
    pub fn boxed(&self) -> Box<dyn Policy> {
        self.policy.clone_box()
    }

    /// A policy object for a trained policy file.
    pub fn from_file(file: PolicyFile, name: Option<&str>) -> Self {
        let inner = file.policy();
        let policy: Box<dyn Policy> = match name {
            Some(n) => Box::new(Named::new(n, inner)),
            None => inner,
        };
        PyPolicy {
            policy,
            file: Some(file),
        }
    }
}

/// Resolves a policy name or a policy file path.
pub fn resolve(name: &str) -> PyResult<PyPolicy> {
    match name {
        "braitenberg" => {
            return Ok(PyPolicy {
                policy: Box::new(Braitenberg::default()),
                file: None,
            })
        }
        "reactive" => {
            return Ok(PyPolicy {
                policy: Box::new(Reactive::default()),
                file: None,
            })
        }
        _ => {}
    }
    if let Some((n, text)) = SHIPPED.iter().find(|(n, _)| *n == name) {
        let file = PolicyFile::from_json(text, &format!("policies/{n}.json"))
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        return Ok(PyPolicy::from_file(file, Some(n)));
    }
    if name.ends_with(".json") || Path::new(name).exists() {
        let file = PolicyFile::load(Path::new(name)).map_err(|e| arg_error("policy", e))?;
        return Ok(PyPolicy::from_file(file, None));
    }
    Err(arg_error(
        "policy",
        format!("unknown policy `{name}`; valid: {NAMES}, or a policy file (FILE.json)"),
    ))
}

/// Loads a policy by name (`simple`, `fault-tolerant`, `braitenberg`, ...) or from a policy
/// file (`policy.json`).
#[pyfunction]
pub fn load_policy(path_or_name: &str) -> PyResult<PyPolicy> {
    resolve(path_or_name)
}

/// A learned policy from its architecture (`simple` or `fault-tolerant`) and flat weights
/// (the layout of `policy.json`).
#[pyfunction]
pub fn policy_from_weights(architecture: &str, weights: Vec<f64>) -> PyResult<PyPolicy> {
    let arch = match architecture {
        "simple" => Architecture::Simple,
        "fault-tolerant" => Architecture::FaultTolerant,
        other => {
            return Err(arg_error(
                "architecture",
                format!("unknown architecture `{other}`; valid: simple, fault-tolerant"),
            ))
        }
    };
    if weights.len() != arch.parameter_count() {
        return Err(arg_error(
            "weights",
            format!(
                "the {} policy has {} parameters, got {}",
                arch.name(),
                arch.parameter_count(),
                weights.len()
            ),
        ));
    }
    if weights.iter().any(|w| !w.is_finite()) {
        return Err(arg_error("weights", "every weight must be a finite number"));
    }
    let file = PolicyFile {
        format: POLICY_FORMAT.into(),
        format_version: POLICY_FORMAT_VERSION,
        ftnav_version: env!("CARGO_PKG_VERSION").into(),
        architecture: arch,
        parameter_count: weights.len(),
        weights,
        seed: 0,
        generation: 0,
        score: 0.0,
        config: serde_json::json!({ "source": "ftnav.Policy.from_weights" }),
    };
    Ok(PyPolicy::from_file(file, None))
}

/// The simulator's observation behind an environment's observation vector (8 values of
/// `ftnav/Maze-v0` or 13 of `ftnav/MazeFaultAware-v0`).
fn observation(values: &[f64]) -> PyResult<Observation> {
    let enc = |v: f64| (v * MAX_COMMAND).round() as i32;
    match values.len() {
        8 => Ok(Observation {
            ranges: [values[0], values[1], values[2]],
            range_deltas: [values[3], values[4], values[5]],
            encoders: [enc(values[6]), enc(values[7])],
            compass: 0.0,
            working: [true; 3],
        }),
        13 => Ok(Observation {
            working: [values[0] > 0.5, values[1] > 0.5, values[2] > 0.5],
            ranges: [values[3], values[4], values[5]],
            range_deltas: [values[6], values[7], values[8]],
            compass: values[9].atan2(values[10]),
            encoders: [enc(values[11]), enc(values[12])],
        }),
        n => Err(arg_error(
            "obs",
            format!("expected 8 values (ftnav/Maze-v0) or 13 (ftnav/MazeFaultAware-v0), got {n}"),
        )),
    }
}

#[pymethods]
impl PyPolicy {
    /// The policy's name (`simple`, `braitenberg`, ...).
    #[getter]
    fn name(&self) -> String {
        self.policy.name().to_string()
    }

    /// The architecture of a learned policy (`simple`, `fault-tolerant`), else None.
    #[getter]
    fn architecture(&self) -> Option<&'static str> {
        self.file.as_ref().map(|f| f.architecture.name())
    }

    /// The flat weights of a learned policy (the layout of `policy.json`), else None.
    #[getter]
    fn weights(&self) -> Option<Vec<f64>> {
        self.file.as_ref().map(|f| f.weights.clone())
    }

    /// Seconds of one policy step.
    #[getter]
    fn step_seconds(&self) -> f64 {
        self.policy.step_seconds()
    }

    /// Policy steps per episode.
    #[getter]
    fn steps_per_episode(&self) -> u32 {
        self.policy.steps_per_episode()
    }

    /// Forgets per-episode state (call after every reset).
    fn reset(&mut self) {
        self.policy.reset();
    }

    /// The wheel command (left, right) in motor units for an observation.
    fn command(&mut self, obs: Vec<f64>) -> PyResult<(i32, i32)> {
        if self.file.as_ref().map(|f| f.architecture) == Some(Architecture::FaultTolerant) {
            return Err(arg_error(
                "policy",
                "the fault-tolerant policy makes its own perception moves within each step, so it cannot act on one observation; evaluate it with ftnav.evaluate",
            ));
        }
        if obs.iter().any(|v| !v.is_finite()) {
            return Err(arg_error("obs", "every value must be a finite number"));
        }
        let o = observation(&obs)?;
        let c = self.policy.act(&o);
        Ok((c.left, c.right))
    }

    /// The action (left, right) in the environments' units (motor units / 50) for an
    /// observation: `env.step(policy.act(obs))` drives as `ftnav eval` does.
    fn act(&mut self, obs: Vec<f64>) -> PyResult<(f64, f64)> {
        let (l, r) = self.command(obs)?;
        Ok((f64::from(l) / MAX_COMMAND, f64::from(r) / MAX_COMMAND))
    }

    /// The policy file (JSON text) of a learned policy.
    fn to_json(&self) -> PyResult<String> {
        let file = self
            .file
            .as_ref()
            .ok_or_else(|| arg_error("policy", "only learned policies have a policy file"))?;
        serde_json::to_string_pretty(file).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    fn __repr__(&self) -> String {
        match &self.file {
            Some(f) => format!(
                "Policy(name={:?}, architecture={:?}, parameters={})",
                self.policy.name(),
                f.architecture.name(),
                f.weights.len()
            ),
            None => format!("Policy(name={:?})", self.policy.name()),
        }
    }
}
