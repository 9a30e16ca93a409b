//! The imitation start on its own: clones the scanning demonstrator into the
//! fault-tolerant network (the default settings of `ftnav train --start imitation`) and
//! evaluates the demonstrator and the clone, without any CMA-ES, on the held-out mazes of
//! `ftnav reproduce` in the seven masks.
//!
//! ```sh
//! cargo run --release -p ftnav-learn --example imitation_start -- [SEED]
//! ```

use ftnav_learn::eval::{config_for, evaluate, EvalProtocol, EvalWorld};
use ftnav_learn::imitation::{clone_demonstrator, ImitationConfig, ScanningDemonstrator};
use ftnav_learn::policy::fault_tolerant::FaultTolerantPolicy;
use ftnav_learn::policy::Policy;
use ftnav_sim::env::SimConfig;
use ftnav_sim::faults::{FaultScenario, WeightedScenario};
use std::sync::Arc;
use std::time::Instant;

fn report(name: &str, policy: &dyn Policy, sim: &SimConfig, worlds: &[EvalWorld]) {
    let protocol = EvalProtocol {
        trajectories: 0,
        ..EvalProtocol::default()
    };
    println!("{name} (survival / mean cells, 1000 episodes per mask):");
    for scenario in FaultScenario::paper_masks() {
        let r = evaluate(policy, &scenario, sim, &protocol, worlds, &|| {}).expect("evaluation");
        let n = r.episodes.len() as f64;
        let survived = r.episodes.iter().filter(|e| !e.collided).count() as f64;
        let cells: f64 = r.episodes.iter().map(|e| f64::from(e.coverage_cells)).sum();
        println!(
            "  {:>12}: {:5.1} % / {:.2}",
            scenario.name,
            100.0 * survived / n,
            cells / n
        );
    }
}

fn main() {
    let seed: u64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("SEED is a whole number"))
        .unwrap_or(1);
    let sim = SimConfig::default();
    let worlds: Vec<EvalWorld> = (2020..2030)
        .map(|seed| EvalWorld {
            seed,
            world: Arc::new(sim.world.build(&sim.maze, seed).expect("maze")),
        })
        .collect();
    let zero = FaultTolerantPolicy::new(vec![0.0; FaultTolerantPolicy::parameter_count()].into());
    let started = Instant::now();
    let cloned = clone_demonstrator(
        &ImitationConfig::default(),
        &WeightedScenario::uniform(FaultScenario::paper_masks()),
        &config_for(&zero, &sim),
        seed,
    )
    .expect("cloning");
    println!(
        "cloned in {:.1} s: {} samples, movement agreement {:.3}",
        started.elapsed().as_secs_f64(),
        cloned.samples,
        cloned.agreement
    );
    report(
        "demonstrator",
        &ScanningDemonstrator::default(),
        &sim,
        &worlds,
    );
    report(
        "clone",
        &FaultTolerantPolicy::new(cloned.weights.into()),
        &sim,
        &worlds,
    );
}
