//! A training that is told to stop (Ctrl-C, a test's time limit) stops at
//! its next check and the run ends as interrupted, without output.

use std::time::{Duration, Instant};

use rsx::run::{run_program, Program, RunOptions, EXIT_INTERRUPTED};
use rsx::sink::Captured;
use rsx::sync::Interrupt;

#[test]
fn an_endless_training_stops_when_interrupted() {
    // A billion episodes would take minutes; the flag is raised after 200 ms.
    let text = r#"
import qlearn
let R = qlearn.rooms({"A": ["B"], "B": ["A", "C"], "C": ["B"]}, "C")
let Q = qlearn.train(R, "C", 0.8, 1000000000)
print("finished")
"#;
    let program = Program {
        name: "endless.rsx".into(),
        path: None,
        text: text.into(),
    };
    let flag = Interrupt::new();
    let raise = flag.clone();
    let raiser = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(200));
        raise.raise();
    });
    let opts = RunOptions {
        virtual_time: true,
        interrupt: Some(flag),
        ..RunOptions::default()
    };
    let cap = Captured::new();
    let started = Instant::now();
    let code = run_program(&program, &opts, cap.sinks());
    let _ = raiser.join();
    assert_eq!(code, EXIT_INTERRUPTED, "{}", cap.err.contents());
    assert!(started.elapsed() < Duration::from_secs(20));
    assert_eq!(cap.out.contents(), "");
    assert_eq!(cap.err.contents(), "interrupted\n");
}
