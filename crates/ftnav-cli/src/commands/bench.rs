//! `ftnav bench`: the simulator's speed on the reference workload.

use super::common::{check_runnable, config_overrides, run_error, thread_pool};
use crate::cli::{BenchArgs, BenchSection};
use crate::error::{CliError, CliResult};
use ftnav_learn::cmaes::timing::seconds_per_generation;
use ftnav_learn::cmaes::Mode;
use ftnav_learn::policy::file::Architecture;
use ftnav_learn::preset::Preset;
use ftnav_learn::run::{SimOverrides, TrainOverrides, TrainSpec, TrainStart};
use ftnav_sim::env::Env;
use ftnav_sim::env::SimConfig;
use ftnav_sim::workload::{run_reference_episodes, WorkloadTotals};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// Length of a conventional fixed physics step, seconds: `physics_steps_per_s` counts how
/// many such steps a fixed-step simulator would have to take per second to keep up.
const CONVENTIONAL_PHYSICS_STEP: f64 = 0.05;

/// What `ftnav bench --json` prints (sections not measured are absent).
#[derive(Debug, Default, Serialize)]
struct BenchReport {
    ftnav_version: &'static str,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    sim: Option<SimReport>,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    training: Option<TrainingReport>,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    optimizer: Option<OptimizerReport>,
}

/// Simulator speed.
#[derive(Debug, Serialize)]
struct SimReport {
    episodes: u64,
    threads: usize,
    /// Full-length episodes per second on one thread, a fresh maze per episode (training).
    episodes_per_s_1thread: f64,
    /// Same, all episodes in one fixed maze (evaluation).
    episodes_per_s_fixed_maze_1thread: f64,
    /// Full-length episodes per second on all threads, fresh mazes.
    episodes_per_s_all_threads: f64,
    /// Policy steps per second on one thread.
    policy_steps_per_s_1thread: f64,
    /// Simulated seconds per wall-clock second on one thread, divided by 50 ms.
    physics_steps_per_s: f64,
    /// Reference episodes that collided (should be 0).
    collided_episodes: u64,
}

/// Seconds per training generation (paper setting: 16 candidates × 8 episodes, separable
/// CMA-ES), on all threads, mean over the measured generations.
#[derive(Debug, Serialize)]
struct TrainingReport {
    training_generations_measured: u64,
    generation_seconds_simple: f64,
    generation_seconds_fault_tolerant: f64,
}

/// CMA-ES ask + tell per generation (λ = 16), excluding fitness evaluation.
#[derive(Debug, Serialize)]
struct OptimizerReport {
    optimizer_seconds_per_generation: OptimizerTimes,
}

#[derive(Debug, Serialize)]
struct OptimizerTimes {
    /// Separable, n = the simple policy's parameter count (1122).
    sep_n1122: f64,
    sep_n2500: f64,
    full_n1122: f64,
    full_n2500: f64,
}

/// Mean seconds per generation of the first `generations` generations of a paper-setting
/// run, in the simulator benchmarked (`sim`: the `paper` preset's, with `--config` over it
/// and `sim`'s ξ). Early generations collide sooner than trained ones, so this is a lower
/// bound for a late generation; `ftnav train` reports the real time per generation in
/// training.csv.
fn generation_seconds(
    arch: Architecture,
    config: &SimOverrides,
    sim: &SimConfig,
    generations: u64,
) -> CliResult<f64> {
    let spec = TrainSpec {
        train: TrainOverrides {
            generations: Some(generations + 1),
            fine_tune_generations: Some(0),
            ..TrainOverrides::default()
        },
        sim: SimOverrides {
            xi: Some(sim.detection.xi),
            ..config.clone()
        },
        ..TrainSpec::new(Preset::Paper, arch)
    };
    let mut trainer = TrainStart::New(spec).trainer().map_err(run_error)?;
    let t = Instant::now();
    for _ in 0..generations {
        trainer.step().map_err(|e| CliError::Failure(e.into()))?;
    }
    Ok(t.elapsed().as_secs_f64() / generations as f64)
}

fn measure(
    env: &mut Env,
    seed: u64,
    episodes: u64,
    fresh: bool,
) -> CliResult<(WorkloadTotals, f64)> {
    // Warm-up: caches, allocator, branch predictors.
    run_reference_episodes(env, seed ^ 0xABCD, 0, (episodes / 20).max(1), fresh)
        .map_err(|e| CliError::Failure(e.into()))?;
    let t = Instant::now();
    let totals = run_reference_episodes(env, seed, 0, episodes, fresh)
        .map_err(|e| CliError::Failure(e.into()))?;
    Ok((totals, t.elapsed().as_secs_f64()))
}

/// Runs the benchmark.
pub fn run(args: &BenchArgs) -> CliResult {
    let config = config_overrides(args.config.as_deref());
    let cfg = config.over(SimConfig::default()).map_err(run_error)?;
    check_runnable(&cfg)?;
    let pool = thread_pool(args.threads)?;
    let mut report = BenchReport {
        ftnav_version: env!("CARGO_PKG_VERSION"),
        ..BenchReport::default()
    };
    if args.sections.contains(&BenchSection::Sim) {
        report.sim = Some(bench_sim(args, &cfg, &pool)?);
    }
    if args.sections.contains(&BenchSection::Training) {
        let generations = 20;
        let (simple, ft) = pool.install(|| -> CliResult<(f64, f64)> {
            Ok((
                generation_seconds(Architecture::Simple, &config, &cfg, generations)?,
                generation_seconds(Architecture::FaultTolerant, &config, &cfg, generations)?,
            ))
        })?;
        report.training = Some(TrainingReport {
            training_generations_measured: generations,
            generation_seconds_simple: simple,
            generation_seconds_fault_tolerant: ft,
        });
    }
    if args.sections.contains(&BenchSection::Optimizer) {
        // The simple policy's parameter count (the field names keep the paper's 1122).
        let simple_n = Architecture::Simple.parameter_count();
        report.optimizer = Some(OptimizerReport {
            optimizer_seconds_per_generation: OptimizerTimes {
                sep_n1122: seconds_per_generation(Mode::Separable, simple_n, 200),
                sep_n2500: seconds_per_generation(Mode::Separable, 2500, 200),
                full_n1122: seconds_per_generation(Mode::Full, simple_n, 26),
                full_n2500: seconds_per_generation(Mode::Full, 2500, 30),
            },
        });
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Failure(e.into()))?
        );
    } else {
        print_report(&report, pool.current_num_threads());
    }
    Ok(())
}

fn bench_sim(args: &BenchArgs, cfg: &SimConfig, pool: &rayon::ThreadPool) -> CliResult<SimReport> {
    let mut env = Env::new(cfg.clone()).map_err(|e| CliError::Failure(e.into()))?;
    let (fresh, fresh_s) = measure(&mut env, args.seed, args.episodes, true)?;
    let (fixed, fixed_s) = measure(&mut env, args.seed, args.episodes, false)?;

    let threads = pool.current_num_threads();
    let chunks = (threads as u64 * 8).min(args.episodes);
    let per = args.episodes.div_ceil(chunks);
    let t = Instant::now();
    let all: Result<Vec<WorkloadTotals>, _> = pool.install(|| {
        (0..chunks)
            .into_par_iter()
            .map(|c| {
                let first = c * per;
                let count = per.min(args.episodes.saturating_sub(first));
                let mut env = Env::new(cfg.clone())?;
                run_reference_episodes(&mut env, args.seed, first, count, true)
            })
            .collect()
    });
    let all_s = t.elapsed().as_secs_f64();
    let all = all
        .map_err(|e| CliError::Failure(e.into()))?
        .into_iter()
        .fold(WorkloadTotals::default(), WorkloadTotals::merge);

    Ok(SimReport {
        episodes: args.episodes,
        threads,
        episodes_per_s_1thread: fresh.episodes as f64 / fresh_s,
        episodes_per_s_fixed_maze_1thread: fixed.episodes as f64 / fixed_s,
        episodes_per_s_all_threads: all.episodes as f64 / all_s,
        policy_steps_per_s_1thread: fresh.steps as f64 / fresh_s,
        physics_steps_per_s: fresh.simulated_seconds / CONVENTIONAL_PHYSICS_STEP / fresh_s,
        collided_episodes: fresh.collided + fixed.collided + all.collided,
    })
}

fn print_report(report: &BenchReport, threads: usize) {
    println!("ftnav {} — speed", report.ftnav_version);
    if let Some(r) = &report.sim {
        println!(
            "  full-length episodes/s, 1 thread, fresh maze each: {:>10.0}",
            r.episodes_per_s_1thread
        );
        println!(
            "  full-length episodes/s, 1 thread, one fixed maze:  {:>10.0}",
            r.episodes_per_s_fixed_maze_1thread
        );
        println!(
            "  full-length episodes/s, {} threads:                {:>10.0}",
            r.threads, r.episodes_per_s_all_threads
        );
        println!(
            "  policy steps/s, 1 thread:                          {:>10.0}",
            r.policy_steps_per_s_1thread
        );
        println!(
            "  50 ms physics-step equivalents/s, 1 thread:        {:>10.0}",
            r.physics_steps_per_s
        );
        if r.collided_episodes > 0 {
            println!(
                "  note: {} reference episodes collided",
                r.collided_episodes
            );
        }
    }
    if let Some(t) = &report.training {
        println!(
            "  training generation (16 × 8 episodes), {}, {threads} threads:         {:>8.4} s",
            Architecture::Simple.name(),
            t.generation_seconds_simple
        );
        println!(
            "  training generation (16 × 8 episodes), {}, {threads} threads: {:>8.4} s",
            Architecture::FaultTolerant.name(),
            t.generation_seconds_fault_tolerant
        );
    }
    if let Some(o) = &report.optimizer {
        let t = &o.optimizer_seconds_per_generation;
        let n = Architecture::Simple.parameter_count();
        println!("  CMA-ES ask+tell per generation: sep n={n} {:.5} s, sep n=2500 {:.5} s, full n={n} {:.4} s, full n=2500 {:.4} s", t.sep_n1122, t.sep_n2500, t.full_n1122, t.full_n2500);
    }
}
