//! One environment: the native side of `ftnav.MazeEnv`.

use crate::common::{
    arg_error, check_action, encoder_bound, info_dict, new_env, sim_config, ObsKind,
};
use crate::faults::FaultChoice;
use crate::runner::{EpisodeState, Runner, Settings, StepMode};
use ftnav_sim::record::{Recorder, Recording};
use ftnav_sim::sensor::SensorRig;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use serde::{Deserialize, Serialize};

/// What `step` returns: (observation, reward, terminated, truncated, info).
type StepResult<'py> = (Vec<f64>, f64, bool, bool, Bound<'py, PyDict>);

/// Everything a `Sim` is rebuilt from (its pickled state, as JSON).
#[derive(Serialize, Deserialize)]
struct SimState {
    observation: String,
    step: String,
    faults: (Vec<(String, f64)>, bool),
    maze_seed: Option<u64>,
    config: serde_json::Value,
    record_trace: bool,
    closed: bool,
    episode: EpisodeState,
}

/// One simulated robot in its world, with Gymnasium's reset / step.
#[pyclass(module = "ftnav._ftnav")]
pub struct Sim {
    runner: Runner,
    settings: Settings,
    faults: FaultChoice,
    rig: SensorRig,
    record_trace: bool,
    closed: bool,
    /// Poses at which the sensors were read in this episode (for drawing).
    readings_at: Vec<(f64, f64, f64)>,
}

/// Reads the perception moves of a reset (6 wheel speeds in [−1, 1]) as motor units.
fn perception_arg(values: Option<Vec<f64>>) -> PyResult<[i32; 6]> {
    let Some(v) = values else { return Ok([0; 6]) };
    if v.len() != 6 {
        return Err(arg_error(
            "perception",
            format!(
                "expected 6 wheel speeds (three perception moves, left and right), got {}",
                v.len()
            ),
        ));
    }
    let mut out = [0; 6];
    for (k, pair) in v.chunks_exact(2).enumerate() {
        check_action([pair[0], pair[1]], "perception")?;
        let c = crate::common::command([pair[0], pair[1]]);
        out[2 * k] = c.left;
        out[2 * k + 1] = c.right;
    }
    Ok(out)
}

#[pymethods]
impl Sim {
    /// A new environment. `observation` is `simple` or `fault-aware`; `step` is `wheels`
    /// or `fault-tolerant` (the fault-tolerant policy's whole step); `fault` a fault spec,
    /// or `faults` a list of (scenario, weight) drawn per episode; `maze_seed` fixes the
    /// maze (None: a fresh maze per episode); the configuration comes from a TOML file
    /// (`config_path`) or a JSON text of the same fields (`config_json`); `world` overrides
    /// the world kind.
    #[new]
    #[pyo3(signature = (observation = "simple", fault = "none", maze_seed = None, config_path = None, config_json = None, world = None, record_trace = false, step = "wheels", faults = None, max_steps = None, xi = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        observation: &str,
        fault: &str,
        maze_seed: Option<u64>,
        config_path: Option<&str>,
        config_json: Option<&str>,
        world: Option<&str>,
        record_trace: bool,
        step: &str,
        faults: Option<Vec<(String, f64)>>,
        max_steps: Option<u32>,
        xi: Option<&str>,
    ) -> PyResult<Self> {
        let kind = ObsKind::parse(observation)?;
        let mode = StepMode::parse(step)?;
        if mode == StepMode::FaultTolerant && kind != ObsKind::FaultAware {
            return Err(arg_error(
                "step",
                "the fault-tolerant step observes fault-aware readings: use observation=\"fault-aware\" (ftnav/MazeFaultAware-v0)",
            ));
        }
        let faults = match faults {
            Some(items) => FaultChoice::sampled(&items)?,
            None => FaultChoice::fixed(fault)?,
        };
        let mut cfg = sim_config(config_path, config_json, world, xi)?;
        crate::common::limit_steps(&mut cfg, max_steps)?;
        let rig = SensorRig::new(&cfg.sensors, cfg.robot.radius);
        let encoder_bound = encoder_bound(&cfg);
        let mut env = new_env(cfg)?;
        env.set_recorder(
            record_trace.then(|| Box::new(Recording::new(true, false)) as Box<dyn Recorder>),
        );
        Ok(Sim {
            runner: Runner::new(env),
            settings: Settings {
                kind,
                mode,
                encoder_bound,
                maze_seed,
            },
            faults,
            rig,
            record_trace,
            closed: false,
            readings_at: Vec::new(),
        })
    }

    /// Values per observation.
    #[getter]
    fn observation_size(&self) -> usize {
        self.settings.obs_size()
    }

    /// Values per action (2 wheel speeds, or 8 for the fault-tolerant step).
    #[getter]
    fn action_size(&self) -> usize {
        self.settings.mode.action_size()
    }

    /// The bound of the observation's encoder values (2 with the default motor).
    #[getter]
    fn encoder_bound(&self) -> f64 {
        self.settings.encoder_bound
    }

    /// The simulator seed of the current episode.
    #[getter]
    fn episode_seed(&self) -> u64 {
        self.runner.episode_seed()
    }

    /// The fault scenario of the current episode (its name).
    #[getter]
    fn scenario(&self) -> String {
        self.faults.get(self.runner.scenario()).name.clone()
    }

    /// The fault scenarios the episodes draw from (one when the fault is fixed).
    #[getter]
    fn fault_names(&self) -> Vec<String> {
        self.faults.names()
    }

    /// Policy steps per episode.
    #[getter]
    fn max_steps(&self) -> u32 {
        self.runner.env.config().episode.max_steps
    }

    /// The simulator configuration as JSON.
    fn config_json(&self) -> PyResult<String> {
        serde_json::to_string(self.runner.env.config())
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// Sets the faults of the following episodes.
    fn set_fault(&mut self, fault: &str) -> PyResult<()> {
        self.faults = FaultChoice::fixed(fault)?;
        Ok(())
    }

    /// Sets the faults of the following episodes to a draw from (scenario, weight) pairs.
    fn set_faults(&mut self, faults: Vec<(String, f64)>) -> PyResult<()> {
        self.faults = FaultChoice::sampled(&faults)?;
        Ok(())
    }

    /// Sets the maze of the following episodes (None: a fresh maze per episode).
    #[pyo3(signature = (maze_seed))]
    fn set_maze_seed(&mut self, maze_seed: Option<u64>) {
        self.settings.maze_seed = maze_seed;
    }

    /// Starts the episodes from `seed` (when given) and resets; returns (observation,
    /// info). `perception`: the first three perception moves of a fault-tolerant step
    /// environment (6 wheel speeds; None: standing still).
    #[pyo3(signature = (seed = None, perception = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        perception: Option<Vec<f64>>,
    ) -> PyResult<(Vec<f64>, Bound<'py, PyDict>)> {
        self.check_open("reset")?;
        let perception = perception_arg(perception)?;
        if let Some(s) = seed {
            self.runner.state.seeds = crate::runner::EpisodeSeeds::new(s);
        }
        self.runner
            .reset(&self.settings, &self.faults, perception)
            .map_err(|e| arg_error("reset", e))?;
        self.readings_at.clear();
        self.note_pose();
        Ok((self.obs(), self.info(py)?))
    }

    /// One step with the action's wheel speeds in [−1, 1] (× 50 motor units): (left,
    /// right), or for the fault-tolerant step (movement left, right, then three perception
    /// moves); returns (observation, reward, terminated, truncated, info).
    fn step<'py>(&mut self, py: Python<'py>, action: Vec<f64>) -> PyResult<StepResult<'py>> {
        self.check_open("step")?;
        if !self.runner.started() {
            return Err(PyRuntimeError::new_err(
                "step: the environment has not been reset; call reset() before step()",
            ));
        }
        let n = self.settings.mode.action_size();
        if action.len() != n {
            return Err(arg_error(
                "action",
                format!("expected {n} wheel speeds in [-1, 1], got {}", action.len()),
            ));
        }
        if let Some(v) = action.iter().find(|v| !v.is_finite()) {
            return Err(arg_error(
                "action",
                format!("wheel speeds must be finite numbers in [-1, 1], got {v}"),
            ));
        }
        let s = *self.runner.step(&self.settings, &action);
        self.note_pose();
        Ok((
            self.obs(),
            s.reward,
            s.terminated,
            s.truncated,
            self.info(py)?,
        ))
    }

    /// Ends the environment: later calls of `reset` and `step` raise an error.
    fn close(&mut self) {
        self.closed = true;
    }

    /// What a picture of the current state needs: walls, bounds, robot radius, the pose,
    /// the sensor cones (apex x, y, direction, half angle, reading in metres), the trail
    /// and the poses of the readings.
    fn render_data<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let env = &self.runner.env;
        let world = env.world();
        let walls: Vec<(f64, f64, f64, f64)> = world
            .segments()
            .iter()
            .map(|s| (s.a.x, s.a.y, s.b.x, s.b.y))
            .collect();
        d.set_item("walls", walls)?;
        let b = world.bounds();
        d.set_item("bounds", (b.min.x, b.min.y, b.max.x, b.max.y))?;
        d.set_item("radius", env.config().robot.radius)?;
        let pose = env.state().pose;
        d.set_item("pose", (pose.x, pose.y, pose.theta))?;
        let last = env.last_step();
        let cones: Vec<(f64, f64, f64, f64, f64, bool)> = self
            .rig
            .cones(&pose)
            .iter()
            .zip(last.info.readings)
            .zip(last.observation.working)
            .map(|((c, r), w)| (c.apex().x, c.apex().y, c.direction(), c.half_angle(), r, w))
            .collect();
        d.set_item("cones", cones)?;
        let trail: Vec<(f64, f64)> = env
            .recording()
            .and_then(Recording::trace)
            .map(|t| t.iter().map(|p| (p.x, p.y)).collect())
            .unwrap_or_else(|| self.readings_at.iter().map(|p| (p.0, p.1)).collect());
        d.set_item("trail", trail)?;
        d.set_item("collided", last.terminated)?;
        Ok(d)
    }

    /// The pickled state: the settings, the seed sequence and the current episode's moves
    /// (restored by replaying them).
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let state = SimState {
            observation: self.settings.kind.name().into(),
            step: self.settings.mode.name().into(),
            faults: self.faults.to_args(),
            maze_seed: self.settings.maze_seed,
            config: serde_json::to_value(self.runner.env.config()).map_err(runtime)?,
            record_trace: self.record_trace,
            closed: self.closed,
            episode: self.runner.state.clone(),
        };
        let text = serde_json::to_string(&state).map_err(runtime)?;
        let restore = py.get_type::<Sim>().getattr("_from_state")?;
        Ok((restore, PyTuple::new(py, [text])?))
    }

    /// A `Sim` from its pickled state ([`Sim::__reduce__`]).
    #[staticmethod]
    fn _from_state(state: &str) -> PyResult<Self> {
        let st: SimState = serde_json::from_str(state).map_err(|e| arg_error("state", e))?;
        let config = serde_json::to_string(&st.config).map_err(runtime)?;
        let mut sim = Sim::new(
            &st.observation,
            "none",
            st.maze_seed,
            None,
            Some(&config),
            None,
            st.record_trace,
            &st.step,
            None,
            None,
            None,
        )?;
        sim.faults = FaultChoice::from_args(&st.faults.0, st.faults.1)?;
        sim.closed = st.closed;
        let mut poses = Vec::new();
        sim.runner
            .restore(&sim.settings, &sim.faults, st.episode, None, &mut |s| {
                poses.push((s.info.pose.x, s.info.pose.y, s.info.pose.theta))
            })
            .map_err(|e| arg_error("state", e))?;
        sim.readings_at = poses;
        Ok(sim)
    }
}

fn runtime(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

impl Sim {
    fn check_open(&self, what: &str) -> PyResult<()> {
        if self.closed {
            return Err(PyRuntimeError::new_err(format!(
                "{what}: the environment is closed"
            )));
        }
        Ok(())
    }

    fn obs(&self) -> Vec<f64> {
        let mut v = vec![0.0; self.settings.obs_size()];
        self.runner.write_obs(&self.settings, &mut v);
        v
    }

    fn note_pose(&mut self) {
        let p = self.runner.last().info.pose;
        self.readings_at.push((p.x, p.y, p.theta));
    }

    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.runner.last();
        let fault = &self.faults.get(self.runner.scenario()).name;
        info_dict(py, &s.info, s.observation.working, fault)
    }
}
