//! Convergence on standard test functions, resume bit-exactness and API contracts.

use super::*;

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// Axis-parallel ellipsoid with condition number 1e6.
fn ellipsoid(x: &[f64]) -> f64 {
    let n = x.len();
    x.iter()
        .enumerate()
        .map(|(i, v)| 1e6f64.powf(i as f64 / (n - 1) as f64) * v * v)
        .sum()
}

fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

/// Runs until `target` or a stop; returns (evaluations, best fitness).
fn run(
    f: fn(&[f64]) -> f64,
    mode: Mode,
    x0: &[f64],
    sigma0: f64,
    seed: u64,
    target: f64,
) -> (u64, f64) {
    let opts = CmaesOptions {
        mode,
        sigma0,
        seed,
        target_fitness: Some(target),
        max_evaluations: Some(100_000),
        ..CmaesOptions::new(x0.len())
    };
    let mut es = Cmaes::new(opts, x0).unwrap();
    let n = es.dim();
    let mut fitness = vec![0.0; es.lambda()];
    while es.termination().is_none() {
        for (fi, x) in fitness.iter_mut().zip(es.ask().chunks_exact(n)) {
            *fi = f(x);
        }
        es.tell(&fitness).unwrap();
    }
    (es.evaluations(), es.best().unwrap().1)
}

fn median(mut v: Vec<u64>) -> u64 {
    v.sort_unstable();
    v[v.len() / 2]
}

/// Median evaluations to `target` over 11 seeds; asserts each run reached it
/// unless `allow_fail` runs may fail (local optima).
fn median_evals(
    f: fn(&[f64]) -> f64,
    mode: Mode,
    x0: &[f64],
    sigma0: f64,
    allow_fail: usize,
) -> u64 {
    let target = 1e-10;
    let mut evals = Vec::new();
    let mut failed = 0;
    for seed in 0..11 {
        let (e, best) = run(f, mode, x0, sigma0, seed, target);
        if best <= target {
            evals.push(e);
        } else {
            failed += 1;
        }
    }
    assert!(failed <= allow_fail, "{failed} of 11 runs missed {target}");
    let m = median(evals.clone());
    eprintln!("{mode:?}: median {m} evaluations, all {evals:?}");
    m
}

// Reference medians of evaluations to 1e-10 over 11 seeds, measured with pycma 4.6.0
// on the same set-ups (default λ = 10, `CMA_active=False` to match our positive weights):
// sphere from 1 with σ0 = 0.5: 1,660; ellipsoid (condition 1e6) from 1 with σ0 = 0.5: 5,860;
// Rosenbrock from 0 with σ0 = 0.5: 6,310 (5,360 with active CMA);
// `CMA_diagonal=True`: sphere 1,440, ellipsoid 3,230.
// We require at most 1.2× each (the runs are deterministic, so this cannot flake).
const PYCMA_SPHERE: f64 = 1_660.0;
const PYCMA_ELLIPSOID: f64 = 5_860.0;
const PYCMA_ROSENBROCK: f64 = 6_310.0;
const PYCMA_SEP_SPHERE: f64 = 1_440.0;
const PYCMA_SEP_ELLIPSOID: f64 = 3_230.0;

fn assert_within(median: u64, reference: f64) {
    assert!(
        median as f64 <= 1.2 * reference,
        "median {median} evaluations vs pycma {reference}"
    );
}

#[test]
fn full_sphere_converges_like_pycma() {
    let m = median_evals(sphere, Mode::Full, &[1.0; 10], 0.5, 0);
    assert_within(m, PYCMA_SPHERE);
}

#[test]
fn full_ellipsoid_converges_like_pycma() {
    let m = median_evals(ellipsoid, Mode::Full, &[1.0; 10], 0.5, 0);
    assert_within(m, PYCMA_ELLIPSOID);
}

#[test]
fn full_rosenbrock_converges_like_pycma() {
    // Rosenbrock has a local optimum for n ≥ 4; allow 2 of 11 runs to end there.
    let m = median_evals(rosenbrock, Mode::Full, &[0.0; 10], 0.5, 2);
    assert_within(m, PYCMA_ROSENBROCK);
}

#[test]
fn separable_solves_separable_problems_as_fast_as_full() {
    let sep_sphere = median_evals(sphere, Mode::Separable, &[1.0; 10], 0.5, 0);
    let sep_elli = median_evals(ellipsoid, Mode::Separable, &[1.0; 10], 0.5, 0);
    let full_elli = median_evals(ellipsoid, Mode::Full, &[1.0; 10], 0.5, 0);
    assert_within(sep_sphere, PYCMA_SEP_SPHERE);
    assert_within(sep_elli, PYCMA_SEP_ELLIPSOID);
    // The diagonal learns an axis-parallel ellipsoid faster than a full matrix.
    assert!(sep_elli < full_elli, "{sep_elli} vs {full_elli}");
}

fn drive(es: &mut Cmaes, generations: usize) {
    let n = es.dim();
    let mut fitness = vec![0.0; es.lambda()];
    for _ in 0..generations {
        for (fi, x) in fitness.iter_mut().zip(es.ask().chunks_exact(n)) {
            *fi = rosenbrock(x);
        }
        es.tell(&fitness).unwrap();
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn assert_resume_is_bit_exact(mode: Mode, k: usize) {
    assert_resume_is_bit_exact_with(mode, k, None);
}

fn assert_resume_is_bit_exact_with(mode: Mode, k: usize, initial_stds: Option<Vec<f64>>) {
    let opts = CmaesOptions {
        mode,
        seed: 11,
        population: Some(16),
        eigen_gap: Some(3),
        initial_stds,
        ..CmaesOptions::new(12)
    };
    let mut straight = Cmaes::new(opts.clone(), &[0.0; 12]).unwrap();
    drive(&mut straight, 2 * k);

    let mut first = Cmaes::new(opts, &[0.0; 12]).unwrap();
    drive(&mut first, k);
    let json = serde_json::to_string(&first).unwrap();
    drop(first);
    let mut resumed: Cmaes = serde_json::from_str(&json).unwrap();
    drive(&mut resumed, k);

    assert_eq!(bits(resumed.mean()), bits(straight.mean()));
    assert_eq!(resumed.sigma().to_bits(), straight.sigma().to_bits());
    let (bx, bf) = straight.best().unwrap();
    let (rx, rf) = resumed.best().unwrap();
    assert_eq!((bits(rx), rf.to_bits()), (bits(bx), bf.to_bits()));
    assert_eq!(resumed.evaluations(), straight.evaluations());
    // Next populations agree too, and so does the whole serialized state.
    assert_eq!(bits(resumed.ask()), bits(straight.ask()));
    assert_eq!(
        serde_json::to_string(&resumed).unwrap(),
        serde_json::to_string(&straight).unwrap()
    );
}

#[test]
fn separable_resume_is_bit_exact() {
    assert_resume_is_bit_exact(Mode::Separable, 40);
}

#[test]
fn full_resume_is_bit_exact() {
    // k = 40 is not a multiple of the eigen gap 3: resume falls mid-cycle.
    assert_resume_is_bit_exact(Mode::Full, 40);
}

#[test]
fn resume_with_initial_stds_is_bit_exact() {
    let stds: Vec<f64> = (1..=12).map(|i| 0.25 * i as f64).collect();
    assert_resume_is_bit_exact_with(Mode::Separable, 25, Some(stds.clone()));
    assert_resume_is_bit_exact_with(Mode::Full, 25, Some(stds));
}

#[test]
fn initial_stds_spread_the_first_population_per_coordinate() {
    let stds = [0.5, 1.0, 20.0];
    let lambda = 4000;
    let mut firsts = Vec::new();
    for mode in [Mode::Separable, Mode::Full] {
        let opts = CmaesOptions {
            mode,
            seed: 5,
            sigma0: 0.1,
            population: Some(lambda),
            initial_stds: Some(stds.to_vec()),
            ..CmaesOptions::new(3)
        };
        let mut es = Cmaes::new(opts, &[1.0, 2.0, 3.0]).unwrap();
        let pop = es.ask().to_vec();
        for (i, (&s, m)) in stds.iter().zip([1.0, 2.0, 3.0]).enumerate() {
            let var = pop.chunks_exact(3).map(|x| (x[i] - m).powi(2)).sum::<f64>() / lambda as f64;
            let ratio = var.sqrt() / (0.1 * s);
            // The standard error of a standard deviation from 4000 draws is about 1.1 %.
            assert!((ratio - 1.0).abs() < 0.05, "coordinate {i}: ratio {ratio}");
        }
        firsts.push(pop);
    }
    // C = diag(s²) has B = I, so both modes draw the same first population.
    assert_eq!(bits(&firsts[0]), bits(&firsts[1]));
}

#[test]
fn initial_stds_are_validated() {
    for bad in [
        vec![1.0, 1.0],
        vec![1.0, 0.0, 1.0],
        vec![1.0, f64::NAN, 1.0],
    ] {
        let opts = CmaesOptions {
            initial_stds: Some(bad),
            ..CmaesOptions::new(3)
        };
        match Cmaes::new(opts, &[0.0; 3]) {
            Err(CmaesError::InvalidOption { field, .. }) => assert_eq!(field, "initial_stds"),
            other => panic!("expected an invalid initial_stds, got {other:?}"),
        }
    }
}

fn mirrored(mode: Mode, lambda: usize) -> Cmaes {
    let opts = CmaesOptions {
        mode,
        seed: 3,
        sigma0: 0.5,
        population: Some(lambda),
        mirrored: true,
        ..CmaesOptions::new(6)
    };
    Cmaes::new(opts, &[1.0; 6]).unwrap()
}

#[test]
fn mirrored_candidates_come_in_opposite_pairs() {
    for mode in [Mode::Separable, Mode::Full] {
        let mut es = mirrored(mode, 8);
        drive(&mut es, 5);
        let m = es.mean().to_vec();
        let pop = es.ask().to_vec();
        for pair in pop.chunks_exact(12) {
            for i in 0..6 {
                let (a, b) = (pair[i] - m[i], pair[6 + i] - m[i]);
                assert!((a + b).abs() <= 1e-12 * a.abs().max(1.0), "{a} vs {b}");
            }
        }
    }
}

#[test]
fn pairwise_selection_ranks_every_pair_winner_first() {
    let mut es = mirrored(Mode::Separable, 8);
    es.ask();
    // Pair 0 holds the two best values; pair 3 the two worst.
    let fitness = [1.0, 2.0, 6.0, 5.0, 4.0, 3.0, 8.0, 7.0];
    es.tell(&fitness).unwrap();
    // Winners 0, 5, 3, 7 in fitness order, then the losers 1, 4, 2, 6.
    assert_eq!(es.work.order, vec![0, 5, 3, 7, 1, 4, 2, 6]);
    assert_eq!(es.best().unwrap().1, 1.0);
}

#[test]
fn mirrored_sampling_converges_and_needs_an_even_population() {
    for mode in [Mode::Separable, Mode::Full] {
        let opts = CmaesOptions {
            mode,
            seed: 9,
            sigma0: 0.5,
            population: Some(10),
            mirrored: true,
            target_fitness: Some(1e-10),
            max_evaluations: Some(20_000),
            ..CmaesOptions::new(10)
        };
        let mut es = Cmaes::new(opts, &[1.0; 10]).unwrap();
        let mut fitness = vec![0.0; 10];
        while es.termination().is_none() {
            for (f, x) in fitness.iter_mut().zip(es.ask().chunks_exact(10)) {
                *f = sphere(x);
            }
            es.tell(&fitness).unwrap();
        }
        assert_eq!(
            es.termination(),
            Some(Termination::TargetFitness),
            "{mode:?}"
        );
    }
    let odd = CmaesOptions {
        population: Some(7),
        mirrored: true,
        ..CmaesOptions::new(4)
    };
    match Cmaes::new(odd, &[0.0; 4]) {
        Err(CmaesError::InvalidOption { field, .. }) => assert_eq!(field, "population"),
        other => panic!("expected an invalid population, got {other:?}"),
    }
}

#[test]
fn same_seed_same_run_other_seed_other_run() {
    let a = run(rosenbrock, Mode::Full, &[0.0; 5], 0.5, 1, 1e-10);
    let b = run(rosenbrock, Mode::Full, &[0.0; 5], 0.5, 1, 1e-10);
    let c = run(rosenbrock, Mode::Full, &[0.0; 5], 0.5, 2, 1e-10);
    assert_eq!((a.0, a.1.to_bits()), (b.0, b.1.to_bits()));
    assert_ne!((a.0, a.1.to_bits()), (c.0, c.1.to_bits()));
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let in_pool = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let opts = CmaesOptions {
                mode: Mode::Full,
                seed: 5,
                ..CmaesOptions::new(40)
            };
            let mut es = Cmaes::new(opts, &[0.1; 40]).unwrap();
            drive(&mut es, 30);
            serde_json::to_string(&es).unwrap()
        })
    };
    assert_eq!(in_pool(1), in_pool(4));
}

#[test]
fn ask_is_idempotent_until_tell() {
    let mut es = Cmaes::new(CmaesOptions::new(3), &[0.0; 3]).unwrap();
    assert_eq!(es.population(), None);
    let first = es.ask().to_vec();
    assert_eq!(es.ask(), first.as_slice());
    assert_eq!(es.candidate(1), Some(&first[3..6]));
    assert_eq!(es.candidate(es.lambda()), None);
    assert_eq!(first.len(), 3 * es.lambda());
}

#[test]
fn tell_validates_its_input() {
    let mut es = Cmaes::new(CmaesOptions::new(3), &[0.0; 3]).unwrap();
    let lambda = es.lambda();
    assert_eq!(es.tell(&vec![0.0; lambda]), Err(CmaesError::TellWithoutAsk));
    es.ask();
    assert!(matches!(
        es.tell(&[0.0]),
        Err(CmaesError::LengthMismatch {
            what: "fitness",
            ..
        })
    ));
    let mut f = vec![0.0; lambda];
    f[2] = f64::NAN;
    assert!(matches!(
        es.tell(&f),
        Err(CmaesError::NonFiniteFitness { index: 2, .. })
    ));
    // Still pending after a rejected tell.
    assert!(es.tell(&vec![1.0; lambda]).is_ok());
    assert_eq!(es.generation(), 1);
}

#[test]
fn new_validates_x0() {
    let err = Cmaes::new(CmaesOptions::new(3), &[0.0; 2]).unwrap_err();
    assert!(matches!(
        err,
        CmaesError::LengthMismatch {
            what: "x0",
            expected: 3,
            got: 2
        }
    ));
    let err = Cmaes::new(CmaesOptions::new(2), &[0.0, f64::INFINITY]).unwrap_err();
    assert!(matches!(err, CmaesError::NonFiniteX0 { index: 1, .. }));
    let err = Cmaes::new(
        CmaesOptions {
            sigma0: -1.0,
            ..CmaesOptions::new(2)
        },
        &[0.0; 2],
    )
    .unwrap_err();
    assert!(err.to_string().contains("sigma0"), "{err}");
}

#[test]
fn minimises_not_maximises() {
    // f = x0: the mean must move towards −∞.
    let mut es = Cmaes::new(
        CmaesOptions {
            sigma0: 1.0,
            ..CmaesOptions::new(4)
        },
        &[0.0; 4],
    )
    .unwrap();
    let mut fitness = vec![0.0; es.lambda()];
    for _ in 0..20 {
        for (fi, x) in fitness.iter_mut().zip(es.ask().chunks_exact(4)) {
            *fi = x[0];
        }
        es.tell(&fitness).unwrap();
    }
    assert!(es.mean()[0] < -5.0, "{}", es.mean()[0]);
    assert!(es.best().unwrap().1 < -5.0);
}

#[test]
fn fine_tune_starts_from_best_with_new_sigma() {
    let mut es = Cmaes::new(
        CmaesOptions {
            sigma0: 0.5,
            ..CmaesOptions::new(5)
        },
        &[0.0; 5],
    )
    .unwrap();
    drive(&mut es, 30);
    let best = es.best().unwrap().0.to_vec();
    let tuned = es.fine_tune(0.01, 99).unwrap();
    assert_eq!(tuned.mean(), best.as_slice());
    assert_eq!(tuned.sigma(), 0.01);
    assert_eq!(tuned.generation(), 0);
    assert_eq!(tuned.options().seed, 99);
    assert!(es.fine_tune(0.0, 1).is_err());
}

#[test]
fn termination_criteria_fire() {
    // max_generations.
    let opts = CmaesOptions {
        max_generations: Some(3),
        ..CmaesOptions::new(3)
    };
    let mut es = Cmaes::new(opts, &[1.0; 3]).unwrap();
    drive(&mut es, 3);
    assert_eq!(es.termination(), Some(Termination::MaxGenerations));
    // A flat function stops on tol_fun once the history is full.
    let mut es = Cmaes::new(CmaesOptions::new(3), &[1.0; 3]).unwrap();
    let lambda = es.lambda();
    let mut g = 0;
    while es.termination().is_none() {
        es.ask();
        es.tell(&vec![1.0; lambda]).unwrap();
        g += 1;
    }
    assert_eq!(es.termination(), Some(Termination::TolFun));
    assert_eq!(g, 10 + (30 * 3usize).div_ceil(lambda) as u64);
    // Sphere without target stops on tol_x or tol_fun.
    let opts = CmaesOptions {
        mode: Mode::Full,
        sigma0: 0.5,
        ..CmaesOptions::new(4)
    };
    let mut es = Cmaes::new(opts, &[1.0; 4]).unwrap();
    let mut fitness = vec![0.0; es.lambda()];
    while es.termination().is_none() && es.generation() < 10_000 {
        for (fi, x) in fitness.iter_mut().zip(es.ask().chunks_exact(4)) {
            *fi = sphere(x);
        }
        es.tell(&fitness).unwrap();
    }
    assert!(
        matches!(
            es.termination(),
            Some(Termination::TolFun | Termination::TolX)
        ),
        "{:?}",
        es.termination()
    );
}

#[test]
fn ill_conditioning_is_detected() {
    // Scaling one coordinate by 1e9 drives the condition number past 1e14.
    let opts = CmaesOptions {
        mode: Mode::Separable,
        sigma0: 1.0,
        tol_fun: 0.0,
        tol_x: 0.0,
        ..CmaesOptions::new(3)
    };
    let mut es = Cmaes::new(opts, &[1.0; 3]).unwrap();
    let mut fitness = vec![0.0; es.lambda()];
    while es.termination().is_none() && es.generation() < 20_000 {
        for (fi, x) in fitness.iter_mut().zip(es.ask().chunks_exact(3)) {
            *fi = 1e18 * x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
        }
        es.tell(&fitness).unwrap();
    }
    assert_eq!(es.termination(), Some(Termination::ConditionCov));
    assert!(es.axis_ratio() > 1e7);
}

mod invariance {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]

        /// CMA-ES only uses the ranking: any strictly increasing transform of
        /// the fitness gives a bit-identical run.
        #[test]
        fn strictly_monotone_transform_gives_the_same_run(
            seed in 0u64..1_000,
            full in any::<bool>(),
            exponent in -20i32..20,
        ) {
            let mode = if full { Mode::Full } else { Mode::Separable };
            let opts = CmaesOptions { mode, seed, ..CmaesOptions::new(6) };
            let mut a = Cmaes::new(opts.clone(), &[0.3; 6]).unwrap();
            let mut b = Cmaes::new(opts, &[0.3; 6]).unwrap();
            let lambda = a.lambda();
            for _ in 0..15 {
                let fa: Vec<f64> = a.ask().chunks_exact(6).map(rosenbrock).collect();
                let fb: Vec<f64> = b
                    .ask()
                    .chunks_exact(6)
                    .map(|x| -1.0 / (rosenbrock(x).powi(3) * 2f64.powi(exponent)))
                    .collect();
                prop_assert_eq!(fa.len(), lambda);
                a.tell(&fa).unwrap();
                b.tell(&fb).unwrap();
            }
            prop_assert_eq!(bits(a.mean()), bits(b.mean()));
            prop_assert_eq!(a.sigma().to_bits(), b.sigma().to_bits());
        }
    }
}
