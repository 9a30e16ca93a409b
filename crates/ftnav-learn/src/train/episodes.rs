//! The episodes candidates are scored on (a generation's, with their fault scenarios
//! drawn from the weights, and validation's fixed set) and the parallel scoring jobs.

use super::{run_episode, tags, FaultSampling, Phase, TrainError, Trainer};
use crate::eval::config_for;
use ftnav_sim::env::{Env, EnvError, ResetOptions};
use ftnav_sim::faults::{FaultSpec, WeightedScenario};
use ftnav_sim::rng::{derive_seed, stream};
use rand::Rng;
use rayon::prelude::*;
use std::sync::Arc;

/// One training episode: its seed and faults.
#[derive(Clone, Debug)]
pub(super) struct EpisodeSpec {
    pub(super) seed: u64,
    pub(super) faults: FaultSpec,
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

impl Trainer {
    /// The stream tag of a phase's episodes: the phase's number, and for the further
    /// main-phase runs of [`TrainConfig::restarts`] 100 + the run's index.
    fn episode_tag(&self, phase: Phase) -> u64 {
        match phase {
            Phase::Main if self.run > 0 => 100 + u64::from(self.run),
            _ => phase as u64,
        }
    }

    /// The episodes of generation `g` of a phase.
    pub(super) fn generation_episodes(&self, phase: Phase, g: u64) -> Vec<EpisodeSpec> {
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
    pub(super) fn validation_episodes(&self) -> Vec<EpisodeSpec> {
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
    pub(super) fn score(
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
}
