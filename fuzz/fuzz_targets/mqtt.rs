//! The MQTT payload decoders (see `fuzz/targets.rs`).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[allow(dead_code)]
mod targets {
    include!("../targets.rs");
}

fuzz_target!(|data: &[u8]| targets::mqtt(data));
