//! The [`Policy`] trait that every controller implements, and the built-in policies.
//!
//! A policy turns observations into wheel commands, once per policy step of its own
//! duration. Most policies only implement [`Policy::act`]; a policy that needs more than one
//! move per step (the fault-tolerant policy's perception moves) overrides
//! [`Policy::run_step`], which drives the environment for one whole policy step.

pub mod architecture;
pub mod braitenberg;
pub mod fault_tolerant;
pub mod file;
pub mod mlp;
pub mod reactive;
pub mod simple;

use ftnav_sim::env::{Env, Observation, Step};
use ftnav_sim::robot::WheelCommand;

/// The hand-written policies, by kind (the learned ones come from policy files).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BuiltIn {
    /// The Braitenberg baseline of the paper.
    Braitenberg,
    /// The two-rule reactive controller (beyond the paper).
    Reactive,
}

impl BuiltIn {
    /// Every built-in policy.
    pub const ALL: [BuiltIn; 2] = [BuiltIn::Braitenberg, BuiltIn::Reactive];

    /// The name on the command line and in results.
    pub fn name(self) -> &'static str {
        match self {
            BuiltIn::Braitenberg => "braitenberg",
            BuiltIn::Reactive => "reactive",
        }
    }

    /// The built-in policy of a name.
    pub fn parse(name: &str) -> Option<BuiltIn> {
        BuiltIn::ALL.into_iter().find(|b| b.name() == name)
    }

    /// The policy with its default parameters.
    pub fn policy(self) -> Box<dyn Policy> {
        match self {
            BuiltIn::Braitenberg => Box::new(braitenberg::Braitenberg::default()),
            BuiltIn::Reactive => Box::new(reactive::Reactive::default()),
        }
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_names_round_trip_and_name_their_policies() {
        for b in BuiltIn::ALL {
            assert_eq!(BuiltIn::parse(b.name()), Some(b));
            assert_eq!(b.policy().name(), b.name());
        }
        assert_eq!(BuiltIn::parse("braitenburg"), None);
    }
}
