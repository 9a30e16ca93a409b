//! A hand-written controller in the fault-tolerant policy's action interface that explores
//! with the front sensor dead, by *active perception*: it turns so that a side sensor looks
//! where it is about to drive.
//!
//! Every 7 s policy step it makes the fault-tolerant policy's three 1 s perception moves and
//! one 4 s movement action from [`MOVEMENT_ACTIONS`]. On even steps it turns left, back, and
//! right again (≈ 48° each at full speed), so that the first reading's right sensor looked
//! along the heading it ends with; odd steps mirror that with the left sensor. If the range
//! seen there is clear it drives forward, otherwise it turns away. The heading zig-zags,
//! so the robot makes progress instead of spiralling.
//!
//! It answers one question about the learned fault-tolerant policy: whether exploring with
//! the front dead is possible at all through the perception/movement interface (it is), so
//! a learned policy that does not is limited by the search, not by the architecture.
//!
//! ```sh
//! cargo run --release -p ftnav-learn --example active_scanning
//! ```

use ftnav_learn::eval::{evaluate, EvalProtocol, EvalWorld};
use ftnav_learn::policy::fault_tolerant::{
    MOVEMENT_ACTIONS, MOVE_SECONDS, PERCEPTION_SECONDS, READINGS,
};
use ftnav_learn::policy::Policy;
use ftnav_sim::env::{Env, Observation, SimConfig, Step};
use ftnav_sim::faults::FaultScenario;
use ftnav_sim::robot::WheelCommand;
use std::sync::Arc;

/// Index of the right and left sensor in an observation's ranges.
const RIGHT: usize = 0;
const LEFT: usize = 2;
/// Wheel speed of the scanning turns, motor units.
const TURN: i32 = 50;
/// Range, metres, above which the scanned direction counts as clear.
const CLEAR_M: f64 = 0.3;
/// The fastest forward movement action, (30, 30).
const FORWARD: usize = 2;

#[derive(Clone, Default)]
struct ActiveScanner {
    scan_left: bool,
}

impl Policy for ActiveScanner {
    fn name(&self) -> &str {
        "active-scanner"
    }
    fn step_seconds(&self) -> f64 {
        READINGS as f64 * PERCEPTION_SECONDS + MOVE_SECONDS
    }
    fn steps_per_episode(&self) -> u32 {
        60
    }
    fn reset(&mut self) {
        self.scan_left = false;
    }
    fn act(&mut self, _observation: &Observation) -> WheelCommand {
        WheelCommand::new(0, 0)
    }
    fn run_step(&mut self, env: &mut Env, _observation: &Observation) -> Step {
        let left = WheelCommand::new(-TURN, TURN);
        let right = WheelCommand::new(TURN, -TURN);
        let (moves, sensor, away) = if self.scan_left {
            ([right, left, left], LEFT, WheelCommand::new(10, -10))
        } else {
            ([left, right, right], RIGHT, WheelCommand::new(-10, 10))
        };
        let mut first = None;
        for cmd in moves {
            let step = env.perceive(cmd, PERCEPTION_SECONDS);
            if step.done() {
                return step;
            }
            first.get_or_insert(step.observation);
        }
        let first = first.expect("three perception moves");
        let max_range = env.config().sensors.max_range;
        let clear = first.working[sensor] && first.ranges[sensor] * max_range > CLEAR_M;
        self.scan_left = !self.scan_left;
        let (l, r) = MOVEMENT_ACTIONS[FORWARD];
        let cmd = if clear { WheelCommand::new(l, r) } else { away };
        env.step_for(cmd, MOVE_SECONDS)
    }
    fn clone_box(&self) -> Box<dyn Policy> {
        Box::new(ActiveScanner::default())
    }
}

fn main() {
    let sim = SimConfig::default();
    // The held-out mazes of `ftnav reproduce`.
    let worlds: Vec<EvalWorld> = (2020..2030)
        .map(|seed| EvalWorld {
            seed,
            world: Arc::new(sim.world.build(&sim.maze, seed).expect("maze")),
        })
        .collect();
    let protocol = EvalProtocol {
        trajectories: 0,
        ..EvalProtocol::default()
    };
    println!("active scanner on 10 held-out mazes, 100 episodes each");
    for name in ["front", "none", "front+left", "front+right"] {
        let scenario = FaultScenario::parse(name).expect("scenario");
        let result = evaluate(
            &ActiveScanner::default(),
            &scenario,
            &sim,
            &protocol,
            &worlds,
            &|| {},
        )
        .expect("evaluation");
        let n = result.episodes.len() as f64;
        let survived = result.episodes.iter().filter(|e| !e.collided).count() as f64;
        let cells: f64 = result
            .episodes
            .iter()
            .map(|e| f64::from(e.coverage_cells))
            .sum();
        println!(
            "{name:>12}: survival {:5.1} %, coverage {:.2} cells",
            100.0 * survived / n,
            cells / n
        );
    }
}
