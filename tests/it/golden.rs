//! Runs the golden-file suite (`tests/golden/`) through the same runner as
//! `rsx test`, so `cargo test` fails when any case's output changes.

#[test]
fn golden_suite() {
    let summary = rsx::golden::run_paths(&["tests/golden".into()], false).expect("tests/golden is readable");
    let report = summary.report();
    assert!(
        summary.results.len() >= 80,
        "the suite should hold at least 80 cases, found {}",
        summary.results.len()
    );
    assert_eq!(summary.failed(), 0, "\n{report}");
    println!("{report}");
}

/// While the tree walker remains beside the bytecode VM, the whole suite
/// must give the same bytes under it too (`RSX_ENGINE=walk`, in a separate
/// process so the choice cannot leak into other tests).
#[test]
fn golden_suite_on_the_tree_walker() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(["test", "tests/golden"])
        .env("RSX_ENGINE", "walk")
        .output()
        .expect("rsx runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains(" passed, 0 failed"), "{stdout}");
}
