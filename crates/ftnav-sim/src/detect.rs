//! Online fault detection: which sensors to trust (ξ̂), from what the robot itself has.
//!
//! The detector sees, at every reading, the three readings in whole millimetres, the wheel
//! command held since the previous reading and how long it was held. It never sees the
//! simulator's truth. It is integer arithmetic only, so the firmware's C copy
//! (`ftnav-export`) computes the same ξ̂ bit for bit on the same inputs.
//!
//! Two rules per sensor, each with its own flag; a sensor is trusted when neither is up:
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
//! Noise, bias, drift and scale leave a reading that moves with the world; they are not
//! flagged (the policies see them as they are). The compass is not used: the two rules need
//! only the readings and the commands, and a compass that fails would otherwise take good
//! sensors down with it.

use crate::faults::N_SENSORS;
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
        }
    }
}

impl DetectorParams {
    /// Checks that the flag can rise and fall: `0 < flag_score ≤ score_cap`, a positive
    /// gain, decay and streak.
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
}

impl DetectionConfig {
    /// Checks the detector's parameters.
    pub fn validate(&self) -> Result<(), crate::ConfigError> {
        self.detector
            .validate()
            .map_err(|m| crate::ConfigError::invalid("detector", m))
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

    /// ξ̂ now (`true` = trust).
    pub fn trusted(&self) -> [bool; N_SENSORS] {
        self.tracks.map(|t| !(t.no_echo || t.no_change))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MAX: u32 = 4000;

    fn detector() -> FaultDetector {
        FaultDetector::new(DetectorParams::default(), 4.0)
    }

    /// Feeds front readings (the sides read changing echoes) while driving; returns the
    /// index of the first reading at which the front is flagged.
    fn first_flag(front: impl IntoIterator<Item = u32>) -> Option<usize> {
        let mut d = detector();
        front.into_iter().enumerate().find_map(|(k, f)| {
            let side = 500 + 37 * (k as u32 % 11);
            let xi = d.update([side, f, side + 3], [20, 20], 1000);
            (!xi[1]).then_some(k)
        })
    }

    #[test]
    fn a_dead_sensor_is_flagged_at_its_third_reading_and_released_after_echoes() {
        assert_eq!(first_flag(std::iter::repeat(MAX)), Some(2));
        // Pairs of lost echoes, eight echoes apart, are not enough.
        let pairs = (0..60u32).map(|k| if k % 10 < 2 { MAX } else { 900 + 10 * k });
        assert_eq!(first_flag(pairs), None);
        let mut d = detector();
        for k in 0..5 {
            d.update([700 + k, MAX, 900 + k], [20, 20], 1000);
        }
        assert!(!d.trusted()[1] && d.trusted()[0] && d.trusted()[2]);
        let mut released = None;
        for k in 0..20u32 {
            if d.update([800 + k, 1200 + 7 * k, 1000 + k], [20, 20], 1000)[1] {
                released = Some(k);
                break;
            }
        }
        // The capped score (16) decays by 1 per echo.
        assert_eq!(released, Some(15));
    }

    #[test]
    fn stuck_and_frozen_readings_are_flagged_after_three_readings_while_moving() {
        assert_eq!(first_flag(std::iter::repeat(500)), Some(2));
        // Standing still, a repeat proves nothing.
        let mut d = detector();
        for _ in 0..10 {
            assert!(d.update([600, 500, 700], [0, 0], 1000)[1]);
        }
        // Any change ends the streak.
        let mut d = detector();
        let xi = [500, 500, 500, 501].map(|f| d.update([600, f, 700 + f], [20, 20], 1000));
        assert!(!xi[2][1] && xi[3][1]);
    }

    #[test]
    fn a_healthy_sensor_with_occasional_lost_echoes_stays_trusted() {
        // One lost echo in five: the evidence never reaches the flag.
        let front = (0..200u32).map(|k| if k % 5 == 0 { MAX } else { 800 + 13 * (k % 7) });
        assert_eq!(first_flag(front), None);
    }

    #[test]
    fn heavy_dropout_is_flagged() {
        // Every other reading lost.
        let front = (0..40u32).map(|k| if k % 2 == 0 { MAX } else { 800 + k });
        let k = first_flag(front).unwrap();
        assert!(k <= 12, "{k}");
    }

    #[test]
    fn readings_round_to_millimetres_and_bad_ones_read_zero() {
        assert_eq!(to_mm(1.2344), 1234);
        assert_eq!(to_mm(1.2346), 1235);
        assert_eq!(to_mm(-0.5), 0);
        assert_eq!(to_mm(f64::NAN), 0);
        assert_eq!(to_mm(4.0), 4000);
    }

    #[test]
    fn parameters_that_cannot_flag_are_refused() {
        assert!(DetectorParams::default().validate().is_ok());
        let bad = DetectorParams {
            flag_score: 20,
            ..DetectorParams::default()
        };
        assert!(bad.validate().unwrap_err().contains("flag_score"));
    }
}
