//! Scale in one process (`cargo bench --bench scale`): a token ring of N
//! robots in one virtual-time scenario (`benches/ring/ring.rsx`, each robot
//! its own interpreter, program and pod), run by the `rsx` binary as a
//! child process: its wall time and peak memory. Goal on a 2-core machine:
//! 10 000 robots within 20 s and 2 GB, and the cost linear in N (the
//! scheduler keeps ready robots in a set, wake-ups in a heap and names in a
//! map, so no step looks at every robot).
//!
//! `SCALE_RING=1000,4000` chooses the sizes (default 1000 and 10000). The
//! run checks the ring's answer: the last robot's line and every robot's
//! end, else it fails rather than print a figure.

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn ring_file(dir: &std::path::Path, n: usize) -> std::path::PathBuf {
    let program = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/ring/ring.rsx");
    let mut toml = String::from("name = \"ring\"\n");
    for i in 0..n {
        toml.push_str(&format!(
            "[[robot]]\nname = \"R{i}\"\nprogram = {:?}\nargs = [\"{i}\", \"{n}\"]\n",
            program.display().to_string()
        ));
    }
    let path = dir.join(format!("ring{n}.toml"));
    std::fs::File::create(&path)
        .and_then(|mut f| f.write_all(toml.as_bytes()))
        .expect("the ring file is written");
    path
}

/// Peak resident memory of a live process, in MiB (Linux).
fn peak_mib(pid: u32) -> Option<f64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb / 1024.0)
}

fn main() {
    let sizes: Vec<usize> = std::env::var("SCALE_RING")
        .unwrap_or_else(|_| "1000,10000".into())
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    let dir = tempfile::tempdir().expect("a temporary directory");
    let mut failed = false;
    for n in sizes {
        let file = ring_file(dir.path(), n);
        let out_path = dir.path().join(format!("out{n}.txt"));
        let t0 = Instant::now();
        let mut child = Command::new(env!("CARGO_BIN_EXE_rsx"))
            .args(["scenario", "--virtual-time"])
            .arg(&file)
            .stdout(std::fs::File::create(&out_path).expect("the log file"))
            .stderr(Stdio::inherit())
            .spawn()
            .expect("rsx runs");
        let mut peak: f64 = 0.0;
        let status = loop {
            if let Some(p) = peak_mib(child.id()) {
                peak = peak.max(p);
            }
            if let Some(s) = child.try_wait().expect("the ring runs") {
                break s;
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let took = t0.elapsed();
        let log = std::fs::read_to_string(&out_path).unwrap_or_default();
        let finished = log.lines().filter(|l| l.ends_with("  finished")).count();
        let went_round = log.contains(&format!("the token went round {n} robots"));
        if !status.success() || finished != n || !went_round {
            eprintln!("ring of {n}: wrong result (exit {status}, {finished} robots finished, token round: {went_round})");
            std::process::exit(1);
        }
        println!(
            "ring of {n:>6} robots: {:>6.2} s, peak {:>7.1} MiB, {:>6.1} µs and {:>5.1} KiB per robot",
            took.as_secs_f64(),
            peak,
            took.as_secs_f64() * 1e6 / n as f64,
            peak * 1024.0 / n as f64
        );
        if n >= 10_000 && (took > Duration::from_secs(20) || peak > 2048.0) {
            println!("  goal missed: 10 000 robots within 20 s and 2 GB");
            failed = true;
        }
    }
    if failed {
        std::process::exit(2);
    }
}
