//! The paper's claims (SPEC §9) checked against our figures, and the statistical
//! comparisons behind them.
//!
//! Each claim has an explicit, written criterion, so "reproduced" is a checkable
//! statement, not an impression.

use crate::results::ResultEntry;
use crate::stats::{bootstrap_ci, fisher_exact, mann_whitney_u, median, MannWhitney};
use ftnav_learn::eval::ScenarioResult;
use serde::{Deserialize, Serialize};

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
    /// The metric ("distance_m", "coverage_cells" or "survival").
    pub metric: String,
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

fn metric(r: &ScenarioResult, name: &str) -> Vec<f64> {
    r.episodes
        .iter()
        .map(|e| match name {
            "distance_m" => e.distance,
            "coverage_cells" => f64::from(e.coverage_cells),
            _ => f64::from(e.steps_survived),
        })
        .collect()
}

/// Compares a metric of two results: medians with bootstrap intervals, Mann–Whitney U and
/// Cliff's δ.
pub fn compare_metric(
    title: &str,
    a: &ScenarioResult,
    b: &ScenarioResult,
    name: &str,
    seed: u64,
) -> Comparison {
    let (xa, xb) = (metric(a, name), metric(b, name));
    let ci = |x: &[f64], s: u64| {
        let (lo, hi) = bootstrap_ci(x, median, BOOTSTRAP_RESAMPLES, 0.95, s);
        [lo, hi]
    };
    let mw: MannWhitney = mann_whitney_u(&xa, &xb);
    Comparison {
        title: title.into(),
        a: label(a),
        b: label(b),
        metric: name.into(),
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
        metric: "survival".into(),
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

/// The results a claims table is computed from.
pub struct ClaimInputs<'a> {
    /// Looks up the test-maze entry of (policy, fault).
    pub entry: &'a dyn Fn(&str, &str) -> Option<&'a ResultEntry>,
    /// The name of the simple policy in the results (for example `paper-simple`).
    pub simple: &'a str,
    /// The name of the fault-tolerant policy in the results.
    pub fault_tolerant: &'a str,
    /// Best training score (mean return of the best candidate in a generation) of the
    /// simple and the fault-tolerant policy, if trained in this run.
    pub best_training: [Option<f64>; 2],
    /// Generations per hour of a paper-scale simple-policy training on this machine.
    pub generations_per_hour: Option<f64>,
    /// Threads used.
    pub threads: usize,
}

fn pct(x: f64) -> String {
    format!("{:.0}%", 100.0 * x)
}

/// The claims of SPEC §9 against our results.
pub fn claims(inp: &ClaimInputs) -> Vec<Claim> {
    let e = |p: &str, f: &str| (inp.entry)(p, f);
    let mut out = Vec::new();
    let mut push = |policy: &str,
                    fault: &str,
                    reported: &str,
                    criterion: &str,
                    ours: Option<(String, bool)>| {
        out.push(Claim {
            policy: policy.into(),
            fault: fault.into(),
            reported: reported.into(),
            criterion: criterion.into(),
            ours: ours.as_ref().map_or("not measured".into(), |o| o.0.clone()),
            reproduced: ours.map(|o| o.1),
        });
    };
    let s_none = e(inp.simple, "none");
    push(
        "simple",
        "none",
        "> 80% of episodes survive all 60 steps; most travel ~11 m",
        "survival ≥ 80% and median distance ≥ 9 m",
        s_none.map(|r| {
            (
                format!(
                    "{} survive, median {:.2} m",
                    pct(r.survival_rate),
                    r.distance_m.median
                ),
                r.survival_rate >= 0.8 && r.distance_m.median >= 9.0,
            )
        }),
    );
    push(
        "simple",
        "none",
        "best training reward 546.25 after ~1000 generations",
        "best generation score ≥ 546.25 × 0.8",
        inp.best_training[0].map(|b| (format!("best generation score {b:.2}"), b >= 0.8 * 546.25)),
    );
    push(
        "braitenberg",
        "none",
        "most episodes end early in collisions; coverage map without continuity",
        "survival < 50% and median steps survived < half the episode",
        e("braitenberg", "none").map(|r| {
            let half = r.steps_survived.histogram.bin_width * 3.0;
            (
                format!(
                    "{} survive, median {:.0} of {:.0} steps",
                    pct(r.survival_rate),
                    r.steps_survived.median,
                    2.0 * half
                ),
                r.survival_rate < 0.5 && r.steps_survived.median < half,
            )
        }),
    );
    let f_none = e(inp.fault_tolerant, "none");
    push(
        "fault-tolerant",
        "none",
        "~80% survive; ~11 m with ~1 m more spread than simple",
        "survival ≥ 70% and distance IQR larger than the simple policy's",
        f_none.zip(s_none).map(|(f, s)| {
            let iqr = |r: &ResultEntry| r.distance_m.q3 - r.distance_m.q1;
            (
                format!(
                    "{} survive, median {:.2} m, IQR {:.2} m (simple {:.2} m)",
                    pct(f.survival_rate),
                    f.distance_m.median,
                    iqr(f),
                    iqr(s)
                ),
                f.survival_rate >= 0.7 && iqr(f) > iqr(s),
            )
        }),
    );
    push(
        "fault-tolerant",
        "none",
        "training reward 158.375",
        "best generation score ≥ 158.375 × 0.8",
        inp.best_training[1].map(|b| (format!("best generation score {b:.2}"), b >= 0.8 * 158.375)),
    );
    let s_front = e(inp.simple, "front");
    push(
        "simple",
        "front",
        "fails in 100 of 100 episodes",
        "survival ≤ 5%",
        s_front.map(|r| {
            (
                format!("{} survive", pct(r.survival_rate)),
                r.survival_rate <= 0.05,
            )
        }),
    );
    push(
        "fault-tolerant",
        "front",
        "completes 50% of episodes; covers more area than simple",
        "survival ≥ 40% and mean coverage cells > simple's",
        e(inp.fault_tolerant, "front").zip(s_front).map(|(f, s)| {
            (
                format!(
                    "{} survive, {:.1} cells (simple {:.1})",
                    pct(f.survival_rate),
                    f.coverage_cells.mean,
                    s.coverage_cells.mean
                ),
                f.survival_rate >= 0.4 && f.coverage_cells.mean > s.coverage_cells.mean,
            )
        }),
    );
    let s_sides = e(inp.simple, "sides");
    push(
        "simple",
        "sides",
        "rarely collides, but spins in place: low coverage",
        "survival ≥ 50% and mean coverage ≤ half of its coverage without faults",
        s_sides.zip(s_none).map(|(r, n)| {
            (
                format!(
                    "{} survive, {:.1} cells (none: {:.1})",
                    pct(r.survival_rate),
                    r.coverage_cells.mean,
                    n.coverage_cells.mean
                ),
                r.survival_rate >= 0.5 && r.coverage_cells.mean <= 0.5 * n.coverage_cells.mean,
            )
        }),
    );
    push(
        "fault-tolerant",
        "sides",
        "explores, more uniform coverage, more collisions than simple",
        "mean coverage cells > simple's and survival < simple's",
        e(inp.fault_tolerant, "sides").zip(s_sides).map(|(f, s)| {
            (
                format!(
                    "{} survive, {:.1} cells (simple: {}, {:.1} cells)",
                    pct(f.survival_rate),
                    f.coverage_cells.mean,
                    pct(s.survival_rate),
                    s.coverage_cells.mean
                ),
                f.coverage_cells.mean > s.coverage_cells.mean && f.survival_rate < s.survival_rate,
            )
        }),
    );
    push(
        "training speed",
        "—",
        "700 CMA-ES generations per hour on 8 cores of a 3.2 GHz i7",
        "more generations per hour than the paper, on fewer cores",
        inp.generations_per_hour.map(|g| {
            (
                format!("{g:.0} generations per hour on {} threads", inp.threads),
                g > 700.0,
            )
        }),
    );
    out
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
        let entries = [
            entry("paper-simple", "none", 0.8, 9.0),
            entry("simple", "none", 0.79, 9.5),
        ];
        let find = |p: &str, f: &str| entries.iter().find(|e| e.policy == p && e.fault == f);
        let verdict = |simple: &'static str| {
            claims(&ClaimInputs {
                entry: &find,
                simple,
                fault_tolerant: "fault-tolerant",
                best_training: [None, None],
                generations_per_hour: None,
                threads: 2,
            })[0]
                .reproduced
        };
        assert_eq!(verdict("paper-simple"), Some(true));
        assert_eq!(verdict("simple"), Some(false));
        assert_eq!(verdict("absent"), None);
    }
}
