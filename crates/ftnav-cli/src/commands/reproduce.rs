//! `ftnav reproduce`: the study of [`ftnav_report::experiment`] run with this binary's
//! training (checkpoints, progress bars) and evaluation, its files written to `--out`.

use super::common::{prepare_out_dir, thread_pool};
use super::eval::run_protocol;
use super::policies::shipped_learned;
use super::train::train_in_dir;
use crate::cli::ReproduceArgs;
use crate::error::{CliError, CliResult};
use crate::output::{write_atomic, write_json};
use ftnav_learn::eval::ScenarioResult;
use ftnav_learn::policy::Policy;
use ftnav_learn::preset::Preset;
use ftnav_learn::run::{Evaluation, TrainSpec};
use ftnav_report::experiment::{self, Host, Learned, Study};
use ftnav_report::replay::{self, ReplayData};
use ftnav_report::report::write_report;

/// This binary as the experiment's host.
struct Cli<'a> {
    args: &'a ReproduceArgs,
    pool: rayon::ThreadPool,
}

impl Host for Cli<'_> {
    type Error = CliError;

    fn learned(&mut self, spec: &TrainSpec) -> CliResult<Learned> {
        let (preset, arch) = (spec.preset, spec.architecture);
        let name = preset.policy_name(arch);
        if self.args.pretrained {
            return shipped_learned(name);
        }
        let dir = self
            .args
            .out
            .join("train")
            .join(preset.name())
            .join(arch.name());
        let (file, history) = train_in_dir(&dir, spec, name, &self.pool, self.args.quiet)?;
        let source = format!("trained in {}", dir.display());
        Ok(Learned {
            file,
            history,
            source,
        })
    }

    fn evaluate(
        &mut self,
        policies: &[Box<dyn Policy>],
        evaluation: &Evaluation,
    ) -> CliResult<(Vec<ScenarioResult>, Vec<ScenarioResult>)> {
        let quiet = self.args.quiet;
        self.pool
            .install(|| run_protocol(policies, evaluation, quiet))
    }

    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }
}

/// Runs `ftnav reproduce`.
pub fn run(args: &ReproduceArgs) -> CliResult {
    let presets: Vec<Preset> = args.preset.into_iter().collect();
    let study = Study::new(args.quick, args.seed, &presets);
    prepare_out_dir(&args.out)?;
    let mut host = Cli {
        args,
        pool: thread_pool(args.threads)?,
    };
    let run = experiment::run(&study, &mut host, std::env::args().collect())?;
    write_report(&study, &run, &args.out).map_err(|e| CliError::Failure(e.into()))?;
    write_json(&args.out.join("results.json"), &run.data)?;
    let replay = ReplayData::from_reproduction(&run).to_json();
    write_atomic(&args.out.join(replay::FILE_NAME), replay.as_bytes())?;
    if !args.quiet {
        eprintln!(
            "{} of {} claims reproduced with the default preset; wrote {} in {:.0} s",
            run.data.claims_reproduced(),
            run.data.claims.len(),
            args.out.join("report.html").display(),
            run.data.seconds
        );
    }
    Ok(())
}
