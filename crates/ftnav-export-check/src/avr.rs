//! AVR firmware around the generated C: a size probe (the policy alone, as a sketch would
//! link it) and a test firmware that runs recorded observations from flash, prints every
//! command over the UART and counts the CPU cycles of every call with Timer1.
//!
//! UART protocol (USART0, 8N1, 115200 baud with U2X at 16 MHz), one line per call:
//! `R <call> <left> <right> <hold_ms> <kind> <margin as 8 hex digits of its IEEE bits>
//! <cycles>`, then `S <peak stack bytes>` and `E` at the end. simavr echoes the UART on
//! stderr (coloured, with each newline shown as `.`); [`parse_uart`] reads it back.

use crate::compile::{run, STRICT};
use crate::ffi::{CCommand, CObservation};
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The clock of the mCore's ATmega328P, Hz.
pub const F_CPU: u64 = 16_000_000;

/// Compiler flags of every AVR build: the target, size optimisation, strict C99.
pub fn avr_flags() -> Vec<&'static str> {
    let mut f = vec!["-mmcu=atmega328p", "-Os", "-DF_CPU=16000000UL"];
    f.extend(STRICT);
    f
}

/// One call of the test firmware: the observation, and whether to reset before it.
#[derive(Clone, Copy, Debug)]
pub struct FirmwareCall {
    /// Reset the policy before this call (the first call of an episode).
    pub reset: bool,
    /// The observation.
    pub obs: CObservation,
}

fn lit(v: f32) -> String {
    format!("{v:e}f")
}

/// The size probe: the policy, the online fault detector and the wheel trim with static
/// states and a loop that feeds them volatile inputs, so that nothing is optimised away.
/// Its flash and static RAM are what they cost a sketch (with the float, 64-bit and libm
/// routines they pull in).
pub const SIZE_PROBE: &str = r#"#include "ftnav_policy.h"

static ftnav_state state;
static ftnav_detector detector;
static ftnav_trim trim;

int main(void)
{
    volatile float in = 1.0f;
    volatile int16_t sink;
    ftnav_observation obs;
    ftnav_command cmd;
    ftnav_snapshot snap;
    int16_t sent[2] = {0, 0}, enc[2];
    ftnav_reset(&state);
    ftnav_detector_reset(&detector);
    ftnav_trim_reset(&trim);
    for (;;) {
        uint8_t i;
        uint32_t mm[3];
        for (i = 0; i < 3; ++i) {
            obs.ranges_m[i] = in;
            mm[i] = ftnav_to_mm(in);
            snap.readings_mm[i] = mm[i];
        }
        snap.heading_mrad = ftnav_to_mrad(in);
        ftnav_detector_update(&detector, mm, sent[0], sent[1], 1000, obs.working);
        ftnav_detector_cross_check(&detector, &snap, &snap, &snap, obs.working);
        obs.encoders[0] = in;
        obs.encoders[1] = in;
        obs.compass = in;
        enc[0] = (int16_t)in;
        enc[1] = (int16_t)in;
        ftnav_trim_learn(&trim, sent, enc);
        ftnav_step(&state, &obs, &cmd);
        ftnav_trim_command(&trim, cmd.left, cmd.right, sent);
        sink = cmd.left + cmd.right;
    }
    (void)sink;
    return 0;
}
"#;

/// The includes of both test firmwares.
const FIRMWARE_INCLUDES: &str = r#"#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/pgmspace.h>
#include <avr/sleep.h>
#include <stdlib.h>
#include <string.h>

#include "ftnav_policy.h"

"#;

/// Every test firmware after its records' table: Timer1's cycle count, the UART, start and
/// end.
const FIRMWARE_RUNTIME: &str = r#"};

static volatile uint16_t overflows;

ISR(TIMER1_OVF_vect) { ++overflows; }

/* Cycles since the timer started (Timer1 at clk/1 plus its overflows). */
static uint32_t cycles(void)
{
    uint8_t sreg = SREG;
    uint16_t t, o;
    cli();
    t = TCNT1;
    o = overflows;
    if ((TIFR1 & _BV(TOV1)) && t < 0x8000u) ++o;
    SREG = sreg;
    return ((uint32_t)o << 16) | t;
}

static void put(char c)
{
    while (!(UCSR0A & _BV(UDRE0))) {
    }
    UDR0 = c;
}

static void put_str(const char *p)
{
    while (*p) put(*p++);
}

static void put_num(long v)
{
    char buf[12];
    ltoa(v, buf, 10);
    put(' ');
    put_str(buf);
}

/* Starts the UART (double speed, UBRR 16: 115,200 baud at 16 MHz) and Timer1 at clk/1;
   returns the cycles a cycles() call costs, to take off every measurement. */
static uint32_t start_runtime(void)
{
    uint32_t t0;
    UCSR0A = _BV(U2X0);
    UBRR0 = 16;
    UCSR0B = _BV(TXEN0);
    TCCR1A = 0;
    TCCR1B = _BV(CS10);
    TIMSK1 = _BV(TOIE1);
    sei();
    t0 = cycles();
    return cycles() - t0;
}

/* Prints the end mark, waits for the UART to drain and sleeps with interrupts off, which
   ends the simulation. */
static void finish(void)
{
    put_str("E\n");
    while (!(UCSR0A & _BV(TXC0))) {
    }
    cli();
    sleep_enable();
    sleep_cpu();
}
"#;

/// The policy firmware's record type, up to its table.
const FIRMWARE_HEAD: &str = r#"typedef struct {
    float ranges_m[3];
    float encoders[2];
    float compass;
    uint8_t working;
    uint8_t reset;
} record;

static const record RECORDS[] PROGMEM = {
"#;

/// The policy firmware after the runtime: `main`, which steps the policy over every
/// record and prints its command and cycle count.
const FIRMWARE_TAIL: &str = r#"
extern char __heap_start;

static void put_hex32(uint32_t v)
{
    static const char digits[] = "0123456789abcdef";
    int8_t i;
    put(' ');
    for (i = 7; i >= 0; --i) put(digits[(v >> (4 * i)) & 0xf]);
}

int main(void)
{
    static ftnav_state state;
    static ftnav_detector detector;
    static ftnav_trim trim;
    volatile uint8_t trusted_sink;
    int16_t sent[2] = {0, 0};
    int16_t held_left = 0, held_right = 0;
    uint32_t held_ms = 0;
    uint16_t i;
    uint32_t overhead;
    char *p;
    /* Paint the free RAM below the stack to find the stack's peak afterwards. */
    for (p = &__heap_start; p < (char *)SP - 64; ++p) *p = (char)0xa5;
    overhead = start_runtime();
    for (i = 0; i < sizeof RECORDS / sizeof RECORDS[0]; ++i) {
        record r;
        ftnav_observation obs;
        ftnav_command cmd;
        uint32_t start, spent, bits;
        uint8_t k;
        memcpy_P(&r, &RECORDS[i], sizeof r);
        for (k = 0; k < 3; ++k) {
            obs.ranges_m[k] = r.ranges_m[k];
            obs.working[k] = (r.working >> k) & 1;
        }
        obs.encoders[0] = r.encoders[0];
        obs.encoders[1] = r.encoders[1];
        obs.compass = r.compass;
        start = cycles();
        if (r.reset) {
            ftnav_reset(&state);
            ftnav_detector_reset(&detector);
            ftnav_trim_reset(&trim);
            sent[0] = sent[1] = 0;
            held_left = held_right = 0;
            held_ms = 0;
        } else {
            /* The trim learns from the move just made, as on the robot. */
            int16_t enc[2];
            enc[0] = (int16_t)obs.encoders[0];
            enc[1] = (int16_t)obs.encoders[1];
            ftnav_trim_learn(&trim, sent, enc);
        }
        {
            /* The detector runs on every reading, as on the robot (its xi-hat is not fed
               to the policy here: the recorded observations carry their own xi). */
            uint32_t mm[3];
            uint8_t trusted[3];
            for (k = 0; k < 3; ++k) mm[k] = ftnav_to_mm(obs.ranges_m[k]);
            ftnav_detector_update(&detector, mm, held_left, held_right, held_ms, trusted);
            trusted_sink = (uint8_t)(trusted[0] | (trusted[1] << 1) | (trusted[2] << 2));
        }
        ftnav_step(&state, &obs, &cmd);
        ftnav_trim_command(&trim, cmd.left, cmd.right, sent);
        spent = cycles() - start - overhead;
        held_left = sent[0];
        held_right = sent[1];
        held_ms = cmd.hold_ms;
        memcpy(&bits, &cmd.margin, sizeof bits);
        put('R');
        put_num(i);
        put_num(cmd.left);
        put_num(cmd.right);
        put_num(cmd.hold_ms);
        put_num(cmd.kind);
        put_hex32(bits);
        put_num((long)spent);
        put('\n');
    }
    for (p = &__heap_start; p < (char *)RAMEND && *p == (char)0xa5; ++p) {
    }
    (void)trusted_sink;
    put('S');
    put_num((long)((char *)RAMEND - p + 1));
    put('\n');
    finish();
    return 0;
}
"#;

/// The test firmware's main file for `calls`.
pub fn test_firmware(calls: &[FirmwareCall]) -> String {
    let mut s = format!("{FIRMWARE_INCLUDES}{FIRMWARE_HEAD}");
    for c in calls {
        let o = &c.obs;
        let working = o.working[0] | (o.working[1] << 1) | (o.working[2] << 2);
        let _ = writeln!(
            s,
            "    {{{{{}, {}, {}}}, {{{}, {}}}, {}, {working}, {}}},",
            lit(o.ranges_m[0]),
            lit(o.ranges_m[1]),
            lit(o.ranges_m[2]),
            lit(o.encoders[0]),
            lit(o.encoders[1]),
            lit(o.compass),
            u8::from(c.reset),
        );
    }
    s.push_str(FIRMWARE_RUNTIME);
    s.push_str(FIRMWARE_TAIL);
    s
}

/// The detector firmware: recorded detector inputs in flash; for each it prints
/// `D <index> <ξ̂ bits: right 1, front 2, left 4> <cycles>` (the update, and a self-test's
/// cross-check after it), then `E`.
pub fn detector_firmware(calls: &[crate::record::DetectorCall]) -> String {
    let mut s = String::from(FIRMWARE_INCLUDES);
    s.push_str(
        "typedef struct {\n    uint32_t mm[3];\n    uint32_t held_ms;\n    int16_t left;\n\
         \x20   int16_t right;\n    int16_t heading;\n    uint8_t reset;\n    uint8_t cross;\n\
         } record;\n\n\
         static const record RECORDS[] PROGMEM = {\n",
    );
    for c in calls {
        let _ = writeln!(
            s,
            "    {{{{{}UL, {}UL, {}UL}}, {}UL, {}, {}, {}, {}, {}}},",
            c.readings_mm[0],
            c.readings_mm[1],
            c.readings_mm[2],
            c.held_ms,
            c.command[0],
            c.command[1],
            c.heading_mrad,
            u8::from(c.reset),
            u8::from(c.cross_check)
        );
    }
    s.push_str(FIRMWARE_RUNTIME);
    s.push_str(DETECTOR_FIRMWARE_TAIL);
    s
}

/// The detector firmware after the runtime: `main`.
const DETECTOR_FIRMWARE_TAIL: &str = r#"
int main(void)
{
    static ftnav_detector detector;
    static ftnav_snapshot snaps[3];
    uint16_t i;
    uint32_t overhead;
    overhead = start_runtime();
    ftnav_detector_reset(&detector);
    for (i = 0; i < sizeof RECORDS / sizeof RECORDS[0]; ++i) {
        record r;
        uint8_t trusted[3];
        uint32_t start, spent;
        memcpy_P(&r, &RECORDS[i], sizeof r);
        if (r.reset) ftnav_detector_reset(&detector);
        snaps[0] = snaps[1];
        snaps[1] = snaps[2];
        memcpy(snaps[2].readings_mm, r.mm, sizeof r.mm);
        snaps[2].heading_mrad = r.heading;
        start = cycles();
        ftnav_detector_update(&detector, r.mm, r.left, r.right, r.held_ms, trusted);
        if (r.cross) ftnav_detector_cross_check(&detector, &snaps[0], &snaps[1], &snaps[2], trusted);
        spent = cycles() - start - overhead;
        put('D');
        put_num(i);
        put_num(trusted[0] | (trusted[1] << 1) | (trusted[2] << 2));
        put_num((long)spent);
        put('\n');
    }
    finish();
    return 0;
}
"#;

/// The wheel-trim firmware: recorded trim inputs in flash; for each it prints
/// `T <index> <sent left> <sent right> <cycles>` (the command and the learning from its
/// move), then `E`.
pub fn trim_firmware(calls: &[crate::record::TrimCall]) -> String {
    let mut s = String::from(FIRMWARE_INCLUDES);
    s.push_str(
        "typedef struct {\n    int16_t command[2];\n    int16_t encoders[2];\n\
         \x20   uint8_t reset;\n} record;\n\n\
         static const record RECORDS[] PROGMEM = {\n",
    );
    for c in calls {
        let _ = writeln!(
            s,
            "    {{{{{}, {}}}, {{{}, {}}}, {}}},",
            c.command[0],
            c.command[1],
            c.encoders[0],
            c.encoders[1],
            u8::from(c.reset)
        );
    }
    s.push_str(FIRMWARE_RUNTIME);
    s.push_str(TRIM_FIRMWARE_TAIL);
    s
}

/// The wheel-trim firmware after the runtime: `main`.
const TRIM_FIRMWARE_TAIL: &str = r#"
int main(void)
{
    static ftnav_trim trim;
    uint16_t i;
    uint32_t overhead;
    overhead = start_runtime();
    ftnav_trim_reset(&trim);
    for (i = 0; i < sizeof RECORDS / sizeof RECORDS[0]; ++i) {
        record r;
        int16_t sent[2];
        uint32_t start, spent;
        memcpy_P(&r, &RECORDS[i], sizeof r);
        if (r.reset) ftnav_trim_reset(&trim);
        start = cycles();
        ftnav_trim_command(&trim, r.command[0], r.command[1], sent);
        ftnav_trim_learn(&trim, sent, r.encoders);
        spent = cycles() - start - overhead;
        put('T');
        put_num(i);
        put_num(sent[0]);
        put_num(sent[1]);
        put_num((long)spent);
        put('\n');
    }
    finish();
    return 0;
}
"#;

/// Runs the wheel-trim firmware in simavr; returns the command sent and the cycles of
/// every move.
pub fn simulate_trim(elf: &Path, timeout_s: u32) -> Result<Vec<([i32; 2], u64)>, String> {
    Ok(tagged_rows(elf, timeout_s, "T", 5)?
        .iter()
        .map(|f| ([f[2] as i32, f[3] as i32], f[4] as u64))
        .collect())
}

/// Runs the detector firmware in simavr; returns ξ̂ bits and cycles of every update.
pub fn simulate_detector(elf: &Path, timeout_s: u32) -> Result<Vec<(u8, u64)>, String> {
    tagged_rows(elf, timeout_s, "D", 4)?
        .iter()
        .map(|f| {
            let bits = u8::try_from(f[2]).map_err(|_| format!("bad ξ̂ bits {}", f[2]))?;
            Ok((bits, f[3] as u64))
        })
        .collect()
}

/// Runs a firmware in simavr and returns the numbers of its lines `TAG n1 n2 …` of `fields`
/// fields (the tag's place a 0), once it has printed its end mark `E`.
fn tagged_rows(
    elf: &Path,
    timeout_s: u32,
    tag: &str,
    fields: usize,
) -> Result<Vec<Vec<i64>>, String> {
    let (text, code) = run_simavr(elf, timeout_s)?;
    let mut rows = Vec::new();
    let mut complete = false;
    for line in strip_ansi(&text).lines() {
        let f: Vec<&str> = line
            .trim()
            .trim_end_matches('.')
            .split_whitespace()
            .collect();
        match f.first() {
            Some(&t) if t == tag && f.len() == fields => {
                let mut row = vec![0];
                for v in &f[1..] {
                    row.push(v.parse().map_err(|_| format!("bad line {line}"))?);
                }
                rows.push(row);
            }
            Some(&"E") => complete = true,
            _ => {}
        }
    }
    if complete {
        Ok(rows)
    } else {
        Err(incomplete(&text, code))
    }
}

/// simavr's UART echo without its ANSI colour sequences.
fn strip_ansi(text: &str) -> String {
    let mut clean = String::with_capacity(text.len());
    let mut chars = text.chars();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            for d in chars.by_ref() {
                if d == 'm' {
                    break;
                }
            }
        } else {
            clean.push(c);
        }
    }
    clean
}

/// Flash and static RAM of an AVR executable, from `avr-size` (Berkeley format): flash =
/// text + data, static RAM = data + bss.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Size {
    /// Bytes of program memory.
    pub flash: u64,
    /// Bytes of RAM taken before `main` runs.
    pub static_ram: u64,
}

/// Runs `avr-size` on an executable.
pub fn size(elf: &Path) -> Result<Size, String> {
    let out = run(Command::new("avr-size").arg(elf))?;
    let line = out
        .lines()
        .nth(1)
        .ok_or_else(|| format!("unexpected avr-size output: {out}"))?;
    let v: Vec<u64> = line
        .split_whitespace()
        .take(3)
        .map(|x| {
            x.parse()
                .map_err(|_| format!("unexpected avr-size output: {out}"))
        })
        .collect::<Result<_, _>>()?;
    Ok(Size {
        flash: v[0] + v[1],
        static_ram: v[1] + v[2],
    })
}

/// Builds `main` (a C file in `dir`) with the generated policy into `dir/<name>.elf`.
pub fn build(dir: &Path, main: &str, name: &str) -> Result<PathBuf, String> {
    let main_c = dir.join(format!("{name}.c"));
    std::fs::write(&main_c, main).map_err(|e| e.to_string())?;
    let elf = dir.join(format!("{name}.elf"));
    run(Command::new("avr-gcc")
        .args(avr_flags())
        .arg("-o")
        .arg(&elf)
        .arg(&main_c)
        .arg(dir.join("ftnav_policy.c"))
        .arg("-lm"))?;
    Ok(elf)
}

/// What the test firmware printed.
#[derive(Clone, Debug, Default)]
pub struct FirmwareRun {
    /// The command of every call, and its cycles.
    pub calls: Vec<(CCommand, u64)>,
    /// Peak stack use, bytes.
    pub peak_stack: u64,
}

/// Runs an executable in simavr (ATmega328P at 16 MHz), at most `timeout_s` seconds.
pub fn simulate(elf: &Path, timeout_s: u32) -> Result<FirmwareRun, String> {
    let (text, code) = run_simavr(elf, timeout_s)?;
    parse_uart(&text).ok_or_else(|| incomplete(&text, code))
}

/// Runs an executable in simavr; returns what it printed (stderr, then stdout) and its
/// exit code.
fn run_simavr(elf: &Path, timeout_s: u32) -> Result<(String, Option<i32>), String> {
    let out = Command::new("timeout")
        .arg(timeout_s.to_string())
        .args(["simavr", "-m", "atmega328p", "-f", "16000000"])
        .arg(elf)
        .output()
        .map_err(|e| format!("simavr: {e}"))?;
    let text =
        String::from_utf8_lossy(&out.stderr).into_owned() + &String::from_utf8_lossy(&out.stdout);
    Ok((text, out.status.code()))
}

/// The error of a run that did not reach its end line.
fn incomplete(text: &str, code: Option<i32>) -> String {
    format!(
        "simavr (exit {code:?}) did not print a complete run:\n{}",
        text.chars().take(2000).collect::<String>()
    )
}

/// Reads simavr's echo of the UART; `None` unless the run reached its end line.
pub fn parse_uart(text: &str) -> Option<FirmwareRun> {
    let clean = strip_ansi(text);
    let mut run = FirmwareRun::default();
    let mut complete = false;
    for line in clean.lines() {
        let line = line.trim().trim_end_matches('.');
        let f: Vec<&str> = line.split_whitespace().collect();
        match f.first() {
            Some(&"R") if f.len() == 8 => {
                let n = |i: usize| f[i].parse::<i64>().ok();
                let margin = f32::from_bits(u32::from_str_radix(f[6], 16).ok()?);
                let cmd = CCommand {
                    left: n(2)? as i16,
                    right: n(3)? as i16,
                    hold_ms: n(4)? as u16,
                    kind: n(5)? as u8,
                    margin,
                };
                run.calls.push((cmd, n(7)? as u64));
            }
            Some(&"S") if f.len() == 2 => run.peak_stack = f[1].parse().ok()?,
            Some(&"E") => complete = true,
            _ => {}
        }
    }
    complete.then_some(run)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uart_echo_is_parsed() {
        let text = "Loaded 1 .text\n\u{1b}[32mR 0 -3 20 4000 0 3f800000 1234.\n\u{1b}[0m\
                    \u{1b}[32mS 310.\n\u{1b}[0m\u{1b}[32mE.\n\u{1b}[0m";
        let r = parse_uart(text).unwrap();
        assert_eq!(r.calls.len(), 1);
        assert_eq!(r.calls[0].0.left, -3);
        assert_eq!(r.calls[0].0.margin, 1.0);
        assert_eq!(r.calls[0].1, 1234);
        assert_eq!(r.peak_stack, 310);
        assert!(parse_uart("R 0 1 2 3 4 0 5.\n").is_none());
    }
}
