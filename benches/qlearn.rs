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
//! the native loop (its route from r0c0 and its largest value). Python
//! draws from its own generator, so its table is another sample of the same
//! process; that it runs the same algorithm is checked two ways, at any
//! number of episodes: given the very random numbers rsx's training drew
//! for its first [`REPLAYED`] episodes (`--replay`), Python must learn
//! exactly the table the native loop learns in those episodes, and over
//! the timed run its moves per episode must agree with rsx's within five
//! standard errors (a z test: episodes are independent, so a false alarm
//! has odds below one in a million). A wrong or missing result (Python not
//! found included) fails the bench with a message;
//! `QLEARN_BENCH_PYTHON=none` leaves Python out on purpose.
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
/// Episodes Python replays with rsx's random numbers.
const REPLAYED: u64 = 300;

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

/// The random numbers the paper's training draws, replayed with the
/// generator `train` gets: a start per episode (`below(n)`), then an action
/// per move (`below(k)` of the state's k actions) until the goal or
/// `MAX_STEPS`. Returns the moves of each episode and, for the first
/// `keep` episodes, every draw as a float in [0, 1) that Python's
/// `int(random() * k)` turns into the same choice.
fn draws(model: &Rewards, goal: usize, episodes: u64, keep: u64) -> (Vec<u64>, Vec<f64>) {
    use rsx::stdlib::qlearn::train::below;
    let g = &model.graph;
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    rng.set_stream(1);
    let (mut steps, mut kept) = (Vec::new(), Vec::new());
    let as_float = |i: u32, k: u32| (f64::from(i) + 0.5) / f64::from(k);
    for e in 0..episodes {
        let n = g.len() as u32;
        let start = below(&mut rng, n);
        if e < keep {
            kept.push(as_float(start, n));
        }
        let mut s = start as usize;
        let mut moves = 0;
        loop {
            let targets = g.targets_of(s);
            let k = targets.len() as u32;
            if k == 0 {
                break;
            }
            let a = below(&mut rng, k);
            if e < keep {
                kept.push(as_float(a, k));
            }
            s = targets[a as usize] as usize;
            moves += 1;
            if s == goal || moves >= MAX_STEPS {
                break;
            }
        }
        steps.push(moves);
    }
    (steps, kept)
}

fn mean_and_variance(v: &[u64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<u64>() as f64 / n;
    let var = v.iter().map(|&x| (x as f64 - mean).powi(2)).sum::<f64>() / n;
    (mean, var)
}

/// Python trained with rsx's random numbers for `episodes` episodes must
/// learn exactly the table the native loop learns.
fn replay_in_python(python: &str, script: &str, model: &Rewards, goal: usize, episodes: u64, kept: &[f64]) {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    rng.set_stream(1);
    let params = Params {
        max_steps: Some(MAX_STEPS),
        ..Params::paper(ALPHA, episodes)
    };
    let native =
        train(model, goal, &params, &mut rng, |_| true).unwrap_or_else(|| fail("training stopped".into()));
    let mut file = tempfile::NamedTempFile::new().unwrap_or_else(|e| fail(format!("a temporary file: {e}")));
    // As 32-bit floats, little-endian: exact enough for `int(x * k)`.
    let bytes: Vec<u8> = kept.iter().flat_map(|&x| (x as f32).to_le_bytes()).collect();
    std::io::Write::write_all(&mut file, &bytes).unwrap_or_else(|e| fail(format!("write the draws: {e}")));
    let o = Command::new(python)
        .arg(script)
        .args([
            "--episodes",
            &episodes.to_string(),
            "--max-steps",
            &MAX_STEPS.to_string(),
        ])
        .arg("--replay")
        .arg(file.path())
        .output()
        .unwrap_or_else(|e| {
            fail(format!(
                "cannot run {python}: {e} (QLEARN_BENCH_PYTHON=none leaves Python out)"
            ))
        });
    if !o.status.success() {
        fail(format!(
            "python --replay failed: {}",
            String::from_utf8_lossy(&o.stderr)
        ));
    }
    let report: serde_json::Value = serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| fail(format!("cannot read python's replay ({e})")));
    let q: Vec<f64> = report["q"]
        .as_array()
        .map(|a| a.iter().filter_map(|v| v.as_f64()).collect())
        .unwrap_or_default();
    if report["updates"].as_u64() != Some(native.updates) {
        fail(format!(
            "replaying rsx's random numbers, python made {} updates, rsx {}: not the same algorithm",
            report["updates"], native.updates
        ));
    }
    if q != native.q {
        let first = q.iter().zip(&native.q).position(|(a, b)| a != b);
        fail(format!(
            "replaying rsx's random numbers, python learned another table ({} values, rsx {}; first difference at action {first:?}): not the same algorithm",
            q.len(),
            native.q.len()
        ));
    }
    println!(
        "python replaying rsx's random numbers: the same {} updates and all {} values of the table ({} not 0) after {episodes} episodes",
        native.updates,
        q.len(),
        q.iter().filter(|&&v| v != 0.0).count()
    );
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
    let replayed = REPLAYED.min(episodes);
    let (steps, kept) = draws(&model, goal, episodes, replayed);
    if steps.iter().sum::<u64>() != updates {
        fail("the replayed draws do not give the native loop's moves: the bench no longer knows how `train` draws".into());
    }
    replay_in_python(&python, script, &model, goal, replayed, &kept);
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
    if states != model.graph.len() as u64 {
        fail(format!(
            "python's world has {states} cells, rsx's {}",
            model.graph.len()
        ));
    }
    // The moves per episode: the same distribution, whatever the generator.
    let (rs_mean, rs_var) = mean_and_variance(&steps);
    let py_mean = report["steps_mean"].as_f64().unwrap_or(f64::NAN);
    let py_var = report["steps_variance"].as_f64().unwrap_or(f64::NAN);
    let e = episodes.max(1) as f64;
    let z = (py_mean - rs_mean).abs() / ((py_var + rs_var) / e).sqrt().max(1e-9);
    println!(
        "moves per episode: python {py_mean:.1}, rsx {rs_mean:.1} (standard deviations {:.1} and {:.1}; z = {z:.2}, at most 5)",
        py_var.sqrt(),
        rs_var.sqrt()
    );
    if z.is_nan() || z > 5.0 {
        fail(format!(
            "python's episodes make {py_mean:.1} moves on average, rsx's {rs_mean:.1} (z = {z:.1}): not the same algorithm"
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
