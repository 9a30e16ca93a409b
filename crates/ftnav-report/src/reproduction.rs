//! The data model of a reproduction: what `ftnav reproduce` measured ([`ReproduceData`],
//! written as `results.json`) and the raw results its figures are drawn from
//! ([`Reproduction`], [`Measurements`] by [`PolicyKey`] and [`Mask`]). A leaf below the
//! study's run ([`crate::experiment`]) and the report ([`crate::report`]).

use crate::claims::{ClaimRow, Comparison};
use crate::key::PolicyKey;
use crate::results::{summarize_scenario, ResultEntry};
use ftnav_learn::eval::{EvalWorld, ScenarioResult};
use ftnav_learn::train::GenerationRecord;
use ftnav_sim::env::SimConfig;
use ftnav_sim::faults::Mask;
use serde::{Deserialize, Serialize};

/// The sizes of a reproduce run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Whether this is the small `--quick` run.
    pub quick: bool,
    /// Master seed of training and evaluation.
    pub seed: u64,
    /// Main-phase generations of training.
    pub generations: u64,
    /// Fine-tuning generations.
    pub fine_tune_generations: u64,
    /// Episodes per (policy, fault) and maze.
    pub episodes: u32,
    /// Held-out mazes.
    pub held_out_mazes: u32,
    /// Episodes per arena experiment.
    pub transfer_episodes: u32,
    /// Episodes per robustness cell.
    pub robustness_episodes: u32,
    /// Seed of the test maze.
    pub test_maze_seed: u64,
}

/// Where a learned policy came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicySource {
    /// The policy.
    pub policy: String,
    /// Shipped or trained (and where).
    pub source: String,
    /// Its validation mean return.
    pub validation_score: f64,
    /// Generations it was trained for.
    pub generations: u64,
    /// Training seed.
    pub seed: u64,
}

/// A training history.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainingRun {
    /// The policy.
    pub policy: String,
    /// One record per generation.
    pub history: Vec<GenerationRecord>,
    /// Wall-clock seconds of training.
    pub seconds: f64,
}

/// A training preset of the run and the names of its learned policies in the results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PresetInfo {
    /// The preset's name (`ftnav`, `paper`).
    pub preset: String,
    /// What it changes from the paper's configuration.
    pub changes: String,
    /// The name of its simple policy in the results.
    pub simple: String,
    /// The name of its fault-tolerant policy in the results.
    pub fault_tolerant: String,
}

/// Results at one sensor-noise level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NoiseLevel {
    /// Fraction of outlier readings (short, max-range and random, a third each).
    pub outlier_rate: f64,
    /// One entry per policy, no faults.
    pub results: Vec<ResultEntry>,
}

/// Everything a reproduce run measured; written as `results.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReproduceData {
    /// The ftnav version.
    pub ftnav_version: String,
    /// The command line.
    pub command_line: Vec<String>,
    /// Sizes and seeds.
    pub settings: Settings,
    /// The simulator configuration of the maze experiments.
    pub sim: SimConfig,
    /// The training presets compared, the default first.
    pub presets: Vec<PresetInfo>,
    /// Where the learned policies came from.
    pub policies: Vec<PolicySource>,
    /// The paper's protocol in the test maze.
    pub results: Vec<ResultEntry>,
    /// The same in the held-out mazes.
    pub held_out_results: Vec<ResultEntry>,
    /// The fault-tolerant policies that detect ξ, in the seven masks with ξ told instead
    /// (the test maze), for the side-by-side comparison with `results`.
    #[serde(default)]
    pub told_results: Vec<ResultEntry>,
    /// The same in the held-out mazes.
    #[serde(default)]
    pub told_held_out_results: Vec<ResultEntry>,
    /// Every policy against the `realistic` fault battery (the test maze).
    #[serde(default)]
    pub realistic: Vec<ResultEntry>,
    /// The arena runs (empty arena, then with the obstacle).
    pub transfer: Vec<ResultEntry>,
    /// Every policy against every fault type.
    pub robustness: Vec<ResultEntry>,
    /// Every policy against sensor-noise levels.
    pub noise: Vec<NoiseLevel>,
    /// Statistical comparisons of the paper's pairs.
    pub comparisons: Vec<Comparison>,
    /// The claims table, a verdict per preset.
    pub claims: Vec<ClaimRow>,
    /// Training histories.
    pub training: Vec<TrainingRun>,
    /// Wall-clock seconds of the whole run.
    pub seconds: f64,
    /// Threads used.
    pub threads: usize,
}

impl ReproduceData {
    /// How many claims the default (first) preset reproduces.
    pub fn claims_reproduced(&self) -> usize {
        self.claims
            .iter()
            .filter(|c| c.verdicts.first().and_then(|v| v.reproduced) == Some(true))
            .count()
    }
}

/// One evaluated (policy, scenario): the raw episodes and their summary.
#[derive(Clone, Debug)]
pub struct Measured {
    /// The policy.
    pub policy: PolicyKey,
    /// Per-episode values and trajectories.
    pub raw: ScenarioResult,
    /// The summary written to `results.json`.
    pub entry: ResultEntry,
}

/// Results found by (policy, scenario).
#[derive(Clone, Debug, Default)]
pub struct Measurements(pub Vec<Measured>);

impl Measurements {
    pub(crate) fn new(keys: &[PolicyKey], per_policy: usize, raw: Vec<ScenarioResult>) -> Self {
        Measurements(
            raw.into_iter()
                .enumerate()
                .map(|(i, raw)| Measured {
                    policy: keys[i / per_policy.max(1)],
                    entry: summarize_scenario(&raw),
                    raw,
                })
                .collect(),
        )
    }

    /// The cell of `policy` in `mask`.
    pub fn get(&self, policy: PolicyKey, mask: Mask) -> Option<&Measured> {
        self.0
            .iter()
            .find(|m| m.policy == policy && m.raw.scenario.is(mask))
    }

    /// The summaries, in order.
    pub fn entries(&self) -> Vec<ResultEntry> {
        self.0.iter().map(|m| m.entry.clone()).collect()
    }
}

/// One arena run of the transfer experiment.
#[derive(Clone, Debug)]
pub struct ArenaRun {
    /// The arena's index in [`crate::experiment::study::TRANSFER_ARENAS`].
    pub arena: usize,
    /// The result.
    pub measured: Measured,
}

/// Everything a reproduction measured: the data of `results.json` and the raw results the
/// report's figures are drawn from.
pub struct Reproduction {
    /// The data written to `results.json`.
    pub data: ReproduceData,
    /// The paper's protocol in the test maze, by (policy, mask).
    pub test: Measurements,
    /// The `realistic` fault battery in the test maze, by (policy, scenario).
    pub realistic: Measurements,
    /// The arena runs.
    pub transfer: Vec<ArenaRun>,
    /// The test maze.
    pub test_world: EvalWorld,
    /// Policy steps of an arena run.
    pub transfer_steps: u32,
    /// Seconds of one step of the policies of the arena runs.
    pub transfer_step_seconds: f64,
}
