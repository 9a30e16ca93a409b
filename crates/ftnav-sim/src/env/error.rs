//! The environment's errors (a leaf: [`crate::config`] reports with it whether a
//! configuration can run).

use crate::check::ConfigError;
use crate::world::arena::MapError;
use crate::world::start::StartError;
use thiserror::Error;

/// Errors of the environment.
#[derive(Debug, Error)]
pub enum EnvError {
    /// The configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The world could not be built.
    #[error(transparent)]
    Map(#[from] MapError),
    /// No collision-free start pose was found.
    #[error(transparent)]
    Start(#[from] StartError),
    /// A given start pose touches a wall.
    #[error("the start pose ({x:.3}, {y:.3}) is in contact with a wall")]
    StartInContact {
        /// x of the pose.
        x: f64,
        /// y of the pose.
        y: f64,
    },
}
