//! Integration tests of `ftnav export`: the C and Arduino files, and bad input.

mod common;

use common::{files_in, ftnav, stderr, tmp};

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
fn a_weight_beyond_the_float_range_is_bad_input_not_a_panic() {
    let dir = tmp("export-huge-weight");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../policies/simple.json"),
    )
    .unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value["weights"][0] = serde_json::json!(1e308);
    let policy = dir.join("huge.json");
    std::fs::write(&policy, value.to_string()).unwrap();
    let out = dir.join("out");
    let o = ftnav(&[
        "export",
        "--policy",
        policy.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("weights[0]") && !err.contains("panicked"),
        "{err}"
    );
    assert!(!out.exists() || files_in(&out).is_empty());
}
