//! The robot's self-test in the environment: when it is due, what it moves, and what the
//! detector makes of it.

use ftnav_sim::detect::XiMode;
use ftnav_sim::env::{Env, ResetOptions, SimConfig};
use ftnav_sim::faults::FaultScenario;
use ftnav_sim::robot::WheelCommand;
use ftnav_sim::sensor::FRONT;
use ftnav_sim::{Pose, Segment, Vec2, World};
use std::f64::consts::FRAC_PI_2;
use std::sync::Arc;

/// A 3 m × 2 m box: every sensor hears a wall from its middle.
fn small_box() -> Arc<World> {
    let p = [
        Vec2::new(0.0, 0.0),
        Vec2::new(3.0, 0.0),
        Vec2::new(3.0, 2.0),
        Vec2::new(0.0, 2.0),
    ];
    Arc::new(World::new((0..4).map(|i| Segment::new(p[i], p[(i + 1) % 4])).collect()).unwrap())
}

fn env_in_box(cfg: SimConfig) -> Env {
    let mut env = Env::new(cfg).unwrap();
    env.set_world(small_box());
    env
}

fn start(env: &mut Env, seed: u64, theta: f64, faults: &str) {
    env.reset_with(&ResetOptions {
        seed,
        maze_seed: None,
        start: Some(Pose::new(1.4, 1.0, theta)),
        faults: FaultScenario::parse(faults).unwrap().spec,
    })
    .unwrap();
}

#[test]
fn a_self_test_is_due_every_period_steps_and_only_with_xi_detected() {
    let mut env = env_in_box(SimConfig::default());
    start(&mut env, 1, 0.0, "none");
    let mut due = Vec::new();
    for k in 1..=7u32 {
        env.step(WheelCommand::new(0, 0));
        due.push((k, env.self_test_due()));
        if env.self_test_due() {
            env.self_test();
            assert!(!env.self_test_due(), "one self-test per due step");
        }
    }
    let due: Vec<u32> = due.into_iter().filter(|d| d.1).map(|d| d.0).collect();
    assert_eq!(due, [3, 6]);
    let mut told = SimConfig::default();
    told.detection.xi = XiMode::Oracle;
    let mut env = env_in_box(told);
    start(&mut env, 1, 0.0, "none");
    for _ in 0..6 {
        env.step(WheelCommand::new(0, 0));
        assert!(!env.self_test_due());
    }
}

#[test]
fn a_self_test_turns_a_quarter_and_back_on_the_spot_and_takes_no_policy_step() {
    let mut cfg = SimConfig::default();
    cfg.robot.motion_noise.enabled = false;
    let mut env = env_in_box(cfg);
    start(&mut env, 3, 0.3, "none");
    let before = *env.state();
    let steps = env.steps();
    let s = env.self_test();
    let turned = s.turned.info.pose;
    let back = s.back.expect("no wall within reach").info.pose;
    let turn = (turned.theta - before.pose.theta).abs();
    assert!((turn - FRAC_PI_2).abs() < 0.01, "turned {turn} rad");
    assert!((back.theta - before.pose.theta).abs() < 0.01);
    assert!((back.position() - before.pose.position()).norm() < 1e-6);
    assert_eq!(env.steps(), steps);
    assert_eq!(s.turned.reward, 0.0);
}

/// Of `episodes` episodes standing in the box's middle with `faults`, how many end their
/// third self-test (after nine policy steps) with the front distrusted. (A turn the
/// compass measures more than 6° off a quarter is not compared; with the motion noise
/// about one turn in four is, so one self-test in two compares only half its pairs.)
fn front_distrusted(faults: &str, episodes: u64) -> u64 {
    let mut env = env_in_box(SimConfig::default());
    (0..episodes)
        .filter(|&e| {
            start(&mut env, 100 + e, 0.7 * e as f64, faults);
            let mut working = true;
            for _ in 0..9 {
                env.step(WheelCommand::new(0, 0));
                if env.self_test_due() {
                    working = env.self_test().last().observation.working[FRONT];
                }
            }
            !working
        })
        .count() as u64
}

#[test]
fn the_self_test_catches_a_front_that_reads_long_and_leaves_a_healthy_one() {
    // No reading of the front alone shows a constant bias: only the comparison does.
    let long = front_distrusted("bias:front=0.3", 40);
    assert!(long >= 34, "{long} of 40");
    assert_eq!(front_distrusted("none", 40), 0);
    // The front reading short is not distrusted (it is safe), nor are the sides for it.
    assert_eq!(front_distrusted("bias:front=-0.3", 40), 0);
}
