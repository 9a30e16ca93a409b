//! `ftnav reproduce`: the paper's experiments end to end, with the HTML report.

use super::eval::{eval_worlds, run_protocol};
use super::policies::{shipped, shipped_training_csv};
use super::train::{drive, resume_or_start, DriveOutcome};
use super::{prepare_out_dir, thread_pool};
use crate::cli::{ReproduceArgs, DEFAULT_TEST_MAZE_SEED};
use crate::error::{input, CliError, CliResult};
use crate::output::{write_atomic, write_json};
use ftnav_learn::eval::{EvalProtocol, EvalWorld, ScenarioResult};
use ftnav_learn::policy::braitenberg::Braitenberg;
use ftnav_learn::policy::file::{Architecture, PolicyFile};
use ftnav_learn::policy::reactive::Reactive;
use ftnav_learn::policy::{Named, Policy};
use ftnav_learn::preset::Preset;
use ftnav_learn::train::{GenerationRecord, TrainConfig, Trainer, Warmup};
use ftnav_report::claims::{
    claim_table, claims, compare_metric, compare_survival, Claim, ClaimInputs, Comparison,
};
use ftnav_report::replay::{self, ReplayData};
use ftnav_report::report::{
    write_report, NoiseLevel, PolicySource, PresetInfo, ReproduceData, Settings, TrainingRun,
};
use ftnav_report::results::{summarize_scenario, ResultEntry};
use ftnav_sim::env::SimConfig;
use ftnav_sim::faults::FaultScenario;
use ftnav_sim::world::arena::WorldSpec;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// The fault types of the robustness study (beyond the paper), on the front sensor.
pub const ROBUSTNESS_FAULTS: [&str; 8] = [
    "none",
    "dead:front",
    "stuck:front=1.0",
    "noise:front=0.3",
    "dropout:front=0.3",
    "bias:front=-0.3",
    "dead:front@30",
    "motor:left=0.5",
];

/// Outlier rates of the sensor-noise sweep (w_short = w_max = w_rand = rate / 3).
pub const NOISE_LEVELS: [f64; 5] = [0.0, 0.03, 0.1, 0.2, 0.3];

fn settings(quick: bool, seed: u64) -> Settings {
    if quick {
        Settings {
            quick,
            seed,
            generations: 30,
            fine_tune_generations: 10,
            episodes: 20,
            held_out_mazes: 2,
            transfer_episodes: 20,
            robustness_episodes: 20,
            test_maze_seed: DEFAULT_TEST_MAZE_SEED,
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
            test_maze_seed: DEFAULT_TEST_MAZE_SEED,
        }
    }
}

/// Parses a `training.csv` back into records (the shipped training histories).
pub fn parse_training_csv(text: &str) -> Vec<GenerationRecord> {
    use ftnav_learn::train::Phase;
    text.lines()
        .skip(1)
        .filter_map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            if f.len() < 8 {
                return None;
            }
            let num = |i: usize| f[i].parse::<f64>().ok();
            Some(GenerationRecord {
                generation: f[0].parse().ok()?,
                phase: if f[1] == "fine-tune" {
                    Phase::FineTune
                } else {
                    Phase::Main
                },
                best: num(2)?,
                mean: num(3)?,
                median: num(4)?,
                worst: num(5)?,
                sigma: num(6)?,
                seconds: num(7)?,
            })
        })
        .collect()
}

/// The training settings of `preset` for `arch` in this run: the preset's, with the run's
/// seed, and for a quick run a short training with a smaller validation.
pub fn run_train_config(preset: Preset, arch: Architecture, s: &Settings) -> TrainConfig {
    let full = preset.train_config(arch);
    if !s.quick {
        return TrainConfig {
            seed: s.seed,
            ..full
        };
    }
    let scale = |g: u64| g * s.generations / full.generations.max(1);
    TrainConfig {
        generations: s.generations,
        fine_tune_generations: s.fine_tune_generations,
        seed: s.seed,
        hall_of_fame: 16,
        validation_episodes: 100,
        restarts: 0,
        warmup: full.warmup.clone().map(|w| Warmup {
            generations: scale(w.generations),
            ..w
        }),
        ..full
    }
}

/// Trains (or resumes, or reuses) one policy of a preset in `dir`.
fn train_policy(
    preset: Preset,
    arch: Architecture,
    s: &Settings,
    dir: &Path,
    pool: &rayon::ThreadPool,
    quiet: bool,
) -> CliResult<(PolicyFile, TrainingRun)> {
    std::fs::create_dir_all(dir)
        .map_err(|e| input(format!("--out: cannot create {}: {e}", dir.display())))?;
    let cfg = run_train_config(preset, arch, s);
    let sim = preset.sim_config(arch);
    let trainer = resume_or_start(dir, || {
        Trainer::new(cfg.clone(), sim.clone()).map_err(|e| input(e.to_string()))
    })?;
    if trainer.config() != &cfg || trainer.sim() != &sim {
        return Err(input(format!(
            "{} holds a run with other settings; remove it or choose another --out",
            dir.display()
        )));
    }
    let name = preset.policy_name(arch);
    let (trainer, outcome) = drive(trainer, dir, pool, 25, None, name, quiet)?;
    if outcome == DriveOutcome::Interrupted {
        eprintln!("interrupted; run the same command again to continue");
        return Err(CliError::Interrupted);
    }
    let file = super::train::policy_file(&trainer)
        .ok_or_else(|| CliError::Failure(anyhow::anyhow!("training chose no solution")))?;
    let history = trainer.history().to_vec();
    let seconds: f64 = history.iter().map(|r| r.seconds).sum();
    Ok((
        file,
        TrainingRun {
            policy: name.into(),
            history,
            seconds,
        },
    ))
}

/// A preset's two learned policies, trained in this run or shipped.
struct PresetRun {
    preset: Preset,
    files: Vec<PolicyFile>,
    training: Vec<TrainingRun>,
}

impl PresetRun {
    fn info(&self) -> PresetInfo {
        PresetInfo {
            preset: self.preset.name().into(),
            changes: self.preset.changes().into(),
            simple: self.preset.policy_name(Architecture::Simple).into(),
            fault_tolerant: self.preset.policy_name(Architecture::FaultTolerant).into(),
        }
    }

    /// The policy of an architecture, under its preset's name.
    fn policy(&self, arch: Architecture) -> Box<dyn Policy> {
        let i = ARCHITECTURES.iter().position(|a| *a == arch).unwrap_or(0);
        Box::new(Named::new(
            self.preset.policy_name(arch),
            self.files[i].policy(),
        ))
    }
}

/// The learned architectures, in the order of [`PresetRun`]'s vectors.
const ARCHITECTURES: [Architecture; 2] = [Architecture::Simple, Architecture::FaultTolerant];

/// Trains, or takes the shipped, policies of every preset.
fn learned_policies(
    args: &ReproduceArgs,
    s: &Settings,
    pool: &rayon::ThreadPool,
) -> CliResult<(Vec<PresetRun>, Vec<PolicySource>)> {
    let mut runs = Vec::new();
    let mut sources = Vec::new();
    let chosen: Vec<Preset> = args
        .preset
        .map_or(Preset::ALL.to_vec(), |p| vec![p.preset()]);
    for preset in chosen {
        let mut run = PresetRun {
            preset,
            files: Vec::new(),
            training: Vec::new(),
        };
        for arch in ARCHITECTURES {
            let name = preset.policy_name(arch);
            let (file, training, source) = if args.pretrained {
                let file = shipped(name).expect("shipped policies exist");
                let history = parse_training_csv(shipped_training_csv(name).unwrap_or(""));
                let seconds = history.iter().map(|r| r.seconds).sum();
                let training = TrainingRun {
                    policy: name.into(),
                    history,
                    seconds,
                };
                (file, training, format!("shipped policies/{name}.json"))
            } else {
                let dir = args.out.join("train").join(preset.name()).join(arch.name());
                let (file, training) = train_policy(preset, arch, s, &dir, pool, args.quiet)?;
                (file, training, format!("trained in {}", dir.display()))
            };
            sources.push(PolicySource {
                policy: name.into(),
                source,
                validation_score: file.score,
                generations: file.generation,
                seed: file.seed,
            });
            run.files.push(file);
            run.training.push(training);
        }
        runs.push(run);
    }
    Ok((runs, sources))
}

fn scenarios(names: &[&str]) -> Vec<FaultScenario> {
    names
        .iter()
        .map(|n| FaultScenario::parse(n).expect("built-in scenario names parse"))
        .collect()
}

/// A statistical comparison: its title and the two (policy, fault) compared.
struct Pair {
    title: String,
    a: (String, &'static str),
    b: (String, &'static str),
}

/// The statistical comparisons, for every preset's policies.
fn comparison_pairs(presets: &[PresetRun]) -> Vec<Pair> {
    let mut out = Vec::new();
    for p in presets {
        let simple = p.preset.policy_name(Architecture::Simple);
        let ft = p.preset.policy_name(Architecture::FaultTolerant);
        let pair = |a: &str, fa, b: &str, fb, what: &str| Pair {
            title: format!("{a} vs {b}, {what}"),
            a: (a.to_string(), fa),
            b: (b.to_string(), fb),
        };
        out.push(pair(simple, "none", "braitenberg", "none", "no faults"));
        out.push(pair(simple, "none", "reactive", "none", "no faults"));
        out.push(pair(ft, "none", simple, "none", "no faults"));
        out.push(pair(ft, "front", simple, "front", "front dead"));
        out.push(pair(ft, "sides", simple, "sides", "both sides dead"));
    }
    out
}

/// Runs `ftnav reproduce`.
pub fn run(args: &ReproduceArgs) -> CliResult {
    let started = Instant::now();
    let s = settings(args.quick, args.seed);
    prepare_out_dir(&args.out)?;
    let pool = thread_pool(args.threads)?;
    let threads = pool.current_num_threads();

    // 1. The learned policies of every preset.
    let (presets, sources) = learned_policies(args, &s, &pool)?;
    let mut policies: Vec<Box<dyn Policy>> = vec![Box::new(Braitenberg::default())];
    for p in &presets {
        for arch in ARCHITECTURES {
            policies.push(p.policy(arch));
        }
    }
    policies.push(Box::new(Reactive::default()));

    // 2. The paper's protocol: every policy in the seven masks, test and held-out mazes.
    let sim = SimConfig::default();
    let protocol = EvalProtocol {
        episodes: s.episodes,
        seed: s.seed,
        ..EvalProtocol::default()
    };
    let worlds = eval_worlds(&sim, s.test_maze_seed, s.held_out_mazes)?;
    let masks = FaultScenario::paper_masks();
    let (test, held) =
        pool.install(|| run_protocol(&policies, &masks, &sim, &protocol, &worlds, args.quiet))?;

    // 3. Transfer to the real arena, in simulation: fault-tolerant, front dead, 90 s.
    let ft_policy: Vec<Box<dyn Policy>> = presets
        .iter()
        .map(|p| p.policy(Architecture::FaultTolerant))
        .collect();
    let front = scenarios(&["front"]);
    let transfer_protocol = EvalProtocol {
        episodes: s.transfer_episodes,
        seed: s.seed,
        max_steps: Some(13),
        ..EvalProtocol::default()
    };
    let mut transfer = Vec::new();
    for spec in [WorldSpec::Arena, WorldSpec::ArenaObstacle] {
        let arena_sim = SimConfig {
            world: spec.clone(),
            ..SimConfig::default()
        };
        let world = spec
            .build(&arena_sim.maze, 0)
            .map_err(|e| CliError::Failure(e.into()))?;
        let ws = [EvalWorld {
            seed: 0,
            world: Arc::new(world),
        }];
        let (r, _) = pool.install(|| {
            run_protocol(
                &ft_policy,
                &front,
                &arena_sim,
                &transfer_protocol,
                &ws,
                args.quiet,
            )
        })?;
        transfer.extend(r);
    }

    // 4. Robustness: every policy against every fault type, and against sensor noise.
    let robust_protocol = EvalProtocol {
        episodes: s.robustness_episodes,
        seed: s.seed,
        ..EvalProtocol::default()
    };
    let test_world = &worlds[..1];
    let (robustness, _) = pool.install(|| {
        run_protocol(
            &policies,
            &scenarios(&ROBUSTNESS_FAULTS),
            &sim,
            &robust_protocol,
            test_world,
            args.quiet,
        )
    })?;
    let mut noise = Vec::new();
    for &rate in &NOISE_LEVELS {
        let mut noisy = SimConfig::default();
        let n = &mut noisy.sensors.noise;
        n.w_hit = 1.0 - rate;
        n.w_short = rate / 3.0;
        n.w_max = rate / 3.0;
        n.w_rand = rate - 2.0 * rate / 3.0;
        let (r, _) = pool.install(|| {
            run_protocol(
                &policies,
                &scenarios(&["none"]),
                &noisy,
                &robust_protocol,
                test_world,
                args.quiet,
            )
        })?;
        noise.push(NoiseLevel {
            outlier_rate: rate,
            results: r.iter().map(summarize_scenario).collect(),
        });
    }

    // 5. Statistics and claims.
    let find = |rs: &[ScenarioResult], p: &str, f: &str| {
        rs.iter()
            .position(|r| r.policy == p && r.scenario.name == f)
    };
    let test_entries: Vec<ResultEntry> = test.iter().map(summarize_scenario).collect();
    let mut comparisons: Vec<Comparison> = Vec::new();
    for Pair { title, a, b } in comparison_pairs(&presets) {
        let (Some(ia), Some(ib)) = (find(&test, &a.0, a.1), find(&test, &b.0, b.1)) else {
            continue;
        };
        comparisons.push(compare_survival(
            &title,
            &test[ia],
            &test_entries[ia],
            &test[ib],
            &test_entries[ib],
        ));
        for m in ["distance_m", "coverage_cells"] {
            comparisons.push(compare_metric(&title, &test[ia], &test[ib], m, s.seed));
        }
    }
    let entry_of = |p: &str, f: &str| test_entries.iter().find(|e| e.policy == p && e.fault == f);
    let per_preset: Vec<(&str, Vec<Claim>)> = presets
        .iter()
        .map(|p| {
            let best = |i: usize| {
                p.training[i]
                    .history
                    .iter()
                    .map(|r| r.best)
                    .reduce(f64::max)
            };
            let simple_hours = p.training[0].seconds / 3600.0;
            let claims = claims(&ClaimInputs {
                entry: &entry_of,
                simple: p.preset.policy_name(Architecture::Simple),
                fault_tolerant: p.preset.policy_name(Architecture::FaultTolerant),
                best_training: [best(0), best(1)],
                generations_per_hour: (simple_hours > 0.0)
                    .then(|| p.training[0].history.len() as f64 / simple_hours),
                threads,
            });
            (p.preset.name(), claims)
        })
        .collect();
    let claim_rows = claim_table(&per_preset);

    // 6. Files.
    let data = ReproduceData {
        ftnav_version: env!("CARGO_PKG_VERSION").into(),
        command_line: std::env::args().collect(),
        settings: s,
        sim: sim.clone(),
        presets: presets.iter().map(PresetRun::info).collect(),
        policies: sources,
        results: test_entries,
        held_out_results: held.iter().map(summarize_scenario).collect(),
        transfer: transfer.iter().map(summarize_scenario).collect(),
        robustness: robustness.iter().map(summarize_scenario).collect(),
        noise,
        comparisons,
        claims: claim_rows,
        training: presets.into_iter().flat_map(|p| p.training).collect(),
        seconds: started.elapsed().as_secs_f64(),
        threads,
    };
    write_report(&data, &test, &transfer, &worlds[0], &args.out)
        .map_err(|e| CliError::Failure(e.into()))?;
    write_json(&args.out.join("results.json"), &data)?;
    let replay = ReplayData::from_results(&sim, &worlds[0], &test);
    write_atomic(
        &args.out.join(replay::FILE_NAME),
        replay.to_json().as_bytes(),
    )?;
    if !args.quiet {
        let reproduced = data
            .claims
            .iter()
            .filter(|c| c.verdicts.first().and_then(|v| v.reproduced) == Some(true))
            .count();
        eprintln!(
            "{reproduced} of {} claims reproduced with the default preset; wrote {} in {:.0} s",
            data.claims.len(),
            args.out.join("report.html").display(),
            started.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
