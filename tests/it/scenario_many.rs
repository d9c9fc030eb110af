//! A virtual-time scenario of many robots: every robot is a coroutine on
//! one thread (no thread per robot, no cap of 64), the token passes the
//! whole ring in order, and two runs print the same bytes.

use std::process::Command;

/// A ring of `n` robots running `benches/ring/ring.rsx`.
fn ring(dir: &std::path::Path, n: usize) -> std::path::PathBuf {
    let program = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/ring/ring.rsx");
    let mut toml = String::from("name = \"ring\"\n");
    for i in 0..n {
        toml.push_str(&format!(
            "[[robot]]\nname = \"R{i}\"\nprogram = {:?}\nargs = [\"{i}\", \"{n}\"]\n",
            program.display().to_string()
        ));
    }
    let path = dir.join("ring.toml");
    std::fs::write(&path, toml).expect("the scenario is written");
    path
}

#[test]
fn three_hundred_robots_pass_a_token_around_in_virtual_time() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let n = 300;
    let path = ring(dir.path(), n);
    let run = || {
        Command::new(env!("CARGO_BIN_EXE_rsx"))
            .args(["scenario", "--virtual-time"])
            .arg(&path)
            .output()
            .expect("rsx runs")
    };
    let first = run();
    let stdout = String::from_utf8_lossy(&first.stdout).into_owned();
    assert_eq!(
        first.status.code(),
        Some(0),
        "{stdout}\n{}",
        String::from_utf8_lossy(&first.stderr)
    );
    // Each robot moves once, 100 * (i % 5) units from where it stands at 0:
    // 0, 50, 100, 150 and 200 ms (plus rounding) in turn.
    assert!(
        stdout.contains("R299  the token went round 300 robots in"),
        "{stdout}"
    );
    let finished = stdout.lines().filter(|l| l.ends_with("  finished")).count();
    assert_eq!(finished, n, "every robot finishes");
    // The token went round in order: R1 got it from R0 before R2 from R1.
    let order: Vec<usize> = stdout
        .lines()
        .filter_map(|l| l.split("-> R").nth(1))
        .filter_map(|rest| rest.split_whitespace().next()?.parse().ok())
        .collect();
    assert_eq!(order, (1..n).collect::<Vec<_>>());
    let second = run();
    assert_eq!(first.stdout, second.stdout, "two runs print the same bytes");
}
