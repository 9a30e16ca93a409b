//! The batch's data: each environment's output of a step, the one buffer of the batch's
//! arrays handed to numpy, the actions read from their bytes, and the memory check of a
//! batch size.

use crate::common::arg_error;
use crate::runner::FT_OBS;
use ftnav_sim::sensor::N_SENSORS;
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;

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

/// Bytes one environment takes in a packed batch of observations of `dim` values
/// ([`pack`]): eight 8-byte fields besides the observation, the scenario (4 bytes) and five
/// flags.
pub const fn packed_env_bytes(dim: usize) -> usize {
    8 * (dim + 8) + 4 + 5
}

/// Writes the outputs of a batch into one buffer of [`packed_env_bytes`] per environment,
/// array after array in native byte order: `obs` (N × dim float64), `reward`, `pose`
/// (N × 3), `distance`, `coverage_cells`, `step` (float64), `episode_seed` (uint64),
/// `scenario` (uint32), `terminated`, `truncated` and `working` (N × 3) (uint8). The
/// 8-byte arrays come first, so every array starts aligned to its type.
pub fn pack<'a>(buf: &mut [u8], outs: impl Iterator<Item = &'a Out> + Clone, dim: usize) {
    let mut at = 0;
    let mut put = |bytes: &[u8]| {
        buf[at..at + bytes.len()].copy_from_slice(bytes);
        at += bytes.len();
    };
    for o in outs.clone() {
        for v in &o.obs[..dim] {
            put(&v.to_ne_bytes());
        }
    }
    for o in outs.clone() {
        put(&o.reward.to_ne_bytes());
    }
    for o in outs.clone() {
        for v in o.pose {
            put(&v.to_ne_bytes());
        }
    }
    for o in outs.clone() {
        put(&o.distance.to_ne_bytes());
    }
    for o in outs.clone() {
        put(&f64::from(o.coverage_cells).to_ne_bytes());
    }
    for o in outs.clone() {
        put(&f64::from(o.step).to_ne_bytes());
    }
    for o in outs.clone() {
        put(&o.episode_seed.to_ne_bytes());
    }
    for o in outs.clone() {
        put(&o.scenario.to_ne_bytes());
    }
    for o in outs.clone() {
        put(&[u8::from(o.terminated)]);
    }
    for o in outs.clone() {
        put(&[u8::from(o.truncated)]);
    }
    for o in outs {
        put(&o.working.map(u8::from));
    }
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
    let mut values = Vec::new();
    read_actions(bytes, n, a, arg, &mut values)?;
    Ok(values)
}

/// [`action_values`] into `values` (its allocation reused from step to step).
pub fn read_actions(
    bytes: &[u8],
    n: usize,
    a: usize,
    arg: &str,
    values: &mut Vec<f64>,
) -> PyResult<()> {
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
    values.clear();
    values.extend(
        bytes
            .chunks_exact(8)
            .map(|c| f64::from_ne_bytes(c.try_into().expect("8 bytes"))),
    );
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
    Ok(())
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
