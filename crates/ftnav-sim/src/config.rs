//! The simulator's configuration: [`SimConfig`] and [`EpisodeConfig`] (the other parts live
//! with what they configure: [`MazeConfig`], [`RobotConfig`], [`SensorConfig`],
//! [`RewardConfig`]), their TOML loading, configuration errors and the range checks shared
//! by every configuration struct.
//!
//! Each configuration struct of the simulator derives serde with unknown fields rejected,
//! has a `Default` that is the paper's setting (each default stated in its doc comment) and
//! a `validate` method that returns a [`ConfigError`] naming the offending field and the
//! allowed range. [`crate::env`] re-exports [`SimConfig`] and [`EpisodeConfig`].

use crate::detect::DetectionConfig;
use crate::env::EnvError;
use crate::files::InputError;
use crate::reward::RewardConfig;
use crate::rng::SimRng;
use crate::robot::RobotConfig;
use crate::sensor::SensorConfig;
use crate::world::maze::MazeConfig;
use crate::world::{arena::MapError, arena::WorldSpec, QueryScratch};
use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::path::Path;
use thiserror::Error;

/// An invalid or unreadable configuration.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ConfigError {
    /// A field holds a value outside what is allowed.
    #[error("invalid value for `{field}`: {message}")]
    Invalid {
        /// Dotted path of the field, for example `robot.axle_track`.
        field: String,
        /// What is allowed, and what was given.
        message: String,
    },
    /// The configuration file could not be read.
    #[error("cannot read config file {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why it could not be read.
        #[source]
        source: InputError,
    },
    /// The configuration file is not valid TOML for this configuration.
    #[error("config file {path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// The parser's message (names the unknown or mistyped field and its line).
        message: String,
    },
}

impl ConfigError {
    /// An [`ConfigError::Invalid`] for `field`.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        ConfigError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }

    /// The same error with `prefix.` prepended to the field path (for nested structs).
    pub fn within(self, prefix: &str) -> Self {
        match self {
            ConfigError::Invalid { field, message } => ConfigError::Invalid {
                field: format!("{prefix}.{field}"),
                message,
            },
            other => other,
        }
    }
}

/// Checks `lo ≤ value ≤ hi` (and that the value is finite).
pub fn check_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            field,
            format!("must be a number in [{lo}, {hi}], got {value}"),
        ))
    }
}

/// Checks `value > lo` and `value ≤ hi` (and that the value is finite).
pub fn check_positive(field: &str, value: f64, hi: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value > 0.0 && value <= hi {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            field,
            format!("must be a number in (0, {hi}], got {value}"),
        ))
    }
}

/// Checks an integer `lo ≤ value ≤ hi`.
pub fn check_int(field: &str, value: i64, lo: i64, hi: i64) -> Result<(), ConfigError> {
    if value >= lo && value <= hi {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            field,
            format!("must be an integer in [{lo}, {hi}], got {value}"),
        ))
    }
}

/// Reads a configuration file: a regular file of at most
/// [`MAX_TEXT_INPUT_BYTES`](crate::files::MAX_TEXT_INPUT_BYTES).
fn read_config_text(path: &Path) -> Result<String, ConfigError> {
    crate::files::read_input(path, crate::files::MAX_TEXT_INPUT_BYTES).map_err(|e| {
        ConfigError::Io {
            path: path.display().to_string(),
            source: e,
        }
    })
}

/// Reads a TOML file into a configuration struct (unknown fields are rejected by the struct).
pub fn load_toml<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, ConfigError> {
    parse_toml(&read_config_text(path)?, &path.display().to_string())
}

/// Parses TOML text into a configuration struct; `source` names it in errors.
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    source: &str,
) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| ConfigError::Parse {
        path: source.to_string(),
        message: e.to_string().trim_end().replace('\n', " "),
    })
}

/// Reads a TOML file over `base`: the fields the file sets replace those of `base`,
/// tables are merged recursively, and everything the file leaves out keeps `base`'s value.
/// The file is first read on its own, so unknown or mistyped fields are reported with
/// their line.
pub fn load_toml_over<T>(path: &Path, base: &T) -> Result<T, ConfigError>
where
    T: serde::Serialize + serde::de::DeserializeOwned,
{
    parse_toml_over(&read_config_text(path)?, &path.display().to_string(), base)
}

/// [`load_toml_over`] on TOML text; `source` names it in errors.
pub fn parse_toml_over<T>(text: &str, source: &str, base: &T) -> Result<T, ConfigError>
where
    T: serde::Serialize + serde::de::DeserializeOwned,
{
    let _alone: T = parse_toml(text, source)?;
    let parse_error = |message: String| ConfigError::Parse {
        path: source.to_string(),
        message,
    };
    let over: toml::Table = toml::from_str(text).map_err(|e| parse_error(e.to_string()))?;
    let mut merged =
        toml::Table::try_from(base).map_err(|e| parse_error(format!("base configuration: {e}")))?;
    merge_tables(&mut merged, over);
    merged
        .try_into()
        .map_err(|e: toml::de::Error| parse_error(e.to_string().trim_end().replace('\n', " ")))
}

/// Deserializes exactly `N` numbers (serde's fixed-size arrays ignore extra elements in
/// TOML): `#[serde(deserialize_with = "crate::config::exact_array")]`.
pub fn exact_array<'de, D, const N: usize>(de: D) -> Result<[f64; N], D::Error>
where
    D: serde::Deserializer<'de>,
{
    let v: Vec<f64> = serde::Deserialize::deserialize(de)?;
    let n = v.len();
    v.try_into()
        .map_err(|_| serde::de::Error::custom(format!("expected exactly {N} numbers, got {n}")))
}

fn merge_tables(base: &mut toml::Table, over: toml::Table) {
    for (key, value) in over {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_tables(b, o),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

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
