//! Tests of the cone geometry, the ring walk, the rig and the sensor configuration.

use super::*;
use crate::geom::{wrap_angle, Segment};
use crate::rng::SimRng;
use rand::{Rng, SeedableRng};

const HALF: f64 = 20.0 * std::f64::consts::PI / 180.0;

fn seg(ax: f64, ay: f64, bx: f64, by: f64) -> Segment {
    Segment::new(Vec2::new(ax, ay), Vec2::new(bx, by))
}

fn world(segs: Vec<Segment>) -> World {
    World::new(segs).unwrap()
}

/// Range of a cone at the origin looking along +x, through every path.
fn range_x(segs: &[Segment]) -> f64 {
    let w = world(segs.to_vec());
    let cone = Cone::new(Vec2::ZERO, 0.0, HALF, 4.0);
    let mut scratch = QueryScratch::new();
    let ring = cone_range(&w, &cone, &mut scratch);
    assert_eq!(ring, cone_range_brute_force(segs, &cone));
    ring
}

fn close(a: f64, b: f64) {
    assert!((a - b).abs() < 1e-12, "{a} != {b}");
}

#[test]
fn facing_wall_reads_distance_from_the_rim() {
    let w = world(vec![seg(2.0, -1.0, 2.0, 1.0)]);
    let mut scratch = QueryScratch::new();
    let r = true_ranges(
        &w,
        &Pose::new(0.0, 0.0, 0.0),
        &SensorConfig::default(),
        0.09,
        &mut scratch,
    );
    close(r[1], 1.91);
    assert_eq!((r[0], r[2]), (4.0, 4.0));
    close(range_x(&[seg(2.0, -1.0, 2.0, 1.0)]), 2.0);
}

#[test]
fn aperture_edge_is_sharp() {
    let radial = |deg: f64| {
        let u = Vec2::from_angle(deg.to_radians());
        Segment::new(u * 1.0, u * 1.5)
    };
    assert_eq!(range_x(&[radial(21.0)]), 4.0);
    assert_eq!(range_x(&[radial(-21.0)]), 4.0);
    close(range_x(&[radial(19.0)]), 1.0);
    close(range_x(&[radial(-19.0)]), 1.0);
}

#[test]
fn slanted_wall_is_nearest_on_the_boundary_ray() {
    // The line x + y = 2: its foot (1, 1) is at 45°, outside the cone, so the nearest
    // point seen lies on the upper boundary ray, t (cos 20°, sin 20°).
    let expected = 2.0 / (HALF.cos() + HALF.sin());
    close(range_x(&[seg(0.5, 1.5, 2.5, -0.5)]), expected);
    // A horizontal wall above the sensor, reaching behind it: seen at 0.5 / sin 20°.
    close(range_x(&[seg(-2.0, 0.5, 3.0, 0.5)]), 0.5 / HALF.sin());
}

#[test]
fn walls_behind_or_beyond_are_not_seen() {
    assert_eq!(range_x(&[seg(4.2, -1.0, 4.2, 1.0)]), 4.0);
    close(range_x(&[seg(3.8, -1.0, 3.8, 1.0)]), 3.8);
    assert_eq!(range_x(&[seg(-1.0, -3.0, -1.0, 3.0)]), 4.0);
    // The line y = x − 0.5 starts behind the apex and crosses the lower boundary ray.
    close(
        range_x(&[seg(-0.5, -1.0, 1.5, 1.0)]),
        0.5 / (HALF.cos() + HALF.sin()),
    );
    // A wall through the apex reads zero.
    assert_eq!(range_x(&[seg(-2.0, 0.0, 2.0, 0.0)]), 0.0);
}

#[test]
fn robot_cones_are_right_front_left() {
    let c = robot_cones(&Pose::new(1.0, 2.0, FRAC_PI_2), 0.09, HALF, 4.0);
    let apexes = [
        Vec2::new(1.09, 2.0),
        Vec2::new(1.0, 2.09),
        Vec2::new(0.91, 2.0),
    ];
    let dirs = [0.0, FRAC_PI_2, std::f64::consts::PI];
    for i in 0..3 {
        assert!(
            c[i].apex().dist(apexes[i]) < 1e-12,
            "{i}: {:?}",
            c[i].apex()
        );
        close(c[i].direction(), dirs[i]);
        assert!(c[i].axis().dist(Vec2::from_angle(dirs[i])) < 1e-12);
    }
    // Sensors set 4 cm inside the rim of a 9 cm robot sit 5 cm from the centre.
    let inset = SensorConfig {
        mount_inset: 0.04,
        ..SensorConfig::default()
    };
    let front = SensorRig::new(&inset, 0.09).cones(&Pose::new(1.0, 2.0, 0.0))[1];
    assert!(front.apex().dist(Vec2::new(1.05, 2.0)) < 1e-12);
    // In a corridor with the right wall nearer than the left one: the front cone first
    // meets the right wall on its boundary ray.
    let w = world(vec![
        seg(-3.0, -0.5, 3.0, -0.5),
        seg(-3.0, 1.0, 3.0, 1.0),
        seg(2.0, -0.5, 2.0, 1.0),
    ]);
    let r = true_ranges(
        &w,
        &Pose::new(0.0, 0.0, 0.0),
        &SensorConfig::default(),
        0.09,
        &mut QueryScratch::new(),
    );
    close(r[0], 0.41);
    close(r[1], 0.5 / HALF.sin());
    close(r[2], 0.91);
}

#[test]
fn sector_box_holds_the_arc() {
    let c = Cone::new(Vec2::new(1.0, 1.0), 0.1, HALF, 2.0);
    let b = c.bounds().inflated(1e-12);
    for i in 0..=100 {
        let a = 0.1 - HALF + 2.0 * HALF * i as f64 / 100.0;
        let p = Vec2::new(1.0, 1.0) + Vec2::from_angle(a) * 2.0;
        assert!(b.contains(p), "{p:?}");
    }
    // The arc crosses +x, so the box reaches x = 3; it spans the boundary rays in y and
    // starts at the apex in x.
    close(c.bounds().max.x, 3.0);
    close(c.bounds().min.x, 1.0);
    close(c.bounds().max.y, 1.0 + 2.0 * (0.1 + HALF).sin());
    close(c.bounds().min.y, 1.0 + 2.0 * (0.1 - HALF).sin());
    // Looking along −y, the box is symmetric about x = 1 and reaches y = −1.
    let down = Cone::new(Vec2::new(1.0, 1.0), -FRAC_PI_2, HALF, 2.0).bounds();
    close(down.min.y, -1.0);
    close(down.max.y, 1.0);
    close(down.max.x - 1.0, 2.0 * HALF.sin());
    close(1.0 - down.min.x, 2.0 * HALF.sin());
    assert!(c.contains(Vec2::new(2.0, 1.0)) && !c.contains(Vec2::new(1.0, 2.0)));
}

/// Independent exact range: the nearest point of a segment within a wedge is its foot
/// of perpendicular, an end point or a crossing with a boundary ray; inside-tests by
/// angle.
fn oracle(segs: &[Segment], apex: Vec2, dir: f64, half: f64, max: f64) -> f64 {
    let inside = |p: Vec2| {
        let v = p - apex;
        v.norm_sq() == 0.0 || wrap_angle(v.y.atan2(v.x) - dir).abs() <= half + 1e-12
    };
    let mut best = max;
    for s in segs {
        let mut pts = vec![s.a, s.b, s.closest_point(apex)];
        for side in [-1.0, 1.0] {
            let u = Vec2::from_angle(dir + side * half);
            let e = s.b - s.a;
            let den = u.cross(e);
            if den != 0.0 {
                let t = (s.a - apex).cross(e) / den;
                let q = (s.a - apex).cross(u) / den;
                if t >= 0.0 && (0.0..=1.0).contains(&q) {
                    pts.push(apex + u * t);
                }
            }
        }
        for p in pts {
            if inside(p) {
                best = best.min(p.dist(apex));
            }
        }
    }
    best
}

#[test]
fn ring_walk_matches_brute_force_and_oracle_on_random_worlds() {
    let mut rng = SimRng::seed_from_u64(0x5E45);
    let mut scratch = QueryScratch::new();
    for _ in 0..40 {
        let n = rng.random_range(1..60);
        let segs: Vec<Segment> = (0..n)
            .map(|_| {
                let a = Vec2::new(rng.random_range(-1.0..9.0), rng.random_range(-1.0..5.0));
                let d = Vec2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
                Segment::new(a, a + d)
            })
            .collect();
        let w = world(segs.clone());
        for _ in 0..200 {
            // Apexes also outside the walls' box, to exercise the clamped walk.
            let apex = Vec2::new(rng.random_range(-3.0..11.0), rng.random_range(-3.0..7.0));
            let dir = rng.random_range(-4.0..4.0);
            let half = rng.random_range(0.05..FRAC_PI_2);
            let max = rng.random_range(0.2..6.0);
            let cone = Cone::new(apex, dir, half, max);
            let ring = cone_range(&w, &cone, &mut scratch);
            assert_eq!(ring, cone_range_brute_force(&segs, &cone));
            let o = oracle(&segs, apex, wrap_angle(dir), half, max);
            assert!((ring - o).abs() < 1e-9, "ring {ring} oracle {o} {cone:?}");
        }
    }
}

#[test]
fn ring_walk_matches_brute_force_among_dense_clutter_and_maze_walls() {
    // Many short walls, so that the first hit is often beaten by one in a later ring;
    // and walls on a 7 × 7 maze lattice, the layout the simulator runs in.
    let mut rng = SimRng::seed_from_u64(0xC1u64);
    let clutter: Vec<Segment> = (0..400)
        .map(|_| {
            let a = Vec2::new(rng.random_range(0.0..8.0), rng.random_range(0.0..4.0));
            let d = Vec2::from_angle(rng.random_range(0.0..6.3)) * rng.random_range(0.02..0.3);
            Segment::new(a, a + d)
        })
        .collect();
    let (w, h) = (8.0 / 7.0, 4.0 / 7.0);
    let mut lattice = Vec::new();
    for i in 0..=7 {
        for j in 0..7 {
            let (x, y) = (i as f64 * w, j as f64 * h);
            if i == 0 || i == 7 || rng.random::<f64>() < 0.4 {
                lattice.push(seg(x, y, x, y + h));
            }
            let (x, y) = (j as f64 * w, i as f64 * h);
            if i == 0 || i == 7 || rng.random::<f64>() < 0.4 {
                lattice.push(seg(x, y, x + w, y));
            }
        }
    }
    let mut scratch = QueryScratch::new();
    for segs in [clutter, lattice] {
        let w = world(segs.clone());
        for _ in 0..3000 {
            let apex = Vec2::new(rng.random_range(0.0..8.0), rng.random_range(0.0..4.0));
            let cone = Cone::new(apex, rng.random_range(-3.2..3.2), HALF, 4.0);
            let ring = cone_range(&w, &cone, &mut scratch);
            assert_eq!(ring, cone_range_brute_force(&segs, &cone), "{cone:?}");
        }
    }
}

#[test]
fn config_errors_name_the_field() {
    let field = |cfg: &SensorConfig| match cfg.validate().unwrap_err() {
        ConfigError::Invalid { field, .. } => field,
        e => panic!("{e}"),
    };
    assert!(SensorConfig::default().validate().is_ok());
    close(SensorConfig::default().half_angle(), HALF);
    let with = |f: fn(&mut SensorConfig)| {
        let mut c = SensorConfig::default();
        f(&mut c);
        c
    };
    assert_eq!(field(&with(|c| c.aperture_deg = 0.0)), "aperture_deg");
    assert_eq!(field(&with(|c| c.aperture_deg = 190.0)), "aperture_deg");
    assert_eq!(field(&with(|c| c.max_range = -1.0)), "max_range");
    assert_eq!(field(&with(|c| c.mount_inset = f64::NAN)), "mount_inset");
    assert_eq!(field(&with(|c| c.noise.w_short = -0.1)), "noise.w_short");
    assert_eq!(field(&with(|c| c.noise.w_hit = 0.8)), "noise.w_hit");
    assert_eq!(
        field(&with(|c| c.noise.sigma_hit = -0.01)),
        "noise.sigma_hit"
    );
    assert_eq!(
        field(&with(|c| c.noise.lambda_short = 0.0)),
        "noise.lambda_short"
    );
    let parsed: SensorConfig =
        toml::from_str("aperture_deg = 30.0\n[noise]\nenabled = false").unwrap();
    assert_eq!(parsed.aperture_deg, 30.0);
    assert_eq!(parsed.max_range, 4.0);
    assert!(!parsed.noise.enabled);
    assert!(toml::from_str::<SensorConfig>("range = 3.0").is_err());
}
