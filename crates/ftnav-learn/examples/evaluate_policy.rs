//! Evaluates the shipped simple policy and the Braitenberg baseline with the paper's
//! protocol (here 20 episodes) in the test maze, healthy and with the front sensor dead.
//!
//! `cargo run --release --example evaluate_policy -p ftnav-learn`

use ftnav_learn::eval::{evaluate, EvalProtocol, EvalWorld};
use ftnav_learn::policy::file::PolicyFile;
use ftnav_learn::policy::{BuiltIn, Policy};
use ftnav_sim::env::SimConfig;
use ftnav_sim::faults::Mask;
use std::path::Path;
use std::sync::Arc;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../policies/simple.json");
    let policies: Vec<Box<dyn Policy>> = vec![
        PolicyFile::load(&shipped)?.policy(),
        BuiltIn::Braitenberg.policy(),
    ];
    let sim = SimConfig::default();
    let worlds = [EvalWorld {
        seed: 2019,
        world: Arc::new(sim.world.build(&sim.maze, 2019)?),
    }];
    let protocol = EvalProtocol {
        episodes: 20,
        ..EvalProtocol::default()
    };
    for policy in &policies {
        for mask in [Mask::None, Mask::Front] {
            let r = evaluate(
                policy.as_ref(),
                &mask.scenario(),
                &sim,
                &protocol,
                &worlds,
                &|| {},
            )?;
            let survived = r.episodes.iter().filter(|e| !e.collided).count();
            let distance: f64 = r.episodes.iter().map(|e| e.distance).sum();
            println!(
                "{:<12} {:<6} {survived:2}/{} survive, mean distance {:.2} m",
                policy.name(),
                mask.name(),
                r.episodes.len(),
                distance / r.episodes.len() as f64
            );
        }
    }
    Ok(())
}
