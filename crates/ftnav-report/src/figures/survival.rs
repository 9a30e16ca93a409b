//! Survival and coverage as horizontal bars, side by side: survival rates with their
//! Wilson 95 % intervals on the left, the mean cells of the 8 × 4 grid an episode visits
//! on the right (annotated with the mean distinct cells of the 80 × 40 map), so that a
//! policy that survives by staying put is seen as one.
//!
//! One row per (label, entry), top to bottom in the order given, coloured by the entry's
//! policy (a legend names the policies). Meant for the results and robustness tables:
//! every policy under every fault scenario.

use super::common::{
    check_non_empty, draw_legend, render, series_colour, DrawResult, Figure, FigureError, Plot,
    FONT, LABEL_PX, TICK_PX, TITLE_PX,
};
use super::png::text_width;
use crate::results::ResultEntry;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// Height of one bar's row in integer y coordinates.
const UNIT: i32 = 1000;
/// Integer x coordinates per 100 % (the axis needs integers for ticks at fixed places).
const FULL: f64 = 1000.0;
/// Pixels per bar row.
const ROW_PX: u32 = 30;

/// Pixel width of the coverage panel.
const COVERAGE_PX: u32 = 400;

struct Bar {
    label: String,
    policy: usize,
    rate: f64,
    ci: [f64; 2],
    coverage: f64,
    map_cells: f64,
}

struct SurvivalPlot {
    title: String,
    policies: Vec<String>,
    bars: Vec<Bar>,
    label_px: u32,
    /// Right end of the coverage axis, cells.
    coverage_max: f64,
}

/// Fails unless the survival rate and its interval lie in [0, 1] (low ≤ high) and the
/// coverage means are finite and ≥ 0.
pub(crate) fn check_outcome(label: &str, e: &ResultEntry) -> Result<(), FigureError> {
    let [lo, hi] = e.survival_ci95;
    let unit = |v: f64| v.is_finite() && (0.0..=1.0).contains(&v);
    if !(unit(e.survival_rate) && unit(lo) && unit(hi) && lo <= hi) {
        return Err(FigureError::Invalid {
            what: "survival rate",
            message: format!(
                "{label}: rate {} and interval [{lo}, {hi}] must lie in [0, 1], low ≤ high",
                e.survival_rate
            ),
        });
    }
    let count = |v: f64| v.is_finite() && v >= 0.0;
    if !(count(e.coverage_cells.mean) && count(e.map_cells.mean)) {
        return Err(FigureError::Invalid {
            what: "coverage",
            message: format!(
                "{label}: mean cells {} and map cells {} must be numbers ≥ 0",
                e.coverage_cells.mean, e.map_cells.mean
            ),
        });
    }
    Ok(())
}

/// Survival bars with Wilson 95 % error bars beside coverage bars (mean 8 × 4 cells, and
/// the mean distinct 80 × 40 map cells as text) for each (label, entry).
pub fn survival_coverage_bars(
    dir: &Path,
    stem: &str,
    title: &str,
    bars: &[(&str, &ResultEntry)],
) -> Result<Figure, FigureError> {
    check_non_empty("survival bars", bars)?;
    let mut policies: Vec<String> = Vec::new();
    let mut out = Vec::with_capacity(bars.len());
    for (label, e) in bars {
        check_outcome(label, e)?;
        let policy = match policies.iter().position(|p| *p == e.policy) {
            Some(i) => i,
            None => {
                policies.push(e.policy.clone());
                policies.len() - 1
            }
        };
        out.push(Bar {
            label: (*label).to_owned(),
            policy,
            rate: e.survival_rate,
            ci: e.survival_ci95,
            coverage: e.coverage_cells.mean,
            map_cells: e.map_cells.mean,
        });
    }
    let most = out.iter().map(|b| b.coverage).fold(0.0, f64::max);
    let widest = out
        .iter()
        .map(|b| text_width(&b.label, TICK_PX))
        .fold(0.0, f64::max);
    let plot = SurvivalPlot {
        title: title.to_owned(),
        policies,
        bars: out,
        label_px: (widest.ceil() as u32 + 16).clamp(60, 420),
        // Room right of the longest bar for its annotation.
        coverage_max: (most * 1.7).ceil().max(4.0),
    };
    render(dir, stem, &plot)
}

impl SurvivalPlot {
    /// The y centre of bar `i` (the first at the top).
    fn centre(&self, i: usize) -> i32 {
        (self.bars.len() - 1 - i) as i32 * UNIT + UNIT / 2
    }
}

/// The x coordinate of a rate in [0, 1].
fn x_of(rate: f64) -> i32 {
    (rate * FULL).round() as i32
}

fn percent(v: f64) -> String {
    format!("{:.0}", 100.0 * v)
}

/// Integer x coordinates per cell of the coverage panel.
const PER_CELL: f64 = 100.0;

impl Plot for SurvivalPlot {
    fn size(&self) -> (u32, u32) {
        (
            900 + COVERAGE_PX + self.label_px.saturating_sub(160),
            150 + ROW_PX * self.bars.len() as u32,
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let area = root.titled(&self.title, (FONT, TITLE_PX))?;
        let (w, _) = area.dim_in_pixel();
        let (left, right) = area.split_horizontally(w.saturating_sub(COVERAGE_PX));
        self.draw_survival(&left)?;
        self.draw_coverage(&right)
    }
}

impl SurvivalPlot {
    fn row_points(&self) -> Vec<i32> {
        (0..self.bars.len()).map(|i| self.centre(i)).collect()
    }

    fn draw_survival<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let n = self.bars.len() as i32;
        let mut chart = ChartBuilder::on(area)
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(self.label_px)
            .build_cartesian_2d(
                (0..1250).with_key_points(vec![0, 200, 400, 600, 800, 1000]),
                (0..n * UNIT).with_key_points(self.row_points()),
            )?;
        let label_of = |y: &i32| {
            let row = (y / UNIT) as usize;
            self.bars
                .len()
                .checked_sub(row + 1)
                .and_then(|i| self.bars.get(i))
                .map(|b| b.label.clone())
                .unwrap_or_default()
        };
        chart
            .configure_mesh()
            .disable_y_mesh()
            .x_label_formatter(&|x| percent(f64::from(*x) / FULL))
            .y_label_formatter(&label_of)
            .x_desc("episodes without a collision (%); whiskers: Wilson 95 % interval")
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, LABEL_PX))
            .draw()?;
        let half = UNIT * 3 / 10;
        for p in 0..self.policies.len() {
            let colour = series_colour(p);
            let mine = || {
                self.bars
                    .iter()
                    .enumerate()
                    .filter(move |(_, b)| b.policy == p)
            };
            chart.draw_series(mine().map(|(i, b)| {
                let c = self.centre(i);
                Rectangle::new([(0, c - half), (x_of(b.rate), c + half)], colour.filled())
            }))?;
        }
        let note = TextStyle::from((FONT, TICK_PX - 1).into_font())
            .pos(Pos::new(HPos::Left, VPos::Center));
        let cap = UNIT / 6;
        for (i, b) in self.bars.iter().enumerate() {
            let c = self.centre(i);
            let (lo, hi) = (x_of(b.ci[0]), x_of(b.ci[1]));
            let line = BLACK.stroke_width(2);
            chart.draw_series([
                PathElement::new(vec![(lo, c), (hi, c)], line),
                PathElement::new(vec![(lo, c - cap), (lo, c + cap)], line),
                PathElement::new(vec![(hi, c - cap), (hi, c + cap)], line),
            ])?;
            let text = format!(
                "{}% [{}, {}]",
                percent(b.rate),
                percent(b.ci[0]),
                percent(b.ci[1])
            );
            chart.draw_series(std::iter::once(Text::new(text, (hi + 15, c), note.clone())))?;
        }
        Ok(())
    }

    /// The coverage panel: a bar per row on the same rows, annotated with the cells and
    /// the distinct map cells.
    fn draw_coverage<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let n = self.bars.len() as i32;
        let x_max = (self.coverage_max * PER_CELL) as i32;
        let step = if self.coverage_max > 16.0 { 8 } else { 2 };
        let keys: Vec<i32> = (0..)
            .map(|k| k * step * PER_CELL as i32)
            .take_while(|&x| x <= x_max)
            .collect();
        let mut chart = ChartBuilder::on(area)
            .margin(15)
            .margin_left(5)
            .x_label_area_size(50)
            .y_label_area_size(0)
            .build_cartesian_2d(
                (0..x_max).with_key_points(keys),
                (0..n * UNIT).with_key_points(self.row_points()),
            )?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .x_label_formatter(&|x| format!("{}", f64::from(*x) / PER_CELL))
            .x_desc("mean cells of 8 × 4 visited; text: and of 80 × 40")
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, LABEL_PX))
            .draw()?;
        let half = UNIT * 3 / 10;
        let x_of_cells = |c: f64| (c * PER_CELL).round() as i32;
        for (p, name) in self.policies.iter().enumerate() {
            let colour = series_colour(p);
            chart
                .draw_series(
                    self.bars
                        .iter()
                        .enumerate()
                        .filter(|(_, b)| b.policy == p)
                        .map(|(i, b)| {
                            let c = self.centre(i);
                            Rectangle::new(
                                [(0, c - half), (x_of_cells(b.coverage), c + half)],
                                colour.filled(),
                            )
                        }),
                )?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 14, y + 6)], colour.filled())
                });
        }
        let note = TextStyle::from((FONT, TICK_PX - 1).into_font())
            .pos(Pos::new(HPos::Left, VPos::Center));
        let pad = (0.1 * self.coverage_max * PER_CELL / 4.0) as i32;
        chart.draw_series(self.bars.iter().enumerate().map(|(i, b)| {
            let text = format!("{:.1} · {:.0}", b.coverage, b.map_cells);
            Text::new(
                text,
                (x_of_cells(b.coverage) + pad, self.centre(i)),
                note.clone(),
            )
        }))?;
        // The legend sits where the coverage bars leave room: the axis runs to 1.7 times
        // the longest bar.
        draw_legend(&mut chart, SeriesLabelPosition::LowerRight, TICK_PX)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::testutil::{check_figure, entry};

    #[test]
    fn bars_are_labelled_and_annotated() {
        let dir = tempfile::tempdir().unwrap();
        let a = entry("simple", "none", vec![1; 6], 0.84);
        let b = entry("fault-tolerant", "front", vec![1; 6], 0.5);
        let fig = survival_coverage_bars(
            dir.path(),
            "surv",
            "Survival",
            &[("simple / none", &a), ("fault-tolerant / front", &b)],
        )
        .unwrap();
        let plot_size = (900 + COVERAGE_PX, 150 + 2 * ROW_PX);
        check_figure(
            &fig,
            plot_size,
            &[
                "Survival",
                "simple / none",
                "fault-tolerant / front",
                "84% [76, 91]",
                "Wilson 95 %",
                "9.0 · 120",
                "mean cells of 8 × 4",
            ],
        );
    }

    #[test]
    fn long_labels_widen_the_figure() {
        let e = entry("p", "f", vec![1; 6], 0.5);
        let long = "a rather long label for one fault scenario of the table";
        let dir = tempfile::tempdir().unwrap();
        let fig = survival_coverage_bars(dir.path(), "s", "t", &[(long, &e)]).unwrap();
        assert!(fig.svg.starts_with("<svg width=\""));
        let w: u32 = fig.svg["<svg width=\"".len()..]
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(w > 900 + COVERAGE_PX, "{w}");
    }

    #[test]
    fn bad_rates_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path();
        assert!(matches!(
            survival_coverage_bars(p, "s", "t", &[]),
            Err(FigureError::Empty { .. })
        ));
        let mut e = entry("p", "f", vec![1; 6], 0.5);
        e.survival_rate = 1.5;
        assert!(matches!(
            survival_coverage_bars(p, "s", "t", &[("x", &e)]),
            Err(FigureError::Invalid { .. })
        ));
        let mut e = entry("p", "f", vec![1; 6], 0.5);
        e.survival_ci95 = [0.7, 0.2];
        assert!(matches!(
            survival_coverage_bars(p, "s", "t", &[("x", &e)]),
            Err(FigureError::Invalid { .. })
        ));
        e.survival_ci95 = [f64::NAN, 0.2];
        assert!(matches!(
            survival_coverage_bars(p, "s", "t", &[("x", &e)]),
            Err(FigureError::Invalid { .. })
        ));
        let mut e = entry("p", "f", vec![1; 6], 0.5);
        e.map_cells.mean = -1.0;
        assert!(matches!(
            survival_coverage_bars(p, "s", "t", &[("x", &e)]),
            Err(FigureError::Invalid {
                what: "coverage",
                ..
            })
        ));
    }
}
