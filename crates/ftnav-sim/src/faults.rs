//! Faults: a layer between the sensor model and the policy, and on the motors.
//!
//! A [`FaultSpec`] holds one [`SensorFault`] per ultrasonic sensor (index 0 = right,
//! 1 = front, 2 = left, the project's u1..u3 numbering), a gain per motor, and the policy
//! step at which the faults begin. Scenarios are written as text (see [`FaultSpec::parse`]):
//! the paper's seven working-sensor masks by name (`none`, `front`, `left`, `right`,
//! `front+left`, `front+right`, `sides`) and typed faults such as `stuck:left=0.5`,
//! `noise:front=0.2`, `dropout:right=0.3`, `bias:front=-0.25`, `dead:front@30` (dies at
//! step 30) and `motor:left=0.5` (weak left motor), joined with `+`.

use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::fmt;
use thiserror::Error;

/// Sensor names in index order (u1 = right, u2 = front, u3 = left).
pub const SENSOR_NAMES: [&str; 3] = ["right", "front", "left"];

/// The seven named working-sensor masks of the paper's protocol, in a fixed order.
pub const MASK_NAMES: [&str; 7] = [
    "none",
    "front",
    "left",
    "right",
    "front+left",
    "front+right",
    "sides",
];

/// The paper's seven working-sensor masks, as typed keys ([`MASK_NAMES`] are their names).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Mask {
    /// Every sensor works.
    None,
    /// The front sensor is dead.
    Front,
    /// The left sensor is dead.
    Left,
    /// The right sensor is dead.
    Right,
    /// The front and left sensors are dead.
    FrontLeft,
    /// The front and right sensors are dead.
    FrontRight,
    /// Both side sensors are dead.
    Sides,
}

impl Mask {
    /// Every mask, in [`MASK_NAMES`] order.
    pub const ALL: [Mask; 7] = [
        Mask::None,
        Mask::Front,
        Mask::Left,
        Mask::Right,
        Mask::FrontLeft,
        Mask::FrontRight,
        Mask::Sides,
    ];

    /// The mask's scenario name.
    pub fn name(self) -> &'static str {
        MASK_NAMES[self as usize]
    }

    /// The mask as a scenario.
    pub fn scenario(self) -> FaultScenario {
        FaultScenario::parse(self.name()).expect("mask names parse")
    }
}

/// What one ultrasonic sensor does wrong.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SensorFault {
    /// Works as modelled.
    #[default]
    None,
    /// Dead: always reads the maximum range (the paper's fault).
    Dead,
    /// Stuck at a fixed reading, metres.
    Stuck {
        /// The reading, metres.
        value: f64,
    },
    /// Extra Gaussian noise on top of the beam model, standard deviation in metres.
    Noise {
        /// Standard deviation, metres.
        sigma: f64,
    },
    /// Each reading is lost (reads max range) with this probability.
    Dropout {
        /// Probability of losing a reading, in [0, 1].
        probability: f64,
    },
    /// A constant offset added to every reading, metres.
    Bias {
        /// The offset, metres (negative reads short).
        offset: f64,
    },
}

impl SensorFault {
    /// Applies the fault to a reading `r` (metres), clamped into [0, `max_range`].
    #[inline]
    pub fn apply(&self, r: f64, max_range: f64, rng: &mut impl Rng) -> f64 {
        let out = match *self {
            SensorFault::None => r,
            SensorFault::Dead => max_range,
            SensorFault::Stuck { value } => value,
            SensorFault::Noise { sigma } => {
                let n: f64 = rng.sample(StandardNormal);
                r + sigma * n
            }
            SensorFault::Dropout { probability } => {
                if rng.random::<f64>() < probability {
                    max_range
                } else {
                    r
                }
            }
            SensorFault::Bias { offset } => r + offset,
        };
        out.clamp(0.0, max_range)
    }
}

/// Every fault of one episode.
///
/// `Default` is [`FaultSpec::healthy`]: no sensor fault and both motors at full gain, so a
/// spec written with only some fields (`#[serde(default)]`) is healthy in the rest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FaultSpec {
    /// One fault per sensor (right, front, left).
    pub sensors: [SensorFault; 3],
    /// Motor gains (left, right): 1 healthy, 0.5 weak, 0 dead.
    pub motor_gains: [f64; 2],
    /// The policy step from which the faults act (0: from the start).
    pub onset_step: u32,
}

/// A fault scenario that could not be parsed.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("unknown fault scenario `{given}`: {reason}. Valid: the masks {masks}, or terms like dead:front, stuck:left=0.5, noise:front=0.2, dropout:right=0.3, bias:front=-0.25, motor:left=0.5, with @STEP for a later onset, joined by +")]
pub struct FaultParseError {
    /// The text given.
    pub given: String,
    /// What is wrong with it.
    pub reason: String,
    /// The valid mask names.
    pub masks: String,
}

impl Default for FaultSpec {
    fn default() -> Self {
        FaultSpec::healthy()
    }
}

impl FaultSpec {
    /// No faults.
    pub fn healthy() -> Self {
        FaultSpec {
            sensors: [SensorFault::None; 3],
            motor_gains: [1.0, 1.0],
            onset_step: 0,
        }
    }

    /// The dead-sensor spec for a working mask ξ (`true` = works).
    pub fn from_working(working: [bool; 3]) -> Self {
        let mut s = FaultSpec::healthy();
        for (i, w) in working.iter().enumerate() {
            if !w {
                s.sensors[i] = SensorFault::Dead;
            }
        }
        s
    }

    /// Parses a scenario name (see the module documentation).
    pub fn parse(text: &str) -> Result<Self, FaultParseError> {
        let err = |reason: String| FaultParseError {
            given: text.to_string(),
            reason,
            masks: MASK_NAMES.join(", "),
        };
        let mut spec = FaultSpec::healthy();
        let text_trim = text.trim();
        if text_trim == "none" {
            return Ok(spec);
        }
        if text_trim.is_empty() {
            return Err(err("empty scenario".into()));
        }
        let mut onset: Option<u32> = None;
        for term in text_trim.split('+') {
            let (body, at) = match term.split_once('@') {
                Some((b, s)) => {
                    let step = s
                        .parse::<u32>()
                        .map_err(|_| err(format!("`@{s}` is not a step number")))?;
                    (b, Some(step))
                }
                None => (term, None),
            };
            if let Some(step) = at {
                if onset.is_some_and(|o| o != step) {
                    return Err(err("all terms must share one onset step".into()));
                }
                onset = Some(step);
            }
            apply_term(&mut spec, body).map_err(err)?;
        }
        spec.onset_step = onset.unwrap_or(0);
        if spec.working_at_onset() == [false; 3] {
            return Err(err("at least one sensor must work".into()));
        }
        Ok(spec)
    }

    /// ξ once the faults act: which sensors are not dead.
    pub fn working_at_onset(&self) -> [bool; 3] {
        self.sensors.map(|f| f != SensorFault::Dead)
    }

    /// ξ at policy step `step`: before the onset every sensor works.
    #[inline]
    pub fn working_at(&self, step: u32) -> [bool; 3] {
        if step < self.onset_step {
            [true; 3]
        } else {
            self.working_at_onset()
        }
    }

    /// Whether the faults act at policy step `step`.
    #[inline]
    pub fn active_at(&self, step: u32) -> bool {
        step >= self.onset_step
    }

    /// Whether the spec has no fault at all.
    pub fn is_healthy(&self) -> bool {
        self.sensors == [SensorFault::None; 3] && self.motor_gains == [1.0, 1.0]
    }
}

/// Largest stuck reading, noise σ and absolute bias of a typed fault (metres).
pub const MAX_FAULT_METRES: f64 = 100.0;

fn sensor_index(name: &str) -> Result<usize, String> {
    SENSOR_NAMES
        .iter()
        .position(|n| *n == name)
        .ok_or_else(|| format!("`{name}` is not a sensor (right, front, left)"))
}

fn apply_term(spec: &mut FaultSpec, term: &str) -> Result<(), String> {
    match term {
        "sides" => {
            spec.sensors[0] = SensorFault::Dead;
            spec.sensors[2] = SensorFault::Dead;
            return Ok(());
        }
        "right" | "front" | "left" => {
            spec.sensors[sensor_index(term)?] = SensorFault::Dead;
            return Ok(());
        }
        _ => {}
    }
    let (kind, rest) = term
        .split_once(':')
        .ok_or_else(|| format!("`{term}` is neither a mask name nor KIND:TARGET"))?;
    let (target, value) = match rest.split_once('=') {
        Some((t, v)) => {
            let v = v
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("`{v}` is not a number"))?;
            (t, Some(v))
        }
        None => (rest, None),
    };
    let need =
        |v: Option<f64>| v.ok_or_else(|| format!("`{kind}` needs a value: {kind}:{target}=VALUE"));
    if kind == "motor" {
        let i = match target {
            "left" => 0,
            "right" => 1,
            _ => return Err(format!("`{target}` is not a motor (left, right)")),
        };
        let gain = need(value)?;
        if !(0.0..=1.0).contains(&gain) {
            return Err(format!("motor gain must be in [0, 1], got {gain}"));
        }
        spec.motor_gains[i] = gain;
        return Ok(());
    }
    let i = sensor_index(target)?;
    // Readings are metres; stuck readings, noise and bias beyond MAX_FAULT_METRES are typos.
    let metres = |v: Option<f64>, lo: f64, what: &str| {
        let v = need(v)?;
        if (lo..=MAX_FAULT_METRES).contains(&v) {
            Ok(v)
        } else {
            Err(format!(
                "{what} must be in [{lo}, {MAX_FAULT_METRES}] m, got {v}"
            ))
        }
    };
    spec.sensors[i] = match kind {
        "dead" if value.is_some() => {
            return Err(format!("`dead` takes no value: dead:{target}"));
        }
        "dead" => SensorFault::Dead,
        "stuck" => SensorFault::Stuck {
            value: metres(value, 0.0, "a stuck reading")?,
        },
        "noise" => SensorFault::Noise {
            sigma: metres(value, 0.0, "a noise σ")?,
        },
        "dropout" => {
            let p = need(value)?;
            if !(0.0..=1.0).contains(&p) {
                return Err(format!("dropout probability must be in [0, 1], got {p}"));
            }
            SensorFault::Dropout { probability: p }
        }
        "bias" => SensorFault::Bias {
            offset: metres(value, -MAX_FAULT_METRES, "a bias")?,
        },
        other => {
            return Err(format!(
                "unknown fault kind `{other}` (dead, stuck, noise, dropout, bias, motor)"
            ))
        }
    };
    Ok(())
}

/// A named fault scenario: the text that names it and the spec it stands for.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FaultScenario {
    /// The scenario's name as written (for example `front+left`).
    pub name: String,
    /// What it does.
    pub spec: FaultSpec,
}

impl FaultScenario {
    /// Parses a scenario name.
    pub fn parse(name: &str) -> Result<Self, FaultParseError> {
        Ok(FaultScenario {
            name: name.trim().to_string(),
            spec: FaultSpec::parse(name)?,
        })
    }

    /// No faults: the mask `none`.
    pub fn healthy() -> Self {
        FaultScenario {
            name: MASK_NAMES[0].to_string(),
            spec: FaultSpec::healthy(),
        }
    }

    /// The paper's seven masks, in [`MASK_NAMES`] order.
    pub fn paper_masks() -> Vec<FaultScenario> {
        Mask::ALL.into_iter().map(Mask::scenario).collect()
    }

    /// Whether this is the scenario of `mask`.
    pub fn is(&self, mask: Mask) -> bool {
        self.name == mask.name()
    }
}

/// A fault scenario with its weight in a random draw of scenarios.
///
/// Written as `["NAME", WEIGHT]` (the form of training configs, checkpoints and policy
/// files) and parsed from the name when read, so a scenario read from a file is ready to
/// use and a misspelt name fails where it is read.
#[derive(Clone, Debug, PartialEq)]
pub struct WeightedScenario {
    /// The scenario.
    pub scenario: FaultScenario,
    /// Its weight (non-negative).
    pub weight: f64,
}

impl WeightedScenario {
    /// Every scenario with weight 1.
    pub fn uniform(scenarios: impl IntoIterator<Item = FaultScenario>) -> Vec<WeightedScenario> {
        scenarios
            .into_iter()
            .map(|scenario| WeightedScenario {
                scenario,
                weight: 1.0,
            })
            .collect()
    }

    /// Scenarios by name, with weight 1 each.
    pub fn uniform_named(names: &[&str]) -> Result<Vec<WeightedScenario>, FaultParseError> {
        let scenarios: Result<Vec<FaultScenario>, _> =
            names.iter().map(|n| FaultScenario::parse(n)).collect();
        Ok(WeightedScenario::uniform(scenarios?))
    }
}

impl Serialize for WeightedScenario {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        (&self.scenario.name, self.weight).serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for WeightedScenario {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let (name, weight) = <(String, f64)>::deserialize(deserializer)?;
        let scenario = FaultScenario::parse(&name).map_err(serde::de::Error::custom)?;
        Ok(WeightedScenario { scenario, weight })
    }
}

impl fmt::Display for FaultScenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn weighted_scenarios_are_written_as_name_and_weight_and_parsed_when_read() {
        use super::*;
        let w = WeightedScenario::uniform_named(&["none", "front+left"]).unwrap();
        let json = serde_json::to_string(&w).unwrap();
        assert_eq!(json, r#"[["none",1.0],["front+left",1.0]]"#);
        let back: Vec<WeightedScenario> = serde_json::from_str(&json).unwrap();
        assert_eq!(back, w);
        assert_eq!(
            back[1].scenario.spec.working_at_onset(),
            [true, false, false]
        );
        let e = serde_json::from_str::<Vec<WeightedScenario>>(r#"[["frnt",1.0]]"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`frnt`"), "{e}");
    }

    #[test]
    fn the_default_spec_is_healthy_and_so_are_omitted_fields() {
        use super::*;
        assert_eq!(FaultSpec::default(), FaultSpec::healthy());
        assert!(FaultSpec::default().is_healthy());
        assert_eq!(FaultSpec::default().motor_gains, [1.0, 1.0]);
        // A spec that names only its sensor faults keeps healthy motors.
        let only_sensors: FaultSpec = toml::from_str(
            "sensors = [{ kind = \"none\" }, { kind = \"dead\" }, { kind = \"none\" }]",
        )
        .unwrap();
        assert_eq!(only_sensors.motor_gains, [1.0, 1.0]);
        assert_eq!(only_sensors.working_at_onset(), [true, false, true]);
        let empty: FaultSpec = toml::from_str("").unwrap();
        assert_eq!(empty, FaultSpec::healthy());
        assert_eq!(FaultScenario::healthy(), Mask::None.scenario());
        assert_eq!(
            Mask::Sides.scenario().spec.working_at_onset(),
            [false, true, false]
        );
        assert_eq!(
            Mask::FrontLeft.scenario().spec.working_at_onset(),
            [true, false, false]
        );
        let opts = crate::env::ResetOptions::default();
        assert!(opts.faults.is_healthy());
    }

    use super::*;

    fn rng() -> crate::rng::SimRng {
        crate::rng::stream(3, &[])
    }

    #[test]
    fn the_seven_masks() {
        let want: [[bool; 3]; 7] = [
            [true, true, true],
            [true, false, true],
            [true, true, false],
            [false, true, true],
            [true, false, false],
            [false, false, true],
            [false, true, false],
        ];
        for (name, w) in MASK_NAMES.iter().zip(want) {
            assert_eq!(
                FaultSpec::parse(name).unwrap().working_at_onset(),
                w,
                "{name}"
            );
        }
    }

    #[test]
    fn dead_sensor_reads_max_range() {
        let mut r = rng();
        for true_range in [0.0, 0.3, 3.9] {
            assert_eq!(SensorFault::Dead.apply(true_range, 4.0, &mut r), 4.0);
        }
    }

    #[test]
    fn each_fault_does_what_it_says() {
        let mut r = rng();
        assert_eq!(
            SensorFault::Stuck { value: 0.7 }.apply(3.0, 4.0, &mut r),
            0.7
        );
        assert_eq!(
            SensorFault::Bias { offset: -0.25 }.apply(1.0, 4.0, &mut r),
            0.75
        );
        assert_eq!(
            SensorFault::Bias { offset: -2.0 }.apply(1.0, 4.0, &mut r),
            0.0
        );
        let n = 20_000;
        let dropped = (0..n)
            .filter(|_| SensorFault::Dropout { probability: 0.3 }.apply(1.0, 4.0, &mut r) == 4.0)
            .count();
        let frac = dropped as f64 / n as f64;
        assert!((frac - 0.3).abs() < 0.02, "{frac}");
        let noisy: Vec<f64> = (0..n)
            .map(|_| SensorFault::Noise { sigma: 0.2 }.apply(2.0, 4.0, &mut r))
            .collect();
        let mean = noisy.iter().sum::<f64>() / n as f64;
        let sd = (noisy.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        assert!(
            (mean - 2.0).abs() < 0.01 && (sd - 0.2).abs() < 0.01,
            "{mean} {sd}"
        );
    }

    #[test]
    fn typed_terms_and_onset() {
        let s = FaultSpec::parse("stuck:left=0.5+motor:right=0.25@30").unwrap();
        assert_eq!(s.sensors[2], SensorFault::Stuck { value: 0.5 });
        assert_eq!(s.motor_gains, [1.0, 0.25]);
        assert_eq!(s.onset_step, 30);
        assert!(!s.active_at(29) && s.active_at(30));
        let d = FaultSpec::parse("dead:front@10").unwrap();
        assert_eq!(d.working_at(9), [true; 3]);
        assert_eq!(d.working_at(10), [true, false, true]);
    }

    #[test]
    fn bad_names_list_the_valid_ones() {
        for bad in [
            "frnot",
            "",
            "dead:back",
            "stuck:left",
            "right+front+left",
            "motor:left=2",
        ] {
            let e = FaultSpec::parse(bad).unwrap_err().to_string();
            assert!(
                e.contains("front+right") && e.contains("stuck:left"),
                "{bad}: {e}"
            );
        }
    }
}
