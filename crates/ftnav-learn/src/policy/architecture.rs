//! [`Architecture`]: which network a learned policy is, its parameters' layout and its
//! name (the networks' own modules name themselves, so this module sits above them).

use super::fault_tolerant::{
    FaultTolerantPolicy, FAULT_TOLERANT_NAME, FUSION_LAYERS, MOVEMENT_LAYERS, PERCEPTION_LAYERS,
    READINGS, READING_SCALES, STATE,
};
use super::interface::Policy;
use super::mlp::MlpShape;
use super::simple::{SimplePolicy, SIMPLE_INPUT_SCALES, SIMPLE_LAYERS, SIMPLE_NAME};
use serde::{Deserialize, Serialize};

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
