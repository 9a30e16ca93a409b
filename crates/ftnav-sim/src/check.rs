//! Configuration errors, the range checks shared by every configuration struct of the
//! simulator, and the TOML loading of configuration structs.
//!
//! A leaf: the modules that define configuration structs ([`crate::robot`],
//! [`crate::sensor`], [`crate::reward`], [`crate::world::maze`], ...) import it, and
//! [`crate::config`] assembles them into [`SimConfig`](crate::config::SimConfig).

use crate::files::InputError;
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
/// TOML): `#[serde(deserialize_with = "crate::check::exact_array")]`.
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
