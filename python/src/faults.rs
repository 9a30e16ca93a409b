//! The faults of an environment's episodes: one fixed scenario, or a scenario drawn per
//! episode from weighted scenarios. Every fault name the package reads is parsed here
//! (through `ftnav_sim::faults`), so the rest of the package sees only [`FaultChoice`].

use crate::common::arg_error;
use ftnav_sim::faults::{FaultScenario, FaultSpec, WeightedScenario, MASK_NAMES};
use pyo3::prelude::*;

/// The stream tag of the per-episode scenario draw: the draw of the episode with seed `s`
/// uses `derive_seed(s, [SCENARIO_TAG])`, a stream the simulator itself never uses.
pub const SCENARIO_TAG: u64 = u64::from_le_bytes(*b"scenario");

/// Parses a fault spec (`none`, `front`, `dropout:right=0.3`, ...); errors name `arg`.
pub fn scenario(text: &str, arg: &str) -> PyResult<FaultScenario> {
    FaultScenario::parse(text).map_err(|e| arg_error(arg, e))
}

/// Parses a fault spec; errors name `fault`.
pub fn fault_spec(text: &str) -> PyResult<FaultSpec> {
    Ok(scenario(text, "fault")?.spec)
}

/// Checks a fault spec; raises `ValueError` naming `fault` when it does not parse.
#[pyfunction]
pub fn parse_fault(text: &str) -> PyResult<()> {
    fault_spec(text).map(|_| ())
}

/// What faults an environment's episodes get.
#[derive(Clone, Debug)]
pub struct FaultChoice {
    /// The scenarios (one when fixed).
    scenarios: Vec<WeightedScenario>,
    /// Σ weights.
    total: f64,
    /// Whether a scenario is drawn per episode (else the first is used).
    sampled: bool,
}

impl FaultChoice {
    /// One scenario for every episode.
    pub fn fixed(text: &str) -> PyResult<Self> {
        Ok(FaultChoice {
            scenarios: WeightedScenario::uniform([scenario(text, "fault")?]),
            total: 1.0,
            sampled: false,
        })
    }

    /// A scenario per episode from `(name, weight)` pairs; the name `all` stands for the
    /// paper's seven masks (each with the pair's weight). Errors name `faults`.
    pub fn sampled(items: &[(String, f64)]) -> PyResult<Self> {
        let mut scenarios = Vec::new();
        for (name, weight) in items {
            if !(weight.is_finite() && *weight >= 0.0) {
                return Err(arg_error(
                    "faults",
                    format!("the weight of `{name}` must be a finite number ≥ 0, got {weight}"),
                ));
            }
            let names: Vec<&str> = if name.trim() == "all" {
                MASK_NAMES.to_vec()
            } else {
                vec![name.as_str()]
            };
            for n in names {
                scenarios.push(WeightedScenario {
                    scenario: scenario(n, "faults")?,
                    weight: *weight,
                });
            }
        }
        if scenarios.is_empty() {
            return Err(arg_error("faults", "give at least one fault scenario"));
        }
        let total: f64 = scenarios.iter().map(|w| w.weight).sum();
        if total <= 0.0 {
            return Err(arg_error("faults", "at least one weight must be positive"));
        }
        Ok(FaultChoice {
            scenarios,
            total,
            sampled: true,
        })
    }

    /// The scenario index of the episode with seed `episode_seed`.
    pub fn draw(&self, episode_seed: u64) -> usize {
        if !self.sampled {
            return 0;
        }
        let bits = ftnav_sim::rng::derive_seed(episode_seed, &[SCENARIO_TAG]);
        // 53 random bits as a uniform number in [0, 1), scaled to [0, Σw).
        let mut u = (bits >> 11) as f64 / (1u64 << 53) as f64 * self.total;
        for (i, w) in self.scenarios.iter().enumerate() {
            if u < w.weight {
                return i;
            }
            u -= w.weight;
        }
        // Rounding left u at the top: the last scenario with a positive weight.
        self.scenarios
            .iter()
            .rposition(|w| w.weight > 0.0)
            .unwrap_or(0)
    }

    /// The scenario at `index`.
    pub fn get(&self, index: usize) -> &FaultScenario {
        &self.scenarios[index].scenario
    }

    /// The scenarios' names, in order.
    pub fn names(&self) -> Vec<String> {
        self.scenarios
            .iter()
            .map(|w| w.scenario.name.clone())
            .collect()
    }

    /// The `(name, weight)` pairs that rebuild this choice (for pickling).
    pub fn to_args(&self) -> (Vec<(String, f64)>, bool) {
        (
            self.scenarios
                .iter()
                .map(|w| (w.scenario.name.clone(), w.weight))
                .collect(),
            self.sampled,
        )
    }

    /// The choice that [`FaultChoice::to_args`] describes.
    pub fn from_args(items: &[(String, f64)], sampled: bool) -> PyResult<Self> {
        match (sampled, items) {
            (false, [(name, _)]) => FaultChoice::fixed(name),
            _ => FaultChoice::sampled(items),
        }
    }
}
