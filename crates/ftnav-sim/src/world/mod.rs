//! Worlds: walls as line segments at any angle, with a uniform-grid broadphase.
//!
//! - [`World`] owns the walls and the grid; it is immutable and shared between threads.
//! - [`maze`] generates the perfect mazes of the training and test protocol.
//! - [`arena`] builds the paper's real test arena (an empty box, and the box with an obstacle)
//!   and loads user maps from a file.
//! - [`start`] samples random collision-free start poses.

pub mod arena;
pub mod maze;
pub mod start;

use crate::geom::{Aabb, Segment, Vec2};
use thiserror::Error;

/// Errors building a world.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum WorldError {
    /// The world has no walls at all.
    #[error("a world needs at least one wall segment")]
    Empty,
    /// A wall has a non-finite coordinate.
    #[error("wall {index} has a non-finite coordinate")]
    NonFinite {
        /// Index of the offending wall.
        index: usize,
    },
    /// A wall has zero length.
    #[error("wall {index} has zero length")]
    Degenerate {
        /// Index of the offending wall.
        index: usize,
    },
    /// A wall has a coordinate beyond ±[`MAX_COORDINATE`].
    #[error("wall {index} has a coordinate beyond ±{MAX_COORDINATE} m")]
    OutOfBounds {
        /// Index of the offending wall.
        index: usize,
    },
    /// The world exceeds a size limit.
    #[error("{what} is {value}, above the limit of {limit}")]
    TooLarge {
        /// What is too large.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The limit.
        limit: f64,
    },
}

/// Largest absolute wall or start coordinate (metres).
pub const MAX_COORDINATE: f64 = 10_000.0;
/// Largest side of a world's bounding box (metres): the broadphase grid has at most
/// (1000 / 0.5)² = 4 million cells (32 MB).
pub const MAX_WORLD_SIDE: f64 = 1000.0;
/// Most walls in a world.
pub const MAX_WALLS: usize = 100_000;
/// Most (cell, wall) entries the broadphase grid may need, estimated from every wall's
/// bounding box before anything is allocated (4 bytes each: at most 64 MB).
pub const MAX_GRID_ENTRIES: u64 = 16_000_000;

/// Side of a broadphase grid cell (metres). Maze corridors are 0.57 m and 1.14 m wide, so
/// half a metre keeps a few walls per cell while a swept robot touches only a handful.
const GRID_CELL: f64 = 0.5;

/// A uniform grid over the world's bounding box; each cell lists the walls that touch it.
///
/// Stored flat (compressed rows): the walls of cell `c` are
/// `items[starts[c] as usize..starts[c + 1] as usize]`.
#[derive(Clone, Debug)]
pub struct SegmentGrid {
    origin: Vec2,
    cell: f64,
    inv_cell: f64,
    cols: usize,
    rows: usize,
    starts: Vec<u32>,
    items: Vec<u32>,
}

impl SegmentGrid {
    fn build(segments: &[Segment], bounds: &Aabb) -> Result<Self, WorldError> {
        let origin = bounds.min;
        let cols = ((bounds.width() / GRID_CELL).ceil() as usize).max(1);
        let rows = ((bounds.height() / GRID_CELL).ceil() as usize).max(1);
        let mut grid = SegmentGrid {
            origin,
            cell: GRID_CELL,
            inv_cell: 1.0 / GRID_CELL,
            cols,
            rows,
            starts: Vec::new(),
            items: Vec::new(),
        };
        // The entries are at most the cells of every wall's box: bound them before
        // allocating anything of that size.
        let entries: u64 = segments
            .iter()
            .map(|s| {
                let (c0, r0, c1, r1) = grid.cell_range(&s.aabb().inflated(1e-9));
                ((c1 - c0 + 1) * (r1 - r0 + 1)) as u64
            })
            .sum();
        if entries > MAX_GRID_ENTRIES {
            return Err(WorldError::TooLarge {
                what: "the broadphase grid's estimated (cell, wall) entries",
                value: entries as f64,
                limit: MAX_GRID_ENTRIES as f64,
            });
        }
        // One pass over the walls' cells gathers the (cell, wall) pairs; a counting sort by
        // cell then fills one flat array (walls in order within a cell): no per-cell vectors.
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        grid.for_each_cell_of(segments, |cell, seg| pairs.push((cell as u32, seg)));
        let mut starts = vec![0u32; cols * rows + 1];
        for &(cell, _) in &pairs {
            starts[cell as usize + 1] += 1;
        }
        for i in 1..starts.len() {
            starts[i] += starts[i - 1];
        }
        let mut fill = starts.clone();
        let mut items = vec![0u32; pairs.len()];
        for &(cell, seg) in &pairs {
            let slot = &mut fill[cell as usize];
            items[*slot as usize] = seg;
            *slot += 1;
        }
        grid.items = items;
        grid.starts = starts;
        Ok(grid)
    }

    /// Calls `f(cell, wall)` for every (cell, wall) pair where the wall touches the cell,
    /// walls in order.
    fn for_each_cell_of(&self, segments: &[Segment], mut f: impl FnMut(usize, u32)) {
        for (i, s) in segments.iter().enumerate() {
            let (c0, r0, c1, r1) = self.cell_range(&s.aabb().inflated(1e-9));
            // An axis-aligned wall touches every cell of its box's range: the test is
            // needed only for the others.
            let axis_aligned = s.a.x == s.b.x || s.a.y == s.b.y;
            for r in r0..=r1 {
                for c in c0..=c1 {
                    if axis_aligned || segment_touches_box(s, &self.cell_box(c, r).inflated(1e-9)) {
                        f(r * self.cols + c, i as u32);
                    }
                }
            }
        }
    }

    /// The box covered by cell (`c`, `r`).
    fn cell_box(&self, c: usize, r: usize) -> Aabb {
        let min = self.origin + Vec2::new(c as f64 * self.cell, r as f64 * self.cell);
        Aabb::new(min, min + Vec2::new(self.cell, self.cell))
    }

    /// Inclusive cell ranges `(c0, r0, c1, r1)` overlapped by a box, clamped to the grid.
    #[inline]
    pub(crate) fn cell_range(&self, b: &Aabb) -> (usize, usize, usize, usize) {
        // Truncating a value clamped at 0 equals its floor, without a libm call.
        let clamp_c = |v: f64| (v.max(0.0) as usize).min(self.cols - 1);
        let clamp_r = |v: f64| (v.max(0.0) as usize).min(self.rows - 1);
        let lo = (b.min - self.origin) * self.inv_cell;
        let hi = (b.max - self.origin) * self.inv_cell;
        (clamp_c(lo.x), clamp_r(lo.y), clamp_c(hi.x), clamp_r(hi.y))
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Side of a cell (metres).
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// Lower-left corner of cell (0, 0): cell (`c`, `r`) spans
    /// `origin + cell_size · ([c, c + 1] × [r, r + 1])`.
    #[inline]
    pub fn origin(&self) -> Vec2 {
        self.origin
    }

    /// The walls listed in cell (`c`, `r`).
    #[inline]
    pub fn cell_items(&self, c: usize, r: usize) -> &[u32] {
        let i = r * self.cols + c;
        &self.items[self.starts[i] as usize..self.starts[i + 1] as usize]
    }
}

/// Whether a segment touches a box (separating-axis test on the box axes and the segment normal).
fn segment_touches_box(s: &Segment, b: &Aabb) -> bool {
    if !s.aabb().intersects(b) {
        return false;
    }
    let d = s.b - s.a;
    let n = d.perp();
    let corners = [
        b.min,
        Vec2::new(b.max.x, b.min.y),
        b.max,
        Vec2::new(b.min.x, b.max.y),
    ];
    let side = |p: Vec2| n.dot(p - s.a);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in corners {
        let v = side(p);
        lo = lo.min(v);
        hi = hi.max(v);
    }
    lo <= 0.0 && hi >= 0.0
}

/// Scratch space for broadphase queries; one per thread (or per environment).
///
/// Holds the de-duplicated candidate list and a stamp per wall so that a wall that lies in
/// several cells is reported once without clearing a set between queries.
#[derive(Clone, Debug, Default)]
pub struct QueryScratch {
    stamps: Vec<u32>,
    epoch: u32,
    out: Vec<u32>,
}

impl QueryScratch {
    /// Empty scratch space; it grows to fit the first world it is used with.
    pub fn new() -> Self {
        Self::default()
    }
}

/// A static world: its walls, their bounding box and a broadphase grid.
#[derive(Clone, Debug)]
pub struct World {
    segments: Vec<Segment>,
    bounds: Aabb,
    grid: SegmentGrid,
}

impl World {
    /// Builds a world from its walls. Walls may have any orientation.
    pub fn new(segments: Vec<Segment>) -> Result<Self, WorldError> {
        if segments.is_empty() {
            return Err(WorldError::Empty);
        }
        if segments.len() > MAX_WALLS {
            return Err(WorldError::TooLarge {
                what: "the number of walls",
                value: segments.len() as f64,
                limit: MAX_WALLS as f64,
            });
        }
        for (index, s) in segments.iter().enumerate() {
            let coords = [s.a.x, s.a.y, s.b.x, s.b.y];
            if !coords.iter().all(|v| v.is_finite()) {
                return Err(WorldError::NonFinite { index });
            }
            if !coords.iter().all(|v| v.abs() <= MAX_COORDINATE) {
                return Err(WorldError::OutOfBounds { index });
            }
            if s.length() == 0.0 {
                return Err(WorldError::Degenerate { index });
            }
        }
        let bounds = segments
            .iter()
            .skip(1)
            .fold(segments[0].aabb(), |b, s| b.union(&s.aabb()));
        let side = bounds.width().max(bounds.height());
        if side > MAX_WORLD_SIDE {
            return Err(WorldError::TooLarge {
                what: "the side of the walls' bounding box (m)",
                value: side,
                limit: MAX_WORLD_SIDE,
            });
        }
        let grid = SegmentGrid::build(&segments, &bounds)?;
        Ok(World {
            segments,
            bounds,
            grid,
        })
    }

    /// All walls.
    #[inline]
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Hints the CPU to load the walls and the broadphase grid into cache (a batch's next
    /// environment; see [`ftnav_prefetch`]). Changes nothing.
    #[inline]
    pub fn prefetch(&self) {
        ftnav_prefetch::prefetch_slice(&self.segments);
        ftnav_prefetch::prefetch_slice(&self.grid.starts);
        ftnav_prefetch::prefetch_slice(&self.grid.items);
    }

    /// Bounding box of all walls.
    #[inline]
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The broadphase grid.
    #[inline]
    pub fn grid(&self) -> &SegmentGrid {
        &self.grid
    }

    /// Indices of the walls that may touch `region` (a superset of those that do), each once.
    ///
    /// Walls outside the grid's cells cannot exist (the grid spans all walls), so a region
    /// outside the world returns the walls of the nearest border cells, which is still a
    /// superset.
    pub fn candidates<'s>(&self, region: &Aabb, scratch: &'s mut QueryScratch) -> &'s [u32] {
        if scratch.stamps.len() != self.segments.len() {
            scratch.stamps = vec![0; self.segments.len()];
            scratch.epoch = 0;
        }
        scratch.epoch = scratch.epoch.wrapping_add(1);
        if scratch.epoch == 0 {
            scratch.stamps.iter_mut().for_each(|s| *s = 0);
            scratch.epoch = 1;
        }
        scratch.out.clear();
        let (c0, r0, c1, r1) = self.grid.cell_range(region);
        for r in r0..=r1 {
            for c in c0..=c1 {
                for &i in self.grid.cell_items(c, r) {
                    let stamp = &mut scratch.stamps[i as usize];
                    if *stamp != scratch.epoch {
                        *stamp = scratch.epoch;
                        scratch.out.push(i);
                    }
                }
            }
        }
        &scratch.out
    }

    /// Distance from `p` to the nearest wall.
    pub fn clearance(&self, p: Vec2) -> f64 {
        self.segments
            .iter()
            .map(|s| s.distance_to(p))
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(side: f64) -> World {
        let p = [
            Vec2::new(0.0, 0.0),
            Vec2::new(side, 0.0),
            Vec2::new(side, side),
            Vec2::new(0.0, side),
        ];
        World::new((0..4).map(|i| Segment::new(p[i], p[(i + 1) % 4])).collect()).unwrap()
    }

    #[test]
    fn candidates_are_a_superset_of_touching_walls_and_unique() {
        let mut segs = square(4.0).segments().to_vec();
        segs.push(Segment::new(Vec2::new(0.3, 0.2), Vec2::new(3.7, 3.1)));
        let w = World::new(segs).unwrap();
        let mut scratch = QueryScratch::new();
        let region = Aabb::new(Vec2::new(1.9, 1.4), Vec2::new(2.1, 1.6));
        let c = w.candidates(&region, &mut scratch).to_vec();
        assert!(c.contains(&4), "slanted wall crosses the region: {c:?}");
        assert!(
            !c.contains(&0) && !c.contains(&2),
            "far walls are culled: {c:?}"
        );
        let mut sorted = c.clone();
        sorted.dedup();
        assert_eq!(sorted.len(), c.len());
        let all = w.candidates(&w.bounds(), &mut scratch);
        assert_eq!(all.len(), 5);
    }

    #[test]
    fn bad_walls_are_rejected() {
        assert_eq!(World::new(vec![]).unwrap_err(), WorldError::Empty);
        let p = Vec2::new(1.0, 1.0);
        assert_eq!(
            World::new(vec![Segment::new(p, p)]).unwrap_err(),
            WorldError::Degenerate { index: 0 }
        );
        let nan = Vec2::new(f64::NAN, 0.0);
        assert_eq!(
            World::new(vec![Segment::new(nan, p)]).unwrap_err(),
            WorldError::NonFinite { index: 0 }
        );
    }

    /// The grid's cell lists by their definition: every wall tested against every cell.
    fn cell_lists_by_definition(w: &World) -> Vec<Vec<u32>> {
        let g = w.grid();
        let mut lists = vec![Vec::new(); g.cols() * g.rows()];
        for r in 0..g.rows() {
            for c in 0..g.cols() {
                let cell = g.cell_box(c, r).inflated(1e-9);
                for (i, s) in w.segments().iter().enumerate() {
                    if s.aabb().inflated(1e-9).intersects(&cell) && segment_touches_box(s, &cell) {
                        lists[r * g.cols() + c].push(i as u32);
                    }
                }
            }
        }
        lists
    }

    proptest::proptest! {
        /// The one-pass build, which skips the touch test of axis-aligned walls, lists
        /// exactly the walls that touch each cell, in order: walls on a lattice that puts
        /// many ends and lines on cell borders (0.5 m), slanted ones among them.
        #[test]
        fn the_grid_lists_exactly_the_walls_touching_each_cell(
            walls in proptest::collection::vec(
                (0u32..40, 0u32..20, 0u32..40, 0u32..20, 0u8..3), 1..30)
        ) {
            let step = 0.25;
            let segs: Vec<Segment> = walls
                .iter()
                .filter_map(|&(x0, y0, x1, y1, kind)| {
                    let a = Vec2::new(f64::from(x0) * step, f64::from(y0) * step);
                    let b = match kind {
                        0 => Vec2::new(f64::from(x1) * step, a.y),
                        1 => Vec2::new(a.x, f64::from(y1) * step * 0.57),
                        _ => Vec2::new(f64::from(x1) * step * 1.14, f64::from(y1) * step),
                    };
                    (a != b).then(|| Segment::new(a, b))
                })
                .collect();
            proptest::prop_assume!(!segs.is_empty());
            let w = World::new(segs).unwrap();
            let g = w.grid();
            let expected = cell_lists_by_definition(&w);
            for r in 0..g.rows() {
                for c in 0..g.cols() {
                    proptest::prop_assert_eq!(g.cell_items(c, r), &expected[r * g.cols() + c][..]);
                }
            }
        }
    }

    #[test]
    fn clearance_is_distance_to_nearest_wall() {
        let w = square(2.0);
        assert!((w.clearance(Vec2::new(0.5, 1.0)) - 0.5).abs() < 1e-12);
    }
}
