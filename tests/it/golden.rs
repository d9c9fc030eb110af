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
