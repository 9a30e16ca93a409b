//! Runs assembled in one place: a training run or an evaluation described as data and
//! built by one function each. The command line (`ftnav train`, `eval`, `bench`,
//! `reproduce`), the Python package and the experiment of `ftnav reproduce` describe their
//! runs here and keep no assembly of their own.
//!
//! - A **training run** is a [`TrainSpec`] — a preset, an architecture, overrides of the
//!   preset's training settings ([`TrainOverrides`]) and of its training simulator
//!   ([`SimOverrides`]) — and a [`TrainStart`]: new, resumed from the checkpoint in its
//!   folder, or either. [`TrainStart::trainer`] builds the [`Trainer`](crate::train::Trainer).
//! - An **evaluation** is an [`EvalSpec`] — simulator overrides over the evaluation
//!   simulator, scenarios, protocol, the test maze and the held-out mazes — which
//!   [`EvalSpec::build`] turns into an [`Evaluation`] (simulator and worlds) that runs
//!   policies. `ftnav-report` turns an evaluation and its results into `results.json`.
//!
//! Overrides are applied the same way whatever they came from: flags set fields, and a
//! TOML file or a Python dict ([`ConfigSource`]) is read over the base configuration — the
//! preset's training simulator for a training run — so that what it leaves out keeps the
//! base's value.
//!
//! | file | what it holds |
//! |---|---|
//! | `error.rs` | [`RunError`] |
//! | `sim.rs` | [`SimOverrides`], [`ConfigSource`] |
//! | `train.rs` | [`TrainOverrides`], [`TrainSpec`], [`TrainStart`], the files of a run's folder |
//! | `eval.rs` | [`EvalSpec`], [`Evaluation`], [`eval_worlds`] |

mod error;
mod eval;
mod sim;
mod train;

pub use error::RunError;
pub use eval::{eval_worlds, EvalSpec, Evaluation};
pub use sim::{ConfigSource, SimOverrides};
pub use train::{
    checkpoint_files, ScalingKind, TrainOverrides, TrainSpec, TrainStart, CHECKPOINT_FILE,
    HISTORY_FILE, POLICY_FILE,
};
