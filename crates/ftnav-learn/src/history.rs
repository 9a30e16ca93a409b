//! `training.csv`: one row per generation ([`GenerationRecord`]), written and read with
//! the `csv` crate through serde, so the columns are the record's fields by name.
//!
//! Scores are written as Rust prints an `f64` (the shortest text that reads back to the
//! same number) and the seconds to 0.1 ms, as `ftnav train` always has.

use crate::train::{GenerationRecord, Phase};
use serde::{Deserialize, Serialize, Serializer};
use thiserror::Error;

/// A `training.csv` that cannot be read.
#[derive(Debug, Error)]
#[error("{path}: {message}")]
pub struct HistoryError {
    /// The file (as shown to the user).
    pub path: String,
    /// What is wrong, with the line.
    pub message: String,
}

fn shortest<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(x)
}

fn tenth_of_ms<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(&format_args!("{x:.4}"))
}

/// A row as written.
#[derive(Serialize)]
struct Row<'a> {
    generation: u64,
    phase: &'a Phase,
    #[serde(serialize_with = "shortest")]
    best: f64,
    #[serde(serialize_with = "shortest")]
    mean: f64,
    #[serde(serialize_with = "shortest")]
    median: f64,
    #[serde(serialize_with = "shortest")]
    worst: f64,
    #[serde(serialize_with = "shortest")]
    sigma: f64,
    #[serde(serialize_with = "tenth_of_ms")]
    seconds: f64,
}

/// A row as read.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ReadRow {
    generation: u64,
    phase: Phase,
    best: f64,
    mean: f64,
    median: f64,
    worst: f64,
    sigma: f64,
    seconds: f64,
}

/// `training.csv` text: a header and one row per record.
pub fn write_training_csv(records: &[GenerationRecord]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in records {
        w.serialize(Row {
            generation: r.generation,
            phase: &r.phase,
            best: r.best,
            mean: r.mean,
            median: r.median,
            worst: r.worst,
            sigma: r.sigma,
            seconds: r.seconds,
        })
        .expect("records serialize into memory");
    }
    if records.is_empty() {
        w.write_record([
            "generation",
            "phase",
            "best",
            "mean",
            "median",
            "worst",
            "sigma",
            "seconds",
        ])
        .expect("the header writes into memory");
    }
    let bytes = w.into_inner().expect("an in-memory writer flushes");
    String::from_utf8(bytes).expect("the rows are UTF-8")
}

/// Reads `training.csv` text; `path` names it in errors, which also give the line.
pub fn read_training_csv(text: &str, path: &str) -> Result<Vec<GenerationRecord>, HistoryError> {
    if text.trim().is_empty() {
        return Ok(Vec::new());
    }
    let mut r = csv::Reader::from_reader(text.as_bytes());
    r.deserialize::<ReadRow>()
        .map(|row| {
            let row = row.map_err(|e| HistoryError {
                path: path.to_string(),
                message: match e.position() {
                    Some(p) => format!("line {}: {e}", p.line()),
                    None => e.to_string(),
                },
            })?;
            Ok(GenerationRecord {
                generation: row.generation,
                phase: row.phase,
                best: row.best,
                mean: row.mean,
                median: row.median,
                worst: row.worst,
                sigma: row.sigma,
                seconds: row.seconds,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(generation: u64, phase: Phase, best: f64) -> GenerationRecord {
        GenerationRecord {
            generation,
            phase,
            best,
            mean: -40.9453125,
            median: 0.1 + 0.2,
            worst: -182.0,
            sigma: 0.0994660727175008,
            seconds: 0.02204,
        }
    }

    #[test]
    fn the_written_form_is_unchanged_and_reads_back() {
        let rs = [
            record(1, Phase::Main, 4.6875),
            record(2, Phase::FineTune, 1e-7),
        ];
        let text = write_training_csv(&rs);
        assert_eq!(
            text,
            "generation,phase,best,mean,median,worst,sigma,seconds\n\
             1,main,4.6875,-40.9453125,0.30000000000000004,-182,0.0994660727175008,0.0220\n\
             2,fine-tune,0.0000001,-40.9453125,0.30000000000000004,-182,0.0994660727175008,0.0220\n"
        );
        let back = read_training_csv(&text, "training.csv").unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!(back[0].best, 4.6875);
        assert_eq!(back[1].best.to_bits(), 1e-7f64.to_bits());
        assert_eq!(back[1].phase, Phase::FineTune);
        assert_eq!(back[0].median.to_bits(), (0.1f64 + 0.2).to_bits());
        assert_eq!(
            write_training_csv(&[]),
            "generation,phase,best,mean,median,worst,sigma,seconds\n"
        );
        assert!(read_training_csv("", "x").unwrap().is_empty());
    }

    #[test]
    fn bad_rows_fail_with_the_file_and_line() {
        let text = "generation,phase,best,mean,median,worst,sigma,seconds\n\
                    1,main,1,2,3,4,0.1,0.5\n\
                    2,mian,1,2,3,4,0.1,0.5\n";
        let e = read_training_csv(text, "policies/x.training.csv")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("policies/x.training.csv: line 3"), "{e}");
        let short = "generation,phase,best\n1,main,1\n";
        assert!(read_training_csv(short, "t.csv").is_err());
    }

    #[test]
    fn the_shipped_histories_read() {
        for name in [
            "simple",
            "fault-tolerant",
            "paper-simple",
            "paper-fault-tolerant",
        ] {
            let path = format!(
                "{}/../../policies/{name}.training.csv",
                env!("CARGO_MANIFEST_DIR")
            );
            let text = std::fs::read_to_string(&path).unwrap();
            let rs = read_training_csv(&text, &path).unwrap();
            assert_eq!(rs.len(), text.lines().count() - 1, "{name}");
            assert!(rs
                .windows(2)
                .all(|w| w[1].generation == w[0].generation + 1));
            // Written again, the file is the same text.
            assert_eq!(write_training_csv(&rs), text, "{name}");
        }
    }
}
