//! `ftnav train`: CMA-ES training with checkpoints and resume.

use super::common::{config_overrides, prepare_out_dir, run_error, thread_pool};
use super::eval::parse_faults;
use crate::cli::TrainArgs;
use crate::error::{input, CliError, CliResult};
use crate::output::{check_output_names, write_files_atomic, write_json};
use crate::progress;
use ftnav_learn::policy::file::{Architecture, PolicyFile};
use ftnav_learn::run::{
    checkpoint_files, SimOverrides, TrainOverrides, TrainSpec, TrainStart, CHECKPOINT_FILE,
    HISTORY_FILE, POLICY_FILE,
};
use ftnav_learn::train::{Trainer, Warmup};
use ftnav_sim::detect::XiMode;
use ftnav_sim::faults::WeightedScenario;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The files a run writes into its folder.
const OUTPUT_NAMES: [&str; 3] = [CHECKPOINT_FILE, HISTORY_FILE, POLICY_FILE];

/// The run checkpointed in `dir` (`--resume DIR`).
fn resume(dir: &Path) -> CliResult<Trainer> {
    let trainer = TrainStart::Resume(dir.to_path_buf())
        .trainer()
        .map_err(run_error)?;
    check_output_names(dir, &OUTPUT_NAMES).map_err(|e| match e {
        CliError::Input(m) => input(m.replacen("--out", "--resume", 1)),
        other => other,
    })?;
    Ok(trainer)
}

/// Writes the checkpoint and `training.csv` together (both or neither).
fn save_checkpoint(dir: &Path, trainer: Trainer) -> CliResult<Trainer> {
    let [(checkpoint, text), (history, csv)] =
        checkpoint_files(&trainer, env!("CARGO_PKG_VERSION"))
            .map_err(|e| CliError::Failure(e.into()))?;
    write_files_atomic(dir, &[(checkpoint, &text), (history, &csv)])?;
    Ok(trainer)
}

/// The policy file of a finished (or stopped) run.
pub fn policy_file(trainer: &Trainer) -> Option<PolicyFile> {
    trainer.policy_file(env!("CARGO_PKG_VERSION"))
}

/// The run the flags describe: `--preset`'s settings for `--policy`, with the other flags
/// and `--config` over them.
fn train_spec(args: &TrainArgs) -> CliResult<TrainSpec> {
    let architecture = match args.policy {
        Some(a) => a,
        None => {
            return Err(input(format!(
                "--policy is required ({} or {})",
                Architecture::Simple.name(),
                Architecture::FaultTolerant.name()
            )))
        }
    };
    let uniform = |list: &str| -> CliResult<Vec<WeightedScenario>> {
        Ok(WeightedScenario::uniform(parse_faults(list)?))
    };
    let warmup = |generations| -> CliResult<Warmup> {
        Ok(Warmup {
            generations,
            faults: uniform(args.warmup_faults.as_deref().unwrap_or("none"))?,
        })
    };
    let train = TrainOverrides {
        seed: Some(args.seed),
        generations: args.generations,
        fine_tune_generations: args.fine_tune,
        optimizer: args.optimizer,
        search_scaling: args.search_scaling,
        search_gain: args.search_gain,
        mirrored_sampling: args.independent_sampling.then_some(false),
        faults: args.faults.as_deref().map(uniform).transpose()?,
        fault_sampling: args.fault_sampling,
        warmup: args.warmup.map(warmup).transpose()?,
        start: args.start.clone(),
        restarts: args.restarts,
        episodes_per_candidate: args.episodes_per_candidate.map(|n| n as usize),
        population: args.population.map(|n| n as usize),
        sigma: args.sigma,
        fine_tune_sigma: args.fine_tune_sigma,
        ..TrainOverrides::default()
    };
    let sim = SimOverrides {
        xi: args.xi.as_deref().and_then(XiMode::parse),
        ..config_overrides(args.config.as_deref())
    };
    Ok(TrainSpec {
        preset: args.preset,
        architecture,
        train,
        sim,
    })
}

/// A new run of the flags' settings, its output folder `out` checked.
fn new_trainer(args: &TrainArgs, out: &Path) -> CliResult<Trainer> {
    let trainer = TrainStart::New(train_spec(args)?)
        .trainer()
        .map_err(run_error)?;
    prepare_out_dir(out)?;
    check_output_names(out, &OUTPUT_NAMES)?;
    Ok(trainer)
}

/// How a [`drive`] ended.
#[derive(Debug, PartialEq, Eq)]
pub enum DriveOutcome {
    /// The run finished; `policy.json` is written.
    Finished,
    /// Stopped after `--stop-after` generations, with a checkpoint.
    Stopped,
    /// Stopped by Ctrl-C, with a checkpoint.
    Interrupted,
}

/// Runs `trainer` to its end (or a stop), checkpointing into `dir`, with a progress bar.
pub fn drive(
    mut trainer: Trainer,
    dir: &Path,
    pool: &rayon::ThreadPool,
    checkpoint_every: u64,
    stop_after: Option<u64>,
    label: &str,
    quiet: bool,
) -> CliResult<(Trainer, DriveOutcome)> {
    let interrupted = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupted.clone();
        // Only one handler can be installed per process; later calls keep the first.
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    }
    let bar = progress::bar(trainer.total_generations(), label, quiet);
    bar.set_position(trainer.generation());
    let mut ran = 0u64;
    let mut outcome = DriveOutcome::Finished;
    while !trainer.is_done() {
        let record = pool
            .install(|| trainer.step())
            .map_err(|e| CliError::Failure(e.into()))?;
        if let Some(r) = record {
            ran += 1;
            bar.set_position(r.generation);
            bar.set_message(format!(
                "{} best {:.1} mean {:.1} σ {:.4}",
                r.phase.name(),
                r.best,
                r.mean,
                r.sigma
            ));
        }
        let ctrl_c = interrupted.load(Ordering::SeqCst);
        let stop = ctrl_c || stop_after.is_some_and(|n| ran >= n);
        if stop || trainer.generation() % checkpoint_every == 0 {
            trainer = save_checkpoint(dir, trainer)?;
        }
        if stop && !trainer.is_done() {
            outcome = if ctrl_c {
                DriveOutcome::Interrupted
            } else {
                DriveOutcome::Stopped
            };
            break;
        }
    }
    bar.finish_and_clear();
    trainer = save_checkpoint(dir, trainer)?;
    if outcome == DriveOutcome::Finished {
        let file = policy_file(&trainer).ok_or_else(|| {
            CliError::Failure(anyhow::anyhow!("the run ended without a chosen solution"))
        })?;
        write_json(&dir.join(OUTPUT_NAMES[2]), &file)?;
    }
    Ok((trainer, outcome))
}

/// Runs `ftnav train`.
pub fn run(args: &TrainArgs) -> CliResult {
    let (dir, trainer) = match &args.resume {
        Some(dir) => (dir.clone(), resume(dir)?),
        None => {
            let out = args
                .out
                .clone()
                .ok_or_else(|| input("--out DIR is required"))?;
            let t = new_trainer(args, &out)?;
            (out, t)
        }
    };
    let pool = thread_pool(args.threads)?;
    let (trainer, outcome) = drive(
        trainer,
        &dir,
        &pool,
        args.checkpoint_every,
        args.stop_after,
        "training",
        args.quiet,
    )?;
    let how = format!("ftnav train --resume {}", dir.display());
    match outcome {
        DriveOutcome::Interrupted => {
            eprintln!(
                "interrupted at generation {}; continue with: {how}",
                trainer.generation()
            );
            Err(CliError::Interrupted)
        }
        DriveOutcome::Stopped => {
            eprintln!(
                "stopped at generation {}; continue with: {how}",
                trainer.generation()
            );
            Ok(())
        }
        DriveOutcome::Finished => {
            if !args.quiet {
                let chosen = trainer.chosen().map_or(f64::NAN, |c| c.score);
                eprintln!(
                    "trained {} policy: validation mean return {chosen:.2} after {} generations; wrote {}",
                    trainer.config().architecture.name(),
                    trainer.generation(),
                    dir.join(POLICY_FILE).display()
                );
            }
            Ok(())
        }
    }
}

/// Trains (or resumes, or reuses) the run `spec` of a study in `dir`, with checkpoints and
/// a progress bar labelled `name`: its file and its history.
pub fn train_in_dir(
    dir: &Path,
    spec: &TrainSpec,
    name: &str,
    pool: &rayon::ThreadPool,
    quiet: bool,
) -> CliResult<(PolicyFile, Vec<ftnav_learn::train::GenerationRecord>)> {
    std::fs::create_dir_all(dir)
        .map_err(|e| input(format!("--out: cannot create {}: {e}", dir.display())))?;
    let start = TrainStart::ResumeOrNew {
        dir: dir.to_path_buf(),
        spec: spec.clone(),
    };
    let trainer = start.trainer().map_err(run_error)?;
    check_output_names(dir, &OUTPUT_NAMES)?;
    let (trainer, outcome) = drive(trainer, dir, pool, 25, None, name, quiet)?;
    if outcome == DriveOutcome::Interrupted {
        eprintln!("interrupted; run the same command again to continue");
        return Err(CliError::Interrupted);
    }
    let file = policy_file(&trainer)
        .ok_or_else(|| CliError::Failure(anyhow::anyhow!("training chose no solution")))?;
    Ok((file, trainer.history().to_vec()))
}
