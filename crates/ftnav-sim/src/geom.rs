//! Scalar and vector types of the simulator: points, segments, boxes and poses.
//!
//! All lengths are metres, all angles radians, measured counter-clockwise from the +x axis.

use serde::{Deserialize, Serialize};
use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A point or a vector in the plane (metres).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vec2 {
    /// x coordinate.
    pub x: f64,
    /// y coordinate.
    pub y: f64,
}

impl Vec2 {
    /// The origin.
    pub const ZERO: Vec2 = Vec2 { x: 0.0, y: 0.0 };

    /// A vector from its coordinates.
    #[inline]
    pub const fn new(x: f64, y: f64) -> Self {
        Vec2 { x, y }
    }

    /// The unit vector at angle `a` (radians).
    #[inline]
    pub fn from_angle(a: f64) -> Self {
        let (s, c) = a.sin_cos();
        Vec2 { x: c, y: s }
    }

    /// Dot product.
    #[inline]
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }

    /// z component of the 3D cross product (`self × o`).
    #[inline]
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }

    /// Squared length.
    #[inline]
    pub fn norm_sq(self) -> f64 {
        self.dot(self)
    }

    /// Length.
    #[inline]
    pub fn norm(self) -> f64 {
        self.norm_sq().sqrt()
    }

    /// The vector rotated by +90°.
    #[inline]
    pub fn perp(self) -> Vec2 {
        Vec2::new(-self.y, self.x)
    }

    /// The vector rotated by angle `a`, given as its sine and cosine.
    #[inline]
    pub fn rotate_sc(self, s: f64, c: f64) -> Vec2 {
        Vec2::new(c * self.x - s * self.y, s * self.x + c * self.y)
    }

    /// Distance to another point.
    #[inline]
    pub fn dist(self, o: Vec2) -> f64 {
        (self - o).norm()
    }

    /// Component-wise minimum.
    #[inline]
    pub fn min(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x.min(o.x), self.y.min(o.y))
    }

    /// Component-wise maximum.
    #[inline]
    pub fn max(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x.max(o.x), self.y.max(o.y))
    }

    /// Linear interpolation `self + t (o − self)`.
    #[inline]
    pub fn lerp(self, o: Vec2, t: f64) -> Vec2 {
        self + (o - self) * t
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    #[inline]
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}

impl AddAssign for Vec2 {
    #[inline]
    fn add_assign(&mut self, o: Vec2) {
        self.x += o.x;
        self.y += o.y;
    }
}

impl Sub for Vec2 {
    type Output = Vec2;
    #[inline]
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}

impl Mul<f64> for Vec2 {
    type Output = Vec2;
    #[inline]
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
}

impl Neg for Vec2 {
    type Output = Vec2;
    #[inline]
    fn neg(self) -> Vec2 {
        Vec2::new(-self.x, -self.y)
    }
}

/// A wall: the closed line segment from `a` to `b`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// First end point.
    pub a: Vec2,
    /// Second end point.
    pub b: Vec2,
}

impl Segment {
    /// A segment from its end points.
    #[inline]
    pub const fn new(a: Vec2, b: Vec2) -> Self {
        Segment { a, b }
    }

    /// Length of the segment.
    #[inline]
    pub fn length(&self) -> f64 {
        self.a.dist(self.b)
    }

    /// The closest point of the segment to `p`.
    #[inline]
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        let d = self.b - self.a;
        let len_sq = d.norm_sq();
        if len_sq == 0.0 {
            return self.a;
        }
        let t = ((p - self.a).dot(d) / len_sq).clamp(0.0, 1.0);
        self.a + d * t
    }

    /// Euclidean distance from `p` to the segment.
    #[inline]
    pub fn distance_to(&self, p: Vec2) -> f64 {
        self.closest_point(p).dist(p)
    }

    /// Bounding box of the segment.
    #[inline]
    pub fn aabb(&self) -> Aabb {
        Aabb::new(self.a.min(self.b), self.a.max(self.b))
    }
}

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// Lower-left corner.
    pub min: Vec2,
    /// Upper-right corner.
    pub max: Vec2,
}

impl Aabb {
    /// A box from its corners (`min` ≤ `max` component-wise).
    #[inline]
    pub const fn new(min: Vec2, max: Vec2) -> Self {
        Aabb { min, max }
    }

    /// The box grown by `margin` on every side.
    #[inline]
    pub fn inflated(&self, margin: f64) -> Aabb {
        Aabb::new(
            self.min - Vec2::new(margin, margin),
            self.max + Vec2::new(margin, margin),
        )
    }

    /// The smallest box holding both boxes.
    #[inline]
    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb::new(self.min.min(o.min), self.max.max(o.max))
    }

    /// The smallest box holding this box and a point.
    #[inline]
    pub fn including(&self, p: Vec2) -> Aabb {
        Aabb::new(self.min.min(p), self.max.max(p))
    }

    /// Whether the point lies inside or on the border.
    #[inline]
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    /// Whether the two boxes overlap (touching counts).
    #[inline]
    pub fn intersects(&self, o: &Aabb) -> bool {
        self.min.x <= o.max.x
            && o.min.x <= self.max.x
            && self.min.y <= o.max.y
            && o.min.y <= self.max.y
    }

    /// Width (x extent).
    #[inline]
    pub fn width(&self) -> f64 {
        self.max.x - self.min.x
    }

    /// Height (y extent).
    #[inline]
    pub fn height(&self) -> f64 {
        self.max.y - self.min.y
    }
}

/// A planar pose: position (metres) and heading (radians, counter-clockwise from +x).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// x position of the robot centre.
    pub x: f64,
    /// y position of the robot centre.
    pub y: f64,
    /// Heading, wrapped into (−π, π].
    pub theta: f64,
}

impl Pose {
    /// A pose from position and heading; the heading is wrapped into (−π, π].
    #[inline]
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Pose {
            x,
            y,
            theta: wrap_angle(theta),
        }
    }

    /// The position as a vector.
    #[inline]
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }
}

/// The path of the robot centre over one interval of constant wheel speeds.
///
/// A differential drive with constant wheel speeds moves its centre along a circular arc
/// around the instantaneous centre of curvature, a straight line (equal wheel speeds) or not
/// at all (opposite wheel speeds: rotation in place).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Path {
    /// No translation.
    Still(Vec2),
    /// A straight line from `from` to `to`.
    Line {
        /// Start point.
        from: Vec2,
        /// End point.
        to: Vec2,
    },
    /// A circular arc: the points `centre + radius · (cos φ, sin φ)` for φ from
    /// `start_angle` to `start_angle + sweep` (`sweep` < 0 is clockwise).
    Arc {
        /// Centre of the circle (the instantaneous centre of curvature).
        centre: Vec2,
        /// Radius of the circle (> 0).
        radius: f64,
        /// Angle of the start point seen from the centre.
        start_angle: f64,
        /// Signed angle swept.
        sweep: f64,
    },
}

impl Path {
    /// The point at fraction `t` ∈ [0, 1] of the path.
    #[inline]
    pub fn point_at(&self, t: f64) -> Vec2 {
        match *self {
            Path::Still(p) => p,
            Path::Line { from, to } => from.lerp(to, t),
            Path::Arc {
                centre,
                radius,
                start_angle,
                sweep,
            } => centre + Vec2::from_angle(start_angle + sweep * t) * radius,
        }
    }

    /// The start point.
    #[inline]
    pub fn start(&self) -> Vec2 {
        self.point_at(0.0)
    }

    /// The end point.
    #[inline]
    pub fn end(&self) -> Vec2 {
        self.point_at(1.0)
    }

    /// Length of the path (metres).
    #[inline]
    pub fn length(&self) -> f64 {
        match *self {
            Path::Still(_) => 0.0,
            Path::Line { from, to } => from.dist(to),
            Path::Arc { radius, sweep, .. } => radius * sweep.abs(),
        }
    }

    /// A box holding the whole path (tight for lines; for arcs the box of the chord and the
    /// extreme points of the circle crossed by the sweep).
    pub fn aabb(&self) -> Aabb {
        match *self {
            Path::Still(p) => Aabb::new(p, p),
            Path::Line { from, to } => Aabb::new(from.min(to), from.max(to)),
            Path::Arc {
                centre,
                radius,
                start_angle,
                sweep,
            } => {
                let (a0, a1) = if sweep >= 0.0 {
                    (start_angle, start_angle + sweep)
                } else {
                    (start_angle + sweep, start_angle)
                };
                let p0 = self.start();
                let p1 = self.end();
                let mut b = Aabb::new(p0.min(p1), p0.max(p1));
                if a1 - a0 >= std::f64::consts::TAU {
                    return Aabb::new(
                        centre - Vec2::new(radius, radius),
                        centre + Vec2::new(radius, radius),
                    );
                }
                // Extreme points at multiples of π/2 inside [a0, a1].
                let quarter = std::f64::consts::FRAC_PI_2;
                let mut k = (a0 / quarter).ceil();
                while k * quarter <= a1 {
                    b = b.including(centre + Vec2::from_angle(k * quarter) * radius);
                    k += 1.0;
                }
                b
            }
        }
    }
}

/// Wraps an angle into (−π, π].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a > -PI && a <= PI {
        return a;
    }
    let w = a.rem_euclid(TAU);
    if w > PI {
        w - TAU
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn wrap_angle_stays_in_half_open_interval() {
        for k in -10..=10 {
            let a = 0.3 + k as f64 * 2.0 * PI;
            assert!((wrap_angle(a) - 0.3).abs() < 1e-9, "{k}");
        }
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
    }

    #[test]
    fn closest_point_on_segment_clamps_to_end_points() {
        let s = Segment::new(Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0));
        assert_eq!(s.closest_point(Vec2::new(0.5, 2.0)), Vec2::new(0.5, 0.0));
        assert_eq!(s.closest_point(Vec2::new(-3.0, 1.0)), Vec2::new(0.0, 0.0));
        assert_eq!(s.closest_point(Vec2::new(4.0, -1.0)), Vec2::new(1.0, 0.0));
        assert!((s.distance_to(Vec2::new(2.0, 1.0)) - 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn arc_box_holds_sampled_points() {
        let arc = Path::Arc {
            centre: Vec2::new(1.0, 2.0),
            radius: 0.7,
            start_angle: 2.9,
            sweep: 4.0,
        };
        let b = arc.aabb().inflated(1e-12);
        for i in 0..=1000 {
            assert!(b.contains(arc.point_at(i as f64 / 1000.0)));
        }
        assert!((arc.length() - 2.8).abs() < 1e-12);
        // The sweep 2.9 → 6.9 passes angle π, so the box reaches the circle's leftmost point.
        assert!((b.min.x - 0.3).abs() < 1e-9);
    }

    #[test]
    fn rotation_by_sine_and_cosine() {
        let v = Vec2::new(1.0, 0.0).rotate_sc(1.0, 0.0);
        assert!((v.x).abs() < 1e-12 && (v.y - 1.0).abs() < 1e-12);
    }
}
