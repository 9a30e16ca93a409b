//! The self-test ([`crate::detect::SelfTestConfig`]): a quarter turn on the spot to the
//! left and back, two perception moves whose readings the detector compares across
//! sensors with the reading before them ([`crate::detect::FaultDetector::cross_check`]).

use super::task::{Env, EpisodeState};
use super::types::SelfTestSteps;
use crate::detect::{to_mrad, Snapshot, XiMode};
use crate::robot::WheelCommand;

impl EpisodeState {
    /// The latest reading as a self-test snapshot.
    pub(super) fn last_snapshot(&self) -> Snapshot {
        Snapshot {
            readings_mm: self.last_reading.0,
            heading_mrad: to_mrad(self.last_reading.1),
        }
    }
}

impl Env {
    /// Whether a self-test is due now: ξ is `detected`, the self-test's period is set, the
    /// episode is running, at least one policy step was taken, their number is a multiple
    /// of the period, and no self-test was made since the last of them. Policies whose
    /// step makes perception moves (the fault-tolerant policy and its demonstrator) start
    /// such a step with [`Env::self_test`].
    pub fn self_test_due(&self) -> bool {
        let d = &self.cfg.detection;
        let step = self.ep.step;
        d.xi == XiMode::Detected
            && d.self_test.period > 0
            && !self.ep.done
            && step > 0
            && step % d.self_test.period == 0
            && self.ep.self_tested_at != Some(step)
    }

    /// The self-test: a quarter turn on the spot to the left and one back, each an
    /// unrewarded perception move followed by a reading. The detector compares the
    /// readings after the turn and after the turn back with those of the latest reading
    /// before it, looking the same ways ([`crate::detect::FaultDetector::cross_check`]).
    /// Returns both moves' steps (a collision ends the episode as in [`Env::perceive`];
    /// an episode already over makes no move and returns its last step).
    pub fn self_test(&mut self) -> SelfTestSteps {
        if self.ep.done {
            return SelfTestSteps {
                turned: self.last,
                back: None,
            };
        }
        self.ep.self_tested_at = Some(self.ep.step);
        let test = self.cfg.detection.self_test;
        let speed = test.turn_speed(&self.cfg.robot);
        let before = self.ep.last_snapshot();
        let t_left = test.turn_seconds(&self.cfg.robot, 1);
        let turned = self.act(WheelCommand::new(-speed, speed), t_left, false, None);
        if turned.done() {
            return SelfTestSteps { turned, back: None };
        }
        let snapshot = self.ep.last_snapshot();
        let t_right = test.turn_seconds(&self.cfg.robot, 2);
        let back = self.act(
            WheelCommand::new(speed, -speed),
            t_right,
            false,
            Some((before, snapshot)),
        );
        SelfTestSteps {
            turned,
            back: Some(back),
        }
    }
}
