//! The helpers the statistics modules share; a leaf of [`crate::stats`].

use serde::{Deserialize, Deserializer};

/// Reads a JSON `null` as `NaN`: serde_json writes non-finite floats as `null`.
pub(super) fn f64_or_nan<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(deserializer)?.unwrap_or(f64::NAN))
}

/// Asserts `0 < confidence < 1` (documented under `# Panics` by the callers).
pub(super) fn check_confidence(confidence: f64) {
    assert!(
        confidence > 0.0 && confidence < 1.0,
        "confidence must lie in (0, 1), got {confidence}"
    );
}

/// A sorted copy of `values` (ordered by [`f64::total_cmp`]).
pub(super) fn sorted_copy(values: &[f64]) -> Vec<f64> {
    let mut sorted = values.to_vec();
    sorted.sort_unstable_by(f64::total_cmp);
    sorted
}

/// Evaluates `c[0] + c[1] x + … + c[k] x^k` by Horner's rule.
pub(super) fn polynomial(coefficients: &[f64], x: f64) -> f64 {
    coefficients.iter().rev().fold(0.0, |acc, &c| acc * x + c)
}
