//! # ftnav-python
//!
//! The native module `ftnav._ftnav` of the Python package `ftnav`: the simulator of
//! `ftnav-sim` as one environment ([`sim::Sim`]) and as a batch stepped in parallel with the
//! GIL released ([`vector::VecSim`]), the policies of `ftnav-learn` ([`policy::PyPolicy`]),
//! and the evaluation protocol and trainer ([`run`]). The Gymnasium classes are written in
//! Python on top of these (`python/ftnav/`).
//!
//! Every bad argument raises `ValueError` with a message that starts with the argument's
//! name; nothing here panics on user input.
//!
//! PyO3's macros expand to unsafe FFI code; this crate is not a workspace member and does
//! not inherit the workspace's `unsafe_code = "forbid"`. Its own code has no `unsafe`.

use pyo3::prelude::*;

pub mod batch;
pub mod bench;
pub mod cli;
pub mod common;
pub mod faults;
pub mod policy;
pub mod run;
pub mod runner;
pub mod sim;
pub mod vector;

/// The module `ftnav._ftnav`.
#[pymodule]
fn _ftnav(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<sim::Sim>()?;
    m.add_class::<vector::VecSim>()?;
    m.add_class::<policy::PyPolicy>()?;
    m.add_function(wrap_pyfunction!(policy::load_policy, m)?)?;
    m.add_function(wrap_pyfunction!(policy::policy_from_weights, m)?)?;
    m.add_function(wrap_pyfunction!(run::evaluate_json, m)?)?;
    m.add_function(wrap_pyfunction!(run::train, m)?)?;
    m.add_function(wrap_pyfunction!(cli::run_cli, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench_reference, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench_random_batch, m)?)?;
    m.add_function(wrap_pyfunction!(common::derive_seed, m)?)?;
    m.add_function(wrap_pyfunction!(common::observation_fields, m)?)?;
    m.add_function(wrap_pyfunction!(faults::parse_fault, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MASK_NAMES", ftnav_sim::faults::MASK_NAMES.to_vec())?;
    m.add("MAX_COMMAND", ftnav_learn::policy::simple::MAX_COMMAND)?;
    Ok(())
}
