//! Ultrasonic range sensors: exact cone ranges and the beam noise model.
//!
//! A sensor sees a closed circular sector (a [`Cone`]): the points within `max_range` of
//! its apex whose bearing differs from the sensor's direction by at most `half_angle`.
//! Its true reading is the distance from the apex to the nearest wall point inside the
//! sector, or `max_range` when the sector holds no wall point. [`cone_range`] computes it
//! exactly: each wall is clipped to the wedge bounded by the two boundary half-planes and
//! the clipped piece's distance to the apex is taken; the grid broadphase is walked in
//! rings of cells around the apex, nearest first, and the walk stops once no unvisited
//! cell can hold a closer point.
//!
//! The robot carries three sensors, always numbered u1 = right (−90°), u2 = front (0°),
//! u3 = left (+90°), i.e. index 0 = right, 1 = front, 2 = left ([`robot_cones`],
//! [`SensorRig`], [`true_ranges`]), configured by [`SensorConfig`].
//!
//! Readings are corrupted by the beam model of Thrun, Burgard & Fox, *Probabilistic
//! Robotics*, §6.3 ([`BeamNoiseConfig::sample`]).

use crate::config::{check_positive, check_range, ConfigError};
use crate::geom::{wrap_angle, Aabb, Pose, Segment, Vec2};
use crate::world::{QueryScratch, World};
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// Number of ultrasonic sensors on the robot.
pub const N_SENSORS: usize = 3;

/// Mounting angle of each sensor relative to the heading (radians), in the project's order
/// u1 = right, u2 = front, u3 = left.
pub const SENSOR_OFFSETS: [f64; N_SENSORS] = [-FRAC_PI_2, 0.0, FRAC_PI_2];

/// The field of view of one sensor: a closed circular sector with its apex at the sensor.
///
/// Built by [`Cone::new`] (or [`robot_cones`], [`SensorRig::cones`]), which precomputes the
/// unit axis and the inward normals of the two boundary rays, so that a range query does
/// no trigonometry. The fields are read through accessors so that they cannot drift out of
/// step with the precomputed frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    apex: Vec2,
    axis: Vec2,
    /// Inward normal of the left (counter-clockwise) boundary ray.
    n_left: Vec2,
    /// Inward normal of the right (clockwise) boundary ray.
    n_right: Vec2,
    direction: f64,
    half_angle: f64,
    max_range: f64,
}

impl Cone {
    /// A cone at `apex` looking along `direction` (radians, any value; stored wrapped into
    /// (−π, π]), with the given half-angle
    /// (radians, in (0, π/2]) and maximum range (metres, > 0).
    ///
    /// # Panics
    /// If `half_angle` is not in (0, π/2] or `max_range` is not positive and finite (a
    /// wider cone is not convex, and the exact clipping relies on convexity).
    pub fn new(apex: Vec2, direction: f64, half_angle: f64, max_range: f64) -> Self {
        let (sin_half, cos_half) = half_angle.sin_cos();
        Self::from_parts(
            apex,
            wrap_angle(direction),
            Vec2::from_angle(direction),
            half_angle,
            sin_half,
            cos_half,
            max_range,
        )
    }

    /// [`Cone::new`] with the unit axis and the half-angle's sine and cosine given.
    #[inline]
    fn from_parts(
        apex: Vec2,
        direction: f64,
        axis: Vec2,
        half_angle: f64,
        sin_half: f64,
        cos_half: f64,
        max_range: f64,
    ) -> Self {
        assert!(
            half_angle > 0.0 && half_angle <= FRAC_PI_2,
            "cone half-angle must be in (0, π/2], got {half_angle}"
        );
        assert!(
            max_range > 0.0 && max_range.is_finite(),
            "cone max range must be positive, got {max_range}"
        );
        let (s, c) = (sin_half, cos_half);
        let (x, y) = (axis.x, axis.y);
        // Inward normals: the left boundary ray (the axis turned by +half_angle) turned
        // clockwise, i.e. the axis turned by half_angle − 90°; the right one mirrored.
        let n_left = Vec2::new(s * x + c * y, s * y - c * x);
        let n_right = Vec2::new(s * x - c * y, c * x + s * y);
        Cone {
            apex,
            axis,
            n_left,
            n_right,
            direction,
            half_angle,
            max_range,
        }
    }

    /// The sensor's position (metres).
    #[inline]
    pub fn apex(&self) -> Vec2 {
        self.apex
    }

    /// The direction of the cone's axis (radians, counter-clockwise from +x, in (−π, π]).
    #[inline]
    pub fn direction(&self) -> f64 {
        self.direction
    }

    /// The unit vector along the axis.
    #[inline]
    pub fn axis(&self) -> Vec2 {
        self.axis
    }

    /// Half the opening angle (radians).
    #[inline]
    pub fn half_angle(&self) -> f64 {
        self.half_angle
    }

    /// The maximum range (metres).
    #[inline]
    pub fn max_range(&self) -> f64 {
        self.max_range
    }

    /// How far the sector reaches beyond its apex along −x, +x, −y, +y, per metre of
    /// range: 1 for an axis direction inside the wedge, else the cosine of the angle to
    /// the nearer boundary ray, and 0 if that is negative. A wedge point `p` with
    /// `e · (p − apex) ≥ g > 0` is at least `g / reach(e)` from the apex.
    #[inline]
    fn reach(&self) -> [f64; 4] {
        let (nl, nr) = (self.n_left, self.n_right);
        // The boundary rays, from their normals.
        let (ul, ur) = (nl.perp(), Vec2::new(nr.y, -nr.x));
        let r = |nl: f64, nr: f64, ul: f64, ur: f64| {
            if nl >= 0.0 && nr >= 0.0 {
                1.0
            } else {
                ul.max(ur).max(0.0)
            }
        };
        [
            r(-nl.x, -nr.x, -ul.x, -ur.x),
            r(nl.x, nr.x, ul.x, ur.x),
            r(-nl.y, -nr.y, -ul.y, -ur.y),
            r(nl.y, nr.y, ul.y, ur.y),
        ]
    }

    /// The smallest box holding the whole sector.
    #[inline]
    pub fn bounds(&self) -> Aabb {
        let m = self.reach();
        Aabb::new(
            self.apex - Vec2::new(m[0], m[2]) * self.max_range,
            self.apex + Vec2::new(m[1], m[3]) * self.max_range,
        )
    }

    /// Whether the point lies in the closed sector.
    pub fn contains(&self, p: Vec2) -> bool {
        let v = p - self.apex;
        self.n_left.dot(v) >= 0.0
            && self.n_right.dot(v) >= 0.0
            && v.norm_sq() <= self.max_range * self.max_range
    }

    /// `min(best_sq, d²)`, where `d` is the distance from the apex to the part of `s`
    /// inside the wedge (the sector without its range limit).
    #[inline(always)]
    fn clip_dist_sq(&self, s: &Segment, best_sq: f64) -> f64 {
        let pa = s.a - self.apex;
        let pb = s.b - self.apex;
        let (la, lb) = (self.n_left.dot(pa), self.n_left.dot(pb));
        let (ra, rb) = (self.n_right.dot(pa), self.n_right.dot(pb));
        if (la < 0.0 && lb < 0.0) || (ra < 0.0 && rb < 0.0) {
            return best_sq;
        }
        // Liang–Barsky clip of a + t (b − a), t ∈ [0, 1], against both half-planes.
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        if la < 0.0 {
            t0 = la / (la - lb);
        } else if lb < 0.0 {
            t1 = la / (la - lb);
        }
        if ra < 0.0 {
            t0 = t0.max(ra / (ra - rb));
        } else if rb < 0.0 {
            t1 = t1.min(ra / (ra - rb));
        }
        if t0 > t1 {
            return best_sq;
        }
        let e = pb - pa;
        let t = (-pa.dot(e) / e.norm_sq()).clamp(t0, t1);
        (pa + e * t).norm_sq().min(best_sq)
    }
}

/// The three sensor cones of a robot at `pose`, in the order right, front, left (u1, u2,
/// u3). Each apex is `mount_radius` from the robot centre along the sensor's direction.
pub fn robot_cones(pose: &Pose, mount_radius: f64, half_angle: f64, max_range: f64) -> [Cone; 3] {
    SensorRig::from_parts(mount_radius, half_angle, max_range).cones(pose)
}

/// The robot's three sensors with their geometry precomputed (one per environment): the
/// cones of a pose then cost one sine and cosine of the heading and no other trigonometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorRig {
    mount_radius: f64,
    half_angle: f64,
    sin_half: f64,
    cos_half: f64,
    max_range: f64,
}

impl SensorRig {
    /// The sensors of `cfg` on a robot of radius `robot_radius` (the apexes sit
    /// `max(robot_radius − cfg.mount_inset, 0)` from the centre).
    pub fn new(cfg: &SensorConfig, robot_radius: f64) -> Self {
        let mount = (robot_radius - cfg.mount_inset).max(0.0);
        Self::from_parts(mount, cfg.half_angle(), cfg.max_range)
    }

    fn from_parts(mount_radius: f64, half_angle: f64, max_range: f64) -> Self {
        let (sin_half, cos_half) = half_angle.sin_cos();
        SensorRig {
            mount_radius,
            half_angle,
            sin_half,
            cos_half,
            max_range,
        }
    }

    /// Maximum range of every sensor (metres).
    pub fn max_range(&self) -> f64 {
        self.max_range
    }

    /// Distance of each apex from the robot centre (metres).
    pub fn mount_radius(&self) -> f64 {
        self.mount_radius
    }

    /// The three cones at `pose`: right, front, left.
    pub fn cones(&self, pose: &Pose) -> [Cone; 3] {
        let h = Vec2::from_angle(pose.theta);
        std::array::from_fn(|i| self.cone(pose, h, i))
    }

    /// The exact true readings at `pose`: right, front, left.
    pub fn true_ranges(&self, world: &World, pose: &Pose, scratch: &mut QueryScratch) -> [f64; 3] {
        let h = Vec2::from_angle(pose.theta);
        let mut out = [0.0; 3];
        for (i, r) in out.iter_mut().enumerate() {
            *r = cone_range(world, &self.cone(pose, h, i), scratch);
        }
        out
    }

    /// Cone `i` (0 right, 1 front, 2 left) of a robot at `pose` with heading vector `h`.
    #[inline]
    fn cone(&self, pose: &Pose, h: Vec2, i: usize) -> Cone {
        let axis = match i {
            0 => Vec2::new(h.y, -h.x),
            1 => h,
            _ => h.perp(),
        };
        Cone::from_parts(
            pose.position() + axis * self.mount_radius,
            wrap_angle(pose.theta + SENSOR_OFFSETS[i]),
            axis,
            self.half_angle,
            self.sin_half,
            self.cos_half,
            self.max_range,
        )
    }
}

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

/// The exact true readings of the three sensors of a robot at `pose` (right, front, left).
///
/// The apexes sit `robot_radius − cfg.mount_inset` from the centre (on the rim by default).
/// Builds a [`SensorRig`] each call; keep one instead to save the half-angle's trigonometry.
pub fn true_ranges(
    world: &World,
    pose: &Pose,
    cfg: &SensorConfig,
    robot_radius: f64,
    scratch: &mut QueryScratch,
) -> [f64; 3] {
    SensorRig::new(cfg, robot_radius).true_ranges(world, pose, scratch)
}

/// Geometry and noise of the ultrasonic sensors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    /// Full opening angle of each cone (degrees), in (0, 180]. Default 40 (the paper);
    /// above 90 the three cones overlap.
    pub aperture_deg: f64,
    /// Maximum range (metres), in (0, 100]; also the reading when nothing is seen.
    /// Default 4.0 (the paper).
    pub max_range: f64,
    /// How far inside the robot's rim the sensors sit (metres), in [0, 1]; the apex is
    /// `max(robot radius − mount_inset, 0)` from the centre. Default 0: on the rim.
    pub mount_inset: f64,
    /// Reading noise. Default: [`BeamNoiseConfig::default`].
    pub noise: BeamNoiseConfig,
}

impl Default for SensorConfig {
    fn default() -> Self {
        SensorConfig {
            aperture_deg: 40.0,
            max_range: 4.0,
            mount_inset: 0.0,
            noise: BeamNoiseConfig::default(),
        }
    }
}

impl SensorConfig {
    /// Half the opening angle (radians).
    pub fn half_angle(&self) -> f64 {
        0.5 * self.aperture_deg.to_radians()
    }

    /// Checks every field; the error names the offending field (`noise.` for the noise).
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("aperture_deg", self.aperture_deg, 180.0)?;
        check_positive("max_range", self.max_range, 100.0)?;
        check_range("mount_inset", self.mount_inset, 0.0, 1.0)?;
        self.noise.validate().map_err(|e| e.within("noise"))
    }
}

/// Parameters of the beam model: the mixture weights and the shapes of its parts.
///
/// The defaults describe a cheap ultrasonic ranger seeing smooth walls: readings are mostly
/// good to a few centimetres, with 3 % outliers (raise them to study robustness: the
/// `ftnav reproduce` report sweeps the outlier rate); the usual failure is a missed echo
/// (specular reflection off a wall met at a grazing angle), which reads as maximum range;
/// rarer are early echoes
/// (cross-talk, clutter the map does not hold), concentrated near the sensor, and
/// spurious readings anywhere.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BeamNoiseConfig {
    /// Whether readings are corrupted at all; when off, the reading is the true range.
    /// Default `true`.
    pub enabled: bool,
    /// Weight of a correct reading: a Gaussian around the true range, truncated to
    /// [0, max range]. Default 0.97.
    pub w_hit: f64,
    /// Weight of an unexpectedly short reading: exponential, truncated to [0, true range].
    /// Default 0.01.
    pub w_short: f64,
    /// Weight of a missed echo, read as the maximum range. Default 0.01.
    pub w_max: f64,
    /// Weight of a uniform random reading in [0, max range]. Default 0.01.
    pub w_rand: f64,
    /// Standard deviation of a correct reading (metres), in [0, 10]; 0 makes hits exact.
    /// Default 0.03 (a few centimetres: ranging jitter plus the spread of the echo over the
    /// beam's width).
    pub sigma_hit: f64,
    /// Rate of the short-reading exponential (per metre), in (0, 100]. Default 1.0: early
    /// echoes are most likely within the first metre or so.
    pub lambda_short: f64,
}

impl Default for BeamNoiseConfig {
    fn default() -> Self {
        BeamNoiseConfig {
            enabled: true,
            w_hit: 0.97,
            w_short: 0.01,
            w_max: 0.01,
            w_rand: 0.01,
            sigma_hit: 0.03,
            lambda_short: 1.0,
        }
    }
}

impl BeamNoiseConfig {
    /// Noise switched off: readings are the true ranges.
    pub fn disabled() -> Self {
        BeamNoiseConfig {
            enabled: false,
            ..Self::default()
        }
    }

    /// Checks every field: weights in [0, 1] summing to 1 within 1e-9 (a sum error is
    /// reported against `w_hit`), `sigma_hit` in [0, 10], `lambda_short` in (0, 100].
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("w_hit", self.w_hit, 0.0, 1.0)?;
        check_range("w_short", self.w_short, 0.0, 1.0)?;
        check_range("w_max", self.w_max, 0.0, 1.0)?;
        check_range("w_rand", self.w_rand, 0.0, 1.0)?;
        let sum = self.weight_sum();
        if (sum - 1.0).abs() > 1e-9 {
            return Err(ConfigError::invalid(
                "w_hit",
                format!("w_hit + w_short + w_max + w_rand must sum to 1, got {sum}"),
            ));
        }
        check_range("sigma_hit", self.sigma_hit, 0.0, 10.0)?;
        check_positive("lambda_short", self.lambda_short, 100.0)
    }

    fn weight_sum(&self) -> f64 {
        self.w_hit + self.w_short + self.w_max + self.w_rand
    }

    /// A noisy reading in [0, `max_range`] (`max_range` > 0) for the true range
    /// `true_range` (clamped into [0, `max_range`] first): the beam model of *Probabilistic
    /// Robotics* (§6.3).
    ///
    /// One of four parts is picked with probabilities proportional to the weights: a
    /// Gaussian hit around the true range, a short reading, the maximum range, or a uniform
    /// reading. One uniform draw picks the part and, rescaled, also serves as the draw of
    /// the short and uniform parts; a hit takes one more (standard normal) draw per try,
    /// re-drawn while it falls outside [0, max range] (rare, except within a few σ of either
    /// end, where at most about half the tries are re-drawn). So a reading costs one or two
    /// draws and is a pure function of the stream. Returns the true range, drawing nothing,
    /// when disabled.
    #[inline]
    pub fn sample(&self, true_range: f64, max_range: f64, rng: &mut impl Rng) -> f64 {
        let z = true_range.clamp(0.0, max_range);
        let sum = self.weight_sum();
        if !self.enabled || sum.is_nan() || sum <= 0.0 {
            return z;
        }
        let c_short = self.w_hit + self.w_short;
        let c_max = c_short + self.w_max;
        let u = rng.random::<f64>() * sum;
        if u < self.w_hit {
            self.sample_hit(z, max_range, rng)
        } else if u < c_short {
            let v = (u - self.w_hit) / self.w_short;
            // Inverse CDF of the exponential truncated to [0, z].
            let mass = -(-self.lambda_short * z).exp_m1();
            (-(-v * mass).ln_1p() / self.lambda_short).clamp(0.0, z)
        } else if u < c_max {
            max_range
        } else {
            // (0/0 only if rounding lands on a zero-weight part; max/min then pick 0.)
            let v = (u - c_max) / self.w_rand;
            (v * max_range).max(0.0).min(max_range)
        }
    }

    /// A Gaussian around `z`, truncated to [0, `max_range`] by re-drawing.
    fn sample_hit(&self, z: f64, max_range: f64, rng: &mut impl Rng) -> f64 {
        let mut x = z;
        for _ in 0..MAX_HIT_TRIES {
            let n: f64 = rng.sample(StandardNormal);
            x = z + self.sigma_hit * n;
            if (0.0..=max_range).contains(&x) {
                return x;
            }
        }
        x.clamp(0.0, max_range)
    }
}

/// Hit tries before a Gaussian reading outside [0, max] is clamped instead of re-drawn.
/// Each try lands inside with probability at least 1/2 while σ is small against the max
/// range, so the clamp is practically never reached.
const MAX_HIT_TRIES: usize = 64;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SimRng;
    use rand::SeedableRng;

    const HALF: f64 = 20.0 * std::f64::consts::PI / 180.0;

    fn seg(ax: f64, ay: f64, bx: f64, by: f64) -> Segment {
        Segment::new(Vec2::new(ax, ay), Vec2::new(bx, by))
    }

    fn world(segs: Vec<Segment>) -> World {
        World::new(segs).unwrap()
    }

    /// Range of a cone at the origin looking along +x, through every path.
    fn range_x(segs: &[Segment]) -> f64 {
        let w = world(segs.to_vec());
        let cone = Cone::new(Vec2::ZERO, 0.0, HALF, 4.0);
        let mut scratch = QueryScratch::new();
        let ring = cone_range(&w, &cone, &mut scratch);
        assert_eq!(ring, cone_range_brute_force(segs, &cone));
        ring
    }

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-12, "{a} != {b}");
    }

    #[test]
    fn facing_wall_reads_distance_from_the_rim() {
        let w = world(vec![seg(2.0, -1.0, 2.0, 1.0)]);
        let mut scratch = QueryScratch::new();
        let r = true_ranges(
            &w,
            &Pose::new(0.0, 0.0, 0.0),
            &SensorConfig::default(),
            0.09,
            &mut scratch,
        );
        close(r[1], 1.91);
        assert_eq!((r[0], r[2]), (4.0, 4.0));
        close(range_x(&[seg(2.0, -1.0, 2.0, 1.0)]), 2.0);
    }

    #[test]
    fn aperture_edge_is_sharp() {
        let radial = |deg: f64| {
            let u = Vec2::from_angle(deg.to_radians());
            Segment::new(u * 1.0, u * 1.5)
        };
        assert_eq!(range_x(&[radial(21.0)]), 4.0);
        assert_eq!(range_x(&[radial(-21.0)]), 4.0);
        close(range_x(&[radial(19.0)]), 1.0);
        close(range_x(&[radial(-19.0)]), 1.0);
    }

    #[test]
    fn slanted_wall_is_nearest_on_the_boundary_ray() {
        // The line x + y = 2: its foot (1, 1) is at 45°, outside the cone, so the nearest
        // point seen lies on the upper boundary ray, t (cos 20°, sin 20°).
        let expected = 2.0 / (HALF.cos() + HALF.sin());
        close(range_x(&[seg(0.5, 1.5, 2.5, -0.5)]), expected);
        // A horizontal wall above the sensor, reaching behind it: seen at 0.5 / sin 20°.
        close(range_x(&[seg(-2.0, 0.5, 3.0, 0.5)]), 0.5 / HALF.sin());
    }

    #[test]
    fn walls_behind_or_beyond_are_not_seen() {
        assert_eq!(range_x(&[seg(4.2, -1.0, 4.2, 1.0)]), 4.0);
        close(range_x(&[seg(3.8, -1.0, 3.8, 1.0)]), 3.8);
        assert_eq!(range_x(&[seg(-1.0, -3.0, -1.0, 3.0)]), 4.0);
        // The line y = x − 0.5 starts behind the apex and crosses the lower boundary ray.
        close(
            range_x(&[seg(-0.5, -1.0, 1.5, 1.0)]),
            0.5 / (HALF.cos() + HALF.sin()),
        );
        // A wall through the apex reads zero.
        assert_eq!(range_x(&[seg(-2.0, 0.0, 2.0, 0.0)]), 0.0);
    }

    #[test]
    fn robot_cones_are_right_front_left() {
        let c = robot_cones(&Pose::new(1.0, 2.0, FRAC_PI_2), 0.09, HALF, 4.0);
        let apexes = [
            Vec2::new(1.09, 2.0),
            Vec2::new(1.0, 2.09),
            Vec2::new(0.91, 2.0),
        ];
        let dirs = [0.0, FRAC_PI_2, std::f64::consts::PI];
        for i in 0..3 {
            assert!(
                c[i].apex().dist(apexes[i]) < 1e-12,
                "{i}: {:?}",
                c[i].apex()
            );
            close(c[i].direction(), dirs[i]);
            assert!(c[i].axis().dist(Vec2::from_angle(dirs[i])) < 1e-12);
        }
        // Sensors set 4 cm inside the rim of a 9 cm robot sit 5 cm from the centre.
        let inset = SensorConfig {
            mount_inset: 0.04,
            ..SensorConfig::default()
        };
        let front = SensorRig::new(&inset, 0.09).cones(&Pose::new(1.0, 2.0, 0.0))[1];
        assert!(front.apex().dist(Vec2::new(1.05, 2.0)) < 1e-12);
        // In a corridor with the right wall nearer than the left one: the front cone first
        // meets the right wall on its boundary ray.
        let w = world(vec![
            seg(-3.0, -0.5, 3.0, -0.5),
            seg(-3.0, 1.0, 3.0, 1.0),
            seg(2.0, -0.5, 2.0, 1.0),
        ]);
        let r = true_ranges(
            &w,
            &Pose::new(0.0, 0.0, 0.0),
            &SensorConfig::default(),
            0.09,
            &mut QueryScratch::new(),
        );
        close(r[0], 0.41);
        close(r[1], 0.5 / HALF.sin());
        close(r[2], 0.91);
    }

    #[test]
    fn sector_box_holds_the_arc() {
        let c = Cone::new(Vec2::new(1.0, 1.0), 0.1, HALF, 2.0);
        let b = c.bounds().inflated(1e-12);
        for i in 0..=100 {
            let a = 0.1 - HALF + 2.0 * HALF * i as f64 / 100.0;
            let p = Vec2::new(1.0, 1.0) + Vec2::from_angle(a) * 2.0;
            assert!(b.contains(p), "{p:?}");
        }
        // The arc crosses +x, so the box reaches x = 3; it spans the boundary rays in y and
        // starts at the apex in x.
        close(c.bounds().max.x, 3.0);
        close(c.bounds().min.x, 1.0);
        close(c.bounds().max.y, 1.0 + 2.0 * (0.1 + HALF).sin());
        close(c.bounds().min.y, 1.0 + 2.0 * (0.1 - HALF).sin());
        // Looking along −y, the box is symmetric about x = 1 and reaches y = −1.
        let down = Cone::new(Vec2::new(1.0, 1.0), -FRAC_PI_2, HALF, 2.0).bounds();
        close(down.min.y, -1.0);
        close(down.max.y, 1.0);
        close(down.max.x - 1.0, 2.0 * HALF.sin());
        close(1.0 - down.min.x, 2.0 * HALF.sin());
        assert!(c.contains(Vec2::new(2.0, 1.0)) && !c.contains(Vec2::new(1.0, 2.0)));
    }

    /// Independent exact range: the nearest point of a segment within a wedge is its foot
    /// of perpendicular, an end point or a crossing with a boundary ray; inside-tests by
    /// angle.
    fn oracle(segs: &[Segment], apex: Vec2, dir: f64, half: f64, max: f64) -> f64 {
        let inside = |p: Vec2| {
            let v = p - apex;
            v.norm_sq() == 0.0 || wrap_angle(v.y.atan2(v.x) - dir).abs() <= half + 1e-12
        };
        let mut best = max;
        for s in segs {
            let mut pts = vec![s.a, s.b, s.closest_point(apex)];
            for side in [-1.0, 1.0] {
                let u = Vec2::from_angle(dir + side * half);
                let e = s.b - s.a;
                let den = u.cross(e);
                if den != 0.0 {
                    let t = (s.a - apex).cross(e) / den;
                    let q = (s.a - apex).cross(u) / den;
                    if t >= 0.0 && (0.0..=1.0).contains(&q) {
                        pts.push(apex + u * t);
                    }
                }
            }
            for p in pts {
                if inside(p) {
                    best = best.min(p.dist(apex));
                }
            }
        }
        best
    }

    #[test]
    fn ring_walk_matches_brute_force_and_oracle_on_random_worlds() {
        let mut rng = SimRng::seed_from_u64(0x5E45);
        let mut scratch = QueryScratch::new();
        for _ in 0..40 {
            let n = rng.random_range(1..60);
            let segs: Vec<Segment> = (0..n)
                .map(|_| {
                    let a = Vec2::new(rng.random_range(-1.0..9.0), rng.random_range(-1.0..5.0));
                    let d = Vec2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
                    Segment::new(a, a + d)
                })
                .collect();
            let w = world(segs.clone());
            for _ in 0..200 {
                // Apexes also outside the walls' box, to exercise the clamped walk.
                let apex = Vec2::new(rng.random_range(-3.0..11.0), rng.random_range(-3.0..7.0));
                let dir = rng.random_range(-4.0..4.0);
                let half = rng.random_range(0.05..FRAC_PI_2);
                let max = rng.random_range(0.2..6.0);
                let cone = Cone::new(apex, dir, half, max);
                let ring = cone_range(&w, &cone, &mut scratch);
                assert_eq!(ring, cone_range_brute_force(&segs, &cone));
                let o = oracle(&segs, apex, wrap_angle(dir), half, max);
                assert!((ring - o).abs() < 1e-9, "ring {ring} oracle {o} {cone:?}");
            }
        }
    }

    #[test]
    fn ring_walk_matches_brute_force_among_dense_clutter_and_maze_walls() {
        // Many short walls, so that the first hit is often beaten by one in a later ring;
        // and walls on a 7 × 7 maze lattice, the layout the simulator runs in.
        let mut rng = SimRng::seed_from_u64(0xC1u64);
        let clutter: Vec<Segment> = (0..400)
            .map(|_| {
                let a = Vec2::new(rng.random_range(0.0..8.0), rng.random_range(0.0..4.0));
                let d = Vec2::from_angle(rng.random_range(0.0..6.3)) * rng.random_range(0.02..0.3);
                Segment::new(a, a + d)
            })
            .collect();
        let (w, h) = (8.0 / 7.0, 4.0 / 7.0);
        let mut lattice = Vec::new();
        for i in 0..=7 {
            for j in 0..7 {
                let (x, y) = (i as f64 * w, j as f64 * h);
                if i == 0 || i == 7 || rng.random::<f64>() < 0.4 {
                    lattice.push(seg(x, y, x, y + h));
                }
                let (x, y) = (j as f64 * w, i as f64 * h);
                if i == 0 || i == 7 || rng.random::<f64>() < 0.4 {
                    lattice.push(seg(x, y, x + w, y));
                }
            }
        }
        let mut scratch = QueryScratch::new();
        for segs in [clutter, lattice] {
            let w = world(segs.clone());
            for _ in 0..3000 {
                let apex = Vec2::new(rng.random_range(0.0..8.0), rng.random_range(0.0..4.0));
                let cone = Cone::new(apex, rng.random_range(-3.2..3.2), HALF, 4.0);
                let ring = cone_range(&w, &cone, &mut scratch);
                assert_eq!(ring, cone_range_brute_force(&segs, &cone), "{cone:?}");
            }
        }
    }

    fn model(w: [f64; 4], sigma_hit: f64, lambda_short: f64) -> BeamNoiseConfig {
        let cfg = BeamNoiseConfig {
            enabled: true,
            w_hit: w[0],
            w_short: w[1],
            w_max: w[2],
            w_rand: w[3],
            sigma_hit,
            lambda_short,
        };
        cfg.validate().unwrap();
        cfg
    }

    #[test]
    fn pure_parts_of_the_mixture() {
        let mut rng = SimRng::seed_from_u64(1);
        let hit = model([1.0, 0.0, 0.0, 0.0], 1e-12, 1.0);
        let max = model([0.0, 0.0, 1.0, 0.0], 0.03, 1.0);
        for z in [0.0, 0.7, 2.5, 4.0] {
            assert!((hit.sample(z, 4.0, &mut rng) - z).abs() < 1e-9);
            assert_eq!(max.sample(z, 4.0, &mut rng), 4.0);
        }
        let off = BeamNoiseConfig::disabled();
        assert_eq!(off.sample(1.234, 4.0, &mut rng), 1.234);
        assert_eq!(off.sample(7.0, 4.0, &mut rng), 4.0);
    }

    #[test]
    fn mixture_proportions_match_the_weights() {
        let (w, z, max, sigma, lambda) = ([0.5, 0.2, 0.2, 0.1], 3.0, 4.0, 0.01, 2.0);
        let m = model(w, sigma, lambda);
        let mut rng = SimRng::seed_from_u64(42);
        let n = 100_000;
        let (lo, hi) = (z - 5.0 * sigma, z + 5.0 * sigma);
        let mut counts = [0usize; 4]; // below lo, in [lo, hi], above hi and below max, at max
        for _ in 0..n {
            let x = m.sample(z, max, &mut rng);
            assert!((0.0..=max).contains(&x));
            counts[match x {
                x if x == max => 3,
                x if x < lo => 0,
                x if x <= hi => 1,
                _ => 2,
            }] += 1;
        }
        // Truncated exponential on [0, z]: P(x < lo) = (1 − e^{−λ lo}) / (1 − e^{−λ z}).
        let short_below = (1.0 - (-lambda * lo).exp()) / (1.0 - (-lambda * z).exp());
        let expected = [
            w[1] * short_below + w[3] * lo / max,
            w[0] + w[1] * (1.0 - short_below) + w[3] * (hi - lo) / max,
            w[3] * (max - hi) / max,
            w[2],
        ];
        for i in 0..4 {
            let got = counts[i] as f64 / n as f64;
            assert!(
                (got - expected[i]).abs() < 0.006,
                "bin {i}: {got} vs {}",
                expected[i]
            );
        }
    }

    #[test]
    fn hits_at_max_range_are_truncated_half_normals() {
        // Truncating N(max, σ) to [0, max] leaves a half-normal with mean max − σ √(2/π).
        let m = model([1.0, 0.0, 0.0, 0.0], 0.1, 1.0);
        let mut rng = SimRng::seed_from_u64(3);
        let n = 100_000;
        let mean = (0..n).map(|_| m.sample(4.0, 4.0, &mut rng)).sum::<f64>() / n as f64;
        let expected = 4.0 - 0.1 * (2.0 / std::f64::consts::PI).sqrt();
        assert!((mean - expected).abs() < 0.002, "{mean} vs {expected}");
    }

    #[test]
    fn samples_stay_in_range_and_are_reproducible() {
        let models = [BeamNoiseConfig::default(), model([0.25; 4], 2.0, 0.1)];
        for m in models {
            let mut a = SimRng::seed_from_u64(9);
            let mut b = SimRng::seed_from_u64(9);
            for i in 0..20_000 {
                let z = [0.0, 0.01, 2.0, 3.99, 4.0][i % 5];
                let x = m.sample(z, 4.0, &mut a);
                assert!((0.0..=4.0).contains(&x), "{x}");
                assert_eq!(x, m.sample(z, 4.0, &mut b));
            }
        }
    }

    #[test]
    fn config_errors_name_the_field() {
        let field = |cfg: &SensorConfig| match cfg.validate().unwrap_err() {
            ConfigError::Invalid { field, .. } => field,
            e => panic!("{e}"),
        };
        assert!(SensorConfig::default().validate().is_ok());
        close(SensorConfig::default().half_angle(), HALF);
        let with = |f: fn(&mut SensorConfig)| {
            let mut c = SensorConfig::default();
            f(&mut c);
            c
        };
        assert_eq!(field(&with(|c| c.aperture_deg = 0.0)), "aperture_deg");
        assert_eq!(field(&with(|c| c.aperture_deg = 190.0)), "aperture_deg");
        assert_eq!(field(&with(|c| c.max_range = -1.0)), "max_range");
        assert_eq!(field(&with(|c| c.mount_inset = f64::NAN)), "mount_inset");
        assert_eq!(field(&with(|c| c.noise.w_short = -0.1)), "noise.w_short");
        assert_eq!(field(&with(|c| c.noise.w_hit = 0.8)), "noise.w_hit");
        assert_eq!(
            field(&with(|c| c.noise.sigma_hit = -0.01)),
            "noise.sigma_hit"
        );
        assert_eq!(
            field(&with(|c| c.noise.lambda_short = 0.0)),
            "noise.lambda_short"
        );
        let parsed: SensorConfig =
            toml::from_str("aperture_deg = 30.0\n[noise]\nenabled = false").unwrap();
        assert_eq!(parsed.aperture_deg, 30.0);
        assert_eq!(parsed.max_range, 4.0);
        assert!(!parsed.noise.enabled);
        assert!(toml::from_str::<SensorConfig>("range = 3.0").is_err());
    }
}
