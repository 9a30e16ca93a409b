//! The Braitenberg vehicle of SPEC §6: the paper's reactive baseline.
//!
//! With the readings u1 (right), u2 (front), u3 (left) in centimetres and
//! (u_max, β1, β2) = (400, 1, 2):
//!
//! - raw_l = β1 (u_max − u3)/u_max − β2 (u2 − u_max)/u_max
//! - raw_r = β1 (u_max − u1)/u_max − β2 (u2 − u_max)/u_max
//! - (vl, vr) = η (raw_l, raw_r) with η = v_sum / (raw_l + raw_r), so vl + vr = v_sum (50),
//!   rounded to integer motor units; when nothing is seen (both raw terms 0) it drives
//!   straight at v_sum / 2 on each wheel.
//!
//! A near left wall speeds up the left wheel (turning right, away from it); a near front
//! wall adds the same amount to both wheels, so frontal walls are not avoided — it is a
//! weak baseline on purpose. It runs once per simulated second, 240 steps per episode (the
//! simulated time of 60 steps of 4 s).

use super::interface::Policy;
use ftnav_sim::env::Observation;
use ftnav_sim::robot::WheelCommand;
use ftnav_sim::sensor::N_SENSORS;
use serde::{Deserialize, Serialize};

/// The policy's name on the command line and in results.
pub const NAME: &str = "braitenberg";

/// Parameters of the Braitenberg vehicle; `Default` is the paper's setting.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BraitenbergParams {
    /// Maximum sensor range u_max, centimetres. Default 400.
    pub u_max: f64,
    /// Gain of the lateral sensors β1. Default 1.
    pub beta_side: f64,
    /// Gain of the front sensor β2. Default 2.
    pub beta_front: f64,
    /// vl + vr after normalisation η, motor units. Default 50.
    pub speed_sum: f64,
    /// Step duration, seconds. Default 1.
    pub step_seconds: f64,
    /// Steps per episode. Default 240.
    pub steps: u32,
}

impl Default for BraitenbergParams {
    fn default() -> Self {
        BraitenbergParams {
            u_max: 400.0,
            beta_side: 1.0,
            beta_front: 2.0,
            speed_sum: 50.0,
            step_seconds: 1.0,
            steps: 240,
        }
    }
}

/// The Braitenberg vehicle.
#[derive(Clone, Debug, Default)]
pub struct Braitenberg {
    /// Its parameters.
    pub params: BraitenbergParams,
}

impl Braitenberg {
    /// The wheel command for readings in centimetres, `[u1 (right), u2 (front), u3 (left)]`.
    pub fn command_for(&self, u_cm: [f64; N_SENSORS]) -> WheelCommand {
        let p = &self.params;
        let [u1, u2, u3] = u_cm;
        let front = -p.beta_front * (u2 - p.u_max) / p.u_max;
        let raw_l = p.beta_side * (p.u_max - u3) / p.u_max + front;
        let raw_r = p.beta_side * (p.u_max - u1) / p.u_max + front;
        let sum = raw_l + raw_r;
        if sum.abs() < 1e-12 {
            let half = (p.speed_sum / 2.0).round() as i32;
            return WheelCommand::new(half, half);
        }
        let eta = p.speed_sum / sum;
        WheelCommand::new((eta * raw_l).round() as i32, (eta * raw_r).round() as i32)
    }
}

impl Policy for Braitenberg {
    fn name(&self) -> &str {
        NAME
    }

    fn step_seconds(&self) -> f64 {
        self.params.step_seconds
    }

    fn steps_per_episode(&self) -> u32 {
        self.params.steps
    }

    fn act(&mut self, observation: &Observation) -> WheelCommand {
        // Normalised readings o = r / 4 m, so u (cm) = o · u_max.
        self.command_for(observation.ranges.map(|o| o * self.params.u_max))
    }

    fn clone_box(&self) -> Box<dyn Policy> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn b() -> Braitenberg {
        Braitenberg::default()
    }

    #[test]
    fn nothing_seen_drives_straight() {
        assert_eq!(b().command_for([400.0; 3]), WheelCommand::new(25, 25));
    }

    #[test]
    fn left_wall_turns_right() {
        // u3 = 100 cm: raw_l = (400 − 100)/400 = 0.75, raw_r = 0 → η = 50/0.75, vl = 50, vr = 0.
        assert_eq!(
            b().command_for([400.0, 400.0, 100.0]),
            WheelCommand::new(50, 0)
        );
    }

    #[test]
    fn both_sides_and_front() {
        // u1 = 300 (right), u2 = 200 (front), u3 = 100 (left):
        // front term = −2 (200 − 400)/400 = 1.0; raw_l = 0.75 + 1 = 1.75; raw_r = 0.25 + 1 = 1.25;
        // η = 50/3 → vl = 29.17 → 29, vr = 20.83 → 21.
        assert_eq!(
            b().command_for([300.0, 200.0, 100.0]),
            WheelCommand::new(29, 21)
        );
    }

    #[test]
    fn a_frontal_wall_alone_is_not_avoided() {
        // Only the front sees a wall at 50 cm: both raw terms equal 1.75 → straight on.
        assert_eq!(
            b().command_for([400.0, 50.0, 400.0]),
            WheelCommand::new(25, 25)
        );
    }

    #[test]
    fn act_uses_normalised_readings_in_the_u1_u2_u3_order() {
        let mut p = b();
        let obs = Observation {
            ranges: [1.0, 1.0, 0.25],
            ..Observation::default()
        };
        assert_eq!(p.act(&obs), WheelCommand::new(50, 0));
        assert_eq!(p.step_seconds(), 1.0);
        assert_eq!(p.steps_per_episode(), 240);
    }
}
