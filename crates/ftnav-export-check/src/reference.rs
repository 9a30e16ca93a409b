//! ftnav's Rust policies re-computed step by step with their internal values exposed: the
//! pre-rounding wheel values `50 · y` and the movement scores, from which the distance of
//! each decision to a rounding or arg-max boundary follows.
//!
//! It uses the policies' own building blocks (`mlp::forward`, the layer constants, the
//! input builders), and the recorder checks that it gives the same commands as
//! [`SimplePolicy`] and [`FaultTolerantPolicy`] on every call.

use ftnav_learn::policy::fault_tolerant::{
    FaultTolerantPolicy, FUSION_LAYERS, MOVEMENT_ACTIONS, MOVEMENT_LAYERS, PERCEPTION_LAYERS,
    READINGS, READING_VALUES, STATE,
};
use ftnav_learn::policy::mlp::{forward, MlpScratch, MlpShape};
use ftnav_learn::policy::simple::{to_wheel, SimplePolicy, MAX_COMMAND, SIMPLE_LAYERS};
use ftnav_sim::env::Observation;

/// Distance of a pre-rounding wheel value (motor units, before the clamp) from the nearest
/// rounding step k + ½ with |k + ½| < 50 — the same definition as the C's margin.
pub fn rounding_margin(v: f64) -> f64 {
    let v = v.clamp(-MAX_COMMAND, MAX_COMMAND);
    if v >= MAX_COMMAND - 0.5 {
        v - (MAX_COMMAND - 0.5)
    } else if v <= 0.5 - MAX_COMMAND {
        (0.5 - MAX_COMMAND) - v
    } else {
        ((v - v.trunc()).abs() - 0.5).abs()
    }
}

/// One decision of the Rust policy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decision {
    /// Wheel command (left, right).
    pub command: (i32, i32),
    /// Whether it is a perception move.
    pub perceive: bool,
    /// Distance from the nearest boundary: the rounding margin of the two wheel values, or
    /// the gap between the two best movement scores.
    pub margin: f64,
}

/// The simple policy with its internal values.
#[derive(Clone, Debug)]
pub struct SimpleReference {
    shape: MlpShape,
    params: Vec<f64>,
    scratch: MlpScratch,
}

impl SimpleReference {
    /// From the policy's weights.
    pub fn new(weights: &[f64]) -> Self {
        SimpleReference {
            shape: MlpShape::new(&SIMPLE_LAYERS),
            params: weights.to_vec(),
            scratch: MlpScratch::default(),
        }
    }

    /// The decision for an observation.
    pub fn decide(&mut self, obs: &Observation) -> Decision {
        let x = SimplePolicy::input(obs);
        let y = forward(&self.shape, &self.params, &x, &mut self.scratch);
        Decision {
            command: (to_wheel(y[0]), to_wheel(y[1])),
            perceive: false,
            margin: rounding_margin(y[0] * MAX_COMMAND).min(rounding_margin(y[1] * MAX_COMMAND)),
        }
    }
}

/// The fault-tolerant policy with its internal values, as a state machine of four calls
/// per policy step (like the exported C).
#[derive(Clone, Debug)]
pub struct FaultTolerantReference {
    shapes: [MlpShape; 3],
    params: Vec<f64>,
    offsets: [usize; 3],
    scratch: MlpScratch,
    state: [f64; STATE],
    perception: [Decision; READINGS],
    readings: [[f64; READING_VALUES]; READINGS],
    phase: usize,
}

impl FaultTolerantReference {
    /// From the policy's weights.
    pub fn new(weights: &[f64]) -> Self {
        let shapes = [
            MlpShape::new(&FUSION_LAYERS),
            MlpShape::new(&PERCEPTION_LAYERS),
            MlpShape::new(&MOVEMENT_LAYERS),
        ];
        let nf = shapes[0].parameter_count();
        let np = shapes[1].parameter_count();
        FaultTolerantReference {
            shapes,
            params: weights.to_vec(),
            offsets: [0, nf, nf + np],
            scratch: MlpScratch::default(),
            state: [0.0; STATE],
            perception: [Decision {
                command: (0, 0),
                perceive: true,
                margin: 0.0,
            }; READINGS],
            readings: [[0.0; READING_VALUES]; READINGS],
            phase: 0,
        }
    }

    fn net(&mut self, k: usize, x: &[f64]) -> Vec<f64> {
        let end = self
            .offsets
            .get(k + 1)
            .copied()
            .unwrap_or(self.params.len());
        forward(
            &self.shapes[k],
            &self.params[self.offsets[k]..end],
            x,
            &mut self.scratch,
        )
        .to_vec()
    }

    /// The decision of the next call, given the reading at the end of the previous command.
    pub fn decide(&mut self, obs: &Observation) -> Decision {
        if self.phase == 0 {
            let state = self.state;
            let y = self.net(1, &state);
            for k in 0..READINGS {
                let (a, b) = (y[2 * k] * MAX_COMMAND, y[2 * k + 1] * MAX_COMMAND);
                self.perception[k] = Decision {
                    command: (to_wheel(y[2 * k]), to_wheel(y[2 * k + 1])),
                    perceive: true,
                    margin: rounding_margin(a).min(rounding_margin(b)),
                };
            }
        } else {
            self.readings[self.phase - 1] = FaultTolerantPolicy::reading_values(obs);
        }
        if self.phase < READINGS {
            self.phase += 1;
            return self.perception[self.phase - 1];
        }
        self.phase = 0;
        let x: Vec<f64> = self.readings.iter().flatten().copied().collect();
        let y = self.net(0, &x);
        for (s, v) in self.state.iter_mut().zip(&y) {
            *s = v.tanh();
        }
        let state = self.state;
        let scores = self.net(2, &state);
        let (mut best, mut arg, mut second) = (f64::NEG_INFINITY, 0, f64::NEG_INFINITY);
        for (i, &v) in scores.iter().enumerate() {
            if v > best {
                second = best;
                best = v;
                arg = i;
            } else if v > second {
                second = v;
            }
        }
        Decision {
            command: MOVEMENT_ACTIONS[arg],
            perceive: false,
            margin: best - second,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_margins() {
        assert!((rounding_margin(2.5) - 0.0).abs() < 1e-12);
        assert!((rounding_margin(2.0) - 0.5).abs() < 1e-12);
        assert!((rounding_margin(-3.4) - 0.1).abs() < 1e-12);
        assert!((rounding_margin(49.75) - 0.25).abs() < 1e-12);
        assert!((rounding_margin(120.0) - 0.5).abs() < 1e-12);
        assert!((rounding_margin(-49.5) - 0.0).abs() < 1e-12);
    }
}
