//! The command line: every flag, its default and its help text.

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand};
use ftnav_learn::cmaes::Mode;
use ftnav_learn::policy::file::Architecture;
use ftnav_learn::preset::Preset;
use ftnav_learn::run::ScalingKind;
use ftnav_learn::train::limits::{MAX_GAIN, MAX_GENERATIONS, MAX_RESTARTS, MAX_SIGMA};
use ftnav_learn::train::{FaultSampling, SearchStart};
use std::path::PathBuf;
use std::str::FromStr;

/// Learn and test fault-tolerant navigation behaviours for small robots.
///
/// ftnav simulates a differential-drive robot with three ultrasonic sensors in random
/// perfect mazes, trains neural-network controllers with CMA-ES, and measures how they
/// behave when sensors die.
#[derive(Debug, Parser)]
#[command(name = "ftnav", version, about, long_about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Measure the simulator's speed (episodes per second, physics steps per second).
    Bench(BenchArgs),
    /// Evaluate policies with the paper's protocol under fault scenarios.
    ///
    /// Runs N episodes from random start poses in one fixed test maze (and optionally in
    /// held-out mazes) for every (policy, fault scenario), in parallel; the results are
    /// bit-identical for any thread count. Writes DIR/results.json, DIR/episodes.csv,
    /// DIR/trajectories.json and DIR/replay.json (the recorded episodes, for `ftnav replay`).
    Eval(EvalArgs),
    /// Train a learned policy with CMA-ES under a training preset (`ftnav` by default, or
    /// `paper`, the paper's settings).
    ///
    /// Writes DIR/policy.json, DIR/training.csv and, every few generations, an atomic
    /// DIR/checkpoint.json; `ftnav train --resume DIR` continues an interrupted run and ends
    /// bit-identical to an uninterrupted one. Ctrl-C writes a checkpoint and stops.
    Train(Box<TrainArgs>),
    /// Reproduce the paper's experiments end to end and write an HTML report.
    ///
    /// Trains both learned policies under both training presets, `ftnav` (the default)
    /// and `paper` (or takes the shipped ones with --pretrained), evaluates them, the
    /// Braitenberg vehicle and the reactive controller in all seven fault scenarios on the
    /// test maze and held-out mazes, runs the arena transfer experiments and the
    /// robustness study, and writes DIR/report.html (with an episode replay), DIR/figures/,
    /// DIR/results.json, DIR/replay.json and the claims table with a verdict per preset.
    Reproduce(ReproduceArgs),
    /// Write the recorded episodes of an `eval` or `reproduce` output as an interactive
    /// replay page.
    ///
    /// Reads DIR/replay.json and writes one self-contained HTML file (inline script and
    /// styles, nothing fetched): walls, the robot, its sensor cones at the measured ranges,
    /// the trail and the reward grid, with a timeline, play/pause, speed and pickers for the
    /// policy, the fault scenario and the episode.
    Replay(ReplayArgs),
    /// Export a learned policy as C99 (and an Arduino sketch for the mBot).
    ///
    /// Writes DIR/ftnav_policy.h and DIR/ftnav_policy.c (target c), plus
    /// DIR/ftnav_robot.ino (target arduino): dependency-free C that computes the same
    /// commands as ftnav's policy, with the weights in program memory on AVR. Nothing is
    /// written unless every file is generated.
    Export(ExportArgs),
}

/// Options of `ftnav bench`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct BenchArgs {
    /// Print the measurements as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Episodes per measurement (full-length 60-step episodes).
    #[arg(long, default_value_t = 4000, value_parser = u64_in(1, MAX_BENCH_EPISODES))]
    pub episodes: u64,
    /// Worker threads for the all-threads measurement (default: all cores).
    #[arg(long, value_parser = u64_in(1, 1024))]
    pub threads: Option<u64>,
    /// Master seed of the benchmark episodes.
    #[arg(long, default_value_t = 1, value_parser = u64_in(0, u64::MAX))]
    pub seed: u64,
    /// Simulator configuration file (TOML); default: the paper's setting.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// What to measure: the simulator, training generations, and the optimizer alone.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "sim,training,optimizer"
    )]
    pub sections: Vec<BenchSection>,
}

/// A part of `ftnav bench`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchSection {
    /// Full-length episodes per second, physics steps per second.
    Sim,
    /// Seconds per training generation (16 candidates × 8 episodes) of both policies.
    Training,
    /// CMA-ES ask + tell per generation, both modes, n = 1,122 and 2,500.
    Optimizer,
}

/// Default seed of the fixed test maze.
pub const DEFAULT_TEST_MAZE_SEED: u64 = 2019;
/// Default master seed of evaluation episodes.
pub const DEFAULT_EVAL_SEED: u64 = 1;

/// Options of `ftnav eval`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct EvalArgs {
    /// Policies to evaluate, comma-separated: braitenberg (the paper's baseline), reactive
    /// (a hand-written two-rule controller), simple, fault-tolerant (the shipped policies
    /// trained with the default `ftnav` preset), paper-simple, paper-fault-tolerant (the
    /// shipped policies of the `paper` preset), or the path of a policy.json written by
    /// `ftnav train`.
    #[arg(long, default_value = "braitenberg", value_name = "LIST")]
    pub policy: String,
    /// Fault scenarios, comma-separated; `all` for the paper's seven masks (none, front,
    /// left, right, front+left, front+right, sides); `realistic` for the battery of the
    /// faults real sensors have (the seven masks, then dead, stuck at 0.5/1.5/4 m, freeze,
    /// dropout 0.5, intermittent 0.5, noise 0.2, bias −0.25, drift 0.02 and scale 0.7 on
    /// each sensor and a half-strength motor on each side, each from the reset and from a
    /// random step). Typed faults: dead:front, stuck:left=0.5, freeze:front,
    /// noise:front=0.2, dropout:right=0.3, intermittent:front=0.4, bias:front=-0.25,
    /// drift:left=0.01, scale:front=0.7, motor:left=0.5; each term may end in @STEP,
    /// @STEP..RECOVERY or @random (dead:front@30, freeze:left@10..40); join terms with +.
    #[arg(long, default_value = "all", value_name = "LIST")]
    pub faults: String,
    /// Where the fault-tolerant policy's working-sensor flags ξ come from: `detected` (the
    /// online fault detector, what a robot has) or `oracle` (the simulator's truth, the
    /// paper's protocol). Default: the configuration's `detection.xi` (`detected`).
    #[arg(long, value_name = "MODE", value_parser = ["oracle", "detected"])]
    pub xi: Option<String>,
    /// Episodes per scenario and maze (at most 1,000,000; and the evaluation's estimated
    /// memory at most 2 GiB).
    #[arg(long, default_value_t = 100, value_name = "N", value_parser = u32_in(1, MAX_EVAL_EPISODES))]
    pub episodes: u32,
    /// Seed of the fixed test maze.
    #[arg(long, default_value_t = DEFAULT_TEST_MAZE_SEED, value_name = "S", value_parser = u64_in(0, u64::MAX))]
    pub maze_seed: u64,
    /// Further held-out mazes (seeds maze-seed + 1 … maze-seed + K), reported separately
    /// (at most 1000).
    #[arg(long, default_value_t = 0, value_name = "K", value_parser = u32_in(0, MAX_HELD_OUT))]
    pub held_out: u32,
    /// Master seed of start poses and noise.
    #[arg(long, default_value_t = DEFAULT_EVAL_SEED, value_name = "S", value_parser = u64_in(0, u64::MAX))]
    pub seed: u64,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long, value_name = "N", value_parser = u64_in(1, 1024))]
    pub threads: Option<u64>,
    /// Simulator configuration file (TOML); default: the paper's setting.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Most episodes per scenario and maze of `ftnav eval`.
pub const MAX_EVAL_EPISODES: u32 = 1_000_000;
/// Most held-out mazes of `ftnav eval`.
pub const MAX_HELD_OUT: u32 = 1000;
/// Most episodes per measurement of `ftnav bench`.
pub const MAX_BENCH_EPISODES: u64 = 10_000_000;

/// The integer of a flag, with the allowed range in the error (negative numbers reach this
/// check: every command allows them as values).
fn int_in(s: &str, lo: i128, hi: i128) -> Result<i128, String> {
    match s.trim().parse::<i128>() {
        Ok(v) if (lo..=hi).contains(&v) => Ok(v),
        _ => Err(format!("must be an integer from {lo} to {hi}, got `{s}`")),
    }
}

/// A value parser of integers in `lo..=hi`.
pub fn u64_in(lo: u64, hi: u64) -> impl Fn(&str) -> Result<u64, String> + Clone + Send + Sync {
    move |s| int_in(s, lo.into(), hi.into()).map(|v| v as u64)
}

/// A value parser of integers in `lo..=hi`.
pub fn u32_in(lo: u32, hi: u32) -> impl Fn(&str) -> Result<u32, String> + Clone + Send + Sync {
    move |s| int_in(s, lo.into(), hi.into()).map(|v| v as u32)
}

/// A value parser of numbers in (0, `hi`].
pub fn positive_f64(hi: f64) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync {
    move |s| match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= hi => Ok(v),
        _ => Err(format!("must be a number in (0, {hi}], got `{s}`")),
    }
}

/// A value parser over a library type read with its `FromStr`: `--help` lists `names` (the
/// type's names), and a value that is none of them is refused with the flag and the names.
pub fn named<T>(names: &'static [&'static str]) -> impl TypedValueParser<Value = T>
where
    T: FromStr + Clone + Send + Sync + 'static,
    T::Err: std::error::Error + Send + Sync + 'static,
{
    PossibleValuesParser::new(names.iter().copied()).try_map(|s| s.parse::<T>())
}

/// Options of `ftnav train`.
///
/// Every setting starts from the preset; a flag given on the command line replaces the
/// preset's value.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct TrainArgs {
    /// The network to train: the simple end-to-end policy (1,122 weights) or the modular
    /// fault-tolerant policy (2,590 weights).
    #[arg(long, value_parser = named::<Architecture>(&Architecture::NAMES), required_unless_present = "resume")]
    pub policy: Option<Architecture>,
    /// The training preset: `ftnav` (default), ftnav's configuration, which trains the
    /// learned policies to explore while avoiding walls, or `paper`, SPEC §5's reward and
    /// §7's training settings (see docs/DECISIONS.md).
    #[arg(long, value_parser = named::<Preset>(&Preset::NAMES), default_value = Preset::default().name())]
    pub preset: Preset,
    /// Where the policy's working-sensor flags ξ come from in training: `detected` (the
    /// online fault detector) or `oracle` (the simulator's truth). Default: the preset's
    /// (`detected` for the `ftnav` fault-tolerant policy, `oracle` for the others; see
    /// docs/DECISIONS.md), unless the configuration file sets `detection.xi`.
    #[arg(long, value_name = "MODE", value_parser = ["oracle", "detected"])]
    pub xi: Option<String>,
    /// Generations of the main phase (paper: 1000; at most 10,000,000).
    #[arg(long, value_name = "N", value_parser = u64_in(0, MAX_GENERATIONS))]
    pub generations: Option<u64>,
    /// Generations of fine-tuning from the chosen solution with σ = 0.01 (paper: 200; at
    /// most 10,000,000).
    #[arg(long, value_name = "N", value_parser = u64_in(0, MAX_GENERATIONS))]
    pub fine_tune: Option<u64>,
    /// Covariance model of CMA-ES: `sep`, separable (diagonal), the default for networks,
    /// or `full`, full covariance (the paper's algorithm).
    #[arg(long, value_parser = named::<Mode>(&Mode::NAMES))]
    pub optimizer: Option<Mode>,
    /// Spread of the initial search over the parameters (see docs/DECISIONS.md):
    /// `uniform`, every weight and bias starts with standard deviation σ (C = I), or
    /// `fan-in` (default), weights start with σ · gain / √fan-in (see --search-gain),
    /// first-layer weights divided by their input's typical magnitude, biases with σ.
    #[arg(long, value_parser = named::<ScalingKind>(&ScalingKind::NAMES))]
    pub search_scaling: Option<ScalingKind>,
    /// Gain of the fan-in scaling: a weight with fan-in k starts with σ · gain / √k
    /// (default 2; in (0, 1000]).
    #[arg(long, value_name = "G", value_parser = positive_f64(MAX_GAIN))]
    pub search_gain: Option<f64>,
    /// Initial step size of every main-phase run (paper: 0.1; in (0, 100]).
    #[arg(long, value_name = "S", value_parser = positive_f64(MAX_SIGMA))]
    pub sigma: Option<f64>,
    /// Step size of the fine-tuning (paper: 0.01; in (0, 100]).
    #[arg(long, value_name = "S", value_parser = positive_f64(MAX_SIGMA))]
    pub fine_tune_sigma: Option<f64>,
    /// Draw the candidates of a generation independently instead of in mirrored pairs
    /// m ± σy with pairwise selection (the default).
    #[arg(long)]
    pub independent_sampling: bool,
    /// Master seed of the run.
    #[arg(long, default_value_t = 1, value_name = "S", value_parser = u64_in(0, u64::MAX))]
    pub seed: u64,
    /// Fault scenarios drawn per training episode, comma-separated, uniformly (default:
    /// none for the simple policy, the seven masks for the fault-tolerant one).
    #[arg(long, value_name = "LIST")]
    pub faults: Option<String>,
    /// How a generation's episodes draw their fault scenarios: `independent`, each
    /// episode independently (the paper), or `stratified`, so that every scenario gets its
    /// share of every generation.
    #[arg(long, value_parser = named::<FaultSampling>(&FaultSampling::NAMES))]
    pub fault_sampling: Option<FaultSampling>,
    /// A curriculum: the first N generations of every main-phase run train on
    /// --warmup-faults (default `none`) before --faults take over.
    #[arg(long, value_name = "N", value_parser = u64_in(0, MAX_GENERATIONS))]
    pub warmup: Option<u64>,
    /// Fault scenarios of the warm-up generations, comma-separated, uniformly.
    #[arg(long, value_name = "LIST", requires = "warmup")]
    pub warmup_faults: Option<String>,
    /// Where the search starts: `origin`, all weights 0 (the paper), or `imitation`, a
    /// hand-written demonstrator cloned into the network by supervised learning (the
    /// scanning controller for the fault-tolerant policy, the reactive one for the simple
    /// policy; default settings; the run's seed draws its episodes and initial weights; see
    /// docs/DECISIONS.md, "Imitation start").
    #[arg(long, value_parser = named::<SearchStart>(&SearchStart::NAMES))]
    pub start: Option<SearchStart>,
    /// Further independent main-phase runs; the best by validation is fine-tuned (at
    /// most 1000).
    #[arg(long, value_name = "N", value_parser = u32_in(0, MAX_RESTARTS as u32))]
    pub restarts: Option<u32>,
    /// Episodes per candidate and generation (paper: 8; at most 100,000).
    #[arg(long, value_name = "N", value_parser = u64_in(1, 100_000))]
    pub episodes_per_candidate: Option<u64>,
    /// CMA-ES population (paper: 16; 2 to 100,000, and the run's estimated memory at most
    /// 2 GiB).
    #[arg(long, value_name = "N", value_parser = u64_in(2, 100_000))]
    pub population: Option<u64>,
    /// Simulator configuration file (TOML); default: the paper's setting.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long, value_name = "N", value_parser = u64_in(1, 1024))]
    pub threads: Option<u64>,
    /// Write a checkpoint every N generations.
    #[arg(long, default_value_t = 10, value_name = "N", value_parser = u64_in(1, u64::MAX))]
    pub checkpoint_every: u64,
    /// Stop (with a checkpoint) after this many generations in this invocation; for
    /// splitting a run over several sessions.
    #[arg(long, value_name = "N", value_parser = u64_in(1, u64::MAX))]
    pub stop_after: Option<u64>,
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR", required_unless_present = "resume")]
    pub out: Option<PathBuf>,
    /// Continue the run checkpointed in DIR.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["policy", "preset", "out", "config", "faults", "search_scaling", "search_gain", "independent_sampling", "fault_sampling", "warmup", "warmup_faults", "start", "restarts", "episodes_per_candidate", "population", "sigma", "fine_tune_sigma"])]
    pub resume: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Options of `ftnav reproduce`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct ReproduceArgs {
    /// A small run (short training with a smaller validation, fewer episodes and mazes) that
    /// finishes in under a minute: for trying the pipeline, not for conclusions.
    #[arg(long)]
    pub quick: bool,
    /// Use the shipped trained policies instead of training.
    #[arg(long)]
    pub pretrained: bool,
    /// Only this training preset's policies (default: both): `ftnav`, ftnav's
    /// configuration, which trains the learned policies to explore while avoiding walls, or
    /// `paper`, SPEC §5's reward and §7's training settings.
    #[arg(long, value_parser = named::<Preset>(&Preset::NAMES))]
    pub preset: Option<Preset>,
    /// Output folder (created if missing). Training resumes from DIR/train if present.
    #[arg(long, value_name = "DIR", default_value = "reproduce")]
    pub out: PathBuf,
    /// Master seed of training and evaluation.
    #[arg(long, default_value_t = 1, value_name = "S", value_parser = u64_in(0, u64::MAX))]
    pub seed: u64,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long, value_name = "N", value_parser = u64_in(1, 1024))]
    pub threads: Option<u64>,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
}

/// Options of `ftnav export`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct ExportArgs {
    /// The learned policy: simple, fault-tolerant, paper-simple, paper-fault-tolerant (the
    /// shipped ones) or a policy.json written by `ftnav train`.
    #[arg(long, value_name = "NAME|FILE.json")]
    pub policy: String,
    /// What to generate: c (ftnav_policy.h, ftnav_policy.c) or arduino (the same plus
    /// ftnav_robot.ino for the mBot's mCore board).
    #[arg(long, value_name = "c|arduino", default_value = "c")]
    pub target: String,
    /// Output folder (created if missing). For the Arduino IDE name it ftnav_robot.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Options of `ftnav replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// The --out folder of `ftnav eval` or `ftnav reproduce` (it holds replay.json).
    #[arg(long, value_name = "DIR")]
    pub from: PathBuf,
    /// The page to write.
    #[arg(long, value_name = "FILE.html", default_value = "replay.html")]
    pub out: PathBuf,
    /// Print nothing.
    #[arg(long)]
    pub quiet: bool,
}
