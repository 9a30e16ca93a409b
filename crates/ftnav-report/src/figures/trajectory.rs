//! Example trajectories over the maze, with the three sensor cones at some reading poses.
//!
//! Each trajectory has its own colour: its path, a hollow circle at the start, a cross
//! where it ended in a collision, and translucent sectors for the right, front and left
//! cones at every `cone_every`-th pose where the policy read its sensors. A sector reaches
//! out to the cone's true range (the exact nearest wall inside it), capped at
//! `cone_cap` metres so that long open readings do not cover the picture. Both axes are in
//! metres at equal scale.

use super::common::{
    check_non_empty, draw_heading, draw_map_axes, map_plot_height, map_view, render, series_colour,
    tick, wall_elements, DrawResult, Figure, FigureError, Plot, FONT, TICK_PX, TITLE_PX,
};
use ftnav_learn::eval::Trajectory;
use ftnav_sim::geom::{Aabb, Pose};
use ftnav_sim::sensor::{cone_range, robot_cones, SensorConfig};
use ftnav_sim::world::QueryScratch;
use ftnav_sim::World;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// How trajectories and their sensor cones are drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectoryStyle {
    /// Cones are drawn at every `cone_every`-th reading pose, from the first; 0 draws none.
    /// Default 10.
    pub cone_every: usize,
    /// Longest sector drawn (metres), > 0. Default 1.0.
    pub cone_cap: f64,
    /// Distance of the sensors from the robot centre (metres), ≥ 0. Default 0.09 (the
    /// robot radius: sensors on the rim).
    pub mount_radius: f64,
    /// Half the opening angle of a cone (radians), in (0, π/2]. Default 20°.
    pub half_angle: f64,
    /// Sensor range (metres), > 0. Default 4.0.
    pub max_range: f64,
}

impl Default for TrajectoryStyle {
    fn default() -> Self {
        let sensors = SensorConfig::default();
        TrajectoryStyle {
            cone_every: 10,
            cone_cap: 1.0,
            mount_radius: 0.09,
            half_angle: sensors.half_angle(),
            max_range: sensors.max_range,
        }
    }
}

impl TrajectoryStyle {
    fn validate(&self) -> Result<(), FigureError> {
        let bad = |message: String| {
            Err(FigureError::Invalid {
                what: "trajectory style",
                message,
            })
        };
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !ok(self.cone_cap) || !ok(self.max_range) {
            return bad(format!(
                "cone_cap and max_range must be positive, got {} and {}",
                self.cone_cap, self.max_range
            ));
        }
        if !(ok(self.half_angle) && self.half_angle <= std::f64::consts::FRAC_PI_2) {
            return bad(format!(
                "half_angle must be in (0, π/2], got {}",
                self.half_angle
            ));
        }
        if !(self.mount_radius.is_finite() && self.mount_radius >= 0.0) {
            return bad(format!(
                "mount_radius must be ≥ 0, got {}",
                self.mount_radius
            ));
        }
        Ok(())
    }
}

/// A label for a trajectory: its episode index and how it ended.
pub fn episode_label(t: &Trajectory) -> String {
    let end = if t.collided { "collided" } else { "survived" };
    format!("episode {} ({end})", t.index)
}

const WIDTH: u32 = 1000;
const HEAD_H: u32 = 44;
const Y_AREA: u32 = 55;
const X_AREA: u32 = 50;
const RIGHT: u32 = 15;
const LEGEND_AREA: u32 = 200;
/// Points along the arc of a sector.
const ARC_POINTS: usize = 12;

struct TrajectoryPlot<'a> {
    title: String,
    world: &'a World,
    paths: Vec<(String, &'a Trajectory)>,
    sectors: Vec<Vec<Vec<(f64, f64)>>>,
    cone_note: String,
    view: Aabb,
    plot_h: u32,
}

/// Draws `trajectories` (label, trajectory) over the walls of `world`.
pub fn trajectories(
    dir: &Path,
    stem: &str,
    title: &str,
    world: &World,
    trajectories: &[(&str, &Trajectory)],
    style: &TrajectoryStyle,
) -> Result<Figure, FigureError> {
    check_non_empty("trajectories", trajectories)?;
    style.validate()?;
    for (_, t) in trajectories {
        check_non_empty("trajectory poses", &t.poses)?;
        let finite = |p: &[f64; 3]| p.iter().all(|v| v.is_finite());
        if !t.poses.iter().chain(&t.readings_at).all(finite) {
            return Err(FigureError::NonFinite {
                what: "trajectory poses",
            });
        }
    }
    let view = map_view(world);
    let plot = TrajectoryPlot {
        title: title.to_owned(),
        world,
        paths: trajectories
            .iter()
            .map(|(l, t)| ((*l).to_owned(), *t))
            .collect(),
        sectors: trajectories
            .iter()
            .map(|(_, t)| sectors(world, t, style))
            .collect(),
        cone_note: cone_note(style),
        view,
        plot_h: map_plot_height(&view, WIDTH - LEGEND_AREA - Y_AREA - RIGHT),
    };
    render(dir, stem, &plot)
}

fn cone_note(style: &TrajectoryStyle) -> String {
    if style.cone_every == 0 {
        return "x (m)".to_owned();
    }
    let every = match style.cone_every {
        1 => "every reading".to_owned(),
        n => format!("every {} reading", ordinal(n)),
    };
    format!(
        "x (m); sensor cones at {every}, out to the true range (at most {} m)",
        tick(style.cone_cap)
    )
}

/// `n` with its English ordinal suffix: 2nd, 11th, 23rd.
fn ordinal(n: usize) -> String {
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

/// The sector polygons (apex, arc) of the cones drawn for `t`.
fn sectors(world: &World, t: &Trajectory, style: &TrajectoryStyle) -> Vec<Vec<(f64, f64)>> {
    if style.cone_every == 0 {
        return Vec::new();
    }
    let mut scratch = QueryScratch::new();
    let mut out = Vec::new();
    for p in t.readings_at.iter().step_by(style.cone_every) {
        let pose = Pose::new(p[0], p[1], p[2]);
        let cones = robot_cones(&pose, style.mount_radius, style.half_angle, style.max_range);
        for cone in &cones {
            let r = cone_range(world, cone, &mut scratch).min(style.cone_cap);
            let apex = cone.apex();
            let mut poly = vec![(apex.x, apex.y)];
            for k in 0..=ARC_POINTS {
                let f = k as f64 / ARC_POINTS as f64;
                let a = cone.direction() - cone.half_angle() + 2.0 * cone.half_angle() * f;
                poly.push((apex.x + r * a.cos(), apex.y + r * a.sin()));
            }
            out.push(poly);
        }
    }
    out
}

impl Plot for TrajectoryPlot<'_> {
    fn size(&self) -> (u32, u32) {
        (WIDTH, HEAD_H + self.plot_h + X_AREA)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (head, rest) = root.split_vertically(HEAD_H);
        draw_heading(&head, &self.title, TITLE_PX)?;
        let (map, legend) = rest.split_horizontally(WIDTH - LEGEND_AREA);
        let v = self.view;
        let mut chart = ChartBuilder::on(&map)
            .margin_right(RIGHT)
            .x_label_area_size(X_AREA)
            .y_label_area_size(Y_AREA)
            .build_cartesian_2d(v.min.x..v.max.x, v.min.y..v.max.y)?;
        draw_map_axes(&mut chart, self.cone_note.as_str())?;
        chart.draw_series(wall_elements(self.world))?;
        for (i, sectors) in self.sectors.iter().enumerate() {
            let colour = series_colour(i);
            chart.draw_series(
                sectors
                    .iter()
                    .map(|s| Polygon::new(s.clone(), colour.mix(0.16).filled())),
            )?;
            chart.draw_series(sectors.iter().map(|s| {
                let mut closed = s.clone();
                closed.push(s[0]);
                PathElement::new(closed, colour.mix(0.45).stroke_width(1))
            }))?;
        }
        for (i, (_, t)) in self.paths.iter().enumerate() {
            let colour = series_colour(i);
            let points: Vec<(f64, f64)> = t.poses.iter().map(|p| (p[0], p[1])).collect();
            chart.draw_series(std::iter::once(PathElement::new(
                points.clone(),
                colour.stroke_width(2),
            )))?;
            let start = points[0];
            chart.draw_series([
                Circle::new(start, 6, WHITE.filled()),
                Circle::new(start, 6, colour.stroke_width(3)),
            ])?;
            if t.collided {
                let end = points[points.len() - 1];
                chart.draw_series(std::iter::once(Cross::new(end, 7, colour.stroke_width(3))))?;
            }
        }
        self.draw_legend(&legend)
    }
}

impl TrajectoryPlot<'_> {
    fn draw_legend<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let text =
            TextStyle::from((FONT, TICK_PX).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
        let mut y = 14;
        for (i, (label, _)) in self.paths.iter().enumerate() {
            let colour = series_colour(i);
            area.draw(&PathElement::new(
                vec![(6, y), (30, y)],
                colour.stroke_width(3),
            ))?;
            area.draw(&Text::new(label.clone(), (38, y), text.clone()))?;
            y += 22;
        }
        y += 10;
        area.draw(&Circle::new((18, y), 6, BLACK.stroke_width(3)))?;
        area.draw(&Text::new("start", (38, y), text.clone()))?;
        y += 22;
        area.draw(&Cross::new((18, y), 7, BLACK.stroke_width(3)))?;
        area.draw(&Text::new("collision", (38, y), text.clone()))?;
        y += 22;
        let sector = vec![(8, y + 8), (30, y - 2), (26, y - 10), (8, y + 8)];
        area.draw(&Polygon::new(sector.clone(), BLACK.mix(0.16).filled()))?;
        area.draw(&Text::new("sensor cone", (38, y), text))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::testutil::{check_figure, small_world};

    fn zigzag(index: u32, collided: bool) -> Trajectory {
        let poses: Vec<[f64; 3]> = (0..=40)
            .map(|k| {
                let s = f64::from(k) / 40.0;
                [0.2 + 0.7 * s, 0.3 + 0.2 * (s * 9.0).sin().abs(), 0.3]
            })
            .collect();
        Trajectory {
            maze_seed: 1,
            index,
            collided,
            readings_at: poses.iter().step_by(4).copied().collect(),
            poses,
        }
    }

    #[test]
    fn sectors_stop_at_the_wall_or_the_cap() {
        let world = small_world();
        let t = Trajectory {
            readings_at: vec![[0.5, 0.5, 0.0]],
            ..zigzag(0, false)
        };
        let style = TrajectoryStyle::default();
        let s = sectors(&world, &t, &style);
        assert_eq!(s.len(), 3);
        assert_eq!(s[0].len(), ARC_POINTS + 2);
        let reach = |poly: &Vec<(f64, f64)>| {
            let (ax, ay) = poly[0];
            poly[1..]
                .iter()
                .map(|(x, y)| (x - ax).hypot(y - ay))
                .fold(0.0, f64::max)
        };
        // Front: the divider at x = 1 is 0.41 m ahead of the apex at x = 0.59.
        assert!((reach(&s[1]) - 0.41).abs() < 0.02, "{}", reach(&s[1]));
        // Right and left: walls 0.41 m away as well; no sector exceeds the cap.
        assert!(s.iter().all(|p| reach(p) <= style.cone_cap + 1e-9));
        let none = TrajectoryStyle {
            cone_every: 0,
            ..style
        };
        assert!(sectors(&world, &t, &none).is_empty());
    }

    #[test]
    fn trajectory_figure_has_labels_markers_and_cones() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (zigzag(3, true), zigzag(4, false));
        let fig = trajectories(
            dir.path(),
            "traj",
            "Trajectories <simple>",
            &small_world(),
            &[(&episode_label(&a), &a), (&episode_label(&b), &b)],
            &TrajectoryStyle::default(),
        )
        .unwrap();
        let view = map_view(&small_world());
        let size = (
            WIDTH,
            HEAD_H + map_plot_height(&view, WIDTH - LEGEND_AREA - Y_AREA - RIGHT) + X_AREA,
        );
        check_figure(
            &fig,
            size,
            &[
                "Trajectories &lt;simple&gt;",
                "episode 3 (collided)",
                "episode 4 (survived)",
                "y (m)",
                "every 10th reading",
                "at most 1 m",
                "collision",
                "<polygon",
            ],
        );
    }

    #[test]
    fn ordinals() {
        let got: Vec<String> = [2, 3, 4, 10, 11, 12, 13, 21, 22, 101].map(ordinal).to_vec();
        let want = [
            "2nd", "3rd", "4th", "10th", "11th", "12th", "13th", "21st", "22nd", "101st",
        ];
        assert_eq!(got, want);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let (p, w, s) = (dir.path(), small_world(), TrajectoryStyle::default());
        assert!(matches!(
            trajectories(p, "t", "t", &w, &[], &s),
            Err(FigureError::Empty { .. })
        ));
        let empty = Trajectory {
            poses: vec![],
            ..zigzag(0, false)
        };
        assert!(matches!(
            trajectories(p, "t", "t", &w, &[("e", &empty)], &s),
            Err(FigureError::Empty { .. })
        ));
        let mut nan = zigzag(0, false);
        nan.poses[3][1] = f64::NAN;
        assert!(matches!(
            trajectories(p, "t", "t", &w, &[("n", &nan)], &s),
            Err(FigureError::NonFinite { .. })
        ));
        let ok = zigzag(0, false);
        let wide = TrajectoryStyle {
            half_angle: 2.0,
            ..s.clone()
        };
        let capless = TrajectoryStyle { cone_cap: 0.0, ..s };
        for bad in [wide, capless] {
            assert!(matches!(
                trajectories(p, "t", "t", &w, &[("o", &ok)], &bad),
                Err(FigureError::Invalid { .. })
            ));
        }
    }
}
