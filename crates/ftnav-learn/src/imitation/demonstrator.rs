//! The demonstrator: a hand-written controller in the fault-tolerant policy's action
//! interface (three 1 s perception moves, then one of the 8 movement actions) that
//! explores in every sensor mask. It is the start point of [`super::clone_demonstrator`],
//! not a shipped policy.
//!
//! **Front trusted** (`none`, `left`, `right`, `sides`, and whenever ξ trusts the front):
//! it *cruises* like a reactive controller. A cruising step's perception moves drive
//! straight ahead at [`CRUISE_SPEED`] (0.024 m/s), each followed by a front reading; the
//! way counts as clear when the smallest of the three readings, each brought forward to
//! the last one's position, exceeds [`GO_M`]. Taking the smallest of three readings is what
//! makes it robust to a missed echo or a noisy front sensor: one long reading cannot make
//! it drive on. Clear, it drives forward ((30, 30), the fastest movement) and cruises
//! again; blocked, it turns on the spot towards the more open side ((−10, 10) or
//! (10, −10), about 38°) and makes a turning step: two perception moves turning the same
//! way at [`TURN_SPEED`] (about 19° each) and one standing still, so that two front
//! readings look along the new heading; it keeps turning the same way until the way is
//! clear.
//!
//! **Front not trusted**, it looks before it drives, by *active perception*. A step turns
//! left, back and right (about 48° each at full speed) or the mirror of that, so that the
//! first reading's side sensor has looked along the heading the step ends with. The step
//! drives forward if the scanning side's reading is clear, and turns away otherwise.
//!
//! - **Front dead, both sides working** (`front`): the scanning side alternates, so the
//!   heading zig-zags and the robot makes progress.
//! - **Front and one side dead**: only one side can scan, and every scan turns the robot
//!   the same way (at least 42°: the sensor must look 90° to the side of the heading the
//!   step ends with). After a step that drove forward the next step drives on for two
//!   perception moves at full speed along the heading the scan found clear (which then
//!   needs 0.45 m instead of 0.3 m), turns back with its third (about 48°) and makes the
//!   small turn (2, −2) or (−2, 2), so the robot does not circle.

use crate::policy::fault_tolerant::{
    start_step, FaultTolerantPolicy, MOVEMENT_ACTIONS, MOVE_SECONDS, PERCEPTION_SECONDS, READINGS,
    READING_VALUES,
};
use crate::policy::Policy;
use ftnav_sim::env::{Env, Observation, Step};
use ftnav_sim::robot::WheelCommand;
use ftnav_sim::sensor::{FRONT, LEFT, N_SENSORS, RIGHT};
/// Wheel speed of the scanning turns, motor units (the motors' maximum).
const SCAN_TURN: i32 = 50;
/// Range, metres, above which a direction looked at by a scan counts as clear (the forward
/// move covers 0.115 m).
pub const CLEAR_M: f64 = 0.3;
/// Front range, metres, above which a cruising or turning step drives on: the forward move
/// (0.115 m) and the next step's perception moves (0.072 m) are driven before the front is
/// read again.
pub const GO_M: f64 = 0.35;
/// Wheel speed of a cruising step's perception moves, motor units (0.024 m/s).
pub const CRUISE_SPEED: i32 = 25;
/// Wheel speed of a turning step's on-the-spot turns, motor units (about 19° a second).
pub const TURN_SPEED: i32 = 20;
/// Range, metres, above which the one side left with the front dead counts as clear: the
/// next step drives on for two more seconds before it turns back.
pub const CLEAR_ONE_SIDED_M: f64 = 0.45;

/// Whether the front and exactly one side are not trusted: one side is left to scan.
fn one_sided(working: [bool; N_SENSORS]) -> bool {
    !working[FRONT] && working[RIGHT] != working[LEFT]
}

fn clear_m(working: [bool; N_SENSORS]) -> f64 {
    if one_sided(working) {
        CLEAR_ONE_SIDED_M
    } else {
        CLEAR_M
    }
}

/// What the demonstrator does next while the front is trusted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum Cruise {
    /// Straight ahead.
    #[default]
    Ahead,
    /// Turning on the spot to the left.
    Left,
    /// Turning on the spot to the right.
    Right,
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

/// The demonstrator (see the module documentation). It records every step it completes
/// in [`ScanningDemonstrator::log`] (cleared on reset).
#[derive(Clone, Debug, Default)]
pub struct ScanningDemonstrator {
    /// With the front trusted: the next step cruises or turns.
    cruise: Cruise,
    /// The last step's encoders showed one wheel much slower than the other: the next step
    /// scans (turns on the spot) rather than cruises, even with the front trusted.
    lopsided: bool,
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

    /// The perception moves of a step with the front trusted: straight ahead, or two turns
    /// on the spot and a stop.
    fn cruise_moves(&self) -> [WheelCommand; READINGS] {
        let ahead = WheelCommand::new(CRUISE_SPEED, CRUISE_SPEED);
        let still = WheelCommand::new(0, 0);
        let left = WheelCommand::new(-TURN_SPEED, TURN_SPEED);
        let right = WheelCommand::new(TURN_SPEED, -TURN_SPEED);
        match self.cruise {
            Cruise::Ahead => [ahead; READINGS],
            Cruise::Left => [left, left, still],
            Cruise::Right => [right, right, still],
        }
    }

    /// The movement after a step with the front trusted, and what the next step does.
    fn cruise_movement(
        &mut self,
        working: [bool; N_SENSORS],
        readings: &[Observation; READINGS],
        max_range: f64,
        speed_per_unit: f64,
    ) -> usize {
        // Each reading that looked along the final heading, brought forward to the last
        // reading's position (a cruising step drives between its readings).
        let front = |k: usize| readings[k].ranges[FRONT] * max_range;
        let ahead = match self.cruise {
            // The front flagged during the step: turn on the spot, and scan next.
            _ if !working[FRONT] => 0.0,
            Cruise::Ahead => {
                let step_m = f64::from(CRUISE_SPEED) * speed_per_unit * PERCEPTION_SECONDS;
                (0..READINGS)
                    .map(|k| front(k) - (READINGS - 1 - k) as f64 * step_m)
                    .fold(f64::INFINITY, f64::min)
            }
            Cruise::Left | Cruise::Right => front(READINGS - 2).min(front(READINGS - 1)),
        };
        if ahead > GO_M {
            self.cruise = Cruise::Ahead;
            return FORWARD;
        }
        let last = &readings[READINGS - 1];
        let side = |i: usize| {
            if working[i] {
                last.ranges[i] * max_range
            } else {
                max_range
            }
        };
        let left = match self.cruise {
            Cruise::Left => true,
            Cruise::Right => false,
            Cruise::Ahead => side(LEFT) >= side(RIGHT),
        };
        if left {
            self.cruise = Cruise::Left;
            TURN_LEFT
        } else {
            self.cruise = Cruise::Right;
            TURN_RIGHT
        }
    }

    /// The perception moves of the next step, the sensor that judges the scan (when the
    /// front is dead), the movement when the direction is not clear, and whether the step
    /// only turns back.
    fn plan(&self, working: [bool; N_SENSORS]) -> ([WheelCommand; READINGS], usize, usize, bool) {
        let left = WheelCommand::new(-SCAN_TURN, SCAN_TURN);
        let right = WheelCommand::new(SCAN_TURN, -SCAN_TURN);
        let one_sided = one_sided(working);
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
        // Blocked, it turns away from the side that scanned — unless that side is the
        // only one left: then it turns towards it, so that the next scan looks somewhere
        // new (turning away, the next scan would look back where this one did).
        let (blocked_after_left_scan, blocked_after_right_scan) = if one_sided {
            (TURN_LEFT, TURN_RIGHT)
        } else {
            (TURN_RIGHT, TURN_LEFT)
        };
        if scan_left {
            ([right, left, left], LEFT, blocked_after_left_scan, false)
        } else {
            ([left, right, right], RIGHT, blocked_after_right_scan, false)
        }
    }
}

/// Share by which one wheel's measured speed may fall short of the other's, when both were
/// commanded the same magnitude, before the step counts as lopsided.
pub const LOPSIDED_SHARE: f64 = 0.25;

/// Whether the encoders show one wheel much slower than the other (a weak motor) in at
/// least two of the step's perception moves. Every perception move commands both wheels
/// the same magnitude (or stands still, which is not judged).
fn lopsided(moves: &[WheelCommand; READINGS], readings: &[Observation; READINGS]) -> bool {
    let judged = moves.iter().zip(readings).filter(|(cmd, r)| {
        let fast = r.encoders[0].abs().max(r.encoders[1].abs());
        let slow = r.encoders[0].abs().min(r.encoders[1].abs());
        cmd.left != 0 && fast > 0 && f64::from(fast - slow) > LOPSIDED_SHARE * f64::from(fast)
    });
    judged.count() >= 2
}

/// Makes the perception moves; the readings after each, or the step that ended the
/// episode.
fn perceive(
    env: &mut Env,
    moves: &[WheelCommand; READINGS],
) -> Result<[Observation; READINGS], Box<Step>> {
    let mut readings = [Observation::default(); READINGS];
    for (k, &cmd) in moves.iter().enumerate() {
        let step = env.perceive(cmd, PERCEPTION_SECONDS);
        if step.done() {
            return Err(Box::new(step));
        }
        readings[k] = step.observation;
    }
    Ok(readings)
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
        // The first step turns on the spot and looks before it drives: at the reset the
        // detector has seen no reading yet and trusts every sensor.
        self.cruise = Cruise::Left;
        self.lopsided = false;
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
        let observation = match start_step(env, observation) {
            Ok(o) => o,
            Err(done) => return *done,
        };
        let working = observation.working;
        let max_range = env.config().sensors.max_range;
        let (moves, readings, movement) = if working[FRONT] && !self.lopsided {
            let moves = self.cruise_moves();
            self.first_perception.get_or_insert(moves);
            let readings = match perceive(env, &moves) {
                Ok(r) => r,
                Err(done) => return *done,
            };
            let speed_per_unit = env.config().robot.speed_per_unit;
            // ξ as it stands after the step's readings: a sensor flagged during the step
            // is not trusted for its decision.
            let now = readings[READINGS - 1].working;
            let movement = self.cruise_movement(now, &readings, max_range, speed_per_unit);
            (moves, readings, movement)
        } else {
            let (moves, sensor, away, turn_back) = self.plan(working);
            self.first_perception.get_or_insert(moves);
            let readings = match perceive(env, &moves) {
                Ok(r) => r,
                Err(done) => return *done,
            };
            let now = readings[READINGS - 1].working;
            let side_clear = working[sensor]
                && now[sensor]
                && readings[0].ranges[sensor] * max_range > clear_m(working);
            // With the front trusted, the last reading's front looks along the heading too.
            let clear = !turn_back
                && if now[FRONT] {
                    readings[READINGS - 1].ranges[FRONT] * max_range > CLEAR_M
                        && (side_clear || !working[sensor])
                } else {
                    side_clear
                };
            let one_sided = one_sided(working);
            self.turn_back_next = one_sided && clear;
            self.scan_left = !self.scan_left;
            // After the front is trusted again, cruising starts straight ahead.
            self.cruise = Cruise::Ahead;
            (moves, readings, if clear { FORWARD } else { away })
        };
        self.lopsided = lopsided(&moves, &readings);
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
    fn the_scanning_side_alternates_with_the_front_dead() {
        let mut d = ScanningDemonstrator::default();
        let (a, ..) = d.plan([true, false, true]);
        d.scan_left = !d.scan_left;
        let (b, ..) = d.plan([true, false, true]);
        assert_eq!(a[0], WheelCommand::new(-SCAN_TURN, SCAN_TURN));
        assert_eq!(b[0], WheelCommand::new(SCAN_TURN, -SCAN_TURN));
    }

    /// Three readings with the given front ranges (metres) and side ranges, encoders as
    /// the commands asked.
    fn readings(front: [f64; 3], sides: f64, moves: &[WheelCommand; 3]) -> [Observation; 3] {
        std::array::from_fn(|k| Observation {
            ranges: [sides / 4.0, front[k] / 4.0, sides / 4.0],
            encoders: [moves[k].left, moves[k].right],
            working: [true; 3],
            ..Observation::default()
        })
    }

    #[test]
    fn with_the_front_trusted_it_cruises_while_the_smallest_reading_is_clear() {
        let mut d = ScanningDemonstrator::default();
        let moves = d.cruise_moves();
        let ahead = WheelCommand::new(CRUISE_SPEED, CRUISE_SPEED);
        assert_eq!(moves, [ahead; 3]);
        let step_m = f64::from(CRUISE_SPEED) * 0.00096;
        // Each reading brought forward to the last one's position: all clear.
        let clear = readings([0.5, 0.48, 0.45], 1.0, &moves);
        assert_eq!(d.cruise_movement([true; 3], &clear, 4.0, 0.00096), FORWARD);
        assert_eq!(d.cruise, Cruise::Ahead);
        // One long reading (a missed echo) among short ones does not make it drive on.
        let blocked = readings([4.0, 0.3 + step_m, 4.0], 1.0, &moves);
        assert_ne!(
            d.cruise_movement([true; 3], &blocked, 4.0, 0.00096),
            FORWARD
        );
    }

    #[test]
    fn blocked_it_turns_to_the_more_open_side_and_keeps_turning_that_way() {
        let mut d = ScanningDemonstrator::default();
        let moves = d.cruise_moves();
        let mut r = readings([0.2; 3], 1.0, &moves);
        r[2].ranges[RIGHT] = 0.2 / 4.0;
        assert_eq!(d.cruise_movement([true; 3], &r, 4.0, 0.00096), TURN_LEFT);
        let turning = d.cruise_moves();
        let left = WheelCommand::new(-TURN_SPEED, TURN_SPEED);
        assert_eq!(turning, [left, left, WheelCommand::new(0, 0)]);
        // Still blocked, now with the right side the more open: it keeps turning left.
        let mut r = readings([0.2; 3], 1.0, &turning);
        r[2].ranges[LEFT] = 0.1 / 4.0;
        assert_eq!(d.cruise_movement([true; 3], &r, 4.0, 0.00096), TURN_LEFT);
        // A turning step judges the two readings along the new heading.
        let r = readings([0.1, 0.5, 0.5], 1.0, &turning);
        assert_eq!(d.cruise_movement([true; 3], &r, 4.0, 0.00096), FORWARD);
        assert_eq!(
            d.cruise_moves(),
            [WheelCommand::new(CRUISE_SPEED, CRUISE_SPEED); 3]
        );
    }

    #[test]
    fn it_looks_before_it_drives_at_the_reset_and_when_the_front_is_flagged() {
        let mut d = ScanningDemonstrator::default();
        d.reset();
        let first = d.cruise_moves();
        assert_eq!(
            first[2],
            WheelCommand::new(0, 0),
            "the first step turns on the spot"
        );
        assert!(first[0].left < 0 && first[0].right > 0);
        // Clear readings, but the front was flagged by the step's last reading (a dead
        // sensor reads the maximum): it turns instead of driving on it.
        let mut r = readings([4.0; 3], 1.0, &first);
        r[2].working = [true, false, true];
        assert_ne!(d.cruise_movement(r[2].working, &r, 4.0, 0.00096), FORWARD);
    }

    #[test]
    fn a_weak_motor_shows_as_lopsided_encoders() {
        let ahead = [WheelCommand::new(CRUISE_SPEED, CRUISE_SPEED); 3];
        let mut r = readings([1.0; 3], 1.0, &ahead);
        assert!(!lopsided(&ahead, &r));
        r[0].encoders = [12, 25];
        assert!(!lopsided(&ahead, &r), "one lopsided reading is not enough");
        r[1].encoders = [13, 25];
        assert!(lopsided(&ahead, &r));
        // Turning on the spot: magnitudes compared.
        let turn = [WheelCommand::new(-TURN_SPEED, TURN_SPEED); 3];
        let r = readings([1.0; 3], 1.0, &turn);
        assert!(!lopsided(&turn, &r));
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
        // Blocked, it turns towards the one side left, so the next scan looks elsewhere.
        d.turn_back_next = false;
        let (_, _, blocked, _) = d.plan([true, false, false]);
        assert_eq!(blocked, TURN_RIGHT);
        assert_eq!(clear_m([true, false, false]), CLEAR_ONE_SIDED_M);
        assert_eq!(clear_m([true, false, true]), CLEAR_M);
    }
}
