//! The `ftnav reproduce` report: its data (`results.json`), its figures and `report.html`.
//!
//! | file | what it holds |
//! |---|---|
//! | `mod.rs` | [`write_report`]; the data ([`ReproduceData`]) is re-exported from [`crate::reproduction`] |
//! | `common.rs` | what the sections share: [`ReportError`], percentages, results tables, figures of entries |
//! | `glance.rs` | the first screen: verdicts, the generated summary, replay links, survival against coverage |
//! | [`summary`] | what the study found in words made from its numbers |
//! | `sections.rs` | one function per section of `report.html` |

mod common;
mod faults;
mod glance;
mod sections;
pub mod summary;

pub use crate::reproduction::{
    NoiseLevel, PolicySource, PresetInfo, ReproduceData, Settings, TrainingRun,
};
pub use common::ReportError;

use crate::experiment::study::Study;
use crate::html::HtmlReport;
use crate::reproduction::Reproduction;
use std::path::Path;

/// Writes the figures into `out/figures` and `out/report.html`: one section per part of
/// the study, each drawn from `study` and the measurements of `run`.
pub fn write_report(study: &Study, run: &Reproduction, out: &Path) -> Result<(), ReportError> {
    let dir = out.join("figures");
    std::fs::create_dir_all(&dir).map_err(|e| ReportError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let mut report = HtmlReport::new("ftnav: fault-tolerant navigation — reproduction report");
    glance::first_screen(&mut report, &dir, run)?;
    sections::introduction(&mut report, &run.data);
    sections::presets(&mut report, &run.data);
    sections::claims(&mut report, &run.data)?;
    sections::evaluation(&mut report, &dir, &run.data)?;
    sections::per_policy(&mut report, &dir, run)?;
    sections::comparisons(&mut report, &dir, study, run)?;
    sections::training(&mut report, &dir, study, &run.data)?;
    sections::transfer(&mut report, &dir, study, run)?;
    faults::told_and_detected(&mut report, run)?;
    sections::robustness(&mut report, &dir, study, &run.data)?;
    faults::realistic(&mut report, &dir, run)?;
    crate::replay::add_report_section(
        &mut report,
        &crate::replay::ReplayData::from_reproduction(run),
    );
    sections::provenance(&mut report, &run.data);
    report.write(&out.join("report.html"))?;
    Ok(())
}
