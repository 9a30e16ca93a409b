//! The simulator's configuration: [`SimConfig`] and [`EpisodeConfig`] (the other parts live
//! with what they configure: [`MazeConfig`], [`RobotConfig`], [`SensorConfig`],
//! [`RewardConfig`]) and their TOML loading; configuration errors and the range checks
//! shared by every configuration struct live in the leaf [`crate::check`] and are
//! re-exported here.
//!
//! Each configuration struct of the simulator derives serde with unknown fields rejected,
//! has a `Default` that is the paper's setting (each default stated in its doc comment) and
//! a `validate` method that returns a [`ConfigError`] naming the offending field and the
//! allowed range. [`crate::env`] re-exports [`SimConfig`] and [`EpisodeConfig`].

pub use crate::check::{
    check_int, check_positive, check_range, exact_array, load_toml, load_toml_over, parse_toml,
    parse_toml_over, ConfigError,
};
use crate::detect::DetectionConfig;
use crate::env::error::EnvError;
use crate::reward::RewardConfig;
use crate::rng::SimRng;
use crate::robot::RobotConfig;
use crate::sensor::SensorConfig;
use crate::world::maze::MazeConfig;
use crate::world::{arena::MapError, arena::WorldSpec, QueryScratch};
use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Length of an episode and of its steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EpisodeConfig {
    /// Policy steps per episode. Default 60.
    pub max_steps: u32,
    /// Duration of one policy step, seconds. Default 4 (the simple policy's t_mov; the
    /// Braitenberg vehicle uses 1 s and 240 steps).
    pub step_seconds: f64,
    /// Extra clearance of a random start pose beyond the robot radius, metres. Default 0.05.
    pub start_margin: f64,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        EpisodeConfig {
            max_steps: 60,
            step_seconds: 4.0,
            start_margin: crate::world::start::DEFAULT_START_MARGIN,
        }
    }
}

impl EpisodeConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_int("max_steps", self.max_steps.into(), 1, 1_000_000)?;
        check_range("step_seconds", self.step_seconds, 1e-3, 3600.0)?;
        check_range("start_margin", self.start_margin, 0.0, 10.0)
    }
}

/// The whole simulator configuration; `Default` is the paper's setting.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Which world episodes run in. Default: a fresh perfect maze per episode.
    pub world: WorldSpec,
    /// Maze geometry. Default 7 × 7 cells over 8 m × 4 m.
    pub maze: MazeConfig,
    /// The robot.
    pub robot: RobotConfig,
    /// The ultrasonic sensors.
    pub sensors: SensorConfig,
    /// Episode length.
    pub episode: EpisodeConfig,
    /// Reward and coverage grids.
    pub reward: RewardConfig,
    /// Where the policy's working-sensor flags ξ come from, and the online detector.
    /// Default: the detector's ξ̂ (the paper's protocol, the simulator's truth, is
    /// `xi = "oracle"`, which the `paper` training preset sets).
    pub detection: DetectionConfig,
}

impl SimConfig {
    /// Checks every field; the error names the field (dotted path) and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.maze.validate().map_err(|e| e.within("maze"))?;
        self.robot.validate().map_err(|e| e.within("robot"))?;
        self.sensors.validate().map_err(|e| e.within("sensors"))?;
        self.episode.validate().map_err(|e| e.within("episode"))?;
        self.reward.validate().map_err(|e| e.within("reward"))?;
        self.detection.validate().map_err(|e| e.within("detection"))
    }

    /// Checks that episodes can run at all, beyond [`SimConfig::validate`]: the world can be
    /// built (a map file is read and checked against the world limits), and the robot can
    /// start in it — a fixed start (the arenas', or a map file's `start`) must not touch a
    /// wall, and otherwise a random start position with the clearance robot radius +
    /// `episode.start_margin` must exist (one draw of the start sampler in the world of
    /// seed 0; maze corridors all have the same width). Errors name the field or the map
    /// file. Run once before a run starts; [`Env::new`](crate::env::Env::new) does not
    /// repeat it.
    pub fn check_runnable(&self) -> Result<(), EnvError> {
        self.validate()?;
        let (world, fixed) = self.world.build_with_start(&self.maze, 0)?;
        let radius = self.robot.radius;
        let in_file = |message: String| match &self.world {
            WorldSpec::File { path } => EnvError::Map(MapError::NoStart {
                path: path.display().to_string(),
                message,
            }),
            _ => EnvError::Config(ConfigError::invalid("episode.start_margin", message)),
        };
        match fixed {
            Some(p) => {
                let clearance = world.clearance(p.position());
                if crate::collision::overlaps(
                    &world,
                    p.position(),
                    radius,
                    &mut QueryScratch::new(),
                ) {
                    let message = format!(
                        "the start ({}, {}) is {clearance:.3} m from a wall; the robot (radius {radius} m) touches it",
                        p.x, p.y
                    );
                    return Err(match &self.world {
                        WorldSpec::File { .. } => in_file(message),
                        _ => EnvError::Config(ConfigError::invalid("robot.radius", message)),
                    });
                }
            }
            None => {
                let clearance = radius + self.episode.start_margin;
                let mut rng = SimRng::seed_from_u64(0);
                if let Err(e) = crate::world::start::sample_start_pose(&world, clearance, &mut rng)
                {
                    return Err(in_file(format!(
                        "the robot cannot start: {e} (clearance = robot.radius {radius} m + episode.start_margin {} m)",
                        self.episode.start_margin
                    )));
                }
            }
        }
        Ok(())
    }

    /// Loads a configuration from a TOML file (missing fields take their defaults, unknown
    /// fields are rejected) and validates it.
    pub fn from_toml_file(path: &Path) -> Result<Self, ConfigError> {
        let cfg: SimConfig = load_toml(path)?;
        cfg.validate()
            .map_err(|e| in_source(e, &path.display().to_string()))?;
        Ok(cfg)
    }

    /// Parses TOML text over `base` (see [`SimConfig::from_toml_file_over`]) and validates
    /// it; `source` names the text in errors.
    pub fn from_toml_str_over(
        text: &str,
        source: &str,
        base: &SimConfig,
    ) -> Result<Self, ConfigError> {
        let cfg = parse_toml_over(text, source, base)?;
        cfg.validate().map_err(|e| in_source(e, source))?;
        Ok(cfg)
    }

    /// Loads a configuration from a TOML file over `base` (fields the file leaves out keep
    /// `base`'s values; see [`load_toml_over`]) and validates it.
    pub fn from_toml_file_over(path: &Path, base: &SimConfig) -> Result<Self, ConfigError> {
        let cfg = load_toml_over(path, base)?;
        cfg.validate()
            .map_err(|e| in_source(e, &path.display().to_string()))?;
        Ok(cfg)
    }
}

/// A validation error of a file's configuration, with the file's name in front.
fn in_source(e: ConfigError, source: &str) -> ConfigError {
    match e {
        ConfigError::Invalid { .. } => ConfigError::Parse {
            path: source.to_string(),
            message: e.to_string(),
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_checks_name_the_field() {
        assert!(check_range("a.b", 0.5, 0.0, 1.0).is_ok());
        let e = check_range("a.b", 2.0, 0.0, 1.0).unwrap_err();
        assert!(e.to_string().contains("`a.b`"), "{e}");
        assert!(check_range("x", f64::NAN, 0.0, 1.0).is_err());
        assert!(check_positive("x", 0.0, 1.0).is_err());
        assert!(check_int("n", 0, 1, 5).is_err());
        let nested = check_int("n", 9, 1, 5).unwrap_err().within("episode");
        assert!(nested.to_string().contains("`episode.n`"));
    }

    #[test]
    fn an_unreadable_file_keeps_the_system_error_as_its_source() {
        use crate::files::InputError;
        use std::error::Error as _;
        let path = std::env::temp_dir().join("ftnav-no-such-dir/none.toml");
        let e = load_toml::<SimConfig>(&path).unwrap_err();
        let shown = format!("cannot read config file {}: ", path.display());
        assert!(e.to_string().starts_with(&shown), "{e}");
        match e.source().and_then(|s| s.downcast_ref::<InputError>()) {
            Some(InputError::Missing(io)) => {
                assert_eq!(io.kind(), std::io::ErrorKind::NotFound);
                assert_eq!(e.to_string(), format!("{shown}{io}"));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_file_read_over_a_base_keeps_what_it_leaves_out() {
        use crate::env::SimConfig;
        let dir = std::env::temp_dir().join(format!("ftnav-over-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("c.toml");
        std::fs::write(&path, "[reward]\nnew_cell_reward = 3\n").unwrap();
        let mut base = SimConfig::default();
        base.reward.collision_penalty = 200.0;
        base.robot.motion_noise.enabled = false;
        let c = load_toml_over(&path, &base).unwrap();
        assert_eq!(c.reward.new_cell_reward, 3.0);
        assert_eq!(c.reward.collision_penalty, 200.0);
        assert!(!c.robot.motion_noise.enabled);
        std::fs::write(&path, "[reward]\nnew_cel_reward = 3\n").unwrap();
        let e = load_toml_over(&path, &base).unwrap_err().to_string();
        assert!(e.contains("new_cel_reward") && e.contains("c.toml"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
