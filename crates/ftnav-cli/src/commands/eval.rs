//! `ftnav eval`: the paper's evaluation protocol.

use super::common::{config_overrides, prepare_out_dir, run_error, thread_pool};
use super::policies::resolve_policies;
use crate::cli::EvalArgs;
use crate::error::{input, CliError, CliResult};
use crate::output::{check_output_names, json_bytes, write_files_atomic};
use crate::progress;
use ftnav_learn::eval::{EvalProtocol, ScenarioResult, Trajectory, MAX_EVAL_BYTES};
use ftnav_learn::policy::Policy;
use ftnav_learn::run::{EvalSpec, Evaluation, SimOverrides};
use ftnav_report::replay::{self, ReplayData};
use ftnav_report::results::{episodes_csv, EvalResultsFile, ResultEntry, Timing};
use ftnav_sim::detect::XiMode;
use ftnav_sim::env::SimConfig;
use ftnav_sim::faults::FaultScenario;
use serde::Serialize;
use std::time::Instant;

/// Parses `--faults`.
pub fn parse_faults(list: &str) -> CliResult<Vec<FaultScenario>> {
    match list.trim() {
        "all" => return Ok(FaultScenario::paper_masks()),
        "realistic" => return Ok(FaultScenario::realistic_battery()),
        _ => {}
    }
    list.split(',')
        .map(|name| FaultScenario::parse(name).map_err(|e| input(format!("--faults: {e}"))))
        .collect()
}

#[derive(Serialize)]
struct TrajectoryGroup<'a> {
    policy: &'a str,
    fault: &'a str,
    maze_seed: u64,
    trajectories: &'a [Trajectory],
}

/// Runs `evaluation` with `policies`, with a progress bar: the results in the test maze
/// and, separately, in the held-out mazes.
pub fn run_protocol(
    policies: &[Box<dyn Policy>],
    evaluation: &Evaluation,
    quiet: bool,
) -> CliResult<(Vec<ScenarioResult>, Vec<ScenarioResult>)> {
    let bar = progress::bar(evaluation.episodes(policies.len()), "evaluating", quiet);
    let tick = || bar.inc(1);
    let (test, held) = evaluation
        .run(
            policies,
            &mut |policy, scenario| {
                bar.set_message(format!("{} / {}", policy.name(), scenario.name))
            },
            &tick,
        )
        .map_err(|e| CliError::Failure(e.into()))?;
    bar.finish_and_clear();
    Ok((test, held))
}

/// The files `ftnav eval` writes.
const OUTPUT_NAMES: [&str; 4] = [
    "trajectories.json",
    "episodes.csv",
    "results.json",
    replay::FILE_NAME,
];

/// Checks the memory an evaluation would need before anything is allocated
/// ([`EvalProtocol::memory_estimate`]).
fn check_eval_memory(
    sim: &SimConfig,
    protocol: &EvalProtocol,
    policies: usize,
    scenarios: usize,
    held_out: u32,
) -> CliResult {
    let episodes = protocol.episode_count(policies, scenarios, held_out);
    let need = protocol.memory_estimate(sim, policies, scenarios, held_out);
    if need > MAX_EVAL_BYTES {
        return Err(input(format!(
            "--episodes: {} episodes ({policies} policies × {scenarios} scenarios × {} mazes × {}) would need about {} MiB, above the limit of {} MiB",
            episodes,
            u64::from(held_out) + 1,
            protocol.episodes,
            need >> 20,
            MAX_EVAL_BYTES >> 20
        )));
    }
    Ok(())
}

/// Runs `ftnav eval`.
pub fn run(args: &EvalArgs) -> CliResult {
    let policies = resolve_policies(&args.policy)?;
    let spec = EvalSpec::new(
        SimOverrides {
            xi: args.xi.as_deref().and_then(XiMode::parse),
            ..config_overrides(args.config.as_deref())
        },
        parse_faults(&args.faults)?,
        EvalProtocol {
            episodes: args.episodes,
            seed: args.seed,
            ..EvalProtocol::default()
        },
        args.maze_seed,
        args.held_out,
    );
    let evaluation = spec.build().map_err(run_error)?;
    let (sim, worlds) = (&evaluation.sim, &evaluation.worlds);
    check_eval_memory(
        sim,
        &evaluation.protocol,
        policies.len(),
        evaluation.scenarios.len(),
        args.held_out,
    )?;
    prepare_out_dir(&args.out)?;
    check_output_names(&args.out, &OUTPUT_NAMES)?;
    let pool = thread_pool(args.threads)?;
    let started = Instant::now();
    let (test, held) = pool.install(|| run_protocol(&policies, &evaluation, args.quiet))?;
    let seconds = started.elapsed().as_secs_f64();

    let file = EvalResultsFile::new(
        std::env::args().collect(),
        &evaluation,
        &policies,
        (&test, &held),
        Timing {
            seconds,
            threads: pool.current_num_threads(),
        },
    );
    let csv = episodes_csv(test.iter().chain(&held));
    let trajectories: Vec<TrajectoryGroup> = test
        .iter()
        .map(|r| TrajectoryGroup {
            policy: &r.policy,
            fault: &r.scenario.name,
            maze_seed: args.maze_seed,
            trajectories: &r.trajectories,
        })
        .collect();
    // All four or none: a failure leaves the folder as it was.
    let trajectories = json_bytes(&trajectories)?;
    let results = json_bytes(&file)?;
    let replay = ReplayData::from_results(sim, &worlds[0], &test).to_json();
    write_files_atomic(
        &args.out,
        &[
            (OUTPUT_NAMES[0], &trajectories),
            (OUTPUT_NAMES[1], csv.as_bytes()),
            (OUTPUT_NAMES[2], &results),
            (OUTPUT_NAMES[3], replay.as_bytes()),
        ],
    )?;
    if !args.quiet {
        print_table(file.results(), "test maze");
        if !file.held_out_results().is_empty() {
            print_table(file.held_out_results(), "held-out mazes");
        }
        eprintln!("wrote {}", args.out.join("results.json").display());
    }
    Ok(())
}

fn print_table(rows: &[ResultEntry], title: &str) {
    eprintln!(
        "{title} (ξ: {}):",
        rows.first().map_or("-", |r| r.xi.name())
    );
    eprintln!(
        "  {:<16} {:<22} {:>9} {:>15} {:>9} {:>6} {:>8} {:>6} {:>7}",
        "policy", "fault", "survival", "95% CI", "median m", "cells", "flagged", "delay", "FA/1k"
    );
    let opt =
        |v: Option<f64>, scale: f64| v.map_or("-".to_string(), |v| format!("{:.0}", scale * v));
    for r in rows {
        let d = &r.detection;
        eprintln!(
            "  {:<16} {:<22} {:>8.0}% {:>6.0}%–{:>5.0}% {:>9.2} {:>6.1} {:>7}% {:>6} {:>7}",
            r.policy,
            r.fault,
            100.0 * r.survival_rate,
            100.0 * r.survival_ci95[0],
            100.0 * r.survival_ci95[1],
            r.distance_m.median,
            r.coverage_cells.mean,
            opt(d.flagged_fraction, 100.0),
            opt(d.delay_readings.map(|x| x.median), 1.0),
            d.false_alarms_per_1000
                .map_or("-".to_string(), |v| format!("{v:.2}")),
        );
    }
}
