//! Box plots of the distance travelled per episode, from the raw per-episode values.
//!
//! The box spans the quartiles (type-7 quantiles, [`crate::stats::quantile`]) with a line at
//! the median; the whiskers reach the furthest episode within 1.5 IQR of the box (Tukey),
//! and episodes beyond are drawn as hollow circles. An optional white diamond marks the
//! mean.

use super::common::{
    check_finite, check_non_empty, render, series_colour, tick, DrawResult, Figure, FigureError,
    Plot, FONT, LABEL_PX, TICK_PX, TITLE_PX,
};
use crate::stats::quantile;
use ftnav_learn::eval::ScenarioResult;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Width of one category in integer x coordinates.
const UNIT: i32 = 1000;

/// The distance travelled in each episode of a scenario (metres), in episode order.
pub fn episode_distances(r: &ScenarioResult) -> Vec<f64> {
    r.episodes.iter().map(|e| e.distance).collect()
}

/// The Tukey summary of one series.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct BoxStats {
    pub q1: f64,
    pub median: f64,
    pub q3: f64,
    pub low: f64,
    pub high: f64,
    pub mean: f64,
    pub outliers: Vec<f64>,
    pub n: usize,
}

impl BoxStats {
    /// The summary of non-empty, finite values.
    pub(crate) fn new(values: &[f64]) -> Self {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let (q1, median, q3) = (quantile(&v, 0.25), quantile(&v, 0.5), quantile(&v, 0.75));
        let reach = 1.5 * (q3 - q1);
        let inside = |x: &&f64| **x >= q1 - reach && **x <= q3 + reach;
        let low = v.iter().find(inside).copied().unwrap_or(q1);
        let high = v.iter().rev().find(inside).copied().unwrap_or(q3);
        BoxStats {
            q1,
            median,
            q3,
            low,
            high,
            mean: v.iter().sum::<f64>() / v.len() as f64,
            outliers: v.iter().filter(|x| !inside(x)).copied().collect(),
            n: v.len(),
        }
    }
}

struct BoxPlot {
    title: String,
    labels: Vec<String>,
    stats: Vec<BoxStats>,
    show_means: bool,
    y_range: (f64, f64),
}

/// A box plot of distance per episode (metres) for each labelled series of raw values
/// (see [`episode_distances`]); `show_means` adds a mean marker to each box.
pub fn distance_boxplot(
    dir: &Path,
    stem: &str,
    title: &str,
    series: &[(&str, &[f64])],
    show_means: bool,
) -> Result<Figure, FigureError> {
    check_non_empty("box plot series", series)?;
    for (_, values) in series {
        check_non_empty("box plot values", values)?;
        check_finite("box plot values", values)?;
    }
    let all = series.iter().flat_map(|(_, v)| v.iter().copied());
    let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let pad = if hi > lo { 0.08 * (hi - lo) } else { 1.0 };
    let bottom = if lo >= 0.0 {
        (lo - pad).max(0.0)
    } else {
        lo - pad
    };
    let plot = BoxPlot {
        title: title.to_owned(),
        labels: series.iter().map(|(l, _)| (*l).to_owned()).collect(),
        stats: series.iter().map(|(_, v)| BoxStats::new(v)).collect(),
        show_means,
        y_range: (bottom, hi + pad),
    };
    render(dir, stem, &plot)
}

impl BoxPlot {
    fn description(&self) -> String {
        let mut d = String::from(
            "box: quartiles and median; whiskers: furthest episode within 1.5 IQR; circles: beyond",
        );
        if self.show_means {
            d.push_str("; diamond: mean");
        }
        d
    }
}

impl Plot for BoxPlot {
    fn size(&self) -> (u32, u32) {
        ((150 + 130 * self.labels.len() as u32).max(900), 540)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let n = self.labels.len() as i32;
        let centres: Vec<i32> = (0..n).map(|i| i * UNIT + UNIT / 2).collect();
        let area = root.titled(&self.title, (FONT, TITLE_PX))?;
        let mut chart = ChartBuilder::on(&area)
            .margin(15)
            .x_label_area_size(60)
            .y_label_area_size(65)
            .build_cartesian_2d(
                (0..n * UNIT).with_key_points(centres),
                self.y_range.0..self.y_range.1,
            )?;
        let label_of = |x: &i32| {
            let i = (x / UNIT) as usize;
            match (self.labels.get(i), self.stats.get(i)) {
                (Some(l), Some(s)) => format!("{l} (n = {})", s.n),
                _ => String::new(),
            }
        };
        chart
            .configure_mesh()
            .disable_x_mesh()
            .max_light_lines(0)
            .x_label_formatter(&label_of)
            .y_label_formatter(&|v| tick(*v))
            .x_desc(self.description())
            .y_desc("distance travelled per episode (m)")
            .label_style((FONT, TICK_PX))
            .x_label_style((FONT, TICK_PX + 1))
            .axis_desc_style((FONT, LABEL_PX))
            .draw()?;
        let half = UNIT * 3 / 10;
        let cap = UNIT / 8;
        for (i, s) in self.stats.iter().enumerate() {
            let c = i as i32 * UNIT + UNIT / 2;
            let colour = series_colour(i);
            let line = colour.stroke_width(2);
            chart.draw_series([
                Rectangle::new(
                    [(c - half, s.q1), (c + half, s.q3)],
                    colour.mix(0.3).filled(),
                ),
                Rectangle::new([(c - half, s.q1), (c + half, s.q3)], line),
            ])?;
            chart.draw_series([
                PathElement::new(vec![(c, s.q3), (c, s.high)], line),
                PathElement::new(vec![(c, s.q1), (c, s.low)], line),
                PathElement::new(vec![(c - cap, s.high), (c + cap, s.high)], line),
                PathElement::new(vec![(c - cap, s.low), (c + cap, s.low)], line),
                PathElement::new(
                    vec![(c - half, s.median), (c + half, s.median)],
                    BLACK.stroke_width(3),
                ),
            ])?;
            chart.draw_series(s.outliers.iter().map(|&y| Circle::new((c, y), 4, line)))?;
            if self.show_means {
                let corners = vec![(0, -7), (7, 0), (0, 7), (-7, 0), (0, -7)];
                chart.draw_series(std::iter::once(
                    EmptyElement::at((c, s.mean))
                        + Polygon::new(corners.clone(), WHITE.filled())
                        + PathElement::new(corners, BLACK.stroke_width(2)),
                ))?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::testutil::check_figure;

    #[test]
    fn tukey_whiskers_stop_at_the_last_episode_inside_the_fences() {
        // Type 7 on 1..=5 plus 20: q1 = 2.25, q3 = 4.75, fences at -1.5 and 8.5.
        let s = BoxStats::new(&[5.0, 1.0, 20.0, 2.0, 3.0, 4.0]);
        assert_eq!((s.q1, s.median, s.q3), (2.25, 3.5, 4.75));
        assert_eq!((s.low, s.high), (1.0, 5.0));
        assert_eq!(s.outliers, vec![20.0]);
        assert_eq!(s.n, 6);
        assert!((s.mean - 35.0 / 6.0).abs() < 1e-12);
    }

    #[test]
    fn a_single_value_is_a_flat_box() {
        let s = BoxStats::new(&[3.0]);
        assert_eq!((s.q1, s.q3, s.low, s.high), (3.0, 3.0, 3.0, 3.0));
        assert!(s.outliers.is_empty());
    }

    #[test]
    fn box_plot_has_title_axes_and_labels() {
        let dir = tempfile::tempdir().unwrap();
        let a: Vec<f64> = (0..50).map(|i| 9.0 + f64::from(i % 7) * 0.4).collect();
        let mut b = a.clone();
        b.push(0.5);
        let fig = distance_boxplot(
            dir.path(),
            "box",
            "Distance \"per\" episode",
            &[("simple", &a), ("fault-tolerant", &b)],
            true,
        )
        .unwrap();
        let size = (900, 540);
        check_figure(
            &fig,
            size,
            &[
                "Distance &quot;per&quot; episode",
                "distance travelled per episode (m)",
                "simple (n = 50)",
                "fault-tolerant (n = 51)",
                "diamond: mean",
            ],
        );
    }

    #[test]
    fn bad_inputs_are_errors() {
        let p = tempfile::tempdir().unwrap();
        let p = p.path();
        assert!(matches!(
            distance_boxplot(p, "b", "t", &[], false),
            Err(FigureError::Empty { .. })
        ));
        assert!(matches!(
            distance_boxplot(p, "b", "t", &[("a", &[1.0]), ("b", &[])], false),
            Err(FigureError::Empty { .. })
        ));
        assert!(matches!(
            distance_boxplot(p, "b", "t", &[("a", &[1.0, f64::NAN])], false),
            Err(FigureError::NonFinite { .. })
        ));
    }
}
