//! # ftnav-learn
//!
//! Policies, the CMA-ES optimiser, training and evaluation.
//!
//! | module | contents |
//! |---|---|
//! | [`policy`] | the [`policy::Policy`] trait and the built-in policies (Braitenberg, ...) |
//! | [`cmaes`] | CMA-ES with ask/tell, separable and full-covariance modes, serializable state |
//! | [`eval`] | the paper's evaluation protocol, parallel and deterministic |
//! | [`history`] | `training.csv`, written and read through serde |
//! | [`imitation`] | the imitation start: a hand-written demonstrator cloned into a network (scanning for the fault-tolerant policy, reactive for the simple one) |
//! | [`train`] | CMA-ES training of the learned policies, with checkpoints |
//! | [`checkpoint`] | checkpoint files: writing, and reading back through a fresh run's validation |
//! | [`preset`] | the training presets: the paper's configuration and ftnav's |
//! | [`run`] | runs assembled in one place: a training run or an evaluation as data (preset, overrides, start or resume, worlds), built by one function each |

pub mod checkpoint;
pub mod cmaes;
pub mod eval;
pub mod history;
pub mod imitation;
pub mod policy;
pub mod preset;
pub mod run;
pub mod train;
