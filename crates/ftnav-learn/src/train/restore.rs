//! The checks of a deserialized run against its settings.

use super::SearchStart;
use super::{invalid, restored, Phase, TrainError, Trainer};

/// Largest step size σ of a restored optimiser (it adapts during a run; a checkpoint with
/// a larger one was edited).
const MAX_RESTORED_SIGMA: f64 = 1e6;

/// An inconsistent part of a restored run's state.
fn bad(part: &str, message: String) -> TrainError {
    restored(part, invalid("state", message))
}

impl Trainer {
    /// Checks a deserialized run with the same functions as [`Trainer::new`] (the settings
    /// with [`TrainConfig::validate`](super::TrainConfig::validate), the simulator with [`SimConfig::check_runnable`](ftnav_sim::env::SimConfig::check_runnable)),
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
        self.check_optimiser()?;
        self.check_candidates()?;
        self.check_start()?;
        self.check_counters()
    }

    /// The start point against `config.start`: none for the origin, one finite weight per
    /// parameter for the imitation start.
    fn check_start(&self) -> Result<(), TrainError> {
        let n = self.config.architecture.parameter_count();
        match (&self.config.start, &self.start_point) {
            (SearchStart::Origin, None) => Ok(()),
            (SearchStart::Origin, Some(_)) => Err(bad(
                "start_point",
                "is present, but `config.start` is the origin".into(),
            )),
            (SearchStart::Imitation(_), None) => Err(bad(
                "start_point",
                "is missing; `config.start` is the imitation start".into(),
            )),
            (SearchStart::Imitation(_), Some(p)) if p.len() != n => Err(bad(
                "start_point",
                format!("has {} weights; the policy has {n}", p.len()),
            )),
            (SearchStart::Imitation(_), Some(p)) if p.iter().any(|w| !w.is_finite()) => Err(bad(
                "start_point",
                "holds a weight that is not finite".into(),
            )),
            _ => Ok(()),
        }
    }

    /// The optimiser's state against the settings.
    fn check_optimiser(&self) -> Result<(), TrainError> {
        let cfg = &self.config;
        let n = cfg.architecture.parameter_count();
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
        Ok(())
    }

    /// The hall of fame and the chosen solution against the settings.
    fn check_candidates(&self) -> Result<(), TrainError> {
        let cfg = &self.config;
        let n = cfg.architecture.parameter_count();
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
        Ok(())
    }

    /// The phase, run and generation counters and the history against the settings.
    fn check_counters(&self) -> Result<(), TrainError> {
        let cfg = &self.config;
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
}
