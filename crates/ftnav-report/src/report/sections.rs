//! The sections of `report.html`, one function each, in the report's order.

use super::common::{
    entries_table, fig, grid_figure, pct, survival_figure, trajectory_figure, ReportError,
};
use crate::experiment::study::Study;
use crate::experiment::study::{ARCHITECTURES, TRANSFER_ARENAS, TRANSFER_MASK, TRANSFER_SECONDS};
use crate::figures::steps_histograms;
use crate::figures::TrajectoryStyle;
use crate::figures::{coverage_heatmaps, CoveragePanel};
use crate::figures::{distance_boxplot, episode_distances};
use crate::figures::{training_curves, TrainingRun as CurveRun};
use crate::html::{Cell, CellClass, HtmlReport, Section, Table};
use crate::key::PolicyKey;
use crate::reproduction::{ReproduceData, Reproduction};
use crate::results::ResultEntry;
use ftnav_learn::eval::ScenarioResult;
use ftnav_learn::policy::reactive::ReactiveParams;
use ftnav_learn::policy::BuiltIn;
use ftnav_sim::faults::{FaultScenario, FaultTiming, Onset, SensorFault, SENSOR_NAMES};
use ftnav_sim::world::arena::{ARENA_HEIGHT, ARENA_WIDTH, OBSTACLE_GAP, OBSTACLE_SIDE};
use std::path::Path;

/// The opening paragraph: what was run, how large, on how many threads.
pub(super) fn introduction(report: &mut HtmlReport, data: &ReproduceData) {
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
}

/// The training presets and what they change.
pub(super) fn presets(report: &mut HtmlReport, data: &ReproduceData) {
    let s = report.section("Training presets");
    for p in &data.presets {
        s.paragraph(format!(
            "{} preset ({}, {}): {}",
            p.preset, p.simple, p.fault_tolerant, p.changes
        ));
    }
}

/// The heading of the claims section (the first screen links to it).
pub(super) const CLAIMS_HEADING: &str = "The paper's claims";
/// The heading of the evaluation section (the first screen links to it).
pub(super) const EVALUATION_HEADING: &str = "Evaluation in the test maze";

/// The claims table, a figure and verdict per preset.
pub(super) fn claims(report: &mut HtmlReport, data: &ReproduceData) -> Result<(), ReportError> {
    let s = report.section(CLAIMS_HEADING);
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
        headers.push(format!("coverage, {} preset", p.preset));
        headers.push(format!("verdict, {} preset", p.preset));
    }
    let mut t = Table::new(headers);
    t.caption(
        "The claims; coverage: the mean cells of the 8 × 4 grid and the mean distinct \
         cells of the 80 × 40 map an episode of the claim's policy and fault visits.",
    );
    for c in &data.claims {
        let mut row = vec![
            Cell::new(c.policy.clone()),
            Cell::new(c.fault.clone()),
            Cell::new(c.reported.clone()),
            Cell::new(c.criterion.clone()),
        ];
        for (v, p) in c.verdicts.iter().zip(&data.presets) {
            row.push(Cell::new(v.ours.clone()));
            row.push(Cell::num(claim_coverage(&data.results, p, c)));
            row.push(match v.reproduced {
                Some(true) => Cell::marked("reproduced", CellClass::Reproduced),
                Some(false) => Cell::marked("not reproduced", CellClass::NotReproduced),
                None => Cell::marked("not measured", CellClass::Partial),
            });
        }
        t.row(row)?;
    }
    s.table(t);
    Ok(())
}

/// The coverage of a claim's (policy, fault) with a preset's policies, "—" if the claim
/// is not about one result (a training reward).
fn claim_coverage(
    results: &[ResultEntry],
    preset: &crate::reproduction::PresetInfo,
    claim: &crate::claims::ClaimRow,
) -> String {
    let policy = match claim.policy.as_str() {
        "simple" => preset.simple.as_str(),
        "fault-tolerant" => preset.fault_tolerant.as_str(),
        other => other,
    };
    results
        .iter()
        .find(|e| e.policy == policy && e.fault == claim.fault)
        .map_or_else(
            || "—".to_string(),
            |e| {
                format!(
                    "{:.1} cells, {:.0} map cells",
                    e.coverage_cells.mean, e.map_cells.mean
                )
            },
        )
}

/// The paper's protocol: tables of the test and held-out mazes, survival beside
/// coverage, the policies × faults grids.
pub(super) fn evaluation(
    report: &mut HtmlReport,
    dir: &Path,
    data: &ReproduceData,
) -> Result<(), ReportError> {
    let s = report.section(EVALUATION_HEADING);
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
    let f = grid_figure(
        dir,
        "grid",
        "Test maze: coverage (colour) and survival (text)",
        &data.results,
    )?;
    s.figure(
        &f,
        "Every policy in every fault mask: the colour is the mean number of cells of the \
         8 × 4 grid an episode visits, the text its survival, then the mean cells of the \
         8 × 4 grid and of the 80 × 40 map.",
    );
    if !data.held_out_results.is_empty() {
        let f = grid_figure(
            dir,
            "grid_held_out",
            "Held-out mazes: coverage (colour) and survival (text)",
            &data.held_out_results,
        )?;
        s.figure(&f, "The same grid in the held-out mazes.");
    }
    let f = survival_figure(
        dir,
        "survival",
        "Survival and coverage in the test maze",
        &data.results,
    )?;
    s.figure(
        &f,
        "Left: the fraction of episodes with no collision (Wilson 95% intervals); right: \
         the mean cells of the 8 × 4 grid visited, with the mean distinct cells of the \
         80 × 40 map after the dot; per policy and fault mask.",
    );
    Ok(())
}

/// Histogram, box plot, coverage map and example trajectories of every (policy, fault).
pub(super) fn per_policy(
    report: &mut HtmlReport,
    dir: &Path,
    run: &Reproduction,
) -> Result<(), ReportError> {
    let world = &*run.test_world.world;
    let s = report.section("Per policy and fault");
    s.paragraph(
        "The figures of every (policy, fault mask) in the test maze, each folded: open one \
         to see its histogram, box plot, coverage map and example trajectories.",
    );
    for m in &run.test.0 {
        let (r, e) = (&m.raw, &m.entry);
        let label = format!("{} / {}", r.policy, r.scenario.name);
        let key = format!("{}_{}", r.policy, r.scenario.name).replace('+', "-");
        let sub = s.details(format!(
            "{} — {}: {} survive, {:.1} cells, {:.0} map cells",
            r.policy,
            r.scenario.name,
            pct(e.survival_rate),
            e.coverage_cells.mean,
            e.map_cells.mean
        ));
        let f = fig(
            "histogram",
            steps_histograms(
                dir,
                &format!("hist_{key}"),
                &format!("Steps survived: {label}"),
                &[(r.scenario.name.as_str(), e)],
            ),
        )?;
        sub.figure(&f, "Histogram of policy steps survived.");
        let d = episode_distances(r);
        let f = fig(
            "boxplot",
            distance_boxplot(
                dir,
                &format!("box_{key}"),
                &format!("Distance per episode: {label}"),
                &[(r.scenario.name.as_str(), &d)],
                true,
            ),
        )?;
        sub.figure(&f, "Distance travelled per episode.");
        let f = fig(
            "heatmap",
            coverage_heatmaps(
                dir,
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
            // The Braitenberg vehicle takes four steps per step of the learned policies.
            let braitenberg = m.policy == PolicyKey::BuiltIn(BuiltIn::Braitenberg);
            let style = TrajectoryStyle {
                cone_every: if braitenberg { 30 } else { 10 },
                ..TrajectoryStyle::default()
            };
            let f = trajectory_figure(
                dir,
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
    Ok(())
}

/// Side-by-side comparisons (every preset's policies in one figure) and the two-sample
/// tests.
pub(super) fn comparisons(
    report: &mut HtmlReport,
    dir: &Path,
    study: &Study,
    run: &Reproduction,
) -> Result<(), ReportError> {
    let world = &*run.test_world.world;
    let s = report.section("Comparisons");
    for set in study.comparison_figures() {
        let sub = s.subsection(set.title);
        let cells: Vec<_> = set
            .series
            .iter()
            .filter_map(|&(k, m)| run.test.get(k, m))
            .collect();
        if cells.len() != set.series.len() {
            continue;
        }
        let rs: Vec<&ScenarioResult> = cells.iter().map(|m| &m.raw).collect();
        let es: Vec<&ResultEntry> = cells.iter().map(|m| &m.entry).collect();
        comparison_figures(dir, sub, world, set.title, set.stem, &rs, &es)?;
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
    t.filterable(&["comparison", "metric"])?;
    t.caption("Two-sample tests: Fisher's exact test for survival (effect: difference of rates), Mann–Whitney U for distance and coverage (effect: Cliff's δ, positive when a is larger); bootstrap 95% intervals of medians (survival: Wilson intervals).");
    for c in &run.data.comparisons {
        t.row(vec![
            Cell::new(c.title.clone()),
            Cell::new(c.metric.name()),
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
    Ok(())
}
/// Coverage maps, distance box plots and (where the episodes are alike) histograms of
/// several results in one subsection.
fn comparison_figures(
    dir: &Path,
    sub: &mut Section,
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

/// Training curves per preset and the table of where the policies came from.
pub(super) fn training(
    report: &mut HtmlReport,
    dir: &Path,
    study: &Study,
    data: &ReproduceData,
) -> Result<(), ReportError> {
    let s = report.section("Training");
    // One figure per preset: `training` for the default preset, `training_NAME` for others.
    for (i, &preset) in study.presets.iter().enumerate() {
        let names = ARCHITECTURES.map(|a| preset.policy_name(a));
        let runs: Vec<CurveRun> = data
            .training
            .iter()
            .filter(|r| names.contains(&r.policy.as_str()) && !r.history.is_empty())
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
            format!("training_{}", preset.name())
        };
        let f = fig(
            "training",
            training_curves(
                dir,
                &stem,
                &format!(
                    "Training, {} preset: best and mean candidate return per generation",
                    preset.name()
                ),
                &runs,
            ),
        )?;
        s.figure(
            &f,
            format!(
                "CMA-ES training curves of the {} preset (scores under its own training reward); \
                 the fine-tuning phase is shaded.",
                preset.name()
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
    for p in &data.policies {
        let Some(r) = data.training.iter().find(|r| r.policy == p.policy) else {
            continue;
        };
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
    Ok(())
}

/// A number of metres as the report writes it, with a true minus sign.
fn metres(x: f64) -> String {
    format!("{x}").replace('-', "−")
}

/// The arena runs: table and example trajectories.
pub(super) fn transfer(
    report: &mut HtmlReport,
    dir: &Path,
    study: &Study,
    run: &Reproduction,
) -> Result<(), ReportError> {
    let data = &run.data;
    let s = report.section("Transfer experiments (arena, in simulation)");
    let mask = TRANSFER_MASK.name();
    s.paragraph(format!(
        "The fault-tolerant policies with the {mask} sensor dead, in the paper's {} m × {} m \
         arena for {TRANSFER_SECONDS} s ({} steps of {} s), from a fixed start facing along the \
         long side: the empty arena, and the same arena with a {} m obstacle {} m ahead of the \
         start. Episodes differ only in their noise.",
        metres(ARENA_WIDTH),
        metres(ARENA_HEIGHT),
        run.transfer_steps,
        run.transfer_step_seconds,
        metres(OBSTACLE_SIDE),
        metres(OBSTACLE_GAP),
    ));
    s.table(entries_table("Arena runs", &data.transfer)?);
    // The default preset's policy keeps the plain file names (`traj_arena`).
    let default_ft = study
        .presets
        .first()
        .map(|&p| PolicyKey::Learned(p, ftnav_learn::policy::file::Architecture::FaultTolerant));
    for a in &run.transfer {
        let (r, e) = (&a.measured.raw, &a.measured.entry);
        let (arena, name) = &TRANSFER_ARENAS[a.arena];
        if r.trajectories.is_empty() {
            continue;
        }
        let Ok(aw) = arena.build(&data.sim.maze, 0) else {
            continue;
        };
        let stem = if default_ft == Some(a.measured.policy) {
            format!("traj_{name}")
        } else {
            format!("traj_{name}_{}", r.policy)
        };
        let f = trajectory_figure(
            dir,
            &stem,
            &format!("Arena ({name}): {}, {mask} dead", r.policy),
            &aw,
            r,
            &TrajectoryStyle::default(),
        )?;
        s.figure(
            &f,
            format!(
                "{} of episodes survive the {TRANSFER_SECONDS} s; they visit {:.1} cells of \
                 the 8 × 4 grid and {:.0} distinct map cells on average.",
                pct(e.survival_rate),
                e.coverage_cells.mean,
                e.map_cells.mean
            ),
        );
    }
    Ok(())
}

/// The robustness scenarios in words: the sensor faults, the sensor they are on, and
/// the motor faults.
fn fault_types(scenarios: &[FaultScenario]) -> (Vec<String>, &'static str, Vec<String>) {
    let mut sensor_faults = Vec::new();
    let mut sensor = SENSOR_NAMES[1];
    let mut motors = Vec::new();
    for sc in scenarios {
        let spec = &sc.spec;
        for (i, f) in spec.sensors.iter().enumerate() {
            let what = match *f {
                SensorFault::None => continue,
                SensorFault::Dead => "dead".to_string(),
                SensorFault::Stuck { value } => format!("stuck at {} m", metres(value)),
                SensorFault::Freeze => "frozen".to_string(),
                SensorFault::Noise { sigma } => format!("extra noise σ = {} m", metres(sigma)),
                SensorFault::Dropout { probability } => format!("{} dropouts", pct(probability)),
                SensorFault::Intermittent { fraction } => {
                    format!("intermittent ({} of readings lost)", pct(fraction))
                }
                SensorFault::Bias { offset } => format!("a {} m bias", metres(offset)),
                SensorFault::Drift { rate } => format!("a drift of {} m per step", metres(rate)),
                SensorFault::Scale { factor } => format!("reading {factor} × the range"),
            };
            let timing = spec.sensor_timing[i];
            let text = match (*f, timing.onset) {
                (SensorFault::Dead, Onset::Step(k)) if k > 0 && timing.recovery.is_none() => {
                    format!("death at step {k}")
                }
                _ if timing == FaultTiming::ALWAYS => what,
                _ => format!("{what} ({})", timing.describe()),
            };
            sensor = SENSOR_NAMES[i];
            sensor_faults.push(text);
        }
        for (side, gain) in ["left", "right"].iter().zip(spec.motor_gains) {
            if gain < 1.0 {
                let speed = if gain == 0.5 {
                    "half speed".to_string()
                } else {
                    format!("{} speed", pct(gain))
                };
                motors.push(format!("a weak {side} motor ({speed})"));
            }
        }
    }
    (sensor_faults, sensor, motors)
}

/// Every policy against every fault type, and the sensor-noise sweep.
pub(super) fn robustness(
    report: &mut HtmlReport,
    dir: &Path,
    study: &Study,
    data: &ReproduceData,
) -> Result<(), ReportError> {
    let s = report.section("Robustness beyond the paper");
    let (sensor_faults, sensor, motors) = fault_types(&study.robustness_scenarios());
    s.paragraph(format!(
        "Every policy against every fault type on the {sensor} sensor ({}) and {}; each policy \
         with its preset's ξ (the paper preset's told by the simulator, the others' from the \
         online detector). Test maze.",
        sensor_faults.join(", "),
        motors.join(", ")
    ));
    s.table(entries_table("Fault types", &data.robustness)?);
    let f = survival_figure(
        dir,
        "robustness",
        "Survival and coverage against fault types",
        &data.robustness,
    )?;
    s.figure(
        &f,
        "Survival (left) and coverage (right: mean cells of the 8 × 4 grid, then of the \
         80 × 40 map) against each fault type.",
    );
    let f = grid_figure(
        dir,
        "robustness_grid",
        "Fault types: coverage (colour) and survival (text)",
        &data.robustness,
    )?;
    s.figure(
        &f,
        "Every policy against every fault type: colour the mean cells of the 8 × 4 grid, \
         text the survival, then the mean cells of the 8 × 4 grid and of the 80 × 40 map.",
    );
    let mut t = Table::new([
        "outlier rate",
        "policy",
        "survival",
        "95% CI",
        "median distance (m)",
        "mean cells (8×4)",
        "mean cells visited (80×40)",
    ]);
    t.filterable(&["outlier rate", "policy"])?;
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
                Cell::num(format!("{:.0}", e.map_cells.mean)),
            ])?;
        }
    }
    s.table(t);
    Ok(())
}

/// How the report was made.
pub(super) fn provenance(report: &mut HtmlReport, data: &ReproduceData) {
    let s = report.section("How this report was made");
    s.pre(data.command_line.join(" "));
    s.paragraph("All numbers are in results.json beside this file; every figure is in figures/ as SVG and PNG.");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_robustness_faults_read_as_the_report_words_them() {
        let study = Study::new(true, 1, &[]);
        let (faults, sensor, motors) = fault_types(&study.robustness_scenarios());
        assert_eq!(sensor, "front");
        assert_eq!(
            faults.join(", "),
            "dead, stuck at 1 m, extra noise σ = 0.3 m, 30% dropouts, a −0.3 m bias, death at step 30"
        );
        assert_eq!(motors, ["a weak left motor (half speed)"]);
    }
}
