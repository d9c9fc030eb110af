//! `rsx check`: lex, parse and resolve any text, and render the
//! diagnostics (spans must stay inside the text).
#![no_main]

use libfuzzer_sys::fuzz_target;
use rsx::run::{load_program, Program};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let program = Program {
        name: "fuzz.rsx".into(),
        path: None,
        text: text.to_string(),
    };
    if let Err(r) = load_program(&program) {
        let mut out = Vec::new();
        let _ = rsx::diag::render_all(&r.sources, &r.diags, false, &mut out);
    }
});
