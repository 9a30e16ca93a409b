//! Reference workloads for measuring the simulator's speed, shared by the criterion
//! benches and `ftnav bench`.
//!
//! The reference episode is a full-length episode (60 policy steps of 4 s, default
//! fidelity: motor lag, motion noise, beam noise and compass noise all on) of a fixed
//! command that never collides: the robot turns on a tight circle of 1.2 cm radius
//! (left −8, right +12 motor units), so every step integrates real arcs, tests them for
//! collision and reads all three sensors.

use crate::env::{EnvError, EpisodeSummary, ResetOptions};
use crate::robot::WheelCommand;
use crate::{env::Env, env::SimConfig};

/// The fixed command of the reference episode.
pub const REFERENCE_COMMAND: WheelCommand = WheelCommand::new(-8, 12);

/// Totals over a batch of reference episodes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WorkloadTotals {
    /// Episodes run.
    pub episodes: u64,
    /// Episodes that ended in a collision (expected 0).
    pub collided: u64,
    /// Policy steps run.
    pub steps: u64,
    /// Simulated seconds.
    pub simulated_seconds: f64,
}

impl WorkloadTotals {
    fn add(&mut self, s: &EpisodeSummary) {
        self.episodes += 1;
        self.collided += u64::from(s.collided);
        self.steps += u64::from(s.steps_survived) + u64::from(s.collided);
        self.simulated_seconds += s.elapsed;
    }

    /// Sum of two totals.
    pub fn merge(mut self, o: WorkloadTotals) -> Self {
        self.episodes += o.episodes;
        self.collided += o.collided;
        self.steps += o.steps;
        self.simulated_seconds += o.simulated_seconds;
        self
    }
}

/// Runs reference episodes `first..first + count` of `seed` in `env`.
///
/// With `fresh_maze` every episode draws its own maze (as in training); otherwise all run
/// in the maze of `seed` (as in evaluation).
pub fn run_reference_episodes(
    env: &mut Env,
    seed: u64,
    first: u64,
    count: u64,
    fresh_maze: bool,
) -> Result<WorkloadTotals, EnvError> {
    let mut totals = WorkloadTotals::default();
    for i in first..first + count {
        let mut opts = ResetOptions::from_seed(crate::rng::derive_seed(seed, &[i]));
        if !fresh_maze {
            opts.maze_seed = Some(seed);
        }
        let s = env.rollout(&opts, |_| REFERENCE_COMMAND)?;
        totals.add(&s);
    }
    Ok(totals)
}

/// A default-configuration environment for the workload.
pub fn reference_env() -> Env {
    Env::new(SimConfig::default()).expect("the default configuration is valid")
}
