//! Tests of the swept-circle collision queries, against sampled and brute-force references.

use super::*;
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;

const R: f64 = 0.09;

fn world(walls: &[(f64, f64, f64, f64)]) -> World {
    World::new(
        walls
            .iter()
            .map(|&(ax, ay, bx, by)| Segment::new(Vec2::new(ax, ay), Vec2::new(bx, by)))
            .collect(),
    )
    .unwrap()
}

fn line(ax: f64, ay: f64, bx: f64, by: f64) -> Path {
    Path::Line {
        from: Vec2::new(ax, ay),
        to: Vec2::new(bx, by),
    }
}

fn arc(cx: f64, cy: f64, radius: f64, start_angle: f64, sweep: f64) -> Path {
    Path::Arc {
        centre: Vec2::new(cx, cy),
        radius,
        start_angle,
        sweep,
    }
}

fn contact(w: &World, p: &Path) -> Option<f64> {
    first_contact(w, p, R, &mut QueryScratch::new())
}

/// Asserts a contact at `expected`, never later and at most `early` earlier.
fn assert_contact_at(got: Option<f64>, expected: f64, early: f64) {
    let t = got.unwrap_or_else(|| panic!("no contact, expected {expected}"));
    assert!(
        t <= expected + 1e-12 && t >= expected - early,
        "contact at {t}, expected {expected}"
    );
}

#[test]
fn line_stops_one_radius_before_a_wall() {
    let w = world(&[(1.0, -1.0, 1.0, 1.0)]);
    // The centre reaches x = 1 − 0.09 = 0.91 after 0.91 of a 2 m path: t = 0.455.
    assert_contact_at(contact(&w, &line(0.0, 0.0, 2.0, 0.0)), 0.455, 1e-8);
    // Backwards, away from the wall: never.
    assert_eq!(contact(&w, &line(0.0, 0.0, -2.0, 0.0)), None);
    // Stopping 1 µm short of the contact point: clear.
    assert_eq!(contact(&w, &line(0.0, 0.0, 0.909_999, 0.0)), None);
}

#[test]
fn line_grazing_an_end_point_hits_its_circle() {
    let w = world(&[(1.0, 0.0, 1.0, 1.0)]);
    // Along y = −0.05 the end (1, 0) is first 0.09 away at x = 1 − √(0.09² − 0.05²).
    let x = 1.0 - (0.0081f64 - 0.0025).sqrt();
    assert_contact_at(contact(&w, &line(0.0, -0.05, 2.0, -0.05)), x / 2.0, 1e-8);
    // Passing 1 µm outside the circle misses; 1 µm inside hits near x = 1.
    assert_eq!(contact(&w, &line(0.0, -0.090_001, 2.0, -0.090_001)), None);
    let t = contact(&w, &line(0.0, -0.089_999, 2.0, -0.089_999)).unwrap();
    let dx = (0.0081f64 - 0.089_999f64.powi(2)).sqrt();
    assert_contact_at(Some(t), (1.0 - dx) / 2.0, 1e-6);
}

#[test]
fn exact_tangency_counts_as_contact() {
    let w = world(&[(0.0, 0.0, 1.0, 0.0)]);
    // The centre runs exactly 0.09 above the wall: contact from x = 0 (t = 1/3) on.
    let t = contact(&w, &line(-1.0, 0.09, 2.0, 0.09)).unwrap();
    // The 1e-9 m margin is gained √(2·0.09·1e-9) ≈ 1.3e-5 m before x = 0.
    assert_contact_at(Some(t), 1.0 / 3.0, 1e-5);
}

#[test]
fn arc_hits_a_wall() {
    // Unit circle from (0, −1) counter-clockwise by π.
    let path = arc(0.0, 0.0, 1.0, -FRAC_PI_2, PI);
    // Vertical wall x = 1: contact where cos φ = 0.91, first at φ = −acos 0.91.
    let w = world(&[(1.0, -2.0, 1.0, 2.0)]);
    let expected = (FRAC_PI_2 - 0.91f64.acos()) / PI;
    assert_contact_at(contact(&w, &path), expected, 1e-8);
    // Horizontal wall y = 0.5: contact where sin φ = 0.41.
    let w = world(&[(-2.0, 0.5, 2.0, 0.5)]);
    let expected = (FRAC_PI_2 + 0.41f64.asin()) / PI;
    assert_contact_at(contact(&w, &path), expected, 1e-8);
}

#[test]
fn arc_turning_away_before_the_wall_is_clear() {
    // Start (0, 0) heading +x, turning left on a circle of radius 0.2 around (0, 0.2):
    // its rightmost point is x = 0.2, so a wall at x = 0.25 is touched where
    // 0.2·cos φ = 0.16, i.e. after turning π/2 − acos 0.8 ≈ 0.927 rad.
    let w = world(&[(0.25, -1.0, 0.25, 1.0)]);
    let turned = FRAC_PI_2 - 0.8f64.acos();
    assert_eq!(contact(&w, &arc(0.0, 0.2, 0.2, -FRAC_PI_2, 0.9)), None);
    assert_contact_at(
        contact(&w, &arc(0.0, 0.2, 0.2, -FRAC_PI_2, 1.0)),
        turned,
        1e-8,
    );
    // A wall at x = 0.5 is never touched even in full turns, although the tangent
    // line hits it.
    let w = world(&[(0.5, -1.0, 0.5, 1.0)]);
    assert_eq!(
        contact(&w, &arc(0.0, 0.2, 0.2, -FRAC_PI_2, 3.0 * TAU)),
        None
    );
    assert!(contact(&w, &line(0.0, 0.0, 1.0, 0.0)).is_some());
}

#[test]
fn sweeps_beyond_a_full_turn_in_both_directions() {
    // Unit circle from (1, 0); the wall 0.05 below its bottom is touched where
    // sin φ = −0.96.
    let w = world(&[(-0.5, -1.05, 0.5, -1.05)]);
    let s = 0.96f64.asin();
    assert_contact_at(
        contact(&w, &arc(0.0, 0.0, 1.0, 0.0, 3.0 * PI)),
        (PI + s) / (3.0 * PI),
        1e-8,
    );
    assert_contact_at(
        contact(&w, &arc(0.0, 0.0, 1.0, 0.0, -3.0 * PI)),
        s / (3.0 * PI),
        1e-8,
    );
    // Exactly at θ = π: the point (−1, 0) is 0.09 from a wall at x = −1.09.
    let w = world(&[(-1.09, -0.5, -1.09, 0.5)]);
    assert_contact_at(contact(&w, &arc(0.0, 0.0, 1.0, 0.0, PI)), 1.0, 1e-4);
    assert_contact_at(contact(&w, &arc(0.0, 0.0, 1.0, 0.0, 2.0 * PI)), 0.5, 1e-4);
}

#[test]
fn start_in_contact_is_time_zero() {
    let w = world(&[(1.0, -1.0, 1.0, 1.0)]);
    assert_eq!(contact(&w, &line(0.95, 0.0, 0.0, 0.0)), Some(0.0));
    assert_eq!(contact(&w, &arc(0.5, 0.0, 0.45, 0.0, 1.0)), Some(0.0));
    assert_eq!(contact(&w, &Path::Still(Vec2::new(0.95, 0.0))), Some(0.0));
    assert_eq!(contact(&w, &Path::Still(Vec2::new(0.9, 0.0))), None);
    assert_eq!(contact(&w, &line(0.5, 0.5, 0.5, 0.5)), None);
}

#[test]
fn slanted_walls() {
    // 45°: the line x − y = 1; along y = 0 the distance is (1 − x)/√2.
    let w = world(&[(0.0, -1.0, 2.0, 1.0)]);
    let x = 1.0 - 0.09 * 2f64.sqrt();
    assert_contact_at(contact(&w, &line(0.0, 0.0, 2.0, 0.0)), x / 2.0, 1e-8);
    // 17°: the wall through (1.5, 0.3) with direction (cos 17°, sin 17°), ±2 m long.
    // Along y = 0 the signed distance is (1.5 − x) sin 17° − 0.3 cos 17°.
    let (s, c) = 17f64.to_radians().sin_cos();
    let w = world(&[(1.5 - 2.0 * c, 0.3 - 2.0 * s, 1.5 + 2.0 * c, 0.3 + 2.0 * s)]);
    let x = 1.5 - (0.09 + 0.3 * c) / s;
    assert!((x - 0.2109).abs() < 1e-3, "hand value {x}");
    assert_contact_at(contact(&w, &line(0.0, 0.0, 1.0, 0.0)), x, 1e-8);
    // The same wall met by an arc with the same start tangent curving away from it
    // (left, up): the contact comes later along the path than on the line.
    let t = contact(&w, &arc(0.0, 5.0, 5.0, -FRAC_PI_2, 0.2)).unwrap();
    assert!(t * 5.0 * 0.2 > x, "arc length to contact {}", t);
}

#[test]
fn huge_radius_arc_behaves_like_its_line() {
    // A 1e6 m radius arc leaving (0, 0) along +x for 2 m; sagitta 2e-6 m.
    let w = world(&[(1.0, -1.0, 1.0, 1.0)]);
    let r = 1e6;
    let t = contact(&w, &arc(0.0, r, r, -FRAC_PI_2, 2.0 / r)).unwrap();
    assert!((t - 0.455).abs() < 1e-8, "{t}");
    // Tiny sweeps keep their relative accuracy: 1 µm before the contact point.
    let len = 0.909_999;
    assert_eq!(contact(&w, &arc(0.0, r, r, -FRAC_PI_2, len / r)), None);
}

#[test]
fn overlaps_and_min_distance() {
    let w = world(&[(0.0, 0.0, 4.0, 0.0), (2.0, 1.0, 3.0, 2.0)]);
    let mut scratch = QueryScratch::new();
    assert!(overlaps(&w, Vec2::new(1.0, 0.09), R, &mut scratch));
    assert!(!overlaps(&w, Vec2::new(1.0, 0.091), R, &mut scratch));
    // Near the slanted wall's end (2, 1): distance 0.08 along its extension.
    assert!(overlaps(
        &w,
        Vec2::new(2.0 - 0.08 / 2f64.sqrt(), 1.0 - 0.08 / 2f64.sqrt()),
        R,
        &mut scratch
    ));
    assert!((min_distance(&w, Vec2::new(1.0, 0.3), &mut scratch) - 0.3).abs() < 1e-12);
    // Far outside the world, the search keeps growing until it finds the walls.
    let d = min_distance(&w, Vec2::new(-30.0, 40.0), &mut scratch);
    assert!((d - 50.0).abs() < 1e-9, "{d}");
    // Midway between the walls: (2.5, 0.75) is 0.75 from y = 0 and
    // |0.75 − 2.5 + 1|/√2 = 0.53 from x − y = 1.
    let d = min_distance(&w, Vec2::new(2.5, 0.75), &mut scratch);
    assert!((d - 0.75 / 2f64.sqrt()).abs() < 1e-12, "{d}");
}

#[test]
fn arc_box_and_band_hold_the_arc() {
    for &(start_angle, sweep) in &[
        (0.3, 0.2),
        (2.0, -1.99),
        (-2.5, 1.999),
        (1.0, 2.0),
        (0.1, -3.5),
        (4.0, 7.0),
    ] {
        let path = arc(0.4, -0.7, 0.8, start_angle, sweep);
        let (sweep_local, bounds) = Sweep::new(&path).unwrap();
        let b = bounds.inflated(1e-12);
        for i in 0..=1000 {
            let p = path.point_at(i as f64 / 1000.0);
            assert!(b.contains(p), "sweep {sweep}: {p:?} outside {b:?}");
            let off = sweep_local.normal.dot(p - sweep_local.p0);
            assert!(
                off >= -1e-12 && off <= sweep_local.band + 1e-12,
                "band {off}"
            );
        }
        assert!(sweep_local.p0.dist(path.start()) < 1e-15);
    }
    // Short arcs get a box not much larger than the arc: a 0.2 rad turn of radius 0.8
    // spans 0.8·sin 0.2 ≈ 0.159 m along its start tangent.
    let (_, b) = Sweep::new(&arc(0.0, 0.0, 0.8, 0.0, 0.2)).unwrap();
    assert!(b.height() < 0.17 && b.width() < 0.02, "{b:?}");
}

#[test]
fn pseudo_angle_is_monotone_over_the_turn() {
    let mut last = -1.0;
    for i in 0..=720 {
        let theta = i as f64 / 720.0 * (TAU - 1e-9);
        let k = pseudo_angle((0.5 * theta).tan());
        assert!(k >= last, "θ = {theta}");
        last = k;
    }
    assert_eq!(pseudo_angle(f64::INFINITY), 1.0);
    assert_eq!(pseudo_angle(f64::NEG_INFINITY), 1.0);
    assert!(pseudo_angle(f64::NAN).is_nan());
}

// --- brute-force reference --------------------------------------------------------

const SAMPLES: usize = 20_000;

fn clearance(walls: &[Segment], p: Vec2) -> f64 {
    walls
        .iter()
        .map(|s| s.distance_to(p))
        .fold(f64::INFINITY, f64::min)
}

fn wall_strategy() -> impl Strategy<Value = Segment> {
    (-1.0..1.0f64, -1.0..1.0f64, 0.0..TAU, 0.05..2.0f64).prop_map(|(x, y, a, len)| {
        let c = Vec2::new(x, y);
        let d = Vec2::from_angle(a) * (0.5 * len);
        Segment::new(c - d, c + d)
    })
}

fn path_strategy() -> impl Strategy<Value = Path> {
    let start = (-2.5..2.5f64, -2.5..2.5f64);
    let line = (start.clone(), 0.0..TAU, 0.001..6.0f64).prop_map(|((x, y), a, len)| {
        let from = Vec2::new(x, y);
        Path::Line {
            from,
            to: from + Vec2::from_angle(a) * len,
        }
    });
    let arc = (start, -2.0..1.0f64, 0.0..TAU, -1.2 * TAU..1.2 * TAU).prop_map(
        |((x, y), log_r, a, sweep)| Path::Arc {
            centre: Vec2::new(x, y),
            radius: 10f64.powf(log_r),
            start_angle: a,
            sweep,
        },
    );
    prop_oneof![line, arc]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn no_tunnelling(walls in prop::collection::vec(wall_strategy(), 1..4), path in path_strategy()) {
        prop_assume!(clearance(&walls, path.start()) > R + 1e-3);
        let w = World::new(walls.clone()).unwrap();
        let got = first_contact(&w, &path, R, &mut QueryScratch::new());
        let first_sample = (0..=SAMPLES)
            .map(|i| i as f64 / SAMPLES as f64)
            .find(|&t| clearance(&walls, path.point_at(t)) <= R);
        if let Some(ts) = first_sample {
            let t = got.expect("the reference touches a wall; first_contact missed it");
            prop_assert!(t <= ts + 1e-12, "contact at {} after sample {}", t, ts);
        }
        if let Some(t) = got {
            prop_assert!((0.0..=1.0).contains(&t));
            let d = clearance(&walls, path.point_at(t));
            prop_assert!(d <= R + 1e-7, "no wall at the contact: clearance {}", d);
            let early = (0..=SAMPLES)
                .map(|i| i as f64 / SAMPLES as f64)
                .take_while(|&s| s < t - 1e-12)
                .find(|&s| clearance(&walls, path.point_at(s)) <= R);
            prop_assert!(early.is_none(), "sample {:?} in contact before {}", early, t);
        }
    }

    #[test]
    fn near_walls_give_the_same_contact(
        walls in prop::collection::vec(wall_strategy(), 1..8),
        path in path_strategy(),
        half in 0.05..3.0f64,
    ) {
        // The walls gathered around the path's start for a box of any size: the same
        // contact as the broadphase query (tested against them when they cover the path,
        // queried otherwise), and no contact whenever the clearance says so.
        let w = World::new(walls).unwrap();
        let mut s = QueryScratch::new();
        let at = path.start();
        let mut near = NearWalls::default();
        near.cover(&w, &Aabb::new(at, at).inflated(half), &mut s);
        let plain = first_contact(&w, &path, R, &mut s);
        let got = first_contact_near(&w, &path, R, Some(&near), &mut s);
        prop_assert_eq!(got.map(f64::to_bits), plain.map(f64::to_bits));
        let exact = w.segments().iter().map(|seg| seg.distance_to(at)).fold(f64::INFINITY, f64::min);
        let bound = near.clearance(&w, at, half);
        prop_assert!(bound <= exact + 1e-12, "clearance {} above the nearest wall {}", bound, exact);
        if clear_along(bound, path.length(), R) {
            prop_assert_eq!(plain, None);
        }
    }

    #[test]
    fn huge_radius_arc_agrees_with_its_line(
        wall in wall_strategy(),
        x in -2.5..2.5f64, y in -2.5..2.5f64, heading in 0.0..TAU,
        len in 0.01..3.0f64, left in any::<bool>(),
    ) {
        let from = Vec2::new(x, y);
        prop_assume!(wall.distance_to(from) > R + 1e-3);
        let w = World::new(vec![wall]).unwrap();
        let big = 1e7;
        let dir = Vec2::from_angle(heading);
        // Circle through `from` tangent to `dir`, turning left or right.
        let side = if left { dir.perp() } else { -dir.perp() };
        let centre = from + side * big;
        let out = from - centre;
        let arc = Path::Arc {
            centre,
            radius: big,
            start_angle: out.y.atan2(out.x),
            sweep: if left { len / big } else { -len / big },
        };
        let line = Path::Line { from, to: from + dir * len };
        // The two paths stay within len²/(2·1e7) + rounding < 1e-6 m of each other at
        // equal fractions, so each touches at radius r before the other does at r − δ.
        let delta = 1e-6;
        let mut s = QueryScratch::new();
        let (ta, tl) = (first_contact(&w, &arc, R, &mut s), first_contact(&w, &line, R, &mut s));
        if let Some(tl_inner) = first_contact(&w, &line, R - delta, &mut s) {
            prop_assert!(ta.is_some_and(|t| t <= tl_inner + 1e-9), "arc {:?} line {}", ta, tl_inner);
        }
        if let Some(ta_inner) = first_contact(&w, &arc, R - delta, &mut s) {
            prop_assert!(tl.is_some_and(|t| t <= ta_inner + 1e-9), "line {:?} arc {}", tl, ta_inner);
        }
    }
}
