//! [`PolicyKey`]: a policy of the study by what it is (a leaf: the claims, the study and
//! the report find results by it).

use ftnav_learn::policy::file::Architecture;
use ftnav_learn::policy::BuiltIn;
use ftnav_learn::preset::Preset;
use ftnav_sim::detect::XiMode;

/// A policy of the study, by what it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PolicyKey {
    /// A hand-written policy.
    BuiltIn(BuiltIn),
    /// A learned policy of a training preset.
    Learned(Preset, Architecture),
}

impl PolicyKey {
    /// Where the policy's ξ comes from in the study: its preset's ([`Preset::xi`]); the
    /// hand-written policies, which do not read ξ, run with the detector (the default),
    /// which only decides which readings reach them as the maximum range.
    pub fn xi(self) -> XiMode {
        match self {
            PolicyKey::BuiltIn(_) => XiMode::default(),
            PolicyKey::Learned(p, _) => p.xi(),
        }
    }

    /// Its name in results (`braitenberg`, `simple`, `paper-fault-tolerant`, ...).
    pub fn name(self) -> &'static str {
        match self {
            PolicyKey::BuiltIn(b) => b.name(),
            PolicyKey::Learned(p, a) => p.policy_name(a),
        }
    }
}
