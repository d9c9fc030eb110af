//! `rsx compile` on any program, with a step budget: a script or a
//! diagnostic, never a panic, an abort or a hang (a macro repeated forever
//! is validated or refused). Programs that import modules are skipped
//! (they could write files).
#![no_main]

use libfuzzer_sys::fuzz_target;
use rsx::run::{Program, RunOptions};
use rsx::sink::Captured;

#[global_allocator]
static ALLOC: rsx::limits::CountingAlloc = rsx::limits::CountingAlloc;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if text.to_ascii_lowercase().contains("import") {
        return;
    }
    let program = Program {
        name: "fuzz.rsx".into(),
        path: None,
        text: text.to_string(),
    };
    let opts = RunOptions {
        virtual_time: true,
        max_steps: Some(20_000),
        timeout_ms: Some(2_000),
        max_memory: Some(rsx::limits::heap_in_use() + (64 << 20)),
        ..RunOptions::default()
    };
    let code = rsx::cli::run_on_big_stack(move || {
        let captured = Captured::new();
        let code = rsx::compile::compile_program(&program, &opts, true, captured.sinks());
        // What compiles is plain Rascal that rsx reads back.
        if code == 0 {
            let script = captured.emit.contents();
            let again = rsx::parser::parse(&script, rsx::source::FileId(0));
            assert!(again.diags.is_empty(), "the compiled script does not parse:\n{script}");
        }
        code
    });
    assert!(matches!(code, 0 | 1), "exit code {code}");
});
