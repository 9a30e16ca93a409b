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
