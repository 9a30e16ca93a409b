//! The report's first screen: the verdicts per preset, what the study found in words,
//! links to the replays of the most telling episodes, and survival against coverage of
//! every (policy, fault) in one figure.

use super::common::{fig, ReportError};
use super::sections::{CLAIMS_HEADING, EVALUATION_HEADING};
use super::summary::{findings, verdict_count, FEW_MAP_CELLS};
use crate::figures::survival_coverage;
use crate::html::{anchor, escape, Cell, CellClass, HtmlReport, Table};
use crate::key::PolicyKey;
use crate::reproduction::Reproduction;
use ftnav_learn::eval::ScenarioResult;
use ftnav_learn::policy::file::Architecture;
use ftnav_sim::faults::Mask;
use std::fmt::Write as _;
use std::path::Path;

/// The short label of a fault in the first screen's figure: the initials of the dead
/// sensors (`none` → `N`, `front+left` → `FL`, `sides` → `S`).
pub(super) fn fault_initials(fault: &str) -> String {
    fault
        .split('+')
        .filter_map(|part| part.chars().next())
        .flat_map(char::to_uppercase)
        .collect()
}

/// Adds the first screen to `report`, its figure written into `dir`.
pub(super) fn first_screen(
    report: &mut HtmlReport,
    dir: &Path,
    run: &Reproduction,
) -> Result<(), ReportError> {
    let data = &run.data;
    let g = report.glance();
    let text = g.text();
    text.table(verdicts_table(data)?);
    text.raw_html(format!(
        "<p class=\"glance-links\">The claims one by one: <a href=\"#{}\">the claims table</a>; \
         every number: <a href=\"#{}\">the evaluation tables</a>.</p>\n",
        anchor(CLAIMS_HEADING),
        anchor(EVALUATION_HEADING)
    ));
    let grid_cells = data.sim.reward.grid_cols * data.sim.reward.grid_rows;
    text.paragraph(findings(
        &data.presets,
        &data.claims,
        &data.results,
        grid_cells,
    ));
    if data.results.is_empty() {
        return Ok(());
    }
    let labels: Vec<String> = data
        .results
        .iter()
        .map(|e| fault_initials(&e.fault))
        .collect();
    let points: Vec<(&str, &crate::results::ResultEntry)> = labels
        .iter()
        .map(String::as_str)
        .zip(&data.results)
        .collect();
    let f = fig(
        "survival against coverage",
        survival_coverage(
            dir,
            "glance",
            "Survival against coverage, test maze",
            &points,
            FEW_MAP_CELLS,
        ),
    )?;
    let key: Vec<String> = {
        let mut seen: Vec<&str> = Vec::new();
        for e in &data.results {
            if !seen.contains(&e.fault.as_str()) {
                seen.push(&e.fault);
            }
        }
        seen.iter()
            .map(|f| format!("{} {f}", fault_initials(f)))
            .collect()
    };
    g.aside().figure(
        &f,
        format!(
            "Every policy in every fault mask ({}): survival with its Wilson 95% interval \
             against the cells of the 8 × 4 grid an episode visits. Hollow: fewer than {} \
             distinct 10 cm map cells per episode on average.",
            key.join(", "),
            FEW_MAP_CELLS
        ),
    );
    let links = replay_links(run);
    if !links.is_empty() {
        g.aside().raw_html(links);
    }
    Ok(())
}

/// One row per preset: how many of the claims its policies reproduce.
fn verdicts_table(data: &crate::reproduction::ReproduceData) -> Result<Table, ReportError> {
    let mut t = Table::new(["preset", "reproduced", "not reproduced", "not measured"]);
    t.caption(format!(
        "Verdicts on the paper's {} claims, per training preset",
        data.claims.len()
    ));
    for (i, p) in data.presets.iter().enumerate() {
        let n = verdict_count(&data.claims, i);
        let class = if n.reproduced == n.total() {
            CellClass::Reproduced
        } else if n.reproduced == 0 {
            CellClass::NotReproduced
        } else {
            CellClass::Partial
        };
        t.row([
            Cell::new(p.preset.clone()),
            Cell::marked(format!("{} of {}", n.reproduced, n.total()), class),
            Cell::num(n.not_reproduced.to_string()),
            Cell::num(n.not_measured.to_string()),
        ])?;
    }
    Ok(t)
}

/// The recorded episode of `a` to show beside the same start of `b`: the first where `a`
/// survives and `b` collides, else the first where `a` survives, else the first.
/// Returns its position among the recorded episodes.
fn telling_episode(a: &ScenarioResult, b: &ScenarioResult) -> Option<usize> {
    let n = a.move_logs.len().min(a.trajectories.len());
    if n == 0 {
        return None;
    }
    let collided_b = |index: u32| {
        b.trajectories
            .iter()
            .find(|t| t.index == index)
            .map(|t| t.collided)
    };
    let ts = &a.trajectories[..n];
    ts.iter()
        .position(|t| !t.collided && collided_b(t.index) == Some(true))
        .or_else(|| ts.iter().position(|t| !t.collided))
        .or(Some(0))
}

/// Position of the recorded episode with this index, if it was recorded with a move log.
fn recorded(r: &ScenarioResult, index: u32) -> Option<usize> {
    let n = r.move_logs.len().min(r.trajectories.len());
    r.trajectories[..n].iter().position(|t| t.index == index)
}

/// What one episode did, in a few words.
fn episode_words(r: &ScenarioResult, index: u32) -> String {
    let Some(e) = r.episodes.iter().find(|e| e.index == index) else {
        return String::new();
    };
    let fate = if e.collided {
        let steps = if e.steps_survived == 1 {
            "step"
        } else {
            "steps"
        };
        format!("collides after {} {steps}", e.steps_survived)
    } else {
        "survives".to_string()
    };
    let plural = |n: u32, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
    format!(
        "{fate}, {}, {}",
        plural(e.coverage_cells, "cell", "cells"),
        plural(e.map_cells, "map cell", "map cells")
    )
}

fn replay_link(r: &ScenarioResult, position: usize, text: &str) -> String {
    format!(
        "<a href=\"#{}\" class=\"replay-link\" data-replay-policy=\"{}\" data-replay-fault=\"{}\" \
         data-replay-episode=\"{position}\">{}</a>",
        anchor(crate::replay::REPORT_HEADING),
        escape(&r.policy),
        escape(&r.scenario.name),
        escape(text)
    )
}

/// Links into the replay section: per preset, its fault-tolerant policy with the front
/// sensor dead in a telling episode, and its simple policy from the same start.
fn replay_links(run: &Reproduction) -> String {
    let mut items = Vec::new();
    let presets: Vec<_> = run
        .test
        .0
        .iter()
        .filter_map(|m| match m.policy {
            PolicyKey::Learned(p, Architecture::FaultTolerant) => Some(p),
            _ => None,
        })
        .fold(Vec::new(), |mut v, p| {
            if !v.contains(&p) {
                v.push(p);
            }
            v
        });
    for p in presets {
        let ft = PolicyKey::Learned(p, Architecture::FaultTolerant);
        let simple = PolicyKey::Learned(p, Architecture::Simple);
        let (Some(a), Some(b)) = (
            run.test.get(ft, Mask::Front),
            run.test.get(simple, Mask::Front),
        ) else {
            continue;
        };
        let (a, b) = (&a.raw, &b.raw);
        let Some(i) = telling_episode(a, b) else {
            continue;
        };
        let index = a.trajectories[i].index;
        let mut item = replay_link(
            a,
            i,
            &format!(
                "{}, front dead, episode {index}: {}",
                a.policy,
                episode_words(a, index)
            ),
        );
        if let Some(j) = recorded(b, index) {
            let _ = write!(
                item,
                " — beside {}",
                replay_link(
                    b,
                    j,
                    &format!(
                        "{} from the same start: {}",
                        b.policy,
                        episode_words(b, index)
                    )
                )
            );
        }
        items.push(format!("<li>{item}</li>"));
    }
    if items.is_empty() {
        return String::new();
    }
    format!(
        "<p class=\"replay-links\">Replays of telling episodes (same start, front sensor dead):</p>\n<ul class=\"replay-links\">\n{}\n</ul>\n",
        items.join("\n")
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftnav_learn::eval::Trajectory;
    use ftnav_sim::coverage::CoverageGrid;
    use ftnav_sim::faults::FaultScenario;
    use ftnav_sim::geom::Aabb;
    use ftnav_sim::record::MoveLog;
    use ftnav_sim::Vec2;

    /// A result whose recorded episodes (indices 0, 1, 2, …) collided as given.
    fn recorded_result(policy: &str, collided: &[bool]) -> ScenarioResult {
        ScenarioResult {
            policy: policy.into(),
            scenario: FaultScenario::parse("front").unwrap(),
            xi: Default::default(),
            steps_per_episode: 60,
            step_seconds: 4.0,
            episodes: Vec::new(),
            coverage_map: CoverageGrid::new(
                Aabb::new(Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0)),
                1,
                1,
            ),
            trajectories: collided
                .iter()
                .enumerate()
                .map(|(i, &collided)| Trajectory {
                    maze_seed: 2019,
                    index: i as u32,
                    collided,
                    poses: Vec::new(),
                    readings_at: Vec::new(),
                })
                .collect(),
            move_logs: vec![MoveLog::default(); collided.len()],
        }
    }

    #[test]
    fn the_telling_episode_is_one_the_first_survives_and_the_second_does_not() {
        let ft = recorded_result("ft", &[true, false, false, false]);
        let simple = recorded_result("simple", &[true, false, true, true]);
        // Episode 1: both survive; episode 2: ft survives, simple collides.
        assert_eq!(telling_episode(&ft, &simple), Some(2));
        // No such start: the first that ft survives.
        let safe = recorded_result("simple", &[false; 4]);
        assert_eq!(telling_episode(&ft, &safe), Some(1));
        // Nothing survives: the first; nothing recorded: none.
        let crash = recorded_result("ft", &[true, true]);
        assert_eq!(telling_episode(&crash, &simple), Some(0));
        assert_eq!(telling_episode(&recorded_result("ft", &[]), &simple), None);
        assert_eq!(recorded(&simple, 3), Some(3));
        assert_eq!(recorded(&simple, 9), None);
    }

    #[test]
    fn fault_initials_are_short_and_distinct_for_the_masks() {
        let names: Vec<String> = ftnav_sim::faults::MASK_NAMES
            .iter()
            .map(|m| fault_initials(m))
            .collect();
        assert_eq!(names, ["N", "F", "L", "R", "FL", "FR", "S"]);
    }
}
