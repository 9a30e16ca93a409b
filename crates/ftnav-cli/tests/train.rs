//! Integration tests of `ftnav train`: checkpoints and resuming bit-identically, presets,
//! flags and config files, and edited checkpoints.

mod common;

use common::{assert_bad_input, ftnav, stderr, tmp};
use std::path::Path;

fn training_rows_without_seconds(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("training.csv"))
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(head, _)| head).to_string())
        .collect()
}

#[test]
fn a_resumed_training_run_ends_bit_identical() {
    let whole = tmp("train-whole");
    let parts = tmp("train-parts");
    let common = [
        "train",
        "--policy",
        "simple",
        "--generations",
        "4",
        "--fine-tune",
        "2",
        "--checkpoint-every",
        "1",
        "--quiet",
    ];
    let mut a: Vec<&str> = common.to_vec();
    a.extend(["--out", whole.to_str().unwrap()]);
    let o = ftnav(&a);
    assert!(o.status.success(), "{}", stderr(&o));
    // Stop part-way (after 3 generations), then resume from the checkpoint.
    let mut b: Vec<&str> = common.to_vec();
    b.extend(["--stop-after", "3", "--out", parts.to_str().unwrap()]);
    let o = ftnav(&b);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        !parts.join("policy.json").exists(),
        "a stopped run has no policy yet"
    );
    assert!(stderr(&o).contains("--resume"));
    let o = ftnav(&["train", "--resume", parts.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let policy = |d: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("policy.json")).unwrap()).unwrap()
    };
    assert_eq!(policy(&whole)["weights"], policy(&parts)["weights"]);
    assert_eq!(policy(&whole)["score"], policy(&parts)["score"]);
    assert_eq!(
        training_rows_without_seconds(&whole),
        training_rows_without_seconds(&parts)
    );
    // The trained file evaluates, and a damaged one is a clear error.
    let ev = tmp("eval-trained");
    let p = whole.join("policy.json");
    let o = ftnav(&[
        "eval",
        "--policy",
        p.to_str().unwrap(),
        "--faults",
        "none",
        "--episodes",
        "3",
        "--quiet",
        "--out",
        ev.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut v = policy(&whole);
    v["weights"] = serde_json::json!([0.0, 1.0]);
    let bad = whole.join("bad.json");
    std::fs::write(&bad, v.to_string()).unwrap();
    let out = tmp("eval-bad-policy");
    assert_bad_input(
        &[
            "eval",
            "--policy",
            bad.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &out,
        "1122",
    );
    v["format_version"] = serde_json::json!(7);
    std::fs::write(&bad, v.to_string()).unwrap();
    assert_bad_input(
        &[
            "eval",
            "--policy",
            bad.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &out,
        "version 7",
    );
}

#[test]
fn resume_without_a_checkpoint_is_a_clear_error() {
    let dir = tmp("no-checkpoint");
    std::fs::create_dir_all(&dir).unwrap();
    let o = ftnav(&["train", "--resume", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("checkpoint.json"), "{}", stderr(&o));
}

/// Trains one generation of the simple policy with `extra` flags in a fresh folder and
/// returns the `config` object of its policy.json (`train` and `sim`).
fn one_generation_config(name: &str, extra: &[&str]) -> serde_json::Value {
    let dir = tmp(name);
    let mut args = vec![
        "train",
        "--policy",
        "simple",
        "--generations",
        "1",
        "--fine-tune",
        "0",
        "--restarts",
        "0",
        "--episodes-per-candidate",
        "2",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend(extra);
    let o = ftnav(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.join("policy.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["config"].clone()
}

#[test]
fn training_options_of_the_optimiser_reach_the_policy_file() {
    let train = |name: &str, extra: &[&str]| one_generation_config(name, extra)["train"].clone();
    let defaults = train("opt-defaults", &[]);
    assert_eq!(defaults["search_scaling"]["kind"], "fan-in");
    assert_eq!(defaults["search_scaling"]["gain"], 2.0);
    assert_eq!(defaults["mirrored_sampling"], true);
    let gain = train("opt-gain", &["--search-gain", "3.5"]);
    assert_eq!(gain["search_scaling"]["gain"], 3.5);
    let steps = train(
        "opt-sigma",
        &["--sigma", "0.05", "--fine-tune-sigma", "0.02"],
    );
    assert_eq!(
        (steps["sigma"].clone(), steps["fine_tune_sigma"].clone()),
        (0.05.into(), 0.02.into())
    );
    let plain = train(
        "opt-plain",
        &["--search-scaling", "uniform", "--independent-sampling"],
    );
    assert_eq!(plain["search_scaling"]["kind"], "uniform");
    assert_eq!(plain["mirrored_sampling"], false);
    // A gain that is not positive is refused, naming the setting.
    let o = ftnav(&[
        "train",
        "--policy",
        "simple",
        "--search-gain=0",
        "--quiet",
        "--out",
        tmp("opt-bad").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--search-gain"), "{}", stderr(&o));
}

#[test]
fn train_starts_from_the_preset_and_flags_and_config_files_override_it() {
    let train = one_generation_config;
    let paper = train("preset-paper", &["--preset", "paper"]);
    let ftnav_default = train("preset-ftnav", &[]);
    assert_eq!(paper["sim"]["reward"]["collision_penalty"], 0.0);
    assert_eq!(paper["sim"]["reward"]["coverage_weight"], 1.0);
    assert_ne!(paper["sim"]["reward"], ftnav_default["sim"]["reward"]);
    // The flags given replace the preset's values.
    assert_eq!(ftnav_default["train"]["restarts"], 0);
    assert_eq!(ftnav_default["train"]["episodes_per_candidate"], 2);
    // A config file is read over the preset: what it leaves out keeps the preset's value.
    let dir = tmp("preset-config");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("over.toml");
    std::fs::write(&file, "[reward]\nnew_cell_reward = 3\n").unwrap();
    let over = train("preset-over", &["--config", file.to_str().unwrap()]);
    let mut want = ftnav_default["sim"]["reward"].clone();
    want["new_cell_reward"] = 3.0.into();
    assert_eq!(over["sim"]["reward"], want);
    // An unknown preset lists the valid ones.
    let o = ftnav(&[
        "train",
        "--policy",
        "simple",
        "--preset",
        "mine",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("ftnav") && stderr(&o).contains("paper"));
}

#[test]
fn an_edited_checkpoint_is_rejected_naming_the_file_and_field() {
    let dir = tmp("edited-checkpoint");
    let d = dir.to_str().unwrap();
    let o = ftnav(&[
        "train",
        "--policy",
        "simple",
        "--generations",
        "2",
        "--fine-tune",
        "0",
        "--population",
        "4",
        "--episodes-per-candidate",
        "1",
        "--restarts",
        "0",
        "--stop-after",
        "1",
        "--quiet",
        "--threads",
        "1",
        "--out",
        d,
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let path = dir.join("checkpoint.json");
    let original = std::fs::read_to_string(&path).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&original).unwrap();
    doc["trainer"]["sim"]["episode"]["max_steps"] = 0.into();
    std::fs::write(&path, doc.to_string()).unwrap();
    let csv = std::fs::read_to_string(dir.join("training.csv")).unwrap();
    let o = ftnav(&["train", "--resume", d, "--quiet"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("checkpoint.json") && err.contains("trainer.sim"),
        "{err}"
    );
    assert!(err.contains("max_steps"), "{err}");
    // Nothing was touched.
    assert_eq!(
        std::fs::read_to_string(dir.join("training.csv")).unwrap(),
        csv
    );
    assert!(!dir.join("policy.json").exists());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_simple_policy_starts_from_the_reactive_clone_unless_told_otherwise() {
    let preset = one_generation_config("start-simple-preset", &[])["train"].clone();
    assert_eq!(preset["start"]["kind"], "imitation");
    assert_eq!(preset["start"]["reactive"]["spin_side_distance"], 0.15);
    // `--start origin` replaces the preset's start; the origin is not written.
    let origin =
        one_generation_config("start-simple-origin", &["--start", "origin"])["train"].clone();
    assert!(origin.get("start").is_none(), "{origin}");
}
