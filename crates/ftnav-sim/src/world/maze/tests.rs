//! Tests of the maze generators and of the maze walls.

use super::*;
use std::collections::VecDeque;

fn cfg(cols: usize, rows: usize, width: f64, height: f64) -> MazeConfig {
    MazeConfig {
        cols,
        rows,
        width,
        height,
        ..MazeConfig::default()
    }
}

/// Number of cells reachable from (0, 0) through open passages.
fn reachable(m: &Maze) -> usize {
    let mut seen = vec![false; m.cols() * m.rows()];
    let mut queue = VecDeque::from([(0usize, 0usize)]);
    seen[0] = true;
    let mut count = 0;
    while let Some((c, r)) = queue.pop_front() {
        count += 1;
        for d in Direction::ALL {
            if m.is_open(c, r, d) {
                let (dc, dr) = d.offset();
                let (nc, nr) = (c.wrapping_add_signed(dc), r.wrapping_add_signed(dr));
                if !seen[nr * m.cols() + nc] {
                    seen[nr * m.cols() + nc] = true;
                    queue.push_back((nc, nr));
                }
            }
        }
    }
    count
}

fn on_a_wall(walls: &[Segment], p: Vec2) -> bool {
    walls.iter().any(|s| s.distance_to(p) < 1e-9)
}

/// Checks that `m` is perfect and that its merged walls are exactly its closed borders.
fn check_maze(m: &Maze) {
    let (cols, rows) = (m.cols(), m.rows());
    assert_eq!(m.passages().count(), cols * rows - 1);
    assert_eq!(reachable(m), cols * rows, "all cells reachable");
    // Passages are symmetric.
    for r in 0..rows {
        for c in 0..cols {
            for d in Direction::ALL {
                let (dc, dr) = d.offset();
                let (nc, nr) = (c as isize + dc, r as isize + dr);
                let inside = nc >= 0 && nr >= 0 && (nc as usize) < cols && (nr as usize) < rows;
                if !inside {
                    assert!(!m.is_open(c, r, d), "outer side open at ({c}, {r}) {d:?}");
                } else {
                    assert_eq!(
                        m.is_open(c, r, d),
                        m.is_open(nc as usize, nr as usize, d.opposite())
                    );
                }
            }
        }
    }
    let walls = m.walls();
    let (w, h) = m.cell_size();
    let mut closed = 0usize;
    let mut closed_length = 0.0;
    // Horizontal borders: south side of cell (c, r), and the top line.
    for r in 0..=rows {
        for c in 0..cols {
            let mid = Vec2::new((c as f64 + 0.5) * w, r as f64 * h);
            let is_closed = r == 0 || r == rows || !m.is_open(c, r, Direction::South);
            assert_eq!(
                on_a_wall(&walls, mid),
                is_closed,
                "horizontal border ({c}, {r})"
            );
            closed += is_closed as usize;
            closed_length += if is_closed { w } else { 0.0 };
        }
    }
    for c in 0..=cols {
        for r in 0..rows {
            let mid = Vec2::new(c as f64 * w, (r as f64 + 0.5) * h);
            let is_closed = c == 0 || c == cols || !m.is_open(c, r, Direction::West);
            assert_eq!(
                on_a_wall(&walls, mid),
                is_closed,
                "vertical border ({c}, {r})"
            );
            closed += is_closed as usize;
            closed_length += if is_closed { h } else { 0.0 };
        }
    }
    // Every border is either a passage or closed.
    assert_eq!(
        closed + cols * rows - 1,
        cols * (rows + 1) + rows * (cols + 1)
    );
    // No overlaps: the walls' total length is that of the closed borders.
    let total: f64 = walls.iter().map(Segment::length).sum();
    assert!(
        (total - closed_length).abs() < 1e-9,
        "{total} vs {closed_length}"
    );
    // Maximal merging: no two walls on the same line share an end point.
    for (i, a) in walls.iter().enumerate() {
        for b in &walls[i + 1..] {
            let same_line = (a.a.y == a.b.y && b.a.y == b.b.y && a.a.y == b.a.y)
                || (a.a.x == a.b.x && b.a.x == b.b.x && a.a.x == b.a.x);
            let touch = a.a == b.b || a.b == b.a || a.a == b.a || a.b == b.b;
            assert!(!(same_line && touch), "unmerged walls {a:?} {b:?}");
        }
    }
    // The outer boundary is four whole segments.
    let (width, height) = m.size();
    for side in [
        Segment::new(Vec2::new(0.0, 0.0), Vec2::new(width, 0.0)),
        Segment::new(Vec2::new(0.0, height), Vec2::new(width, height)),
        Segment::new(Vec2::new(0.0, 0.0), Vec2::new(0.0, height)),
        Segment::new(Vec2::new(width, 0.0), Vec2::new(width, height)),
    ] {
        assert!(walls.contains(&side), "missing outer side {side:?}");
    }
    let world = m.to_world();
    assert_eq!(world.bounds().min, Vec2::ZERO);
    assert_eq!(world.bounds().max, Vec2::new(width, height));
}

#[test]
fn default_is_the_papers_maze() {
    let c = MazeConfig::default();
    assert_eq!((c.cols, c.rows, c.width, c.height), (7, 7, 8.0, 4.0));
    let m = Maze::generate(&c, 1);
    let (w, h) = m.cell_size();
    assert!((w - 8.0 / 7.0).abs() < 1e-15 && (h - 4.0 / 7.0).abs() < 1e-15);
    // Column 6 spans [48/7, 8]: its centre is at 52/7; row 0 spans [0, 4/7].
    let c = m.cell_centre(6, 0);
    assert!((c.x - 52.0 / 7.0).abs() < 1e-12 && (c.y - 2.0 / 7.0).abs() < 1e-12);
}

#[test]
fn mazes_are_perfect_for_many_seeds() {
    for algorithm in [MazeAlgorithm::Backtracker, MazeAlgorithm::Wilson] {
        let c = MazeConfig {
            algorithm,
            ..MazeConfig::default()
        };
        for seed in 0..500 {
            check_maze(&Maze::generate(&c, seed));
        }
    }
}

#[test]
fn backtracker_mazes_have_fewer_dead_ends_than_uniform_ones() {
    // Dead ends: cells with one passage. DFS mazes are known to have about 10 % of
    // cells as dead ends, uniform spanning trees about 30 %.
    let dead_ends = |algorithm| {
        let c = MazeConfig {
            algorithm,
            ..MazeConfig::default()
        };
        (0..200)
            .map(|seed| {
                let m = Maze::generate(&c, seed);
                m.open.iter().filter(|o| o.count_ones() == 1).count()
            })
            .sum::<usize>()
    };
    let (dfs, wilson) = (
        dead_ends(MazeAlgorithm::Backtracker),
        dead_ends(MazeAlgorithm::Wilson),
    );
    assert!(dfs * 2 < wilson, "dfs {dfs} wilson {wilson}");
}

#[test]
fn other_sizes_are_perfect() {
    for (cols, rows, width, height) in [
        (1, 1, 1.0, 1.0),
        (2, 3, 2.0, 3.0),
        (20, 10, 8.0, 4.0),
        (1, 9, 0.5, 4.0),
        (9, 1, 4.0, 0.5),
    ] {
        for seed in 0..20 {
            for algorithm in [MazeAlgorithm::Backtracker, MazeAlgorithm::Wilson] {
                let c = MazeConfig {
                    algorithm,
                    ..cfg(cols, rows, width, height)
                };
                check_maze(&Maze::generate(&c, seed));
            }
        }
    }
}

#[test]
fn the_largest_maze_is_perfect() {
    let m = Maze::generate(&cfg(200, 200, 1000.0, 1000.0), 7);
    assert_eq!(m.passages().count(), 200 * 200 - 1);
    assert_eq!(reachable(&m), 200 * 200);
    // Closed borders: all 2 · 200 · 201 borders but the passages, each 5 m long.
    let closed = 2 * 200 * 201 - (200 * 200 - 1);
    let total: f64 = m.walls().iter().map(Segment::length).sum();
    assert!((total - 5.0 * closed as f64).abs() < 1e-6, "{total}");
}

#[test]
fn a_single_cell_is_a_closed_box() {
    let m = Maze::generate(&cfg(1, 1, 2.0, 1.0), 0);
    assert_eq!(m.passages().count(), 0);
    assert_eq!(m.walls().len(), 4);
    assert_eq!(m.to_string(), "+---+\n|   |\n+---+");
}

#[test]
fn two_cells_have_one_passage_and_six_walls() {
    // The only spanning tree opens the single inner border; the top and bottom lines
    // become single 2 m segments.
    let m = Maze::generate(&cfg(2, 1, 2.0, 1.0), 5);
    assert_eq!(
        m.passages().collect::<Vec<_>>(),
        [((0, 0), Direction::East)]
    );
    assert_eq!(m.walls().len(), 4);
    assert_eq!(m.to_string(), "+---+---+\n|       |\n+---+---+");
}

#[test]
fn same_seed_same_maze_and_seeds_differ() {
    let c = MazeConfig::default();
    assert_eq!(Maze::generate(&c, 42), Maze::generate(&c, 42));
    assert_eq!(
        Maze::generate(&c, 42).walls(),
        Maze::generate(&c, 42).walls()
    );
    let mazes: Vec<Maze> = (0..50).map(|s| Maze::generate(&c, s)).collect();
    let mut distinct = 0;
    for (i, a) in mazes.iter().enumerate() {
        distinct += mazes[i + 1..].iter().all(|b| a != b) as usize;
    }
    // A 7 × 7 grid has about 10^19 spanning trees: repeats among 50 would be a bug.
    assert_eq!(distinct, 50);
}

#[test]
fn spanning_trees_are_uniform() {
    // The 3 × 2 grid graph (a ladder of three rungs) has exactly 15 spanning trees, so
    // each should come up in 1/15 of the draws: 1000 of 15 000, σ ≈ 31.
    let c = MazeConfig {
        algorithm: MazeAlgorithm::Wilson,
        ..cfg(3, 2, 3.0, 2.0)
    };
    let mut counts = std::collections::BTreeMap::new();
    for seed in 0..15_000 {
        *counts.entry(Maze::generate(&c, seed).open).or_insert(0u32) += 1;
    }
    assert_eq!(counts.len(), 15);
    for (tree, n) in counts {
        assert!((850..=1150).contains(&n), "tree {tree:?} drawn {n} times");
    }
}

#[test]
fn invalid_configs_name_the_field() {
    for (bad, field) in [
        (cfg(0, 7, 8.0, 4.0), "cols"),
        (cfg(7, 201, 8.0, 4.0), "rows"),
        (cfg(7, 7, 0.0, 4.0), "width"),
        (cfg(7, 7, 8.0, f64::NAN), "height"),
        (cfg(7, 7, 8.0, 1001.0), "height"),
    ] {
        let e = bad.validate().unwrap_err();
        assert!(e.to_string().contains(&format!("`{field}`")), "{e}");
    }
    assert!(MazeConfig::default().validate().is_ok());
}

#[test]
fn config_rejects_unknown_fields_and_fills_defaults() {
    let c: MazeConfig = toml::from_str("cols = 3").unwrap();
    assert_eq!(c, cfg(3, 7, 8.0, 4.0));
    assert!(toml::from_str::<MazeConfig>("colls = 3").is_err());
}
