//! Training curves: the best and the mean candidate score of each CMA-ES generation.
//!
//! Several runs (e.g. the simple and the fault-tolerant network) get one panel each, side
//! by side, since their returns live on different scales. The generations of the
//! fine-tuning phase are shaded grey and labelled; records of the `Done` phase are left
//! out.

use super::common::{
    check_non_empty, draw_legend, render, series_colour, tick, DrawResult, Figure, FigureError,
    Plot, FONT, LABEL_PX, TICK_PX, TITLE_PX,
};
use ftnav_learn::train::{GenerationRecord, Phase};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One training run to draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrainingRun<'a> {
    /// Heading of its panel (e.g. "simple network").
    pub label: &'a str,
    /// Its generations, in order (`training.csv`).
    pub history: &'a [GenerationRecord],
}

/// Most runs in one figure.
pub const MAX_RUNS: usize = 3;

struct Panel {
    label: String,
    best: Vec<(f64, f64)>,
    mean: Vec<(f64, f64)>,
    fine_tune: Option<(f64, f64)>,
    x: (f64, f64),
    y: (f64, f64),
}

struct TrainingPlot {
    title: String,
    panels: Vec<Panel>,
}

/// Training curves of up to [`MAX_RUNS`] runs, one panel each.
pub fn training_curves(
    dir: &Path,
    stem: &str,
    title: &str,
    runs: &[TrainingRun<'_>],
) -> Result<Figure, FigureError> {
    check_non_empty("training runs", runs)?;
    if runs.len() > MAX_RUNS {
        return Err(FigureError::Invalid {
            what: "training runs",
            message: format!("at most {MAX_RUNS} per figure, got {}", runs.len()),
        });
    }
    let panels = runs.iter().map(panel).collect::<Result<_, _>>()?;
    render(
        dir,
        stem,
        &TrainingPlot {
            title: title.to_owned(),
            panels,
        },
    )
}

fn panel(run: &TrainingRun<'_>) -> Result<Panel, FigureError> {
    let records: Vec<&GenerationRecord> = run
        .history
        .iter()
        .filter(|r| r.phase != Phase::Done)
        .collect();
    check_non_empty("training history", &records)?;
    let finite = records
        .iter()
        .all(|r| r.best.is_finite() && r.mean.is_finite());
    if !finite {
        return Err(FigureError::NonFinite {
            what: "training history",
        });
    }
    let g = |r: &GenerationRecord| r.generation as f64;
    let best: Vec<(f64, f64)> = records.iter().map(|r| (g(r), r.best)).collect();
    let mean: Vec<(f64, f64)> = records.iter().map(|r| (g(r), r.mean)).collect();
    let fine: Vec<f64> = records
        .iter()
        .filter(|r| r.phase == Phase::FineTune)
        .map(|r| g(r))
        .collect();
    let span = |v: &mut dyn Iterator<Item = f64>| {
        v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        })
    };
    let (x0, x1) = span(&mut records.iter().map(|r| g(r)));
    let (y0, y1) = span(&mut best.iter().chain(&mean).map(|p| p.1));
    let pad = if y1 > y0 { 0.06 * (y1 - y0) } else { 1.0 };
    let fine_tune = match (fine.first(), fine.last()) {
        (Some(&a), Some(&b)) => Some((a - 0.5, b + 0.5)),
        _ => None,
    };
    Ok(Panel {
        label: run.label.to_owned(),
        best,
        mean,
        fine_tune,
        x: (x0 - 0.5, x1 + 0.5),
        y: (y0 - pad, y1 + 3.0 * pad),
    })
}

impl Plot for TrainingPlot {
    fn size(&self) -> (u32, u32) {
        match self.panels.len() {
            1 => (900, 520),
            n => (600 * n as u32, 500),
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let area = root.titled(&self.title, (FONT, TITLE_PX))?;
        let cells = area.split_evenly((1, self.panels.len()));
        for (p, cell) in self.panels.iter().zip(&cells) {
            draw_panel(p, cell)?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(p: &Panel, area: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .caption(&p.label, (FONT, LABEL_PX))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(p.x.0..p.x.1, p.y.0..p.y.1)?;
    chart
        .configure_mesh()
        .max_light_lines(0)
        .x_label_formatter(&|x| tick(x.round()))
        .y_label_formatter(&|y| tick(*y))
        .x_desc("generation")
        .y_desc("return (mean over a candidate's episodes)")
        .label_style((FONT, TICK_PX))
        .axis_desc_style((FONT, TICK_PX + 1))
        .draw()?;
    if let Some((a, b)) = p.fine_tune {
        let shade = RGBColor(0, 0, 0).mix(0.08).filled();
        chart.draw_series(std::iter::once(Rectangle::new(
            [(a, p.y.0), (b, p.y.1)],
            shade,
        )))?;
        let style =
            TextStyle::from((FONT, TICK_PX).into_font()).pos(Pos::new(HPos::Left, VPos::Top));
        let label = Text::new("fine-tuning", (4, 4), style);
        chart.draw_series(std::iter::once(EmptyElement::at((a, p.y.1)) + label))?;
    }
    for (i, (points, label)) in [(&p.best, "best candidate"), (&p.mean, "population mean")]
        .into_iter()
        .enumerate()
    {
        let colour = series_colour(i);
        chart
            .draw_series(LineSeries::new(
                points.iter().copied(),
                colour.stroke_width(2),
            ))?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 22, y)], colour.stroke_width(2))
            });
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight, TICK_PX)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::testutil::check_figure;

    /// A rising curve of `main` generations, then `fine` of fine-tuning, then a Done row.
    fn history(main: u64, fine: u64, top: f64) -> Vec<GenerationRecord> {
        (1..=main + fine + 1)
            .map(|g| {
                let phase = match g {
                    g if g <= main => Phase::Main,
                    g if g <= main + fine => Phase::FineTune,
                    _ => Phase::Done,
                };
                let s = 1.0 - (-(g as f64) / (main as f64 / 4.0)).exp();
                let wiggle = 0.04 * top * ((g as f64) * 0.9).sin();
                GenerationRecord {
                    generation: g,
                    phase,
                    best: top * s + wiggle,
                    mean: 0.6 * top * s - 0.1 * top + wiggle,
                    median: 0.6 * top * s,
                    worst: -50.0,
                    sigma: 0.5,
                    seconds: 1.0,
                }
            })
            .collect()
    }

    #[test]
    fn fine_tuning_is_found_and_done_rows_dropped() {
        let h = history(20, 5, 100.0);
        let p = panel(&TrainingRun {
            label: "x",
            history: &h,
        })
        .unwrap();
        assert_eq!(p.best.len(), 25);
        assert_eq!(p.fine_tune, Some((20.5, 25.5)));
        assert_eq!(p.x, (0.5, 25.5));
        let main_only = history(20, 0, 100.0);
        let p = panel(&TrainingRun {
            label: "x",
            history: &main_only,
        })
        .unwrap();
        assert_eq!(p.fine_tune, None);
    }

    #[test]
    fn one_run_and_two_runs() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (history(30, 6, 546.25), history(30, 6, 158.375));
        let run = |label, history| TrainingRun { label, history };
        let fig =
            training_curves(dir.path(), "t1", "Training 'simple'", &[run("simple", &a)]).unwrap();
        check_figure(
            &fig,
            (900, 520),
            &[
                "Training &apos;simple&apos;",
                "generation",
                "return",
                "best candidate",
                "population mean",
                "fine-tuning",
            ],
        );
        let fig = training_curves(
            dir.path(),
            "t2",
            "Training",
            &[run("simple", &a), run("fault-tolerant", &b)],
        )
        .unwrap();
        check_figure(&fig, (1200, 500), &["simple", "fault-tolerant"]);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path();
        assert!(matches!(
            training_curves(p, "t", "t", &[]),
            Err(FigureError::Empty { .. })
        ));
        let done_only: Vec<_> = history(1, 0, 1.0)
            .into_iter()
            .filter(|r| r.phase == Phase::Done)
            .collect();
        let run = TrainingRun {
            label: "d",
            history: &done_only,
        };
        assert!(matches!(
            training_curves(p, "t", "t", &[run]),
            Err(FigureError::Empty { .. })
        ));
        let mut nan = history(5, 0, 1.0);
        nan[2].mean = f64::NAN;
        let run = TrainingRun {
            label: "n",
            history: &nan,
        };
        assert!(matches!(
            training_curves(p, "t", "t", &[run]),
            Err(FigureError::NonFinite { .. })
        ));
        let ok = history(5, 0, 1.0);
        let run = TrainingRun {
            label: "o",
            history: &ok,
        };
        assert!(matches!(
            training_curves(p, "t", "t", &[run; 4]),
            Err(FigureError::Invalid { .. })
        ));
    }
}
