//! Random collision-free start poses.
//!
//! A start position is drawn uniformly from the world's bounding box and kept if every wall
//! is at least `clearance` away (rejection sampling); the heading is uniform in (−π, π].
//! Worlds whose walls do not enclose their whole bounding box (an L-shaped room in a map
//! file, say) can yield positions outside the walls: give such maps a fixed `start`.

use crate::geom::{Aabb, Pose, Vec2};
use crate::world::{QueryScratch, World};
use rand::Rng;
use std::f64::consts::{PI, TAU};
use thiserror::Error;

/// Free space kept around the robot footprint at the start (metres): the start clearance is
/// the robot radius (0.09 m) plus this margin, 0.14 m in all.
pub const DEFAULT_START_MARGIN: f64 = 0.05;

/// Number of candidate positions tried before giving up.
pub const MAX_START_TRIES: u32 = 10_000;

/// Errors drawing a start pose.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum StartError {
    /// No candidate position was clear of the walls.
    #[error("no position with {clearance} m clearance from every wall found in {tries} tries")]
    NoFreeSpace {
        /// The clearance asked for (metres).
        clearance: f64,
        /// The number of positions tried.
        tries: u32,
    },
    /// The clearance is negative or not finite.
    #[error("start clearance must be a finite number ≥ 0, got {clearance}")]
    InvalidClearance {
        /// The clearance given.
        clearance: f64,
    },
}

/// A uniformly random pose whose position is at least `clearance` from every wall, with a
/// uniformly random heading in (−π, π]. See [`sample_start_pose_with`] to reuse query scratch.
pub fn sample_start_pose(
    world: &World,
    clearance: f64,
    rng: &mut impl Rng,
) -> Result<Pose, StartError> {
    sample_start_pose_with(world, clearance, rng, &mut QueryScratch::new())
}

/// [`sample_start_pose`] with caller-provided broadphase scratch (no allocation once the
/// scratch has been used with this world).
pub fn sample_start_pose_with(
    world: &World,
    clearance: f64,
    rng: &mut impl Rng,
    scratch: &mut QueryScratch,
) -> Result<Pose, StartError> {
    if !(clearance.is_finite() && clearance >= 0.0) {
        return Err(StartError::InvalidClearance { clearance });
    }
    let b = world.bounds();
    for _ in 0..MAX_START_TRIES {
        let x = b.min.x + rng.random::<f64>() * b.width();
        let y = b.min.y + rng.random::<f64>() * b.height();
        if is_clear(world, Vec2::new(x, y), clearance, scratch) {
            // u ∈ [0, 1) maps to (−π, π]; Pose::new folds a rounded −π onto π.
            let theta = PI - TAU * rng.random::<f64>();
            return Ok(Pose::new(x, y, theta));
        }
    }
    Err(StartError::NoFreeSpace {
        clearance,
        tries: MAX_START_TRIES,
    })
}

/// Whether every wall is at least `clearance` from `p` (exact segment distances over the
/// broadphase candidates of the box `p ± clearance`).
pub fn is_clear(world: &World, p: Vec2, clearance: f64, scratch: &mut QueryScratch) -> bool {
    let region = Aabb::new(p, p).inflated(clearance);
    let walls = world.segments();
    world
        .candidates(&region, scratch)
        .iter()
        .all(|&i| walls[i as usize].distance_to(p) >= clearance)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SimRng;
    use crate::world::arena::box_arena;
    use crate::world::maze::{Maze, MazeConfig};
    use rand::SeedableRng;

    const CLEARANCE: f64 = 0.09 + DEFAULT_START_MARGIN;

    #[test]
    fn poses_are_clear_and_inside_the_maze() {
        let world = Maze::generate(&MazeConfig::default(), 11).to_world();
        let mut rng = SimRng::seed_from_u64(1);
        let mut scratch = QueryScratch::new();
        for _ in 0..2000 {
            let p = sample_start_pose_with(&world, CLEARANCE, &mut rng, &mut scratch).unwrap();
            assert!(world.clearance(p.position()) >= CLEARANCE, "{p:?}");
            assert!(p.x > 0.0 && p.x < 8.0 && p.y > 0.0 && p.y < 4.0, "{p:?}");
            assert!(p.theta > -PI && p.theta <= PI);
        }
    }

    #[test]
    fn same_seed_same_pose() {
        let world = Maze::generate(&MazeConfig::default(), 2).to_world();
        let draw = |seed| {
            let mut rng = SimRng::seed_from_u64(seed);
            (0..5)
                .map(|_| sample_start_pose(&world, CLEARANCE, &mut rng).unwrap())
                .collect::<Vec<_>>()
        };
        assert_eq!(draw(9), draw(9));
        assert_ne!(draw(9), draw(10));
    }

    #[test]
    fn impossible_clearance_is_an_error() {
        // No point of a 1 m square is more than 0.5 m from its walls.
        let world = box_arena(1.0, 1.0);
        let mut rng = SimRng::seed_from_u64(0);
        assert_eq!(
            sample_start_pose(&world, 0.6, &mut rng),
            Err(StartError::NoFreeSpace {
                clearance: 0.6,
                tries: MAX_START_TRIES
            })
        );
        for bad in [-0.1, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                sample_start_pose(&world, bad, &mut rng),
                Err(StartError::InvalidClearance { .. })
            ));
        }
    }

    #[test]
    fn a_tight_clearance_still_lands_in_the_tiny_free_square() {
        // Clearance 0.45 in a 1 m square leaves the 0.1 m square around the centre: 1% of
        // the area, so 10 000 tries find it.
        let world = box_arena(1.0, 1.0);
        let mut rng = SimRng::seed_from_u64(3);
        let p = sample_start_pose(&world, 0.45, &mut rng).unwrap();
        assert!(
            (p.x - 0.5).abs() <= 0.05 && (p.y - 0.5).abs() <= 0.05,
            "{p:?}"
        );
    }

    #[test]
    fn headings_and_positions_are_uniform() {
        let world = box_arena(2.0, 1.0);
        let mut rng = SimRng::seed_from_u64(5);
        let n = 16_000;
        let mut bins = [0u32; 8];
        let mut left = 0u32;
        for _ in 0..n {
            let p = sample_start_pose(&world, 0.1, &mut rng).unwrap();
            let k = ((p.theta + PI) / TAU * 8.0).floor() as usize;
            bins[k.min(7)] += 1;
            left += (p.x < 1.0) as u32;
        }
        // 2000 per bin, σ ≈ 42; the free region is symmetric about x = 1.
        for b in bins {
            assert!((1800..=2200).contains(&b), "{bins:?}");
        }
        assert!((7600..=8400).contains(&left), "{left}");
    }
}
