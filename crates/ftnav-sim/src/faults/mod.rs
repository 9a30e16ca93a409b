//! Faults: a layer between the sensor model and the policy, and on the motors.
//!
//! A [`FaultSpec`] holds one [`SensorFault`] per ultrasonic sensor (index 0 = right,
//! 1 = front, 2 = left, the project's u1..u3 numbering) and a gain per motor, each with its
//! own [`FaultTiming`] (onset and optional recovery, in policy steps). Scenarios are
//! written as text (see [`FaultSpec::parse`]): the paper's seven working-sensor masks by
//! name (`none`, `front`, `left`, `right`, `front+left`, `front+right`, `sides`) and typed
//! faults such as `stuck:left=0.5`, `freeze:front`, `noise:front=0.2`,
//! `dropout:right=0.3`, `intermittent:front=0.4`, `bias:front=-0.25`, `drift:left=0.01`,
//! `scale:front=0.7` and `motor:left=0.5` (weak left motor), each optionally timed
//! (`dead:front@30`, `dead:front@10..40`, `dead:front@random`), joined with `+`.
//!
//! [`FaultState`] applies a spec to the readings of one episode (the draws of random
//! onsets, frozen readings and intermittent bursts live there).

use serde::{Deserialize, Serialize};
use std::fmt;
use thiserror::Error;

mod parse;
mod state;
mod timing;

pub use state::FaultState;
pub use timing::{ActiveWindow, FaultTiming, Onset};

/// Number of ultrasonic sensors.
pub const N_SENSORS: usize = 3;

/// Sensor names in index order (u1 = right, u2 = front, u3 = left).
pub const SENSOR_NAMES: [&str; N_SENSORS] = ["right", "front", "left"];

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

    /// Parses a scenario name (see the module documentation).
    pub fn parse(text: &str) -> Result<Self, FaultParseError> {
        parse::parse_spec(text)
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

    fn state(text: &str) -> FaultState {
        FaultState::new(FaultSpec::parse(text).unwrap(), 60, &mut rng())
    }

    #[test]
    fn dead_sensor_reads_max_range() {
        let mut r = rng();
        let mut s = state("dead:front");
        for true_range in [0.0, 0.3, 3.9] {
            assert_eq!(s.apply(1, 0, true_range, 4.0, &mut r), 4.0);
        }
    }

    #[test]
    fn each_fault_does_what_it_says() {
        let mut r = rng();
        assert_eq!(state("stuck:front=0.7").apply(1, 3, 3.0, 4.0, &mut r), 0.7);
        assert_eq!(
            state("bias:front=-0.25").apply(1, 3, 1.0, 4.0, &mut r),
            0.75
        );
        assert_eq!(state("bias:front=-2").apply(1, 3, 1.0, 4.0, &mut r), 0.0);
        let n = 20_000;
        let mut s = state("dropout:front=0.3");
        let dropped = (0..n)
            .filter(|_| s.apply(1, 0, 1.0, 4.0, &mut r) == 4.0)
            .count();
        let frac = dropped as f64 / n as f64;
        assert!((frac - 0.3).abs() < 0.02, "{frac}");
        let mut s = state("noise:front=0.2");
        let noisy: Vec<f64> = (0..n).map(|_| s.apply(1, 0, 2.0, 4.0, &mut r)).collect();
        let mean = noisy.iter().sum::<f64>() / n as f64;
        let sd = (noisy.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        assert!(
            (mean - 2.0).abs() < 0.01 && (sd - 0.2).abs() < 0.01,
            "{mean} {sd}"
        );
        // A sensor without a fault is left alone and draws nothing.
        let before = r.clone();
        assert_eq!(s.apply(0, 0, 1.234, 4.0, &mut r), 1.234);
        assert_eq!(r, before);
    }

    #[test]
    fn each_term_has_its_own_timing() {
        let spec = FaultSpec::parse("stuck:left=0.5+motor:right=0.25@30").unwrap();
        assert_eq!(spec.sensors[2], SensorFault::Stuck { value: 0.5 });
        assert_eq!(spec.motor_gains, [1.0, 0.25]);
        let s = FaultState::new(spec, 60, &mut rng());
        assert_eq!(s.motor_gains_at(29), [1.0, 1.0]);
        assert_eq!(s.motor_gains_at(30), [1.0, 0.25]);
        assert_eq!(s.working_at(0), [true, true, false]);
        let d = state("dead:front@10");
        assert_eq!(d.working_at(9), [true; 3]);
        assert_eq!(d.working_at(10), [true, false, true]);
        let r = state("dead:front@10..12+dead:left");
        assert_eq!(r.working_at(11), [true, false, false]);
        assert_eq!(r.working_at(12), [true, true, false]);
    }

    #[test]
    fn the_new_kinds_parse_with_their_values() {
        let s =
            FaultSpec::parse("freeze:front+intermittent:left=0.5@random+drift:right=0.01").unwrap();
        assert_eq!(s.sensors[1], SensorFault::Freeze);
        assert_eq!(s.sensors[2], SensorFault::Intermittent { fraction: 0.5 });
        assert_eq!(s.sensors[0], SensorFault::Drift { rate: 0.01 });
        assert!(s.has_random_onset());
        assert_eq!(
            FaultSpec::parse("scale:front=0.7").unwrap().sensors[1],
            SensorFault::Scale { factor: 0.7 }
        );
        assert_eq!(s.working_at_onset(), [true, false, false]);
        assert_eq!(s.faulty_sensors(), [true; 3]);
    }

    #[test]
    fn errors_are_one_line_and_name_the_term() {
        for (bad, names) in [
            ("dead:front+freeze:left=2", "freeze:left=2"),
            ("dead:front@70..20", "dead:front@70..20"),
            ("intermittent:front=0.95", "intermittent:front=0.95"),
            ("dead:front+stuck:front=1", "stuck:front=1"),
            ("dead:front@soon", "dead:front@soon"),
        ] {
            let e = FaultSpec::parse(bad).unwrap_err().to_string();
            assert!(e.contains(&format!("in term `{names}`")), "{bad}: {e}");
            assert!(!e.contains('\n'), "{e}");
        }
        let e = FaultSpec::parse("dead:front+dead:left+dead:right@5")
            .unwrap_err()
            .to_string();
        assert!(e.contains("at least one sensor"), "{e}");
        // Faults that never overlap may together cover all three sensors.
        assert!(FaultSpec::parse("dead:front@0..10+dead:left+dead:right@20").is_ok());
    }

    #[test]
    fn the_realistic_battery_has_every_kind_on_every_sensor_both_ways() {
        let battery = FaultScenario::realistic_battery();
        assert_eq!(battery.len(), 7 + 11 * 3 * 2 + 4);
        let random = battery.iter().filter(|s| s.spec.has_random_onset()).count();
        assert_eq!(random, 11 * 3 + 2);
        for kind in [
            "dead",
            "stuck",
            "freeze",
            "dropout",
            "intermittent",
            "noise",
            "bias",
        ] {
            assert!(battery.iter().any(|s| s.kind() == kind), "{kind}");
        }
        assert_eq!(battery[1].kind(), "mask");
        assert_eq!(battery[0].kind(), "none");
        assert_eq!(
            FaultScenario::parse("motor:left=0.5").unwrap().kind(),
            "motor"
        );
        assert_eq!(
            FaultScenario::parse("dead:front+dead:left").unwrap().kind(),
            "mixed"
        );
        let mut names = realistic_battery_names();
        names.dedup();
        assert_eq!(names.len(), battery.len());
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
