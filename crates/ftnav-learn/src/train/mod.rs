//! Training learned policies with CMA-ES (SPEC §7).
//!
//! A [`Trainer`] runs the main phase (population 16, 8 episodes per candidate, σ 0.1 from
//! the origin, 1000 generations by default) and then fine-tuning (σ 0.01 from the chosen
//! solution, 200 generations). Every generation:
//!
//! - asks CMA-ES for 16 candidates, by default in 8 mirrored pairs m ± σy;
//! - draws 8 new episodes (maze, start pose, noise, and for the fault-tolerant policy a
//!   fault mask) from the master seed and the generation number — the same 8 for all
//!   candidates of the generation (common random numbers, so the ranking is fair);
//! - scores every candidate by its mean return over them, evaluating the 128 episodes in
//!   parallel (bit-identical for any number of threads);
//! - keeps a hall of fame of the 64 best-scoring candidates.
//!
//! At the end of each phase the hall of fame, the optimiser's distribution mean and the
//! previous phase's choice are re-scored on a fixed set of 400 validation episodes and the best
//! one is chosen: a single 8-episode score is noisy, and its maximum over a thousand
//! generations is biased upwards.
//!
//! The whole state serializes ([`Trainer`] is `Serialize`/`Deserialize`), so a run
//! checkpointed and resumed ends bit-identical to an uninterrupted one.
//!
//! | file | what it holds |
//! |---|---|
//! | `config.rs` | [`TrainConfig`] and its parts, [`limits`], [`TrainError`], the checks of the settings |
//! | `trainer.rs` | the state machine: [`Trainer::new`], [`Trainer::step`], the hall of fame, the accessors |
//! | `episodes.rs` | the episodes of a generation and of validation, and scoring candidates on them in parallel |
//! | `selection.rs` | the end of a phase: validation, the choice, restarts and fine-tuning |
//! | `restore.rs` | the checks of a deserialized run ([`Trainer::validate_restored`]) |

use crate::cmaes::Cmaes;
use crate::policy::Policy;
use ftnav_sim::env::{Env, EnvError, ResetOptions, SimConfig};
use serde::{Deserialize, Serialize};

mod config;
mod episodes;
mod restore;
mod selection;
mod trainer;

use config::{invalid, restored};
pub use config::{
    limits, FaultSampling, SearchScaling, SearchStart, TrainConfig, TrainError, Warmup,
};

/// Stream tags of training randomness.
mod tags {
    pub const EPISODE: u64 = 11;
    pub const MASK: u64 = 12;
    pub const VALIDATION: u64 = 13;
    pub const OPTIMIZER: u64 = 14;
    pub const IMITATION: u64 = 15;
}

/// Training phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// The main phase.
    Main,
    /// Fine-tuning from the chosen solution.
    FineTune,
    /// Finished.
    Done,
}

impl Phase {
    /// Name in `training.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Main => "main",
            Phase::FineTune => "fine-tune",
            Phase::Done => "done",
        }
    }
}

/// One row of `training.csv`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationRecord {
    /// Generation number, counted over both phases from 1.
    pub generation: u64,
    /// Phase of the generation.
    pub phase: Phase,
    /// Best candidate score (mean return over the generation's episodes).
    pub best: f64,
    /// Mean of the candidate scores.
    pub mean: f64,
    /// Median of the candidate scores.
    pub median: f64,
    /// Worst candidate score.
    pub worst: f64,
    /// Step size σ after the update.
    pub sigma: f64,
    /// Wall-clock seconds of the generation.
    pub seconds: f64,
}

/// A candidate solution and its score.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Weights.
    pub weights: Vec<f64>,
    /// Score when it was found (training) or validated.
    pub score: f64,
    /// Generation that produced it.
    pub generation: u64,
}

/// A training run; serializes completely for checkpoints.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trainer {
    config: TrainConfig,
    sim: SimConfig,
    phase: Phase,
    phase_generation: u64,
    generation: u64,
    es: Cmaes,
    hall: Vec<Candidate>,
    chosen: Option<Candidate>,
    history: Vec<GenerationRecord>,
    /// Index of the main-phase run under way (0, then 1 … `restarts`).
    #[serde(default)]
    run: u32,
    /// The start point of every main-phase run when it is not the origin
    /// ([`TrainConfig::start`]), computed once when the run starts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    start_point: Option<Vec<f64>>,
}

/// Runs one episode of `policy`; returns its return.
pub fn run_episode(
    env: &mut Env,
    policy: &mut dyn Policy,
    opts: &ResetOptions,
) -> Result<f64, EnvError> {
    policy.reset();
    let summary = env.run_episode(opts, |env, obs| policy.run_step(env, obs), |_| {})?;
    Ok(summary.episode_return)
}

#[cfg(test)]
mod tests;
