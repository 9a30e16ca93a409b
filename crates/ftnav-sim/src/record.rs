//! The move log of an episode, for replays: the pose sampled at a fixed interval along
//! every move (exactly, on the move's arcs), and per move the command, what the sensors
//! read, the working mask, the reward and Σλ.
//!
//! Off by default ([`Env::set_record_moves`](crate::env::Env::set_record_moves)); when
//! off, the simulator pays one branch per integration piece and one per move.

use crate::geom::Pose;
use crate::robot::arc_motion;
use serde::{Deserialize, Serialize};

/// Simulated seconds between two recorded poses within a move.
pub const SAMPLE_SECONDS: f64 = 0.25;

/// What kind of move a [`MoveRecord`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MoveKind {
    /// The reset: no motion, the first reading.
    Start,
    /// An unrewarded perception move ([`Env::perceive`](crate::env::Env::perceive)).
    Perception,
    /// A policy step ([`Env::step_for`](crate::env::Env::step_for)).
    PolicyStep,
}

/// One move and the reading after it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MoveRecord {
    /// What kind of move.
    pub kind: MoveKind,
    /// The command held (left, right), motor units, after clamping.
    pub command: [i32; 2],
    /// Seconds moved (less than commanded when the move ended in a collision).
    pub seconds: f64,
    /// The reward of the move (0 for perception moves and the start).
    pub reward: f64,
    /// The pose at the end of the move (the contact pose after a collision).
    pub pose: Pose,
    /// Readings in metres after noise and faults (right, front, left).
    pub readings: [f64; 3],
    /// True ranges in metres (right, front, left).
    pub true_ranges: [f64; 3],
    /// Working-sensor mask ξ the policy saw (right, front, left).
    pub working: [bool; 3],
    /// The online detector's ξ̂ (`true` = trusted).
    #[serde(default = "all_true")]
    pub detected: [bool; 3],
    /// The true ξ: `false` where an untrustworthy fault acted.
    #[serde(default = "all_true")]
    pub true_working: [bool; 3],
    /// Cells of the reward grid visited so far (Σλ).
    pub coverage_cells: u32,
    /// Whether the move ended in a collision.
    pub collided: bool,
    /// Index one past this move's last pose in [`MoveLog::samples`].
    pub samples_end: u32,
}

/// The recorded moves of one episode.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MoveLog {
    /// Poses along the path: the start, then every [`SAMPLE_SECONDS`] of each move and the
    /// move's end pose.
    pub samples: Vec<Pose>,
    /// The moves, the reset first.
    pub moves: Vec<MoveRecord>,
    /// For each cell of the reward grid (row-major from the bottom-left), the index of the
    /// move after which it was first visited (0: at the start), or `None`.
    pub first_visit: Vec<Option<u32>>,
    /// Seconds into the current move, while it is being driven.
    move_time: f64,
}

impl MoveLog {
    /// Forgets the episode and starts a new one at `pose` with `cells` reward-grid cells.
    pub(crate) fn restart(&mut self, pose: Pose, cells: usize) {
        self.samples.clear();
        self.samples.push(pose);
        self.moves.clear();
        self.first_visit.clear();
        self.first_visit.resize(cells, None);
        self.move_time = 0.0;
    }

    /// Records the poses at the sample times inside one constant-speed piece that starts
    /// at `from` and lasts `dt` seconds.
    pub(crate) fn sample_piece(&mut self, from: &Pose, speeds: [f64; 2], axle: f64, dt: f64) {
        let start = self.move_time;
        let end = start + dt;
        let mut k = (start / SAMPLE_SECONDS).floor() + 1.0;
        while k * SAMPLE_SECONDS < end - 1e-9 {
            let (_, p) = arc_motion(from, speeds, axle, k * SAMPLE_SECONDS - start);
            self.samples.push(p);
            k += 1.0;
        }
        self.move_time = end;
    }

    /// Closes a move: its end pose and record; `visits` are the reward grid's entry counts.
    pub(crate) fn finish_move(&mut self, mut record: MoveRecord, visits: &[u32]) {
        // The start pose is already the first sample.
        if record.kind != MoveKind::Start {
            self.samples.push(record.pose);
        }
        record.samples_end = self.samples.len() as u32;
        let index = self.moves.len() as u32;
        for (first, &v) in self.first_visit.iter_mut().zip(visits) {
            if first.is_none() && v > 0 {
                *first = Some(index);
            }
        }
        self.moves.push(record);
        self.move_time = 0.0;
    }
}

/// The default of a ξ field missing from an older move log: every sensor trusted.
fn all_true() -> [bool; 3] {
    [true; 3]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_fall_on_the_interval_across_pieces() {
        let mut log = MoveLog::default();
        log.restart(Pose::new(0.0, 0.0, 0.0), 4);
        // 0.1 s then 0.9 s at 0.1 m/s: samples at 0.25, 0.5, 0.75 s (x = 0.025, 0.05, 0.075).
        let speeds = [0.1, 0.1];
        log.sample_piece(&Pose::new(0.0, 0.0, 0.0), speeds, 0.1, 0.1);
        log.sample_piece(&Pose::new(0.01, 0.0, 0.0), speeds, 0.1, 0.9);
        let xs: Vec<f64> = log.samples.iter().map(|p| p.x).collect();
        assert_eq!(xs.len(), 4);
        for (x, want) in xs[1..].iter().zip([0.025, 0.05, 0.075]) {
            assert!((x - want).abs() < 1e-12, "{x} vs {want}");
        }
    }
}
