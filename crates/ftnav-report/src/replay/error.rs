//! [`ReplayError`]: why replays could not be read or decoded; a leaf of [`crate::replay`].

use thiserror::Error;

/// Errors reading or decoding replays.
#[derive(Debug, Error)]
pub enum ReplayError {
    /// The file could not be read.
    #[error("cannot read {path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
    /// The file is not a replay file this build understands.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// An episode's data is damaged.
    #[error("episode data: {0}")]
    Episode(String),
}
