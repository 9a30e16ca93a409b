//! Imitation warm start (beyond the paper): a network cloned from a hand-written
//! demonstrator, as the point CMA-ES starts from. This module clones the
//! [`ScanningDemonstrator`] into the fault-tolerant network; [`clone_reactive`] clones the
//! reactive controller into the simple one (module `simple`).
//!
//! Trained from the origin on the seven masks, CMA-ES settles on circling in place: the
//! safe compromise in every mask, found long before any candidate scans with a side sensor
//! where it is about to drive (see `docs/DECISIONS.md`). The [`ScanningDemonstrator`]
//! shows that the fault-tolerant interface can explore in every mask; cloning it puts the
//! search's start inside that behaviour, and CMA-ES then tunes it on the training reward.
//!
//! Cloning is supervised and teacher-forced on the demonstrator's own episodes: for every
//! step, the fusion network reads the step's three readings; the movement network's 8
//! outputs are trained with softmax cross-entropy towards the demonstrator's movement, and
//! the perception network (which plans the *next* step's moves from this state) with the
//! squared error towards the next step's three perception commands / 50. The first step's
//! moves, planned from the zero state, are a sample of their own. The gradient runs back
//! through the state into the fusion network ([`dense`]); Adam updates all 2,590 weights
//! on shuffled mini-batches.
//!
//! Everything is single-threaded and drawn from the run's seed: the same seed gives the
//! same weights on every machine and for every number of threads.

mod config;
mod demonstrator;
pub mod dense;
mod fit;
mod simple;

pub use config::{Cloned, ImitationConfig};
pub use demonstrator::{DemoStep, ScanningDemonstrator, CLEAR_M};
pub use simple::clone_reactive;

use crate::eval::config_for;
use crate::policy::fault_tolerant::{
    FUSION_LAYERS, MOVEMENT_ACTIONS, MOVEMENT_LAYERS, PERCEPTION_LAYERS, READINGS, READING_VALUES,
    STATE,
};
use crate::policy::mlp::MlpShape;
use crate::policy::Policy;
use config::{episodes_for, tags};
use dense::Dense;
use ftnav_sim::env::{Env, EnvError, ResetOptions, SimConfig};
use ftnav_sim::faults::WeightedScenario;
use ftnav_sim::rng::derive_seed;
use ftnav_sim::robot::WheelCommand;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// One supervised sample.
struct Sample {
    /// The step's fusion inputs; `None` for the zero state of an episode's first step.
    readings: Option<[f64; READINGS * READING_VALUES]>,
    /// The movement chosen from this state.
    movement: Option<usize>,
    /// The next step's perception commands / 50.
    perception: Option<[f64; 2 * READINGS]>,
}

/// Perception targets: commands / 50, slightly past ±1 so that the rounded command of a
/// full-speed turn saturates at ±50.
fn perception_targets(commands: &[WheelCommand; READINGS]) -> [f64; 2 * READINGS] {
    const OVERSHOOT: f64 = 1.02;
    let mut t = [0.0; 2 * READINGS];
    for (k, c) in commands.iter().enumerate() {
        t[2 * k] = f64::from(c.left) / 50.0 * OVERSHOOT;
        t[2 * k + 1] = f64::from(c.right) / 50.0 * OVERSHOOT;
    }
    t
}

/// The demonstrator's episodes in every scenario, as samples.
fn demonstrations(
    config: &ImitationConfig,
    scenarios: &[WeightedScenario],
    sim: &SimConfig,
    seed: u64,
) -> Result<Vec<Sample>, EnvError> {
    let mut demo = ScanningDemonstrator::default();
    let mut env = Env::new(config_for(&demo, sim))?;
    let mut samples = Vec::new();
    for (s, weighted) in scenarios.iter().enumerate() {
        let scenario = &weighted.scenario;
        for i in 0..episodes_for(config, weighted.weight) {
            let opts = ResetOptions {
                seed: derive_seed(seed, &[tags::EPISODE, s as u64, i]),
                maze_seed: None,
                start: None,
                faults: scenario.spec.clone(),
            };
            demo.reset();
            env.run_episode(&opts, |env, obs| demo.run_step(env, obs), |_| {})?;
            if let Some(first) = demo.first_perception() {
                samples.push(Sample {
                    readings: None,
                    movement: None,
                    perception: Some(perception_targets(&first)),
                });
            }
            let log = demo.log();
            for (t, step) in log.iter().enumerate() {
                samples.push(Sample {
                    readings: Some(step.readings),
                    movement: Some(step.movement),
                    perception: log.get(t + 1).map(|n| perception_targets(&n.perception)),
                });
            }
        }
    }
    Ok(samples)
}

/// The three networks of the fault-tolerant policy with their places in the weights.
struct Networks {
    fusion: Dense,
    perception: Dense,
    movement: Dense,
}

impl Networks {
    fn new() -> Self {
        Networks {
            fusion: Dense::new(&MlpShape::new(&FUSION_LAYERS)),
            perception: Dense::new(&MlpShape::new(&PERCEPTION_LAYERS)),
            movement: Dense::new(&MlpShape::new(&MOVEMENT_LAYERS)),
        }
    }

    fn splits(&self) -> (usize, usize) {
        let nf = self.fusion.parameter_count();
        (nf, nf + self.perception.parameter_count())
    }
}

/// Scratch buffers of one sample's gradient.
#[derive(Default)]
struct Scratch {
    fusion: Vec<Vec<f64>>,
    head: Vec<Vec<f64>>,
    grad_in: Vec<f64>,
}

/// Adds one sample's gradient to `grad`; returns whether the movement network picks the
/// demonstrator's movement (`None` for a sample without one).
fn accumulate(
    nets: &Networks,
    p: &[f64],
    sample: &Sample,
    grad: &mut [f64],
    scratch: &mut Scratch,
) -> Option<bool> {
    let (a, b) = nets.splits();
    let state: Vec<f64> = match &sample.readings {
        Some(x) => nets
            .fusion
            .forward(&p[..a], x, &mut scratch.fusion)
            .iter()
            .map(|v| v.tanh())
            .collect(),
        None => vec![0.0; STATE],
    };
    let mut grad_state = [0.0; STATE];
    if let Some(target) = &sample.perception {
        let y = nets.perception.forward(&p[a..b], &state, &mut scratch.head);
        let scale = 2.0 / y.len() as f64;
        let gy: Vec<f64> = y.iter().zip(target).map(|(y, t)| scale * (y - t)).collect();
        nets.perception.backward(
            &p[a..b],
            &scratch.head,
            &gy,
            &mut grad[a..b],
            &mut scratch.grad_in,
        );
        for (g, d) in grad_state.iter_mut().zip(&scratch.grad_in) {
            *g += d;
        }
    }
    let mut agrees = None;
    if let Some(target) = sample.movement {
        let y = nets.movement.forward(&p[b..], &state, &mut scratch.head);
        let top = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let z: f64 = y.iter().map(|v| (v - top).exp()).sum();
        let best = (0..y.len()).fold(0, |bi, i| if y[i] > y[bi] { i } else { bi });
        agrees = Some(best == target);
        let gy: Vec<f64> = y
            .iter()
            .enumerate()
            .map(|(i, v)| (v - top).exp() / z - if i == target { 1.0 } else { 0.0 })
            .collect();
        nets.movement.backward(
            &p[b..],
            &scratch.head,
            &gy,
            &mut grad[b..],
            &mut scratch.grad_in,
        );
        for (g, d) in grad_state.iter_mut().zip(&scratch.grad_in) {
            *g += d;
        }
    }
    if sample.readings.is_some() {
        // state = tanh(fusion output).
        let gy: Vec<f64> = grad_state
            .iter()
            .zip(&state)
            .map(|(g, s)| g * (1.0 - s * s))
            .collect();
        nets.fusion.backward(
            &p[..a],
            &scratch.fusion,
            &gy,
            &mut grad[..a],
            &mut scratch.grad_in,
        );
    }
    agrees
}

/// Clones the [`ScanningDemonstrator`] into the fault-tolerant policy's weights: its
/// episodes in each of `scenarios` (fresh mazes, drawn from `seed`; as many per scenario
/// as its weight asks, see [`ImitationConfig::episodes_per_scenario`]) under `sim`, then
/// `config.epochs` passes of Adam over the samples (see the module documentation).
pub fn clone_demonstrator(
    config: &ImitationConfig,
    scenarios: &[WeightedScenario],
    sim: &SimConfig,
    seed: u64,
) -> Result<Cloned, EnvError> {
    debug_assert_eq!(MOVEMENT_ACTIONS.len(), MOVEMENT_LAYERS[2]);
    let samples = demonstrations(config, scenarios, sim, seed)?;
    let nets = Networks::new();
    let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, &[tags::INIT]));
    let mut p = fit::initial_weights(
        &[&FUSION_LAYERS, &PERCEPTION_LAYERS, &MOVEMENT_LAYERS],
        &mut rng,
    );
    let mut scratch = Scratch::default();
    let agreement = fit::fit_epochs(
        &mut p,
        samples.len(),
        (config.epochs, config.batch_size, config.learning_rate),
        &mut rng,
        |k, p, grad| accumulate(&nets, p, &samples[k], grad, &mut scratch),
    );
    Ok(Cloned {
        weights: p,
        samples: samples.len(),
        agreement,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::fault_tolerant::FaultTolerantPolicy;
    use ftnav_sim::faults::FaultScenario;

    fn small() -> ImitationConfig {
        ImitationConfig {
            episodes_per_scenario: 30,
            epochs: 8,
            ..ImitationConfig::default()
        }
    }

    #[test]
    fn cloning_is_deterministic_and_learns_the_demonstrators_choices() {
        let scenarios = WeightedScenario::uniform(FaultScenario::paper_masks());
        let sim = config_for(
            &FaultTolerantPolicy::new(vec![0.0; FaultTolerantPolicy::parameter_count()].into()),
            &SimConfig::default(),
        );
        let a = clone_demonstrator(&small(), &scenarios, &sim, 3).unwrap();
        let b = clone_demonstrator(&small(), &scenarios, &sim, 3).unwrap();
        assert_eq!(a.weights.len(), FaultTolerantPolicy::parameter_count());
        assert!(a
            .weights
            .iter()
            .zip(&b.weights)
            .all(|(x, y)| x.to_bits() == y.to_bits()));
        // The baseline a network that learned nothing reaches: always the most frequent
        // movement. The clone must remove at least a third of that baseline's
        // disagreements in this short fit (8 epochs over 30 episodes a mask). The
        // demonstrator's turning direction depends on the step before, which the fused
        // state sees only through the wheel speeds, so a short fit leaves more of them.
        let samples = demonstrations(&small(), &scenarios, &sim, 3).unwrap();
        assert_eq!(samples.len(), a.samples);
        let mut counts = [0usize; 8];
        for m in samples.iter().filter_map(|s| s.movement) {
            counts[m] += 1;
        }
        let total: usize = counts.iter().sum();
        let majority = *counts.iter().max().unwrap() as f64 / total as f64;
        let bar = majority + (1.0 - majority) / 3.0;
        assert!(
            a.agreement > bar,
            "agreement {} ≤ {bar} (majority share {majority})",
            a.agreement
        );
        let c = clone_demonstrator(&small(), &scenarios, &sim, 4).unwrap();
        assert_ne!(a.weights, c.weights);
    }

    #[test]
    fn perception_targets_saturate_the_commands() {
        let t = perception_targets(&[
            WheelCommand::new(-50, 50),
            WheelCommand::new(0, 0),
            WheelCommand::new(50, -50),
        ]);
        let wheel = |y: f64| crate::policy::simple::to_wheel(y);
        assert_eq!(t.map(wheel), [-50, 50, 0, 0, 50, -50]);
    }
}
