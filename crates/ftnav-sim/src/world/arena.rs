//! The paper's real test arena, user maps read from a file, and [`WorldSpec`], which says
//! which world an episode runs in.
//!
//! # Arena geometry
//! The arena is the box `[0, 1.6] × [0, 2]` (metres). Its fixed start pose
//! ([`arena_start_pose`]) is centred in x, 0.4 m above the bottom wall, heading +y (along
//! the 2 m side). The obstacle variant adds a 0.2 m square, centred on the start heading,
//! whose near face is 0.5 m in front of the robot centre: the square `[0.7, 0.9] × [0.9, 1.1]`.
//!
//! # Map files
//! A map is a TOML file; unknown keys are rejected:
//!
//! ```toml
//! name = "two rooms"            # optional
//! start = [0.5, 0.5, 90.0]      # optional: x (m), y (m), heading (degrees, CCW from +x)
//! walls = [                     # required, at least one: [x1, y1, x2, y2] in metres
//!   [0.0, 0.0, 4.0, 0.0],
//!   [4.0, 0.0, 4.0, 2.0],
//!   [4.0, 2.0, 0.0, 2.0],
//!   [0.0, 2.0, 0.0, 0.0],
//!   [2.0, 0.0, 2.1, 1.2],       # walls may have any orientation
//! ]
//! ```

use crate::files::InputError;
use crate::geom::{Pose, Segment, Vec2};
use crate::names::UnknownName;
use crate::world::maze::{Maze, MazeConfig};
use crate::world::{World, WorldError, MAX_COORDINATE};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use thiserror::Error;

/// Width (x) of the paper's real test arena (metres).
pub const ARENA_WIDTH: f64 = 1.6;
/// Height (y) of the paper's real test arena (metres).
pub const ARENA_HEIGHT: f64 = 2.0;
/// Distance of the arena start position from the bottom wall (metres).
pub const ARENA_START_Y: f64 = 0.4;
/// Side of the square obstacle of the arena experiment (metres).
pub const OBSTACLE_SIDE: f64 = 0.2;
/// Distance from the start pose's robot centre to the obstacle's near face (metres).
pub const OBSTACLE_GAP: f64 = 0.5;

/// The four walls of the box `[0, width] × [0, height]`, counter-clockwise from the bottom.
fn box_walls(width: f64, height: f64) -> [Segment; 4] {
    assert!(
        width.is_finite() && width > 0.0 && height.is_finite() && height > 0.0,
        "box sides must be finite and positive, got {width} × {height}"
    );
    let p = [
        Vec2::new(0.0, 0.0),
        Vec2::new(width, 0.0),
        Vec2::new(width, height),
        Vec2::new(0.0, height),
    ];
    [0, 1, 2, 3].map(|i| Segment::new(p[i], p[(i + 1) % 4]))
}

/// An empty box `[0, width] × [0, height]` (four walls).
///
/// # Panics
/// If a side is not finite and positive.
pub fn box_arena(width: f64, height: f64) -> World {
    World::new(box_walls(width, height).to_vec()).expect("box walls are valid")
}

/// The fixed start of the arena experiments: `(0.8, 0.4)`, heading +y (π/2).
pub fn arena_start_pose() -> Pose {
    Pose::new(ARENA_WIDTH / 2.0, ARENA_START_Y, FRAC_PI_2)
}

/// The box `[0, width] × [0, height]` with a square obstacle of side `side` in front of
/// `start`: centred on the line of the start heading, its faces square to that heading and its
/// near face `gap` metres ahead of the robot centre (8 walls in all).
///
/// # Panics
/// If a size is not finite and positive.
pub fn box_with_obstacle(width: f64, height: f64, start: Pose, gap: f64, side: f64) -> World {
    assert!(
        gap.is_finite() && gap > 0.0 && side.is_finite() && side > 0.0,
        "obstacle gap and side must be finite and positive, got {gap} and {side}"
    );
    let ahead = Vec2::from_angle(start.theta);
    let across = ahead.perp() * (side / 2.0);
    let near = start.position() + ahead * gap;
    let far = near + ahead * side;
    let p = [near - across, near + across, far + across, far - across];
    let mut walls = box_walls(width, height).to_vec();
    walls.extend((0..4).map(|i| Segment::new(p[i], p[(i + 1) % 4])));
    World::new(walls).expect("obstacle walls are valid")
}

/// The paper's arena with its obstacle: [`box_with_obstacle`] with [`ARENA_WIDTH`],
/// [`ARENA_HEIGHT`], [`arena_start_pose`], [`OBSTACLE_GAP`] and [`OBSTACLE_SIDE`].
pub fn arena_with_obstacle() -> World {
    box_with_obstacle(
        ARENA_WIDTH,
        ARENA_HEIGHT,
        arena_start_pose(),
        OBSTACLE_GAP,
        OBSTACLE_SIDE,
    )
}

/// A map read from a file.
#[derive(Clone, Debug)]
pub struct MapFile {
    /// The map's name, if it gives one.
    pub name: Option<String>,
    /// Its walls.
    pub world: World,
    /// Its start pose, if it gives one (heading converted to radians).
    pub start: Option<Pose>,
}

/// Errors reading a map file; each names the file.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MapError {
    /// The file could not be read.
    #[error("cannot read map file {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why it could not be read.
        #[source]
        source: InputError,
    },
    /// The file is not a valid map (TOML syntax, unknown key, wrong type or missing `walls`).
    #[error("map file {path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// The parser's message, with line and column.
        message: String,
    },
    /// The `walls` list is empty.
    #[error("map file {path}: `walls` is empty, a map needs at least one wall")]
    NoWalls {
        /// The file.
        path: String,
    },
    /// A wall has a non-finite coordinate.
    #[error("map file {path}: walls[{index}] has a non-finite coordinate")]
    NonFiniteWall {
        /// The file.
        path: String,
        /// Index of the wall in `walls` (from 0).
        index: usize,
    },
    /// A wall has zero length.
    #[error("map file {path}: walls[{index}] has zero length")]
    ZeroLengthWall {
        /// The file.
        path: String,
        /// Index of the wall in `walls` (from 0).
        index: usize,
    },
    /// The start pose is not three finite numbers within the limits.
    #[error("map file {path}: `start` must be three finite numbers [x, y, heading_deg] with |x|, |y| ≤ {MAX_COORDINATE} m and |heading_deg| ≤ {MAX_HEADING_DEG}")]
    BadStart {
        /// The file.
        path: String,
    },
    /// A wall is not four numbers.
    #[error(
        "map file {path}: walls[{index}] must be four numbers [x1, y1, x2, y2], it has {found}"
    )]
    WallLength {
        /// The file.
        path: String,
        /// Index of the wall in `walls` (from 0).
        index: usize,
        /// How many numbers it has.
        found: usize,
    },
    /// A wall lies beyond the coordinate limit.
    #[error("map file {path}: walls[{index}] has a coordinate beyond ±{MAX_COORDINATE} m")]
    WallOutOfBounds {
        /// The file.
        path: String,
        /// Index of the wall in `walls` (from 0).
        index: usize,
    },
    /// The map exceeds a size limit.
    #[error("map file {path}: {source}")]
    TooLarge {
        /// The file.
        path: String,
        /// Which limit, and by how much ([`WorldError::TooLarge`]).
        #[source]
        source: WorldError,
    },
    /// The robot cannot start in the map: its fixed start touches a wall, or no random
    /// start position is clear of the walls.
    #[error("map file {path}: {message}")]
    NoStart {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// Largest absolute start heading in a map file (degrees).
pub const MAX_HEADING_DEG: f64 = 3600.0;

/// The map file layout (see the module docs).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMap {
    name: Option<String>,
    // Vectors, not arrays: serde's arrays ignore extra elements in TOML.
    start: Option<Vec<f64>>,
    walls: Vec<Vec<f64>>,
}

/// Reads a map file (format in the module docs).
pub fn load_map(path: &Path) -> Result<MapFile, MapError> {
    let text = crate::files::read_input(path, crate::files::MAX_TEXT_INPUT_BYTES).map_err(|e| {
        MapError::Io {
            path: path.display().to_string(),
            source: e,
        }
    })?;
    parse_map(&text, &path.display().to_string())
}

/// Parses the text of a map file; `source` names it in errors.
pub fn parse_map(text: &str, source: &str) -> Result<MapFile, MapError> {
    let path = source.to_string();
    let raw: RawMap = toml::from_str(text).map_err(|e| MapError::Parse {
        path: path.clone(),
        message: e.to_string().trim_end().replace('\n', " "),
    })?;
    let start = match raw.start.as_deref() {
        Some(&[x, y, heading])
            if [x, y, heading].iter().all(|v| v.is_finite())
                && x.abs() <= MAX_COORDINATE
                && y.abs() <= MAX_COORDINATE
                && heading.abs() <= MAX_HEADING_DEG =>
        {
            Some(Pose::new(x, y, heading.to_radians()))
        }
        Some(_) => return Err(MapError::BadStart { path }),
        None => None,
    };
    let walls = raw
        .walls
        .iter()
        .enumerate()
        .map(|(index, w)| match w[..] {
            [x1, y1, x2, y2] => Ok(Segment::new(Vec2::new(x1, y1), Vec2::new(x2, y2))),
            _ => Err(MapError::WallLength {
                path: path.clone(),
                index,
                found: w.len(),
            }),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let world = World::new(walls).map_err(|e| match e {
        WorldError::Empty => MapError::NoWalls { path: path.clone() },
        WorldError::NonFinite { index } => MapError::NonFiniteWall {
            path: path.clone(),
            index,
        },
        WorldError::Degenerate { index } => MapError::ZeroLengthWall {
            path: path.clone(),
            index,
        },
        WorldError::OutOfBounds { index } => MapError::WallOutOfBounds {
            path: path.clone(),
            index,
        },
        e @ WorldError::TooLarge { .. } => MapError::TooLarge {
            path: path.clone(),
            source: e,
        },
    })?;
    Ok(MapFile {
        name: raw.name,
        world,
        start,
    })
}

/// Which world an episode runs in.
///
/// In TOML, `kind = "maze"` (the default), `kind = "arena"`, `kind = "arena-obstacle"` or
/// `kind = "file"` with `path = "maps/room.toml"` (relative paths are taken from the working
/// directory).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum WorldSpec {
    /// A random perfect maze drawn from the episode's seed (shape from [`MazeConfig`]).
    #[default]
    Maze,
    /// The paper's empty 1.6 m × 2 m arena ([`box_arena`]), fixed start [`arena_start_pose`].
    Arena,
    /// The arena with the obstacle in front of the start ([`arena_with_obstacle`]), fixed
    /// start [`arena_start_pose`].
    ArenaObstacle,
    /// A map file (see the module docs), with its own start if it gives one.
    File {
        /// Path of the map file.
        path: PathBuf,
    },
}

impl WorldSpec {
    /// Builds the world; `seed` only matters for mazes. Files are read on every call, so
    /// build fixed worlds once and share them.
    pub fn build(&self, maze: &MazeConfig, seed: u64) -> Result<World, MapError> {
        self.build_with_start(maze, seed).map(|(world, _)| world)
    }

    /// Builds the world and its fixed start pose (see [`WorldSpec::fixed_start`]), reading a
    /// map file once for both.
    pub fn build_with_start(
        &self,
        maze: &MazeConfig,
        seed: u64,
    ) -> Result<(World, Option<Pose>), MapError> {
        Ok(match self {
            WorldSpec::Maze => (Maze::generate(maze, seed).to_world(), None),
            WorldSpec::Arena => (
                box_arena(ARENA_WIDTH, ARENA_HEIGHT),
                Some(arena_start_pose()),
            ),
            WorldSpec::ArenaObstacle => (arena_with_obstacle(), Some(arena_start_pose())),
            WorldSpec::File { path } => {
                let map = load_map(path)?;
                (map.world, map.start)
            }
        })
    }

    /// The start pose every episode in this world uses, or `None` if starts are drawn at
    /// random: the arenas start at [`arena_start_pose`], a map file at its `start` (reading
    /// the file; a file that cannot be read gives `None`, and [`WorldSpec::build`] reports
    /// the error), mazes never have a fixed start.
    pub fn fixed_start(&self) -> Option<Pose> {
        match self {
            WorldSpec::Maze => None,
            WorldSpec::Arena | WorldSpec::ArenaObstacle => Some(arena_start_pose()),
            WorldSpec::File { path } => load_map(path).ok().and_then(|m| m.start),
        }
    }

    /// Whether this is a random maze, the only world that changes with the seed.
    pub fn is_maze(&self) -> bool {
        matches!(self, WorldSpec::Maze)
    }
}

impl WorldSpec {
    /// The names of the built-in worlds, in declaration order.
    pub const NAMES: [&'static str; 3] = ["maze", "arena", "arena-obstacle"];

    /// What [`WorldSpec::from_str`] accepts, for its error.
    const VALID: [&'static str; 4] = ["maze", "arena", "arena-obstacle", "a map file (FILE.toml)"];
}

impl FromStr for WorldSpec {
    type Err = UnknownName;

    /// A built-in world by name ([`WorldSpec::NAMES`]), or a map file: a path that ends in
    /// `.toml` or names an existing file.
    fn from_str(text: &str) -> Result<Self, UnknownName> {
        const BUILT_IN: [WorldSpec; 3] =
            [WorldSpec::Maze, WorldSpec::Arena, WorldSpec::ArenaObstacle];
        if let Some(i) = WorldSpec::NAMES.iter().position(|n| *n == text) {
            return Ok(BUILT_IN[i].clone());
        }
        if text.ends_with(".toml") || Path::new(text).is_file() {
            return Ok(WorldSpec::File {
                path: PathBuf::from(text),
            });
        }
        Err(UnknownName {
            what: "world kind",
            name: text.to_string(),
            valid: &WorldSpec::VALID,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicU32, Ordering};

    /// Writes `text` to a fresh file under the temp dir and returns its path.
    fn temp_map(text: &str) -> PathBuf {
        static COUNTER: AtomicU32 = AtomicU32::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path =
            std::env::temp_dir().join(format!("ftnav-arena-test-{}-{n}.toml", std::process::id()));
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn world_specs_read_from_names_and_map_paths() {
        assert_eq!("maze".parse(), Ok(WorldSpec::Maze));
        assert_eq!("arena".parse(), Ok(WorldSpec::Arena));
        assert_eq!("arena-obstacle".parse(), Ok(WorldSpec::ArenaObstacle));
        assert_eq!(
            "maps/room.toml".parse(),
            Ok(WorldSpec::File {
                path: PathBuf::from("maps/room.toml")
            })
        );
        let e = "mase".parse::<WorldSpec>().unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown world kind `mase`; valid: maze, arena, arena-obstacle, a map file (FILE.toml)"
        );
    }

    #[test]
    fn box_arena_is_the_papers_box() {
        let w = box_arena(ARENA_WIDTH, ARENA_HEIGHT);
        assert_eq!(w.segments().len(), 4);
        assert_eq!(w.bounds().max, Vec2::new(1.6, 2.0));
        // The centre is 0.8 m from the side walls, 1 m from the others.
        assert!((w.clearance(Vec2::new(0.8, 1.0)) - 0.8).abs() < 1e-12);
    }

    #[test]
    fn start_pose_is_centred_and_heads_up() {
        let p = arena_start_pose();
        assert_eq!((p.x, p.y), (0.8, 0.4));
        assert!((p.theta - FRAC_PI_2).abs() < 1e-15);
        // Clear of the walls by more than the robot radius (0.09 m): 0.4 m to the bottom.
        assert!((box_arena(1.6, 2.0).clearance(p.position()) - 0.4).abs() < 1e-12);
    }

    #[test]
    fn obstacle_near_face_is_half_a_metre_ahead() {
        let w = arena_with_obstacle();
        assert_eq!(w.segments().len(), 8);
        let start = arena_start_pose().position();
        // The obstacle is the square [0.7, 0.9] × [0.9, 1.1]: its near face is at y = 0.9.
        assert!(
            (w.clearance(start) - 0.4).abs() < 1e-12,
            "the bottom wall is nearer"
        );
        let obstacle = &w.segments()[4..];
        let nearest = obstacle
            .iter()
            .map(|s| s.distance_to(start))
            .fold(f64::INFINITY, f64::min);
        assert!((nearest - 0.5).abs() < 1e-12, "{nearest}");
        let b = obstacle
            .iter()
            .skip(1)
            .fold(obstacle[0].aabb(), |b, s| b.union(&s.aabb()));
        for (got, want) in [
            (b.min.x, 0.7),
            (b.min.y, 0.9),
            (b.max.x, 0.9),
            (b.max.y, 1.1),
        ] {
            assert!((got - want).abs() < 1e-12, "{b:?}");
        }
    }

    #[test]
    fn obstacle_follows_a_slanted_heading() {
        // Heading 45° from (1, 1): the near-face centre is at (1 + 0.5/√2, 1 + 0.5/√2).
        let start = Pose::new(1.0, 1.0, std::f64::consts::FRAC_PI_4);
        let w = box_with_obstacle(4.0, 4.0, start, 0.5, 0.2);
        let obstacle = &w.segments()[4..];
        let k = 0.5 / 2f64.sqrt();
        let face_centre = Vec2::new(1.0 + k, 1.0 + k);
        assert!(obstacle[0].distance_to(face_centre) < 1e-12);
        assert!((obstacle[0].length() - 0.2).abs() < 1e-12);
        let nearest = obstacle
            .iter()
            .map(|s| s.distance_to(start.position()))
            .fold(f64::INFINITY, f64::min);
        assert!((nearest - 0.5).abs() < 1e-12);
    }

    #[test]
    fn map_file_round_trip() {
        let path = temp_map(
            "name = \"room\"\nstart = [0.5, 0.25, 90.0]\nwalls = [[0, 0, 2, 0], [2, 0, 2, 1], [2.0, 1.0, 0.0, 1.0], [0, 1, 0, 0]]\n",
        );
        let map = load_map(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(map.name.as_deref(), Some("room"));
        assert_eq!(map.world.segments().len(), 4);
        assert_eq!(map.world.segments()[2].a, Vec2::new(2.0, 1.0));
        let s = map.start.unwrap();
        assert_eq!((s.x, s.y), (0.5, 0.25));
        assert!((s.theta - FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn map_errors_name_the_file_and_the_problem() {
        let missing = std::env::temp_dir().join("ftnav-no-such-map-file.toml");
        let e = load_map(&missing).unwrap_err();
        assert!(matches!(e, MapError::Io { .. }), "{e}");
        assert!(e.to_string().contains("ftnav-no-such-map-file.toml"), "{e}");

        let cases: [(&str, &str); 6] = [
            ("walls = []", "`walls` is empty"),
            (
                "walls = [[0, 0, 1, 0], [1, 1, 1, 1]]",
                "walls[1] has zero length",
            ),
            ("walls = [[0, 0, 1, nan]]", "walls[0] has a non-finite"),
            ("walls = [[0, 0, 1, 0]]\ncolour = 3", "colour"),
            (
                "name = \"x\"\nwalls = [[0, 0, 1]]",
                "walls[0] must be four numbers",
            ),
            ("walls = [[0, 0, 1, 0]]\nstart = [0, 0, inf]", "`start`"),
        ];
        for (text, needle) in cases {
            let path = temp_map(text);
            let e = load_map(&path).unwrap_err();
            std::fs::remove_file(&path).unwrap();
            let msg = e.to_string();
            assert!(msg.contains(&path.display().to_string()), "{msg}");
            assert!(msg.contains(needle), "{text:?}: {msg}");
        }
        let e = parse_map("name = \"x\"", "inline").unwrap_err();
        assert!(e.to_string().contains("walls"), "{e}");
    }

    #[test]
    fn world_spec_parses_and_builds() {
        #[derive(Deserialize)]
        struct Holder {
            world: WorldSpec,
        }
        let parse = |s: &str| toml::from_str::<Holder>(s).map(|h| h.world);
        assert_eq!(parse("[world]\nkind = \"maze\"").unwrap(), WorldSpec::Maze);
        assert_eq!(
            parse("[world]\nkind = \"arena-obstacle\"").unwrap(),
            WorldSpec::ArenaObstacle
        );
        assert_eq!(
            parse("[world]\nkind = \"file\"\npath = \"a.toml\"").unwrap(),
            WorldSpec::File {
                path: PathBuf::from("a.toml")
            }
        );
        assert!(parse("[world]\nkind = \"ocean\"").is_err());
        assert!(parse("[world]\nkind = \"file\"\npath = \"a\"\nzoom = 2").is_err());
        assert_eq!(WorldSpec::default(), WorldSpec::Maze);

        let maze = MazeConfig::default();
        let a = WorldSpec::Maze.build(&maze, 3).unwrap();
        let b = WorldSpec::Maze.build(&maze, 3).unwrap();
        let c = WorldSpec::Maze.build(&maze, 4).unwrap();
        assert_eq!(a.segments(), b.segments());
        assert_ne!(a.segments(), c.segments());
        assert!(WorldSpec::Maze.fixed_start().is_none());
        assert!(WorldSpec::Maze.is_maze() && !WorldSpec::Arena.is_maze());
        assert_eq!(WorldSpec::Arena.fixed_start(), Some(arena_start_pose()));
        assert_eq!(
            WorldSpec::ArenaObstacle
                .build(&maze, 0)
                .unwrap()
                .segments()
                .len(),
            8
        );

        let path = temp_map("walls = [[0, 0, 1, 0]]\nstart = [0.5, 0.5, 0]");
        let spec = WorldSpec::File { path: path.clone() };
        let (w, start) = spec.build_with_start(&maze, 0).unwrap();
        assert_eq!(spec.fixed_start(), start);
        assert_eq!(start, Some(Pose::new(0.5, 0.5, 0.0)));
        assert_eq!(w.segments().len(), 1);
        std::fs::remove_file(&path).unwrap();
        assert!(matches!(spec.build(&maze, 0), Err(MapError::Io { .. })));
        assert_eq!(spec.fixed_start(), None);
    }
}
