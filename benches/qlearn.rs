//! Benchmark: `qlearn.train` on a 50 x 50 grid world with walls, 20 000
//! episodes, against a pure-Python tabular implementation of the same
//! algorithm (`benches/qlearn_grid.py`), run in the same job.
//!
//!     cargo bench --bench qlearn
//!
//! Reports updates (Q assignments, one per move) per second for the native
//! training loop, for the whole rsx program `benches/grid.rsx` (the
//! interpreter builds the world and calls `qlearn.train`), and for Python,
//! with the speed-ups. Like is compared with like: each of the three is
//! timed the same number of times (`QLEARN_BENCH_RUNS`, default 3) and its
//! best run counts; the native loop trains with the seed and stream the rsx
//! program's `train` uses, so the two make exactly the same updates, and
//! the results are compared: the rsx program must learn the same table as
//! the native loop (its route from r0c0 and its largest value), and Python
//! the same world (states) and the same converged largest value. A wrong or
//! missing result (Python not found included) fails the bench with a
//! message; `QLEARN_BENCH_PYTHON=none` leaves Python out on purpose.
//! `QLEARN_BENCH_EPISODES` makes a shorter run.

use std::process::Command;
use std::rc::Rc;
use std::time::Instant;

use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;

use rsx::run::{run_program, Program, RunOptions};
use rsx::sink::Captured;
use rsx::stdlib::qlearn::model::{QTable, Rewards};
use rsx::stdlib::qlearn::policy;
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

fn rate(updates: u64, seconds: f64) -> f64 {
    updates as f64 / seconds.max(1e-9)
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Fails the bench: a wrong or missing result is not a figure.
fn fail(msg: String) -> ! {
    eprintln!("qlearn bench FAILED: {msg}");
    std::process::exit(1);
}

/// The best (lowest) wall time of `runs` runs of `f`, with its result.
fn best_of<T>(runs: u64, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best: Option<(f64, T)> = None;
    for _ in 0..runs.max(1) {
        let t0 = Instant::now();
        let out = f();
        let secs = t0.elapsed().as_secs_f64();
        if best.as_ref().is_none_or(|(b, _)| secs < *b) {
            best = Some((secs, out));
        }
    }
    best.unwrap_or_else(|| fail("no run".into()))
}

fn main() {
    let episodes = env_u64("QLEARN_BENCH_EPISODES", 20_000);
    let runs = env_u64("QLEARN_BENCH_RUNS", 3);
    let (model, goal) = grid();
    if !model.reaches(goal).iter().all(|&r| r) {
        fail("some free cell cannot reach the goal".into());
    }
    let params = Params {
        max_steps: Some(MAX_STEPS),
        ..Params::paper(ALPHA, episodes)
    };
    println!(
        "grid world {SIZE}x{SIZE}: {} free cells, {} actions; {episodes} episodes of at most {MAX_STEPS} moves, alpha {ALPHA}; best of {runs} runs each",
        model.graph.len(),
        model.graph.actions()
    );

    // Native: the loop qlearn.train runs, with the generator the rsx
    // program's first `train` gets (--seed 0, stream 1).
    let (native_secs, out) = best_of(runs, || {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        rng.set_stream(1);
        train(&model, goal, &params, &mut rng, |_| true).unwrap_or_else(|| fail("training stopped".into()))
    });
    let updates = out.updates;
    let native = rate(updates, native_secs);
    let table = QTable {
        graph: model.graph.clone(),
        q: out.q.clone(),
        meta: Default::default(),
        ints: false,
    };
    let start = model
        .graph
        .find("r0c0")
        .unwrap_or_else(|| fail("no cell r0c0".into()));
    let route = policy::path(&table, start, goal).unwrap_or_else(|e| fail(format!("native route: {e:?}")));
    let q_max = out.q.iter().copied().fold(0.0, f64::max);
    println!(
        "rust   (native loop):  {updates:>10} updates in {native_secs:7.3} s  = {native:>12.0} updates/s"
    );

    // The whole rsx program (interpreter builds the grid, calls qlearn.train).
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/grid.rsx");
    let p = Program::load(std::path::Path::new(path)).unwrap_or_else(|e| fail(e));
    let text = p
        .text
        .replace("episodes: 20000", &format!("episodes: {episodes}"));
    if !text.contains(&format!("episodes: {episodes}")) {
        fail("benches/grid.rsx no longer sets `episodes: 20000`".into());
    }
    let program = Program { text, ..p };
    let (rsx_secs, printed) = best_of(runs, || {
        let cap = Captured::new();
        let opts = RunOptions {
            virtual_time: true,
            ..RunOptions::default()
        };
        let code = run_program(&program, &opts, cap.sinks());
        if code != 0 {
            fail(format!("grid.rsx exited {code}: {}", cap.err.contents()));
        }
        cap.out.contents()
    });
    let want_route = format!("moves from r0c0 to the goal: {}", route.len() - 1);
    let want_max = format!("largest Q: {}", rsx::value::format_float(q_max));
    if !printed.contains(&want_route) || !printed.contains(&want_max) {
        fail(format!(
            "grid.rsx learned another table than the native loop with the same seed:\n{printed}expected `{want_route}` and `{want_max}`"
        ));
    }
    let rsx_rate = rate(updates, rsx_secs);
    println!("rsx    (grid.rsx):     {updates:>10} updates in {rsx_secs:7.3} s  = {rsx_rate:>12.0} updates/s (whole program)");

    // Pure Python, same world and algorithm.
    let python = std::env::var("QLEARN_BENCH_PYTHON").unwrap_or_else(|_| "python3".to_string());
    if python == "none" {
        println!("python: left out (QLEARN_BENCH_PYTHON=none)");
        return;
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/qlearn_grid.py");
    let (_, report) = best_of(runs, || {
        let o = Command::new(&python)
            .arg(script)
            .arg("--episodes")
            .arg(episodes.to_string())
            .arg("--max-steps")
            .arg(MAX_STEPS.to_string())
            .output()
            .unwrap_or_else(|e| {
                fail(format!(
                    "cannot run {python}: {e} (QLEARN_BENCH_PYTHON=none leaves Python out)"
                ))
            });
        if !o.status.success() {
            fail(format!("python failed: {}", String::from_utf8_lossy(&o.stderr)));
        }
        let line = String::from_utf8_lossy(&o.stdout).into_owned();
        serde_json::from_str::<serde_json::Value>(line.trim())
            .unwrap_or_else(|e| fail(format!("cannot read python's report ({e}): {line}")))
    });
    // (best_of picked by the wall time of the whole process; the rate uses
    // the training time python measured itself.)
    let u = report["updates"]
        .as_u64()
        .unwrap_or_else(|| fail("python reported no updates".into()));
    let s = report["seconds"]
        .as_f64()
        .unwrap_or_else(|| fail("python reported no time".into()));
    let states = report["states"].as_u64().unwrap_or(0);
    let py_max = report["q_max"].as_f64().unwrap_or(f64::NAN);
    if states != model.graph.len() as u64 {
        fail(format!(
            "python's world has {states} cells, rsx's {}",
            model.graph.len()
        ));
    }
    if (py_max - q_max).abs() > 1e-6 * q_max.max(1.0) {
        fail(format!(
            "python's largest Q is {py_max}, rsx's {q_max}: not the same algorithm"
        ));
    }
    let py = rate(u, s);
    println!("python (pure, tabular): {u:>10} updates in {s:7.3} s  = {py:>12.0} updates/s");
    println!(
        "speed-up over python (updates/s): native {:.0}x, whole rsx program {:.0}x",
        native / py,
        rsx_rate / py
    );
}
