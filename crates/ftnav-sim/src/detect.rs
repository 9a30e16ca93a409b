//! Online fault detection: which sensors to trust (ξ̂), from what the robot itself has.
//!
//! The detector sees, at every reading, the three readings in whole millimetres, the wheel
//! command held since the previous reading and how long it was held, and in a self-test the
//! compass. It never sees the simulator's truth. It is integer arithmetic only, so the
//! firmware's C copy (`ftnav-export`) computes the same ξ̂ bit for bit on the same inputs.
//!
//! Three rules per sensor, each with its own flag; a sensor is trusted when none is up:
//!
//! - **No echo.** A sensor that hears nothing reads the maximum range. Each such reading
//!   adds [`DetectorParams::no_echo_gain`] to an evidence score, each echo takes
//!   [`DetectorParams::echo_decay`] off it; the score is capped at
//!   [`DetectorParams::score_cap`]. The flag rises when the score reaches
//!   [`DetectorParams::flag_score`] and falls when it is back to 0. With the defaults a
//!   dead sensor (always the maximum) is flagged at its third reading; one that loses half
//!   its readings gains 1.5 a reading on average and is flagged after about eight; a
//!   healthy sensor must miss three echoes in a row to be flagged, which the beam model's
//!   rare maximum readings (`w_max`) and a corridor longer than the range seldom do: two
//!   in a row, the threshold of 8, gave about one false alarm per 1,000 healthy readings
//!   in the held-out mazes, three in a row about 0.02 (`docs/DECISIONS.md`).
//! - **No change while moving.** A healthy ultrasonic reading changes when the robot moves
//!   (the geometry changes, and the echo's timing jitters by centimetres). A reading within
//!   [`DetectorParams::repeat_tolerance_mm`] of the previous one after a move of at least
//!   [`DetectorParams::min_motion`] (Σ|command| × milliseconds) lengthens a streak; any
//!   other change ends it; a reading after no motion leaves it as it is. The flag rises at a
//!   streak of [`DetectorParams::repeat_streak`] and falls when the streak ends. Readings at
//!   the maximum are left to the first rule. Stuck and frozen sensors are flagged after
//!   `repeat_streak + 1` readings.
//!
//! - **Reads long in the self-test.** No reading of one sensor shows a constant or slowly
//!   growing offset (a bias, a drift): it moves with the world like a healthy reading. The
//!   fault-tolerant policy's robot therefore makes a self-test every few policy steps
//!   ([`SelfTestConfig`]): a quarter turn on the spot to the left and back. The three
//!   sensors sit on the rim 90° apart, so after the turn each sensor stands where its
//!   neighbour stood, looking where it looked; [`FaultDetector::cross_check`] compares the
//!   readings looking the same way. A self-test in which a sensor reads at least
//!   [`DetectorParams::cross_margin_mm`] longer than its partner in every comparison adds
//!   their number to an evidence score (capped at [`DetectorParams::cross_score_cap`]),
//!   one in which it does not takes their number off. The sensor is distrusted when the
//!   score reaches [`DetectorParams::cross_flag_pairs`] (a long reading is the dangerous
//!   one: it drives the robot into a wall) and trusted again when it is back to 0, so one
//!   self-test spoilt by an odd echo does not hand a drifting sensor back to the policy.
//!   The compass only checks the turn: a turn it measures more
//!   than [`DetectorParams::turn_tolerance_mrad`] off a quarter is not compared, so a
//!   failing compass makes the self-test compare nothing rather than distrust good sensors.
//!
//! Noise and scale (and a bias or drift that makes a sensor read short) leave a reading
//! that moves with the world; they are not flagged (the policies see them as they are).

use crate::faults::N_SENSORS;
use crate::robot::RobotConfig;
use serde::{Deserialize, Serialize};

/// The detector's parameters (all integers; see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetectorParams {
    /// Evidence added by a reading at the maximum range.
    pub no_echo_gain: u16,
    /// Evidence taken off by a reading below the maximum range.
    pub echo_decay: u16,
    /// Evidence at which the no-echo flag rises.
    pub flag_score: u16,
    /// Largest evidence kept.
    pub score_cap: u16,
    /// Largest change, millimetres, that counts as "no change".
    pub repeat_tolerance_mm: u16,
    /// Repeats in a row (after motion) at which the no-change flag rises.
    pub repeat_streak: u16,
    /// Least motion between two readings for a repeat to count: (|left| + |right|)
    /// command units × milliseconds held.
    pub min_motion: u32,
    /// Self-test: how much longer, millimetres, a sensor must read than every other sensor
    /// that looked the same way from the same place for it to be distrusted.
    pub cross_margin_mm: u16,
    /// Self-test: the largest difference, milliradians, between a compass-measured turn
    /// and a quarter turn for the readings before and after it to be compared.
    pub turn_tolerance_mrad: u16,
    /// Self-test: the evidence (comparisons in which a sensor read long, less those in
    /// which it did not) at which it is distrusted (the front has four comparisons per
    /// self-test, each side two).
    pub cross_flag_pairs: u16,
    /// Self-test: the largest evidence kept; a distrusted sensor is trusted again after
    /// this many comparisons in line.
    pub cross_score_cap: u16,
}

impl Default for DetectorParams {
    fn default() -> Self {
        DetectorParams {
            no_echo_gain: 4,
            echo_decay: 1,
            flag_score: 12,
            score_cap: 16,
            repeat_tolerance_mm: 0,
            repeat_streak: 2,
            min_motion: 20_000,
            cross_margin_mm: 100,
            turn_tolerance_mrad: 105,
            cross_flag_pairs: 4,
            cross_score_cap: 12,
        }
    }
}

impl DetectorParams {
    /// Checks that the flags can rise and fall: `0 < flag_score ≤ score_cap`, a positive
    /// gain, decay, streak, self-test margin and self-test run.
    pub fn validate(&self) -> Result<(), String> {
        if self.no_echo_gain == 0 || self.echo_decay == 0 {
            return Err("no_echo_gain and echo_decay must be at least 1".into());
        }
        if self.flag_score == 0 || self.flag_score > self.score_cap {
            return Err(format!(
                "flag_score must be in [1, score_cap = {}], got {}",
                self.score_cap, self.flag_score
            ));
        }
        if self.repeat_streak == 0 {
            return Err("repeat_streak must be at least 1".into());
        }
        if self.cross_margin_mm == 0 || self.cross_flag_pairs == 0 {
            return Err("cross_margin_mm and cross_flag_pairs must be at least 1".into());
        }
        if self.cross_score_cap < self.cross_flag_pairs {
            return Err(format!(
                "cross_score_cap must be at least cross_flag_pairs = {}, got {}",
                self.cross_flag_pairs, self.cross_score_cap
            ));
        }
        Ok(())
    }
}

/// Where the policy's working-sensor flags ξ come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum XiMode {
    /// The simulator's truth: a sensor is marked the step its untrustworthy fault starts
    /// (the paper's protocol).
    Oracle,
    /// The online detector's ξ̂ (what a robot has; the default).
    #[default]
    Detected,
}

impl XiMode {
    /// Both modes.
    pub const ALL: [XiMode; 2] = [XiMode::Oracle, XiMode::Detected];

    /// The name on the command line and in results.
    pub fn name(self) -> &'static str {
        match self {
            XiMode::Oracle => "oracle",
            XiMode::Detected => "detected",
        }
    }

    /// The mode of a name.
    pub fn parse(name: &str) -> Option<XiMode> {
        XiMode::ALL.into_iter().find(|m| m.name() == name)
    }
}

impl std::fmt::Display for XiMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How the environment decides which sensors the policy may trust.
///
/// Whatever the mode, the readings of a sensor not trusted reach the policy as the maximum
/// range (o = 1), the reading of the paper's dead sensor, and ξ marks it; the detector runs
/// in both modes, so its ξ̂ is measured against the truth under either.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetectionConfig {
    /// Where ξ comes from. Default `detected`; the `paper` training preset uses `oracle`.
    pub xi: XiMode,
    /// The detector's parameters.
    pub detector: DetectorParams,
    /// The self-test the robot makes under `detected` (a quarter turn on the spot and back).
    pub self_test: SelfTestConfig,
}

/// The self-test: every [`SelfTestConfig::period`] policy steps, after the step's move and
/// before its reading, the robot reads its sensors, turns a quarter turn to the left on
/// the spot, reads them, turns back and reads them again
/// ([`FaultDetector::cross_check`]). It makes the detector see a sensor that reads too long
/// (a bias or a drift), which no reading of one sensor shows. It runs only when ξ is
/// `detected`: under `oracle` the robot is told, and the paper's protocol has no such move.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SelfTestConfig {
    /// Policy steps between self-tests (0: never). Default 3 (every 21 s of the
    /// fault-tolerant policy).
    pub period: u32,
    /// Wheel speed of the turns, motor units, in [1, the motor's maximum]. Default 50.
    pub speed: i32,
}

impl SelfTestConfig {
    /// The turns' wheel speed: [`SelfTestConfig::speed`] within the motor's range.
    pub fn turn_speed(&self, robot: &RobotConfig) -> i32 {
        self.speed.min(robot.max_command)
    }

    /// How long to hold a turn on the spot at [`SelfTestConfig::turn_speed`] for a quarter
    /// turn, by the robot's calibration. The motor lag's first-order delay costs
    /// `time_constant` seconds of full-rate turning for each full-rate step the turning
    /// rate makes: `lag_steps` 1 from not turning, 2 from turning the other way at the same
    /// rate.
    pub fn turn_seconds(&self, robot: &RobotConfig, lag_steps: u32) -> f64 {
        let wheel = f64::from(self.turn_speed(robot)) * robot.speed_per_unit;
        let rate = 2.0 * wheel / robot.axle_track;
        let lag = if robot.motor.lag {
            robot.motor.time_constant
        } else {
            0.0
        };
        std::f64::consts::FRAC_PI_2 / rate + f64::from(lag_steps) * lag
    }
}

impl Default for SelfTestConfig {
    fn default() -> Self {
        SelfTestConfig {
            period: 3,
            speed: 50,
        }
    }
}

impl DetectionConfig {
    /// Checks the detector's parameters.
    pub fn validate(&self) -> Result<(), crate::ConfigError> {
        self.detector
            .validate()
            .map_err(|m| crate::ConfigError::invalid("detector", m))?;
        if self.self_test.speed < 1 {
            return Err(crate::ConfigError::invalid(
                "self_test.speed",
                format!("must be at least 1, got {}", self.self_test.speed),
            ));
        }
        Ok(())
    }
}

/// How one sensor's detection went in one episode (counted at every reading, perception
/// readings included).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct SensorDetection {
    /// Readings taken.
    pub readings: u32,
    /// Readings at which the detector did not trust the sensor.
    pub flagged: u32,
    /// Readings taken while an untrustworthy fault acted on the sensor.
    pub faulty_readings: u32,
    /// The policy step of the first such reading (`None`: the fault never acted).
    pub onset_step: Option<u32>,
    /// Faulty readings before the first flagged one while the fault acted (0: flagged at
    /// the fault's first reading; `None`: never flagged while it acted).
    pub flag_delay: Option<u32>,
}

/// What the detector keeps of one sensor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
struct SensorTrack {
    score: u16,
    no_echo: bool,
    /// The previous reading below the maximum, millimetres (`None` before the first).
    last_mm: Option<u32>,
    streak: u16,
    no_change: bool,
    /// Self-test evidence that the sensor reads long (comparisons).
    long_pairs: u16,
    /// Distrusted by the self-test.
    reads_long: bool,
}

/// The readings of the three sensors (millimetres, right, front, left) and the compass
/// heading (milliradians) at one moment of a self-test.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Snapshot {
    /// The readings, millimetres (right, front, left).
    pub readings_mm: [u32; N_SENSORS],
    /// The compass heading, milliradians, in [−3142, 3142].
    pub heading_mrad: i32,
}

/// Milliradians of a full turn and of a quarter turn, as the detector counts them.
const TURN_MRAD: i32 = 6283;
const QUARTER_MRAD: i32 = 1571;

/// A heading in whole milliradians (rounded; non-finite reads 0).
#[inline]
pub fn to_mrad(radians: f64) -> i32 {
    let m = (radians * 1000.0).round();
    if m.is_finite() {
        m.clamp(-4000.0, 4000.0) as i32
    } else {
        0
    }
}

/// `a − b` wrapped into (−π, π], milliradians.
fn turn_between(a: i32, b: i32) -> i32 {
    let mut d = (a - b) % TURN_MRAD;
    if d > TURN_MRAD / 2 {
        d -= TURN_MRAD;
    } else if d <= -TURN_MRAD / 2 {
        d += TURN_MRAD;
    }
    d
}

/// The online detector of one robot: call [`FaultDetector::update`] at every reading.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FaultDetector {
    params: DetectorParams,
    max_mm: u32,
    tracks: [SensorTrack; N_SENSORS],
}

/// A reading in whole millimetres (rounded; negative and non-finite readings read 0).
#[inline]
pub fn to_mm(metres: f64) -> u32 {
    let mm = (metres * 1000.0).round();
    if mm.is_finite() && mm > 0.0 {
        mm.min(f64::from(u32::MAX)) as u32
    } else {
        0
    }
}

impl FaultDetector {
    /// A detector for sensors of maximum range `max_range_m` (metres), trusting every sensor.
    pub fn new(params: DetectorParams, max_range_m: f64) -> Self {
        FaultDetector {
            params,
            max_mm: to_mm(max_range_m),
            tracks: [SensorTrack::default(); N_SENSORS],
        }
    }

    /// Forgets everything (a new episode): every sensor trusted.
    pub fn reset(&mut self) {
        self.tracks = [SensorTrack::default(); N_SENSORS];
    }

    /// The parameters.
    pub fn params(&self) -> &DetectorParams {
        &self.params
    }

    /// Takes one reading of all three sensors (millimetres, right, front, left), after the
    /// robot held `command` (left, right motor units) for `held_ms` milliseconds, and
    /// returns ξ̂ (`true` = trust).
    pub fn update(
        &mut self,
        readings_mm: [u32; N_SENSORS],
        command: [i32; 2],
        held_ms: u32,
    ) -> [bool; N_SENSORS] {
        let p = self.params;
        let units = command[0]
            .unsigned_abs()
            .saturating_add(command[1].unsigned_abs());
        let moved = units.saturating_mul(held_ms) >= p.min_motion;
        for (t, &mm) in self.tracks.iter_mut().zip(&readings_mm) {
            if mm >= self.max_mm {
                t.score = t.score.saturating_add(p.no_echo_gain).min(p.score_cap);
            } else {
                t.score = t.score.saturating_sub(p.echo_decay);
                match t.last_mm {
                    Some(last) if last.abs_diff(mm) <= u32::from(p.repeat_tolerance_mm) => {
                        if moved {
                            t.streak = t.streak.saturating_add(1);
                        }
                    }
                    _ => t.streak = 0,
                }
                t.last_mm = Some(mm);
            }
            if t.score >= p.flag_score {
                t.no_echo = true;
            } else if t.score == 0 {
                t.no_echo = false;
            }
            t.no_change = t.streak >= p.repeat_streak;
        }
        self.trusted()
    }

    /// Compares the sensors with each other after a self-test: `before` was taken, the
    /// robot turned a quarter turn to the left on the spot (`turned`) and back (`after`).
    /// A quarter turn puts each sensor where its neighbour was, looking where it looked
    /// (all three sit on the rim, 90° apart): the right sensor of `turned` looks where the
    /// front looked before and after, the front of `turned` where the left looked. A turn
    /// the compass measures more than [`DetectorParams::turn_tolerance_mrad`] off a quarter
    /// is not used, nor a pair with a reading at the maximum. A sensor with at least two
    /// such comparisons gains their number as evidence when it read at least
    /// [`DetectorParams::cross_margin_mm`] longer in every one, and loses it when it did
    /// not; it is distrusted from [`DetectorParams::cross_flag_pairs`] of evidence until it
    /// has none (with fewer comparisons nothing changes). Returns ξ̂.
    pub fn cross_check(
        &mut self,
        before: Snapshot,
        turned: Snapshot,
        after: Snapshot,
    ) -> [bool; N_SENSORS] {
        use crate::sensor::{FRONT, LEFT, RIGHT};
        let tol = i32::from(self.params.turn_tolerance_mrad);
        let margin = i64::from(self.params.cross_margin_mm);
        let max = self.max_mm;
        // A sensor distrusted by the other rules does not testify.
        let heard = self.tracks.map(|t| !(t.no_echo || t.no_change));
        // Pairs compared, pairs in which the sensor read at least the margin longer, and
        // at least the margin shorter.
        let mut count = [(0u16, 0u16, 0u16); N_SENSORS];
        let mut compare = |s: usize, a: u32, o: usize, b: u32| {
            if a >= max || b >= max || !heard[s] || !heard[o] {
                return;
            }
            let d = i64::from(a) - i64::from(b);
            for (k, e) in [(s, d), (o, -d)] {
                count[k].0 += 1;
                count[k].1 += u16::from(e >= margin);
                count[k].2 += u16::from(-e >= margin);
            }
        };
        let (t, r) = (turned.readings_mm, [before.readings_mm, after.readings_mm]);
        let turns = [
            turn_between(turned.heading_mrad, before.heading_mrad),
            turn_between(turned.heading_mrad, after.heading_mrad),
        ];
        for (side, turn) in r.iter().zip(turns) {
            if (turn - QUARTER_MRAD).abs() <= tol {
                compare(FRONT, side[FRONT], RIGHT, t[RIGHT]);
                compare(LEFT, side[LEFT], FRONT, t[FRONT]);
            }
        }
        // Every pair has the front in it: a front that read short against both sides
        // explains a side that read long against it.
        let (nf, _, short_f) = count[FRONT];
        let front_short = nf >= 2 && short_f == nf;
        for (i, (track, (n, long, _))) in self.tracks.iter_mut().zip(count).enumerate() {
            if n >= 2 {
                let long = long == n && !(i != FRONT && front_short);
                track.long_pairs = if long {
                    track
                        .long_pairs
                        .saturating_add(n)
                        .min(self.params.cross_score_cap)
                } else {
                    track.long_pairs.saturating_sub(n)
                };
                if track.long_pairs >= self.params.cross_flag_pairs {
                    track.reads_long = true;
                } else if track.long_pairs == 0 {
                    track.reads_long = false;
                }
            }
        }
        self.trusted()
    }

    /// ξ̂ now (`true` = trust).
    pub fn trusted(&self) -> [bool; N_SENSORS] {
        self.tracks
            .map(|t| !(t.no_echo || t.no_change || t.reads_long))
    }
}

#[cfg(test)]
mod tests;
