//! The Nexus wire protocol both ways and the script parsers (see
//! `fuzz/targets.rs`).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[allow(dead_code)]
mod targets {
    include!("../targets.rs");
}

fuzz_target!(|data: &[u8]| targets::nexus_wire(data));
