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

mod beam;
mod cone;
mod ring;

pub use beam::BeamNoiseConfig;
pub use cone::Cone;
pub use ring::{cone_range, cone_range_brute_force};

use crate::check::{check_positive, check_range, ConfigError};
use crate::geom::{wrap_angle, Pose, Vec2};
use crate::world::{QueryScratch, World};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// Number of ultrasonic sensors on the robot.
pub const N_SENSORS: usize = 3;

/// Index of the right sensor (u1) in readings, masks and per-sensor arrays.
pub const RIGHT: usize = 0;
/// Index of the front sensor (u2).
pub const FRONT: usize = 1;
/// Index of the left sensor (u3).
pub const LEFT: usize = 2;

/// Mounting angle of each sensor relative to the heading (radians), in the project's order
/// u1 = right, u2 = front, u3 = left.
pub const SENSOR_OFFSETS: [f64; N_SENSORS] = [-FRAC_PI_2, 0.0, FRAC_PI_2];

/// The three sensor cones of a robot at `pose`, in the order right, front, left (u1, u2,
/// u3). Each apex is `mount_radius` from the robot centre along the sensor's direction.
pub fn robot_cones(
    pose: &Pose,
    mount_radius: f64,
    half_angle: f64,
    max_range: f64,
) -> [Cone; N_SENSORS] {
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
    pub fn cones(&self, pose: &Pose) -> [Cone; N_SENSORS] {
        let h = Vec2::from_angle(pose.theta);
        std::array::from_fn(|i| self.cone(pose, h, i))
    }

    /// The exact true readings at `pose`: right, front, left.
    pub fn true_ranges(
        &self,
        world: &World,
        pose: &Pose,
        scratch: &mut QueryScratch,
    ) -> [f64; N_SENSORS] {
        let h = Vec2::from_angle(pose.theta);
        let mut out = [0.0; N_SENSORS];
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
) -> [f64; N_SENSORS] {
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

#[cfg(test)]
mod tests;
