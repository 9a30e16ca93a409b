//! `ftnav train`: CMA-ES training with checkpoints and resume.

use super::eval::parse_faults;
use super::{load_sim_config_over, prepare_out_dir, thread_pool};
use crate::cli::{
    ArchitectureArg, FaultSamplingArg, OptimizerArg, SearchScalingArg, StartArg, TrainArgs,
};
use crate::error::{input, CliError, CliResult};
use crate::output::{check_output_names, write_files_atomic, write_json};
use crate::progress;
use ftnav_learn::checkpoint;
use ftnav_learn::cmaes::Mode;
use ftnav_learn::imitation::ImitationConfig;
use ftnav_learn::policy::file::{Architecture, PolicyFile};
use ftnav_learn::train::{FaultSampling, SearchScaling, SearchStart, Trainer, Warmup};
use ftnav_sim::faults::WeightedScenario;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The files a run writes into its folder.
const OUTPUT_NAMES: [&str; 3] = ["checkpoint.json", "training.csv", "policy.json"];

fn checkpoint_path(dir: &Path) -> PathBuf {
    dir.join(OUTPUT_NAMES[0])
}

fn load_checkpoint(dir: &Path) -> CliResult<Trainer> {
    let path = checkpoint_path(dir);
    let text = ftnav_sim::files::read_input(&path, checkpoint::MAX_CHECKPOINT_BYTES)
        .map_err(|e| input(format!("--resume: cannot read {}: {e}", path.display())))?;
    let trainer = checkpoint::from_json(&text)
        .map_err(|e| input(format!("--resume: {}: {e}", path.display())))?;
    check_output_names(dir, &OUTPUT_NAMES).map_err(|e| match e {
        CliError::Input(m) => input(m.replacen("--out", "--resume", 1)),
        other => other,
    })?;
    Ok(trainer)
}

/// Writes the checkpoint and `training.csv` together (both or neither).
fn save_checkpoint(dir: &Path, trainer: Trainer) -> CliResult<Trainer> {
    let text = checkpoint::to_json(&trainer, env!("CARGO_PKG_VERSION"))
        .map_err(|e| CliError::Failure(e.into()))?;
    let csv = trainer.training_csv();
    write_files_atomic(
        dir,
        &[(OUTPUT_NAMES[0], &text), (OUTPUT_NAMES[1], csv.as_bytes())],
    )?;
    Ok(trainer)
}

/// The policy file of a finished (or stopped) run.
pub fn policy_file(trainer: &Trainer) -> Option<PolicyFile> {
    trainer.policy_file(env!("CARGO_PKG_VERSION"))
}

fn new_trainer(args: &TrainArgs, out: &Path) -> CliResult<Trainer> {
    let arch = match args.policy {
        Some(ArchitectureArg::Simple) => Architecture::Simple,
        Some(ArchitectureArg::FaultTolerant) => Architecture::FaultTolerant,
        None => {
            return Err(input(format!(
                "--policy is required ({} or {})",
                Architecture::Simple.name(),
                Architecture::FaultTolerant.name()
            )))
        }
    };
    let preset = args.preset.preset();
    let mut sim = load_sim_config_over(args.config.as_deref(), preset.sim_config(arch))?;
    if let Some(xi) = args
        .xi
        .as_deref()
        .and_then(ftnav_sim::detect::XiMode::parse)
    {
        sim.detection.xi = xi;
    }
    let mut cfg = preset.train_config(arch);
    cfg.seed = args.seed;
    if let Some(n) = args.generations {
        cfg.generations = n;
    }
    if let Some(n) = args.fine_tune {
        cfg.fine_tune_generations = n;
    }
    if let Some(o) = args.optimizer {
        cfg.optimizer = match o {
            OptimizerArg::Sep => Mode::Separable,
            OptimizerArg::Full => Mode::Full,
        };
    }
    let gain = args.search_gain.unwrap_or(match cfg.search_scaling {
        SearchScaling::FanIn { gain } => gain,
        SearchScaling::Uniform => 2.0,
    });
    cfg.search_scaling = match args.search_scaling {
        Some(SearchScalingArg::Uniform) => SearchScaling::Uniform,
        Some(SearchScalingArg::FanIn) => SearchScaling::FanIn { gain },
        None => match cfg.search_scaling {
            SearchScaling::FanIn { .. } => SearchScaling::FanIn { gain },
            uniform => uniform,
        },
    };
    if args.independent_sampling {
        cfg.mirrored_sampling = false;
    }
    let uniform = |list: &str| -> CliResult<Vec<WeightedScenario>> {
        Ok(WeightedScenario::uniform(parse_faults(list)?))
    };
    if let Some(list) = &args.faults {
        cfg.faults = uniform(list)?;
    }
    if let Some(sampling) = args.fault_sampling {
        cfg.fault_sampling = match sampling {
            FaultSamplingArg::Independent => FaultSampling::Independent,
            FaultSamplingArg::Stratified => FaultSampling::Stratified,
        };
    }
    if let Some(generations) = args.warmup {
        cfg.warmup = Some(Warmup {
            generations,
            faults: uniform(args.warmup_faults.as_deref().unwrap_or("none"))?,
        });
    }
    if let Some(start) = args.start {
        cfg.start = match start {
            StartArg::Origin => SearchStart::Origin,
            StartArg::Imitation => SearchStart::Imitation(ImitationConfig::default()),
        };
    }
    if let Some(n) = args.restarts {
        cfg.restarts = n;
    }
    if let Some(n) = args.episodes_per_candidate {
        cfg.episodes_per_candidate = n as usize;
    }
    if let Some(n) = args.population {
        cfg.population = n as usize;
    }
    if let Some(s) = args.sigma {
        cfg.sigma = s;
    }
    if let Some(s) = args.fine_tune_sigma {
        cfg.fine_tune_sigma = s;
    }
    let trainer = Trainer::new(cfg, sim).map_err(|e| input(e.to_string()))?;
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

/// Starts a run from a checkpoint in `dir` if there is one, else with `fresh`.
pub fn resume_or_start(
    dir: &Path,
    fresh: impl FnOnce() -> CliResult<Trainer>,
) -> CliResult<Trainer> {
    if checkpoint_path(dir).exists() {
        load_checkpoint(dir)
    } else {
        fresh()
    }
}

/// Runs `ftnav train`.
pub fn run(args: &TrainArgs) -> CliResult {
    let (dir, trainer) = match &args.resume {
        Some(dir) => (dir.clone(), load_checkpoint(dir)?),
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
                    dir.join("policy.json").display()
                );
            }
            Ok(())
        }
    }
}

/// Trains (or resumes, or reuses) one policy of a study in `dir`, with checkpoints and a
/// progress bar labelled `name`: its file and its history.
pub fn train_in_dir(
    dir: &Path,
    cfg: &ftnav_learn::train::TrainConfig,
    sim: &ftnav_sim::env::SimConfig,
    name: &str,
    pool: &rayon::ThreadPool,
    quiet: bool,
) -> CliResult<(PolicyFile, Vec<ftnav_learn::train::GenerationRecord>)> {
    std::fs::create_dir_all(dir)
        .map_err(|e| input(format!("--out: cannot create {}: {e}", dir.display())))?;
    let trainer = resume_or_start(dir, || {
        Trainer::new(cfg.clone(), sim.clone()).map_err(|e| input(e.to_string()))
    })?;
    if trainer.config() != cfg || trainer.sim() != sim {
        return Err(input(format!(
            "{} holds a run with other settings; remove it or choose another --out",
            dir.display()
        )));
    }
    let (trainer, outcome) = drive(trainer, dir, pool, 25, None, name, quiet)?;
    if outcome == DriveOutcome::Interrupted {
        eprintln!("interrupted; run the same command again to continue");
        return Err(CliError::Interrupted);
    }
    let file = policy_file(&trainer)
        .ok_or_else(|| CliError::Failure(anyhow::anyhow!("training chose no solution")))?;
    Ok((file, trainer.history().to_vec()))
}
