//! Steps a batch of environments with uniform random wheel commands, a fresh maze at
//! every reset (the Python vector env's random-action workload without the interpreter),
//! and prints the steps per second and a checksum of everything the steps returned: the
//! checksum must not change when the simulator is made faster.
//!
//! `cargo run --release --example random_steps -p ftnav-sim -- [ENVS] [STEPS] [plain]`

use ftnav_sim::env::{Env, ResetOptions, SimConfig};
use ftnav_sim::robot::WheelCommand;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let envs: usize = args.next().map_or(Ok(256), |a| a.parse())?;
    let steps: u64 = args.next().map_or(Ok(200_000), |a| a.parse())?;
    // `plain` steps without prefetching the next environment (to measure what it saves).
    let prefetch = args.next().as_deref() != Some("plain");
    let proto = Env::new(SimConfig::default())?;
    let mut batch: Vec<Env> = (0..envs).map(|_| proto.clone()).collect();
    let mut episode = 0u64;
    for env in &mut batch {
        env.reset_with(&ResetOptions::from_seed(episode))?;
        episode += 1;
    }
    // xorshift64*: uniform commands in [−50, 50].
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut command = || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 33) as i64 % 101 - 50
    };
    let mut checksum = 0u64;
    let mut mix = |bits: u64| checksum = (checksum ^ bits).wrapping_mul(0x0100_0000_01B3);
    let t = Instant::now();
    let mut done_steps = 0u64;
    'outer: loop {
        for i in 0..batch.len() {
            // The next environment's state, loaded while this one steps.
            if prefetch {
                batch[(i + 1) % batch.len()].prefetch();
            }
            let env = &mut batch[i];
            let s = env.step(WheelCommand::new(command() as i32, command() as i32));
            for r in s.observation.ranges {
                mix(r.to_bits());
            }
            mix(s.reward.to_bits());
            if s.done() {
                let p = env.state().pose;
                mix(p.x.to_bits()
                    ^ p.y.to_bits().rotate_left(1)
                    ^ p.theta.to_bits().rotate_left(2));
                env.reset_with(&ResetOptions::from_seed(episode))?;
                episode += 1;
            }
            done_steps += 1;
            if done_steps == steps {
                break 'outer;
            }
        }
    }
    let secs = t.elapsed().as_secs_f64();
    println!(
        "{envs} envs, {done_steps} steps, {episode} episodes: {:.0} steps/s, checksum {checksum:016x}",
        done_steps as f64 / secs
    );
    Ok(())
}
