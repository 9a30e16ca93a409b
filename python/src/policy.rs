//! Policies from Python: the built-in and shipped ones, policy files, and networks from
//! flat weights.

use crate::common::arg_error;
use crate::runner::FT_OBS;
use ftnav_learn::policy::braitenberg::Braitenberg;
use ftnav_learn::policy::fault_tolerant::{FaultTolerantPolicy, STATE};
use ftnav_learn::policy::file::{Architecture, PolicyFile, POLICY_FORMAT, POLICY_FORMAT_VERSION};
use ftnav_learn::policy::reactive::Reactive;
use ftnav_learn::policy::simple::MAX_COMMAND;
use ftnav_learn::policy::{Named, Policy};
use ftnav_sim::env::Observation;
use ftnav_sim::sensor::N_SENSORS;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyBytes, PyDict, PyTuple};
use serde::{Deserialize, Serialize};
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
    /// The name it was loaded by (built-in and shipped policies), for pickling.
    source: Option<String>,
    /// The fault-tolerant networks acting on fault-tolerant step observations, with one
    /// fused state per row of the last batch (row 0 for a single observation).
    ft: Option<FtActor>,
}

/// A fault-tolerant policy acting in Python: its networks and the fused state of each row.
struct FtActor {
    net: FaultTolerantPolicy,
    states: Vec<[f64; STATE]>,
}

impl FtActor {
    fn new(weights: &[f64]) -> Self {
        FtActor {
            net: FaultTolerantPolicy::new(weights.into()),
            states: vec![[0.0; STATE]],
        }
    }

    /// The state of row `i` (rows beyond the last batch start from zeros).
    fn load(&mut self, i: usize) {
        if self.states.len() <= i {
            self.states.resize(i + 1, [0.0; STATE]);
        }
        self.net.set_state(self.states[i]);
    }

    /// The perception moves of row `i` (motor units), from its state.
    fn perception(&mut self, i: usize) -> [i32; 6] {
        self.load(i);
        let c = self.net.perception_commands();
        [
            c[0].left, c[0].right, c[1].left, c[1].right, c[2].left, c[2].right,
        ]
    }

    /// Row `i`'s whole step for three readings: the movement, then the next perception
    /// moves (motor units).
    fn act(&mut self, i: usize, readings: &[f64; FT_OBS]) -> [i32; 8] {
        self.load(i);
        self.net.fuse_values(readings);
        self.states[i] = *self.net.state();
        let m = self.net.movement_command();
        let p = self.net.perception_commands();
        [
            m.left, m.right, p[0].left, p[0].right, p[1].left, p[1].right, p[2].left, p[2].right,
        ]
    }
}

/// The pickled state of a [`PyPolicy`].
#[derive(Serialize, Deserialize)]
struct PolicyState {
    source: Option<String>,
    file: Option<String>,
    states: Vec<[f64; STATE]>,
}

impl PyPolicy {
    /// A policy object; `source` the name it was loaded by.
    fn build(policy: Box<dyn Policy>, file: Option<PolicyFile>, source: Option<&str>) -> Self {
        let ft = file
            .as_ref()
            .filter(|f| f.architecture == Architecture::FaultTolerant)
            .map(|f| FtActor::new(&f.weights));
        PyPolicy {
            policy,
            file,
            source: source.map(str::to_string),
            ft,
        }
    }

    /// The pickled state: the name or policy file, and the fault-tolerant fused states.
    pub fn state_json(&self) -> PyResult<String> {
        let file = match (&self.source, &self.file) {
            (Some(_), _) | (None, None) => None,
            (None, Some(f)) => Some(serde_json::to_string(f).map_err(runtime)?),
        };
        let state = PolicyState {
            source: self.source.clone(),
            file,
            states: self
                .ft
                .as_ref()
                .map(|f| f.states.clone())
                .unwrap_or_default(),
        };
        serde_json::to_string(&state).map_err(runtime)
    }

    /// The policy of a pickled state ([`PyPolicy::state_json`]).
    pub fn from_state_json(text: &str) -> PyResult<Self> {
        let st: PolicyState = serde_json::from_str(text).map_err(|e| arg_error("state", e))?;
        let mut p = match (&st.source, &st.file) {
            (Some(name), _) => resolve(name)?,
            (None, Some(f)) => {
                let file = PolicyFile::from_json(f, "pickled policy")
                    .map_err(|e| arg_error("state", e))?;
                PyPolicy::from_file(file, None)
            }
            (None, None) => return Err(arg_error("state", "neither a name nor a policy file")),
        };
        if let Some(ft) = &mut p.ft {
            if !st.states.is_empty() {
                ft.states = st.states;
            }
        }
        Ok(p)
    }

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
        PyPolicy::build(policy, Some(file), name)
    }
}

/// Resolves a policy name or a policy file path.
pub fn resolve(name: &str) -> PyResult<PyPolicy> {
    match name {
        "braitenberg" => {
            return Ok(PyPolicy::build(
                Box::new(Braitenberg::default()),
                None,
                Some(name),
            ))
        }
        "reactive" => {
            return Ok(PyPolicy::build(
                Box::new(Reactive::default()),
                None,
                Some(name),
            ))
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
            working: [true; N_SENSORS],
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

    /// Forgets per-episode state (call after every reset; for the fault-tolerant policy
    /// the fused state of every row).
    ///
    /// `rows` (a list of row indices) forgets only those rows' states, for the
    /// environments of a batch that started a new episode.
    #[pyo3(signature = (rows = None))]
    fn reset(&mut self, rows: Option<Vec<usize>>) {
        match (rows, &mut self.ft) {
            (None, ft) => {
                self.policy.reset();
                if let Some(ft) = ft {
                    ft.states = vec![[0.0; STATE]];
                }
            }
            (Some(rows), Some(ft)) => {
                for i in rows {
                    if let Some(s) = ft.states.get_mut(i) {
                        *s = [0.0; STATE];
                    }
                }
            }
            (Some(_), None) => {}
        }
    }

    /// The wheel command (left, right) in motor units for one observation of
    /// `ftnav/Maze-v0` (8 values) or `ftnav/MazeFaultAware-v0` (13 values).
    fn command(&mut self, obs: &Bound<'_, PyAny>) -> PyResult<(i32, i32)> {
        let values = vector_arg(obs, "obs")?;
        let c = self.command_for(&values)?;
        Ok((c[0], c[1]))
    }

    /// The action for an observation, in the environments' units (motor units / 50):
    /// `env.step(policy.act(obs))` drives as `ftnav eval` does.
    ///
    /// `obs` is one observation (a tuple is returned) or a batch `(N, D)` (an `(N, A)`
    /// numpy array is returned, computed in Rust). D is 8 or 13 (an action of 2 wheel
    /// speeds), or 39 for the fault-tolerant policy on the fault-tolerant step's readings
    /// (an action of 8: the movement, then the next step's perception moves; row i keeps
    /// its own fused state).
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        obs: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if let Some((n, d, values)) = batch_arg(py, obs, "obs")? {
            let mut out = Vec::with_capacity(n * 8);
            for (i, row) in values.chunks_exact(d).enumerate() {
                let c = self.command_row(i, row)?;
                out.extend(c.iter().map(|&v| f64::from(v) / MAX_COMMAND));
            }
            let a = out
                .len()
                .checked_div(n)
                .unwrap_or_else(|| self.action_size(d));
            return ndarray(py, &out, n, a);
        }
        let values = vector_arg(obs, "obs")?;
        let c = self.command_row(0, &values)?;
        let t: Vec<f64> = c.iter().map(|&v| f64::from(v) / MAX_COMMAND).collect();
        Ok(PyTuple::new(py, t)?.into_any())
    }

    /// The first perception moves of an episode of the fault-tolerant step (6 wheel speeds
    /// in [−1, 1], from the fused state; give them to `reset(options={"perception": ...})`),
    /// for row 0, or for `rows` rows as an `(rows, 6)` array.
    #[pyo3(signature = (rows = None))]
    fn perception<'py>(
        &mut self,
        py: Python<'py>,
        rows: Option<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let ft = self.ft.as_mut().ok_or_else(|| {
            arg_error(
                "policy",
                "only the fault-tolerant policies make perception moves",
            )
        })?;
        let scale = |c: [i32; 6]| c.map(|v| f64::from(v) / MAX_COMMAND);
        match rows {
            None => Ok(PyTuple::new(py, scale(ft.perception(0)))?.into_any()),
            Some(n) => {
                let out: Vec<f64> = (0..n).flat_map(|i| scale(ft.perception(i))).collect();
                ndarray(py, &out, n, 6)
            }
        }
    }

    /// The policy file (JSON text) of a learned policy.
    fn to_json(&self) -> PyResult<String> {
        let file = self
            .file
            .as_ref()
            .ok_or_else(|| arg_error("policy", "only learned policies have a policy file"))?;
        serde_json::to_string_pretty(file).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// Pickles as its name or policy file and its per-episode state.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let restore = py.get_type::<PyPolicy>().getattr("_from_state")?;
        Ok((restore, PyTuple::new(py, [self.state_json()?])?))
    }

    /// A policy from its pickled state.
    #[staticmethod]
    fn _from_state(state: &str) -> PyResult<Self> {
        PyPolicy::from_state_json(state)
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

impl PyPolicy {
    /// Values per action for observations of `d` values.
    fn action_size(&self, d: usize) -> usize {
        if d == FT_OBS {
            8
        } else {
            2
        }
    }

    /// The wheel command of a 8- or 13-value observation.
    fn command_for(&mut self, values: &[f64]) -> PyResult<[i32; 2]> {
        if self.ft.is_some() {
            return Err(arg_error(
                "obs",
                format!(
                    "the fault-tolerant policy makes its own perception moves: it acts on the {FT_OBS} values of the fault-tolerant step (gymnasium.make(\"ftnav/MazeFaultAware-v0\", step=\"fault-tolerant\")), or inside a vector env (policy=), or in ftnav.evaluate"
                ),
            ));
        }
        let o = observation(values)?;
        let c = self.policy.act(&o);
        Ok([c.left, c.right])
    }

    /// Row `i`'s command: 2 motor values, or 8 for a fault-tolerant step observation.
    fn command_row(&mut self, i: usize, values: &[f64]) -> PyResult<Vec<i32>> {
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(arg_error(
                "obs",
                format!("every value must be a finite number, got {v}"),
            ));
        }
        match (&mut self.ft, values.len()) {
            (Some(ft), FT_OBS) => {
                let x: &[f64; FT_OBS] = values.try_into().expect("length checked");
                Ok(ft.act(i, x).to_vec())
            }
            (None, FT_OBS) => Err(arg_error(
                "obs",
                format!("{FT_OBS} values are the fault-tolerant step's readings; only a fault-tolerant policy acts on them"),
            )),
            _ => Ok(self.command_for(values)?.to_vec()),
        }
    }
}

fn runtime(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// One observation as numbers; errors name `arg`.
fn vector_arg(obs: &Bound<'_, PyAny>, arg: &str) -> PyResult<Vec<f64>> {
    obs.extract::<Vec<f64>>().map_err(|_| {
        arg_error(
            arg,
            format!(
                "expected a sequence of numbers (one observation) or an (N, D) array, got {}",
                obs.get_type()
                    .name()
                    .map_or_else(|_| "?".to_string(), |n| n.to_string())
            ),
        )
    })
}

/// A 2-D array argument as (rows, columns, row-major values); None when `obs` is not 2-D.
fn batch_arg(
    py: Python<'_>,
    obs: &Bound<'_, PyAny>,
    arg: &str,
) -> PyResult<Option<(usize, usize, Vec<f64>)>> {
    let ndim: usize = match obs.getattr("ndim") {
        Ok(n) => n.extract().unwrap_or(0),
        Err(_) => return Ok(None),
    };
    if ndim != 2 {
        if ndim > 2 {
            return Err(arg_error(
                arg,
                format!("expected one observation or an (N, D) batch, got {ndim} dimensions"),
            ));
        }
        return Ok(None);
    }
    let np = py.import("numpy")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    let arr = np
        .call_method("ascontiguousarray", (obs,), Some(&kwargs))
        .map_err(|e| arg_error(arg, format!("cannot be read as float64 numbers: {e}")))?;
    let (n, d): (usize, usize) = arr.getattr("shape")?.extract()?;
    let bytes = arr.call_method0("tobytes")?;
    let bytes = bytes
        .cast::<PyBytes>()
        .map_err(|e| arg_error(arg, e.to_string()))?;
    let values = bytes
        .as_bytes()
        .chunks_exact(8)
        .map(|c| f64::from_ne_bytes(c.try_into().expect("8 bytes")))
        .collect();
    Ok(Some((n, d, values)))
}

/// An `(n, a)` float64 numpy array of `values`.
fn ndarray<'py>(
    py: Python<'py>,
    values: &[f64],
    n: usize,
    a: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let buf = PyByteArray::new_with(py, values.len() * 8, |b| {
        for (chunk, v) in b.chunks_exact_mut(8).zip(values) {
            chunk.copy_from_slice(&v.to_ne_bytes());
        }
        Ok(())
    })?;
    let np = py.import("numpy")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    np.call_method("frombuffer", (buf,), Some(&kwargs))?
        .call_method1("reshape", (n, a))
}
