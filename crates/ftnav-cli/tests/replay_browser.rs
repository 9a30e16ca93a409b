//! The replay viewer in a real browser: headless Chromium driven over the DevTools
//! protocol (a WebSocket, a handful of commands).
//!
//! Runs `ftnav eval` and `ftnav replay`, opens the page, fails on any console error or
//! uncaught exception, moves the timeline to given moves and checks that the robot is drawn
//! at the pose `trajectories.json` recorded there (read back from the page: the robot's SVG
//! transform and its position on screen), switches policy and fault scenario, checks that a
//! collided episode ends at its contact pose marked as a collision, and saves a screenshot
//! that must not be blank.
//!
//! The report of `ftnav reproduce --quick --pretrained` is opened at 1400 × 1000: its first
//! viewport holds the verdicts and the survival-against-coverage figure, its long tables
//! sort and filter, a replay link opens its episode, and the page makes no network request
//! and logs no error.
//!
//! Needs `chromium` (Debian package `chromium`; `.ci/run` installs it); without it the test
//! fails in CI (`CI` set) and is skipped with a message elsewhere.

use serde_json::{json, Value};
use std::path::Path;
use std::time::Duration;

mod browser;

use browser::{chromium, ftnav, tmp, Browser};

/// Selects `value` in the picker `id` as a user would (a change event), then waits until
/// the episode is drawn.
fn pick(b: &mut Browser, id: &str, value: &str) {
    let set = format!(
        "(() => {{ const s = document.getElementById('{id}'); \
         const o = [...s.options].find(o => o.value === {value:?} || o.text === {value:?}); \
         if (!o) return false; s.value = o.value; \
         s.dispatchEvent(new Event('change')); return true; }})()"
    );
    assert_eq!(b.eval(&set), json!(true), "no option {value} in #{id}");
    b.wait_for("document.getElementById('ftnav-replay').dataset.state === 'ready'");
}

/// Moves the timeline to move `k` (an input event on the slider) and returns what the page
/// drew: the robot's transform (x, y, heading) and its centre on screen with the world
/// point (x, y) mapped to the screen through the maze's outline.
fn seek(b: &mut Browser, k: usize) -> Value {
    b.eval(&format!(
        "(() => {{ const s = document.getElementById('rp-slider'); s.value = '{k}'; \
         s.dispatchEvent(new Event('input')); \
         const root = document.getElementById('ftnav-replay'); \
         const m = document.getElementById('rp-robot').transform.baseVal.consolidate().matrix; \
         const body = document.getElementById('rp-body').getBoundingClientRect(); \
         const walls = document.getElementById('rp-walls').getBoundingClientRect(); \
         return {{ move: Number(root.dataset.move), collision: root.dataset.collision, \
           badge: !!document.getElementById('rp-collision'), \
           x: m.e, y: m.f, theta: Math.atan2(m.b, m.a), \
           screen: [body.left + body.width / 2, body.top + body.height / 2], \
           walls: [walls.left, walls.top, walls.width, walls.height], \
           max: Number(s.max) }}; }})()"
    ))
}

fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

/// Checks the drawn robot against a recorded pose `[x, y, θ]` in a world of `bounds`.
fn assert_drawn_at(drawn: &Value, pose: &[f64], bounds: [f64; 4], what: &str) {
    let (x, y, th) = (
        drawn["x"].as_f64().unwrap(),
        drawn["y"].as_f64().unwrap(),
        drawn["theta"].as_f64().unwrap(),
    );
    assert!(
        (x - pose[0]).abs() < 1.5e-3 && (y - pose[1]).abs() < 1.5e-3,
        "{what}: robot drawn at ({x}, {y}), recorded ({}, {})",
        pose[0],
        pose[1]
    );
    assert!(
        angle_diff(th, pose[2]) < 2e-3,
        "{what}: heading {th}, recorded {}",
        pose[2]
    );
    // On screen: the world maps linearly onto the maze outline's box (y up).
    let w: Vec<f64> = drawn["walls"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let sx = w[0] + (pose[0] - bounds[0]) / (bounds[2] - bounds[0]) * w[2];
    let sy = w[1] + (bounds[3] - pose[1]) / (bounds[3] - bounds[1]) * w[3];
    let s = drawn["screen"].as_array().unwrap();
    let (px, py) = (s[0].as_f64().unwrap(), s[1].as_f64().unwrap());
    assert!(
        (px - sx).abs() < 1.5 && (py - sy).abs() < 1.5,
        "{what}: robot on screen at ({px:.1}, {py:.1}), the pose maps to ({sx:.1}, {sy:.1})"
    );
}

/// The recorded trajectories of `eval`, by (policy, fault).
fn trajectories(dir: &Path) -> Vec<Value> {
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("trajectories.json")).unwrap())
            .unwrap();
    v.as_array().unwrap().clone()
}

fn group<'a>(ts: &'a [Value], policy: &str, fault: &str) -> &'a Value {
    ts.iter()
        .find(|g| g["policy"] == policy && g["fault"] == fault)
        .unwrap_or_else(|| panic!("no trajectories of {policy} / {fault}"))
}

fn pose(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// A decoded screenshot: width, height, RGBA.
fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut reader = png::Decoder::new(bytes).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    let rgba = match info.color_type {
        png::ColorType::Rgba => buf,
        png::ColorType::Rgb => buf
            .chunks(3)
            .flat_map(|c| [c[0], c[1], c[2], 255])
            .collect(),
        other => panic!("unexpected screenshot colour type {other:?}"),
    };
    (info.width, info.height, rgba)
}

#[test]
fn the_replay_page_draws_the_recorded_episodes_in_chromium() {
    let Some(binary) = chromium() else { return };
    let dir = tmp("eval");
    let d = dir.to_str().unwrap();
    ftnav(&[
        "eval",
        "--out",
        d,
        "--policy",
        "fault-tolerant,braitenberg",
        "--faults",
        "none,front",
        "--episodes",
        "4",
        "--threads",
        "1",
        "--quiet",
    ]);
    let page = dir.join("replay.html");
    ftnav(&[
        "replay",
        "--from",
        d,
        "--out",
        page.to_str().unwrap(),
        "--quiet",
    ]);
    let ts = trajectories(&dir);
    let replay: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("replay.json")).unwrap()).unwrap();
    let bounds: [f64; 4] =
        std::array::from_fn(|i| replay["worlds"][0]["bounds"][i].as_f64().unwrap());

    let mut b = Browser::launch(&binary, dir.join("profile"));
    b.open(&page);
    b.wait_for("document.getElementById('ftnav-replay').dataset.state === 'ready'");
    b.assert_no_errors("opening replay.html");

    // The fault-tolerant policy, no faults, episode 0: 4 moves per policy step (3
    // perception moves and the movement), and after every third step the self-test's two
    // turns; the pose after step s is readings_at[s].
    pick(&mut b, "rp-policy", "fault-tolerant");
    pick(&mut b, "rp-fault", "none");
    let ft = &group(&ts, "fault-tolerant", "none")["trajectories"][0];
    let readings_at = ft["readings_at"].as_array().unwrap();
    let last_step = readings_at.len() - 1;
    let first = seek(&mut b, 0);
    let moves = first["max"].as_u64().unwrap() as usize;
    for s in [0, 1, 2, 7, last_step] {
        let self_tests = s.saturating_sub(1) / 3;
        let k = if s == last_step {
            moves
        } else {
            4 * s + 2 * self_tests
        };
        let drawn = seek(&mut b, k);
        assert_eq!(drawn["move"], json!(k));
        assert_drawn_at(
            &drawn,
            &pose(&readings_at[s]),
            bounds,
            &format!("fault-tolerant/none step {s}"),
        );
    }

    // Switch the scenario: Braitenberg with the front sensor dead; a collided episode ends
    // at its contact pose, marked as a collision, and the move before is not one.
    pick(&mut b, "rp-policy", "braitenberg");
    pick(&mut b, "rp-fault", "front");
    assert_eq!(
        b.eval("document.getElementById('ftnav-replay').dataset.fault"),
        json!("front")
    );
    let g = group(&ts, "braitenberg", "front");
    let trs = g["trajectories"].as_array().unwrap();
    let (i, crash) = trs
        .iter()
        .enumerate()
        .find(|(_, t)| t["collided"] == json!(true))
        .expect("Braitenberg with the front sensor dead collides in one of 4 episodes");
    pick(&mut b, "rp-episode", &i.to_string());
    let ra = crash["readings_at"].as_array().unwrap();
    let end = seek(&mut b, 0)["max"].as_u64().unwrap() as usize;
    assert_eq!(end, ra.len() - 1, "one move per Braitenberg step");
    let last = seek(&mut b, end);
    assert_eq!(last["collision"], json!("true"));
    assert_eq!(last["badge"], json!(true));
    let contact = pose(crash["poses"].as_array().unwrap().last().unwrap());
    assert_drawn_at(&last, &contact, bounds, "contact pose");
    assert_drawn_at(&last, &pose(&ra[end]), bounds, "last reading pose");
    let before = seek(&mut b, end - 1);
    assert_eq!(before["collision"], json!("false"));
    assert_drawn_at(
        &before,
        &pose(&ra[end - 1]),
        bounds,
        "the move before the contact",
    );
    // A dead front sensor is drawn as dead.
    let dead = b.eval(
        "document.querySelector('#rp-cones polygon[data-sensor=front]').getAttribute('class')",
    );
    assert!(dead.as_str().unwrap().contains("dead"), "{dead}");

    // Play a little, then a screenshot: not blank, the robot's colour where it is drawn.
    b.eval("document.getElementById('rp-play').click()");
    std::thread::sleep(Duration::from_millis(300));
    b.eval("document.getElementById('rp-play').click()");
    let drawn = seek(&mut b, end / 2);
    let png_bytes = b.screenshot();
    let shot = dir.join("replay-screenshot.png");
    std::fs::write(&shot, &png_bytes).unwrap();
    eprintln!("screenshot: {}", shot.display());
    let (w, h, rgba) = decode_png(&png_bytes);
    let mut colours = std::collections::HashSet::new();
    let mut inked = 0usize;
    for px in rgba.chunks(4) {
        colours.insert([px[0], px[1], px[2]]);
        if px[0] < 200 || px[1] < 200 || px[2] < 200 {
            inked += 1;
        }
    }
    let share = inked as f64 / f64::from(w * h);
    assert!(
        colours.len() > 16 && share > 0.01,
        "screenshot looks blank: {} colours, {:.2}% inked",
        colours.len(),
        100.0 * share
    );
    // The robot body's fill (#d9480f) half a radius behind the centre (the heading line
    // runs forward from it).
    let s = drawn["screen"].as_array().unwrap();
    let (cx, cy) = (s[0].as_f64().unwrap(), s[1].as_f64().unwrap());
    let th = drawn["theta"].as_f64().unwrap();
    let walls = drawn["walls"].as_array().unwrap();
    let px_per_m = walls[2].as_f64().unwrap() / (bounds[2] - bounds[0]);
    let (bx, by) = (
        cx - 0.045 * px_per_m * th.cos(),
        cy + 0.045 * px_per_m * th.sin(),
    );
    let at = (by.round() as usize * w as usize + bx.round() as usize) * 4;
    let rgb = &rgba[at..at + 3];
    assert!(
        rgb[0] > 170 && rgb[1] < 120 && rgb[2] < 80,
        "the robot's colour is not at its drawn position ({bx:.0}, {by:.0}): {rgb:?}"
    );
    b.assert_no_errors("using replay.html");
}

/// The visible rows of the table whose caption contains `caption`, as cell texts.
fn visible_rows(b: &mut Browser, caption: &str) -> Vec<Vec<String>> {
    let v = b.eval(&format!(
        "(() => {{ const t = [...document.querySelectorAll('table')].find(t => t.caption && \
         t.caption.textContent.includes({caption:?})); \
         return [...t.tBodies[0].rows].filter(r => !r.hidden && r.offsetParent !== null) \
           .map(r => [...r.cells].map(c => c.textContent)); }})()"
    ));
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|c| c.as_str().unwrap().to_string())
                .collect()
        })
        .collect()
}

/// Clicks the heading `column` of the table whose caption contains `caption`.
fn sort_by(b: &mut Browser, caption: &str, column: usize) {
    let ok = b.eval(&format!(
        "(() => {{ const t = [...document.querySelectorAll('table')].find(t => t.caption && \
         t.caption.textContent.includes({caption:?})); \
         const button = t.tHead.rows[0].cells[{column}].querySelector('button'); \
         if (!button) return false; button.click(); return true; }})()"
    ));
    assert_eq!(
        ok,
        json!(true),
        "no sort button in column {column} of {caption}"
    );
}

/// Picks `value` in the filter of column `column` above the table whose caption contains
/// `caption` ("" for all).
fn filter_by(b: &mut Browser, caption: &str, column: usize, value: &str) {
    let ok = b.eval(&format!(
        "(() => {{ const t = [...document.querySelectorAll('table')].find(t => t.caption && \
         t.caption.textContent.includes({caption:?})); \
         const bar = t.previousElementSibling; \
         const s = bar && bar.querySelector('select[data-column=\"{column}\"]'); \
         if (!s || ![...s.options].some(o => o.value === {value:?})) return false; \
         s.value = {value:?}; s.dispatchEvent(new Event('change')); return true; }})()"
    ));
    assert_eq!(
        ok,
        json!(true),
        "no filter {value:?} in column {column} of {caption}"
    );
}

fn number(text: &str) -> f64 {
    let t = text.replace('−', "-");
    let end = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
        .unwrap_or(t.len());
    t[..end]
        .parse()
        .unwrap_or_else(|_| panic!("not a number: {text}"))
}

#[test]
fn the_report_answers_at_a_glance_in_chromium() {
    let Some(binary) = chromium() else { return };
    let rdir = tmp("reproduce");
    ftnav(&[
        "reproduce",
        "--quick",
        "--pretrained",
        "--quiet",
        "--out",
        rdir.to_str().unwrap(),
    ]);
    let report = rdir.join("report.html");
    let size = std::fs::metadata(&report).unwrap().len();
    assert!(size < 8_000_000, "report.html is {size} bytes");
    let results: Value =
        serde_json::from_str(&std::fs::read_to_string(rdir.join("results.json")).unwrap()).unwrap();
    let entries = results["results"].as_array().unwrap();

    let mut b = Browser::launch(&binary, rdir.join("profile"));
    b.call(
        "Emulation.setDeviceMetricsOverride",
        json!({"width": 1400, "height": 1000, "deviceScaleFactor": 1, "mobile": false}),
    );
    b.open(&report);
    b.wait_for(
        "document.getElementById('ftnav-replay').dataset.state === 'ready' && \
         document.querySelectorAll('div[data-svgz]').length === 0",
    );
    let figures = b.eval("document.querySelectorAll('figure svg').length");
    assert!(figures.as_u64().unwrap() > 100, "{figures} figures drawn");

    // The first viewport: the verdicts and the survival-against-coverage figure, whole.
    let first = b.eval(
        "(() => { window.scrollTo(0, 0); \
         const box = e => { const r = e.getBoundingClientRect(); \
           return [r.left, r.top, r.right, r.bottom]; }; \
         const verdicts = document.querySelector('.glance-text table'); \
         const figure = document.querySelector('.glance-aside figure svg'); \
         const summary = document.querySelector('.glance-text p'); \
         return { verdicts: box(verdicts), figure: box(figure), summary: box(summary), \
           text: verdicts.textContent, title: figure.textContent, \
           w: window.innerWidth, h: window.innerHeight }; })()",
    );
    assert_eq!(
        (first["w"].as_f64(), first["h"].as_f64()),
        (Some(1400.0), Some(1000.0))
    );
    for part in ["verdicts", "figure"] {
        let r: Vec<f64> = first[part]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert!(
            r[0] >= 0.0 && r[1] >= 0.0 && r[2] <= 1400.0 && r[3] <= 1000.0,
            "the {part} are not in the first viewport: {r:?}"
        );
        assert!(r[3] - r[1] > 80.0, "the {part} are squeezed: {r:?}");
    }
    let fig_h = first["figure"][3].as_f64().unwrap() - first["figure"][1].as_f64().unwrap();
    assert!(fig_h > 350.0, "the figure is {fig_h} px high");
    assert!(first["summary"][1].as_f64().unwrap() < 1000.0, "{first}");
    let claims = results["claims"].as_array().unwrap().len();
    for preset in ["ftnav", "paper"] {
        let reproduced = results["claims"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|c| {
                c["verdicts"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|v| v["preset"] == preset && v["reproduced"] == json!(true))
            })
            .count();
        let text = first["text"].as_str().unwrap();
        assert!(
            text.contains(&format!("{reproduced} of {claims}")),
            "{preset}: {reproduced} of {claims} not in the verdicts: {text}"
        );
    }
    assert!(first["title"]
        .as_str()
        .unwrap()
        .contains("Survival against coverage"));
    let shot = b.screenshot();
    std::fs::write(rdir.join("first-screen.png"), &shot).unwrap();
    eprintln!("first screen: {}", rdir.join("first-screen.png").display());

    // The per-(policy, fault) figures are folded.
    let folded = b.eval(
        "[document.querySelectorAll('details').length, \
          document.querySelectorAll('details[open]').length]",
    );
    assert!(
        folded[0].as_u64().unwrap() >= entries.len() as u64,
        "{folded}"
    );
    assert_eq!(folded[1], json!(0));

    // Sorting: by survival up, then down; by policy as text.
    let caption = "Test maze, all policies";
    let all = visible_rows(&mut b, caption);
    assert_eq!(all.len(), entries.len());
    sort_by(&mut b, caption, 2);
    let up: Vec<f64> = visible_rows(&mut b, caption)
        .iter()
        .map(|r| number(&r[2]))
        .collect();
    assert!(up.windows(2).all(|w| w[0] <= w[1]), "not ascending: {up:?}");
    assert!(up.first() < up.last(), "survival is all alike: {up:?}");
    sort_by(&mut b, caption, 2);
    let down: Vec<f64> = visible_rows(&mut b, caption)
        .iter()
        .map(|r| number(&r[2]))
        .collect();
    assert!(
        down.windows(2).all(|w| w[0] >= w[1]),
        "not descending: {down:?}"
    );
    sort_by(&mut b, caption, 0);
    let names: Vec<String> = visible_rows(&mut b, caption)
        .iter()
        .map(|r| r[0].to_lowercase())
        .collect();
    assert!(names.windows(2).all(|w| w[0] <= w[1]), "{names:?}");

    // Filtering by policy, then also by fault, then back to all.
    filter_by(&mut b, caption, 0, "simple");
    let rows = visible_rows(&mut b, caption);
    let simple = entries.iter().filter(|e| e["policy"] == "simple").count();
    assert_eq!(rows.len(), simple);
    assert!(rows.iter().all(|r| r[0] == "simple"), "{rows:?}");
    filter_by(&mut b, caption, 1, "front");
    let rows = visible_rows(&mut b, caption);
    assert_eq!(rows.len(), 1, "{rows:?}");
    assert_eq!(
        (rows[0][0].as_str(), rows[0][1].as_str()),
        ("simple", "front")
    );
    let want = entries
        .iter()
        .find(|e| e["policy"] == "simple" && e["fault"] == "front")
        .unwrap();
    assert_eq!(
        rows[0][2],
        format!("{:.0}%", 100.0 * want["survival_rate"].as_f64().unwrap())
    );
    filter_by(&mut b, caption, 0, "");
    filter_by(&mut b, caption, 1, "");
    assert_eq!(visible_rows(&mut b, caption).len(), entries.len());

    // A replay link of the first screen opens its episode in the viewer.
    let link = b.eval(
        "(() => { const a = document.querySelector('.glance a.replay-link'); if (!a) return null; \
         a.click(); return [a.dataset.replayPolicy, a.dataset.replayFault]; })()",
    );
    let link = link.as_array().expect("a replay link on the first screen");
    b.wait_for(&format!(
        "(() => {{ const r = document.getElementById('ftnav-replay'); \
         return r.dataset.state === 'ready' && r.dataset.policy === {} && \
         r.dataset.fault === {}; }})()",
        link[0], link[1]
    ));
    pick(&mut b, "rp-policy", "simple");
    pick(&mut b, "rp-fault", "sides");
    let drawn = seek(&mut b, 3);
    assert_eq!(drawn["move"], json!(3));
    b.assert_no_errors("using report.html");

    // Nothing but the page itself was requested.
    let page = format!("file://{}", report.canonicalize().unwrap().display());
    let others: Vec<&String> = b.requests.iter().filter(|u| **u != page).collect();
    assert!(others.is_empty(), "network requests: {others:?}");
    assert!(
        !b.requests.is_empty(),
        "the page's own request was not seen"
    );
}
