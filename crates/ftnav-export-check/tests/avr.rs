//! The exported C on the mBot's microcontroller, for every shipped learned policy:
//!
//! - built with `avr-gcc -mmcu=atmega328p -Os -std=c99 -Wall -Wextra -Werror`, the policy,
//!   the detector and the wheel trim with static states fit 30 KB of flash and 1.5 KB of
//!   static RAM (`avr-size`);
//! - a test firmware runs a few hundred recorded observations in simavr (ATmega328P at
//!   16 MHz), prints the commands over the emulated UART, and they match the host build of
//!   the same C; Timer1 counts the cycles of every call: a full policy step (one call of
//!   the simple policy; perception, fusion and movement networks, four calls, of the
//!   fault-tolerant one), with the online fault detector run on every reading and the
//!   wheel trim on every command, takes at most 50 ms at 16 MHz on every recorded step;
//! - the online fault detector in simavr gives the simulator's ξ̂ on recorded reading
//!   sequences, and the wheel trim the simulator's commands on recorded moves;
//! - the Arduino sketch compiles for the ATmega328P against a minimal stand-in of the
//!   Arduino core (`tests/arduino-shim/`).
//!
//! Needs `avr-gcc`, `avr-size` and `simavr` (Debian: gcc-avr, avr-libc, simavr). Without
//! them the tests fail in CI (`CI` set) and are skipped with a message elsewhere.

use ftnav_export::{export, Target};
use ftnav_export_check::avr::{
    avr_flags, build, detector_firmware, simulate, simulate_detector, simulate_trim, size,
    test_firmware, trim_firmware, FirmwareCall, F_CPU, SIZE_PROBE,
};
use ftnav_export_check::compile::{host_library, run, write_files};
use ftnav_export_check::ffi::{CLibrary, CPolicyState};
use ftnav_export_check::record::{detector_calls, record, trim_calls};
use ftnav_export_check::{in_ci, scratch_dir, shipped_policies, workspace_root};
use ftnav_learn::policy::file::{Architecture, PolicyFile};
use ftnav_sim::faults::FaultScenario;
use std::io::Write;
use std::path::Path;
use std::process::Command;

/// Flash bar, bytes.
const MAX_FLASH: u64 = 30 * 1024;
/// Static RAM bar, bytes.
const MAX_STATIC_RAM: u64 = 1536;
/// Time bar of one full fault-tolerant policy step, cycles at 16 MHz (50 ms).
const MAX_STEP_CYCLES: u64 = F_CPU / 20;
/// Recorded calls per fault mask in the firmware (a multiple of 4: whole policy steps; 224
/// in all, 26 bytes each, fit the 32 KB of flash beside the policy, the detector and the
/// wheel trim).
const CALLS_PER_MASK: usize = 32;
/// Tolerance of a boundary case between the AVR and host builds.
const BOUNDARY: f32 = 1e-4;

fn report(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// Whether the AVR tools are here; panics in CI if they are not.
fn tools() -> bool {
    let missing: Vec<&str> = ["avr-gcc", "avr-g++", "avr-size", "simavr"]
        .into_iter()
        .filter(|t| which(t).is_none())
        .collect();
    if missing.is_empty() {
        return true;
    }
    let msg = format!(
        "AVR tools missing: {} (Debian: apt-get install gcc-avr avr-libc simavr)",
        missing.join(", ")
    );
    assert!(!in_ci(), "{msg}");
    report(&format!("skipped: {msg}"));
    false
}

fn which(tool: &str) -> Option<std::path::PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|p| p.join(tool))
            .find(|p| p.is_file())
    })
}

fn exported(path: &Path, target: Target, dir: &Path) -> PolicyFile {
    let file = PolicyFile::load(path).unwrap();
    write_files(
        dir,
        &export(&file, &path.display().to_string(), target).unwrap(),
    )
    .unwrap();
    file
}

#[test]
fn the_policies_fit_the_atmega328p() {
    if !tools() {
        return;
    }
    for (n, path) in shipped_policies().iter().enumerate() {
        let dir = scratch_dir(&format!("avr-size-{n}"));
        exported(path, Target::C, &dir);
        let elf = build(&dir, SIZE_PROBE, "probe").unwrap_or_else(|e| panic!("{e}"));
        let s = size(&elf).unwrap();
        report(&format!(
            "avr size {}: flash {} bytes, static RAM {} bytes (policy + static state + \
             float/libm routines, avr-gcc -Os)",
            path.display(),
            s.flash,
            s.static_ram
        ));
        assert!(
            s.flash <= MAX_FLASH,
            "{}: flash {}",
            path.display(),
            s.flash
        );
        assert!(
            s.static_ram <= MAX_STATIC_RAM,
            "{}: RAM {}",
            path.display(),
            s.static_ram
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn the_emulated_atmega328p_gives_the_host_commands_in_time() {
    if !tools() {
        return;
    }
    for (n, path) in shipped_policies().iter().enumerate() {
        let dir = scratch_dir(&format!("avr-run-{n}"));
        let file = exported(path, Target::C, &dir);
        // A few hundred calls: the first CALLS_PER_MASK of each mask's episodes.
        let mut calls = Vec::new();
        for scenario in FaultScenario::paper_masks() {
            let mut taken = 0;
            let mut i = 0;
            while taken < CALLS_PER_MASK {
                for ep in record(&file, &scenario, i..i + 1) {
                    let k = ep.calls.len().min(CALLS_PER_MASK - taken);
                    for (j, c) in ep.calls[..k].iter().enumerate() {
                        calls.push(FirmwareCall {
                            reset: j == 0,
                            obs: c.obs,
                        });
                    }
                    taken += k;
                }
                i += 1;
            }
        }
        // The host build of the same C on the same calls.
        let lib = CLibrary::load(&host_library(&dir).unwrap()).unwrap();
        let mut host = CPolicyState::new(lib);
        let want: Vec<_> = calls
            .iter()
            .map(|c| {
                if c.reset {
                    host.reset();
                }
                host.step(&c.obs)
            })
            .collect();
        let elf = build(&dir, &test_firmware(&calls), "firmware").unwrap_or_else(|e| panic!("{e}"));
        let fw_size = size(&elf).unwrap();
        let got = simulate(&elf, 600).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(got.calls.len(), calls.len(), "every call printed");
        let (mut boundary, mut differ) = (0, 0);
        for (i, ((g, _), w)) in got.calls.iter().zip(&want).enumerate() {
            let same = (g.left, g.right, g.hold_ms, g.kind) == (w.left, w.right, w.hold_ms, w.kind);
            let near = w.margin < BOUNDARY;
            boundary += usize::from(near);
            if !same {
                assert!(near, "{}: call {i}: AVR {g:?}, host {w:?}", path.display());
                differ += 1;
            }
        }
        let cycles: Vec<u64> = got.calls.iter().map(|c| c.1).collect();
        let arch = file.architecture;
        // A policy step: one call (simple) or four from the start of a step (fault-tolerant).
        let per_step: Vec<u64> = match arch {
            Architecture::Simple => cycles.clone(),
            Architecture::FaultTolerant => cycles.chunks_exact(4).map(|c| c.iter().sum()).collect(),
        };
        let max_step = *per_step.iter().max().unwrap();
        let mean_step = per_step.iter().sum::<u64>() as f64 / per_step.len() as f64;
        let max_call = *cycles.iter().max().unwrap();
        let ms = |c: f64| 1000.0 * c / F_CPU as f64;
        report(&format!(
            "avr run {}: {} calls in simavr match the host build ({boundary} within {BOUNDARY} of \
             a boundary, {differ} differ); policy step: max {max_step} cycles = {:.2} ms, mean \
             {mean_step:.0} cycles = {:.2} ms at 16 MHz; slowest single call {max_call} cycles = \
             {:.2} ms; peak stack {} bytes; test firmware (with the recorded observations) \
             flash {} bytes, static RAM {} bytes",
            path.display(),
            calls.len(),
            ms(max_step as f64),
            ms(mean_step),
            ms(max_call as f64),
            got.peak_stack,
            fw_size.flash,
            fw_size.static_ram,
        ));
        assert!(
            max_step <= MAX_STEP_CYCLES,
            "{}: a policy step takes {max_step} cycles = {:.2} ms, above the {} ms bar",
            path.display(),
            ms(max_step as f64),
            1000 * MAX_STEP_CYCLES / F_CPU,
        );
        assert!(max_step > 0);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn the_arduino_sketch_compiles_for_the_atmega328p() {
    if !tools() {
        return;
    }
    let shim = workspace_root().join("crates/ftnav-export-check/tests/arduino-shim");
    for (n, path) in shipped_policies().iter().enumerate() {
        let dir = scratch_dir(&format!("avr-sketch-{n}"));
        exported(path, Target::Arduino, &dir);
        // The sketch as C++ (as the Arduino IDE compiles it, with Arduino.h included first),
        // the policy as C.
        run(Command::new("avr-g++")
            .args([
                "-mmcu=atmega328p",
                "-Os",
                "-DF_CPU=16000000UL",
                "-std=gnu++11",
            ])
            .args([
                "-Wall",
                "-Wextra",
                "-Werror",
                "-x",
                "c++",
                "-include",
                "Arduino.h",
            ])
            .arg("-I")
            .arg(&shim)
            .arg("-I")
            .arg(&dir)
            .arg("-c")
            .arg(dir.join("ftnav_robot.ino"))
            .arg("-o")
            .arg(dir.join("sketch.o")))
        .unwrap_or_else(|e| panic!("{e}"));
        run(Command::new("avr-gcc")
            .args(avr_flags())
            .arg("-c")
            .arg(dir.join("ftnav_policy.c"))
            .arg("-o")
            .arg(dir.join("policy.o")))
        .unwrap_or_else(|e| panic!("{e}"));
        report(&format!(
            "arduino sketch {}: compiles for the ATmega328P",
            path.display()
        ));
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn the_emulated_atmega328p_detector_gives_the_simulators_xi_hat() {
    if !tools() {
        return;
    }
    let calls = detector_calls(1);
    assert!(
        calls.iter().any(|c| c.trusted != [true; 3]),
        "nothing flagged"
    );
    let path = workspace_root().join("policies/simple.json");
    let dir = scratch_dir("avr-detector");
    exported(&path, Target::C, &dir);
    let elf = build(&dir, &detector_firmware(&calls), "detector").unwrap_or_else(|e| panic!("{e}"));
    let got = simulate_detector(&elf, 600).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(got.len(), calls.len(), "every reading printed");
    for (k, ((bits, _), c)) in got.iter().zip(&calls).enumerate() {
        let want = c
            .trusted
            .iter()
            .enumerate()
            .map(|(i, &t)| u8::from(t) << i)
            .sum::<u8>();
        assert_eq!(
            *bits, want,
            "reading {k}: AVR ξ̂ bits against the simulator's"
        );
    }
    let max = got.iter().map(|g| g.1).max().unwrap();
    report(&format!(
        "avr detector: {} readings in simavr give the simulator's ξ̂; one update takes at most \
         {max} cycles = {:.3} ms at 16 MHz",
        calls.len(),
        1000.0 * max as f64 / F_CPU as f64
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_emulated_atmega328p_trim_sends_the_simulators_commands() {
    if !tools() {
        return;
    }
    let calls = trim_calls(3);
    let trimmed = calls.iter().filter(|c| c.sent != c.command).count();
    assert!(trimmed > 50, "{trimmed} moves trimmed");
    let path = workspace_root().join("policies/simple.json");
    let dir = scratch_dir("avr-trim");
    exported(&path, Target::C, &dir);
    let elf = build(&dir, &trim_firmware(&calls), "trim").unwrap_or_else(|e| panic!("{e}"));
    let got = simulate_trim(&elf, 600).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(got.len(), calls.len(), "every move printed");
    for (k, ((sent, _), c)) in got.iter().zip(&calls).enumerate() {
        assert_eq!(
            *sent, c.sent,
            "move {k}: AVR command sent against the simulator's"
        );
    }
    let max = got.iter().map(|g| g.1).max().unwrap();
    report(&format!(
        "avr trim: {} moves in simavr send the simulator's commands ({trimmed} trimmed); one \
         move's trim takes at most {max} cycles = {:.3} ms at 16 MHz",
        calls.len(),
        1000.0 * max as f64 / F_CPU as f64
    ));
    let _ = std::fs::remove_dir_all(&dir);
}
