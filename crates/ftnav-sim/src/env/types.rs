//! What an episode starts from and what a step returns: [`ResetOptions`], [`Observation`],
//! [`Info`], [`Step`].

use crate::faults::{FaultSpec, N_SENSORS};
use crate::geom::Pose;
use serde::{Deserialize, Serialize};

/// How to start an episode.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ResetOptions {
    /// Master seed of the episode: start pose, noise and (unless `maze_seed` is set) the maze.
    pub seed: u64,
    /// Seed of the maze; `None` draws a fresh maze from `seed`.
    pub maze_seed: Option<u64>,
    /// Start pose; `None` samples a collision-free pose (or takes the world's fixed start).
    pub start: Option<Pose>,
    /// Faults of the episode.
    pub faults: FaultSpec,
}

impl ResetOptions {
    /// A healthy episode with everything drawn from `seed`.
    pub fn from_seed(seed: u64) -> Self {
        ResetOptions {
            seed,
            maze_seed: None,
            start: None,
            faults: FaultSpec::healthy(),
        }
    }
}

/// What the policy sees.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// Readings normalised to [0, 1] (range / max range): right, front, left.
    pub ranges: [f64; N_SENSORS],
    /// Change of each normalised reading since the previous reading (0 at the first).
    pub range_deltas: [f64; N_SENSORS],
    /// Measured mean wheel speeds of the last move (left, right), integer motor units.
    pub encoders: [i32; 2],
    /// Compass heading, radians in (−π, π].
    pub compass: f64,
    /// Working-sensor mask ξ (right, front, left): false for a sensor not to trust — the
    /// simulator's truth or the online detector's ξ̂, as [`crate::detect::XiMode`] says. A
    /// sensor not trusted reads the maximum range (o = 1) here.
    pub working: [bool; N_SENSORS],
}

/// Diagnostics of a step (not for the policy).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Info {
    /// True pose after the move.
    pub pose: Pose,
    /// Policy steps completed.
    pub step: u32,
    /// Simulated time since the reset, seconds.
    pub elapsed: f64,
    /// Distance travelled by the centre since the reset, metres.
    pub distance: f64,
    /// Cells of the reward grid visited so far (Σλ).
    pub coverage_cells: u32,
    /// Readings in metres after noise and faults (right, front, left).
    pub readings: [f64; N_SENSORS],
    /// True ranges in metres (right, front, left).
    pub true_ranges: [f64; N_SENSORS],
    /// The online detector's ξ̂ at this reading (`true` = trusted).
    pub detected: [bool; N_SENSORS],
    /// The true ξ at this reading: `false` where an untrustworthy fault acts.
    pub true_working: [bool; N_SENSORS],
    /// Whether this move ended in a collision.
    pub collided: bool,
}

/// The result of a step, in Gymnasium's shape.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// Observation after the move.
    pub observation: Observation,
    /// Reward of the step ([`RewardConfig::move_reward`]): 0 for perception moves, and for
    /// a move that ends in a collision −`collision_penalty` (0 by default).
    pub reward: f64,
    /// The episode ended in a collision.
    pub terminated: bool,
    /// The episode reached its step limit.
    pub truncated: bool,
    /// Diagnostics.
    pub info: Info,
}

impl Step {
    /// Whether the episode is over.
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// The steps of a self-test's two moves ([`Env::self_test`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelfTestSteps {
    /// After the quarter turn to the left.
    pub turned: Step,
    /// After the turn back (`None` when the first turn ended the episode).
    pub back: Option<Step>,
}

impl SelfTestSteps {
    /// The step of the last move made: what the episode goes on from.
    pub fn last(&self) -> Step {
        self.back.unwrap_or(self.turned)
    }
}
