//! Perfect mazes: random spanning trees of a grid of cells, drawn from a seed.
//!
//! The arena `[0, width] × [0, height]` (origin at the lower-left corner) is split into
//! `cols × rows` cells. Walls lie on the cell borders and the outer boundary is closed. The
//! open borders (passages) form a spanning tree of the 4-connected cell graph, so every cell
//! is reachable from every other one along exactly one loop-free route.
//!
//! Two generators are offered ([`MazeAlgorithm`]): the randomised depth-first search
//! ("recursive backtracker", the default), whose long winding corridors and few dead ends
//! match the mazes the paper's policies were trained and tested in, and Wilson's algorithm
//! (loop-erased random walks), which samples every spanning tree with the same probability
//! and so favours neither long corridors nor many short dead ends.

use crate::config::{check_int, check_positive, ConfigError};
use crate::geom::{Segment, Vec2};
use crate::rng::{stream, SimRng};
use crate::world::World;
use rand::RngCore;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Largest number of cells allowed along either side of a maze.
pub const MAX_CELLS_PER_SIDE: usize = 200;

/// Largest arena side allowed (metres).
pub const MAX_ARENA_SIDE: f64 = 1000.0;

/// Stream tag separating the maze stream from other streams drawn from the same seed.
const MAZE_STREAM: u64 = 0x6d61_7a65; // "maze"

/// Randomised depth-first search from cell 0: at each step, go to a uniformly chosen
/// unvisited neighbour, or back up when there is none.
fn backtracker(open: &mut [u8], exits: &[u8], step: [isize; 4], rng: &mut crate::rng::SimRng) {
    use rand::Rng;
    let n = open.len();
    let mut visited = vec![false; n];
    let mut stack = Vec::with_capacity(n);
    visited[0] = true;
    stack.push(0usize);
    while let Some(&c) = stack.last() {
        let mut choices = [0u8; 4];
        let mut k = 0;
        for d in 0..4u8 {
            if exits[c] >> d & 1 != 0 {
                let next = c.wrapping_add_signed(step[d as usize]);
                if !visited[next] {
                    choices[k] = d;
                    k += 1;
                }
            }
        }
        if k == 0 {
            stack.pop();
            continue;
        }
        let d = choices[rng.random_range(0..k)];
        let next = c.wrapping_add_signed(step[d as usize]);
        open[c] |= 1 << d;
        open[next] |= 1 << ((d + 2) & 3);
        visited[next] = true;
        stack.push(next);
    }
}

/// Marks a cell that belongs to the tree in the scratch array of Wilson's algorithm.
const IN_TREE: u8 = 0xff;

/// Shape of the random mazes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MazeConfig {
    /// Number of cells along x, in [1, 200]. Default 7.
    pub cols: usize,
    /// Number of cells along y, in [1, 200]. Default 7.
    pub rows: usize,
    /// Arena width along x (metres), in (0, 1000]. Default 8.0.
    pub width: f64,
    /// Arena height along y (metres), in (0, 1000]. Default 4.0.
    pub height: f64,
    /// How the spanning tree is drawn. Default `backtracker`.
    pub algorithm: MazeAlgorithm,
}

/// The algorithm that draws a maze's spanning tree. Both give perfect mazes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MazeAlgorithm {
    /// Randomised depth-first search (the "recursive backtracker"): long winding corridors
    /// and few dead ends — the classic maze generator.
    #[default]
    Backtracker,
    /// Wilson's algorithm (loop-erased random walks): uniform over all spanning trees,
    /// with many short dead ends.
    Wilson,
}

impl Default for MazeConfig {
    fn default() -> Self {
        MazeConfig {
            cols: 7,
            rows: 7,
            width: 8.0,
            height: 4.0,
            algorithm: MazeAlgorithm::default(),
        }
    }
}

impl MazeConfig {
    /// Checks every field; the error names the first invalid one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let side = MAX_CELLS_PER_SIDE as i64;
        let as_int = |v: usize| i64::try_from(v).unwrap_or(i64::MAX);
        check_int("cols", as_int(self.cols), 1, side)?;
        check_int("rows", as_int(self.rows), 1, side)?;
        check_positive("width", self.width, MAX_ARENA_SIDE)?;
        check_positive("height", self.height, MAX_ARENA_SIDE)
    }
}

/// A side of a cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Direction {
    /// Towards +x.
    East = 0,
    /// Towards +y.
    North = 1,
    /// Towards −x.
    West = 2,
    /// Towards −y.
    South = 3,
}

impl Direction {
    /// The four directions, counter-clockwise from East.
    pub const ALL: [Direction; 4] = [
        Direction::East,
        Direction::North,
        Direction::West,
        Direction::South,
    ];

    /// The opposite direction.
    #[inline]
    pub fn opposite(self) -> Direction {
        Direction::ALL[(self as usize + 2) & 3]
    }

    /// The step `(dcol, drow)` to the neighbouring cell on this side.
    #[inline]
    pub fn offset(self) -> (isize, isize) {
        match self {
            Direction::East => (1, 0),
            Direction::North => (0, 1),
            Direction::West => (-1, 0),
            Direction::South => (0, -1),
        }
    }

    #[inline]
    fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// A perfect maze on a grid of cells.
#[derive(Clone, Debug, PartialEq)]
pub struct Maze {
    cols: usize,
    rows: usize,
    width: f64,
    height: f64,
    /// One byte per cell (index `row · cols + col`): bit `d` set iff side `d` is open.
    open: Vec<u8>,
}

/// Two random bits at a time, 32 per draw of the generator.
struct DirectionBits {
    word: u64,
    left: u32,
}

impl DirectionBits {
    #[inline]
    fn next(&mut self, rng: &mut SimRng) -> u8 {
        if self.left == 0 {
            self.word = rng.next_u64();
            self.left = 32;
        }
        let d = (self.word & 3) as u8;
        self.word >>= 2;
        self.left -= 1;
        d
    }
}

/// The coordinate of grid line `i` of `n` over a side of length `len`; exactly `len` at `i = n`.
#[inline]
fn grid_line(i: usize, n: usize, len: f64) -> f64 {
    if i == n {
        len
    } else {
        len * i as f64 / n as f64
    }
}

/// Pushes one segment per maximal run of closed borders `k` in `0..n` along a grid line
/// whose `k`-th node is `node(k)`.
#[inline]
fn push_runs(
    out: &mut Vec<Segment>,
    n: usize,
    closed: impl Fn(usize) -> bool,
    node: impl Fn(usize) -> Vec2,
) {
    let mut run_start = None;
    for k in 0..=n {
        let is_closed = k < n && closed(k);
        match (is_closed, run_start) {
            (true, None) => run_start = Some(k),
            (false, Some(s)) => {
                out.push(Segment::new(node(s), node(k)));
                run_start = None;
            }
            _ => {}
        }
    }
}

impl Maze {
    /// Draws the maze of `seed` (the same configuration and seed always give the same maze).
    ///
    /// # Panics
    /// If `cfg` is invalid (see [`MazeConfig::validate`]).
    pub fn generate(cfg: &MazeConfig, seed: u64) -> Maze {
        if let Err(e) = cfg.validate() {
            panic!("invalid maze configuration: {e}");
        }
        let (cols, rows) = (cfg.cols, cfg.rows);
        let n = cols * rows;
        let mut rng = stream(seed, &[MAZE_STREAM]);
        let mut open = vec![0u8; n];
        // Per cell, a bit per side that leads to another cell (table lookups instead of
        // data-dependent branches keep the random walk fast).
        let mut exits = Vec::with_capacity(n);
        for row in 0..rows {
            let vertical = ((row + 1 < rows) as u8) << 1 | ((row > 0) as u8) << 3;
            exits.extend(
                (0..cols).map(|col| vertical | (col + 1 < cols) as u8 | ((col > 0) as u8) << 2),
            );
        }
        let step = [1isize, cols as isize, -1, -(cols as isize)];
        if cfg.algorithm == MazeAlgorithm::Backtracker {
            backtracker(&mut open, &exits, step, &mut rng);
            return Maze {
                cols,
                rows,
                width: cfg.width,
                height: cfg.height,
                open,
            };
        }
        // Per cell: IN_TREE, or the direction last taken out of it by the current walk, so
        // that following the directions from the walk's start traces its loop erasure.
        let mut walk = vec![0u8; n];
        // Any root gives a uniform tree; the centre cell makes the walks shortest.
        walk[(rows / 2) * cols + cols / 2] = IN_TREE;
        let mut bits = DirectionBits { word: 0, left: 0 };
        for start in 0..n {
            let mut c = start;
            while walk[c] != IN_TREE {
                // Rejection keeps the step uniform over the cell's existing neighbours.
                let d = loop {
                    let d = bits.next(&mut rng);
                    if exits[c] >> d & 1 != 0 {
                        break d;
                    }
                };
                walk[c] = d;
                c = c.wrapping_add_signed(step[d as usize]);
            }
            let mut c = start;
            while walk[c] != IN_TREE {
                let d = walk[c];
                let next = c.wrapping_add_signed(step[d as usize]);
                open[c] |= 1 << d;
                open[next] |= 1 << ((d + 2) & 3);
                walk[c] = IN_TREE;
                c = next;
            }
        }
        Maze {
            cols,
            rows,
            width: cfg.width,
            height: cfg.height,
            open,
        }
    }

    /// Number of cells along x.
    #[inline]
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Number of cells along y.
    #[inline]
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Arena size `(width, height)` (metres).
    #[inline]
    pub fn size(&self) -> (f64, f64) {
        (self.width, self.height)
    }

    /// Cell size `(width, height)` (metres).
    #[inline]
    pub fn cell_size(&self) -> (f64, f64) {
        (
            self.width / self.cols as f64,
            self.height / self.rows as f64,
        )
    }

    /// Centre of cell (`col`, `row`).
    pub fn cell_centre(&self, col: usize, row: usize) -> Vec2 {
        let (w, h) = self.cell_size();
        Vec2::new((col as f64 + 0.5) * w, (row as f64 + 0.5) * h)
    }

    /// Whether side `dir` of cell (`col`, `row`) is an open passage (sides on the outer
    /// boundary are always closed).
    ///
    /// # Panics
    /// If the cell is outside the maze.
    #[inline]
    pub fn is_open(&self, col: usize, row: usize, dir: Direction) -> bool {
        assert!(
            col < self.cols && row < self.rows,
            "cell ({col}, {row}) outside the maze"
        );
        self.open[row * self.cols + col] & dir.bit() != 0
    }

    /// Every passage once, as the cell on its west or south side and the direction from that
    /// cell ([`Direction::East`] or [`Direction::North`]). A perfect maze has
    /// `cols · rows − 1` of them.
    pub fn passages(&self) -> impl Iterator<Item = ((usize, usize), Direction)> + '_ {
        self.open.iter().enumerate().flat_map(move |(i, &bits)| {
            let cell = (i % self.cols, i / self.cols);
            [Direction::East, Direction::North]
                .into_iter()
                .filter(move |d| bits & d.bit() != 0)
                .map(move |d| (cell, d))
        })
    }

    /// The walls, with collinear adjacent closed borders merged into one segment.
    ///
    /// Horizontal walls come first (bottom to top, each line west to east), then vertical
    /// walls (west to east, each line south to north). The four outer sides are one segment
    /// each.
    pub fn walls(&self) -> Vec<Segment> {
        let (cols, rows) = (self.cols, self.rows);
        // At most one run per two borders on an inner line; each outer side is one run.
        let runs = 4 + (rows - 1) * cols.div_ceil(2) + (cols - 1) * rows.div_ceil(2);
        let mut out = Vec::with_capacity(runs);
        let north = Direction::North.bit();
        let east = Direction::East.bit();
        for j in 0..=rows {
            let y = grid_line(j, rows, self.height);
            let closed =
                |i: usize| j == 0 || j == rows || self.open[(j - 1) * cols + i] & north == 0;
            push_runs(&mut out, cols, closed, |i| {
                Vec2::new(grid_line(i, cols, self.width), y)
            });
        }
        for i in 0..=cols {
            let x = grid_line(i, cols, self.width);
            let closed = |j: usize| i == 0 || i == cols || self.open[j * cols + i - 1] & east == 0;
            push_runs(&mut out, rows, closed, |j| {
                Vec2::new(x, grid_line(j, rows, self.height))
            });
        }
        debug_assert!(out.len() <= runs);
        out
    }

    /// The maze as a [`World`] (its walls and broadphase grid).
    pub fn to_world(&self) -> World {
        World::new(self.walls()).expect("a validated maze has finite, non-degenerate walls")
    }
}

/// Draws the maze as text, north at the top: `+---+` for closed borders, `|` for closed
/// sides.
impl fmt::Display for Maze {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for row in (0..self.rows).rev() {
            for col in 0..self.cols {
                let open = self.is_open(col, row, Direction::North);
                f.write_str(if open { "+   " } else { "+---" })?;
            }
            f.write_str("+\n")?;
            for col in 0..self.cols {
                let open = self.is_open(col, row, Direction::West);
                f.write_str(if open { "    " } else { "|   " })?;
            }
            f.write_str("|\n")?;
        }
        for _ in 0..self.cols {
            f.write_str("+---")?;
        }
        f.write_str("+")
    }
}

#[cfg(test)]
mod tests {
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
}
