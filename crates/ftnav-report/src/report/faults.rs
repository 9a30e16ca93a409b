//! The report's sections on faults found without being told: the fault-tolerant policy with
//! ξ told and detected side by side, and the `realistic` fault battery (survival and
//! coverage per fault kind, detection per fault kind, survival against the onset step).

use super::common::{entries_table, grid_figure, pct, ReportError};
use crate::html::{Cell, HtmlReport, Table};
use crate::reproduction::{Measured, Reproduction};
use crate::results::ResultEntry;
use ftnav_learn::eval::{DetectionSummary, EpisodeRecord};
use ftnav_sim::faults::{FaultScenario, N_SENSORS};
use std::path::Path;

/// Bins of the onset step for the survival-against-onset table.
const ONSET_BINS: [(u32, u32); 6] = [(1, 9), (10, 19), (20, 29), (30, 39), (40, 49), (50, 59)];

/// A share, or "–" where nothing was measured.
fn opt_pct(v: Option<f64>) -> String {
    v.map_or("–".to_string(), pct)
}

/// The side-by-side table: the same policy and mask with ξ detected and told.
pub(super) fn told_and_detected(
    report: &mut HtmlReport,
    run: &Reproduction,
) -> Result<(), ReportError> {
    let data = &run.data;
    if data.told_held_out_results.is_empty() {
        return Ok(());
    }
    let s = report.section("Fault tolerance without being told");
    s.paragraph(
        "The paper's protocol tells the fault-tolerant policy which sensors work (ξ from the \
         simulator's truth). A robot has to find out: with ξ detected it is the online fault \
         detector's ξ̂, computed from the readings and the wheel commands alone. The same \
         policy in the seven masks of the held-out mazes, both ways; the detector's delay is \
         in readings after the fault's first reading (four readings per step of this policy).",
    );
    let mut t = Table::new([
        "policy",
        "fault",
        "survival (detected)",
        "survival (told)",
        "mean cells (detected)",
        "mean cells (told)",
        "flagged",
        "median delay",
        "false alarms / 1000",
    ]);
    t.caption("Held-out mazes: ξ detected against ξ told.");
    t.filterable(&["policy", "fault"])?;
    for told in &data.told_held_out_results {
        let Some(det) = data
            .held_out_results
            .iter()
            .find(|e| e.policy == told.policy && e.fault == told.fault)
        else {
            continue;
        };
        let d = &det.detection;
        t.row(vec![
            Cell::new(told.policy.clone()),
            Cell::new(told.fault.clone()),
            Cell::num(pct(det.survival_rate)),
            Cell::num(pct(told.survival_rate)),
            Cell::num(format!("{:.2}", det.coverage_cells.mean)),
            Cell::num(format!("{:.2}", told.coverage_cells.mean)),
            Cell::num(opt_pct(d.flagged_fraction)),
            Cell::num(
                d.delay_readings
                    .map_or("–".to_string(), |x| format!("{:.0}", x.median)),
            ),
            Cell::num(
                d.false_alarms_per_1000
                    .map_or("–".to_string(), |x| format!("{x:.2}")),
            ),
        ])?;
    }
    s.table(t);
    Ok(())
}

/// The scenario's kind and how its onset is set (`from the reset` or `random onset`).
fn kind_and_timing(name: &str) -> (&'static str, &'static str) {
    match FaultScenario::parse(name) {
        Ok(sc) => (
            sc.kind(),
            if sc.spec.has_random_onset() {
                "random onset"
            } else {
                "from the reset"
            },
        ),
        Err(_) => ("mixed", "from the reset"),
    }
}

/// A (policy, fault kind, onset) group of the battery.
type KindKey = (String, &'static str, &'static str);

/// Every (policy, kind, timing) of the battery, in first-seen order, with its results.
fn by_kind(measured: &[Measured]) -> Vec<(KindKey, Vec<&Measured>)> {
    let mut groups: Vec<(KindKey, Vec<&Measured>)> = Vec::new();
    for m in measured {
        let (kind, timing) = kind_and_timing(&m.raw.scenario.name);
        let key = (m.entry.policy.clone(), kind, timing);
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(m),
            None => groups.push((key, vec![m])),
        }
    }
    groups
}

/// Survival among the episodes still running when the fault began, by onset step.
fn survival_by_onset(episodes: &[&EpisodeRecord]) -> Vec<Option<(f64, usize)>> {
    ONSET_BINS
        .iter()
        .map(|&(lo, hi)| {
            let in_bin: Vec<bool> = episodes
                .iter()
                .filter_map(|e| {
                    let onset = (0..N_SENSORS).find_map(|i| e.detection[i].onset_step)?;
                    (lo..=hi).contains(&onset).then_some(!e.collided)
                })
                .collect();
            (!in_bin.is_empty()).then(|| {
                let survived = in_bin.iter().filter(|s| **s).count();
                (survived as f64 / in_bin.len() as f64, in_bin.len())
            })
        })
        .collect()
}

/// The `realistic` battery's section.
pub(super) fn realistic(
    report: &mut HtmlReport,
    dir: &Path,
    run: &Reproduction,
) -> Result<(), ReportError> {
    let measured = &run.realistic.0;
    if measured.is_empty() {
        return Ok(());
    }
    let s = report.section("Realistic faults (--faults realistic)");
    s.paragraph(format!(
        "Every policy against the {} scenarios of the realistic battery in the test maze, each \
         policy with its preset's ξ (the paper preset's told, the others' detected): the seven \
         masks, then dead, stuck (0.5, 1.5 and 4 m), frozen, dropout 0.5, intermittent 0.5, \
         noise σ 0.2 m, bias −0.25 m, drift 0.02 m per step and scale 0.7 on each sensor, and \
         a half-strength motor on each side, each from the reset and from a random step. \
         Rows pool the scenarios of one kind (the three sensors, or the two motors).",
        FaultScenario::realistic_battery().len()
    ));
    let mut t = kind_table()?;
    let mut grid_rows: Vec<ResultEntry> = Vec::new();
    for ((policy, kind, timing), group) in by_kind(measured) {
        let episodes: Vec<&EpisodeRecord> =
            group.iter().flat_map(|m| m.raw.episodes.iter()).collect();
        let n = episodes.len().max(1) as f64;
        let survival = episodes.iter().filter(|e| !e.collided).count() as f64 / n;
        let cells = episodes
            .iter()
            .map(|e| f64::from(e.coverage_cells))
            .sum::<f64>()
            / n;
        let map_cells = episodes.iter().map(|e| f64::from(e.map_cells)).sum::<f64>() / n;
        let d = DetectionSummary::pooled(
            group
                .iter()
                .map(|m| (&m.raw.scenario.spec, m.raw.episodes.as_slice())),
        );
        t.row(vec![
            Cell::new(policy.clone()),
            Cell::new(kind),
            Cell::new(timing),
            Cell::num(group.len().to_string()),
            Cell::num(pct(survival)),
            Cell::num(format!("{cells:.2}")),
            Cell::num(format!("{map_cells:.0}")),
            Cell::num(opt_pct(d.flagged_fraction)),
            Cell::num(
                d.delay_readings
                    .map_or("–".to_string(), |x| format!("{:.0}", x.median)),
            ),
            Cell::num(
                d.delay_readings
                    .map_or("–".to_string(), |x| format!("{:.0}", x.p90)),
            ),
            Cell::num(
                d.false_alarms_per_1000
                    .map_or("–".to_string(), |x| format!("{x:.2}")),
            ),
        ])?;
        if timing == "from the reset" {
            let mut e = group[0].entry.clone();
            e.fault = kind.to_string();
            e.survival_rate = survival;
            e.coverage_cells.mean = cells;
            e.map_cells.mean = map_cells;
            grid_rows.push(e);
        }
    }
    s.table(t);
    let f = grid_figure(
        dir,
        "realistic_grid",
        "Realistic faults from the reset: coverage (colour) and survival (text)",
        &grid_rows,
    )?;
    s.figure(
        &f,
        "Every policy against every fault kind from the reset (the three sensors pooled): \
         colour the mean cells of the 8 × 4 grid, text the survival, then the mean cells of the \
         8 × 4 grid and of the 80 × 40 map.",
    );
    s.table(onset_table(measured)?);
    s.table(entries_table(
        "Every scenario of the battery (test maze).",
        &run.data.realistic,
    )?);
    Ok(())
}

/// Survival against the onset step of the `realistic` battery's faults with a random onset.
fn onset_table(measured: &[Measured]) -> Result<Table, ReportError> {
    let mut header = vec!["policy".to_string(), "fault kind".to_string()];
    header.extend(ONSET_BINS.iter().map(|(lo, hi)| format!("onset {lo}–{hi}")));
    let mut onset = Table::new(header);
    onset.caption(
        "Survival against the onset step of the faults with a random onset: among the episodes \
         still running when the fault began, the share that survived (episodes in brackets).",
    );
    onset.filterable(&["policy", "fault kind"])?;
    for ((policy, kind, timing), group) in by_kind(measured) {
        if timing != "random onset" {
            continue;
        }
        let episodes: Vec<&EpisodeRecord> =
            group.iter().flat_map(|m| m.raw.episodes.iter()).collect();
        let mut row = vec![Cell::new(policy.clone()), Cell::new(kind)];
        row.extend(
            survival_by_onset(&episodes).into_iter().map(|b| {
                Cell::num(b.map_or("–".to_string(), |(s, n)| format!("{} ({n})", pct(s))))
            }),
        );
        onset.row(row)?;
    }
    Ok(onset)
}

/// The empty table of the `realistic` battery per fault kind.
fn kind_table() -> Result<Table, ReportError> {
    let mut t = Table::new([
        "policy",
        "fault kind",
        "onset",
        "scenarios",
        "survival",
        "mean cells (8×4)",
        "mean cells visited (80×40)",
        "flagged",
        "median delay",
        "p90 delay",
        "false alarms / 1000",
    ]);
    t.caption("Survival, coverage and detection per fault kind (test maze).");
    t.filterable(&["policy", "fault kind", "onset"])?;
    Ok(t)
}
