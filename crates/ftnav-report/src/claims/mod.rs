//! The paper's claims (SPEC §9) checked against our figures, and the statistical
//! comparisons behind them.
//!
//! Each claim has an explicit, written criterion, so "reproduced" is a checkable
//! statement, not an impression.

mod table;

use crate::key::PolicyKey;
use crate::results::ResultEntry;
use crate::stats::{bootstrap_ci, fisher_exact, mann_whitney_u, median, MannWhitney};
use ftnav_learn::eval::{EpisodeRecord, ScenarioResult};
use ftnav_learn::policy::file::Architecture;
use ftnav_learn::preset::Preset;
use ftnav_sim::faults::Mask;
use serde::{Deserialize, Serialize};
pub use table::{verdict, Bound, ClaimSpec, Condition, Facts, Metric, Relation, Role, CLAIMS};

/// Resamples of the bootstrap intervals.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// A two-sample comparison of one metric between two (policy, fault) results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// What is compared, e.g. "fault-tolerant vs simple, front dead".
    pub title: String,
    /// Label of the first sample.
    pub a: String,
    /// Label of the second sample.
    pub b: String,
    /// The metric compared.
    pub metric: ComparedMetric,
    /// Median of the metric in a (survival: the rate).
    pub median_a: f64,
    /// Bootstrap 95 % interval of that median (survival: Wilson interval).
    pub ci95_a: [f64; 2],
    /// Median of the metric in b.
    pub median_b: f64,
    /// Bootstrap 95 % interval of that median.
    pub ci95_b: [f64; 2],
    /// Two-sided p-value (Mann–Whitney U for metrics, Fisher's exact test for survival).
    pub p_value: f64,
    /// Effect size: Cliff's δ for metrics (positive: a larger), difference of rates for
    /// survival.
    pub effect: f64,
    /// Name of the test.
    pub test: String,
}

/// A per-episode quantity two results are compared on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ComparedMetric {
    /// Whether the episode ended without a collision (1 or 0).
    #[serde(rename = "survival")]
    Survival,
    /// Distance travelled, metres.
    #[serde(rename = "distance_m")]
    Distance,
    /// Cells of the 8 × 4 reward grid visited.
    #[serde(rename = "coverage_cells")]
    Coverage,
}

impl ComparedMetric {
    /// Its name in `results.json` and the report.
    pub fn name(self) -> &'static str {
        match self {
            ComparedMetric::Survival => "survival",
            ComparedMetric::Distance => "distance_m",
            ComparedMetric::Coverage => "coverage_cells",
        }
    }

    /// The quantity of one episode.
    pub fn of(self, e: &EpisodeRecord) -> f64 {
        match self {
            ComparedMetric::Survival => f64::from(u8::from(!e.collided)),
            ComparedMetric::Distance => e.distance,
            ComparedMetric::Coverage => f64::from(e.coverage_cells),
        }
    }

    fn samples(self, r: &ScenarioResult) -> Vec<f64> {
        r.episodes.iter().map(|e| self.of(e)).collect()
    }
}

/// Compares a metric of two results: medians with bootstrap intervals, Mann–Whitney U and
/// Cliff's δ.
pub fn compare_metric(
    title: &str,
    a: &ScenarioResult,
    b: &ScenarioResult,
    metric: ComparedMetric,
    seed: u64,
) -> Comparison {
    let (xa, xb) = (metric.samples(a), metric.samples(b));
    let ci = |x: &[f64], s: u64| {
        let (lo, hi) = bootstrap_ci(x, median, BOOTSTRAP_RESAMPLES, 0.95, s);
        [lo, hi]
    };
    let mw: MannWhitney = mann_whitney_u(&xa, &xb);
    Comparison {
        title: title.into(),
        a: label(a),
        b: label(b),
        metric,
        median_a: median(&xa),
        ci95_a: ci(&xa, seed),
        median_b: median(&xb),
        ci95_b: ci(&xb, seed ^ 1),
        p_value: mw.p_value,
        effect: mw.cliffs_delta,
        test: "Mann–Whitney U (Cliff's δ)".into(),
    }
}

/// Compares survival: rates with Wilson intervals, Fisher's exact test, difference of rates.
pub fn compare_survival(
    title: &str,
    a: &ScenarioResult,
    ea: &ResultEntry,
    b: &ScenarioResult,
    eb: &ResultEntry,
) -> Comparison {
    let survived = |r: &ScenarioResult| r.episodes.iter().filter(|e| !e.collided).count() as u64;
    let (sa, sb) = (survived(a), survived(b));
    let (na, nb) = (a.episodes.len() as u64, b.episodes.len() as u64);
    Comparison {
        title: title.into(),
        a: label(a),
        b: label(b),
        metric: ComparedMetric::Survival,
        median_a: ea.survival_rate,
        ci95_a: ea.survival_ci95,
        median_b: eb.survival_rate,
        ci95_b: eb.survival_ci95,
        p_value: fisher_exact(sa, na - sa, sb, nb - sb),
        effect: ea.survival_rate - eb.survival_rate,
        test: "Fisher's exact test (difference of rates)".into(),
    }
}

fn label(r: &ScenarioResult) -> String {
    format!("{} / {}", r.policy, r.scenario.name)
}

/// One row of the claims table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// The policy the claim is about.
    pub policy: String,
    /// The fault scenario.
    pub fault: String,
    /// What the paper reports.
    pub reported: String,
    /// Our criterion for "reproduced".
    pub criterion: String,
    /// Our figure.
    pub ours: String,
    /// Whether our figure meets the criterion (`None` if it could not be measured).
    pub reproduced: Option<bool>,
}

/// One row of the claims table with a verdict per training preset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClaimRow {
    /// The policy the claim is about (its role: `simple`, `fault-tolerant`, ...).
    pub policy: String,
    /// The fault scenario.
    pub fault: String,
    /// What the paper reports.
    pub reported: String,
    /// Our criterion for "reproduced".
    pub criterion: String,
    /// Our figure and verdict with each preset's policies.
    pub verdicts: Vec<Verdict>,
}

/// A claim's verdict with one preset's policies.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// The training preset.
    pub preset: String,
    /// Our figure.
    pub ours: String,
    /// Whether it meets the criterion (`None` if it could not be measured).
    pub reproduced: Option<bool>,
}

/// Joins the claims of several presets (each from [`claims`], so in the same order) into
/// rows with one verdict per preset.
pub fn claim_table(per_preset: &[(&str, Vec<Claim>)]) -> Vec<ClaimRow> {
    let Some((_, first)) = per_preset.first() else {
        return Vec::new();
    };
    first
        .iter()
        .enumerate()
        .map(|(i, c)| ClaimRow {
            policy: c.policy.clone(),
            fault: c.fault.clone(),
            reported: c.reported.clone(),
            criterion: c.criterion.clone(),
            verdicts: per_preset
                .iter()
                .map(|(preset, cs)| Verdict {
                    preset: (*preset).to_string(),
                    ours: cs[i].ours.clone(),
                    reproduced: cs[i].reproduced,
                })
                .collect(),
        })
        .collect()
}

/// The results a claims table is computed from, for one preset's policies.
pub struct ClaimInputs<'a, 'e> {
    /// The preset whose learned policies the claims are checked on.
    pub preset: Preset,
    /// Looks up the test-maze entry of (policy, mask).
    pub entry: &'a dyn Fn(PolicyKey, Mask) -> Option<&'e ResultEntry>,
    /// Best training score (mean return of the best candidate in a generation) of an
    /// architecture, if its training history is known.
    pub best_training: &'a dyn Fn(Architecture) -> Option<f64>,
    /// Whether an architecture trained with a reward other than SPEC §5's: its training
    /// score is then not comparable with the paper's, and its training-reward claim is
    /// not judged.
    pub shaped_reward: &'a dyn Fn(Architecture) -> bool,
    /// Generations per hour of a paper-scale simple-policy training on this machine.
    pub generations_per_hour: Option<f64>,
    /// Threads used.
    pub threads: usize,
}

impl ClaimInputs<'_, '_> {
    /// The architecture of a learned role.
    fn architecture(role: Role) -> Option<Architecture> {
        match role {
            Role::Simple => Some(Architecture::Simple),
            Role::FaultTolerant => Some(Architecture::FaultTolerant),
            Role::Braitenberg => None,
        }
    }

    /// Whether `spec` judges the training score of a policy trained with a shaped reward.
    fn judges_shaped_training(&self, spec: &ClaimSpec) -> bool {
        spec.conditions
            .iter()
            .any(|c| c.metric == Metric::BestTrainingScore)
            && Self::architecture(spec.role).is_some_and(|a| (self.shaped_reward)(a))
    }

    fn key(&self, role: Role) -> PolicyKey {
        match role {
            Role::Simple => PolicyKey::Learned(self.preset, Architecture::Simple),
            Role::FaultTolerant => PolicyKey::Learned(self.preset, Architecture::FaultTolerant),
            Role::Braitenberg => PolicyKey::BuiltIn(ftnav_learn::policy::BuiltIn::Braitenberg),
        }
    }
}

impl Facts for ClaimInputs<'_, '_> {
    fn value(&self, role: Role, mask: Mask, metric: Metric) -> Option<f64> {
        match metric {
            Metric::BestTrainingScore => match Self::architecture(role) {
                Some(a) if !(self.shaped_reward)(a) => (self.best_training)(a),
                _ => None,
            },
            Metric::GenerationsPerHour => self.generations_per_hour,
            _ => metric.of_entry((self.entry)(self.key(role), mask)?),
        }
    }

    fn threads(&self) -> usize {
        self.threads
    }
}

/// The claims of SPEC §9 ([`CLAIMS`]) against one preset's results.
pub fn claims(inputs: &ClaimInputs) -> Vec<Claim> {
    CLAIMS
        .iter()
        .map(|spec| {
            let reproduced = verdict(spec, inputs);
            let ours = reproduced
                .and_then(|_| (spec.shown)(inputs))
                .unwrap_or_else(|| {
                    if inputs.judges_shaped_training(spec) {
                        "not comparable: trained with a shaped reward".into()
                    } else {
                        "not measured".into()
                    }
                });
            Claim {
                policy: spec.role_name().into(),
                fault: spec.mask.map_or("—", Mask::name).into(),
                reported: spec.reported.into(),
                criterion: spec.criterion.into(),
                ours,
                reproduced,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn claim(ours: &str, reproduced: Option<bool>) -> Claim {
        Claim {
            policy: "simple".into(),
            fault: "none".into(),
            reported: "> 80%".into(),
            criterion: "survival ≥ 80%".into(),
            ours: ours.into(),
            reproduced,
        }
    }

    #[test]
    fn compared_metrics_are_written_under_their_names() {
        for m in [
            ComparedMetric::Survival,
            ComparedMetric::Distance,
            ComparedMetric::Coverage,
        ] {
            let json = serde_json::to_string(&m).unwrap();
            assert_eq!(json, format!("\"{}\"", m.name()));
            assert_eq!(serde_json::from_str::<ComparedMetric>(&json).unwrap(), m);
        }
        assert!(serde_json::from_str::<ComparedMetric>("\"distance\"").is_err());
    }

    #[test]
    fn the_claim_table_has_one_verdict_per_preset_in_order() {
        let rows = claim_table(&[
            ("ftnav", vec![claim("90% survive", Some(true))]),
            ("paper", vec![claim("78% survive", Some(false))]),
        ]);
        assert_eq!(rows.len(), 1);
        let r = &rows[0];
        assert_eq!((r.policy.as_str(), r.fault.as_str()), ("simple", "none"));
        let got: Vec<(&str, &str, Option<bool>)> = r
            .verdicts
            .iter()
            .map(|v| (v.preset.as_str(), v.ours.as_str(), v.reproduced))
            .collect();
        assert_eq!(
            got,
            [
                ("ftnav", "90% survive", Some(true)),
                ("paper", "78% survive", Some(false))
            ]
        );
        assert!(claim_table(&[]).is_empty());
    }

    #[test]
    fn claims_look_up_the_presets_policy_names() {
        use crate::results::ResultEntry;
        // Boundaries: 80 % and 9 m are enough.
        let entry = |policy: &str, fault: &str, survival: f64, median: f64| -> ResultEntry {
            let mut e = crate::figures::testutil::entry(policy, fault, vec![0; 6], survival);
            e.distance_m.median = median;
            e
        };
        let paper = Preset::Paper.policy_name(Architecture::Simple);
        let ftnav = Preset::Ftnav.policy_name(Architecture::Simple);
        let none = Mask::None.name();
        let entries = [entry(paper, none, 0.8, 9.0), entry(ftnav, none, 0.79, 9.5)];
        let find = |k: PolicyKey, m: Mask| {
            entries
                .iter()
                .find(|e| e.policy == k.name() && e.fault == m.name())
        };
        let no_training = |_: Architecture| None;
        let spec_reward = |_: Architecture| false;
        let verdict = |preset: Preset| {
            claims(&ClaimInputs {
                preset,
                entry: &find,
                best_training: &no_training,
                shaped_reward: &spec_reward,
                generations_per_hour: None,
                threads: 2,
            })
        };
        assert_eq!(verdict(Preset::Paper)[0].reproduced, Some(true));
        assert_eq!(verdict(Preset::Ftnav)[0].reproduced, Some(false));
        // Unmeasured claims say so.
        let c = &verdict(Preset::Paper)[1];
        assert_eq!((c.reproduced, c.ours.as_str()), (None, "not measured"));
        // A training score under a shaped reward is not judged, however high.
        let high = |_: Architecture| Some(1e6);
        let shaped = |a: Architecture| a == Architecture::Simple;
        let c = claims(&ClaimInputs {
            preset: Preset::Ftnav,
            entry: &find,
            best_training: &high,
            shaped_reward: &shaped,
            generations_per_hour: None,
            threads: 2,
        });
        assert_eq!(
            (c[1].reproduced, c[1].ours.as_str()),
            (None, "not comparable: trained with a shaped reward")
        );
        // The fault-tolerant policy's training claim is judged on its unshaped score.
        assert_eq!(c[4].reproduced, Some(true));
    }
}
