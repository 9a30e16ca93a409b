//! Integration tests of the environment contract: determinism, the reward of SPEC §5,
//! episode ends, perception moves, faults and configuration errors.

use ftnav_sim::detect::XiMode;
use ftnav_sim::env::{Env, ResetOptions, SimConfig, Step};
use ftnav_sim::faults::FaultSpec;
use ftnav_sim::robot::WheelCommand;
use ftnav_sim::{Pose, Segment, Vec2, World};
use std::sync::Arc;

fn rollout(env: &mut Env, opts: &ResetOptions, cmd: WheelCommand) -> Vec<Step> {
    env.reset_with(opts).unwrap();
    let mut steps = Vec::new();
    loop {
        let s = env.step(cmd);
        steps.push(s);
        if s.done() {
            return steps;
        }
    }
}

#[test]
fn same_seed_gives_a_bit_identical_episode() {
    let opts = ResetOptions::from_seed(42);
    let mut a = Env::new(SimConfig::default()).unwrap();
    let mut b = Env::new(SimConfig::default()).unwrap();
    let cmd = WheelCommand::new(30, 34);
    let ra = rollout(&mut a, &opts, cmd);
    let rb = rollout(&mut b, &opts, cmd);
    assert_eq!(ra, rb);
    // Bitwise, not just approximately equal.
    let bits = |s: &[Step]| -> Vec<u64> {
        s.iter()
            .flat_map(|x| {
                [
                    x.info.pose.x.to_bits(),
                    x.info.pose.y.to_bits(),
                    x.reward.to_bits(),
                ]
            })
            .collect()
    };
    assert_eq!(bits(&ra), bits(&rb));
    let rc = rollout(&mut a, &ResetOptions::from_seed(43), cmd);
    assert_ne!(ra, rc, "another seed gives another episode");
}

#[test]
fn a_batch_stepped_with_prefetching_gives_the_same_steps() {
    // Four environments stepped in turn, as a vector env steps them, once with the next
    // one prefetched before each step and once without: every step must be the same.
    let proto = Env::new(SimConfig::default()).unwrap();
    let run = |prefetch: bool| -> Vec<Step> {
        let mut batch: Vec<Env> = (0..4).map(|_| proto.clone()).collect();
        for (i, env) in batch.iter_mut().enumerate() {
            env.reset_with(&ResetOptions::from_seed(i as u64)).unwrap();
        }
        let mut steps = Vec::new();
        for k in 0..200 {
            for i in 0..batch.len() {
                if prefetch {
                    batch[(i + 1) % 4].prefetch();
                }
                let env = &mut batch[i];
                let cmd =
                    WheelCommand::new((k * 7 + i as i32 * 13) % 101 - 50, (k * 11) % 101 - 50);
                let s = env.step(cmd);
                if s.done() {
                    env.reset_with(&ResetOptions::from_seed(1000 + k as u64 * 4 + i as u64))
                        .unwrap();
                }
                steps.push(s);
            }
        }
        steps
    };
    let (with, without) = (run(true), run(false));
    assert!(
        with.iter().filter(|s| s.done()).count() > 4,
        "the batch ends episodes"
    );
    assert_eq!(with, without);
}

/// A 4 m × 4 m box with the robot in the middle: nothing to hit for a while.
fn open_box() -> Arc<World> {
    let p = [
        Vec2::new(0.0, 0.0),
        Vec2::new(4.0, 0.0),
        Vec2::new(4.0, 4.0),
        Vec2::new(0.0, 4.0),
    ];
    Arc::new(World::new((0..4).map(|i| Segment::new(p[i], p[(i + 1) % 4])).collect()).unwrap())
}

fn quiet_config() -> SimConfig {
    let mut cfg = SimConfig::default();
    cfg.robot.motion_noise.enabled = false;
    cfg.sensors.noise.enabled = false;
    cfg.robot.compass.sigma_deg = 0.0;
    cfg
}

fn start(env: &mut Env, pose: Pose, faults: FaultSpec) {
    env.reset_with(&ResetOptions {
        seed: 1,
        maze_seed: None,
        start: Some(pose),
        faults,
    })
    .unwrap();
}

#[test]
fn reward_is_forward_factor_times_visited_cells() {
    let mut env = Env::new(quiet_config()).unwrap();
    env.set_world(open_box());
    start(&mut env, Pose::new(0.5, 0.5, 0.0), FaultSpec::healthy());
    // Straight at 40 units for 4 s: 0.154 m, within the first 1 m cell → reward 1.
    let s = env.step(WheelCommand::new(40, 40));
    assert_eq!(s.reward, 1.0);
    // A turn-in-place step earns nothing (vl·vr < 0).
    assert_eq!(env.step(WheelCommand::new(-20, 20)).reward, 0.0);
    // Too slow (v_min = 5), too unequal (v_err = 20), backwards: nothing.
    for cmd in [(5, 5), (10, 30), (-30, -30)] {
        assert_eq!(
            env.step(WheelCommand::new(cmd.0, cmd.1)).reward,
            0.0,
            "{cmd:?}"
        );
    }
    // 6 and 25 differ by 19 < 20: rewarded.
    assert!(env.step(WheelCommand::new(6, 25)).reward >= 1.0);
}

#[test]
fn collision_terminates_and_earns_nothing() {
    let mut env = Env::new(quiet_config()).unwrap();
    env.set_world(open_box());
    // 0.2 m from the right wall, facing it: the footprint (r = 0.09) touches after 0.11 m.
    start(&mut env, Pose::new(3.8, 2.0, 0.0), FaultSpec::healthy());
    let s = env.step(WheelCommand::new(50, 50));
    assert!(s.terminated && !s.truncated);
    assert_eq!(s.reward, 0.0);
    assert!(s.info.collided);
    assert!(
        (s.info.pose.x - (4.0 - 0.09)).abs() < 1e-6,
        "stops at contact: {}",
        s.info.pose.x
    );
    // Stepping a finished episode changes nothing.
    assert_eq!(env.step(WheelCommand::new(50, 50)), s);
    assert_eq!(env.summary(0.0).steps_survived, 0);
}

#[test]
fn a_collision_penalty_is_charged_once_by_the_colliding_move() {
    let mut cfg = quiet_config();
    cfg.reward.collision_penalty = 25.0;
    let mut env = Env::new(cfg).unwrap();
    env.set_world(open_box());
    // As above: the first full-speed step hits the right wall.
    start(&mut env, Pose::new(3.8, 2.0, 0.0), FaultSpec::healthy());
    let s = env.step(WheelCommand::new(50, 50));
    assert!(s.terminated);
    assert_eq!(s.reward, -25.0);
    // A safe step is scored as without the penalty, and a collision during perception
    // costs the penalty too.
    start(&mut env, Pose::new(3.5, 2.0, 0.0), FaultSpec::healthy());
    assert_eq!(env.step(WheelCommand::new(20, 20)).reward, 1.0);
    let mut p = env.perceive(WheelCommand::new(50, 50), 1.0);
    while !p.done() {
        assert_eq!(p.reward, 0.0);
        p = env.perceive(WheelCommand::new(50, 50), 1.0);
    }
    assert!(p.terminated);
    assert_eq!(p.reward, -25.0);
    // A negative penalty is a configuration error naming the field.
    let mut bad = SimConfig::default();
    bad.reward.collision_penalty = -1.0;
    let err = bad.validate().unwrap_err().to_string();
    assert!(err.contains("reward.collision_penalty"), "{err}");
}

#[test]
fn episode_is_truncated_after_max_steps_and_perception_does_not_count() {
    let mut cfg = quiet_config();
    cfg.episode.max_steps = 3;
    let mut env = Env::new(cfg).unwrap();
    env.set_world(open_box());
    start(&mut env, Pose::new(2.0, 2.0, 0.0), FaultSpec::healthy());
    let spin = WheelCommand::new(-10, 10);
    for _ in 0..5 {
        let p = env.perceive(spin, 1.0);
        assert!(!p.done());
        assert_eq!(p.reward, 0.0);
    }
    assert_eq!(env.steps(), 0);
    assert!(!env.step(spin).done());
    assert!(!env.step(spin).done());
    let last = env.step(spin);
    assert!(last.truncated && !last.terminated);
    assert!((last.info.elapsed - (5.0 + 3.0 * 4.0)).abs() < 1e-9);
}

#[test]
fn dead_sensors_read_max_range_and_are_marked_in_xi() {
    let mut told = quiet_config();
    told.detection.xi = ftnav_sim::detect::XiMode::Oracle;
    let mut env = Env::new(told).unwrap();
    env.set_world(open_box());
    let faults = FaultSpec::parse("front").unwrap();
    // In the middle of the box: every sensor would read 2 − 0.09 = 1.91 m if it worked.
    start(&mut env, Pose::new(2.0, 2.0, 0.0), faults.clone());
    let s = env.step(WheelCommand::new(0, 0));
    assert_eq!(s.observation.ranges[1], 1.0);
    assert_eq!(s.observation.working, [true, false, true]);
    assert!((s.info.true_ranges[1] - 1.91).abs() < 1e-9);
    // The working side sensors read it: (2 − 0.09) / 4.
    assert!((s.observation.ranges[0] - 1.91 / 4.0).abs() < 1e-9);
    // Not told, the detector finds the dead sensor at its third reading (the reset's is
    // the first); standing still, the sides' unchanging readings prove nothing.
    let mut env = Env::new(quiet_config()).unwrap();
    env.set_world(open_box());
    start(&mut env, Pose::new(2.0, 2.0, 0.0), faults);
    let first = env.step(WheelCommand::new(0, 0));
    assert_eq!(first.observation.working, [true; 3]);
    assert_eq!(first.info.true_working, [true, false, true]);
    assert_eq!(first.observation.ranges[1], 1.0);
    let second = env.step(WheelCommand::new(0, 0));
    assert_eq!(second.observation.working, [true, false, true]);
    assert_eq!(second.info.detected, [true, false, true]);
    for _ in 0..5 {
        assert_eq!(
            env.step(WheelCommand::new(0, 0)).observation.working,
            [true, false, true]
        );
    }
}

#[test]
fn a_weak_motor_shows_in_the_encoders() {
    let mut env = Env::new(quiet_config()).unwrap();
    env.set_world(open_box());
    start(
        &mut env,
        Pose::new(1.0, 2.0, 0.0),
        FaultSpec::parse("motor:left=0.5").unwrap(),
    );
    env.step(WheelCommand::new(40, 40));
    let s = env.step(WheelCommand::new(40, 40));
    assert_eq!(s.observation.encoders, [20, 40]);
}

#[test]
fn the_wheel_trim_drives_a_weak_motor_straight() {
    // Heading change over the sixth 4 s step of (20, 20) with the left motor at half (the
    // trim acts once each wheel has been sent 100 units: five such steps).
    let turn = |trim: Option<bool>, xi: XiMode| {
        let mut cfg = quiet_config();
        cfg.robot.wheel_trim.enabled = trim;
        cfg.detection.xi = xi;
        let mut env = Env::new(cfg).unwrap();
        env.set_world(open_box());
        start(
            &mut env,
            Pose::new(2.0, 2.0, 0.0),
            FaultSpec::parse("motor:left=0.5").unwrap(),
        );
        for _ in 0..5 {
            env.step(WheelCommand::new(20, 20));
        }
        let before = env.state().pose.theta;
        let s = env.step(WheelCommand::new(20, 20));
        (
            ftnav_sim::geom::wrap_angle(env.state().pose.theta - before),
            s.observation.encoders,
        )
    };
    let (open_loop, enc_open) = turn(Some(false), XiMode::Detected);
    let (trimmed, enc_trimmed) = turn(Some(true), XiMode::Oracle);
    // Unset, the trim runs with the robot's own fault handling (ξ detected) only.
    assert_eq!(turn(None, XiMode::Oracle), (open_loop, enc_open));
    assert_eq!(turn(None, XiMode::Detected), (trimmed, enc_trimmed));
    // Open loop: the wheels run at 10 and 20 units, 0.1 rad/s, 0.33 rad in 4 s.
    assert_eq!(enc_open, [10, 20]);
    assert!(open_loop > 0.3, "open loop turned {open_loop} rad");
    // Trimmed: the left wheel is sent about 40 and runs at about 20, as the right (the
    // lag's transient from 10 to 20 costs it a unit of this step's mean).
    assert_eq!(enc_trimmed[1], 20);
    assert!((19..=21).contains(&enc_trimmed[0]), "{enc_trimmed:?}");
    assert!(trimmed.abs() < 0.05, "trimmed turned {trimmed} rad");
}

#[test]
fn a_bad_config_names_the_field() {
    let mut cfg = SimConfig::default();
    cfg.sensors.noise.w_hit = 0.5;
    let e = Env::new(cfg).unwrap_err().to_string();
    assert!(e.contains("sensors.noise"), "{e}");
    let mut cfg = SimConfig::default();
    cfg.episode.max_steps = 0;
    let e = Env::new(cfg).unwrap_err().to_string();
    assert!(e.contains("`episode.max_steps`"), "{e}");
    let err = toml::from_str::<SimConfig>("[robot]\nradius = 0.1\nwheel = 2\n").unwrap_err();
    assert!(err.to_string().contains("wheel"), "{err}");
}

#[test]
fn a_collision_during_perception_keeps_the_completed_steps() {
    let mut env = Env::new(quiet_config()).unwrap();
    env.set_world(open_box());
    // 0.5 m from the right wall, facing it.
    start(&mut env, Pose::new(3.5, 2.0, 0.0), FaultSpec::healthy());
    // One full policy step of 0.077 m, then perception moves at full speed into the wall.
    assert!(!env.step(WheelCommand::new(20, 20)).done());
    let mut s = env.perceive(WheelCommand::new(50, 50), 1.0);
    while !s.done() {
        s = env.perceive(WheelCommand::new(50, 50), 1.0);
    }
    assert!(s.terminated);
    assert_eq!(env.steps(), 1);
    assert_eq!(env.summary(0.0).steps_survived, 1);
}

#[test]
fn step_mean_judges_the_perception_moves_with_the_step() {
    use ftnav_sim::reward::ForwardBasis;
    let mut cfg = quiet_config();
    cfg.reward.forward_basis = ForwardBasis::StepMean;
    let mut env = Env::new(cfg).unwrap();
    env.set_world(open_box());
    // Three seconds of spinning, then four straight: the mean command is not straight.
    start(&mut env, Pose::new(2.0, 2.0, 0.0), FaultSpec::healthy());
    for _ in 0..3 {
        env.perceive(WheelCommand::new(-50, 50), 1.0);
    }
    assert_eq!(env.step_for(WheelCommand::new(20, 20), 4.0).reward, 0.0);
    // One short glance, then straight: rewarded as SPEC would.
    env.perceive(WheelCommand::new(-20, 20), 1.0);
    for _ in 0..2 {
        env.perceive(WheelCommand::new(30, 30), 1.0);
    }
    assert!(env.step_for(WheelCommand::new(30, 30), 4.0).reward >= 1.0);
    // The SPEC basis rewards the spinning step.
    let mut spec = Env::new(quiet_config()).unwrap();
    spec.set_world(open_box());
    start(&mut spec, Pose::new(2.0, 2.0, 0.0), FaultSpec::healthy());
    for _ in 0..3 {
        spec.perceive(WheelCommand::new(-50, 50), 1.0);
    }
    assert!(spec.step_for(WheelCommand::new(20, 20), 4.0).reward >= 1.0);
}

#[test]
fn shaping_terms_pay_for_new_ground_and_the_summary_shows_exploring() {
    let mut cfg = quiet_config();
    cfg.robot.motor.lag = false;
    cfg.reward.coverage_weight = 0.0;
    cfg.reward.new_map_cell_reward = 1.0;
    let mut env = Env::new(cfg.clone()).unwrap();
    env.set_world(open_box());
    start(&mut env, Pose::new(0.52, 2.05, 0.0), FaultSpec::healthy());
    // 40 units for 4 s along +x: 0.1536 m. The 80 × 40 map spans the 4 m × 4 m box, so
    // its cells are 5 cm wide: from x = 0.52 to 0.6736 the centre enters 3 new columns.
    let forward = env.step(WheelCommand::new(40, 40));
    assert_eq!(forward.reward, 3.0);
    // Spinning on the spot enters no new cell and earns nothing.
    assert_eq!(env.step(WheelCommand::new(-20, 20)).reward, 0.0);
    let spun = env.summary(0.0);
    assert_eq!(spun.map_cells, 4);
    assert!(
        (spun.net_displacement - 0.1536).abs() < 1e-9,
        "{}",
        spun.net_displacement
    );
    // The progress term pays once for each new farthest distance from the start.
    cfg.reward.new_map_cell_reward = 0.0;
    cfg.reward.progress_reward = 10.0;
    let mut env = Env::new(cfg).unwrap();
    env.set_world(open_box());
    start(&mut env, Pose::new(2.0, 2.0, 0.0), FaultSpec::healthy());
    let out = env.step(WheelCommand::new(40, 40));
    assert!((out.reward - 1.536).abs() < 1e-9, "{}", out.reward);
    assert!(env.step(WheelCommand::new(-40, -40)).reward.abs() < 1e-9);
    assert!(env.step(WheelCommand::new(40, 40)).reward.abs() < 1e-9);
}
