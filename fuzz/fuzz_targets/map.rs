//! The map-file loader: an error naming the file, or a world within the limits.
#![no_main]

use ftnav_sim::world::arena::parse_map;
use ftnav_sim::world::{MAX_COORDINATE, MAX_WORLD_SIDE};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match parse_map(text, "map.toml") {
        Err(e) => assert!(e.to_string().starts_with("map file map.toml")),
        Ok(map) => {
            let b = map.world.bounds();
            assert!(b.width() <= MAX_WORLD_SIDE && b.height() <= MAX_WORLD_SIDE);
            for s in map.world.segments() {
                assert!([s.a.x, s.a.y, s.b.x, s.b.y]
                    .iter()
                    .all(|v| v.is_finite() && v.abs() <= MAX_COORDINATE));
            }
        }
    }
});
