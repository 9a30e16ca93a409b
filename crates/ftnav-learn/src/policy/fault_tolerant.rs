//! The modular fault-tolerant policy of SPEC §6: fusion, perception and movement networks.
//!
//! One policy step lasts 7 s:
//!
//! 1. the **perception** network maps the previous fused state (16 values, zeros at the
//!    start of an episode) to three wheel-speed pairs; each is held for 1 s with
//!    [`Env::perceive`] and followed by one reading;
//! 2. the **fusion** network maps the three readings — each (ξ1..3, o1..3, ∇o1..3, sin θ,
//!    cos θ, vl, vr), 13 values, so 39 inputs — to a new 16-value state;
//! 3. the **movement** network maps the state to scores of the 8 discrete actions; the best
//!    is held for 4 s with a rewarded [`Env::step_for`].
//!
//! θ (the compass) enters as sin θ and cos θ, so it has no jump at ±π. Hidden sizes:
//! fusion 39 → 32 → 16 (tanh state), perception 16 → 16 → 6, movement 16 → 16 → 8;
//! 2,590 parameters in all.

use super::interface::Policy;
use super::mlp::{forward, MlpScratch, MlpShape};
use super::simple::{encoder_inputs, to_wheel};
use ftnav_sim::env::{Env, Observation, Step};
use ftnav_sim::robot::WheelCommand;
use std::sync::Arc;

/// Size of the fused state.
pub const STATE: usize = 16;

/// The fault-tolerant policy's name (its architecture's, in results and on the command
/// line).
pub const FAULT_TOLERANT_NAME: &str = "fault-tolerant";
/// Readings per perception phase (p_a).
pub const READINGS: usize = 3;
/// Values per reading given to the fusion network.
pub const READING_VALUES: usize = 13;
/// Reference magnitude of each of the 13 values of a reading, in the order of
/// [`FaultTolerantPolicy::reading_values`]: 1 for ξ, sin θ, cos θ and the wheel speeds, 0.1
/// for a reading, 0.05 for a change of reading (as [`SIMPLE_INPUT_SCALES`](super::simple::SIMPLE_INPUT_SCALES)).
pub const READING_SCALES: [f64; READING_VALUES] = [
    1.0, 1.0, 1.0, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05, 1.0, 1.0, 1.0, 1.0,
];
/// Layer widths of the fusion network.
pub const FUSION_LAYERS: [usize; 3] = [READINGS * READING_VALUES, 32, STATE];
/// Layer widths of the perception network.
pub const PERCEPTION_LAYERS: [usize; 3] = [STATE, 16, 2 * READINGS];
/// Layer widths of the movement network.
pub const MOVEMENT_LAYERS: [usize; 3] = [STATE, 16, 8];
/// The 8 discrete movement actions (left, right), motor units.
pub const MOVEMENT_ACTIONS: [(i32, i32); 8] = [
    (20, 20),
    (10, 10),
    (30, 30),
    (2, -2),
    (10, -10),
    (-2, 2),
    (-10, 10),
    (5, 5),
];
/// Duration of one perception move, seconds (t_per / p_a).
pub const PERCEPTION_SECONDS: f64 = 1.0;
/// Duration of the movement action, seconds (t_mov).
pub const MOVE_SECONDS: f64 = 4.0;

/// Starts a step of perception moves: with the robot's self-test first when it is due
/// ([`Env::self_test_due`], [`Env::self_test`]). Returns the observation to decide on (the
/// self-test's last, or `observation`), or the step that ended the episode.
pub fn start_step(env: &mut Env, observation: &Observation) -> Result<Observation, Box<Step>> {
    if !env.self_test_due() {
        return Ok(*observation);
    }
    let step = env.self_test().last();
    if step.done() {
        Err(Box::new(step))
    } else {
        Ok(step.observation)
    }
}

/// The fault-tolerant modular policy.
#[derive(Clone, Debug)]
pub struct FaultTolerantPolicy {
    fusion: MlpShape,
    perception: MlpShape,
    movement: MlpShape,
    params: Arc<[f64]>,
    state: [f64; STATE],
    scratch: MlpScratch,
    steps: u32,
}

impl FaultTolerantPolicy {
    /// Number of parameters (2,590): fusion, then perception, then movement.
    pub fn parameter_count() -> usize {
        MlpShape::new(&FUSION_LAYERS).parameter_count()
            + MlpShape::new(&PERCEPTION_LAYERS).parameter_count()
            + MlpShape::new(&MOVEMENT_LAYERS).parameter_count()
    }

    /// A policy from its flat parameters.
    pub fn new(params: Arc<[f64]>) -> Self {
        assert_eq!(params.len(), Self::parameter_count(), "parameter count");
        FaultTolerantPolicy {
            fusion: MlpShape::new(&FUSION_LAYERS),
            perception: MlpShape::new(&PERCEPTION_LAYERS),
            movement: MlpShape::new(&MOVEMENT_LAYERS),
            params,
            state: [0.0; STATE],
            scratch: MlpScratch::default(),
            steps: 60,
        }
    }

    /// The flat parameters.
    pub fn params(&self) -> &[f64] {
        &self.params
    }

    /// The 13 fusion inputs of one reading.
    pub fn reading_values(obs: &Observation) -> [f64; READING_VALUES] {
        let xi = obs.working.map(|w| if w { 1.0 } else { 0.0 });
        let (s, c) = obs.compass.sin_cos();
        let [vl, vr] = encoder_inputs(obs);
        [
            xi[0],
            xi[1],
            xi[2],
            obs.ranges[0],
            obs.ranges[1],
            obs.ranges[2],
            obs.range_deltas[0],
            obs.range_deltas[1],
            obs.range_deltas[2],
            s,
            c,
            vl,
            vr,
        ]
    }

    /// The three perception commands for the current state.
    pub fn perception_commands(&mut self) -> [WheelCommand; READINGS] {
        let nf = self.fusion.parameter_count();
        let np = self.perception.parameter_count();
        let y = forward(
            &self.perception,
            &self.params[nf..nf + np],
            &self.state,
            &mut self.scratch,
        );
        std::array::from_fn(|k| WheelCommand::new(to_wheel(y[2 * k]), to_wheel(y[2 * k + 1])))
    }

    /// Fuses three readings into the state.
    pub fn fuse(&mut self, readings: &[Observation; READINGS]) {
        let mut x = [0.0; READINGS * READING_VALUES];
        for (k, r) in readings.iter().enumerate() {
            x[k * READING_VALUES..(k + 1) * READING_VALUES]
                .copy_from_slice(&Self::reading_values(r));
        }
        self.fuse_values(&x);
    }

    /// Fuses three readings given as their values (each reading's
    /// [`FaultTolerantPolicy::reading_values`], one after the other) into the state.
    pub fn fuse_values(&mut self, x: &[f64; READINGS * READING_VALUES]) {
        let nf = self.fusion.parameter_count();
        let y = forward(&self.fusion, &self.params[..nf], x, &mut self.scratch);
        for (s, v) in self.state.iter_mut().zip(y) {
            *s = v.tanh();
        }
    }

    /// The fused state (zeros at the start of an episode).
    pub fn state(&self) -> &[f64; STATE] {
        &self.state
    }

    /// Sets the fused state (to continue an episode from a saved state).
    pub fn set_state(&mut self, state: [f64; STATE]) {
        self.state = state;
    }

    /// The movement action for the current state.
    pub fn movement_command(&mut self) -> WheelCommand {
        let nf = self.fusion.parameter_count();
        let np = self.perception.parameter_count();
        let y = forward(
            &self.movement,
            &self.params[nf + np..],
            &self.state,
            &mut self.scratch,
        );
        let best = y
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |(bi, bv), (i, &v)| {
                if v > bv {
                    (i, v)
                } else {
                    (bi, bv)
                }
            })
            .0;
        let (l, r) = MOVEMENT_ACTIONS[best];
        WheelCommand::new(l, r)
    }
}

impl Policy for FaultTolerantPolicy {
    fn name(&self) -> &str {
        FAULT_TOLERANT_NAME
    }

    fn step_seconds(&self) -> f64 {
        READINGS as f64 * PERCEPTION_SECONDS + MOVE_SECONDS
    }

    fn steps_per_episode(&self) -> u32 {
        self.steps
    }

    fn reset(&mut self) {
        self.state = [0.0; STATE];
    }

    /// Without the environment the policy cannot perceive: it fuses the one observation
    /// three times and returns the movement action (used only outside [`Policy::run_step`]).
    fn act(&mut self, observation: &Observation) -> WheelCommand {
        self.fuse(&[*observation; READINGS]);
        self.movement_command()
    }

    fn run_step(&mut self, env: &mut Env, observation: &Observation) -> Step {
        if let Err(done) = start_step(env, observation) {
            return *done;
        }
        let commands = self.perception_commands();
        let mut readings = [Observation::default(); READINGS];
        for (k, cmd) in commands.into_iter().enumerate() {
            let s = env.perceive(cmd, PERCEPTION_SECONDS);
            if s.done() {
                return s;
            }
            readings[k] = s.observation;
        }
        self.fuse(&readings);
        let cmd = self.movement_command();
        env.step_for(cmd, MOVE_SECONDS)
    }

    fn clone_box(&self) -> Box<dyn Policy> {
        let mut p = self.clone();
        p.reset();
        Box::new(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_count_is_2590() {
        assert_eq!(FaultTolerantPolicy::parameter_count(), 1808 + 374 + 408);
    }

    #[test]
    fn heading_is_encoded_without_a_jump() {
        let a = Observation {
            compass: std::f64::consts::PI - 1e-9,
            ..Observation::default()
        };
        let b = Observation {
            compass: -std::f64::consts::PI + 1e-9,
            ..Observation::default()
        };
        let (ra, rb) = (
            FaultTolerantPolicy::reading_values(&a),
            FaultTolerantPolicy::reading_values(&b),
        );
        for (x, y) in ra.iter().zip(rb.iter()) {
            assert!((x - y).abs() < 1e-8);
        }
    }

    #[test]
    fn movement_picks_the_highest_scoring_action() {
        let n = FaultTolerantPolicy::parameter_count();
        let mut p = vec![0.0; n];
        // Movement output biases are the last 8 parameters; make action 4, (10, −10), best.
        p[n - 8 + 4] = 1.0;
        let mut pol = FaultTolerantPolicy::new(p.into());
        assert_eq!(pol.movement_command(), WheelCommand::new(10, -10));
    }
}
