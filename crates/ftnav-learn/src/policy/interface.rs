//! The [`Policy`] trait that every controller implements, and [`Named`] (a policy under
//! another name). A leaf of [`crate::policy`]: every policy module implements it.

use ftnav_sim::env::{Env, Observation, Step};
use ftnav_sim::robot::WheelCommand;

/// A controller: observation in, wheel command out.
///
/// Instances hold per-episode state (for example the previous command) and scratch
/// buffers, so every worker thread owns its own instance, made with
/// [`Policy::clone_box`].
pub trait Policy: Send + Sync {
    /// Short name, used in results (`braitenberg`, `simple`, `fault-tolerant`, ...).
    fn name(&self) -> &str;

    /// Simulated seconds of one policy step.
    fn step_seconds(&self) -> f64;

    /// Policy steps per episode.
    fn steps_per_episode(&self) -> u32;

    /// Forgets per-episode state; called after every reset.
    fn reset(&mut self) {}

    /// The command for the next step, given the latest observation.
    fn act(&mut self, observation: &Observation) -> WheelCommand;

    /// Drives `env` for one policy step from `observation` and returns the step.
    ///
    /// The default holds [`Policy::act`]'s command for [`Policy::step_seconds`].
    fn run_step(&mut self, env: &mut Env, observation: &Observation) -> Step {
        let cmd = self.act(observation);
        env.step_for(cmd, self.step_seconds())
    }

    /// A fresh instance with the same parameters (and reset per-episode state).
    fn clone_box(&self) -> Box<dyn Policy>;
}

/// A policy under another name (for example the paper preset's `paper-simple`), in every
/// other respect the policy it wraps.
pub struct Named {
    name: String,
    inner: Box<dyn Policy>,
}

impl Named {
    /// `inner` called `name`.
    pub fn new(name: impl Into<String>, inner: Box<dyn Policy>) -> Self {
        Named {
            name: name.into(),
            inner,
        }
    }
}

impl Policy for Named {
    fn name(&self) -> &str {
        &self.name
    }

    fn step_seconds(&self) -> f64 {
        self.inner.step_seconds()
    }

    fn steps_per_episode(&self) -> u32 {
        self.inner.steps_per_episode()
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    fn act(&mut self, observation: &Observation) -> WheelCommand {
        self.inner.act(observation)
    }

    fn run_step(&mut self, env: &mut Env, observation: &Observation) -> Step {
        self.inner.run_step(env, observation)
    }

    fn clone_box(&self) -> Box<dyn Policy> {
        Box::new(Named::new(self.name.clone(), self.inner.clone_box()))
    }
}

impl Clone for Box<dyn Policy> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}
