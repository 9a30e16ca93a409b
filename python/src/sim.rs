//! One environment: the native side of `ftnav.MazeEnv`.

use crate::common::{
    check_action, command, encoder_bound, fault_spec, info_dict, new_env, sim_config, EpisodeSeeds,
    ObsKind,
};
use ftnav_sim::env::{Env, ResetOptions, Step};
use ftnav_sim::faults::FaultSpec;
use ftnav_sim::sensor::SensorRig;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// What `step` returns: (observation, reward, terminated, truncated, info).
type StepResult<'py> = (Vec<f64>, f64, bool, bool, Bound<'py, PyDict>);

/// One simulated robot in its world, with Gymnasium's reset / step.
#[pyclass(module = "ftnav._ftnav")]
pub struct Sim {
    env: Env,
    kind: ObsKind,
    encoder_bound: f64,
    fault: FaultSpec,
    maze_seed: Option<u64>,
    seeds: EpisodeSeeds,
    episode_seed: u64,
    rig: SensorRig,
    /// Poses at which the sensors were read in this episode (for drawing).
    readings_at: Vec<(f64, f64, f64)>,
}

#[pymethods]
impl Sim {
    /// A new environment. `observation` is `simple` or `fault-aware`; `fault` a fault spec;
    /// `maze_seed` fixes the maze (None: a fresh maze per episode); the configuration comes
    /// from a TOML file (`config_path`) or a JSON text of the same fields (`config_json`);
    /// `world` overrides the world kind.
    #[new]
    #[pyo3(signature = (observation = "simple", fault = "none", maze_seed = None, config_path = None, config_json = None, world = None, record_trace = false))]
    fn new(
        observation: &str,
        fault: &str,
        maze_seed: Option<u64>,
        config_path: Option<&str>,
        config_json: Option<&str>,
        world: Option<&str>,
        record_trace: bool,
    ) -> PyResult<Self> {
        let kind = ObsKind::parse(observation)?;
        let fault = fault_spec(fault)?;
        let cfg = sim_config(config_path, config_json, world)?;
        let rig = SensorRig::new(&cfg.sensors, cfg.robot.radius);
        let encoder_bound = encoder_bound(&cfg);
        let mut env = new_env(cfg)?;
        env.set_record_trace(record_trace);
        Ok(Sim {
            env,
            kind,
            encoder_bound,
            fault,
            maze_seed,
            seeds: EpisodeSeeds::new(0),
            episode_seed: 0,
            rig,
            readings_at: Vec::new(),
        })
    }

    /// Values per observation.
    #[getter]
    fn observation_size(&self) -> usize {
        self.kind.size()
    }

    /// The bound of the observation's encoder values (2 with the default motor).
    #[getter]
    fn encoder_bound(&self) -> f64 {
        self.encoder_bound
    }

    /// The simulator seed of the current episode.
    #[getter]
    fn episode_seed(&self) -> u64 {
        self.episode_seed
    }

    /// Policy steps per episode.
    #[getter]
    fn max_steps(&self) -> u32 {
        self.env.config().episode.max_steps
    }

    /// The simulator configuration as JSON.
    fn config_json(&self) -> PyResult<String> {
        serde_json::to_string(self.env.config())
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
    }

    /// Sets the faults of the following episodes.
    fn set_fault(&mut self, fault: &str) -> PyResult<()> {
        self.fault = fault_spec(fault)?;
        Ok(())
    }

    /// Sets the maze of the following episodes (None: a fresh maze per episode).
    #[pyo3(signature = (maze_seed))]
    fn set_maze_seed(&mut self, maze_seed: Option<u64>) {
        self.maze_seed = maze_seed;
    }

    /// Starts the episodes from `seed` (when given) and resets; returns (observation, info).
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Vec<f64>, Bound<'py, PyDict>)> {
        if let Some(s) = seed {
            self.seeds = EpisodeSeeds::new(s);
        }
        self.episode_seed = self.seeds.next_seed();
        let opts = ResetOptions {
            seed: self.episode_seed,
            maze_seed: self.maze_seed,
            start: None,
            faults: self.fault.clone(),
        };
        let obs = self
            .env
            .reset_with(&opts)
            .map_err(|e| crate::common::arg_error("reset", e))?;
        let p = self.env.state().pose;
        self.readings_at.clear();
        self.readings_at.push((p.x, p.y, p.theta));
        let step = *self.env.last_step();
        Ok((
            self.kind.values(&obs, self.encoder_bound),
            self.info(py, &step)?,
        ))
    }

    /// One policy step with wheel speeds (left, right) in [−1, 1] (× 50 motor units);
    /// returns (observation, reward, terminated, truncated, info).
    fn step<'py>(&mut self, py: Python<'py>, left: f64, right: f64) -> PyResult<StepResult<'py>> {
        check_action([left, right], "action")?;
        let s = self.env.step(command([left, right]));
        let p = s.info.pose;
        self.readings_at.push((p.x, p.y, p.theta));
        Ok((
            self.kind.values(&s.observation, self.encoder_bound),
            s.reward,
            s.terminated,
            s.truncated,
            self.info(py, &s)?,
        ))
    }

    /// What a picture of the current state needs: walls, bounds, robot radius, the pose,
    /// the sensor cones (apex x, y, direction, half angle, reading in metres), the trail
    /// and the poses of the readings.
    fn render_data<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let world = self.env.world();
        let walls: Vec<(f64, f64, f64, f64)> = world
            .segments()
            .iter()
            .map(|s| (s.a.x, s.a.y, s.b.x, s.b.y))
            .collect();
        d.set_item("walls", walls)?;
        let b = world.bounds();
        d.set_item("bounds", (b.min.x, b.min.y, b.max.x, b.max.y))?;
        d.set_item("radius", self.env.config().robot.radius)?;
        let pose = self.env.state().pose;
        d.set_item("pose", (pose.x, pose.y, pose.theta))?;
        let readings = self.env.last_step().info.readings;
        let working = self.env.true_working();
        let cones: Vec<(f64, f64, f64, f64, f64, bool)> = self
            .rig
            .cones(&pose)
            .iter()
            .zip(readings)
            .zip(working)
            .map(|((c, r), w)| (c.apex().x, c.apex().y, c.direction(), c.half_angle(), r, w))
            .collect();
        d.set_item("cones", cones)?;
        let trail: Vec<(f64, f64)> = self
            .env
            .trace()
            .map(|t| t.iter().map(|p| (p.x, p.y)).collect())
            .unwrap_or_else(|| self.readings_at.iter().map(|p| (p.0, p.1)).collect());
        d.set_item("trail", trail)?;
        d.set_item("collided", self.env.last_step().terminated)?;
        Ok(d)
    }
}

impl Sim {
    fn info<'py>(&self, py: Python<'py>, s: &Step) -> PyResult<Bound<'py, PyDict>> {
        info_dict(py, &s.info, s.observation.working)
    }
}
