//! The policy-file loader: an error naming the file, or weights that fit the architecture
//! and a policy that acts.
#![no_main]

use ftnav_learn::policy::file::PolicyFile;
use ftnav_sim::env::Observation;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match PolicyFile::from_json(text, "p.json") {
        Err(e) => assert!(e.to_string().contains("p.json")),
        Ok(file) => {
            assert_eq!(file.weights.len(), file.architecture.parameter_count());
            let mut policy = file.policy();
            policy.reset();
            policy.act(&Observation::default());
        }
    }
});
