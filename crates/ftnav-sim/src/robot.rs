//! The robot: differential-drive kinematics, motor lag and noise, encoders and compass.
//!
//! One *move* holds a wheel command for a duration (4 s for a simple-policy step, 1 s for
//! a Braitenberg step or a perception move). Within a move:
//!
//! 1. the command (integer motor units) is scaled by the motor calibration and by any motor
//!    fault gain into target wheel speeds (m/s);
//! 2. velocity-motion-model noise (Thrun, Burgard & Fox, *Probabilistic Robotics*, §5.3)
//!    perturbs the target translational and rotational speeds once per move, and adds a
//!    final rotation γ·Δt;
//! 3. a first-order lag moves the wheel speeds exponentially towards the target. The move
//!    is integrated in sub-steps (50 ms by default) over which each wheel runs at the
//!    *exact mean* of its exponential speed, so heading and wheel distances are exact at
//!    every sub-step end; once the remaining speed gap cannot move the robot by more than
//!    a micrometre, the rest of the move is one constant-speed arc;
//! 4. each constant-speed piece is an exact ICC arc (or line, or rotation in place), which
//!    the caller tests for collision with the swept footprint before it is applied.

use crate::check::{check_int, check_positive, check_range, ConfigError};
use crate::geom::{wrap_angle, Path, Pose, Vec2};
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
pub use trim::{WheelTrim, WheelTrimConfig};

/// Physical parameters of the robot and its actuator and proprioceptive sensor models.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    /// Radius of the circular footprint, metres. Default 0.09.
    pub radius: f64,
    /// Distance between the wheels, metres. Default 0.115.
    pub axle_track: f64,
    /// Wheel speed per motor unit, m/s. Default 0.00096 (50 units ≈ 0.048 m/s, so about
    /// 11.5 m in 60 steps of 4 s at full speed).
    pub speed_per_unit: f64,
    /// Largest wheel command magnitude, motor units. Default 50.
    pub max_command: i32,
    /// Motor lag model.
    pub motor: MotorConfig,
    /// Velocity-motion-model noise.
    pub motion_noise: MotionNoiseConfig,
    /// Compass model.
    pub compass: CompassConfig,
    /// The wheel trim beneath the policy (off by default, [`trim`]).
    pub wheel_trim: WheelTrimConfig,
}

impl Default for RobotConfig {
    fn default() -> Self {
        RobotConfig {
            radius: 0.09,
            axle_track: 0.115,
            speed_per_unit: 0.00096,
            max_command: 50,
            motor: MotorConfig::default(),
            motion_noise: MotionNoiseConfig::default(),
            compass: CompassConfig::default(),
            wheel_trim: WheelTrimConfig::default(),
        }
    }
}

impl RobotConfig {
    /// Checks every field; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("radius", self.radius, 10.0)?;
        check_positive("axle_track", self.axle_track, 10.0)?;
        if self.axle_track > 2.0 * self.radius {
            return Err(ConfigError::invalid(
                "axle_track",
                format!(
                    "must not exceed the footprint diameter 2 × radius = {}, got {}",
                    2.0 * self.radius,
                    self.axle_track
                ),
            ));
        }
        check_positive("speed_per_unit", self.speed_per_unit, 1.0)?;
        check_int("max_command", self.max_command.into(), 1, 10_000)?;
        self.motor.validate().map_err(|e| e.within("motor"))?;
        self.motion_noise
            .validate()
            .map_err(|e| e.within("motion_noise"))?;
        self.compass.validate().map_err(|e| e.within("compass"))?;
        self.wheel_trim
            .validate()
            .map_err(|e| e.within("wheel_trim"))
    }
}

/// First-order motor lag: each wheel speed approaches its target as `exp(−t/τ)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotorConfig {
    /// Whether the lag is simulated; when off, wheels take the target speed at once.
    /// Default true.
    pub lag: bool,
    /// Time constant τ of the lag, seconds. Default 0.15 (a small geared DC motor).
    pub time_constant: f64,
    /// Integration sub-step while the wheel speeds are still changing, seconds.
    /// Default 0.05.
    pub substep: f64,
}

impl Default for MotorConfig {
    fn default() -> Self {
        MotorConfig {
            lag: true,
            time_constant: 0.15,
            substep: 0.05,
        }
    }
}

impl MotorConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("time_constant", self.time_constant, 60.0)?;
        check_range("substep", self.substep, 1e-4, 1.0)
    }
}

/// Velocity motion model noise (Probabilistic Robotics, Table 5.3).
///
/// Per move, with commanded translational speed v (m/s) and rotational speed ω (rad/s):
/// v̂ = v + N(0, α1 v² + α2 ω²), ω̂ = ω + N(0, α3 v² + α4 ω²), and a final rotation
/// γ̂·Δt with γ̂ ~ N(0, α5 v² + α6 ω²).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotionNoiseConfig {
    /// Whether motion noise is applied. Default true.
    pub enabled: bool,
    /// α1..α6. Default [0.0025, 1e-5, 0.05, 0.0025, 0.005, 0.0005]: 5 % speed noise,
    /// a heading drift of about 2.5° per 4 s at full speed.
    #[serde(deserialize_with = "crate::check::exact_array")]
    pub alphas: [f64; 6],
}

impl Default for MotionNoiseConfig {
    fn default() -> Self {
        MotionNoiseConfig {
            enabled: true,
            alphas: [0.0025, 1e-5, 0.05, 0.0025, 0.005, 0.0005],
        }
    }
}

impl MotionNoiseConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (i, a) in self.alphas.iter().enumerate() {
            check_range(&format!("alphas[{i}]"), *a, 0.0, 10.0)?;
        }
        Ok(())
    }
}

/// Compass: the heading plus Gaussian noise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CompassConfig {
    /// Standard deviation of the compass noise, degrees. Default 2 (a cheap magnetometer).
    /// 0 turns the noise off.
    pub sigma_deg: f64,
}

impl Default for CompassConfig {
    fn default() -> Self {
        CompassConfig { sigma_deg: 2.0 }
    }
}

impl CompassConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("sigma_deg", self.sigma_deg, 0.0, 180.0)
    }

    /// A compass reading of the true heading `theta`.
    pub fn read(&self, theta: f64, rng: &mut impl Rng) -> f64 {
        if self.sigma_deg == 0.0 {
            return theta;
        }
        let n: f64 = rng.sample(StandardNormal);
        wrap_angle(theta + n * self.sigma_deg.to_radians())
    }
}

/// A wheel command in integer motor units, left and right.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct WheelCommand {
    /// Left wheel, motor units.
    pub left: i32,
    /// Right wheel, motor units.
    pub right: i32,
}

impl WheelCommand {
    /// A command from its wheel values (not clamped; see [`WheelCommand::clamped`]).
    pub const fn new(left: i32, right: i32) -> Self {
        WheelCommand { left, right }
    }

    /// The command with both wheels clamped into [−max, max].
    pub fn clamped(self, max: i32) -> Self {
        WheelCommand::new(self.left.clamp(-max, max), self.right.clamp(-max, max))
    }
}

/// The dynamic state of the robot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RobotState {
    /// Pose of the centre.
    pub pose: Pose,
    /// Actual wheel speeds (left, right), m/s.
    pub wheel_speeds: [f64; 2],
}

/// The fixed-per-move quantities of one move: target wheel speeds and final rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MovePlan {
    /// Target wheel speeds (left, right), m/s, after calibration, motor faults and noise.
    pub target: [f64; 2],
    /// Extra rotation applied at the end of the move (γ̂·Δt), radians.
    pub final_rotation: f64,
    /// Duration of the move, seconds.
    pub duration: f64,
}

impl MovePlan {
    /// Plans a move: scales `cmd` by the calibration and the per-wheel `gains` (1 = healthy
    /// motor, 0 = dead), then applies velocity-motion-model noise if enabled.
    pub fn new(
        cfg: &RobotConfig,
        cmd: WheelCommand,
        gains: [f64; 2],
        duration: f64,
        rng: &mut impl Rng,
    ) -> Self {
        let vl = f64::from(cmd.left) * cfg.speed_per_unit * gains[0];
        let vr = f64::from(cmd.right) * cfg.speed_per_unit * gains[1];
        let noise = &cfg.motion_noise;
        if !noise.enabled {
            return MovePlan {
                target: [vl, vr],
                final_rotation: 0.0,
                duration,
            };
        }
        let half = 0.5 * cfg.axle_track;
        let v = 0.5 * (vl + vr);
        let w = (vr - vl) / cfg.axle_track;
        let a = &noise.alphas;
        let (v2, w2) = (v * v, w * w);
        let mut gauss = |var: f64| -> f64 {
            let n: f64 = rng.sample(StandardNormal);
            n * var.sqrt()
        };
        let v_hat = v + gauss(a[0] * v2 + a[1] * w2);
        let w_hat = w + gauss(a[2] * v2 + a[3] * w2);
        let gamma = gauss(a[4] * v2 + a[5] * w2);
        MovePlan {
            target: [v_hat - w_hat * half, v_hat + w_hat * half],
            final_rotation: gamma * duration,
            duration,
        }
    }
}

/// One constant-wheel-speed piece of a move.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    /// Wheel speeds over the piece (left, right), m/s.
    pub speeds: [f64; 2],
    /// Duration of the piece, seconds.
    pub duration: f64,
}

/// Largest distance (m) the neglected tail of the lag may move a wheel before the rest of
/// a move is merged into one constant-speed piece.
const LAG_TAIL_TOLERANCE: f64 = 1e-6;

/// Largest position error (m) of one constant-speed piece during a lag transient.
///
/// Within a piece the wheels run at the exact mean of their exponential speed, so wheel
/// distances and heading are exact at its ends; what remains is the deviation of the true
/// curve from the arc, at most about `v · dt² · Δω / 8` for a change of turning rate Δω
/// within the piece. Pieces start at [`MotorConfig::substep`] and double while this bound
/// stays below the tolerance — ten micrometres, far below what a fixed 50 ms step achieves
/// (about `v · ω · dt² / 2` ≈ 50 µm per step at full speed).
const PIECE_TOLERANCE: f64 = 1e-5;

/// Splits a move into constant-speed pieces and returns the wheel speeds at its end.
///
/// Each piece's speed is the exact mean of the exponential lag over the piece, so every
/// wheel's travelled distance — and thus the heading — is exact at every piece end.
/// `emit` receives the pieces in order and returns `false` to stop early (a collision).
pub fn lag_pieces(
    motor: &MotorConfig,
    axle_track: f64,
    start: [f64; 2],
    plan: &MovePlan,
    emit: impl FnMut(Piece) -> bool,
) -> [f64; 2] {
    lag_pieces_with(
        motor,
        axle_track,
        start,
        plan,
        &mut LagTable::default(),
        emit,
    )
}

/// [`lag_pieces`] with a table of the lag's exponentials kept between moves (an
/// environment's moves meet the same few piece lengths): the pieces are bit for bit
/// those of [`lag_pieces`].
pub fn lag_pieces_with(
    motor: &MotorConfig,
    axle_track: f64,
    start: [f64; 2],
    plan: &MovePlan,
    table: &mut LagTable,
    mut emit: impl FnMut(Piece) -> bool,
) -> [f64; 2] {
    let target = plan.target;
    if !motor.lag {
        emit(Piece {
            speeds: target,
            duration: plan.duration,
        });
        return target;
    }
    let tau = motor.time_constant;
    let speed_bound = target[0]
        .abs()
        .max(target[1].abs())
        .max(start[0].abs())
        .max(start[1].abs());
    let mut speeds = start;
    let mut t = 0.0;
    let grid = table.for_motor(motor);
    while t < plan.duration {
        let gap = [speeds[0] - target[0], speeds[1] - target[1]];
        let gap_max = gap[0].abs().max(gap[1].abs());
        let remaining = plan.duration - t;
        if gap_max * tau <= LAG_TAIL_TOLERANCE {
            // The rest of the transient moves a wheel by at most gap·τ: merge.
            let mean = mean_speeds(speeds, target, tau, remaining);
            emit(Piece {
                speeds: mean,
                duration: remaining,
            });
            return end_speeds(speeds, target, tau, remaining);
        }
        // Change of turning rate over a piece of length dt: |Δgap_r − Δgap_l| / L · (1 − e^{−dt/τ}).
        let turn_gap = (gap[1] - gap[0]).abs() / axle_track;
        let piece_error = |dt: f64, m: f64| speed_bound * dt * dt * turn_gap * m / 8.0;
        // Pieces are substep · 2^k long (k on the grid), or the rest of a short move.
        let (mut dt, mut k) = if motor.substep <= remaining {
            (motor.substep, Some(0))
        } else {
            (remaining, None)
        };
        while 2.0 * dt <= remaining {
            let next = k.map(|k| k + 1);
            if piece_error(2.0 * dt, grid.mean_factor(next, 2.0 * dt)) > PIECE_TOLERANCE {
                break;
            }
            dt *= 2.0;
            k = next;
        }
        let mean = grid.mean_speeds(k, speeds, target, dt);
        if !emit(Piece {
            speeds: mean,
            duration: dt,
        }) {
            return grid.end_speeds(k, speeds, target, dt);
        }
        speeds = grid.end_speeds(k, speeds, target, dt);
        t += dt;
    }
    speeds
}

/// The exponentials of the lag for pieces of `substep · 2^k`, each computed once (a
/// move's pieces and their doubling search meet the same few lengths again and again, and
/// so do all the moves of an environment). Each value is the same expression of the same
/// `dt` as the direct computation, so the results are bit for bit those of
/// [`mean_speeds`] and [`end_speeds`].
#[derive(Clone, Debug)]
struct LagGrid {
    tau: f64,
    substep: f64,
    /// `−expm1(−dt/τ)` per k, NaN while not computed.
    mean: [f64; LAG_GRID],
    /// `exp(−dt/τ)` per k, NaN while not computed.
    end: [f64; LAG_GRID],
}

/// Piece lengths kept by [`LagGrid`] (substep · 2^k for k below this).
const LAG_GRID: usize = 24;

/// The table of the lag's exponentials that [`lag_pieces_with`] keeps between moves
/// (filled as piece lengths are met; refilled when the motor's time constant or sub-step
/// changes).
#[derive(Clone, Debug, Default)]
pub struct LagTable(Option<LagGrid>);

impl LagTable {
    fn for_motor(&mut self, motor: &MotorConfig) -> &mut LagGrid {
        let (tau, substep) = (motor.time_constant, motor.substep);
        match &mut self.0 {
            Some(g)
                if g.tau.to_bits() == tau.to_bits() && g.substep.to_bits() == substep.to_bits() => {
            }
            slot => *slot = Some(LagGrid::new(tau, substep)),
        }
        self.0.as_mut().expect("just filled")
    }
}

impl LagGrid {
    fn new(tau: f64, substep: f64) -> Self {
        LagGrid {
            tau,
            substep,
            mean: [f64::NAN; LAG_GRID],
            end: [f64::NAN; LAG_GRID],
        }
    }

    /// `−expm1(−dt/τ)` for a piece of length `dt` (= substep · 2^k when `k` is given).
    #[inline]
    fn mean_factor(&mut self, k: Option<usize>, dt: f64) -> f64 {
        let tau = self.tau;
        let direct = || -(-dt / tau).exp_m1();
        match k.filter(|&k| k < LAG_GRID) {
            Some(k) => {
                if self.mean[k].is_nan() {
                    self.mean[k] = direct();
                }
                self.mean[k]
            }
            None => direct(),
        }
    }

    #[inline]
    fn mean_speeds(
        &mut self,
        k: Option<usize>,
        v: [f64; 2],
        target: [f64; 2],
        dt: f64,
    ) -> [f64; 2] {
        // As `mean_speeds`: f = τ/dt · (1 − e^{−dt/τ}).
        let f = self.tau / dt * self.mean_factor(k, dt);
        [
            target[0] + (v[0] - target[0]) * f,
            target[1] + (v[1] - target[1]) * f,
        ]
    }

    #[inline]
    fn end_speeds(&mut self, k: Option<usize>, v: [f64; 2], target: [f64; 2], dt: f64) -> [f64; 2] {
        let tau = self.tau;
        let e = match k.filter(|&k| k < LAG_GRID) {
            Some(k) => {
                if self.end[k].is_nan() {
                    self.end[k] = (-dt / tau).exp();
                }
                self.end[k]
            }
            None => (-dt / tau).exp(),
        };
        [
            target[0] + (v[0] - target[0]) * e,
            target[1] + (v[1] - target[1]) * e,
        ]
    }
}

#[inline]
fn end_speeds(v: [f64; 2], target: [f64; 2], tau: f64, dt: f64) -> [f64; 2] {
    let k = (-dt / tau).exp();
    [
        target[0] + (v[0] - target[0]) * k,
        target[1] + (v[1] - target[1]) * k,
    ]
}

#[inline]
fn mean_speeds(v: [f64; 2], target: [f64; 2], tau: f64, dt: f64) -> [f64; 2] {
    // (1/dt) ∫₀^dt (T + (v − T) e^{−s/τ}) ds = T + (v − T) (τ/dt)(1 − e^{−dt/τ})
    let f = tau / dt * -(-dt / tau).exp_m1();
    [
        target[0] + (v[0] - target[0]) * f,
        target[1] + (v[1] - target[1]) * f,
    ]
}

/// Turning rates below this (rad/s) are integrated as straight lines: over 4 s the arc
/// and the line then differ by less than 1e-9 m.
const STRAIGHT_EPS: f64 = 1e-12;

/// The exact path of the centre and the end pose for constant wheel speeds `(vl, vr)`
/// held for `dt` from `pose` (the ICC equations of a differential drive).
#[inline]
pub fn arc_motion(pose: &Pose, speeds: [f64; 2], axle_track: f64, dt: f64) -> (Path, Pose) {
    let [vl, vr] = speeds;
    let v = 0.5 * (vl + vr);
    let w = (vr - vl) / axle_track;
    let p = pose.position();
    let dtheta = w * dt;
    if w.abs() < STRAIGHT_EPS {
        let to = p + Vec2::from_angle(pose.theta) * (v * dt);
        let path = if v == 0.0 {
            Path::Still(p)
        } else {
            Path::Line { from: p, to }
        };
        return (path, Pose::new(to.x, to.y, pose.theta + dtheta));
    }
    let radius_signed = v / w;
    let end_theta = pose.theta + dtheta;
    if radius_signed == 0.0 {
        return (Path::Still(p), Pose::new(p.x, p.y, end_theta));
    }
    let (s, c) = pose.theta.sin_cos();
    // ICC = p + R·(−sin θ, cos θ); the centre stays at distance |R| from it, starting at
    // angle θ − π/2 (R > 0, turning left) or θ + π/2 (R < 0) seen from the ICC.
    let icc = p + Vec2::new(-s, c) * radius_signed;
    let rel = p - icc;
    let (sd, cd) = dtheta.sin_cos();
    let end = icc + rel.rotate_sc(sd, cd);
    let quarter = std::f64::consts::FRAC_PI_2;
    let path = Path::Arc {
        centre: icc,
        radius: radius_signed.abs(),
        start_angle: if radius_signed > 0.0 {
            pose.theta - quarter
        } else {
            pose.theta + quarter
        },
        sweep: dtheta,
    };
    (path, Pose::new(end.x, end.y, end_theta))
}

pub mod trim;

#[cfg(test)]
mod tests;
