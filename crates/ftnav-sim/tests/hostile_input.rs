//! Hostile input to the simulator's loaders: structure-aware property tests of the config
//! and map loaders ("an error or a valid, usable object, never a panic"), and regression
//! tests of the inputs that used to panic, abort or be accepted.
//!
//! The property tests run a bounded number of cases (`PROPTEST_CASES` overrides it); the
//! `cargo fuzz` targets in `fuzz/` run the same loaders for as long as wanted.

use ftnav_sim::env::{Env, EnvError, SimConfig};
use ftnav_sim::faults::FaultSpec;
use ftnav_sim::robot::WheelCommand;
use ftnav_sim::world::arena::{parse_map, MapError, WorldSpec};
use ftnav_sim::world::{MAX_COORDINATE, MAX_WORLD_SIDE};
use proptest::prelude::*;
use std::path::PathBuf;

/// Numbers a user (or a typo) can write: ordinary ones, and every extreme.
fn hostile_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0..10.0f64,
        1 => proptest::num::f64::ANY,
        1 => prop::sample::select(vec![
            0.0, -0.0, 1e308, -1e308, f64::MAX, f64::MIN, f64::NAN, f64::INFINITY,
            f64::NEG_INFINITY, 5e-324, 1e6, -1e6, 1e4, 1000.0, 4294967295.0,
        ]),
    ]
}

/// A float as TOML writes it.
fn toml_f64(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{v:?}")
    }
}

/// A TOML value of any type, most often a number.
fn hostile_value() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => hostile_f64().prop_map(toml_f64),
        3 => prop_oneof![
            Just(i64::MIN), Just(-1i64), Just(0), Just(1), Just(2), Just(7), Just(60),
            Just(10_000), Just(4294967295), Just(4294967296), Just(i64::MAX),
        ].prop_map(|v| v.to_string()),
        1 => any::<bool>().prop_map(|b| b.to_string()),
        1 => prop::sample::select(vec![
            "\"maze\"", "\"arena\"", "\"file\"", "\"backtracker\"", "\"wilson\"", "\"bogus\"", "\"\"",
            "\"step-mean\"", "\"command\"",
        ]).prop_map(str::to_string),
        1 => prop::collection::vec(hostile_f64().prop_map(toml_f64), 0..10)
            .prop_map(|v| format!("[{}]", v.join(", "))),
    ]
}

/// Dotted config fields (a few misspelt), each set in its table.
const FIELDS: &[&str] = &[
    "maze.cols",
    "maze.rows",
    "maze.width",
    "maze.height",
    "maze.algorithm",
    "robot.radius",
    "robot.axle_track",
    "robot.speed_per_unit",
    "robot.max_command",
    "robot.motor.lag",
    "robot.motor.time_constant",
    "robot.motor.substep",
    "robot.motion_noise.enabled",
    "robot.motion_noise.alphas",
    "robot.compass.sigma_deg",
    "sensors.aperture_deg",
    "sensors.max_range",
    "sensors.mount_inset",
    "sensors.noise.enabled",
    "sensors.noise.w_hit",
    "sensors.noise.sigma_hit",
    "sensors.noise.lambda_short",
    "episode.max_steps",
    "episode.step_seconds",
    "episode.start_margin",
    "reward.v_min",
    "reward.v_err",
    "reward.grid_cols",
    "reward.grid_rows",
    "reward.map_cols",
    "reward.map_rows",
    "reward.collision_penalty",
    "reward.forward_basis",
    "reward.coverage_weight",
    "reward.new_cell_reward",
    "reward.new_map_cell_reward",
    "reward.distance_reward",
    "reward.progress_reward",
    "world.kind",
    "reward.new_cel_reward",
    "episode.bogus",
];

fn config_text() -> impl Strategy<Value = String> {
    prop::collection::vec((prop::sample::select(FIELDS), hostile_value()), 0..6).prop_map(|sets| {
        // One table header per field (repeated tables and keys are part of the input).
        sets.iter()
            .map(|(field, value)| {
                let (table, key) = field.rsplit_once('.').unwrap();
                format!("[{table}]\n{key} = {value}\n")
            })
            .collect::<String>()
    })
}

fn map_text() -> impl Strategy<Value = String> {
    let wall = prop_oneof![
        6 => prop::collection::vec(hostile_f64(), 4..=4),
        1 => prop::collection::vec(hostile_f64(), 0..7),
    ];
    let square = |s: f64| {
        vec![
            vec![0.0, 0.0, s, 0.0],
            vec![s, 0.0, s, s],
            vec![s, s, 0.0, s],
            vec![0.0, s, 0.0, 0.0],
        ]
    };
    (
        prop_oneof![Just(vec![]), (0.05..20.0f64).prop_map(square)],
        prop::collection::vec(wall, 0..6),
        prop::option::of(prop::collection::vec(hostile_f64(), 0..5)),
        any::<bool>(),
    )
        .prop_map(|(base, walls, start, extra)| {
            let list = |v: &[f64]| {
                v.iter()
                    .map(|x| toml_f64(*x))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let mut text = String::new();
            if let Some(s) = &start {
                text += &format!("start = [{}]\n", list(s));
            }
            if extra {
                text += "name = \"m\"\n";
            }
            let walls: Vec<String> = base
                .iter()
                .chain(&walls)
                .map(|w| format!("[{}]", list(w)))
                .collect();
            text += &format!("walls = [{}]\n", walls.join(", "));
            text
        })
}

/// Runs a few steps of an episode: a valid configuration must give a usable environment.
fn exercise(cfg: SimConfig) {
    let mut env = Env::new(cfg).expect("a runnable configuration builds an environment");
    env.reset(7).expect("a runnable configuration resets");
    for k in 0..4 {
        let s = env.step(WheelCommand {
            left: 40 - 20 * k,
            right: 40,
        });
        assert!(s.reward.is_finite());
        assert!(s.observation.ranges.iter().all(|r| (0.0..=1.0).contains(r)));
        if s.done() {
            break;
        }
    }
}

fn scratch_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ftnav-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// `default` cases (or `PROPTEST_CASES`), drawn from a fixed seed so that every run of
/// the suite tests the same cases (`PROPTEST_RNG_SEED` picks another seed).
fn cases(default: u32) -> ProptestConfig {
    let base = ProptestConfig::default();
    let rng_seed = if std::env::var_os("PROPTEST_RNG_SEED").is_some() {
        base.rng_seed
    } else {
        proptest::test_runner::RngSeed::Fixed(2019)
    };
    ProptestConfig {
        cases: std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(default),
        failure_persistence: None,
        rng_seed,
        ..base
    }
}

proptest! {
    #![proptest_config(cases(256))]

    /// The config loader: an error naming the source, or a configuration that validates
    /// and, when it passes the runnable check, gives a working environment.
    #[test]
    fn config_loader_gives_an_error_or_a_valid_config(text in config_text()) {
        match SimConfig::from_toml_str_over(&text, "cfg.toml", &SimConfig::default()) {
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.contains("cfg.toml"), "{msg}");
                prop_assert!(!msg.contains('\n'), "one line: {msg}");
            }
            Ok(cfg) => {
                prop_assert!(cfg.validate().is_ok());
                if cfg.check_runnable().is_ok() {
                    exercise(cfg);
                }
            }
        }
    }

    /// The map loader: an error naming the file, or a world within the limits that either
    /// fails the runnable check with an error naming the file or runs.
    #[test]
    fn map_loader_gives_an_error_or_a_valid_world(text in map_text()) {
        match parse_map(&text, "map.toml") {
            Err(e) => prop_assert!(e.to_string().starts_with("map file map.toml"), "{e}"),
            Ok(map) => {
                let b = map.world.bounds();
                prop_assert!(b.width() <= MAX_WORLD_SIDE && b.height() <= MAX_WORLD_SIDE);
                for s in map.world.segments() {
                    for v in [s.a.x, s.a.y, s.b.x, s.b.y] {
                        prop_assert!(v.is_finite() && v.abs() <= MAX_COORDINATE);
                    }
                }
                if let Some(p) = map.start {
                    prop_assert!(p.x.is_finite() && p.y.is_finite() && p.theta.is_finite());
                }
                let path = scratch_file("map.toml", &text);
                let cfg = SimConfig { world: WorldSpec::File { path }, ..SimConfig::default() };
                match cfg.check_runnable() {
                    Ok(()) => exercise(cfg),
                    Err(e) => prop_assert!(e.to_string().contains("map.toml"), "{e}"),
                }
            }
        }
    }

    /// Fault names: an error, or a spec that keeps readings in range.
    #[test]
    fn fault_parser_gives_an_error_or_a_valid_spec(
        kind in prop::sample::select(vec!["dead", "stuck", "noise", "dropout", "bias", "motor", "x"]),
        target in prop::sample::select(vec!["left", "front", "right", "sides", ""]),
        value in hostile_f64(),
        onset in prop::option::of(prop_oneof![Just(-1i64), 0..100i64, Just(4294967296)]),
    ) {
        let mut name = format!("{kind}:{target}={value}");
        if let Some(o) = onset {
            name += &format!("@{o}");
        }
        if let Ok(spec) = FaultSpec::parse(&name) {
            prop_assert!(value.is_finite() && value.abs() <= 100.0, "{name} accepted");
            prop_assert!(spec.motor_gains.iter().all(|g| (0.0..=1.0).contains(g)));
        }
    }
}

fn map_error(text: &str) -> String {
    parse_map(text, "m.toml").unwrap_err().to_string()
}

fn runnable_error(map: &str) -> String {
    let path = scratch_file(&format!("r{}.toml", map.len()), map);
    let cfg = SimConfig {
        world: WorldSpec::File { path },
        ..SimConfig::default()
    };
    cfg.check_runnable().unwrap_err().to_string()
}

const BOX: &str = "[0,0,4,0],[4,0,4,2],[4,2,0,2],[0,2,0,0]";

#[test]
fn huge_coordinates_are_errors_not_panics_or_aborts() {
    // Used to index out of bounds in the broadphase.
    let e = map_error(
        "walls=[[0,0,1e308,0],[1e308,0,1e308,1e308],[1e308,1e308,0,1e308],[0,1e308,0,0]]",
    );
    assert!(e.contains("walls[0]") && e.contains("10000"), "{e}");
    // Used to overflow the grid's capacity.
    let e = map_error("walls=[[-1e308, 0, 4, 2]]");
    assert!(e.contains("walls[0]"), "{e}");
    // A 1e6 m map used to ask for a 16 TB grid; 2 km is over the side limit.
    let e = map_error("walls=[[0,0,1e6,0],[1e6,0,1e6,1e6],[1e6,1e6,0,1e6],[0,1e6,0,0]]");
    assert!(e.contains("m.toml") && e.contains("walls[0]"), "{e}");
    let e = map_error("walls=[[0,0,2000,0],[2000,0,2000,1],[2000,1,0,1],[0,1,0,0]]");
    assert!(e.contains("bounding box") && e.contains("1000"), "{e}");
}

#[test]
fn wrong_array_lengths_are_errors() {
    let e = map_error("walls=[[0,0,4,0,7],[4,0,4,2],[4,2,0,2],[0,2,0,0]]");
    assert!(e.contains("walls[0]") && e.contains("it has 5"), "{e}");
    let e = map_error(&format!("start = [1, 1, 0, 0]\nwalls=[{BOX}]"));
    assert!(e.contains("`start`"), "{e}");
    let e = SimConfig::from_toml_str_over(
        "[robot.motion_noise]\nalphas = [0.1,0.1,0.1,0.1,0.1,0.1,0.1,0.1,0.1]\n",
        "cfg.toml",
        &SimConfig::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("cfg.toml") && e.contains("exactly 6"), "{e}");
}

#[test]
fn impossible_starts_are_errors_naming_the_file_or_field() {
    let e = runnable_error(&format!("start = [0, 1, 0]\nwalls=[{BOX}]"));
    assert!(e.contains("map file") && e.contains("start"), "{e}");
    let e = runnable_error("walls=[[0,0,0.1,0],[0.1,0,0.1,0.1],[0.1,0.1,0,0.1],[0,0.1,0,0]]");
    assert!(e.contains("map file") && e.contains("cannot start"), "{e}");
    let mut cfg = SimConfig::default();
    cfg.episode.start_margin = 10.0;
    let e = cfg.check_runnable().unwrap_err();
    assert!(matches!(e, EnvError::Config(_)), "{e:?}");
    assert!(e.to_string().contains("episode.start_margin"), "{e}");
    assert!(SimConfig::default().check_runnable().is_ok());
}

#[test]
fn grids_beyond_the_cell_limit_are_errors() {
    let e = SimConfig::from_toml_str_over(
        "[reward]\ngrid_cols = 10000\ngrid_rows = 10000\n",
        "cfg.toml",
        &SimConfig::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("reward.grid_cols") && e.contains("1000000"),
        "{e}"
    );
}

#[test]
fn out_of_range_fault_values_are_errors() {
    for bad in [
        "noise:front=-1",
        "stuck:front=-1",
        "bias:front=1e308",
        "stuck:left=nan",
    ] {
        assert!(FaultSpec::parse(bad).is_err(), "{bad} accepted");
    }
    assert!(FaultSpec::parse("stuck:left=0.5").is_ok());
}

#[test]
fn non_regular_files_are_refused_without_blocking() {
    let dir = std::env::temp_dir().join(format!("ftnav-hostile-fifo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let e = SimConfig::from_toml_file(&dir).unwrap_err().to_string();
    assert!(e.contains("a folder"), "{e}");
    let fifo = dir.join("fifo");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        // Opening a FIFO for reading would block until a writer comes: it is never opened.
        let e = SimConfig::from_toml_file(&fifo).unwrap_err().to_string();
        assert!(e.contains("a FIFO"), "{e}");
        let cfg = SimConfig {
            world: WorldSpec::File { path: fifo },
            ..SimConfig::default()
        };
        let e = cfg.check_runnable().unwrap_err();
        assert!(matches!(e, EnvError::Map(MapError::Io { .. })), "{e:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
