//! One episode's move log as compact binary columns.
//!
//! Layout: little-endian `i32`s, gzip-compressed, then base64 (the viewer inflates it with
//! the browser's own `DecompressionStream("gzip")`):
//!
//! 1. header: `MAGIC`, samples `S`, moves `M`, grid cells `C`;
//! 2. `S` each: x, y (millimetres) and unwrapped heading (0.1 mrad), delta-coded (the first
//!    value absolute);
//! 3. `M` each, one column after another: end sample (one past the move's last pose), left
//!    and right command, flags (bits 0–1 kind: 0 start, 1 perception, 2 policy step; bit 2
//!    collided; bits 3–5 the working mask ξ the policy saw, right, front, left; bits 6–8
//!    the true ξ, the same order), seconds moved
//!    (milliseconds), reward (thousandths), Σλ, the three readings and the three true
//!    ranges (millimetres);
//! 4. `C`: the move after which each reward-grid cell was first visited, −1 if never.
//!
//! Quantising to 1 mm and 0.1 mrad is far below what a screen shows; delta coding leaves
//! smooth motion as runs of near-equal small numbers, which deflate packs tightly.

use super::error::ReplayError;
use base64::Engine as _;
use flate2::read::GzDecoder;
use flate2::write::GzEncoder;
use flate2::Compression;
use ftnav_sim::record::{MoveKind, MoveLog};
use ftnav_sim::sensor::N_SENSORS;
use std::io::{Read, Write};

/// First word of an episode's data ("RPL1").
const MAGIC: i32 = 0x5250_4c31;
/// Metres per unit of position.
const POSITION_UNIT: f64 = 1e-3;
/// Radians per unit of heading.
const HEADING_UNIT: f64 = 1e-4;
/// Metres per unit of a range.
const RANGE_UNIT: f64 = 1e-3;
/// Columns per move.
const MOVE_COLUMNS: usize = 13;

fn q(v: f64, unit: f64) -> i32 {
    (v / unit).round() as i32
}

fn kind_code(k: MoveKind) -> i32 {
    match k {
        MoveKind::Start => 0,
        MoveKind::Perception => 1,
        MoveKind::PolicyStep => 2,
    }
}

/// The episode's columns, compressed and base64-encoded (see the module docs).
pub fn encode_episode(log: &MoveLog) -> String {
    let s = log.samples.len();
    let m = log.moves.len();
    let c = log.first_visit.len();
    let mut words: Vec<i32> = Vec::with_capacity(4 + 3 * s + MOVE_COLUMNS * m + c);
    words.extend([MAGIC, s as i32, m as i32, c as i32]);
    let (mut px, mut py) = (0, 0);
    for p in &log.samples {
        let (x, y) = (q(p.x, POSITION_UNIT), q(p.y, POSITION_UNIT));
        words.push(x - px);
        words.push(y - py);
        (px, py) = (x, y);
    }
    // Headings unwrapped, so the viewer can interpolate them without a jump at ±π.
    let mut theta = 0.0;
    let mut prev_q = 0;
    for (i, p) in log.samples.iter().enumerate() {
        theta = if i == 0 {
            p.theta
        } else {
            theta + ftnav_sim::geom::wrap_angle(p.theta - log.samples[i - 1].theta)
        };
        let t = q(theta, HEADING_UNIT);
        words.push(t - prev_q);
        prev_q = t;
    }
    type Column = fn(&ftnav_sim::record::MoveRecord) -> i32;
    let columns: [Column; MOVE_COLUMNS] = [
        |r| r.samples_end as i32,
        |r| r.command[0],
        |r| r.command[1],
        |r| {
            let mut f = kind_code(r.kind);
            if r.collided {
                f |= 1 << 2;
            }
            for (i, &w) in r.working.iter().enumerate() {
                if w {
                    f |= 1 << (3 + i);
                }
            }
            for (i, &w) in r.true_working.iter().enumerate() {
                if w {
                    f |= 1 << (6 + i);
                }
            }
            f
        },
        |r| q(r.seconds, 1e-3),
        |r| q(r.reward, 1e-3),
        |r| r.coverage_cells as i32,
        |r| q(r.readings[0], RANGE_UNIT),
        |r| q(r.readings[1], RANGE_UNIT),
        |r| q(r.readings[2], RANGE_UNIT),
        |r| q(r.true_ranges[0], RANGE_UNIT),
        |r| q(r.true_ranges[1], RANGE_UNIT),
        |r| q(r.true_ranges[2], RANGE_UNIT),
    ];
    for col in columns {
        words.extend(log.moves.iter().map(col));
    }
    words.extend(log.first_visit.iter().map(|v| v.map_or(-1, |i| i as i32)));
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let mut gz = GzEncoder::new(Vec::new(), Compression::default());
    gz.write_all(&bytes).expect("writing to memory");
    let packed = gz.finish().expect("writing to memory");
    base64::engine::general_purpose::STANDARD.encode(packed)
}

/// One decoded move.
#[derive(Clone, Debug, PartialEq)]
pub struct DecodedMove {
    /// 0 start, 1 perception, 2 policy step.
    pub kind: u8,
    /// Left and right command.
    pub command: [i32; 2],
    /// Ended in a collision.
    pub collided: bool,
    /// Working mask ξ the policy saw (right, front, left): the truth or the detector's ξ̂.
    pub working: [bool; N_SENSORS],
    /// The true ξ (right, front, left).
    pub true_working: [bool; N_SENSORS],
    /// Seconds moved.
    pub seconds: f64,
    /// Reward.
    pub reward: f64,
    /// Σλ after the move.
    pub coverage_cells: u32,
    /// Readings, metres.
    pub readings: [f64; N_SENSORS],
    /// True ranges, metres.
    pub true_ranges: [f64; N_SENSORS],
    /// Pose `[x, y, θ]` at the end of the move (θ unwrapped).
    pub pose: [f64; 3],
    /// One past the move's last sample.
    pub samples_end: usize,
}

/// A decoded episode (what the viewer sees).
#[derive(Clone, Debug, PartialEq)]
pub struct DecodedEpisode {
    /// Poses `[x, y, θ]`, θ unwrapped.
    pub samples: Vec<[f64; 3]>,
    /// The moves, the start first.
    pub moves: Vec<DecodedMove>,
    /// First visit of each reward-grid cell (move index), −1 if never.
    pub first_visit: Vec<i32>,
}

/// Decodes [`encode_episode`]'s text.
pub fn decode_episode(text: &str) -> Result<DecodedEpisode, ReplayError> {
    let bad = |m: &str| ReplayError::Episode(m.to_string());
    let packed = base64::engine::general_purpose::STANDARD
        .decode(text)
        .map_err(|e| bad(&format!("not base64: {e}")))?;
    let mut bytes = Vec::new();
    GzDecoder::new(&packed[..])
        .read_to_end(&mut bytes)
        .map_err(|e| bad(&format!("not gzip: {e}")))?;
    if bytes.len() % 4 != 0 {
        return Err(bad("length is not a whole number of words"));
    }
    let words: Vec<i32> = bytes
        .chunks_exact(4)
        .map(|c| i32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    if words.len() < 4 || words[0] != MAGIC {
        return Err(bad("no header"));
    }
    let [s, m, c] = [words[1], words[2], words[3]].map(|v| v.max(0) as usize);
    if words.len() != 4 + 3 * s + MOVE_COLUMNS * m + c {
        return Err(bad("length does not match the header"));
    }
    let body = &words[4..];
    let (xy, rest) = body.split_at(2 * s);
    let (th, rest) = rest.split_at(s);
    let (mv, cells) = rest.split_at(MOVE_COLUMNS * m);
    let mut samples = Vec::with_capacity(s);
    let (mut x, mut y, mut t) = (0i64, 0i64, 0i64);
    for i in 0..s {
        x += i64::from(xy[2 * i]);
        y += i64::from(xy[2 * i + 1]);
        t += i64::from(th[i]);
        samples.push([
            x as f64 * POSITION_UNIT,
            y as f64 * POSITION_UNIT,
            t as f64 * HEADING_UNIT,
        ]);
    }
    let col = |k: usize, i: usize| mv[k * m + i];
    let mut moves = Vec::with_capacity(m);
    for i in 0..m {
        let end = col(0, i).max(0) as usize;
        if end == 0 || end > s {
            return Err(bad("a move ends outside the samples"));
        }
        let flags = col(3, i);
        let range = |k| f64::from(col(k, i)) * RANGE_UNIT;
        moves.push(DecodedMove {
            kind: (flags & 3) as u8,
            command: [col(1, i), col(2, i)],
            collided: flags & 4 != 0,
            working: [0, 1, 2].map(|b| flags & (1 << (3 + b)) != 0),
            true_working: [0, 1, 2].map(|b| flags & (1 << (6 + b)) != 0),
            seconds: f64::from(col(4, i)) * 1e-3,
            reward: f64::from(col(5, i)) * 1e-3,
            coverage_cells: col(6, i).max(0) as u32,
            readings: [range(7), range(8), range(9)],
            true_ranges: [range(10), range(11), range(12)],
            pose: samples[end - 1],
            samples_end: end,
        });
    }
    Ok(DecodedEpisode {
        samples,
        moves,
        first_visit: cells.to_vec(),
    })
}
