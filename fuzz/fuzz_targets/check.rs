//! `rsx check`: lex, parse and resolve any text, and render the
//! diagnostics (spans must stay inside the text).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[allow(dead_code)]
mod targets {
    include!("../targets.rs");
}

fuzz_target!(|data: &[u8]| targets::check(data));
