//! The experiment of `ftnav reproduce`: the study ([`study`]) and its run.
//!
//! [`run`] takes the learned policies from a [`Host`] (which trains them, with checkpoints
//! and progress, or returns the shipped ones) and evaluates every policy through it (on its
//! threads, with its progress display); everything else — which policies, presets,
//! scenarios, sizes, seeds, comparisons and claims — is decided here, and results are found
//! by typed keys ([`PolicyKey`], [`Mask`]), not by position.

pub mod study;

pub use study::Study;

use crate::claims::{claim_table, claims, compare_metric, compare_survival};
use crate::claims::{ClaimInputs, ComparedMetric, Comparison};
pub use crate::key::PolicyKey;
pub use crate::reproduction::{ArenaRun, Measured, Measurements, Reproduction};
use crate::reproduction::{NoiseLevel, PolicySource, PresetInfo, ReproduceData, TrainingRun};
use crate::results::{summarize_scenario, ResultEntry};
use ftnav_learn::eval::{EvalProtocol, ScenarioResult};
use ftnav_learn::policy::file::{Architecture, PolicyFile};
use ftnav_learn::policy::{Named, Policy};
use ftnav_learn::preset::Preset;
use ftnav_learn::run::{EvalSpec, Evaluation, RunError, SimOverrides, TrainSpec};
use ftnav_learn::train::GenerationRecord;
use ftnav_sim::detect::XiMode;
use ftnav_sim::faults::{FaultScenario, Mask};
use ftnav_sim::reward::RewardConfig;
use std::time::Instant;
use study::{NOISE_LEVELS, TRANSFER_ARENAS, TRANSFER_MASK};
use thiserror::Error;

/// Errors of the experiment itself (the host's own errors pass through [`Host::Error`]).
#[derive(Debug, Error)]
pub enum ExperimentError {
    /// An evaluation of the study could not be built (its simulator or its worlds).
    #[error("cannot build the {which}: {source}")]
    Build {
        /// Which evaluation.
        which: String,
        /// Why.
        source: RunError,
    },
}

/// A learned policy handed to the experiment: its file, its training history, and where
/// it came from.
#[derive(Clone, Debug)]
pub struct Learned {
    /// The policy file.
    pub file: PolicyFile,
    /// One record per generation (empty if unknown).
    pub history: Vec<GenerationRecord>,
    /// "shipped policies/NAME.json", "trained in DIR", ...
    pub source: String,
}

/// What the experiment needs from whoever runs it.
pub trait Host {
    /// The host's error; the experiment's own errors convert into it.
    type Error: From<ExperimentError>;

    /// The learned policy of the run `spec` (its preset and architecture): trained, or
    /// shipped.
    fn learned(&mut self, spec: &TrainSpec) -> Result<Learned, Self::Error>;

    /// Runs `evaluation` with `policies` ([`Evaluation::run`]): every (policy, scenario)
    /// in the test maze and, separately, in the held-out mazes, in (policy, scenario)
    /// order.
    fn evaluate(
        &mut self,
        policies: &[Box<dyn Policy>],
        evaluation: &Evaluation,
    ) -> Result<(Vec<ScenarioResult>, Vec<ScenarioResult>), Self::Error>;

    /// Threads evaluation and training run on.
    fn threads(&self) -> usize;
}

/// Builds the evaluation `spec` of the study (`which` names it in errors).
fn build(spec: &EvalSpec, which: &str) -> Result<Evaluation, ExperimentError> {
    spec.build().map_err(|source| ExperimentError::Build {
        which: which.into(),
        source,
    })
}

/// Runs `spec` for every policy like [`Host::evaluate`], each policy with its own ξ
/// ([`PolicyKey::xi`]): consecutive policies of one mode are evaluated together.
fn evaluate_in_modes<H: Host>(
    host: &mut H,
    keys: &[PolicyKey],
    policies: &[Box<dyn Policy>],
    spec: &EvalSpec,
    which: &str,
) -> Result<(Vec<ScenarioResult>, Vec<ScenarioResult>), H::Error> {
    let (mut test, mut held) = (Vec::new(), Vec::new());
    let mut start = 0;
    while start < keys.len() {
        let xi = keys[start].xi();
        let end = (start..keys.len())
            .find(|&k| keys[k].xi() != xi)
            .unwrap_or(keys.len());
        let in_mode = EvalSpec {
            sim: SimOverrides {
                xi: Some(xi),
                ..spec.sim.clone()
            },
            ..spec.clone()
        };
        let evaluation = build(&in_mode, which)?;
        let (t, h) = host.evaluate(&policies[start..end], &evaluation)?;
        test.extend(t);
        held.extend(h);
        start = end;
    }
    Ok((test, held))
}

/// The learned policies of the study, each under its preset's name.
struct LearnedSet {
    files: Vec<((Preset, Architecture), Learned)>,
}

impl LearnedSet {
    fn policy(&self, key: PolicyKey) -> Box<dyn Policy> {
        match key {
            PolicyKey::BuiltIn(b) => b.policy(),
            PolicyKey::Learned(p, a) => {
                let (_, l) = self
                    .files
                    .iter()
                    .find(|(k, _)| *k == (p, a))
                    .expect("every learned policy of the study is in the set");
                Box::new(Named::new(key.name(), l.file.policy()))
            }
        }
    }

    fn history(&self, preset: Preset, arch: Architecture) -> &[GenerationRecord] {
        self.files
            .iter()
            .find(|(k, _)| *k == (preset, arch))
            .map_or(&[], |(_, l)| l.history.as_slice())
    }
}

fn learned_policies<H: Host>(study: &Study, host: &mut H) -> Result<LearnedSet, H::Error> {
    let mut files = Vec::new();
    for (preset, arch) in study.learned() {
        let learned = host.learned(&study.train_spec(preset, arch))?;
        files.push(((preset, arch), learned));
    }
    Ok(LearnedSet { files })
}

fn protocol(episodes: u32, seed: u64) -> EvalProtocol {
    EvalProtocol {
        episodes,
        seed,
        ..EvalProtocol::default()
    }
}

/// The arena runs: the presets' fault-tolerant policies with the front sensor dead.
fn transfer<H: Host>(
    study: &Study,
    set: &LearnedSet,
    host: &mut H,
) -> Result<(Vec<ArenaRun>, u32, f64), H::Error> {
    let keys: Vec<PolicyKey> = study
        .presets
        .iter()
        .map(|&p| PolicyKey::Learned(p, Architecture::FaultTolerant))
        .collect();
    let policies: Vec<Box<dyn Policy>> = keys.iter().map(|&k| set.policy(k)).collect();
    let step_seconds = policies.first().map_or(1.0, |p| p.step_seconds());
    let steps = Study::transfer_steps(step_seconds);
    let protocol = EvalProtocol {
        max_steps: Some(steps),
        ..protocol(study.settings.transfer_episodes, study.settings.seed)
    };
    let mut runs = Vec::new();
    for (arena, (world, name)) in TRANSFER_ARENAS.iter().enumerate() {
        let spec = EvalSpec::new(
            SimOverrides {
                world: Some(world.clone()),
                ..SimOverrides::default()
            },
            vec![TRANSFER_MASK.scenario()],
            protocol.clone(),
            0,
            0,
        );
        // Each policy with its own preset's ξ (the paper's told, ftnav's detected).
        let (r, _) = evaluate_in_modes(host, &keys, &policies, &spec, name)?;
        let measured = Measurements::new(&keys, 1, r);
        runs.extend(
            measured
                .0
                .into_iter()
                .map(|measured| ArenaRun { arena, measured }),
        );
    }
    Ok((runs, steps, step_seconds))
}

/// The robustness study: every policy against every fault type, then the noise sweep,
/// in the test maze.
fn robustness<H: Host>(
    study: &Study,
    keys: &[PolicyKey],
    policies: &[Box<dyn Policy>],
    host: &mut H,
) -> Result<(Vec<ResultEntry>, Vec<NoiseLevel>), H::Error> {
    let s = &study.settings;
    let in_test_maze = |sim, scenarios| {
        EvalSpec::new(
            sim,
            scenarios,
            protocol(s.robustness_episodes, s.seed),
            s.test_maze_seed,
            0,
        )
    };
    let faults = in_test_maze(SimOverrides::default(), study.robustness_scenarios());
    let (faults, _) = evaluate_in_modes(host, keys, policies, &faults, "robustness study")?;
    let mut noise = Vec::new();
    for &rate in &NOISE_LEVELS {
        let noisy = SimOverrides {
            outlier_rate: Some(rate),
            ..SimOverrides::default()
        };
        let healthy = in_test_maze(noisy, vec![FaultScenario::healthy()]);
        let (r, _) = evaluate_in_modes(host, keys, policies, &healthy, "noise sweep")?;
        noise.push(NoiseLevel {
            outlier_rate: rate,
            results: r.iter().map(summarize_scenario).collect(),
        });
    }
    Ok((faults.iter().map(summarize_scenario).collect(), noise))
}

/// The policies whose preset detects ξ, evaluated in the seven masks once more with ξ
/// told (the paper's protocol), for the side-by-side comparison: test and held-out mazes.
fn told_fault_tolerant<H: Host>(
    study: &Study,
    set: &LearnedSet,
    paper: &EvalSpec,
    host: &mut H,
) -> Result<(Vec<ScenarioResult>, Vec<ScenarioResult>), H::Error> {
    let policies: Vec<Box<dyn Policy>> = study
        .presets
        .iter()
        .filter(|p| p.xi() == XiMode::Detected)
        .map(|&p| set.policy(PolicyKey::Learned(p, Architecture::FaultTolerant)))
        .collect();
    if policies.is_empty() {
        return Ok((Vec::new(), Vec::new()));
    }
    let told = EvalSpec {
        sim: SimOverrides::xi(XiMode::Oracle),
        ..paper.clone()
    };
    host.evaluate(&policies, &build(&told, "evaluation with ξ told")?)
}

/// The `realistic` battery: every policy, in the test maze, with its own ξ.
fn realistic<H: Host>(
    study: &Study,
    keys: &[PolicyKey],
    policies: &[Box<dyn Policy>],
    host: &mut H,
) -> Result<Measurements, H::Error> {
    let s = &study.settings;
    let protocol = EvalProtocol {
        trajectories: 0,
        ..protocol(s.robustness_episodes, s.seed)
    };
    let battery = FaultScenario::realistic_battery();
    let n = battery.len();
    let spec = EvalSpec::new(
        SimOverrides::default(),
        battery,
        protocol,
        s.test_maze_seed,
        0,
    );
    let (r, _) = evaluate_in_modes(host, keys, policies, &spec, "realistic battery")?;
    Ok(Measurements::new(keys, n, r))
}

/// The statistical comparisons of the study's pairs in the test maze.
fn comparisons(study: &Study, test: &Measurements) -> Vec<Comparison> {
    let mut out = Vec::new();
    for pair in study.comparison_pairs() {
        let (Some(a), Some(b)) = (test.get(pair.a.0, pair.a.1), test.get(pair.b.0, pair.b.1))
        else {
            continue;
        };
        out.push(compare_survival(
            &pair.title,
            &a.raw,
            &a.entry,
            &b.raw,
            &b.entry,
        ));
        for metric in [ComparedMetric::Distance, ComparedMetric::Coverage] {
            out.push(compare_metric(
                &pair.title,
                &a.raw,
                &b.raw,
                metric,
                study.settings.seed,
            ));
        }
    }
    out
}

/// The claims table: every claim with a verdict per preset.
fn claim_rows(
    study: &Study,
    set: &LearnedSet,
    test: &Measurements,
    threads: usize,
) -> Vec<crate::claims::ClaimRow> {
    let entry = |k: PolicyKey, m: Mask| test.get(k, m).map(|m| &m.entry);
    let per_preset: Vec<(&str, Vec<crate::claims::Claim>)> = study
        .presets
        .iter()
        .map(|&preset| {
            let best = |arch: Architecture| {
                set.history(preset, arch)
                    .iter()
                    .map(|r| r.best)
                    .reduce(f64::max)
            };
            let shaped = |arch: Architecture| preset.reward(arch) != RewardConfig::spec();
            let simple = set.history(preset, Architecture::Simple);
            let simple_hours = simple.iter().map(|r| r.seconds).sum::<f64>() / 3600.0;
            let inputs = ClaimInputs {
                preset,
                entry: &entry,
                best_training: &best,
                shaped_reward: &shaped,
                generations_per_hour: (simple_hours > 0.0)
                    .then(|| simple.len() as f64 / simple_hours),
                threads,
            };
            (preset.name(), claims(&inputs))
        })
        .collect();
    claim_table(&per_preset)
}

/// Where the learned policies came from, and their training runs.
fn provenance(set: &LearnedSet) -> (Vec<PolicySource>, Vec<TrainingRun>) {
    set.files
        .iter()
        .map(|((preset, arch), l)| {
            let name = preset.policy_name(*arch);
            let source = PolicySource {
                policy: name.into(),
                source: l.source.clone(),
                validation_score: l.file.score,
                generations: l.file.generation,
                seed: l.file.seed,
            };
            let run = TrainingRun {
                policy: name.into(),
                history: l.history.clone(),
                seconds: l.history.iter().map(|r| r.seconds).sum(),
            };
            (source, run)
        })
        .unzip()
}

/// Runs the study: trains or takes the learned policies, evaluates every experiment,
/// computes the comparisons and the claims.
pub fn run<H: Host>(
    study: &Study,
    host: &mut H,
    command_line: Vec<String>,
) -> Result<Reproduction, H::Error> {
    let started = Instant::now();
    let s = &study.settings;
    let set = learned_policies(study, host)?;
    let keys = study.policies();
    let policies: Vec<Box<dyn Policy>> = keys.iter().map(|&k| set.policy(k)).collect();

    // The paper's protocol: every policy in the seven masks, test and held-out mazes.
    let masks = FaultScenario::paper_masks();
    let n_masks = masks.len();
    let paper = EvalSpec::new(
        SimOverrides::default(),
        masks,
        protocol(s.episodes, s.seed),
        s.test_maze_seed,
        s.held_out_mazes,
    );
    let Evaluation { sim, worlds, .. } = build(&paper, "test maze")?;
    let (test, held) = evaluate_in_modes(host, &keys, &policies, &paper, "test maze")?;
    let test = Measurements::new(&keys, n_masks, test);
    let (told, told_held) = told_fault_tolerant(study, &set, &paper, host)?;
    let (transfer, transfer_steps, transfer_step_seconds) = transfer(study, &set, host)?;
    let (robustness, noise) = robustness(study, &keys, &policies, host)?;
    let realistic = realistic(study, &keys, &policies, host)?;

    let threads = host.threads();
    let (sources, training) = provenance(&set);
    let data = ReproduceData {
        ftnav_version: env!("CARGO_PKG_VERSION").into(),
        command_line,
        settings: s.clone(),
        sim,
        presets: study.presets.iter().map(|&p| preset_info(p)).collect(),
        policies: sources,
        results: test.entries(),
        held_out_results: held.iter().map(summarize_scenario).collect(),
        told_results: told.iter().map(summarize_scenario).collect(),
        told_held_out_results: told_held.iter().map(summarize_scenario).collect(),
        realistic: realistic.entries(),
        transfer: transfer.iter().map(|r| r.measured.entry.clone()).collect(),
        robustness,
        noise,
        comparisons: comparisons(study, &test),
        claims: claim_rows(study, &set, &test, threads),
        training,
        seconds: started.elapsed().as_secs_f64(),
        threads,
    };
    Ok(Reproduction {
        data,
        test,
        realistic,
        transfer,
        test_world: worlds[0].clone(),
        transfer_steps,
        transfer_step_seconds,
    })
}

fn preset_info(p: Preset) -> PresetInfo {
    PresetInfo {
        preset: p.name().into(),
        changes: p.changes().into(),
        simple: p.policy_name(Architecture::Simple).into(),
        fault_tolerant: p.policy_name(Architecture::FaultTolerant).into(),
    }
}

#[cfg(test)]
mod tests {
    use super::study::ARCHITECTURES;
    use super::*;
    use ftnav_learn::policy::BuiltIn;

    #[test]
    fn policy_keys_name_the_policies_they_stand_for() {
        for b in BuiltIn::ALL {
            assert_eq!(PolicyKey::BuiltIn(b).name(), b.policy().name());
        }
        for p in Preset::ALL {
            for a in ARCHITECTURES {
                assert_eq!(PolicyKey::Learned(p, a).name(), p.policy_name(a));
            }
        }
    }
}
