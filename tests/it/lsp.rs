//! `rsx lsp` end to end: a scripted client talks to the built binary over
//! pipes, in the protocol's own framing — initialize, didOpen and the
//! diagnostics, hover, definition, completion, symbols, formatting,
//! didChange (the diagnostics cleared once the error is fixed), requests
//! the server must refuse, shutdown and exit.

use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

/// How long any one answer may take (a debug build on a busy machine).
const WAIT: Duration = Duration::from_secs(120);

struct Client {
    child: Child,
    stdin: Option<ChildStdin>,
    messages: Receiver<Value>,
    /// Notifications that arrived while waiting for something else.
    seen: Vec<Value>,
    next_id: i64,
}

impl Client {
    fn start(dir: &Path) -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_rsx"))
            .arg("lsp")
            .current_dir(dir)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("rsx lsp starts");
        let stdin = child.stdin.take();
        let stdout = child.stdout.take().expect("stdout is piped");
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            let mut r = BufReader::new(stdout);
            while let Some(msg) = read_message(&mut r) {
                if tx.send(msg).is_err() {
                    break;
                }
            }
        });
        Client {
            child,
            stdin,
            messages: rx,
            seen: Vec::new(),
            next_id: 1,
        }
    }

    fn send(&mut self, msg: Value) {
        let body = msg.to_string();
        let stdin = self.stdin.as_mut().expect("the pipe is open");
        write!(stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).expect("write to rsx lsp");
        stdin.flush().expect("flush");
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({"jsonrpc": "2.0", "method": method, "params": params}));
    }

    /// Sends a request and waits for its answer (the whole response).
    fn call(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        let deadline = Instant::now() + WAIT;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let msg = self
                .messages
                .recv_timeout(left)
                .unwrap_or_else(|_| panic!("no answer to {method} within {WAIT:?}"));
            if msg["id"] == json!(id) && msg.get("method").is_none() {
                return msg;
            }
            self.seen.push(msg);
        }
    }

    /// The result of a request that must succeed.
    fn result(&mut self, method: &str, params: Value) -> Value {
        let r = self.call(method, params);
        assert!(r.get("error").is_none(), "{method} failed: {r}");
        r["result"].clone()
    }

    /// The next diagnostics published for `uri`.
    fn diagnostics(&mut self, uri: &str) -> Vec<Value> {
        let is_for =
            |m: &Value| m["method"] == "textDocument/publishDiagnostics" && m["params"]["uri"] == uri;
        if let Some(i) = self.seen.iter().position(is_for) {
            let m = self.seen.remove(i);
            return m["params"]["diagnostics"].as_array().cloned().unwrap_or_default();
        }
        let deadline = Instant::now() + WAIT;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let msg = self
                .messages
                .recv_timeout(left)
                .expect("diagnostics are published");
            if is_for(&msg) {
                return msg["params"]["diagnostics"]
                    .as_array()
                    .cloned()
                    .unwrap_or_default();
            }
            self.seen.push(msg);
        }
    }

    fn open(&mut self, uri: &str, text: &str) {
        self.notify(
            "textDocument/didOpen",
            json!({"textDocument": {"uri": uri, "languageId": "rsx", "version": 1, "text": text}}),
        );
    }

    /// Waits for the process to end; its exit code.
    fn wait(mut self) -> Option<i32> {
        let deadline = Instant::now() + WAIT;
        while Instant::now() < deadline {
            if let Ok(Some(status)) = self.child.try_wait() {
                return status.code();
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        None
    }
}

fn read_message(r: &mut impl BufRead) -> Option<Value> {
    let mut len = None;
    loop {
        let mut line = String::new();
        if r.read_line(&mut line).ok()? == 0 {
            return None;
        }
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some(v) = line.strip_prefix("Content-Length: ") {
            len = v.parse::<usize>().ok();
        }
    }
    let mut body = vec![0; len?];
    r.read_exact(&mut body).ok()?;
    serde_json::from_slice(&body).ok()
}

fn uri_of(path: &Path) -> String {
    // The temporary folder's path is plain ASCII on every test machine.
    format!("file://{}", path.display())
}

fn at(uri: &str, line: u32, character: u32) -> Value {
    json!({"textDocument": {"uri": uri}, "position": {"line": line, "character": character}})
}

/// The line and UTF-16 column of the `n`-th `needle` in `text`.
fn position_of(text: &str, needle: &str) -> (u32, u32) {
    let i = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle:?} is in the text"));
    let line = text[..i].matches('\n').count();
    let start = text[..i].rfind('\n').map_or(0, |s| s + 1);
    (line as u32, text[start..i].encode_utf16().count() as u32)
}

const LIB: &str = "# Twice its argument.\nfunc twice(x)\n  return 2 * x\nend\n";

/// Line 4 has non-ASCII text (é, and 🤖: two UTF-16 units) before the
/// misspelt name.
const MAIN: &str = "import msg\nimport \"lib.rsx\"\n# The area of a rectangle.\nfunc area(w, h) return w * h end\nlet speed = area(2, 3)\nprint(\"héllo 🤖\", speeed, twice(speed))\nmsg.send(\"A1\", \"go\", 1)\nmove 1 to 500\n";

#[test]
fn a_session_over_pipes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let main_path = dir.path().join("main.rsx");
    std::fs::write(&main_path, MAIN).expect("write main");
    std::fs::write(dir.path().join("lib.rsx"), LIB).expect("write lib");
    let uri = uri_of(&main_path);
    let lib_uri = uri_of(&dir.path().join("lib.rsx"));
    let mut c = Client::start(dir.path());

    let init = c.result(
        "initialize",
        json!({"processId": null, "rootUri": null, "capabilities": {}}),
    );
    assert_eq!(init["serverInfo"]["name"], "rsx");
    let caps = &init["capabilities"];
    for cap in [
        "hoverProvider",
        "definitionProvider",
        "completionProvider",
        "documentSymbolProvider",
    ] {
        assert!(!caps[cap].is_null(), "{cap} is offered: {caps}");
    }
    c.notify("initialized", json!({}));

    // Diagnostics: rsx check's error, its range in UTF-16 units, its hint.
    c.open(&uri, MAIN);
    let diags = c.diagnostics(&uri);
    assert_eq!(diags.len(), 1, "{diags:?}");
    let d = &diags[0];
    let (line, col) = position_of(MAIN, "speeed");
    assert_eq!(d["range"]["start"], json!({"line": line, "character": col}));
    assert_eq!(d["range"]["end"], json!({"line": line, "character": col + 6}));
    let message = d["message"].as_str().unwrap_or("");
    assert!(message.contains("did you mean `speed`?"), "{message}");
    let check = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(["check", "main.rsx"])
        .current_dir(dir.path())
        .env("NO_COLOR", "1")
        .output()
        .expect("rsx check runs");
    let stderr = String::from_utf8_lossy(&check.stderr);
    for part in message.lines() {
        let part = part.trim_start_matches("help: ");
        assert!(stderr.contains(part), "rsx check says {part:?} too:\n{stderr}");
    }
    // ariadne counts characters: the robot is one character, two units.
    assert!(
        stderr.contains(&format!("main.rsx:{}:{}", line + 1, col)),
        "{stderr}"
    );

    // Hover: a user function with its comment, a builtin, a stdlib member,
    // a Rascal command, a function of the imported file.
    let hover = |c: &mut Client, needle: &str| {
        let (l, ch) = position_of(MAIN, needle);
        c.result("textDocument/hover", at(&uri, l, ch + 1))["contents"]["value"]
            .as_str()
            .unwrap_or("")
            .to_string()
    };
    assert_eq!(
        hover(&mut c, "area(2"),
        "```rsx\nfunc area(w, h)\n```\n\nThe area of a rectangle."
    );
    assert!(hover(&mut c, "print").starts_with("```rsx\nprint(a, ...)\n```\n\nwrites its arguments"));
    assert_eq!(
        hover(&mut c, "send"),
        "```rsx\nmsg.send(to, kind, data)\n```\n\none robot"
    );
    assert!(hover(&mut c, "move").contains("coordinated motion"));
    assert!(hover(&mut c, "twice(speed)").contains("func twice(x)\n```\n\nTwice its argument."));
    assert_eq!(
        hover(&mut c, "speed = area"),
        "```rsx\nlet speed = area(2, 3)\n```"
    );

    // Definition: a function here, one in the imported file, the file itself.
    let (l, ch) = position_of(MAIN, "area(2");
    let def = c.result("textDocument/definition", at(&uri, l, ch));
    assert_eq!(def["uri"], uri.as_str());
    assert_eq!(def["range"]["start"], json!({"line": 3, "character": 5}));
    let (l, ch) = position_of(MAIN, "twice(");
    let def = c.result("textDocument/definition", at(&uri, l, ch + 2));
    assert_eq!(def["uri"], lib_uri.as_str());
    assert_eq!(def["range"]["start"], json!({"line": 1, "character": 5}));
    let (l, ch) = position_of(MAIN, "lib.rsx");
    let def = c.result("textDocument/definition", at(&uri, l, ch));
    assert_eq!(def["uri"], lib_uri.as_str());

    // Completion: names in scope after `sp`, members after `msg.`.
    let labels = |v: &Value| -> Vec<String> {
        v["items"]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|i| i["label"].as_str().map(String::from))
                    .collect()
            })
            .unwrap_or_default()
    };
    let (l, ch) = position_of(MAIN, "speeed");
    let items = c.result("textDocument/completion", at(&uri, l, ch + 2));
    assert_eq!(labels(&items), ["speed", "split"]);
    let (l, ch) = position_of(MAIN, "send");
    let items = c.result("textDocument/completion", at(&uri, l, ch));
    assert!(labels(&items).contains(&"broadcast".to_string()), "{items}");

    // Symbols.
    let symbols = c.result(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": uri}}),
    );
    assert_eq!(labels_of_symbols(&symbols), ["area", "speed"]);

    // Formatting: rsx fmt's layout, as one edit of the whole text.
    let edits = c.result(
        "textDocument/formatting",
        json!({"textDocument": {"uri": uri}, "options": {"tabSize": 2, "insertSpaces": true}}),
    );
    let edits = edits.as_array().cloned().unwrap_or_default();
    assert_eq!(edits.len(), 1, "{edits:?}");
    assert_eq!(edits[0]["range"]["start"], json!({"line": 0, "character": 0}));
    let formatted = edits[0]["newText"].as_str().unwrap_or("");
    assert!(
        formatted.contains("func area(w, h)\n  return w * h\nend\n"),
        "{formatted}"
    );
    let fmt = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(["fmt", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .and_then(|mut child| {
            child.stdin.take().map(|mut i| i.write_all(MAIN.as_bytes()));
            child.wait_with_output()
        })
        .expect("rsx fmt runs");
    assert_eq!(formatted, String::from_utf8_lossy(&fmt.stdout));

    // Refused: an unknown method, bad parameters, a document not open; a
    // position past the end is answered.
    let r = c.call("textDocument/noSuchThing", json!({}));
    assert_eq!(r["error"]["code"], -32601);
    let r = c.call("textDocument/hover", json!({"textDocument": 7}));
    assert_eq!(r["error"]["code"], -32602);
    let r = c.call("textDocument/hover", at("file:///not/open.rsx", 0, 0));
    assert_eq!(r["error"]["code"], -32602);
    assert_eq!(
        c.result("textDocument/hover", at(&uri, 10_000, 10_000)),
        Value::Null
    );

    // didChange: the fixed program has no diagnostics.
    let fixed = MAIN.replace("speeed", "speed");
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 2}, "contentChanges": [{"text": fixed}]}),
    );
    assert_eq!(c.diagnostics(&uri), Vec::<Value>::new());
    // And a new error appears.
    let broken = fixed.replace("return w * h end", "return w * h");
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 3}, "contentChanges": [{"text": broken}]}),
    );
    assert!(!c.diagnostics(&uri).is_empty());

    assert_eq!(c.result("shutdown", Value::Null), Value::Null);
    c.notify("exit", Value::Null);
    assert_eq!(c.wait(), Some(0));
}

fn labels_of_symbols(v: &Value) -> Vec<String> {
    v.as_array()
        .map(|a| {
            a.iter()
                .filter_map(|s| s["name"].as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn exit_without_shutdown_is_exit_code_1_and_a_closed_pipe_ends_the_server() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut c = Client::start(dir.path());
    c.result("initialize", json!({"capabilities": {}}));
    c.notify("initialized", json!({}));
    c.notify("exit", Value::Null);
    assert_eq!(c.wait(), Some(1));

    let mut c = Client::start(dir.path());
    c.result("initialize", json!({"capabilities": {}}));
    // The client goes away: its end of the pipe closes.
    c.stdin = None;
    assert_eq!(c.wait(), Some(1));
}

#[test]
fn a_document_of_a_megabyte_and_positions_past_its_end_are_answered() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("big.rsx");
    let mut text = String::new();
    for i in 0..200 {
        text.push_str(&format!(
            "func f{i}(a, b)\n  return a + b * {i}\nend\nlet v{i} = f{i}(1, 2)\n"
        ));
    }
    while text.len() < 1 << 20 {
        text.push_str(
            "# a long comment line to make the file one megabyte long, as a log or a generated table might\n",
        );
    }
    text.push_str("print(v19");
    let uri = uri_of(&path);
    let mut c = Client::start(dir.path());
    c.result("initialize", json!({"capabilities": {}}));
    c.notify("initialized", json!({}));
    c.open(&uri, &text);
    let diags = c.diagnostics(&uri);
    assert_eq!(diags.len(), 1, "the unclosed bracket: {diags:?}");
    let last = text.lines().count() as u32 - 1;
    let items = c.result("textDocument/completion", at(&uri, last, 9));
    assert!(
        items["items"]
            .as_array()
            .is_some_and(|a| a.iter().any(|i| i["label"] == "v19")),
        "{items}"
    );
    let symbols = c.result(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": uri}}),
    );
    assert_eq!(symbols.as_array().map(Vec::len), Some(400));
    assert_eq!(c.result("textDocument/hover", at(&uri, last + 5, 0)), Value::Null);
    // Past the end of a line is its end: right after `v19`.
    let def = c.result("textDocument/definition", at(&uri, last, 4000));
    assert_eq!(def["range"]["start"], json!({"line": 19 * 4 + 3, "character": 4}));
    assert_eq!(c.result("shutdown", Value::Null), Value::Null);
    c.notify("exit", Value::Null);
    assert_eq!(c.wait(), Some(0));
}

/// docs/editor.md's example of a published diagnostic is what the server
/// publishes for the program above it.
#[test]
fn the_diagnostic_in_the_docs_is_the_one_published() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/editor.md");
    let blocks = crate::docs_examples::blocks(&path);
    let i = blocks
        .iter()
        .position(|b| b.kind == "json")
        .expect("docs/editor.md shows a diagnostic");
    let program = &blocks[i - 1];
    assert_eq!(program.kind, "text");
    let shown: Value = serde_json::from_str(&blocks[i].text).expect("the example is JSON");
    let dir = tempfile::tempdir().expect("temp dir");
    let uri = uri_of(&dir.path().join("example.rsx"));
    let mut c = Client::start(dir.path());
    c.result("initialize", json!({"capabilities": {}}));
    c.notify("initialized", json!({}));
    c.open(&uri, &program.text);
    assert_eq!(c.diagnostics(&uri), vec![shown]);
}

/// The server's resident memory, in KiB (`VmRSS` of `/proc/PID/status`).
fn rss_kib(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).expect("the server's status");
    let line = status.lines().find(|l| l.starts_with("VmRSS:")).expect("VmRSS");
    line.split_whitespace()
        .nth(1)
        .and_then(|n| n.parse().ok())
        .expect("a size in kB")
}

/// Editing does not make the server grow: 3 000 more edits of a document
/// (each parsed and checked again) leave its memory where 300 left it.
/// Each parse used to leave about 8 KB behind (the grammar's recursive
/// rules, a reference cycle built anew for every parse): 24 MB here.
#[test]
fn thousands_of_edits_leave_the_servers_memory_flat() {
    let dir = tempfile::tempdir().expect("temp dir");
    let uri = uri_of(&dir.path().join("grow.rsx"));
    let text = "func f(a)\n  return a + 1\nend\nlet x = f(2)\nprint(x)\n";
    let mut c = Client::start(dir.path());
    c.result("initialize", json!({"capabilities": {}}));
    c.notify("initialized", json!({}));
    c.open(&uri, text);
    let mut version = 1;
    let mut edit = |c: &mut Client, n: usize| {
        for _ in 0..n {
            version += 1;
            c.notify(
                "textDocument/didChange",
                json!({"textDocument": {"uri": uri, "version": version},
                       "contentChanges": [{"text": format!("{text}let y = {version}\n")}]}),
            );
        }
        // An answer after the edits: the server has taken them all.
        c.result(
            "textDocument/documentSymbol",
            json!({"textDocument": {"uri": uri}}),
        );
        c.seen.clear();
    };
    edit(&mut c, 300);
    let before = rss_kib(c.child.id());
    edit(&mut c, 3000);
    let after = rss_kib(c.child.id());
    assert!(
        after < before + 4096,
        "the server grew from {before} KiB to {after} KiB over 3 000 edits"
    );
    c.result("shutdown", json!(null));
    c.notify("exit", json!(null));
    assert_eq!(c.wait(), Some(0));
}
