//! Benchmark: `qlearn.train` on a 50 x 50 grid world with walls, 20 000
//! episodes, against a pure-Python tabular implementation of the same
//! algorithm (`benches/qlearn_grid.py`), run in the same job.
//!
//!     cargo bench --bench qlearn
//!
//! Reports updates (Q assignments, one per move) per second for the native
//! training loop, for the whole rsx program `benches/grid.rsx` (the
//! interpreter builds the world and calls `qlearn.train`), and for Python,
//! with the speed-up. Set `QLEARN_BENCH_EPISODES` for a shorter run, and
//! `QLEARN_BENCH_PYTHON` to pick the interpreter (`python3` by default;
//! `none` skips it).
//! Not a test: nothing here fails on a slow machine.

use std::process::Command;
use std::rc::Rc;
use std::time::Instant;

use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;

use rsx::run::{run_program, Program, RunOptions};
use rsx::sink::Captured;
use rsx::stdlib::qlearn::model::Rewards;
use rsx::stdlib::qlearn::train::{train, Params};

const SIZE: usize = 50;
const MAX_STEPS: u64 = 2500;
const ALPHA: f64 = 0.8;

/// The walls of `benches/qlearn_grid.py` and `benches/grid.rsx`.
fn wall(r: usize, c: usize) -> bool {
    (c % 10 == 5 && r % 10 != 2) || (r % 10 == 7 && c % 10 != 2 && c % 10 != 8)
}

fn grid() -> (Rewards, usize) {
    let name = |r: usize, c: usize| -> Rc<str> { Rc::from(format!("r{r}c{c}").as_str()) };
    let mut doors = Vec::new();
    for r in 0..SIZE {
        for c in 0..SIZE {
            if wall(r, c) {
                continue;
            }
            let mut next = Vec::new();
            let moves = [
                (r.wrapping_sub(1), c),
                (r + 1, c),
                (r, c.wrapping_sub(1)),
                (r, c + 1),
            ];
            for (nr, nc) in moves {
                if nr < SIZE && nc < SIZE && !wall(nr, nc) {
                    next.push(name(nr, nc));
                }
            }
            doors.push((name(r, c), next));
        }
    }
    let goal = name(SIZE - 1, SIZE - 1);
    let model = Rewards::from_doors(doors, &goal).expect("the grid is a valid model");
    let g = model.graph.find(&goal).expect("the goal is a state");
    (model, g)
}

/// CPU seconds this process has used (Linux; `None` elsewhere).
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn rate(updates: u64, seconds: f64) -> f64 {
    updates as f64 / seconds.max(1e-9)
}

fn main() {
    let episodes: u64 = std::env::var("QLEARN_BENCH_EPISODES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20_000);
    let (model, goal) = grid();
    assert!(
        model.reaches(goal).iter().all(|&r| r),
        "every free cell reaches the goal"
    );
    let params = Params {
        max_steps: Some(MAX_STEPS),
        ..Params::paper(ALPHA, episodes)
    };
    println!(
        "grid world {SIZE}x{SIZE}: {} free cells, {} actions; {episodes} episodes of at most {MAX_STEPS} moves, alpha {ALPHA}",
        model.graph.len(),
        model.graph.actions()
    );

    // Native: the loop qlearn.train runs. Best of three.
    let mut best = f64::INFINITY;
    let mut best_cpu = f64::INFINITY;
    let mut updates = 0;
    for seed in 0..3 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (t0, c0) = (Instant::now(), cpu_seconds());
        let out = train(&model, goal, &params, &mut rng, |_| true).expect("not stopped");
        let wall = t0.elapsed().as_secs_f64();
        if let (Some(a), Some(b)) = (c0, cpu_seconds()) {
            best_cpu = best_cpu.min(b - a);
        }
        if wall < best {
            best = wall;
            updates = out.updates;
        }
    }
    let native = rate(updates, best);
    println!(
        "rust   (native loop):  {updates:>10} updates in {best:7.3} s  = {:>12.0} updates/s",
        native
    );
    if best_cpu.is_finite() {
        println!("                        cpu {best_cpu:.2} s");
    }

    // The whole rsx program (interpreter builds the grid, calls qlearn.train).
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/grid.rsx");
    if let Ok(p) = Program::load(std::path::Path::new(path)) {
        let text = p
            .text
            .replace("episodes: 20000", &format!("episodes: {episodes}"));
        let program = Program { text, ..p };
        let cap = Captured::new();
        let opts = RunOptions {
            virtual_time: true,
            ..RunOptions::default()
        };
        let t0 = Instant::now();
        let code = run_program(&program, &opts, cap.sinks());
        let secs = t0.elapsed().as_secs_f64();
        if code == 0 {
            println!(
                "rsx    (grid.rsx):     whole program in {secs:7.3} s  (~{:>12.0} updates/s)",
                rate(updates, secs)
            );
        } else {
            println!(
                "rsx    (grid.rsx): failed with exit {code}: {}",
                cap.err.contents()
            );
        }
    }

    // Pure Python, same world and algorithm.
    let python = std::env::var("QLEARN_BENCH_PYTHON").unwrap_or_else(|_| "python3".to_string());
    if python == "none" {
        return;
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/qlearn_grid.py");
    let out = Command::new(&python)
        .arg(script)
        .arg("--episodes")
        .arg(episodes.to_string())
        .arg("--max-steps")
        .arg(MAX_STEPS.to_string())
        .output();
    match out {
        Ok(o) if o.status.success() => {
            let line = String::from_utf8_lossy(&o.stdout);
            match serde_json::from_str::<serde_json::Value>(line.trim()) {
                Ok(v) => {
                    let u = v["updates"].as_u64().unwrap_or(0);
                    let s = v["seconds"].as_f64().unwrap_or(f64::NAN);
                    let py = rate(u, s);
                    println!("python (pure, tabular): {u:>10} updates in {s:7.3} s  = {py:>12.0} updates/s");
                    println!("speed-up (updates/s, rust native / python): {:.0}x", native / py);
                    if let Some(c) = v["cpu_seconds"].as_f64() {
                        println!("                        cpu {c:.2} s");
                        if best_cpu.is_finite() && best_cpu > 0.0 {
                            let by_cpu = rate(updates, best_cpu) / rate(u, c);
                            println!("speed-up by cpu time (other load on the machine aside): {by_cpu:.0}x");
                        }
                    }
                }
                Err(e) => println!("python: cannot read its report ({e}): {line}"),
            }
        }
        Ok(o) => println!("python failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) => println!("python not run ({python}: {e})"),
    }
}
