//! Tests of the online fault detector's rules and the self-test's cross-check.

use super::*;

const MAX: u32 = 4000;

fn detector() -> FaultDetector {
    FaultDetector::new(DetectorParams::default(), 4.0)
}

/// Feeds front readings (the sides read changing echoes) while driving; returns the
/// index of the first reading at which the front is flagged.
fn first_flag(front: impl IntoIterator<Item = u32>) -> Option<usize> {
    let mut d = detector();
    front.into_iter().enumerate().find_map(|(k, f)| {
        let side = 500 + 37 * (k as u32 % 11);
        let xi = d.update([side, f, side + 3], [20, 20], 1000);
        (!xi[1]).then_some(k)
    })
}

#[test]
fn a_dead_sensor_is_flagged_at_its_third_reading_and_released_after_echoes() {
    assert_eq!(first_flag(std::iter::repeat(MAX)), Some(2));
    // Pairs of lost echoes, eight echoes apart, are not enough.
    let pairs = (0..60u32).map(|k| if k % 10 < 2 { MAX } else { 900 + 10 * k });
    assert_eq!(first_flag(pairs), None);
    let mut d = detector();
    for k in 0..5 {
        d.update([700 + k, MAX, 900 + k], [20, 20], 1000);
    }
    assert!(!d.trusted()[1] && d.trusted()[0] && d.trusted()[2]);
    let mut released = None;
    for k in 0..20u32 {
        if d.update([800 + k, 1200 + 7 * k, 1000 + k], [20, 20], 1000)[1] {
            released = Some(k);
            break;
        }
    }
    // The capped score (16) decays by 1 per echo.
    assert_eq!(released, Some(15));
}

#[test]
fn stuck_and_frozen_readings_are_flagged_after_three_readings_while_moving() {
    assert_eq!(first_flag(std::iter::repeat(500)), Some(2));
    // Standing still, a repeat proves nothing.
    let mut d = detector();
    for _ in 0..10 {
        assert!(d.update([600, 500, 700], [0, 0], 1000)[1]);
    }
    // Any change ends the streak.
    let mut d = detector();
    let xi = [500, 500, 500, 501].map(|f| d.update([600, f, 700 + f], [20, 20], 1000));
    assert!(!xi[2][1] && xi[3][1]);
}

#[test]
fn a_healthy_sensor_with_occasional_lost_echoes_stays_trusted() {
    // One lost echo in five: the evidence never reaches the flag.
    let front = (0..200u32).map(|k| if k % 5 == 0 { MAX } else { 800 + 13 * (k % 7) });
    assert_eq!(first_flag(front), None);
}

#[test]
fn heavy_dropout_is_flagged() {
    // Every other reading lost.
    let front = (0..40u32).map(|k| if k % 2 == 0 { MAX } else { 800 + k });
    let k = first_flag(front).unwrap();
    assert!(k <= 12, "{k}");
}

/// A self-test's three snapshots: the robot at heading 0 sees `world` (what lies to its
/// right, ahead, to its left and behind, mm) with the sensors reading `bias` mm long,
/// and turns by `turn` mrad (a quarter: 1571) and back.
fn self_test(d: &mut FaultDetector, world: [u32; 4], bias: [i64; 3], turn: i32) {
    let read = |looks: [u32; 3]| {
        let mut mm = [0; 3];
        for i in 0..3 {
            mm[i] = (i64::from(looks[i]) + bias[i]).clamp(0, i64::from(MAX)) as u32;
        }
        mm
    };
    let [right, ahead, left, behind] = world;
    let before = Snapshot {
        readings_mm: read([right, ahead, left]),
        heading_mrad: 0,
    };
    // Turned to the left: the right sensor looks ahead, the front left, the left behind.
    let turned = Snapshot {
        readings_mm: read([ahead, left, behind]),
        heading_mrad: turn,
    };
    for s in [before, turned] {
        d.update(s.readings_mm, [-50, 50], 2000);
    }
    d.update(before.readings_mm, [50, -50], 2000);
    d.cross_check(before, turned, before);
}

const ROOM: [u32; 4] = [700, 1300, 900, 1600];

#[test]
fn a_sensor_that_kept_reading_long_needs_as_many_self_tests_in_line_to_be_trusted() {
    // Three long self-tests fill the front's evidence to the cap (12 = 3 × 4).
    let mut d = detector();
    for _ in 0..3 {
        self_test(&mut d, ROOM, [0, 250, 0], 1571);
    }
    assert_eq!(d.trusted(), [true, false, true]);
    // One self-test in line (an odd echo, a drift passing through a corner) is not
    // enough, nor two; the third brings the evidence back to 0.
    for _ in 0..2 {
        self_test(&mut d, ROOM, [0, 0, 0], 1571);
        assert_eq!(d.trusted(), [true, false, true]);
    }
    self_test(&mut d, ROOM, [0, 0, 0], 1571);
    assert_eq!(d.trusted(), [true; 3]);
    // A long self-test after one in line is still distrusted at once.
    let mut d = detector();
    self_test(&mut d, ROOM, [0, 250, 0], 1571);
    self_test(&mut d, ROOM, [0, 250, 0], 1571);
    self_test(&mut d, ROOM, [0, 0, 0], 1571);
    assert_eq!(d.trusted(), [true, false, true]);
    self_test(&mut d, ROOM, [0, 250, 0], 1571);
    assert_eq!(d.trusted(), [true, false, true]);
}

#[test]
fn the_self_tests_evidence_cap_is_at_least_its_threshold() {
    let p = DetectorParams {
        cross_score_cap: 3,
        ..DetectorParams::default()
    };
    assert!(p.validate().unwrap_err().contains("cross_score_cap"));
}

#[test]
fn a_sensor_reading_long_is_distrusted_by_the_self_test() {
    // The front has four comparisons: one self-test.
    let mut d = detector();
    self_test(&mut d, ROOM, [0, 150, 0], 1571);
    assert_eq!(d.trusted(), [true, false, true]);
    // Healthy again: trusted at the next self-test.
    self_test(&mut d, ROOM, [0, 0, 0], 1571);
    assert_eq!(d.trusted(), [true, true, true]);
    // A side has two: two self-tests in a row.
    let mut d = detector();
    self_test(&mut d, ROOM, [0, 0, 150], 1571);
    assert_eq!(d.trusted(), [true, true, true]);
    self_test(&mut d, ROOM, [0, 0, 150], 1571);
    assert_eq!(d.trusted(), [true, true, false]);
    // Below the margin nothing is distrusted.
    let mut d = detector();
    for _ in 0..3 {
        self_test(&mut d, ROOM, [0, 90, 0], 1571);
    }
    assert_eq!(d.trusted(), [true; 3]);
}

#[test]
fn a_self_test_compares_only_what_it_can() {
    // A turn the compass measures off a quarter by more than the tolerance.
    let mut d = detector();
    self_test(&mut d, ROOM, [0, 300, 0], 1571 + 106);
    assert_eq!(d.trusted(), [true; 3]);
    let mut d = detector();
    self_test(&mut d, ROOM, [0, 300, 0], 1571 - 105);
    assert_eq!(d.trusted(), [true, false, true]);
    // Headings wrap: from 3000 to -1712 is a quarter turn to the left.
    assert_eq!(turn_between(-1712, 3000), 1571);
    assert_eq!(turn_between(3000, -1712), -1571);
    // A reading at the maximum is not compared (no-echo's business): with nothing
    // ahead the front has two comparisons left, fewer than the four that flag it.
    let mut d = detector();
    self_test(&mut d, [700, MAX, 900, 1600], [0, 300, 0], 1571);
    assert!(d.trusted()[1]);
}

#[test]
fn a_front_reading_short_does_not_make_the_sides_look_long() {
    let mut d = detector();
    for _ in 0..3 {
        self_test(&mut d, ROOM, [0, -250, 0], 1571);
    }
    assert_eq!(d.trusted(), [true; 3]);
}

#[test]
fn a_sensor_distrusted_otherwise_does_not_testify() {
    // A front stuck at 400 mm is flagged by the no-change rule. In the self-tests the
    // right sensor, looking at a wall 1300 mm ahead, reads far longer than it (and the
    // left, at 400 mm, does not, so the front does not read short against both), but
    // the front's readings are compared with nothing.
    let mut d = detector();
    for k in 0..4 {
        d.update([600 + k, 400, 800 + 3 * k], [20, 20], 1000);
    }
    assert!(!d.trusted()[1]);
    for k in 0..3 {
        let before = Snapshot {
            readings_mm: [700 + k, 400, 401 + k],
            heading_mrad: 0,
        };
        let turned = Snapshot {
            readings_mm: [1300 + k, 400, 1600 + k],
            heading_mrad: 1571,
        };
        d.update(turned.readings_mm, [-50, 50], 2000);
        d.update(before.readings_mm, [50, -50], 2000);
        d.cross_check(before, turned, before);
    }
    assert_eq!(d.trusted(), [true, false, true]);
}

#[test]
fn readings_round_to_millimetres_and_bad_ones_read_zero() {
    assert_eq!(to_mm(1.2344), 1234);
    assert_eq!(to_mm(1.2346), 1235);
    assert_eq!(to_mm(-0.5), 0);
    assert_eq!(to_mm(f64::NAN), 0);
    assert_eq!(to_mm(4.0), 4000);
}

#[test]
fn parameters_that_cannot_flag_are_refused() {
    assert!(DetectorParams::default().validate().is_ok());
    let bad = DetectorParams {
        flag_score: 20,
        ..DetectorParams::default()
    };
    assert!(bad.validate().unwrap_err().contains("flag_score"));
    let bad = DetectorParams {
        cross_margin_mm: 0,
        ..DetectorParams::default()
    };
    assert!(bad.validate().unwrap_err().contains("cross_margin_mm"));
    let mut config = DetectionConfig::default();
    config.self_test.speed = 0;
    let e = config.validate().unwrap_err().to_string();
    assert!(e.contains("self_test.speed"), "{e}");
}
