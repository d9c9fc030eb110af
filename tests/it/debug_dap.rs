//! `rsx dap` end to end: a scripted client speaks the Debug Adapter
//! Protocol to the adapter over its stdin and stdout, as VS Code does —
//! breakpoints (one moved to the next line with code), the stack, locals,
//! globals, the robot scope, evaluate and set, next, step in and out,
//! continue, an uncaught error, the program's output, its exit code, a
//! pause of a running loop in virtual and in real time (the paced clock
//! held while it is paused), stop on entry, and disconnect.
//!
//! Every wait has a generous limit: a hang fails the test with what came.

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

use serde_json::{json, Value as Json};

const WAIT: Duration = Duration::from_secs(30);

struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        let p = std::env::temp_dir().join(format!("rsx-dap-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).expect("a temporary directory");
        TempDir(p)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

struct Client {
    child: Child,
    stdin: ChildStdin,
    rx: Receiver<Json>,
    seq: i64,
    /// Events not yet looked at.
    events: Vec<Json>,
    /// Everything that came, for a failure's message.
    seen: Vec<String>,
}

fn read_frame(r: &mut impl BufRead) -> Option<Json> {
    let mut len = None;
    loop {
        let mut line = String::new();
        if r.read_line(&mut line).ok()? == 0 {
            return None;
        }
        let l = line.trim_end();
        if l.is_empty() {
            break;
        }
        if let Some(v) = l.strip_prefix("Content-Length:") {
            len = v.trim().parse::<usize>().ok();
        }
    }
    let mut body = vec![0; len?];
    r.read_exact(&mut body).ok()?;
    serde_json::from_slice(&body).ok()
}

impl Client {
    fn start() -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_rsx"))
            .arg("dap")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("rsx dap starts");
        let stdin = child.stdin.take().expect("stdin");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            let mut r = BufReader::new(stdout);
            while let Some(m) = read_frame(&mut r) {
                if tx.send(m).is_err() {
                    break;
                }
            }
        });
        Client {
            child,
            stdin,
            rx,
            seq: 0,
            events: Vec::new(),
            seen: Vec::new(),
        }
    }

    fn send(&mut self, command: &str, arguments: Json) -> i64 {
        self.seq += 1;
        let mut m = json!({ "seq": self.seq, "type": "request", "command": command });
        if !arguments.is_null() {
            m["arguments"] = arguments;
        }
        let text = m.to_string();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{text}", text.len()).expect("send");
        self.stdin.flush().expect("flush");
        self.seq
    }

    fn next_message(&mut self, deadline: Instant, what: &str) -> Json {
        let left = deadline.saturating_duration_since(Instant::now());
        match self.rx.recv_timeout(left) {
            Ok(m) => {
                self.seen.push(m.to_string());
                m
            }
            Err(_) => panic!("no {what} in time; so far:\n{}", self.seen.join("\n")),
        }
    }

    /// Sends a request and returns its response (success or not).
    fn request(&mut self, command: &str, arguments: Json) -> Json {
        let seq = self.send(command, arguments);
        let deadline = Instant::now() + WAIT;
        loop {
            let m = self.next_message(deadline, &format!("response to `{command}`"));
            if m["type"] == "response" && m["request_seq"] == seq {
                return m;
            }
            if m["type"] == "event" {
                self.events.push(m);
            }
        }
    }

    /// A request that must succeed: its body.
    fn ok(&mut self, command: &str, arguments: Json) -> Json {
        let r = self.request(command, arguments);
        assert_eq!(r["success"], true, "`{command}` failed: {r}");
        r["body"].clone()
    }

    fn event(&mut self, name: &str) -> Json {
        if let Some(i) = self.events.iter().position(|e| e["event"] == name) {
            return self.events.remove(i);
        }
        let deadline = Instant::now() + WAIT;
        loop {
            let m = self.next_message(deadline, &format!("`{name}` event"));
            if m["type"] == "event" && m["event"] == name {
                return m;
            }
            if m["type"] == "event" {
                self.events.push(m);
            }
        }
    }

    /// The output events seen so far of a category, joined.
    fn output(&self, category: &str) -> String {
        self.seen
            .iter()
            .filter_map(|s| serde_json::from_str::<Json>(s).ok())
            .filter(|m| m["event"] == "output" && m["body"]["category"] == category)
            .map(|m| m["body"]["output"].as_str().unwrap_or("").to_string())
            .collect()
    }

    fn stack(&mut self) -> Vec<(String, i64, i64)> {
        let body = self.ok("stackTrace", json!({ "threadId": 1 }));
        body["stackFrames"]
            .as_array()
            .expect("frames")
            .iter()
            .map(|f| {
                (
                    f["name"].as_str().unwrap_or("").to_string(),
                    f["line"].as_i64().unwrap_or(0),
                    f["id"].as_i64().unwrap_or(0),
                )
            })
            .collect()
    }

    /// The variables of a scope of a frame, as (name, value, reference).
    fn scope(&mut self, frame: i64, name: &str) -> Vec<(String, String, i64)> {
        let scopes = self.ok("scopes", json!({ "frameId": frame }));
        let reference = scopes["scopes"]
            .as_array()
            .expect("scopes")
            .iter()
            .find(|s| s["name"] == name)
            .unwrap_or_else(|| panic!("no scope {name}: {scopes}"))["variablesReference"]
            .clone();
        self.vars(reference.as_i64().unwrap_or(0))
    }

    fn vars(&mut self, reference: i64) -> Vec<(String, String, i64)> {
        let body = self.ok("variables", json!({ "variablesReference": reference }));
        body["variables"]
            .as_array()
            .expect("variables")
            .iter()
            .map(|v| {
                (
                    v["name"].as_str().unwrap_or("").to_string(),
                    v["value"].as_str().unwrap_or("").to_string(),
                    v["variablesReference"].as_i64().unwrap_or(0),
                )
            })
            .collect()
    }

    fn eval(&mut self, frame: i64, expr: &str) -> Json {
        self.request(
            "evaluate",
            json!({ "expression": expr, "frameId": frame, "context": "repl" }),
        )
    }

    fn launch(&mut self, program: &Path, extra: Json) {
        let caps = self.ok("initialize", json!({ "adapterID": "rsx", "linesStartAt1": true }));
        assert_eq!(caps["supportsConfigurationDoneRequest"], true);
        let filters: Vec<&str> = caps["exceptionBreakpointFilters"]
            .as_array()
            .expect("filters")
            .iter()
            .filter_map(|f| f["filter"].as_str())
            .collect();
        assert_eq!(filters, ["uncaught", "raised"]);
        let mut args = json!({ "program": program.display().to_string() });
        for (k, v) in extra.as_object().expect("an object") {
            args[k] = v.clone();
        }
        self.ok("launch", args);
        self.event("initialized");
    }

    /// Disconnects and checks that the adapter ends.
    fn finish(mut self) {
        self.ok("disconnect", json!({ "terminateDebuggee": true }));
        let deadline = Instant::now() + WAIT;
        loop {
            if let Some(status) = self.child.try_wait().expect("wait") {
                assert!(status.success(), "rsx dap exited with {status}");
                return;
            }
            assert!(Instant::now() < deadline, "rsx dap did not end after disconnect");
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

fn find<'a>(vars: &'a [(String, String, i64)], name: &str) -> &'a (String, String, i64) {
    vars.iter()
        .find(|v| v.0 == name)
        .unwrap_or_else(|| panic!("no variable {name} in {vars:?}"))
}

const PROGRAM: &str = "\
let xs = [1, 2, 3]
func double(n)
  let r = n * 2
  return r
end

let total = 0
for x in xs do
  total = total + double(x)
end
move 1 to 300
print(\"total\", total)
let m = {\"a\": 1}
m[\"self\"] = m
print(xs[5])
";

#[test]
fn a_session_from_breakpoint_to_exit_code() {
    let dir = TempDir::new("session");
    let prog = dir.0.join("prog.rsx");
    std::fs::write(&prog, PROGRAM).expect("write the program");
    let mut c = Client::start();
    c.launch(&prog, json!({ "virtualTime": true }));
    let path = prog.display().to_string();
    let bps = c.ok(
        "setBreakpoints",
        json!({ "source": { "path": path }, "breakpoints": [{ "line": 6 }, { "line": 9 }] }),
    );
    let bps = bps["breakpoints"].as_array().expect("breakpoints").clone();
    assert_eq!(bps[0]["verified"], true);
    assert_eq!(bps[0]["line"], 7, "line 6 is empty: moved to 7");
    assert!(bps[0]["message"]
        .as_str()
        .unwrap_or("")
        .contains("moved from line 6 to line 7"));
    assert_eq!((bps[1]["line"].clone(), bps[1].get("message")), (json!(9), None));
    c.ok("setExceptionBreakpoints", json!({ "filters": ["uncaught"] }));
    c.ok("configurationDone", Json::Null);

    let stopped = c.event("stopped");
    assert_eq!(stopped["body"]["reason"], "breakpoint");
    assert_eq!(stopped["body"]["hitBreakpointIds"], json!([bps[0]["id"]]));
    let stack = c.stack();
    assert_eq!((stack[0].0.as_str(), stack[0].1), ("main", 7));
    // The scopes, in order; only the locals are hinted as such.
    let scopes = c.ok("scopes", json!({ "frameId": stack[0].2 }));
    let shown: Vec<(Json, Json)> = scopes["scopes"]
        .as_array()
        .expect("scopes")
        .iter()
        .map(|s| {
            (
                s["name"].clone(),
                s.get("presentationHint").cloned().unwrap_or(Json::Null),
            )
        })
        .collect();
    assert_eq!(
        shown,
        [
            (json!("Locals"), json!("locals")),
            (json!("Globals"), Json::Null),
            (json!("Robot"), Json::Null)
        ]
    );
    let locals = c.scope(stack[0].2, "Locals");
    assert_eq!(
        locals.iter().map(|v| v.0.as_str()).collect::<Vec<_>>(),
        ["xs"],
        "total is not declared yet"
    );

    c.ok("continue", json!({ "threadId": 1 }));
    assert_eq!(c.event("stopped")["body"]["reason"], "breakpoint");
    assert_eq!(c.stack()[0].1, 9);

    // Into `double`: its frame on top of main's.
    c.ok("stepIn", json!({ "threadId": 1 }));
    assert_eq!(c.event("stopped")["body"]["reason"], "step");
    let stack = c.stack();
    let names: Vec<(&str, i64)> = stack.iter().map(|f| (f.0.as_str(), f.1)).collect();
    assert_eq!(names, [("double", 3), ("main", 9)]);
    let top = stack[0].2;
    let locals = c.scope(top, "Locals");
    assert_eq!(find(&locals, "n").1, "1");
    let globals = c.scope(top, "Globals");
    assert_eq!(find(&globals, "total").1, "0");
    let xs = find(&globals, "xs").clone();
    assert_eq!(xs.1, "[1, 2, 3]");
    let items = c.vars(xs.2);
    assert_eq!(
        items
            .iter()
            .map(|v| (v.0.as_str(), v.1.as_str()))
            .collect::<Vec<_>>(),
        [("[0]", "1"), ("[1]", "2"), ("[2]", "3")]
    );

    c.ok("next", json!({ "threadId": 1 }));
    c.event("stopped");
    assert_eq!(c.stack()[0].1, 4);
    let locals = c.scope(top, "Locals");
    assert_eq!(find(&locals, "r").1, "2");
    assert_eq!(c.eval(top, "r + n * 10")["body"]["result"], "12");
    let refused = c.eval(top, "r = 5");
    assert_eq!(refused["success"], false, "evaluating is read-only: {refused}");
    assert_eq!(c.eval(top, "set r = 7")["body"]["result"], "7");
    assert_eq!(c.eval(top, "r")["body"]["result"], "7");

    c.ok("stepOut", json!({ "threadId": 1 }));
    assert_eq!(c.event("stopped")["body"]["reason"], "step");
    let stack = c.stack();
    assert_eq!((stack[0].0.as_str(), stack[0].1, stack.len()), ("main", 9, 1));

    // Only a breakpoint after the motion now.
    let bps = c.ok(
        "setBreakpoints",
        json!({ "source": { "path": path }, "breakpoints": [{ "line": 12 }] }),
    );
    assert_eq!(bps["breakpoints"][0]["line"], 12);
    c.ok("continue", json!({ "threadId": 1 }));
    assert_eq!(c.event("stopped")["body"]["reason"], "breakpoint");
    let stack = c.stack();
    assert_eq!(stack[0].1, 12);
    assert_eq!(
        c.eval(stack[0].2, "total")["body"]["result"],
        "17",
        "the set of r counted"
    );
    let robot = c.scope(stack[0].2, "Robot");
    let servo = find(&robot, "servo 1").clone();
    assert_eq!(servo.1, "300");
    let parts = c.vars(servo.2);
    assert_eq!(find(&parts, "target").1, "300");
    assert_eq!(find(&parts, "maxpos").1, "1400");
    assert!(!find(&parts, "speed").1.is_empty());
    assert_eq!(find(&robot, "servo 2").1, "0");
    let time = find(&robot, "robot time").1.clone();
    assert!(
        time.ends_with(" ms") && time != "0 ms",
        "the move took robot time: {time}"
    );
    assert!(c.output("stdout").is_empty(), "nothing printed yet");

    // On to the error: stopped where it is raised, the cyclic map there.
    c.ok(
        "setBreakpoints",
        json!({ "source": { "path": path }, "breakpoints": [] }),
    );
    c.ok("continue", json!({ "threadId": 1 }));
    let stopped = c.event("stopped");
    assert_eq!(stopped["body"]["reason"], "exception");
    let info = c.ok("exceptionInfo", json!({ "threadId": 1 }));
    assert!(
        info["description"]
            .as_str()
            .unwrap_or("")
            .contains("out of range"),
        "{info}"
    );
    assert_eq!(info["breakMode"], "unhandled");
    let stack = c.stack();
    assert_eq!(stack[0].1, 15);
    let locals = c.scope(stack[0].2, "Locals");
    let m = find(&locals, "m").clone();
    assert_eq!(m.1, r#"{"a": 1, "self": {...}}"#);
    let inner = find(&c.vars(m.2), r#""self""#).clone();
    let again = find(&c.vars(inner.2), r#""self""#).clone();
    assert!(again.2 > 0, "a cycle expands as far as it is asked to");

    c.ok("continue", json!({ "threadId": 1 }));
    let exited = c.event("exited");
    assert_eq!(exited["body"]["exitCode"], 1);
    c.event("terminated");
    assert_eq!(c.output("stdout"), "total 17\n");
    assert!(
        c.output("stderr").contains("index 5 is out of range"),
        "{}",
        c.output("stderr")
    );
    c.finish();
}

const LOOP: &str = "\
let i = 0
while true do
  i = i + 1
end
";

#[test]
fn pause_stops_a_running_loop_and_disconnect_ends_it() {
    let dir = TempDir::new("pause");
    let prog = dir.0.join("loop.rsx");
    std::fs::write(&prog, LOOP).expect("write the program");
    let mut c = Client::start();
    c.launch(&prog, json!({ "virtualTime": true }));
    c.ok("configurationDone", Json::Null);
    std::thread::sleep(Duration::from_millis(200));
    c.ok("pause", json!({ "threadId": 1 }));
    let stopped = c.event("stopped");
    assert_eq!(stopped["body"]["reason"], "pause");
    let stack = c.stack();
    assert!((2..=3).contains(&stack[0].1), "inside the loop: {stack:?}");
    let i: i64 = c.eval(stack[0].2, "i")["body"]["result"]
        .as_str()
        .unwrap_or("")
        .parse()
        .expect("a number");
    assert!(i > 0, "the loop ran before the pause");
    c.ok("continue", json!({ "threadId": 1 }));
    c.finish();
}

const PACED: &str = "\
while true do
  move 1 to 100
  move 1 to -100
end
";

#[test]
fn a_paused_paced_run_holds_the_robot_clock() {
    let dir = TempDir::new("paced");
    let prog = dir.0.join("paced.rsx");
    std::fs::write(&prog, PACED).expect("write the program");
    let mut c = Client::start();
    c.launch(&prog, json!({}));
    c.ok("configurationDone", Json::Null);
    std::thread::sleep(Duration::from_millis(300));
    c.ok("pause", json!({ "threadId": 1 }));
    assert_eq!(c.event("stopped")["body"]["reason"], "pause");
    let top = c.stack()[0].2;
    let before = c.eval(top, "time()")["body"]["result"].clone();
    let robot = c.scope(top, "Robot");
    let pos = find(&robot, "servo 1").1.clone();
    std::thread::sleep(Duration::from_millis(700));
    assert_eq!(
        c.eval(top, "time()")["body"]["result"],
        before,
        "robot time stands still"
    );
    let robot = c.scope(top, "Robot");
    assert_eq!(find(&robot, "servo 1").1, pos, "the servo stays where it was");
    c.finish();
}

#[test]
fn stop_on_entry_stops_before_the_first_statement() {
    let dir = TempDir::new("entry");
    let prog = dir.0.join("entry.rsx");
    std::fs::write(&prog, "# a comment\nprint(1)\nprint(2)\n").expect("write the program");
    let mut c = Client::start();
    c.launch(&prog, json!({ "virtualTime": true, "stopOnEntry": true }));
    c.ok("configurationDone", Json::Null);
    assert_eq!(c.event("stopped")["body"]["reason"], "entry");
    assert_eq!(c.stack()[0].1, 2);
    assert!(c.output("stdout").is_empty());
    c.ok("next", json!({ "threadId": 1 }));
    c.event("stopped");
    assert_eq!(c.stack()[0].1, 3);
    assert_eq!(c.output("stdout"), "1\n");
    c.ok("continue", json!({ "threadId": 1 }));
    assert_eq!(c.event("exited")["body"]["exitCode"], 0);
    c.finish();
}

#[test]
fn a_program_that_does_not_parse_fails_the_launch() {
    let dir = TempDir::new("bad");
    let prog = dir.0.join("bad.rsx");
    std::fs::write(&prog, "let = 3\n").expect("write the program");
    let mut c = Client::start();
    c.ok("initialize", json!({ "adapterID": "rsx" }));
    let r = c.request("launch", json!({ "program": prog.display().to_string() }));
    assert_eq!(r["success"], false);
    assert!(r["message"].as_str().unwrap_or("").contains("cannot run"), "{r}");
    c.event("terminated");
    c.finish();
}

/// Random request sequences, answered in this process (the reader and the
/// program's thread as `rsx dap` runs them, over a buffer): the adapter
/// never panics or hangs, whatever comes in whatever order, and never
/// answers a request twice. In half the rounds the requests wait for the
/// program to stop (as when the editor is slower than the program), in
/// the other half a running program takes them at once.
#[test]
fn random_request_sequences_are_each_answered_once() {
    use rsx::debug::dap::protocol::{write_message, Wire};
    use rsx::debug::dap::{read_requests, server};
    use std::sync::atomic::AtomicBool;
    use std::sync::{Arc, Mutex};

    let dir = TempDir::new("random");
    let prog = dir.0.join("r.rsx");
    std::fs::write(
        &prog,
        "func f(n)\n  let k = [n, {\"n\": n}]\n  return k\nend\nlet out = []\nfor i = 1 to 30 do\n  push(out, f(i))\nend\nmove 1 to 20\nprint(len(out))\nprint(out[99])\n",
    )
    .expect("write");
    let path = prog.display().to_string();
    let exprs = [
        "n",
        "k[1]",
        "out",
        "f(2)",
        "nosuch",
        "1 +",
        "set n = 5",
        "move 1 to 9",
        "",
    ];
    /// A shared buffer the wire writes to.
    #[derive(Clone, Default)]
    struct Buf(Arc<Mutex<Vec<u8>>>);
    impl Write for Buf {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0.lock().expect("lock").extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = |n: u64| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state % n
    };
    for round in 0..40 {
        let mut input = Vec::new();
        let mut seq = 0;
        let mut push = |cmd: &str, args: Json, input: &mut Vec<u8>| {
            seq += 1;
            write_message(
                input,
                &json!({ "seq": seq, "type": "request", "command": cmd, "arguments": args }),
            )
            .expect("frame");
        };
        push("initialize", json!({}), &mut input);
        push(
            "launch",
            json!({ "program": path, "virtualTime": true, "stopOnEntry": next(2) == 0, "maxSteps": 100000 }),
            &mut input,
        );
        for _ in 0..next(40) {
            let frame = next(4) as i64;
            let reference = next(12) as i64;
            let (cmd, args) = match next(16) {
                0 => (
                    "setBreakpoints",
                    json!({ "source": { "path": path }, "breakpoints": [
                    { "line": next(14) }, { "line": next(14), "condition": exprs[next(9) as usize], "hitCondition": (["2", "% 3", "x"][next(3) as usize]) }
                ] }),
                ),
                1 => (
                    "setExceptionBreakpoints",
                    json!({ "filters": [(["uncaught", "raised", "other"][next(3) as usize])] }),
                ),
                2 => ("configurationDone", Json::Null),
                3 => ("stackTrace", json!({ "threadId": 1, "levels": next(3) })),
                4 => ("scopes", json!({ "frameId": frame })),
                5 => ("variables", json!({ "variablesReference": reference })),
                6 => (
                    "evaluate",
                    json!({ "expression": exprs[next(9) as usize], "frameId": frame }),
                ),
                7 => (
                    "setVariable",
                    json!({ "variablesReference": reference, "name": (["n", "[0]", "\"n\"", "zz"][next(4) as usize]), "value": exprs[next(9) as usize] }),
                ),
                8 => ("next", json!({ "threadId": 1 })),
                9 => ("stepIn", json!({ "threadId": 1 })),
                10 => ("stepOut", json!({ "threadId": 1 })),
                11 => ("continue", json!({ "threadId": 1 })),
                12 => ("pause", json!({ "threadId": 1 })),
                13 => ("exceptionInfo", json!({ "threadId": 1 })),
                14 => ("threads", Json::Null),
                _ => (
                    ["bogus", "launch", "initialize"][next(3) as usize],
                    json!({ "x": [1] }),
                ),
            };
            push(cmd, args, &mut input);
        }
        if next(2) == 0 {
            push("disconnect", json!({}), &mut input);
        }
        // Garbage after the requests: not the protocol, the end.
        input.extend_from_slice(b"Content-Length: x\r\n\r\n");
        let (tx, rx) = std::sync::mpsc::channel();
        let attention = Arc::new(AtomicBool::new(false));
        let interrupt = rsx::sync::Interrupt::new();
        read_requests(&mut &input[..], &tx, &attention, &interrupt);
        if round % 2 == 0 {
            attention.store(false, std::sync::atomic::Ordering::SeqCst);
        }
        let out = Buf::default();
        let wire = Wire::shared(Box::new(out.clone()));
        let code = server::serve(wire, rx, attention, interrupt);
        assert_eq!(code, 0);
        let bytes = out.0.lock().expect("lock").clone();
        let mut r = &bytes[..];
        let mut answered = std::collections::HashMap::new();
        while let Some(m) = read_frame(&mut r) {
            if m["type"] == "response" {
                *answered
                    .entry(m["request_seq"].as_i64().unwrap_or(0))
                    .or_insert(0) += 1;
            }
        }
        assert!(
            answered.values().all(|&n| n == 1),
            "round {round}: a request answered twice: {answered:?}"
        );
        assert_eq!(answered.get(&1), Some(&1), "round {round}: initialize answered");
    }
}

/// The VS Code extension contributes the debugger: type `rsx`, the launch
/// attributes the adapter reads (no more, no fewer), a launch
/// configuration and a snippet that use only those, breakpoints in `.rsx`
/// files, and `rsx dap` as the adapter.
#[test]
fn the_vscode_extension_contributes_the_rsx_debugger() {
    use rsx::debug::dap::protocol::LaunchArgs;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("editors/vscode");
    let pkg: Json =
        serde_json::from_str(&std::fs::read_to_string(root.join("package.json")).expect("package.json"))
            .expect("JSON");
    let debuggers = pkg["contributes"]["debuggers"].as_array().expect("debuggers");
    assert_eq!(debuggers.len(), 1);
    let d = &debuggers[0];
    assert_eq!(d["type"], "rsx");
    let launch = &d["configurationAttributes"]["launch"];
    assert_eq!(launch["required"], json!(["program"]));
    let mut attrs: Vec<&str> = launch["properties"]
        .as_object()
        .expect("properties")
        .keys()
        .map(String::as_str)
        .collect();
    let mut fields = LaunchArgs::FIELDS.to_vec();
    attrs.sort_unstable();
    fields.sort_unstable();
    assert_eq!(
        attrs, fields,
        "package.json's launch attributes and the adapter's"
    );
    let known = |c: &Json| {
        c.as_object().expect("a configuration").keys().all(|k| {
            ["type", "request", "name"].contains(&k.as_str()) || LaunchArgs::FIELDS.contains(&k.as_str())
        })
    };
    let initial = &d["initialConfigurations"][0];
    assert_eq!(
        (initial["type"].clone(), initial["request"].clone()),
        (json!("rsx"), json!("launch"))
    );
    assert!(known(initial), "{initial}");
    assert!(known(&d["configurationSnippets"][0]["body"]));
    assert_eq!(pkg["contributes"]["breakpoints"], json!([{ "language": "rsx" }]));
    let js = std::fs::read_to_string(root.join("extension.js")).expect("extension.js");
    assert!(
        js.contains(r#"registerDebugAdapterDescriptorFactory("rsx""#),
        "the adapter factory"
    );
    assert!(js.contains(r#"new vscode.DebugAdapterExecutable(serverOptions().command, ["dap"])"#));
}

const CAUGHT: &str = "\
func risky(i)
  if i == 2 then
    return [][i]
  end
  return i
end
let n = 0
for i = 1 to 5 do
  try
    n = n + risky(i)
  catch e
    n = n + 100
  end
end
print(n)
";

/// The capabilities the adapter advertises, a hit count, a watch, and the
/// two exception filters: "raised" stops at an error a `try` catches
/// (break mode "always"), "uncaught" alone does not.
#[test]
fn hit_counts_watches_and_the_raised_filter() {
    let dir = TempDir::new("raised");
    let prog = dir.0.join("caught.rsx");
    std::fs::write(&prog, CAUGHT).expect("write the program");
    let path = prog.display().to_string();
    for filter in ["raised", "uncaught"] {
        let mut c = Client::start();
        let caps = c.ok("initialize", json!({ "adapterID": "rsx", "linesStartAt1": true }));
        for cap in [
            "supportsConfigurationDoneRequest",
            "supportsConditionalBreakpoints",
            "supportsHitConditionalBreakpoints",
            "supportsEvaluateForHovers",
            "supportsExceptionInfoRequest",
            "supportsSetVariable",
        ] {
            assert_eq!(caps[cap], true, "{cap}: {caps}");
        }
        c.ok("launch", json!({ "program": path, "virtualTime": true }));
        c.event("initialized");
        // The third time line 10 is reached (i = 3: the error of i = 2
        // came before).
        let bps = c.ok(
            "setBreakpoints",
            json!({ "source": { "path": path }, "breakpoints": [{ "line": 10, "hitCondition": "3" }] }),
        );
        assert_eq!(bps["breakpoints"][0]["verified"], true);
        c.ok("setExceptionBreakpoints", json!({ "filters": [filter] }));
        c.ok("configurationDone", Json::Null);
        let stopped = c.event("stopped");
        if filter == "raised" {
            assert_eq!(stopped["body"]["reason"], "exception", "{stopped}");
            let info = c.ok("exceptionInfo", json!({ "threadId": 1 }));
            assert_eq!(info["breakMode"], "always", "{info}");
            let stack = c.stack();
            assert_eq!((stack[0].0.as_str(), stack[0].1), ("risky", 3));
            assert_eq!(c.eval(stack[0].2, "i")["body"]["result"], "2");
            c.ok("continue", json!({ "threadId": 1 }));
            assert_eq!(c.event("stopped")["body"]["reason"], "breakpoint");
        } else {
            assert_eq!(stopped["body"]["reason"], "breakpoint", "{stopped}");
        }
        let top = c.stack()[0].2;
        let watch = c.request(
            "evaluate",
            json!({ "expression": "n * 10 + i", "frameId": top, "context": "watch" }),
        );
        assert_eq!(watch["body"]["result"], "1013", "{watch}");
        c.ok("continue", json!({ "threadId": 1 }));
        assert_eq!(c.event("exited")["body"]["exitCode"], 0);
        assert_eq!(c.output("stdout"), "113\n");
        c.finish();
    }
}

/// A launch with `cwd` (the program named relative to it), `args` and a
/// `target`: a virtual Nexus. A pause asked for while the arm moves takes
/// effect between commands — the servo is at the end of a move, never in
/// between — and the console says that the arm is not stopped mid-move.
#[test]
fn on_a_nexus_a_pause_waits_for_the_command_and_says_so() {
    let srv = crate::nexus_support::server(1.0);
    let dir = TempDir::new("nexus");
    std::fs::write(
        dir.0.join("arm.rsx"),
        "print(args())\nwhile true do\n  move 1 to 300\n  move 1 to -300\nend\n",
    )
    .expect("write the program");
    let mut c = Client::start();
    c.launch(
        Path::new("arm.rsx"),
        json!({ "cwd": dir.0.display().to_string(), "args": ["a", "b"], "target": srv.url() }),
    );
    c.ok("configurationDone", Json::Null);
    std::thread::sleep(Duration::from_millis(500));
    c.ok("pause", json!({ "threadId": 1 }));
    assert_eq!(c.event("stopped")["body"]["reason"], "pause");
    assert!(
        c.output("console").contains("never stops it mid-move"),
        "{}",
        c.output("console")
    );
    assert_eq!(c.output("stdout"), "[\"a\", \"b\"]\n");
    let top = c.stack()[0].2;
    let robot = c.scope(top, "Robot");
    let pos = find(&robot, "servo 1").1.clone();
    assert!(
        pos == "300" || pos == "-300",
        "between commands: servo 1 at {pos}"
    );
    c.finish();
}

const SPIN: &str = "\
func bump(n)
  return n + 1
end
let i = 0
while true do
  i = bump(i)
end
";

/// A breakpoint set while the program runs with none is seen at once (the
/// run changes to the loop that watches), and once it is gone the run goes
/// on without watching and a pause still stops it.
#[test]
fn a_breakpoint_set_while_running_stops_the_program() {
    let dir = TempDir::new("late");
    let prog = dir.0.join("spin.rsx");
    std::fs::write(&prog, SPIN).expect("write the program");
    let path = prog.display().to_string();
    let mut c = Client::start();
    c.launch(&prog, json!({ "virtualTime": true }));
    c.ok("configurationDone", Json::Null);
    std::thread::sleep(Duration::from_millis(200));
    c.ok(
        "setBreakpoints",
        json!({ "source": { "path": path }, "breakpoints": [{ "line": 2 }] }),
    );
    assert_eq!(c.event("stopped")["body"]["reason"], "breakpoint");
    let stack = c.stack();
    assert_eq!((stack[0].0.as_str(), stack[0].1), ("bump", 2));
    let at_break: i64 = c.eval(stack[0].2, "n")["body"]["result"]
        .as_str()
        .unwrap_or("")
        .parse()
        .expect("a number");
    c.ok(
        "setBreakpoints",
        json!({ "source": { "path": path }, "breakpoints": [] }),
    );
    c.ok("continue", json!({ "threadId": 1 }));
    std::thread::sleep(Duration::from_millis(200));
    c.ok("pause", json!({ "threadId": 1 }));
    assert_eq!(c.event("stopped")["body"]["reason"], "pause");
    let top = c.stack()[0].2;
    let i: i64 = c.eval(top, "i")["body"]["result"]
        .as_str()
        .unwrap_or("")
        .parse()
        .expect("a number");
    assert!(i > at_break + 1, "the loop went on: {i} after {at_break}");
    c.finish();
}
