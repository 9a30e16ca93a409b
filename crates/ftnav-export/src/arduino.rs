//! The Arduino target: a sketch for the mBot's main board (Makeblock mCore, ATmega328P at
//! 16 MHz) that reads the three ultrasonic sensors and the compass, calls the exported
//! policy at its rate and drives the two motors.
//!
//! The sketch is a fixed template (`templates/ftnav_robot.ino`) with the policy's
//! architecture and timing filled in; its wiring and calibration constants sit at its top.

use crate::policy::PolicySummary;

/// File name of the sketch.
pub const SKETCH_NAME: &str = "ftnav_robot.ino";

/// The sketch template.
const TEMPLATE: &str = include_str!("../templates/ftnav_robot.ino");

/// The sketch for a policy.
pub fn sketch(p: &PolicySummary) -> String {
    TEMPLATE.replace("@ARCHITECTURE@", p.architecture.name())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_template_has_no_unfilled_placeholders_after_filling() {
        let f = crate::tests::policy(
            ftnav_learn::policy::file::Architecture::FaultTolerant,
            serde_json::Value::Null,
        );
        let p = PolicySummary::from_file(&f, "p.json").unwrap();
        let s = sketch(&p);
        assert!(!s.contains('@'), "unfilled placeholder");
        assert!(s.contains("#include \"ftnav_policy.h\""));
    }
}
