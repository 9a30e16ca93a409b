//! The simple policy's imitation start: the [`Reactive`] controller cloned into the simple
//! network.
//!
//! Trained from the origin, CMA-ES settles on a simple policy that drives at about three
//! quarters of full speed (see `docs/DECISIONS.md`, "Imitation start"): nothing in the
//! reward pays for speed but earlier coverage, and a slower style is found first. The
//! reactive controller drives at full speed and turns only at a wall; cloning it puts the
//! search's start inside that style, and CMA-ES then tunes it on the training reward.
//!
//! Cloning is supervised regression: the network's two outputs are trained with the
//! squared error towards the demonstrator's wheel commands / 50 (slightly past ±1, so
//! that full speed rounds to ±50), on the demonstrator's own episodes and then, for
//! [`ImitationConfig::dagger_rounds`] rounds, on the states the clone itself reaches,
//! labelled by the demonstrator (DAgger, Ross, Gordon & Bagnell 2011): a clone that
//! drifts off the demonstrator's states learns what the demonstrator would do there.
//! Single-threaded and drawn from the run's seed, so the weights are deterministic.

use super::config::{episodes_for, tags, Cloned, ImitationConfig};
use super::dense::Dense;
use super::fit::{fit_epochs, initial_weights};
use crate::eval::config_for;
use crate::policy::mlp::MlpShape;
use crate::policy::reactive::{Reactive, ReactiveParams};
use crate::policy::simple::{SimplePolicy, MAX_COMMAND, SIMPLE_LAYERS};
use crate::policy::Policy;
use ftnav_sim::env::{Env, EnvError, ResetOptions, SimConfig};
use ftnav_sim::faults::WeightedScenario;
use ftnav_sim::rng::derive_seed;
use ftnav_sim::robot::WheelCommand;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Targets past ±1 by this factor, so that a full-speed command saturates at ±50.
const OVERSHOOT: f64 = 1.02;

/// Wheel commands within this many motor units of the demonstrator's count as agreeing.
const AGREEMENT_UNITS: i32 = 2;

/// One supervised sample: the simple policy's input and the demonstrator's command / 50.
struct Sample {
    input: [f64; 8],
    target: [f64; 2],
}

fn target(command: WheelCommand) -> [f64; 2] {
    [command.left, command.right].map(|c| f64::from(c) / MAX_COMMAND * OVERSHOOT)
}

/// Episodes in every scenario driven by `driver` (the demonstrator, or the clone), each
/// step labelled with the demonstrator's command for the observation.
fn labelled_episodes(
    config: &ImitationConfig,
    scenarios: &[WeightedScenario],
    sim: &SimConfig,
    seed: u64,
    round: u64,
    driver: &mut dyn Policy,
) -> Result<Vec<Sample>, EnvError> {
    let demonstrator = demonstrator(config);
    let mut env = Env::new(config_for(&demonstrator, sim))?;
    let mut samples = Vec::new();
    for (s, weighted) in scenarios.iter().enumerate() {
        for i in 0..episodes_for(config, weighted.weight) {
            let opts = ResetOptions {
                seed: derive_seed(seed, &[tags::EPISODE, round, s as u64, i]),
                maze_seed: None,
                start: None,
                faults: weighted.scenario.spec.clone(),
            };
            driver.reset();
            env.run_episode(
                &opts,
                |env, obs| {
                    samples.push(Sample {
                        input: SimplePolicy::input(obs),
                        target: target(demonstrator.command(obs)),
                    });
                    let command = driver.act(obs);
                    env.step(command)
                },
                |_| {},
            )?;
        }
    }
    Ok(samples)
}

/// The demonstrator of `config`, with the simple policy's step and episode length.
fn demonstrator(config: &ImitationConfig) -> Reactive {
    let defaults = ReactiveParams::default();
    Reactive {
        params: ReactiveParams {
            step_seconds: defaults.step_seconds,
            steps: defaults.steps,
            ..config.reactive.clone()
        },
    }
}

/// `config.epochs` passes of Adam over `samples`; returns the share of samples whose
/// commands agreed with the demonstrator's in the last pass (measured before each update).
fn fit(
    net: &Dense,
    p: &mut [f64],
    samples: &[Sample],
    config: &ImitationConfig,
    rng: &mut ChaCha8Rng,
) -> f64 {
    let (mut acts, mut grad_in) = (Vec::new(), Vec::new());
    let wheel = crate::policy::simple::to_wheel;
    fit_epochs(
        p,
        samples.len(),
        (config.epochs, config.batch_size, config.learning_rate),
        rng,
        |k, p, grad| {
            let sample = &samples[k];
            let y = net.forward(p, &sample.input, &mut acts);
            let agrees = y
                .iter()
                .zip(&sample.target)
                .all(|(y, t)| (wheel(*y) - wheel(*t)).abs() <= AGREEMENT_UNITS);
            let gy: Vec<f64> = y.iter().zip(&sample.target).map(|(y, t)| y - t).collect();
            net.backward(p, &acts, &gy, grad, &mut grad_in);
            Some(agrees)
        },
    )
}

/// Clones the [`Reactive`] controller into the simple policy's weights: its episodes in
/// each of `scenarios` (fresh mazes drawn from `seed`, as many per scenario as its weight
/// asks), `config.epochs` passes of Adam, then `config.dagger_rounds` rounds that add the
/// clone's own episodes, labelled by the demonstrator, and fit again (see the module
/// documentation).
pub fn clone_reactive(
    config: &ImitationConfig,
    scenarios: &[WeightedScenario],
    sim: &SimConfig,
    seed: u64,
) -> Result<Cloned, EnvError> {
    let net = Dense::new(&MlpShape::new(&SIMPLE_LAYERS));
    let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, &[tags::INIT]));
    let mut p = initial_weights(&[&SIMPLE_LAYERS], &mut rng);
    let mut demonstrator = demonstrator(config);
    let mut samples = labelled_episodes(config, scenarios, sim, seed, 0, &mut demonstrator)?;
    let mut agreement = fit(&net, &mut p, &samples, config, &mut rng);
    for round in 1..=u64::from(config.dagger_rounds) {
        let mut clone = SimplePolicy::new(p.clone().into());
        samples.extend(labelled_episodes(
            config, scenarios, sim, seed, round, &mut clone,
        )?);
        agreement = fit(&net, &mut p, &samples, config, &mut rng);
    }
    Ok(Cloned {
        weights: p,
        samples: samples.len(),
        agreement,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftnav_sim::faults::FaultScenario;

    fn small() -> ImitationConfig {
        ImitationConfig {
            episodes_per_scenario: 40,
            epochs: 100,
            ..ImitationConfig::default()
        }
    }

    fn healthy() -> Vec<WeightedScenario> {
        WeightedScenario::uniform([FaultScenario::parse("none").unwrap()])
    }

    #[test]
    fn cloning_is_deterministic_and_learns_the_demonstrators_commands() {
        let sim = SimConfig::default();
        let a = clone_reactive(&small(), &healthy(), &sim, 3).unwrap();
        let b = clone_reactive(&small(), &healthy(), &sim, 3).unwrap();
        assert_eq!(a.weights.len(), SimplePolicy::parameter_count());
        assert!(a
            .weights
            .iter()
            .zip(&b.weights)
            .all(|(x, y)| x.to_bits() == y.to_bits()));
        // The clone's squared error on the samples must be well below that of the best
        // constant command (the mean target), which is what a network that learned
        // nothing of the readings would output.
        let samples = labelled_episodes(
            &small(),
            &healthy(),
            &sim,
            3,
            0,
            &mut demonstrator(&small()),
        )
        .unwrap();
        assert_eq!(samples.len(), a.samples);
        let n = samples.len() as f64;
        let mean: [f64; 2] =
            std::array::from_fn(|k| samples.iter().map(|s| s.target[k]).sum::<f64>() / n);
        let net = Dense::new(&MlpShape::new(&SIMPLE_LAYERS));
        let mut acts = Vec::new();
        let (mut clone_error, mut constant_error) = (0.0, 0.0);
        for s in &samples {
            let y = net.forward(&a.weights, &s.input, &mut acts);
            for k in 0..2 {
                clone_error += (y[k] - s.target[k]).powi(2);
                constant_error += (mean[k] - s.target[k]).powi(2);
            }
        }
        assert!(
            clone_error < 0.5 * constant_error,
            "clone {clone_error} against constant {constant_error}"
        );
        assert!(a.agreement > 0.0 && a.agreement <= 1.0);
        assert_ne!(
            a.weights,
            clone_reactive(&small(), &healthy(), &sim, 4)
                .unwrap()
                .weights
        );
    }

    #[test]
    fn dagger_rounds_add_the_clones_own_episodes() {
        let sim = SimConfig::default();
        let config = ImitationConfig {
            episodes_per_scenario: 5,
            epochs: 2,
            dagger_rounds: 2,
            ..ImitationConfig::default()
        };
        let plain = clone_reactive(
            &ImitationConfig {
                dagger_rounds: 0,
                ..config.clone()
            },
            &healthy(),
            &sim,
            1,
        )
        .unwrap();
        let dagger = clone_reactive(&config, &healthy(), &sim, 1).unwrap();
        // Three rounds of five episodes of at most 60 steps each, at least one step each.
        assert!(dagger.samples > plain.samples && dagger.samples <= 3 * 5 * 60);
        assert_ne!(dagger.weights, plain.weights);
    }

    #[test]
    fn the_demonstrator_keeps_the_simple_policys_step_whatever_its_parameters_say() {
        let config = ImitationConfig {
            reactive: ReactiveParams {
                turn_distance: 0.45,
                step_seconds: 1.0,
                steps: 240,
                ..ReactiveParams::default()
            },
            ..ImitationConfig::default()
        };
        let d = demonstrator(&config);
        assert_eq!(d.params.turn_distance, 0.45);
        assert_eq!((d.params.step_seconds, d.params.steps), (4.0, 60));
    }
}
