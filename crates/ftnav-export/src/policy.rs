//! What the generators read from a policy file ([`PolicySummary`]) and why an export
//! fails ([`ExportError`]); a leaf below the generators.

use ftnav_learn::policy::file::{Architecture, PolicyFile, PolicyFileError};
use thiserror::Error;

/// Largest weight magnitude the C export accepts: `float` reaches about 3.4e38, and the
/// generator folds sums of up to a few dozen weights into constants, which must stay
/// finite. Trained weights are a few units; larger ones come from an edited file.
pub const MAX_EXPORTED_WEIGHT: f64 = 1e30;

/// A policy that cannot be exported.
#[derive(Debug, Error)]
pub enum ExportError {
    /// The policy file cannot be read or is not a valid policy.
    #[error(transparent)]
    PolicyFile(#[from] PolicyFileError),
    /// The policy file's configuration has a value the export cannot use.
    #[error("policy file {path}: {what}")]
    Unsupported {
        /// The file.
        path: String,
        /// What is wrong.
        what: String,
    },
}

/// What the generators need from a policy file.
#[derive(Clone, Debug)]
pub struct PolicySummary {
    /// The network.
    pub architecture: Architecture,
    /// The flat weights (as in the policy file).
    pub weights: Vec<f64>,
    /// Master seed of the training run.
    pub seed: u64,
    /// Generations trained.
    pub generation: u64,
    /// Validation return.
    pub score: f64,
    /// The ftnav version that wrote the file.
    pub ftnav_version: String,
    /// Maximum sensor range the policy was trained with, metres (readings are divided by it).
    pub max_range: f64,
    /// Wheel speed of one motor unit in training, m/s.
    pub speed_per_unit: f64,
}

impl PolicySummary {
    /// The summary of a checked policy file; `path` names it in errors. The maximum range
    /// and speed calibration come from the file's simulator configuration
    /// (`config.sim.sensors.max_range`, `config.sim.robot.speed_per_unit`), or the
    /// simulator's defaults (4 m, 0.00096 m/s) when the file does not record them.
    pub fn from_file(file: &PolicyFile, path: &str) -> Result<Self, ExportError> {
        let sim = ftnav_sim_defaults();
        let number = |keys: [&str; 3], default: f64| -> Result<f64, ExportError> {
            let mut v = &file.config;
            for k in keys {
                match v.get(k) {
                    Some(x) => v = x,
                    None => return Ok(default),
                }
            }
            match v.as_f64() {
                Some(x) if x.is_finite() && x > 0.0 => Ok(x),
                _ => Err(ExportError::Unsupported {
                    path: path.into(),
                    what: format!("config.{} must be a positive number", keys.join(".")),
                }),
            }
        };
        if let Some((i, w)) = file
            .weights
            .iter()
            .enumerate()
            .find(|(_, w)| w.abs() > MAX_EXPORTED_WEIGHT)
        {
            return Err(ExportError::Unsupported {
                path: path.into(),
                what: format!(
                    "weights[{i}] is {w:e}; the C export takes weights within ±{MAX_EXPORTED_WEIGHT:e} (float arithmetic, and the sums folded into constants, must stay finite)"
                ),
            });
        }
        Ok(PolicySummary {
            architecture: file.architecture,
            weights: file.weights.clone(),
            seed: file.seed,
            generation: file.generation,
            score: file.score,
            ftnav_version: file.ftnav_version.clone(),
            max_range: number(["sim", "sensors", "max_range"], sim.0)?,
            speed_per_unit: number(["sim", "robot", "speed_per_unit"], sim.1)?,
        })
    }
}

/// The simulator's default maximum range (m) and speed per motor unit (m/s).
fn ftnav_sim_defaults() -> (f64, f64) {
    (4.0, 0.00096)
}
