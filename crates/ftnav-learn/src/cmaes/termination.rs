//! Termination criteria and the fitness history they read.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

/// Why a run should stop, as reported by [`Cmaes::termination`](super::Cmaes::termination).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// `max_generations` reached.
    MaxGenerations,
    /// `max_evaluations` reached.
    MaxEvaluations,
    /// The best fitness so far is ≤ `target_fitness`.
    TargetFitness,
    /// Fitness range over the recent history and the last generation below `tol_fun`.
    TolFun,
    /// Every σ·|p_c,i| and σ·√C_ii below `tol_x`.
    TolX,
    /// Condition number of C above `max_condition`.
    ConditionCov,
    /// σ, the mean or C became zero, negative or non-finite.
    NumericalDegeneracy,
}

/// Best fitness of the most recent generations plus the last generation's range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct FitnessHistory {
    /// How many generations `best` holds at most: 10 + ⌈30 n / λ⌉.
    capacity: usize,
    /// Best fitness of each recent generation, oldest first.
    best: VecDeque<f64>,
    /// (min, max) fitness of the last generation.
    last: Option<(f64, f64)>,
}

impl FitnessHistory {
    /// Empty history sized for dimension `dim` and population `lambda`.
    pub(crate) fn new(dim: usize, lambda: usize) -> Self {
        let capacity = 10 + (30 * dim).div_ceil(lambda);
        Self {
            capacity,
            best: VecDeque::with_capacity(capacity),
            last: None,
        }
    }

    /// Records a generation's best and worst fitness.
    pub(crate) fn push(&mut self, best: f64, worst: f64) {
        if self.best.len() == self.capacity {
            self.best.pop_front();
        }
        self.best.push_back(best);
        self.last = Some((best, worst));
    }

    /// Range of the full history together with the last generation, or
    /// `None` while fewer than `capacity` generations have been seen.
    pub(crate) fn range(&self) -> Option<f64> {
        let (lo, hi) = self.last?;
        if self.best.len() < self.capacity {
            return None;
        }
        let (lo, hi) = self
            .best
            .iter()
            .fold((lo, hi), |(l, h), &v| (l.min(v), h.max(v)));
        Some(hi - lo)
    }

    /// Checks that a deserialized history fits (n, λ).
    pub(crate) fn check(&self, dim: usize, lambda: usize) -> Result<(), String> {
        if self.capacity != Self::new(dim, lambda).capacity || self.best.len() > self.capacity {
            return Err("fitness history does not match dimension and population".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_needs_a_full_history() {
        let mut h = FitnessHistory::new(1, 30); // capacity 10 + 1 = 11
        for g in 0..10 {
            h.push(1.0 + g as f64 * 1e-3, 2.0);
            assert_eq!(h.range(), None);
        }
        h.push(1.0, 1.5);
        let r = h.range().unwrap();
        assert!((r - 0.5).abs() < 1e-12, "{r}");
    }

    #[test]
    fn old_entries_fall_out() {
        let mut h = FitnessHistory::new(1, 30);
        h.push(100.0, 100.0);
        for _ in 0..11 {
            h.push(1.0, 1.0);
        }
        assert_eq!(h.range(), Some(0.0));
        assert!(h.check(1, 30).is_ok());
        assert!(h.check(2, 30).is_err());
    }
}
