//! An evaluation as data ([`EvalSpec`]: simulator overrides, scenarios, protocol, mazes),
//! built by [`EvalSpec::build`] into an [`Evaluation`] (the simulator and the worlds), which
//! runs policies.

use super::error::RunError;
use super::sim::SimOverrides;
use crate::eval::{evaluate_all, EvalError, EvalProtocol, EvalWorld, ScenarioResult};
use crate::policy::Policy;
use ftnav_sim::env::SimConfig;
use ftnav_sim::faults::FaultScenario;
use ftnav_sim::world::arena::MapError;
use std::sync::Arc;

/// An evaluation: every policy in every scenario, `protocol.episodes` episodes in each of
/// the test maze and `held_out` more mazes.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalSpec {
    /// Changes to the evaluation simulator ([`SimConfig::default`]: SPEC §5's reward, ξ
    /// detected), whatever preset the policies were trained with.
    pub sim: SimOverrides,
    /// The fault scenarios.
    pub scenarios: Vec<FaultScenario>,
    /// Episodes, seeds, recorded trajectories, episode length.
    pub protocol: EvalProtocol,
    /// Seed of the test maze (for a fixed world, the seed it is built with).
    pub maze_seed: u64,
    /// Held-out mazes after the test maze (seeds `maze_seed + 1` on).
    pub held_out: u32,
}

impl EvalSpec {
    /// The paper's protocol (`protocol` as given) in the evaluation simulator with `sim`'s
    /// changes, in the test maze `maze_seed` and `held_out` more.
    pub fn new(
        sim: SimOverrides,
        scenarios: Vec<FaultScenario>,
        protocol: EvalProtocol,
        maze_seed: u64,
        held_out: u32,
    ) -> Self {
        EvalSpec {
            sim,
            scenarios,
            protocol,
            maze_seed,
            held_out,
        }
    }

    /// The evaluation: its simulator (checked to be runnable) and its worlds.
    pub fn build(&self) -> Result<Evaluation, RunError> {
        let sim = self.sim.over(SimConfig::default())?;
        sim.check_runnable()?;
        let worlds = eval_worlds(&sim, self.maze_seed, self.held_out)
            .map_err(ftnav_sim::env::EnvError::from)?;
        Ok(Evaluation {
            sim,
            scenarios: self.scenarios.clone(),
            protocol: self.protocol.clone(),
            worlds,
        })
    }
}

/// A built evaluation, ready to run policies.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// The simulator.
    pub sim: SimConfig,
    /// The fault scenarios.
    pub scenarios: Vec<FaultScenario>,
    /// The protocol.
    pub protocol: EvalProtocol,
    /// The test maze, then the held-out mazes.
    pub worlds: Vec<EvalWorld>,
}

impl Evaluation {
    /// Runs every (policy, scenario) in the test maze and, separately, in the held-out
    /// mazes ([`evaluate_all`]); `on_pair` is called before each pair, `progress` once per
    /// finished episode.
    pub fn run(
        &self,
        policies: &[Box<dyn Policy>],
        on_pair: &mut dyn FnMut(&dyn Policy, &FaultScenario),
        progress: &(dyn Fn() + Sync),
    ) -> Result<(Vec<ScenarioResult>, Vec<ScenarioResult>), EvalError> {
        evaluate_all(
            policies,
            &self.scenarios,
            &self.sim,
            &self.protocol,
            &self.worlds,
            on_pair,
            progress,
        )
    }

    /// Episodes the evaluation runs for `policies` policies.
    pub fn episodes(&self, policies: usize) -> u64 {
        (policies * self.scenarios.len() * self.worlds.len()) as u64
            * u64::from(self.protocol.episodes)
    }
}

/// The worlds of an evaluation in `sim`: the test maze (`maze_seed`), then `held_out`
/// more (seeds `maze_seed + 1`, `maze_seed + 2`, …).
pub fn eval_worlds(
    sim: &SimConfig,
    maze_seed: u64,
    held_out: u32,
) -> Result<Vec<EvalWorld>, MapError> {
    (0..=u64::from(held_out))
        .map(|k| {
            let seed = maze_seed.wrapping_add(k);
            let world = sim.world.build(&sim.maze, seed)?;
            Ok(EvalWorld {
                seed,
                world: Arc::new(world),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftnav_sim::detect::XiMode;
    use ftnav_sim::world::arena::WorldSpec;

    #[test]
    fn the_worlds_are_the_test_maze_then_the_held_out_ones() {
        let spec = EvalSpec::new(
            SimOverrides::xi(XiMode::Oracle),
            vec![FaultScenario::healthy()],
            EvalProtocol::default(),
            2019,
            2,
        );
        let e = spec.build().unwrap();
        assert_eq!(e.sim.detection.xi, XiMode::Oracle);
        assert_eq!(e.sim.reward, SimConfig::default().reward);
        let seeds: Vec<u64> = e.worlds.iter().map(|w| w.seed).collect();
        assert_eq!(seeds, [2019, 2020, 2021]);
        assert_eq!(e.episodes(2), 2 * 3 * 100);
        let arena = EvalSpec {
            sim: SimOverrides {
                world: Some(WorldSpec::Arena),
                ..SimOverrides::default()
            },
            maze_seed: 0,
            held_out: 0,
            ..spec
        };
        assert_eq!(arena.build().unwrap().worlds.len(), 1);
    }
}
