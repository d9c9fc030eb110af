//! Lexer and parser on any text: never a panic, a hang or a stack overflow.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rsx::source::FileId;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = rsx::parser::parse(text, FileId(0));
    }
});
