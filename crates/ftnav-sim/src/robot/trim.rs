//! The wheel trim ([`WheelTrimConfig`]): a wheel-speed correction beneath the policy that
//! keeps a weak motor from turning every straight command into a circle. Part of the
//! robot's own fault handling, it runs by default exactly when the detector does (ξ
//! `detected`, [`WheelTrimConfig::is_on`]), so the paper's protocol (ξ told) keeps the
//! paper's open-loop motors.
//!
//! The robot learns each wheel's gain from what it has: the commands it sent and the mean
//! wheel speeds its encoders measured over each move. The sums of both over the episode's
//! moves (halved whenever the commands' sum passes [`WheelTrimConfig::window`], so that a
//! motor that weakens mid-episode is seen within a few moves) give the left wheel's gain
//! relative to the right's, `r = (Σ|enc_l| · Σ|cmd_r|) / (Σ|cmd_l| · Σ|enc_r|)` per mille.
//! Outside the dead band the weaker wheel's command is scaled up by the ratio, and both
//! wheels are scaled down together when that would exceed the motor's range, so that the
//! ratio of the wheel speeds, and with it the path's curvature, is the commanded one. The
//! motor lag slows both wheels alike and leaves the ratio alone. Integers only, as the
//! fault detector, so that a robot's firmware computes the same.

use crate::check::{check_int, ConfigError};
use serde::{Deserialize, Serialize};

/// The least command sum per wheel, motor units, before the trim acts: a few moves.
pub const TRIM_MIN_SAMPLES: i64 = 100;

/// The most a command is scaled up (×5): a wheel that barely turns is not sent the
/// maximum while the other one stops, which would stall the robot.
pub const TRIM_MAX_GAIN: i64 = 5;

/// The wheel trim's parameters (`[robot.wheel_trim]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WheelTrimConfig {
    /// Whether the robot trims its wheel commands. Unset (the default): exactly when ξ is
    /// `detected`, with the rest of the robot's own fault handling (the detector and the
    /// self-test); under `oracle` the motors run open loop, as the paper's robot's did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub enabled: Option<bool>,
    /// Command sum (both wheels, motor units) at which the sums are halved. Default 2,000
    /// (about 25 s of cruising at 20 units per wheel).
    pub window: i64,
    /// Relative gain within `1000 ± dead_band_permille`‰ (below) or its inverse (above)
    /// is left alone. Default 150: with healthy motors the estimate leaves a 10 % band now
    /// and then (a move's mean wheel speeds lag unevenly when one wheel reverses); with
    /// 15 % the simple policy's episodes without faults ran as with the trim off.
    pub dead_band_permille: i64,
    /// Moves whose commands are below this on either wheel (motor units) teach the trim
    /// nothing. Default 5.
    pub min_command: i32,
}

impl Default for WheelTrimConfig {
    fn default() -> Self {
        WheelTrimConfig {
            enabled: None,
            window: 2000,
            dead_band_permille: 150,
            min_command: 5,
        }
    }
}

impl WheelTrimConfig {
    /// Whether the trim runs: [`WheelTrimConfig::enabled`] when set, else
    /// `robot_handles_faults` (ξ is `detected`: the robot runs its own fault handling).
    pub fn is_on(&self, robot_handles_faults: bool) -> bool {
        self.enabled.unwrap_or(robot_handles_faults)
    }

    /// Checks every field; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_int("window", self.window, 2 * TRIM_MIN_SAMPLES, 1_000_000)?;
        check_int("dead_band_permille", self.dead_band_permille, 0, 900)?;
        check_int("min_command", self.min_command.into(), 1, 10_000)
    }
}

/// What the trim has learnt in an episode: the sums of |encoder| and |command| per wheel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WheelTrim {
    encoders: [i64; 2],
    commands: [i64; 2],
}

impl WheelTrim {
    /// The left wheel's gain relative to the right's, per mille, once both wheels have
    /// [`TRIM_MIN_SAMPLES`] of command and some motion.
    pub fn relative_gain_permille(&self) -> Option<i64> {
        let ([el, er], [cl, cr]) = (self.encoders, self.commands);
        if cl < TRIM_MIN_SAMPLES || cr < TRIM_MIN_SAMPLES || el <= 0 || er <= 0 {
            return None;
        }
        Some(el * cr * 1000 / (cl * er))
    }

    /// The wheel commands (left, right) to send for `cmd` (already within `±max_command`).
    pub fn command(&self, cfg: &WheelTrimConfig, cmd: [i32; 2], max_command: i32) -> [i32; 2] {
        let Some(r) = self.relative_gain_permille() else {
            return cmd;
        };
        let (mut left, mut right) = (i64::from(cmd[0]), i64::from(cmd[1]));
        let lower = 1000 - cfg.dead_band_permille;
        if r < lower {
            left = left * 1000 / r.max(1000 / TRIM_MAX_GAIN);
        } else if r * lower > 1_000_000 {
            right = right * r.min(1000 * TRIM_MAX_GAIN) / 1000;
        } else {
            return cmd;
        }
        let largest = left.abs().max(right.abs());
        let max = i64::from(max_command);
        if largest > max {
            left = left * max / largest;
            right = right * max / largest;
        }
        [left as i32, right as i32]
    }

    /// The move the robot makes for `cmd` (left, right; within `±max_command`): `cmd`
    /// itself while the trim is off (`on` false, [`WheelTrimConfig::is_on`]), else
    /// [`WheelTrim::command`]'s.
    pub fn send(
        &self,
        cfg: &WheelTrimConfig,
        on: bool,
        cmd: [i32; 2],
        max_command: i32,
    ) -> [i32; 2] {
        if on {
            self.command(cfg, cmd, max_command)
        } else {
            cmd
        }
    }

    /// Learns from one move: the commands sent (left, right) and the encoders' mean speeds
    /// over it.
    pub fn learn(&mut self, cfg: &WheelTrimConfig, sent: [i32; 2], encoders: [i32; 2]) {
        if sent[0].abs() < cfg.min_command || sent[1].abs() < cfg.min_command {
            return;
        }
        self.encoders[0] += i64::from(encoders[0].unsigned_abs());
        self.encoders[1] += i64::from(encoders[1].unsigned_abs());
        self.commands[0] += i64::from(sent[0].unsigned_abs());
        self.commands[1] += i64::from(sent[1].unsigned_abs());
        if self.commands[0] + self.commands[1] > cfg.window {
            for v in self.encoders.iter_mut().chain(self.commands.iter_mut()) {
                *v /= 2;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn learnt(gain: [f64; 2], moves: usize) -> WheelTrim {
        let cfg = WheelTrimConfig::default();
        let mut t = WheelTrim::default();
        for _ in 0..moves {
            let enc = [
                (20.0 * gain[0]).round() as i32,
                (20.0 * gain[1]).round() as i32,
            ];
            t.learn(&cfg, [20, 20], enc);
        }
        t
    }

    #[test]
    fn a_weak_wheel_gets_the_command_that_makes_the_path_straight() {
        let cfg = WheelTrimConfig::default();
        let t = learnt([0.5, 1.0], 10);
        assert_eq!(t.relative_gain_permille(), Some(500));
        assert_eq!(t.command(&cfg, [20, 20], 50), [40, 20]);
        // Beyond the motor's range both wheels give way together: the ratio stays 2.
        assert_eq!(t.command(&cfg, [30, 30], 50), [50, 25]);
        assert_eq!(t.command(&cfg, [-10, 10], 50), [-20, 10]);
        let right = learnt([1.0, 0.5], 10);
        assert_eq!(right.command(&cfg, [20, 20], 50), [20, 40]);
    }

    #[test]
    fn a_wheel_that_barely_turns_is_scaled_at_most_five_times() {
        let cfg = WheelTrimConfig::default();
        let t = learnt([0.05, 1.0], 10);
        assert_eq!(t.relative_gain_permille(), Some(50));
        // ×5 and not ×20: the right wheel keeps turning.
        assert_eq!(t.command(&cfg, [10, 10], 50), [50, 10]);
        assert_eq!(
            learnt([1.0, 0.05], 10).command(&cfg, [10, 10], 50),
            [10, 50]
        );
    }

    #[test]
    fn healthy_or_unknown_wheels_are_left_alone() {
        let cfg = WheelTrimConfig::default();
        let cmd = [20, 30];
        assert_eq!(WheelTrim::default().command(&cfg, cmd, 50), cmd);
        // Two moves are not enough to judge.
        assert_eq!(learnt([0.5, 1.0], 2).command(&cfg, cmd, 50), cmd);
        // Within the dead band (a gain of 0.95 or 1.05 relative to the other wheel).
        assert_eq!(learnt([0.95, 1.0], 10).command(&cfg, cmd, 50), cmd);
        assert_eq!(learnt([1.0, 0.95], 10).command(&cfg, cmd, 50), cmd);
    }

    #[test]
    fn a_motor_that_weakens_is_seen_within_the_window() {
        let cfg = WheelTrimConfig::default();
        let mut t = learnt([1.0, 1.0], 200);
        let mut moves = 0;
        while t.command(&cfg, [20, 20], 50) == [20, 20] {
            t.learn(&cfg, [20, 20], [10, 20]);
            moves += 1;
            assert!(moves < 40, "still untrimmed after {moves} moves");
        }
        assert!(moves >= 2, "trimmed after {moves} moves");
    }

    #[test]
    fn bad_parameters_name_the_field() {
        let bad = WheelTrimConfig {
            dead_band_permille: 1000,
            ..WheelTrimConfig::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("dead_band_permille"));
        let bad = WheelTrimConfig {
            window: 10,
            ..WheelTrimConfig::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("window"));
    }
}
