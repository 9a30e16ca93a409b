//! The exact true range of a cone: the ring walk of the world's grid around the apex
//! ([`cone_range`]) and the brute-force reference it is checked against.

use super::cone::Cone;
use crate::geom::{Segment, Vec2};
use crate::world::{QueryScratch, World};

/// The exact true range seen by `cone` in `world` (metres, in [0, max range]).
///
/// Walks the world's grid in square rings of cells around the apex, nearest ring first,
/// restricted to the cells under the sector's bounding box; cells wholly outside the wedge
/// are skipped, and the walk stops as soon as every unvisited cell is farther (within the
/// wedge) than the best hit. A wall listed in several cells is simply tested again, so
/// `scratch` is not touched by this walk; it stays in the signature so that callers keep
/// owning the per-thread query state whatever broadphase sits underneath.
pub fn cone_range(world: &World, cone: &Cone, scratch: &mut QueryScratch) -> f64 {
    let _ = scratch;
    ring_search(world, cone)
}

/// [`cone_range`] by testing every wall: the reference the broadphase is checked against.
pub fn cone_range_brute_force(segments: &[Segment], cone: &Cone) -> f64 {
    segments
        .iter()
        .fold(cone.max_range * cone.max_range, |best, s| {
            cone.clip_dist_sq(s, best)
        })
        .sqrt()
}

/// The ring walk behind [`cone_range`].
fn ring_search(world: &World, cone: &Cone) -> f64 {
    let grid = world.grid();
    let segs = world.segments();
    let cell = grid.cell_size();
    let inv = 1.0 / cell;
    let origin = grid.origin();
    // Truncation is the floor here: negative values are clamped to 0 first.
    let cell_of = |v: f64, n: usize| (v.max(0.0) as isize).min(n as isize - 1);
    let reach = cone.reach();
    let bounds = cone.bounds();
    let lo = (bounds.min - origin) * inv;
    let hi = (bounds.max - origin) * inv;
    let (c0, c1) = (cell_of(lo.x, grid.cols()), cell_of(hi.x, grid.cols()));
    let (r0, r1) = (cell_of(lo.y, grid.rows()), cell_of(hi.y, grid.rows()));
    // The apex in cell units; its cell, clamped into the searched range.
    let a = (cone.apex - origin) * inv;
    let ca = (a.x.max(0.0) as isize).clamp(c0, c1);
    let ra = (a.y.max(0.0) as isize).clamp(r0, r1);
    // Half-extent of a cell, and the support of a cell box along each inward normal.
    let half = 0.5 * cell;
    let ext_l = half * (cone.n_left.x.abs() + cone.n_left.y.abs());
    let ext_r = half * (cone.n_right.x.abs() + cone.n_right.y.abs());
    // Squared reach per squared cell side, for the stopping test in cell units.
    let m2 = reach.map(|m| m * m * inv * inv);
    let mut best = cone.max_range * cone.max_range;
    let visit = |c: isize, r: isize, best: &mut f64| {
        let v = origin + Vec2::new((c as f64 + 0.5) * cell, (r as f64 + 0.5) * cell) - cone.apex;
        if cone.n_left.dot(v) < -ext_l || cone.n_right.dot(v) < -ext_r {
            return;
        }
        for &i in grid.cell_items(c as usize, r as usize) {
            *best = cone.clip_dist_sq(&segs[i as usize], *best);
        }
    };
    visit(ca, ra, &mut best);
    for k in 1isize.. {
        // Stop once every side of the visited block that still has cells of the searched
        // range beyond it is at least the best distance away from the apex within the
        // wedge: a gap g > 0 (cell units) beyond a side of reach m leaves wedge points no
        // nearer than g · cell / m.
        let far = |beyond: bool, g: f64, m2: f64| !beyond || (g > 0.0 && g * g >= best * m2);
        if far(ca - k >= c0, a.x - (ca - k + 1) as f64, m2[0])
            && far(ca + k <= c1, (ca + k) as f64 - a.x, m2[1])
            && far(ra - k >= r0, a.y - (ra - k + 1) as f64, m2[2])
            && far(ra + k <= r1, (ra + k) as f64 - a.y, m2[3])
        {
            break;
        }
        let (cl, ch) = ((ca - k).max(c0), (ca + k).min(c1));
        for r in [ra - k, ra + k] {
            if r >= r0 && r <= r1 {
                for c in cl..=ch {
                    visit(c, r, &mut best);
                }
            }
        }
        let (rl, rh) = ((ra - k + 1).max(r0), (ra + k - 1).min(r1));
        for c in [ca - k, ca + k] {
            if c >= c0 && c <= c1 {
                for r in rl..=rh {
                    visit(c, r, &mut best);
                }
            }
        }
    }
    best.sqrt()
}
