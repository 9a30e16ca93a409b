//! Golden values: fixed-seed results checked in bit for bit, so that any change of the
//! simulator's behaviour (physics, noise streams, sensors, faults, maze generation) fails
//! here loudly. A change that is meant must update these values and say why in its
//! commit.

use ftnav_sim::env::ResetOptions;
use ftnav_sim::faults::FaultSpec;
use ftnav_sim::workload::{reference_env, REFERENCE_COMMAND};

/// The reference episode of `ftnav bench` (seed 7, episode 0, its own maze).
#[test]
fn the_reference_episode_ends_at_the_same_pose_bit_for_bit() {
    let mut env = reference_env();
    let opts = ResetOptions::from_seed(ftnav_sim::rng::derive_seed(7, &[0]));
    let s = env.rollout(&opts, |_| REFERENCE_COMMAND).unwrap();
    let p = env.state().pose;
    let got = [p.x.to_bits(), p.y.to_bits(), p.theta.to_bits()];
    assert_eq!((s.steps_survived, s.collided), (60, false));
    assert_eq!(got, GOLDEN_POSE);
    assert_eq!(s.distance.to_bits(), GOLDEN_DISTANCE);
    assert_eq!(s.episode_return.to_bits(), GOLDEN_RETURN);
}

/// A faulty episode in the test maze (ξ detected, so the wheel trim runs): the front sensor
/// dead and the left motor weak, both from step 10, under a rule that turns away from walls ahead (until the sensor dies).
#[test]
fn a_faulty_episode_in_the_test_maze_ends_the_same() {
    let mut env = reference_env();
    let opts = ResetOptions {
        maze_seed: Some(2019),
        faults: FaultSpec::parse("dead:front@10+motor:left=0.5@10").unwrap(),
        ..ResetOptions::from_seed(11)
    };
    let mut readings = Vec::new();
    let s = env
        .rollout(&opts, |obs| {
            readings.push(obs.ranges[1].to_bits());
            if obs.ranges[1] < 0.5 {
                ftnav_sim::robot::WheelCommand::new(20, -20)
            } else {
                ftnav_sim::robot::WheelCommand::new(30, 30)
            }
        })
        .unwrap();
    let p = env.state().pose;
    let got = [p.x.to_bits(), p.y.to_bits(), p.theta.to_bits()];
    assert_eq!(readings.len(), 14);
    assert_eq!((s.steps_survived, s.collided), GOLDEN_FAULTY_STEPS);
    assert_eq!(got, GOLDEN_FAULTY_POSE);
}

/// x, y, θ of the reference episode's last pose.
const GOLDEN_POSE: [u64; 3] = [0x3fe6d6d71fc1cab2, 0x4007717d797d0998, 0x3ff87ec401796b79];
/// Its distance travelled (the tight circle's 0.48 m).
const GOLDEN_DISTANCE: u64 = 0x3fdefbc663896244;
/// Its return: the circle never leaves its reward cell.
const GOLDEN_RETURN: u64 = 0;
/// The faulty episode: it survives the sensor's death at step 10 for three steps.
const GOLDEN_FAULTY_STEPS: (u32, bool) = (13, true);
/// x, y, θ of its last pose (the wheel trim, on with ξ detected, corrects the weak motor
/// in its last steps).
const GOLDEN_FAULTY_POSE: [u64; 3] = [0x3ff3b7e258bf2426, 0x40023675a4c921db, 0xc007657a4509e1cf];
