//! The C99 target: `ftnav_policy.h` and `ftnav_policy.c`, generated from a policy file.
//!
//! The generated code computes exactly what [`SimplePolicy`] and [`FaultTolerantPolicy`]
//! compute, in `float` instead of `double`: the same inputs (o = range / max range, ∇o
//! since the previous reading, wheel speeds / 50, ξ, sin θ and cos θ), the same dense
//! layers (weights row-major `out × in`, products summed in input order, then the bias;
//! tanh on hidden layers), `round(clamp(50 · y, −50, 50))` with halves away from zero, and
//! the first of equal movement scores. The fault-tolerant policy becomes a state machine
//! of four calls per 7 s policy step (see the generated header).
//!
//! [`SimplePolicy`]: ftnav_learn::policy::simple::SimplePolicy
//! [`FaultTolerantPolicy`]: ftnav_learn::policy::fault_tolerant::FaultTolerantPolicy
//!
//! | file | what it holds |
//! |---|---|
//! | `mod.rs` | the layers of each architecture, the provenance comment, weight arrays, [`header`] and [`source`] |
//! | `header.rs` | the text of `ftnav_policy.h` |
//! | `common.rs` | the C helpers both architectures share (dense layers, rounding, the tanh table) |
//! | `detector.rs` | the online fault detector of `ftnav_sim::detect` in C (both architectures) |
//! | `trim.rs` | the wheel trim of `ftnav_sim::robot::trim` in C (both architectures) |
//! | `simple.rs` | the simple policy's `ftnav_step` |
//! | `fault_tolerant.rs` | the folded fusion layer and the fault-tolerant policy's state machine |

mod common;
mod detector;
mod fault_tolerant;
mod header;
mod layers;
mod simple;
mod trim;

use crate::policy::PolicySummary;
use fault_tolerant::{fault_tolerant_step, fusion_arrays};
use ftnav_learn::policy::file::Architecture;
use layers::{comment_margins, layer_arrays, networks, provenance};
pub use layers::{HEADER_NAME, SOURCE_NAME};
use simple::simple_step;

/// The generated header.
pub fn header(p: &PolicySummary) -> String {
    comment_margins(&header::header_text(p))
}

/// The generated source.
pub fn source(p: &PolicySummary) -> String {
    let mut s = comment_margins(&provenance(p, SOURCE_NAME));
    s.push('\n');
    let nets = networks(p.architecture);
    let widest_input = nets.iter().flatten().map(|l| l.inputs).max().unwrap_or(1);
    s.push_str(&common::helpers(widest_input));
    s.push('\n');
    for (n, net) in nets.iter().enumerate() {
        for (l, layer) in net.iter().enumerate() {
            if p.architecture == Architecture::FaultTolerant && n == 0 && l == 0 {
                fusion_arrays(&mut s, layer, &p.weights);
            } else {
                layer_arrays(&mut s, layer, &p.weights);
                s.push('\n');
            }
        }
    }
    match p.architecture {
        Architecture::Simple => simple_step(&mut s, &nets),
        Architecture::FaultTolerant => fault_tolerant_step(&mut s, &nets),
    }
    s.push_str(detector::SOURCE);
    s.push_str(trim::SOURCE);
    s
}

#[cfg(test)]
mod tests;
