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

mod parse;
mod spec;
mod state;
mod timing;

pub use spec::*;
pub use state::FaultState;
pub use timing::{ActiveWindow, FaultTiming, Onset};

#[cfg(test)]
mod tests {
    #[test]
    fn masks_read_back_from_their_names() {
        use super::*;
        for m in Mask::ALL {
            assert_eq!(m.name().parse::<Mask>(), Ok(m));
            assert_eq!(m.to_string(), m.name());
        }
        let e = "frnt".parse::<Mask>().unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown mask `frnt`; valid: none, front, left, right, front+left, front+right, sides"
        );
    }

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
