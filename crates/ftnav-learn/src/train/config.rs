//! Training settings: [`TrainConfig`] and its parts, their [`limits`] and checks, and
//! [`TrainError`].

use crate::cmaes::{CmaesError, Mode};
use crate::imitation::ImitationConfig;
use crate::policy::file::Architecture;
use ftnav_sim::env::EnvError;
use ftnav_sim::faults::{FaultScenario, WeightedScenario};
use ftnav_sim::names::{by_name, UnknownName};
use serde::{Deserialize, Serialize};
use std::str::FromStr;
use thiserror::Error;

/// How the initial search distribution is spread over the parameters.
///
/// CMA-ES starts every run with step size σ (0.1 in the paper) and a covariance that
/// decides how σ is shared among the coordinates. The paper gives no more than σ.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum SearchScaling {
    /// C = I: every weight and bias starts with standard deviation σ.
    Uniform,
    /// C = diag(s²) with the scales of
    /// [`MlpShape::search_scales`](crate::policy::mlp::MlpShape::search_scales): a weight of a layer with
    /// fan-in k starts with σ · gain / √k, a first-layer weight is further divided by the
    /// reference magnitude of its input (so a reading in [0, 1] whose useful differences are
    /// a few hundredths still moves the first layer), and a bias starts with σ.
    FanIn {
        /// Gain of the weights (2 by default).
        gain: f64,
    },
}

impl Default for SearchScaling {
    /// `FanIn { gain: 2 }`.
    fn default() -> Self {
        SearchScaling::FanIn { gain: 2.0 }
    }
}

impl SearchScaling {
    /// The relative initial standard deviation of every parameter of `architecture`, or
    /// `None` for C = I.
    pub fn initial_stds(self, architecture: Architecture) -> Option<Vec<f64>> {
        match self {
            SearchScaling::Uniform => None,
            SearchScaling::FanIn { gain } => Some(
                architecture
                    .networks()
                    .iter()
                    .flat_map(|(shape, inputs)| shape.search_scales(gain, inputs))
                    .collect(),
            ),
        }
    }
}

/// The scaling of runs checkpointed before [`SearchScaling`] existed.
fn legacy_scaling() -> SearchScaling {
    SearchScaling::Uniform
}

/// Training settings; [`TrainConfig::paper`] is the paper's setting.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// Which network to train.
    pub architecture: Architecture,
    /// Generations of the main phase. Paper: 1000.
    pub generations: u64,
    /// Generations of fine-tuning. Paper: optional; default 200.
    pub fine_tune_generations: u64,
    /// CMA-ES population λ. Paper: 16.
    pub population: usize,
    /// Episodes per candidate. Paper: 8.
    pub episodes_per_candidate: usize,
    /// Initial step size of the main phase. Paper: 0.1.
    pub sigma: f64,
    /// Initial step size of fine-tuning. Paper: 0.01.
    pub fine_tune_sigma: f64,
    /// Covariance model: separable (default for networks) or full (the paper's).
    pub optimizer: Mode,
    /// Spread of the initial search over the parameters. Default: fan-in scaling with
    /// gain 2.
    #[serde(default = "legacy_scaling")]
    pub search_scaling: SearchScaling,
    /// Candidates in mirrored pairs m ± σy with pairwise selection (needs an even
    /// population). Default: true.
    #[serde(default)]
    pub mirrored_sampling: bool,
    /// Master seed of the run.
    pub seed: u64,
    /// Fault scenarios drawn per training episode, with their weights.
    /// Default: `none` only (simple); the seven masks uniformly (fault-tolerant).
    pub faults: Vec<WeightedScenario>,
    /// Candidates kept for validation at the end of a phase. Default 64.
    pub hall_of_fame: usize,
    /// Validation episodes at the end of a phase, spread evenly over the scenarios of
    /// `faults` (rounded up to a multiple of their number). Default 400.
    pub validation_episodes: usize,
    /// How the scenarios of a generation's episodes are drawn. Paper: independently.
    #[serde(default)]
    pub fault_sampling: FaultSampling,
    /// Beyond the paper: a curriculum. The first generations of every main-phase run
    /// draw their scenarios from other weights (for example `none` only) before `faults`
    /// take over. Default: none.
    #[serde(default)]
    pub warmup: Option<Warmup>,
    /// Beyond the paper: where every main-phase run starts. Paper: the origin (not
    /// written then, so settings from before this option read and write the same).
    #[serde(default, skip_serializing_if = "SearchStart::is_origin")]
    pub start: SearchStart,
    /// Beyond the paper: further independent main-phase runs (new optimiser seed, new
    /// episodes, from the start point again). Validation keeps the best solution over all runs,
    /// and fine-tuning starts from it. Default 0.
    #[serde(default)]
    pub restarts: u32,
}

/// How the fault scenarios of a generation's episodes are drawn from their weights.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaultSampling {
    /// Each episode draws its scenario independently (the paper: "a fault mask drawn per
    /// episode").
    #[default]
    Independent,
    /// Systematic sampling: one uniform offset per generation, episode j takes the
    /// quantile (offset + j) / episodes of the weights. Every scenario gets its share of
    /// each generation's episodes, to within one, so the candidates' scores are not
    /// dominated by which scenarios the generation happened to draw.
    Stratified,
}

impl FaultSampling {
    /// Both ways, the default first.
    pub const ALL: [FaultSampling; 2] = [FaultSampling::Independent, FaultSampling::Stratified];

    /// Their names, in [`FaultSampling::ALL`] order.
    pub const NAMES: [&'static str; 2] = ["independent", "stratified"];
}

impl FromStr for FaultSampling {
    type Err = UnknownName;

    /// The way of a name in [`FaultSampling::NAMES`].
    fn from_str(name: &str) -> Result<Self, UnknownName> {
        by_name(
            "fault sampling",
            &FaultSampling::NAMES,
            &FaultSampling::ALL,
            name,
        )
    }
}

/// Where the search starts (see [`TrainConfig::start`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum SearchStart {
    /// All weights 0 (the paper).
    #[default]
    Origin,
    /// The network cloned from a hand-written demonstrator ([`crate::imitation`]): the
    /// scanning demonstrator for the fault-tolerant policy, the reactive controller for the
    /// simple one; on the scenarios of [`TrainConfig::faults`], from the run's seed.
    Imitation(ImitationConfig),
}

impl SearchStart {
    /// The kinds' names: `origin`, and `imitation` with the default cloning settings.
    pub const NAMES: [&'static str; 2] = ["origin", "imitation"];

    /// Whether this is the origin.
    pub fn is_origin(&self) -> bool {
        *self == SearchStart::Origin
    }
}

impl FromStr for SearchStart {
    type Err = UnknownName;

    /// The start of a name in [`SearchStart::NAMES`] (an imitation start with
    /// [`ImitationConfig::default`]).
    fn from_str(name: &str) -> Result<Self, UnknownName> {
        Ok(
            match by_name("start", &SearchStart::NAMES, &[false, true], name)? {
                false => SearchStart::Origin,
                true => SearchStart::Imitation(ImitationConfig::default()),
            },
        )
    }
}

/// The first stage of a curriculum (see [`TrainConfig::warmup`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Warmup {
    /// Generations at the start of every main-phase run that use these scenarios.
    pub generations: u64,
    /// Scenarios and weights of the warm-up generations.
    pub faults: Vec<WeightedScenario>,
}

impl TrainConfig {
    /// The paper's setting for an architecture.
    pub fn paper(architecture: Architecture) -> Self {
        let faults = match architecture {
            Architecture::Simple => WeightedScenario::uniform([FaultScenario::healthy()]),
            Architecture::FaultTolerant => WeightedScenario::uniform(FaultScenario::paper_masks()),
        };
        TrainConfig {
            architecture,
            generations: 1000,
            fine_tune_generations: 200,
            population: 16,
            episodes_per_candidate: 8,
            sigma: 0.1,
            fine_tune_sigma: 0.01,
            optimizer: Mode::Separable,
            search_scaling: SearchScaling::default(),
            mirrored_sampling: true,
            seed: 1,
            faults,
            hall_of_fame: 64,
            validation_episodes: 400,
            fault_sampling: FaultSampling::Independent,
            warmup: None,
            start: SearchStart::Origin,
            restarts: 0,
        }
    }

    /// Generations of a whole run: every main-phase run and fine-tuning.
    pub fn total_generations(&self) -> u64 {
        self.generations * (u64::from(self.restarts) + 1) + self.fine_tune_generations
    }

    /// Checks every setting against its range (see [`limits`]) and the memory the run
    /// would need against [`limits::MAX_TRAINING_BYTES`], and the weights of `faults` and
    /// of the warm-up. A fresh run and a resumed one are checked by this same function.
    pub fn validate(&self) -> Result<(), TrainError> {
        use limits::*;
        use Bound::{Int, Positive};
        check_table(&[
            ("generations", Int(self.generations, 0, MAX_GENERATIONS)),
            (
                "fine_tune_generations",
                Int(self.fine_tune_generations, 0, MAX_GENERATIONS),
            ),
            ("population", Int(self.population as u64, 2, MAX_POPULATION)),
        ])?;
        if self.mirrored_sampling && self.population % 2 == 1 {
            return Err(invalid(
                "population",
                "must be even with mirrored sampling (or turn mirrored_sampling off)",
            ));
        }
        check_table(&[
            (
                "episodes_per_candidate",
                Int(
                    self.episodes_per_candidate as u64,
                    1,
                    MAX_EPISODES_PER_CANDIDATE,
                ),
            ),
            ("sigma", Positive(self.sigma, MAX_SIGMA)),
            ("fine_tune_sigma", Positive(self.fine_tune_sigma, MAX_SIGMA)),
            (
                "hall_of_fame",
                Int(self.hall_of_fame as u64, 1, MAX_HALL_OF_FAME),
            ),
            (
                "validation_episodes",
                Int(self.validation_episodes as u64, 1, MAX_VALIDATION_EPISODES),
            ),
            ("restarts", Int(u64::from(self.restarts), 0, MAX_RESTARTS)),
        ])?;
        if self.restarts > 0 && self.generations == 0 {
            return Err(invalid(
                "restarts",
                "needs main-phase generations (generations ≥ 1)",
            ));
        }
        if let SearchScaling::FanIn { gain } = self.search_scaling {
            check_table(&[("search_scaling.gain", Positive(gain, MAX_GAIN))])?;
        }
        check_weights("faults", &self.faults)?;
        if let Some(w) = &self.warmup {
            check_table(&[("warmup.generations", Int(w.generations, 0, MAX_GENERATIONS))])?;
            check_weights("warmup.faults", &w.faults)?;
        }
        if let SearchStart::Imitation(c) = &self.start {
            self.check_imitation(c)?;
        }
        self.check_memory()
    }

    /// The imitation start's settings (`start.*`).
    fn check_imitation(&self, c: &ImitationConfig) -> Result<(), TrainError> {
        use limits::*;
        use Bound::Int;
        if self.architecture == Architecture::FaultTolerant && c.dagger_rounds > 0 {
            return Err(invalid(
                "start.dagger_rounds",
                "DAgger rounds apply to the simple policy's cloning; use 0 with architecture fault-tolerant",
            ));
        }
        c.reactive
            .check()
            .map_err(|(field, why)| invalid("start.reactive", format!("{field} {why}")))?;
        check_table(&[
            (
                "start.dagger_rounds",
                Int(u64::from(c.dagger_rounds), 0, MAX_IMITATION_DAGGER_ROUNDS),
            ),
            (
                "start.episodes_per_scenario",
                Int(
                    u64::from(c.episodes_per_scenario),
                    1,
                    MAX_IMITATION_EPISODES,
                ),
            ),
            (
                "start.epochs",
                Int(u64::from(c.epochs), 1, MAX_IMITATION_EPOCHS),
            ),
            (
                "start.batch_size",
                Int(c.batch_size as u64, 1, MAX_IMITATION_BATCH),
            ),
        ])?;
        if !(c.learning_rate > 0.0 && c.learning_rate <= 1.0) {
            return Err(invalid(
                "start.learning_rate",
                format!("must lie in (0, 1], got {}", c.learning_rate),
            ));
        }
        Ok(())
    }

    /// The memory the run would need ([`TrainConfig::memory_estimate`]) against
    /// [`limits::MAX_TRAINING_BYTES`].
    fn check_memory(&self) -> Result<(), TrainError> {
        let max = limits::MAX_TRAINING_BYTES;
        let need = self.memory_estimate();
        if need > max {
            return Err(invalid(
                "population",
                format!(
                    "the run would need about {} MiB (population × episodes, hall of fame × validation episodes, the {} covariance), above the limit of {} MiB",
                    need >> 20,
                    match self.optimizer {
                        Mode::Separable => "separable",
                        Mode::Full => "full",
                    },
                    max >> 20
                ),
            ));
        }
        Ok(())
    }

    /// An estimate of the memory (bytes) of a run with these settings, from what grows with
    /// them: the optimiser's λ × n samples (three buffers) and its covariance (n² numbers,
    /// three times, in full mode), the scoring jobs of a generation and of a validation
    /// (16 bytes and a return each), the hall of fame's weights and the history.
    pub fn memory_estimate(&self) -> u64 {
        let n = self.architecture.parameter_count() as u64;
        let population = self.population as u64;
        let hall = self.hall_of_fame as u64 + 2;
        let scenarios = self.faults.len().max(1) as u64;
        let validation = (self.validation_episodes as u64).div_ceil(scenarios) * scenarios;
        let samples = population.saturating_mul(n).saturating_mul(3 * 8);
        let covariance = match self.optimizer {
            Mode::Separable => 4 * 8 * n,
            Mode::Full => n.saturating_mul(n).saturating_mul(3 * 8),
        };
        let jobs = population
            .saturating_mul(self.episodes_per_candidate as u64)
            .max(hall.saturating_mul(validation))
            .saturating_mul(16 + 8 + 48);
        let weights = hall.saturating_mul(n).saturating_mul(2 * 8);
        let history = self.total_generations().saturating_mul(64);
        // A cloning sample: 39 readings, 6 perception targets and flags; at most 61 per
        // demonstrator episode.
        let imitation = match &self.start {
            SearchStart::Origin => 0,
            SearchStart::Imitation(c) => u64::from(c.episodes_per_scenario)
                .saturating_mul(scenarios)
                .saturating_mul(u64::from(c.dagger_rounds) + 1)
                .saturating_mul(61 * 400),
        };
        samples
            .saturating_add(covariance)
            .saturating_add(jobs)
            .saturating_add(weights)
            .saturating_add(history)
            .saturating_add(imitation)
    }
}

/// The documented limits of training settings ([`TrainConfig::validate`]).
pub mod limits {
    /// Most demonstrator episodes per scenario of an imitation start.
    pub const MAX_IMITATION_EPISODES: u64 = 1_000_000;
    /// Most epochs of an imitation start.
    pub const MAX_IMITATION_EPOCHS: u64 = 100_000;
    /// Largest mini-batch of an imitation start.
    pub const MAX_IMITATION_BATCH: u64 = 1_000_000;
    /// Most DAgger rounds of an imitation start.
    pub const MAX_IMITATION_DAGGER_ROUNDS: u64 = 1_000;
    /// Most generations of a phase (main, fine-tuning, warm-up).
    pub const MAX_GENERATIONS: u64 = 10_000_000;
    /// Largest CMA-ES population.
    pub const MAX_POPULATION: u64 = 100_000;
    /// Most episodes per candidate and generation.
    pub const MAX_EPISODES_PER_CANDIDATE: u64 = 100_000;
    /// Largest initial step size (main phase and fine-tuning).
    pub const MAX_SIGMA: f64 = 100.0;
    /// Largest gain of the fan-in scaling.
    pub const MAX_GAIN: f64 = 1000.0;
    /// Largest hall of fame.
    pub const MAX_HALL_OF_FAME: u64 = 10_000;
    /// Most validation episodes.
    pub const MAX_VALIDATION_EPISODES: u64 = 1_000_000;
    /// Most restarts.
    pub const MAX_RESTARTS: u64 = 1000;
    /// Most memory a run may be estimated to need ([`super::TrainConfig::memory_estimate`]):
    /// 2 GiB.
    pub const MAX_TRAINING_BYTES: u64 = 2 << 30;
}

/// Errors of training.
#[derive(Debug, Error)]
pub enum TrainError {
    /// A setting is out of range.
    #[error("invalid training setting `{field}`: {message}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// What is allowed.
        message: String,
    },
    /// The optimiser failed.
    #[error(transparent)]
    Cmaes(#[from] CmaesError),
    /// The environment failed.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// A part of a restored run is invalid: `part` is its field in the checkpoint.
    #[error("`trainer.{part}`: {source}")]
    Restored {
        /// The field of the checkpoint's `trainer` (for example `config`, `sim`, `es`).
        part: String,
        /// What is wrong with it.
        source: Box<TrainError>,
    },
}

pub(super) fn restored(part: impl Into<String>, source: TrainError) -> TrainError {
    TrainError::Restored {
        part: part.into(),
        source: Box::new(source),
    }
}

/// The allowed range of one field in [`TrainConfig::validate`]'s tables.
#[derive(Clone, Copy, Debug)]
enum Bound {
    /// An integer in `[lo, hi]`: (value, lo, hi).
    Int(u64, u64, u64),
    /// A finite number in `(0, hi]`: (value, hi).
    Positive(f64, f64),
}

/// Checks each field of a table of (field, range), in order; the first one out of its
/// range is the error.
fn check_table(fields: &[(&'static str, Bound)]) -> Result<(), TrainError> {
    for &(field, bound) in fields {
        match bound {
            Bound::Int(v, lo, hi) if !(lo..=hi).contains(&v) => {
                return Err(invalid(
                    field,
                    format!("must be an integer in [{lo}, {hi}], got {v}"),
                ));
            }
            Bound::Positive(v, hi) if !(v.is_finite() && v > 0.0 && v <= hi) => {
                return Err(invalid(
                    field,
                    format!("must be a number in (0, {hi}], got {v}"),
                ));
            }
            _ => {}
        }
    }
    Ok(())
}

pub(super) fn invalid(field: &'static str, message: impl Into<String>) -> TrainError {
    TrainError::Invalid {
        field,
        message: message.into(),
    }
}

/// Checks a weighted scenario list of `field`: at least one scenario, weights finite and
/// non-negative with a positive sum.
fn check_weights(field: &'static str, faults: &[WeightedScenario]) -> Result<(), TrainError> {
    if faults.is_empty()
        || faults
            .iter()
            .any(|w| !(w.weight.is_finite() && w.weight >= 0.0))
        || faults.iter().map(|w| w.weight).sum::<f64>() <= 0.0
    {
        return Err(invalid(
            field,
            "needs at least one scenario, with non-negative weights of positive sum",
        ));
    }
    Ok(())
}
