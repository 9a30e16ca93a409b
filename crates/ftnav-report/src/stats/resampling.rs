//! Resampling: bootstrap intervals and permutation tests, seeded.

use super::common::check_confidence;
use super::descriptive::{mean, median, quantile};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The percentile bootstrap confidence interval of `statistic` (Efron &
/// Tibshirani 1993, *An Introduction to the Bootstrap*, §13.3).
///
/// Draws `resamples` samples of `values.len()` values with replacement
/// (indices uniform from `ChaCha8Rng::seed_from_u64(seed)`), evaluates `statistic`
/// on each, and returns the [`quantile`]s α/2 and 1 − α/2 of these replicates,
/// α = 1 − confidence. Identical inputs and seed give identical intervals.
/// `(NaN, NaN)` for empty data.
///
/// # Panics
/// If `resamples == 0` or `confidence` is not in (0, 1).
pub fn bootstrap_ci<F>(
    values: &[f64],
    statistic: F,
    resamples: usize,
    confidence: f64,
    seed: u64,
) -> (f64, f64)
where
    F: Fn(&[f64]) -> f64,
{
    assert!(resamples > 0, "the bootstrap needs at least one resample");
    check_confidence(confidence);
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut resample = vec![0.0; values.len()];
    let mut replicates: Vec<f64> = (0..resamples)
        .map(|_| {
            for slot in resample.iter_mut() {
                *slot = values[rng.random_range(0..values.len())];
            }
            statistic(&resample)
        })
        .collect();
    replicates.sort_unstable_by(f64::total_cmp);
    let alpha = 1.0 - confidence;
    (
        quantile(&replicates, alpha / 2.0),
        quantile(&replicates, 1.0 - alpha / 2.0),
    )
}

/// median(a) − median(b): the statistic of [`permutation_test`] for the
/// paper's comparisons ([`median`], so `NaN` if either sample is empty).
pub fn median_difference(a: &[f64], b: &[f64]) -> f64 {
    median(a) - median(b)
}

/// mean(a) − mean(b), a statistic for [`permutation_test`] ([`mean`]).
pub fn mean_difference(a: &[f64], b: &[f64]) -> f64 {
    mean(a) - mean(b)
}

/// Two-sided Monte-Carlo permutation test of `statistic(a, b)`, a statistic
/// centred at 0 when `a` and `b` are exchangeable (e.g. [`median_difference`]).
///
/// Each of the `resamples` rounds shuffles the pooled sample (Fisher–Yates with
/// `ChaCha8Rng::seed_from_u64(seed)`), splits it into groups of the original
/// sizes and counts whether |t*| ≥ |t_obs| (with a relative tolerance of 10⁻¹²,
/// so that rounding does not split ties). The p-value is (count + 1) /
/// (resamples + 1) (Phipson & Smyth 2010, *Stat. Appl. Genet. Mol. Biol.* 9(1)
/// art. 39): never 0, and exact in the sense that P(p ≤ α) ≤ α under the null.
/// `NaN` if either sample is empty or the observed statistic is `NaN`.
///
/// # Panics
/// If `resamples == 0`.
pub fn permutation_test<F>(a: &[f64], b: &[f64], statistic: F, resamples: usize, seed: u64) -> f64
where
    F: Fn(&[f64], &[f64]) -> f64,
{
    assert!(
        resamples > 0,
        "the permutation test needs at least one resample"
    );
    if a.is_empty() || b.is_empty() {
        return f64::NAN;
    }
    let observed = statistic(a, b).abs();
    if observed.is_nan() {
        return f64::NAN;
    }
    let threshold = observed * (1.0 - 1e-12);
    let mut pool: Vec<f64> = a.iter().chain(b).copied().collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut count = 0_usize;
    for _ in 0..resamples {
        for i in (1..pool.len()).rev() {
            pool.swap(i, rng.random_range(0..=i));
        }
        let (first, second) = pool.split_at(a.len());
        if statistic(first, second).abs() >= threshold {
            count += 1;
        }
    }
    (count + 1) as f64 / (resamples + 1) as f64
}
