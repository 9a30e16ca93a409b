//! Builds the paper's test maze, starts an episode and steps the environment with a
//! small wall-avoiding rule, printing what the robot senses.
//!
//! `cargo run --example step_env -p ftnav-sim`

use ftnav_sim::env::{Env, ResetOptions, SimConfig};
use ftnav_sim::robot::WheelCommand;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sim = SimConfig::default();
    let maze = sim.world.build(&sim.maze, 2019)?;
    println!("test maze: {} wall segments", maze.segments().len());
    let mut env = Env::new(sim)?;
    let mut obs = env.reset_with(&ResetOptions {
        maze_seed: Some(2019),
        ..ResetOptions::from_seed(1)
    })?;
    for step in 0..60 {
        // Turn on the spot when the front reading is short, else drive ahead.
        let cmd = if obs.ranges[1] < 0.5 {
            WheelCommand::new(20, -20)
        } else {
            WheelCommand::new(40, 40)
        };
        let s = env.step(cmd);
        obs = s.observation;
        let done = s.done();
        let p = env.state().pose;
        println!(
            "step {step:2}: ranges {:.2?} m, at ({:.2}, {:.2}), reward {:.1}",
            obs.ranges, p.x, p.y, s.reward
        );
        if done {
            break;
        }
    }
    let summary = env.summary(0.0);
    println!(
        "{} steps, collided: {}, {:.2} m travelled",
        summary.steps_survived, summary.collided, summary.distance
    );
    Ok(())
}
