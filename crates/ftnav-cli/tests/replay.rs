//! Integration tests of `ftnav replay`: missing inputs and the page written from an eval output.

mod common;

use common::{assert_bad_input, ftnav, stderr, tmp};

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
