//! Checkpoint files (`checkpoint.json`): a whole [`Trainer`], tagged with a format and a
//! layout version, read back through the same validation as a fresh run.

use crate::train::{TrainError, Trainer};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Format tag of checkpoint files.
pub const CHECKPOINT_FORMAT: &str = "ftnav-checkpoint";
/// Layout version of checkpoint files.
pub const CHECKPOINT_VERSION: u32 = 1;
/// Largest checkpoint read (bytes): 1 GiB (a full covariance of the fault-tolerant policy
/// takes about 250 MB of JSON).
pub const MAX_CHECKPOINT_BYTES: u64 = 1 << 30;

/// A checkpoint that cannot be resumed. The messages name no file: the caller puts it in
/// front.
#[derive(Debug, Error)]
pub enum CheckpointError {
    /// Not JSON, or not of the checkpoint's shape (the message names the field and line).
    #[error("is not a valid checkpoint: {0}")]
    Malformed(String),
    /// Another kind of file.
    #[error("is not an ftnav checkpoint (no `\"format\": \"{CHECKPOINT_FORMAT}\"`)")]
    NotACheckpoint,
    /// Another layout version.
    #[error("has checkpoint version {0}; this ftnav reads version {CHECKPOINT_VERSION}")]
    Version(String),
    /// The run it holds is invalid (names the field).
    #[error(transparent)]
    Invalid(#[from] TrainError),
}

#[derive(Serialize)]
struct CheckpointRef<'a> {
    format: &'a str,
    format_version: u32,
    ftnav_version: &'a str,
    trainer: &'a Trainer,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Checkpoint {
    #[allow(dead_code)]
    format: String,
    #[allow(dead_code)]
    format_version: u32,
    #[allow(dead_code)]
    ftnav_version: String,
    trainer: Trainer,
}

/// Only the tags, read first so that another file or version gets its own message.
#[derive(Deserialize)]
struct Header {
    format: Option<serde_json::Value>,
    format_version: Option<serde_json::Value>,
}

/// The checkpoint of `trainer` as compact JSON (the full covariance can hold millions of
/// numbers).
pub fn to_json(trainer: &Trainer, ftnav_version: &str) -> Result<Vec<u8>, serde_json::Error> {
    serde_json::to_vec(&CheckpointRef {
        format: CHECKPOINT_FORMAT,
        format_version: CHECKPOINT_VERSION,
        ftnav_version,
        trainer,
    })
}

/// Parses a checkpoint and validates the run it holds exactly like a fresh run
/// ([`Trainer::validate_restored`]). Duplicate and unknown keys are errors.
pub fn from_json(text: &str) -> Result<Trainer, CheckpointError> {
    let header: Header =
        serde_json::from_str(text).map_err(|e| CheckpointError::Malformed(e.to_string()))?;
    if header.format.as_ref().and_then(|f| f.as_str()) != Some(CHECKPOINT_FORMAT) {
        return Err(CheckpointError::NotACheckpoint);
    }
    let version = header.format_version.as_ref().and_then(|v| v.as_u64());
    if version != Some(u64::from(CHECKPOINT_VERSION)) {
        return Err(CheckpointError::Version(
            header
                .format_version
                .map_or_else(|| "(missing)".to_string(), |v| v.to_string()),
        ));
    }
    let cp: Checkpoint =
        serde_json::from_str(text).map_err(|e| CheckpointError::Malformed(e.to_string()))?;
    let trainer = cp.trainer;
    trainer.validate_restored()?;
    Ok(trainer)
}
