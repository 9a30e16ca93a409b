//! Exact continuous collision tests of the robot's circular footprint against the walls.
//!
//! The footprint (a disc of radius `r`) touches a wall segment exactly when its centre is
//! within `r` of the segment, that is inside the segment's *capsule* (Minkowski sum of the
//! segment and the disc): two side lines offset by ±`r` and two end-point circles. A path
//! that starts outside every capsule first touches one at a point of a capsule's border, so
//! the first contact is the earliest hit of the path with one of those four pieces.
//!
//! Every path is written in the frame of its start point `p0`, with the unit tangent `T`,
//! the unit normal `N` towards the centre of curvature and the curvature `κ` (0 for a line):
//!
//! ```text
//! p(u) = p0 + (u·T + τ·u·N) / (1 + τ²),   τ = κu/2 = tan(θ/2)
//! ```
//!
//! where `θ` is the angle turned. On a line `u` is the distance travelled; on an arc `u ≥ 0`
//! covers θ ∈ [0, π), `u = ±∞` is θ = π and `u < 0` covers θ ∈ (π, 2π). In `u`, hitting a
//! side line and hitting an end circle are both quadratic equations whose discriminants
//! factor into products of differences (no cancellation), and with `κ → 0` they turn into
//! the line equations continuously, so a huge radius of curvature behaves like a line. Only
//! the earliest root is turned into a fraction of the path (one `atan` per query); roots are
//! ordered by a trigonometry-free pseudo-angle.
//!
//! Tolerance: contact is declared at distance ≤ `radius +` [`CONTACT_SLOP`]. The reported
//! fraction is therefore never later than the exact first contact at `radius` (no
//! tunnelling, whatever the step), and earlier by at most the time the centre needs to
//! approach by 1e-9 m (more at exact tangency, where a 1e-9 m margin is gained over a
//! longer stretch of path).

use crate::geom::{Aabb, Path, Segment, Vec2};
use crate::world::{QueryScratch, World};
use std::f64::consts::{PI, TAU};

/// Margin (metres) added to the footprint radius by every query of this module, so that
/// rounding errors (about 1e-14 m in an arena of metres) and exact tangencies are reported
/// as contacts rather than missed.
pub const CONTACT_SLOP: f64 = 1e-9;

/// Tolerance (metres) along a wall when deciding whether a side-line hit lies beside the
/// wall; hits just past an end are also covered by the end circle.
const SIDE_TOL: f64 = 1e-12;

/// Arcs turning less than this (radians) are boxed by the triangle of their end points and
/// tangent crossing (at most tan(1) ≈ 1.56 radii from the start); longer ones by their
/// whole circle.
const ARC_BOX_TRIANGLE: f64 = 2.0;

/// The smallest fraction `t` ∈ [0, 1] of `path` at which its point comes within `radius`
/// of a wall (within `radius +` [`CONTACT_SLOP`], see the module docs), or `None` if the
/// whole path stays clear. A start already in contact gives `Some(0.0)`.
///
/// Exact and continuous for lines and arcs of any length, sweep (also beyond 2π) and
/// radius of curvature; walls are found through the world's broadphase.
pub fn first_contact(
    world: &World,
    path: &Path,
    radius: f64,
    scratch: &mut QueryScratch,
) -> Option<f64> {
    first_contact_near(world, path, radius, None, scratch)
}

/// The walls of a block of the world's broadphase cells, gathered by one query: the pieces
/// of a move (and the next moves, while they stay inside the block) are then tested
/// against them without a query each.
#[derive(Clone, Debug, Default)]
pub struct NearWalls {
    /// The cells gathered (first and last column, first and last row).
    cells: Option<(usize, usize, usize, usize)>,
    items: Vec<u32>,
}

impl NearWalls {
    /// Makes the gathered walls cover `region` of `world`, the world of the last gather
    /// (after [`NearWalls::clear`], any world): keeps them if their cells already hold the
    /// region's cells, else gathers the walls of the region's cells.
    pub fn cover(&mut self, world: &World, region: &Aabb, scratch: &mut QueryScratch) {
        let want = world.grid().cell_range(region);
        if self.covers(want) {
            return;
        }
        self.items.clear();
        self.items
            .extend_from_slice(world.candidates(region, scratch));
        self.cells = Some(want);
    }

    /// A lower bound of the distance from `p` to every wall of `world`, when the last
    /// [`NearWalls::cover`] covered the box `p ± half`: the nearest gathered wall, at most
    /// `half` (a wall in none of the gathered cells lies outside that box).
    pub fn clearance(&self, world: &World, p: Vec2, half: f64) -> f64 {
        let segments = world.segments();
        self.items
            .iter()
            .map(|&i| distance_sq(&segments[i as usize], p))
            .fold(half * half, f64::min)
            .sqrt()
    }

    /// Hints the CPU to load the gathered wall indices into cache. Changes nothing.
    #[inline]
    pub fn prefetch(&self) {
        ftnav_prefetch::prefetch_slice(&self.items);
    }

    /// Forgets the gathered walls (their world changes).
    pub fn clear(&mut self) {
        self.cells = None;
        self.items.clear();
    }

    #[inline]
    fn covers(&self, (c0, r0, c1, r1): (usize, usize, usize, usize)) -> bool {
        self.cells
            .is_some_and(|(a0, b0, a1, b1)| a0 <= c0 && b0 <= r0 && c1 <= a1 && r1 <= b1)
    }

    /// The gathered walls, if they hold every wall listed in the cells of `region`.
    #[inline]
    fn covering(&self, world: &World, region: &Aabb) -> Option<&[u32]> {
        self.covers(world.grid().cell_range(region))
            .then_some(&self.items[..])
    }
}

/// Whether a path that keeps within `reach` of a point `clearance` from every wall (see
/// [`NearWalls::clearance`]) keeps a footprint of `radius` clear of them with a margin of a
/// micrometre, far beyond rounding: [`first_contact`] would find no contact on it.
#[inline]
pub fn clear_along(clearance: f64, reach: f64, radius: f64) -> bool {
    clearance - reach > radius + CONTACT_SLOP + 1e-6
}

/// [`first_contact`] that tests the walls of `near` when they cover the path's region (and
/// queries the broadphase otherwise). `near` must have been gathered in `world`. The result
/// is the same as [`first_contact`]'s: the walls tested are a superset of the query's
/// (those of a block of cells holding the region's cells), every one filtered the same way,
/// and the earliest hit does not depend on their order.
pub fn first_contact_near(
    world: &World,
    path: &Path,
    radius: f64,
    near: Option<&NearWalls>,
    scratch: &mut QueryScratch,
) -> Option<f64> {
    let r = radius + CONTACT_SLOP;
    let Some((sweep, bounds)) = Sweep::new(path) else {
        return overlaps(world, path.start(), radius, scratch).then_some(0.0);
    };
    let region = bounds.inflated(r);
    let segments = world.segments();
    let mut best = Best::NONE;
    let candidates = match near.and_then(|n| n.covering(world, &region)) {
        Some(items) => items,
        None => world.candidates(&region, scratch),
    };
    for &i in candidates {
        let seg = &segments[i as usize];
        if !seg.aabb().intersects(&region) || sweep.separated(seg, r) {
            continue;
        }
        let wall = WallFrame::new(seg, sweep.p0);
        if wall.touches(r) {
            return Some(0.0);
        }
        // An end circle can only be reached if its centre lies in the inflated path box.
        if region.contains(seg.a) {
            sweep.hit_circle(wall.qa, r, &mut best);
        }
        if region.contains(seg.b) {
            sweep.hit_circle(wall.qb, r, &mut best);
        }
        sweep.hit_sides(&wall, r, &mut best);
    }
    best.found().then(|| sweep.fraction(best.u))
}

/// Whether a disc of `radius` at `centre` touches a wall (distance ≤ `radius +`
/// [`CONTACT_SLOP`], the same test as the start of [`first_contact`]).
pub fn overlaps(world: &World, centre: Vec2, radius: f64, scratch: &mut QueryScratch) -> bool {
    let r = radius + CONTACT_SLOP;
    let region = Aabb::new(centre, centre).inflated(r);
    let segments = world.segments();
    world
        .candidates(&region, scratch)
        .iter()
        .any(|&i| WallFrame::new(&segments[i as usize], centre).touches(r))
}

/// Exact distance from `centre` to the nearest wall, searched through the broadphase in
/// boxes that double in size until the nearest wall found is provably the nearest.
pub fn min_distance(world: &World, centre: Vec2, scratch: &mut QueryScratch) -> f64 {
    let segments = world.segments();
    let bounds = world.bounds();
    let mut half = world.grid().cell_size();
    loop {
        let region = Aabb::new(centre, centre).inflated(half);
        let best_sq = world
            .candidates(&region, scratch)
            .iter()
            .map(|&i| distance_sq(&segments[i as usize], centre))
            .fold(f64::INFINITY, f64::min);
        // A wall nearer than `half` crosses the box, so it is among the candidates.
        let covers_all = region.contains(bounds.min) && region.contains(bounds.max);
        if best_sq <= half * half || covers_all {
            return best_sq.sqrt();
        }
        half *= 2.0;
    }
}

/// Squared distance from `p` to a segment.
#[inline]
fn distance_sq(s: &Segment, p: Vec2) -> f64 {
    (s.closest_point(p) - p).norm_sq()
}

/// A wall seen from a point: its frame and the point's coordinates in it.
struct WallFrame {
    /// Unit direction from `a` to `b`.
    dir: Vec2,
    /// Unit normal, `dir` turned by +90°.
    normal: Vec2,
    /// Length of the wall.
    len: f64,
    /// The point minus end `a`.
    qa: Vec2,
    /// The point minus end `b`.
    qb: Vec2,
    /// Position of the point along the wall (0 at `a`, `len` at `b`).
    along: f64,
    /// Signed offset of the point from the wall's line.
    offset: f64,
}

impl WallFrame {
    #[inline]
    fn new(seg: &Segment, p: Vec2) -> Self {
        let d = seg.b - seg.a;
        let len = d.norm();
        let dir = d * (1.0 / len);
        let normal = dir.perp();
        let qa = p - seg.a;
        WallFrame {
            dir,
            normal,
            len,
            qa,
            qb: p - seg.b,
            along: dir.dot(qa),
            offset: normal.dot(qa),
        }
    }

    /// Whether the point is within `r` of the wall.
    #[inline]
    fn touches(&self, r: f64) -> bool {
        let r2 = r * r;
        self.qa.norm_sq() <= r2
            || self.qb.norm_sq() <= r2
            || (self.offset.abs() <= r && self.along >= 0.0 && self.along <= self.len)
    }
}

/// The earliest root found so far: its pseudo-angle key and its parameter `u`.
#[derive(Clone, Copy)]
struct Best {
    key: f64,
    u: f64,
}

impl Best {
    const NONE: Best = Best {
        key: f64::INFINITY,
        u: f64::NAN,
    };

    #[inline]
    fn found(&self) -> bool {
        self.key < f64::INFINITY
    }
}

/// A moving path in the frame of its start point (see the module docs).
struct Sweep {
    /// Start point.
    p0: Vec2,
    /// Unit tangent at the start, in the direction of motion.
    tangent: Vec2,
    /// Unit normal towards the centre of curvature (for a line: `tangent` turned by +90°).
    normal: Vec2,
    /// Curvature (1/m), 0 for a line.
    kappa: f64,
    /// Largest key inside the path: its length for a line, the pseudo-angle of the sweep
    /// for an arc (∞ for sweeps of a full turn or more).
    limit: f64,
    /// Converts the end of the path to 1: 1/length for a line, 1/|sweep| for an arc.
    scale: f64,
    /// The path lies in the band `0 ≤ normal·(p − p0) ≤ band` (0 for a line).
    band: f64,
}

impl Sweep {
    /// The local form of a path and a box holding it, or `None` if it does not move.
    #[inline]
    fn new(path: &Path) -> Option<(Sweep, Aabb)> {
        match *path {
            Path::Still(_) => None,
            Path::Line { from, to } => {
                let d = to - from;
                let len = d.norm();
                if len == 0.0 || !len.is_finite() {
                    return None;
                }
                let tangent = d * (1.0 / len);
                let sweep = Sweep {
                    p0: from,
                    tangent,
                    normal: tangent.perp(),
                    kappa: 0.0,
                    limit: len,
                    scale: 1.0 / len,
                    band: 0.0,
                };
                Some((sweep, Aabb::new(from.min(to), from.max(to))))
            }
            Path::Arc {
                centre,
                radius,
                start_angle,
                sweep,
            } => {
                debug_assert!(radius >= 0.0, "arc radius must be ≥ 0, got {radius}");
                let turn = sweep.abs();
                if radius == 0.0 || turn == 0.0 {
                    return None;
                }
                let out = Vec2::from_angle(start_angle);
                let tangent = if sweep > 0.0 { out.perp() } else { -out.perp() };
                let normal = -out;
                let p0 = centre + out * radius;
                let half_tan = (0.5 * turn).tan();
                // Offset of the end along the normal: R(1 − cos turn) = 2R·τ²/(1 + τ²).
                let k = 2.0 * radius * half_tan / (1.0 + half_tan * half_tan);
                let end_offset = k * half_tan;
                let bounds = if turn < ARC_BOX_TRIANGLE {
                    // The arc lies in the triangle of its ends and the crossing of their
                    // tangents; the end is found from tan(turn/2) without more trigonometry.
                    let end = p0 + tangent * k + normal * end_offset;
                    let apex = p0 + tangent * (radius * half_tan);
                    Aabb::new(p0, p0).including(end).including(apex)
                } else {
                    let e = Vec2::new(radius, radius);
                    Aabb::new(centre - e, centre + e)
                };
                let sweep = Sweep {
                    p0,
                    tangent,
                    normal,
                    kappa: 1.0 / radius,
                    limit: if turn >= TAU {
                        f64::INFINITY
                    } else {
                        pseudo_angle(half_tan)
                    },
                    scale: 1.0 / turn,
                    band: if turn < PI { end_offset } else { 2.0 * radius },
                };
                Some((sweep, bounds))
            }
        }
    }

    /// Whether the wall lies wholly on one side of the band holding the path, farther than
    /// `r` from it (a separating axis along the start normal).
    #[inline]
    fn separated(&self, seg: &Segment, r: f64) -> bool {
        let na = self.normal.dot(seg.a - self.p0);
        let nb = self.normal.dot(seg.b - self.p0);
        (na < -r && nb < -r) || (na > self.band + r && nb > self.band + r)
    }

    /// The ordering key of parameter `u` (∞ or NaN if `u` is not on the path).
    #[inline]
    fn key(&self, u: f64) -> f64 {
        if self.kappa == 0.0 {
            if u >= 0.0 {
                u
            } else {
                f64::INFINITY
            }
        } else {
            pseudo_angle(0.5 * self.kappa * u)
        }
    }

    /// The fraction of the path at parameter `u`.
    #[inline]
    fn fraction(&self, u: f64) -> f64 {
        if self.kappa == 0.0 {
            return (u * self.scale).clamp(0.0, 1.0);
        }
        let mut theta = 2.0 * (0.5 * self.kappa * u).atan();
        if theta < 0.0 {
            theta += TAU;
        }
        (theta * self.scale).clamp(0.0, 1.0)
    }

    /// The displacement from the start at parameter `u`, as (tangent, normal) components.
    #[inline]
    fn displacement(&self, u: f64) -> (f64, f64) {
        let tau = 0.5 * self.kappa * u;
        if tau.is_infinite() {
            return (0.0, 2.0 / self.kappa);
        }
        let k = u / (1.0 + tau * tau);
        (k, tau * k)
    }

    /// Records in `best` the earliest hit of the path (which starts outside the capsule of
    /// radius `r`) with the capsule's side lines, beside the wall.
    #[inline]
    fn hit_sides(&self, wall: &WallFrame, r: f64, best: &mut Best) {
        let a = wall.normal.dot(self.tangent);
        let b = wall.normal.dot(self.normal);
        let dt = wall.dir.dot(self.tangent);
        let dn = wall.dir.dot(self.normal);
        for h in [r, -r] {
            // normal·(p(u) − wall a) = h  ⇔  (κ/2)(b + κg/2)·u² + a·u + g = 0,  g = offset − h.
            let g = wall.offset - h;
            let w = b + self.kappa * g;
            let disc = 0.25 * (1.0 - w) * (1.0 + w);
            if disc < 0.0 {
                continue;
            }
            let quad = 0.5 * self.kappa * (b + 0.5 * self.kappa * g);
            for u in roots(quad, 0.5 * a, g, disc) {
                let key = self.key(u);
                if !(key <= self.limit && key < best.key) {
                    continue;
                }
                let (ct, cn) = self.displacement(u);
                let along = wall.along + ct * dt + cn * dn;
                if along >= -SIDE_TOL && along <= wall.len + SIDE_TOL {
                    *best = Best { key, u };
                }
            }
        }
    }

    /// Records in `best` the earliest hit of the path with the circle of radius `r` around
    /// a wall end, given `q` = start − end (the start lies outside the circle).
    #[inline]
    fn hit_circle(&self, q: Vec2, r: f64, best: &mut Best) {
        // |p(u) − end|² = r²  ⇔  (1 + κ(q·N + κg/4))·u² + 2(q·T)·u + g = 0,  g = |q|² − r².
        let g = q.norm_sq() - r * r;
        let qt = q.dot(self.tangent);
        let qn = q.dot(self.normal);
        let w = qn + 0.5 * self.kappa * g;
        let disc = (r - w) * (r + w);
        if disc < 0.0 || (self.kappa == 0.0 && qt >= 0.0) {
            return;
        }
        let quad = 1.0 + self.kappa * (qn + 0.25 * self.kappa * g);
        for u in roots(quad, qt, g, disc) {
            let key = self.key(u);
            if key <= self.limit && key < best.key {
                *best = Best { key, u };
            }
        }
    }
}

/// Both roots of `a·u² + 2b·u + c = 0` given its reduced discriminant `disc = b² − ac` ≥ 0,
/// in the cancellation-free form `q/a`, `c/q` with `q = −(b + sign(b)·√disc)`. A vanishing
/// `a` gives an infinite root (θ = π on an arc); meaningless roots come out as NaN.
#[inline]
fn roots(a: f64, b: f64, c: f64, disc: f64) -> [f64; 2] {
    let q = -(b + disc.sqrt().copysign(b));
    [q / a, c / q]
}

/// A monotone, trigonometry-free stand-in for the angle θ ∈ [0, 2π) turned along an arc,
/// from `tau` = tan(θ/2): θ ∈ [0, π) maps to [0, 1), θ = π (τ = ±∞) to 1, θ ∈ (π, 2π) to
/// (1, 2). Precise where θ is small, so tiny sweeps keep their relative accuracy.
#[inline]
fn pseudo_angle(tau: f64) -> f64 {
    if tau.is_infinite() {
        1.0
    } else if tau >= 0.0 {
        tau / (1.0 + tau)
    } else {
        2.0 + tau / (1.0 - tau)
    }
}

#[cfg(test)]
mod tests;
