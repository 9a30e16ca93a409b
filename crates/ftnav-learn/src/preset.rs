//! Training presets: the paper's configuration, and ftnav's own, which trains the learned
//! policies to explore while avoiding walls (how far they get is in `docs/RESULTS.md`).
//!
//! A preset fixes, per architecture, the training settings ([`TrainConfig`]) and the
//! simulator configuration training runs in ([`SimConfig`], which holds the reward).
//! Evaluation always uses the default simulator and SPEC §5's reward, whatever preset a
//! policy was trained with, so the presets are compared on the same footing; only where ξ
//! comes from follows the preset ([`Preset::xi`]): the paper's protocol tells its policies
//! which sensors work, ftnav's find out with the online detector.
//!
//! - [`Preset::Paper`]: SPEC §5's reward and §7's training settings.
//! - [`Preset::Ftnav`] (the default): what it changes, and why, is in
//!   [`Preset::changes`] and `docs/DECISIONS.md`. The robot, the sensors and their noise,
//!   the networks and their inputs, the fault model and the evaluation protocol are those
//!   of the paper.

use crate::imitation::ImitationConfig;
use crate::policy::file::Architecture;
use crate::policy::reactive::ReactiveParams;
use crate::train::{FaultSampling, SearchStart, TrainConfig};
use ftnav_sim::detect::XiMode;
use ftnav_sim::env::SimConfig;
use ftnav_sim::faults::{FaultScenario, WeightedScenario};
use ftnav_sim::names::{by_name, UnknownName};
use ftnav_sim::reward::RewardConfig;
use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// Generations of each of the `ftnav` preset's four tuning runs of the simple policy.
const SIMPLE_TUNING_GENERATIONS: u64 = 100;

/// Generations of the `ftnav` preset's tuning of the fault-tolerant clone.
const FAULT_TOLERANT_TUNING_GENERATIONS: u64 = 200;
/// Passes of the `ftnav` preset's cloning of the demonstrator into the fault-tolerant
/// network.
const FAULT_TOLERANT_CLONING_EPOCHS: u32 = 45;

/// Extra faults of the `ftnav` fault-tolerant policy's training, beside the seven masks,
/// with their weights: real sensor faults on the front sensor (the one whose loss costs
/// most), starting at a random step, and a weak motor on either side. Apart from the dead
/// sensor, their values differ from those of the `realistic` battery on purpose, so the
/// battery scores faults at values the policy has not been trained on.
const FAULT_TOLERANT_EXTRA_FAULTS: [(&str, f64); 7] = [
    ("dead:front@random", 1.0),
    ("stuck:front=1@random", 1.0),
    ("dropout:front=0.4@random", 1.0),
    ("noise:front=0.15", 1.0),
    ("bias:front=-0.2", 0.5),
    ("motor:left=0.55", 1.5),
    ("motor:right=0.55", 1.5),
];

/// The `ftnav` fault-tolerant policy's training faults: the seven masks (the three with two
/// sensors dead weighted 3: their episodes earn less, so tuning on the mean return would
/// trade them away) and [`FAULT_TOLERANT_EXTRA_FAULTS`].
fn fault_tolerant_training_faults() -> Vec<WeightedScenario> {
    let masks = FaultScenario::paper_masks().into_iter().map(|scenario| {
        let dead = scenario
            .spec
            .working_at_onset()
            .iter()
            .filter(|w| !**w)
            .count();
        WeightedScenario {
            weight: if dead == 2 { 3.0 } else { 1.0 },
            scenario,
        }
    });
    let extra = FAULT_TOLERANT_EXTRA_FAULTS
        .iter()
        .map(|&(name, weight)| WeightedScenario {
            scenario: FaultScenario::parse(name).expect("a valid built-in scenario"),
            weight,
        });
    masks.chain(extra).collect()
}

/// A named training configuration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// ftnav's configuration, which trains the learned policies to explore while avoiding
    /// walls (default).
    #[default]
    Ftnav,
    /// The paper's configuration: SPEC §5's reward and §7's training settings.
    Paper,
}

impl Preset {
    /// Every preset, the default first.
    pub const ALL: [Preset; 2] = [Preset::Ftnav, Preset::Paper];

    /// The presets' names ([`Preset::name`]), in [`Preset::ALL`] order.
    pub const NAMES: [&'static str; 2] = ["ftnav", "paper"];

    /// The name on the command line and in results.
    pub fn name(self) -> &'static str {
        Preset::NAMES[self as usize]
    }

    /// The name of the preset's shipped policy of an architecture: `simple` and
    /// `fault-tolerant` for the default preset, `paper-simple` and `paper-fault-tolerant`
    /// for the paper's.
    pub fn policy_name(self, architecture: Architecture) -> &'static str {
        match (self, architecture) {
            (Preset::Ftnav, Architecture::Simple) => "simple",
            (Preset::Ftnav, Architecture::FaultTolerant) => "fault-tolerant",
            (Preset::Paper, Architecture::Simple) => "paper-simple",
            (Preset::Paper, Architecture::FaultTolerant) => "paper-fault-tolerant",
        }
    }

    /// The training settings of an architecture (seed 1).
    pub fn train_config(self, architecture: Architecture) -> TrainConfig {
        let paper = TrainConfig::paper(architecture);
        match (self, architecture) {
            (Preset::Paper, _) => paper,
            // The search starts from the reactive controller (turning on the spot near a
            // side wall) cloned into the network; four runs of CMA-ES tune it with the
            // fine-tuning step size, 64 episodes per candidate, and the best by validation
            // is the result.
            (Preset::Ftnav, Architecture::Simple) => TrainConfig {
                generations: SIMPLE_TUNING_GENERATIONS,
                sigma: paper.fine_tune_sigma,
                fine_tune_generations: 0,
                restarts: 3,
                episodes_per_candidate: 64,
                start: SearchStart::Imitation(ImitationConfig {
                    reactive: ReactiveParams {
                        spin_side_distance: 0.15,
                        ..ReactiveParams::default()
                    },
                    ..ImitationConfig::default()
                }),
                ..paper
            },
            // The search starts from the demonstrator cloned into the network (with the
            // detector in the loop, as the policy runs) and CMA-ES tunes it with the
            // fine-tuning step size, 32 episodes per candidate, on the seven masks and the
            // extra faults, each in its share of every generation.
            (Preset::Ftnav, Architecture::FaultTolerant) => TrainConfig {
                generations: 0,
                fine_tune_generations: FAULT_TOLERANT_TUNING_GENERATIONS,
                episodes_per_candidate: 32,
                start: SearchStart::Imitation(ImitationConfig {
                    epochs: FAULT_TOLERANT_CLONING_EPOCHS,
                    ..ImitationConfig::default()
                }),
                faults: fault_tolerant_training_faults(),
                fault_sampling: FaultSampling::Stratified,
                ..paper
            },
        }
    }

    /// The simulator configuration training runs in (the reward lives here). The `ftnav`
    /// fault-tolerant policy trains with the detector in the loop (`detected`), as it runs;
    /// the other three train with ξ told (`oracle`): the paper's protocol, and the simple
    /// policy reads no ξ (docs/DECISIONS.md, "Fault lifecycle, online fault detection").
    pub fn sim_config(self, architecture: Architecture) -> SimConfig {
        let mut sim = SimConfig::default();
        sim.detection.xi = match (self, architecture) {
            (Preset::Ftnav, Architecture::FaultTolerant) => XiMode::Detected,
            _ => XiMode::Oracle,
        };
        sim.reward = self.reward(architecture);
        sim
    }

    /// The reward an architecture trains on: [`RewardConfig::ftnav_simple`] for the
    /// `ftnav` preset's simple policy, SPEC §5's ([`RewardConfig::spec`]) otherwise.
    pub fn reward(self, architecture: Architecture) -> RewardConfig {
        match (self, architecture) {
            (Preset::Ftnav, Architecture::Simple) => RewardConfig::ftnav_simple(),
            _ => RewardConfig::spec(),
        }
    }

    /// Where the preset's policies take their working-sensor flags ξ from when they are
    /// evaluated: the paper's protocol tells them (`oracle`); ftnav's policies use the
    /// online detector (`detected`), as a robot would.
    pub fn xi(self) -> XiMode {
        match self {
            Preset::Paper => XiMode::Oracle,
            Preset::Ftnav => XiMode::Detected,
        }
    }

    /// The simulator configuration the preset's policies are evaluated in: the default
    /// (SPEC §5's reward) with the preset's [`Preset::xi`].
    pub fn eval_config(self) -> SimConfig {
        let mut sim = SimConfig::default();
        sim.detection.xi = self.xi();
        sim
    }

    /// What the preset changes from the paper's configuration, in one paragraph.
    pub fn changes(self) -> &'static str {
        match self {
            Preset::Paper => {
                "The paper's configuration: SPEC §5's reward; CMA-ES with population 16 and \
                 8 episodes per candidate, 1000 generations and 200 of fine-tuning; the \
                 fault-tolerant policy trains on the seven masks drawn uniformly per episode."
            }
            Preset::Ftnav => {
                "ftnav's configuration. Robot, sensors, noise, networks, inputs, faults and \
                 evaluation are the paper's; training changes. Simple policy: the search \
                 starts from the reactive controller (full speed, turning at a wall, on the \
                 spot when a side wall is near) cloned into the network by supervised \
                 learning, and four runs of 100 CMA-ES generations with the fine-tuning step \
                 size and 64 episodes per candidate tune it, the best by validation kept, on \
                 a reward where a collision costs 400, each 10 cm cell of the 80 × 40 map \
                 first entered earns 1 and each metre driven forwards 25 (under SPEC's reward \
                 a collision costs only the rewards it forfeits and driving fast is paid only \
                 through earlier coverage, so training from the origin settles on a slow \
                 style). Fault-tolerant policy: SPEC's reward, with the online fault \
                 detector, the robot's self-test and its wheel trim in the loop (ξ \
                 detected, as it runs), \
                 but the search starts from a \
                 hand-written demonstrator (with the front trusted it cruises ahead and \
                 turns at walls; without it, it turns so that a side sensor looks where it \
                 is about to drive) cloned into the network by supervised learning, and \
                 CMA-ES tunes it for 200 generations with the fine-tuning step size and 32 \
                 episodes per candidate on the seven masks (the three with two sensors dead \
                 weighted 3) and on real sensor faults of the front sensor from a random \
                 step (dead, stuck at 1 m, dropout 0.4, noise 0.15, bias −0.2) and a weak \
                 motor (0.55, weighted 1.5), every scenario in its share of each generation — because \
                 trained from the origin it settles on circling in place, which is safe in \
                 every mask, and never finds how to look before it drives with the front \
                 sensor dead."
            }
        }
    }
}

impl FromStr for Preset {
    type Err = UnknownName;

    /// The preset of a name in [`Preset::NAMES`].
    fn from_str(name: &str) -> Result<Self, UnknownName> {
        by_name("preset", &Preset::NAMES, &Preset::ALL, name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_preset_is_the_paper_configuration() {
        for arch in [Architecture::Simple, Architecture::FaultTolerant] {
            assert_eq!(Preset::Paper.train_config(arch), TrainConfig::paper(arch));
            let mut paper_sim = SimConfig::default();
            paper_sim.detection.xi = XiMode::Oracle;
            assert_eq!(Preset::Paper.sim_config(arch), paper_sim);
            assert_eq!(Preset::Paper.eval_config(), paper_sim);
            assert_eq!(Preset::Ftnav.eval_config(), SimConfig::default());
        }
    }

    #[test]
    fn the_ftnav_fault_tolerant_policy_trains_with_the_detector_on_more_than_the_masks() {
        let sim = Preset::Ftnav.sim_config(Architecture::FaultTolerant);
        assert_eq!(sim.detection.xi, XiMode::Detected);
        assert_eq!(
            Preset::Ftnav.sim_config(Architecture::Simple).detection.xi,
            XiMode::Oracle
        );
        let faults = Preset::Ftnav
            .train_config(Architecture::FaultTolerant)
            .faults;
        let masks = FaultScenario::paper_masks();
        assert_eq!(
            faults.len(),
            masks.len() + FAULT_TOLERANT_EXTRA_FAULTS.len()
        );
        for (w, m) in faults.iter().zip(&masks) {
            assert_eq!(&w.scenario, m);
        }
        // Of the extra faults only the paper's dead sensor (from a random step) is a
        // scenario of the realistic battery: the battery scores the other kinds at values
        // the policy was not trained on.
        let battery = ftnav_sim::faults::realistic_battery_names();
        let shared: Vec<&str> = FAULT_TOLERANT_EXTRA_FAULTS
            .iter()
            .map(|&(name, _)| name)
            .filter(|name| {
                let spec = &FaultScenario::parse(name).unwrap().spec;
                battery
                    .iter()
                    .any(|b| &FaultScenario::parse(b).unwrap().spec == spec)
            })
            .collect();
        assert_eq!(shared, ["dead:front@random"]);
    }

    #[test]
    fn names_round_trip_and_policy_names_are_distinct() {
        let mut names = Vec::new();
        for p in Preset::ALL {
            assert_eq!(p.name().parse(), Ok(p));
            for arch in [Architecture::Simple, Architecture::FaultTolerant] {
                names.push(p.policy_name(arch));
            }
        }
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 4);
        assert_eq!(
            "Paper".parse::<Preset>().unwrap_err().to_string(),
            "unknown preset `Paper`; valid: ftnav, paper"
        );
        assert_eq!(Preset::default(), Preset::Ftnav);
    }

    #[test]
    fn every_preset_is_a_valid_configuration() {
        for p in Preset::ALL {
            for arch in [Architecture::Simple, Architecture::FaultTolerant] {
                p.sim_config(arch).validate().unwrap();
                crate::train::Trainer::new(
                    TrainConfig {
                        generations: 1,
                        fine_tune_generations: 0,
                        population: 2,
                        episodes_per_candidate: 1,
                        validation_episodes: 1,
                        hall_of_fame: 1,
                        restarts: 0,
                        ..p.train_config(arch)
                    },
                    p.sim_config(arch),
                )
                .unwrap();
            }
        }
    }
}
