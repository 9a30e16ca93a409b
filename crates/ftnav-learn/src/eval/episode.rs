//! One evaluated episode's numbers ([`EpisodeRecord`]); a leaf of [`crate::eval`].

use ftnav_sim::detect::SensorDetection;
use ftnav_sim::faults::N_SENSORS;
use ftnav_sim::geom::Pose;
use serde::{Deserialize, Serialize};

/// One evaluated episode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// Seed of the maze.
    pub maze_seed: u64,
    /// Index of the episode within its maze.
    pub index: u32,
    /// Seed of the episode (start pose and noise).
    pub seed: u64,
    /// Start pose.
    pub start: Pose,
    /// Policy steps completed without collision.
    pub steps_survived: u32,
    /// Steps of a full episode.
    pub steps_total: u32,
    /// Whether it ended in a collision.
    pub collided: bool,
    /// Simulated seconds until the end (collision or time limit).
    pub seconds_survived: f64,
    /// Distance travelled, metres.
    pub distance: f64,
    /// Cells of the 8 × 4 reward grid visited.
    pub coverage_cells: u32,
    /// Distinct cells of the fine 80 × 40 coverage map visited (10 cm cells): how much
    /// ground the robot has been over, which circling in place keeps near 10.
    pub map_cells: u32,
    /// Straight-line distance from the start to the final position, metres.
    pub net_displacement: f64,
    /// Sum of rewards.
    pub episode_return: f64,
    /// How the online fault detector did on each sensor (right, front, left).
    #[serde(default)]
    pub detection: [SensorDetection; N_SENSORS],
}
