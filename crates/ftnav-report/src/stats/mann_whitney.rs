//! The Mann–Whitney U test with its effect sizes, exact for small samples.

use super::common::{f64_or_nan, sorted_copy};
use super::special::two_sided_normal_p;
use serde::Deserialize;
use serde::Serialize;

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
pub(super) fn exact_mann_whitney_p(m: usize, n: usize, u_min: usize) -> f64 {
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
