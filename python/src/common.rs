//! What the environments share: configuration and fault arguments, observation layouts,
//! the action mapping and the info dict.

use ftnav_learn::policy::fault_tolerant::FaultTolerantPolicy;
use ftnav_learn::policy::simple::{to_wheel, SimplePolicy};
use ftnav_learn::run::{ConfigSource, RunError, SimOverrides};
use ftnav_sim::detect::XiMode;
use ftnav_sim::env::{Env, EnvError, Info, Observation, SimConfig};
use ftnav_sim::names::{by_name, UnknownName};
use ftnav_sim::robot::WheelCommand;
use ftnav_sim::sensor::N_SENSORS;
use ftnav_sim::world::arena::WorldSpec;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::fmt::Display;
use std::path::PathBuf;
use std::str::FromStr;

/// A `ValueError` whose message starts with the argument's name.
pub fn arg_error(arg: &str, message: impl Display) -> PyErr {
    PyValueError::new_err(format!("{arg}: {message}"))
}

/// The seed at `path` below `master`, as the simulator derives its streams
/// (`ftnav_sim::rng::derive_seed`); `ftnav eval` runs episode `i` in maze `m` with
/// `derive_seed(seed, [m, i])`.
#[pyfunction]
pub fn derive_seed(master: u64, path: Vec<u64>) -> u64 {
    ftnav_sim::rng::derive_seed(master, &path)
}

/// The overrides of a run's simulator configuration: a TOML file or a JSON text (the same
/// fields) read over the run's base, the world kind `world` (`maze`, `arena`,
/// `arena-obstacle`, or a map file) and where ξ comes from (`xi`: `oracle` or `detected`;
/// None: as configured).
pub fn sim_overrides(
    config_path: Option<&str>,
    config_json: Option<&str>,
    world: Option<&str>,
    xi: Option<&str>,
) -> PyResult<SimOverrides> {
    let config = match (config_path, config_json) {
        (Some(path), _) => Some(ConfigSource::TomlFile(PathBuf::from(path))),
        (None, Some(json)) => Some(ConfigSource::Json(json.to_string())),
        (None, None) => None,
    };
    Ok(SimOverrides {
        config,
        world: world.map(world_spec).transpose()?,
        xi: xi.map(xi_mode).transpose()?,
        ..SimOverrides::default()
    })
}

/// The simulator configuration of an environment: [`sim_overrides`] over the default
/// (SPEC §5's reward, ξ detected).
pub fn sim_config(
    config_path: Option<&str>,
    config_json: Option<&str>,
    world: Option<&str>,
    xi: Option<&str>,
) -> PyResult<SimConfig> {
    sim_overrides(config_path, config_json, world, xi)?
        .over(SimConfig::default())
        .map_err(run_error)
}

/// A run that cannot be assembled, as a `ValueError` that names the argument it came
/// from (`out` for the checkpoint in the run's folder).
pub fn run_error(e: RunError) -> PyErr {
    match e {
        RunError::Env(EnvError::Map(e)) => arg_error("world", e),
        RunError::Config(_) | RunError::Json(_) | RunError::Env(_) => arg_error("config", e),
        RunError::Train(_) => arg_error("train", e),
        RunError::ReadCheckpoint { .. }
        | RunError::Checkpoint { .. }
        | RunError::OtherSettings { .. } => arg_error("out", e),
    }
}

/// Where the policy's working-sensor flags ξ come from: `oracle` or `detected`; errors
/// name `xi`.
fn xi_mode(name: &str) -> PyResult<XiMode> {
    XiMode::parse(name).ok_or_else(|| {
        arg_error(
            "xi",
            format!(
                "expected 'oracle' (the simulator's truth) or 'detected' (the online fault detector), got {name:?}"
            ),
        )
    })
}

/// Shortens the episodes of `cfg` to `max_steps` policy steps (None: as configured). A
/// limit beyond the configured episode length is refused (the episodes end there), with
/// the configuration key that makes them longer; errors name `max_episode_steps`.
pub fn limit_steps(cfg: &mut SimConfig, max_steps: Option<u32>) -> PyResult<()> {
    let Some(k) = max_steps else { return Ok(()) };
    let configured = cfg.episode.max_steps;
    if k == 0 {
        return Err(arg_error("max_episode_steps", "must be at least 1"));
    }
    if k > configured {
        return Err(arg_error(
            "max_episode_steps",
            format!(
                "{k} is more than the configured episode length ({configured} policy steps); for longer episodes set config={{\"episode\": {{\"max_steps\": {k}}}}}"
            ),
        ));
    }
    cfg.episode.max_steps = k;
    Ok(())
}

/// A world kind by name, or a map file.
pub fn world_spec(kind: &str) -> PyResult<WorldSpec> {
    kind.parse().map_err(|e| arg_error("world", e))
}

/// An environment for `cfg`; errors name `world` (map files) or `config`.
pub fn new_env(cfg: SimConfig) -> PyResult<Env> {
    Env::new(cfg).map_err(|e| match e {
        EnvError::Map(e) => arg_error("world", e),
        e => arg_error("config", e),
    })
}

/// The values of observation `kind` (`simple` or `fault-aware`) in order: (name, lowest,
/// highest, whether it is an encoder value, bounded by ±the environment's
/// `encoder_bound` instead).
#[pyfunction]
pub fn observation_fields(kind: &str) -> PyResult<Vec<(&'static str, f64, f64, bool)>> {
    let fields = ObsKind::parse(kind)?.fields();
    let n = fields.len();
    Ok(fields
        .iter()
        .enumerate()
        .map(|(i, &(name, lo, hi))| (name, lo, hi, i >= n - 2))
        .collect())
}

/// Which observation a Gymnasium environment gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObsKind {
    /// The simple policy's 8 inputs: o1..3, ∇o1..3, vl/50, vr/50.
    Simple,
    /// The fault-tolerant policy's 13 values of a reading: ξ1..3, o1..3, ∇o1..3, sin θ,
    /// cos θ, vl/50, vr/50.
    FaultAware,
}

impl ObsKind {
    /// Both kinds, in declaration order.
    pub const ALL: [ObsKind; 2] = [ObsKind::Simple, ObsKind::FaultAware];

    /// Their names, in [`ObsKind::ALL`] order.
    pub const NAMES: [&'static str; 2] = ["simple", "fault-aware"];

    /// Parses `simple` or `fault-aware`; errors name `observation`.
    pub fn parse(name: &str) -> PyResult<Self> {
        name.parse().map_err(|e| arg_error("observation", e))
    }

    /// The name [`ObsKind::parse`] reads.
    pub fn name(self) -> &'static str {
        ObsKind::NAMES[self as usize]
    }

    /// Values per observation.
    pub fn size(self) -> usize {
        self.fields().len()
    }

    /// The observation's values in order: name, lowest and highest value. The two encoder
    /// values (the last two) are bounded by ±[`encoder_bound`] instead, given as ±1 here.
    pub fn fields(self) -> &'static [(&'static str, f64, f64)] {
        const READINGS: [(&str, f64, f64); 6] = [
            ("o_right", 0.0, 1.0),
            ("o_front", 0.0, 1.0),
            ("o_left", 0.0, 1.0),
            ("do_right", -1.0, 1.0),
            ("do_front", -1.0, 1.0),
            ("do_left", -1.0, 1.0),
        ];
        const SIMPLE: [(&str, f64, f64); 8] = [
            READINGS[0],
            READINGS[1],
            READINGS[2],
            READINGS[3],
            READINGS[4],
            READINGS[5],
            ("v_left", -1.0, 1.0),
            ("v_right", -1.0, 1.0),
        ];
        const FAULT_AWARE: [(&str, f64, f64); 13] = [
            ("xi_right", 0.0, 1.0),
            ("xi_front", 0.0, 1.0),
            ("xi_left", 0.0, 1.0),
            READINGS[0],
            READINGS[1],
            READINGS[2],
            READINGS[3],
            READINGS[4],
            READINGS[5],
            ("sin_heading", -1.0, 1.0),
            ("cos_heading", -1.0, 1.0),
            ("v_left", -1.0, 1.0),
            ("v_right", -1.0, 1.0),
        ];
        match self {
            ObsKind::Simple => &SIMPLE,
            ObsKind::FaultAware => &FAULT_AWARE,
        }
    }

    /// Writes the observation's values into `out` (length [`ObsKind::size`]); the two
    /// encoder values are clipped to ±`encoder_bound` (see [`encoder_bound`]).
    pub fn write(self, obs: &Observation, encoder_bound: f64, out: &mut [f64]) {
        match self {
            ObsKind::Simple => out.copy_from_slice(&SimplePolicy::input(obs)),
            ObsKind::FaultAware => out.copy_from_slice(&FaultTolerantPolicy::reading_values(obs)),
        }
        let n = out.len();
        for v in &mut out[n - 2..] {
            *v = v.clamp(-encoder_bound, encoder_bound);
        }
    }

    /// The observation's values.
    pub fn values(self, obs: &Observation, encoder_bound: f64) -> Vec<f64> {
        let mut v = vec![0.0; self.size()];
        self.write(obs, encoder_bound, &mut v);
        v
    }
}

impl FromStr for ObsKind {
    type Err = UnknownName;

    /// The kind of a name in [`ObsKind::NAMES`].
    fn from_str(name: &str) -> Result<Self, UnknownName> {
        by_name("observation", &ObsKind::NAMES, &ObsKind::ALL, name)
    }
}

/// The bound of the encoder values of an observation: twice the largest command, in units
/// of the policies' 50. Motor-fault gains are at most 1, so only the Gaussian motion noise
/// can push a measured speed past the command, and twice the command is more than 20 of its
/// standard deviations: the clip keeps the documented `Box` bounds true without changing
/// any observation one will meet.
pub fn encoder_bound(cfg: &SimConfig) -> f64 {
    2.0 * f64::from(cfg.robot.max_command) / ftnav_learn::policy::simple::MAX_COMMAND
}

/// The action mapping: each component a ∈ [−1, 1] becomes `round(clamp(50 a, −50, 50))`
/// motor units (the simple policy's output mapping).
pub fn command(action: [f64; 2]) -> WheelCommand {
    WheelCommand::new(to_wheel(action[0]), to_wheel(action[1]))
}

/// Checks that an action's components are finite.
pub fn check_action(action: [f64; 2], arg: &str) -> PyResult<()> {
    if action.iter().all(|a| a.is_finite()) {
        Ok(())
    } else {
        Err(arg_error(
            arg,
            format!("wheel speeds must be finite numbers in [-1, 1], got {action:?}"),
        ))
    }
}

/// The `info` dict of one step.
pub fn info_dict<'py>(
    py: Python<'py>,
    info: &Info,
    working: [bool; N_SENSORS],
    fault: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("fault", fault)?;
    d.set_item("pose", (info.pose.x, info.pose.y, info.pose.theta))?;
    d.set_item("distance", info.distance)?;
    d.set_item("coverage_cells", info.coverage_cells)?;
    d.set_item("working", (working[0], working[1], working[2]))?;
    let [a, b, c] = info.detected;
    d.set_item("detected", (a, b, c))?;
    let [a, b, c] = info.true_working;
    d.set_item("true_working", (a, b, c))?;
    d.set_item("step", info.step)?;
    d.set_item("elapsed", info.elapsed)?;
    d.set_item(
        "readings",
        (info.readings[0], info.readings[1], info.readings[2]),
    )?;
    d.set_item(
        "true_ranges",
        (
            info.true_ranges[0],
            info.true_ranges[1],
            info.true_ranges[2],
        ),
    )?;
    d.set_item("collided", info.collided)?;
    Ok(d)
}
