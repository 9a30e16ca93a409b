//! What the report's sections share: [`ReportError`], percentages, results tables and the
//! figures of entries; a leaf of [`crate::report`].

use crate::figures::{outcome_grid, survival_coverage_bars};
use crate::figures::{trajectories, TrajectoryStyle};
use crate::figures::{Figure, FigureError};
use crate::html::{Cell, HtmlError, Table};
use crate::results::ResultEntry;
use ftnav_learn::eval::ScenarioResult;
use std::path::Path;
use thiserror::Error;

/// Errors writing the report.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A figure failed.
    #[error("figure {name}: {source}")]
    Figure {
        /// Which figure.
        name: String,
        /// Why.
        source: FigureError,
    },
    /// A table or figure of the page could not be built (a bug of the report's code).
    #[error("report.html: {message}")]
    Markup {
        /// What is wrong.
        message: String,
    },
    /// A file could not be written.
    #[error("cannot write {path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
}

pub(super) fn fig(name: &str, r: Result<Figure, FigureError>) -> Result<Figure, ReportError> {
    r.map_err(|source| ReportError::Figure {
        name: name.into(),
        source,
    })
}

/// Formats a fraction as a percentage.
pub(super) fn pct(x: f64) -> String {
    format!("{:.0}%", 100.0 * x)
}

/// The row of a results table for one entry.
pub(super) fn entry_row(e: &ResultEntry) -> Vec<String> {
    vec![
        e.policy.clone(),
        e.fault.clone(),
        pct(e.survival_rate),
        format!("{}–{}", pct(e.survival_ci95[0]), pct(e.survival_ci95[1])),
        format!("{:.1}", e.steps_survived.mean),
        format!("{:.2}", e.distance_m.median),
        format!("{:.2}–{:.2}", e.distance_m.q1, e.distance_m.q3),
        format!("{:.2}", e.coverage_cells.mean),
        format!("{:.0}", e.map_cells.mean),
        format!("{:.2}", e.net_displacement_m.median),
        format!("{:.1}", e.mean_return),
    ]
}

pub(super) const ENTRY_HEADERS: [&str; 11] = [
    "policy",
    "fault",
    "survival",
    "95% CI (Wilson)",
    "mean steps",
    "median distance (m)",
    "distance IQR (m)",
    "mean cells (8×4)",
    "mean cells visited (80×40)",
    "median net displacement (m)",
    "mean return",
];

impl From<HtmlError> for ReportError {
    fn from(e: HtmlError) -> Self {
        match e {
            HtmlError::Io { .. } => ReportError::Io {
                path: "report.html".into(),
                message: e.to_string(),
            },
            other => ReportError::Markup {
                message: other.to_string(),
            },
        }
    }
}

pub(super) fn entries_table(caption: &str, entries: &[ResultEntry]) -> Result<Table, ReportError> {
    let mut t = Table::new(ENTRY_HEADERS);
    t.caption(caption);
    t.filterable(&["policy", "fault"])?;
    for e in entries {
        let row: Vec<Cell> = entry_row(e)
            .into_iter()
            .enumerate()
            .map(|(i, v)| if i < 2 { Cell::new(v) } else { Cell::num(v) })
            .collect();
        t.row(row)?;
    }
    Ok(t)
}

/// Survival bars beside coverage bars of entries labelled "policy / fault".
pub(super) fn survival_figure(
    dir: &Path,
    stem: &str,
    title: &str,
    entries: &[ResultEntry],
) -> Result<Figure, ReportError> {
    let labels: Vec<String> = entries
        .iter()
        .map(|e| format!("{} / {}", e.policy, e.fault))
        .collect();
    let bars: Vec<(&str, &ResultEntry)> = labels.iter().map(String::as_str).zip(entries).collect();
    fig(stem, survival_coverage_bars(dir, stem, title, &bars))
}

/// The policies × faults grid of entries: colour the coverage, text the survival.
pub(super) fn grid_figure(
    dir: &Path,
    stem: &str,
    title: &str,
    entries: &[ResultEntry],
) -> Result<Figure, ReportError> {
    let es: Vec<&ResultEntry> = entries.iter().collect();
    fig(stem, outcome_grid(dir, stem, title, &es))
}

/// Example trajectories (the first four) of one result over `world`.
pub(super) fn trajectory_figure(
    dir: &Path,
    stem: &str,
    title: &str,
    world: &ftnav_sim::World,
    r: &ScenarioResult,
    style: &TrajectoryStyle,
) -> Result<Figure, ReportError> {
    let labels: Vec<String> = r
        .trajectories
        .iter()
        .take(4)
        .map(crate::figures::episode_label)
        .collect();
    let tr: Vec<(&str, &ftnav_learn::eval::Trajectory)> = labels
        .iter()
        .map(String::as_str)
        .zip(r.trajectories.iter())
        .collect();
    fig(stem, trajectories(dir, stem, title, world, &tr, style))
}
