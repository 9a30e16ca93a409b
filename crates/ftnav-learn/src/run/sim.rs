//! [`SimOverrides`]: what a run changes in its base simulator configuration, applied the
//! same way whatever it came from (command-line flags, a TOML file, a Python dict).

use super::error::RunError;
use ftnav_sim::detect::XiMode;
use ftnav_sim::env::SimConfig;
use ftnav_sim::world::arena::WorldSpec;
use std::path::PathBuf;

/// A configuration given as fields over a base: the fields it sets replace the base's,
/// tables are merged recursively, and everything it leaves out keeps the base's value.
#[derive(Clone, Debug, PartialEq)]
pub enum ConfigSource {
    /// A TOML file (`--config FILE`, or a path from Python).
    TomlFile(PathBuf),
    /// JSON text of the same fields (a Python dict).
    Json(String),
}

impl ConfigSource {
    /// The configuration read over `base` and validated. The text is first read on its
    /// own, so that unknown or mistyped fields are reported as its parser names them.
    pub fn over(&self, base: &SimConfig) -> Result<SimConfig, RunError> {
        match self {
            ConfigSource::TomlFile(path) => Ok(SimConfig::from_toml_file_over(path, base)?),
            ConfigSource::Json(text) => {
                let _alone: SimConfig = serde_json::from_str(text)?;
                let mut merged = serde_json::to_value(base)?;
                merge_json(&mut merged, serde_json::from_str(text)?);
                let cfg: SimConfig = serde_json::from_value(merged)?;
                cfg.validate()?;
                Ok(cfg)
            }
        }
    }
}

/// Merges `over` into `base` as [`SimConfig::from_toml_file_over`] merges TOML tables:
/// objects key by key, recursively; any other value replaces the base's.
fn merge_json(base: &mut serde_json::Value, over: serde_json::Value) {
    match (base, over) {
        (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
            for (key, value) in o {
                match b.get_mut(&key) {
                    Some(slot) => merge_json(slot, value),
                    None => {
                        b.insert(key, value);
                    }
                }
            }
        }
        (slot, value) => *slot = value,
    }
}

/// What a run changes in its base simulator configuration (a preset's training simulator,
/// or the evaluation simulator), applied in this order: the configuration's fields, the
/// world, ξ, the outlier rate. The default changes nothing.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SimOverrides {
    /// Fields read over the base (`--config FILE`, Python's `config=`).
    pub config: Option<ConfigSource>,
    /// The world kind or map file (Python's `world=`).
    pub world: Option<WorldSpec>,
    /// Where the policy's working-sensor flags ξ come from (`--xi`, Python's `xi=`).
    pub xi: Option<XiMode>,
    /// The beam model's outliers at this rate in all: a third of it each for short, missed
    /// and random readings, the rest hits (the noise sweep of `ftnav reproduce`).
    pub outlier_rate: Option<f64>,
}

impl SimOverrides {
    /// The overrides that only set ξ.
    pub fn xi(xi: XiMode) -> Self {
        SimOverrides {
            xi: Some(xi),
            ..SimOverrides::default()
        }
    }

    /// `base` with these overrides.
    pub fn over(&self, base: SimConfig) -> Result<SimConfig, RunError> {
        let mut sim = match &self.config {
            Some(source) => source.over(&base)?,
            None => base,
        };
        if let Some(world) = &self.world {
            sim.world = world.clone();
        }
        if let Some(xi) = self.xi {
            sim.detection.xi = xi;
        }
        if let Some(rate) = self.outlier_rate {
            let n = &mut sim.sensors.noise;
            n.w_hit = 1.0 - rate;
            n.w_short = rate / 3.0;
            n.w_max = rate / 3.0;
            n.w_rand = rate - 2.0 * rate / 3.0;
        }
        Ok(sim)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::file::Architecture;
    use crate::preset::Preset;

    fn json(text: &str) -> SimOverrides {
        SimOverrides {
            config: Some(ConfigSource::Json(text.into())),
            ..SimOverrides::default()
        }
    }

    #[test]
    fn a_dict_is_read_over_the_base_like_a_toml_file() {
        let base = Preset::Ftnav.sim_config(Architecture::Simple);
        assert_eq!(json("{}").over(base.clone()).unwrap(), base);
        let over = json(r#"{"reward": {"distance_reward": 3.0}, "episode": {"max_steps": 9}}"#)
            .over(base.clone())
            .unwrap();
        assert_eq!(over.reward.distance_reward, 3.0);
        assert_eq!(over.reward.collision_penalty, 400.0);
        assert_eq!(over.episode.max_steps, 9);
        assert_eq!(over.episode.step_seconds, base.episode.step_seconds);
        let dir = std::env::temp_dir().join(format!("ftnav-run-sim-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("c.toml");
        std::fs::write(
            &path,
            "[reward]\ndistance_reward = 3.0\n[episode]\nmax_steps = 9\n",
        )
        .unwrap();
        let toml = SimOverrides {
            config: Some(ConfigSource::TomlFile(path)),
            ..SimOverrides::default()
        };
        assert_eq!(toml.over(base).unwrap(), over);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn every_preset_survives_an_empty_overlay_unchanged() {
        for p in Preset::ALL {
            for a in [Architecture::Simple, Architecture::FaultTolerant] {
                let base = p.sim_config(a);
                assert_eq!(json("{}").over(base.clone()).unwrap(), base);
            }
        }
    }

    #[test]
    fn bad_dicts_name_the_field() {
        let base = SimConfig::default();
        let e = json(r#"{"reward": {"colision_penalty": 1}}"#)
            .over(base.clone())
            .unwrap_err()
            .to_string();
        assert!(e.contains("colision_penalty"), "{e}");
        let e = json(r#"{"reward": {"collision_penalty": -1}}"#)
            .over(base)
            .unwrap_err()
            .to_string();
        assert!(e.contains("reward.collision_penalty"), "{e}");
    }

    #[test]
    fn world_xi_and_noise_come_after_the_fields() {
        let o = SimOverrides {
            world: Some(WorldSpec::Arena),
            xi: Some(XiMode::Oracle),
            outlier_rate: Some(0.3),
            ..json(r#"{"detection": {"xi": "detected"}}"#)
        };
        let sim = o.over(SimConfig::default()).unwrap();
        assert_eq!(sim.world, WorldSpec::Arena);
        assert_eq!(sim.detection.xi, XiMode::Oracle);
        let n = &sim.sensors.noise;
        assert_eq!(n.w_hit, 1.0 - 0.3);
        assert_eq!(n.w_short, 0.3 / 3.0);
        assert_eq!(n.w_max, 0.3 / 3.0);
        assert!((n.w_hit + n.w_short + n.w_max + n.w_rand - 1.0).abs() < 1e-12);
    }
}
