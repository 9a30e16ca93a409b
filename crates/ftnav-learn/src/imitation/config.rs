//! The cloning's settings ([`ImitationConfig`]), what a cloning produces ([`Cloned`]) and
//! what both clonings share; a leaf of [`crate::imitation`].

use crate::policy::reactive::ReactiveParams;
use serde::{Deserialize, Serialize};

/// Stream tags of the cloning's randomness.
pub(super) mod tags {
    pub const EPISODE: u64 = 21;
    pub const INIT: u64 = 22;
}

/// Settings of the cloning.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImitationConfig {
    /// Demonstrator episodes per training scenario of weight 1 (fresh mazes); a scenario
    /// of weight w gets w times as many, rounded. Default 300.
    pub episodes_per_scenario: u32,
    /// Passes over the samples. Default 20.
    pub epochs: u32,
    /// Samples per Adam update. Default 128.
    pub batch_size: usize,
    /// Adam's step size. Default 0.003.
    pub learning_rate: f64,
    /// Rounds of DAgger after the first fit (simple policy only): each adds the clone's
    /// own episodes, labelled by the demonstrator, and fits again. Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub dagger_rounds: u32,
    /// The simple policy's demonstrator: the reactive controller with these parameters
    /// (its step and episode length are the simple policy's). Default: the documented
    /// baseline.
    #[serde(default, skip_serializing_if = "is_default_reactive")]
    pub reactive: ReactiveParams,
}

fn is_default_reactive(p: &ReactiveParams) -> bool {
    *p == ReactiveParams::default()
}

fn is_zero(n: &u32) -> bool {
    *n == 0
}

impl Default for ImitationConfig {
    fn default() -> Self {
        ImitationConfig {
            episodes_per_scenario: 300,
            epochs: 20,
            batch_size: 128,
            learning_rate: 3e-3,
            dagger_rounds: 0,
            reactive: ReactiveParams::default(),
        }
    }
}

/// Demonstrator episodes of a scenario of weight `weight`.
pub(super) fn episodes_for(config: &ImitationConfig, weight: f64) -> u64 {
    (f64::from(config.episodes_per_scenario) * weight).round() as u64
}

/// What a cloning produced.
#[derive(Clone, Debug)]
pub struct Cloned {
    /// The network's weights.
    pub weights: Vec<f64>,
    /// Supervised samples (demonstrator steps, and the fault-tolerant policy's first
    /// steps).
    pub samples: usize,
    /// Share of the samples on which the network acts like the demonstrator in the last
    /// epoch (measured before each update): the same movement for the fault-tolerant
    /// policy, both wheel commands within 2 motor units for the simple policy.
    pub agreement: f64,
}
