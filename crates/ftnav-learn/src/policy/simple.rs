//! The simple end-to-end policy of SPEC §6: an 8 → 32 → 16 → 16 → 2 tanh network.
//!
//! Inputs: the three normalised readings o (right, front, left), their changes ∇o, and the
//! encoders' wheel speeds of the last move divided by the motor maximum (left, right).
//! Outputs: two linear units, scaled by the motor maximum (50), rounded and clamped into
//! integer wheel speeds in [−50, 50]. One policy step holds the command for 4 s.

use super::interface::Policy;
use super::mlp::{forward, MlpScratch, MlpShape};
use ftnav_sim::env::Observation;
use ftnav_sim::robot::WheelCommand;
use std::sync::Arc;

/// Layer widths of the simple policy.
pub const SIMPLE_LAYERS: [usize; 5] = [8, 32, 16, 16, 2];

/// The simple policy's name (its architecture's, in results and on the command line).
pub const SIMPLE_NAME: &str = "simple";

/// Largest wheel command, motor units.
pub const MAX_COMMAND: f64 = 50.0;

/// Maps a network output to an integer wheel speed: `round(clamp(50 · y, −50, 50))`.
#[inline]
pub fn to_wheel(y: f64) -> i32 {
    (y * MAX_COMMAND).clamp(-MAX_COMMAND, MAX_COMMAND).round() as i32
}

/// The encoders' wheel speeds (left, right) divided by the motor maximum: the speed inputs
/// of the learned policies.
#[inline]
pub fn encoder_inputs(obs: &Observation) -> [f64; 2] {
    obs.encoders.map(|e| f64::from(e) / MAX_COMMAND)
}

/// Reference magnitude of each network input, in the order of [`SimplePolicy::input`]:
/// 0.1 for a reading (0.4 m, the scale of the clearances that matter in a corridor), 0.05
/// for a change of reading (0.2 m, about one step at full speed), 1 for a wheel speed.
/// Training uses them to scale the first layer's initial search (see
/// [`SearchScaling`](crate::train::SearchScaling)); the network itself sees the raw inputs.
pub const SIMPLE_INPUT_SCALES: [f64; 8] = [0.1, 0.1, 0.1, 0.05, 0.05, 0.05, 1.0, 1.0];

/// The simple end-to-end policy.
#[derive(Clone, Debug)]
pub struct SimplePolicy {
    shape: MlpShape,
    params: Arc<[f64]>,
    scratch: MlpScratch,
    step_seconds: f64,
    steps: u32,
}

impl SimplePolicy {
    /// Number of parameters (1,122).
    pub fn parameter_count() -> usize {
        MlpShape::new(&SIMPLE_LAYERS).parameter_count()
    }

    /// A policy from its flat parameters (length [`SimplePolicy::parameter_count`]).
    pub fn new(params: Arc<[f64]>) -> Self {
        let shape = MlpShape::new(&SIMPLE_LAYERS);
        assert_eq!(params.len(), shape.parameter_count(), "parameter count");
        SimplePolicy {
            shape,
            params,
            scratch: MlpScratch::default(),
            step_seconds: 4.0,
            steps: 60,
        }
    }

    /// The flat parameters.
    pub fn params(&self) -> &[f64] {
        &self.params
    }

    /// The network input for an observation.
    pub fn input(obs: &Observation) -> [f64; 8] {
        let [vl, vr] = encoder_inputs(obs);
        [
            obs.ranges[0],
            obs.ranges[1],
            obs.ranges[2],
            obs.range_deltas[0],
            obs.range_deltas[1],
            obs.range_deltas[2],
            vl,
            vr,
        ]
    }
}

impl Policy for SimplePolicy {
    fn name(&self) -> &str {
        SIMPLE_NAME
    }

    fn step_seconds(&self) -> f64 {
        self.step_seconds
    }

    fn steps_per_episode(&self) -> u32 {
        self.steps
    }

    fn act(&mut self, observation: &Observation) -> WheelCommand {
        let x = Self::input(observation);
        let y = forward(&self.shape, &self.params, &x, &mut self.scratch);
        WheelCommand::new(to_wheel(y[0]), to_wheel(y[1]))
    }

    fn clone_box(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_map_to_clamped_integer_wheel_speeds() {
        assert_eq!(to_wheel(0.0), 0);
        assert_eq!(to_wheel(0.5), 25);
        assert_eq!(to_wheel(-0.21), -11);
        assert_eq!(to_wheel(3.0), 50);
        assert_eq!(to_wheel(-7.0), -50);
    }

    #[test]
    fn output_biases_drive_the_wheels() {
        let n = SimplePolicy::parameter_count();
        let mut p = vec![0.0; n];
        // The last two parameters are the output biases.
        p[n - 2] = 0.4;
        p[n - 1] = 0.6;
        let mut pol = SimplePolicy::new(p.into());
        assert_eq!(pol.act(&Observation::default()), WheelCommand::new(20, 30));
    }
}
