//! [`ReplayData`], the model of `replay.json`, and building it from evaluation results.

use super::codec::encode_episode;
use super::error::ReplayError;
use ftnav_learn::eval::{EvalWorld, ScenarioResult};
use ftnav_sim::env::SimConfig;
use ftnav_sim::record::SAMPLE_SECONDS;
use ftnav_sim::sensor::{N_SENSORS, SENSOR_OFFSETS};
use ftnav_sim::World;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` field of a replay file.
pub const FORMAT: &str = "ftnav-replay";
/// The version of the replay file this build writes and reads.
pub const VERSION: u32 = 1;
/// File name of the replays in an `eval` or `reproduce` output folder.
pub const FILE_NAME: &str = "replay.json";

/// The robot's geometry as the viewer draws it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayRobot {
    /// Footprint radius, metres.
    pub radius: f64,
    /// Distance of the sensors' apexes from the centre, metres.
    pub sensor_mount: f64,
    /// Half the opening angle of a cone, radians.
    pub half_angle: f64,
    /// Maximum range, metres.
    pub max_range: f64,
    /// Bearing of each sensor from the heading (right, front, left), radians.
    pub bearings: [f64; N_SENSORS],
}

/// A world episodes run in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayWorld {
    /// Shown in the viewer.
    pub name: String,
    /// `[min x, min y, max x, max y]`, metres.
    pub bounds: [f64; 4],
    /// Walls as `[x1, y1, x2, y2]`, metres.
    pub walls: Vec<[f64; 4]>,
    /// Columns and rows of the reward grid λ.
    pub grid: [u32; 2],
}

/// One recorded episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayEpisode {
    /// Index of the episode in its maze.
    pub index: u32,
    /// Seed of the maze it ran in.
    pub maze_seed: u64,
    /// Whether it ended in a collision.
    pub collided: bool,
    /// Moves recorded, the start included.
    pub moves: u32,
    /// The episode's columns: see [`encode_episode`].
    pub data: String,
}

/// The recorded episodes of one (policy, fault scenario).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayGroup {
    /// The policy.
    pub policy: String,
    /// The fault scenario's name.
    pub fault: String,
    /// Index into [`ReplayData::worlds`].
    pub world: usize,
    /// Seconds of one policy step.
    pub step_seconds: f64,
    /// The episodes.
    pub episodes: Vec<ReplayEpisode>,
}

/// The replay file: worlds, robot and recorded episodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayData {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// Seconds between recorded poses within a move.
    pub sample_seconds: f64,
    /// The robot.
    pub robot: ReplayRobot,
    /// The worlds.
    pub worlds: Vec<ReplayWorld>,
    /// The episodes, per (policy, scenario).
    pub groups: Vec<ReplayGroup>,
}

impl ReplayData {
    /// An empty replay file for robots of `sim`.
    pub fn new(sim: &SimConfig) -> Self {
        ReplayData {
            format: FORMAT.into(),
            version: VERSION,
            sample_seconds: SAMPLE_SECONDS,
            robot: ReplayRobot {
                radius: sim.robot.radius,
                sensor_mount: (sim.robot.radius - sim.sensors.mount_inset).max(0.0),
                half_angle: sim.sensors.half_angle(),
                max_range: sim.sensors.max_range,
                bearings: SENSOR_OFFSETS,
            },
            worlds: Vec::new(),
            groups: Vec::new(),
        }
    }

    /// Adds a world and returns its index.
    pub fn add_world(&mut self, name: &str, world: &World, sim: &SimConfig) -> usize {
        let b = world.bounds();
        self.worlds.push(ReplayWorld {
            name: name.into(),
            bounds: [b.min.x, b.min.y, b.max.x, b.max.y],
            walls: world
                .segments()
                .iter()
                .map(|s| [s.a.x, s.a.y, s.b.x, s.b.y])
                .collect(),
            grid: [sim.reward.grid_cols as u32, sim.reward.grid_rows as u32],
        });
        self.worlds.len() - 1
    }

    /// Adds the recorded episodes of `results` (those with a move log), all in `world`.
    pub fn add_results<'a>(
        &mut self,
        world: usize,
        results: impl IntoIterator<Item = &'a ScenarioResult>,
    ) {
        for r in results {
            let episodes: Vec<ReplayEpisode> = r
                .trajectories
                .iter()
                .zip(&r.move_logs)
                .map(|(t, log)| ReplayEpisode {
                    index: t.index,
                    maze_seed: t.maze_seed,
                    collided: t.collided,
                    moves: log.moves.len() as u32,
                    data: encode_episode(log),
                })
                .collect();
            if episodes.is_empty() {
                continue;
            }
            self.groups.push(ReplayGroup {
                policy: r.policy.clone(),
                fault: r.scenario.name.clone(),
                world,
                step_seconds: r.step_seconds,
                episodes,
            });
        }
    }

    /// The replays of test-maze results: one world, every group.
    pub fn from_results<'a>(
        sim: &SimConfig,
        maze: &EvalWorld,
        results: impl IntoIterator<Item = &'a ScenarioResult>,
    ) -> Self {
        let mut data = ReplayData::new(sim);
        let w = data.add_world(&format!("test maze (seed {})", maze.seed), &maze.world, sim);
        data.add_results(w, results);
        data
    }

    /// The replays of a reproduction's test-maze evaluation.
    pub fn from_reproduction(run: &crate::reproduction::Reproduction) -> Self {
        Self::from_results(
            &run.data.sim,
            &run.test_world,
            run.test.0.iter().map(|m| &m.raw),
        )
    }

    /// Number of recorded episodes.
    pub fn episode_count(&self) -> usize {
        self.groups.iter().map(|g| g.episodes.len()).sum()
    }

    /// The most episodes any (policy, fault) group holds.
    pub fn max_episodes_per_group(&self) -> usize {
        self.groups
            .iter()
            .map(|g| g.episodes.len())
            .max()
            .unwrap_or(0)
    }

    /// Reads and checks a replay file.
    pub fn read(path: &Path) -> Result<Self, ReplayError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ReplayError::Read {
            path: shown.clone(),
            message: e.to_string(),
        })?;
        let format = |message: String| ReplayError::Format {
            path: shown.clone(),
            message,
        };
        let data: ReplayData =
            serde_json::from_str(&text).map_err(|e| format(format!("not a replay file: {e}")))?;
        if data.format != FORMAT || data.version != VERSION {
            return Err(format(format!(
                "format {} version {}, expected {FORMAT} version {VERSION}",
                data.format, data.version
            )));
        }
        if let Some(g) = data.groups.iter().find(|g| g.world >= data.worlds.len()) {
            return Err(format(format!(
                "group {} / {} names world {}, the file has {}",
                g.policy,
                g.fault,
                g.world,
                data.worlds.len()
            )));
        }
        Ok(data)
    }

    /// The file's text (JSON).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("replay data serialises")
    }
}
