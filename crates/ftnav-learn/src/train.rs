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

use crate::cmaes::{Cmaes, CmaesError, CmaesOptions, Mode};
use crate::eval::config_for;
use crate::policy::file::Architecture;
use crate::policy::Policy;
use ftnav_sim::env::{Env, EnvError, ResetOptions, SimConfig};
use ftnav_sim::faults::{FaultScenario, FaultSpec, WeightedScenario};
use ftnav_sim::rng::{derive_seed, stream};
use rand::Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::time::Instant;
use thiserror::Error;

/// Stream tags of training randomness.
mod tags {
    pub const EPISODE: u64 = 11;
    pub const MASK: u64 = 12;
    pub const VALIDATION: u64 = 13;
    pub const OPTIMIZER: u64 = 14;
}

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
    /// Beyond the paper: further independent main-phase runs (new optimiser seed, new
    /// episodes, from the origin again). Validation keeps the best solution over all runs,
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
        let int = |field: &'static str, v: u64, lo: u64, hi: u64| {
            if (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(invalid(
                    field,
                    format!("must be an integer in [{lo}, {hi}], got {v}"),
                ))
            }
        };
        let real = |field: &'static str, v: f64, hi: f64| {
            if v.is_finite() && v > 0.0 && v <= hi {
                Ok(())
            } else {
                Err(invalid(
                    field,
                    format!("must be a number in (0, {hi}], got {v}"),
                ))
            }
        };
        int("generations", self.generations, 0, MAX_GENERATIONS)?;
        int(
            "fine_tune_generations",
            self.fine_tune_generations,
            0,
            MAX_GENERATIONS,
        )?;
        int("population", self.population as u64, 2, MAX_POPULATION)?;
        if self.mirrored_sampling && self.population % 2 == 1 {
            return Err(invalid(
                "population",
                "must be even with mirrored sampling (or turn mirrored_sampling off)",
            ));
        }
        int(
            "episodes_per_candidate",
            self.episodes_per_candidate as u64,
            1,
            MAX_EPISODES_PER_CANDIDATE,
        )?;
        real("sigma", self.sigma, MAX_SIGMA)?;
        real("fine_tune_sigma", self.fine_tune_sigma, MAX_SIGMA)?;
        int(
            "hall_of_fame",
            self.hall_of_fame as u64,
            1,
            MAX_HALL_OF_FAME,
        )?;
        int(
            "validation_episodes",
            self.validation_episodes as u64,
            1,
            MAX_VALIDATION_EPISODES,
        )?;
        int("restarts", u64::from(self.restarts), 0, MAX_RESTARTS)?;
        if self.restarts > 0 && self.generations == 0 {
            return Err(invalid(
                "restarts",
                "needs main-phase generations (generations ≥ 1)",
            ));
        }
        if let SearchScaling::FanIn { gain } = self.search_scaling {
            real("search_scaling.gain", gain, MAX_GAIN)?;
        }
        check_weights("faults", &self.faults)?;
        if let Some(w) = &self.warmup {
            int("warmup.generations", w.generations, 0, MAX_GENERATIONS)?;
            check_weights("warmup.faults", &w.faults)?;
        }
        let need = self.memory_estimate();
        if need > MAX_TRAINING_BYTES {
            return Err(invalid(
                "population",
                format!(
                    "the run would need about {} MiB (population × episodes, hall of fame × validation episodes, the {} covariance), above the limit of {} MiB",
                    need >> 20,
                    match self.optimizer {
                        Mode::Separable => "separable",
                        Mode::Full => "full",
                    },
                    MAX_TRAINING_BYTES >> 20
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
        samples
            .saturating_add(covariance)
            .saturating_add(jobs)
            .saturating_add(weights)
            .saturating_add(history)
    }
}

/// Largest step size σ of a restored optimiser (it adapts during a run; a checkpoint with
/// a larger one was edited).
const MAX_RESTORED_SIGMA: f64 = 1e6;

/// The documented limits of training settings ([`TrainConfig::validate`]).
pub mod limits {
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

fn restored(part: impl Into<String>, source: TrainError) -> TrainError {
    TrainError::Restored {
        part: part.into(),
        source: Box::new(source),
    }
}

fn invalid(field: &'static str, message: impl Into<String>) -> TrainError {
    TrainError::Invalid {
        field,
        message: message.into(),
    }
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

/// One training episode: its seed and faults.
#[derive(Clone, Debug)]
struct EpisodeSpec {
    seed: u64,
    faults: FaultSpec,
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

/// The index whose weight interval holds `u` ∈ [0, Σw).
fn pick_weighted(weights: &[WeightedScenario], mut u: f64) -> usize {
    for (i, w) in weights.iter().enumerate() {
        if u < w.weight {
            return i;
        }
        u -= w.weight;
    }
    weights.len() - 1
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
}

impl Trainer {
    /// Starts a run.
    pub fn new(config: TrainConfig, sim: SimConfig) -> Result<Self, TrainError> {
        config.validate()?;
        sim.check_runnable()?;
        let n = config.architecture.parameter_count();
        let options = CmaesOptions {
            initial_stds: config.search_scaling.initial_stds(config.architecture),
            mirrored: config.mirrored_sampling,
            mode: config.optimizer,
            sigma0: config.sigma,
            population: Some(config.population),
            seed: derive_seed(config.seed, &[tags::OPTIMIZER, 0]),
            ..CmaesOptions::new(n)
        };
        let es = Cmaes::new(options, &vec![0.0; n])?;
        let mut t = Trainer {
            config,
            sim,
            phase: Phase::Main,
            phase_generation: 0,
            generation: 0,
            es,
            hall: Vec::new(),
            chosen: None,
            history: Vec::new(),
            run: 0,
        };
        if t.config.generations == 0 {
            t.finish_phase()?;
        }
        Ok(t)
    }

    /// Checks a deserialized run with the same functions as [`Trainer::new`] (the settings
    /// with [`TrainConfig::validate`], the simulator with [`SimConfig::check_runnable`]),
    /// then that the optimiser state, the hall of fame, the chosen solution and the
    /// counters fit those settings. Errors name the field of the checkpoint
    /// (`trainer.config`, `trainer.sim`, `trainer.es`, …). [`checkpoint::from_json`]
    /// (the only way to read a checkpoint) calls it.
    ///
    /// [`checkpoint::from_json`]: crate::checkpoint::from_json
    pub fn validate_restored(&self) -> Result<(), TrainError> {
        self.config.validate().map_err(|e| restored("config", e))?;
        self.sim
            .check_runnable()
            .map_err(|e| restored("sim", e.into()))?;
        self.check_state()
    }

    /// The consistency of the run's state with its settings (see [`Trainer::validate_restored`]).
    fn check_state(&self) -> Result<(), TrainError> {
        let cfg = &self.config;
        let n = cfg.architecture.parameter_count();
        let bad = |part: &str, message: String| restored(part, invalid("state", message));
        let options = self.es.options();
        if options.dim != n {
            return Err(bad(
                "es",
                format!(
                    "the optimiser has {} dimensions; a {} policy has {n} weights",
                    options.dim,
                    cfg.architecture.name()
                ),
            ));
        }
        if self.es.lambda() != cfg.population {
            return Err(bad(
                "es",
                format!(
                    "the optimiser's population is {}; `config.population` is {}",
                    self.es.lambda(),
                    cfg.population
                ),
            ));
        }
        if options.mode != cfg.optimizer {
            return Err(bad(
                "es",
                format!(
                    "the optimiser's covariance is {:?}; `config.optimizer` is {:?}",
                    options.mode, cfg.optimizer
                ),
            ));
        }
        if options.mirrored != cfg.mirrored_sampling {
            return Err(bad(
                "es",
                "the optimiser's mirrored sampling differs from `config.mirrored_sampling`".into(),
            ));
        }
        if options.initial_stds != cfg.search_scaling.initial_stds(cfg.architecture) {
            return Err(bad(
                "es",
                "the optimiser's initial scales differ from `config.search_scaling`".into(),
            ));
        }
        // σ adapts during a run, but never by hundreds of orders of magnitude.
        let sigma = self.es.sigma();
        if !(sigma > 0.0 && sigma <= MAX_RESTORED_SIGMA) {
            return Err(bad(
                "es",
                format!("the optimiser's σ is {sigma}; it must be in (0, {MAX_RESTORED_SIGMA}]"),
            ));
        }
        if self.es.mean().iter().any(|m| !m.is_finite()) {
            return Err(bad(
                "es",
                "the optimiser's mean has a value that is not finite".into(),
            ));
        }
        if self.hall.len() > cfg.hall_of_fame {
            return Err(bad(
                "hall",
                format!(
                    "holds {} candidates; `config.hall_of_fame` is {}",
                    self.hall.len(),
                    cfg.hall_of_fame
                ),
            ));
        }
        let candidates = self
            .hall
            .iter()
            .enumerate()
            .map(|(i, c)| (format!("hall[{i}]"), c))
            .chain(self.chosen.iter().map(|c| ("chosen".to_string(), c)));
        for (part, c) in candidates {
            if c.weights.len() != n {
                return Err(bad(
                    &part,
                    format!(
                        "has {} weights; a {} policy has {n}",
                        c.weights.len(),
                        cfg.architecture.name()
                    ),
                ));
            }
            if c.weights.iter().any(|w| !w.is_finite()) {
                return Err(bad(
                    &part,
                    "has a weight that is not a finite number".into(),
                ));
            }
        }
        let limit = self.phase_limit();
        if self.phase != Phase::Done && self.phase_generation >= limit {
            return Err(bad(
                "phase_generation",
                format!(
                    "is {}; the phase has {limit} generations",
                    self.phase_generation
                ),
            ));
        }
        if self.run > cfg.restarts {
            return Err(bad(
                "run",
                format!("is {}; `config.restarts` is {}", self.run, cfg.restarts),
            ));
        }
        let needs_chosen = self.phase != Phase::Main || self.run > 0;
        if needs_chosen && self.chosen.is_none() {
            return Err(bad(
                "chosen",
                format!(
                    "is missing, but the run is past its first main phase ({})",
                    self.phase.name()
                ),
            ));
        }
        if self.history.len() as u64 != self.generation {
            return Err(bad(
                "history",
                format!(
                    "has {} generations; `generation` is {}",
                    self.history.len(),
                    self.generation
                ),
            ));
        }
        if self.generation > cfg.total_generations() {
            return Err(bad(
                "generation",
                format!(
                    "is {}; the run has {} generations",
                    self.generation,
                    cfg.total_generations()
                ),
            ));
        }
        Ok(())
    }

    /// The settings.
    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    /// The simulator settings.
    pub fn sim(&self) -> &SimConfig {
        &self.sim
    }

    /// Current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Generations run so far, over both phases.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Generations of the whole run.
    pub fn total_generations(&self) -> u64 {
        self.config.generations + self.config.fine_tune_generations
    }

    /// One record per generation so far.
    pub fn history(&self) -> &[GenerationRecord] {
        &self.history
    }

    /// The chosen solution (after the main phase has ended).
    pub fn chosen(&self) -> Option<&Candidate> {
        self.chosen.as_ref()
    }

    /// Whether the run is finished.
    pub fn is_done(&self) -> bool {
        self.phase == Phase::Done
    }

    fn phase_limit(&self) -> u64 {
        match self.phase {
            Phase::Main => self.config.generations,
            Phase::FineTune => self.config.fine_tune_generations,
            Phase::Done => 0,
        }
    }

    /// The stream tag of a phase's episodes: the phase's number, and for the further
    /// main-phase runs of [`TrainConfig::restarts`] 100 + the run's index.
    fn episode_tag(&self, phase: Phase) -> u64 {
        match phase {
            Phase::Main if self.run > 0 => 100 + u64::from(self.run),
            _ => phase as u64,
        }
    }

    /// The episodes of generation `g` of a phase.
    fn generation_episodes(&self, phase: Phase, g: u64) -> Vec<EpisodeSpec> {
        let tag = self.episode_tag(phase);
        let faults = match &self.config.warmup {
            Some(w) if phase == Phase::Main && g < w.generations => &w.faults,
            _ => &self.config.faults,
        };
        let total: f64 = faults.iter().map(|w| w.weight).sum();
        let episodes = self.config.episodes_per_candidate as u64;
        let offset = match self.config.fault_sampling {
            FaultSampling::Independent => 0.0,
            FaultSampling::Stratified => {
                stream(self.config.seed, &[tags::MASK, tag, g]).random::<f64>()
            }
        };
        (0..episodes)
            .map(|j| {
                let seed = derive_seed(self.config.seed, &[tags::EPISODE, tag, g, j]);
                let u = match self.config.fault_sampling {
                    FaultSampling::Independent => {
                        stream(self.config.seed, &[tags::MASK, tag, g, j]).random::<f64>()
                    }
                    FaultSampling::Stratified => (offset + j as f64) / episodes as f64,
                };
                let scenario = pick_weighted(faults, u * total);
                EpisodeSpec {
                    seed,
                    faults: faults[scenario].scenario.spec.clone(),
                }
            })
            .collect()
    }

    /// Validation episodes: a fixed set, the same for every phase.
    fn validation_episodes(&self) -> Vec<EpisodeSpec> {
        let scenarios = &self.config.faults;
        let per_fault = self
            .config
            .validation_episodes
            .div_ceil(scenarios.len())
            .max(1);
        (0..scenarios.len())
            .flat_map(|s| (0..per_fault as u64).map(move |j| (s, j)))
            .map(|(s, j)| EpisodeSpec {
                seed: derive_seed(self.config.seed, &[tags::VALIDATION, s as u64, j]),
                faults: scenarios[s].scenario.spec.clone(),
            })
            .collect()
    }

    /// Mean returns of every candidate over the same episodes, in parallel.
    fn score(
        &self,
        candidates: &[Arc<[f64]>],
        episodes: &[EpisodeSpec],
    ) -> Result<Vec<f64>, TrainError> {
        let arch = self.config.architecture;
        let probe = arch.build(&candidates[0]);
        let cfg = config_for(probe.as_ref(), &self.sim);
        let template = Env::new(cfg)?;
        let jobs: Vec<(usize, usize)> = (0..candidates.len())
            .flat_map(|c| (0..episodes.len()).map(move |e| (c, e)))
            .collect();
        let returns: Result<Vec<f64>, EnvError> = jobs
            .par_iter()
            .map_init(
                || template.clone(),
                |env, &(c, e)| {
                    let mut policy = arch.build(&candidates[c]);
                    let ep = &episodes[e];
                    let opts = ResetOptions {
                        seed: ep.seed,
                        maze_seed: None,
                        start: None,
                        faults: ep.faults.clone(),
                    };
                    run_episode(env, policy.as_mut(), &opts)
                },
            )
            .collect();
        let returns = returns?;
        let per = episodes.len();
        Ok(returns
            .chunks_exact(per)
            .map(|r| r.iter().sum::<f64>() / per as f64)
            .collect())
    }

    /// Runs one generation (or ends a phase); returns its record, if a generation ran.
    pub fn step(&mut self) -> Result<Option<GenerationRecord>, TrainError> {
        if self.phase == Phase::Done {
            return Ok(None);
        }
        let started = Instant::now();
        let n = self.es.dim();
        let population: Vec<Arc<[f64]>> = self.es.ask().chunks_exact(n).map(Arc::from).collect();
        let episodes = self.generation_episodes(self.phase, self.phase_generation);
        let scores = self.score(&population, &episodes)?;
        let fitness: Vec<f64> = scores.iter().map(|s| -s).collect();
        self.es.tell(&fitness)?;
        self.phase_generation += 1;
        self.generation += 1;
        for (w, &s) in population.iter().zip(&scores) {
            self.admit(Candidate {
                weights: w.to_vec(),
                score: s,
                generation: self.generation,
            });
        }
        let mut sorted = scores.clone();
        sorted.sort_by(f64::total_cmp);
        let k = sorted.len();
        let median = if k % 2 == 1 {
            sorted[k / 2]
        } else {
            0.5 * (sorted[k / 2 - 1] + sorted[k / 2])
        };
        let record = GenerationRecord {
            generation: self.generation,
            phase: self.phase,
            best: sorted[k - 1],
            mean: scores.iter().sum::<f64>() / k as f64,
            median,
            worst: sorted[0],
            sigma: self.es.sigma(),
            seconds: started.elapsed().as_secs_f64(),
        };
        self.history.push(record.clone());
        if self.phase_generation >= self.phase_limit() {
            self.finish_phase()?;
        }
        Ok(Some(record))
    }

    /// Keeps the best `hall_of_fame` candidates by score (ties: the earlier stays).
    fn admit(&mut self, c: Candidate) {
        let cap = self.config.hall_of_fame;
        if self.hall.len() == cap && self.hall.last().is_some_and(|w| w.score >= c.score) {
            return;
        }
        let pos = self.hall.partition_point(|h| h.score >= c.score);
        self.hall.insert(pos, c);
        self.hall.truncate(cap);
    }

    /// Validates the hall of fame and the distribution mean, chooses, and moves on to the
    /// next phase.
    fn finish_phase(&mut self) -> Result<(), TrainError> {
        let mut contenders: Vec<Candidate> = std::mem::take(&mut self.hall);
        if let Some(c) = self.chosen.take() {
            contenders.insert(0, c);
        }
        // The distribution mean: never scored during the phase, but often better than any
        // sampled candidate (it averages out the perturbations). With no generation run it
        // is the start point.
        contenders.push(Candidate {
            weights: self.es.mean().to_vec(),
            score: f64::NAN,
            generation: self.generation,
        });
        let episodes = self.validation_episodes();
        let weights: Vec<Arc<[f64]>> = contenders
            .iter()
            .map(|c| Arc::from(&c.weights[..]))
            .collect();
        let scores = self.score(&weights, &episodes)?;
        let (best, score) =
            scores
                .iter()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |(bi, bs), (i, &s)| {
                    if s > bs {
                        (i, s)
                    } else {
                        (bi, bs)
                    }
                });
        let mut chosen = contenders.swap_remove(best);
        chosen.score = score;
        let next = match self.phase {
            Phase::Main if self.run < self.config.restarts => Phase::Main,
            Phase::Main if self.config.fine_tune_generations > 0 => Phase::FineTune,
            _ => Phase::Done,
        };
        if next == Phase::Main {
            // A new independent run from the start point, with its own optimiser stream.
            self.run += 1;
            let options = CmaesOptions {
                seed: derive_seed(self.config.seed, &[tags::OPTIMIZER, 2, u64::from(self.run)]),
                ..self.es.options().clone()
            };
            let n = self.es.dim();
            self.es = Cmaes::new(options, &vec![0.0; n])?;
        }
        if next == Phase::FineTune {
            let options = CmaesOptions {
                sigma0: self.config.fine_tune_sigma,
                seed: derive_seed(self.config.seed, &[tags::OPTIMIZER, 1]),
                ..self.es.options().clone()
            };
            self.es = Cmaes::new(options, &chosen.weights)?;
        }
        self.chosen = Some(chosen);
        self.phase = next;
        self.phase_generation = 0;
        Ok(())
    }

    /// `training.csv`: a header and one row per generation.
    pub fn training_csv(&self) -> String {
        crate::history::write_training_csv(&self.history)
    }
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
mod tests {
    use super::*;

    fn tiny(arch: Architecture) -> TrainConfig {
        TrainConfig {
            generations: 3,
            fine_tune_generations: 2,
            population: 4,
            episodes_per_candidate: 2,
            hall_of_fame: 2,
            validation_episodes: 7,
            ..TrainConfig::paper(arch)
        }
    }

    fn run_to_end(mut t: Trainer) -> Trainer {
        while t.step().unwrap().is_some() {}
        t
    }

    #[test]
    fn a_run_goes_through_both_phases() {
        let t = run_to_end(Trainer::new(tiny(Architecture::Simple), SimConfig::default()).unwrap());
        assert!(t.is_done());
        assert_eq!(t.history().len(), 5);
        assert_eq!(t.history()[2].phase, Phase::Main);
        assert_eq!(t.history()[3].phase, Phase::FineTune);
        let c = t.chosen().unwrap();
        assert_eq!(c.weights.len(), 1122);
        assert!(c.score.is_finite());
    }

    #[test]
    fn a_resumed_run_is_bit_identical() {
        let cfg = tiny(Architecture::FaultTolerant);
        let full = run_to_end(Trainer::new(cfg.clone(), SimConfig::default()).unwrap());
        let mut part = Trainer::new(cfg, SimConfig::default()).unwrap();
        part.step().unwrap();
        part.step().unwrap();
        let text = serde_json::to_string(&part).unwrap();
        drop(part);
        let resumed: Trainer = serde_json::from_str(&text).unwrap();
        let resumed = run_to_end(resumed);
        assert_eq!(resumed.chosen(), full.chosen());
        let strip = |t: &Trainer| -> Vec<GenerationRecord> {
            t.history()
                .iter()
                .map(|r| GenerationRecord {
                    seconds: 0.0,
                    ..r.clone()
                })
                .collect()
        };
        assert_eq!(strip(&resumed), strip(&full));
    }

    #[test]
    fn training_is_bit_identical_for_any_thread_count() {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                run_to_end(Trainer::new(tiny(Architecture::Simple), SimConfig::default()).unwrap())
            })
        };
        let (one, three) = (run(1), run(3));
        assert_eq!(one.chosen(), three.chosen());
        assert_eq!(
            one.history()
                .iter()
                .map(|r| r.mean.to_bits())
                .collect::<Vec<_>>(),
            three
                .history()
                .iter()
                .map(|r| r.mean.to_bits())
                .collect::<Vec<_>>()
        );
    }

    #[test]
    fn generation_episodes_are_shared_by_candidates_and_new_each_generation() {
        let t = Trainer::new(tiny(Architecture::FaultTolerant), SimConfig::default()).unwrap();
        let a = t.generation_episodes(Phase::Main, 0);
        let b = t.generation_episodes(Phase::Main, 1);
        assert_eq!(a.len(), 2);
        assert_ne!(a[0].seed, b[0].seed);
        assert_eq!(a[0].seed, t.generation_episodes(Phase::Main, 0)[0].seed);
    }

    #[test]
    fn stratified_sampling_gives_every_scenario_its_share_of_each_generation() {
        let cfg = TrainConfig {
            episodes_per_candidate: 14,
            fault_sampling: FaultSampling::Stratified,
            ..tiny(Architecture::FaultTolerant)
        };
        let t = Trainer::new(cfg, SimConfig::default()).unwrap();
        for g in 0..5 {
            let eps = t.generation_episodes(Phase::Main, g);
            for w in &t.config.faults {
                let s = &w.scenario;
                let n = eps.iter().filter(|e| e.faults == s.spec).count();
                assert_eq!(n, 2, "generation {g}, {}", s.name);
            }
        }
    }

    #[test]
    fn warm_up_generations_train_on_their_own_scenarios_then_the_faults_take_over() {
        let cfg = TrainConfig {
            episodes_per_candidate: 21,
            warmup: Some(Warmup {
                generations: 2,
                faults: WeightedScenario::uniform([FaultScenario::healthy()]),
            }),
            ..tiny(Architecture::FaultTolerant)
        };
        let t = Trainer::new(cfg, SimConfig::default()).unwrap();
        let healthy = FaultSpec::healthy();
        for g in 0..2 {
            let eps = t.generation_episodes(Phase::Main, g);
            assert!(eps.iter().all(|e| e.faults == healthy), "generation {g}");
        }
        let later = t.generation_episodes(Phase::Main, 2);
        assert!(later.iter().any(|e| e.faults != healthy));
        // Fine-tuning trains on the faults from its first generation.
        let fine = t.generation_episodes(Phase::FineTune, 0);
        assert!(fine.iter().any(|e| e.faults != healthy));
        // Warm-up scenarios are checked like the faults.
        let bad = TrainConfig {
            warmup: Some(Warmup {
                generations: 2,
                faults: Vec::new(),
            }),
            ..tiny(Architecture::FaultTolerant)
        };
        let e = Trainer::new(bad, SimConfig::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("`warmup.faults`"), "{e}");
    }

    #[test]
    fn restarts_run_the_main_phase_again_and_keep_the_best_and_resume_bit_identically() {
        let cfg = TrainConfig {
            restarts: 2,
            fault_sampling: FaultSampling::Stratified,
            warmup: Some(Warmup {
                generations: 1,
                faults: WeightedScenario::uniform([FaultScenario::healthy()]),
            }),
            ..tiny(Architecture::FaultTolerant)
        };
        assert_eq!(cfg.total_generations(), 3 * 3 + 2);
        let full = run_to_end(Trainer::new(cfg.clone(), SimConfig::default()).unwrap());
        assert_eq!(full.history().len(), 11);
        let main: Vec<Phase> = full.history()[..9].iter().map(|r| r.phase).collect();
        assert!(main.iter().all(|p| *p == Phase::Main));
        let mut part = Trainer::new(cfg, SimConfig::default()).unwrap();
        for _ in 0..5 {
            part.step().unwrap();
        }
        let resumed: Trainer =
            serde_json::from_str(&serde_json::to_string(&part).unwrap()).unwrap();
        let resumed = run_to_end(resumed);
        assert_eq!(resumed.chosen(), full.chosen());
        let means = |t: &Trainer| {
            t.history()
                .iter()
                .map(|r| r.mean.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(means(&resumed), means(&full));
        // The runs see different episodes.
        let t = Trainer::new(
            TrainConfig {
                restarts: 1,
                ..tiny(Architecture::Simple)
            },
            SimConfig::default(),
        )
        .unwrap();
        let mut second = Trainer::new(
            TrainConfig {
                restarts: 1,
                ..tiny(Architecture::Simple)
            },
            SimConfig::default(),
        )
        .unwrap();
        second.run = 1;
        assert_ne!(
            t.generation_episodes(Phase::Main, 0)[0].seed,
            second.generation_episodes(Phase::Main, 0)[0].seed
        );
    }

    #[test]
    fn fan_in_scaling_covers_every_parameter() {
        for arch in [Architecture::Simple, Architecture::FaultTolerant] {
            assert_eq!(SearchScaling::Uniform.initial_stds(arch), None);
            let s = SearchScaling::FanIn { gain: 2.0 }
                .initial_stds(arch)
                .unwrap();
            assert_eq!(s.len(), arch.parameter_count());
            assert!(s.iter().all(|v| v.is_finite() && *v > 0.0));
        }
        // Simple policy: the weight from the front reading (input 1) to the first hidden
        // unit, and the first output bias.
        let s = SearchScaling::FanIn { gain: 2.0 }
            .initial_stds(Architecture::Simple)
            .unwrap();
        assert_eq!(s[1], 2.0 / 8f64.sqrt() / 0.1);
        assert_eq!(s[6], 2.0 / 8f64.sqrt());
        assert_eq!(s[1122 - 2], 1.0);
    }

    #[test]
    fn the_optimiser_options_change_the_run_and_old_checkpoints_keep_theirs() {
        let base = tiny(Architecture::Simple);
        let uniform = TrainConfig {
            search_scaling: SearchScaling::Uniform,
            mirrored_sampling: false,
            ..base.clone()
        };
        let a = run_to_end(Trainer::new(base, SimConfig::default()).unwrap());
        let b = run_to_end(Trainer::new(uniform.clone(), SimConfig::default()).unwrap());
        assert_ne!(a.chosen(), b.chosen());
        // A configuration written before the fields existed reads as uniform scaling and
        // independent sampling.
        let mut json = serde_json::to_value(&uniform).unwrap();
        json.as_object_mut().unwrap().remove("search_scaling");
        json.as_object_mut().unwrap().remove("mirrored_sampling");
        let back: TrainConfig = serde_json::from_value(json).unwrap();
        assert_eq!(back, uniform);
    }

    #[test]
    fn bad_settings_name_the_field() {
        let mut c = tiny(Architecture::Simple);
        c.population = 1;
        let e = Trainer::new(c, SimConfig::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("`population`"), "{e}");
        let mut c = tiny(Architecture::Simple);
        c.population = 5;
        let e = Trainer::new(c, SimConfig::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("`population`") && e.contains("even"), "{e}");
        let mut c = tiny(Architecture::Simple);
        c.search_scaling = SearchScaling::FanIn { gain: 0.0 };
        let e = Trainer::new(c, SimConfig::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("`search_scaling.gain`"), "{e}");
        let mut c = tiny(Architecture::Simple);
        c.faults[0].weight = -1.0;
        let e = Trainer::new(c, SimConfig::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("`faults`"), "{e}");
        // A misspelt scenario fails where the settings are read.
        let mut json = serde_json::to_value(tiny(Architecture::Simple)).unwrap();
        json["faults"] = serde_json::json!([["frnt", 1.0]]);
        let e = serde_json::from_value::<TrainConfig>(json)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`frnt`"), "{e}");
    }
}
