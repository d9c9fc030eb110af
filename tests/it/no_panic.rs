//! No input makes rsx panic: random bytes and random token soup go through
//! the lexer, parser, resolver and (with a time limit) the interpreter, and
//! every outcome is an exit code with diagnostics, never a panic.

use std::time::Duration;

use proptest::prelude::*;
use rsx::run::{self, Program, RunOptions};
use rsx::sink::Captured;
use rsx::sync::Interrupt;

/// Runs a program to completion or for at most 300 ms, on a big stack.
fn run_limited(text: String) -> i32 {
    let stop = Interrupt::new();
    let flag = stop.clone();
    let handle = std::thread::Builder::new()
        .stack_size(rsx::cli::STACK_SIZE)
        .spawn(move || {
            let program = Program {
                name: "fuzz.rsx".into(),
                path: None,
                text,
            };
            let opts = RunOptions {
                virtual_time: true,
                interrupt: Some(flag),
                ..RunOptions::default()
            };
            let cap = Captured::new();
            let code = run::run_program(&program, &opts, cap.sinks());
            // Rendering the diagnostics must work too.
            let _ = cap.err.contents();
            code
        })
        .expect("spawn");
    let watchdog = {
        let stop = stop.clone();
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(300));
            stop.raise();
        })
    };
    let code = handle.join().expect("the interpreter panicked");
    drop(watchdog);
    code
}

const WORDS: &[&str] = &[
    "let",
    "const",
    "if",
    "then",
    "elseif",
    "else",
    "end",
    "while",
    "do",
    "for",
    "to",
    "step",
    "in",
    "break",
    "continue",
    "func",
    "return",
    "macro",
    "import",
    "try",
    "catch",
    "and",
    "or",
    "not",
    "true",
    "false",
    "nil",
    "move",
    "jump",
    "maxspd",
    "accel",
    "decel",
    "accdec",
    "minpos",
    "maxpos",
    "initpos",
    "p0pos",
    "invert",
    "power",
    "digout",
    "wait",
    "pause",
    "restart",
    "all",
    "by",
    "default",
    "on",
    "off",
    "x",
    "y",
    "f",
    "m",
    "print",
    "len",
    "range",
    "push",
    "pop",
    "str",
    "int",
    "random",
    "pos",
    "sensor",
    "qlearn",
    "msg",
    "world",
    "0",
    "1",
    "-1",
    "2.5",
    "1e3",
    "9223372036854775807",
    "\"s\"",
    "\"\\n\"",
    "+",
    "-",
    "*",
    "/",
    "//",
    "%",
    "==",
    "!=",
    "<",
    "<=",
    ">",
    ">=",
    "=",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ",",
    ".",
    ":",
    ";",
    "\n",
    "#c\n",
];

fn soup() -> impl Strategy<Value = String> {
    prop::collection::vec(prop::sample::select(WORDS), 0..60).prop_map(|ws| ws.join(" "))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, .. ProptestConfig::default() })]

    #[test]
    fn token_soup_never_panics(text in soup()) {
        let code = run_limited(text);
        prop_assert!([0, 1, 2, 3, 130].contains(&code), "exit code {code}");
    }

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let code = run_limited(text);
        prop_assert!([0, 1, 2, 3, 130].contains(&code), "exit code {code}");
    }
}

#[test]
fn deep_nesting_is_a_diagnostic_not_a_crash() {
    for text in [
        format!("print({}1{})", "(".repeat(50_000), ")".repeat(50_000)),
        format!("let x = {}1{}", "[".repeat(20_000), "]".repeat(20_000)),
        format!(
            "{}print(1)\n{}",
            "if true then\n".repeat(5_000),
            "end\n".repeat(5_000)
        ),
        format!("print(1{})", " + 1".repeat(20_000)),
        format!("print({}", "-".repeat(100_000)),
    ] {
        let code = run_limited(text);
        assert!(code == 0 || code == 1, "exit code {code}");
    }
}
