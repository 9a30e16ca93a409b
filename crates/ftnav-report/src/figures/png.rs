//! The PNG backend: plotters' bitmap backend with text drawn by our own glyph layout.
//!
//! plotters 0.3.7 places each ab_glyph glyph at the pen position without its left side
//! bearing, so narrow letters look detached ("simpl e"). This wrapper forwards every shape
//! to [`BitMapBackend`] and lays text out itself with the bundled font: advances, kerning
//! and side bearings, anchored and rotated the way the SVG backend anchors its `<text>`
//! (`dy` of 0.76 em for top, ±0.5 ex for centre and bottom), so PNG and SVG agree.

use ab_glyph::{point, Font, FontRef, GlyphId, PxScale, ScaleFont};
use plotters::prelude::*;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontTransform,
};
use std::path::Path;
use std::sync::OnceLock;

/// The bundled font (DejaVu Sans; its licence is `assets/DejaVuSans-LICENSE.txt`).
pub(super) const FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Half an x-height of DejaVu Sans, in em (its x-height is 1120 / 2048 em).
const HALF_EX: f32 = 0.5 * 1120.0 / 2048.0;
/// The baseline below the anchor for top-anchored text, em (as the SVG backend's `dy`).
const TOP_DY: f32 = 0.76;

/// The bundled font parsed once; `None` if it does not parse (checked by `ensure_font`).
pub(crate) fn font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).ok())
        .as_ref()
}

/// Text laid out on a baseline from x = 0: glyphs with their pen positions, and the width.
struct Line {
    glyphs: Vec<(GlyphId, f32)>,
    width: f32,
    scale: PxScale,
    em: f32,
}

fn layout(font: &FontRef<'static>, text: &str, plotters_size: f64) -> Line {
    // The SVG backend writes font-size = size / 1.24; match its em.
    let em = (plotters_size / 1.24) as f32;
    let units = font.units_per_em().unwrap_or(2048.0);
    let scale = PxScale::from(em * font.height_unscaled() / units);
    let sf = font.as_scaled(scale);
    let mut caret = 0.0;
    let mut prev: Option<GlyphId> = None;
    let mut glyphs = Vec::with_capacity(text.len());
    for c in text.chars() {
        let id = sf.glyph_id(c);
        if let Some(p) = prev {
            caret += sf.kern(p, id);
        }
        glyphs.push((id, caret));
        caret += sf.h_advance(id);
        prev = Some(id);
    }
    Line {
        glyphs,
        width: caret,
        scale,
        em,
    }
}

/// Width in pixels of `text` at plotters font size `size` (0 if the font is broken).
pub(crate) fn text_width(text: &str, size: u32) -> f64 {
    font().map_or(0.0, |f| f64::from(layout(f, text, f64::from(size)).width))
}

/// Rotates an offset from the anchor as SVG's `rotate(θ)` does on screen (y down).
fn rotate(transform: &FontTransform, x: i32, y: i32) -> (i32, i32) {
    match transform {
        FontTransform::Rotate90 => (-y, x),
        FontTransform::Rotate180 => (-x, -y),
        FontTransform::Rotate270 => (y, -x),
        _ => (x, y),
    }
}

/// A PNG file drawn with [`BitMapBackend`], text by [`layout`].
pub(crate) struct PngBackend<'a> {
    inner: BitMapBackend<'a>,
    font: &'static FontRef<'static>,
}

impl<'a> PngBackend<'a> {
    /// A canvas of `size` pixels to be saved at `path` (which must end in `.png`).
    pub(crate) fn new(path: &'a Path, size: (u32, u32), font: &'static FontRef<'static>) -> Self {
        PngBackend {
            inner: BitMapBackend::new(path, size),
            font,
        }
    }
}

type BackendResult<E> = Result<(), DrawingErrorKind<E>>;

impl<'a> DrawingBackend for PngBackend<'a> {
    type ErrorType = <BitMapBackend<'a> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> BackendResult<Self::ErrorType> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> BackendResult<Self::ErrorType> {
        self.inner.present()
    }

    fn draw_pixel(&mut self, p: BackendCoord, c: BackendColor) -> BackendResult<Self::ErrorType> {
        self.inner.draw_pixel(p, c)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> BackendResult<Self::ErrorType> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> BackendResult<Self::ErrorType> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> BackendResult<Self::ErrorType> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> BackendResult<Self::ErrorType> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> BackendResult<Self::ErrorType> {
        self.inner.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> BackendResult<Self::ErrorType> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> BackendResult<Self::ErrorType> {
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let line = layout(self.font, text, style.size());
        let dx = match style.anchor().h_pos {
            HPos::Left => 0.0,
            HPos::Center => -line.width / 2.0,
            HPos::Right => -line.width,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => TOP_DY * line.em,
            VPos::Center => HALF_EX * line.em,
            VPos::Bottom => -HALF_EX * line.em,
        };
        let transform = style.transform();
        let mut pixels = Vec::new();
        for &(id, x) in &line.glyphs {
            let glyph = id.with_scale_and_position(line.scale, point(x + dx, dy));
            let Some(outline) = self.font.outline_glyph(glyph) else {
                continue;
            };
            let b = outline.px_bounds();
            let (x0, y0) = (b.min.x as i32, b.min.y as i32);
            outline.draw(|gx, gy, coverage| {
                if coverage > 0.0 {
                    pixels.push((x0 + gx as i32, y0 + gy as i32, coverage.min(1.0)));
                }
            });
        }
        for (x, y, coverage) in pixels {
            let (rx, ry) = rotate(&transform, x, y);
            let c = BackendColor {
                alpha: colour.alpha * f64::from(coverage),
                rgb: colour.rgb,
            };
            self.inner.draw_pixel((pos.0 + rx, pos.1 + ry), c)?;
        }
        Ok(())
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        let line = layout(self.font, text, style.size());
        Ok((line.width.ceil() as u32, line.em.ceil() as u32))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_is_wider_for_longer_text_and_kerns_nothing_away() {
        let f = font().expect("the bundled font parses");
        let a = layout(f, "ll", 16.0);
        let b = layout(f, "llll", 16.0);
        assert!(b.width > 1.9 * a.width && b.width < 2.1 * a.width);
        assert_eq!(b.glyphs.len(), 4);
        assert!((a.em - 16.0 / 1.24).abs() < 1e-4);
    }

    #[test]
    fn rotations_map_axes_like_svg() {
        assert_eq!(rotate(&FontTransform::Rotate90, 3, 1), (-1, 3));
        assert_eq!(rotate(&FontTransform::Rotate270, 3, 1), (1, -3));
        assert_eq!(rotate(&FontTransform::Rotate180, 3, 1), (-3, -1));
        assert_eq!(rotate(&FontTransform::None, 3, 1), (3, 1));
    }
}
