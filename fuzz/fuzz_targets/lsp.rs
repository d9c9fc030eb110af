//! `rsx lsp`'s handlers, in-process: the input (a golden case, from the
//! seeds, as libFuzzer mutates it) is opened as a document, then edited at
//! random — fragments of rsx typed in, ranges deleted, lines doubled — and
//! after every edit the server is asked for its diagnostics, hover,
//! definition, completion and symbols at random positions (some past the
//! end). Every request gets an answer; every published range lies inside
//! the document.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lsp_server::{Message, Notification, Request, RequestId};
use rsx::lsp::server::Server;
use serde_json::{json, Value};

/// What the random edits type.
const FRAGMENTS: &[&str] = &[
    "func ", "end", "(", ")", "[", "]", "{", "}", "\"", "\\", "let ", "const ", "x", "msg.", "qlearn.", ".",
    "import msg\n", "import \"lib.rsx\"\n", "\n", "\r\n", "\r", " ", "é", "🤖", "if ", " then ", "else", "#",
    "=", "==", ",", "move 1 to 500", "macro m\n", "for i = 1 to 3 do ", "return ", "print(", "area(", "1e3",
    ":", ";", "\t",
];

/// A small generator seeded from the input (the edits depend on it, so a
/// crash reproduces).
struct Rng(u64);

impl Rng {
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

fn floor(text: &str, mut i: usize) -> usize {
    i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn edit(text: &mut String, rng: &mut Rng) {
    let at = floor(text, rng.below(text.len() + 1));
    match rng.below(4) {
        0 | 1 => text.insert_str(at, FRAGMENTS[rng.below(FRAGMENTS.len())]),
        2 => {
            let end = floor(text, at + rng.below(16));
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
fn line_count(text: &str) -> usize {
    1 + text.matches('\n').count() + text.matches('\r').count() - text.matches("\r\n").count()
}

fn check_ranges(msgs: &[Message], lines: usize) {
    for m in msgs {
        if let Message::Notification(n) = m {
            for d in n.params["diagnostics"].as_array().into_iter().flatten() {
                for end in ["start", "end"] {
                    let line = d["range"][end]["line"].as_u64().unwrap_or(u64::MAX);
                    assert!((line as usize) < lines, "a diagnostic past the last line: {d}");
                }
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if text.len() > 20_000 {
        return;
    }
    let seed = data.iter().fold(0x9e37_79b9_7f4a_7c15u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)) | 1;
    let mut rng = Rng(seed);
    let uri = if seed % 5 == 0 { "untitled:fuzz.rbx" } else { "untitled:fuzz.rsx" };
    let mut server = Server::new();
    let mut text = text.to_string();
    server.handle(Message::Notification(Notification::new(
        "textDocument/didOpen".into(),
        json!({"textDocument": {"uri": uri, "languageId": "rsx", "version": 1, "text": text}}),
    )));
    check_ranges(&server.flush(), line_count(&text));
    let mut id = 0;
    for version in 2..2 + rng.below(6) as i32 {
        edit(&mut text, &mut rng);
        server.handle(Message::Notification(Notification::new(
            "textDocument/didChange".into(),
            json!({"textDocument": {"uri": uri, "version": version}, "contentChanges": [{"text": text}]}),
        )));
        check_ranges(&server.flush(), line_count(&text));
        for method in [
            "textDocument/hover",
            "textDocument/definition",
            "textDocument/completion",
            "textDocument/documentSymbol",
        ] {
            id += 1;
            let lines = line_count(&text);
            let pos = json!({"line": rng.below(lines + 2), "character": rng.below(120)});
            let params: Value = json!({"textDocument": {"uri": uri}, "position": pos});
            let out = server.handle(Message::Request(Request::new(RequestId::from(id), method.into(), params)));
            assert!(
                matches!(out.as_slice(), [Message::Response(r)] if r.id == RequestId::from(id)),
                "{method} is answered: {out:?}"
            );
        }
    }
});
