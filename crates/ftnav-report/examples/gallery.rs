//! Writes one sample of every figure kind (SVG and PNG) and a sample HTML report that
//! embeds them, for looking at the figures without running an experiment. The data are
//! partly synthetic; the trajectories and coverage maps are a real evaluation of the
//! Braitenberg vehicle in one maze.
//!
//! `cargo run -p ftnav-report --example gallery [-- DIR]`
//!
//! The folder is `DIR`, else `$FTNAV_FIGS_DIR`, else `ftnav-figs` in the temporary folder.

use ftnav_learn::eval::{evaluate, EvalProtocol, EvalWorld, ScenarioResult, Trajectory};
use ftnav_learn::policy::file::Architecture;
use ftnav_learn::policy::BuiltIn;
use ftnav_learn::train::{GenerationRecord, Phase};
use ftnav_report::figures::{
    coverage_heatmaps, distance_boxplot, episode_label, outcome_grid, steps_histograms,
    survival_coverage, survival_coverage_bars, training_curves, trajectories, CoveragePanel,
    TrainingRun, TrajectoryStyle,
};
use ftnav_report::html::{Cell, CellClass, HtmlReport, Table};
use ftnav_report::results::ResultEntry;
use ftnav_report::samples::entry;
use ftnav_report::stats::wilson_interval;
use ftnav_sim::env::SimConfig;
use ftnav_sim::faults::FaultScenario;
use ftnav_sim::world::maze::{Maze, MazeConfig};
use ftnav_sim::World;
use std::error::Error;
use std::path::{Path, PathBuf};
use std::sync::Arc;

type Result<T = ()> = std::result::Result<T, Box<dyn Error>>;

/// The names of the two learned policies, as in results.
fn learned_names() -> (&'static str, &'static str) {
    (
        Architecture::Simple.name(),
        Architecture::FaultTolerant.name(),
    )
}

fn main() -> Result {
    let dir: PathBuf = std::env::args_os()
        .nth(1)
        .or_else(|| std::env::var_os("FTNAV_FIGS_DIR"))
        .map_or_else(|| std::env::temp_dir().join("ftnav-figs"), PathBuf::from);
    let sample = braitenberg_sample()?;
    survival(&dir)?;
    histogram(&dir)?;
    boxplot(&dir)?;
    heatmap(&dir, &sample)?;
    trajectory(&dir, &sample)?;
    training(&dir)?;
    report(&dir)?;
    println!(
        "wrote the sample figures and report.html to {}",
        dir.display()
    );
    Ok(())
}

/// Real evaluation output: the Braitenberg vehicle in one maze, healthy and with the
/// front sensor dead.
struct Sample {
    /// The maze.
    world: World,
    /// (label, result) per scenario.
    results: Vec<(String, ScenarioResult)>,
}

fn braitenberg_sample() -> Result<Sample> {
    let world = Maze::generate(&MazeConfig::default(), 7).to_world();
    let worlds = [EvalWorld {
        seed: 7,
        world: Arc::new(world.clone()),
    }];
    let protocol = EvalProtocol {
        episodes: 100,
        seed: 2019,
        trajectories: 4,
        ..EvalProtocol::default()
    };
    let policy = BuiltIn::Braitenberg.policy();
    let mut results = Vec::new();
    for (label, fault) in [("no fault", "none"), ("front sensor dead", "front")] {
        let scenario = FaultScenario::parse(fault)?;
        let r = evaluate(
            policy.as_ref(),
            &scenario,
            &SimConfig::default(),
            &protocol,
            &worlds,
            &|| {},
        )?;
        results.push((label.to_owned(), r));
    }
    Ok(Sample { world, results })
}

fn survival(dir: &Path) -> Result {
    let (simple, fault_tolerant) = learned_names();
    let rows: Vec<(String, ResultEntry)> = [
        (simple, "none", 0.84),
        (simple, "front", 0.0),
        (simple, "sides", 0.95),
        (fault_tolerant, "none", 0.8),
        (fault_tolerant, "front", 0.5),
        (fault_tolerant, "sides", 0.6),
        (BuiltIn::Braitenberg.name(), "none", 0.1),
    ]
    .iter()
    .map(|&(p, f, s)| {
        let mut e = entry(p, f, vec![1; 6], s);
        let (lo, hi) = wilson_interval((s * 100.0).round() as u64, 100, 0.95);
        e.survival_ci95 = [lo, hi];
        (format!("{p} / {f}"), e)
    })
    .collect();
    let bars: Vec<(&str, &ResultEntry)> = rows.iter().map(|(l, e)| (l.as_str(), e)).collect();
    survival_coverage_bars(
        dir,
        "survival",
        "Survival and coverage by policy and fault (100 episodes each)",
        &bars,
    )?;
    let points: Vec<(&str, &ResultEntry)> =
        rows.iter().map(|(_, e)| (e.fault.as_str(), e)).collect();
    survival_coverage(
        dir,
        "survival_coverage",
        "Survival against coverage (100 episodes each)",
        &points,
        ftnav_report::report::summary::FEW_MAP_CELLS,
    )?;
    let entries: Vec<&ResultEntry> = rows.iter().map(|(_, e)| e).collect();
    outcome_grid(
        dir,
        "grid",
        "Coverage (colour) and survival (text)",
        &entries,
    )?;
    Ok(())
}

fn histogram(dir: &Path) -> Result {
    let (simple, fault_tolerant) = learned_names();
    let a = entry(simple, "none", vec![4, 3, 2, 3, 4, 84], 0.84);
    let b = entry(fault_tolerant, "none", vec![6, 4, 3, 3, 4, 80], 0.8);
    steps_histograms(
        dir,
        "histogram",
        "Steps survived, no fault (100 episodes each)",
        &[(simple, &a), (fault_tolerant, &b)],
    )?;
    Ok(())
}

fn boxplot(dir: &Path) -> Result {
    let (simple, fault_tolerant) = learned_names();
    let wave = |k: f64, spread: f64| -> Vec<f64> {
        (0..100)
            .map(|i| k + spread * ((f64::from(i) * 0.7).sin() + 0.3 * (f64::from(i) * 2.3).cos()))
            .chain([0.8, 2.0])
            .collect()
    };
    let (a, b, c) = (wave(11.0, 0.6), wave(10.8, 1.4), wave(4.0, 2.0));
    distance_boxplot(
        dir,
        "boxplot",
        "Distance per episode (no fault)",
        &[(simple, &a), (fault_tolerant, &b), ("Braitenberg", &c)],
        true,
    )?;
    Ok(())
}

fn heatmap(dir: &Path, sample: &Sample) -> Result {
    let panels: Vec<_> = sample
        .results
        .iter()
        .map(|(label, r)| CoveragePanel {
            label,
            counts: r.coverage_map.visits(),
            cols: r.coverage_map.cols(),
            rows: r.coverage_map.rows(),
        })
        .collect();
    coverage_heatmaps(
        dir,
        "heatmap",
        "Coverage of the Braitenberg vehicle (test maze)",
        &sample.world,
        &panels,
    )?;
    Ok(())
}

fn trajectory(dir: &Path, sample: &Sample) -> Result {
    let r = &sample.results[0].1;
    let labels: Vec<String> = r.trajectories.iter().map(episode_label).collect();
    let items: Vec<(&str, &Trajectory)> = labels
        .iter()
        .map(String::as_str)
        .zip(&r.trajectories)
        .collect();
    let style = TrajectoryStyle {
        cone_every: 30,
        ..TrajectoryStyle::default()
    };
    trajectories(
        dir,
        "trajectory",
        "Braitenberg vehicle, no fault: example episodes",
        &sample.world,
        &items,
        &style,
    )?;
    Ok(())
}

/// A rising curve of `main` generations, then `fine` of fine-tuning, then a Done row.
fn history(main: u64, fine: u64, top: f64) -> Vec<GenerationRecord> {
    (1..=main + fine + 1)
        .map(|g| {
            let phase = match g {
                g if g <= main => Phase::Main,
                g if g <= main + fine => Phase::FineTune,
                _ => Phase::Done,
            };
            let s = 1.0 - (-(g as f64) / (main as f64 / 4.0)).exp();
            let wiggle = 0.04 * top * ((g as f64) * 0.9).sin();
            GenerationRecord {
                generation: g,
                phase,
                best: top * s + wiggle,
                mean: 0.6 * top * s - 0.1 * top + wiggle,
                median: 0.6 * top * s,
                worst: -50.0,
                sigma: 0.5,
                seconds: 1.0,
            }
        })
        .collect()
}

fn training(dir: &Path) -> Result {
    let (simple, fault_tolerant) = learned_names();
    let (a, b) = (history(120, 30, 546.25), history(120, 30, 158.375));
    let (simple, fault_tolerant) = (
        format!("{simple} network"),
        format!("{fault_tolerant} network"),
    );
    training_curves(
        dir,
        "training",
        "CMA-ES training (synthetic curves)",
        &[
            TrainingRun {
                label: &simple,
                history: &a,
            },
            TrainingRun {
                label: &fault_tolerant,
                history: &b,
            },
        ],
    )?;
    Ok(())
}

/// A sample report embedding the figures written above.
fn report(dir: &Path) -> Result {
    let (simple, fault_tolerant) = learned_names();
    let mut r = HtmlReport::new("ftnav sample report");
    r.paragraph("Sample figures rendered by the gallery example; the data are partly synthetic.");
    let mut t = Table::new(["policy", "fault", "survival", "paper"]);
    t.caption("Robustness (synthetic numbers)");
    t.row([
        Cell::new(simple),
        Cell::new("none"),
        Cell::num("84 %"),
        Cell::marked("reproduced (> 80 %)", CellClass::Reproduced),
    ])?;
    t.row([
        Cell::new(fault_tolerant),
        Cell::new("front"),
        Cell::num("31 %"),
        Cell::marked("not reproduced (50 %)", CellClass::NotReproduced),
    ])?;
    r.section("Summary")
        .table(t)
        .pre("ftnav report --run runs/paper --out report.html");
    let s = r.section("Figures");
    for stem in [
        "survival",
        "histogram",
        "boxplot",
        "heatmap",
        "trajectory",
        "training",
    ] {
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg")))?;
        s.subsection(stem)
            .svg(&svg, format!("The {stem} sample."))?;
    }
    r.write(&dir.join("report.html"))?;
    Ok(())
}
