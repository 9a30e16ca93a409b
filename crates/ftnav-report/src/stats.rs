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

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Deserializer, Serialize};

/// Reads a JSON `null` as `NaN`: serde_json writes non-finite floats as `null`.
fn f64_or_nan<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(deserializer)?.unwrap_or(f64::NAN))
}

/// Asserts `0 < confidence < 1` (documented under `# Panics` by the callers).
fn check_confidence(confidence: f64) {
    assert!(
        confidence > 0.0 && confidence < 1.0,
        "confidence must lie in (0, 1), got {confidence}"
    );
}

/// A sorted copy of `values` (ordered by [`f64::total_cmp`]).
fn sorted_copy(values: &[f64]) -> Vec<f64> {
    let mut sorted = values.to_vec();
    sorted.sort_unstable_by(f64::total_cmp);
    sorted
}

/// Evaluates `c[0] + c[1] x + … + c[k] x^k` by Horner's rule.
fn polynomial(coefficients: &[f64], x: f64) -> f64 {
    coefficients.iter().rev().fold(0.0, |acc, &c| acc * x + c)
}

// ---------------------------------------------------------------------------
// Special functions
// ---------------------------------------------------------------------------

/// The complementary error function erfc(x) = (2/√π) ∫ₓ^∞ e^(−t²) dt.
///
/// W. J. Cody's rational Chebyshev approximations (Cody 1969, *Math. Comp.* 23,
/// 631–637; the SPECFUN routine `CALERF`, ACM TOMS 715, 1993) on |x| ≤ 0.46875,
/// 0.46875 < |x| ≤ 4 and |x| > 4, with `erfc(−x) = 2 − erfc(x)`. The factor
/// e^(−x²) is split as e^(−x̃²)·e^(−(x−x̃)(x+x̃)) with x̃ = ⌊16x⌋/16, as in `CALERF`,
/// to keep the relative error near machine precision (≈ 1e-16) in the tail.
/// Returns 0 for x ≥ 26.543 (where erfc leaves the normal `f64` range), 2 for very
/// negative x, and `NaN` for `NaN`.
#[allow(clippy::excessive_precision)] // coefficients verbatim from CALERF
pub fn erfc(x: f64) -> f64 {
    const A: [f64; 5] = [
        3.16112374387056560e00,
        1.13864154151050156e02,
        3.77485237685302021e02,
        3.20937758913846947e03,
        1.85777706184603153e-1,
    ];
    const B: [f64; 4] = [
        2.36012909523441209e01,
        2.44024637934444173e02,
        1.28261652607737228e03,
        2.84423683343917062e03,
    ];
    const C: [f64; 9] = [
        5.64188496988670089e-1,
        8.88314979438837594e00,
        6.61191906371416295e01,
        2.98635138197400131e02,
        8.81952221241769090e02,
        1.71204761263407058e03,
        2.05107837782607147e03,
        1.23033935479799725e03,
        2.15311535474403846e-8,
    ];
    const D: [f64; 8] = [
        1.57449261107098347e01,
        1.17693950891312499e02,
        5.37181101862009858e02,
        1.62138957456669019e03,
        3.29079923573345963e03,
        4.36261909014324716e03,
        3.43936767414372164e03,
        1.23033935480374942e03,
    ];
    const P: [f64; 6] = [
        3.05326634961232344e-1,
        3.60344899949804439e-1,
        1.25781726111229246e-1,
        1.60837851487422766e-2,
        6.58749161529837803e-4,
        1.63153871373020978e-2,
    ];
    const Q: [f64; 5] = [
        2.56852019228982242e00,
        1.87295284992346047e00,
        5.27905102951428412e-1,
        6.05183413124413191e-2,
        2.33520497626869185e-3,
    ];
    const SQRT_PI_INV: f64 = 5.6418958354775628695e-1; // 1/√π
    const THRESHOLD: f64 = 0.468_75;
    const X_BIG: f64 = 26.543;

    let y = x.abs();
    if y <= THRESHOLD {
        // erfc(x) = 1 − erf(x), erf(x) = x·P(x²)/Q(x²).
        let ysq = y * y;
        let mut num = A[4] * ysq;
        let mut den = ysq;
        for i in 0..3 {
            num = (num + A[i]) * ysq;
            den = (den + B[i]) * ysq;
        }
        return 1.0 - x * (num + A[3]) / (den + B[3]);
    }
    let result = if y <= 4.0 {
        let mut num = C[8] * y;
        let mut den = y;
        for i in 0..7 {
            num = (num + C[i]) * y;
            den = (den + D[i]) * y;
        }
        scaled_gaussian(y) * (num + C[7]) / (den + D[7])
    } else if y >= X_BIG {
        0.0
    } else {
        let ysq = 1.0 / (y * y);
        let mut num = P[5] * ysq;
        let mut den = ysq;
        for i in 0..4 {
            num = (num + P[i]) * ysq;
            den = (den + Q[i]) * ysq;
        }
        let r = ysq * (num + P[4]) / (den + Q[4]);
        scaled_gaussian(y) * (SQRT_PI_INV - r) / y
    };
    if x < 0.0 {
        2.0 - result
    } else {
        result
    }
}

/// e^(−y²) computed as e^(−ỹ²)·e^(−(y−ỹ)(y+ỹ)) with ỹ = ⌊16y⌋/16 (Cody's trick:
/// ỹ² is exact, so the rounding error of y² is not amplified by the exponential).
fn scaled_gaussian(y: f64) -> f64 {
    let y_trunc = (y * 16.0).trunc() / 16.0;
    let del = (y - y_trunc) * (y + y_trunc);
    (-y_trunc * y_trunc).exp() * (-del).exp()
}

/// The standard normal CDF Φ(x) = erfc(−x/√2)/2 (via [`erfc`], so the lower tail
/// keeps full relative precision).
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// The standard normal quantile Φ⁻¹(p).
///
/// Wichura's algorithm AS 241 (`PPND16`, *Applied Statistics* 37(3), 477–484,
/// 1988): rational approximations in p − ½ on |p − ½| ≤ 0.425 and in
/// r = √(−ln min(p, 1 − p)) otherwise, relative accuracy about 1e-16.
/// Returns −∞ at 0, +∞ at 1 and `NaN` for p outside \[0, 1\] or `NaN`.
#[allow(clippy::excessive_precision)] // coefficients verbatim from AS 241
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 8] = [
        3.3871328727963666080e0,
        1.3314166789178437745e+2,
        1.9715909503065514427e+3,
        1.3731693765509461125e+4,
        4.5921953931549871457e+4,
        6.7265770927008700853e+4,
        3.3430575583588128105e+4,
        2.5090809287301226727e+3,
    ];
    const B: [f64; 8] = [
        1.0,
        4.2313330701600911252e+1,
        6.8718700749205790830e+2,
        5.3941960214247511077e+3,
        2.1213794301586595867e+4,
        3.9307895800092710610e+4,
        2.8729085735721942674e+4,
        5.2264952788528545610e+3,
    ];
    const C: [f64; 8] = [
        1.42343711074968357734e0,
        4.63033784615654529590e0,
        5.76949722146069140550e0,
        3.64784832476320460504e0,
        1.27045825245236838258e0,
        2.41780725177450611770e-1,
        2.27238449892691845833e-2,
        7.74545014278341407640e-4,
    ];
    const D: [f64; 8] = [
        1.0,
        2.05319162663775882187e0,
        1.67638483018380384940e0,
        6.89767334985100004550e-1,
        1.48103976427480074590e-1,
        1.51986665636164571966e-2,
        5.47593808499534494600e-4,
        1.05075007164441684324e-9,
    ];
    const E: [f64; 8] = [
        6.65790464350110377720e0,
        5.46378491116411436990e0,
        1.78482653991729133580e0,
        2.96560571828504891230e-1,
        2.65321895265761230930e-2,
        1.24266094738807843860e-3,
        2.71155556874348757815e-5,
        2.01033439929228813265e-7,
    ];
    const F: [f64; 8] = [
        1.0,
        5.99832206555887937690e-1,
        1.36929880922735805310e-1,
        1.48753612908506148525e-2,
        7.86869131145613259100e-4,
        1.84631831751005468180e-5,
        1.42151175831644588870e-7,
        2.04426310338993978564e-15,
    ];
    if !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180_625 - q * q;
        return q * polynomial(&A, r) / polynomial(&B, r);
    }
    let tail = if q < 0.0 { p } else { 1.0 - p };
    if tail == 0.0 {
        return if q < 0.0 {
            f64::NEG_INFINITY
        } else {
            f64::INFINITY
        };
    }
    let r = (-tail.ln()).sqrt();
    let x = if r <= 5.0 {
        let r = r - 1.6;
        polynomial(&C, r) / polynomial(&D, r)
    } else {
        let r = r - 5.0;
        polynomial(&E, r) / polynomial(&F, r)
    };
    if q < 0.0 {
        -x
    } else {
        x
    }
}

/// The two-sided normal p-value 2·Φ(−|z|) = erfc(|z|/√2), capped at 1.
fn two_sided_normal_p(z: f64) -> f64 {
    erfc(z.abs() / std::f64::consts::SQRT_2).min(1.0)
}

// ---------------------------------------------------------------------------
// Proportions
// ---------------------------------------------------------------------------

/// The Wilson score interval for a binomial proportion (Wilson 1927, *JASA* 22,
/// 209–212; recommended by Brown, Cai & DasGupta 2001, *Statist. Sci.* 16, 101–133).
///
/// With p̂ = successes/trials, n = trials and z = Φ⁻¹(½ + confidence/2):
///
/// ```text
/// centre = (p̂ + z²/2n) / (1 + z²/n)
/// half   = z / (1 + z²/n) · √(p̂(1 − p̂)/n + z²/4n²)
/// ```
///
/// The interval is `(centre − half, centre + half)`, clamped to \[0, 1\]; the lower
/// end is exactly 0 when `successes == 0` and the upper end exactly 1 when
/// `successes == trials`. With `trials == 0` nothing is known: `(0.0, 1.0)`.
///
/// # Panics
/// If `successes > trials` or `confidence` is not in (0, 1).
pub fn wilson_interval(successes: u64, trials: u64, confidence: f64) -> (f64, f64) {
    assert!(
        successes <= trials,
        "successes ({successes}) exceed trials ({trials})"
    );
    check_confidence(confidence);
    if trials == 0 {
        return (0.0, 1.0);
    }
    let n = trials as f64;
    let p = successes as f64 / n;
    let z = normal_quantile(0.5 + confidence / 2.0);
    let z2 = z * z;
    let denominator = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denominator;
    let half = z / denominator * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    let lower = if successes == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let upper = if successes == trials {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    (lower, upper)
}

/// Result of [`two_proportion_test`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TwoProportionTest {
    /// p̂_a − p̂_b (positive when `a` succeeds more often).
    #[serde(deserialize_with = "f64_or_nan")]
    pub diff: f64,
    /// The pooled z statistic, same sign as `diff`.
    #[serde(deserialize_with = "f64_or_nan")]
    pub z: f64,
    /// Two-sided p-value 2·Φ(−|z|).
    #[serde(deserialize_with = "f64_or_nan")]
    pub p_value: f64,
}

/// The pooled two-proportion z test (normal approximation; no continuity
/// correction).
///
/// ```text
/// p̂ = (s_a + s_b)/(n_a + n_b),  se = √(p̂(1 − p̂)(1/n_a + 1/n_b)),
/// z = (s_a/n_a − s_b/n_b)/se,   p = 2·Φ(−|z|)
/// ```
///
/// When both samples are all successes or all failures (`se = 0`), `z = 0` and
/// `p = 1`. With `n_a == 0` or `n_b == 0` all fields are `NaN`. For small counts
/// prefer [`fisher_exact`].
///
/// # Panics
/// If a sample has more successes than trials.
pub fn two_proportion_test(
    successes_a: u64,
    n_a: u64,
    successes_b: u64,
    n_b: u64,
) -> TwoProportionTest {
    assert!(
        successes_a <= n_a && successes_b <= n_b,
        "successes exceed trials"
    );
    if n_a == 0 || n_b == 0 {
        return TwoProportionTest {
            diff: f64::NAN,
            z: f64::NAN,
            p_value: f64::NAN,
        };
    }
    let (na, nb) = (n_a as f64, n_b as f64);
    let diff = successes_a as f64 / na - successes_b as f64 / nb;
    let pooled = (successes_a + successes_b) as f64 / (na + nb);
    let se = (pooled * (1.0 - pooled) * (1.0 / na + 1.0 / nb)).sqrt();
    let z = if se == 0.0 { 0.0 } else { diff / se };
    TwoProportionTest {
        diff,
        z,
        p_value: two_sided_normal_p(z),
    }
}

/// Fisher's exact test of the 2×2 table `[[a, b], [c, d]]`, two-sided p-value.
///
/// With the margins fixed, the top-left cell x follows the hypergeometric law
/// P(x) = C(a+b, x)·C(c+d, a+c−x) / C(n, a+c). The p-value is the sum of P(x) over
/// all tables at most as probable as the observed one, P(x) ≤ P(a)·(1 + 10⁻⁷) (the
/// relative tolerance of R's `fisher.test`, so that tables of mathematically equal
/// probability are not lost to rounding). Probabilities are computed from
/// log-factorials (a table of ln k! up to n, O(n) time and memory), capped at 1.
/// An all-zero table gives 1. Fisher 1935, *The Design of Experiments*, §2.
pub fn fisher_exact(a: u64, b: u64, c: u64, d: u64) -> f64 {
    let (row1, row2, col1) = (a + b, c + d, a + c);
    let n = row1 + row2;
    let mut ln_factorial = Vec::with_capacity(n as usize + 1);
    ln_factorial.push(0.0);
    for k in 1..=n {
        ln_factorial.push(ln_factorial[k as usize - 1] + (k as f64).ln());
    }
    let lf = |k: u64| ln_factorial[k as usize];
    let ln_choose = |m: u64, k: u64| lf(m) - lf(k) - lf(m - k);
    let ln_denominator = ln_choose(n, col1);
    let ln_p = |x: u64| ln_choose(row1, x) + ln_choose(row2, col1 - x) - ln_denominator;
    let threshold = ln_p(a) + 1e-7_f64.ln_1p();
    let low = col1.saturating_sub(row2);
    let high = row1.min(col1);
    let total: f64 = (low..=high)
        .map(ln_p)
        .filter(|&lp| lp <= threshold)
        .map(f64::exp)
        .sum();
    total.min(1.0)
}

// ---------------------------------------------------------------------------
// Descriptive statistics
// ---------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------
// Resampling
// ---------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------
// Mann–Whitney U
// ---------------------------------------------------------------------------

/// Largest sample size (each sample) for which [`mann_whitney_u`] also computes
/// the exact p-value.
pub const MANN_WHITNEY_EXACT_MAX_N: usize = 20;

/// Result of [`mann_whitney_u`]. Positive `z`, `rank_biserial` and `cliffs_delta`
/// mean that values of `a` tend to be larger than values of `b`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MannWhitney {
    /// U_a = R_a − n_a(n_a + 1)/2 with R_a the sum of `a`'s mid-ranks:
    /// the number of pairs (aᵢ, bⱼ) with aᵢ > bⱼ plus half the tied pairs.
    /// Ranges over \[0, n_a·n_b\]; U_b = n_a·n_b − U_a.
    #[serde(deserialize_with = "f64_or_nan")]
    pub u: f64,
    /// Normal approximation (U_a − n_a·n_b/2) / σ_U with tie and continuity
    /// corrections (see [`mann_whitney_u`]).
    #[serde(deserialize_with = "f64_or_nan")]
    pub z: f64,
    /// Two-sided p-value of the normal approximation, 2·Φ(−|z|).
    #[serde(deserialize_with = "f64_or_nan")]
    pub p_value: f64,
    /// Exact two-sided p-value from the null distribution of U, computed when
    /// both samples have at most [`MANN_WHITNEY_EXACT_MAX_N`] values and there are
    /// no ties; `None` otherwise. Prefer it to `p_value` when present.
    pub exact_p_value: Option<f64>,
    /// Rank-biserial correlation 2·U_a/(n_a·n_b) − 1 = (U_a − U_b)/(n_a·n_b)
    /// (Wendt 1972; Kerby 2014), in \[−1, 1\].
    #[serde(deserialize_with = "f64_or_nan")]
    pub rank_biserial: f64,
    /// Cliff's delta (#{aᵢ > bⱼ} − #{aᵢ < bⱼ})/(n_a·n_b) (Cliff 1993), counted
    /// directly; mathematically equal to `rank_biserial` when mid-ranks are used.
    #[serde(deserialize_with = "f64_or_nan")]
    pub cliffs_delta: f64,
}

/// The Mann–Whitney U (Wilcoxon rank-sum) test of `a` against `b` (Mann & Whitney
/// 1947, *Ann. Math. Statist.* 18, 50–60).
///
/// Ranks the pooled sample with mid-ranks for ties, U_a = R_a − n_a(n_a + 1)/2,
/// and approximates U_a under the null by a normal law with mean μ = n_a·n_b/2 and
/// tie-corrected variance (Lehmann 1975, *Nonparametrics*, §1.4)
///
/// ```text
/// σ² = n_a·n_b/12 · ((n + 1) − Σ(t³ − t)/(n(n − 1))),   n = n_a + n_b,
/// ```
///
/// t running over the sizes of the groups of tied values. With the continuity
/// correction, z = sign(U_a − μ)·max(|U_a − μ| − ½, 0)/σ (so z = 0 when all values
/// are tied) and p = 2·Φ(−|z|). The exact p-value (no ties, both samples ≤
/// [`MANN_WHITNEY_EXACT_MAX_N`]) is min(1, 2·P(U ≤ min(U_a, U_b))), counting the
/// C(n, n_a) equally likely orderings. All fields are `NaN` (exact `None`) if a
/// sample is empty.
pub fn mann_whitney_u(a: &[f64], b: &[f64]) -> MannWhitney {
    let (na, nb) = (a.len(), b.len());
    if na == 0 || nb == 0 {
        return MannWhitney {
            u: f64::NAN,
            z: f64::NAN,
            p_value: f64::NAN,
            exact_p_value: None,
            rank_biserial: f64::NAN,
            cliffs_delta: f64::NAN,
        };
    }
    // Pool (value, from_a), sort, and assign mid-ranks to groups of equal values.
    let mut pooled: Vec<(f64, bool)> = a
        .iter()
        .map(|&v| (v, true))
        .chain(b.iter().map(|&v| (v, false)))
        .collect();
    pooled.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    let n = pooled.len();
    let (mut rank_sum_a, mut tie_term, mut has_ties) = (0.0, 0.0, false);
    let mut start = 0;
    while start < n {
        let end = start + pooled[start..].partition_point(|p| p.0 == pooled[start].0);
        let t = (end - start) as f64;
        // Ranks start+1 ..= end (1-based): mid-rank is their mean.
        let mid_rank = (start + 1 + end) as f64 / 2.0;
        let in_a = pooled[start..end].iter().filter(|p| p.1).count() as f64;
        rank_sum_a += mid_rank * in_a;
        tie_term += t * t * t - t;
        has_ties |= end - start > 1;
        start = end;
    }
    let (na_f, nb_f, n_f) = (na as f64, nb as f64, n as f64);
    let pairs = na_f * nb_f;
    let u = rank_sum_a - na_f * (na_f + 1.0) / 2.0;
    let deviation = u - pairs / 2.0;
    let sigma = (pairs / 12.0 * ((n_f + 1.0) - tie_term / (n_f * (n_f - 1.0)))).sqrt();
    let corrected = (deviation.abs() - 0.5).max(0.0);
    let z = if corrected == 0.0 {
        0.0
    } else {
        deviation.signum() * corrected / sigma
    };
    let exact_p_value =
        (!has_ties && na <= MANN_WHITNEY_EXACT_MAX_N && nb <= MANN_WHITNEY_EXACT_MAX_N)
            .then(|| exact_mann_whitney_p(na, nb, u.min(pairs - u).round() as usize));
    MannWhitney {
        u,
        z,
        p_value: two_sided_normal_p(z),
        exact_p_value,
        rank_biserial: 2.0 * u / pairs - 1.0,
        cliffs_delta: cliffs_delta(a, b),
    }
}

/// Cliff's delta by counting, with `b` sorted once: O((n_a + n_b) log n_b).
fn cliffs_delta(a: &[f64], b: &[f64]) -> f64 {
    let sorted_b = sorted_copy(b);
    let mut balance = 0_i64; // #{a > b} − #{a < b}
    for &x in a {
        let below = sorted_b.partition_point(|&y| y < x) as i64;
        let above = (sorted_b.len() - sorted_b.partition_point(|&y| y <= x)) as i64;
        balance += below - above;
    }
    balance as f64 / (a.len() * b.len()) as f64
}

/// min(1, 2·P(U ≤ u_min)) under the null for sample sizes `m`, `n` without ties.
///
/// The number of orderings with U = k obeys f(m, n, k) = f(m − 1, n, k − n) +
/// f(m, n − 1, k) (the largest pooled value is an `a`, above all n `b`s, or a `b`),
/// with f(0, n, 0) = f(m, 0, 0) = 1. Counts are exact integers (C(40, 20) ≈ 1.4e11
/// fits a `u64`).
fn exact_mann_whitney_p(m: usize, n: usize, u_min: usize) -> f64 {
    // table[i][j][k] = f(i, j, k); built for i ≤ m, j ≤ n.
    let mut table: Vec<Vec<Vec<u64>>> = vec![Vec::with_capacity(n + 1); m + 1];
    for i in 0..=m {
        for j in 0..=n {
            let counts = if i == 0 || j == 0 {
                vec![1]
            } else {
                let mut counts = vec![0_u64; i * j + 1];
                for (k, &c) in table[i - 1][j].iter().enumerate() {
                    counts[k + j] += c;
                }
                for (k, &c) in table[i][j - 1].iter().enumerate() {
                    counts[k] += c;
                }
                counts
            };
            table[i].push(counts);
        }
    }
    let counts = &table[m][n];
    let total: u64 = counts.iter().sum();
    let tail: u64 = counts[..=u_min].iter().sum();
    (2.0 * tail as f64 / total as f64).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// |actual − expected| ≤ tol·max(1, |expected|).
    fn assert_close(actual: f64, expected: f64, tol: f64) {
        assert!(
            (actual - expected).abs() <= tol * expected.abs().max(1.0),
            "{actual} differs from {expected} by more than {tol}"
        );
    }

    /// |actual − expected| ≤ tol·|expected| (for tail values far below 1).
    fn assert_relative(actual: f64, expected: f64, tol: f64) {
        assert!(
            (actual - expected).abs() <= tol * expected.abs(),
            "{actual} differs from {expected} by more than {tol} relative"
        );
    }

    // ---- special functions (reference values: DLMF / R `qnorm`, `pnorm`) ----

    #[test]
    fn normal_quantile_matches_reference_values() {
        assert_close(normal_quantile(0.975), 1.959963984540054, 1e-14);
        assert_close(normal_quantile(0.5), 0.0, 1e-16);
        assert_close(normal_quantile(0.9), 1.2815515655446004, 1e-14);
        assert_close(normal_quantile(0.995), 2.5758293035489004, 1e-14);
        assert_close(normal_quantile(0.999), 3.090232306167813, 1e-14);
        assert_close(normal_quantile(0.05), -1.6448536269514722, 1e-14);
        // Tail branches: r ≤ 5 and r > 5 (p < e^-25).
        assert_close(normal_quantile(1e-10), -6.361340902404056, 1e-14);
        assert_close(normal_quantile(1e-20), -9.262340089798408, 1e-14);
    }

    #[test]
    fn normal_quantile_edges() {
        assert_eq!(normal_quantile(0.0), f64::NEG_INFINITY);
        assert_eq!(normal_quantile(1.0), f64::INFINITY);
        assert!(normal_quantile(1.5).is_nan());
        assert!(normal_quantile(-0.1).is_nan());
        assert!(normal_quantile(f64::NAN).is_nan());
        assert_close(normal_quantile(0.025), -normal_quantile(0.975), 1e-14);
    }

    #[test]
    fn normal_quantile_inverts_the_independent_cdf() {
        // AS 241 and Cody's erfc are unrelated approximations: agreement to ~1e-13
        // relative checks both, in all three AS 241 regions.
        for &p in &[
            1e-30, 1e-15, 1e-8, 1e-4, 0.01, 0.07, 0.3, 0.5, 0.8, 0.93, 0.999,
        ] {
            assert_relative(normal_cdf(normal_quantile(p)), p, 1e-13);
        }
    }

    #[test]
    fn erfc_matches_reference_values() {
        assert_eq!(erfc(0.0), 1.0);
        assert_relative(erfc(0.25), 0.7236736098317631, 1e-15);
        assert_relative(erfc(0.5), 0.4795001221869535, 1e-15);
        assert_relative(erfc(1.0), 0.15729920705028513, 1e-15);
        assert_relative(erfc(2.0), 0.004677734981047266, 1e-14);
        assert_relative(erfc(3.0), 2.209049699858544e-5, 1e-14);
        assert_relative(erfc(4.0), 1.541725790028002e-8, 1e-14);
        assert_relative(erfc(5.0), 1.5374597944280351e-12, 1e-14);
        assert_relative(erfc(10.0), 2.088487583762545e-45, 1e-14);
        assert_relative(erfc(-1.0), 1.8427007929497148, 1e-15);
        assert_relative(erfc(-0.25), 2.0 - 0.7236736098317631, 1e-15);
        assert_eq!(erfc(30.0), 0.0);
        assert_eq!(erfc(-30.0), 2.0);
        assert!(erfc(f64::NAN).is_nan());
    }

    #[test]
    fn erfc_is_continuous_across_cody_branches() {
        for &x in &[0.46875_f64, 4.0] {
            let (below, above) = (erfc(x - 1e-12), erfc(x + 1e-12));
            // d/dx erfc = −2/√π e^(−x²): the jump must be only that slope × 2e-12.
            let slope = 2.0 / std::f64::consts::PI.sqrt() * (-x * x).exp();
            assert_relative(below - above, slope * 2e-12, 1e-3);
        }
    }

    #[test]
    fn normal_cdf_matches_reference_values() {
        assert_close(normal_cdf(1.96), 0.9750021048517795, 1e-15);
        assert_relative(normal_cdf(-3.0), 0.0013498980316301, 1e-13);
        assert_eq!(normal_cdf(0.0), 0.5);
        assert_relative(normal_cdf(-10.0), 7.619853024160527e-24, 1e-13);
    }

    // ---- proportions ----

    #[test]
    fn wilson_eight_of_ten() {
        // z = 1.959964, z² = 3.841459: centre = (0.8 + 0.192073)/1.384146 = 0.716741,
        // half = 1.959964·√(0.016 + 0.009604)/1.384146 = 0.226578.
        let (lo, hi) = wilson_interval(8, 10, 0.95);
        assert!((lo - 0.4902).abs() < 5e-5, "{lo}");
        assert!((hi - 0.9433).abs() < 5e-5, "{hi}");
    }

    #[test]
    fn wilson_zero_and_all_successes() {
        // p̂ = 0: upper = z²/(n + z²) = 3.841459/13.841459 = 0.277533; lower exactly 0.
        let (lo, hi) = wilson_interval(0, 10, 0.95);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.277533).abs() < 1e-6, "{hi}");
        // p̂ = 1: lower = n/(n + z²) = 10/13.841459 = 0.722467; upper exactly 1.
        let (lo, hi) = wilson_interval(10, 10, 0.95);
        assert!((lo - 0.722467).abs() < 1e-6, "{lo}");
        assert_eq!(hi, 1.0);
        assert_eq!(wilson_interval(0, 0, 0.95), (0.0, 1.0));
    }

    #[test]
    fn wilson_is_symmetric_and_narrows_with_confidence() {
        let (lo, hi) = wilson_interval(2, 10, 0.95);
        let (lo8, hi8) = wilson_interval(8, 10, 0.95);
        assert_close(lo, 1.0 - hi8, 1e-14);
        assert_close(hi, 1.0 - lo8, 1e-14);
        let (lo90, hi90) = wilson_interval(8, 10, 0.90);
        assert!(lo90 > lo8 && hi90 < hi8);
    }

    #[test]
    #[should_panic(expected = "exceed trials")]
    fn wilson_rejects_more_successes_than_trials() {
        wilson_interval(11, 10, 0.95);
    }

    #[test]
    #[should_panic(expected = "confidence")]
    fn wilson_rejects_confidence_of_one() {
        wilson_interval(1, 10, 1.0);
    }

    #[test]
    fn two_proportion_sixty_against_forty() {
        // p̂ = 0.5, se = √(0.25·0.02) = √0.005, z = 0.2/√0.005 = 2√2,
        // p = erfc(2√2/√2) = erfc(2).
        let t = two_proportion_test(60, 100, 40, 100);
        assert_close(t.diff, 0.2, 1e-15);
        assert_close(t.z, 2.0 * std::f64::consts::SQRT_2, 1e-13);
        assert_relative(t.p_value, 0.004677734981047266, 1e-12);
        let reversed = two_proportion_test(40, 100, 60, 100);
        assert_close(reversed.z, -t.z, 1e-15);
        assert_eq!(reversed.p_value, t.p_value);
    }

    #[test]
    fn two_proportion_degenerate_cases() {
        let t = two_proportion_test(0, 100, 0, 50);
        assert_eq!((t.diff, t.z, t.p_value), (0.0, 0.0, 1.0));
        let t = two_proportion_test(0, 0, 3, 10);
        assert!(t.diff.is_nan() && t.z.is_nan() && t.p_value.is_nan());
    }

    #[test]
    fn fisher_tea_tasting() {
        // Margins 4/4/4/4: P(x) = C(4,x)C(4,4−x)/70 = 1,16,36,16,1 (/70); observed
        // x = 3 (16/70); tables no more probable: 1 + 16 + 16 + 1 = 34/70.
        assert_close(fisher_exact(3, 1, 1, 3), 34.0 / 70.0, 1e-12);
        assert_close(fisher_exact(3, 1, 1, 3), 0.4857142857, 1e-10);
    }

    #[test]
    fn fisher_textbook_and_extreme_tables() {
        // [[1,9],[11,3]]: rows 10, 14, column 12, C(24,12) = 2704156.
        // P(0) = C(14,12) = 91, P(1) = 10·C(14,11) = 3640, P(9) = 10·C(14,3) = 3640,
        // P(10) = C(14,2) = 91; every other table is more probable (≥ 45045).
        assert_close(fisher_exact(1, 9, 11, 3), 7462.0 / 2_704_156.0, 1e-12);
        // Perfect separation of 10 vs 10: two tables of probability 1/C(20,10).
        assert_relative(fisher_exact(10, 0, 0, 10), 2.0 / 184_756.0, 1e-10);
        assert_eq!(fisher_exact(0, 0, 0, 0), 1.0);
        // Equal proportions: the observed table is the most probable one.
        assert_close(fisher_exact(5, 5, 5, 5), 1.0, 1e-12);
        // Transposing the table does not change the test.
        assert_close(fisher_exact(1, 11, 9, 3), fisher_exact(1, 9, 11, 3), 1e-12);
    }

    // ---- descriptive statistics ----

    #[test]
    fn quantiles_of_one_to_four() {
        let x = [1.0, 2.0, 3.0, 4.0];
        // h = 3p: 0.75 → 1 + 0.75; 1.5 → 2 + 0.5; 2.25 → 3 + 0.25.
        assert_eq!(quantile(&x, 0.25), 1.75);
        assert_eq!(quantile(&x, 0.5), 2.5);
        assert_eq!(quantile(&x, 0.75), 3.25);
        assert_eq!(quantile(&x, 0.0), 1.0);
        assert_eq!(quantile(&x, 1.0), 4.0);
        assert_eq!(quantile(&[7.0], 0.3), 7.0);
        assert!(quantile(&[], 0.5).is_nan());
    }

    #[test]
    #[should_panic(expected = "p must lie in")]
    fn quantile_rejects_p_above_one() {
        quantile(&[1.0], 1.5);
    }

    #[test]
    fn median_of_odd_even_and_unsorted() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[10.0, 1.0, 4.0, 2.0]), 3.0);
        assert!(median(&[]).is_nan());
    }

    #[test]
    fn mean_is_compensated() {
        // Naive left-to-right summation gives (1e16 + 1) − 1e16 = 0.
        assert_eq!(mean(&[1e16, 1.0, -1e16]), 1.0 / 3.0);
        assert_eq!(mean(&[1.0, 2.0, 3.0, 4.0]), 2.5);
        assert!(mean(&[]).is_nan());
    }

    #[test]
    fn std_dev_textbook() {
        // Σ(x − 5)² = 9+1+1+1+0+0+4+16 = 32 over 7.
        let x = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        assert_close(std_dev(&x), (32.0_f64 / 7.0).sqrt(), 1e-15);
        assert!(std_dev(&[1.0]).is_nan());
    }

    #[test]
    fn summarize_unsorted_input() {
        let s = summarize(&[4.0, 1.0, 3.0, 2.0]);
        assert_eq!(s.n, 4);
        assert_eq!(
            (s.min, s.q1, s.median, s.q3, s.max),
            (1.0, 1.75, 2.5, 3.25, 4.0)
        );
        assert_eq!(s.mean, 2.5);
        // Σ(x − 2.5)² = 5, over 3.
        assert_close(s.std_dev, (5.0_f64 / 3.0).sqrt(), 1e-15);
    }

    #[test]
    fn summarize_single_and_empty() {
        let s = summarize(&[6.5]);
        assert_eq!(
            (s.min, s.q1, s.median, s.q3, s.max, s.mean),
            (6.5, 6.5, 6.5, 6.5, 6.5, 6.5)
        );
        assert!(s.std_dev.is_nan());
        let e = summarize(&[]);
        assert_eq!(e.n, 0);
        let fields = [e.mean, e.std_dev, e.median, e.q1, e.q3, e.min, e.max];
        assert!(fields.iter().all(|v| v.is_nan()));
    }

    #[test]
    fn summary_json_round_trip_keeps_nan() {
        let s = summarize(&[2.0, 8.0, 5.0]);
        let back: Summary = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        assert_eq!(back, s);
        let json = serde_json::to_string(&summarize(&[])).unwrap();
        assert!(json.contains("\"mean\":null"), "{json}");
        let back: Summary = serde_json::from_str(&json).unwrap();
        assert_eq!(back.n, 0);
        assert!(back.mean.is_nan() && back.max.is_nan());
    }

    #[test]
    fn histogram_last_bin_is_closed() {
        // [0,10): 0, 9; [10,20): 10; [50,60]: 59, 60.
        let h = histogram(&[0.0, 9.0, 10.0, 59.0, 60.0], 10.0, 6);
        assert_eq!(h, vec![2, 1, 0, 0, 0, 2]);
    }

    #[test]
    fn histogram_clamps_and_skips_nan() {
        let h = histogram(&[-5.0, 1000.0, f64::NAN, 19.999, 20.0], 10.0, 6);
        assert_eq!(h, vec![1, 1, 1, 0, 0, 1]);
        assert_eq!(histogram(&[], 10.0, 3), vec![0, 0, 0]);
        assert_eq!(histogram(&[0.2, 0.7, 1.2], 0.5, 2), vec![1, 2]);
    }

    #[test]
    #[should_panic(expected = "at least one bin")]
    fn histogram_rejects_zero_bins() {
        histogram(&[1.0], 10.0, 0);
    }

    // ---- resampling ----

    /// 31 deterministic, tie-free, skewed values (x_i = i^1.5 / 10).
    fn skewed_sample() -> Vec<f64> {
        (0..31).map(|i| (i as f64).powf(1.5) / 10.0).collect()
    }

    #[test]
    fn bootstrap_median_interval_contains_the_median_and_is_reproducible() {
        let x = skewed_sample();
        let (lo, hi) = bootstrap_ci(&x, median, 2000, 0.95, 7);
        let m = median(&x);
        assert!(lo < m && m < hi, "({lo}, {hi}) misses {m}");
        assert_eq!(bootstrap_ci(&x, median, 2000, 0.95, 7), (lo, hi));
        // The median's replicates are sample values, so another seed may give the
        // same interval; the mean's replicates are (almost surely) all distinct.
        let mean_ci = bootstrap_ci(&x, mean, 2000, 0.95, 7);
        assert_eq!(bootstrap_ci(&x, mean, 2000, 0.95, 7), mean_ci);
        assert_ne!(bootstrap_ci(&x, mean, 2000, 0.95, 8), mean_ci);
        let (lo90, hi90) = bootstrap_ci(&x, median, 2000, 0.90, 7);
        assert!(lo90 >= lo && hi90 <= hi);
    }

    #[test]
    fn bootstrap_of_the_mean_matches_the_normal_interval() {
        // 0..99: mean 49.5, population variance (100² − 1)/12 = 833.25, so the
        // bootstrap standard error is √833.25/10 = 2.8866 and the 95% interval is
        // about 49.5 ± 1.96·2.8866 = (43.842, 55.158); Monte-Carlo error ≈ 0.15.
        let x: Vec<f64> = (0..100).map(f64::from).collect();
        let (lo, hi) = bootstrap_ci(&x, mean, 4000, 0.95, 11);
        assert!((lo - 43.842).abs() < 0.5, "{lo}");
        assert!((hi - 55.158).abs() < 0.5, "{hi}");
    }

    #[test]
    fn bootstrap_degenerate_inputs() {
        assert_eq!(
            bootstrap_ci(&[5.0, 5.0, 5.0], median, 100, 0.95, 1),
            (5.0, 5.0)
        );
        assert_eq!(bootstrap_ci(&[2.5], mean, 10, 0.95, 1), (2.5, 2.5));
        let (lo, hi) = bootstrap_ci(&[], median, 10, 0.95, 1);
        assert!(lo.is_nan() && hi.is_nan());
    }

    #[test]
    fn permutation_identical_samples_give_p_one() {
        // t_obs = 0 and every |t*| ≥ 0: count = resamples, p = 1.
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(permutation_test(&x, &x, median_difference, 999, 3), 1.0);
    }

    #[test]
    fn permutation_separated_samples_give_small_p() {
        // Only 2 of the C(20,10) = 184756 splits separate the groups perfectly, so
        // the count is almost surely 0 and p = 1/1000.
        let a: Vec<f64> = (1..=10).map(f64::from).collect();
        let b: Vec<f64> = (101..=110).map(f64::from).collect();
        let p = permutation_test(&a, &b, median_difference, 999, 3);
        assert!((1.0 / 1000.0..=3.0 / 1000.0).contains(&p), "{p}");
        assert_eq!(permutation_test(&a, &b, median_difference, 999, 3), p);
    }

    #[test]
    fn permutation_p_approaches_the_exact_value() {
        // a = [1,2,3], b = [4,5,6]: |mean difference| = 3 for 2 of the 20 splits, so
        // the exact p is 0.1; with 20000 resamples the standard error is 0.0021.
        let p = permutation_test(
            &[1.0, 2.0, 3.0],
            &[4.0, 5.0, 6.0],
            mean_difference,
            20_000,
            5,
        );
        assert!((p - 0.1).abs() < 0.01, "{p}");
        assert!(permutation_test(&[], &[1.0], mean_difference, 10, 5).is_nan());
    }

    // ---- Mann–Whitney ----

    #[test]
    fn mann_whitney_fully_separated() {
        // Ranks of a: 1,2,3 → R = 6, U_a = 6 − 6 = 0. μ = 4.5, σ² = 9/12·7 = 5.25,
        // z = −(4.5 − 0.5)/√5.25 = −1.745743. Exact: 1 of C(6,3) = 20 orderings has
        // U = 0, p = 2/20.
        let r = mann_whitney_u(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]);
        assert_eq!(r.u, 0.0);
        assert_eq!(r.cliffs_delta, -1.0);
        assert_eq!(r.rank_biserial, -1.0);
        assert_close(r.z, -4.0 / 5.25_f64.sqrt(), 1e-14);
        assert_close(r.z, -1.7457431218879391, 1e-14);
        assert_close(r.p_value, 0.0808555983700523, 1e-13);
        assert_close(r.exact_p_value.unwrap(), 0.1, 1e-15);
        let reversed = mann_whitney_u(&[4.0, 5.0, 6.0], &[1.0, 2.0, 3.0]);
        assert_eq!((reversed.u, reversed.cliffs_delta), (9.0, 1.0));
        assert_close(reversed.z, -r.z, 1e-15);
    }

    #[test]
    fn mann_whitney_with_ties_worked_example() {
        // a = [1,2,2,4], b = [2,3,4,5]. Pooled: 1a 2a 2a 2b 3b 4a 4b 5b.
        // Mid-ranks: 1 → 1; 2,2,2 → 3; 3 → 5; 4,4 → 6.5; 5 → 8.
        // R_a = 1 + 3 + 3 + 6.5 = 13.5, U_a = 13.5 − 10 = 3.5 (U_b = 12.5), μ = 8.
        // Ties t = 3, 2: Σ(t³ − t) = 24 + 6 = 30.
        // σ² = 16/12·(9 − 30/56) = 4/3 · 237/28 = 79/7 = 11.285714, σ = 3.359422.
        // z = −(4.5 − 0.5)/3.359422 = −1.190681; p = 2Φ(−1.190681) = 0.233779.
        // Pairs: a > b 2 times, a < b 11 times, ties 3: δ = (2 − 11)/16 = −9/16.
        let r = mann_whitney_u(&[1.0, 2.0, 2.0, 4.0], &[2.0, 3.0, 4.0, 5.0]);
        assert_eq!(r.u, 3.5);
        assert_close(r.z, -4.0 / (79.0_f64 / 7.0).sqrt(), 1e-14);
        assert_close(r.z, -1.190681, 1e-6);
        assert_close(r.p_value, 0.23377879418404784, 1e-12);
        assert_eq!(r.cliffs_delta, -9.0 / 16.0);
        assert_eq!(r.rank_biserial, -9.0 / 16.0);
        assert_eq!(r.exact_p_value, None);
    }

    #[test]
    fn mann_whitney_exact_distribution() {
        // m = n = 3: counts of U = 0..9 are 1,1,2,3,3,3,3,2,1,1 (Gaussian binomial
        // [6 choose 3]_q). a = [1,3,5], b = [2,4,6]: U_a = 0 + 1 + 2 = 3,
        // P(U ≤ 3) = 7/20, two-sided p = 0.7.
        let r = mann_whitney_u(&[1.0, 3.0, 5.0], &[2.0, 4.0, 6.0]);
        assert_eq!(r.u, 3.0);
        assert_close(r.exact_p_value.unwrap(), 0.7, 1e-15);
        // m = n = 2, U at its centre 2: 2·P(U ≤ 2) = 2·4/6 is capped at 1.
        let r = mann_whitney_u(&[1.0, 4.0], &[2.0, 3.0]);
        assert_eq!(r.exact_p_value, Some(1.0));
        assert_eq!(r.z, 0.0);
        // m = 4, n = 1: U takes 0..4 once each; U = 1 → 2·2/5.
        assert_close(exact_mann_whitney_p(4, 1, 1), 0.8, 1e-15);
    }

    #[test]
    fn mann_whitney_exact_and_normal_agree_at_twenty() {
        let a: Vec<f64> = (0..20).map(f64::from).collect();
        let b: Vec<f64> = (0..20).map(|i| f64::from(i) + 6.5).collect();
        let r = mann_whitney_u(&a, &b);
        let exact = r.exact_p_value.unwrap();
        assert!(
            exact < 0.05 && (exact - r.p_value).abs() < 0.005,
            "{exact} vs {}",
            r.p_value
        );
        assert!(r.z < 0.0 && r.cliffs_delta < 0.0);
    }

    #[test]
    fn mann_whitney_all_tied_and_empty() {
        let r = mann_whitney_u(&[1.0, 1.0], &[1.0, 1.0, 1.0]);
        assert_eq!((r.u, r.z, r.p_value, r.cliffs_delta), (3.0, 0.0, 1.0, 0.0));
        let e = mann_whitney_u(&[], &[1.0]);
        assert!(e.u.is_nan() && e.z.is_nan() && e.p_value.is_nan() && e.cliffs_delta.is_nan());
        assert_eq!(e.exact_p_value, None);
        let json = serde_json::to_string(&e).unwrap();
        let back: MannWhitney = serde_json::from_str(&json).unwrap();
        assert!(back.rank_biserial.is_nan() && back.exact_p_value.is_none());
    }
}
