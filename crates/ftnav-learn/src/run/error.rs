//! [`RunError`]: why a run or an evaluation could not be assembled. The messages name no
//! argument: each front end (the command line, Python) puts its own in front.

use crate::checkpoint::CheckpointError;
use crate::train::TrainError;
use ftnav_sim::env::EnvError;
use ftnav_sim::files::InputError;
use ftnav_sim::ConfigError;
use thiserror::Error;

/// A run that cannot be assembled.
#[derive(Debug, Error)]
pub enum RunError {
    /// The simulator configuration (a TOML file over the base, or the result) is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A JSON configuration (a Python dict) is not of the configuration's shape.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// The episodes cannot run: a world cannot be built, or the robot cannot start in it.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The training settings are invalid, or the run could not start.
    #[error(transparent)]
    Train(#[from] TrainError),
    /// The checkpoint cannot be read.
    #[error("cannot read {path}: {source}")]
    ReadCheckpoint {
        /// The checkpoint file.
        path: String,
        /// Why.
        #[source]
        source: InputError,
    },
    /// The checkpoint holds no run that can be resumed.
    #[error("{path}: {source}")]
    Checkpoint {
        /// The checkpoint file.
        path: String,
        /// Why.
        #[source]
        source: CheckpointError,
    },
    /// The checkpoint holds a run with other settings than the ones asked for.
    #[error("{path} holds a run with other settings")]
    OtherSettings {
        /// The run's folder.
        path: String,
    },
}
