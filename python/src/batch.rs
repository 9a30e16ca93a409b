//! The batch's data: each environment's output of a step, the contiguous arrays handed
//! to numpy, the actions read from their bytes, and the memory check of a batch size.

use crate::common::arg_error;
use crate::runner::FT_OBS;
use ftnav_sim::sensor::N_SENSORS;
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::types::PyByteArray;

/// Values of one environment's step, gathered into the batch arrays afterwards.
#[derive(Clone, Copy, Debug)]
pub struct Out {
    /// The observation (its first `obs_size` values).
    pub obs: [f64; FT_OBS],
    /// The reward.
    pub reward: f64,
    /// Ended in a collision.
    pub terminated: bool,
    /// Reached the step limit.
    pub truncated: bool,
    /// The true pose (x, y, θ).
    pub pose: [f64; 3],
    /// Metres driven since the reset.
    pub distance: f64,
    /// Cells of the reward grid visited.
    pub coverage_cells: u32,
    /// ξ (right, front, left).
    pub working: [bool; N_SENSORS],
    /// Policy steps completed.
    pub step: u32,
    /// The episode's simulator seed.
    pub episode_seed: u64,
    /// The index of the episode's fault scenario.
    pub scenario: u32,
}

impl Default for Out {
    fn default() -> Self {
        Out {
            obs: [0.0; FT_OBS],
            reward: 0.0,
            terminated: false,
            truncated: false,
            pose: [0.0; 3],
            distance: 0.0,
            coverage_cells: 0,
            working: [false; N_SENSORS],
            step: 0,
            episode_seed: 0,
            scenario: 0,
        }
    }
}

/// The batch outputs of the last reset or step, one contiguous array per output.
#[derive(Default)]
pub struct Batch {
    /// N × D observations.
    pub obs: Vec<f64>,
    /// Rewards.
    pub reward: Vec<f64>,
    /// Collision flags (0 or 1).
    pub terminated: Vec<u8>,
    /// Step-limit flags (0 or 1).
    pub truncated: Vec<u8>,
    /// N × 3 poses.
    pub pose: Vec<f64>,
    /// Distances.
    pub distance: Vec<f64>,
    /// Visited reward cells.
    pub coverage_cells: Vec<f64>,
    /// Policy steps.
    pub step: Vec<f64>,
    /// N × 3 ξ flags (0 or 1).
    pub working: Vec<u8>,
    /// Episode seeds.
    pub episode_seed: Vec<u64>,
    /// Fault scenario indices.
    pub scenario: Vec<u32>,
}

impl Batch {
    /// Gathers every environment's output (the first `dim` observation values of each).
    pub fn gather<'a>(&mut self, outs: impl Iterator<Item = &'a Out>, dim: usize) {
        let b = self;
        for v in [&mut b.obs, &mut b.reward, &mut b.pose, &mut b.distance] {
            v.clear();
        }
        b.coverage_cells.clear();
        b.step.clear();
        b.terminated.clear();
        b.truncated.clear();
        b.working.clear();
        b.episode_seed.clear();
        b.scenario.clear();
        for o in outs {
            b.obs.extend_from_slice(&o.obs[..dim]);
            b.reward.push(o.reward);
            b.terminated.push(u8::from(o.terminated));
            b.truncated.push(u8::from(o.truncated));
            b.pose.extend_from_slice(&o.pose);
            b.distance.push(o.distance);
            b.coverage_cells.push(f64::from(o.coverage_cells));
            b.step.push(f64::from(o.step));
            b.working.extend(o.working.map(u8::from));
            b.episode_seed.push(o.episode_seed);
            b.scenario.push(o.scenario);
        }
    }
}

/// A bytearray holding `values` in native byte order (numpy wraps it without copying).
pub fn bytes_of<'py, T: Copy, const N: usize>(
    py: Python<'py>,
    values: &[T],
    to_bytes: impl Fn(T) -> [u8; N],
) -> PyResult<Bound<'py, PyByteArray>> {
    PyByteArray::new_with(py, values.len() * N, |buf| {
        for (chunk, v) in buf.chunks_exact_mut(N).zip(values) {
            chunk.copy_from_slice(&to_bytes(*v));
        }
        Ok(())
    })
}

/// Bytes one environment of the batch needs at most: its slot, and its own world, grids
/// and buffers (a fresh maze per episode), generously.
const ENV_BYTES: usize = 256 * 1024;

/// Refuses a batch that cannot be allocated (MemoryError naming `num_envs`) instead of
/// letting the allocation abort the interpreter.
pub fn check_size<T>(num_envs: usize) -> PyResult<Vec<T>> {
    let too_big = || {
        PyMemoryError::new_err(format!(
            "num_envs: {num_envs} environments need about {} MB, more than this machine has free",
            num_envs.saturating_mul(ENV_BYTES) / 1_000_000
        ))
    };
    let need = num_envs.checked_mul(ENV_BYTES).ok_or_else(too_big)?;
    if let Some(free) = available_memory() {
        if need > free {
            return Err(too_big());
        }
    }
    let mut slots = Vec::new();
    slots.try_reserve_exact(num_envs).map_err(|_| too_big())?;
    Ok(slots)
}

/// The memory available to new allocations (Linux `MemAvailable`), if known.
fn available_memory() -> Option<usize> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: usize = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

/// The actions of a batch from their bytes (N × A float64), checked; errors name `arg`.
pub fn action_values(bytes: &[u8], n: usize, a: usize, arg: &str) -> PyResult<Vec<f64>> {
    if bytes.len() != n * a * 8 {
        return Err(arg_error(
            arg,
            format!(
                "expected {n} × {a} float64 values ({} bytes), got {} bytes",
                n * a * 8,
                bytes.len()
            ),
        ));
    }
    let values: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|c| f64::from_ne_bytes(c.try_into().expect("8 bytes")))
        .collect();
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(arg_error(
            arg,
            format!(
                "wheel speeds must be finite numbers in [-1, 1]; env {} has {}",
                k / a,
                values[k]
            ),
        ));
    }
    Ok(values)
}

/// Wheel speeds in [−1, 1] (three perception moves) as motor units.
pub fn motor_units(values: &[f64]) -> [i32; 6] {
    let mut out = [0; 6];
    for (k, pair) in values.chunks_exact(2).enumerate() {
        let c = crate::common::command([pair[0], pair[1]]);
        out[2 * k] = c.left;
        out[2 * k + 1] = c.right;
    }
    out
}
