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
mod interface;
pub mod mlp;
pub mod reactive;
pub mod simple;

pub use interface::{Named, Policy};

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
            BuiltIn::Braitenberg => braitenberg::NAME,
            BuiltIn::Reactive => reactive::NAME,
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
