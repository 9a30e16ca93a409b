//! The simulator's own speed, for the vector env's benchmark
//! (`python/benchmarks/vector_throughput.py`) to print beside it in the same run.

use crate::common::{arg_error, new_env};
use crate::faults::FaultChoice;
use crate::runner::{Runner, Settings, StepMode};
use ftnav_sim::env::SimConfig;
use ftnav_sim::workload::run_reference_episodes;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::time::Instant;

/// `ftnav bench`'s reference workload (full-length episodes of a fixed command, a fresh
/// maze each) on the calling thread, GIL released, for at least `seconds`: returns the
/// policy steps run and the wall-clock seconds they took.
#[pyfunction]
pub fn bench_reference(py: Python<'_>, seconds: f64) -> PyResult<(u64, f64)> {
    let mut env = new_env(SimConfig::default())?;
    py.detach(|| {
        run_reference_episodes(&mut env, 0xABCD, 0, 20, true)?;
        let t = Instant::now();
        let (mut steps, mut first) = (0u64, 0u64);
        while t.elapsed().as_secs_f64() < seconds {
            steps += run_reference_episodes(&mut env, 2019, first, 50, true)?.steps;
            first += 50;
        }
        Ok((steps, t.elapsed().as_secs_f64()))
    })
    .map_err(|e: ftnav_sim::env::EnvError| PyRuntimeError::new_err(e.to_string()))
}

/// The env steps (and their wall-clock seconds) of `num_envs` environments stepped as the vector env steps them
/// (next-step autoreset, fresh mazes) with uniform random actions drawn in Rust, on the
/// calling thread with no Python in the loop, over at least `seconds`: the same workload
/// as the benchmark's random actions without the interpreter.
#[pyfunction]
pub fn bench_random_batch(
    py: Python<'_>,
    num_envs: usize,
    seconds: f64,
    seed: u64,
) -> PyResult<(u64, f64)> {
    if num_envs == 0 {
        return Err(arg_error("num_envs", "must be at least 1"));
    }
    let cfg = SimConfig::default();
    let settings = Settings {
        kind: crate::common::ObsKind::Simple,
        mode: StepMode::Wheels,
        encoder_bound: crate::common::encoder_bound(&cfg),
        maze_seed: None,
    };
    let faults = FaultChoice::fixed("none")?;
    let proto = new_env(cfg)?;
    let mut runners: Vec<Runner> = (0..num_envs).map(|_| Runner::new(proto.clone())).collect();
    py.detach(|| {
        let mut state = seed | 1;
        let mut uniform = || {
            // xorshift64*: a fast stream of uniform numbers in [−1, 1).
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            let bits = state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
            bits as f64 / (1u64 << 52) as f64 - 1.0
        };
        let mut done = vec![false; num_envs];
        let mut obs = [0.0; 8];
        for (i, r) in runners.iter_mut().enumerate() {
            r.state.seeds = crate::runner::EpisodeSeeds::new(seed.wrapping_add(i as u64));
            r.reset(&settings, &faults, [0; 6])?;
        }
        let t = Instant::now();
        let mut steps = 0u64;
        while t.elapsed().as_secs_f64() < seconds {
            for _ in 0..8 {
                for i in 0..num_envs {
                    // As the vector env does: the next environment's state is prefetched
                    // while this one steps.
                    if let Some(next) = runners.get(i + 1) {
                        next.env.prefetch();
                    }
                    let (r, d) = (&mut runners[i], &mut done[i]);
                    let a = [uniform(), uniform()];
                    if *d {
                        r.reset(&settings, &faults, [0; 6])?;
                        *d = false;
                    } else {
                        *d = r.step(&settings, &a).done();
                    }
                    r.write_obs(&settings, &mut obs);
                }
                steps += num_envs as u64;
            }
        }
        std::hint::black_box(obs);
        Ok((steps, t.elapsed().as_secs_f64()))
    })
    .map_err(|e: ftnav_sim::env::EnvError| PyRuntimeError::new_err(e.to_string()))
}
