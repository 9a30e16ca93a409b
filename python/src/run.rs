//! The evaluation protocol and the trainer from Python.
//!
//! `evaluate_json` returns the text of `results.json` as `ftnav eval` writes it (the same
//! fields, built by the same functions of `ftnav-report`). `train` runs the Rust trainer
//! with the checkpoints of `ftnav train` (`checkpoint.json`, `training.csv`, and
//! `policy.json` at the end, in the same formats), so a run started from Python can be
//! continued by `ftnav train --resume DIR` and the other way round.

use crate::common::{arg_error, run_error, sim_overrides};
use crate::policy::{resolve, PyPolicy};
use ftnav_learn::eval::EvalProtocol;
use ftnav_learn::policy::file::Architecture;
use ftnav_learn::policy::Policy;
use ftnav_learn::preset::Preset;
use ftnav_learn::run::{
    checkpoint_files, EvalSpec, RunError, TrainOverrides, TrainSpec, TrainStart, CHECKPOINT_FILE,
    POLICY_FILE,
};
use ftnav_learn::train::Trainer;
use ftnav_report::results::{EvalResultsFile, Timing};
use ftnav_sim::faults::{FaultScenario, WeightedScenario};
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

fn runtime(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

fn thread_pool(threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    if threads == Some(0) {
        return Err(arg_error("threads", "must be at least 1"));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| runtime(format!("cannot start threads: {e}")))
}

/// Writes `bytes` to `path` atomically (the workspace's one atomic write).
fn write_atomic(path: &Path, bytes: &[u8]) -> PyResult<()> {
    ftnav_sim::files::write_atomic(path, bytes)
        .map_err(|e| runtime(format!("cannot write {}: {e}", path.display())))
}

/// Runs the evaluation protocol of `ftnav eval` and returns `results.json`'s text.
///
/// `policies` are names, policy-file paths or `Policy` objects; `faults` fault specs.
#[pyfunction]
#[pyo3(signature = (policies, faults, episodes = 100, seed = 1, maze_seed = 2019, held_out = 0, config_path = None, config_json = None, world = None, xi = None, threads = None, command_line = vec![]))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate_json(
    py: Python<'_>,
    policies: Vec<Bound<'_, PyAny>>,
    faults: Vec<String>,
    episodes: u32,
    seed: u64,
    maze_seed: u64,
    held_out: u32,
    config_path: Option<&str>,
    config_json: Option<&str>,
    world: Option<&str>,
    xi: Option<&str>,
    threads: Option<usize>,
    command_line: Vec<String>,
) -> PyResult<String> {
    if episodes == 0 {
        return Err(arg_error("episodes", "must be at least 1"));
    }
    if policies.is_empty() {
        return Err(arg_error("policy", "give at least one policy"));
    }
    let policies: Vec<Box<dyn Policy>> = policies
        .iter()
        .map(|p| match p.cast::<PyPolicy>() {
            Ok(obj) => Ok(obj.borrow().boxed()),
            Err(_) => {
                let name: String = p.extract().map_err(|_| {
                    arg_error(
                        "policy",
                        "expected a policy name, a policy file path or a Policy",
                    )
                })?;
                Ok(resolve(&name)?.boxed())
            }
        })
        .collect::<PyResult<_>>()?;
    if faults.is_empty() {
        return Err(arg_error("fault", "give at least one fault spec"));
    }
    let scenarios: Vec<FaultScenario> = faults
        .iter()
        .map(|f| FaultScenario::parse(f).map_err(|e| arg_error("fault", e)))
        .collect::<PyResult<_>>()?;
    let spec = EvalSpec::new(
        sim_overrides(config_path, config_json, world, xi)?,
        scenarios,
        EvalProtocol {
            episodes,
            seed,
            ..EvalProtocol::default()
        },
        maze_seed,
        held_out,
    );
    let evaluation = spec.build().map_err(run_error)?;
    let pool = thread_pool(threads)?;
    let started = Instant::now();
    let (test, held) = py
        .detach(|| pool.install(|| evaluation.run(&policies, &mut |_, _| {}, &|| {})))
        .map_err(runtime)?;
    let file = EvalResultsFile::new(
        command_line,
        &evaluation,
        &policies,
        (&test, &held),
        Timing {
            seconds: started.elapsed().as_secs_f64(),
            threads: pool.current_num_threads(),
        },
    );
    serde_json::to_string(&file).map_err(runtime)
}

/// Writes the checkpoint and `training.csv` together (both or neither), as `ftnav train`.
fn save_checkpoint(dir: &Path, trainer: Trainer) -> PyResult<Trainer> {
    let [(checkpoint, text), (history, csv)] =
        checkpoint_files(&trainer, env!("CARGO_PKG_VERSION")).map_err(runtime)?;
    ftnav_sim::files::write_files_atomic(dir, &[(checkpoint, &text), (history, &csv)]).map_err(
        |e| {
            runtime(format!(
                "cannot write the checkpoint in {}: {e}",
                dir.display()
            ))
        },
    )?;
    Ok(trainer)
}

/// Trains a policy with the Rust trainer, checkpointing into `out`, and returns it.
///
/// A checkpoint already in `out` from the same settings is continued; one from other
/// settings is an error. `on_generation(record)` (optional) is called with each
/// generation's record as a dict.
#[pyfunction]
#[pyo3(signature = (out, policy = "simple", seed = 1, preset = "ftnav", generations = None, fine_tune = None, population = None, episodes_per_candidate = None, faults = None, restarts = None, hall_of_fame = None, validation_episodes = None, config_path = None, config_json = None, xi = None, threads = None, checkpoint_every = 10, on_generation = None))]
#[allow(clippy::too_many_arguments)]
pub fn train(
    py: Python<'_>,
    out: PathBuf,
    policy: &str,
    seed: u64,
    preset: &str,
    generations: Option<u64>,
    fine_tune: Option<u64>,
    population: Option<usize>,
    episodes_per_candidate: Option<usize>,
    faults: Option<Vec<String>>,
    restarts: Option<u32>,
    hall_of_fame: Option<usize>,
    validation_episodes: Option<usize>,
    config_path: Option<&str>,
    config_json: Option<&str>,
    xi: Option<&str>,
    threads: Option<usize>,
    checkpoint_every: u64,
    on_generation: Option<Bound<'_, PyAny>>,
) -> PyResult<PyPolicy> {
    let architecture = architecture(policy)?;
    let preset = preset_named(preset)?;
    if checkpoint_every == 0 {
        return Err(arg_error("checkpoint_every", "must be at least 1"));
    }
    let faults = faults.as_deref().map(uniform_faults).transpose()?;
    let spec = TrainSpec {
        preset,
        architecture,
        train: TrainOverrides {
            seed: Some(seed),
            generations,
            fine_tune_generations: fine_tune,
            population,
            episodes_per_candidate,
            faults,
            restarts,
            hall_of_fame,
            validation_episodes,
            ..TrainOverrides::default()
        },
        sim: sim_overrides(config_path, config_json, None, xi)?,
    };
    let mut trainer = start_in(&out, spec)?;
    let pool = thread_pool(threads)?;
    trainer = run_generations(py, trainer, &pool, &out, checkpoint_every, on_generation)?;
    trainer = save_checkpoint(&out, trainer)?;
    let file = trainer
        .policy_file(env!("CARGO_PKG_VERSION"))
        .ok_or_else(|| runtime("the run ended without a chosen solution"))?;
    let text = serde_json::to_string_pretty(&file).map_err(runtime)?;
    write_atomic(&out.join(POLICY_FILE), text.as_bytes())?;
    Ok(PyPolicy::from_file(file, None))
}

/// The architecture of a name; errors name `policy`.
fn architecture(name: &str) -> PyResult<Architecture> {
    name.parse().map_err(|e| arg_error("policy", e))
}

/// The preset of a name; errors name `preset`.
fn preset_named(name: &str) -> PyResult<Preset> {
    name.parse().map_err(|e| arg_error("preset", e))
}

/// Fault scenarios by name, weight 1 each; errors name `faults`.
fn uniform_faults(names: &[String]) -> PyResult<Vec<WeightedScenario>> {
    names
        .iter()
        .map(|f| FaultScenario::parse(f).map_err(|e| arg_error("faults", e)))
        .collect::<PyResult<Vec<_>>>()
        .map(WeightedScenario::uniform)
}

/// The run `spec` in the folder `out` (created if missing): its checkpoint continued if
/// it holds the same settings, else a new run.
fn start_in(out: &Path, spec: TrainSpec) -> PyResult<Trainer> {
    std::fs::create_dir_all(out).map_err(|e| {
        arg_error(
            "out",
            format!("cannot create folder {}: {e}", out.display()),
        )
    })?;
    let start = TrainStart::ResumeOrNew {
        dir: out.to_path_buf(),
        spec,
    };
    start.trainer().map_err(|e| match e {
        RunError::OtherSettings { .. } => arg_error(
            "out",
            format!(
                "{} holds a run with other settings; give another folder or the same settings",
                out.join(CHECKPOINT_FILE).display()
            ),
        ),
        e => run_error(e),
    })
}

/// Steps `trainer` to its end with the GIL released, checkpointing into `out` every
/// `checkpoint_every` generations and on Ctrl-C (which then raises `KeyboardInterrupt`),
/// and calls `on_generation` with each generation's record as a dict.
fn run_generations(
    py: Python<'_>,
    mut trainer: Trainer,
    pool: &rayon::ThreadPool,
    out: &Path,
    checkpoint_every: u64,
    on_generation: Option<Bound<'_, PyAny>>,
) -> PyResult<Trainer> {
    while !trainer.is_done() {
        let record = py
            .detach(|| pool.install(|| trainer.step()))
            .map_err(runtime)?;
        let interrupted = py.check_signals();
        if interrupted.is_err() || trainer.generation() % checkpoint_every == 0 {
            trainer = save_checkpoint(out, trainer)?;
        }
        interrupted.map_err(|e| {
            if e.is_instance_of::<PyKeyboardInterrupt>(py) {
                PyKeyboardInterrupt::new_err(format!(
                    "training interrupted at generation {}; the checkpoint in {} continues it",
                    trainer.generation(),
                    out.display()
                ))
            } else {
                e
            }
        })?;
        if let (Some(cb), Some(r)) = (&on_generation, record) {
            let json = serde_json::to_string(&r).map_err(runtime)?;
            let record = py.import("json")?.call_method1("loads", (json,))?;
            cb.call1((record,))?;
        }
    }
    Ok(trainer)
}
