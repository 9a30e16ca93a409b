//! The `ftnav reproduce` report: its data (`results.json`), its figures and `report.html`.

use crate::claims::{ClaimRow, Comparison};
use crate::figures::steps_histograms;
use crate::figures::survival_bars;
use crate::figures::{coverage_heatmaps, CoveragePanel};
use crate::figures::{distance_boxplot, episode_distances};
use crate::figures::{training_curves, TrainingRun as CurveRun};
use crate::figures::{trajectories, TrajectoryStyle};
use crate::figures::{Figure, FigureError};
use crate::html::{Cell, CellClass, HtmlError, HtmlReport, Table};
use crate::results::ResultEntry;
use ftnav_learn::eval::{EvalWorld, ScenarioResult};
use ftnav_learn::policy::reactive::ReactiveParams;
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
        ReportError::Io {
            path: "report.html".into(),
            message: e.to_string(),
        }
    }
}

fn entries_table(caption: &str, entries: &[ResultEntry]) -> Result<Table, ReportError> {
    let mut t = Table::new(ENTRY_HEADERS);
    t.caption(caption);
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

/// Survival bars of entries labelled "policy / fault".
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
    fig(stem, survival_bars(dir, stem, title, &bars))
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

fn find<'a>(rs: &'a [ScenarioResult], policy: &str, fault: &str) -> Option<&'a ScenarioResult> {
    rs.iter()
        .find(|r| r.policy == policy && r.scenario.name == fault)
}

fn find_entry<'a>(es: &'a [ResultEntry], policy: &str, fault: &str) -> Option<&'a ResultEntry> {
    es.iter().find(|e| e.policy == policy && e.fault == fault)
}

/// One comparison figure: its title, file stem and (policy, fault) series.
struct ComparisonSet {
    title: String,
    stem: &'static str,
    series: Vec<(String, String)>,
}

/// The comparison figures, with every preset's learned policies side by side.
fn comparison_sets(presets: &[PresetInfo]) -> Vec<ComparisonSet> {
    let both = |fault: &str| -> Vec<(String, String)> {
        presets
            .iter()
            .flat_map(|p| [p.simple.clone(), p.fault_tolerant.clone()])
            .map(|policy| (policy, fault.to_string()))
            .collect()
    };
    let with = |other: &str| -> Vec<(String, String)> {
        presets
            .iter()
            .map(|p| p.simple.clone())
            .chain([other.to_string()])
            .map(|policy| (policy, "none".to_string()))
            .collect()
    };
    let set = |title: &str, stem, series| ComparisonSet {
        title: title.into(),
        stem,
        series,
    };
    vec![
        set(
            "Simple vs fault-tolerant, no faults",
            "cmp_ft_none",
            both("none"),
        ),
        set(
            "Simple vs fault-tolerant, front sensor dead",
            "cmp_front",
            both("front"),
        ),
        set(
            "Simple vs fault-tolerant, both side sensors dead",
            "cmp_sides",
            both("sides"),
        ),
        set(
            "Learned vs Braitenberg, no faults",
            "cmp_none",
            with("braitenberg"),
        ),
        set(
            "Learned vs the reactive controller, no faults",
            "cmp_reactive",
            with("reactive"),
        ),
    ]
}

/// Coverage maps, distance box plots and (where the episodes are alike) histograms of
/// several results in one subsection.
fn comparison_figures(
    dir: &Path,
    sub: &mut crate::html::Section,
    world: &ftnav_sim::World,
    title: &str,
    stem: &str,
    rs: &[&ScenarioResult],
    es: &[&ResultEntry],
) -> Result<(), ReportError> {
    let labels: Vec<String> = rs
        .iter()
        .map(|r| format!("{} / {}", r.policy, r.scenario.name))
        .collect();
    let panels: Vec<CoveragePanel> = labels
        .iter()
        .zip(es)
        .map(|(l, e)| CoveragePanel::paper(l, &e.coverage_map))
        .collect();
    let f = fig(
        "comparison heatmap",
        coverage_heatmaps(
            dir,
            &format!("{stem}_coverage"),
            &format!("Coverage: {title}"),
            world,
            &panels,
        ),
    )?;
    sub.figure(&f, "Coverage maps on one colour scale.");
    let ds: Vec<Vec<f64>> = rs.iter().map(|r| episode_distances(r)).collect();
    let series: Vec<(&str, &[f64])> = labels
        .iter()
        .map(String::as_str)
        .zip(ds.iter().map(Vec::as_slice))
        .collect();
    let f = fig(
        "comparison boxplot",
        distance_boxplot(
            dir,
            &format!("{stem}_distance"),
            &format!("Distance: {title}"),
            &series,
            true,
        ),
    )?;
    sub.figure(&f, "Distance per episode.");
    let h0 = &es[0].steps_survived.histogram;
    let alike = es.iter().all(|e| {
        let h = &e.steps_survived.histogram;
        h.counts.len() == h0.counts.len() && h.bin_width == h0.bin_width
    });
    if alike {
        let hs: Vec<(&str, &ResultEntry)> = labels
            .iter()
            .map(String::as_str)
            .zip(es.iter().copied())
            .collect();
        let f = fig(
            "comparison histogram",
            steps_histograms(
                dir,
                &format!("{stem}_steps"),
                &format!("Steps survived: {title}"),
                &hs,
            ),
        )?;
        sub.figure(&f, "Histograms of steps survived.");
    }
    Ok(())
}

/// Writes the figures into `out/figures` and `out/report.html`.
///
/// `test` holds the raw test-maze results (per-episode values and trajectories) behind
/// `data.results`; `transfer` the arena runs behind `data.transfer`.
pub fn write_report(
    data: &ReproduceData,
    test: &[ScenarioResult],
    transfer: &[ScenarioResult],
    maze: &EvalWorld,
    out: &Path,
) -> Result<(), ReportError> {
    let dir = out.join("figures");
    std::fs::create_dir_all(&dir).map_err(|e| ReportError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let world = &*maze.world;
    let mut report = HtmlReport::new("ftnav: fault-tolerant navigation — reproduction report");
    report.paragraph(format!(
        "ftnav {} reproduces Aznar, Pujol & Rizo (Neurocomputing 345, 2019): a Braitenberg \
         baseline, a simple end-to-end policy and a modular fault-tolerant policy for a \
         differential-drive robot with three ultrasonic sensors, evaluated under sensor faults, \
         beside a hand-written reactive controller on the simple policy's inputs (full speed \
         ahead, pivot toward the more open side when the front reading is below {} m). \
         {} episodes per (policy, fault) in the test maze (seed {}) and in {} held-out mazes; \
         {} threads; {:.0} s in all.{}",
        data.ftnav_version,
        ReactiveParams::default().turn_distance,
        data.settings.episodes,
        data.settings.test_maze_seed,
        data.settings.held_out_mazes,
        data.threads,
        data.seconds,
        if data.settings.quick {
            " This is a --quick run: too small for conclusions."
        } else {
            ""
        }
    ));

    // Presets.
    let s = report.section("Training presets");
    for p in &data.presets {
        s.paragraph(format!(
            "{} preset ({}, {}): {}",
            p.preset, p.simple, p.fault_tolerant, p.changes
        ));
    }

    // Claims.
    let s = report.section("The paper's claims");
    s.paragraph(
        "Each claim of the paper beside our figure with each preset's learned policies, \
         with the criterion we use to call it reproduced. Figures are from the test maze.",
    );
    let mut headers = vec![
        "policy".to_string(),
        "fault".into(),
        "paper".into(),
        "criterion".into(),
    ];
    for p in &data.presets {
        headers.push(format!("ours, {} preset", p.preset));
        headers.push(format!("verdict, {} preset", p.preset));
    }
    let mut t = Table::new(headers);
    for c in &data.claims {
        let mut row = vec![
            Cell::new(c.policy.clone()),
            Cell::new(c.fault.clone()),
            Cell::new(c.reported.clone()),
            Cell::new(c.criterion.clone()),
        ];
        for v in &c.verdicts {
            row.push(Cell::new(v.ours.clone()));
            row.push(match v.reproduced {
                Some(true) => Cell::marked("reproduced", CellClass::Reproduced),
                Some(false) => Cell::marked("not reproduced", CellClass::NotReproduced),
                None => Cell::marked("not measured", CellClass::Partial),
            });
        }
        t.row(row)?;
    }
    s.table(t);

    // The paper's protocol.
    let s = report.section("Evaluation in the test maze");
    s.table(entries_table(
        "Test maze, all policies and fault masks",
        &data.results,
    )?);
    if !data.held_out_results.is_empty() {
        s.table(entries_table(
            "Held-out mazes (not seen in training or testing)",
            &data.held_out_results,
        )?);
    }
    let f = survival_figure(
        &dir,
        "survival",
        "Survival in the test maze (Wilson 95% intervals)",
        &data.results,
    )?;
    s.figure(
        &f,
        "Fraction of episodes with no collision, per policy and fault mask.",
    );

    // Per (policy, fault) figures.
    let s = report.section("Per policy and fault");
    for r in test {
        let Some(e) = find_entry(&data.results, &r.policy, &r.scenario.name) else {
            continue;
        };
        let key = format!("{}_{}", r.policy, r.scenario.name).replace('+', "-");
        let sub = s.subsection(&format!("{} — {}", r.policy, r.scenario.name));
        let f = fig(
            "histogram",
            steps_histograms(
                &dir,
                &format!("hist_{key}"),
                &format!("Steps survived: {} / {}", r.policy, r.scenario.name),
                &[(r.scenario.name.as_str(), e)],
            ),
        )?;
        sub.figure(&f, "Histogram of policy steps survived.");
        let d = episode_distances(r);
        let f = fig(
            "boxplot",
            distance_boxplot(
                &dir,
                &format!("box_{key}"),
                &format!("Distance per episode: {} / {}", r.policy, r.scenario.name),
                &[(r.scenario.name.as_str(), &d)],
                true,
            ),
        )?;
        sub.figure(&f, "Distance travelled per episode.");
        let label = format!("{} / {}", r.policy, r.scenario.name);
        let f = fig(
            "heatmap",
            coverage_heatmaps(
                &dir,
                &format!("cov_{key}"),
                &format!("Coverage: {label}"),
                world,
                &[CoveragePanel::paper(&label, &e.coverage_map)],
            ),
        )?;
        sub.figure(
            &f,
            "Coverage map (80 × 40 cells): entries over all episodes.",
        );
        if !r.trajectories.is_empty() {
            let style = TrajectoryStyle {
                cone_every: if r.policy == "braitenberg" { 30 } else { 10 },
                ..TrajectoryStyle::default()
            };
            let f = trajectory_figure(
                &dir,
                &format!("traj_{key}"),
                &format!("Example episodes: {label}"),
                world,
                r,
                &style,
            )?;
            sub.figure(
                &f,
                "Example trajectories with the sensor cones (true range, capped at 1 m).",
            );
        }
    }

    // Side-by-side comparisons, every preset's policies in one figure.
    let s = report.section("Comparisons");
    for set in comparison_sets(&data.presets) {
        let sub = s.subsection(&set.title);
        let pairs = &set.series;
        let rs: Vec<&ScenarioResult> = pairs.iter().filter_map(|(p, f)| find(test, p, f)).collect();
        let es: Vec<&ResultEntry> = pairs
            .iter()
            .filter_map(|(p, f)| find_entry(&data.results, p, f))
            .collect();
        if rs.len() != pairs.len() || es.len() != pairs.len() {
            continue;
        }
        comparison_figures(&dir, sub, world, &set.title, set.stem, &rs, &es)?;
    }
    let mut t = Table::new([
        "comparison",
        "metric",
        "a",
        "b",
        "a: median [95% CI]",
        "b: median [95% CI]",
        "test",
        "p",
        "effect",
    ]);
    t.caption("Two-sample tests: Fisher's exact test for survival (effect: difference of rates), Mann–Whitney U for distance and coverage (effect: Cliff's δ, positive when a is larger); bootstrap 95% intervals of medians (survival: Wilson intervals).");
    for c in &data.comparisons {
        t.row(vec![
            Cell::new(c.title.clone()),
            Cell::new(c.metric.clone()),
            Cell::new(c.a.clone()),
            Cell::new(c.b.clone()),
            Cell::num(format!(
                "{:.2} [{:.2}, {:.2}]",
                c.median_a, c.ci95_a[0], c.ci95_a[1]
            )),
            Cell::num(format!(
                "{:.2} [{:.2}, {:.2}]",
                c.median_b, c.ci95_b[0], c.ci95_b[1]
            )),
            Cell::new(c.test.clone()),
            Cell::num(format!("{:.2e}", c.p_value)),
            Cell::num(format!("{:+.2}", c.effect)),
        ])?;
    }
    s.table(t);

    // Training.
    let s = report.section("Training");
    // One figure per preset: `training` for the default preset, `training_NAME` for others.
    let per_preset = data.training.len() / data.presets.len().max(1);
    for (i, p) in data.presets.iter().enumerate() {
        let runs: Vec<CurveRun> = data
            .training
            .iter()
            .skip(i * per_preset)
            .take(per_preset)
            .filter(|r| !r.history.is_empty())
            .map(|r| CurveRun {
                label: &r.policy,
                history: &r.history,
            })
            .collect();
        if runs.is_empty() {
            continue;
        }
        let stem = if i == 0 {
            "training".to_string()
        } else {
            format!("training_{}", p.preset)
        };
        let f = fig(
            "training",
            training_curves(
                &dir,
                &stem,
                &format!(
                    "Training, {} preset: best and mean candidate return per generation",
                    p.preset
                ),
                &runs,
            ),
        )?;
        s.figure(
            &f,
            format!(
                "CMA-ES training curves of the {} preset (scores under its own training reward); \
                 the fine-tuning phase is shaded.",
                p.preset
            ),
        );
    }
    let mut t = Table::new([
        "policy",
        "source",
        "validation mean return",
        "generations",
        "seed",
        "training seconds",
    ]);
    for (p, r) in data.policies.iter().zip(&data.training) {
        t.row(vec![
            Cell::new(p.policy.clone()),
            Cell::new(p.source.clone()),
            Cell::num(format!("{:.2}", p.validation_score)),
            Cell::num(p.generations.to_string()),
            Cell::num(p.seed.to_string()),
            Cell::num(format!("{:.1}", r.seconds)),
        ])?;
    }
    s.table(t);

    // Transfer.
    let s = report.section("Transfer experiments (arena, in simulation)");
    s.paragraph(
        "The fault-tolerant policies with the front sensor dead, in the paper's 1.6 m × 2 m arena \
         for 90 s (13 steps of 7 s), from a fixed start facing along the long side: the empty \
         arena, and the same arena with a 0.2 m obstacle 0.5 m ahead of the start. Episodes \
         differ only in their noise.",
    );
    s.table(entries_table("Arena runs", &data.transfer)?);
    let arenas = [
        (ftnav_sim::world::arena::WorldSpec::Arena, "arena"),
        (
            ftnav_sim::world::arena::WorldSpec::ArenaObstacle,
            "arena_obstacle",
        ),
    ];
    // The runs are in arena order, every policy within an arena.
    let per_arena = transfer.len().div_ceil(arenas.len()).max(1);
    // The default preset's policy keeps the plain file names (`traj_arena`).
    let default_ft = data.presets.first().map(|p| p.fault_tolerant.as_str());
    for (i, (r, e)) in transfer.iter().zip(&data.transfer).enumerate() {
        let Some((arena, name)) = arenas.get(i / per_arena) else {
            continue;
        };
        if r.trajectories.is_empty() {
            continue;
        }
        let Ok(aw) = arena.build(&data.sim.maze, 0) else {
            continue;
        };
        let stem = if default_ft == Some(r.policy.as_str()) {
            format!("traj_{name}")
        } else {
            format!("traj_{name}_{}", r.policy)
        };
        let f = trajectory_figure(
            &dir,
            &stem,
            &format!("Arena ({name}): {}, front dead", r.policy),
            &aw,
            r,
            &TrajectoryStyle::default(),
        )?;
        s.figure(
            &f,
            format!("{} of episodes survive the 90 s.", pct(e.survival_rate)),
        );
    }

    // Robustness.
    let s = report.section("Robustness beyond the paper");
    s.paragraph(
        "Every policy against every fault type on the front sensor (dead, stuck at 1 m, extra \
         noise σ = 0.3 m, 30% dropouts, a −0.3 m bias, death at step 30) and a weak left motor \
         (half speed); undetected faults leave ξ = 1. Test maze.",
    );
    s.table(entries_table("Fault types", &data.robustness)?);
    let f = survival_figure(
        &dir,
        "robustness",
        "Survival against fault types",
        &data.robustness,
    )?;
    s.figure(&f, "Survival against each fault type.");
    let mut t = Table::new([
        "outlier rate",
        "policy",
        "survival",
        "95% CI",
        "median distance (m)",
        "mean cells",
    ]);
    t.caption("Sensor-noise sweep: the fraction of outlier readings (short, max-range and random, a third each) of the beam model; no faults, test maze.");
    for level in &data.noise {
        for e in &level.results {
            t.row(vec![
                Cell::num(pct(level.outlier_rate)),
                Cell::new(e.policy.clone()),
                Cell::num(pct(e.survival_rate)),
                Cell::num(format!(
                    "{}–{}",
                    pct(e.survival_ci95[0]),
                    pct(e.survival_ci95[1])
                )),
                Cell::num(format!("{:.2}", e.distance_m.median)),
                Cell::num(format!("{:.2}", e.coverage_cells.mean)),
            ])?;
        }
    }
    s.table(t);

    crate::replay::add_report_section(&mut report, &data.sim, maze, test);

    let s = report.section("How this report was made");
    s.pre(data.command_line.join(" "));
    s.paragraph("All numbers are in results.json beside this file; every figure is in figures/ as SVG and PNG.");
    report.write(&out.join("report.html"))?;
    Ok(())
}
