//! The hub's frame decoder, frame after frame (see `fuzz/targets.rs`).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[allow(dead_code)]
mod targets {
    include!("../targets.rs");
}

fuzz_target!(|data: &[u8]| targets::hub_frame(data));
