//! Figures of the report, each written as `<stem>.svg` and `<stem>.png` into a folder.
//!
//! | file | figures |
//! |---|---|
//! | [`histogram`] | steps survived, one series or several side by side |
//! | [`boxplot`] | distance per episode, Tukey whiskers, optional mean markers |
//! | [`heatmap`] | coverage maps with a log colour scale and the maze walls on top |
//! | `png` (private) | the PNG backend, with text laid out from the bundled font |
//! | [`trajectory`] | example trajectories with the sensor cones at some reading poses |
//! | [`training`] | best and mean return per generation, the fine-tuning phase shaded |
//! | [`survival`] | survival rates with Wilson 95 % error bars beside coverage bars |
//! | [`scatter`] | survival against coverage, one point per (policy, fault), hollow where few map cells are visited |
//! | [`grid`] | the policies × faults grid: colour the coverage, text the survival |
//!
//! Every function checks its input first (an empty or inconsistent input is a
//! [`FigureError`], never a panic), then draws the same picture twice: into an SVG string
//! (returned, for inlining into the HTML report; text uses the generic `sans-serif` family
//! so it renders anywhere) and into a PNG of the same pixel size, whose text is rasterised
//! with the bundled DejaVu Sans (no system font is read). Both files are written
//! atomically (a temporary file in the same folder, then a rename).

pub mod boxplot;
mod common;
pub mod grid;
pub mod heatmap;
pub mod histogram;
mod png;
pub mod scatter;
pub mod survival;
pub mod training;
pub mod trajectory;

pub use boxplot::{distance_boxplot, episode_distances};
pub(crate) use common::*;
pub use common::{Figure, FigureError};
pub use grid::outcome_grid;
pub use heatmap::{coverage_heatmap, coverage_heatmaps, CoveragePanel};
pub use histogram::{steps_histogram, steps_histograms};
pub use scatter::survival_coverage;
pub use survival::survival_coverage_bars;
pub use training::{training_curves, TrainingRun};
pub use trajectory::{episode_label, trajectories, TrajectoryStyle};

#[cfg(test)]
pub(crate) mod testutil;

#[cfg(test)]
mod tests {
    use super::common::{check_stem, ensure_font};
    use super::*;
    use ftnav_sim::geom::Aabb;

    #[test]
    fn stems_with_separators_or_dots_are_refused() {
        for stem in ["", ".hidden", "a/b", "a\\b", "a\nb"] {
            assert!(
                matches!(check_stem(stem), Err(FigureError::BadStem { .. })),
                "{stem:?}"
            );
        }
        assert!(check_stem("coverage-simple_1").is_ok());
    }

    #[test]
    fn bundled_font_registers() {
        ensure_font().unwrap();
        ensure_font().unwrap();
    }

    #[test]
    fn ticks_drop_needless_decimals() {
        assert_eq!(tick(10.0), "10");
        assert_eq!(tick(8.5), "8.5");
        assert_eq!(tick(0.126), "0.13");
        assert_eq!(tick(-2.0), "-2");
    }

    #[test]
    fn atomic_write_replaces_the_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.txt");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1);
    }

    #[test]
    fn map_height_keeps_the_aspect_ratio() {
        let view = Aabb::new(
            ftnav_sim::Vec2::new(0.0, 0.0),
            ftnav_sim::Vec2::new(8.0, 4.0),
        );
        assert_eq!(map_plot_height(&view, 800), 400);
    }
}
