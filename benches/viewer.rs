//! Benchmark: what `--record FILE.mcap` costs a motion-heavy program in
//! virtual time (docs/viewer.md; the target is at most 20 % more time).
//!
//!     cargo bench --bench viewer
//!
//! Prints the cost and exits non-zero when it is over the target
//! (`VIEWER_BENCH_LIMIT`, percent, default 20).
//!
//! The program moves two servos back and forth (`VIEWER_BENCH_MOVES`
//! times, default 20 000; each move takes about 700 ms of robot time, so
//! the recording holds about 30 servo samples per move) and prints every
//! hundredth move. It runs in-process, in virtual time, without and with a
//! recording to a temporary file; each is timed `VIEWER_BENCH_RUNS` times
//! (default 5) and its best run counts. The recording is read back and
//! must hold every sample: a run that recorded less fails the bench.
//! Last, the Foxglove SDK alone writes as many messages of a lean
//! sample's size: the floor of what a recording with one message per
//! sample can cost (`VIEWER_BENCH_FLOORS=1`: also with and without the
//! MCAP CRCs).

use std::time::{Duration, Instant};

use rsx::driver::view::{View, ViewArgs};
use rsx::run::{run_program, Program, RunOptions};
use rsx::sink::Captured;

fn env_or(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn fail(msg: String) -> ! {
    eprintln!("viewer bench: {msg}");
    std::process::exit(1)
}

fn program(moves: u64) -> Program {
    let text = format!(
        "for i = 1 to {moves} do\n  let p = (i % 2) * 1000 - 500\n  move 1 to p, 2 to -p\n  if i % 100 == 0 then\n    print(\"move\", i)\n  end\nend\n"
    );
    Program {
        name: "bench.rsx".into(),
        path: None,
        text,
    }
}

/// One run; its wall time, and the recording's size when it records.
fn run(p: &Program, record: Option<&std::path::Path>) -> (Duration, Option<u64>) {
    let mut opts = RunOptions {
        virtual_time: true,
        ..RunOptions::default()
    };
    let args = ViewArgs {
        record: record.map(|p| p.to_path_buf()),
        live: None,
    };
    let started = Instant::now();
    let view = View::open(&args).unwrap_or_else(|e| fail(e));
    opts.observer = view.as_ref().map(|v| v.robot(None));
    let cap = Captured::new();
    let code = run_program(p, &opts, cap.sinks());
    drop(opts);
    if let Some(v) = &view {
        v.close().unwrap_or_else(|e| fail(e));
    }
    let took = started.elapsed();
    if code != 0 {
        fail(format!("the program failed: {}", cap.err.contents()));
    }
    (
        took,
        record.map(|p| std::fs::metadata(p).map(|m| m.len()).unwrap_or(0)),
    )
}

/// The floor: `count` messages of a lean servo sample's size logged
/// through the Foxglove SDK to an MCAP file with rsx's writer options and
/// nothing else (no interpreter, no sampling, no JSON).
fn sdk_floor(file: &std::path::Path, count: u64, options: foxglove::McapWriteOptions) -> Duration {
    let ctx = foxglove::Context::new();
    let started = Instant::now();
    let out = std::fs::File::create(file).unwrap_or_else(|e| fail(e.to_string()));
    let writer = ctx
        .mcap_writer_with_options(options)
        .create(std::io::BufWriter::new(out))
        .unwrap_or_else(|e| fail(e.to_string()));
    let channel = ctx
        .channel_builder("/floor")
        .message_encoding("json")
        .build_raw()
        .unwrap_or_else(|e| fail(e.to_string()));
    let payload = br#"{"servo":1,"pos":-123,"target":500,"speed":100,"moving":true}"#;
    for i in 0..count {
        channel.log_with_meta(payload, foxglove::PartialMetadata::with_log_time(i * 50_000_000));
    }
    writer.close().unwrap_or_else(|e| fail(e.to_string()));
    started.elapsed()
}

fn main() {
    let moves = env_or("VIEWER_BENCH_MOVES", 20_000);
    let runs = env_or("VIEWER_BENCH_RUNS", 5).max(1);
    let p = program(moves);
    let dir = tempfile::tempdir().unwrap_or_else(|e| fail(e.to_string()));
    let file = dir.path().join("bench.mcap");
    let mut plain = Duration::MAX;
    let mut recorded = Duration::MAX;
    let mut size = 0;
    for _ in 0..runs {
        plain = plain.min(run(&p, None).0);
        let (t, s) = run(&p, Some(&file));
        recorded = recorded.min(t);
        size = s.unwrap_or(0);
    }
    let bytes = std::fs::read(&file).unwrap_or_else(|e| fail(e.to_string()));
    let summary = mcap::Summary::read(&bytes)
        .ok()
        .flatten()
        .unwrap_or_else(|| fail("the recording has no summary".into()));
    let messages = summary.stats.map(|s| s.message_count).unwrap_or(0);
    // Each move: a start and an end sample per servo, and the samples
    // every 50 ms in between (about 11 per servo for 1000 units).
    if messages < moves * 2 * 12 {
        fail(format!("only {messages} messages recorded for {moves} moves"));
    }
    let overhead = recorded.as_secs_f64() / plain.as_secs_f64() - 1.0;
    println!("viewer bench: {moves} moves in virtual time, best of {runs}");
    println!("  without --record: {:>8.1} ms", plain.as_secs_f64() * 1000.0);
    println!(
        "  with --record:    {:>8.1} ms  ({messages} messages, {:.1} MB)",
        recorded.as_secs_f64() * 1000.0,
        size as f64 / 1e6
    );
    let limit = env_or("VIEWER_BENCH_LIMIT", 20) as f64;
    println!(
        "  cost of recording: {:+.1} % (the target: at most {limit} %)",
        overhead * 100.0
    );
    let floor = (0..runs)
        .map(|_| sdk_floor(&file, messages, rsx::viewer::write_options()))
        .min()
        .unwrap_or_default();
    if std::env::var_os("VIEWER_BENCH_FLOORS").is_some() {
        let crc = rsx::viewer::write_options()
            .calculate_chunk_crcs(true)
            .calculate_data_section_crc(true);
        let no_crc = rsx::viewer::write_options()
            .calculate_chunk_crcs(false)
            .calculate_data_section_crc(false);
        for (name, o) in [("with CRCs", crc), ("without CRCs", no_crc)] {
            let t = (0..runs)
                .map(|_| sdk_floor(&file, messages, o.clone()))
                .min()
                .unwrap_or_default();
            println!("  the SDK alone {name}: {:.1} ms", t.as_secs_f64() * 1000.0);
        }
    }
    println!(
        "  the SDK alone, {messages} such messages: {:.1} ms ({:.0} ns a message)",
        floor.as_secs_f64() * 1000.0,
        floor.as_secs_f64() * 1e9 / messages.max(1) as f64
    );
    if overhead * 100.0 > limit {
        fail(format!(
            "recording costs {:+.1} %, over the target of {limit} %",
            overhead * 100.0
        ));
    }
}
