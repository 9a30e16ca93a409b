//! When a fault acts: its onset and optional recovery, in policy steps.

use crate::rng::SimRng;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The policy step at which a fault begins.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Onset {
    /// From this policy step on (0: from the reset).
    Step(u32),
    /// At a step drawn per episode, uniformly over 1 … max steps − 1, from the episode's
    /// seed (its own stream, so the other draws of the episode do not move).
    Random,
}

impl Default for Onset {
    fn default() -> Self {
        Onset::Step(0)
    }
}

/// A fault's timing: active from its onset until (not including) its recovery step.
///
/// Written after a term as `@30` (from step 30), `@10..40` (steps 10 to 39, recovered at
/// 40) or `@random`; no `@` means from the reset to the end of the episode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FaultTiming {
    /// When the fault begins.
    pub onset: Onset,
    /// The policy step at which the fault ends (the sensor or motor is healthy again);
    /// `None`: it lasts to the end of the episode.
    pub recovery: Option<u32>,
}

impl FaultTiming {
    /// From the reset to the end of the episode.
    pub const ALWAYS: FaultTiming = FaultTiming {
        onset: Onset::Step(0),
        recovery: None,
    };

    /// From `step` to the end of the episode.
    pub fn from_step(step: u32) -> Self {
        FaultTiming {
            onset: Onset::Step(step),
            recovery: None,
        }
    }

    /// Parses the text after `@`: `N`, `N..M` (M > N) or `random`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let step = |s: &str| {
            s.parse::<u32>()
                .map_err(|_| format!("`{s}` is not a step number"))
        };
        if text == "random" {
            return Ok(FaultTiming {
                onset: Onset::Random,
                recovery: None,
            });
        }
        match text.split_once("..") {
            Some((a, b)) => {
                let (from, to) = (step(a)?, step(b)?);
                if to <= from {
                    return Err(format!(
                        "`@{text}`: the recovery step must come after the onset"
                    ));
                }
                Ok(FaultTiming {
                    onset: Onset::Step(from),
                    recovery: Some(to),
                })
            }
            None => Ok(FaultTiming::from_step(step(text)?)),
        }
    }

    /// The timing of one episode: a random onset drawn (uniformly over 1 … `max_steps` − 1,
    /// or 0 when episodes have a single step).
    pub fn resolve(self, max_steps: u32, rng: &mut SimRng) -> ActiveWindow {
        let start = match self.onset {
            Onset::Step(s) => s,
            Onset::Random if max_steps >= 2 => rng.random_range(1..max_steps),
            Onset::Random => 0,
        };
        ActiveWindow {
            start,
            end: self.recovery.unwrap_or(u32::MAX).max(start),
        }
    }

    /// The timing in words: `from the reset`, `from step 30`, `steps 10–39`, `from a
    /// random step`.
    pub fn describe(&self) -> String {
        match (self.onset, self.recovery) {
            (Onset::Step(0), None) => "from the reset".to_string(),
            (Onset::Step(s), None) => format!("from step {s}"),
            (Onset::Step(s), Some(r)) => format!("steps {s}–{}", r.saturating_sub(1)),
            (Onset::Random, _) => "from a random step".to_string(),
        }
    }

    /// Whether the onset is drawn per episode.
    pub fn is_random(&self) -> bool {
        self.onset == Onset::Random
    }
}

impl fmt::Display for FaultTiming {
    /// The `@…` suffix of the term ("" for [`FaultTiming::ALWAYS`]).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.onset, self.recovery) {
            (Onset::Step(0), None) => Ok(()),
            (Onset::Step(s), None) => write!(f, "@{s}"),
            (Onset::Step(s), Some(r)) => write!(f, "@{s}..{r}"),
            (Onset::Random, _) => f.write_str("@random"),
        }
    }
}

/// The policy steps `start ≤ step < end` during which a fault acts in one episode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ActiveWindow {
    /// First policy step of the fault.
    pub start: u32,
    /// First policy step after it (`u32::MAX`: to the end of the episode).
    pub end: u32,
}

impl ActiveWindow {
    /// Acting for the whole episode.
    pub const ALWAYS: ActiveWindow = ActiveWindow {
        start: 0,
        end: u32::MAX,
    };

    /// Whether the fault acts at policy step `step`.
    #[inline]
    pub fn contains(&self, step: u32) -> bool {
        step >= self.start && step < self.end
    }
}

impl Default for ActiveWindow {
    fn default() -> Self {
        ActiveWindow::ALWAYS
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timings_parse_and_print_back() {
        for text in ["30", "10..40", "random", "0..1"] {
            let t = FaultTiming::parse(text).unwrap();
            assert_eq!(t.to_string(), format!("@{text}"));
        }
        assert_eq!(FaultTiming::ALWAYS.to_string(), "");
        for bad in ["", "x", "40..10", "5..5", "-1", "1..", "..4"] {
            assert!(FaultTiming::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn windows_contain_their_steps() {
        let mut rng = crate::rng::stream(1, &[]);
        let w = FaultTiming::parse("10..40").unwrap().resolve(60, &mut rng);
        assert!(!w.contains(9) && w.contains(10) && w.contains(39) && !w.contains(40));
        let w = FaultTiming::from_step(30).resolve(60, &mut rng);
        assert!(!w.contains(29) && w.contains(30) && w.contains(u32::MAX - 1));
    }

    #[test]
    fn random_onsets_cover_steps_1_to_59_uniformly() {
        let mut rng = crate::rng::stream(2, &[]);
        let t = FaultTiming::parse("random").unwrap();
        let mut counts = [0u32; 60];
        for _ in 0..59_000 {
            counts[t.resolve(60, &mut rng).start as usize] += 1;
        }
        assert_eq!(counts[0], 0);
        assert!(
            counts[1..].iter().all(|&c| (800..1200).contains(&c)),
            "{counts:?}"
        );
    }
}
