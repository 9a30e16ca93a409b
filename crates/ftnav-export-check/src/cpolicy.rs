//! The compiled C policy as an ftnav [`Policy`], so that the simulator and the evaluation
//! protocol can drive it exactly as they drive the Rust policies.

use crate::ffi::{CLibrary, CPolicyState};
use crate::record::c_observation;
use ftnav_learn::policy::fault_tolerant::start_step;
use ftnav_learn::policy::Policy;
use ftnav_sim::env::{Env, Observation, Step};
use ftnav_sim::robot::WheelCommand;
use std::sync::Arc;

/// `ftnav_command.kind` of a perception move.
pub const PERCEIVE: u8 = 1;

/// A C policy in ftnav's [`Policy`] interface.
#[derive(Clone, Debug)]
pub struct CPolicy {
    state: CPolicyState,
    name: String,
    step_seconds: f64,
    steps: u32,
    max_range: f64,
}

impl CPolicy {
    /// The C library `lib`, with the episode length and step of the Rust policy `like`.
    pub fn new(lib: Arc<CLibrary>, like: &dyn Policy, max_range: f64) -> Self {
        CPolicy {
            state: CPolicyState::new(lib),
            name: format!("c-{}", like.name()),
            step_seconds: like.step_seconds(),
            steps: like.steps_per_episode(),
            max_range,
        }
    }
}

impl Policy for CPolicy {
    fn name(&self) -> &str {
        &self.name
    }

    fn step_seconds(&self) -> f64 {
        self.step_seconds
    }

    fn steps_per_episode(&self) -> u32 {
        self.steps
    }

    fn reset(&mut self) {
        self.state.reset();
    }

    fn act(&mut self, observation: &Observation) -> WheelCommand {
        let c = self.state.step(&c_observation(observation, self.max_range));
        WheelCommand::new(c.left.into(), c.right.into())
    }

    /// Calls the C until it returns a movement: perception moves go through
    /// [`Env::perceive`], the movement through [`Env::step_for`], each held for `hold_ms`.
    /// A policy that makes perception moves starts with the self-test when it is due, as
    /// the Arduino sketch does after the movement before.
    fn run_step(&mut self, env: &mut Env, observation: &Observation) -> Step {
        let mut obs = *observation;
        if self.state.library().calls_per_step > 1 {
            obs = match start_step(env, &obs) {
                Ok(o) => o,
                Err(done) => return *done,
            };
        }
        loop {
            let c = self.state.step(&c_observation(&obs, self.max_range));
            let cmd = WheelCommand::new(c.left.into(), c.right.into());
            let seconds = f64::from(c.hold_ms) / 1000.0;
            if c.kind != PERCEIVE {
                return env.step_for(cmd, seconds);
            }
            let s = env.perceive(cmd, seconds);
            if s.done() {
                return s;
            }
            obs = s.observation;
        }
    }

    fn clone_box(&self) -> Box<dyn Policy> {
        let mut p = self.clone();
        p.state.reset();
        Box::new(p)
    }
}
