//! `rsx compile` on any program, with a step budget (see `fuzz/targets.rs`).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[allow(dead_code)]
mod targets {
    include!("../targets.rs");
}

#[global_allocator]
static ALLOC: rsx::limits::CountingAlloc = rsx::limits::CountingAlloc;

fuzz_target!(|data: &[u8]| targets::compile(data));
