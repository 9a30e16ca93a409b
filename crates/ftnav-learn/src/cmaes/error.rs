//! The optimiser's error type.

use thiserror::Error;

/// Everything that can go wrong when building, driving or restoring a [`Cmaes`](super::Cmaes).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CmaesError {
    /// An option is out of range; `field` is the name of the [`CmaesOptions`](super::CmaesOptions) field.
    #[error("invalid CMA-ES option `{field}`: {reason}")]
    InvalidOption {
        /// Name of the offending field.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A slice handed in has the wrong length.
    #[error("`{what}` has length {got}, expected {expected}")]
    LengthMismatch {
        /// Which argument (`x0`, `fitness`, ...).
        what: &'static str,
        /// The length the optimiser needs.
        expected: usize,
        /// The length it got.
        got: usize,
    },
    /// The initial mean contains NaN or ±∞.
    #[error("`x0[{index}]` is not finite ({value})")]
    NonFiniteX0 {
        /// Coordinate index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A fitness value is NaN or ±∞; ranking needs finite values.
    #[error("`fitness[{index}]` is not finite ({value})")]
    NonFiniteFitness {
        /// Candidate index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// `tell` was called while no population was pending.
    #[error("`tell` called without a pending population: call `ask` first")]
    TellWithoutAsk,
    /// The eigendecomposition of the covariance matrix failed to converge or
    /// produced a non-positive or non-finite spectrum.
    #[error(
        "eigendecomposition of the covariance matrix failed at generation {generation}: {reason}"
    )]
    Eigendecomposition {
        /// Generation counter at the failure.
        generation: u64,
        /// What went wrong.
        reason: &'static str,
    },
    /// A deserialized state is inconsistent (wrong lengths, mode mismatch, ...).
    #[error("corrupt CMA-ES state: {0}")]
    CorruptState(String),
}
