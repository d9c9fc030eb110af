// What each fuzz target does with one input, as plain functions: the
// targets in `fuzz_targets/` call them, and `cargo test` replays every
// committed seed through them (`tests/it/fuzz_seeds.rs`), so a seed that
// once crashed a target stays a regression test. (Included with
// `include!`, so no inner doc comments here.)

use std::io::Write;

use rsx::run::{load_program, run_program, Program, RunOptions, TargetSpec};
use rsx::sink::{Captured, Sinks};

/// `parse`: lexer and parser on any text: never a panic, a hang or a stack
/// overflow.
pub fn parse(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = rsx::parser::parse(text, rsx::source::FileId(0));
    }
}

/// `check`: lex, parse and resolve any text, and render the diagnostics
/// (spans must stay inside the text).
pub fn check(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let program = Program {
        name: "fuzz.rsx".into(),
        path: None,
        text: text.to_string(),
    };
    if let Err(r) = load_program(&program) {
        let mut out = Vec::new();
        let _ = rsx::diag::render_all(&r.sources, &r.diags, false, &mut out);
    }
}

/// `fmt`: `rsx fmt` on any text: never a panic or a hang; a program that
/// parses formats (the formatter's own check that the result means the same
/// never refuses), the result parses, and formatting it again changes
/// nothing.
pub fn fmt(data: &[u8]) {
    use rsx::fmt::{format_source, Kind};
    use rsx::source::FileId;
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let text = text.to_string();
    rsx::cli::run_on_big_stack(move || {
        let parses = rsx::parser::parse(&text, FileId(0)).diags.is_empty();
        match format_source(&text, Kind::Rsx) {
            Ok(once) => {
                assert!(parses, "formatted a text that does not parse");
                assert!(
                    rsx::parser::parse(&once, FileId(0)).diags.is_empty(),
                    "the result does not parse:\n{once}"
                );
                let twice = format_source(&once, Kind::Rsx);
                assert_eq!(twice.as_deref(), Ok(once.as_str()), "not idempotent");
            }
            Err(diags) => assert!(!parses, "parses but does not format: {diags:?}\n{text}"),
        }
        0
    });
}

fn quiet() -> Sinks {
    Sinks {
        out: Box::new(std::io::sink()),
        err: Box::new(std::io::sink()),
        emit: Box::new(std::io::sink()),
        trace: Box::new(std::io::sink()),
        color: false,
        closed: Default::default(),
    }
}

/// `run`: the interpreter on any program, with a step and a memory budget:
/// the run ends (normally or with a diagnostic), never with a panic, a
/// stack overflow, an abort or a hang. Programs that import modules or call
/// `winsock` are skipped: they could write files or reach a hub.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let lower = text.to_ascii_lowercase();
    if lower.contains("import") || lower.contains("winsock") {
        return;
    }
    let program = Program {
        name: "fuzz.rsx".into(),
        path: None,
        text: text.to_string(),
    };
    let opts = RunOptions {
        target: if text.len() % 2 == 0 {
            TargetSpec::Sim
        } else {
            TargetSpec::Emit
        },
        virtual_time: true,
        trace: true,
        hub: Some("127.0.0.1:9".into()),
        max_steps: Some(20_000),
        timeout_ms: Some(2_000),
        max_memory: Some(rsx::limits::heap_in_use() + (64 << 20)),
        ..RunOptions::default()
    };
    let code = rsx::cli::run_on_big_stack(move || run_program(&program, &opts, quiet()));
    assert!(matches!(code, 0..=3), "exit code {code}");
}

/// `compile`: `rsx compile` on any program, with a step budget: a script
/// or a diagnostic, never a panic, an abort or a hang (a macro repeated
/// forever is validated or refused). Programs that import modules are
/// skipped (they could write files).
pub fn compile(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if text.to_ascii_lowercase().contains("import") {
        return;
    }
    let program = Program {
        name: "fuzz.rsx".into(),
        path: None,
        text: text.to_string(),
    };
    let opts = RunOptions {
        virtual_time: true,
        max_steps: Some(20_000),
        timeout_ms: Some(2_000),
        max_memory: Some(rsx::limits::heap_in_use() + (64 << 20)),
        ..RunOptions::default()
    };
    let code = rsx::cli::run_on_big_stack(move || {
        let captured = Captured::new();
        let code = rsx::compile::compile_program(&program, &opts, true, captured.sinks());
        // What compiles is plain Rascal that rsx reads back.
        if code == 0 {
            let script = captured.emit.contents();
            let again = rsx::parser::parse(&script, rsx::source::FileId(0));
            assert!(again.diags.is_empty(), "the compiled script does not parse:\n{script}");
        }
        code
    });
    assert!(matches!(code, 0 | 1), "exit code {code}");
}

/// `hub_frame`: the hub's frame decoder: length prefixes and JSON bodies as
/// they come off a socket, frame after frame, truncated or oversized. A
/// frame that decodes must encode and decode to the same frame.
pub fn hub_frame(data: &[u8]) {
    use rsx::net::wire;
    let _ = wire::decode(data);
    let mut r = data;
    for _ in 0..64 {
        match wire::read_frame(&mut r) {
            Ok(Some(frame)) => {
                if let Ok(bytes) = wire::encode(&frame) {
                    let again = wire::read_frame(&mut &bytes[..]);
                    assert_eq!(again.ok(), Some(Some(frame)));
                }
            }
            Ok(None) | Err(_) => break,
        }
    }
}

/// `loaders`: the file loaders: pod (TOML), world (TOML), scenario (TOML,
/// read from a file) and the Q-map (JSON). The first byte picks the loader.
pub fn loaders(data: &[u8]) {
    let Some((&which, data)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match which % 4 {
        0 => {
            let _ = rsx::robot::config::parse_pod(text);
        }
        1 => {
            let _ = rsx::robot::world::parse_world(text);
        }
        2 => {
            let Ok(mut f) = tempfile::NamedTempFile::new() else {
                return;
            };
            if f.write_all(data).is_ok() {
                let _ = rsx::scenario::load(f.path());
            }
        }
        _ => {
            let _ = rsx::stdlib::qlearn::persist::from_json(text, "fuzz.qmap.json");
        }
    }
}

/// `mqtt`: the MQTT payload decoders, on what a broker could deliver: a
/// message (`P/inbox/NAME`, `P/all`), a retained presence record, the
/// retained roster and a heartbeat. The first byte picks the topic (a
/// presence record's topic names robot `R`); a payload that decodes must
/// encode and decode to itself. A message's data also goes the way a
/// program reads it (into rsx values) and past the task board.
pub fn mqtt(data: &[u8]) {
    use rsx::net::mqtt_payload as p;
    use rsx::net::tasks::TaskBoard;
    use rsx::stdlib::json as convert;
    let Some((&pick, payload)) = data.split_first() else {
        return;
    };
    match pick % 4 {
        0 => {
            if let Some((msg, id)) = p::decode_message(payload) {
                let bytes = match &id {
                    Some(id) => p::encode_message(&msg, id).ok(),
                    None => serde_json::to_vec(&msg).ok(),
                };
                if let Some(bytes) = bytes {
                    assert_eq!(p::decode_message(&bytes), Some((msg.clone(), id)));
                }
                let value = convert::from_json(&msg.data);
                let _ = convert::to_json(&value);
                TaskBoard::default().note(&msg);
            }
        }
        1 => {
            if let Some(rec) = p::decode_presence("R", payload) {
                let bytes = p::encode_presence(&rec);
                assert_eq!(p::decode_presence("R", &bytes), Some(rec));
            }
        }
        2 => {
            if let Some(r) = p::decode_roster(payload) {
                let bytes = p::encode_roster(&r);
                assert_eq!(p::decode_roster(&bytes), Some(r));
            }
        }
        _ => {
            if let Some(s) = p::beat_session(payload) {
                assert_eq!(p::beat_session(&p::encode_beat("R", &s)), Some(s));
            }
        }
    }
}

/// `nexus_wire`: the Nexus wire protocol both ways: bytes as a client sends
/// them into the server's reader, bytes as a server sends them into the
/// client's reader (split at a point the input chooses, so frames arrive
/// in pieces), and the script, firmware command and Pod GUI file parsers
/// on the text. A server message that reads must read the same after it is
/// written.
pub fn nexus_wire(data: &[u8]) {
    use rsx::nexus::wire::reader::{ClientReader, ServerReader};
    use rsx::nexus::wire::{client_msg, server_msg};
    use rsx::rascal::{native, script::Script};
    let Some((&cut, data)) = data.split_first() else {
        return;
    };
    let cut = (cut as usize).min(data.len());
    let (a, b) = data.split_at(cut);

    let mut server_side = ClientReader::new();
    for r in server_side.feed(a).into_iter().chain(server_side.feed(b)) {
        let elems: Vec<_> = r.msg.elems.iter().map(|(e, _)| e.clone()).collect();
        let text = client_msg::write(r.msg.id, &elems);
        let _ = client_msg::parse(&text);
    }

    let mut client_side = ServerReader::new();
    for msg in client_side.feed(a).into_iter().chain(client_side.feed(b)).flatten() {
        let text = server_msg::write(msg.id, &msg.elems);
        let again = server_msg::parse(&text);
        assert_eq!(again.as_ref().ok(), Some(&msg), "written as {text}");
    }

    let text = String::from_utf8_lossy(data);
    let _ = Script::parse(&text);
    for line in text.lines().take(64) {
        let _ = native::parse(line, 6, 2);
    }
    let _ = rsx::rascal::file::read_pod_script(&text);
}

/// `lsp`: the language server's handlers, in-process. The input (a golden
/// case, from the seeds, as libFuzzer mutates it) is opened as a document,
/// then edited at random (fragments of rsx typed in, ranges deleted, lines
/// doubled), and after every edit the server is asked for its diagnostics,
/// hover, definition, completion and symbols at random positions (some
/// past the end). Every request gets an answer; every published range lies
/// inside the document.
pub fn lsp(data: &[u8]) {
    use lsp_server::{Message, Notification, Request, RequestId};
    use serde_json::{json, Value};

    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if text.len() > 20_000 {
        return;
    }
    let seed = data.iter().fold(0x9e37_79b9_7f4a_7c15u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)) | 1;
    let mut rng = LspRng(seed);
    let uri = if seed % 5 == 0 { "untitled:fuzz.rbx" } else { "untitled:fuzz.rsx" };
    let mut server = rsx::lsp::server::Server::new();
    let mut text = text.to_string();
    server.handle(Message::Notification(Notification::new(
        "textDocument/didOpen".into(),
        json!({"textDocument": {"uri": uri, "languageId": "rsx", "version": 1, "text": text}}),
    )));
    lsp_check_ranges(&server.flush(), lsp_line_count(&text));
    let mut id = 0;
    for version in 2..2 + rng.below(6) as i32 {
        lsp_edit(&mut text, &mut rng);
        server.handle(Message::Notification(Notification::new(
            "textDocument/didChange".into(),
            json!({"textDocument": {"uri": uri, "version": version}, "contentChanges": [{"text": text}]}),
        )));
        lsp_check_ranges(&server.flush(), lsp_line_count(&text));
        for method in [
            "textDocument/hover",
            "textDocument/definition",
            "textDocument/completion",
            "textDocument/documentSymbol",
        ] {
            id += 1;
            let lines = lsp_line_count(&text);
            let pos = json!({"line": rng.below(lines + 2), "character": rng.below(120)});
            let params: Value = json!({"textDocument": {"uri": uri}, "position": pos});
            let out = server.handle(Message::Request(Request::new(RequestId::from(id), method.into(), params)));
            assert!(
                matches!(out.as_slice(), [Message::Response(r)] if r.id == RequestId::from(id)),
                "{method} is answered: {out:?}"
            );
        }
    }
}

/// What the random edits type.
const LSP_FRAGMENTS: &[&str] = &[
    "func ", "end", "(", ")", "[", "]", "{", "}", "\"", "\\", "let ", "const ", "x", "msg.", "qlearn.", ".",
    "import msg\n", "import \"lib.rsx\"\n", "\n", "\r\n", "\r", " ", "é", "🤖", "if ", " then ", "else", "#",
    "=", "==", ",", "move 1 to 500", "macro m\n", "for i = 1 to 3 do ", "return ", "print(", "area(", "1e3",
    ":", ";", "\t",
];

/// A small generator seeded from the input (the edits depend on it, so a
/// crash reproduces).
struct LspRng(u64);

impl LspRng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
}

fn lsp_floor(text: &str, mut i: usize) -> usize {
    i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn lsp_edit(text: &mut String, rng: &mut LspRng) {
    let at = lsp_floor(text, rng.below(text.len() + 1));
    match rng.below(4) {
        0 | 1 => text.insert_str(at, LSP_FRAGMENTS[rng.below(LSP_FRAGMENTS.len())]),
        2 => {
            let end = lsp_floor(text, at + rng.below(16));
            text.replace_range(at..end.max(at), "");
        }
        _ => {
            let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
            let end = text[at..].find('\n').map_or(text.len(), |i| at + i + 1);
            let line = text[start..end].to_string();
            text.insert_str(start, &line);
        }
    }
}

/// Lines as the server counts them (LF, CRLF, lone CR).
fn lsp_line_count(text: &str) -> usize {
    1 + text.matches('\n').count() + text.matches('\r').count() - text.matches("\r\n").count()
}

fn lsp_check_ranges(msgs: &[lsp_server::Message], lines: usize) {
    for m in msgs {
        if let lsp_server::Message::Notification(n) = m {
            for d in n.params["diagnostics"].as_array().into_iter().flatten() {
                for end in ["start", "end"] {
                    let line = d["range"][end]["line"].as_u64().unwrap_or(u64::MAX);
                    assert!((line as usize) < lines, "a diagnostic past the last line: {d}");
                }
            }
        }
    }
}
