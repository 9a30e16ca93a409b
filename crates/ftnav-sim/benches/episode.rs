//! Full-episode benchmarks: the reference workload of `ftnav bench` (60 steps of 4 s,
//! default fidelity, a fixed non-colliding command), in a fresh maze per episode (the
//! training workload) and in one fixed maze (the evaluation workload).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use ftnav_sim::workload::{reference_env, run_reference_episodes};
use ftnav_sim::world::maze::{Maze, MazeConfig};
use std::hint::black_box;

fn episodes(c: &mut Criterion) {
    let mut group = c.benchmark_group("episode");
    group.throughput(Throughput::Elements(1));
    let mut env = reference_env();
    let mut i = 0u64;
    group.bench_function("full_length_fresh_maze", |b| {
        b.iter(|| {
            i += 1;
            black_box(run_reference_episodes(&mut env, 7, i, 1, true).unwrap())
        })
    });
    let mut j = 0u64;
    group.bench_function("full_length_fixed_maze", |b| {
        b.iter(|| {
            j += 1;
            black_box(run_reference_episodes(&mut env, 7, j, 1, false).unwrap())
        })
    });
    group.finish();
}

fn maze_build(c: &mut Criterion) {
    let cfg = MazeConfig::default();
    let mut seed = 0u64;
    c.bench_function("maze/generate_and_build_world", |b| {
        b.iter(|| {
            seed += 1;
            black_box(Maze::generate(&cfg, seed).to_world())
        })
    });
}

criterion_group!(benches, episodes, maze_build);
criterion_main!(benches);
