//! `rsx fmt` on any text: never a panic or a hang; a program that parses
//! formats (the formatter's own check that the result means the same never
//! refuses), the result parses, and formatting it again changes nothing.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rsx::fmt::{format_source, Kind};
use rsx::source::FileId;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let text = text.to_string();
    rsx::cli::run_on_big_stack(move || {
        let parses = rsx::parser::parse(&text, FileId(0)).diags.is_empty();
        match format_source(&text, Kind::Rsx) {
            Ok(once) => {
                assert!(parses, "formatted a text that does not parse");
                assert!(
                    rsx::parser::parse(&once, FileId(0)).diags.is_empty(),
                    "the result does not parse:\n{once}"
                );
                let twice = format_source(&once, Kind::Rsx);
                assert_eq!(twice.as_deref(), Ok(once.as_str()), "not idempotent");
            }
            Err(diags) => assert!(!parses, "parses but does not format: {diags:?}\n{text}"),
        }
        0
    });
});
