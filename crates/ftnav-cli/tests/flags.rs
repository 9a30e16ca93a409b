//! Integration tests across commands: `--help`, flag errors, and `ftnav bench --json`.

mod common;

use common::{assert_one_line_error, files_in, ftnav, stderr, tmp};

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
    assert_one_line_error(&["train", "--sigma", "0", "--out", o], "--sigma");
    assert_one_line_error(
        &["train", "--fine-tune-sigma", "101", "--out", o],
        "--fine-tune-sigma",
    );
    assert_one_line_error(&["bench", "--episodes", "-1"], "--episodes");
    assert!(files_in(&out).is_empty());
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
