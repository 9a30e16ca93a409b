//! The trainer's state machine: a run started, stepped a generation at a time, and its
//! accessors.

use super::{
    tags, Candidate, GenerationRecord, Phase, SearchStart, TrainConfig, TrainError, Trainer,
};
use crate::cmaes::{Cmaes, CmaesOptions};
use crate::imitation::{clone_demonstrator, clone_reactive};
use crate::policy::file::{Architecture, PolicyFile, POLICY_FORMAT, POLICY_FORMAT_VERSION};
use ftnav_sim::env::SimConfig;
use ftnav_sim::rng::derive_seed;
use std::sync::Arc;
use std::time::Instant;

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
        let start_point = match &config.start {
            SearchStart::Origin => None,
            SearchStart::Imitation(imitation) => {
                let seed = derive_seed(config.seed, &[tags::IMITATION]);
                let cloned = match config.architecture {
                    Architecture::FaultTolerant => {
                        clone_demonstrator(imitation, &config.faults, &sim, seed)?
                    }
                    Architecture::Simple => clone_reactive(imitation, &config.faults, &sim, seed)?,
                };
                Some(cloned.weights)
            }
        };
        let es = Cmaes::new(options, start_point.as_deref().unwrap_or(&vec![0.0; n]))?;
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
            start_point,
        };
        if t.config.generations == 0 {
            t.finish_phase()?;
        }
        Ok(t)
    }

    /// The start point of every main-phase run: the origin (zeros) or the imitation
    /// start's weights.
    pub fn start_point(&self) -> Vec<f64> {
        self.start_point
            .clone()
            .unwrap_or_else(|| vec![0.0; self.config.architecture.parameter_count()])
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

    /// The policy file of the run (finished or stopped): its chosen solution with the
    /// run's settings, tagged with `ftnav_version`. `None` before a solution is chosen.
    pub fn policy_file(&self, ftnav_version: &str) -> Option<PolicyFile> {
        let chosen = self.chosen()?;
        let cfg = self.config();
        Some(PolicyFile {
            format: POLICY_FORMAT.into(),
            format_version: POLICY_FORMAT_VERSION,
            ftnav_version: ftnav_version.into(),
            architecture: cfg.architecture,
            parameter_count: chosen.weights.len(),
            weights: chosen.weights.clone(),
            seed: cfg.seed,
            generation: self.generation(),
            score: chosen.score,
            config: serde_json::json!({ "train": cfg, "sim": self.sim() }),
        })
    }

    /// Whether the run is finished.
    pub fn is_done(&self) -> bool {
        self.phase == Phase::Done
    }

    pub(super) fn phase_limit(&self) -> u64 {
        match self.phase {
            Phase::Main => self.config.generations,
            Phase::FineTune => self.config.fine_tune_generations,
            Phase::Done => 0,
        }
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

    /// `training.csv`: a header and one row per generation.
    pub fn training_csv(&self) -> String {
        crate::history::write_training_csv(&self.history)
    }
}
