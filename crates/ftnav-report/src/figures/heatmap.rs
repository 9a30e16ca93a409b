//! Coverage heat maps: entry counts per cell of the fine map, walls drawn on top.
//!
//! The map's cells tile the world's bounding box (row 0 at the lowest y, as
//! [`ftnav_sim::coverage::CoverageGrid`] stores them). Colours follow viridis on a
//! logarithmic scale, `t = ln(count) / ln(max)`: visit counts are heavy-tailed (start
//! cells, robots spinning in place), and a linear scale would leave all but a few cells in
//! the darkest colour. Unvisited cells stay white. Several maps share one scale (the
//! largest count of all), so their colours compare; they are stacked one above the other,
//! each at equal scale on both axes, with the colour bar beside the first.

use super::common::{
    check_non_empty, draw_heading, draw_map_axes, map_plot_height, map_view, render, wall_elements,
    DrawResult, Figure, FigureError, Plot, FONT, LABEL_PX, TICK_PX, TITLE_PX,
};
use ftnav_sim::geom::Aabb;
use ftnav_sim::World;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One coverage map to draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoveragePanel<'a> {
    /// Heading above the map (e.g. "simple, front sensor dead").
    pub label: &'a str,
    /// Counts per cell, row-major from the lower-left, `cols × rows` of them.
    pub counts: &'a [u32],
    /// Columns of the map (80 in the paper's figures).
    pub cols: usize,
    /// Rows of the map (40 in the paper's figures).
    pub rows: usize,
}

impl<'a> CoveragePanel<'a> {
    /// A panel of the 80 × 40 map stored in `results.json` (`ResultEntry::coverage_map`).
    pub fn paper(label: &'a str, counts: &'a [u32]) -> Self {
        CoveragePanel {
            label,
            counts,
            cols: 80,
            rows: 40,
        }
    }
}

/// Most maps in one figure.
pub const MAX_PANELS: usize = 4;

const WIDTH: u32 = 900;
const HEAD_H: u32 = 40;
const LABEL_H: u32 = 26;
const Y_AREA: u32 = 55;
const X_AREA: u32 = 45;
const RIGHT: u32 = 15;
const BOTTOM: u32 = 8;
const BAR_AREA: u32 = 120;

/// Viridis at t = 0, 1/8, …, 1.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (0x44, 0x01, 0x54),
    (0x47, 0x2d, 0x7b),
    (0x3b, 0x52, 0x8b),
    (0x2c, 0x72, 0x8e),
    (0x21, 0x91, 0x8c),
    (0x28, 0xae, 0x80),
    (0x5e, 0xc9, 0x62),
    (0xad, 0xdc, 0x30),
    (0xfd, 0xe7, 0x25),
];

/// Viridis at `t` in [0, 1] (clamped), linearly interpolated.
pub(crate) fn viridis(t: f64) -> RGBColor {
    let x = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + f * (f64::from(q) - f64::from(p))).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Position on the log colour scale of a count ≥ 1 when the largest count is `max`.
pub(crate) fn log_scale(count: u32, max: u32) -> f64 {
    if max <= 1 {
        1.0
    } else {
        f64::from(count.max(1)).ln() / f64::from(max).ln()
    }
}

struct HeatPlot<'a> {
    title: String,
    world: &'a World,
    panels: Vec<CoveragePanel<'a>>,
    view: Aabb,
    plot_h: u32,
    max: u32,
}

/// A heat map of one coverage map over `world` (whose walls are drawn on top).
pub fn coverage_heatmap(
    dir: &Path,
    stem: &str,
    title: &str,
    world: &World,
    panel: &CoveragePanel<'_>,
) -> Result<Figure, FigureError> {
    coverage_heatmaps(dir, stem, title, world, std::slice::from_ref(panel))
}

/// Up to [`MAX_PANELS`] coverage maps of the same world one above the other, on one
/// shared colour scale.
pub fn coverage_heatmaps(
    dir: &Path,
    stem: &str,
    title: &str,
    world: &World,
    panels: &[CoveragePanel<'_>],
) -> Result<Figure, FigureError> {
    check_non_empty("coverage maps", panels)?;
    if panels.len() > MAX_PANELS {
        return Err(FigureError::Invalid {
            what: "coverage maps",
            message: format!("at most {MAX_PANELS} per figure, got {}", panels.len()),
        });
    }
    for p in panels {
        if p.cols == 0 || p.rows == 0 {
            return Err(FigureError::Invalid {
                what: "coverage map shape",
                message: format!("{} × {} has no cells", p.cols, p.rows),
            });
        }
        let expected = p.cols.saturating_mul(p.rows);
        if p.counts.len() != expected {
            return Err(FigureError::SizeMismatch {
                what: "coverage map",
                expected,
                actual: p.counts.len(),
            });
        }
    }
    let view = map_view(world);
    let plot_w = WIDTH - BAR_AREA - Y_AREA - RIGHT;
    let plot = HeatPlot {
        title: title.to_owned(),
        world,
        panels: panels.to_vec(),
        view,
        plot_h: map_plot_height(&view, plot_w),
        max: panels
            .iter()
            .flat_map(|p| p.counts)
            .copied()
            .max()
            .unwrap_or(0),
    };
    render(dir, stem, &plot)
}

impl HeatPlot<'_> {
    fn panel_h(&self) -> u32 {
        LABEL_H + self.plot_h + X_AREA + BOTTOM
    }

    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        panel: &CoveragePanel<'_>,
    ) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (head, body) = area.split_vertically(LABEL_H);
        draw_heading(&head, panel.label, LABEL_PX)?;
        let v = self.view;
        let mut chart = ChartBuilder::on(&body)
            .margin_right(RIGHT)
            .margin_bottom(BOTTOM)
            .x_label_area_size(X_AREA)
            .y_label_area_size(Y_AREA)
            .build_cartesian_2d(v.min.x..v.max.x, v.min.y..v.max.y)?;
        draw_map_axes(&mut chart, "x (m)")?;
        chart.draw_series(self.cells(panel))?;
        let halo: Vec<_> = self
            .world
            .segments()
            .iter()
            .map(|s| PathElement::new(vec![(s.a.x, s.a.y), (s.b.x, s.b.y)], WHITE.stroke_width(4)))
            .collect();
        chart.draw_series(halo)?;
        chart.draw_series(wall_elements(self.world))?;
        Ok(())
    }

    /// The visited cells as rectangles, runs of one colour along a row merged.
    fn cells(&self, p: &CoveragePanel<'_>) -> Vec<Rectangle<(f64, f64)>> {
        let b = self.world.bounds();
        let (cw, ch) = (b.width() / p.cols as f64, b.height() / p.rows as f64);
        let colour_of = |count: u32| (count > 0).then(|| viridis(log_scale(count, self.max)));
        let mut out = Vec::new();
        for (r, row) in p.counts.chunks(p.cols).enumerate() {
            let y0 = b.min.y + r as f64 * ch;
            let mut c = 0;
            while c < p.cols {
                let colour = colour_of(row[c]);
                let start = c;
                while c < p.cols && colour_of(row[c]) == colour {
                    c += 1;
                }
                if let Some(colour) = colour {
                    let x0 = b.min.x + start as f64 * cw;
                    let x1 = b.min.x + c as f64 * cw;
                    out.push(Rectangle::new([(x0, y0), (x1, y0 + ch)], colour.filled()));
                }
            }
        }
        out
    }

    /// The colour bar, its plot-height gradient starting `top` pixels down `area`.
    fn draw_colour_bar<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        top: i32,
    ) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let h = self.plot_h as i32;
        let (x0, x1) = (12, 34);
        for y in 0..h {
            let t = 1.0 - f64::from(y) / f64::from((h - 1).max(1));
            let c = viridis(t);
            area.draw(&Rectangle::new(
                [(x0, top + y), (x1, top + y + 1)],
                c.filled(),
            ))?;
        }
        area.draw(&Rectangle::new(
            [(x0, top), (x1, top + h)],
            BLACK.stroke_width(1),
        ))?;
        let style =
            TextStyle::from((FONT, TICK_PX).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
        let y_of = |count: u32| {
            top + ((1.0 - log_scale(count, self.max)) * f64::from(h - 1)).round() as i32
        };
        for (count, y) in colour_ticks(self.max).into_iter().map(|c| (c, y_of(c))) {
            area.draw(&PathElement::new(vec![(x1, y), (x1 + 5, y)], BLACK))?;
            area.draw(&Text::new(count.to_string(), (x1 + 8, y), style.clone()))?;
        }
        let swatch_y = top + h + 12;
        area.draw(&Rectangle::new(
            [(x0, swatch_y), (x1, swatch_y + 14)],
            BLACK.stroke_width(1),
        ))?;
        area.draw(&Text::new(
            "0 (unvisited)",
            (x0, swatch_y + 28),
            style.clone(),
        ))?;
        let caption = TextStyle::from((FONT, TICK_PX).into_font())
            .pos(Pos::new(HPos::Center, VPos::Top))
            .transform(FontTransform::Rotate270);
        let label = "entries per cell, all episodes (log scale)";
        area.draw(&Text::new(label, (96, top + h / 2), caption))?;
        Ok(())
    }
}

/// Counts labelled on the colour bar: 1, then 2, 5, 10, 20, 50 below `max` when `max` is
/// at most 100 (powers of ten only above), and `max`; a tick closer than 6 % of the bar to
/// its predecessor or to `max` is left out.
pub(crate) fn colour_ticks(max: u32) -> Vec<u32> {
    let mut ticks = vec![1];
    let mut decade: u64 = 1;
    'outer: loop {
        let steps: &[u64] = if max <= 100 { &[2, 5, 10] } else { &[10] };
        for &m in steps {
            let v = decade * m;
            if v >= u64::from(max) {
                break 'outer;
            }
            let v = v as u32;
            let t = log_scale(v, max);
            let last = log_scale(*ticks.last().unwrap_or(&1), max);
            if t - last >= 0.06 && 1.0 - t >= 0.06 {
                ticks.push(v);
            }
        }
        decade *= 10;
    }
    if max > 1 {
        ticks.push(max);
    }
    ticks
}

impl Plot for HeatPlot<'_> {
    fn size(&self) -> (u32, u32) {
        (WIDTH, HEAD_H + self.panels.len() as u32 * self.panel_h())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (head, rest) = root.split_vertically(HEAD_H);
        draw_heading(&head, &self.title, TITLE_PX)?;
        let (maps, bar) = rest.split_horizontally(WIDTH - BAR_AREA);
        let mut area = maps;
        for p in &self.panels {
            let (this, next) = area.split_vertically(self.panel_h());
            self.draw_panel(&this, p)?;
            area = next;
        }
        self.draw_colour_bar(&bar, LABEL_H as i32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::testutil::{check_figure, small_world};

    #[test]
    fn viridis_ends_and_log_scale() {
        assert_eq!(viridis(0.0), RGBColor(0x44, 0x01, 0x54));
        assert_eq!(viridis(1.0), RGBColor(0xfd, 0xe7, 0x25));
        assert_eq!(viridis(2.0), viridis(1.0));
        assert_eq!(log_scale(1, 100), 0.0);
        assert!((log_scale(10, 100) - 0.5).abs() < 1e-12);
        assert_eq!(log_scale(100, 100), 1.0);
        assert_eq!(log_scale(1, 1), 1.0);
    }

    #[test]
    fn colour_ticks_skip_crowded_powers() {
        assert_eq!(colour_ticks(1), vec![1]);
        assert_eq!(colour_ticks(4), vec![1, 2, 4]);
        assert_eq!(colour_ticks(60), vec![1, 2, 5, 10, 20, 60]);
        assert_eq!(colour_ticks(250), vec![1, 10, 100, 250]);
        assert_eq!(colour_ticks(1100), vec![1, 10, 100, 1100]);
    }

    fn counts(cols: usize, rows: usize) -> Vec<u32> {
        (0..cols * rows)
            .map(|i| ((i * 37) % 11) as u32 * (i % 3) as u32)
            .collect()
    }

    #[test]
    fn heat_map_keeps_the_aspect_ratio_and_merges_runs() {
        let dir = tempfile::tempdir().unwrap();
        let world = small_world();
        let c = counts(80, 40);
        let fig = coverage_heatmap(
            dir.path(),
            "cov",
            "Coverage: simple",
            &world,
            &CoveragePanel::paper("no fault", &c),
        )
        .unwrap();
        let plot_w = WIDTH - BAR_AREA - Y_AREA - RIGHT;
        let plot_h = map_plot_height(&map_view(&world), plot_w);
        assert!((f64::from(plot_w) / f64::from(plot_h) - 2.1 / 1.1).abs() < 0.01);
        let size = (WIDTH, HEAD_H + LABEL_H + plot_h + X_AREA + BOTTOM);
        check_figure(
            &fig,
            size,
            &[
                "Coverage: simple",
                "no fault",
                "x (m)",
                "y (m)",
                "log scale",
            ],
        );
    }

    #[test]
    fn several_maps_stack() {
        let dir = tempfile::tempdir().unwrap();
        let world = small_world();
        let (a, b) = (counts(8, 4), vec![0; 32]);
        let panels = [
            CoveragePanel {
                label: "a",
                counts: &a,
                cols: 8,
                rows: 4,
            },
            CoveragePanel {
                label: "b & c",
                counts: &b,
                cols: 8,
                rows: 4,
            },
        ];
        let fig = coverage_heatmaps(dir.path(), "cov2", "Two", &world, &panels).unwrap();
        assert!(fig.svg.contains("b &amp; c"));
        let one = coverage_heatmaps(dir.path(), "cov1", "One", &world, &panels[..1]).unwrap();
        assert!(fig.svg.len() > one.svg.len());
    }

    #[test]
    fn bad_maps_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let (p, w) = (dir.path(), small_world());
        let short = vec![1; 80 * 40 - 1];
        assert!(matches!(
            coverage_heatmap(p, "c", "t", &w, &CoveragePanel::paper("x", &short)),
            Err(FigureError::SizeMismatch {
                expected: 3200,
                actual: 3199,
                ..
            })
        ));
        let none = CoveragePanel {
            label: "x",
            counts: &[],
            cols: 0,
            rows: 40,
        };
        assert!(matches!(
            coverage_heatmap(p, "c", "t", &w, &none),
            Err(FigureError::Invalid { .. })
        ));
        assert!(matches!(
            coverage_heatmaps(p, "c", "t", &w, &[]),
            Err(FigureError::Empty { .. })
        ));
        let ok = vec![0; 3200];
        let five = [CoveragePanel::paper("x", &ok); 5];
        assert!(matches!(
            coverage_heatmaps(p, "c", "t", &w, &five),
            Err(FigureError::Invalid { .. })
        ));
    }
}
