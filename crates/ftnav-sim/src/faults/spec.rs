//! What a fault scenario is: [`FaultSpec`] (a [`SensorFault`] per sensor and a gain per
//! motor, each timed), [`FaultScenario`] (a named spec), the masks of the paper ([`Mask`])
//! and weighted scenarios. A leaf of [`crate::faults`]: parsing (`parse.rs`) and the
//! per-episode state (`state.rs`) build on it.

use super::timing::FaultTiming;
use crate::names::{by_name, UnknownName};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;
use thiserror::Error;

/// Number of ultrasonic sensors and their indices (the rig's, [`crate::sensor::N_SENSORS`]).
pub use crate::sensor::{FRONT, LEFT, N_SENSORS, RIGHT};

/// Sensor names in index order (u1 = right, u2 = front, u3 = left).
pub const SENSOR_NAMES: [&str; N_SENSORS] = ["right", "front", "left"];

/// Motor names in index order (as in [`FaultSpec::motor_gains`]).
pub const MOTOR_NAMES: [&str; 2] = ["left", "right"];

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

/// Mean length of an intermittent fault's bursts, in readings (see
/// [`SensorFault::Intermittent`]).
pub const INTERMITTENT_BURST_READINGS: f64 = 4.0;

/// Largest fraction of readings an intermittent fault may lose: bursts of mean length
/// [`INTERMITTENT_BURST_READINGS`] separated by at least one reading on average.
pub const MAX_INTERMITTENT_FRACTION: f64 =
    INTERMITTENT_BURST_READINGS / (INTERMITTENT_BURST_READINGS + 1.0);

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

    /// The working sensors of the mask (right, front, left; `true` = works).
    pub fn working(self) -> [bool; N_SENSORS] {
        match self {
            Mask::None => [true, true, true],
            Mask::Front => [true, false, true],
            Mask::Left => [true, true, false],
            Mask::Right => [false, true, true],
            Mask::FrontLeft => [true, false, false],
            Mask::FrontRight => [false, false, true],
            Mask::Sides => [false, true, false],
        }
    }

    /// The mask as a scenario.
    pub fn scenario(self) -> FaultScenario {
        FaultScenario {
            name: self.name().to_string(),
            spec: FaultSpec::from_working(self.working()),
        }
    }
}

impl FromStr for Mask {
    type Err = UnknownName;

    /// The mask of a name in [`MASK_NAMES`].
    fn from_str(name: &str) -> Result<Self, UnknownName> {
        by_name("mask", &MASK_NAMES, &Mask::ALL, name)
    }
}

impl fmt::Display for Mask {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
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
    /// Frozen: repeats the reading it gave at the fault's first reading.
    Freeze,
    /// Extra Gaussian noise on top of the beam model, standard deviation in metres.
    Noise {
        /// Standard deviation, metres.
        sigma: f64,
    },
    /// Each reading is lost (reads max range) with this probability, independently.
    Dropout {
        /// Probability of losing a reading, in [0, 1].
        probability: f64,
    },
    /// Dead in bursts: a two-state chain over readings (a burst lasts
    /// [`INTERMITTENT_BURST_READINGS`] readings on average, geometrically distributed)
    /// whose long-run fraction of lost readings (read as max range) is `fraction`; its
    /// state at onset is drawn from that long-run distribution.
    Intermittent {
        /// Fraction of readings lost, in [0, [`MAX_INTERMITTENT_FRACTION`]].
        fraction: f64,
    },
    /// A constant offset added to every reading, metres.
    Bias {
        /// The offset, metres (negative reads short).
        offset: f64,
    },
    /// A bias that grows by `rate` metres per policy step: `rate × k` at the k-th policy
    /// step of the fault (k = 1 at onset).
    Drift {
        /// Growth per policy step, metres (negative drifts short).
        rate: f64,
    },
    /// Reads `factor` × the range.
    Scale {
        /// The factor, in [0, 10].
        factor: f64,
    },
}

impl SensorFault {
    /// Whether this fault makes the sensor untrustworthy: it reads nothing about the world
    /// (dead, stuck, frozen) or loses many readings (dropout, intermittent). These are the
    /// faults the oracle marks in ξ and the online detector must flag; the others (noise,
    /// bias, drift, scale) leave a degraded but informative sensor.
    pub fn is_untrustworthy(&self) -> bool {
        matches!(
            self,
            SensorFault::Dead
                | SensorFault::Stuck { .. }
                | SensorFault::Freeze
                | SensorFault::Dropout { .. }
                | SensorFault::Intermittent { .. }
        )
    }

    /// The fault's number as written in a scenario (`stuck:front=1.0` has 1), if it has one.
    pub fn value(&self) -> Option<f64> {
        match *self {
            SensorFault::None | SensorFault::Dead | SensorFault::Freeze => None,
            SensorFault::Stuck { value } => Some(value),
            SensorFault::Noise { sigma } => Some(sigma),
            SensorFault::Dropout { probability } => Some(probability),
            SensorFault::Intermittent { fraction } => Some(fraction),
            SensorFault::Bias { offset } => Some(offset),
            SensorFault::Drift { rate } => Some(rate),
            SensorFault::Scale { factor } => Some(factor),
        }
    }

    /// The fault's kind as written in a scenario (`none`, `dead`, `stuck`, …).
    pub fn kind(&self) -> &'static str {
        match self {
            SensorFault::None => "none",
            SensorFault::Dead => "dead",
            SensorFault::Stuck { .. } => "stuck",
            SensorFault::Freeze => "freeze",
            SensorFault::Noise { .. } => "noise",
            SensorFault::Dropout { .. } => "dropout",
            SensorFault::Intermittent { .. } => "intermittent",
            SensorFault::Bias { .. } => "bias",
            SensorFault::Drift { .. } => "drift",
            SensorFault::Scale { .. } => "scale",
        }
    }
}

/// Every fault of one episode, each with its timing.
///
/// `Default` is [`FaultSpec::healthy`]: no sensor fault and both motors at full gain, so a
/// spec written with only some fields (`#[serde(default)]`) is healthy in the rest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FaultSpec {
    /// One fault per sensor (right, front, left).
    pub sensors: [SensorFault; N_SENSORS],
    /// When each sensor's fault acts.
    pub sensor_timing: [FaultTiming; N_SENSORS],
    /// Motor gains (left, right): 1 healthy, 0.5 weak, 0 dead.
    pub motor_gains: [f64; 2],
    /// When each motor's gain acts.
    pub motor_timing: [FaultTiming; 2],
}

/// A fault scenario that could not be parsed.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("unknown fault scenario `{given}`: {reason}. Valid: the masks {masks}, or terms like dead:front, stuck:left=0.5, freeze:front, noise:front=0.2, dropout:right=0.3, intermittent:front=0.4, bias:front=-0.25, drift:left=0.01, scale:front=0.7, motor:left=0.5, each with an optional @STEP, @STEP..RECOVERY or @random, joined by +")]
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
            sensors: [SensorFault::None; N_SENSORS],
            sensor_timing: [FaultTiming::ALWAYS; N_SENSORS],
            motor_gains: [1.0, 1.0],
            motor_timing: [FaultTiming::ALWAYS; 2],
        }
    }

    /// The dead-sensor spec for a working mask ξ (`true` = works), from the reset.
    pub fn from_working(working: [bool; N_SENSORS]) -> Self {
        let mut s = FaultSpec::healthy();
        for (i, w) in working.iter().enumerate() {
            if !w {
                s.sensors[i] = SensorFault::Dead;
            }
        }
        s
    }

    /// ξ while the faults act: which sensors are not untrustworthy
    /// ([`SensorFault::is_untrustworthy`]), whatever their timing.
    pub fn working_at_onset(&self) -> [bool; N_SENSORS] {
        self.sensors.map(|f| !f.is_untrustworthy())
    }

    /// The sensors with a fault of any kind (`true` = has one), whatever its timing.
    pub fn faulty_sensors(&self) -> [bool; N_SENSORS] {
        self.sensors.map(|f| f != SensorFault::None)
    }

    /// Whether any term's onset is drawn per episode.
    pub fn has_random_onset(&self) -> bool {
        self.sensor_timing
            .iter()
            .chain(&self.motor_timing)
            .any(FaultTiming::is_random)
    }

    /// Whether the spec has no fault at all.
    pub fn is_healthy(&self) -> bool {
        self.sensors == [SensorFault::None; N_SENSORS] && self.motor_gains == [1.0, 1.0]
    }
}

/// A term's text: `term`, its `=value` if any (written so that it reads back to the same
/// number, `1.0` for one) and its timing's `@…` suffix.
fn with_value(term: String, value: Option<f64>, timing: FaultTiming) -> String {
    match value {
        Some(v) => format!("{term}={v:?}{timing}"),
        None => format!("{term}{timing}"),
    }
}

/// Largest stuck reading, noise σ and absolute bias of a typed fault (metres); also the
/// largest absolute drift per step.
pub const MAX_FAULT_METRES: f64 = 100.0;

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

    /// One `fault` on sensor `sensor` ([`SENSOR_NAMES`] order) acting at `timing`, named
    /// as a scenario writes it (`dead:front`, `stuck:front=1.0`, `dead:front@30`): the
    /// scenario its name parses to.
    pub fn sensor_fault(sensor: usize, fault: SensorFault, timing: FaultTiming) -> Self {
        let mut spec = FaultSpec::healthy();
        spec.sensors[sensor] = fault;
        spec.sensor_timing[sensor] = timing;
        let term = format!("{}:{}", fault.kind(), SENSOR_NAMES[sensor]);
        FaultScenario {
            name: with_value(term, fault.value(), timing),
            spec,
        }
    }

    /// Motor `motor` ([`MOTOR_NAMES`] order) at `gain` from `timing` on, named as a
    /// scenario writes it (`motor:left=0.5`): the scenario its name parses to.
    pub fn motor_fault(motor: usize, gain: f64, timing: FaultTiming) -> Self {
        let mut spec = FaultSpec::healthy();
        spec.motor_gains[motor] = gain;
        spec.motor_timing[motor] = timing;
        let term = format!("motor:{}", MOTOR_NAMES[motor]);
        FaultScenario {
            name: with_value(term, Some(gain), timing),
            spec,
        }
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

    /// The `realistic` battery (its names in [`realistic_battery_names`]).
    pub fn realistic_battery() -> Vec<FaultScenario> {
        realistic_battery_names()
            .iter()
            .map(|n| FaultScenario::parse(n).expect("the battery's names parse"))
            .collect()
    }

    /// The fault's kind for grouping results: the kind of its one sensor or motor fault
    /// (`dead`, `stuck`, …, `motor`), `mask` for the paper's named masks, `none` for no
    /// fault, `mixed` for anything else.
    pub fn kind(&self) -> &'static str {
        if Mask::ALL.iter().any(|m| self.is(*m) && *m != Mask::None) {
            return "mask";
        }
        let faulty: Vec<&SensorFault> = self
            .spec
            .sensors
            .iter()
            .filter(|f| **f != SensorFault::None)
            .collect();
        let motors = self.spec.motor_gains.iter().filter(|g| **g < 1.0).count();
        match (faulty.as_slice(), motors) {
            ([], 0) => "none",
            ([f], 0) => f.kind(),
            ([], _) => "motor",
            _ => "mixed",
        }
    }

    /// Whether this is the scenario of `mask`.
    pub fn is(&self, mask: Mask) -> bool {
        self.name == mask.name()
    }
}

/// The fault kinds of the `realistic` battery, as term bodies with `{}` for the sensor.
pub const REALISTIC_SENSOR_FAULTS: [&str; 11] = [
    "dead:{}",
    "stuck:{}=0.5",
    "stuck:{}=1.5",
    "stuck:{}=4",
    "freeze:{}",
    "dropout:{}=0.5",
    "intermittent:{}=0.5",
    "noise:{}=0.2",
    "bias:{}=-0.25",
    "drift:{}=0.02",
    "scale:{}=0.7",
];

/// The names of the `realistic` battery: the paper's seven masks (whose ξ the run's mode
/// gives: told under `oracle`, to be found by the detector under `detected`), then each
/// fault of [`REALISTIC_SENSOR_FAULTS`] on each sensor (right, front, left) from the reset
/// and from a random step, and a half-strength motor on each side, the same two ways.
pub fn realistic_battery_names() -> Vec<String> {
    let mut names: Vec<String> = MASK_NAMES.iter().map(|n| n.to_string()).collect();
    for body in REALISTIC_SENSOR_FAULTS {
        for sensor in SENSOR_NAMES {
            let term = body.replace("{}", sensor);
            names.push(term.clone());
            names.push(format!("{term}@random"));
        }
    }
    for side in ["left", "right"] {
        names.push(format!("motor:{side}=0.5"));
        names.push(format!("motor:{side}=0.5@random"));
    }
    names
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
