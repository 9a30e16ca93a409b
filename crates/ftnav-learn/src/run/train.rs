//! A training run as data ([`TrainSpec`]: preset, architecture, overrides) and how it
//! begins ([`TrainStart`]: new, resumed from its checkpoint, or either), built into a
//! [`Trainer`] by [`TrainStart::trainer`]; the files a run writes into its folder.

use super::error::RunError;
use super::sim::SimOverrides;
use crate::checkpoint;
use crate::cmaes::Mode;
use crate::policy::file::Architecture;
use crate::preset::Preset;
use crate::train::{FaultSampling, SearchScaling, SearchStart, TrainConfig, Trainer, Warmup};
use ftnav_sim::env::SimConfig;
use ftnav_sim::faults::WeightedScenario;
use ftnav_sim::names::{by_name, UnknownName};
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// The checkpoint of a run in its folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.json";
/// The generation records of a run in its folder, written with each checkpoint.
pub const HISTORY_FILE: &str = "training.csv";
/// The policy file a finished run writes into its folder.
pub const POLICY_FILE: &str = "policy.json";

/// How the initial search is spread over the parameters, without its gain (which
/// [`TrainOverrides::search_gain`] sets).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScalingKind {
    /// [`SearchScaling::Uniform`].
    Uniform,
    /// [`SearchScaling::FanIn`].
    FanIn,
}

impl ScalingKind {
    /// Both kinds, in declaration order.
    pub const ALL: [ScalingKind; 2] = [ScalingKind::Uniform, ScalingKind::FanIn];

    /// Their names, in [`ScalingKind::ALL`] order.
    pub const NAMES: [&'static str; 2] = ["uniform", "fan-in"];
}

impl FromStr for ScalingKind {
    type Err = UnknownName;

    /// The kind of a name in [`ScalingKind::NAMES`].
    fn from_str(name: &str) -> Result<Self, UnknownName> {
        by_name(
            "search scaling",
            &ScalingKind::NAMES,
            &ScalingKind::ALL,
            name,
        )
    }
}

/// Gain of the fan-in scaling when neither the preset nor the overrides give one.
const DEFAULT_FAN_IN_GAIN: f64 = 2.0;

/// What a run changes in its preset's training settings; `None` keeps the preset's.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrainOverrides {
    /// [`TrainConfig::seed`].
    pub seed: Option<u64>,
    /// [`TrainConfig::generations`].
    pub generations: Option<u64>,
    /// [`TrainConfig::fine_tune_generations`].
    pub fine_tune_generations: Option<u64>,
    /// [`TrainConfig::optimizer`].
    pub optimizer: Option<Mode>,
    /// The kind of [`TrainConfig::search_scaling`].
    pub search_scaling: Option<ScalingKind>,
    /// The fan-in gain (default: the preset's, else 2); kept with the preset's fan-in
    /// scaling unless [`TrainOverrides::search_scaling`] makes it uniform.
    pub search_gain: Option<f64>,
    /// [`TrainConfig::mirrored_sampling`].
    pub mirrored_sampling: Option<bool>,
    /// [`TrainConfig::faults`].
    pub faults: Option<Vec<WeightedScenario>>,
    /// [`TrainConfig::fault_sampling`].
    pub fault_sampling: Option<FaultSampling>,
    /// [`TrainConfig::warmup`].
    pub warmup: Option<Warmup>,
    /// [`TrainConfig::start`].
    pub start: Option<SearchStart>,
    /// [`TrainConfig::restarts`].
    pub restarts: Option<u32>,
    /// [`TrainConfig::episodes_per_candidate`].
    pub episodes_per_candidate: Option<usize>,
    /// [`TrainConfig::population`].
    pub population: Option<usize>,
    /// [`TrainConfig::sigma`].
    pub sigma: Option<f64>,
    /// [`TrainConfig::fine_tune_sigma`].
    pub fine_tune_sigma: Option<f64>,
    /// [`TrainConfig::hall_of_fame`].
    pub hall_of_fame: Option<usize>,
    /// [`TrainConfig::validation_episodes`].
    pub validation_episodes: Option<usize>,
}

/// Sets `field` to the override's value if there is one.
fn set<T: Clone>(field: &mut T, over: &Option<T>) {
    if let Some(v) = over {
        *field = v.clone();
    }
}

impl TrainOverrides {
    /// `base` with these overrides.
    pub fn over(&self, base: TrainConfig) -> TrainConfig {
        let mut cfg = base;
        set(&mut cfg.seed, &self.seed);
        set(&mut cfg.generations, &self.generations);
        set(&mut cfg.fine_tune_generations, &self.fine_tune_generations);
        set(&mut cfg.optimizer, &self.optimizer);
        cfg.search_scaling = self.search_scaling_over(cfg.search_scaling);
        set(&mut cfg.mirrored_sampling, &self.mirrored_sampling);
        set(&mut cfg.faults, &self.faults);
        set(&mut cfg.fault_sampling, &self.fault_sampling);
        if let Some(w) = &self.warmup {
            cfg.warmup = Some(w.clone());
        }
        set(&mut cfg.start, &self.start);
        set(&mut cfg.restarts, &self.restarts);
        set(
            &mut cfg.episodes_per_candidate,
            &self.episodes_per_candidate,
        );
        set(&mut cfg.population, &self.population);
        set(&mut cfg.sigma, &self.sigma);
        set(&mut cfg.fine_tune_sigma, &self.fine_tune_sigma);
        set(&mut cfg.hall_of_fame, &self.hall_of_fame);
        set(&mut cfg.validation_episodes, &self.validation_episodes);
        cfg
    }

    fn search_scaling_over(&self, base: SearchScaling) -> SearchScaling {
        let gain = self.search_gain.unwrap_or(match base {
            SearchScaling::FanIn { gain } => gain,
            SearchScaling::Uniform => DEFAULT_FAN_IN_GAIN,
        });
        match (self.search_scaling, base) {
            (Some(ScalingKind::Uniform), _) => SearchScaling::Uniform,
            (Some(ScalingKind::FanIn), _) | (None, SearchScaling::FanIn { .. }) => {
                SearchScaling::FanIn { gain }
            }
            (None, uniform) => uniform,
        }
    }
}

/// A training run: a preset's settings for an architecture, with overrides of the
/// training settings and of the preset's training simulator.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainSpec {
    /// The preset whose settings the run starts from.
    pub preset: Preset,
    /// The network trained.
    pub architecture: Architecture,
    /// Changes to [`Preset::train_config`].
    pub train: TrainOverrides,
    /// Changes to [`Preset::sim_config`] (the training simulator, which holds the reward).
    pub sim: SimOverrides,
}

impl TrainSpec {
    /// The preset's run of `architecture`, unchanged.
    pub fn new(preset: Preset, architecture: Architecture) -> Self {
        TrainSpec {
            preset,
            architecture,
            train: TrainOverrides::default(),
            sim: SimOverrides::default(),
        }
    }

    /// The run's training settings.
    pub fn train_config(&self) -> TrainConfig {
        self.train.over(self.preset.train_config(self.architecture))
    }

    /// The run's training simulator.
    pub fn sim_config(&self) -> Result<SimConfig, RunError> {
        self.sim.over(self.preset.sim_config(self.architecture))
    }

    /// A new run (this computes the imitation start, if the run has one).
    pub fn trainer(&self) -> Result<Trainer, RunError> {
        Ok(Trainer::new(self.train_config(), self.sim_config()?)?)
    }
}

/// How a training run begins.
#[derive(Clone, Debug, PartialEq)]
pub enum TrainStart {
    /// A new run.
    New(TrainSpec),
    /// The run checkpointed in the folder, with the settings it was saved with.
    Resume(PathBuf),
    /// The run checkpointed in `dir` if there is one — it must hold `spec`'s settings —
    /// else a new run of `spec`.
    ResumeOrNew {
        /// The run's folder.
        dir: PathBuf,
        /// The run.
        spec: TrainSpec,
    },
}

impl TrainStart {
    /// The trainer, ready for its next generation.
    pub fn trainer(&self) -> Result<Trainer, RunError> {
        match self {
            TrainStart::New(spec) => spec.trainer(),
            TrainStart::Resume(dir) => load_checkpoint(dir),
            TrainStart::ResumeOrNew { dir, spec } => {
                if !dir.join(CHECKPOINT_FILE).exists() {
                    return spec.trainer();
                }
                let trainer = load_checkpoint(dir)?;
                if trainer.config() != &spec.train_config()
                    || trainer.sim() != &spec.sim_config()?
                {
                    return Err(RunError::OtherSettings {
                        path: dir.display().to_string(),
                    });
                }
                Ok(trainer)
            }
        }
    }
}

/// The run checkpointed in `dir`, read through the same validation as a new run.
fn load_checkpoint(dir: &Path) -> Result<Trainer, RunError> {
    let path = dir.join(CHECKPOINT_FILE);
    let shown = path.display().to_string();
    let text = ftnav_sim::files::read_input(&path, checkpoint::MAX_CHECKPOINT_BYTES).map_err(
        |source| RunError::ReadCheckpoint {
            path: shown.clone(),
            source,
        },
    )?;
    checkpoint::from_json(&text).map_err(|source| RunError::Checkpoint {
        path: shown,
        source,
    })
}

/// The files of a checkpoint, to be written together (both or neither):
/// [`CHECKPOINT_FILE`] and [`HISTORY_FILE`]; `ftnav_version` tags the checkpoint.
pub fn checkpoint_files(
    trainer: &Trainer,
    ftnav_version: &str,
) -> Result<[(&'static str, Vec<u8>); 2], serde_json::Error> {
    Ok([
        (
            CHECKPOINT_FILE,
            checkpoint::to_json(trainer, ftnav_version)?,
        ),
        (HISTORY_FILE, trainer.training_csv().into_bytes()),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftnav_sim::faults::FaultScenario;

    #[test]
    fn the_settings_kinds_read_from_their_names() {
        assert_eq!("sep".parse(), Ok(Mode::Separable));
        assert_eq!("full".parse(), Ok(Mode::Full));
        for m in Mode::ALL {
            assert_eq!(m.name().parse(), Ok(m));
        }
        assert_eq!("uniform".parse(), Ok(ScalingKind::Uniform));
        assert_eq!("fan-in".parse(), Ok(ScalingKind::FanIn));
        assert_eq!("independent".parse(), Ok(FaultSampling::Independent));
        assert_eq!("stratified".parse(), Ok(FaultSampling::Stratified));
        assert_eq!("origin".parse(), Ok(SearchStart::Origin));
        assert_eq!(
            "imitation".parse(),
            Ok(SearchStart::Imitation(
                crate::imitation::ImitationConfig::default()
            ))
        );
        let e = "diagonal".parse::<Mode>().unwrap_err().to_string();
        assert_eq!(e, "unknown optimizer `diagonal`; valid: sep, full");
        let e = "fanin".parse::<ScalingKind>().unwrap_err().to_string();
        assert_eq!(e, "unknown search scaling `fanin`; valid: uniform, fan-in");
    }

    #[test]
    fn no_overrides_is_the_preset() {
        for p in Preset::ALL {
            for a in [Architecture::Simple, Architecture::FaultTolerant] {
                let spec = TrainSpec::new(p, a);
                assert_eq!(spec.train_config(), p.train_config(a));
                assert_eq!(spec.sim_config().unwrap(), p.sim_config(a));
            }
        }
    }

    #[test]
    fn overrides_replace_only_what_they_set() {
        let base = Preset::Paper.train_config(Architecture::FaultTolerant);
        let o = TrainOverrides {
            seed: Some(7),
            generations: Some(3),
            population: Some(4),
            mirrored_sampling: Some(false),
            faults: Some(WeightedScenario::uniform([FaultScenario::healthy()])),
            ..TrainOverrides::default()
        };
        let cfg = o.over(base.clone());
        assert_eq!((cfg.seed, cfg.generations, cfg.population), (7, 3, 4));
        assert!(!cfg.mirrored_sampling);
        assert_eq!(cfg.faults.len(), 1);
        assert_eq!(cfg.fine_tune_generations, base.fine_tune_generations);
        assert_eq!(cfg.sigma, base.sigma);
        assert_eq!(TrainOverrides::default().over(base.clone()), base);
    }

    #[test]
    fn the_search_gain_follows_the_scaling() {
        let fan_in = |gain| SearchScaling::FanIn { gain };
        let o = |kind, gain| TrainOverrides {
            search_scaling: kind,
            search_gain: gain,
            ..TrainOverrides::default()
        };
        assert_eq!(
            o(None, Some(3.0)).search_scaling_over(fan_in(1.5)),
            fan_in(3.0)
        );
        assert_eq!(o(None, None).search_scaling_over(fan_in(1.5)), fan_in(1.5));
        assert_eq!(
            o(None, Some(3.0)).search_scaling_over(SearchScaling::Uniform),
            SearchScaling::Uniform
        );
        assert_eq!(
            o(Some(ScalingKind::FanIn), None).search_scaling_over(SearchScaling::Uniform),
            fan_in(DEFAULT_FAN_IN_GAIN)
        );
        assert_eq!(
            o(Some(ScalingKind::Uniform), Some(3.0)).search_scaling_over(fan_in(1.5)),
            SearchScaling::Uniform
        );
    }
}
