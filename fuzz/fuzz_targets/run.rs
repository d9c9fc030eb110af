//! The interpreter on any program, with a step and a memory budget: the
//! run ends (normally or with a diagnostic), never with a panic, a stack
//! overflow, an abort or a hang. Programs that import modules or call
//! `winsock` are skipped: they could write files or reach a hub.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rsx::run::{run_program, Program, RunOptions, TargetSpec};
use rsx::sink::Sinks;

#[global_allocator]
static ALLOC: rsx::limits::CountingAlloc = rsx::limits::CountingAlloc;

fn quiet() -> Sinks {
    Sinks {
        out: Box::new(std::io::sink()),
        err: Box::new(std::io::sink()),
        emit: Box::new(std::io::sink()),
        trace: Box::new(std::io::sink()),
        color: false,
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let lower = text.to_ascii_lowercase();
    if lower.contains("import") || lower.contains("winsock") {
        return;
    }
    let program = Program {
        name: "fuzz.rsx".into(),
        path: None,
        text: text.to_string(),
    };
    let opts = RunOptions {
        target: if text.len() % 2 == 0 { TargetSpec::Sim } else { TargetSpec::Emit },
        virtual_time: true,
        trace: true,
        hub: Some("127.0.0.1:9".into()),
        max_steps: Some(20_000),
        timeout_ms: Some(2_000),
        max_memory: Some(heap_now() + (64 << 20)),
        ..RunOptions::default()
    };
    let code = rsx::cli::run_on_big_stack(move || run_program(&program, &opts, quiet()));
    assert!(matches!(code, 0 | 1 | 2 | 3), "exit code {code}");
});

fn heap_now() -> usize {
    rsx::limits::heap_in_use()
}
