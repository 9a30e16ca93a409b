//! `ftnav bench`: the simulator's speed on the reference workload.

use super::{load_sim_config, thread_pool};
use crate::cli::BenchArgs;
use crate::error::{CliError, CliResult};
use ftnav_sim::env::Env;
use ftnav_sim::workload::{run_reference_episodes, WorkloadTotals};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// Length of a conventional fixed physics step, seconds: `physics_steps_per_s` counts how
/// many such steps a fixed-step simulator would have to take per second to keep up.
const CONVENTIONAL_PHYSICS_STEP: f64 = 0.05;

/// What `ftnav bench --json` prints.
#[derive(Debug, Serialize)]
struct BenchReport {
    ftnav_version: &'static str,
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
    let cfg = load_sim_config(args.config.as_deref())?;
    let mut env = Env::new(cfg.clone()).map_err(|e| CliError::Failure(e.into()))?;
    let (fresh, fresh_s) = measure(&mut env, args.seed, args.episodes, true)?;
    let (fixed, fixed_s) = measure(&mut env, args.seed, args.episodes, false)?;

    let pool = thread_pool(args.threads)?;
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

    let report = BenchReport {
        ftnav_version: env!("CARGO_PKG_VERSION"),
        episodes: args.episodes,
        threads,
        episodes_per_s_1thread: fresh.episodes as f64 / fresh_s,
        episodes_per_s_fixed_maze_1thread: fixed.episodes as f64 / fixed_s,
        episodes_per_s_all_threads: all.episodes as f64 / all_s,
        policy_steps_per_s_1thread: fresh.steps as f64 / fresh_s,
        physics_steps_per_s: fresh.simulated_seconds / CONVENTIONAL_PHYSICS_STEP / fresh_s,
        collided_episodes: fresh.collided + fixed.collided + all.collided,
    };
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Failure(e.into()))?
        );
    } else {
        println!("ftnav {} — simulator speed", report.ftnav_version);
        println!(
            "  full-length episodes/s, 1 thread, fresh maze each: {:>10.0}",
            report.episodes_per_s_1thread
        );
        println!(
            "  full-length episodes/s, 1 thread, one fixed maze:  {:>10.0}",
            report.episodes_per_s_fixed_maze_1thread
        );
        println!(
            "  full-length episodes/s, {} threads:                {:>10.0}",
            report.threads, report.episodes_per_s_all_threads
        );
        println!(
            "  policy steps/s, 1 thread:                          {:>10.0}",
            report.policy_steps_per_s_1thread
        );
        println!(
            "  50 ms physics-step equivalents/s, 1 thread:        {:>10.0}",
            report.physics_steps_per_s
        );
        if report.collided_episodes > 0 {
            println!(
                "  note: {} reference episodes collided",
                report.collided_episodes
            );
        }
    }
    Ok(())
}
