//! The file loaders: pod (TOML), world (TOML), scenario (TOML, read from a
//! file) and the Q-map (JSON). The first byte picks the loader.
#![no_main]

use std::io::Write;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&which, data)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match which % 4 {
        0 => {
            let _ = rsx::robot::config::parse_pod(text);
        }
        1 => {
            let _ = rsx::robot::world::parse_world(text);
        }
        2 => {
            let Ok(mut f) = tempfile::NamedTempFile::new() else {
                return;
            };
            if f.write_all(data).is_ok() {
                let _ = rsx::scenario::load(f.path());
            }
        }
        _ => {
            let _ = rsx::stdlib::qlearn::persist::from_json(text, "fuzz.qmap.json");
        }
    }
});
