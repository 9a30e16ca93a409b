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

use crate::check::{check_int, check_positive, ConfigError};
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
mod tests;
