//! Integration test of `ftnav reproduce`: a quick run's report against its results.

mod common;

use common::{ftnav, stderr, tmp};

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
        "Fault tolerance without being told",
        "Realistic faults (--faults realistic)",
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
    // Each policy in its preset's ξ mode; the ftnav fault-tolerant policy once more told;
    // the realistic battery for every policy, with its detection measured.
    let entries = ["results", "held_out_results", "transfer"]
        .iter()
        .flat_map(|k| v[*k].as_array().unwrap());
    assert!(v["transfer"].as_array().unwrap().len() >= 2);
    for e in entries {
        let want = if e["policy"].as_str().unwrap().starts_with("paper-") {
            "oracle"
        } else {
            "detected"
        };
        assert_eq!(e["xi"], want, "{}", e["policy"]);
    }
    let told = v["told_held_out_results"].as_array().unwrap();
    assert_eq!(told.len(), 7);
    assert!(told
        .iter()
        .all(|e| e["xi"] == "oracle" && e["policy"] == "fault-tolerant"));
    let battery = v["realistic"].as_array().unwrap();
    assert_eq!(battery.len() % 77, 0);
    let stuck = battery
        .iter()
        .find(|e| e["policy"] == "fault-tolerant" && e["fault"] == "stuck:front=0.5")
        .unwrap();
    assert!(stuck["detection"]["flagged_fraction"].as_f64().unwrap() > 0.5);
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
    // The first screen: before the contents, the verdicts per preset as results.json has
    // them, the findings, and the survival-against-coverage figure.
    let glance = html
        .find("<header class=\"glance\">")
        .expect("a first screen");
    assert!(glance < html.find("<nav>").unwrap());
    let first = &html[glance..html[glance..].find("</header>").unwrap() + glance];
    for (i, preset) in ["ftnav", "paper"].iter().enumerate() {
        let n = claims
            .iter()
            .filter(|c| c["verdicts"][i]["reproduced"] == serde_json::json!(true))
            .count();
        assert!(
            first.contains(&format!("{n} of {}", claims.len())),
            "{preset}: {n} of {} not on the first screen",
            claims.len()
        );
        assert!(first.contains(&format!("the {preset} preset&#39;s policies reproduce {n}")));
    }
    assert!(first.contains("Survival against coverage"));
    // Every link inside the page leads to an element of the page.
    for link in html.split("href=\"#").skip(1) {
        let id = &link[..link.find('"').unwrap()];
        assert!(
            html.contains(&format!("id=\"{id}\"")),
            "a link to #{id} leads nowhere"
        );
    }
    // Survival is never shown alone: every table with a survival column has coverage
    // columns, and every figure whose caption speaks of survival speaks of coverage.
    for table in html.split("<table").skip(1) {
        let head = &table[..table.find("</thead>").unwrap()];
        if head.contains(">survival<") {
            assert!(
                head.contains("cells (8×4)") && head.contains("(80×40)"),
                "a table shows survival without coverage: {head}"
            );
        }
    }
    for caption in html.split("<figcaption>").skip(1) {
        let caption = &caption[..caption.find("</figcaption>").unwrap()];
        // ("steps survived" is an episode's length, not a rate.)
        if caption.contains("survival") || caption.contains("survive ") {
            assert!(
                caption.contains("cells") || caption.contains("coverage"),
                "a figure shows survival without coverage: {caption}"
            );
        }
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
        "glance",
        "grid",
        "grid_held_out",
        "robustness_grid",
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
