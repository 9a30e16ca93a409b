//! What every figure module shares: [`Figure`] and [`FigureError`], the palette and text
//! sizes, input checks, map helpers and [`render`] (SVG and PNG of one plot); a leaf of
//! [`crate::figures`] beside the PNG backend.

use super::png::{self, FONT_BYTES};
use ftnav_sim::geom::Aabb;
use ftnav_sim::World;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use thiserror::Error;

/// The font family every figure asks for: generic in SVG, the bundled font in PNG.
pub(crate) const FONT: &str = "sans-serif";

/// A figure written to disk.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Figure {
    /// The SVG document (starts with `<svg`, ends with `</svg>`), for inlining.
    pub svg: String,
    /// Where the SVG was written (`<dir>/<stem>.svg`).
    pub svg_path: PathBuf,
    /// Where the PNG was written (`<dir>/<stem>.png`), same pixel size as the SVG.
    pub png_path: PathBuf,
}

/// Why a figure could not be made.
#[derive(Debug, Error)]
pub enum FigureError {
    /// Nothing to draw.
    #[error("{what}: nothing to draw")]
    Empty {
        /// The empty input.
        what: &'static str,
    },
    /// An input whose length does not match the others (or its stated shape).
    #[error("{what}: expected {expected} values, got {actual}")]
    SizeMismatch {
        /// The offending input.
        what: &'static str,
        /// The length it should have.
        expected: usize,
        /// The length it has.
        actual: usize,
    },
    /// A NaN or infinite value where a number is drawn.
    #[error("{what} contains a value that is not finite")]
    NonFinite {
        /// The offending input.
        what: &'static str,
    },
    /// Any other invalid input.
    #[error("{what}: {message}")]
    Invalid {
        /// The offending input.
        what: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// The file stem is empty, has a path separator or starts with a dot.
    #[error("invalid figure file stem {stem:?}: use a plain name such as \"coverage-simple\"")]
    BadStem {
        /// The stem given.
        stem: String,
    },
    /// A file or folder could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The bundled font could not be parsed (a broken build).
    #[error("the bundled font could not be loaded")]
    Font,
    /// The drawing backend failed.
    #[error("drawing failed: {0}")]
    Draw(String),
}

/// The result of drawing onto a backend; any backend error becomes [`FigureError::Draw`].
pub(crate) type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// The axes of a map figure (heat map, trajectories): metre ticks on both axes, no grid.
pub(crate) fn draw_map_axes<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    x_desc: &str,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    chart
        .configure_mesh()
        .disable_mesh()
        .x_label_formatter(&|x| tick(*x))
        .y_label_formatter(&|y| tick(*y))
        .x_desc(x_desc)
        .y_desc("y (m)")
        .label_style((FONT, TICK_PX))
        .axis_desc_style((FONT, TICK_PX + 1))
        .draw()?;
    Ok(())
}

/// The framed, translucent series legend of the bar and line figures.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    font_px: u32,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font((FONT, font_px))
        .draw()?;
    Ok(())
}

/// A validated picture that can be drawn onto any plotters backend.
pub(crate) trait Plot {
    /// Canvas size in pixels (width, height).
    fn size(&self) -> (u32, u32);
    /// Draws onto `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static;
}

/// Colour-blind-safe series colours (Okabe–Ito, without the yellow that vanishes on white).
pub(crate) const PALETTE: [RGBColor; 7] = [
    RGBColor(0x00, 0x72, 0xB2),
    RGBColor(0xD5, 0x5E, 0x00),
    RGBColor(0x00, 0x9E, 0x73),
    RGBColor(0xCC, 0x79, 0xA7),
    RGBColor(0xE6, 0x9F, 0x00),
    RGBColor(0x56, 0xB4, 0xE9),
    RGBColor(0x33, 0x33, 0x33),
];

/// The colour of series `i` (cycling through [`PALETTE`]).
pub(crate) fn series_colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Font sizes (pixels) of titles, axis descriptions, tick labels and annotations.
pub(crate) const TITLE_PX: u32 = 22;
pub(crate) const LABEL_PX: u32 = 16;
pub(crate) const TICK_PX: u32 = 13;

/// Registers the bundled font once per process under the generic family name
/// (plotters measures SVG text with it), and returns it parsed for the PNG backend.
pub(super) fn ensure_font() -> Result<&'static ab_glyph::FontRef<'static>, FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    match png::font() {
        Some(font) if ok => Ok(font),
        _ => Err(FigureError::Font),
    }
}

pub(super) fn check_stem(stem: &str) -> Result<(), FigureError> {
    let bad = stem.is_empty()
        || stem.starts_with('.')
        || stem.contains(['/', '\\', '\0'])
        || stem.chars().any(char::is_control);
    if bad {
        return Err(FigureError::BadStem {
            stem: stem.to_owned(),
        });
    }
    Ok(())
}

fn draw_error(e: impl std::fmt::Display) -> FigureError {
    FigureError::Draw(e.to_string())
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> FigureError + '_ {
    move |source| FigureError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `bytes` to `path` atomically: the workspace's one atomic write,
/// [`ftnav_sim::files::write_atomic`].
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), std::io::Error> {
    ftnav_sim::files::write_atomic(path, bytes)
}

/// Draws `plot` as SVG and PNG into `dir` (created if missing).
pub(crate) fn render(dir: &Path, stem: &str, plot: &impl Plot) -> Result<Figure, FigureError> {
    check_stem(stem)?;
    let font = ensure_font()?;
    let size = plot.size();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        plot.draw(&root).map_err(draw_error)?;
        root.present().map_err(draw_error)?;
    }
    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    let svg_path = dir.join(format!("{stem}.svg"));
    write_atomic(&svg_path, svg.as_bytes()).map_err(io_error(&svg_path))?;
    let png_path = dir.join(format!("{stem}.png"));
    // The backend writes its own file: draw it into the atomic write's temporary file.
    let mut drawn = Ok(());
    ftnav_sim::files::write_atomic_with(&png_path, |tmp| {
        drawn = draw_png(tmp, size, font, plot);
        drawn
            .as_ref()
            .map_err(|e| std::io::Error::other(e.to_string()))
            .map(|_| ())
    })
    .map_err(|e| match std::mem::replace(&mut drawn, Ok(())) {
        Err(draw) => draw,
        Ok(()) => FigureError::Io {
            path: png_path.clone(),
            source: e,
        },
    })?;
    Ok(Figure {
        svg,
        svg_path,
        png_path,
    })
}

fn draw_png(
    path: &Path,
    size: (u32, u32),
    font: &'static ab_glyph::FontRef<'static>,
    plot: &impl Plot,
) -> Result<(), FigureError> {
    let root = png::PngBackend::new(path, size, font).into_drawing_area();
    root.fill(&WHITE).map_err(draw_error)?;
    plot.draw(&root).map_err(draw_error)?;
    root.present().map_err(draw_error)
}

/// Fails unless every value is finite.
pub(crate) fn check_finite(what: &'static str, values: &[f64]) -> Result<(), FigureError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(FigureError::NonFinite { what })
    }
}

/// Fails on an empty slice.
pub(crate) fn check_non_empty<T>(what: &'static str, items: &[T]) -> Result<(), FigureError> {
    if items.is_empty() {
        Err(FigureError::Empty { what })
    } else {
        Ok(())
    }
}

/// The area a map figure shows: the world's walls with a small margin around them.
pub(crate) fn map_view(world: &World) -> Aabb {
    world.bounds().inflated(0.05)
}

/// Pixel height of a map plot `width` pixels wide, at equal scale on both axes.
pub(crate) fn map_plot_height(view: &Aabb, width: u32) -> u32 {
    let ratio = view.height() / view.width();
    (f64::from(width) * ratio).round().clamp(40.0, 4000.0) as u32
}

/// The walls of `world` as black lines in a chart whose coordinates are metres.
pub(crate) fn wall_elements(world: &World) -> Vec<PathElement<(f64, f64)>> {
    world
        .segments()
        .iter()
        .map(|s| PathElement::new(vec![(s.a.x, s.a.y), (s.b.x, s.b.y)], BLACK.stroke_width(2)))
        .collect()
}

/// Draws `text` centred horizontally at the top of `area`.
pub(crate) fn draw_heading<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    px: u32,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (w, _) = area.dim_in_pixel();
    let style = TextStyle::from((FONT, px).into_font()).color(&BLACK).pos(
        plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Top,
        ),
    );
    area.draw_text(text, &style, (w as i32 / 2, 6))?;
    Ok(())
}

/// Formats a number for a tick label: integers without decimals, others with up to two.
pub(crate) fn tick(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{:.0}", v)
    } else {
        let s = format!("{v:.2}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    }
}
