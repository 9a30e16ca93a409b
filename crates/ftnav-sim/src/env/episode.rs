//! One episode run to its end ([`Env::run_episode`], the loop shared by rollouts, training
//! and evaluation) and its summary ([`EpisodeSummary`]).

use super::error::EnvError;
use super::task::Env;
use super::types::{Observation, ResetOptions, Step};
use crate::detect::SensorDetection;
use crate::faults::N_SENSORS;
use crate::robot::WheelCommand;
use serde::{Deserialize, Serialize};

/// The outcome of one finished episode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSummary {
    /// Policy steps completed without collision.
    pub steps_survived: u32,
    /// Whether the episode ended in a collision.
    pub collided: bool,
    /// Sum of the step rewards.
    pub episode_return: f64,
    /// Distance travelled by the centre, metres.
    pub distance: f64,
    /// Cells of the reward grid visited.
    pub coverage_cells: u32,
    /// Distinct cells of the fine coverage map visited (0 when the map is not recorded).
    pub map_cells: u32,
    /// Straight-line distance from the start position to the final one, metres.
    pub net_displacement: f64,
    /// Simulated seconds.
    pub elapsed: f64,
    /// How each sensor's online fault detection went (right, front, left).
    #[serde(default)]
    pub detection: [SensorDetection; N_SENSORS],
}

impl Env {
    /// Runs one episode from [`Env::reset_with`] to its end: the episode loop of every
    /// rollout, training and evaluation.
    ///
    /// `step` drives the environment for one policy step from the latest observation and
    /// returns that step (for example [`Env::step`] with a policy's command, or a policy's
    /// own sequence of perception moves ending in a policy step); `on_step` then sees every
    /// step, in order. The loop ends when a step is [`Step::done`]; the summary's return is
    /// the sum of the steps' rewards, in step order.
    pub fn run_episode(
        &mut self,
        opts: &ResetOptions,
        mut step: impl FnMut(&mut Env, &Observation) -> Step,
        mut on_step: impl FnMut(&Step),
    ) -> Result<EpisodeSummary, EnvError> {
        let mut obs = self.reset_with(opts)?;
        let mut ret = 0.0;
        loop {
            let s = step(self, &obs);
            ret += s.reward;
            obs = s.observation;
            on_step(&s);
            if s.done() {
                return Ok(self.summary(ret));
            }
        }
    }

    /// Runs one episode to its end with a policy given as a closure
    /// (observation → command), one [`Env::step`] per call (see [`Env::run_episode`]).
    pub fn rollout(
        &mut self,
        opts: &ResetOptions,
        mut policy: impl FnMut(&Observation) -> WheelCommand,
    ) -> Result<EpisodeSummary, EnvError> {
        self.run_episode(opts, |env, obs| env.step(policy(obs)), |_| {})
    }

    /// The summary of the current episode so far, given its accumulated return.
    pub fn summary(&self, episode_return: f64) -> EpisodeSummary {
        let collided = self.last.terminated;
        EpisodeSummary {
            steps_survived: self.ep.survived,
            collided,
            episode_return,
            distance: self.ep.distance,
            coverage_cells: self.coverage.visited_cells(),
            map_cells: self.map_cells(),
            net_displacement: (self.state.pose.position() - self.ep.start.position()).norm(),
            elapsed: self.ep.elapsed,
            detection: self.ep.detection,
        }
    }
}
