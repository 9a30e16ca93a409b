//! Cost of the optimizer itself: one `ask` + `tell` per generation with λ = 16
//! on a persistent optimizer (fitness = first coordinate, evaluation excluded).
//!
//! Full mode is timed over whole eigendecomposition cycles: each criterion
//! iteration runs `eigen_gap` generations and the time is divided by the gap,
//! so the reported time per generation is amortised over the O(n³) updates.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use ftnav_learn::cmaes::{Cmaes, CmaesOptions, Mode};

fn optimizer(mode: Mode, dim: usize) -> Cmaes {
    let opts = CmaesOptions {
        mode,
        population: Some(16),
        seed: 1,
        ..CmaesOptions::new(dim)
    };
    Cmaes::new(opts, &vec![0.0; dim]).expect("valid options")
}

fn generation(es: &mut Cmaes, fitness: &mut [f64]) {
    let n = es.dim();
    for (f, x) in fitness.iter_mut().zip(es.ask().chunks_exact(n)) {
        *f = x[0];
    }
    es.tell(black_box(fitness)).expect("finite fitness");
}

fn bench_mode(c: &mut Criterion, mode: Mode, dim: usize) {
    let mut es = optimizer(mode, dim);
    let mut fitness = vec![0.0; es.lambda()];
    let gap = es.eigen_gap();
    let name = format!("{mode:?}/n={dim}/lambda=16/eigen_gap={gap}").to_lowercase();
    let mut group = c.benchmark_group("cmaes");
    if mode == Mode::Full {
        // One iteration is a whole eigen cycle (seconds at n = 2,500): few, flat samples.
        group
            .sample_size(10)
            .sampling_mode(SamplingMode::Flat)
            .measurement_time(Duration::from_secs(if dim > 2_000 { 60 } else { 20 }));
    }
    group.bench_function(name, |b| {
        b.iter_custom(|iters| {
            let start = Instant::now();
            for _ in 0..iters * gap {
                generation(&mut es, &mut fitness);
            }
            start.elapsed() / gap as u32
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_mode(c, Mode::Separable, 1_122);
    bench_mode(c, Mode::Separable, 2_500);
    bench_mode(c, Mode::Full, 1_122);
    bench_mode(c, Mode::Full, 2_500);
}

criterion_group!(cmaes, benches);
criterion_main!(cmaes);
