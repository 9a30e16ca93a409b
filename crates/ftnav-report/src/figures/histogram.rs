//! Histograms of policy steps survived, from the bins stored in a [`ResultEntry`].
//!
//! Several series share the bins and are drawn side by side within each bin, each bar
//! labelled with its count. The x axis is in policy steps with ticks at the bin edges; the
//! last bin is closed on the right, so episodes that survived every step fall in it.

use super::common::{
    check_non_empty, draw_legend, render, series_colour, tick, DrawResult, Figure, FigureError,
    Plot, FONT, LABEL_PX, TICK_PX, TITLE_PX,
};
use crate::results::ResultEntry;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// Canvas size of a histogram, pixels.
pub const HISTOGRAM_SIZE: (u32, u32) = (900, 520);

/// Resolution of the x axis: a bin is `UNIT` integer coordinates wide (integer
/// coordinates let the ticks sit exactly on the bin edges).
const UNIT: i32 = 1000;

struct HistogramPlot {
    title: String,
    labels: Vec<String>,
    counts: Vec<Vec<u64>>,
    bin_width: f64,
}

/// The histogram of one entry's steps survived.
pub fn steps_histogram(
    dir: &Path,
    stem: &str,
    title: &str,
    entry: &ResultEntry,
) -> Result<Figure, FigureError> {
    let label = format!("{} / {}", entry.policy, entry.fault);
    steps_histograms(dir, stem, title, &[(label.as_str(), entry)])
}

/// The histograms of several labelled entries side by side in each bin (a legend names
/// them). Every entry must have the same bins.
pub fn steps_histograms(
    dir: &Path,
    stem: &str,
    title: &str,
    series: &[(&str, &ResultEntry)],
) -> Result<Figure, FigureError> {
    let plot = HistogramPlot::new(title, series)?;
    render(dir, stem, &plot)
}

impl HistogramPlot {
    fn new(title: &str, series: &[(&str, &ResultEntry)]) -> Result<Self, FigureError> {
        check_non_empty("histogram series", series)?;
        let first = &series[0].1.steps_survived.histogram;
        check_non_empty("histogram bins", &first.counts)?;
        let bin_width = first.bin_width;
        if !(bin_width.is_finite() && bin_width > 0.0) {
            return Err(FigureError::Invalid {
                what: "histogram bin width",
                message: format!("must be finite and positive, got {bin_width}"),
            });
        }
        for (_, e) in series {
            let h = &e.steps_survived.histogram;
            if h.counts.len() != first.counts.len() {
                return Err(FigureError::SizeMismatch {
                    what: "histogram bins",
                    expected: first.counts.len(),
                    actual: h.counts.len(),
                });
            }
            if h.bin_width != bin_width {
                return Err(FigureError::Invalid {
                    what: "histogram bin width",
                    message: format!("series differ: {bin_width} and {}", h.bin_width),
                });
            }
        }
        Ok(HistogramPlot {
            title: title.to_owned(),
            labels: series.iter().map(|(l, _)| (*l).to_owned()).collect(),
            counts: series
                .iter()
                .map(|(_, e)| e.steps_survived.histogram.counts.clone())
                .collect(),
            bin_width,
        })
    }

    fn bins(&self) -> usize {
        self.counts[0].len()
    }

    /// The x extent `[x0, x1]` (in [`UNIT`]ths of a bin) of series `s` in bin `b`.
    fn bar(&self, s: usize, b: usize) -> (i32, i32) {
        let group = 0.8;
        let w = group / self.counts.len() as f64;
        let x0 = b as f64 + (1.0 - group) / 2.0 + s as f64 * w;
        let at = |x: f64| (x * f64::from(UNIT)).round() as i32;
        (at(x0), at(x0 + w))
    }
}

impl Plot for HistogramPlot {
    fn size(&self) -> (u32, u32) {
        HISTOGRAM_SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let bins = self.bins();
        let max = self.counts.iter().flatten().copied().max().unwrap_or(0);
        let y_max = (max as f64 * 1.15).max(1.0);
        let edges: Vec<i32> = (0..=bins as i32).map(|b| b * UNIT).collect();
        let area = root.titled(&self.title, (FONT, TITLE_PX))?;
        let mut chart = ChartBuilder::on(&area)
            .margin(15)
            .x_label_area_size(55)
            .y_label_area_size(65)
            .build_cartesian_2d((0..bins as i32 * UNIT).with_key_points(edges), 0.0..y_max)?;
        let w = self.bin_width;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .max_light_lines(0)
            .x_label_formatter(&|v| tick(f64::from(*v) / f64::from(UNIT) * w))
            .y_label_formatter(&|v| tick(*v))
            .x_desc(format!(
                "policy steps survived (bins of {} steps; the last includes its right edge)",
                tick(w)
            ))
            .y_desc("episodes")
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, LABEL_PX))
            .draw()?;
        let count_style = TextStyle::from((FONT, TICK_PX - 1).into_font())
            .pos(Pos::new(HPos::Center, VPos::Bottom));
        for (s, counts) in self.counts.iter().enumerate() {
            let colour = series_colour(s);
            let bars = counts.iter().enumerate().map(|(b, &c)| {
                let (x0, x1) = self.bar(s, b);
                Rectangle::new([(x0, 0.0), (x1, c as f64)], colour.filled())
            });
            let drawn = chart.draw_series(bars)?;
            if self.labels.len() > 1 {
                drawn.label(self.labels[s].as_str()).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 14, y + 6)], colour.filled())
                });
            }
            chart.draw_series(counts.iter().enumerate().map(|(b, &c)| {
                let (x0, x1) = self.bar(s, b);
                Text::new(
                    c.to_string(),
                    ((x0 + x1) / 2, c as f64),
                    count_style.clone(),
                )
            }))?;
        }
        if self.labels.len() > 1 {
            draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, TICK_PX + 1)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::testutil::{check_figure, entry};

    #[test]
    fn one_histogram_has_title_axes_and_counts() {
        let dir = tempfile::tempdir().unwrap();
        let e = entry("simple", "none", vec![3, 1, 0, 2, 4, 90], 0.9);
        let fig = steps_histogram(dir.path(), "hist", "Steps <survived> & more", &e).unwrap();
        check_figure(
            &fig,
            HISTOGRAM_SIZE,
            &[
                "Steps &lt;survived&gt; &amp; more",
                "policy steps survived",
                "episodes",
                "\n90\n",
            ],
        );
        assert_eq!(fig.png_path, dir.path().join("hist.png"));
    }

    #[test]
    fn grouped_histogram_has_a_legend() {
        let dir = tempfile::tempdir().unwrap();
        let a = entry("simple", "front", vec![100, 0, 0, 0, 0, 0], 0.0);
        let b = entry("fault-tolerant", "front", vec![20, 10, 5, 5, 10, 50], 0.5);
        let fig = steps_histograms(
            dir.path(),
            "hist2",
            "Front sensor dead",
            &[("simple", &a), ("fault-tolerant", &b)],
        )
        .unwrap();
        check_figure(
            &fig,
            HISTOGRAM_SIZE,
            &["simple", "fault-tolerant", "\n100\n"],
        );
    }

    #[test]
    fn bad_inputs_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path();
        let empty = entry("a", "none", vec![], 0.0);
        let six = entry("a", "none", vec![1; 6], 0.0);
        let five = entry("b", "none", vec![1; 5], 0.0);
        let mut zero_width = six.clone();
        zero_width.steps_survived.histogram.bin_width = 0.0;
        assert!(matches!(
            steps_histograms(p, "h", "t", &[]),
            Err(FigureError::Empty { .. })
        ));
        assert!(matches!(
            steps_histogram(p, "h", "t", &empty),
            Err(FigureError::Empty { .. })
        ));
        assert!(matches!(
            steps_histograms(p, "h", "t", &[("a", &six), ("b", &five)]),
            Err(FigureError::SizeMismatch {
                expected: 6,
                actual: 5,
                ..
            })
        ));
        assert!(matches!(
            steps_histogram(p, "h", "t", &zero_width),
            Err(FigureError::Invalid { .. })
        ));
        assert!(matches!(
            steps_histogram(p, "../h", "t", &six),
            Err(FigureError::BadStem { .. })
        ));
        assert_eq!(std::fs::read_dir(p).unwrap().count(), 0, "nothing written");
    }
}
