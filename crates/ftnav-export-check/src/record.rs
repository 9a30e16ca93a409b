//! Recording the observations of real evaluation episodes, with the Rust policy's decision
//! (and its distance from a boundary) at every call.

use crate::ffi::CObservation;
use crate::reference::{Decision, FaultTolerantReference, SimpleReference};
use ftnav_learn::policy::fault_tolerant::{
    start_step, FaultTolerantPolicy, MOVE_SECONDS, PERCEPTION_SECONDS, READINGS,
};
use ftnav_learn::policy::file::{Architecture, PolicyFile};
use ftnav_learn::policy::simple::SimplePolicy;
use ftnav_learn::policy::Policy;
use ftnav_sim::env::{Env, Observation, ResetOptions, SimConfig, Step};
use ftnav_sim::faults::FaultScenario;
use ftnav_sim::rng::derive_seed;
use ftnav_sim::robot::WheelCommand;
use ftnav_sim::sensor::N_SENSORS;
use std::sync::Arc;

/// The evaluation protocol's defaults: the fixed test maze and the master seed.
pub const TEST_MAZE_SEED: u64 = 2019;
/// Master seed of the recorded episodes (as `ftnav eval`'s default).
pub const EVAL_SEED: u64 = 1;

/// One call of the policy: what it was given and what the Rust policy decided.
#[derive(Clone, Copy, Debug)]
pub struct Call {
    /// The observation as the C receives it (metres, f32).
    pub obs: CObservation,
    /// The Rust policy's decision.
    pub rust: Decision,
}

/// The calls of one episode.
#[derive(Clone, Debug)]
pub struct Episode {
    /// The fault scenario.
    pub scenario: String,
    /// Every call in order, from the reset.
    pub calls: Vec<Call>,
}

/// The observation as the C API takes it.
pub fn c_observation(obs: &Observation, max_range: f64) -> CObservation {
    CObservation {
        ranges_m: obs.ranges.map(|o| (o * max_range) as f32),
        working: obs.working.map(u8::from),
        encoders: obs.encoders.map(|e| e as f32),
        compass: obs.compass as f32,
    }
}

/// An environment on the test maze for `policy`.
pub fn test_env(policy: &dyn Policy) -> Env {
    env_in_test_maze(ftnav_learn::eval::config_for(policy, &SimConfig::default()))
}

/// An environment of `sim` in the test maze.
fn env_in_test_maze(sim: SimConfig) -> Env {
    let world = sim
        .world
        .build(&sim.maze, TEST_MAZE_SEED)
        .expect("the test maze builds");
    let mut env = Env::new(sim).expect("the default configuration is valid");
    env.set_world(Arc::new(world));
    env
}

/// Reset options of episode `index` (the evaluation protocol's seeds).
pub fn reset_options(index: u32, scenario: &FaultScenario) -> ResetOptions {
    ResetOptions {
        seed: derive_seed(EVAL_SEED, &[TEST_MAZE_SEED, u64::from(index)]),
        maze_seed: None,
        start: None,
        faults: scenario.spec.clone(),
    }
}

fn command(d: &Decision) -> WheelCommand {
    WheelCommand::new(d.command.0, d.command.1)
}

/// Runs the evaluation episodes `episodes` (indices) of `file`'s policy under `scenario`
/// and records every call. Panics if the reference ever disagrees with the Rust policy.
pub fn record(
    file: &PolicyFile,
    scenario: &FaultScenario,
    episodes: std::ops::Range<u32>,
) -> Vec<Episode> {
    let policy = file.policy();
    let mut env = test_env(&*policy);
    let max_range = env.config().sensors.max_range;
    episodes
        .map(|i| {
            let obs = env
                .reset_with(&reset_options(i, scenario))
                .expect("a start pose exists");
            let calls = match file.architecture {
                Architecture::Simple => record_simple(file, &mut env, obs, max_range),
                Architecture::FaultTolerant => {
                    record_fault_tolerant(file, &mut env, obs, max_range)
                }
            };
            Episode {
                scenario: scenario.to_string(),
                calls,
            }
        })
        .collect()
}

fn record_simple(
    file: &PolicyFile,
    env: &mut Env,
    mut obs: Observation,
    max_range: f64,
) -> Vec<Call> {
    let mut policy = SimplePolicy::new(file.weights.clone().into());
    let mut reference = SimpleReference::new(&file.weights);
    let mut calls = Vec::new();
    loop {
        let rust = reference.decide(&obs);
        assert_eq!(
            command(&rust),
            policy.act(&obs),
            "reference = simple policy"
        );
        calls.push(Call {
            obs: c_observation(&obs, max_range),
            rust,
        });
        let s = env.step_for(command(&rust), policy.step_seconds());
        if s.done() {
            return calls;
        }
        obs = s.observation;
    }
}

fn record_fault_tolerant(
    file: &PolicyFile,
    env: &mut Env,
    mut obs: Observation,
    max_range: f64,
) -> Vec<Call> {
    let mut policy = FaultTolerantPolicy::new(file.weights.clone().into());
    let mut reference = FaultTolerantReference::new(&file.weights);
    let mut calls = Vec::new();
    let push =
        |calls: &mut Vec<Call>, obs: &Observation, reference: &mut FaultTolerantReference| {
            let rust = reference.decide(obs);
            calls.push(Call {
                obs: c_observation(obs, max_range),
                rust,
            });
            rust
        };
    loop {
        // The policy's own run_step, one move at a time: the self-test first when due.
        obs = match start_step(env, &obs) {
            Ok(o) => o,
            Err(_) => return calls,
        };
        let commands = policy.perception_commands();
        let mut readings = [Observation::default(); READINGS];
        let mut ended: Option<Step> = None;
        for (k, cmd) in commands.into_iter().enumerate() {
            let d = push(&mut calls, &obs, &mut reference);
            assert!(d.perceive);
            assert_eq!(command(&d), cmd, "reference = fault-tolerant perception");
            let s = env.perceive(cmd, PERCEPTION_SECONDS);
            if s.done() {
                ended = Some(s);
                break;
            }
            obs = s.observation;
            readings[k] = obs;
        }
        if ended.is_some() {
            return calls;
        }
        policy.fuse(&readings);
        let cmd = policy.movement_command();
        let d = push(&mut calls, &obs, &mut reference);
        assert!(!d.perceive);
        assert_eq!(command(&d), cmd, "reference = fault-tolerant movement");
        let s = env.step_for(cmd, MOVE_SECONDS);
        if s.done() {
            return calls;
        }
        obs = s.observation;
    }
}

/// The default simulator in the test maze (ξ detected: the detector, the self-test and
/// the wheel trim run), for the recordings of the detector's and the trim's inputs.
fn default_test_env() -> Env {
    env_in_test_maze(SimConfig::default())
}

/// Reset options of episode `episode` of built-in scenario `name` (number `n` of its list).
fn recording_options(name: &str, n: usize, episode: u32) -> ResetOptions {
    ResetOptions {
        faults: FaultScenario::parse(name)
            .expect("built-in scenarios parse")
            .spec,
        ..ResetOptions::from_seed(derive_seed(EVAL_SEED, &[n as u64, u64::from(episode)]))
    }
}

/// One reading as the online fault detector takes it, and the ξ̂ the simulator's detector
/// gave at that reading.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DetectorCall {
    /// Forget everything before this reading (the first reading of an episode).
    pub reset: bool,
    /// The readings, whole millimetres (right, front, left).
    pub readings_mm: [u32; N_SENSORS],
    /// The command held since the previous reading (left, right).
    pub command: [i32; 2],
    /// How long it was held, milliseconds.
    pub held_ms: u32,
    /// The compass heading, milliradians.
    pub heading_mrad: i32,
    /// A self-test's turn back: after the update, compare this reading with the two
    /// before it (`FaultDetector::cross_check`).
    pub cross_check: bool,
    /// The simulator's ξ̂ after this reading (`true` = trusted).
    pub trusted: [bool; N_SENSORS],
}

impl DetectorCall {
    /// The reading as a self-test snapshot.
    pub fn snapshot(&self) -> ftnav_sim::detect::Snapshot {
        ftnav_sim::detect::Snapshot {
            readings_mm: self.readings_mm,
            heading_mrad: self.heading_mrad,
        }
    }
}

/// The scenarios of the recorded detector inputs: every way the detector's flags rise and
/// fall (dead, recovering, stuck, frozen from a later step, heavy dropout, bursts, a front
/// and a side reading long for the self-test, none).
pub const DETECTOR_SCENARIOS: [&str; 9] = [
    "none",
    "front",
    "dead:front@10..20",
    "stuck:left=0.5",
    "freeze:right@5",
    "dropout:front=0.5",
    "intermittent:left=0.5+noise:front=0.2",
    "bias:front=0.3@0..12",
    "drift:left=0.03",
];

/// Records the detector's inputs and outputs over `episodes` episodes per scenario of
/// [`DETECTOR_SCENARIOS`] in the test maze, driven by a rule that turns away from a near
/// wall ahead, with moves of 1 s and 4 s, turns on the spot and pauses (no motion), and
/// the self-test whenever it is due.
pub fn detector_calls(episodes: u32) -> Vec<DetectorCall> {
    let mut env = default_test_env();
    let mut calls = Vec::new();
    for (n, name) in DETECTOR_SCENARIOS.iter().enumerate() {
        for e in 0..episodes {
            let opts = recording_options(name, n, e);
            let first = env
                .reset_with(&opts)
                .expect("the test maze has room to start");
            let mut push = |step: &Step, command: [i32; 2], seconds: f64, reset, cross| {
                calls.push(DetectorCall {
                    reset,
                    readings_mm: step.info.readings.map(ftnav_sim::detect::to_mm),
                    command,
                    held_ms: (seconds * 1000.0).round() as u32,
                    heading_mrad: ftnav_sim::detect::to_mrad(step.observation.compass),
                    cross_check: cross,
                    trusted: step.info.detected,
                });
            };
            push(env.last_step(), [0, 0], 0.0, true, false);
            let mut obs = first;
            for k in 0..60u32 {
                if env.self_test_due() {
                    let test = env.config().detection.self_test;
                    let robot = &env.config().robot;
                    let v = test.turn_speed(robot);
                    let times = [test.turn_seconds(robot, 1), test.turn_seconds(robot, 2)];
                    let s = env.self_test();
                    push(&s.turned, [-v, v], times[0], false, false);
                    let Some(back) = s.back else { break };
                    push(&back, [v, -v], times[1], false, true);
                    if back.done() {
                        break;
                    }
                    obs = back.observation;
                }
                let cmd = if k % 7 == 6 {
                    WheelCommand::new(0, 0)
                } else if obs.ranges[1] < 0.12 {
                    WheelCommand::new(15, -15)
                } else {
                    WheelCommand::new(30, 30)
                };
                let seconds = if k % 2 == 0 { 1.0 } else { 4.0 };
                let s: Step = env.step_for(cmd, seconds);
                push(&s, [cmd.left, cmd.right], seconds, false, false);
                if s.done() {
                    break;
                }
                obs = s.observation;
            }
        }
    }
    calls
}

/// One move as the wheel trim takes it: the policy's command, what the simulator's trim
/// sent the motors for it, and the encoders' mean speeds over the move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TrimCall {
    /// Forget everything before this move (the first move of an episode).
    pub reset: bool,
    /// The policy's command (left, right), motor units.
    pub command: [i32; 2],
    /// What the simulator's trim sent the motors.
    pub sent: [i32; 2],
    /// The encoders' mean speeds over the move (left, right).
    pub encoders: [i32; 2],
}

/// The scenarios of the recorded trim inputs: healthy motors, a weak motor on either side
/// from the start, one that weakens later, and one that barely turns (the ×5 cap).
pub const TRIM_SCENARIOS: [&str; 5] = [
    "none",
    "motor:left=0.5",
    "motor:right=0.3",
    "motor:left=0.7@20",
    "motor:right=0.05@random",
];

/// Records the wheel trim's inputs and outputs over `episodes` episodes per scenario of
/// [`TRIM_SCENARIOS`] in the test maze (ξ detected, so the trim runs), driven by a rule that
/// turns away from a near wall ahead, with straight moves at several speeds (the largest
/// trimmed past the motor's range), arcs, turns on the spot, reversing and commands too
/// small to learn from.
pub fn trim_calls(episodes: u32) -> Vec<TrimCall> {
    let mut env = default_test_env();
    env.set_recorder(Some(Box::new(ftnav_sim::record::Recording::new(
        false, true,
    ))));
    const RULE: [(i32, i32, f64); 7] = [
        (30, 30, 4.0),
        (50, 50, 2.0),
        (10, 40, 2.0),
        (20, 20, 4.0),
        (3, 3, 1.0),
        (-25, -25, 1.0),
        (40, 15, 2.0),
    ];
    let mut calls = Vec::new();
    for (n, name) in TRIM_SCENARIOS.iter().enumerate() {
        for e in 0..episodes {
            let opts = recording_options(name, n, e);
            let mut obs = env
                .reset_with(&opts)
                .expect("the test maze has room to start");
            for k in 0..120usize {
                let (left, right, seconds) = if obs.ranges[1] < 0.15 {
                    (-20, 20, 2.0)
                } else {
                    RULE[k % RULE.len()]
                };
                let s: Step = env.step_for(WheelCommand::new(left, right), seconds);
                let sent = env
                    .recording()
                    .and_then(|r| r.moves())
                    .and_then(|m| m.moves.last())
                    .expect("the move log is recorded")
                    .command;
                calls.push(TrimCall {
                    reset: k == 0,
                    command: [left, right],
                    sent,
                    encoders: s.observation.encoders,
                });
                if s.done() {
                    break;
                }
                obs = s.observation;
            }
        }
    }
    calls
}
