//! The Debug Adapter Protocol's request handlers, in process: the input
//! is read as a sequence of requests (each byte pair picks a command and
//! its arguments, the rest of the input goes in raw after them), framed
//! as `rsx dap` reads them, and answered by the adapter against a small
//! program that calls functions, builds nested values, moves the robot
//! and ends with an error. Nothing may panic or hang, and no request is
//! answered twice.

#![no_main]

use std::io::Write;
use std::sync::atomic::AtomicBool;
use std::sync::{mpsc, Arc, Mutex, OnceLock};

use libfuzzer_sys::fuzz_target;
use serde_json::{json, Value as Json};

use rsx::debug::dap::protocol::{read_message, write_message, Wire};
use rsx::debug::dap::{read_requests, server};

const PROGRAM: &str = "func f(n)\n  let k = [n, {\"n\": n}]\n  k[1][\"self\"] = k\n  return k\nend\nlet out = []\nfor i = 1 to 20 do\n  push(out, f(i))\nend\nmove 1 to 20\nprint(len(out))\nprint(out[99])\n";

const EXPRS: &[&str] = &[
    "n",
    "k[1]",
    "out",
    "f(2)",
    "nosuch",
    "1 +",
    "set n = 5",
    "move 1 to 9",
    "",
    "k = 1",
];

fn program() -> &'static str {
    static PATH: OnceLock<(tempfile::TempDir, String)> = OnceLock::new();
    let (_, p) = PATH.get_or_init(|| {
        let dir = tempfile::tempdir().expect("a temporary directory");
        let p = dir.path().join("p.rsx");
        std::fs::write(&p, PROGRAM).expect("write the program");
        let s = p.display().to_string();
        (dir, s)
    });
    p
}

#[derive(Clone, Default)]
struct Buf(Arc<Mutex<Vec<u8>>>);

impl Write for Buf {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        if let Ok(mut v) = self.0.lock() {
            v.extend_from_slice(b);
        }
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

fn request(path: &str, a: u8, b: u8) -> (&'static str, Json) {
    let e = EXPRS[b as usize % EXPRS.len()];
    let n = i64::from(b % 16);
    match a % 18 {
        0 => (
            "setBreakpoints",
            json!({ "source": { "path": path }, "breakpoints": [{ "line": n, "condition": e, "hitCondition": (["2", "% 3", "x", ">= 1"][b as usize % 4]) }] }),
        ),
        1 => (
            "setExceptionBreakpoints",
            json!({ "filters": [(["uncaught", "raised", "x"][b as usize % 3])] }),
        ),
        2 => ("configurationDone", Json::Null),
        3 => (
            "stackTrace",
            json!({ "threadId": 1, "startFrame": n % 3, "levels": n % 4 }),
        ),
        4 => ("scopes", json!({ "frameId": n % 5 })),
        5 => ("variables", json!({ "variablesReference": n })),
        6 => (
            "evaluate",
            json!({ "expression": e, "frameId": n % 4, "context": (["repl", "hover", "watch"][b as usize % 3]) }),
        ),
        7 => (
            "setVariable",
            json!({ "variablesReference": n, "name": (["n", "[0]", "\"n\"", "i"][b as usize % 4]), "value": e }),
        ),
        8 => ("next", json!({ "threadId": 1 })),
        9 => ("stepIn", json!({ "threadId": 1 })),
        10 => ("stepOut", json!({ "threadId": 1 })),
        11 => ("continue", json!({ "threadId": 1 })),
        12 => ("pause", json!({ "threadId": 1 })),
        13 => ("exceptionInfo", json!({ "threadId": 1 })),
        14 => ("threads", Json::Null),
        15 => (
            "launch",
            json!({ "program": path, "virtualTime": true, "stopOnEntry": b % 2 == 0, "maxSteps": 50000 }),
        ),
        16 => ("disconnect", json!({})),
        _ => ("initialize", json!({ "adapterID": "fuzz" })),
    }
}

fuzz_target!(|data: &[u8]| {
    let path = program();
    let mut input = Vec::new();
    let mut seq = 0;
    let mut frame = |cmd: &str, args: Json, input: &mut Vec<u8>| {
        seq += 1;
        let _ = write_message(
            input,
            &json!({ "seq": seq, "type": "request", "command": cmd, "arguments": args }),
        );
    };
    frame("initialize", json!({}), &mut input);
    frame(
        "launch",
        json!({ "program": path, "virtualTime": true, "maxSteps": 50000 }),
        &mut input,
    );
    let (pairs, rest) = data.split_at(data.len().min(80) & !1);
    for p in pairs.chunks(2) {
        if let [a, b] = p {
            let (cmd, args) = request(path, *a, *b);
            frame(cmd, args, &mut input);
        }
    }
    input.extend_from_slice(rest);
    let (tx, rx) = mpsc::channel();
    let attention = Arc::new(AtomicBool::new(false));
    let interrupt = rsx::sync::Interrupt::new();
    read_requests(&mut &input[..], &tx, &attention, &interrupt);
    if data.first().is_some_and(|b| b % 2 == 0) {
        attention.store(false, std::sync::atomic::Ordering::SeqCst);
    }
    let out = Buf::default();
    server::serve(Wire::shared(Box::new(out.clone())), rx, attention, interrupt);
    let bytes = out.0.lock().map(|v| v.clone()).unwrap_or_default();
    let mut r = &bytes[..];
    let mut seen = std::collections::HashSet::new();
    while let Ok(Some(body)) = read_message(&mut r) {
        let m: Json = serde_json::from_slice(&body).expect("the adapter writes JSON");
        if m["type"] == "response" {
            assert!(
                seen.insert(m["request_seq"].as_i64()),
                "a request answered twice: {m}"
            );
        }
    }
});
