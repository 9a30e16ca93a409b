//! The scanning demonstrator: a hand-written controller in the fault-tolerant policy's
//! action interface (three 1 s perception moves, then one of the 8 movement actions) that
//! explores in every sensor mask.
//!
//! It looks before it drives, by *active perception*. A step turns left, back and right
//! (about 48° each at full speed) or the mirror of that, so that the first reading's side
//! sensor has looked along the heading the step ends with; the last reading's front sensor
//! looks along it too. The step drives forward ((30, 30), the fastest movement) if the
//! direction is clear — judged by the front sensor when it works, else by the scanning
//! side's — and turns away otherwise.
//!
//! - **Front working** (`none`, `left`, `right`, `sides`): the scanning side alternates, so
//!   the heading zig-zags and the robot makes progress.
//! - **Front dead, both sides working** (`front`): the same, judged by the side sensors.
//! - **Front and one side dead**: only one side can scan, and every scan turns the robot
//!   the same way (at least 42°: the sensor must look 90° to the side of the heading the
//!   step ends with). After a step that drove forward the next step drives on for two
//!   perception moves at full speed along the heading the scan found clear (which then
//!   needs 0.45 m instead of 0.3 m), turns back with its third (about 48°) and makes the
//!   small turn (2, −2) or (−2, 2), so the robot does not circle.
//!
//! It is the start point of [`super::clone_demonstrator`], not a shipped policy.

use crate::policy::fault_tolerant::{
    FaultTolerantPolicy, MOVEMENT_ACTIONS, MOVE_SECONDS, PERCEPTION_SECONDS, READINGS,
    READING_VALUES,
};
use crate::policy::Policy;
use ftnav_sim::env::{Env, Observation, Step};
use ftnav_sim::robot::WheelCommand;

/// Index of the right, front and left sensor in an observation.
const RIGHT: usize = 0;
const FRONT: usize = 1;
const LEFT: usize = 2;
/// Wheel speed of the scanning turns, motor units (the motors' maximum).
const SCAN_TURN: i32 = 50;
/// Range, metres, above which a looked-at direction counts as clear (the forward move
/// covers 0.115 m).
pub const CLEAR_M: f64 = 0.3;
/// Range, metres, above which the one side left with the front dead counts as clear: the
/// next step drives on for two more seconds before it turns back.
pub const CLEAR_ONE_SIDED_M: f64 = 0.45;

fn clear_m(working: [bool; 3]) -> f64 {
    if !working[FRONT] && working[RIGHT] != working[LEFT] {
        CLEAR_ONE_SIDED_M
    } else {
        CLEAR_M
    }
}

/// Indices into [`MOVEMENT_ACTIONS`].
const FORWARD: usize = 2; // (30, 30)
const SMALL_RIGHT: usize = 3; // (2, −2)
const TURN_RIGHT: usize = 4; // (10, −10)
const SMALL_LEFT: usize = 5; // (−2, 2)
const TURN_LEFT: usize = 6; // (−10, 10)

/// One step of the demonstrator as the fault-tolerant network sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct DemoStep {
    /// The fusion inputs of the step's three readings.
    pub readings: [f64; READINGS * READING_VALUES],
    /// The step's three perception commands.
    pub perception: [WheelCommand; READINGS],
    /// The movement action chosen (index into [`MOVEMENT_ACTIONS`]).
    pub movement: usize,
}

/// The scanning demonstrator (see the module documentation). It records every step it
/// completes in [`ScanningDemonstrator::log`] (cleared on reset).
#[derive(Clone, Debug, Default)]
pub struct ScanningDemonstrator {
    scan_left: bool,
    /// With the front and one side dead: the step after a forward move turns back.
    turn_back_next: bool,
    first_perception: Option<[WheelCommand; READINGS]>,
    log: Vec<DemoStep>,
}

impl ScanningDemonstrator {
    /// The steps completed since the last reset.
    pub fn log(&self) -> &[DemoStep] {
        &self.log
    }

    /// The perception commands of the episode's first step (made from the zero state),
    /// once it has started.
    pub fn first_perception(&self) -> Option<[WheelCommand; READINGS]> {
        self.first_perception
    }

    /// The perception moves of the next step, the sensor that judges the scan (when the
    /// front is dead), the movement when the direction is not clear, and whether the step
    /// only turns back.
    fn plan(&self, working: [bool; 3]) -> ([WheelCommand; READINGS], usize, usize, bool) {
        let left = WheelCommand::new(-SCAN_TURN, SCAN_TURN);
        let right = WheelCommand::new(SCAN_TURN, -SCAN_TURN);
        let one_sided = !working[FRONT] && working[RIGHT] != working[LEFT];
        let scan_left = if one_sided {
            working[LEFT]
        } else {
            self.scan_left
        };
        if one_sided && self.turn_back_next {
            // Two more seconds along the heading the last scan found clear, then the
            // turn back.
            let ahead = WheelCommand::new(SCAN_TURN, SCAN_TURN);
            return if scan_left {
                ([ahead, ahead, right], LEFT, SMALL_LEFT, true)
            } else {
                ([ahead, ahead, left], RIGHT, SMALL_RIGHT, true)
            };
        }
        if scan_left {
            ([right, left, left], LEFT, TURN_RIGHT, false)
        } else {
            ([left, right, right], RIGHT, TURN_LEFT, false)
        }
    }
}

impl Policy for ScanningDemonstrator {
    fn name(&self) -> &str {
        "scanning-demonstrator"
    }

    fn step_seconds(&self) -> f64 {
        READINGS as f64 * PERCEPTION_SECONDS + MOVE_SECONDS
    }

    fn steps_per_episode(&self) -> u32 {
        60
    }

    fn reset(&mut self) {
        self.scan_left = false;
        self.turn_back_next = false;
        self.first_perception = None;
        self.log.clear();
    }

    /// Without the environment there is no scan: it stops.
    fn act(&mut self, _observation: &Observation) -> WheelCommand {
        WheelCommand::new(0, 0)
    }

    fn run_step(&mut self, env: &mut Env, observation: &Observation) -> Step {
        let working = observation.working;
        let (moves, sensor, away, turn_back) = self.plan(working);
        self.first_perception.get_or_insert(moves);
        let mut readings = [Observation::default(); READINGS];
        for (k, cmd) in moves.into_iter().enumerate() {
            let step = env.perceive(cmd, PERCEPTION_SECONDS);
            if step.done() {
                return step;
            }
            readings[k] = step.observation;
        }
        let max_range = env.config().sensors.max_range;
        let clear = !turn_back
            && if working[FRONT] {
                readings[READINGS - 1].ranges[FRONT] * max_range > CLEAR_M
            } else {
                working[sensor] && readings[0].ranges[sensor] * max_range > clear_m(working)
            };
        let one_sided = !working[FRONT] && working[RIGHT] != working[LEFT];
        self.turn_back_next = one_sided && clear;
        self.scan_left = !self.scan_left;
        let movement = if clear { FORWARD } else { away };
        let mut x = [0.0; READINGS * READING_VALUES];
        for (k, r) in readings.iter().enumerate() {
            x[k * READING_VALUES..(k + 1) * READING_VALUES]
                .copy_from_slice(&FaultTolerantPolicy::reading_values(r));
        }
        self.log.push(DemoStep {
            readings: x,
            perception: moves,
            movement,
        });
        let (l, r) = MOVEMENT_ACTIONS[movement];
        env.step_for(WheelCommand::new(l, r), MOVE_SECONDS)
    }

    fn clone_box(&self) -> Box<dyn Policy> {
        Box::new(ScanningDemonstrator::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scanning_side_alternates_when_the_front_works() {
        let mut d = ScanningDemonstrator::default();
        let (a, ..) = d.plan([true, true, true]);
        d.scan_left = !d.scan_left;
        let (b, ..) = d.plan([true, true, true]);
        assert_eq!(a[0], WheelCommand::new(-SCAN_TURN, SCAN_TURN));
        assert_eq!(b[0], WheelCommand::new(SCAN_TURN, -SCAN_TURN));
    }

    #[test]
    fn with_one_side_left_it_scans_with_that_side_and_turns_back_after_driving() {
        let mut d = ScanningDemonstrator::default();
        // Front and left dead: the right sensor scans, whatever the alternation says.
        for scan_left in [false, true] {
            d.scan_left = scan_left;
            let (moves, sensor, _, turn_back) = d.plan([true, false, false]);
            assert_eq!(sensor, RIGHT);
            assert!(!turn_back);
            assert_eq!(moves[0], WheelCommand::new(-SCAN_TURN, SCAN_TURN));
        }
        d.turn_back_next = true;
        let (moves, _, movement, turn_back) = d.plan([true, false, false]);
        assert!(turn_back);
        // On along the cleared heading, then back: the scan turned right on balance, so
        // the turn back is to the left.
        assert_eq!(moves[0], WheelCommand::new(SCAN_TURN, SCAN_TURN));
        assert_eq!(moves[1], WheelCommand::new(SCAN_TURN, SCAN_TURN));
        assert_eq!(moves[2], WheelCommand::new(-SCAN_TURN, SCAN_TURN));
        assert_eq!(MOVEMENT_ACTIONS[movement], (2, -2));
        assert_eq!(clear_m([true, false, false]), CLEAR_ONE_SIDED_M);
        assert_eq!(clear_m([true, false, true]), CLEAR_M);
    }
}
