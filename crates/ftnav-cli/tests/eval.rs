//! Integration tests of `ftnav eval`: outputs, determinism across thread counts, the shipped
//! policies, and one clear error line (exit code 2, nothing written) for each kind of bad input.

mod common;

use common::{assert_bad_input, files_in, ftnav, results_without_timing, stderr, tmp};
use std::process::Command;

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
        "xi",
        "detection",
    ];
    want.sort_unstable();
    assert_eq!(keys, want);
    // Every entry, held-out ones too, says where ξ came from and how detection went.
    for e in v["results"]
        .as_array()
        .unwrap()
        .iter()
        .chain(v["held_out_results"].as_array().unwrap())
    {
        assert_eq!(e["xi"], "detected");
        let d = &e["detection"];
        for key in [
            "flagged_fraction",
            "delay_readings",
            "false_alarms_per_1000",
        ] {
            assert!(d.get(key).is_some(), "detection.{key} in {e}");
        }
    }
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
fn xi_is_an_option_and_detection_is_measured_in_both_modes() {
    let mut flagged = Vec::new();
    for xi in ["oracle", "detected"] {
        let dir = tmp(&format!("xi-{xi}"));
        let o = ftnav(&[
            "eval",
            "--policy",
            "fault-tolerant",
            "--faults",
            "front,stuck:front=0.5@random",
            "--episodes",
            "6",
            "--xi",
            xi,
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v = results_without_timing(&dir);
        let rows = v["results"].as_array().unwrap();
        assert_eq!(rows.len(), 2);
        for r in rows {
            assert_eq!(r["xi"], xi);
        }
        // The dead front sensor is flagged in every episode, whichever ξ the policy saw.
        assert_eq!(rows[0]["detection"]["flagged_fraction"], 1.0);
        flagged.push(rows[0]["detection"]["delay_readings"]["median"].clone());
    }
    assert_eq!(flagged[0], flagged[1]);
    let dir = tmp("xi-bad");
    let o = ftnav(&[
        "eval",
        "--xi",
        "told",
        "--episodes",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--xi"), "{}", stderr(&o));
}
