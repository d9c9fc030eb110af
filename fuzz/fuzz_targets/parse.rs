//! Lexer and parser on any text: never a panic, a hang or a stack overflow.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[allow(dead_code)]
mod targets {
    include!("../targets.rs");
}

fuzz_target!(|data: &[u8]| targets::parse(data));
