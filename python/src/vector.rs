//! A batch of environments stepped in parallel in Rust with the GIL released: the native
//! side of `ftnav.MazeVectorEnv`.
//!
//! Autoreset follows Gymnasium's next-step mode: the step after an episode ended resets
//! that environment (its action is ignored) and returns the first observation of the new
//! episode with reward 0 and both flags false. With a policy (`policy=`), the batch is
//! stepped by that policy inside Rust (each environment with its own instance of it).

use crate::batch::{
    action_values, check_size, motor_units, pack, packed_env_bytes, read_actions, Out,
};
use crate::common::{arg_error, encoder_bound, new_env, sim_config, ObsKind};
use crate::faults::FaultChoice;
use crate::policy::PyPolicy;
use crate::runner::{EpisodeSeeds, EpisodeState, Runner, Settings, StepMode};
use ftnav_learn::policy::Policy;
use ftnav_sim::env::Step;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyTuple};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// One environment of the batch.
struct Slot {
    runner: Runner,
    faults: Arc<FaultChoice>,
    policy: Option<Box<dyn Policy>>,
    needs_reset: bool,
}

/// What one environment's last reset or step gave, kept apart from its [`Slot`] so that
/// the batch's outputs lie together in memory (packing them reads them all, array after
/// array).
#[derive(Default)]
struct Report {
    out: Out,
    /// Same-step autoreset: the last step of the episode this step ended.
    final_out: Option<Out>,
    error: Option<String>,
}

impl Slot {
    /// Hints the CPU to load this environment's state (see
    /// [`ftnav_sim::env::Env::prefetch`]): the batch prefetches the next environment while
    /// it steps the current one.
    #[inline]
    fn prefetch(&self) {
        ftnav_prefetch::prefetch(self);
        self.runner.env.prefetch_heap();
        if let Some(p) = &self.policy {
            ftnav_prefetch::prefetch(&**p);
        }
    }

    fn record(&self, s: &Settings, step: &Step, o: &mut Out) {
        self.runner.write_obs(s, &mut o.obs[..s.obs_size()]);
        o.reward = step.reward;
        o.terminated = step.terminated;
        o.truncated = step.truncated;
        o.pose = [step.info.pose.x, step.info.pose.y, step.info.pose.theta];
        o.distance = step.info.distance;
        o.coverage_cells = step.info.coverage_cells;
        o.working = step.observation.working;
        o.step = step.info.step;
        o.episode_seed = self.runner.episode_seed();
        o.scenario = self.runner.scenario() as u32;
    }

    /// Starts the next episode; `perception`: the first perception moves of a
    /// fault-tolerant step (motor units).
    fn reset(&mut self, s: &Settings, perception: [i32; 6], rep: &mut Report) {
        match self.runner.reset(s, &self.faults, perception) {
            Ok(()) => {
                self.needs_reset = false;
                if let Some(p) = &mut self.policy {
                    p.reset();
                }
                let step = *self.runner.last();
                self.record(s, &step, &mut rep.out);
            }
            Err(e) => rep.error = Some(e.to_string()),
        }
    }

    /// One step; with `same_step` an episode that ends is reset in the same step (its last
    /// step kept in `final_out`, the action's perception values starting a fault-tolerant
    /// step's new episode).
    fn step(&mut self, s: &Settings, action: &[f64], same_step: bool, rep: &mut Report) {
        rep.final_out = None;
        if self.needs_reset {
            // At an autoreset of the fault-tolerant step, the action's perception moves
            // (its values 3..8) are the new episode's first ones; its movement is ignored.
            let perception = match s.mode {
                StepMode::FaultTolerant => motor_units(&action[2..8]),
                StepMode::Wheels => [0; 6],
            };
            self.reset(s, perception, rep);
            return;
        }
        let step = match &mut self.policy {
            Some(p) => *self.runner.policy_step(p.as_mut()),
            None => *self.runner.step(s, action),
        };
        self.needs_reset = step.done();
        self.record(s, &step, &mut rep.out);
        if same_step && self.needs_reset {
            let last = rep.out;
            let perception = match s.mode {
                StepMode::FaultTolerant => motor_units(&action[2..8]),
                StepMode::Wheels => [0; 6],
            };
            self.reset(s, perception, rep);
            rep.out.reward = last.reward;
            rep.out.terminated = last.terminated;
            rep.out.truncated = last.truncated;
            rep.final_out = Some(last);
        }
    }
}

/// N environments with one configuration, stepped together.
#[pyclass(module = "ftnav._ftnav")]
pub struct VecSim {
    slots: Vec<Slot>,
    /// Each environment's last outputs (in the order of `slots`).
    reports: Vec<Report>,
    /// Every environment has been reset at least once.
    started: bool,
    settings: Settings,
    pool: Option<rayon::ThreadPool>,
    /// The policy stepping the batch (its pickled state), if any.
    policy: Option<String>,
    /// Same-step autoreset (else next-step).
    same_step: bool,
    closed: bool,
    /// The actions of the last step (its allocation reused).
    actions: Vec<f64>,
}

/// Everything a `VecSim` is rebuilt from (its pickled state, as JSON).
#[derive(Serialize, Deserialize)]
struct VecState {
    observation: String,
    step: String,
    maze_seed: Option<u64>,
    config: serde_json::Value,
    num_threads: Option<usize>,
    policy: Option<String>,
    #[serde(default)]
    same_step: bool,
    closed: bool,
    envs: Vec<SlotState>,
}

/// One environment's part of [`VecState`].
#[derive(Serialize, Deserialize)]
struct SlotState {
    faults: (Vec<(String, f64)>, bool),
    needs_reset: bool,
    episode: EpisodeState,
}

#[pymethods]
impl VecSim {
    /// `num_envs` environments. `faults` holds one fault spec for all or one per
    /// environment, or `sample` (scenario, weight) pairs drawn per episode in every
    /// environment; `num_threads` workers step them (None: one per core; 1: no threads);
    /// `policy` steps the batch itself; `step` is `wheels` or `fault-tolerant`.
    #[new]
    #[pyo3(signature = (num_envs, observation = "simple", faults = vec!["none".to_string()], maze_seed = None, config_path = None, config_json = None, world = None, num_threads = None, sample = None, policy = None, step = "wheels", max_steps = None, same_step = false, xi = None))]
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
        sample: Option<Vec<(String, f64)>>,
        policy: Option<PyRef<'_, PyPolicy>>,
        step: &str,
        max_steps: Option<u32>,
        same_step: bool,
        xi: Option<&str>,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(arg_error("num_envs", "must be at least 1"));
        }
        let kind = ObsKind::parse(observation)?;
        let mode = StepMode::parse(step)?;
        if mode == StepMode::FaultTolerant && kind != ObsKind::FaultAware {
            return Err(arg_error(
                "step",
                "the fault-tolerant step observes fault-aware readings: use observation=\"fault-aware\"",
            ));
        }
        let mut slots = check_size(num_envs)?;
        let choices = match sample {
            Some(items) => {
                // One choice shared by every environment.
                let shared = Arc::new(FaultChoice::sampled(&items)?);
                vec![shared; num_envs]
            }
            None => fault_list(&faults, num_envs)?,
        };
        if policy.is_some() && mode == StepMode::FaultTolerant {
            return Err(arg_error(
                "step",
                "a vector env stepped by its policy runs the policy's own step: use step=\"wheels\"",
            ));
        }
        let mut cfg = sim_config(config_path, config_json, world, xi)?;
        crate::common::limit_steps(&mut cfg, max_steps)?;
        let encoder_bound = encoder_bound(&cfg);
        if let (Some(p), None) = (&policy, max_steps) {
            // A policy runs its own episode length, as the evaluation protocol does.
            cfg.episode.max_steps = p.boxed().steps_per_episode();
        }
        let proto = new_env(cfg)?;
        let (policy_state, boxed) = match &policy {
            Some(p) => (Some(p.state_json()?), Some(p.boxed())),
            None => (None, None),
        };
        for faults in choices {
            slots.push(Slot {
                runner: Runner::new(proto.clone()),
                faults,
                policy: boxed.as_ref().map(|p| p.clone_box()),
                needs_reset: true,
            });
        }
        // `check_size` above already refused a batch that does not fit, slots included.
        let reports = (0..num_envs).map(|_| Report::default()).collect();
        let pool = thread_pool(num_threads)?;
        Ok(VecSim {
            slots,
            reports,
            started: false,
            settings: Settings {
                kind,
                mode,
                encoder_bound,
                maze_seed,
            },
            pool,
            policy: policy_state,
            same_step,
            closed: false,
            actions: Vec::new(),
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
        self.settings.obs_size()
    }

    /// Values per action.
    #[getter]
    fn action_size(&self) -> usize {
        self.settings.mode.action_size()
    }

    /// The bound of the observation's encoder values (2 with the default motor).
    #[getter]
    fn encoder_bound(&self) -> f64 {
        self.settings.encoder_bound
    }

    /// Policy steps per episode.
    #[getter]
    fn max_steps(&self) -> u32 {
        self.slots[0].runner.env.config().episode.max_steps
    }

    /// Whether a policy steps the batch.
    #[getter]
    fn has_policy(&self) -> bool {
        self.policy.is_some()
    }

    /// Worker threads stepping the batch.
    #[getter]
    fn num_threads(&self) -> usize {
        self.pool
            .as_ref()
            .map_or(1, rayon::ThreadPool::current_num_threads)
    }

    /// The fault scenarios of each environment (one name when its fault is fixed).
    fn fault_names(&self) -> Vec<Vec<String>> {
        self.slots.iter().map(|s| s.faults.names()).collect()
    }

    /// Sets the faults of the following episodes (one spec for all, or one per env).
    fn set_faults(&mut self, faults: Vec<String>) -> PyResult<()> {
        let choices = fault_list(&faults, self.slots.len())?;
        for (slot, c) in self.slots.iter_mut().zip(choices) {
            slot.faults = c;
        }
        Ok(())
    }

    /// Sets every environment's following episodes to a draw from (scenario, weight) pairs.
    fn set_sample(&mut self, sample: Vec<(String, f64)>) -> PyResult<()> {
        let c = Arc::new(FaultChoice::sampled(&sample)?);
        for slot in &mut self.slots {
            slot.faults = c.clone();
        }
        Ok(())
    }

    /// Sets the maze of the following episodes (None: a fresh maze per episode).
    #[pyo3(signature = (maze_seed))]
    fn set_maze_seed(&mut self, maze_seed: Option<u64>) {
        self.settings.maze_seed = maze_seed;
    }

    /// Ends the batch: later calls of `reset` and `step` raise an error.
    fn close(&mut self) {
        self.closed = true;
    }

    /// Resets every environment; `seeds` gives each one's new seed base (None: continue its
    /// seed sequence). Returns the batch arrays as in [`VecSim::step`].
    #[pyo3(signature = (seeds, perception = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<Option<u64>>,
        perception: Option<&[u8]>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        self.check_open("reset")?;
        let n = self.slots.len();
        let perception: Vec<[i32; 6]> = match perception {
            Some(bytes) => action_values(bytes, n, 6, "perception")?
                .chunks_exact(6)
                .map(motor_units)
                .collect(),
            None => vec![[0; 6]; n],
        };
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
                slot.runner.state.seeds = EpisodeSeeds::new(*s);
            }
        }
        let settings = &self.settings;
        let (slots, reports, pool) = (&mut self.slots, &mut self.reports, &self.pool);
        py.detach(|| {
            in_turn(pool, slots, reports, &perception, 1, |slot, p, rep| {
                slot.reset(settings, p[0], rep);
            });
        });
        self.started = self.slots.iter().all(|s| s.runner.started());
        self.batch(py)
    }

    /// Steps every environment with `actions`: N × A float64 wheel speeds in [−1, 1]
    /// (row-major bytes; A = [`VecSim::action_size`]), or, with a policy, `None` (the policy
    /// acts). Returns `(arrays, finals)`: `arrays` one new bytearray holding the batch's
    /// arrays one after the other (`obs` N × D float64, `reward`, `pose` N × 3, `distance`,
    /// `coverage_cells`, `step` float64, `episode_seed` uint64, `scenario` uint32 — the
    /// index into the env's [`VecSim::fault_names`] —, `terminated`, `truncated`, `working`
    /// N × 3 uint8); `finals` None, or with same-step autoreset the same arrays of the last
    /// steps of the episodes this step ended followed by `ended` (N uint8) marking them.
    #[pyo3(signature = (actions))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: Option<&[u8]>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        self.check_open("step")?;
        if !self.started {
            return Err(PyRuntimeError::new_err(
                "step: the environments have not been reset; call reset() before step()",
            ));
        }
        let n = self.slots.len();
        let a = self.settings.mode.action_size();
        match (actions, self.policy.is_some()) {
            (None, true) => {
                self.actions.clear();
                self.actions.resize(n * a, 0.0);
            }
            (Some(_), true) => {
                return Err(arg_error(
                    "actions",
                    "this vector env is stepped by its policy: give None",
                ))
            }
            (None, false) => return Err(arg_error(
                "actions",
                "expected the batch's actions (only a vector env with a policy steps without them)",
            )),
            (Some(bytes), false) => read_actions(bytes, n, a, "actions", &mut self.actions)?,
        }
        let (values, settings, same_step) = (&self.actions, &self.settings, self.same_step);
        let (slots, reports, pool) = (&mut self.slots, &mut self.reports, &self.pool);
        py.detach(|| {
            in_turn(pool, slots, reports, values, a, |slot, act, rep| {
                slot.step(settings, act, same_step, rep);
            });
        });
        self.batch(py)
    }

    /// The pickled state: the settings, the policy, and each environment's seed sequence
    /// and the moves of its current episode (restored by replaying them).
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let proto = &self.slots[0].runner.env;
        let state = VecState {
            observation: self.settings.kind.name().into(),
            step: self.settings.mode.name().into(),
            maze_seed: self.settings.maze_seed,
            config: serde_json::to_value(proto.config()).map_err(runtime)?,
            num_threads: self.pool.as_ref().map(|p| p.current_num_threads()),
            policy: self.policy.clone(),
            same_step: self.same_step,
            closed: self.closed,
            envs: self
                .slots
                .iter()
                .map(|s| SlotState {
                    faults: s.faults.to_args(),
                    needs_reset: s.needs_reset,
                    episode: s.runner.state.clone(),
                })
                .collect(),
        };
        let text = serde_json::to_string(&state).map_err(runtime)?;
        let restore = py.get_type::<VecSim>().getattr("_from_state")?;
        Ok((restore, PyTuple::new(py, [text])?))
    }

    /// A `VecSim` from its pickled state ([`VecSim::__reduce__`]).
    #[staticmethod]
    fn _from_state(py: Python<'_>, state: &str) -> PyResult<Self> {
        let st: VecState = serde_json::from_str(state).map_err(|e| arg_error("state", e))?;
        let config = serde_json::to_string(&st.config).map_err(runtime)?;
        let policy = match &st.policy {
            Some(text) => Some(Bound::new(py, PyPolicy::from_state_json(text)?)?),
            None => None,
        };
        let mut v = VecSim::new(
            st.envs.len(),
            &st.observation,
            vec!["none".into()],
            st.maze_seed,
            None,
            Some(&config),
            None,
            st.num_threads.filter(|&n| n > 1).or(Some(1)),
            None,
            policy.as_ref().map(|p| p.borrow()),
            &st.step,
            None,
            st.same_step,
            None,
        )?;
        v.closed = st.closed;
        let settings = v.settings.clone();
        for ((slot, rep), s) in v.slots.iter_mut().zip(&mut v.reports).zip(st.envs) {
            slot.faults = Arc::new(FaultChoice::from_args(&s.faults.0, s.faults.1)?);
            slot.needs_reset = s.needs_reset;
            let mut last = None;
            slot.runner
                .restore(
                    &settings,
                    &slot.faults,
                    s.episode,
                    slot.policy.as_mut(),
                    &mut |step| last = Some(*step),
                )
                .map_err(|e| arg_error("state", e))?;
            if let Some(step) = last {
                slot.record(&settings, &step, &mut rep.out);
            }
        }
        v.started = v.slots.iter().all(|s| s.runner.started());
        Ok(v)
    }
}

/// Environments a worker steps in turn between two points where the threads share out the
/// rest (with two threads and 1,024 environments, 16 blocks each).
const BLOCK: usize = 32;

/// The smallest batch whose environments are prefetched. The state of 64 environments
/// (about 6 KB each) fits in a core's L2 cache, where the hints only cost time (measured
/// about 5 % slower at N = 64, up to 30 % faster at N = 1024).
const PREFETCH_FROM: usize = 128;

/// Runs `work(slot, its values, its report)` for every environment, in order on the
/// calling thread (`pool` None) or in blocks of [`BLOCK`] on the pool's threads; `values`
/// holds `per_env` values per environment. Within a run of environments of a batch of at
/// least [`PREFETCH_FROM`], the next one's state is prefetched while the current one works:
/// a large batch's state does not fit in cache, and each environment would otherwise start
/// with a few dozen misses.
fn in_turn<V: Sync>(
    pool: &Option<rayon::ThreadPool>,
    slots: &mut [Slot],
    reports: &mut [Report],
    values: &[V],
    per_env: usize,
    work: impl Fn(&mut Slot, &[V], &mut Report) + Sync,
) {
    let prefetch = slots.len() >= PREFETCH_FROM;
    let run = |slots: &mut [Slot], reports: &mut [Report], values: &[V]| {
        for i in 0..slots.len() {
            if let Some(next) = slots.get(i + 1).filter(|_| prefetch) {
                next.prefetch();
            }
            work(
                &mut slots[i],
                &values[i * per_env..(i + 1) * per_env],
                &mut reports[i],
            );
        }
    };
    match pool {
        None => run(slots, reports, values),
        Some(p) => p.install(|| {
            slots
                .par_chunks_mut(BLOCK)
                .zip(reports.par_chunks_mut(BLOCK))
                .zip(values.par_chunks(BLOCK * per_env))
                .for_each(|((s, r), v)| run(s, r, v));
        }),
    }
}

fn runtime(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// The worker pool of `num_threads` (None: one per core; 1: none, the caller's thread).
fn thread_pool(num_threads: Option<usize>) -> PyResult<Option<rayon::ThreadPool>> {
    match num_threads {
        Some(0) => Err(arg_error("num_threads", "must be at least 1")),
        Some(1) => Ok(None),
        n => rayon::ThreadPoolBuilder::new()
            .num_threads(n.unwrap_or(0))
            .build()
            .map(Some)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start threads: {e}"))),
    }
}

fn fault_list(faults: &[String], n: usize) -> PyResult<Vec<Arc<FaultChoice>>> {
    match faults.len() {
        1 => {
            let shared = Arc::new(FaultChoice::fixed(&faults[0])?);
            Ok(vec![shared; n])
        }
        k if k == n => faults
            .iter()
            .map(|f| FaultChoice::fixed(f).map(Arc::new))
            .collect(),
        k => Err(arg_error(
            "fault",
            format!("expected one fault spec or {n} (one per environment), got {k}"),
        )),
    }
}

impl VecSim {
    fn check_open(&self, what: &str) -> PyResult<()> {
        if self.closed {
            return Err(PyRuntimeError::new_err(format!(
                "{what}: the vector env is closed"
            )));
        }
        Ok(())
    }

    /// The outputs of the last reset or step (see [`VecSim::step`]).
    fn batch<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        if let Some((i, e)) = self
            .reports
            .iter_mut()
            .enumerate()
            .find_map(|(i, s)| s.error.take().map(|e| (i, e)))
        {
            return Err(PyRuntimeError::new_err(format!(
                "environment {i} could not reset: {e}"
            )));
        }
        let dim = self.settings.obs_size();
        let n = self.slots.len();
        let reports = &self.reports;
        let arrays = PyByteArray::new_with(py, n * packed_env_bytes(dim), |buf| {
            pack(buf, reports.iter().map(|r| &r.out), dim);
            Ok(())
        })?;
        let finals = if self.same_step {
            let none = Out::default();
            let size = n * packed_env_bytes(dim);
            let f = PyByteArray::new_with(py, size + n, |buf| {
                let outs = reports
                    .iter()
                    .map(|r| r.final_out.as_ref().unwrap_or(&none));
                pack(&mut buf[..size], outs, dim);
                for (b, r) in buf[size..].iter_mut().zip(reports) {
                    *b = u8::from(r.final_out.is_some());
                }
                Ok(())
            })?;
            f.into_any()
        } else {
            py.None().into_bound(py)
        };
        PyTuple::new(py, [arrays.into_any(), finals])
    }
}
