//! Coverage grids, updated along the robot's path (not only at step ends).
//!
//! A [`CoverageGrid`] splits a rectangle into `cols × rows` cells and counts how many times
//! the robot centre *entered* each cell. Straight pieces of the path are walked exactly
//! with a grid traversal (Amanatides & Woo); arcs are split into chords whose sagitta is at
//! most [`ARC_SAGITTA`], each walked the same way.

use crate::geom::{Aabb, Path, Vec2};
use serde::{Deserialize, Serialize};

/// Largest distance (m) between an arc and the chords that stand for it in coverage.
pub const ARC_SAGITTA: f64 = 0.002;

/// Visit counts over a grid of cells.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CoverageGrid {
    origin: Vec2,
    cell: Vec2,
    inv_cell: Vec2,
    cols: usize,
    rows: usize,
    visits: Vec<u32>,
    distinct: u32,
    current: Option<usize>,
}

impl CoverageGrid {
    /// Hints the CPU to load the visit counts around the robot's current cell into cache
    /// (the cells a move marks first). Changes nothing.
    #[inline]
    pub fn prefetch_current(&self) {
        let Some(c) = self.current else { return };
        // The cell and its neighbours in the rows below, at and above it.
        for centre in [c.saturating_sub(self.cols), c, c + self.cols] {
            let to = (centre + 2).min(self.visits.len());
            let from = centre.saturating_sub(1).min(to);
            ftnav_prefetch::prefetch_slice(&self.visits[from..to]);
        }
    }

    /// A grid of `cols × rows` cells over `area`.
    pub fn new(area: Aabb, cols: usize, rows: usize) -> Self {
        let cell = Vec2::new(area.width() / cols as f64, area.height() / rows as f64);
        CoverageGrid {
            origin: area.min,
            cell,
            inv_cell: Vec2::new(1.0 / cell.x, 1.0 / cell.y),
            cols,
            rows,
            visits: vec![0; cols * rows],
            distinct: 0,
            current: None,
        }
    }

    /// Forgets every visit (keeps the geometry).
    pub fn clear(&mut self) {
        self.visits.iter_mut().for_each(|v| *v = 0);
        self.distinct = 0;
        self.current = None;
    }

    /// Re-targets the grid at a new area, forgetting every visit.
    pub fn reset(&mut self, area: Aabb) {
        *self = CoverageGrid::new(area, self.cols, self.rows);
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Entry counts, row-major from the lower-left cell (row 0 is the lowest y).
    pub fn visits(&self) -> &[u32] {
        &self.visits
    }

    /// Number of distinct cells visited (Σλ for a boolean grid).
    #[inline]
    pub fn visited_cells(&self) -> u32 {
        self.distinct
    }

    #[inline]
    fn cell_coords(&self, p: Vec2) -> (i64, i64) {
        // Truncation of a value clamped at 0 equals the clamped floor, without a libm call.
        let q = p - self.origin;
        let c = ((q.x * self.inv_cell.x).max(0.0) as i64).min(self.cols as i64 - 1);
        let r = ((q.y * self.inv_cell.y).max(0.0) as i64).min(self.rows as i64 - 1);
        (c, r)
    }

    #[inline]
    fn enter(&mut self, c: i64, r: i64) {
        let i = r as usize * self.cols + c as usize;
        if self.current == Some(i) {
            return;
        }
        self.current = Some(i);
        if self.visits[i] == 0 {
            self.distinct += 1;
        }
        self.visits[i] += 1;
    }

    /// Marks the cell under `p` (the start of an episode, or a jump).
    pub fn mark_point(&mut self, p: Vec2) {
        let (c, r) = self.cell_coords(p);
        self.enter(c, r);
    }

    /// Marks every cell the path passes through, in order.
    pub fn mark_path(&mut self, path: &Path) {
        match *path {
            Path::Still(p) => self.mark_point(p),
            Path::Line { from, to } => self.mark_line(from, to),
            Path::Arc { .. } => self.mark_arc(path, path.start(), path.end()),
        }
    }

    /// Marks every cell an arc passes through, given its end points (saves their trigonometry).
    pub fn mark_arc(&mut self, path: &Path, start: Vec2, end: Vec2) {
        match *path {
            Path::Arc { radius, sweep, .. } => {
                let (c0, r0) = self.cell_coords(start);
                // An arc of at most a half turn lies in the disc whose diameter is its chord.
                let b = if sweep.abs() <= std::f64::consts::PI {
                    let mid = start.lerp(end, 0.5);
                    let h = 0.5 * start.dist(end);
                    Aabb::new(mid - Vec2::new(h, h), mid + Vec2::new(h, h))
                } else {
                    path.aabb()
                };
                if self.cell_coords(b.min) == (c0, r0) && self.cell_coords(b.max) == (c0, r0) {
                    self.enter(c0, r0);
                    return;
                }
                // Chord count so that the sagitta R(1 − cos(Δ/2)) ≤ ARC_SAGITTA.
                let max_step = 2.0 * (1.0 - (ARC_SAGITTA / radius).min(1.0)).acos();
                let n = ((sweep.abs() / max_step.max(1e-6)).ceil() as usize).clamp(1, 10_000);
                let mut prev = start;
                for k in 1..n {
                    let next = path.point_at(k as f64 / n as f64);
                    self.mark_line(prev, next);
                    prev = next;
                }
                self.mark_line(prev, end);
            }
            _ => self.mark_path(path),
        }
    }

    /// Marks the cells crossed by the segment from `a` to `b` (exact grid traversal).
    pub fn mark_line(&mut self, a: Vec2, b: Vec2) {
        let (mut c, mut r) = self.cell_coords(a);
        let (c1, r1) = self.cell_coords(b);
        self.enter(c, r);
        if (c, r) == (c1, r1) {
            return;
        }
        let d = b - a;
        let step_c: i64 = if d.x > 0.0 { 1 } else { -1 };
        let step_r: i64 = if d.y > 0.0 { 1 } else { -1 };
        let q = a - self.origin;
        // Parametric distance (in units of the segment) to the next vertical / horizontal border.
        let next_border = |idx: i64, step: i64, pos: f64, cell: f64| {
            let border = if step > 0 {
                (idx + 1) as f64
            } else {
                idx as f64
            } * cell;
            border - pos
        };
        let (mut t_max_c, t_delta_c) = if d.x != 0.0 {
            (
                next_border(c, step_c, q.x, self.cell.x) / d.x,
                self.cell.x / d.x.abs(),
            )
        } else {
            (f64::INFINITY, f64::INFINITY)
        };
        let (mut t_max_r, t_delta_r) = if d.y != 0.0 {
            (
                next_border(r, step_r, q.y, self.cell.y) / d.y,
                self.cell.y / d.y.abs(),
            )
        } else {
            (f64::INFINITY, f64::INFINITY)
        };
        let max_steps = (c1 - c).abs() + (r1 - r).abs();
        for _ in 0..max_steps {
            if t_max_c < t_max_r {
                c += step_c;
                t_max_c += t_delta_c;
            } else {
                r += step_r;
                t_max_r += t_delta_r;
            }
            if c < 0 || r < 0 || c >= self.cols as i64 || r >= self.rows as i64 {
                break;
            }
            self.enter(c, r);
            if (c, r) == (c1, r1) {
                break;
            }
        }
        // Round-off at a corner can end the walk one cell short: land on the end cell.
        self.enter(c1, r1);
    }

    /// Adds another grid's counts into this one (same geometry).
    pub fn accumulate(&mut self, other: &CoverageGrid) {
        debug_assert_eq!((self.cols, self.rows), (other.cols, other.rows));
        for (a, b) in self.visits.iter_mut().zip(&other.visits) {
            if *a == 0 && *b > 0 {
                self.distinct += 1;
            }
            *a += b;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(cols: usize, rows: usize) -> CoverageGrid {
        CoverageGrid::new(Aabb::new(Vec2::ZERO, Vec2::new(8.0, 4.0)), cols, rows)
    }

    #[test]
    fn a_diagonal_line_crosses_the_expected_cells() {
        let mut g = grid(8, 4);
        // From (0.5, 0.5) to (2.5, 1.2): cells (0,0) → (1,0) → (1,1) → (2,1).
        g.mark_line(Vec2::new(0.5, 0.5), Vec2::new(2.5, 1.2));
        let visited: Vec<usize> = (0..32).filter(|&i| g.visits()[i] > 0).collect();
        assert_eq!(visited, vec![0, 1, 9, 10]);
        assert_eq!(g.visited_cells(), 4);
    }

    #[test]
    fn an_arc_marks_cells_between_its_end_points() {
        let mut g = grid(8, 4);
        // Half circle of radius 1 around (4, 2) from angle −π/2 to π/2 (through x = 5).
        let arc = Path::Arc {
            centre: Vec2::new(4.0, 2.0),
            radius: 1.0,
            start_angle: -std::f64::consts::FRAC_PI_2,
            sweep: std::f64::consts::PI,
        };
        g.mark_path(&arc);
        // Passes (4,1), (4,2) ... cells containing points (4,1),(4.9,1.6),(5,2),(4.7,2.7),(4,3).
        for (c, r) in [(4usize, 1usize), (4, 2)] {
            assert!(g.visits()[r * 8 + c] > 0, "({c},{r})");
        }
        // x = 5 exactly is on a border; the rightmost point lies in column 4 or 5.
        assert!(g.visits()[2 * 8 + 5] > 0 || g.visits()[8 + 4] > 0);
        assert_eq!(g.visits()[0], 0);
    }

    #[test]
    fn re_entering_a_cell_counts_twice_and_staying_counts_once() {
        let mut g = grid(80, 40);
        g.mark_point(Vec2::new(0.05, 0.05));
        g.mark_line(Vec2::new(0.05, 0.05), Vec2::new(0.08, 0.05));
        assert_eq!(g.visits()[0], 1);
        g.mark_line(Vec2::new(0.08, 0.05), Vec2::new(0.15, 0.05));
        g.mark_line(Vec2::new(0.15, 0.05), Vec2::new(0.05, 0.05));
        assert_eq!(g.visits()[0], 2);
        assert_eq!(g.visits()[1], 1);
        assert_eq!(g.visited_cells(), 2);
    }
}
