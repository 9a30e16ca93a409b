//! Checks shared by the figure tests, and the sample inputs of [`crate::samples`].

use super::Figure;
pub use crate::samples::{entry, small_world};
use std::path::Path;

/// Checks the SVG text and both files of `fig`: well-formed ends, the given texts present
/// (as they appear after XML escaping), a PNG of `size` that is not one flat colour.
pub fn check_figure(fig: &Figure, size: (u32, u32), texts: &[&str]) {
    let svg = fig.svg.trim();
    assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(80)]);
    assert!(svg.ends_with("</svg>"));
    for t in texts {
        assert!(svg.contains(t), "the SVG lacks {t:?}");
    }
    assert!(svg.contains("font-family=\"sans-serif\""));
    let on_disk = std::fs::read_to_string(&fig.svg_path).unwrap();
    assert_eq!(on_disk, fig.svg);
    check_png(&fig.png_path, size);
}

/// Decodes the PNG at `path` and checks its size and that it has more than one colour.
pub fn check_png(path: &Path, size: (u32, u32)) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), size);
    let px = info.color_type.samples();
    let pixels: Vec<&[u8]> = buf[..info.buffer_size()].chunks(px).collect();
    assert!(
        pixels.iter().any(|p| *p != pixels[0]),
        "the PNG is a single colour"
    );
    let non_white = pixels.iter().filter(|p| p.iter().any(|&c| c < 200)).count();
    assert!(
        non_white > 500,
        "the PNG has almost nothing drawn: {non_white} pixels"
    );
}
