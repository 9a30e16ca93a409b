//! [`Env`]: one robot in one world, reset and stepped (its moves, readings and rewards).

use super::error::EnvError;
use super::types::{Info, Observation, ResetOptions, Step};
use crate::collision::{clear_along, first_contact_near, NearWalls, CONTACT_SLOP};
use crate::config::SimConfig;
use crate::coverage::CoverageGrid;
use crate::detect::{to_mm, FaultDetector, SensorDetection, Snapshot, XiMode};
use crate::faults::{FaultSpec, FaultState, N_SENSORS};
use crate::geom::{Aabb, Pose};
use crate::record::{MoveKind, MoveRecord, Recorder, Recording};
use crate::reward::{MoveEnd, Progress, StepTally};
use crate::rng::{derive_seed, SimRng};
use crate::robot::{
    arc_motion, lag_pieces_with, LagTable, MovePlan, RobotState, WheelCommand, WheelTrim,
};
use crate::sensor::SensorRig;
use crate::world::start::sample_start_pose_with;
use crate::world::{QueryScratch, World};
use rand::SeedableRng;
use std::sync::Arc;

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
    pub(super) cfg: Arc<SimConfig>,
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
    pub(super) state: RobotState,
    faults: FaultState,
    detector: FaultDetector,
    streams: Streams,
    pub(super) ep: EpisodeState,
    pub(super) coverage: CoverageGrid,
    map: Option<CoverageGrid>,
    pub(super) last: Step,
    recorder: Option<Box<dyn Recorder>>,
    tally: StepTally,
}

/// The counters of the current episode; `Default` is their value at a reset.
#[derive(Clone, Debug, Default)]
pub(super) struct EpisodeState {
    /// Policy steps taken.
    pub(super) step: u32,
    /// Policy steps completed without collision.
    pub(super) survived: u32,
    /// Simulated seconds.
    pub(super) elapsed: f64,
    /// Distance travelled by the centre, metres.
    pub(super) distance: f64,
    /// Whether the episode is over.
    pub(super) done: bool,
    /// The start pose.
    pub(super) start: Pose,
    /// Signed distance driven along the heading (the mean of the two wheels' travel).
    pub(super) forward_distance: f64,
    /// The farthest the robot has been from its start position (at the end of a move).
    pub(super) farthest: f64,
    /// The normalised readings of the last observation.
    pub(super) last_ranges: [f64; N_SENSORS],
    /// How each sensor's online fault detection went so far.
    pub(super) detection: [SensorDetection; N_SENSORS],
    /// The latest reading as the detector took it (millimetres) and the compass then
    /// (radians): a self-test's first comparison.
    pub(super) last_reading: ([u32; N_SENSORS], f64),
    /// The policy step after which the latest self-test was made.
    pub(super) self_tested_at: Option<u32>,
    /// What the wheel trim has learnt of the motors in this episode.
    pub(super) trim: WheelTrim,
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
            streams: Streams::new(0),
            ep: EpisodeState {
                done: true,
                last_ranges: [1.0; N_SENSORS],
                ..EpisodeState::default()
            },
            coverage,
            map: None,
            last: zero_step,
            recorder: None,
            tally: StepTally::default(),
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

    /// Sets the observer of the following episodes' motion (`None`: nothing is recorded,
    /// the default). The recorder is told about the next reset, every integration piece and
    /// every move's end; [`Recording`] records the poses and the move log.
    pub fn set_recorder(&mut self, recorder: Option<Box<dyn Recorder>>) {
        self.recorder = recorder;
    }

    /// The recorder, if one is set.
    pub fn recorder(&self) -> Option<&dyn Recorder> {
        self.recorder.as_deref()
    }

    /// The recorder as the workspace's [`Recording`], if it is one.
    pub fn recording(&self) -> Option<&Recording> {
        self.recorder()?.as_any().downcast_ref()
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
            forward_distance: self.ep.forward_distance,
            farthest: self.ep.farthest,
        }
    }

    /// The reward coverage grid λ of the current episode.
    pub fn coverage(&self) -> &CoverageGrid {
        &self.coverage
    }

    /// The pose the current episode started from.
    pub fn start_pose(&self) -> Pose {
        self.ep.start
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
        self.faults.working_at(self.ep.step)
    }

    /// The online detector's ξ̂ after the latest reading (`true` = trusted).
    pub fn detected(&self) -> [bool; N_SENSORS] {
        self.detector.trusted()
    }

    /// How each sensor's detection has gone in the current episode.
    pub fn detection(&self) -> &[SensorDetection; N_SENSORS] {
        &self.ep.detection
    }

    /// Policy steps completed in this episode.
    pub fn steps(&self) -> u32 {
        self.ep.step
    }

    /// Hints the CPU to load what this environment's next step reads into cache: its own
    /// state, its world's walls and grid, the walls near the robot and the coverage cells
    /// around it. A batch that steps many environments in turn calls it on the next one
    /// before stepping the current one (docs/DECISIONS.md, "Prefetching the next
    /// environment"). Changes no result.
    #[inline]
    pub fn prefetch(&self) {
        ftnav_prefetch::prefetch(self);
        self.prefetch_heap();
    }

    /// The part of [`Env::prefetch`] beyond the environment's own struct (for a caller that
    /// prefetches a struct holding the environment).
    #[inline]
    pub fn prefetch_heap(&self) {
        self.world.prefetch();
        self.near.prefetch();
        self.coverage.prefetch_current();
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
        self.streams = Streams::new(opts.seed);
        self.ep = EpisodeState {
            start: pose,
            ..EpisodeState::default()
        };
        let bounds = self.world.bounds();
        self.coverage.reset(bounds);
        self.coverage.mark_point(pose.position());
        if let Some(m) = &mut self.map {
            m.reset(bounds);
            m.mark_point(pose.position());
        }
        if let Some(r) = self.recorder.as_deref_mut() {
            r.start(pose, self.coverage.visits().len());
        }
        self.tally = StepTally::begin(self.progress());
        let (observation, info) = self.observe([0, 0], 0.0, [0, 0], false, true, None);
        self.last = Step {
            observation,
            reward: 0.0,
            terminated: false,
            truncated: false,
            info,
        };
        if self.recorder.is_some() {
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
        self.act(cmd, seconds, true, None)
    }

    /// An unrewarded move followed by a reading that does not count as a policy step
    /// (perception moves). A collision ends the episode as in [`Env::step`].
    pub fn perceive(&mut self, cmd: WheelCommand, seconds: f64) -> Step {
        self.act(cmd, seconds, false, None)
    }

    /// A move (clamped to the motor range) and the reading after it; a policy step also
    /// counts and is scored.
    /// `self_test`: the self-test's earlier readings, for the detector to compare with this
    /// move's ([`Env::self_test`]).
    pub(super) fn act(
        &mut self,
        cmd: WheelCommand,
        seconds: f64,
        policy_step: bool,
        self_test: Option<(Snapshot, Snapshot)>,
    ) -> Step {
        if self.ep.done {
            return self.last;
        }
        let cmd = cmd.clamped(self.cfg.robot.max_command);
        let elapsed_before = self.ep.elapsed;
        // The reward counts the policy's command; the motors, the detector and the record
        // get the one the wheel trim sends (the same while it is off).
        let trim = self.cfg.robot.wheel_trim;
        let trim_on = trim.is_on(self.cfg.detection.xi == XiMode::Detected);
        let [left, right] = self.ep.trim.send(
            &trim,
            trim_on,
            [cmd.left, cmd.right],
            self.cfg.robot.max_command,
        );
        let sent = WheelCommand::new(left, right);
        let moved = self.advance(sent, seconds);
        if trim_on {
            self.ep
                .trim
                .learn(&trim, [sent.left, sent.right], moved.encoders);
        }
        self.tally.add(cmd, seconds);
        if policy_step {
            self.ep.step += 1;
        }
        let end = match (moved.collided, policy_step) {
            (true, _) => MoveEnd::Collision,
            (false, true) => MoveEnd::PolicyStep,
            (false, false) => MoveEnd::Perception,
        };
        let at_end = self.progress();
        let reward = self.cfg.reward.move_reward(end, cmd, &self.tally, at_end);
        if end == MoveEnd::PolicyStep {
            self.ep.survived += 1;
            self.tally = StepTally::begin(at_end);
        }
        let (observation, info) = self.observe(
            [sent.left, sent.right],
            seconds,
            moved.encoders,
            moved.collided,
            false,
            self_test,
        );
        let truncated =
            policy_step && !moved.collided && self.ep.step >= self.cfg.episode.max_steps;
        self.ep.done = moved.collided || truncated;
        self.last = Step {
            observation,
            reward,
            terminated: moved.collided,
            truncated,
            info,
        };
        if self.recorder.is_some() {
            let kind = if policy_step {
                MoveKind::PolicyStep
            } else {
                MoveKind::Perception
            };
            let moved_seconds = self.ep.elapsed - elapsed_before;
            self.record_move(kind, [sent.left, sent.right], moved_seconds);
        }
        self.last
    }

    /// Tells the recorder about the last step.
    fn record_move(&mut self, kind: MoveKind, command: [i32; 2], seconds: f64) {
        let Some(recorder) = self.recorder.as_deref_mut() else {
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
        recorder.finish_move(record, self.coverage.visits());
    }

    /// Moves the robot for `seconds` with `cmd`. Updates the pose, wheel speeds, distance
    /// and coverage; returns whether it collided and what the encoders measured.
    fn advance(&mut self, cmd: WheelCommand, seconds: f64) -> Moved {
        let gains = self.faults.motor_gains_at(self.ep.step);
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
        let mut recorder = self.recorder.as_deref_mut();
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
                if let Some(r) = recorder.as_deref_mut() {
                    r.piece(&pose, &end, piece.speeds, robot.axle_track, dt);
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
                !collided
            },
        );
        if !collided {
            pose.theta = crate::geom::wrap_angle(pose.theta + plan.final_rotation);
        }
        self.state.pose = pose;
        self.state.wheel_speeds = if collided { [0.0, 0.0] } else { end_speeds };
        self.ep.distance += distance;
        self.ep.forward_distance += 0.5 * (wheel_dist[0] + wheel_dist[1]);
        self.ep.farthest = self
            .ep
            .farthest
            .max((pose.position() - self.ep.start.position()).norm());
        self.ep.elapsed += moved_time;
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
    /// `held_seconds`: the faults act on the readings, the detector takes them (and compares
    /// them with a self-test's earlier ones when given), the detection counters advance,
    /// and the readings of the sensors not trusted (by the truth or by ξ̂, as configured)
    /// reach the policy as the maximum range.
    fn observe(
        &mut self,
        command: [i32; 2],
        held_seconds: f64,
        encoders: [i32; 2],
        collided: bool,
        first: bool,
        self_test: Option<(Snapshot, Snapshot)>,
    ) -> (Observation, Info) {
        let sensors = &self.cfg.sensors;
        let max = sensors.max_range;
        let pose = self.state.pose;
        let step = self.ep.step;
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
        let compass = self
            .cfg
            .robot
            .compass
            .read(pose.theta, &mut self.streams.compass);
        let held_ms = (held_seconds * 1000.0)
            .round()
            .clamp(0.0, f64::from(u32::MAX)) as u32;
        let readings_mm = readings.map(to_mm);
        let mut detected = self.detector.update(readings_mm, command, held_ms);
        self.ep.last_reading = (readings_mm, compass);
        if let Some((before, turned)) = self_test {
            detected = self
                .detector
                .cross_check(before, turned, self.ep.last_snapshot());
        }
        let true_working = self.faults.working_at(step);
        for (i, d) in self.ep.detection.iter_mut().enumerate() {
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
                deltas[i] = ranges[i] - self.ep.last_ranges[i];
            }
        }
        self.ep.last_ranges = ranges;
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
            elapsed: self.ep.elapsed,
            distance: self.ep.distance,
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
