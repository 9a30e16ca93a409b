//! The policies × faults grid: one cell per (policy, fault), its colour the mean
//! coverage (cells of the 8 × 4 grid visited per episode, viridis on a linear scale
//! from 0 to the largest mean), its text the survival rate, with the mean cells and the
//! mean distinct 80 × 40 map cells below it, so that colour is never the only carrier.
//!
//! Rows are the policies and columns the faults, each in order of first appearance in the
//! entries; a (policy, fault) pair without an entry is left grey with a dash.

use super::common::{
    check_non_empty, draw_heading, render, tick, DrawResult, Figure, FigureError, Plot, FONT,
    TICK_PX, TITLE_PX,
};
use super::heatmap::viridis;
use super::png::text_width;
use super::survival::check_outcome;
use crate::results::ResultEntry;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// Pixel size of one cell.
const CELL_W: i32 = 104;
const CELL_H: i32 = 48;
/// Heights of the title band and of the column headings.
const HEAD_H: i32 = 44;
const COLUMN_H: i32 = 30;
/// Width of the colour bar's area.
const BAR_W: i32 = 120;
const MARGIN: i32 = 12;

struct GridCell {
    survival: f64,
    coverage: f64,
    map_cells: f64,
}

struct GridPlot {
    title: String,
    policies: Vec<String>,
    faults: Vec<String>,
    /// Row-major, `policies × faults`.
    cells: Vec<Option<GridCell>>,
    max: f64,
    label_w: i32,
}

/// The grid of `entries` (their policies as rows, faults as columns).
pub fn outcome_grid(
    dir: &Path,
    stem: &str,
    title: &str,
    entries: &[&ResultEntry],
) -> Result<Figure, FigureError> {
    check_non_empty("policies × faults grid", entries)?;
    let mut policies: Vec<String> = Vec::new();
    let mut faults: Vec<String> = Vec::new();
    for e in entries {
        check_outcome(&format!("{} / {}", e.policy, e.fault), e)?;
        if !policies.contains(&e.policy) {
            policies.push(e.policy.clone());
        }
        if !faults.contains(&e.fault) {
            faults.push(e.fault.clone());
        }
    }
    let mut cells: Vec<Option<GridCell>> =
        (0..policies.len() * faults.len()).map(|_| None).collect();
    for e in entries {
        let r = policies.iter().position(|p| *p == e.policy).unwrap_or(0);
        let c = faults.iter().position(|f| *f == e.fault).unwrap_or(0);
        let slot = &mut cells[r * faults.len() + c];
        if slot.is_some() {
            return Err(FigureError::Invalid {
                what: "policies × faults grid",
                message: format!("{} / {} appears twice", e.policy, e.fault),
            });
        }
        *slot = Some(GridCell {
            survival: e.survival_rate,
            coverage: e.coverage_cells.mean,
            map_cells: e.map_cells.mean,
        });
    }
    let max = entries
        .iter()
        .map(|e| e.coverage_cells.mean)
        .fold(0.0, f64::max);
    let widest = policies
        .iter()
        .map(|p| text_width(p, TICK_PX))
        .fold(0.0, f64::max);
    let plot = GridPlot {
        title: title.to_owned(),
        policies,
        faults,
        cells,
        max: if max > 0.0 { max } else { 1.0 },
        label_w: widest.ceil() as i32 + 16,
    };
    render(dir, stem, &plot)
}

impl GridPlot {
    fn origin(&self) -> (i32, i32) {
        (MARGIN + self.label_w, HEAD_H + COLUMN_H)
    }

    fn cell<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        (r, c): (usize, usize),
    ) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (x0, y0) = self.origin();
        let x = x0 + c as i32 * CELL_W;
        let y = y0 + r as i32 * CELL_H;
        let centre = x + CELL_W / 2;
        let text = |px: u32, colour: &'static RGBColor| {
            TextStyle::from((FONT, px).into_font())
                .color(colour)
                .pos(Pos::new(HPos::Center, VPos::Center))
        };
        match &self.cells[r * self.faults.len() + c] {
            Some(g) => {
                let t = g.coverage / self.max;
                root.draw(&Rectangle::new(
                    [(x, y), (x + CELL_W, y + CELL_H)],
                    viridis(t).filled(),
                ))?;
                let ink: &'static RGBColor = if t < 0.6 { &WHITE } else { &BLACK };
                root.draw(&Text::new(
                    format!("{:.0}%", 100.0 * g.survival),
                    (centre, y + 16),
                    text(TICK_PX + 3, ink),
                ))?;
                root.draw(&Text::new(
                    format!("{:.1} · {:.0}", g.coverage, g.map_cells),
                    (centre, y + 36),
                    text(TICK_PX - 2, ink),
                ))?;
            }
            None => {
                root.draw(&Rectangle::new(
                    [(x, y), (x + CELL_W, y + CELL_H)],
                    RGBColor(0xdd, 0xdd, 0xdd).filled(),
                ))?;
                root.draw(&Text::new(
                    "—",
                    (centre, y + CELL_H / 2),
                    text(TICK_PX, &BLACK),
                ))?;
            }
        }
        root.draw(&Rectangle::new(
            [(x, y), (x + CELL_W, y + CELL_H)],
            WHITE.stroke_width(1),
        ))?;
        Ok(())
    }

    fn colour_bar<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (x0, y0) = self.origin();
        let left = x0 + self.faults.len() as i32 * CELL_W + 20;
        let h = (self.policies.len() as i32 * CELL_H).max(60);
        for y in 0..h {
            let t = 1.0 - f64::from(y) / f64::from((h - 1).max(1));
            root.draw(&Rectangle::new(
                [(left, y0 + y), (left + 18, y0 + y + 1)],
                viridis(t).filled(),
            ))?;
        }
        root.draw(&Rectangle::new(
            [(left, y0), (left + 18, y0 + h)],
            BLACK.stroke_width(1),
        ))?;
        let style =
            TextStyle::from((FONT, TICK_PX).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
        for v in [0.0, self.max / 2.0, self.max] {
            let y = y0 + ((1.0 - v / self.max) * f64::from(h - 1)).round() as i32;
            root.draw(&PathElement::new(
                vec![(left + 18, y), (left + 23, y)],
                BLACK,
            ))?;
            root.draw(&Text::new(
                tick((v * 10.0).round() / 10.0),
                (left + 26, y),
                style.clone(),
            ))?;
        }
        let caption = TextStyle::from((FONT, TICK_PX).into_font())
            .pos(Pos::new(HPos::Center, VPos::Top))
            .transform(FontTransform::Rotate270);
        root.draw(&Text::new(
            "mean cells of 8 × 4 visited",
            (left + 62, y0 + h / 2),
            caption,
        ))?;
        Ok(())
    }
}

impl Plot for GridPlot {
    fn size(&self) -> (u32, u32) {
        let w = MARGIN + self.label_w + self.faults.len() as i32 * CELL_W + BAR_W + MARGIN;
        let rows = (self.policies.len() as i32 * CELL_H).max(60);
        let h = HEAD_H + COLUMN_H + rows + 40;
        (w as u32, h as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        draw_heading(root, &self.title, TITLE_PX)?;
        let (x0, y0) = self.origin();
        let head =
            TextStyle::from((FONT, TICK_PX).into_font()).pos(Pos::new(HPos::Center, VPos::Bottom));
        for (c, f) in self.faults.iter().enumerate() {
            let x = x0 + c as i32 * CELL_W + CELL_W / 2;
            root.draw(&Text::new(f.clone(), (x, y0 - 6), head.clone()))?;
        }
        let side =
            TextStyle::from((FONT, TICK_PX).into_font()).pos(Pos::new(HPos::Right, VPos::Center));
        for (r, p) in self.policies.iter().enumerate() {
            let y = y0 + r as i32 * CELL_H + CELL_H / 2;
            root.draw(&Text::new(p.clone(), (x0 - 8, y), side.clone()))?;
            for c in 0..self.faults.len() {
                self.cell(root, (r, c))?;
            }
        }
        self.colour_bar(root)?;
        let note =
            TextStyle::from((FONT, TICK_PX - 1).into_font()).pos(Pos::new(HPos::Left, VPos::Top));
        let bottom = y0 + (self.policies.len() as i32 * CELL_H).max(60) + 12;
        root.draw(&Text::new(
            "colour: mean cells of the 8 × 4 grid; text: survival, then mean cells of 8 × 4 · of 80 × 40",
            (x0, bottom),
            note,
        ))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::testutil::{check_figure, entry};

    #[test]
    fn every_pair_is_a_cell_and_a_missing_pair_is_a_dash() {
        let dir = tempfile::tempdir().unwrap();
        let a = entry("simple", "none", vec![1; 6], 0.84);
        let mut b = entry("simple", "front", vec![1; 6], 0.31);
        b.coverage_cells.mean = 1.8;
        b.map_cells.mean = 23.0;
        let c = entry("fault-tolerant", "none", vec![1; 6], 0.95);
        let fig = outcome_grid(dir.path(), "grid", "Outcomes", &[&a, &b, &c]).unwrap();
        let w = MARGIN + fig_label_w(&["simple", "fault-tolerant"]) + 2 * CELL_W + BAR_W + MARGIN;
        let h = HEAD_H + COLUMN_H + 2 * CELL_H + 40;
        check_figure(
            &fig,
            (w as u32, h as u32),
            &[
                "Outcomes",
                "simple",
                "fault-tolerant",
                "none",
                "front",
                "84%",
                "31%",
                "95%",
                "1.8 · 23",
                "—",
            ],
        );
    }

    fn fig_label_w(names: &[&str]) -> i32 {
        let widest = names
            .iter()
            .map(|p| text_width(p, TICK_PX))
            .fold(0.0, f64::max);
        widest.ceil() as i32 + 16
    }

    #[test]
    fn a_pair_twice_or_a_bad_rate_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let a = entry("simple", "none", vec![1; 6], 0.84);
        assert!(matches!(
            outcome_grid(dir.path(), "g", "t", &[&a, &a]),
            Err(FigureError::Invalid { .. })
        ));
        assert!(matches!(
            outcome_grid(dir.path(), "g", "t", &[]),
            Err(FigureError::Empty { .. })
        ));
        let mut bad = a.clone();
        bad.survival_rate = -0.1;
        assert!(outcome_grid(dir.path(), "g", "t", &[&bad]).is_err());
    }
}
