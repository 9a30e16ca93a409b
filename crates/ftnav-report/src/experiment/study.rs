//! The study as data: which policies, presets, scenarios, sizes and comparisons a
//! reproduction runs. Nothing here runs anything; [`super::run`] does.

use crate::key::PolicyKey;
use crate::reproduction::Settings;
use ftnav_learn::imitation::ImitationConfig;
use ftnav_learn::policy::file::Architecture;
use ftnav_learn::policy::BuiltIn;
use ftnav_learn::preset::Preset;
use ftnav_learn::run::{TrainOverrides, TrainSpec};
use ftnav_learn::train::{SearchStart, TrainConfig, Warmup};
use ftnav_sim::faults::{FaultScenario, FaultTiming, Mask, SensorFault, FRONT};
use ftnav_sim::world::arena::WorldSpec;

/// Seed of the test maze (the maze every policy is compared in).
pub const TEST_MAZE_SEED: u64 = 2019;

/// Demonstrator episodes per scenario and epochs of an imitation start in a quick run.
pub const QUICK_IMITATION_EPISODES: u32 = 20;
/// See [`QUICK_IMITATION_EPISODES`].
pub const QUICK_IMITATION_EPOCHS: u32 = 4;

/// The fault types of the robustness study (beyond the paper), on the front sensor, and a
/// weak left motor: none, dead, stuck at 1 m, noise of σ = 0.3 m, 30 % dropout, a bias of
/// −0.3 m, dead from step 30, the left motor at half gain.
pub fn robustness_faults() -> Vec<FaultScenario> {
    let front = |fault| FaultScenario::sensor_fault(FRONT, fault, FaultTiming::ALWAYS);
    vec![
        FaultScenario::healthy(),
        front(SensorFault::Dead),
        front(SensorFault::Stuck { value: 1.0 }),
        front(SensorFault::Noise { sigma: 0.3 }),
        front(SensorFault::Dropout { probability: 0.3 }),
        front(SensorFault::Bias { offset: -0.3 }),
        FaultScenario::sensor_fault(FRONT, SensorFault::Dead, FaultTiming::from_step(30)),
        FaultScenario::motor_fault(0, 0.5, FaultTiming::ALWAYS),
    ]
}

/// Outlier rates of the sensor-noise sweep (w_short = w_max = w_rand = rate / 3).
pub const NOISE_LEVELS: [f64; 5] = [0.0, 0.03, 0.1, 0.2, 0.3];

/// Simulated seconds of the paper's arena runs (its Figs. 13 and 17: 90 s).
pub const TRANSFER_SECONDS: f64 = 90.0;

/// The worlds of the transfer experiment, with the stems of their figures.
pub const TRANSFER_ARENAS: [(WorldSpec, &str); 2] = [
    (WorldSpec::Arena, "arena"),
    (WorldSpec::ArenaObstacle, "arena_obstacle"),
];

/// The mask of the transfer experiment: the front sensor dead (the paper's Sect. 6.1).
pub const TRANSFER_MASK: Mask = Mask::Front;

/// The learned architectures of every preset.
pub const ARCHITECTURES: [Architecture; 2] = [Architecture::Simple, Architecture::FaultTolerant];

/// Statistical comparisons between two (policy, mask) cells of the test maze.
#[derive(Clone, Debug, PartialEq)]
pub struct Pair {
    /// "a vs b, what".
    pub title: String,
    /// The first cell.
    pub a: (PolicyKey, Mask),
    /// The second cell.
    pub b: (PolicyKey, Mask),
}

/// A figure of several (policy, mask) cells side by side.
#[derive(Clone, Debug, PartialEq)]
pub struct ComparisonFigure {
    /// Its title.
    pub title: &'static str,
    /// Its file stem.
    pub stem: &'static str,
    /// The cells, in drawing order.
    pub series: Vec<(PolicyKey, Mask)>,
}

/// A reproduction: its sizes and seeds, and the presets whose policies it compares.
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    /// Sizes and seeds (written to `results.json`).
    pub settings: Settings,
    /// The training presets compared, the default first.
    pub presets: Vec<Preset>,
}

impl Study {
    /// The study of `ftnav reproduce` (`quick`: the small run) with a master seed, over
    /// `presets` (every preset if empty).
    pub fn new(quick: bool, seed: u64, presets: &[Preset]) -> Study {
        let settings = if quick {
            Settings {
                quick,
                seed,
                generations: 30,
                fine_tune_generations: 10,
                episodes: 20,
                held_out_mazes: 2,
                transfer_episodes: 20,
                robustness_episodes: 20,
                test_maze_seed: TEST_MAZE_SEED,
            }
        } else {
            Settings {
                quick,
                seed,
                generations: 1000,
                fine_tune_generations: 200,
                episodes: 100,
                held_out_mazes: 10,
                transfer_episodes: 100,
                robustness_episodes: 100,
                test_maze_seed: TEST_MAZE_SEED,
            }
        };
        let presets = if presets.is_empty() {
            Preset::ALL.to_vec()
        } else {
            presets.to_vec()
        };
        Study { settings, presets }
    }

    /// Every evaluated policy, in the order of the results: Braitenberg, each preset's
    /// learned policies, the reactive controller.
    pub fn policies(&self) -> Vec<PolicyKey> {
        let mut out = vec![PolicyKey::BuiltIn(BuiltIn::Braitenberg)];
        for &p in &self.presets {
            out.extend(ARCHITECTURES.map(|a| PolicyKey::Learned(p, a)));
        }
        out.push(PolicyKey::BuiltIn(BuiltIn::Reactive));
        out
    }

    /// The learned policies, preset by preset.
    pub fn learned(&self) -> Vec<(Preset, Architecture)> {
        self.presets
            .iter()
            .flat_map(|&p| ARCHITECTURES.map(|a| (p, a)))
            .collect()
    }

    /// The training run of `preset` for `arch` in this study: the preset's, with the
    /// study's seed, and for a quick run a short training with a smaller validation; in
    /// the preset's training simulator.
    pub fn train_spec(&self, preset: Preset, arch: Architecture) -> TrainSpec {
        let s = &self.settings;
        let mut spec = TrainSpec::new(preset, arch);
        spec.train.seed = Some(s.seed);
        if !s.quick {
            return spec;
        }
        let full = preset.train_config(arch);
        let scale = |g: u64| g * s.generations / full.generations.max(1);
        // A preset without a main phase (it starts from the imitation start) keeps none.
        let generations = if full.generations == 0 {
            0
        } else {
            s.generations
        };
        let start = match &full.start {
            SearchStart::Imitation(c) => SearchStart::Imitation(ImitationConfig {
                episodes_per_scenario: QUICK_IMITATION_EPISODES,
                epochs: QUICK_IMITATION_EPOCHS,
                ..c.clone()
            }),
            origin => origin.clone(),
        };
        spec.train = TrainOverrides {
            seed: Some(s.seed),
            generations: Some(generations),
            start: Some(start),
            fine_tune_generations: Some(s.fine_tune_generations),
            hall_of_fame: Some(16),
            validation_episodes: Some(100),
            restarts: Some(0),
            warmup: full.warmup.map(|w| Warmup {
                generations: scale(w.generations),
                ..w
            }),
            ..TrainOverrides::default()
        };
        spec
    }

    /// The training settings of [`Study::train_spec`].
    pub fn train_config(&self, preset: Preset, arch: Architecture) -> TrainConfig {
        self.train_spec(preset, arch).train_config()
    }

    /// The robustness scenarios.
    pub fn robustness_scenarios(&self) -> Vec<FaultScenario> {
        robustness_faults()
    }

    /// Policy steps of an arena run for a policy of `step_seconds`: enough to last
    /// [`TRANSFER_SECONDS`].
    pub fn transfer_steps(step_seconds: f64) -> u32 {
        (TRANSFER_SECONDS / step_seconds).ceil() as u32
    }

    /// The statistical comparisons, for every preset's policies.
    pub fn comparison_pairs(&self) -> Vec<Pair> {
        let mut out = Vec::new();
        let braitenberg = PolicyKey::BuiltIn(BuiltIn::Braitenberg);
        let reactive = PolicyKey::BuiltIn(BuiltIn::Reactive);
        for &p in &self.presets {
            let simple = PolicyKey::Learned(p, Architecture::Simple);
            let ft = PolicyKey::Learned(p, Architecture::FaultTolerant);
            let pair = |a: PolicyKey, b: PolicyKey, mask: Mask, what: &str| Pair {
                title: format!("{} vs {}, {what}", a.name(), b.name()),
                a: (a, mask),
                b: (b, mask),
            };
            out.push(pair(simple, braitenberg, Mask::None, "no faults"));
            out.push(pair(simple, reactive, Mask::None, "no faults"));
            out.push(pair(ft, simple, Mask::None, "no faults"));
            out.push(pair(ft, simple, Mask::Front, "front dead"));
            out.push(pair(ft, simple, Mask::Sides, "both sides dead"));
        }
        out
    }

    /// The comparison figures, with every preset's learned policies side by side.
    pub fn comparison_figures(&self) -> Vec<ComparisonFigure> {
        let learned = |mask: Mask| -> Vec<(PolicyKey, Mask)> {
            self.learned()
                .into_iter()
                .map(|(p, a)| (PolicyKey::Learned(p, a), mask))
                .collect()
        };
        let with = |other: BuiltIn| -> Vec<(PolicyKey, Mask)> {
            self.presets
                .iter()
                .map(|&p| PolicyKey::Learned(p, Architecture::Simple))
                .chain([PolicyKey::BuiltIn(other)])
                .map(|k| (k, Mask::None))
                .collect()
        };
        let figure = |title, stem, series| ComparisonFigure {
            title,
            stem,
            series,
        };
        vec![
            figure(
                "Simple vs fault-tolerant, no faults",
                "cmp_ft_none",
                learned(Mask::None),
            ),
            figure(
                "Simple vs fault-tolerant, front sensor dead",
                "cmp_front",
                learned(Mask::Front),
            ),
            figure(
                "Simple vs fault-tolerant, both side sensors dead",
                "cmp_sides",
                learned(Mask::Sides),
            ),
            figure(
                "Learned vs Braitenberg, no faults",
                "cmp_none",
                with(BuiltIn::Braitenberg),
            ),
            figure(
                "Learned vs the reactive controller, no faults",
                "cmp_reactive",
                with(BuiltIn::Reactive),
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftnav_learn::run::SimOverrides;
    use ftnav_sim::env::SimConfig;

    #[test]
    fn the_study_lists_every_policy_once_with_the_builtins_around_the_learned() {
        let s = Study::new(true, 1, &[]);
        let names: Vec<&str> = s.policies().iter().map(|k| k.name()).collect();
        assert_eq!(names.len(), 2 + 2 * Preset::ALL.len());
        assert_eq!(names[0], BuiltIn::Braitenberg.name());
        assert_eq!(names[names.len() - 1], BuiltIn::Reactive.name());
        let mut unique = names.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), names.len());
        // One preset chosen: only its policies.
        let one = Study::new(true, 1, &[Preset::Paper]);
        assert_eq!(one.presets, [Preset::Paper]);
        assert_eq!(one.policies().len(), 4);
    }

    #[test]
    fn the_scenarios_and_arena_steps_are_the_papers() {
        let s = Study::new(false, 7, &[]);
        let names: Vec<String> = s
            .robustness_scenarios()
            .into_iter()
            .map(|f| f.name)
            .collect();
        assert_eq!(
            names,
            [
                "none",
                "dead:front",
                "stuck:front=1.0",
                "noise:front=0.3",
                "dropout:front=0.3",
                "bias:front=-0.3",
                "dead:front@30",
                "motor:left=0.5",
            ]
        );
        // Each is the scenario its name parses to.
        for f in s.robustness_scenarios() {
            assert_eq!(FaultScenario::parse(&f.name), Ok(f.clone()), "{}", f.name);
        }
        // 90 s of the fault-tolerant policy's 7 s steps.
        assert_eq!(Study::transfer_steps(7.0), 13);
        assert_eq!(Study::transfer_steps(4.0), 23);
        let noisy = |rate| {
            SimOverrides {
                outlier_rate: Some(rate),
                ..SimOverrides::default()
            }
            .over(SimConfig::default())
            .unwrap()
            .sensors
            .noise
        };
        let quiet = noisy(0.0);
        assert_eq!(
            (quiet.w_hit, quiet.w_short + quiet.w_max + quiet.w_rand),
            (1.0, 0.0)
        );
        let n = noisy(NOISE_LEVELS[NOISE_LEVELS.len() - 1]);
        assert!((n.w_hit + n.w_short + n.w_max + n.w_rand - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_quick_run_trains_briefly_with_the_runs_seed_and_a_full_run_the_presets_length() {
        let quick = Study::new(true, 5, &[]);
        let full = Study::new(false, 5, &[]);
        for (p, a) in quick.learned() {
            let q = quick.train_config(p, a);
            let main_phase = if p.train_config(a).generations == 0 {
                0
            } else {
                30
            };
            assert_eq!((q.generations, q.seed, q.restarts), (main_phase, 5, 0));
            if let SearchStart::Imitation(c) = &q.start {
                assert_eq!(c.episodes_per_scenario, QUICK_IMITATION_EPISODES);
            }
            let f = full.train_config(p, a);
            assert_eq!(f.generations, p.train_config(a).generations);
            assert_eq!(f.seed, 5);
        }
    }
}
