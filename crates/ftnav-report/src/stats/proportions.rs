//! Proportions: the Wilson interval of a rate and tests comparing two rates.

use super::common::{check_confidence, f64_or_nan};
use super::special::{normal_quantile, two_sided_normal_p};
use serde::Deserialize;
use serde::Serialize;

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
