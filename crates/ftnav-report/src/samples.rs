//! Sample data for figures: a small world and made-up result entries. The figure tests
//! draw them, and so does the gallery example (`cargo run -p ftnav-report --example
//! gallery`), so both show the same inputs.

use crate::results::{Distribution, Histogram, MeanMedian, ResultEntry, StepsSurvived};
use ftnav_sim::{Segment, Vec2, World};

/// A 2 m × 1 m box of two 1 m cells, split by a wall with a 0.4 m opening at the top.
pub fn small_world() -> World {
    let s = |ax, ay, bx, by| Segment::new(Vec2::new(ax, ay), Vec2::new(bx, by));
    World::new(vec![
        s(0.0, 0.0, 2.0, 0.0),
        s(2.0, 0.0, 2.0, 1.0),
        s(2.0, 1.0, 0.0, 1.0),
        s(0.0, 1.0, 0.0, 0.0),
        s(1.0, 0.0, 1.0, 0.6),
    ])
    .expect("a valid world")
}

/// A made-up entry with the given histogram counts (bins of 10 steps) and survival rate.
pub fn entry(policy: &str, fault: &str, counts: Vec<u64>, survival: f64) -> ResultEntry {
    let episodes = counts.iter().sum::<u64>() as usize;
    let cols = 80;
    let rows = 40;
    let coverage_map = (0..cols * rows)
        .map(|i| ((i % cols) * (i / cols) % 7) as u32)
        .collect();
    ResultEntry {
        policy: policy.to_owned(),
        fault: fault.to_owned(),
        xi: Default::default(),
        detection: Default::default(),
        episodes,
        maze_seeds: vec![1],
        survival_rate: survival,
        survival_ci95: [(survival - 0.08).max(0.0), (survival + 0.07).min(1.0)],
        steps_survived: StepsSurvived {
            mean: 40.0,
            median: 50.0,
            histogram: Histogram {
                bin_width: 10.0,
                counts,
            },
        },
        seconds_survived: MeanMedian {
            mean: 160.0,
            median: 200.0,
        },
        distance_m: Distribution {
            mean: 10.0,
            median: 11.0,
            q1: 8.0,
            q3: 12.0,
            min: 1.0,
            max: 14.0,
        },
        coverage_cells: MeanMedian {
            mean: 9.0,
            median: 9.0,
        },
        map_cells: MeanMedian {
            mean: 120.0,
            median: 110.0,
        },
        net_displacement_m: MeanMedian {
            mean: 2.0,
            median: 1.5,
        },
        mean_return: 100.0,
        coverage_map,
    }
}
