//! The per-(policy, fault) summary written to `results.json`, the whole `results.json` of
//! an evaluation ([`EvalResultsFile`], written by `ftnav eval` and by Python's
//! `ftnav.evaluate`), and `episodes.csv`.

use crate::stats::{histogram, mean, median, summarize, wilson_interval};
use ftnav_learn::eval::{DetectionSummary, EpisodeRecord, EvalProtocol, EvalWorld, ScenarioResult};
use ftnav_learn::policy::Policy;
use ftnav_learn::run::Evaluation;
use ftnav_sim::detect::XiMode;
use ftnav_sim::env::SimConfig;
use ftnav_sim::faults::FaultScenario;
use serde::{Deserialize, Serialize};

/// Seeds of an evaluation.
#[derive(Debug, Serialize)]
pub struct EvalSeeds {
    /// Master seed of start poses and noise.
    pub seed: u64,
    /// Seed of the fixed test maze.
    pub maze_seed: u64,
    /// Seeds of the held-out mazes.
    pub held_out_maze_seeds: Vec<u64>,
}

impl EvalSeeds {
    /// The seeds of an evaluation with master seed `seed` over `worlds` (the test maze
    /// first, then the held-out mazes).
    pub fn new(seed: u64, worlds: &[EvalWorld]) -> Self {
        EvalSeeds {
            seed,
            maze_seed: worlds[0].seed,
            held_out_maze_seeds: worlds[1..].iter().map(|w| w.seed).collect(),
        }
    }
}

/// What an evaluation ran: the simulator, the protocol, the policies and the scenarios.
#[derive(Debug, Serialize)]
pub struct EvalConfigRecord<'a> {
    /// The simulator configuration.
    pub sim: &'a SimConfig,
    /// The protocol.
    pub protocol: &'a EvalProtocol,
    /// The policies' names.
    pub policies: Vec<&'a str>,
    /// The fault scenarios.
    pub faults: Vec<&'a FaultScenario>,
}

/// Wall-clock time of an evaluation.
#[derive(Debug, Serialize)]
pub struct Timing {
    /// Seconds.
    pub seconds: f64,
    /// Worker threads.
    pub threads: usize,
}

/// `results.json` of an evaluation.
#[derive(Debug, Serialize)]
pub struct EvalResultsFile<'a> {
    ftnav_version: &'static str,
    command_line: Vec<String>,
    seeds: EvalSeeds,
    config: EvalConfigRecord<'a>,
    results: Vec<ResultEntry>,
    held_out_results: Vec<ResultEntry>,
    timing: Timing,
}

impl<'a> EvalResultsFile<'a> {
    /// The test maze's entries.
    pub fn results(&self) -> &[ResultEntry] {
        &self.results
    }

    /// The held-out mazes' entries.
    pub fn held_out_results(&self) -> &[ResultEntry] {
        &self.held_out_results
    }

    /// The file of `evaluation` run with `policies`, with results `test` (the test maze)
    /// and `held_out`.
    pub fn new(
        command_line: Vec<String>,
        evaluation: &'a Evaluation,
        policies: &'a [Box<dyn Policy>],
        (test, held_out): (&[ScenarioResult], &[ScenarioResult]),
        timing: Timing,
    ) -> Self {
        EvalResultsFile {
            ftnav_version: env!("CARGO_PKG_VERSION"),
            command_line,
            seeds: EvalSeeds::new(evaluation.protocol.seed, &evaluation.worlds),
            config: EvalConfigRecord {
                sim: &evaluation.sim,
                protocol: &evaluation.protocol,
                policies: policies.iter().map(|p| p.name()).collect(),
                faults: evaluation.scenarios.iter().collect(),
            },
            results: test.iter().map(summarize_scenario).collect(),
            held_out_results: held_out.iter().map(summarize_scenario).collect(),
            timing,
        }
    }
}

/// Number of bins of the steps-survived histogram (10 steps each for 60-step episodes).
pub const HISTOGRAM_BINS: usize = 6;

/// Histogram of steps survived.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Histogram {
    /// Width of a bin, policy steps.
    pub bin_width: f64,
    /// Episodes per bin; bins are [0, w), [w, 2w), …, the last closed on the right.
    pub counts: Vec<u64>,
}

/// Steps survived.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepsSurvived {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// Histogram over the episode.
    pub histogram: Histogram,
}

/// Mean and median.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeanMedian {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
}

/// The five-number summary plus the mean.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Distribution {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// First quartile.
    pub q1: f64,
    /// Third quartile.
    pub q3: f64,
    /// Minimum.
    pub min: f64,
    /// Maximum.
    pub max: f64,
}

/// One entry of `results.json`: a (policy, fault) pair.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResultEntry {
    /// The policy's name.
    pub policy: String,
    /// The fault scenario's name.
    pub fault: String,
    /// Where the policy's working-sensor flags ξ came from (`oracle` or `detected`).
    #[serde(default)]
    pub xi: XiMode,
    /// How the online fault detector did (computed in both modes).
    #[serde(default)]
    pub detection: DetectionSummary,
    /// Number of episodes.
    pub episodes: usize,
    /// Seeds of the mazes the episodes ran in.
    pub maze_seeds: Vec<u64>,
    /// Fraction of episodes with no collision in the whole episode.
    pub survival_rate: f64,
    /// Wilson 95 % interval of the survival rate.
    pub survival_ci95: [f64; 2],
    /// Policy steps survived.
    pub steps_survived: StepsSurvived,
    /// Simulated seconds survived.
    pub seconds_survived: MeanMedian,
    /// Distance travelled per episode, metres.
    pub distance_m: Distribution,
    /// Cells of the 8 × 4 grid visited.
    pub coverage_cells: MeanMedian,
    /// Distinct cells of the 80 × 40 map visited per episode (10 cm cells).
    pub map_cells: MeanMedian,
    /// Straight-line distance from start to end per episode, metres.
    pub net_displacement_m: MeanMedian,
    /// Mean episode return.
    pub mean_return: f64,
    /// Entry counts on the 80 × 40 map over all episodes, row-major from the lower-left.
    pub coverage_map: Vec<u32>,
}

fn column(episodes: &[EpisodeRecord], f: impl Fn(&EpisodeRecord) -> f64) -> Vec<f64> {
    episodes.iter().map(f).collect()
}

/// Summarises one scenario.
pub fn summarize_scenario(r: &ScenarioResult) -> ResultEntry {
    let eps = &r.episodes;
    let survived = eps.iter().filter(|e| !e.collided).count() as u64;
    let n = eps.len() as u64;
    let (lo, hi) = wilson_interval(survived, n, 0.95);
    let steps = column(eps, |e| f64::from(e.steps_survived));
    let seconds = column(eps, |e| e.seconds_survived);
    let cells = column(eps, |e| f64::from(e.coverage_cells));
    let map_cells = column(eps, |e| f64::from(e.map_cells));
    let displacement = column(eps, |e| e.net_displacement);
    let dist = summarize(&column(eps, |e| e.distance));
    let mut maze_seeds: Vec<u64> = Vec::new();
    for e in eps {
        if !maze_seeds.contains(&e.maze_seed) {
            maze_seeds.push(e.maze_seed);
        }
    }
    let bin_width = f64::from(r.steps_per_episode) / HISTOGRAM_BINS as f64;
    ResultEntry {
        policy: r.policy.clone(),
        fault: r.scenario.name.clone(),
        xi: r.xi,
        detection: r.detection(),
        episodes: eps.len(),
        maze_seeds,
        survival_rate: if n == 0 {
            0.0
        } else {
            survived as f64 / n as f64
        },
        survival_ci95: [lo, hi],
        steps_survived: StepsSurvived {
            mean: mean(&steps),
            median: median(&steps),
            histogram: Histogram {
                bin_width,
                counts: histogram(&steps, bin_width, HISTOGRAM_BINS),
            },
        },
        seconds_survived: MeanMedian {
            mean: mean(&seconds),
            median: median(&seconds),
        },
        distance_m: Distribution {
            mean: dist.mean,
            median: dist.median,
            q1: dist.q1,
            q3: dist.q3,
            min: dist.min,
            max: dist.max,
        },
        coverage_cells: MeanMedian {
            mean: mean(&cells),
            median: median(&cells),
        },
        map_cells: MeanMedian {
            mean: mean(&map_cells),
            median: median(&map_cells),
        },
        net_displacement_m: MeanMedian {
            mean: mean(&displacement),
            median: median(&displacement),
        },
        mean_return: mean(&column(eps, |e| e.episode_return)),
        coverage_map: r.coverage_map.visits().to_vec(),
    }
}

fn fixed6<S: serde::Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(&format_args!("{x:.6}"))
}

fn shortest<S: serde::Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(x)
}

/// One row of `episodes.csv`: an episode of a (policy, fault), by column name.
#[derive(Serialize)]
struct EpisodeRow<'a> {
    policy: &'a str,
    fault: &'a str,
    maze_seed: u64,
    episode: u32,
    seed: u64,
    #[serde(serialize_with = "fixed6")]
    start_x: f64,
    #[serde(serialize_with = "fixed6")]
    start_y: f64,
    #[serde(serialize_with = "fixed6")]
    start_theta: f64,
    steps_survived: u32,
    steps_total: u32,
    collided: bool,
    #[serde(serialize_with = "shortest")]
    seconds_survived: f64,
    #[serde(serialize_with = "fixed6")]
    distance_m: f64,
    coverage_cells: u32,
    map_cells: u32,
    #[serde(serialize_with = "fixed6")]
    net_displacement_m: f64,
    #[serde(rename = "return", serialize_with = "shortest")]
    episode_return: f64,
}

/// `episodes.csv`: a header and one row per episode of every result, in order.
pub fn episodes_csv<'a>(results: impl IntoIterator<Item = &'a ScenarioResult>) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut any = false;
    for r in results {
        for e in &r.episodes {
            any = true;
            w.serialize(EpisodeRow {
                policy: &r.policy,
                fault: &r.scenario.name,
                maze_seed: e.maze_seed,
                episode: e.index,
                seed: e.seed,
                start_x: e.start.x,
                start_y: e.start.y,
                start_theta: e.start.theta,
                steps_survived: e.steps_survived,
                steps_total: e.steps_total,
                collided: e.collided,
                seconds_survived: e.seconds_survived,
                distance_m: e.distance,
                coverage_cells: e.coverage_cells,
                map_cells: e.map_cells,
                net_displacement_m: e.net_displacement,
                episode_return: e.episode_return,
            })
            .expect("rows serialize into memory");
        }
    }
    if !any {
        w.write_record(EPISODES_CSV_HEADER.split(','))
            .expect("the header writes into memory");
    }
    String::from_utf8(w.into_inner().expect("an in-memory writer flushes"))
        .expect("the rows are UTF-8")
}

/// The header of `episodes.csv`.
pub const EPISODES_CSV_HEADER: &str = "policy,fault,maze_seed,episode,seed,start_x,start_y,start_theta,steps_survived,steps_total,collided,seconds_survived,distance_m,coverage_cells,map_cells,net_displacement_m,return";
