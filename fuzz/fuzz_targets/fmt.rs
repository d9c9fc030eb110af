//! `rsx fmt` on any text (`targets::fmt`): never a panic or a hang; a
//! program that parses formats, the result parses, and formatting it again
//! changes nothing.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[allow(dead_code)]
mod targets {
    include!("../targets.rs");
}

fuzz_target!(|data: &[u8]| targets::fmt(data));
