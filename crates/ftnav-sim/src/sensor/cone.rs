//! The field of view of one sensor, [`Cone`]: a closed circular sector with a
//! precomputed frame, and the exact clipping of a wall to it.

use crate::geom::{wrap_angle, Aabb, Segment, Vec2};
use std::f64::consts::FRAC_PI_2;

/// The field of view of one sensor: a closed circular sector with its apex at the sensor.
///
/// Built by [`Cone::new`] (or [`robot_cones`](super::robot_cones),
/// [`SensorRig::cones`](super::SensorRig::cones)), which precomputes the unit axis and the
/// inward normals of the two boundary rays, so that a range query does no trigonometry.
/// Outside [`crate::sensor`] the fields are read through accessors, so that they cannot
/// drift out of step with the precomputed frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    pub(super) apex: Vec2,
    pub(super) axis: Vec2,
    /// Inward normal of the left (counter-clockwise) boundary ray.
    pub(super) n_left: Vec2,
    /// Inward normal of the right (clockwise) boundary ray.
    pub(super) n_right: Vec2,
    pub(super) direction: f64,
    pub(super) half_angle: f64,
    pub(super) max_range: f64,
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
    pub(super) fn from_parts(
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
    pub(super) fn reach(&self) -> [f64; 4] {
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
    pub(super) fn clip_dist_sq(&self, s: &Segment, best_sq: f64) -> f64 {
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
