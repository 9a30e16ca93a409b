//! Golden values: the shipped policies evaluated with fixed seeds in the test maze, checked
//! in exactly, so that an accidental change of behaviour (simulator, policies, evaluation
//! seeds, policy files) fails here loudly. A change that is meant must update these values
//! and say why in its commit.

use ftnav_learn::eval::{evaluate, EvalProtocol, EvalWorld};
use ftnav_learn::policy::file::PolicyFile;
use ftnav_sim::detect::XiMode;
use ftnav_sim::env::SimConfig;
use ftnav_sim::faults::Mask;
use std::path::Path;
use std::sync::Arc;

/// (episodes survived, total steps survived, bits of the summed distance) of a shipped
/// policy in 20 episodes of the test maze (seed 2019), evaluation seed 2019.
fn measure(name: &str, mask: Mask, xi: XiMode) -> (usize, u64, u64) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../policies")
        .join(format!("{name}.json"));
    let policy = PolicyFile::load(&path).unwrap().policy();
    let mut sim = SimConfig::default();
    sim.detection.xi = xi;
    let worlds = [EvalWorld {
        seed: 2019,
        world: Arc::new(sim.world.build(&sim.maze, 2019).unwrap()),
    }];
    let protocol = EvalProtocol {
        episodes: 20,
        trajectories: 0,
        ..EvalProtocol::default()
    };
    let r = evaluate(
        policy.as_ref(),
        &mask.scenario(),
        &sim,
        &protocol,
        &worlds,
        &|| {},
    )
    .unwrap();
    let survived = r.episodes.iter().filter(|e| !e.collided).count();
    let steps = r.episodes.iter().map(|e| u64::from(e.steps_survived)).sum();
    let distance: f64 = r.episodes.iter().map(|e| e.distance).sum();
    println!(
        "{name} {mask:?} {xi}: ({survived}, {steps}, {:#018x})",
        distance.to_bits()
    );
    (survived, steps, distance.to_bits())
}

#[test]
fn the_shipped_simple_policy_survives_as_it_did() {
    assert_eq!(
        measure("simple", Mask::None, XiMode::Oracle),
        GOLDEN_SIMPLE_NONE
    );
}

#[test]
fn the_shipped_fault_tolerant_policy_survives_the_dead_front_sensor_as_it_did() {
    // As it runs: the dead sensor found by the online detector, not told.
    assert_eq!(
        measure("fault-tolerant", Mask::Front, XiMode::Detected),
        GOLDEN_FT_FRONT
    );
}

/// `policies/simple.json` (the reactive clone, tuned), no faults: 16 of 20 survive, 1076
/// steps, 176.2 m in all.
const GOLDEN_SIMPLE_NONE: (usize, u64, u64) = (16, 1076, 0x406605738e305472);
/// `policies/fault-tolerant.json` (the imitation start, tuned with the detector, its
/// self-test and the wheel trim in the loop), front sensor dead and found by the detector:
/// 10 of 20 survive, 902 steps, 71.7 m.
const GOLDEN_FT_FRONT: (usize, u64, u64) = (10, 902, 0x4051eacab9dc5376);
