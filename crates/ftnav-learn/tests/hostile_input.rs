//! Hostile input to the policy-file and checkpoint loaders: structure-aware property tests
//! ("an error or a valid, usable object, never a panic") over edits of valid files, and
//! regression tests of the edited checkpoints that used to panic, abort or be accepted.
//!
//! The property tests run a bounded number of cases (`PROPTEST_CASES` overrides it); the
//! `cargo fuzz` targets in `fuzz/` run the same loaders for as long as wanted.

use ftnav_learn::checkpoint;
use ftnav_learn::policy::file::{Architecture, PolicyFile, POLICY_FORMAT, POLICY_FORMAT_VERSION};
use ftnav_learn::train::{TrainConfig, Trainer};
use ftnav_sim::env::{Observation, SimConfig};
use proptest::prelude::*;
use serde_json::{json, Value};
use std::sync::OnceLock;

/// JSON values a hand edit can leave: the usual and the extreme.
fn hostile_json() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        prop::sample::select(vec![
            -1i64,
            0,
            1,
            2,
            3,
            7,
            1000,
            4294967295,
            4294967297,
            1_000_000_000_000,
            i64::MAX,
        ])
        .prop_map(Value::from),
        Just(json!(u64::MAX)),
        prop::sample::select(vec![0.0, -0.5, 0.01, 1e-300, 1e308, -1e308, 2.5])
            .prop_map(Value::from),
        prop::sample::select(vec![
            "",
            "simple",
            "fault-tolerant",
            "full",
            "separable",
            "done",
            "fine-tune",
            "main",
            "none",
            "front",
            "noise:front=-1",
            "bogus",
        ])
        .prop_map(Value::from),
        Just(json!([])),
        Just(json!([["none", 1.0]])),
        Just(json!([["none", 0.0]])),
        Just(json!({})),
        prop::collection::vec(-2.0..2.0f64, 0..5).prop_map(Value::from),
    ]
}

/// One edit of a JSON document.
#[derive(Clone, Debug)]
enum Edit {
    /// Set the field at this pointer (when its parent exists).
    Set(String, Value),
    /// Remove the field at this pointer.
    Remove(String),
    /// Resize the array at this pointer.
    Resize(String, usize),
}

fn apply(doc: &mut Value, edit: &Edit) {
    let parent_and_key = |p: &str| {
        let (parent, key) = p.rsplit_once('/').unwrap();
        (parent.to_string(), key.to_string())
    };
    match edit {
        Edit::Set(p, v) => {
            let (parent, key) = parent_and_key(p);
            match doc.pointer_mut(&parent) {
                Some(Value::Object(m)) => {
                    m.insert(key, v.clone());
                }
                Some(Value::Array(a)) => {
                    if let Some(slot) = key.parse::<usize>().ok().and_then(|i| a.get_mut(i)) {
                        *slot = v.clone();
                    }
                }
                _ => {}
            }
        }
        Edit::Remove(p) => {
            let (parent, key) = parent_and_key(p);
            if let Some(Value::Object(m)) = doc.pointer_mut(&parent) {
                m.remove(&key);
            }
        }
        Edit::Resize(p, n) => {
            if let Some(Value::Array(a)) = doc.pointer_mut(p) {
                let fill = a.first().cloned().unwrap_or(json!(0.0));
                a.resize(*n, fill);
            }
        }
    }
}

fn edits(pointers: &'static [&'static str]) -> impl Strategy<Value = Vec<Edit>> {
    let pointer = prop::sample::select(pointers).prop_map(str::to_string);
    let edit = prop_oneof![
        4 => (pointer.clone(), hostile_json()).prop_map(|(p, v)| Edit::Set(p, v)),
        1 => pointer.clone().prop_map(Edit::Remove),
        1 => (pointer, prop_oneof![Just(0usize), 1..5usize, Just(1121), Just(1123), Just(2590)])
            .prop_map(|(p, n)| Edit::Resize(p, n)),
    ];
    prop::collection::vec(edit, 1..4)
}

/// The text after the edits, then sometimes damaged as text: cut short, a key repeated.
fn damage(text: String, cut: Option<usize>, repeat: Option<&str>) -> String {
    let mut text = text;
    if let Some(key) = repeat {
        if let Some(close) = text.rfind('}') {
            text.insert_str(close, &format!(", \"{key}\": 1"));
        }
    }
    if let Some(c) = cut {
        let mut c = c % (text.len() + 1);
        while !text.is_char_boundary(c) {
            c -= 1;
        }
        text.truncate(c);
    }
    text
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

fn policy_json() -> Value {
    let n = Architecture::Simple.parameter_count();
    serde_json::to_value(PolicyFile {
        format: POLICY_FORMAT.into(),
        format_version: POLICY_FORMAT_VERSION,
        ftnav_version: "test".into(),
        architecture: Architecture::Simple,
        parameter_count: n,
        weights: (0..n).map(|i| ((i % 13) as f64 - 6.0) * 0.05).collect(),
        seed: 1,
        generation: 3,
        score: 1.5,
        config: json!({}),
    })
    .unwrap()
}

const POLICY_POINTERS: &[&str] = &[
    "/format",
    "/format_version",
    "/ftnav_version",
    "/architecture",
    "/parameter_count",
    "/weights",
    "/weights/0",
    "/weights/1121",
    "/seed",
    "/generation",
    "/score",
    "/config",
    "/extra",
];

/// A tiny run (population 4, 1 episode of 3 steps, 2 + 1 generations) after one generation.
fn tiny_trainer() -> Trainer {
    let mut cfg = TrainConfig::paper(Architecture::Simple);
    cfg.generations = 2;
    cfg.fine_tune_generations = 1;
    cfg.population = 4;
    cfg.episodes_per_candidate = 1;
    cfg.hall_of_fame = 3;
    cfg.validation_episodes = 2;
    let mut sim = SimConfig::default();
    sim.episode.max_steps = 3;
    let mut t = Trainer::new(cfg, sim).unwrap();
    t.step().unwrap();
    t
}

fn checkpoint_json() -> &'static Value {
    static DOC: OnceLock<Value> = OnceLock::new();
    DOC.get_or_init(|| {
        let bytes = checkpoint::to_json(&tiny_trainer(), "test").unwrap();
        serde_json::from_slice(&bytes).unwrap()
    })
}

const CHECKPOINT_POINTERS: &[&str] = &[
    "/format",
    "/format_version",
    "/trainer/extra",
    "/trainer/config/architecture",
    "/trainer/config/generations",
    "/trainer/config/fine_tune_generations",
    "/trainer/config/population",
    "/trainer/config/episodes_per_candidate",
    "/trainer/config/sigma",
    "/trainer/config/fine_tune_sigma",
    "/trainer/config/optimizer",
    "/trainer/config/mirrored_sampling",
    "/trainer/config/faults",
    "/trainer/config/hall_of_fame",
    "/trainer/config/validation_episodes",
    "/trainer/config/restarts",
    "/trainer/config/warmup",
    "/trainer/config/search_scaling",
    "/trainer/config/seed",
    "/trainer/sim/episode/max_steps",
    "/trainer/sim/episode/step_seconds",
    "/trainer/sim/episode/start_margin",
    "/trainer/sim/robot/radius",
    "/trainer/sim/reward/grid_cols",
    "/trainer/sim/world",
    "/trainer/phase",
    "/trainer/phase_generation",
    "/trainer/generation",
    "/trainer/run",
    "/trainer/hall",
    "/trainer/hall/0/weights",
    "/trainer/chosen",
    "/trainer/history",
    "/trainer/es/format",
    "/trainer/es/core/options/dim",
    "/trainer/es/core/options/population",
    "/trainer/es/core/options/mode",
    "/trainer/es/core/options/mirrored",
    "/trainer/es/core/sigma",
    "/trainer/es/core/mean",
    "/trainer/es/core/generation",
    "/trainer/es/core/pending",
];

proptest! {
    #![proptest_config(cases(256))]

    /// Policy files: an error naming the file, or weights that fit the architecture and a
    /// policy that acts.
    #[test]
    fn policy_loader_gives_an_error_or_a_valid_policy(
        e in edits(POLICY_POINTERS),
        cut in prop::option::weighted(0.2, any::<usize>()),
        repeat in prop::option::weighted(0.2, prop::sample::select(vec!["weights", "architecture", "score"])),
    ) {
        let mut doc = policy_json();
        e.iter().for_each(|e| apply(&mut doc, e));
        // A key appended is a repeated one only if the edits left it in place.
        let repeated = repeat.filter(|k| doc.get(*k).is_some());
        let text = damage(doc.to_string(), cut, repeat);
        match PolicyFile::from_json(&text, "p.json") {
            Err(err) => prop_assert!(err.to_string().contains("p.json"), "{err}"),
            Ok(file) => {
                prop_assert!(repeated.is_none(), "a repeated key was accepted");
                prop_assert_eq!(file.weights.len(), file.architecture.parameter_count());
                prop_assert!(file.weights.iter().all(|w| w.is_finite()));
                let mut policy = file.policy();
                policy.reset();
                let cmd = policy.act(&Observation::default());
                prop_assert!(cmd.left.abs() <= 1000 && cmd.right.abs() <= 1000);
            }
        }
    }
}

proptest! {
    #![proptest_config(cases(128))]

    /// Checkpoints: an error, or a run that validates like a fresh one and keeps training.
    #[test]
    fn checkpoint_loader_gives_an_error_or_a_resumable_run(
        e in edits(CHECKPOINT_POINTERS),
        cut in prop::option::weighted(0.1, any::<usize>()),
        repeat in prop::option::weighted(0.1, prop::sample::select(vec!["trainer", "format"])),
    ) {
        let mut doc = checkpoint_json().clone();
        e.iter().for_each(|e| apply(&mut doc, e));
        let text = damage(doc.to_string(), cut, repeat);
        if let Ok(mut t) = checkpoint::from_json(&text) {
            prop_assert!(repeat.is_none(), "a repeated key was accepted");
            prop_assert!(t.config().validate().is_ok());
            prop_assert!(t.sim().check_runnable().is_ok());
            // Keep the test bounded: only small runs are driven on.
            let cfg = t.config();
            let small = cfg.population * cfg.episodes_per_candidate <= 64
                && cfg.validation_episodes * (cfg.hall_of_fame + 2) <= 256
                && t.sim().episode.max_steps <= 100;
            if small {
                for _ in 0..3 {
                    if t.step().unwrap().is_none() {
                        break;
                    }
                }
            }
        }
    }
}

fn resume_error(edit: impl FnOnce(&mut Value)) -> String {
    let mut doc = checkpoint_json().clone();
    edit(&mut doc);
    match checkpoint::from_json(&doc.to_string()) {
        Ok(_) => panic!("the edited checkpoint was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn edited_checkpoints_are_errors_naming_the_field() {
    let cases: Vec<(&str, Value, &str)> = vec![
        // Used to panic (exit 101) or abort (134), or were accepted.
        (
            "/trainer/config/episodes_per_candidate",
            json!(0),
            "trainer.config",
        ),
        (
            "/trainer/config/episodes_per_candidate",
            json!(1_000_000_000_000u64),
            "trainer.config",
        ),
        (
            "/trainer/config/validation_episodes",
            json!(1_000_000_000_000u64),
            "trainer.config",
        ),
        ("/trainer/config/faults", json!([]), "trainer.config"),
        (
            "/trainer/config/faults",
            json!([["none", 0.0]]),
            "trainer.config",
        ),
        (
            "/trainer/config/architecture",
            json!("fault-tolerant"),
            "trainer.es",
        ),
        ("/trainer/config/population", json!(0), "trainer.config"),
        ("/trainer/config/population", json!(1), "trainer.config"),
        (
            "/trainer/config/population",
            json!(1_000_000_000_000u64),
            "trainer.config",
        ),
        ("/trainer/config/population", json!(6), "trainer.es"),
        ("/trainer/config/hall_of_fame", json!(0), "trainer.config"),
        (
            "/trainer/config/validation_episodes",
            json!(0),
            "trainer.config",
        ),
        ("/trainer/config/sigma", json!(1e308), "trainer.config"),
        ("/trainer/config/optimizer", json!("full"), "trainer.es"),
        ("/trainer/sim/episode/max_steps", json!(0), "trainer.sim"),
        (
            "/trainer/sim/episode/step_seconds",
            json!(0.0),
            "trainer.sim",
        ),
        (
            "/trainer/sim/episode/start_margin",
            json!(10.0),
            "trainer.sim",
        ),
        ("/trainer/es/core/sigma", json!(1e308), "trainer.es"),
        ("/trainer/phase", json!("done"), "trainer.chosen"),
    ];
    for (pointer, value, field) in cases {
        let e = resume_error(|doc| apply(doc, &Edit::Set(pointer.into(), value.clone())));
        assert!(e.contains(field), "{pointer} = {value}: {e}");
    }
    let e = resume_error(|doc| {
        apply(
            doc,
            &Edit::Set("/trainer/hall/0/weights".into(), json!([0.0])),
        );
    });
    assert!(e.contains("trainer.hall[0]"), "{e}");
}

#[test]
fn repeated_keys_are_errors() {
    let text = policy_json().to_string();
    let weights = policy_json()["weights"].to_string();
    let doubled = format!("{}, \"weights\": {weights}}}", &text[..text.len() - 1]);
    let e = PolicyFile::from_json(&doubled, "p.json")
        .unwrap_err()
        .to_string();
    assert!(e.contains("duplicate field `weights`"), "{e}");
    let text = checkpoint_json().to_string();
    let doubled = format!(
        "{}, \"format\": \"ftnav-checkpoint\"}}",
        &text[..text.len() - 1]
    );
    assert!(checkpoint::from_json(&doubled).is_err());
    // The untouched checkpoint resumes.
    assert!(checkpoint::from_json(&text).is_ok());
}
