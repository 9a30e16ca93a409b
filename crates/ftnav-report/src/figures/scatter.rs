//! Survival against coverage: one point per (policy, fault), the whole study in one
//! picture.
//!
//! x is the mean number of cells of the 8 × 4 grid an episode visits, y the survival rate
//! with its Wilson 95 % interval as a vertical whisker. Points are coloured by policy (a
//! legend names the policies) and labelled with the caller's short label (the fault). A
//! point whose episodes visit on average fewer than `few_map_cells` distinct cells of the
//! 80 × 40 map is drawn hollow: such a policy survives by staying where it started
//! (circling on the spot or stalling), and its survival says nothing about exploring.

use super::common::{
    check_non_empty, render, series_colour, tick, DrawResult, Figure, FigureError, Plot, FONT,
    LABEL_PX, TICK_PX, TITLE_PX,
};
use super::png::text_width;
use super::survival::check_outcome;
use crate::results::ResultEntry;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// Pixel size of the figure.
pub const SCATTER_SIZE: (u32, u32) = (640, 560);
/// Height of the legend strip under the chart, pixels.
const LEGEND_H: u32 = 64;
/// Radius of a point, pixels.
const POINT_PX: i32 = 6;
/// Font size of the point labels.
const NOTE_PX: u32 = 11;

struct Point {
    label: String,
    policy: usize,
    coverage: f64,
    rate: f64,
    ci: [f64; 2],
    stays: bool,
}

struct ScatterPlot {
    title: String,
    policies: Vec<String>,
    points: Vec<Point>,
    x_max: f64,
    few_map_cells: f64,
}

/// Survival (y, with Wilson 95 % whiskers) against mean 8 × 4 coverage (x) of each
/// (label, entry); points of entries with a mean below `few_map_cells` distinct map
/// cells are hollow.
pub fn survival_coverage(
    dir: &Path,
    stem: &str,
    title: &str,
    points: &[(&str, &ResultEntry)],
    few_map_cells: f64,
) -> Result<Figure, FigureError> {
    check_non_empty("survival against coverage", points)?;
    if !(few_map_cells.is_finite() && few_map_cells >= 0.0) {
        return Err(FigureError::Invalid {
            what: "few map cells",
            message: format!("{few_map_cells} must be a number ≥ 0"),
        });
    }
    let mut policies: Vec<String> = Vec::new();
    let mut out = Vec::with_capacity(points.len());
    for (label, e) in points {
        check_outcome(label, e)?;
        let policy = policies
            .iter()
            .position(|p| *p == e.policy)
            .unwrap_or_else(|| {
                policies.push(e.policy.clone());
                policies.len() - 1
            });
        out.push(Point {
            label: (*label).to_owned(),
            policy,
            coverage: e.coverage_cells.mean,
            rate: e.survival_rate,
            ci: e.survival_ci95,
            stays: e.map_cells.mean < few_map_cells,
        });
    }
    let widest = out.iter().map(|p| p.coverage).fold(0.0, f64::max);
    let plot = ScatterPlot {
        title: title.to_owned(),
        policies,
        points: out,
        x_max: (widest * 1.15 + 0.5).ceil().max(4.0),
        few_map_cells,
    };
    render(dir, stem, &plot)
}

/// Places labels in order, moving one a line down or up (the nearest free place, down
/// first, at most two lines) while it overlaps one already placed (pixel boxes: x, y,
/// width, height); returns each label's offset in lines.
fn spread_labels(boxes: &[(f64, f64, f64, f64)]) -> Vec<i32> {
    let mut placed: Vec<(f64, f64, f64, f64)> = Vec::new();
    let mut shifts = Vec::with_capacity(boxes.len());
    for &(x, y, w, h) in boxes {
        let overlaps = |y: f64| {
            placed
                .iter()
                .any(|&(px, py, pw, ph)| x < px + pw && px < x + w && y < py + ph && py < y + h)
        };
        let k = [0, 1, -1, 2, -2]
            .into_iter()
            .find(|&k| !overlaps(y + f64::from(k) * h))
            .unwrap_or(0);
        placed.push((x, y + f64::from(k) * h, w, h));
        shifts.push(k);
    }
    shifts
}

impl Plot for ScatterPlot {
    fn size(&self) -> (u32, u32) {
        SCATTER_SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let area = root.titled(&self.title, (FONT, TITLE_PX))?;
        let (_, h) = area.dim_in_pixel();
        let (area, legend) = area.split_vertically(h.saturating_sub(LEGEND_H));
        let mut chart = ChartBuilder::on(&area)
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..self.x_max, 0.0..1.05)?;
        chart
            .configure_mesh()
            .max_light_lines(0)
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| format!("{:.0}", 100.0 * v))
            .x_desc("mean cells of the 8 × 4 grid visited per episode")
            .y_desc("episodes without a collision (%)")
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, LABEL_PX))
            .draw()?;
        let cap = self.x_max / 150.0;
        for p in 0..self.policies.len() {
            let colour = series_colour(p);
            let mine: Vec<&Point> = self.points.iter().filter(|q| q.policy == p).collect();
            chart.draw_series(mine.iter().flat_map(|q| {
                let (x, [lo, hi]) = (q.coverage, q.ci);
                [
                    PathElement::new(vec![(x, lo), (x, hi)], colour.stroke_width(1)),
                    PathElement::new(vec![(x - cap, lo), (x + cap, lo)], colour.stroke_width(1)),
                    PathElement::new(vec![(x - cap, hi), (x + cap, hi)], colour.stroke_width(1)),
                ]
            }))?;
            chart.draw_series(mine.iter().map(|q| {
                let style = if q.stays {
                    colour.stroke_width(3)
                } else {
                    colour.filled()
                };
                Circle::new((q.coverage, q.rate), POINT_PX, style)
            }))?;
        }
        // Labels right of their points, moved down a line where they would overlap.
        let boxes: Vec<(f64, f64, f64, f64)> = self
            .points
            .iter()
            .map(|q| {
                let (px, py) = chart.backend_coord(&(q.coverage, q.rate));
                let w = text_width(&q.label, NOTE_PX) + 2.0;
                let h = f64::from(NOTE_PX) + 1.0;
                (f64::from(px) + 9.0, f64::from(py) - h / 2.0, w, h)
            })
            .collect();
        let shifts = spread_labels(&boxes);
        let note =
            TextStyle::from((FONT, NOTE_PX).into_font()).pos(Pos::new(HPos::Left, VPos::Top));
        for ((q, b), k) in self.points.iter().zip(&boxes).zip(shifts) {
            let y = b.1 + f64::from(k) * b.3;
            let colour = series_colour(q.policy);
            let style = note.clone().color(&colour);
            root.draw(&Text::new(
                q.label.clone(),
                (b.0.round() as i32, y.round() as i32),
                style,
            ))?;
        }
        self.draw_legend(&legend)
    }
}

impl ScatterPlot {
    /// The legend strip: the policies' colours in a row (wrapping), then the hollow mark.
    fn draw_legend<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (w, _) = area.dim_in_pixel();
        let style =
            TextStyle::from((FONT, TICK_PX).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
        let line = TICK_PX as i32 + 8;
        let (mut x, mut y) = (70, 10);
        let mut entry = |text: &str, mark: ShapeStyle| -> DrawResult {
            let width = text_width(text, TICK_PX).ceil() as i32 + 2 * POINT_PX + 22;
            if x + width > w as i32 - 10 && x > 70 {
                x = 70;
                y += line;
            }
            area.draw(&Circle::new((x + POINT_PX, y), POINT_PX, mark))?;
            area.draw(&Text::new(
                text.to_owned(),
                (x + 2 * POINT_PX + 6, y),
                style.clone(),
            ))?;
            x += width;
            Ok(())
        };
        for (p, name) in self.policies.iter().enumerate() {
            entry(name, series_colour(p).filled())?;
        }
        entry(
            &format!(
                "hollow: fewer than {} distinct map cells (stays near its start)",
                tick(self.few_map_cells)
            ),
            BLACK.stroke_width(3),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::testutil::{check_figure, entry};

    #[test]
    fn points_are_labelled_and_the_stayers_named_in_the_legend() {
        let dir = tempfile::tempdir().unwrap();
        let a = entry("simple", "none", vec![1; 6], 0.84);
        let mut b = entry("fault-tolerant", "front", vec![1; 6], 0.95);
        b.map_cells.mean = 10.0;
        let fig = survival_coverage(
            dir.path(),
            "glance",
            "Survival against coverage",
            &[("label-N", &a), ("label-F", &b)],
            30.0,
        )
        .unwrap();
        check_figure(
            &fig,
            SCATTER_SIZE,
            &[
                "Survival against coverage",
                "simple",
                "fault-tolerant",
                "fewer than 30 distinct map cells",
                "label-N",
                "label-F",
            ],
        );
        // One hollow point (a stroked circle with no fill) besides the legend's.
        let hollow = fig.svg.matches("fill=\"none\"").count();
        assert!(hollow >= 2, "{hollow} hollow circles");
    }

    #[test]
    fn overlapping_labels_move_down() {
        let boxes = [
            (0.0, 0.0, 20.0, 10.0),
            (5.0, 2.0, 20.0, 10.0),
            (100.0, 0.0, 20.0, 10.0),
        ];
        assert_eq!(spread_labels(&boxes), [0, 1, 0]);
    }

    #[test]
    fn bad_input_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let e = entry("p", "f", vec![1; 6], 0.5);
        assert!(matches!(
            survival_coverage(dir.path(), "s", "t", &[], 30.0),
            Err(FigureError::Empty { .. })
        ));
        assert!(matches!(
            survival_coverage(dir.path(), "s", "t", &[("x", &e)], f64::NAN),
            Err(FigureError::Invalid { .. })
        ));
        let mut bad = e.clone();
        bad.coverage_cells.mean = f64::INFINITY;
        assert!(survival_coverage(dir.path(), "s", "t", &[("x", &bad)], 30.0).is_err());
    }
}
