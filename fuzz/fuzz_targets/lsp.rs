//! `rsx lsp`'s handlers, in-process, on golden cases edited at random
//! (`targets::lsp`).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[allow(dead_code)]
mod targets {
    include!("../targets.rs");
}

fuzz_target!(|data: &[u8]| targets::lsp(data));
