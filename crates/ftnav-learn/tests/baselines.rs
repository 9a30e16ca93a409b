//! The two hand-written baselines in the paper's test maze: the Braitenberg vehicle
//! collides (it does not avoid frontal walls, by design) and the reactive controller
//! survives at nearly full speed, with the default sensor noise.

use ftnav_learn::eval::{evaluate, EpisodeRecord, EvalProtocol, EvalWorld};
use ftnav_learn::policy::braitenberg::Braitenberg;
use ftnav_learn::policy::reactive::{Reactive, ReactiveParams};
use ftnav_learn::policy::Policy;
use ftnav_sim::env::SimConfig;
use ftnav_sim::faults::FaultScenario;
use std::sync::Arc;

fn run(policy: &dyn Policy, fault: &str) -> Vec<EpisodeRecord> {
    let sim = SimConfig::default();
    let world = sim.world.build(&sim.maze, 2019).unwrap();
    let worlds = [EvalWorld {
        seed: 2019,
        world: Arc::new(world),
    }];
    let protocol = EvalProtocol {
        episodes: 100,
        seed: 1,
        trajectories: 0,
        max_steps: None,
    };
    let scenario = FaultScenario::parse(fault).unwrap();
    evaluate(policy, &scenario, &sim, &protocol, &worlds, &|| {})
        .unwrap()
        .episodes
}

fn survival(eps: &[EpisodeRecord]) -> f64 {
    eps.iter().filter(|e| !e.collided).count() as f64 / eps.len() as f64
}

fn median_distance(eps: &[EpisodeRecord]) -> f64 {
    let mut d: Vec<f64> = eps.iter().map(|e| e.distance).collect();
    d.sort_by(f64::total_cmp);
    0.5 * (d[d.len() / 2 - 1] + d[d.len() / 2])
}

#[test]
fn the_reactive_controller_survives_at_nearly_full_speed() {
    let eps = run(&Reactive::default(), "none");
    // Measured: 91 % and 10.05 m; full speed for the whole episode is 11.5 m.
    assert!(survival(&eps) >= 0.8, "survival {}", survival(&eps));
    assert!(
        median_distance(&eps) >= 9.0,
        "median distance {}",
        median_distance(&eps)
    );
}

#[test]
fn the_echo_filter_raises_survival_at_full_speed() {
    let unfiltered = Reactive {
        params: ReactiveParams {
            echo_jump: 0.0,
            ..ReactiveParams::default()
        },
    };
    let with = survival(&run(&Reactive::default(), "none"));
    let without = survival(&run(&unfiltered, "none"));
    assert!(with > without, "filtered {with} vs unfiltered {without}");
}

#[test]
fn neither_baseline_survives_a_dead_front_sensor_and_braitenberg_collides_anyway() {
    assert_eq!(survival(&run(&Reactive::default(), "front")), 0.0);
    assert!(survival(&run(&Braitenberg::default(), "none")) < 0.2);
}

#[test]
fn the_whole_protocol_runs_every_pair_in_order_and_matches_single_evaluations() {
    use ftnav_learn::eval::evaluate_all;
    let sim = SimConfig::default();
    let worlds: Vec<EvalWorld> = [2019, 2020]
        .map(|seed| EvalWorld {
            seed,
            world: Arc::new(sim.world.build(&sim.maze, seed).unwrap()),
        })
        .to_vec();
    let protocol = EvalProtocol {
        episodes: 3,
        seed: 1,
        trajectories: 0,
        max_steps: Some(5),
    };
    let policies: Vec<Box<dyn Policy>> = vec![
        Box::new(Braitenberg::default()),
        Box::new(Reactive::default()),
    ];
    let scenarios = [
        FaultScenario::healthy(),
        FaultScenario::parse("front").unwrap(),
    ];
    let mut pairs = Vec::new();
    let (test, held) = evaluate_all(
        &policies,
        &scenarios,
        &sim,
        &protocol,
        &worlds,
        &mut |p, s| pairs.push(format!("{}/{}", p.name(), s.name)),
        &|| {},
    )
    .unwrap();
    assert_eq!(pairs.len(), 4);
    assert_eq!((test.len(), held.len()), (4, 4));
    for (k, (r, h)) in test.iter().zip(&held).enumerate() {
        let (p, s) = (&policies[k / 2], &scenarios[k % 2]);
        assert_eq!(pairs[k], format!("{}/{}", p.name(), s.name));
        let alone = evaluate(p.as_ref(), s, &sim, &protocol, &worlds[..1], &|| {}).unwrap();
        assert_eq!(r.episodes, alone.episodes);
        assert_eq!(h.episodes.len(), 3);
    }
    let (_, none) = evaluate_all(
        &policies,
        &scenarios,
        &sim,
        &protocol,
        &worlds[..1],
        &mut |_, _| {},
        &|| {},
    )
    .unwrap();
    assert!(none.is_empty());
}
