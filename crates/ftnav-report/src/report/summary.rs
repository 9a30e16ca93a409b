//! What the study found, in words made from its numbers: the verdicts per preset and the
//! paragraph of the report's first screen.

use super::common::pct;
use crate::claims::ClaimRow;
use crate::reproduction::PresetInfo;
use crate::results::ResultEntry;
use ftnav_sim::faults::Mask;

/// A (policy, fault) whose episodes visit on average fewer distinct cells of the 80 × 40
/// map than this stays near its start: at full speed an episode crosses about a hundred,
/// circling on the spot about ten (docs/DECISIONS.md, "Exploring, not just moving").
pub const FEW_MAP_CELLS: f64 = 30.0;

/// Survival at or above which a (policy, fault) that stays near its start is said to
/// survive by staying put.
const SURVIVES: f64 = 0.5;

/// The verdicts of one preset's claims.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VerdictCount {
    /// Claims reproduced.
    pub reproduced: usize,
    /// Claims not reproduced.
    pub not_reproduced: usize,
    /// Claims that could not be measured.
    pub not_measured: usize,
}

impl VerdictCount {
    /// Every claim counted.
    pub fn total(&self) -> usize {
        self.reproduced + self.not_reproduced + self.not_measured
    }
}

/// The verdicts of the preset in column `preset` of the claims table.
pub fn verdict_count(claims: &[ClaimRow], preset: usize) -> VerdictCount {
    let mut n = VerdictCount {
        reproduced: 0,
        not_reproduced: 0,
        not_measured: 0,
    };
    for c in claims {
        match c.verdicts.get(preset).and_then(|v| v.reproduced) {
            Some(true) => n.reproduced += 1,
            Some(false) => n.not_reproduced += 1,
            None => n.not_measured += 1,
        }
    }
    n
}

/// Whether an entry's episodes stay near their start (fewer than [`FEW_MAP_CELLS`]
/// distinct map cells on average).
pub fn stays_put(e: &ResultEntry) -> bool {
    e.map_cells.mean < FEW_MAP_CELLS
}

/// The paragraph of the first screen: the verdicts per preset; without faults and with
/// the front sensor dead, which policy survives most often and which covers the most
/// ground; and which results survive by staying near their start. `results` are one
/// maze's entries, `grid_cells` the cells of the reward grid (32).
pub fn findings(
    presets: &[PresetInfo],
    claims: &[ClaimRow],
    results: &[ResultEntry],
    grid_cells: usize,
) -> String {
    let mut out = vec![verdict_sentence(presets, claims)];
    for (mask, when) in [
        (Mask::None, "With every sensor working"),
        (Mask::Front, "With the front sensor dead"),
    ] {
        let cell: Vec<&ResultEntry> = results.iter().filter(|e| e.fault == mask.name()).collect();
        if let Some(s) = leaders_sentence(when, &cell, grid_cells) {
            out.push(s);
        }
    }
    if !results.is_empty() {
        out.push(stayers_sentence(results));
    }
    out.join(" ")
}

fn verdict_sentence(presets: &[PresetInfo], claims: &[ClaimRow]) -> String {
    let counts: Vec<String> = presets
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let n = verdict_count(claims, i);
            let unmeasured = if n.not_measured > 0 {
                format!(" ({} not measured)", n.not_measured)
            } else {
                String::new()
            };
            format!(
                "the {} preset's policies reproduce {}{unmeasured}",
                p.preset, n.reproduced
            )
        })
        .collect();
    format!(
        "Of the paper's {} claims, {}.",
        claims.len(),
        join_and(&counts)
    )
}

/// "a", "a and b", "a, b and c".
fn join_and(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}

fn coverage_words(e: &ResultEntry, grid_cells: usize) -> String {
    format!(
        "{:.1} of {grid_cells} cells, {:.0} distinct map cells",
        e.coverage_cells.mean, e.map_cells.mean
    )
}

/// Who survives most often and who covers the most among one fault's entries.
fn leaders_sentence(when: &str, cell: &[&ResultEntry], grid_cells: usize) -> Option<String> {
    let by = |key: fn(&ResultEntry) -> (f64, f64)| {
        cell.iter().copied().max_by(|a, b| {
            key(a)
                .partial_cmp(&key(b))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
    };
    let safest = by(|e| (e.survival_rate, e.coverage_cells.mean))?;
    let explorer = by(|e| (e.coverage_cells.mean, e.survival_rate))?;
    Some(if safest.policy == explorer.policy {
        format!(
            "{when}, {} both survives most often ({}) and covers the most ground ({}).",
            safest.policy,
            pct(safest.survival_rate),
            coverage_words(safest, grid_cells)
        )
    } else {
        format!(
            "{when}, {} survives most often ({}) but visits {}; {} covers the most ground ({}) \
             and survives {}.",
            safest.policy,
            pct(safest.survival_rate),
            coverage_words(safest, grid_cells),
            explorer.policy,
            coverage_words(explorer, grid_cells),
            pct(explorer.survival_rate)
        )
    })
}

/// The results that survive by staying near their start, by policy.
fn stayers_sentence(results: &[ResultEntry]) -> String {
    let stayers: Vec<&ResultEntry> = results
        .iter()
        .filter(|e| e.survival_rate >= SURVIVES && stays_put(e))
        .collect();
    if stayers.is_empty() {
        return format!(
            "Every (policy, fault) that survives {} of its episodes or more visits at least {} \
             distinct map cells: no policy survives by staying put.",
            pct(SURVIVES),
            FEW_MAP_CELLS
        );
    }
    let mut policies: Vec<(&str, usize, usize)> = Vec::new();
    for e in &stayers {
        let of = results.iter().filter(|r| r.policy == e.policy).count();
        match policies.iter_mut().find(|(p, _, _)| *p == e.policy) {
            Some(p) => p.1 += 1,
            None => policies.push((&e.policy, 1, of)),
        }
    }
    let named: Vec<String> = policies
        .iter()
        .map(|(p, k, of)| format!("{p} in {k} of its {of} faults"))
        .collect();
    format!(
        "{} of the {} (policy, fault) results survive {} of their episodes or more while \
         visiting fewer than {} distinct map cells ({}): they stay near their start, so their \
         survival is not exploration (hollow points in the figure).",
        stayers.len(),
        results.len(),
        pct(SURVIVES),
        FEW_MAP_CELLS,
        join_and(&named)
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::claims::Verdict;
    use crate::figures::testutil::entry;

    fn presets() -> Vec<PresetInfo> {
        ["ftnav", "paper"]
            .iter()
            .map(|p| PresetInfo {
                preset: (*p).into(),
                changes: String::new(),
                simple: format!("{p}-simple"),
                fault_tolerant: format!("{p}-ft"),
            })
            .collect()
    }

    fn claim(verdicts: [Option<bool>; 2]) -> ClaimRow {
        ClaimRow {
            policy: "simple".into(),
            fault: "none".into(),
            reported: String::new(),
            criterion: String::new(),
            verdicts: verdicts
                .iter()
                .zip(["ftnav", "paper"])
                .map(|(&reproduced, preset)| Verdict {
                    preset: preset.into(),
                    ours: String::new(),
                    reproduced,
                })
                .collect(),
        }
    }

    fn result(policy: &str, fault: &str, survival: f64, cells: f64, map: f64) -> ResultEntry {
        let mut e = entry(policy, fault, vec![1; 6], survival);
        e.coverage_cells.mean = cells;
        e.map_cells.mean = map;
        e
    }

    /// A study where the paper preset's fault-tolerant policy circles.
    fn circling() -> (Vec<ClaimRow>, Vec<ResultEntry>) {
        let claims = vec![
            claim([Some(true), Some(false)]),
            claim([Some(true), Some(true)]),
            claim([None, Some(false)]),
        ];
        let results = vec![
            result("simple", "none", 0.87, 5.7, 120.0),
            result("fault-tolerant", "none", 0.94, 4.3, 95.0),
            result("paper-fault-tolerant", "none", 0.99, 1.6, 11.0),
            result("simple", "front", 0.2, 1.8, 25.0),
            result("fault-tolerant", "front", 0.75, 3.9, 80.0),
            result("paper-fault-tolerant", "front", 0.97, 1.4, 10.0),
        ];
        (claims, results)
    }

    #[test]
    fn verdicts_are_counted_per_preset() {
        let (claims, _) = circling();
        let n = verdict_count(&claims, 0);
        assert_eq!((n.reproduced, n.not_reproduced, n.not_measured), (2, 0, 1));
        assert_eq!(verdict_count(&claims, 1).reproduced, 1);
        assert_eq!(verdict_count(&claims, 1).total(), 3);
        // A preset beyond the table's columns has nothing measured.
        assert_eq!(verdict_count(&claims, 5).not_measured, 3);
    }

    #[test]
    fn the_paragraph_names_the_safest_the_widest_and_the_circlers() {
        let (claims, results) = circling();
        let text = findings(&presets(), &claims, &results, 32);
        assert!(
            text.starts_with(
                "Of the paper's 3 claims, the ftnav preset's policies reproduce 2 (1 not \
                 measured) and the paper preset's policies reproduce 1."
            ),
            "{text}"
        );
        assert!(
            text.contains(
                "With every sensor working, paper-fault-tolerant survives most often (99%) but \
                 visits 1.6 of 32 cells, 11 distinct map cells; simple covers the most ground"
            ),
            "{text}"
        );
        assert!(
            text.contains(
                "With the front sensor dead, paper-fault-tolerant survives most often (97%)"
            ),
            "{text}"
        );
        assert!(
            text.contains("fault-tolerant covers the most ground (3.9 of 32 cells, 80 distinct map cells) and survives 75%"),
            "{text}"
        );
        assert!(
            text.contains("2 of the 6 (policy, fault) results survive 50% of their episodes or more while visiting fewer than 30 distinct map cells (paper-fault-tolerant in 2 of its 2 faults)"),
            "{text}"
        );
    }

    #[test]
    fn the_paragraph_changes_with_the_results() {
        let (claims, results) = circling();
        let before = findings(&presets(), &claims, &results, 32);
        // Another study: every claim reproduced, the circling policy now explores and the
        // fault-tolerant one is both safest and widest with the front dead.
        let claims2 = vec![claim([Some(true), Some(true)]); 3];
        let mut results2 = results.clone();
        results2[2] = result("paper-fault-tolerant", "none", 0.5, 3.0, 70.0);
        results2[5] = result("paper-fault-tolerant", "front", 0.4, 2.0, 60.0);
        let after = findings(&presets(), &claims2, &results2, 32);
        assert_ne!(before, after);
        assert!(after.contains("the ftnav preset's policies reproduce 3 and the paper preset's policies reproduce 3"), "{after}");
        assert!(
            after.contains("With the front sensor dead, fault-tolerant both survives most often (75%) and covers the most ground"),
            "{after}"
        );
        assert!(
            after.contains("no policy survives by staying put"),
            "{after}"
        );
        assert!(!after.contains("paper-fault-tolerant in"), "{after}");
    }

    #[test]
    fn one_preset_and_no_results_still_read() {
        let (claims, _) = circling();
        let text = findings(&presets()[..1], &claims, &[], 32);
        assert_eq!(
            text,
            "Of the paper's 3 claims, the ftnav preset's policies reproduce 2 (1 not measured)."
        );
        assert_eq!(
            join_and(&["a".into(), "b".into(), "c".into()]),
            "a, b and c"
        );
    }
}
