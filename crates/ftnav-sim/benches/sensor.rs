//! Ultrasonic range queries in a maze-like world: one cone through the ring walk (the
//! library's `cone_range`), through the world's box query over the sector's bounding box,
//! and by brute force; the three-sensor reading; and the beam noise sampler.
//!
//! The world is built here (not by the maze generator) so that the numbers do not move
//! when the generator changes: an 8 m × 4 m box split into 7 × 7 cells, a perfect maze
//! carved by a seeded depth-first search (36 inner walls, 28 outer ones), plus two slanted
//! walls. Poses are seeded, uniformly random, at least 0.11 m from every wall.

use criterion::{criterion_group, criterion_main, Criterion};
use ftnav_sim::geom::{Pose, Segment, Vec2};
use ftnav_sim::rng::{stream, SimRng};
use ftnav_sim::sensor::{
    cone_range, cone_range_brute_force, robot_cones, true_ranges, BeamNoiseConfig, Cone,
    SensorConfig, SensorRig,
};
use ftnav_sim::world::{QueryScratch, World};
use rand::Rng;
use std::hint::black_box;

const COLS: usize = 7;
const ROWS: usize = 7;
const CELL_W: f64 = 8.0 / COLS as f64;
const CELL_H: f64 = 4.0 / ROWS as f64;
const ROBOT_RADIUS: f64 = 0.09;
const N_POSES: usize = 1024;

/// Walls of a perfect 7 × 7 maze over the 8 m × 4 m box, carved by randomised DFS.
fn maze(rng: &mut SimRng) -> Vec<Segment> {
    // east[r][c]: wall between (c, r) and (c + 1, r); north[r][c]: between (c, r) and (c, r + 1).
    let mut east = [[true; COLS]; ROWS];
    let mut north = [[true; COLS]; ROWS];
    let mut seen = [[false; COLS]; ROWS];
    let mut stack = vec![(0usize, 0usize)];
    seen[0][0] = true;
    while let Some(&(c, r)) = stack.last() {
        let mut next = Vec::new();
        if c + 1 < COLS && !seen[r][c + 1] {
            next.push((c + 1, r));
        }
        if c > 0 && !seen[r][c - 1] {
            next.push((c - 1, r));
        }
        if r + 1 < ROWS && !seen[r + 1][c] {
            next.push((c, r + 1));
        }
        if r > 0 && !seen[r - 1][c] {
            next.push((c, r - 1));
        }
        if next.is_empty() {
            stack.pop();
            continue;
        }
        let (nc, nr) = next[rng.random_range(0..next.len())];
        match (nc as isize - c as isize, nr as isize - r as isize) {
            (1, 0) => east[r][c] = false,
            (-1, 0) => east[r][nc] = false,
            (0, 1) => north[r][c] = false,
            _ => north[nr][c] = false,
        }
        seen[nr][nc] = true;
        stack.push((nc, nr));
    }
    let p = |c: usize, r: usize| Vec2::new(c as f64 * CELL_W, r as f64 * CELL_H);
    let mut walls = Vec::new();
    for r in 0..ROWS {
        for c in 0..COLS {
            if c + 1 < COLS && east[r][c] {
                walls.push(Segment::new(p(c + 1, r), p(c + 1, r + 1)));
            }
            if r + 1 < ROWS && north[r][c] {
                walls.push(Segment::new(p(c, r + 1), p(c + 1, r + 1)));
            }
        }
    }
    for c in 0..COLS {
        walls.push(Segment::new(p(c, 0), p(c + 1, 0)));
        walls.push(Segment::new(p(c, ROWS), p(c + 1, ROWS)));
    }
    for r in 0..ROWS {
        walls.push(Segment::new(p(0, r), p(0, r + 1)));
        walls.push(Segment::new(p(COLS, r), p(COLS, r + 1)));
    }
    walls.push(Segment::new(Vec2::new(1.6, 1.2), Vec2::new(2.1, 1.6)));
    walls.push(Segment::new(Vec2::new(5.9, 2.4), Vec2::new(6.5, 2.75)));
    walls
}

/// The range through the world's box query: every wall listed under the sector's bounding
/// box, gathered into `buf` (a reused buffer) and tested exactly.
fn cone_range_box(
    world: &World,
    cone: &Cone,
    scratch: &mut QueryScratch,
    buf: &mut Vec<Segment>,
) -> f64 {
    buf.clear();
    let segs = world.segments();
    buf.extend(
        world
            .candidates(&cone.bounds(), scratch)
            .iter()
            .map(|&i| segs[i as usize]),
    );
    cone_range_brute_force(buf, cone)
}

/// The bench world and seeded poses clear of every wall.
fn setup() -> (World, Vec<Pose>) {
    let mut rng = stream(2019, &[1]);
    let world = World::new(maze(&mut rng)).expect("valid maze");
    let mut poses = Vec::with_capacity(N_POSES);
    while poses.len() < N_POSES {
        let p = Vec2::new(rng.random_range(0.0..8.0), rng.random_range(0.0..4.0));
        if world.clearance(p) >= ROBOT_RADIUS + 0.02 {
            let theta = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            poses.push(Pose::new(p.x, p.y, theta));
        }
    }
    (world, poses)
}

fn bench_sensor(c: &mut Criterion) {
    let (world, poses) = setup();
    let cfg = SensorConfig::default();
    let half = cfg.half_angle();
    let cones: Vec<Cone> = poses
        .iter()
        .flat_map(|p| robot_cones(p, ROBOT_RADIUS, half, cfg.max_range))
        .collect();
    let mut scratch = QueryScratch::new();
    let mut buf = Vec::new();
    let n = cones.len();

    // Same answers everywhere, and the mean reading for context.
    let mut mean = 0.0;
    for cone in &cones {
        let r = cone_range(&world, cone, &mut scratch);
        assert_eq!(r, cone_range_brute_force(world.segments(), cone));
        assert_eq!(r, cone_range_box(&world, cone, &mut scratch, &mut buf));
        mean += r / n as f64;
    }
    eprintln!(
        "sensor bench: {} walls, {} cones, mean true range {mean:.3} m",
        world.segments().len(),
        n
    );

    let mut g = c.benchmark_group("cone_range");
    let mut i = 0;
    g.bench_function("ring_walk", |b| {
        b.iter(|| {
            i = (i + 1) % n;
            cone_range(&world, black_box(&cones[i]), &mut scratch)
        })
    });
    g.bench_function("box_candidates", |b| {
        b.iter(|| {
            i = (i + 1) % n;
            cone_range_box(&world, black_box(&cones[i]), &mut scratch, &mut buf)
        })
    });
    g.bench_function("brute_force", |b| {
        b.iter(|| {
            i = (i + 1) % n;
            cone_range_brute_force(world.segments(), black_box(&cones[i]))
        })
    });
    g.finish();

    let mut j = 0;
    c.bench_function("robot_cones", |b| {
        b.iter(|| {
            j = (j + 1) % N_POSES;
            robot_cones(black_box(&poses[j]), ROBOT_RADIUS, half, cfg.max_range)
        })
    });
    c.bench_function("true_ranges", |b| {
        b.iter(|| {
            j = (j + 1) % N_POSES;
            true_ranges(
                &world,
                black_box(&poses[j]),
                &cfg,
                ROBOT_RADIUS,
                &mut scratch,
            )
        })
    });

    let rig = SensorRig::new(&cfg, ROBOT_RADIUS);
    c.bench_function("rig_true_ranges", |b| {
        b.iter(|| {
            j = (j + 1) % N_POSES;
            rig.true_ranges(&world, black_box(&poses[j]), &mut scratch)
        })
    });

    let noise = BeamNoiseConfig::default();
    let mut rng = stream(2019, &[2]);
    let mut k = 0;
    c.bench_function("beam_sample", |b| {
        b.iter(|| {
            k = (k + 1) % 7;
            noise.sample(black_box(k as f64 * 0.6), 4.0, &mut rng)
        })
    });
}

criterion_group!(benches, bench_sensor);
criterion_main!(benches);
