//! The paper's evaluation protocol: many episodes of one policy under one fault scenario,
//! in fixed mazes, from random start poses, in parallel and bit-identical for any number of
//! threads.
//!
//! Episode `i` in maze `m` uses the seed `derive_seed(seed, [m, i])` for its start pose and
//! noise, whatever the policy and the fault scenario: every policy and scenario meets the
//! same starts (common random numbers), so comparisons are paired and fair.

mod detection;
mod episode;

pub use detection::{DelayReadings, DetectionSummary, MIN_STEPS_PAST_ONSET};
pub use episode::EpisodeRecord;

use crate::policy::Policy;
use ftnav_sim::coverage::CoverageGrid;
use ftnav_sim::detect::XiMode;
use ftnav_sim::env::{Env, EnvError, ResetOptions, SimConfig};
use ftnav_sim::faults::FaultScenario;
use ftnav_sim::geom::Pose;
use ftnav_sim::record::{MoveLog, Recorder, Recording};
use ftnav_sim::rng::derive_seed;
use ftnav_sim::world::World;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use thiserror::Error;

/// Errors of an evaluation.
#[derive(Debug, Error)]
pub enum EvalError {
    /// The environment failed (bad configuration, no free start pose, ...).
    #[error(transparent)]
    Env(#[from] EnvError),
}

/// The protocol's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalProtocol {
    /// Episodes per maze.
    pub episodes: u32,
    /// Master seed of start poses and noise.
    pub seed: u64,
    /// Episodes whose trajectory is recorded, per scenario (the first ones of the first maze).
    pub trajectories: u32,
    /// Policy steps per episode instead of the policy's own (for example 13 steps of 7 s
    /// for the paper's 90 s arena runs).
    #[serde(default)]
    pub max_steps: Option<u32>,
}

impl Default for EvalProtocol {
    fn default() -> Self {
        EvalProtocol {
            episodes: 100,
            seed: 2019,
            trajectories: 10,
            max_steps: None,
        }
    }
}

/// Most memory an evaluation may be estimated to need ([`EvalProtocol::memory_estimate`]):
/// 2 GiB.
pub const MAX_EVAL_BYTES: u64 = 2 << 30;

/// Bytes an episode costs whatever its length: its record, its row of episodes.csv and its
/// job.
const EPISODE_BYTES: u64 = 400;
/// Bytes of one recorded pose (three numbers and its JSON text).
const POSE_BYTES: u64 = 48 * 3;
/// Most integration pieces of a policy step whose poses a trajectory keeps.
const PIECES_PER_STEP: u64 = 4;
/// Steps of the longest built-in episode (the Braitenberg vehicle's 240 one-second steps).
const MIN_TRAJECTORY_STEPS: u64 = 240;

impl EvalProtocol {
    /// An estimate of the memory (bytes) of evaluating `policies` policies on `scenarios`
    /// scenarios in the first maze and `held_out` held-out ones, from what grows with them:
    /// per episode its record, its row of episodes.csv and its job (about 400 bytes); per
    /// (policy, scenario, maze group) two coverage maps of `sim`'s fine map; and the
    /// recorded trajectories (poses of up to four pieces per step, kept and written as
    /// JSON).
    pub fn memory_estimate(
        &self,
        sim: &SimConfig,
        policies: usize,
        scenarios: usize,
        held_out: u32,
    ) -> u64 {
        let pairs = (policies * scenarios) as u64;
        let groups = pairs * if held_out > 0 { 2 } else { 1 };
        let episodes = pairs * (u64::from(held_out) + 1) * u64::from(self.episodes);
        let map = (sim.reward.map_cols * sim.reward.map_rows) as u64 * 8 * 2;
        let steps =
            u64::from(self.max_steps.unwrap_or(sim.episode.max_steps)).max(MIN_TRAJECTORY_STEPS);
        let trajectories = pairs
            * u64::from(self.trajectories.min(self.episodes))
            * steps
            * PIECES_PER_STEP
            * POSE_BYTES;
        episodes
            .saturating_mul(EPISODE_BYTES)
            .saturating_add(groups.saturating_mul(map))
            .saturating_add(trajectories)
    }

    /// Episodes of the evaluation [`EvalProtocol::memory_estimate`] describes.
    pub fn episode_count(&self, policies: usize, scenarios: usize, held_out: u32) -> u64 {
        (policies * scenarios) as u64 * (u64::from(held_out) + 1) * u64::from(self.episodes)
    }
}

/// A maze the protocol runs in.
#[derive(Clone, Debug)]
pub struct EvalWorld {
    /// The seed it was generated from (or an identifier for non-maze worlds).
    pub seed: u64,
    /// The world.
    pub world: Arc<World>,
}

/// A recorded trajectory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Seed of the maze.
    pub maze_seed: u64,
    /// Index of the episode.
    pub index: u32,
    /// Whether it ended in a collision.
    pub collided: bool,
    /// Poses `[x, y, θ]` at every integration piece, from the start.
    pub poses: Vec<[f64; 3]>,
    /// Poses `[x, y, θ]` at which the policy read its sensors (one per step or perception
    /// move), for drawing the sensor cones.
    pub readings_at: Vec<[f64; 3]>,
}

/// Everything measured for one (policy, scenario).
#[derive(Clone, Debug)]
pub struct ScenarioResult {
    /// The policy's name.
    pub policy: String,
    /// The scenario.
    pub scenario: FaultScenario,
    /// Where the policy's ξ came from.
    pub xi: XiMode,
    /// Steps of a full episode.
    pub steps_per_episode: u32,
    /// Seconds of one step.
    pub step_seconds: f64,
    /// Every episode, in (maze, index) order.
    pub episodes: Vec<EpisodeRecord>,
    /// Entry counts over all episodes on the fine coverage map (of the first maze).
    pub coverage_map: CoverageGrid,
    /// The first recorded trajectories.
    pub trajectories: Vec<Trajectory>,
    /// The move logs of the same episodes as `trajectories`, in the same order (for
    /// replays).
    pub move_logs: Vec<MoveLog>,
}

impl ScenarioResult {
    /// How the online fault detector did (see [`DetectionSummary`]).
    pub fn detection(&self) -> DetectionSummary {
        DetectionSummary::of(&self.scenario.spec, &self.episodes)
    }
}

/// The simulator configuration of an evaluation: episode length and step from the policy.
pub fn config_for(policy: &dyn Policy, base: &SimConfig) -> SimConfig {
    let mut cfg = base.clone();
    cfg.episode.max_steps = policy.steps_per_episode();
    cfg.episode.step_seconds = policy.step_seconds();
    cfg
}

struct Worker {
    env: Env,
    policy: Box<dyn Policy>,
}

struct EpisodeOutput {
    record: EpisodeRecord,
    map: Option<CoverageGrid>,
    trajectory: Option<Trajectory>,
    moves: Option<MoveLog>,
}

/// A pose as `[x, y, θ]`, rounded to 0.1 mm and 0.1 mrad (figures need no more; it keeps
/// trajectory files small).
fn pose3(p: &Pose) -> [f64; 3] {
    let r = |v: f64| (v * 1e4).round() / 1e4;
    [r(p.x), r(p.y), r(p.theta)]
}

fn run_episode(
    w: &mut Worker,
    world: &EvalWorld,
    index: u32,
    protocol: &EvalProtocol,
    scenario: &FaultScenario,
    keep_map: bool,
    record_trajectory: bool,
) -> Result<EpisodeOutput, EnvError> {
    let env = &mut w.env;
    if !Arc::ptr_eq(env.world(), &world.world) {
        env.set_world(world.world.clone());
    }
    // The fine map is kept in every episode (for its distinct-cell count); only the
    // test maze's maps are summed into the coverage figure.
    env.set_record_map(true);
    if record_trajectory != env.recorder().is_some() {
        env.set_recorder(
            record_trajectory.then(|| Box::new(Recording::new(true, true)) as Box<dyn Recorder>),
        );
    }
    let seed = derive_seed(protocol.seed, &[world.seed, u64::from(index)]);
    let opts = ResetOptions {
        seed,
        maze_seed: None,
        start: None,
        faults: scenario.spec.clone(),
    };
    let policy = &mut w.policy;
    policy.reset();
    let mut readings_at = Vec::new();
    let summary = env.run_episode(
        &opts,
        |env, obs| policy.run_step(env, obs),
        |s| {
            if record_trajectory {
                readings_at.push(pose3(&s.info.pose));
            }
        },
    )?;
    let start = env.start_pose();
    if record_trajectory {
        readings_at.insert(0, pose3(&start));
    }
    let steps_total = env.config().episode.max_steps;
    let record = EpisodeRecord {
        maze_seed: world.seed,
        index,
        seed,
        start,
        steps_survived: summary.steps_survived,
        steps_total,
        collided: summary.collided,
        seconds_survived: summary.elapsed,
        distance: summary.distance,
        coverage_cells: summary.coverage_cells,
        map_cells: summary.map_cells,
        net_displacement: summary.net_displacement,
        episode_return: summary.episode_return,
        detection: summary.detection,
    };
    let trajectory = record_trajectory.then(|| Trajectory {
        maze_seed: world.seed,
        index,
        collided: summary.collided,
        poses: env
            .recording()
            .and_then(Recording::trace)
            .unwrap_or(&[])
            .iter()
            .map(pose3)
            .collect(),
        readings_at,
    });
    let moves = if record_trajectory {
        env.recording().and_then(Recording::moves).cloned()
    } else {
        None
    };
    Ok(EpisodeOutput {
        record,
        map: keep_map.then(|| env.coverage_map().cloned()).flatten(),
        trajectory,
        moves,
    })
}

/// Runs the protocol for one policy and scenario over `worlds` (the first is the test
/// maze: its episodes feed the coverage map and the trajectories).
///
/// Runs on the current rayon pool; `progress` is called once per finished episode.
pub fn evaluate(
    policy: &dyn Policy,
    scenario: &FaultScenario,
    sim: &SimConfig,
    protocol: &EvalProtocol,
    worlds: &[EvalWorld],
    progress: &(dyn Fn() + Sync),
) -> Result<ScenarioResult, EvalError> {
    let mut cfg = config_for(policy, sim);
    if let Some(steps) = protocol.max_steps {
        cfg.episode.max_steps = steps;
    }
    let jobs: Vec<(usize, u32)> = (0..worlds.len())
        .flat_map(|m| (0..protocol.episodes).map(move |i| (m, i)))
        .collect();
    let template = Env::new(cfg.clone())?;
    let outputs: Result<Vec<EpisodeOutput>, EnvError> = jobs
        .par_iter()
        .map_init(
            || Worker {
                env: template.clone(),
                policy: policy.clone_box(),
            },
            |w, &(m, i)| {
                let first_maze = m == 0;
                let out = run_episode(
                    w,
                    &worlds[m],
                    i,
                    protocol,
                    scenario,
                    first_maze,
                    first_maze && i < protocol.trajectories,
                );
                progress();
                out
            },
        )
        .collect();
    let outputs = outputs?;
    let first = &worlds[0].world;
    let mut coverage_map =
        CoverageGrid::new(first.bounds(), cfg.reward.map_cols, cfg.reward.map_rows);
    let mut episodes = Vec::with_capacity(outputs.len());
    let mut trajectories = Vec::new();
    let mut move_logs = Vec::new();
    for out in outputs {
        move_logs.extend(out.moves);
        if let Some(m) = &out.map {
            coverage_map.accumulate(m);
        }
        if let Some(t) = out.trajectory {
            trajectories.push(t);
        }
        episodes.push(out.record);
    }
    Ok(ScenarioResult {
        policy: policy.name().to_string(),
        scenario: scenario.clone(),
        xi: cfg.detection.xi,
        steps_per_episode: cfg.episode.max_steps,
        step_seconds: cfg.episode.step_seconds,
        episodes,
        coverage_map,
        trajectories,
        move_logs,
    })
}

/// Runs the whole protocol: every (policy, scenario) pair, in that order, in the test maze
/// `worlds[0]` and, as a separate result, in the held-out mazes `worlds[1..]` (no held-out
/// results when there are none). `on_pair` is called before each pair; `progress` once
/// per finished episode.
pub fn evaluate_all(
    policies: &[Box<dyn Policy>],
    scenarios: &[FaultScenario],
    sim: &SimConfig,
    protocol: &EvalProtocol,
    worlds: &[EvalWorld],
    on_pair: &mut dyn FnMut(&dyn Policy, &FaultScenario),
    progress: &(dyn Fn() + Sync),
) -> Result<(Vec<ScenarioResult>, Vec<ScenarioResult>), EvalError> {
    let mut test = Vec::new();
    let mut held_out = Vec::new();
    for policy in policies {
        for scenario in scenarios {
            on_pair(policy.as_ref(), scenario);
            let run =
                |ws: &[EvalWorld]| evaluate(policy.as_ref(), scenario, sim, protocol, ws, progress);
            test.push(run(&worlds[..1])?);
            if worlds.len() > 1 {
                held_out.push(run(&worlds[1..])?);
            }
        }
    }
    Ok((test, held_out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_memory_estimate_counts_episodes_maps_and_trajectories() {
        let sim = SimConfig::default();
        let protocol = EvalProtocol {
            episodes: 10,
            trajectories: 2,
            ..EvalProtocol::default()
        };
        let map = (sim.reward.map_cols * sim.reward.map_rows) as u64 * 16;
        let steps = u64::from(sim.episode.max_steps).max(240);
        // 2 policies × 3 scenarios, one held-out maze: 120 episodes, 12 map groups.
        assert_eq!(protocol.episode_count(2, 3, 1), 120);
        assert_eq!(
            protocol.memory_estimate(&sim, 2, 3, 1),
            120 * 400 + 12 * map + 6 * 2 * steps * 4 * 144
        );
        let more = EvalProtocol {
            episodes: 1_000_000,
            ..protocol
        };
        assert!(more.memory_estimate(&sim, 2, 3, 1) > MAX_EVAL_BYTES);
    }
}
