//! Integration tests of the `ftnav` binary: outputs, determinism across thread counts,
//! and one clear error line (exit code 2, nothing written) for each kind of bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ftnav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ftnav"))
        .args(args)
        .output()
        .expect("the ftnav binary runs")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ftnav-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Files in a folder (none if it does not exist).
fn files_in(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default()
}

fn results_without_timing(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let obj = v.as_object_mut().unwrap();
    obj.remove("timing");
    obj.remove("command_line");
    v
}

#[test]
fn eval_results_are_identical_for_one_and_two_threads() {
    let a = tmp("threads1");
    let b = tmp("threads2");
    for (dir, threads) in [(&a, "1"), (&b, "2")] {
        let o = ftnav(&[
            "eval",
            "--policy",
            "braitenberg",
            "--faults",
            "none,front,sides",
            "--episodes",
            "12",
            "--held-out",
            "1",
            "--threads",
            threads,
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(results_without_timing(&a), results_without_timing(&b));
    for f in ["episodes.csv", "trajectories.json"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn results_json_has_the_documented_keys() {
    let dir = tmp("keys");
    let o = ftnav(&[
        "eval",
        "--faults",
        "none",
        "--episodes",
        "5",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = results_without_timing(&dir);
    for key in [
        "ftnav_version",
        "config",
        "seeds",
        "results",
        "held_out_results",
    ] {
        assert!(v.get(key).is_some(), "top-level key {key}");
    }
    let entry = &v["results"][0];
    let mut keys: Vec<&str> = entry
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    let mut want = vec![
        "policy",
        "fault",
        "episodes",
        "maze_seeds",
        "survival_rate",
        "survival_ci95",
        "steps_survived",
        "seconds_survived",
        "distance_m",
        "coverage_cells",
        "map_cells",
        "net_displacement_m",
        "mean_return",
        "coverage_map",
    ];
    want.sort_unstable();
    assert_eq!(keys, want);
    assert_eq!(entry["episodes"], 5);
    assert_eq!(entry["coverage_map"].as_array().unwrap().len(), 80 * 40);
    assert_eq!(
        entry["steps_survived"]["histogram"]["counts"]
            .as_array()
            .unwrap()
            .len(),
        6
    );
    // Braitenberg runs 240 one-second steps: bins of 40 steps.
    assert_eq!(entry["steps_survived"]["histogram"]["bin_width"], 40.0);
    let csv = std::fs::read_to_string(dir.join("episodes.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 5);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert!(header.contains(&"map_cells") && header.contains(&"net_displacement_m"));
}

/// Runs a bad command: exit code 2, a one-line message that mentions `needle`, and
/// nothing left in the output folder.
fn assert_bad_input(args: &[&str], out: &Path, needle: &str) {
    let o = ftnav(args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains(needle), "{args:?}: `{needle}` not in: {err}");
    assert!(!err.contains("panicked"), "{err}");
    let visible: Vec<String> = files_in(out)
        .into_iter()
        .filter(|f| !f.starts_with('.'))
        .collect();
    assert!(visible.is_empty(), "{args:?} left {visible:?}");
}

#[test]
fn unknown_policy_lists_the_valid_ones() {
    let out = tmp("bad-policy");
    let o = out.to_str().unwrap();
    assert_bad_input(
        &["eval", "--policy", "braitenburg", "--out", o],
        &out,
        "braitenberg, reactive, simple, fault-tolerant",
    );
}

#[test]
fn unknown_fault_lists_the_valid_ones() {
    let out = tmp("bad-fault");
    let o = out.to_str().unwrap();
    assert_bad_input(
        &["eval", "--faults", "none,frnot", "--out", o],
        &out,
        "front+right",
    );
}

#[test]
fn zero_or_negative_episodes_are_rejected() {
    let out = tmp("bad-episodes");
    let o = out.to_str().unwrap();
    assert_bad_input(&["eval", "--episodes", "0", "--out", o], &out, "--episodes");
    assert_bad_input(
        &["eval", "--episodes", "-3", "--out", o],
        &out,
        "--episodes",
    );
}

#[test]
fn missing_or_malformed_config_names_the_file() {
    let out = tmp("bad-config");
    let o = out.to_str().unwrap();
    assert_bad_input(
        &["eval", "--config", "/nonexistent/ftnav.toml", "--out", o],
        &out,
        "/nonexistent/ftnav.toml",
    );
    let cfg = std::env::temp_dir().join(format!("ftnav-bad-{}.toml", std::process::id()));
    std::fs::write(&cfg, "[robot]\nradius = -1.0\n").unwrap();
    assert_bad_input(
        &["eval", "--config", cfg.to_str().unwrap(), "--out", o],
        &out,
        "robot.radius",
    );
    std::fs::write(&cfg, "[robot]\nwheels = 3\n").unwrap();
    assert_bad_input(
        &["eval", "--config", cfg.to_str().unwrap(), "--out", o],
        &out,
        "wheels",
    );
    std::fs::write(&cfg, "this is not toml [").unwrap();
    assert_bad_input(
        &["eval", "--config", cfg.to_str().unwrap(), "--out", o],
        &out,
        cfg.to_str().unwrap(),
    );
    let _ = std::fs::remove_file(cfg);
}

#[test]
fn unwritable_output_folder_is_rejected() {
    // A folder below a regular file can never be created.
    let file = std::env::temp_dir().join(format!("ftnav-file-{}", std::process::id()));
    std::fs::write(&file, b"x").unwrap();
    let out = file.join("results");
    assert_bad_input(&["eval", "--out", out.to_str().unwrap()], &out, "--out");
    let _ = std::fs::remove_file(file);
}

#[test]
fn help_explains_the_commands() {
    let o = ftnav(&["--help"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for cmd in ["bench", "eval", "train"] {
        assert!(text.contains(cmd), "{cmd} missing from --help");
    }
    let o = ftnav(&["eval", "--help"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("--held-out"));
}

#[test]
fn bench_json_reports_the_documented_fields() {
    let o = ftnav(&["bench", "--json", "--episodes", "20", "--sections", "sim"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "episodes_per_s_1thread",
        "episodes_per_s_all_threads",
        "physics_steps_per_s",
    ] {
        assert!(v[key].as_f64().is_some_and(|x| x > 0.0), "{key}: {v}");
    }
    assert_eq!(v["collided_episodes"], 0);
}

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

#[test]
fn the_shipped_policies_evaluate() {
    let dir = tmp("shipped");
    let o = ftnav(&[
        "eval",
        "--policy",
        "simple,fault-tolerant,paper-simple,paper-fault-tolerant,reactive",
        "--faults",
        "none,front",
        "--episodes",
        "4",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = results_without_timing(&dir);
    let names: Vec<&str> = v["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["policy"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "simple",
            "simple",
            "fault-tolerant",
            "fault-tolerant",
            "paper-simple",
            "paper-simple",
            "paper-fault-tolerant",
            "paper-fault-tolerant",
            "reactive",
            "reactive"
        ]
    );
}

#[test]
fn a_quick_reproduce_writes_a_report_that_matches_its_results() {
    let dir = tmp("reproduce");
    let o = ftnav(&[
        "reproduce",
        "--quick",
        "--pretrained",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    for section in [
        "The paper&#39;s claims",
        "Evaluation in the test maze",
        "Per policy and fault",
        "Comparisons",
        "Training",
        "Transfer experiments",
        "Robustness beyond the paper",
    ] {
        let plain = section.replace("&#39;", "'");
        assert!(
            html.contains(section) || html.contains(&plain),
            "section {section} missing"
        );
    }
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "self-contained"
    );
    // Every claim of SPEC §9 is in the table with a verdict per preset (the default
    // first), and its figures are those in results.json.
    let claims = v["claims"].as_array().unwrap();
    assert_eq!(claims.len(), 10);
    for c in claims {
        let verdicts = c["verdicts"].as_array().unwrap();
        let presets: Vec<&str> = verdicts
            .iter()
            .map(|v| v["preset"].as_str().unwrap())
            .collect();
        assert_eq!(presets, ["ftnav", "paper"]);
        for verdict in verdicts {
            let ours = verdict["ours"]
                .as_str()
                .unwrap()
                .replace('&', "&amp;")
                .replace('<', "&lt;")
                .replace('>', "&gt;");
            assert!(
                html.contains(&ours),
                "claim figure `{ours}` not in the report"
            );
        }
    }
    assert!(html.contains("verdict, ftnav preset") && html.contains("verdict, paper preset"));
    // Both presets' policies are evaluated, with the exploring measures.
    let policies: Vec<&str> = v["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["policy"].as_str().unwrap())
        .collect();
    for p in [
        "simple",
        "fault-tolerant",
        "paper-simple",
        "paper-fault-tolerant",
    ] {
        assert!(policies.contains(&p), "{p} not evaluated");
    }
    for e in v["results"].as_array().unwrap() {
        assert!(e["map_cells"]["mean"].as_f64().unwrap() >= 1.0);
        assert!(e["net_displacement_m"]["median"].as_f64().unwrap() >= 0.0);
    }
    // The survival rates of the test-maze table are those of results.json.
    for e in v["results"].as_array().unwrap() {
        let pct = format!("{:.0}%", 100.0 * e["survival_rate"].as_f64().unwrap());
        assert!(html.contains(&pct));
    }
    // 7 masks × 4 policies: a histogram, a box plot and a coverage map each, SVG and PNG.
    let figures = dir.join("figures");
    for stem in [
        "hist_simple_front",
        "box_fault-tolerant_sides",
        "cov_braitenberg_none",
        "hist_reactive_none",
        "cmp_reactive_distance",
        "training",
        "survival",
        "robustness",
        "cmp_front_coverage",
        "cmp_ft_none_distance",
        "hist_paper-simple_none",
        "training_paper",
        "traj_arena",
        "traj_arena_paper-fault-tolerant",
    ] {
        let svg = std::fs::read_to_string(figures.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.trim_start().starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{stem}"
        );
        let png = std::fs::read(figures.join(format!("{stem}.png"))).unwrap();
        assert!(
            png.len() > 1000 && png.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{stem}"
        );
    }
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
fn export_writes_c_and_arduino_files_deterministically() {
    for policy in ["simple", "fault-tolerant"] {
        let a = tmp(&format!("export-{policy}-a"));
        let b = tmp(&format!("export-{policy}-b"));
        for (dir, target) in [(&a, "arduino"), (&b, "c")] {
            let o = ftnav(&[
                "export",
                "--policy",
                policy,
                "--target",
                target,
                "--out",
                dir.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
        }
        let mut names = files_in(&a);
        names.sort();
        assert_eq!(
            names,
            ["ftnav_policy.c", "ftnav_policy.h", "ftnav_robot.ino"]
        );
        let mut names = files_in(&b);
        names.sort();
        assert_eq!(names, ["ftnav_policy.c", "ftnav_policy.h"]);
        for f in ["ftnav_policy.c", "ftnav_policy.h"] {
            let x = std::fs::read(a.join(f)).unwrap();
            assert_eq!(
                x,
                std::fs::read(b.join(f)).unwrap(),
                "{f} is byte-identical"
            );
        }
        let h = std::fs::read_to_string(a.join("ftnav_policy.h")).unwrap();
        assert!(h.contains(&format!("#define FTNAV_ARCHITECTURE \"{policy}\"")));
        let _ = std::fs::remove_dir_all(&a);
        let _ = std::fs::remove_dir_all(&b);
    }
}

#[test]
fn export_bad_input_is_one_line_exit_2_and_writes_nothing() {
    let dir = tmp("export-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let corrupt = dir.join("corrupt.json");
    std::fs::write(
        &corrupt,
        "{\"format\": \"ftnav-policy\", \"weights\": [1, 2",
    )
    .unwrap();
    let out = dir.join("out");
    let out_s = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--policy", corrupt.to_str().unwrap(), "--target", "c"],
            "corrupt.json",
        ),
        (vec!["--policy", "simple", "--target", "rust"], "--target"),
        (vec!["--policy", "braitenberg"], "--policy"),
        (vec!["--policy", "no-such-policy"], "--policy"),
        (vec!["--policy", "missing.json"], "missing.json"),
    ];
    for (args, names) in cases {
        let mut all = vec!["export"];
        all.extend(&args);
        all.extend(["--out", out_s]);
        let o = ftnav(&all);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(names), "{args:?}: {err}");
        assert!(files_in(&out).is_empty(), "{args:?}: nothing written");
    }
    // An output folder that cannot be created (its parent is a file).
    let o = ftnav(&[
        "export",
        "--policy",
        "simple",
        "--out",
        corrupt.join("sub").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--out"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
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

/// One line on stderr, exit 2, and it names `needle`.
fn assert_one_line_error(args: &[&str], needle: &str) {
    let o = ftnav(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: {err}");
    assert!(
        lines[0].contains(needle),
        "{args:?}: `{needle}` not in: {err}"
    );
}

#[test]
fn flag_errors_are_one_line_naming_the_flag_and_negative_numbers_reach_the_check() {
    let out = tmp("flags");
    let o = out.to_str().unwrap();
    assert_one_line_error(&["eval", "--threads", "-1", "--out", o], "--threads");
    assert_one_line_error(&["eval", "--held-out", "-1", "--out", o], "from 0 to 1000");
    assert_one_line_error(&["eval", "--episodes", "4294967295", "--out", o], "1000000");
    assert_one_line_error(&["eval", "--bogus"], "--bogus");
    assert_one_line_error(&["train", "--population", "-1", "--out", o], "--population");
    assert_one_line_error(
        &["train", "--search-gain", "nan", "--out", o],
        "--search-gain",
    );
    assert_one_line_error(&["bench", "--episodes", "-1"], "--episodes");
    assert!(files_in(&out).is_empty());
}

#[test]
fn evaluations_too_large_for_memory_are_rejected_before_running() {
    let out = tmp("too-large");
    let o = out.to_str().unwrap();
    assert_bad_input(
        &[
            "eval",
            "--episodes",
            "1000000",
            "--held-out",
            "1000",
            "--out",
            o,
        ],
        &out,
        "MiB",
    );
}

#[test]
fn non_regular_inputs_are_refused_without_blocking() {
    let dir = tmp("fifo");
    std::fs::create_dir_all(&dir).unwrap();
    let fifo = dir.join("fifo.toml");
    let made = Command::new("mkfifo").arg(&fifo).status();
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    if made.is_ok_and(|s| s.success()) {
        // Used to block forever on opening the FIFO.
        assert_bad_input(
            &["eval", "--config", fifo.to_str().unwrap(), "--out", o],
            &out,
            "a FIFO",
        );
        assert_bad_input(
            &["eval", "--policy", fifo.to_str().unwrap(), "--out", o],
            &out,
            "a FIFO",
        );
    }
    assert_bad_input(
        &["eval", "--config", dir.to_str().unwrap(), "--out", o],
        &out,
        "a folder",
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_failing_eval_leaves_the_output_folder_as_it_was() {
    let out = tmp("blocked-output");
    std::fs::create_dir_all(out.join("results.json").join("x")).unwrap();
    std::fs::write(out.join("episodes.csv"), "old").unwrap();
    let o = ftnav(&[
        "eval",
        "--faults",
        "none",
        "--episodes",
        "2",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("results.json"), "{}", stderr(&o));
    let mut names = files_in(&out);
    names.sort();
    assert_eq!(
        names,
        ["episodes.csv", "results.json"],
        "no temporary files"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("episodes.csv")).unwrap(),
        "old"
    );
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn impossible_runs_are_bad_input_naming_the_field() {
    let dir = tmp("impossible");
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("margin.toml");
    std::fs::write(&cfg, "[episode]\nstart_margin = 10\n").unwrap();
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    assert_bad_input(
        &["eval", "--config", cfg.to_str().unwrap(), "--out", o],
        &out,
        "episode.start_margin",
    );
    let map = dir.join("map.toml");
    std::fs::write(
        &map,
        "start = [0, 1, 0]\nwalls = [[0,0,4,0],[4,0,4,2],[4,2,0,2],[0,2,0,0]]\n",
    )
    .unwrap();
    std::fs::write(
        &cfg,
        format!(
            "[world]\nkind = \"file\"\npath = {:?}\n",
            map.to_str().unwrap()
        ),
    )
    .unwrap();
    assert_bad_input(
        &["eval", "--config", cfg.to_str().unwrap(), "--out", o],
        &out,
        "map.toml",
    );
    let _ = std::fs::remove_dir_all(dir);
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
fn replay_without_a_replay_file_names_what_is_missing() {
    let empty = tmp("replay-empty");
    std::fs::create_dir_all(&empty).unwrap();
    let out = tmp("replay-out");
    let page = out.join("replay.html");
    let page = page.to_str().unwrap();
    assert_bad_input(
        &["replay", "--from", empty.to_str().unwrap(), "--out", page],
        &out,
        "has no replay.json",
    );
    assert_bad_input(
        &["replay", "--from", "/nonexistent/ftnav", "--out", page],
        &out,
        "is not a folder",
    );
    std::fs::write(empty.join("replay.json"), "{\"format\": \"other\"}").unwrap();
    assert_bad_input(
        &["replay", "--from", empty.to_str().unwrap(), "--out", page],
        &out,
        "replay.json",
    );
}

#[test]
fn replay_writes_a_self_contained_page_from_an_eval_output() {
    let dir = tmp("replay-eval");
    let o = ftnav(&[
        "eval",
        "--policy",
        "simple",
        "--faults",
        "none,sides",
        "--episodes",
        "3",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let page = dir.join("view/replay.html");
    let o = ftnav(&[
        "replay",
        "--from",
        dir.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("6 episodes"), "{}", stderr(&o));
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("id=\"ftnav-replay-data\"") && html.contains("DecompressionStream"));
    assert!(!html.contains("http://") && !html.contains("https://") && !html.contains("src="));
}
