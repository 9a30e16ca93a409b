//! A batch of environments stepped in parallel in Rust with the GIL released: the native
//! side of `ftnav.MazeVectorEnv`.
//!
//! Autoreset follows Gymnasium's next-step mode: the step after an episode ended resets
//! that environment (its action is ignored) and returns the first observation of the new
//! episode with reward 0 and both flags false.

use crate::common::{
    arg_error, command, encoder_bound, fault_spec, new_env, sim_config, EpisodeSeeds, ObsKind,
};
use ftnav_sim::env::{Env, ResetOptions, Step};
use ftnav_sim::faults::FaultSpec;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyDict};
use rayon::prelude::*;

/// Values of one environment's step, gathered into the batch arrays afterwards.
#[derive(Clone, Copy, Debug, Default)]
struct Out {
    obs: [f64; 13],
    reward: f64,
    terminated: bool,
    truncated: bool,
    pose: [f64; 3],
    distance: f64,
    coverage_cells: u32,
    working: [bool; 3],
    step: u32,
    episode_seed: u64,
}

struct Slot {
    env: Env,
    seeds: EpisodeSeeds,
    fault: FaultSpec,
    needs_reset: bool,
    episode_seed: u64,
    out: Out,
    error: Option<String>,
}

impl Slot {
    fn record(&mut self, kind: ObsKind, bound: f64, s: &Step) {
        let o = &mut self.out;
        kind.write(&s.observation, bound, &mut o.obs[..kind.size()]);
        o.reward = s.reward;
        o.terminated = s.terminated;
        o.truncated = s.truncated;
        o.pose = [s.info.pose.x, s.info.pose.y, s.info.pose.theta];
        o.distance = s.info.distance;
        o.coverage_cells = s.info.coverage_cells;
        o.working = s.observation.working;
        o.step = s.info.step;
        o.episode_seed = self.episode_seed;
    }

    fn reset(&mut self, kind: ObsKind, bound: f64, maze_seed: Option<u64>) {
        self.episode_seed = self.seeds.next_seed();
        let opts = ResetOptions {
            seed: self.episode_seed,
            maze_seed,
            start: None,
            faults: self.fault.clone(),
        };
        match self.env.reset_with(&opts) {
            Ok(_) => {
                self.needs_reset = false;
                let s = *self.env.last_step();
                self.record(kind, bound, &s);
            }
            Err(e) => self.error = Some(e.to_string()),
        }
    }

    fn step(&mut self, kind: ObsKind, bound: f64, maze_seed: Option<u64>, action: [f64; 2]) {
        if self.needs_reset {
            self.reset(kind, bound, maze_seed);
            return;
        }
        let s = self.env.step(command(action));
        self.needs_reset = s.done();
        self.record(kind, bound, &s);
    }
}

/// N environments with one configuration, stepped together.
#[pyclass(module = "ftnav._ftnav")]
pub struct VecSim {
    slots: Vec<Slot>,
    kind: ObsKind,
    encoder_bound: f64,
    maze_seed: Option<u64>,
    pool: Option<rayon::ThreadPool>,
    out: Batch,
}

/// The batch outputs of the last reset or step, one contiguous array per output.
#[derive(Default)]
struct Batch {
    obs: Vec<f64>,
    reward: Vec<f64>,
    terminated: Vec<u8>,
    truncated: Vec<u8>,
    pose: Vec<f64>,
    distance: Vec<f64>,
    coverage_cells: Vec<f64>,
    step: Vec<f64>,
    working: Vec<u8>,
    episode_seed: Vec<u64>,
}

impl Batch {
    /// Gathers every slot's output in one pass over the slots.
    fn gather(&mut self, slots: &[Slot], dim: usize) {
        let b = self;
        for v in [&mut b.obs, &mut b.reward, &mut b.pose, &mut b.distance] {
            v.clear();
        }
        b.coverage_cells.clear();
        b.step.clear();
        b.terminated.clear();
        b.truncated.clear();
        b.working.clear();
        b.episode_seed.clear();
        for slot in slots {
            let o = &slot.out;
            b.obs.extend_from_slice(&o.obs[..dim]);
            b.reward.push(o.reward);
            b.terminated.push(u8::from(o.terminated));
            b.truncated.push(u8::from(o.truncated));
            b.pose.extend_from_slice(&o.pose);
            b.distance.push(o.distance);
            b.coverage_cells.push(f64::from(o.coverage_cells));
            b.step.push(f64::from(o.step));
            b.working.extend(o.working.map(u8::from));
            b.episode_seed.push(o.episode_seed);
        }
    }
}

fn f64_bytes<'py>(py: Python<'py>, values: &[f64]) -> PyResult<Bound<'py, PyByteArray>> {
    PyByteArray::new_with(py, values.len() * 8, |buf| {
        for (chunk, v) in buf.chunks_exact_mut(8).zip(values) {
            chunk.copy_from_slice(&v.to_ne_bytes());
        }
        Ok(())
    })
}

fn u64_bytes<'py>(py: Python<'py>, values: &[u64]) -> PyResult<Bound<'py, PyByteArray>> {
    PyByteArray::new_with(py, values.len() * 8, |buf| {
        for (chunk, v) in buf.chunks_exact_mut(8).zip(values) {
            chunk.copy_from_slice(&v.to_ne_bytes());
        }
        Ok(())
    })
}

#[pymethods]
impl VecSim {
    /// `num_envs` environments. `faults` holds one fault spec for all or one per
    /// environment; `num_threads` workers step them (None: one per core; 1: no threads).
    #[new]
    #[pyo3(signature = (num_envs, observation = "simple", faults = vec!["none".to_string()], maze_seed = None, config_path = None, config_json = None, world = None, num_threads = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        observation: &str,
        faults: Vec<String>,
        maze_seed: Option<u64>,
        config_path: Option<&str>,
        config_json: Option<&str>,
        world: Option<&str>,
        num_threads: Option<usize>,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(arg_error("num_envs", "must be at least 1"));
        }
        let kind = ObsKind::parse(observation)?;
        let specs = fault_list(&faults, num_envs)?;
        let cfg = sim_config(config_path, config_json, world)?;
        let encoder_bound = encoder_bound(&cfg);
        let proto = new_env(cfg)?;
        let slots = specs
            .into_iter()
            .map(|fault| Slot {
                env: proto.clone(),
                seeds: EpisodeSeeds::new(0),
                fault,
                needs_reset: true,
                episode_seed: 0,
                out: Out::default(),
                error: None,
            })
            .collect();
        let pool = match num_threads {
            Some(0) => return Err(arg_error("num_threads", "must be at least 1")),
            Some(1) => None,
            n => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n.unwrap_or(0))
                    .build()
                    .map_err(|e| PyRuntimeError::new_err(format!("cannot start threads: {e}")))?,
            ),
        };
        Ok(VecSim {
            slots,
            kind,
            encoder_bound,
            maze_seed,
            pool,
            out: Batch::default(),
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.slots.len()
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

    /// Worker threads stepping the batch.
    #[getter]
    fn num_threads(&self) -> usize {
        self.pool
            .as_ref()
            .map_or(1, rayon::ThreadPool::current_num_threads)
    }

    /// Sets the faults of the following episodes (one spec for all, or one per env).
    fn set_faults(&mut self, faults: Vec<String>) -> PyResult<()> {
        let specs = fault_list(&faults, self.slots.len())?;
        for (slot, spec) in self.slots.iter_mut().zip(specs) {
            slot.fault = spec;
        }
        Ok(())
    }

    /// Sets the maze of the following episodes (None: a fresh maze per episode).
    #[pyo3(signature = (maze_seed))]
    fn set_maze_seed(&mut self, maze_seed: Option<u64>) {
        self.maze_seed = maze_seed;
    }

    /// Resets every environment; `seeds` gives each one's new seed base (None: continue its
    /// seed sequence). Returns the batch arrays as in [`VecSim::step`].
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<Option<u64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        if seeds.len() != self.slots.len() {
            return Err(arg_error(
                "seed",
                format!(
                    "expected {} seeds (one per environment), got {}",
                    self.slots.len(),
                    seeds.len()
                ),
            ));
        }
        for (slot, seed) in self.slots.iter_mut().zip(&seeds) {
            if let Some(s) = seed {
                slot.seeds = EpisodeSeeds::new(*s);
            }
        }
        let (kind, bound, maze_seed) = (self.kind, self.encoder_bound, self.maze_seed);
        let slots = &mut self.slots;
        let pool = &self.pool;
        py.detach(|| run_all(pool, slots, |slot| slot.reset(kind, bound, maze_seed)));
        self.batch(py)
    }

    /// Steps every environment with `actions`: N × 2 float64 wheel speeds in [−1, 1]
    /// (row-major bytes, left then right). Returns a dict of bytearrays: `obs` (N × D
    /// float64), `reward` (float64), `terminated`, `truncated` (uint8), `pose` (N × 3
    /// float64), `distance` (float64), `coverage_cells`, `step` (float64), `working`
    /// (N × 3 uint8), `episode_seed` (uint64).
    fn step<'py>(&mut self, py: Python<'py>, actions: &[u8]) -> PyResult<Bound<'py, PyDict>> {
        let n = self.slots.len();
        if actions.len() != n * 16 {
            return Err(arg_error(
                "actions",
                format!(
                    "expected {n} × 2 float64 values ({} bytes), got {} bytes",
                    n * 16,
                    actions.len()
                ),
            ));
        }
        let values: Vec<f64> = actions
            .chunks_exact(8)
            .map(|c| f64::from_ne_bytes(c.try_into().expect("8 bytes")))
            .collect();
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(arg_error(
                "actions",
                format!(
                    "wheel speeds must be finite numbers in [-1, 1]; env {} has {}",
                    k / 2,
                    values[k]
                ),
            ));
        }
        let (kind, bound, maze_seed) = (self.kind, self.encoder_bound, self.maze_seed);
        let slots = &mut self.slots;
        let pool = &self.pool;
        py.detach(|| {
            let work =
                |(slot, a): (&mut Slot, &[f64])| slot.step(kind, bound, maze_seed, [a[0], a[1]]);
            match pool {
                None => slots.iter_mut().zip(values.chunks_exact(2)).for_each(work),
                Some(p) => p.install(|| {
                    slots
                        .par_iter_mut()
                        .zip(values.par_chunks_exact(2))
                        .with_min_len(16)
                        .for_each(work)
                }),
            }
        });
        self.batch(py)
    }
}

fn run_all(
    pool: &Option<rayon::ThreadPool>,
    slots: &mut [Slot],
    f: impl Fn(&mut Slot) + Sync + Send,
) {
    match pool {
        None => slots.iter_mut().for_each(f),
        Some(p) => p.install(|| slots.par_iter_mut().with_min_len(16).for_each(f)),
    }
}

fn fault_list(faults: &[String], n: usize) -> PyResult<Vec<FaultSpec>> {
    match faults.len() {
        1 => Ok(vec![fault_spec(&faults[0])?; n]),
        k if k == n => faults.iter().map(|f| fault_spec(f)).collect(),
        k => Err(arg_error(
            "fault",
            format!("expected one fault spec or {n} (one per environment), got {k}"),
        )),
    }
}

impl VecSim {
    fn batch<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        if let Some((i, e)) = self
            .slots
            .iter_mut()
            .enumerate()
            .find_map(|(i, s)| s.error.take().map(|e| (i, e)))
        {
            return Err(PyRuntimeError::new_err(format!(
                "environment {i} could not reset: {e}"
            )));
        }
        self.out.gather(&self.slots, self.kind.size());
        let b = &self.out;
        let d = PyDict::new(py);
        d.set_item("obs", f64_bytes(py, &b.obs)?)?;
        d.set_item("reward", f64_bytes(py, &b.reward)?)?;
        d.set_item("terminated", PyByteArray::new(py, &b.terminated))?;
        d.set_item("truncated", PyByteArray::new(py, &b.truncated))?;
        d.set_item("pose", f64_bytes(py, &b.pose)?)?;
        d.set_item("distance", f64_bytes(py, &b.distance)?)?;
        d.set_item("coverage_cells", f64_bytes(py, &b.coverage_cells)?)?;
        d.set_item("step", f64_bytes(py, &b.step)?)?;
        d.set_item("working", PyByteArray::new(py, &b.working))?;
        d.set_item("episode_seed", u64_bytes(py, &b.episode_seed)?)?;
        Ok(d)
    }
}
