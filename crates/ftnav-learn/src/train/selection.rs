//! The end of a phase: the hall of fame, the previous choice and the distribution mean
//! validated, the best chosen, and the next phase started (a restart or fine-tuning).

use super::{tags, Candidate, Phase, TrainError, Trainer};
use crate::cmaes::{Cmaes, CmaesOptions};
use ftnav_sim::rng::derive_seed;
use std::sync::Arc;

impl Trainer {
    /// Validates the hall of fame and the distribution mean, chooses, and moves on to the
    /// next phase.
    pub(super) fn finish_phase(&mut self) -> Result<(), TrainError> {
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
            self.es = Cmaes::new(options, &self.start_point())?;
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
}
