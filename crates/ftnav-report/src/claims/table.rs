//! The claims as a table of typed entries: whose figure (a [`Role`] in a [`Mask`]),
//! which [`Metric`], and the [`Condition`]s it must meet, with the thresholds as named
//! constants that say where in the paper they come from. [`verdict`] is the only place
//! a claim is judged.

use crate::results::{ResultEntry, HISTOGRAM_BINS};
use ftnav_learn::policy::file::Architecture;
use ftnav_learn::policy::BuiltIn;
use ftnav_sim::faults::Mask;

/// Simple policy, no faults: "more than 80%" of episodes survive all 60 steps (paper
/// Sect. 4.3, Fig. 4a).
pub const SIMPLE_SURVIVAL: f64 = 0.8;
/// Simple policy, no faults: "most of the episodes develop a distance of 11 meters"
/// (Sect. 4.3, Fig. 4b); we ask for a median of at least 9 m.
pub const SIMPLE_MEDIAN_DISTANCE_M: f64 = 9.0;
/// The simple policy's best training reward, r = 546.25 (Sect. 4.3).
pub const SIMPLE_BEST_REWARD: f64 = 546.25;
/// The fault-tolerant policy's training reward, r = 158.375 (Sect. 5.2).
pub const FAULT_TOLERANT_BEST_REWARD: f64 = 158.375;
/// Our tolerance on the training rewards: 80 % of the paper's.
pub const TRAINING_REWARD_SHARE: f64 = 0.8;
/// Braitenberg: "most of the environment runs finish quickly in collisions" (Sect. 4.3,
/// Fig. 6): fewer than half survive...
pub const BRAITENBERG_SURVIVAL_BELOW: f64 = 0.5;
/// ... and the median episode ends before this share of the episode.
pub const BRAITENBERG_MEDIAN_STEPS_SHARE: f64 = 0.5;
/// Fault-tolerant, no faults: "80% of episodes without collision" (Sect. 5.2, Fig. 9);
/// we ask for 70 %.
pub const FAULT_TOLERANT_SURVIVAL: f64 = 0.7;
/// Simple, front dead: "fails for all 100 cases" (Sect. 6.1, Fig. 11a); we allow 5 %.
pub const SIMPLE_FRONT_SURVIVAL_AT_MOST: f64 = 0.05;
/// Fault-tolerant, front dead: "able to complete 50% of the episodes" (Sect. 6.1); we
/// ask for 40 %.
pub const FAULT_TOLERANT_FRONT_SURVIVAL: f64 = 0.4;
/// Simple, sides dead: "practically does not have collisions" (Sect. 6.2, Fig. 15a); we
/// ask for 50 %...
pub const SIMPLE_SIDES_SURVIVAL: f64 = 0.5;
/// ... while "rotating on itself" (Fig. 15b): at most this share of its coverage without
/// faults.
pub const SIMPLE_SIDES_COVERAGE_SHARE: f64 = 0.5;
/// "700 iterations" in about an hour on the eight cores of a 3.2 GHz i7 (Sect. 4.2.1).
pub const PAPER_GENERATIONS_PER_HOUR: f64 = 700.0;

/// Whose figure a claim is about, independent of the preset.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Role {
    /// The preset's simple policy.
    Simple,
    /// The preset's fault-tolerant policy.
    FaultTolerant,
    /// The Braitenberg baseline.
    Braitenberg,
}

impl Role {
    /// The role's name in the claims table.
    pub fn name(self) -> &'static str {
        match self {
            Role::Simple => Architecture::Simple.name(),
            Role::FaultTolerant => Architecture::FaultTolerant.name(),
            Role::Braitenberg => BuiltIn::Braitenberg.name(),
        }
    }
}

/// A figure a claim is judged on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Metric {
    /// Fraction of episodes without a collision.
    Survival,
    /// Median distance per episode, metres.
    MedianDistance,
    /// Interquartile range of the distance per episode, metres.
    DistanceIqr,
    /// Mean cells of the 8 × 4 grid visited.
    MeanCoverage,
    /// Median policy steps survived.
    MedianSteps,
    /// Policy steps of a whole episode.
    EpisodeSteps,
    /// Best generation score of training.
    BestTrainingScore,
    /// CMA-ES generations per hour of the simple policy's training.
    GenerationsPerHour,
}

impl Metric {
    /// The metric of a test-maze entry (`None` for the training metrics).
    pub fn of_entry(self, e: &ResultEntry) -> Option<f64> {
        Some(match self {
            Metric::Survival => e.survival_rate,
            Metric::MedianDistance => e.distance_m.median,
            Metric::DistanceIqr => e.distance_m.q3 - e.distance_m.q1,
            Metric::MeanCoverage => e.coverage_cells.mean,
            Metric::MedianSteps => e.steps_survived.median,
            Metric::EpisodeSteps => e.steps_survived.histogram.bin_width * HISTOGRAM_BINS as f64,
            Metric::BestTrainingScore | Metric::GenerationsPerHour => return None,
        })
    }
}

/// How a figure must compare with its bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Relation {
    /// figure ≥ bound
    AtLeast,
    /// figure ≤ bound
    AtMost,
    /// figure > bound
    Above,
    /// figure < bound
    Below,
}

impl Relation {
    /// Whether `value` relates to `bound` so.
    pub fn holds(self, value: f64, bound: f64) -> bool {
        match self {
            Relation::AtLeast => value >= bound,
            Relation::AtMost => value <= bound,
            Relation::Above => value > bound,
            Relation::Below => value < bound,
        }
    }
}

/// What a figure is compared with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// A constant.
    Value(f64),
    /// `factor` × the same metric of another (role, mask).
    Relative {
        /// Whose figure.
        role: Role,
        /// In which mask.
        mask: Mask,
        /// Times what.
        factor: f64,
    },
    /// A share of the claim's own episode length ([`Metric::EpisodeSteps`]).
    EpisodeShare(f64),
}

/// One condition of a claim: `metric` of the claim's (role, mask) `relation` `bound`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Condition {
    /// The figure.
    pub metric: Metric,
    /// How it must compare.
    pub relation: Relation,
    /// With what.
    pub bound: Bound,
}

/// The figures a claim is judged on.
pub trait Facts {
    /// `metric` of `role` in `mask`, if measured.
    fn value(&self, role: Role, mask: Mask, metric: Metric) -> Option<f64>;
    /// Threads of the run (for the training-speed claim's text).
    fn threads(&self) -> usize;
}

/// One claim of the paper with our criterion.
pub struct ClaimSpec {
    /// Whose figure.
    pub role: Role,
    /// In which mask (`None`: not a per-mask claim, the training speed).
    pub mask: Option<Mask>,
    /// What the paper reports.
    pub reported: &'static str,
    /// Our criterion, in words.
    pub criterion: &'static str,
    /// Our criterion: every condition must hold.
    pub conditions: &'static [Condition],
    /// Our figure, in words.
    pub shown: fn(&dyn Facts) -> Option<String>,
}

impl ClaimSpec {
    /// The subject's name in the table.
    pub fn role_name(&self) -> &'static str {
        match self.mask {
            None => "training speed",
            Some(_) => self.role.name(),
        }
    }
}

/// Whether the figures meet the claim's conditions (`None` if one is not measured).
pub fn verdict(spec: &ClaimSpec, facts: &dyn Facts) -> Option<bool> {
    let mask = spec.mask.unwrap_or(Mask::None);
    let mut all = true;
    for c in spec.conditions {
        let value = facts.value(spec.role, mask, c.metric)?;
        let bound = match c.bound {
            Bound::Value(v) => v,
            Bound::Relative { role, mask, factor } => factor * facts.value(role, mask, c.metric)?,
            Bound::EpisodeShare(share) => {
                share * facts.value(spec.role, mask, Metric::EpisodeSteps)?
            }
        };
        all &= c.relation.holds(value, bound);
    }
    Some(all)
}

fn pct(x: f64) -> String {
    format!("{:.0}%", 100.0 * x)
}

const fn at_least(metric: Metric, v: f64) -> Condition {
    Condition {
        metric,
        relation: Relation::AtLeast,
        bound: Bound::Value(v),
    }
}

const fn than(
    metric: Metric,
    relation: Relation,
    role: Role,
    mask: Mask,
    factor: f64,
) -> Condition {
    Condition {
        metric,
        relation,
        bound: Bound::Relative { role, mask, factor },
    }
}

use Mask as M;
use Metric::*;
use Role::*;

/// The claims of SPEC §9, in the order of the report's table.
pub const CLAIMS: [ClaimSpec; 10] = [
    ClaimSpec {
        role: Simple,
        mask: Some(M::None),
        reported: "> 80% of episodes survive all 60 steps; most travel ~11 m",
        criterion: "survival ≥ 80% and median distance ≥ 9 m",
        conditions: &[
            at_least(Survival, SIMPLE_SURVIVAL),
            at_least(MedianDistance, SIMPLE_MEDIAN_DISTANCE_M),
        ],
        shown: |f| {
            let v = |m| f.value(Simple, M::None, m);
            Some(format!(
                "{} survive, median {:.2} m",
                pct(v(Survival)?),
                v(MedianDistance)?
            ))
        },
    },
    ClaimSpec {
        role: Simple,
        mask: Some(M::None),
        reported: "best training reward 546.25 after ~1000 generations",
        criterion: "best generation score ≥ 546.25 × 0.8",
        conditions: &[at_least(
            BestTrainingScore,
            TRAINING_REWARD_SHARE * SIMPLE_BEST_REWARD,
        )],
        shown: |f| {
            let b = f.value(Simple, M::None, BestTrainingScore)?;
            Some(format!("best generation score {b:.2}"))
        },
    },
    ClaimSpec {
        role: Braitenberg,
        mask: Some(M::None),
        reported: "most episodes end early in collisions; coverage map without continuity",
        criterion: "survival < 50% and median steps survived < half the episode",
        conditions: &[
            Condition {
                metric: Survival,
                relation: Relation::Below,
                bound: Bound::Value(BRAITENBERG_SURVIVAL_BELOW),
            },
            Condition {
                metric: MedianSteps,
                relation: Relation::Below,
                bound: Bound::EpisodeShare(BRAITENBERG_MEDIAN_STEPS_SHARE),
            },
        ],
        shown: |f| {
            let v = |m| f.value(Braitenberg, M::None, m);
            Some(format!(
                "{} survive, median {:.0} of {:.0} steps",
                pct(v(Survival)?),
                v(MedianSteps)?,
                v(EpisodeSteps)?
            ))
        },
    },
    ClaimSpec {
        role: FaultTolerant,
        mask: Some(M::None),
        reported: "~80% survive; ~11 m with ~1 m more spread than simple",
        criterion: "survival ≥ 70% and distance IQR larger than the simple policy's",
        conditions: &[
            at_least(Survival, FAULT_TOLERANT_SURVIVAL),
            than(DistanceIqr, Relation::Above, Simple, M::None, 1.0),
        ],
        shown: |f| {
            let v = |m| f.value(FaultTolerant, M::None, m);
            Some(format!(
                "{} survive, median {:.2} m, IQR {:.2} m (simple {:.2} m)",
                pct(v(Survival)?),
                v(MedianDistance)?,
                v(DistanceIqr)?,
                f.value(Simple, M::None, DistanceIqr)?
            ))
        },
    },
    ClaimSpec {
        role: FaultTolerant,
        mask: Some(M::None),
        reported: "training reward 158.375",
        criterion: "best generation score ≥ 158.375 × 0.8",
        conditions: &[at_least(
            BestTrainingScore,
            TRAINING_REWARD_SHARE * FAULT_TOLERANT_BEST_REWARD,
        )],
        shown: |f| {
            let b = f.value(FaultTolerant, M::None, BestTrainingScore)?;
            Some(format!("best generation score {b:.2}"))
        },
    },
    ClaimSpec {
        role: Simple,
        mask: Some(M::Front),
        reported: "fails in 100 of 100 episodes",
        criterion: "survival ≤ 5%",
        conditions: &[Condition {
            metric: Survival,
            relation: Relation::AtMost,
            bound: Bound::Value(SIMPLE_FRONT_SURVIVAL_AT_MOST),
        }],
        shown: |f| {
            let s = f.value(Simple, M::Front, Survival)?;
            Some(format!("{} survive", pct(s)))
        },
    },
    ClaimSpec {
        role: FaultTolerant,
        mask: Some(M::Front),
        reported: "completes 50% of episodes; covers more area than simple",
        criterion: "survival ≥ 40% and mean coverage cells > simple's",
        conditions: &[
            at_least(Survival, FAULT_TOLERANT_FRONT_SURVIVAL),
            than(MeanCoverage, Relation::Above, Simple, M::Front, 1.0),
        ],
        shown: |f| {
            let v = |m| f.value(FaultTolerant, M::Front, m);
            Some(format!(
                "{} survive, {:.1} cells (simple {:.1})",
                pct(v(Survival)?),
                v(MeanCoverage)?,
                f.value(Simple, M::Front, MeanCoverage)?
            ))
        },
    },
    ClaimSpec {
        role: Simple,
        mask: Some(M::Sides),
        reported: "rarely collides, but spins in place: low coverage",
        criterion: "survival ≥ 50% and mean coverage ≤ half of its coverage without faults",
        conditions: &[
            at_least(Survival, SIMPLE_SIDES_SURVIVAL),
            than(
                MeanCoverage,
                Relation::AtMost,
                Simple,
                M::None,
                SIMPLE_SIDES_COVERAGE_SHARE,
            ),
        ],
        shown: |f| {
            let v = |m| f.value(Simple, M::Sides, m);
            Some(format!(
                "{} survive, {:.1} cells (none: {:.1})",
                pct(v(Survival)?),
                v(MeanCoverage)?,
                f.value(Simple, M::None, MeanCoverage)?
            ))
        },
    },
    ClaimSpec {
        role: FaultTolerant,
        mask: Some(M::Sides),
        reported: "explores, more uniform coverage, more collisions than simple",
        criterion: "mean coverage cells > simple's and survival < simple's",
        conditions: &[
            than(MeanCoverage, Relation::Above, Simple, M::Sides, 1.0),
            than(Survival, Relation::Below, Simple, M::Sides, 1.0),
        ],
        shown: |f| {
            let v = |m| f.value(FaultTolerant, M::Sides, m);
            let s = |m| f.value(Simple, M::Sides, m);
            Some(format!(
                "{} survive, {:.1} cells (simple: {}, {:.1} cells)",
                pct(v(Survival)?),
                v(MeanCoverage)?,
                pct(s(Survival)?),
                s(MeanCoverage)?
            ))
        },
    },
    ClaimSpec {
        role: Simple,
        mask: None,
        reported: "700 CMA-ES generations per hour on 8 cores of a 3.2 GHz i7",
        criterion: "more generations per hour than the paper, on fewer cores",
        conditions: &[Condition {
            metric: GenerationsPerHour,
            relation: Relation::Above,
            bound: Bound::Value(PAPER_GENERATIONS_PER_HOUR),
        }],
        shown: |f| {
            let g = f.value(Simple, M::None, GenerationsPerHour)?;
            Some(format!(
                "{g:.0} generations per hour on {} threads",
                f.threads()
            ))
        },
    },
];

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    /// Figures given by hand.
    #[derive(Default)]
    struct Given(HashMap<(Role, Mask, Metric), f64>);

    impl Given {
        fn with(mut self, role: Role, mask: Mask, metric: Metric, v: f64) -> Self {
            self.0.insert((role, mask, metric), v);
            self
        }
    }

    impl Facts for Given {
        fn value(&self, role: Role, mask: Mask, metric: Metric) -> Option<f64> {
            self.0.get(&(role, mask, metric)).copied()
        }
        fn threads(&self) -> usize {
            2
        }
    }

    fn claim(role: Role, mask: Option<Mask>, first: Metric) -> &'static ClaimSpec {
        CLAIMS
            .iter()
            .find(|c| c.role == role && c.mask == mask && c.conditions[0].metric == first)
            .expect("the claim exists")
    }

    #[test]
    fn simple_none_needs_both_thresholds_and_the_boundaries_count() {
        let c = claim(Simple, Some(M::None), Survival);
        let at = |s, d| {
            Given::default().with(Simple, M::None, Survival, s).with(
                Simple,
                M::None,
                MedianDistance,
                d,
            )
        };
        assert_eq!(
            verdict(c, &at(SIMPLE_SURVIVAL, SIMPLE_MEDIAN_DISTANCE_M)),
            Some(true)
        );
        assert_eq!(verdict(c, &at(0.79, 20.0)), Some(false));
        assert_eq!(verdict(c, &at(1.0, 8.99)), Some(false));
        assert_eq!(
            verdict(c, &Given::default().with(Simple, M::None, Survival, 1.0)),
            None
        );
        assert_eq!(
            (c.shown)(&at(0.8, 9.0)).as_deref(),
            Some("80% survive, median 9.00 m")
        );
    }

    #[test]
    fn training_rewards_are_judged_against_their_share_of_the_papers() {
        let c = claim(Simple, Some(M::None), BestTrainingScore);
        let at = |b| Given::default().with(Simple, M::None, BestTrainingScore, b);
        let bar = TRAINING_REWARD_SHARE * SIMPLE_BEST_REWARD;
        assert_eq!(bar, 437.0);
        assert_eq!(verdict(c, &at(bar)), Some(true));
        assert_eq!(verdict(c, &at(436.99)), Some(false));
        assert_eq!(verdict(c, &Given::default()), None);
        let c = claim(FaultTolerant, Some(M::None), BestTrainingScore);
        let at = |b| Given::default().with(FaultTolerant, M::None, BestTrainingScore, b);
        assert_eq!(verdict(c, &at(126.7)), Some(true));
        assert_eq!(verdict(c, &at(126.69)), Some(false));
    }

    #[test]
    fn strict_bounds_exclude_the_boundary() {
        // Braitenberg: survival < 50 % and median steps < half the episode.
        let c = claim(Braitenberg, Some(M::None), Survival);
        let at = |s, median| {
            Given::default()
                .with(Braitenberg, M::None, Survival, s)
                .with(Braitenberg, M::None, MedianSteps, median)
                .with(Braitenberg, M::None, EpisodeSteps, 240.0)
        };
        assert_eq!(verdict(c, &at(0.49, 119.0)), Some(true));
        assert_eq!(verdict(c, &at(0.5, 10.0)), Some(false));
        assert_eq!(verdict(c, &at(0.1, 120.0)), Some(false));
        assert_eq!(
            (c.shown)(&at(0.1, 20.0)).as_deref(),
            Some("10% survive, median 20 of 240 steps")
        );
        // Training speed: more than 700 per hour.
        let c = claim(Simple, None, GenerationsPerHour);
        let at = |g| Given::default().with(Simple, M::None, GenerationsPerHour, g);
        assert_eq!(verdict(c, &at(700.0)), Some(false));
        assert_eq!(verdict(c, &at(700.5)), Some(true));
        assert_eq!(c.role_name(), "training speed");
    }

    #[test]
    fn relative_bounds_read_the_other_policys_figure() {
        // Fault-tolerant, no faults: survival ≥ 70 % and IQR > the simple policy's.
        let c = claim(FaultTolerant, Some(M::None), Survival);
        let at = |s, iqr, simple_iqr| {
            Given::default()
                .with(FaultTolerant, M::None, Survival, s)
                .with(FaultTolerant, M::None, DistanceIqr, iqr)
                .with(Simple, M::None, DistanceIqr, simple_iqr)
        };
        assert_eq!(verdict(c, &at(0.7, 2.0, 1.0)), Some(true));
        assert_eq!(verdict(c, &at(0.7, 1.0, 1.0)), Some(false));
        assert_eq!(verdict(c, &at(0.69, 2.0, 1.0)), Some(false));
        assert_eq!(
            verdict(
                c,
                &Given::default().with(FaultTolerant, M::None, Survival, 0.9)
            ),
            None
        );
        // Simple, sides dead: coverage at most half of its own without faults.
        let c = claim(Simple, Some(M::Sides), Survival);
        let at = |s, cov, none| {
            Given::default()
                .with(Simple, M::Sides, Survival, s)
                .with(Simple, M::Sides, MeanCoverage, cov)
                .with(Simple, M::None, MeanCoverage, none)
        };
        assert_eq!(verdict(c, &at(0.5, 5.0, 10.0)), Some(true));
        assert_eq!(verdict(c, &at(0.5, 5.01, 10.0)), Some(false));
        assert_eq!(verdict(c, &at(0.49, 1.0, 10.0)), Some(false));
        // Fault-tolerant, sides dead: more coverage and fewer survivors than simple.
        let c = claim(FaultTolerant, Some(M::Sides), MeanCoverage);
        let at = |cov, s| {
            Given::default()
                .with(FaultTolerant, M::Sides, MeanCoverage, cov)
                .with(FaultTolerant, M::Sides, Survival, s)
                .with(Simple, M::Sides, MeanCoverage, 4.0)
                .with(Simple, M::Sides, Survival, 0.9)
        };
        assert_eq!(verdict(c, &at(4.5, 0.5)), Some(true));
        assert_eq!(verdict(c, &at(4.0, 0.5)), Some(false));
        assert_eq!(verdict(c, &at(4.5, 0.9)), Some(false));
    }

    #[test]
    fn front_dead_claims_use_inclusive_survival_bounds() {
        let c = claim(Simple, Some(M::Front), Survival);
        let at = |s| Given::default().with(Simple, M::Front, Survival, s);
        assert_eq!(verdict(c, &at(0.05)), Some(true));
        assert_eq!(verdict(c, &at(0.06)), Some(false));
        let c = claim(FaultTolerant, Some(M::Front), Survival);
        let at = |s, cov| {
            Given::default()
                .with(FaultTolerant, M::Front, Survival, s)
                .with(FaultTolerant, M::Front, MeanCoverage, cov)
                .with(Simple, M::Front, MeanCoverage, 2.0)
        };
        assert_eq!(verdict(c, &at(0.4, 2.1)), Some(true));
        assert_eq!(verdict(c, &at(0.39, 3.0)), Some(false));
        assert_eq!(verdict(c, &at(0.9, 2.0)), Some(false));
    }

    #[test]
    fn every_claim_has_a_condition_and_the_table_covers_spec_section_9() {
        assert!(CLAIMS.iter().all(|c| !c.conditions.is_empty()));
        let masks: Vec<Option<Mask>> = CLAIMS.iter().map(|c| c.mask).collect();
        for m in [Some(M::None), Some(M::Front), Some(M::Sides), None] {
            assert!(masks.contains(&m));
        }
    }
}
