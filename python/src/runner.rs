//! One environment's episodes as both environment classes drive them: resets with the
//! episode seeds and the fault choice, the two step interfaces (wheel speeds, or the
//! fault-tolerant policy's whole step), a policy driving the env, and the log of the
//! episode's moves that makes an environment picklable.
//!
//! An environment is saved as its settings, its seed sequence and the moves of the
//! current episode since its reset; restoring rebuilds it, resets the same episode and
//! replays the moves. The simulator is deterministic, so the restored environment is in
//! the same state bit for bit and continues identically.

use crate::common::{command, ObsKind};
use crate::faults::FaultChoice;
use ftnav_learn::policy::fault_tolerant::{MOVE_SECONDS, PERCEPTION_SECONDS, READINGS};
use ftnav_learn::policy::Policy;
use ftnav_sim::env::{Env, EnvError, Observation, ResetOptions, Step};
use ftnav_sim::robot::WheelCommand;
use serde::{Deserialize, Serialize};

/// Values of one fault-tolerant step observation: three readings of 13 values.
pub const FT_OBS: usize = READINGS * 13;
/// Values of one fault-tolerant step action: the movement, then three perception moves.
pub const FT_ACTION: usize = 2 + 2 * READINGS;

/// What one `step` call of an environment is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StepMode {
    /// A policy step with the action's wheel speeds (2 values).
    Wheels,
    /// The fault-tolerant policy's whole step (8 values): the movement of this step held
    /// for 4 s (rewarded), then the next step's three perception moves of 1 s each, whose
    /// readings are the observation (3 × 13 values).
    FaultTolerant,
}

impl StepMode {
    /// Parses `wheels` or `fault-tolerant`.
    pub fn parse(name: &str) -> pyo3::PyResult<Self> {
        match name {
            "wheels" => Ok(StepMode::Wheels),
            "fault-tolerant" => Ok(StepMode::FaultTolerant),
            other => Err(crate::common::arg_error(
                "step",
                format!("unknown step interface `{other}`; valid: wheels, fault-tolerant"),
            )),
        }
    }

    /// The name [`StepMode::parse`] reads.
    pub fn name(self) -> &'static str {
        match self {
            StepMode::Wheels => "wheels",
            StepMode::FaultTolerant => "fault-tolerant",
        }
    }

    /// Values per action.
    pub fn action_size(self) -> usize {
        match self {
            StepMode::Wheels => 2,
            StepMode::FaultTolerant => FT_ACTION,
        }
    }
}

/// What every environment of one object shares.
#[derive(Clone, Debug)]
pub struct Settings {
    /// The observation layout of one reading.
    pub kind: ObsKind,
    /// The step interface.
    pub mode: StepMode,
    /// The clip of the encoder values.
    pub encoder_bound: f64,
    /// The fixed maze (None: a fresh maze per episode).
    pub maze_seed: Option<u64>,
}

impl Settings {
    /// Values per observation.
    pub fn obs_size(&self) -> usize {
        match self.mode {
            StepMode::Wheels => self.kind.size(),
            StepMode::FaultTolerant => FT_OBS,
        }
    }
}

/// One entry of an episode's log.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Move {
    /// A wheel-speed step (motor units).
    Wheels([i32; 2]),
    /// A fault-tolerant step: movement, then three perception moves (motor units).
    FaultTolerant([i32; FT_ACTION]),
    /// A step of the environment's own policy.
    Policy,
}

/// The start of the current episode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Started {
    /// The episode's simulator seed.
    pub seed: u64,
    /// The index of its fault scenario.
    pub scenario: usize,
    /// The maze seed it was reset with.
    pub maze_seed: Option<u64>,
    /// The perception moves of the reset (fault-tolerant steps; motor units).
    pub perception: [i32; 2 * READINGS],
}

/// The seeds of an environment's episodes: the first is `base` itself, episode `k ≥ 1`
/// uses `derive_seed(base, [k])`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSeeds {
    base: u64,
    next: u64,
}

impl EpisodeSeeds {
    /// Seeds starting at `base`.
    pub fn new(base: u64) -> Self {
        EpisodeSeeds { base, next: 0 }
    }

    /// The next episode's seed.
    pub fn next_seed(&mut self) -> u64 {
        let k = self.next;
        self.next += 1;
        if k == 0 {
            self.base
        } else {
            ftnav_sim::rng::derive_seed(self.base, &[k])
        }
    }
}

/// What restores an environment's episode (with its settings): the part of the pickled
/// state that changes while it runs.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeState {
    /// The seed sequence.
    pub seeds: EpisodeSeeds,
    /// The current episode's start (None before the first reset).
    pub started: Option<Started>,
    /// The moves since the reset.
    pub moves: Vec<Move>,
}

/// One environment and its episode.
#[derive(Clone, Debug)]
pub struct Runner {
    /// The simulator.
    pub env: Env,
    /// The seeds, the start and the moves of the episode.
    pub state: EpisodeState,
    /// Fault-tolerant steps: the readings of the last perception phase.
    readings: [Observation; READINGS],
    /// Fault-tolerant steps: a perception move ended the episode; the next step returns it.
    pending: Option<Step>,
    /// The step the last reset or step call returned.
    last: Step,
}

impl Runner {
    /// A runner over `env`, not yet reset.
    pub fn new(env: Env) -> Self {
        let last = *env.last_step();
        Runner {
            env,
            state: EpisodeState::default(),
            readings: [Observation::default(); READINGS],
            pending: None,
            last,
        }
    }

    /// Whether `reset` has been called.
    pub fn started(&self) -> bool {
        self.state.started.is_some()
    }

    /// The current episode's seed (0 before the first reset).
    pub fn episode_seed(&self) -> u64 {
        self.state.started.map_or(0, |s| s.seed)
    }

    /// The current episode's scenario index.
    pub fn scenario(&self) -> usize {
        self.state.started.map_or(0, |s| s.scenario)
    }

    /// The step the observation and info of the last call come from.
    pub fn last(&self) -> &Step {
        &self.last
    }

    /// Starts the next episode of the seed sequence. `perception` are the fault-tolerant
    /// step's first perception moves (ignored for wheel steps).
    pub fn reset(
        &mut self,
        s: &Settings,
        faults: &FaultChoice,
        perception: [i32; 2 * READINGS],
    ) -> Result<(), EnvError> {
        let seed = self.state.seeds.next_seed();
        let started = Started {
            seed,
            scenario: faults.draw(seed),
            maze_seed: s.maze_seed,
            perception,
        };
        self.start(s, faults, started)
    }

    fn start(
        &mut self,
        s: &Settings,
        faults: &FaultChoice,
        started: Started,
    ) -> Result<(), EnvError> {
        let opts = ResetOptions {
            seed: started.seed,
            maze_seed: started.maze_seed,
            start: None,
            faults: faults.get(started.scenario).spec.clone(),
        };
        self.env.reset_with(&opts)?;
        self.state.started = Some(started);
        self.state.moves.clear();
        self.pending = None;
        self.last = *self.env.last_step();
        if s.mode == StepMode::FaultTolerant {
            self.readings = [self.last.observation; READINGS];
            let p = started.perception;
            if self.perceive([[p[0], p[1]], [p[2], p[3]], [p[4], p[5]]]) {
                let after = self.env.last_step();
                self.last.observation = after.observation;
                self.last.info = after.info;
            }
        }
        Ok(())
    }

    /// The three perception moves, after the robot's self-test when it is due (as the
    /// fault-tolerant policy starts its step); a collision is kept for the next step (and
    /// makes this return false).
    fn perceive(&mut self, commands: [[i32; 2]; READINGS]) -> bool {
        if self.env.self_test_due() {
            let step = self.env.self_test().last();
            if step.done() {
                self.pending = Some(step);
                return false;
            }
        }
        for (k, c) in commands.into_iter().enumerate() {
            let step = self
                .env
                .perceive(WheelCommand::new(c[0], c[1]), PERCEPTION_SECONDS);
            self.readings[k] = step.observation;
            if step.done() {
                self.pending = Some(step);
                return false;
            }
        }
        true
    }

    /// One step with `action` (wheel speeds in [−1, 1]; [`StepMode::action_size`] values).
    pub fn step(&mut self, s: &Settings, action: &[f64]) -> &Step {
        match s.mode {
            StepMode::Wheels => {
                let c = command([action[0], action[1]]);
                self.step_moves(Move::Wheels([c.left, c.right]))
            }
            StepMode::FaultTolerant => {
                let mut m = [0; FT_ACTION];
                for (k, pair) in action.chunks_exact(2).enumerate() {
                    let c = command([pair[0], pair[1]]);
                    m[2 * k] = c.left;
                    m[2 * k + 1] = c.right;
                }
                self.step_moves(Move::FaultTolerant(m))
            }
        }
    }

    /// One logged step.
    fn step_moves(&mut self, m: Move) -> &Step {
        self.state.moves.push(m);
        self.last = match m {
            Move::Wheels([l, r]) => self.env.step(WheelCommand::new(l, r)),
            Move::FaultTolerant(c) => match self.pending.take() {
                Some(step) => step,
                None => {
                    let mut step = self
                        .env
                        .step_for(WheelCommand::new(c[0], c[1]), MOVE_SECONDS);
                    if !step.done() && self.perceive([[c[2], c[3]], [c[4], c[5]], [c[6], c[7]]]) {
                        // The info describes the state after the whole call.
                        let after = self.env.last_step();
                        step.observation = after.observation;
                        step.info = after.info;
                    }
                    step
                }
            },
            Move::Policy => unreachable!("policy steps go through policy_step"),
        };
        &self.last
    }

    /// One step of `policy` (its whole step, perception moves included), logged.
    pub fn policy_step(&mut self, policy: &mut dyn Policy) -> &Step {
        self.state.moves.push(Move::Policy);
        let obs = self.env.last_step().observation;
        self.last = policy.run_step(&mut self.env, &obs);
        &self.last
    }

    /// Writes the observation of the last call into `out` ([`Settings::obs_size`] values).
    pub fn write_obs(&self, s: &Settings, out: &mut [f64]) {
        match s.mode {
            StepMode::Wheels => s.kind.write(&self.last.observation, s.encoder_bound, out),
            StepMode::FaultTolerant => {
                for (r, chunk) in self.readings.iter().zip(out.chunks_exact_mut(13)) {
                    ObsKind::FaultAware.write(r, s.encoder_bound, chunk);
                }
            }
        }
    }

    /// Restores a saved episode: resets it again and replays its moves (`policy`, reset
    /// first, drives the policy steps).
    pub fn restore(
        &mut self,
        s: &Settings,
        faults: &FaultChoice,
        state: EpisodeState,
        mut policy: Option<&mut Box<dyn Policy>>,
        on_step: &mut dyn FnMut(&Step),
    ) -> Result<(), EnvError> {
        let EpisodeState {
            seeds,
            started,
            moves,
        } = state;
        if let Some(started) = started {
            self.start(s, faults, started)?;
            on_step(&self.last);
            if let Some(p) = policy.as_deref_mut() {
                p.reset();
            }
            for m in moves {
                match (m, policy.as_deref_mut()) {
                    (Move::Policy, Some(p)) => {
                        self.policy_step(p.as_mut());
                    }
                    (Move::Policy, None) => {}
                    (m, _) => {
                        self.step_moves(m);
                    }
                }
                on_step(&self.last);
            }
        }
        self.state.seeds = seeds;
        Ok(())
    }
}
