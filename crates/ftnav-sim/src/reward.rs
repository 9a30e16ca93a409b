//! The reward of a move: SPEC §5 by default, with the shaping terms of ftnav's own
//! training preset as options. [`RewardConfig::move_reward`] is the one place a move's
//! reward is computed (the environment only says how the move ended), and each training
//! preset's reward is a named constructor: [`RewardConfig::spec`] (the default) and
//! [`RewardConfig::ftnav_simple`].
//!
//! SPEC §5 scores a policy step as r = rf × Σλ: rf is 1 iff the command drives forwards
//! within `v_err` of straight and above `v_min` on both wheels, and Σλ is the number of
//! cells of the 8 × 4 coverage grid visited so far. A step that ends in a collision earns
//! nothing. Every default of [`RewardConfig`] is that reward.
//!
//! Beyond the paper, each a separate option (all off by default):
//!
//! - [`ForwardBasis::StepMean`]: rf is judged on the time-averaged commanded wheel speeds
//!   of the *whole* policy step, including the unrewarded perception moves before it. A
//!   policy that spins during perception and then creeps forwards no longer passes rf.
//! - `new_cell_reward`: a bonus per cell of the reward grid first entered during the step
//!   (its perception moves included), paying for exploring rather than for having
//!   explored.
//! - `new_map_cell_reward`: the same on the fine 80 × 40 map (10 cm cells), which pays for
//!   distance driven through ground not yet covered.
//! - `distance_reward`: a reward per metre driven forwards during the step.
//! - `progress_reward`: a reward per metre of new farthest distance from the start.
//! - `collision_penalty`: the move that ends in a collision earns −penalty.
//! - `coverage_weight`: the weight of SPEC's rf × Σλ itself (1); 0 leaves only the
//!   terms above.

use crate::check::{check_int, check_range, ConfigError};
use crate::robot::WheelCommand;
use serde::{Deserialize, Serialize};

/// Which wheel speeds rf is judged on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ForwardBasis {
    /// The policy step's own command (SPEC §5). Perception moves are not looked at.
    #[default]
    Command,
    /// The time-averaged commanded speeds of every move since the previous policy step:
    /// the perception moves and the movement action together.
    StepMean,
}

/// The reward and the coverage grids.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardConfig {
    /// Both wheels must exceed this speed (motor units) for a rewarded step. Default 5.
    pub v_min: i32,
    /// The wheels may differ by less than this (motor units). Default 20.
    pub v_err: i32,
    /// Columns of the reward coverage grid λ. Default 8 (1 m cells over 8 m).
    pub grid_cols: usize,
    /// Rows of the reward coverage grid λ. Default 4.
    pub grid_rows: usize,
    /// Columns of the coverage map used in figures. Default 80 (10 cm cells).
    pub map_cols: usize,
    /// Rows of the coverage map used in figures. Default 40.
    pub map_rows: usize,
    /// Beyond the paper: what a collision costs. The move (policy step or perception
    /// move) that ends in a collision earns −collision_penalty. Default 0, SPEC §5: a
    /// collision costs only the rewards it forfeits.
    pub collision_penalty: f64,
    /// Beyond the paper: which wheel speeds rf is judged on. Default `command` (SPEC §5).
    pub forward_basis: ForwardBasis,
    /// Beyond the paper: the weight of SPEC §5's term rf × Σλ. Default 1; 0 leaves only
    /// the shaping terms below, so that a robot earns nothing for staying where it is.
    pub coverage_weight: f64,
    /// Beyond the paper: reward per cell of the reward grid first entered during a policy
    /// step (its perception moves included), paid whether or not rf passes. Default 0.
    pub new_cell_reward: f64,
    /// Beyond the paper: reward per cell of the fine coverage map first entered during a
    /// policy step (its perception moves included). Default 0; a positive value makes the
    /// environment keep the fine map in every episode.
    pub new_map_cell_reward: f64,
    /// Beyond the paper: reward per metre driven forwards during a policy step (its
    /// perception moves included): the gain in the signed mean travel of the two wheels,
    /// so that turning on the spot earns nothing and reversing counts against it (never
    /// below 0 for the step). Default 0.
    pub distance_reward: f64,
    /// Beyond the paper: reward per metre by which the step takes the robot farther from
    /// its start position than it has ever been (judged at the end of each move). Going
    /// back and forth, or circling, earns nothing after the first time. Default 0.
    pub progress_reward: f64,
}

impl Default for RewardConfig {
    /// [`RewardConfig::spec`].
    fn default() -> Self {
        RewardConfig::spec()
    }
}

/// How a move ended, as its reward sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MoveEnd {
    /// The move (a policy step or a perception move) ended in a collision.
    Collision,
    /// A policy step completed without a collision.
    PolicyStep,
    /// A perception move completed without a collision.
    Perception,
}

impl RewardConfig {
    /// SPEC §5's reward, r = rf × Σλ with no shaping term and no collision penalty: the
    /// `paper` preset's training reward, the `ftnav` preset's for the fault-tolerant
    /// policy, and the reward every evaluation scores with.
    pub fn spec() -> Self {
        RewardConfig {
            v_min: 5,
            v_err: 20,
            grid_cols: 8,
            grid_rows: 4,
            map_cols: 80,
            map_rows: 40,
            collision_penalty: 0.0,
            forward_basis: ForwardBasis::Command,
            coverage_weight: 1.0,
            new_cell_reward: 0.0,
            new_map_cell_reward: 0.0,
            distance_reward: 0.0,
            progress_reward: 0.0,
        }
    }

    /// The `ftnav` preset's training reward for the simple policy: SPEC §5's, plus a
    /// collision costs 400, each 10 cm cell of the 80 × 40 map first entered earns 1 and
    /// each metre driven forwards 25 (docs/DECISIONS.md, "Training presets").
    pub fn ftnav_simple() -> Self {
        RewardConfig {
            collision_penalty: 400.0,
            new_map_cell_reward: 1.0,
            distance_reward: 25.0,
            ..RewardConfig::spec()
        }
    }
}

/// Most cells of the reward grid and of the coverage map (each): one million.
pub const MAX_GRID_CELLS: u64 = 1_000_000;

impl RewardConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_int("v_min", self.v_min.into(), -10_000, 10_000)?;
        check_int("v_err", self.v_err.into(), 0, 20_000)?;
        check_int("grid_cols", self.grid_cols as i64, 1, 10_000)?;
        check_int("grid_rows", self.grid_rows as i64, 1, 10_000)?;
        check_int("map_cols", self.map_cols as i64, 1, 10_000)?;
        check_int("map_rows", self.map_rows as i64, 1, 10_000)?;
        for (field, cols, rows) in [
            ("grid_cols", self.grid_cols, self.grid_rows),
            ("map_cols", self.map_cols, self.map_rows),
        ] {
            let cells = cols as u64 * rows as u64;
            if cells > MAX_GRID_CELLS {
                return Err(ConfigError::invalid(
                    field,
                    format!("{cols} × {rows} = {cells} cells, above the limit of {MAX_GRID_CELLS} cells"),
                ));
            }
        }
        check_range("collision_penalty", self.collision_penalty, 0.0, 1e6)?;
        check_range("coverage_weight", self.coverage_weight, 0.0, 1e6)?;
        check_range("new_cell_reward", self.new_cell_reward, 0.0, 1e6)?;
        check_range("new_map_cell_reward", self.new_map_cell_reward, 0.0, 1e6)?;
        check_range("distance_reward", self.distance_reward, 0.0, 1e6)?;
        check_range("progress_reward", self.progress_reward, 0.0, 1e6)
    }

    /// Whether the reward needs the fine coverage map.
    pub fn needs_map(&self) -> bool {
        self.new_map_cell_reward > 0.0
    }

    /// rf of SPEC §5: 1 iff vl·vr > 0, vr > 0, |vr − vl| < v_err, vl > v_min and vr > v_min.
    #[inline]
    pub fn forward_factor(&self, cmd: WheelCommand) -> f64 {
        self.forward_factor_of(f64::from(cmd.left), f64::from(cmd.right))
    }

    /// rf of wheel speeds (left, right) in motor units, not necessarily integers.
    #[inline]
    pub fn forward_factor_of(&self, vl: f64, vr: f64) -> f64 {
        let ok = vl * vr > 0.0
            && vr > 0.0
            && (vr - vl).abs() < f64::from(self.v_err)
            && vl > f64::from(self.v_min)
            && vr > f64::from(self.v_min);
        if ok {
            1.0
        } else {
            0.0
        }
    }

    /// The reward of a move that ended as `end`, with `cmd` its command, `tally` the moves
    /// of the policy step under way (this one included) and `at_end` the episode's
    /// coverage and distance after it: −`collision_penalty` for a collision, the
    /// [`RewardConfig::step_reward`] of a completed policy step, 0 for a perception move.
    #[inline]
    pub fn move_reward(
        &self,
        end: MoveEnd,
        cmd: WheelCommand,
        tally: &StepTally,
        at_end: Progress,
    ) -> f64 {
        match end {
            MoveEnd::Collision => -self.collision_penalty,
            MoveEnd::PolicyStep => self.step_reward(cmd, tally, at_end),
            MoveEnd::Perception => 0.0,
        }
    }

    /// The reward of a completed policy step whose moves are summed up in `tally`, with
    /// `at_end` the episode's coverage and distance after it.
    #[inline]
    pub fn step_reward(&self, cmd: WheelCommand, tally: &StepTally, at_end: Progress) -> f64 {
        let Progress {
            cells,
            map_cells,
            forward_distance,
            farthest,
        } = at_end;
        let rf = match self.forward_basis {
            ForwardBasis::Command => self.forward_factor(cmd),
            ForwardBasis::StepMean => {
                let [l, r] = tally.mean_command();
                self.forward_factor_of(l, r)
            }
        };
        let mut reward = self.coverage_weight * rf * f64::from(cells);
        if self.new_cell_reward > 0.0 {
            reward += self.new_cell_reward * f64::from(cells - tally.at_start.cells);
        }
        if self.new_map_cell_reward > 0.0 {
            reward += self.new_map_cell_reward * f64::from(map_cells - tally.at_start.map_cells);
        }
        if self.distance_reward > 0.0 {
            let forward = forward_distance - tally.at_start.forward_distance;
            reward += self.distance_reward * forward.max(0.0);
        }
        if self.progress_reward > 0.0 {
            reward += self.progress_reward * (farthest - tally.at_start.farthest);
        }
        reward
    }
}

/// How far an episode has got: what the shaping terms measure their gains against.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Progress {
    /// Cells of the reward grid visited (Σλ).
    pub cells: u32,
    /// Cells of the fine coverage map visited (0 when it is not kept).
    pub map_cells: u32,
    /// Signed distance driven forwards (the mean travel of the two wheels), metres.
    pub forward_distance: f64,
    /// The farthest the robot has been from its start position, metres.
    pub farthest: f64,
}

/// What the moves of the policy step under way have done so far: the time integral of
/// the commanded wheel speeds, and the episode's progress when the step began.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepTally {
    command_seconds: [f64; 2],
    seconds: f64,
    at_start: Progress,
}

impl StepTally {
    /// A new step, begun at `at_start`.
    pub fn begin(at_start: Progress) -> Self {
        StepTally {
            at_start,
            ..StepTally::default()
        }
    }

    /// Adds a move of `cmd` held for `seconds`.
    #[inline]
    pub fn add(&mut self, cmd: WheelCommand, seconds: f64) {
        self.command_seconds[0] += f64::from(cmd.left) * seconds;
        self.command_seconds[1] += f64::from(cmd.right) * seconds;
        self.seconds += seconds;
    }

    /// The time-averaged command (left, right) of the moves so far; (0, 0) before any.
    pub fn mean_command(&self) -> [f64; 2] {
        if self.seconds > 0.0 {
            self.command_seconds.map(|c| c / self.seconds)
        } else {
            [0.0, 0.0]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cmd(l: i32, r: i32) -> WheelCommand {
        WheelCommand::new(l, r)
    }

    fn at(cells: u32, map_cells: u32) -> Progress {
        Progress {
            cells,
            map_cells,
            forward_distance: 0.0,
            farthest: 0.0,
        }
    }

    #[test]
    fn the_default_is_the_spec_reward() {
        let c = RewardConfig::default();
        let mut t = StepTally::begin(at(1, 0));
        // A spinning perception move does not matter to the SPEC reward.
        t.add(cmd(-50, 50), 3.0);
        t.add(cmd(20, 20), 4.0);
        assert_eq!(c.step_reward(cmd(20, 20), &t, at(3, 40)), 3.0);
        assert_eq!(c.step_reward(cmd(-20, 20), &t, at(3, 40)), 0.0);
    }

    #[test]
    fn a_move_is_scored_by_how_it_ended() {
        assert_eq!(RewardConfig::spec(), RewardConfig::default());
        let c = RewardConfig::ftnav_simple();
        let t = StepTally::begin(at(1, 0));
        let end = Progress {
            forward_distance: 0.5,
            ..at(3, 7)
        };
        let score = |e| c.move_reward(e, cmd(20, 20), &t, end);
        assert_eq!(score(MoveEnd::Collision), -400.0);
        assert_eq!(score(MoveEnd::Perception), 0.0);
        // Σλ 3, 7 new map cells, 0.5 m forwards × 25.
        assert_eq!(score(MoveEnd::PolicyStep), 3.0 + 7.0 + 12.5);
        assert_eq!(
            RewardConfig::spec().move_reward(MoveEnd::Collision, cmd(20, 20), &t, end),
            0.0
        );
    }

    #[test]
    fn step_mean_forfeits_the_reward_of_a_step_that_spins_while_perceiving() {
        let c = RewardConfig {
            forward_basis: ForwardBasis::StepMean,
            ..RewardConfig::default()
        };
        let mut spin = StepTally::begin(at(1, 0));
        spin.add(cmd(-50, 50), 3.0);
        spin.add(cmd(20, 20), 4.0);
        // Mean (−70/7 + …): left (−150 + 80)/7 = −10, right 230/7 ≈ 32.9 → rf = 0.
        assert_eq!(c.step_reward(cmd(20, 20), &spin, at(2, 0)), 0.0);
        let mut glance = StepTally::begin(at(1, 0));
        glance.add(cmd(-50, 50), 1.0);
        glance.add(cmd(30, 30), 6.0);
        // Left 130/7 ≈ 18.6, right 230/7 ≈ 32.9: within 20 of each other → rewarded.
        assert_eq!(c.step_reward(cmd(30, 30), &glance, at(2, 0)), 2.0);
        // No moves at all: nothing.
        assert_eq!(
            c.step_reward(cmd(30, 30), &StepTally::begin(at(0, 0)), at(2, 0)),
            0.0
        );
    }

    #[test]
    fn new_cells_are_paid_once_each_whatever_rf() {
        let c = RewardConfig {
            new_cell_reward: 5.0,
            new_map_cell_reward: 0.5,
            ..RewardConfig::default()
        };
        assert!(c.needs_map());
        let t = StepTally::begin(at(2, 10));
        // rf = 0 (a turn), two new cells and 6 new map cells: 10 + 3.
        assert_eq!(c.step_reward(cmd(-20, 20), &t, at(4, 16)), 13.0);
        // rf = 1: Σλ = 4 on top.
        assert_eq!(c.step_reward(cmd(20, 20), &t, at(4, 16)), 17.0);
        // Without SPEC's term only the new cells count.
        let explore = RewardConfig {
            coverage_weight: 0.0,
            ..c
        };
        assert_eq!(explore.step_reward(cmd(20, 20), &t, at(4, 16)), 13.0);
        // The distance term pays per metre of the step.
        let driven = RewardConfig {
            distance_reward: 10.0,
            ..RewardConfig::default()
        };
        let moved = Progress {
            forward_distance: 0.25,
            ..at(2, 0)
        };
        assert_eq!(
            driven.step_reward(cmd(-20, 20), &StepTally::begin(at(2, 0)), moved),
            2.5
        );
        // Reversing earns nothing.
        let back = Progress {
            forward_distance: -0.25,
            ..at(2, 0)
        };
        assert_eq!(
            driven.step_reward(cmd(-20, -20), &StepTally::begin(at(2, 0)), back),
            0.0
        );
        // The progress term pays for a new farthest distance from the start.
        let outward = RewardConfig {
            progress_reward: 4.0,
            coverage_weight: 0.0,
            ..RewardConfig::default()
        };
        let before = Progress {
            farthest: 1.0,
            ..at(2, 0)
        };
        let after = Progress {
            farthest: 1.5,
            ..at(2, 0)
        };
        assert_eq!(
            outward.step_reward(cmd(20, 20), &StepTally::begin(before), after),
            2.0
        );
        assert_eq!(
            outward.step_reward(cmd(20, 20), &StepTally::begin(after), after),
            0.0
        );
        assert!(!RewardConfig::default().needs_map());
    }

    #[test]
    fn negative_shaping_terms_are_rejected_by_name() {
        for field in [
            "new_cell_reward",
            "new_map_cell_reward",
            "distance_reward",
            "progress_reward",
            "coverage_weight",
            "collision_penalty",
        ] {
            let mut c = RewardConfig::default();
            match field {
                "new_cell_reward" => c.new_cell_reward = -1.0,
                "new_map_cell_reward" => c.new_map_cell_reward = f64::NAN,
                "distance_reward" => c.distance_reward = f64::INFINITY,
                "progress_reward" => c.progress_reward = -3.0,
                "coverage_weight" => c.coverage_weight = -2.0,
                _ => c.collision_penalty = -0.5,
            }
            let e = c.validate().unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
    }
}
