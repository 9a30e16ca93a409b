//! Small synthetic inputs and checks shared by the figure tests.

use super::Figure;
use crate::results::{Distribution, Histogram, MeanMedian, ResultEntry, StepsSurvived};
use ftnav_sim::{Segment, Vec2, World};
use std::path::Path;

/// A 2 m × 1 m box of two 1 m cells, split by a wall with a 0.4 m opening at the top.
pub fn small_world() -> World {
    let s = |ax, ay, bx, by| Segment::new(Vec2::new(ax, ay), Vec2::new(bx, by));
    World::new(vec![
        s(0.0, 0.0, 2.0, 0.0),
        s(2.0, 0.0, 2.0, 1.0),
        s(2.0, 1.0, 0.0, 1.0),
        s(0.0, 1.0, 0.0, 0.0),
        s(1.0, 0.0, 1.0, 0.6),
    ])
    .expect("a valid world")
}

/// A made-up entry with the given histogram counts (bins of 10 steps) and survival rate.
pub fn entry(policy: &str, fault: &str, counts: Vec<u64>, survival: f64) -> ResultEntry {
    let episodes = counts.iter().sum::<u64>() as usize;
    let cols = 80;
    let rows = 40;
    let coverage_map = (0..cols * rows)
        .map(|i| ((i % cols) * (i / cols) % 7) as u32)
        .collect();
    ResultEntry {
        policy: policy.to_owned(),
        fault: fault.to_owned(),
        xi: Default::default(),
        detection: Default::default(),
        episodes,
        maze_seeds: vec![1],
        survival_rate: survival,
        survival_ci95: [(survival - 0.08).max(0.0), (survival + 0.07).min(1.0)],
        steps_survived: StepsSurvived {
            mean: 40.0,
            median: 50.0,
            histogram: Histogram {
                bin_width: 10.0,
                counts,
            },
        },
        seconds_survived: MeanMedian {
            mean: 160.0,
            median: 200.0,
        },
        distance_m: Distribution {
            mean: 10.0,
            median: 11.0,
            q1: 8.0,
            q3: 12.0,
            min: 1.0,
            max: 14.0,
        },
        coverage_cells: MeanMedian {
            mean: 9.0,
            median: 9.0,
        },
        map_cells: MeanMedian {
            mean: 120.0,
            median: 110.0,
        },
        net_displacement_m: MeanMedian {
            mean: 2.0,
            median: 1.5,
        },
        mean_return: 100.0,
        coverage_map,
    }
}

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
