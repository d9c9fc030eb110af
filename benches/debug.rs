//! Benchmark: what a debugger costs. Each program of `benches/lang/` that
//! computes without a robot (fib, loop, sieve, closures) runs in this
//! process as `rsx run` runs it and as `rsx debug` / `rsx dap` run it with
//! no breakpoint set (the engine attached, never stopping), and the times
//! are compared: the debug run must stay within 10 % of the plain run.
//!
//!     cargo bench --bench debug
//!
//! Each way runs `DEBUG_BENCH_RUNS` times (default 3), alternating, and
//! its best run counts; both must print the same. A program over the
//! limit fails the bench. `DEBUG_BENCH_PROGRAMS=fib,loop` runs only those.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use rsx::debug::engine::{Attend, Frontend, Resume, Session};
use rsx::debug::inspect::Stop;
use rsx::debug::launch;
use rsx::run::{run_program, Program, RunOptions};
use rsx::sink::Captured;

/// A front end that never stops the program.
struct Never;

impl Frontend for Never {
    fn stopped(&mut self, _at: &mut Stop<'_, '_>) -> Resume {
        Resume::Continue
    }

    fn attend(&mut self, _session: &mut Session) -> Attend {
        Attend::Go
    }
}

/// Most a debug run may take, as a share of the plain run.
const LIMIT: f64 = 1.10;

fn opts() -> RunOptions {
    RunOptions {
        virtual_time: true,
        ..RunOptions::default()
    }
}

fn plain(program: &Program) -> (Duration, String) {
    let cap = Captured::new();
    let t = Instant::now();
    let code = run_program(program, &opts(), cap.sinks());
    let dt = t.elapsed();
    assert_eq!(code, 0, "{}: {}", program.name, cap.err.contents());
    (dt, cap.out.contents())
}

fn debugged(program: &Program) -> (Duration, String) {
    let cap = Captured::new();
    let mut sinks = cap.sinks();
    let t = Instant::now();
    let prepared = match launch::prepare(program, &opts(), &mut sinks) {
        Ok(p) => p,
        Err(code) => panic!("{}: exit {code}: {}", program.name, cap.err.contents()),
    };
    let (code, _) = launch::run(prepared, Never, &mut sinks);
    let dt = t.elapsed();
    assert_eq!(code, 0, "{}: {}", program.name, cap.err.contents());
    (dt, cap.out.contents())
}

fn main() {
    let runs: usize = std::env::var("DEBUG_BENCH_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3)
        .max(1);
    let names: Vec<String> = match std::env::var("DEBUG_BENCH_PROGRAMS") {
        Ok(s) => s.split(',').map(str::to_string).collect(),
        Err(_) => ["fib", "loop", "sieve", "closures"].map(String::from).to_vec(),
    };
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("benches")
        .join("lang");
    let mut failed = Vec::new();
    println!("{:<10} {:>10} {:>10} {:>7}", "program", "plain", "debug", "ratio");
    for name in &names {
        let program = Program::load(&dir.join(format!("{name}.rsx"))).expect("a bench program");
        let (mut best_plain, mut best_debug) = (Duration::MAX, Duration::MAX);
        for _ in 0..runs {
            let (tp, out_p) = plain(&program);
            let (td, out_d) = debugged(&program);
            assert_eq!(out_p, out_d, "{name}: the debug run printed something else");
            best_plain = best_plain.min(tp);
            best_debug = best_debug.min(td);
        }
        let ratio = best_debug.as_secs_f64() / best_plain.as_secs_f64();
        println!(
            "{name:<10} {:>9.3}s {:>9.3}s {ratio:>7.3}",
            best_plain.as_secs_f64(),
            best_debug.as_secs_f64()
        );
        if ratio > LIMIT {
            failed.push(format!("{name}: the debug run took {ratio:.3}x the plain run"));
        }
    }
    if !failed.is_empty() {
        eprintln!("debug bench: over the {LIMIT}x limit:\n{}", failed.join("\n"));
        std::process::exit(1);
    }
}
