//! The move log of an episode, for replays: the pose sampled at a fixed interval along
//! every move (exactly, on the move's arcs), and per move the command, what the sensors
//! read, the working mask, the reward and Σλ.
//!
//! Recording is one observer interface, [`Recorder`]: the environment tells the recorder it
//! holds ([`Env::set_recorder`](crate::env::Env::set_recorder)) about the reset, every
//! integration piece and the end of every move. [`Recording`] is the recorder of the
//! workspace (the trajectory's poses, the move log, or both). Off by default; when off, the
//! simulator pays one branch per integration piece and one per move.

use crate::geom::Pose;
use crate::robot::arc_motion;
use crate::sensor::N_SENSORS;
use serde::{Deserialize, Serialize};
use std::any::Any;
use std::fmt::Debug;

/// An observer of an episode's motion, in the spirit of a physics engine's event handler:
/// the environment calls it at the reset, after every constant-speed integration piece and
/// at the end of every move (the reset's first reading included). It only watches: what it
/// does cannot change the episode.
pub trait Recorder: Debug + Send + Sync {
    /// An episode starts at `pose`; the reward grid has `cells` cells.
    fn start(&mut self, pose: Pose, cells: usize);

    /// The robot drove one piece from `from` with wheel `speeds` (m/s, left and right) for
    /// `dt` seconds on an axle of `axle` metres, ending at `to`.
    fn piece(&mut self, from: &Pose, to: &Pose, speeds: [f64; 2], axle: f64, dt: f64);

    /// A move ended with `record`; `visits` are the reward grid's entry counts so far.
    fn finish_move(&mut self, record: MoveRecord, visits: &[u32]);

    /// A boxed copy (environments are cloned with their recorder).
    fn clone_box(&self) -> Box<dyn Recorder>;

    /// The recorder as [`Any`], to read a known recorder back
    /// ([`Env::recording`](crate::env::Env::recording)).
    fn as_any(&self) -> &dyn Any;
}

impl Clone for Box<dyn Recorder> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// The workspace's recorder: the pose at the end of every integration piece (for trajectory
/// figures), the move log (for replays), or both.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recording {
    trace: Option<Vec<Pose>>,
    moves: Option<MoveLog>,
}

impl Recording {
    /// A recording of the poses (`trace`) and of the move log (`moves`), each if asked.
    pub fn new(trace: bool, moves: bool) -> Self {
        Recording {
            trace: trace.then(Vec::new),
            moves: moves.then(MoveLog::default),
        }
    }

    /// The poses of the current episode: the start, then the end of every piece (if
    /// recorded).
    pub fn trace(&self) -> Option<&[Pose]> {
        self.trace.as_deref()
    }

    /// The move log of the current episode (if recorded).
    pub fn moves(&self) -> Option<&MoveLog> {
        self.moves.as_ref()
    }
}

impl Recorder for Recording {
    #[inline]
    fn start(&mut self, pose: Pose, cells: usize) {
        if let Some(t) = &mut self.trace {
            t.clear();
            t.push(pose);
        }
        if let Some(log) = &mut self.moves {
            log.restart(pose, cells);
        }
    }

    #[inline]
    fn piece(&mut self, from: &Pose, to: &Pose, speeds: [f64; 2], axle: f64, dt: f64) {
        if let Some(log) = &mut self.moves {
            log.sample_piece(from, speeds, axle, dt);
        }
        if let Some(t) = &mut self.trace {
            t.push(*to);
        }
    }

    #[inline]
    fn finish_move(&mut self, record: MoveRecord, visits: &[u32]) {
        if let Some(log) = &mut self.moves {
            log.finish_move(record, visits);
        }
    }

    fn clone_box(&self) -> Box<dyn Recorder> {
        Box::new(self.clone())
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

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
    pub readings: [f64; N_SENSORS],
    /// True ranges in metres (right, front, left).
    pub true_ranges: [f64; N_SENSORS],
    /// Working-sensor mask ξ the policy saw (right, front, left).
    pub working: [bool; N_SENSORS],
    /// The online detector's ξ̂ (`true` = trusted).
    #[serde(default = "all_true")]
    pub detected: [bool; N_SENSORS],
    /// The true ξ: `false` where an untrustworthy fault acted.
    #[serde(default = "all_true")]
    pub true_working: [bool; N_SENSORS],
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
    fn restart(&mut self, pose: Pose, cells: usize) {
        self.samples.clear();
        self.samples.push(pose);
        self.moves.clear();
        self.first_visit.clear();
        self.first_visit.resize(cells, None);
        self.move_time = 0.0;
    }

    /// Records the poses at the sample times inside one constant-speed piece that starts
    /// at `from` and lasts `dt` seconds.
    fn sample_piece(&mut self, from: &Pose, speeds: [f64; 2], axle: f64, dt: f64) {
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
    fn finish_move(&mut self, mut record: MoveRecord, visits: &[u32]) {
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
fn all_true() -> [bool; N_SENSORS] {
    [true; N_SENSORS]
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
