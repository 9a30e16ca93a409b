//! A hand-written reactive controller: a strong baseline with the simple policy's inputs.
//!
//! Two rules, run once per 4 s policy step like the simple policy:
//!
//! - if the front reading is at least `turn_distance`, drive straight at `cruise` on both
//!   wheels;
//! - otherwise pivot toward the more open side (the side with the larger reading): the
//!   outer wheel at `cruise`, the inner one at `pivot_inner`; on a tie (both sides see
//!   nothing, say) it turns right.
//!
//! Before the rules, a reading that rose by more than `echo_jump` since the previous step
//! is replaced by the previous reading: with the default beam noise a missed echo (read as
//! the maximum range) is far more likely than a wall that vanished within one step. The
//! previous reading is `o − ∇o`, so the controller sees exactly the simple policy's
//! observation and keeps no state of its own.
//!
//! It is not in the paper. It exists to show what the simple policy's observation allows:
//! with the defaults it meets the simple policy's quality bar in the maze (about 90 %
//! survival and 10 m median distance), while the reward of SPEC §5 ranks it level with
//! the trained simple policy (see `docs/DECISIONS.md`, "The reactive baseline"). Like the
//! simple policy it has no answer to a dead front sensor.

use super::interface::Policy;
use ftnav_sim::env::Observation;
use ftnav_sim::robot::WheelCommand;
use ftnav_sim::sensor::N_SENSORS;
use serde::{Deserialize, Serialize};

/// The policy's name on the command line and in results.
pub const NAME: &str = "reactive";

/// Parameters of the reactive controller; `Default` is the documented baseline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReactiveParams {
    /// Maximum sensor range, metres (readings are normalised by it). Default 4.
    pub max_range: f64,
    /// Front reading (metres) below which the controller turns. Default 0.4.
    pub turn_distance: f64,
    /// Speed of both wheels when driving straight, and of the outer wheel in a turn, motor
    /// units. Default 50 (full speed).
    pub cruise: i32,
    /// Speed of the inner wheel in a turn, motor units. Default 0 (pivot on it).
    pub pivot_inner: i32,
    /// When turning with a side reading below this (metres), turn on the spot at
    /// ±`spin_speed` instead of pivoting on the inner wheel: a pivot swings the body
    /// sideways, a turn on the spot cannot touch a wall it does not already touch.
    /// Default 0 (always pivot).
    pub spin_side_distance: f64,
    /// Wheel speed of a turn on the spot, motor units. Default 25 (about 96° in a 4 s
    /// step, the same as a pivot at full speed).
    pub spin_speed: i32,
    /// A reading that rose by more than this (metres) in one step is taken for a missed
    /// echo and replaced by the previous reading; 0 turns the filter off. Default 1.5.
    pub echo_jump: f64,
    /// Step duration, seconds. Default 4 (the simple policy's t_mov).
    pub step_seconds: f64,
    /// Steps per episode. Default 60.
    pub steps: u32,
}

impl Default for ReactiveParams {
    fn default() -> Self {
        ReactiveParams {
            max_range: 4.0,
            turn_distance: 0.4,
            cruise: 50,
            pivot_inner: 0,
            spin_side_distance: 0.0,
            spin_speed: 25,
            echo_jump: 1.5,
            step_seconds: 4.0,
            steps: 60,
        }
    }
}

impl ReactiveParams {
    /// Largest distance setting, metres.
    pub const MAX_DISTANCE: f64 = 1000.0;

    /// Checks every field; the error names the field and what is allowed.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let distance = |field: &'static str, v: f64, zero_ok: bool| {
            if v.is_finite() && (v > 0.0 || (zero_ok && v == 0.0)) && v <= Self::MAX_DISTANCE {
                Ok(())
            } else {
                let low = if zero_ok { "[0" } else { "(0" };
                Err((
                    field,
                    format!(
                        "must be a number in {low}, {}], got {v}",
                        Self::MAX_DISTANCE
                    ),
                ))
            }
        };
        let speed = |field: &'static str, v: i32| {
            if (-50..=50).contains(&v) {
                Ok(())
            } else {
                Err((field, format!("must be an integer in [-50, 50], got {v}")))
            }
        };
        distance("max_range", self.max_range, false)?;
        distance("turn_distance", self.turn_distance, true)?;
        distance("spin_side_distance", self.spin_side_distance, true)?;
        distance("echo_jump", self.echo_jump, true)?;
        distance("step_seconds", self.step_seconds, false)?;
        speed("cruise", self.cruise)?;
        speed("pivot_inner", self.pivot_inner)?;
        speed("spin_speed", self.spin_speed)?;
        if !(1..=1_000_000).contains(&self.steps) {
            return Err((
                "steps",
                format!("must be an integer in [1, 1000000], got {}", self.steps),
            ));
        }
        Ok(())
    }
}

/// The reactive controller.
#[derive(Clone, Debug, Default)]
pub struct Reactive {
    /// Its parameters.
    pub params: ReactiveParams,
}

impl Reactive {
    /// The readings (metres; right, front, left) the rules act on: the current ones, with
    /// a sudden rise replaced by the previous reading.
    pub fn filtered_ranges(&self, observation: &Observation) -> [f64; N_SENSORS] {
        let p = &self.params;
        std::array::from_fn(|i| {
            let now = observation.ranges[i] * p.max_range;
            let previous = (observation.ranges[i] - observation.range_deltas[i]) * p.max_range;
            if p.echo_jump > 0.0 && now - previous > p.echo_jump {
                previous
            } else {
                now
            }
        })
    }

    /// The wheel command for an observation: [`Reactive::command_for`] its
    /// [`Reactive::filtered_ranges`] (what [`Policy::act`] does, without `&mut`).
    pub fn command(&self, observation: &Observation) -> WheelCommand {
        self.command_for(self.filtered_ranges(observation))
    }

    /// The wheel command for filtered readings in metres, `[right, front, left]`.
    pub fn command_for(&self, ranges: [f64; N_SENSORS]) -> WheelCommand {
        let p = &self.params;
        let [right, front, left] = ranges;
        let spin = right.min(left) < p.spin_side_distance;
        if front >= p.turn_distance {
            WheelCommand::new(p.cruise, p.cruise)
        } else if spin && left > right {
            WheelCommand::new(-p.spin_speed, p.spin_speed)
        } else if spin {
            WheelCommand::new(p.spin_speed, -p.spin_speed)
        } else if left > right {
            WheelCommand::new(p.pivot_inner, p.cruise)
        } else {
            WheelCommand::new(p.cruise, p.pivot_inner)
        }
    }
}

impl Policy for Reactive {
    fn name(&self) -> &str {
        NAME
    }

    fn step_seconds(&self) -> f64 {
        self.params.step_seconds
    }

    fn steps_per_episode(&self) -> u32 {
        self.params.steps
    }

    fn act(&mut self, observation: &Observation) -> WheelCommand {
        self.command(observation)
    }

    fn clone_box(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(ranges_m: [f64; 3], previous_m: [f64; 3]) -> Observation {
        Observation {
            ranges: ranges_m.map(|r| r / 4.0),
            range_deltas: std::array::from_fn(|i| (ranges_m[i] - previous_m[i]) / 4.0),
            ..Observation::default()
        }
    }

    #[test]
    fn a_clear_front_drives_straight_at_full_speed() {
        let mut p = Reactive::default();
        let o = obs([0.3, 0.4, 0.2], [0.3, 0.6, 0.2]);
        assert_eq!(p.act(&o), WheelCommand::new(50, 50));
        assert_eq!(p.step_seconds(), 4.0);
        assert_eq!(p.steps_per_episode(), 60);
    }

    #[test]
    fn a_near_front_wall_pivots_toward_the_more_open_side() {
        let mut p = Reactive::default();
        // Left (index 2) more open: the right wheel drives, the robot turns left.
        assert_eq!(
            p.act(&obs([0.3, 0.39, 1.2], [0.3, 0.6, 1.2])),
            WheelCommand::new(0, 50)
        );
        // Right more open: it turns right.
        assert_eq!(
            p.act(&obs([2.0, 0.2, 0.5], [2.0, 0.4, 0.5])),
            WheelCommand::new(50, 0)
        );
    }

    #[test]
    fn a_sudden_max_range_reading_is_taken_for_a_missed_echo() {
        let mut p = Reactive::default();
        // The front read 0.3 m a step ago and 4 m now: treated as 0.3 m, so it turns.
        let o = obs([0.3, 4.0, 1.0], [0.3, 0.3, 1.0]);
        assert!((p.filtered_ranges(&o)[1] - 0.3).abs() < 1e-12);
        assert_eq!(p.act(&o), WheelCommand::new(0, 50));
        // With the filter off the phantom free space is believed.
        let mut off = Reactive {
            params: ReactiveParams {
                echo_jump: 0.0,
                ..ReactiveParams::default()
            },
        };
        assert_eq!(off.act(&o), WheelCommand::new(50, 50));
        // A rise below the threshold (turning out of a corner) is believed.
        let o = obs([0.3, 1.5, 1.0], [0.3, 0.3, 1.0]);
        assert!((p.filtered_ranges(&o)[1] - 1.5).abs() < 1e-12);
    }

    #[test]
    fn a_near_side_wall_turns_on_the_spot_when_asked() {
        let mut p = Reactive {
            params: ReactiveParams {
                spin_side_distance: 0.15,
                ..ReactiveParams::default()
            },
        };
        // Front blocked, right wall 0.1 m away: spin left on the spot.
        assert_eq!(
            p.act(&obs([0.1, 0.3, 1.2], [0.1, 0.5, 1.2])),
            WheelCommand::new(-25, 25)
        );
        // Sides clear: pivot as before.
        assert_eq!(
            p.act(&obs([0.5, 0.3, 1.2], [0.5, 0.5, 1.2])),
            WheelCommand::new(0, 50)
        );
        assert!(p.params.check().is_ok());
        let bad = ReactiveParams {
            spin_speed: 60,
            ..ReactiveParams::default()
        };
        assert_eq!(bad.check().unwrap_err().0, "spin_speed");
    }

    #[test]
    fn parameters_reject_unknown_fields() {
        let err = serde_json::from_str::<ReactiveParams>(r#"{"turn_distanse": 1.0}"#)
            .unwrap_err()
            .to_string();
        assert!(err.contains("turn_distanse"), "{err}");
        let p: ReactiveParams = serde_json::from_str(r#"{"turn_distance": 0.6}"#).unwrap();
        assert_eq!(p.turn_distance, 0.6);
        assert_eq!(p.cruise, 50);
    }
}
