//! The checkpoint loader: an error, or a run that validates like a fresh one. Seed the
//! corpus with a small checkpoint (`ftnav train … --stop-after 1`) to get past the parser.
#![no_main]

use ftnav_learn::checkpoint;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(t) = checkpoint::from_json(text) {
        assert!(t.config().validate().is_ok());
        assert!(t.sim().check_runnable().is_ok());
    }
});
