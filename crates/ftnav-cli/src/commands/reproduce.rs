//! `ftnav reproduce`: the paper's experiments end to end, with the HTML report.

use super::eval::{eval_worlds, run_protocol};
use super::policies::shipped;
use super::train::{drive, resume_or_start, DriveOutcome};
use super::{prepare_out_dir, thread_pool};
use crate::cli::{ReproduceArgs, DEFAULT_TEST_MAZE_SEED};
use crate::error::{input, CliError, CliResult};
use crate::output::write_json;
use ftnav_learn::eval::{EvalProtocol, EvalWorld, ScenarioResult};
use ftnav_learn::policy::braitenberg::Braitenberg;
use ftnav_learn::policy::file::{Architecture, PolicyFile};
use ftnav_learn::policy::reactive::Reactive;
use ftnav_learn::policy::Policy;
use ftnav_learn::train::{GenerationRecord, TrainConfig, Trainer};
use ftnav_report::claims::{claims, compare_metric, compare_survival, ClaimInputs, Comparison};
use ftnav_report::report::{
    write_report, NoiseLevel, PolicySource, ReproduceData, Settings, TrainingRun,
};
use ftnav_report::results::{summarize_scenario, ResultEntry};
use ftnav_sim::env::SimConfig;
use ftnav_sim::faults::FaultScenario;
use ftnav_sim::world::arena::WorldSpec;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// The shipped training histories, for the training-curve figures of `--pretrained`.
const SHIPPED_SIMPLE_CSV: &str = include_str!("../../../../policies/simple.training.csv");
const SHIPPED_FT_CSV: &str = include_str!("../../../../policies/fault-tolerant.training.csv");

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

/// Trains (or resumes, or reuses) one policy in `dir`.
fn train_policy(
    arch: Architecture,
    s: &Settings,
    dir: &Path,
    pool: &rayon::ThreadPool,
    quiet: bool,
) -> CliResult<(PolicyFile, TrainingRun)> {
    std::fs::create_dir_all(dir)
        .map_err(|e| input(format!("--out: cannot create {}: {e}", dir.display())))?;
    let paper = TrainConfig::paper(arch);
    let cfg = TrainConfig {
        generations: s.generations,
        fine_tune_generations: s.fine_tune_generations,
        seed: s.seed,
        // A quick run validates a smaller hall of fame on fewer episodes.
        hall_of_fame: if s.quick { 16 } else { paper.hall_of_fame },
        validation_episodes: if s.quick {
            100
        } else {
            paper.validation_episodes
        },
        ..paper
    };
    let trainer = resume_or_start(dir, || {
        Trainer::new(cfg.clone(), SimConfig::default()).map_err(|e| input(e.to_string()))
    })?;
    if trainer.config() != &cfg {
        return Err(input(format!(
            "{} holds a run with other settings; remove it or choose another --out",
            dir.display()
        )));
    }
    let (trainer, outcome) = drive(trainer, dir, pool, 25, None, arch.name(), quiet)?;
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
            policy: arch.name().into(),
            history,
            seconds,
        },
    ))
}

fn scenarios(names: &[&str]) -> Vec<FaultScenario> {
    names
        .iter()
        .map(|n| FaultScenario::parse(n).expect("built-in scenario names parse"))
        .collect()
}

/// Runs `ftnav reproduce`.
pub fn run(args: &ReproduceArgs) -> CliResult {
    let started = Instant::now();
    let s = settings(args.quick, args.seed);
    prepare_out_dir(&args.out)?;
    let pool = thread_pool(args.threads)?;
    let threads = pool.current_num_threads();

    // 1. The learned policies.
    let mut training = Vec::new();
    let mut sources = Vec::new();
    let mut files = Vec::new();
    for arch in [Architecture::Simple, Architecture::FaultTolerant] {
        let (file, run, source) = if args.pretrained {
            let file = shipped(arch.name()).expect("shipped policies exist");
            let csv = match arch {
                Architecture::Simple => SHIPPED_SIMPLE_CSV,
                Architecture::FaultTolerant => SHIPPED_FT_CSV,
            };
            let history = parse_training_csv(csv);
            let seconds = history.iter().map(|r| r.seconds).sum();
            let run = TrainingRun {
                policy: arch.name().into(),
                history,
                seconds,
            };
            (file, run, format!("shipped policies/{}.json", arch.name()))
        } else {
            let dir = args.out.join("train").join(arch.name());
            let (file, run) = train_policy(arch, &s, &dir, &pool, args.quiet)?;
            (file, run, format!("trained in {}", dir.display()))
        };
        sources.push(PolicySource {
            policy: arch.name().into(),
            source,
            validation_score: file.score,
            generations: file.generation,
            seed: file.seed,
        });
        training.push(run);
        files.push(file);
    }
    let policies: Vec<Box<dyn Policy>> = vec![
        Box::new(Braitenberg::default()),
        files[0].policy(),
        files[1].policy(),
        Box::new(Reactive::default()),
    ];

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
    let ft_policy = [files[1].policy()];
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
    for (title, (pa, fa), (pb, fb)) in [
        (
            "simple vs Braitenberg, no faults",
            ("simple", "none"),
            ("braitenberg", "none"),
        ),
        (
            "simple vs reactive, no faults",
            ("simple", "none"),
            ("reactive", "none"),
        ),
        (
            "fault-tolerant vs simple, no faults",
            ("fault-tolerant", "none"),
            ("simple", "none"),
        ),
        (
            "fault-tolerant vs simple, front dead",
            ("fault-tolerant", "front"),
            ("simple", "front"),
        ),
        (
            "fault-tolerant vs simple, both sides dead",
            ("fault-tolerant", "sides"),
            ("simple", "sides"),
        ),
    ] {
        let (Some(ia), Some(ib)) = (find(&test, pa, fa), find(&test, pb, fb)) else {
            continue;
        };
        comparisons.push(compare_survival(
            title,
            &test[ia],
            &test_entries[ia],
            &test[ib],
            &test_entries[ib],
        ));
        for m in ["distance_m", "coverage_cells"] {
            comparisons.push(compare_metric(title, &test[ia], &test[ib], m, s.seed));
        }
    }
    let simple_hours = training[0].seconds / 3600.0;
    let entry_of = |p: &str, f: &str| test_entries.iter().find(|e| e.policy == p && e.fault == f);
    let claim_rows = claims(&ClaimInputs {
        entry: &entry_of,
        best_training: [
            training[0].history.iter().map(|r| r.best).reduce(f64::max),
            training[1].history.iter().map(|r| r.best).reduce(f64::max),
        ],
        generations_per_hour: (simple_hours > 0.0)
            .then(|| training[0].history.len() as f64 / simple_hours),
        threads,
    });

    // 6. Files.
    let data = ReproduceData {
        ftnav_version: env!("CARGO_PKG_VERSION").into(),
        command_line: std::env::args().collect(),
        settings: s,
        sim: sim.clone(),
        policies: sources,
        results: test_entries,
        held_out_results: held.iter().map(summarize_scenario).collect(),
        transfer: transfer.iter().map(summarize_scenario).collect(),
        robustness: robustness.iter().map(summarize_scenario).collect(),
        noise,
        comparisons,
        claims: claim_rows,
        training,
        seconds: started.elapsed().as_secs_f64(),
        threads,
    };
    write_report(&data, &test, &transfer, &worlds[0], &args.out)
        .map_err(|e| CliError::Failure(e.into()))?;
    write_json(&args.out.join("results.json"), &data)?;
    if !args.quiet {
        let reproduced = data
            .claims
            .iter()
            .filter(|c| c.reproduced == Some(true))
            .count();
        eprintln!(
            "{reproduced} of {} claims reproduced; wrote {} in {:.0} s",
            data.claims.len(),
            args.out.join("report.html").display(),
            started.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
