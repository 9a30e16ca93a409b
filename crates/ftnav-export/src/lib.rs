//! # ftnav-export
//!
//! Puts a trained ftnav policy on a microcontroller: generates dependency-free C99 (one
//! header, one source) that computes exactly what the Rust policy computes, and an Arduino
//! sketch for the mBot's main board (Makeblock mCore, ATmega328P).
//!
//! | module | contents |
//! |---|---|
//! | [`c`] | the C target: `ftnav_policy.h` and `ftnav_policy.c` |
//! | [`arduino`] | the Arduino target: the C files plus the `ftnav_robot.ino` sketch |
//! | [`literal`] | C float literals and the weights' fingerprint |
//! | [`tanh`] | the table of quadratics that stands in for `tanhf` |
//!
//! Generation is deterministic: the same policy file gives byte-identical files.

pub mod arduino;
pub mod c;
pub mod literal;
pub mod policy;
pub mod tanh;

use ftnav_learn::policy::file::PolicyFile;
pub use policy::{ExportError, PolicySummary, MAX_EXPORTED_WEIGHT};
use std::fmt;
use std::path::Path;

/// What to generate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// `ftnav_policy.h` and `ftnav_policy.c`.
    C,
    /// The C files plus `ftnav_robot.ino`, a sketch for the mBot's mCore board.
    Arduino,
}

impl Target {
    /// The names accepted by [`Target::parse`].
    pub const NAMES: [&'static str; 2] = ["c", "arduino"];

    /// A target from its name (`c` or `arduino`).
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "c" => Some(Target::C),
            "arduino" => Some(Target::Arduino),
            _ => None,
        }
    }
}

impl fmt::Display for Target {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Target::C => "c",
            Target::Arduino => "arduino",
        })
    }
}

/// One generated file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GeneratedFile {
    /// File name (no folders).
    pub name: String,
    /// Its text.
    pub contents: String,
}

/// The files of `target` for a checked policy file; `path` names it in errors.
pub fn export(
    file: &PolicyFile,
    path: &str,
    target: Target,
) -> Result<Vec<GeneratedFile>, ExportError> {
    let p = PolicySummary::from_file(file, path)?;
    let mut files = vec![
        GeneratedFile {
            name: c::HEADER_NAME.into(),
            contents: c::header(&p),
        },
        GeneratedFile {
            name: c::SOURCE_NAME.into(),
            contents: c::source(&p),
        },
    ];
    if target == Target::Arduino {
        files.push(GeneratedFile {
            name: arduino::SKETCH_NAME.into(),
            contents: arduino::sketch(&p),
        });
    }
    Ok(files)
}

/// Reads and checks a policy file, then generates the files of `target`.
pub fn export_file(path: &Path, target: Target) -> Result<Vec<GeneratedFile>, ExportError> {
    let file = PolicyFile::load(path)?;
    export(&file, &path.display().to_string(), target)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftnav_learn::policy::file::Architecture;
    use ftnav_learn::policy::file::{POLICY_FORMAT, POLICY_FORMAT_VERSION};

    pub(crate) fn policy(arch: Architecture, config: serde_json::Value) -> PolicyFile {
        let n = arch.parameter_count();
        PolicyFile {
            format: POLICY_FORMAT.into(),
            format_version: POLICY_FORMAT_VERSION,
            ftnav_version: "test".into(),
            architecture: arch,
            parameter_count: n,
            weights: (0..n).map(|i| ((i as f64) * 0.37).sin()).collect(),
            seed: 7,
            generation: 3,
            score: 1.5,
            config,
        }
    }

    #[test]
    fn weights_beyond_the_float_range_are_refused_by_index() {
        for arch in [Architecture::Simple, Architecture::FaultTolerant] {
            let mut f = policy(arch, serde_json::json!({}));
            f.weights[5] = 1e308;
            let e = export(&f, "p.json", Target::C).unwrap_err();
            assert!(e.to_string().contains("weights[5]"), "{e}");
            f.weights[5] = -MAX_EXPORTED_WEIGHT;
            assert!(export(&f, "p.json", Target::C).is_ok());
        }
    }

    #[test]
    fn targets_parse_by_name() {
        assert_eq!(Target::parse("c"), Some(Target::C));
        assert_eq!(Target::parse("arduino"), Some(Target::Arduino));
        assert_eq!(Target::parse("rust"), None);
        for n in Target::NAMES {
            assert_eq!(Target::parse(n).unwrap().to_string(), n);
        }
    }

    #[test]
    fn export_is_deterministic_and_names_its_files() {
        for arch in [Architecture::Simple, Architecture::FaultTolerant] {
            let f = policy(arch, serde_json::Value::Null);
            let a = export(&f, "p.json", Target::Arduino).unwrap();
            let b = export(&f, "other/path.json", Target::Arduino).unwrap();
            assert_eq!(a, b);
            let names: Vec<&str> = a.iter().map(|g| g.name.as_str()).collect();
            assert_eq!(
                names,
                ["ftnav_policy.h", "ftnav_policy.c", "ftnav_robot.ino"]
            );
            assert_eq!(export(&f, "p.json", Target::C).unwrap().len(), 2);
        }
    }

    #[test]
    fn every_weight_appears_as_its_float_literal() {
        let f = policy(Architecture::Simple, serde_json::Value::Null);
        let src = &export(&f, "p.json", Target::C).unwrap()[1].contents;
        for w in &f.weights {
            assert!(src.contains(&literal::c_float(*w)), "{w}");
        }
    }

    #[test]
    fn the_range_comes_from_the_policy_config() {
        let cfg = serde_json::json!({"sim": {"sensors": {"max_range": 2.5}}});
        let f = policy(Architecture::Simple, cfg);
        let h = &export(&f, "p.json", Target::C).unwrap()[0].contents;
        assert!(h.contains("#define FTNAV_MAX_RANGE_M 2.5e0f"), "{h}");
        let bad = serde_json::json!({"sim": {"sensors": {"max_range": "far"}}});
        let e = export(&policy(Architecture::Simple, bad), "q.json", Target::C)
            .unwrap_err()
            .to_string();
        assert!(e.contains("q.json") && e.contains("max_range"), "{e}");
    }
}
