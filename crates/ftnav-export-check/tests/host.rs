//! The exported C against ftnav's Rust policies on the host, for every shipped learned
//! policy (every `policies/*.json`, read when the tests run):
//!
//! - open loop: the C gets the observations of real evaluation episodes in all seven fault
//!   masks (at least 10,000 calls per policy) and must return the Rust policy's command
//!   at every call, except where the Rust value lies within 1e-4 of a rounding or arg-max
//!   boundary (those are counted and reported);
//! - closed loop: 1,001 evaluation episodes (143 per mask) driven by the C through FFI
//!   must reproduce the Rust episodes (steps survived and distance) in at least 99 %;
//! - the online fault detector: on recorded reading sequences (every way its flags rise
//!   and fall) the generated C gives the simulator's ξ̂ at every reading;
//! - the wheel trim: on recorded moves (healthy, weak and failing motors) the generated C
//!   sends the motors the simulator's command at every move.

use ftnav_export::{export, Target};
use ftnav_export_check::compile::{host_library, write_files};
use ftnav_export_check::cpolicy::CPolicy;
use ftnav_export_check::ffi::{CDetector, CLibrary, CPolicyState, CTrim};
use ftnav_export_check::record::{
    detector_calls, record, test_env, trim_calls, DetectorCall, TrimCall, EVAL_SEED, TEST_MAZE_SEED,
};
use ftnav_export_check::{scratch_dir, shipped_policies, workspace_root};
use ftnav_learn::eval::{evaluate, EvalProtocol, EvalWorld};
use ftnav_learn::policy::file::PolicyFile;
use ftnav_sim::faults::FaultScenario;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;

/// Boundary tolerance of the comparison (motor units for wheel values, score units for
/// the movement arg-max).
const BOUNDARY: f64 = 1e-4;
/// Calls recorded per policy, at least.
const MIN_CALLS: usize = 10_000;
/// Closed-loop episodes per fault mask (7 × 143 = 1,001).
const CLOSED_LOOP_PER_MASK: u32 = 143;

fn report(line: &str) {
    // Straight to the process's stderr, so that it shows in `cargo test` output.
    let _ = writeln!(std::io::stderr(), "{line}");
}

fn compile(path: &Path, tag: &str) -> (PolicyFile, Arc<CLibrary>) {
    let file = PolicyFile::load(path).unwrap();
    let files = export(&file, &path.display().to_string(), Target::C).unwrap();
    let dir = scratch_dir(tag);
    write_files(&dir, &files).unwrap();
    let lib = host_library(&dir).unwrap_or_else(|e| panic!("{e}"));
    let loaded = CLibrary::load(&lib).unwrap();
    // The library stays mapped after its file is gone.
    let _ = std::fs::remove_dir_all(&dir);
    (file, loaded)
}

#[test]
fn open_loop_the_c_gives_the_rust_commands_on_recorded_observations() {
    for (n, path) in shipped_policies().iter().enumerate() {
        let (file, lib) = compile(path, &format!("open-{n}"));
        let masks = FaultScenario::paper_masks();
        let per_mask = MIN_CALLS.div_ceil(masks.len());
        let (mut calls, mut episodes, mut boundary, mut boundary_diff) = (0, 0, 0, 0);
        let mut off_boundary_diff = Vec::new();
        let mut max_margin_gap: f64 = 0.0;
        for scenario in &masks {
            let mut in_mask = 0;
            let mut first = 0;
            while in_mask < per_mask {
                // Episodes in batches of 8, the protocol's seeds in order.
                for ep in record(&file, scenario, first..first + 8) {
                    let mut c = CPolicyState::new(lib.clone());
                    for call in &ep.calls {
                        let got = c.step(&call.obs);
                        let want = call.rust;
                        let same = (i32::from(got.left), i32::from(got.right)) == want.command
                            && (got.kind == 1) == want.perceive;
                        let expected_hold = if want.perceive { 1000 } else { 4000 };
                        assert_eq!(got.hold_ms, expected_hold, "{}", path.display());
                        let near = want.margin < BOUNDARY;
                        boundary += usize::from(near);
                        if !same && near {
                            boundary_diff += 1;
                        }
                        if !same && !near {
                            off_boundary_diff.push((ep.scenario.clone(), calls, got, want));
                        }
                        if same && !near {
                            max_margin_gap =
                                max_margin_gap.max((f64::from(got.margin) - want.margin).abs());
                        }
                        calls += 1;
                        in_mask += 1;
                    }
                    episodes += 1;
                }
                first += 8;
            }
        }
        report(&format!(
            "open loop {}: {calls} calls in {episodes} episodes (7 masks); {boundary} calls within \
             {BOUNDARY} of a boundary, {boundary_diff} of them differ; {} differ elsewhere; \
             largest margin difference where equal {max_margin_gap:.2e}",
            path.display(),
            off_boundary_diff.len()
        ));
        assert!(calls >= MIN_CALLS);
        assert!(
            off_boundary_diff.is_empty(),
            "{}: commands differ away from a boundary: {:?}",
            path.display(),
            &off_boundary_diff[..off_boundary_diff.len().min(5)]
        );
    }
}

#[test]
fn closed_loop_the_c_drives_the_simulator_like_the_rust_policy() {
    for (n, path) in shipped_policies().iter().enumerate() {
        let (file, lib) = compile(path, &format!("closed-{n}"));
        let rust = file.policy();
        let env = test_env(&*rust);
        let max_range = env.config().sensors.max_range;
        let c = CPolicy::new(lib, &*rust, max_range);
        let sim = env.config().clone();
        let world = sim.world.build(&sim.maze, TEST_MAZE_SEED).unwrap();
        let worlds = [EvalWorld {
            seed: TEST_MAZE_SEED,
            world: Arc::new(world),
        }];
        let protocol = EvalProtocol {
            episodes: CLOSED_LOOP_PER_MASK,
            seed: EVAL_SEED,
            trajectories: 0,
            max_steps: None,
        };
        let (mut total, mut same, mut survived) = (0, 0, 0);
        for scenario in FaultScenario::paper_masks() {
            let a = evaluate(&*rust, &scenario, &sim, &protocol, &worlds, &|| {}).unwrap();
            let b = evaluate(&c, &scenario, &sim, &protocol, &worlds, &|| {}).unwrap();
            for (x, y) in a.episodes.iter().zip(&b.episodes) {
                total += 1;
                survived += usize::from(!x.collided);
                if x.steps_survived == y.steps_survived && x.distance == y.distance {
                    same += 1;
                }
            }
        }
        let rate = same as f64 / total as f64;
        report(&format!(
            "closed loop {}: {same} of {total} episodes identical (steps survived and distance), \
             {:.1} %; the Rust policy survived {survived}",
            path.display(),
            100.0 * rate
        ));
        assert_eq!(total, 7 * CLOSED_LOOP_PER_MASK as usize);
        assert!(
            rate >= 0.99,
            "{}: only {same} of {total} episodes match",
            path.display()
        );
    }
}

#[test]
fn the_generated_tanh_is_within_4e_7_of_tanh() {
    let path = workspace_root().join("policies/simple.json");
    let file = PolicyFile::load(&path).unwrap();
    let dir = scratch_dir("tanh");
    write_files(&dir, &export(&file, "p.json", Target::C).unwrap()).unwrap();
    let lib = ftnav_export_check::compile::tanh_library(&dir).unwrap_or_else(|e| panic!("{e}"));
    let table = ftnav_export_check::ffi::CFloatFn::load(&lib, "ftnav_check_tanh").unwrap();
    let libm = ftnav_export_check::ffi::CFloatFn::load(&lib, "ftnav_check_tanhf").unwrap();
    let (mut vs_tanh, mut vs_tanhf, mut libm_vs_tanh): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let n = 2_000_000;
    for k in 0..=n {
        let x = (-12.0 + 24.0 * f64::from(k) / f64::from(n)) as f32;
        let exact = f64::from(x).tanh();
        let t = f64::from(table.call(x));
        let f = f64::from(libm.call(x));
        vs_tanh = vs_tanh.max((t - exact).abs());
        vs_tanhf = vs_tanhf.max((t - f).abs());
        libm_vs_tanh = libm_vs_tanh.max((f - exact).abs());
    }
    report(&format!(
        "table tanh on [-12, 12] ({} points): max |error| {vs_tanh:.2e} against tanh (double), \
         {vs_tanhf:.2e} against glibc tanhf (whose own error is {libm_vs_tanh:.2e})",
        n + 1
    ));
    let _ = std::fs::remove_dir_all(&dir);
    assert!(vs_tanh < 4e-7, "{vs_tanh:e}");
    assert_eq!(
        table.call(0.0),
        0.0f32.tanh().abs().min(table.call(0.0).abs())
    );
}

/// The Rust detector on the recorded inputs: ξ̂ after every reading.
fn rust_detector(calls: &[DetectorCall]) -> Vec<[bool; 3]> {
    use ftnav_sim::detect::{DetectorParams, FaultDetector};
    let max = ftnav_sim::env::SimConfig::default().sensors.max_range;
    let mut d = FaultDetector::new(DetectorParams::default(), max);
    calls
        .iter()
        .enumerate()
        .map(|(k, c)| {
            if c.reset {
                d.reset();
            }
            let xi = d.update(c.readings_mm, c.command, c.held_ms);
            if c.cross_check {
                let (before, turned) = (calls[k - 2].snapshot(), calls[k - 1].snapshot());
                d.cross_check(before, turned, c.snapshot())
            } else {
                xi
            }
        })
        .collect()
}

#[test]
fn the_c_detector_gives_the_simulators_xi_hat_on_recorded_readings() {
    let calls = detector_calls(4);
    assert!(calls.len() > 1000, "{} calls", calls.len());
    // The recorded ξ̂ is what the Rust detector gives on the recorded inputs.
    let rust = rust_detector(&calls);
    for (k, (c, r)) in calls.iter().zip(&rust).enumerate() {
        assert_eq!(c.trusted, *r, "reading {k}: the simulator's ξ̂");
    }
    // Every flag rises and falls somewhere in the recording.
    for i in 0..3 {
        assert!(rust.iter().any(|t| !t[i]), "sensor {i} never flagged");
    }
    let released = rust.windows(2).any(|w| !w[0][1] && w[1][1]);
    assert!(
        released,
        "the recovering front sensor is never trusted again"
    );
    // The self-test flags a sensor reading long, which no other rule does, and releases it.
    let mut cross_flags = [false; 2];
    for (k, c) in calls.iter().enumerate().filter(|(_, c)| c.cross_check) {
        let before = rust[k - 1];
        cross_flags[0] |= before.iter().zip(&rust[k]).any(|(b, a)| *b && !a);
        cross_flags[1] |= before.iter().zip(&rust[k]).any(|(b, a)| !b && *a);
        assert!(c.heading_mrad.abs() <= 3142);
    }
    assert_eq!(
        cross_flags,
        [true, true],
        "self-test flags raised, released"
    );
    for path in shipped_policies() {
        let file = PolicyFile::load(&path).unwrap();
        let files = export(&file, &path.display().to_string(), Target::C).unwrap();
        let dir = scratch_dir("detector");
        write_files(&dir, &files).unwrap();
        let lib = host_library(&dir).unwrap_or_else(|e| panic!("{e}"));
        let mut c = CDetector::load(&lib).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        for (k, (call, want)) in calls.iter().zip(&rust).enumerate() {
            if call.reset {
                c.reset_state();
            }
            let mut got = c.update(
                call.readings_mm,
                call.command[0] as i16,
                call.command[1] as i16,
                call.held_ms,
            );
            if call.cross_check {
                got = c.cross_check(
                    calls[k - 2].snapshot().into(),
                    calls[k - 1].snapshot().into(),
                    call.snapshot().into(),
                );
            }
            assert_eq!(got, want.map(u8::from), "{}: reading {k}", path.display());
        }
        report(&format!(
            "{}: the C detector gives the Rust ξ̂ at all {} readings",
            path.display(),
            calls.len()
        ));
    }
}

/// The Rust trim on the recorded moves: the command sent at every move, and the relative
/// gain it was scaled by.
fn rust_trim(calls: &[TrimCall]) -> Vec<([i32; 2], Option<i64>)> {
    use ftnav_sim::robot::{WheelTrim, WheelTrimConfig};
    let cfg = WheelTrimConfig::default();
    let max = ftnav_sim::robot::RobotConfig::default().max_command;
    let mut t = WheelTrim::default();
    calls
        .iter()
        .map(|c| {
            if c.reset {
                t = WheelTrim::default();
            }
            let sent = t.command(&cfg, c.command, max);
            let gain = t.relative_gain_permille();
            t.learn(&cfg, sent, c.encoders);
            (sent, gain)
        })
        .collect()
}

#[test]
fn the_c_trim_sends_the_simulators_commands_on_recorded_moves() {
    let calls = trim_calls(6);
    assert!(calls.len() > 1000, "{} moves", calls.len());
    // The recorded commands sent are what the Rust trim gives on the recorded moves.
    let rust = rust_trim(&calls);
    for (k, (c, r)) in calls.iter().zip(&rust).enumerate() {
        assert_eq!(c.sent, r.0, "move {k}: the simulator's trim");
    }
    // The recording trims either wheel, at the motor's range and at the ×5 cap.
    let trimmed = |wheel: usize| {
        calls
            .iter()
            .filter(move |c| c.sent[wheel] != c.command[wheel])
    };
    assert!(trimmed(0).count() > 50 && trimmed(1).count() > 50);
    assert!(calls
        .iter()
        .any(|c| c.sent[0] == 50 && c.sent[1] < c.command[1]));
    let capped = calls
        .iter()
        .zip(&rust)
        .filter(|(c, r)| c.sent != c.command && r.1.is_some_and(|g| g >= 5000))
        .count();
    assert!(capped > 10, "{capped} moves at the ×5 cap");
    for path in shipped_policies() {
        let file = PolicyFile::load(&path).unwrap();
        let files = export(&file, &path.display().to_string(), Target::C).unwrap();
        let dir = scratch_dir("trim");
        write_files(&dir, &files).unwrap();
        let lib = host_library(&dir).unwrap_or_else(|e| panic!("{e}"));
        let mut c = CTrim::load(&lib).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        for (k, (call, want)) in calls.iter().zip(&rust).enumerate() {
            if call.reset {
                c.reset_state();
            }
            let sent = c.command(call.command[0] as i16, call.command[1] as i16);
            c.learn(sent, call.encoders.map(|e| e as i16));
            assert_eq!(sent.map(i32::from), want.0, "{}: move {k}", path.display());
        }
        report(&format!(
            "{}: the C trim sends the simulator's command at all {} moves",
            path.display(),
            calls.len()
        ));
    }
}
