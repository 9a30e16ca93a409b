//! The task environment in the Gymnasium shape: `reset(seed)` and `step(action)`.
//!
//! - **Action**: a [`WheelCommand`] in integer motor units, held for one policy step
//!   ([`EpisodeConfig::step_seconds`], 4 s by default).
//! - **Observation**: the three ultrasonic readings normalised to [0, 1] (range / max range,
//!   after noise and faults), their change since the previous reading, the encoders
//!   (measured wheel speeds of the last move), the compass heading and the working-sensor
//!   mask ξ. Sensor order everywhere: right, front, left (u1, u2, u3).
//! - **Reward** (SPEC §5): rf × Σλ, where rf is 1 iff the command drives forwards within
//!   `v_err` of straight and above `v_min` on both wheels, and Σλ is the number of cells of
//!   the 8 × 4 coverage grid visited so far (along the path); [`RewardConfig::move_reward`]
//!   computes it with the optional shaping terms. A collision earns nothing by default.
//! - **Episode end**: terminated on collision (the footprint touches a wall, tested exactly
//!   along the swept path); truncated after [`EpisodeConfig::max_steps`] policy steps.
//!
//! [`Env::perceive`] makes an unrewarded move followed by a reading that does not count as
//! a policy step — the fault-tolerant policy's perception moves use it, in the same
//! simulator.

use crate::collision::{clear_along, first_contact_near, NearWalls, CONTACT_SLOP};
use crate::config::ConfigError;
pub use crate::config::{EpisodeConfig, SimConfig};
use crate::coverage::CoverageGrid;
use crate::detect::{to_mm, FaultDetector, SensorDetection, XiMode};
use crate::faults::{FaultSpec, FaultState, N_SENSORS};
use crate::geom::Aabb;
use crate::geom::Pose;
use crate::record::{MoveKind, MoveLog, MoveRecord};
pub use crate::reward::{ForwardBasis, RewardConfig};
use crate::reward::{MoveEnd, Progress, StepTally};
use crate::rng::{derive_seed, SimRng};
use crate::robot::{arc_motion, lag_pieces_with, LagTable, MovePlan, RobotState, WheelCommand};
use crate::sensor::SensorRig;
use crate::world::start::{sample_start_pose_with, StartError};
use crate::world::{arena::MapError, QueryScratch, World};
use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use thiserror::Error;

mod episode;

pub use episode::EpisodeSummary;

/// Stream tags of the per-episode random streams (see [`crate::rng`]).
mod tags {
    pub const MAZE: u64 = 1;
    pub const START: u64 = 2;
    pub const MOTION: u64 = 3;
    pub const SENSOR: u64 = 4;
    pub const COMPASS: u64 = 5;
    pub const FAULT: u64 = 6;
    pub const ONSET: u64 = 7;
}

/// Errors of the environment.
#[derive(Debug, Error)]
pub enum EnvError {
    /// The configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The world could not be built.
    #[error(transparent)]
    Map(#[from] MapError),
    /// No collision-free start pose was found.
    #[error(transparent)]
    Start(#[from] StartError),
    /// A given start pose touches a wall.
    #[error("the start pose ({x:.3}, {y:.3}) is in contact with a wall")]
    StartInContact {
        /// x of the pose.
        x: f64,
        /// y of the pose.
        y: f64,
    },
}

/// How to start an episode.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ResetOptions {
    /// Master seed of the episode: start pose, noise and (unless `maze_seed` is set) the maze.
    pub seed: u64,
    /// Seed of the maze; `None` draws a fresh maze from `seed`.
    pub maze_seed: Option<u64>,
    /// Start pose; `None` samples a collision-free pose (or takes the world's fixed start).
    pub start: Option<Pose>,
    /// Faults of the episode.
    pub faults: FaultSpec,
}

impl ResetOptions {
    /// A healthy episode with everything drawn from `seed`.
    pub fn from_seed(seed: u64) -> Self {
        ResetOptions {
            seed,
            maze_seed: None,
            start: None,
            faults: FaultSpec::healthy(),
        }
    }
}

/// What the policy sees.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// Readings normalised to [0, 1] (range / max range): right, front, left.
    pub ranges: [f64; 3],
    /// Change of each normalised reading since the previous reading (0 at the first).
    pub range_deltas: [f64; 3],
    /// Measured mean wheel speeds of the last move (left, right), integer motor units.
    pub encoders: [i32; 2],
    /// Compass heading, radians in (−π, π].
    pub compass: f64,
    /// Working-sensor mask ξ (right, front, left): false for a sensor not to trust — the
    /// simulator's truth or the online detector's ξ̂, as [`crate::detect::XiMode`] says. A
    /// sensor not trusted reads the maximum range (o = 1) here.
    pub working: [bool; 3],
}

/// Diagnostics of a step (not for the policy).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Info {
    /// True pose after the move.
    pub pose: Pose,
    /// Policy steps completed.
    pub step: u32,
    /// Simulated time since the reset, seconds.
    pub elapsed: f64,
    /// Distance travelled by the centre since the reset, metres.
    pub distance: f64,
    /// Cells of the reward grid visited so far (Σλ).
    pub coverage_cells: u32,
    /// Readings in metres after noise and faults (right, front, left).
    pub readings: [f64; 3],
    /// True ranges in metres (right, front, left).
    pub true_ranges: [f64; 3],
    /// The online detector's ξ̂ at this reading (`true` = trusted).
    pub detected: [bool; 3],
    /// The true ξ at this reading: `false` where an untrustworthy fault acts.
    pub true_working: [bool; 3],
    /// Whether this move ended in a collision.
    pub collided: bool,
}

/// The result of a step, in Gymnasium's shape.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// Observation after the move.
    pub observation: Observation,
    /// Reward of the step ([`RewardConfig::move_reward`]): 0 for perception moves, and for
    /// a move that ends in a collision −`collision_penalty` (0 by default).
    pub reward: f64,
    /// The episode ended in a collision.
    pub terminated: bool,
    /// The episode reached its step limit.
    pub truncated: bool,
    /// Diagnostics.
    pub info: Info,
}

impl Step {
    /// Whether the episode is over.
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// The outcome of one move.
#[derive(Clone, Copy, Debug)]
struct Moved {
    collided: bool,
    /// Mean wheel speeds of the move (left, right), integer motor units.
    encoders: [i32; 2],
}

/// Per-episode random streams.
#[derive(Clone, Debug)]
struct Streams {
    motion: SimRng,
    sensor: SimRng,
    compass: SimRng,
    fault: SimRng,
}

impl Streams {
    fn new(seed: u64) -> Self {
        let s = |tag| SimRng::seed_from_u64(derive_seed(seed, &[tag]));
        Streams {
            motion: s(tags::MOTION),
            sensor: s(tags::SENSOR),
            compass: s(tags::COMPASS),
            fault: s(tags::FAULT),
        }
    }
}

/// The task environment: one robot in one world.
///
/// Not `Sync` by design: each thread owns its environments; worlds are shared through
/// [`Arc`] when they are fixed.
#[derive(Clone, Debug)]
pub struct Env {
    /// Shared by the clones of an environment (a batch's environments read one copy).
    cfg: Arc<SimConfig>,
    world: Arc<World>,
    world_seed: Option<u64>,
    pinned: bool,
    fixed_start: Option<Pose>,
    rig: SensorRig,
    scratch: QueryScratch,
    /// The walls near the current move (one broadphase query per move).
    near: NearWalls,
    /// The motor lag's exponentials, kept between moves.
    lag: LagTable,
    state: RobotState,
    faults: FaultState,
    detector: FaultDetector,
    detection: [SensorDetection; N_SENSORS],
    streams: Streams,
    step: u32,
    survived: u32,
    elapsed: f64,
    distance: f64,
    coverage: CoverageGrid,
    map: Option<CoverageGrid>,
    last_ranges: [f64; 3],
    last: Step,
    done: bool,
    trace: Option<Vec<Pose>>,
    moves: Option<Box<MoveLog>>,
    start: Pose,
    tally: StepTally,
    /// Signed distance driven along the heading (the mean of the two wheels' travel).
    forward_distance: f64,
    /// The farthest the robot has been from its start position (at the end of a move).
    farthest: f64,
}

impl Env {
    /// An environment with a validated configuration. The first world is built from seed 0;
    /// call [`Env::reset`] before stepping.
    pub fn new(cfg: SimConfig) -> Result<Self, EnvError> {
        cfg.validate()?;
        let (world, fixed_start) = cfg.world.build_with_start(&cfg.maze, 0)?;
        let world = Arc::new(world);
        let bounds = world.bounds();
        let coverage = CoverageGrid::new(bounds, cfg.reward.grid_cols, cfg.reward.grid_rows);
        let zero_step = Step {
            observation: Observation::default(),
            reward: 0.0,
            terminated: false,
            truncated: false,
            info: Info::default(),
        };
        let mut env = Env {
            world,
            world_seed: Some(0),
            pinned: false,
            fixed_start,
            rig: SensorRig::new(&cfg.sensors, cfg.robot.radius),
            scratch: QueryScratch::new(),
            near: NearWalls::default(),
            lag: LagTable::default(),
            state: RobotState::default(),
            faults: FaultState::default(),
            detector: FaultDetector::new(cfg.detection.detector, cfg.sensors.max_range),
            detection: [SensorDetection::default(); N_SENSORS],
            streams: Streams::new(0),
            step: 0,
            survived: 0,
            elapsed: 0.0,
            distance: 0.0,
            coverage,
            map: None,
            last_ranges: [1.0; 3],
            last: zero_step,
            done: true,
            trace: None,
            moves: None,
            start: Pose::default(),
            tally: StepTally::default(),
            forward_distance: 0.0,
            farthest: 0.0,
            cfg: Arc::new(cfg),
        };
        env.set_record_map(false);
        Ok(env)
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.cfg
    }

    /// The current world.
    pub fn world(&self) -> &Arc<World> {
        &self.world
    }

    /// Uses `world` for all following episodes (whatever the configured world spec and the
    /// reset's maze seed), for example one fixed test maze shared by many environments.
    pub fn set_world(&mut self, world: Arc<World>) {
        self.world = world;
        self.world_seed = None;
        self.pinned = true;
        self.near.clear();
        self.coverage.reset(self.world.bounds());
        if let Some(m) = &mut self.map {
            m.reset(self.world.bounds());
        }
    }

    /// Turns the fine coverage map (for figures) on or off; off by default (training
    /// does not need it), and always on when the reward needs it
    /// ([`RewardConfig::needs_map`]).
    pub fn set_record_map(&mut self, on: bool) {
        let on = on || self.cfg.reward.needs_map();
        if on == self.map.is_some() {
            return;
        }
        self.map = on.then(|| {
            CoverageGrid::new(
                self.world.bounds(),
                self.cfg.reward.map_cols,
                self.cfg.reward.map_rows,
            )
        });
    }

    /// Turns recording of the pose at every integration piece on or off (for trajectory
    /// figures); off by default.
    pub fn set_record_trace(&mut self, on: bool) {
        if on != self.trace.is_some() {
            self.trace = on.then(Vec::new);
        }
    }

    /// Turns the move log (poses every [`crate::record::SAMPLE_SECONDS`], readings,
    /// commands and rewards of every move, for replays) on or off; off by default.
    pub fn set_record_moves(&mut self, on: bool) {
        if on != self.moves.is_some() {
            self.moves = on.then(Box::default);
        }
    }

    /// The move log of the current episode, if recording.
    pub fn moves(&self) -> Option<&MoveLog> {
        self.moves.as_deref()
    }

    /// The fine coverage map of the current episode, if recorded.
    pub fn coverage_map(&self) -> Option<&CoverageGrid> {
        self.map.as_ref()
    }

    /// Distinct cells of the fine coverage map visited in this episode (0 when the map is
    /// not recorded).
    pub fn map_cells(&self) -> u32 {
        self.map.as_ref().map_or(0, CoverageGrid::visited_cells)
    }

    /// Coverage and distance so far.
    fn progress(&self) -> Progress {
        Progress {
            cells: self.coverage.visited_cells(),
            map_cells: self.map_cells(),
            forward_distance: self.forward_distance,
            farthest: self.farthest,
        }
    }

    /// The reward coverage grid λ of the current episode.
    pub fn coverage(&self) -> &CoverageGrid {
        &self.coverage
    }

    /// The recorded poses of the current episode, if recording.
    pub fn trace(&self) -> Option<&[Pose]> {
        self.trace.as_deref()
    }

    /// The pose the current episode started from.
    pub fn start_pose(&self) -> Pose {
        self.start
    }

    /// The robot's true state.
    pub fn state(&self) -> &RobotState {
        &self.state
    }

    /// The faults of the current episode.
    pub fn faults(&self) -> &FaultSpec {
        self.faults.spec()
    }

    /// The true ξ now: `false` for a sensor an untrustworthy fault acts on.
    pub fn true_working(&self) -> [bool; N_SENSORS] {
        self.faults.working_at(self.step)
    }

    /// The online detector's ξ̂ after the latest reading (`true` = trusted).
    pub fn detected(&self) -> [bool; N_SENSORS] {
        self.detector.trusted()
    }

    /// How each sensor's detection has gone in the current episode.
    pub fn detection(&self) -> &[SensorDetection; N_SENSORS] {
        &self.detection
    }

    /// Policy steps completed in this episode.
    pub fn steps(&self) -> u32 {
        self.step
    }

    /// The most recent step (or the reset's observation as a step with reward 0).
    pub fn last_step(&self) -> &Step {
        &self.last
    }

    /// Starts a healthy episode drawn entirely from `seed` (maze, start pose, noise).
    pub fn reset(&mut self, seed: u64) -> Result<Observation, EnvError> {
        self.reset_with(&ResetOptions::from_seed(seed))
    }

    /// Starts an episode.
    pub fn reset_with(&mut self, opts: &ResetOptions) -> Result<Observation, EnvError> {
        if !self.pinned && self.cfg.world.is_maze() {
            let maze_seed = opts
                .maze_seed
                .unwrap_or_else(|| derive_seed(opts.seed, &[tags::MAZE]));
            if self.world_seed != Some(maze_seed) {
                self.world = Arc::new(self.cfg.world.build(&self.cfg.maze, maze_seed)?);
                self.world_seed = Some(maze_seed);
                self.near.clear();
            }
        }
        let clearance = self.cfg.robot.radius + self.cfg.episode.start_margin;
        let pose = match opts.start.or(self.fixed_start) {
            Some(p) => {
                if crate::collision::overlaps(
                    &self.world,
                    p.position(),
                    self.cfg.robot.radius,
                    &mut self.scratch,
                ) {
                    return Err(EnvError::StartInContact { x: p.x, y: p.y });
                }
                p
            }
            None => {
                let mut rng = SimRng::seed_from_u64(derive_seed(opts.seed, &[tags::START]));
                sample_start_pose_with(&self.world, clearance, &mut rng, &mut self.scratch)?
            }
        };
        self.state = RobotState {
            pose,
            wheel_speeds: [0.0, 0.0],
        };
        let mut onset_rng = SimRng::seed_from_u64(derive_seed(opts.seed, &[tags::ONSET]));
        self.faults = FaultState::new(
            opts.faults.clone(),
            self.cfg.episode.max_steps,
            &mut onset_rng,
        );
        self.detector.reset();
        self.detection = [SensorDetection::default(); N_SENSORS];
        self.streams = Streams::new(opts.seed);
        self.step = 0;
        self.survived = 0;
        self.elapsed = 0.0;
        self.distance = 0.0;
        self.done = false;
        let bounds = self.world.bounds();
        self.coverage.reset(bounds);
        self.coverage.mark_point(pose.position());
        if let Some(m) = &mut self.map {
            m.reset(bounds);
            m.mark_point(pose.position());
        }
        if let Some(t) = &mut self.trace {
            t.clear();
            t.push(pose);
        }
        if let Some(log) = self.moves.as_deref_mut() {
            log.restart(pose, self.coverage.visits().len());
        }
        self.start = pose;
        self.forward_distance = 0.0;
        self.farthest = 0.0;
        self.tally = StepTally::begin(self.progress());
        self.last_ranges = [0.0; 3];
        let (observation, info) = self.observe([0, 0], 0.0, [0, 0], false, true);
        self.last = Step {
            observation,
            reward: 0.0,
            terminated: false,
            truncated: false,
            info,
        };
        if self.moves.is_some() {
            self.record_move(MoveKind::Start, [0, 0], 0.0);
        }
        Ok(observation)
    }

    /// One policy step: hold `cmd` (clamped to the motor range) for
    /// [`EpisodeConfig::step_seconds`], then read the sensors and score the step.
    pub fn step(&mut self, cmd: WheelCommand) -> Step {
        let seconds = self.cfg.episode.step_seconds;
        self.step_for(cmd, seconds)
    }

    /// One policy step of a given duration (the policy's own step length).
    pub fn step_for(&mut self, cmd: WheelCommand, seconds: f64) -> Step {
        self.act(cmd, seconds, true)
    }

    /// An unrewarded move followed by a reading that does not count as a policy step
    /// (perception moves). A collision ends the episode as in [`Env::step`].
    pub fn perceive(&mut self, cmd: WheelCommand, seconds: f64) -> Step {
        self.act(cmd, seconds, false)
    }

    /// A move (clamped to the motor range) and the reading after it; a policy step also
    /// counts and is scored.
    fn act(&mut self, cmd: WheelCommand, seconds: f64, policy_step: bool) -> Step {
        if self.done {
            return self.last;
        }
        let cmd = cmd.clamped(self.cfg.robot.max_command);
        let elapsed_before = self.elapsed;
        let moved = self.advance(cmd, seconds);
        self.tally.add(cmd, seconds);
        if policy_step {
            self.step += 1;
        }
        let end = match (moved.collided, policy_step) {
            (true, _) => MoveEnd::Collision,
            (false, true) => MoveEnd::PolicyStep,
            (false, false) => MoveEnd::Perception,
        };
        let at_end = self.progress();
        let reward = self.cfg.reward.move_reward(end, cmd, &self.tally, at_end);
        if end == MoveEnd::PolicyStep {
            self.survived += 1;
            self.tally = StepTally::begin(at_end);
        }
        let (observation, info) = self.observe(
            [cmd.left, cmd.right],
            seconds,
            moved.encoders,
            moved.collided,
            false,
        );
        let truncated = policy_step && !moved.collided && self.step >= self.cfg.episode.max_steps;
        self.done = moved.collided || truncated;
        self.last = Step {
            observation,
            reward,
            terminated: moved.collided,
            truncated,
            info,
        };
        if self.moves.is_some() {
            let kind = if policy_step {
                MoveKind::PolicyStep
            } else {
                MoveKind::Perception
            };
            let moved_seconds = self.elapsed - elapsed_before;
            self.record_move(kind, [cmd.left, cmd.right], moved_seconds);
        }
        self.last
    }

    /// Appends the last step to the move log.
    fn record_move(&mut self, kind: MoveKind, command: [i32; 2], seconds: f64) {
        let Some(log) = self.moves.as_deref_mut() else {
            return;
        };
        let s = &self.last;
        let record = MoveRecord {
            kind,
            command,
            seconds,
            reward: s.reward,
            pose: s.info.pose,
            readings: s.info.readings,
            true_ranges: s.info.true_ranges,
            working: s.observation.working,
            detected: s.info.detected,
            true_working: s.info.true_working,
            coverage_cells: s.info.coverage_cells,
            collided: s.info.collided,
            samples_end: 0,
        };
        log.finish_move(record, self.coverage.visits());
    }

    /// Moves the robot for `seconds` with `cmd`. Updates the pose, wheel speeds, distance
    /// and coverage; returns whether it collided and what the encoders measured.
    fn advance(&mut self, cmd: WheelCommand, seconds: f64) -> Moved {
        let gains = self.faults.motor_gains_at(self.step);
        let robot = &self.cfg.robot;
        let plan = MovePlan::new(robot, cmd, gains, seconds, &mut self.streams.motion);
        let world = &*self.world;
        let scratch = &mut self.scratch;
        // Every wheel speed of the move lies between its start and its target, so the
        // centre stays within `speed · duration` of where it starts.
        let speed = plan
            .target
            .iter()
            .chain(&self.state.wheel_speeds)
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let reach = speed * seconds * (1.0 + 1e-9) + robot.radius + 2.0 * CONTACT_SLOP + 1e-6;
        let at = self.state.pose.position();
        self.near
            .cover(world, &Aabb::new(at, at).inflated(reach), scratch);
        let near = &self.near;
        // Each piece starts within the length of the pieces before it from `at`: while
        // the walls are farther than that, a piece cannot touch them and is not tested.
        let clearance = near.clearance(world, at, reach);
        let mut travelled = 0.0;
        let coverage = &mut self.coverage;
        let map = &mut self.map;
        let trace = &mut self.trace;
        let mut log = self.moves.as_deref_mut();
        let mut pose = self.state.pose;
        let mut collided = false;
        let mut distance = 0.0;
        let mut wheel_dist = [0.0f64; 2];
        let mut moved_time = 0.0;
        let end_speeds = lag_pieces_with(
            &robot.motor,
            robot.axle_track,
            self.state.wheel_speeds,
            &plan,
            &mut self.lag,
            |piece| {
                let (path, end) = arc_motion(&pose, piece.speeds, robot.axle_track, piece.duration);
                travelled += path.length();
                let contact = if clear_along(clearance, travelled, robot.radius) {
                    None
                } else {
                    first_contact_near(world, &path, robot.radius, Some(near), scratch)
                };
                let (path, end, dt) = match contact {
                    Some(t) => {
                        collided = true;
                        let dt = piece.duration * t;
                        let (p, e) = arc_motion(&pose, piece.speeds, robot.axle_track, dt);
                        (p, e, dt)
                    }
                    None => (path, end, piece.duration),
                };
                if let Some(log) = log.as_deref_mut() {
                    log.sample_piece(&pose, piece.speeds, robot.axle_track, dt);
                }
                distance += path.length();
                wheel_dist[0] += piece.speeds[0] * dt;
                wheel_dist[1] += piece.speeds[1] * dt;
                moved_time += dt;
                let (from, to) = (pose.position(), end.position());
                coverage.mark_arc(&path, from, to);
                if let Some(m) = map {
                    m.mark_arc(&path, from, to);
                }
                pose = end;
                if let Some(t) = trace {
                    t.push(pose);
                }
                !collided
            },
        );
        if !collided {
            pose.theta = crate::geom::wrap_angle(pose.theta + plan.final_rotation);
        }
        self.state.pose = pose;
        self.state.wheel_speeds = if collided { [0.0, 0.0] } else { end_speeds };
        self.distance += distance;
        self.forward_distance += 0.5 * (wheel_dist[0] + wheel_dist[1]);
        self.farthest = self
            .farthest
            .max((pose.position() - self.start.position()).norm());
        self.elapsed += moved_time;
        let per_unit = robot.speed_per_unit;
        let enc = |d: f64| {
            if moved_time > 0.0 {
                (d / moved_time / per_unit).round() as i32
            } else {
                0
            }
        };
        Moved {
            collided,
            encoders: [enc(wheel_dist[0]), enc(wheel_dist[1])],
        }
    }

    /// Reads the sensors and compass at the current pose, after `command` was held for
    /// `held_seconds`: the faults act on the readings, the detector takes them, and the
    /// readings of the sensors not trusted (by the truth or by ξ̂, as configured) reach the
    /// policy as the maximum range.
    fn observe(
        &mut self,
        command: [i32; 2],
        held_seconds: f64,
        encoders: [i32; 2],
        collided: bool,
        first: bool,
    ) -> (Observation, Info) {
        let sensors = &self.cfg.sensors;
        let max = sensors.max_range;
        let pose = self.state.pose;
        let step = self.step;
        let truth = self.rig.true_ranges(&self.world, &pose, &mut self.scratch);
        let mut readings = [0.0; N_SENSORS];
        for (i, r) in readings.iter_mut().enumerate() {
            let clean = sensors
                .noise
                .sample(truth[i], max, &mut self.streams.sensor);
            *r = self
                .faults
                .apply(i, step, clean, max, &mut self.streams.fault);
        }
        let held_ms = (held_seconds * 1000.0)
            .round()
            .clamp(0.0, f64::from(u32::MAX)) as u32;
        let detected = self.detector.update(readings.map(to_mm), command, held_ms);
        let true_working = self.faults.working_at(step);
        for (i, d) in self.detection.iter_mut().enumerate() {
            d.readings += 1;
            d.flagged += u32::from(!detected[i]);
            if !true_working[i] {
                d.onset_step.get_or_insert(step);
                if d.flag_delay.is_none() && !detected[i] {
                    d.flag_delay = Some(d.faulty_readings);
                }
                d.faulty_readings += 1;
            }
        }
        let working = match self.cfg.detection.xi {
            XiMode::Oracle => true_working,
            XiMode::Detected => detected,
        };
        let mut ranges = [1.0; N_SENSORS];
        let mut deltas = [0.0; N_SENSORS];
        for i in 0..N_SENSORS {
            if working[i] {
                ranges[i] = readings[i] / max;
            }
            if !first {
                deltas[i] = ranges[i] - self.last_ranges[i];
            }
        }
        self.last_ranges = ranges;
        let compass = self
            .cfg
            .robot
            .compass
            .read(pose.theta, &mut self.streams.compass);
        let observation = Observation {
            ranges,
            range_deltas: deltas,
            encoders,
            compass,
            working,
        };
        let info = Info {
            pose,
            step,
            elapsed: self.elapsed,
            distance: self.distance,
            coverage_cells: self.coverage.visited_cells(),
            readings,
            true_ranges: truth,
            detected,
            true_working,
            collided,
        };
        (observation, info)
    }
}
