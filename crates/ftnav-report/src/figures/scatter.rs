//! Survival against coverage: one point per (policy, fault), the whole study in one
//! picture.
//!
//! x is the mean number of cells of the 8 × 4 grid an episode visits, y the survival rate
//! with its Wilson 95 % interval as a vertical whisker. Points are coloured by policy (a
//! legend names the policies) and labelled with the caller's short label (the fault). A
//! point whose episodes visit on average fewer than `few_map_cells` distinct cells of the
//! 80 × 40 map is drawn hollow: such a policy survives by staying where it started
//! (circling on the spot or stalling), and its survival says nothing about exploring.

use super::png::text_width;
use super::survival::check_outcome;
use super::{
    check_non_empty, draw_legend, render, series_colour, tick, DrawResult, Figure, FigureError,
    Plot, FONT, LABEL_PX, TICK_PX, TITLE_PX,
};
use crate::results::ResultEntry;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// Pixel size of the figure.
pub const SCATTER_SIZE: (u32, u32) = (780, 600);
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

/// Places labels left to right, moving one down a line while it overlaps one already
/// placed (pixel boxes: x, y, width, height); returns each label's offset in lines.
fn spread_labels(boxes: &[(f64, f64, f64, f64)]) -> Vec<i32> {
    let mut placed: Vec<(f64, f64, f64, f64)> = Vec::new();
    let mut shifts = Vec::with_capacity(boxes.len());
    for &(x, y, w, h) in boxes {
        let overlaps = |y: f64| {
            placed
                .iter()
                .any(|&(px, py, pw, ph)| x < px + pw && px < x + w && y < py + ph && py < y + h)
        };
        let mut k = 0;
        while k < 4 && overlaps(y + f64::from(k) * h) {
            k += 1;
        }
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
        let mut chart = ChartBuilder::on(&area)
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..self.x_max, 0.0..1.05)?;
        chart
            .configure_mesh()
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| format!("{:.0}", 100.0 * v))
            .x_desc("mean cells of the 8 × 4 grid visited per episode")
            .y_desc("episodes without a collision (%)")
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, LABEL_PX))
            .draw()?;
        let cap = self.x_max / 150.0;
        for (p, name) in self.policies.iter().enumerate() {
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
            chart
                .draw_series(mine.iter().map(|q| {
                    let style = if q.stays {
                        colour.stroke_width(3)
                    } else {
                        colour.filled()
                    };
                    Circle::new((q.coverage, q.rate), POINT_PX, style)
                }))?
                .label(name.as_str())
                .legend(move |(x, y)| Circle::new((x + 7, y), POINT_PX, colour.filled()));
        }
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label(format!(
                "hollow: fewer than {} distinct map cells (stays near its start)",
                tick(self.few_map_cells)
            ))
            .legend(|(x, y)| Circle::new((x + 7, y), POINT_PX, BLACK.stroke_width(3)));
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
        draw_legend(&mut chart, SeriesLabelPosition::LowerRight, TICK_PX)?;
        Ok(())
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
