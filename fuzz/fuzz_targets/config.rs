//! The simulator-config loader: an error, or a configuration that validates and, if it
//! passes the runnable check, resets and steps.
#![no_main]

use ftnav_sim::env::{Env, SimConfig};
use ftnav_sim::robot::WheelCommand;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(cfg) = SimConfig::from_toml_str_over(text, "cfg.toml", &SimConfig::default()) {
        assert!(cfg.validate().is_ok());
        if cfg.check_runnable().is_ok() {
            let mut env = Env::new(cfg).expect("a runnable configuration builds");
            env.reset(1).expect("a runnable configuration resets");
            env.step(WheelCommand { left: 30, right: 40 });
        }
    }
});
