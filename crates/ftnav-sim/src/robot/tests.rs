//! Tests of the robot's kinematics, motor lag and noise.

use super::*;
use std::f64::consts::PI;

const L: f64 = 0.115;

#[test]
fn straight_line_matches_closed_form() {
    let pose = Pose::new(1.0, 2.0, PI / 6.0);
    let (path, end) = arc_motion(&pose, [0.04, 0.04], L, 4.0);
    assert!((end.x - (1.0 + 0.16 * (PI / 6.0).cos())).abs() < 1e-12);
    assert!((end.y - (2.0 + 0.16 * (PI / 6.0).sin())).abs() < 1e-12);
    assert_eq!(end.theta, pose.theta);
    assert!((path.length() - 0.16).abs() < 1e-12);
}

#[test]
fn rotation_in_place_keeps_the_position() {
    let pose = Pose::new(0.5, 0.5, 0.0);
    let (path, end) = arc_motion(&pose, [-0.02, 0.02], L, 1.0);
    assert_eq!(path, Path::Still(Vec2::new(0.5, 0.5)));
    assert!((end.theta - 0.04 / L).abs() < 1e-12);
}

#[test]
fn arc_matches_icc_closed_form() {
    // vl = 0.02, vr = 0.04: ω = 0.02 / L, R = (L/2)(vr + vl)/(vr − vl) = 1.5 L.
    let pose = Pose::new(0.0, 0.0, 0.0);
    let dt = 3.0;
    let (path, end) = arc_motion(&pose, [0.02, 0.04], L, dt);
    let w = 0.02 / L;
    let r = 1.5 * L;
    // Starting at the origin heading +x, the ICC is (0, R); the centre moves on that circle.
    let ex = r * (w * dt).sin();
    let ey = r - r * (w * dt).cos();
    assert!((end.x - ex).abs() < 1e-12, "{} vs {ex}", end.x);
    assert!((end.y - ey).abs() < 1e-12);
    assert!((end.theta - w * dt).abs() < 1e-12);
    match path {
        Path::Arc { centre, radius, .. } => {
            assert!((centre.y - r).abs() < 1e-12 && centre.x.abs() < 1e-12);
            assert!((radius - r).abs() < 1e-12);
        }
        other => panic!("expected an arc, got {other:?}"),
    }
    assert!(
        (path.length() - 0.03 * dt).abs() < 1e-12,
        "centre speed (vl+vr)/2"
    );
}

#[test]
fn pivot_about_a_stopped_wheel() {
    // vl = 0: the robot pivots around its left wheel, R = L/2.
    let (path, _) = arc_motion(&Pose::new(0.0, 0.0, 0.0), [0.0, 0.03], L, 1.0);
    match path {
        Path::Arc { centre, radius, .. } => {
            assert!((radius - L / 2.0).abs() < 1e-12);
            assert!((centre.y - L / 2.0).abs() < 1e-12);
        }
        other => panic!("expected an arc, got {other:?}"),
    }
}

#[test]
fn lag_pieces_cover_the_move_and_distance_is_exact() {
    let motor = MotorConfig::default();
    let plan = MovePlan {
        target: [0.048, 0.02],
        final_rotation: 0.0,
        duration: 4.0,
    };
    let mut total_t = 0.0;
    let mut dist = [0.0, 0.0];
    let end = lag_pieces(&motor, L, [0.0, 0.0], &plan, |p| {
        total_t += p.duration;
        dist[0] += p.speeds[0] * p.duration;
        dist[1] += p.speeds[1] * p.duration;
        true
    });
    assert!((total_t - 4.0).abs() < 1e-12);
    // ∫₀^T T(1 − e^{−t/τ}) dt = T (T_end − τ (1 − e^{−T_end/τ}))
    let tau = motor.time_constant;
    let exact = |target: f64| target * (4.0 - tau * (1.0 - (-4.0 / tau).exp()));
    assert!((dist[0] - exact(0.048)).abs() < 1e-6);
    assert!((dist[1] - exact(0.02)).abs() < 1e-6);
    assert!((end[0] - 0.048).abs() < 1e-4);
}

#[test]
fn a_kept_lag_table_gives_the_same_pieces() {
    // One table over many moves (and a change of motor) against a fresh one per move.
    let mut table = LagTable::default();
    let mut rng = crate::rng::stream(9, &[]);
    let mut start = [0.0, 0.0];
    for i in 0..200 {
        let motor = MotorConfig {
            time_constant: if i < 100 { 0.15 } else { 0.3 },
            ..MotorConfig::default()
        };
        let target = [rng.random_range(-0.05..0.05), rng.random_range(-0.05..0.05)];
        let duration = [4.0, 1.0, 0.03][i % 3];
        let plan = MovePlan {
            target,
            final_rotation: 0.0,
            duration,
        };
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let end_a = lag_pieces(&motor, L, start, &plan, |p| {
            a.push(p);
            true
        });
        let end_b = lag_pieces_with(&motor, L, start, &plan, &mut table, |p| {
            b.push(p);
            true
        });
        assert_eq!(a, b);
        assert_eq!(end_a, end_b);
        start = end_a;
    }
}

#[test]
fn lag_off_gives_one_piece() {
    let motor = MotorConfig {
        lag: false,
        ..MotorConfig::default()
    };
    let plan = MovePlan {
        target: [0.01, 0.02],
        final_rotation: 0.0,
        duration: 4.0,
    };
    let mut n = 0;
    let end = lag_pieces(&motor, L, [0.0, 0.0], &plan, |p| {
        n += 1;
        assert_eq!(p.speeds, [0.01, 0.02]);
        true
    });
    assert_eq!(n, 1);
    assert_eq!(end, [0.01, 0.02]);
}

#[test]
fn noise_off_plan_is_the_calibrated_command() {
    let mut cfg = RobotConfig::default();
    cfg.motion_noise.enabled = false;
    let mut rng = crate::rng::stream(1, &[]);
    let plan = MovePlan::new(&cfg, WheelCommand::new(50, -25), [1.0, 0.5], 4.0, &mut rng);
    assert!((plan.target[0] - 0.048).abs() < 1e-15);
    assert!((plan.target[1] + 0.012).abs() < 1e-15);
    assert_eq!(plan.final_rotation, 0.0);
}

#[test]
fn config_errors_name_the_field() {
    let mut cfg = RobotConfig::default();
    cfg.motor.time_constant = -1.0;
    let e = cfg.validate().unwrap_err().to_string();
    assert!(e.contains("`motor.time_constant`"), "{e}");
    let cfg = RobotConfig {
        axle_track: 0.5,
        ..RobotConfig::default()
    };
    assert!(cfg
        .validate()
        .unwrap_err()
        .to_string()
        .contains("`axle_track`"));
    assert!(RobotConfig::default().validate().is_ok());
}
