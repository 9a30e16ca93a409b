//! Descriptive statistics: mean, standard deviation, quantiles, summaries and
//! histograms.

use super::common::{f64_or_nan, sorted_copy};
use serde::Deserialize;
use serde::Serialize;

/// The arithmetic mean, summed with Neumaier's compensated summation (so that the
/// rounding error does not grow with the length); `NaN` when empty.
pub fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let (mut sum, mut compensation) = (0.0_f64, 0.0_f64);
    for &v in values {
        let t = sum + v;
        compensation += if sum.abs() >= v.abs() {
            (sum - t) + v
        } else {
            (v - t) + sum
        };
        sum = t;
    }
    (sum + compensation) / values.len() as f64
}

/// The sample standard deviation √(Σ(xᵢ − x̄)²/(n − 1)) (two-pass, Bessel's
/// correction); `NaN` for fewer than two values.
pub fn std_dev(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return f64::NAN;
    }
    let m = mean(values);
    let squares: Vec<f64> = values.iter().map(|v| (v - m) * (v - m)).collect();
    (mean(&squares) * values.len() as f64 / (values.len() - 1) as f64).sqrt()
}

/// The `p`-quantile of **sorted** data by linear interpolation between order
/// statistics: Hyndman & Fan's (1996, *Amer. Statist.* 50, 361–365) definition 7,
/// the default of numpy (`method="linear"`) and R.
///
/// With 0-based order statistics x₍₀₎ ≤ … ≤ x₍ₙ₋₁₎, h = (n − 1)·p, j = ⌊h⌋:
/// Q(p) = x₍ⱼ₎ + (h − j)·(x₍ⱼ₊₁₎ − x₍ⱼ₎). So Q(0) is the minimum, Q(1) the
/// maximum, and for \[1, 2, 3, 4\]: Q(¼) = 1.75, Q(½) = 2.5, Q(¾) = 3.25.
/// `NaN` for empty data. Unsorted input is a caller bug (checked in debug builds).
///
/// # Panics
/// If `p` is not in \[0, 1\].
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    assert!((0.0..=1.0).contains(&p), "p must lie in [0, 1], got {p}");
    debug_assert!(
        sorted.windows(2).all(|w| w[0].total_cmp(&w[1]).is_le()),
        "quantile needs sorted data"
    );
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * p;
    let j = h.floor() as usize;
    let fraction = h - j as f64;
    if fraction == 0.0 {
        sorted[j]
    } else {
        sorted[j] + fraction * (sorted[j + 1] - sorted[j])
    }
}

/// The median of unsorted data ([`quantile`] ½ of a sorted copy: the middle value,
/// or the mean of the two middle values); `NaN` when empty.
pub fn median(values: &[f64]) -> f64 {
    quantile(&sorted_copy(values), 0.5)
}

/// Five-number summary plus mean and standard deviation of a sample, as drawn in
/// box plots. Quantiles follow [`quantile`] (definition 7).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Number of values.
    pub n: usize,
    /// Arithmetic mean ([`mean`]).
    #[serde(deserialize_with = "f64_or_nan")]
    pub mean: f64,
    /// Sample standard deviation ([`std_dev`], `NaN` for n < 2).
    #[serde(deserialize_with = "f64_or_nan")]
    pub std_dev: f64,
    /// Median (0.5-quantile).
    #[serde(deserialize_with = "f64_or_nan")]
    pub median: f64,
    /// First quartile (0.25-quantile).
    #[serde(deserialize_with = "f64_or_nan")]
    pub q1: f64,
    /// Third quartile (0.75-quantile).
    #[serde(deserialize_with = "f64_or_nan")]
    pub q3: f64,
    /// Smallest value.
    #[serde(deserialize_with = "f64_or_nan")]
    pub min: f64,
    /// Largest value.
    #[serde(deserialize_with = "f64_or_nan")]
    pub max: f64,
}

/// Summarises unsorted data; every field but `n` is `NaN` when `values` is empty.
pub fn summarize(values: &[f64]) -> Summary {
    let sorted = sorted_copy(values);
    Summary {
        n: values.len(),
        mean: mean(values),
        std_dev: std_dev(values),
        median: quantile(&sorted, 0.5),
        q1: quantile(&sorted, 0.25),
        q3: quantile(&sorted, 0.75),
        min: sorted.first().copied().unwrap_or(f64::NAN),
        max: sorted.last().copied().unwrap_or(f64::NAN),
    }
}

/// Counts of `values` in `bins` bins of width `bin_width` starting at 0.
///
/// Bin k (0-based) holds the values v with k = ⌊v / bin_width⌋ (computed in
/// floating point), i.e. \[k·w, (k+1)·w) — except that:
/// - the **last bin is closed on the right and open-ended**: it holds
///   \[(bins−1)·w, ∞), so the maximum of a bounded quantity (60 steps survived with
///   6 bins of 10) lands in the last bin \[50, 60\] and larger values are clamped
///   into it;
/// - the **first bin is open-ended on the left**: negative values are clamped
///   into it;
/// - `NaN`s are not counted (so the counts may sum to less than `values.len()`).
///
/// # Panics
/// If `bins == 0` or `bin_width` is not finite and positive.
pub fn histogram(values: &[f64], bin_width: f64, bins: usize) -> Vec<u64> {
    assert!(bins > 0, "a histogram needs at least one bin");
    assert!(
        bin_width.is_finite() && bin_width > 0.0,
        "bin width must be finite and positive, got {bin_width}"
    );
    let mut counts = vec![0_u64; bins];
    for &v in values.iter().filter(|v| !v.is_nan()) {
        // `as usize` saturates: negative → 0, huge → usize::MAX.
        let k = ((v / bin_width).floor() as usize).min(bins - 1);
        counts[k] += 1;
    }
    counts
}
