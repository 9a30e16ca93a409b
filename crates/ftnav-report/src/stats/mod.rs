//! Statistics of evaluation results: intervals, summaries, histograms and
//! two-sample tests, exact where exactness is affordable.
//!
//! | item | use in ftnav |
//! |---|---|
//! | [`wilson_interval`] | interval of a survival rate (episodes surviving all steps) |
//! | [`summarize`], [`quantile`], [`median`], [`mean`], [`std_dev`] | distances, coverage, steps survived |
//! | [`histogram`] | steps survived in bins of 10 |
//! | [`bootstrap_ci`] | interval of a median or any other statistic |
//! | [`mann_whitney_u`], [`permutation_test`] | comparing two policies' distances or coverage |
//! | [`two_proportion_test`], [`fisher_exact`] | comparing two policies' survival rates |
//! | [`normal_quantile`], [`normal_cdf`], [`erfc`] | the special functions underneath |
//!
//! # Conventions
//! - **Empty data** gives `NaN` results (a [`Summary`] of `NaN`s, `(NaN, NaN)`
//!   intervals, `NaN` p-values), never a panic; the only exception is
//!   [`wilson_interval`] with zero trials, which returns the uninformative `(0, 1)`.
//!   Result structs serialise `NaN` as JSON `null` (serde_json's behaviour) and read
//!   `null` back as `NaN`, so results of empty scenarios survive a round trip.
//! - **Invalid parameters** (a confidence outside (0, 1), `p` outside \[0, 1\],
//!   a non-positive bin width, zero bins or resamples, more successes than trials)
//!   are caller bugs and panic; each function lists them under `# Panics`.
//! - **Data are expected to be free of `NaN`.** Sorting uses [`f64::total_cmp`], so a
//!   `NaN` never panics but makes the results meaningless; [`histogram`] skips `NaN`s.
//! - **Randomness**: every randomised function takes a `seed` and draws from
//!   `ChaCha8Rng::seed_from_u64(seed)`, so results are identical on every platform
//!   and run.
//! - **Effect sizes are positive when values of `a` tend to be larger than values
//!   of `b`**, and so is the sign of every `z` and difference reported.

mod common;
mod descriptive;
mod mann_whitney;
mod proportions;
mod resampling;
mod special;

pub use descriptive::{histogram, mean, median, quantile, std_dev, summarize, Summary};
#[cfg(test)]
use mann_whitney::exact_mann_whitney_p;
pub use mann_whitney::{mann_whitney_u, MannWhitney, MANN_WHITNEY_EXACT_MAX_N};
pub use proportions::{fisher_exact, two_proportion_test, wilson_interval, TwoProportionTest};
pub use resampling::{bootstrap_ci, mean_difference, median_difference, permutation_test};
pub use special::{erfc, normal_cdf, normal_quantile};

#[cfg(test)]
mod tests;
