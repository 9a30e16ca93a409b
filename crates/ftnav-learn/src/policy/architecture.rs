//! [`Architecture`]: which network a learned policy is, its parameters' layout and its
//! name (the networks' own modules name themselves, so this module sits above them).

use super::fault_tolerant::{
    FaultTolerantPolicy, FAULT_TOLERANT_NAME, FUSION_LAYERS, MOVEMENT_LAYERS, PERCEPTION_LAYERS,
    READINGS, READING_SCALES, STATE,
};
use super::interface::Policy;
use super::mlp::MlpShape;
use super::simple::{SimplePolicy, SIMPLE_INPUT_SCALES, SIMPLE_LAYERS, SIMPLE_NAME};
use ftnav_sim::names::{by_name, UnknownName};
use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// Which network a learned policy is (and a policy file holds).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Architecture {
    /// [`SimplePolicy`]: 8 → 32 → 16 → 16 → 2.
    Simple,
    /// [`FaultTolerantPolicy`]: fusion, perception and movement networks.
    FaultTolerant,
}

impl Architecture {
    /// Every architecture, in declaration order.
    pub const ALL: [Architecture; 2] = [Architecture::Simple, Architecture::FaultTolerant];

    /// The architectures' names ([`Architecture::name`]), in [`Architecture::ALL`] order.
    pub const NAMES: [&'static str; 2] = [SIMPLE_NAME, FAULT_TOLERANT_NAME];

    /// Number of parameters of the architecture.
    pub fn parameter_count(self) -> usize {
        match self {
            Architecture::Simple => SimplePolicy::parameter_count(),
            Architecture::FaultTolerant => FaultTolerantPolicy::parameter_count(),
        }
    }

    /// The networks of the architecture, in the order of their parameters, each with the
    /// reference magnitudes of its inputs.
    pub fn networks(self) -> Vec<(MlpShape, Vec<f64>)> {
        match self {
            Architecture::Simple => {
                vec![(MlpShape::new(&SIMPLE_LAYERS), SIMPLE_INPUT_SCALES.to_vec())]
            }
            Architecture::FaultTolerant => vec![
                (
                    MlpShape::new(&FUSION_LAYERS),
                    READING_SCALES.repeat(READINGS),
                ),
                (MlpShape::new(&PERCEPTION_LAYERS), vec![1.0; STATE]),
                (MlpShape::new(&MOVEMENT_LAYERS), vec![1.0; STATE]),
            ],
        }
    }

    /// The name used on the command line and in results.
    pub fn name(self) -> &'static str {
        match self {
            Architecture::Simple => SIMPLE_NAME,
            Architecture::FaultTolerant => FAULT_TOLERANT_NAME,
        }
    }

    /// A policy of this architecture with the given weights.
    pub fn build(self, weights: &[f64]) -> Box<dyn Policy> {
        match self {
            Architecture::Simple => Box::new(SimplePolicy::new(weights.into())),
            Architecture::FaultTolerant => Box::new(FaultTolerantPolicy::new(weights.into())),
        }
    }
}

impl FromStr for Architecture {
    type Err = UnknownName;

    /// The architecture of a name in [`Architecture::NAMES`].
    fn from_str(name: &str) -> Result<Self, UnknownName> {
        by_name(
            "architecture",
            &Architecture::NAMES,
            &Architecture::ALL,
            name,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn architectures_read_back_from_their_names() {
        for a in Architecture::ALL {
            assert_eq!(a.name().parse(), Ok(a));
        }
        let e = "simpel".parse::<Architecture>().unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown architecture `simpel`; valid: simple, fault-tolerant"
        );
    }
}
