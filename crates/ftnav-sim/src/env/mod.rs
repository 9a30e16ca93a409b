//! The task environment in the Gymnasium shape: `reset(seed)` and `step(action)`.
//!
//! - **Action**: a [`WheelCommand`] in integer motor units, held for one policy step
//!   ([`EpisodeConfig::step_seconds`], 4 s by default).
//! - **Observation**: the three ultrasonic readings normalised to [0, 1] (range / max range,
//!   after noise and faults), their change since the previous reading, the encoders
//!   (measured wheel speeds of the last move), the compass heading and the working-sensor
//!   mask ξ. Sensor order everywhere: right, front, left (u1, u2, u3).
//! - **Reward** (SPEC §5): rf × Σλ, where rf is 1 iff the command drives forwards within
//!   `v_err` of straight and above `v_min` on both wheels, and Σλ is the number of cells of
//!   the 8 × 4 coverage grid visited so far (along the path); [`RewardConfig::move_reward`]
//!   computes it with the optional shaping terms. A collision earns nothing by default.
//! - **Episode end**: terminated on collision (the footprint touches a wall, tested exactly
//!   along the swept path); truncated after [`EpisodeConfig::max_steps`] policy steps.
//!
//! [`Env::perceive`] makes an unrewarded move followed by a reading that does not count as
//! a policy step — the fault-tolerant policy's perception moves use it, in the same
//! simulator. [`Env::self_test`] makes the robot's self-test (two such moves, a quarter
//! turn on the spot and back, whose readings the fault detector compares across sensors);
//! policies that make perception moves start a step with it when [`Env::self_test_due`].

pub use crate::config::{EpisodeConfig, SimConfig};
pub use crate::reward::{ForwardBasis, RewardConfig};

mod episode;
pub(crate) mod error;
mod self_test;
mod task;
mod types;

pub use episode::EpisodeSummary;
pub use error::EnvError;
pub use task::Env;
pub use types::{Info, Observation, ResetOptions, SelfTestSteps, Step};
