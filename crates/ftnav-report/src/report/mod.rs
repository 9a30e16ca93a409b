//! The `ftnav reproduce` report: its data (`results.json`), its figures and `report.html`.
//!
//! | file | what it holds |
//! |---|---|
//! | `mod.rs` | the data ([`ReproduceData`]), shared table and figure helpers, [`write_report`] |
//! | `glance.rs` | the first screen: verdicts, the generated summary, replay links, survival against coverage |
//! | [`summary`] | what the study found in words made from its numbers |
//! | `sections.rs` | one function per section of `report.html` |

mod faults;
mod glance;
mod sections;
pub mod summary;

use crate::claims::{ClaimRow, Comparison};
use crate::experiment::{Reproduction, Study};
use crate::figures::{outcome_grid, survival_coverage_bars};
use crate::figures::{trajectories, TrajectoryStyle};
use crate::figures::{Figure, FigureError};
use crate::html::{Cell, HtmlError, HtmlReport, Table};
use crate::results::ResultEntry;
use ftnav_learn::eval::ScenarioResult;
use ftnav_learn::train::GenerationRecord;
use ftnav_sim::env::SimConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;
use thiserror::Error;

/// The sizes of a reproduce run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Whether this is the small `--quick` run.
    pub quick: bool,
    /// Master seed of training and evaluation.
    pub seed: u64,
    /// Main-phase generations of training.
    pub generations: u64,
    /// Fine-tuning generations.
    pub fine_tune_generations: u64,
    /// Episodes per (policy, fault) and maze.
    pub episodes: u32,
    /// Held-out mazes.
    pub held_out_mazes: u32,
    /// Episodes per arena experiment.
    pub transfer_episodes: u32,
    /// Episodes per robustness cell.
    pub robustness_episodes: u32,
    /// Seed of the test maze.
    pub test_maze_seed: u64,
}

/// Where a learned policy came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicySource {
    /// The policy.
    pub policy: String,
    /// Shipped or trained (and where).
    pub source: String,
    /// Its validation mean return.
    pub validation_score: f64,
    /// Generations it was trained for.
    pub generations: u64,
    /// Training seed.
    pub seed: u64,
}

/// A training history.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainingRun {
    /// The policy.
    pub policy: String,
    /// One record per generation.
    pub history: Vec<GenerationRecord>,
    /// Wall-clock seconds of training.
    pub seconds: f64,
}

/// A training preset of the run and the names of its learned policies in the results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PresetInfo {
    /// The preset's name (`ftnav`, `paper`).
    pub preset: String,
    /// What it changes from the paper's configuration.
    pub changes: String,
    /// The name of its simple policy in the results.
    pub simple: String,
    /// The name of its fault-tolerant policy in the results.
    pub fault_tolerant: String,
}

/// Results at one sensor-noise level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NoiseLevel {
    /// Fraction of outlier readings (short, max-range and random, a third each).
    pub outlier_rate: f64,
    /// One entry per policy, no faults.
    pub results: Vec<ResultEntry>,
}

/// Everything a reproduce run measured; written as `results.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReproduceData {
    /// The ftnav version.
    pub ftnav_version: String,
    /// The command line.
    pub command_line: Vec<String>,
    /// Sizes and seeds.
    pub settings: Settings,
    /// The simulator configuration of the maze experiments.
    pub sim: SimConfig,
    /// The training presets compared, the default first.
    pub presets: Vec<PresetInfo>,
    /// Where the learned policies came from.
    pub policies: Vec<PolicySource>,
    /// The paper's protocol in the test maze.
    pub results: Vec<ResultEntry>,
    /// The same in the held-out mazes.
    pub held_out_results: Vec<ResultEntry>,
    /// The fault-tolerant policies that detect ξ, in the seven masks with ξ told instead
    /// (the test maze), for the side-by-side comparison with `results`.
    #[serde(default)]
    pub told_results: Vec<ResultEntry>,
    /// The same in the held-out mazes.
    #[serde(default)]
    pub told_held_out_results: Vec<ResultEntry>,
    /// Every policy against the `realistic` fault battery (the test maze).
    #[serde(default)]
    pub realistic: Vec<ResultEntry>,
    /// The arena runs (empty arena, then with the obstacle).
    pub transfer: Vec<ResultEntry>,
    /// Every policy against every fault type.
    pub robustness: Vec<ResultEntry>,
    /// Every policy against sensor-noise levels.
    pub noise: Vec<NoiseLevel>,
    /// Statistical comparisons of the paper's pairs.
    pub comparisons: Vec<Comparison>,
    /// The claims table, a verdict per preset.
    pub claims: Vec<ClaimRow>,
    /// Training histories.
    pub training: Vec<TrainingRun>,
    /// Wall-clock seconds of the whole run.
    pub seconds: f64,
    /// Threads used.
    pub threads: usize,
}

impl ReproduceData {
    /// How many claims the default (first) preset reproduces.
    pub fn claims_reproduced(&self) -> usize {
        self.claims
            .iter()
            .filter(|c| c.verdicts.first().and_then(|v| v.reproduced) == Some(true))
            .count()
    }
}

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

fn fig(name: &str, r: Result<Figure, FigureError>) -> Result<Figure, ReportError> {
    r.map_err(|source| ReportError::Figure {
        name: name.into(),
        source,
    })
}

/// Formats a fraction as a percentage.
fn pct(x: f64) -> String {
    format!("{:.0}%", 100.0 * x)
}

/// The row of a results table for one entry.
fn entry_row(e: &ResultEntry) -> Vec<String> {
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

const ENTRY_HEADERS: [&str; 11] = [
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

fn entries_table(caption: &str, entries: &[ResultEntry]) -> Result<Table, ReportError> {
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
fn survival_figure(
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
fn grid_figure(
    dir: &Path,
    stem: &str,
    title: &str,
    entries: &[ResultEntry],
) -> Result<Figure, ReportError> {
    let es: Vec<&ResultEntry> = entries.iter().collect();
    fig(stem, outcome_grid(dir, stem, title, &es))
}

/// Example trajectories (the first four) of one result over `world`.
fn trajectory_figure(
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

/// Writes the figures into `out/figures` and `out/report.html`: one section per part of
/// the study, each drawn from `study` and the measurements of `run`.
pub fn write_report(study: &Study, run: &Reproduction, out: &Path) -> Result<(), ReportError> {
    let dir = out.join("figures");
    std::fs::create_dir_all(&dir).map_err(|e| ReportError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let mut report = HtmlReport::new("ftnav: fault-tolerant navigation — reproduction report");
    glance::first_screen(&mut report, &dir, run)?;
    sections::introduction(&mut report, &run.data);
    sections::presets(&mut report, &run.data);
    sections::claims(&mut report, &run.data)?;
    sections::evaluation(&mut report, &dir, &run.data)?;
    sections::per_policy(&mut report, &dir, run)?;
    sections::comparisons(&mut report, &dir, study, run)?;
    sections::training(&mut report, &dir, study, &run.data)?;
    sections::transfer(&mut report, &dir, study, run)?;
    faults::told_and_detected(&mut report, run)?;
    sections::robustness(&mut report, &dir, study, &run.data)?;
    faults::realistic(&mut report, &dir, run)?;
    crate::replay::add_report_section(
        &mut report,
        &crate::replay::ReplayData::from_reproduction(run),
    );
    sections::provenance(&mut report, &run.data);
    report.write(&out.join("report.html"))?;
    Ok(())
}
