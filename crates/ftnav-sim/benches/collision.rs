//! Swept-circle collision queries in a maze-like world.
//!
//! The world is built here (not by the maze generator) so that the numbers stay comparable:
//! an 8 m × 4 m box, 40 of the 84 inner borders of a 7 × 7 grid of 8/7 m × 4/7 m cells,
//! and two slanted walls. Queries start at seeded random points with 0.14 m clearance.

use criterion::{criterion_group, criterion_main, Criterion};
use ftnav_sim::collision::{first_contact, min_distance, overlaps};
use ftnav_sim::geom::{Path, Segment, Vec2};
use ftnav_sim::rng::{stream, SimRng};
use ftnav_sim::world::{QueryScratch, World};
use rand::seq::SliceRandom;
use rand::Rng;
use std::hint::black_box;

const RADIUS: f64 = 0.09;
const AXLE: f64 = 0.115;
const SPEED_PER_UNIT: f64 = 0.00096;
const QUERIES: usize = 4096;

fn maze_like_world(seed: u64) -> World {
    let mut rng = stream(seed, &[0]);
    let (w, h) = (8.0, 4.0);
    let (cw, ch) = (w / 7.0, h / 7.0);
    let v = |x: f64, y: f64| Vec2::new(x, y);
    let mut walls = vec![
        Segment::new(v(0.0, 0.0), v(w, 0.0)),
        Segment::new(v(w, 0.0), v(w, h)),
        Segment::new(v(w, h), v(0.0, h)),
        Segment::new(v(0.0, h), v(0.0, 0.0)),
    ];
    let mut inner = Vec::new();
    for k in 1..7 {
        for j in 0..7 {
            let (k, j) = (k as f64, j as f64);
            inner.push(Segment::new(v(k * cw, j * ch), v(k * cw, (j + 1.0) * ch)));
            inner.push(Segment::new(v(j * cw, k * ch), v((j + 1.0) * cw, k * ch)));
        }
    }
    inner.shuffle(&mut rng);
    walls.extend_from_slice(&inner[..40]);
    walls.push(Segment::new(v(1.7, 0.8), v(2.3, 1.5)));
    walls.push(Segment::new(v(5.1, 3.3), v(6.0, 2.9)));
    World::new(walls).unwrap()
}

/// Seeded start points with 0.14 m clearance and random headings.
fn starts(world: &World, seed: u64) -> Vec<(Vec2, f64)> {
    let mut rng = stream(seed, &[1]);
    let b = world.bounds();
    let mut out = Vec::with_capacity(QUERIES);
    while out.len() < QUERIES {
        let p = Vec2::new(
            rng.random_range(b.min.x..b.max.x),
            rng.random_range(b.min.y..b.max.y),
        );
        if world.clearance(p) >= RADIUS + 0.05 {
            out.push((
                p,
                rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            ));
        }
    }
    out
}

/// The path of the centre for wheel speeds `(vl, vr)` (motor units) held for `dt` seconds.
fn motion(p: Vec2, heading: f64, vl: i32, vr: i32, dt: f64) -> Path {
    let v = 0.5 * (vl + vr) as f64 * SPEED_PER_UNIT;
    let w = (vr - vl) as f64 * SPEED_PER_UNIT / AXLE;
    if vl == vr {
        return Path::Line {
            from: p,
            to: p + Vec2::from_angle(heading) * (v * dt),
        };
    }
    let rs = v / w;
    let centre = p + Vec2::from_angle(heading).perp() * rs;
    let out = p - centre;
    Path::Arc {
        centre,
        radius: rs.abs(),
        start_angle: out.y.atan2(out.x),
        sweep: w * dt,
    }
}

fn paths(
    starts: &[(Vec2, f64)],
    seed: u64,
    make: impl Fn(&mut SimRng, Vec2, f64) -> Path,
) -> Vec<Path> {
    let mut rng = stream(seed, &[2]);
    starts.iter().map(|&(p, h)| make(&mut rng, p, h)).collect()
}

fn bench_collision(c: &mut Criterion) {
    let world = maze_like_world(7);
    let starts = starts(&world, 7);
    // A full-speed 4 s straight move: 0.192 m.
    let line_4s = paths(&starts, 1, |_, p, h| motion(p, h, 50, 50, 4.0));
    // 4 s arcs of forward wheel speeds in [5, 50] (at most 0.19 m, up to ~1.5 rad).
    let arc_4s = paths(&starts, 2, |rng, p, h| {
        let vl = rng.random_range(5..=50);
        let vr = loop {
            let vr = rng.random_range(5..=50);
            if vr != vl {
                break vr;
            }
        };
        motion(p, h, vl, vr, 4.0)
    });
    // 1 s perception moves of any wheel speeds (up to 0.05 m).
    let arc_1s = paths(&starts, 3, |rng, p, h| {
        let vl = rng.random_range(-50..=50);
        let vr = loop {
            let vr = rng.random_range(-50..=50);
            if vr != vl && vr != -vl {
                break vr;
            }
        };
        motion(p, h, vl, vr, 1.0)
    });
    // A 2 m line: a long step across several broadphase cells.
    let line_2m = paths(&starts, 4, |_, p, h| Path::Line {
        from: p,
        to: p + Vec2::from_angle(h) * 2.0,
    });

    let hits = |ps: &[Path]| {
        let mut s = QueryScratch::new();
        ps.iter()
            .filter(|p| first_contact(&world, p, RADIUS, &mut s).is_some())
            .count()
    };
    eprintln!(
        "contacts per {QUERIES} queries: line_4s {}, arc_4s {}, arc_1s {}, line_2m {}",
        hits(&line_4s),
        hits(&arc_4s),
        hits(&arc_1s),
        hits(&line_2m)
    );

    let mut group = c.benchmark_group("first_contact");
    for (name, ps) in [
        ("line_4s", &line_4s),
        ("arc_4s", &arc_4s),
        ("arc_1s", &arc_1s),
        ("line_2m", &line_2m),
    ] {
        let mut scratch = QueryScratch::new();
        let mut i = 0;
        group.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % QUERIES;
                first_contact(&world, black_box(&ps[i]), RADIUS, &mut scratch)
            })
        });
    }
    group.finish();

    let mut scratch = QueryScratch::new();
    let mut i = 0;
    c.bench_function("overlaps", |b| {
        b.iter(|| {
            i = (i + 1) % QUERIES;
            overlaps(&world, black_box(starts[i].0), RADIUS, &mut scratch)
        })
    });
    c.bench_function("min_distance", |b| {
        b.iter(|| {
            i = (i + 1) % QUERIES;
            min_distance(&world, black_box(starts[i].0), &mut scratch)
        })
    });
}

criterion_group!(benches, bench_collision);
criterion_main!(benches);
